//! `--pdf-table`: a tabulated pdf on the domain's chart, constant on its cells. Samples of
//! the tabulated law pass (each test at the default bands false-alarms below 1e-10); the
//! table × 1.01 fails for normalization at any n (its integral is a compensated sum, exact
//! to ~1e-16); a wrong table fails; a coarse table of a smooth pdf fails a sampler of the
//! smooth pdf once n resolves the steps (the table is the claim); malformed tables are
//! errors naming the line (exit 2).

use rngharness::sampler::Sampler;
use rngharness::sampler::table::TablePdf;

fn cli(args: &[&str]) -> std::process::Output {
    crate::common::bin()
        .arg("sampler")
        .args(args)
        .output()
        .unwrap()
}

/// SplitMix64 uniforms from `seed`.
fn uniforms(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` chart points (a, b) from the piecewise-constant law of `table` (rows × cols):
/// a cell by its mass, then uniform in it.
fn table_points(table: &[Vec<f64>], n: usize, seed: u64) -> Vec<(f64, f64)> {
    let (na, nb) = (table.len(), table[0].len());
    let cells: Vec<f64> = table.iter().flatten().copied().collect();
    let total: f64 = cells.iter().sum();
    let mut u = uniforms(seed);
    (0..n)
        .map(|_| {
            let mut t = u() * total;
            let mut k = 0;
            while k + 1 < cells.len() && t >= cells[k] {
                t -= cells[k];
                k += 1;
            }
            let (i, j) = (k / nb, k % nb);
            ((i as f64 + u()) / na as f64, (j as f64 + u()) / nb as f64)
        })
        .collect()
}

fn write_table(path: &std::path::Path, table: &[Vec<f64>], scale: f64) {
    let mut t = String::from("# a test table\n");
    for row in table {
        let r: Vec<String> = row.iter().map(|v| format!("{:.17e}", v * scale)).collect();
        t.push_str(&r.join(","));
        t.push('\n');
    }
    std::fs::write(path, t).unwrap();
}

/// The cosine pdf z/π averaged over 8 z bands (one φ column) on the hemisphere, a 2 × 3
/// table on the square, 5 cells on the interval: each passes its own samples and fails ×1.01
/// and a wrong table.
#[test]
fn tabulated_pdfs_both_ways() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let pi = std::f64::consts::PI;
    let hemi: Vec<Vec<f64>> = (0..8)
        .map(|i| vec![(i as f64 + 0.5) / 8.0 / pi; 3])
        .collect();
    let square = vec![vec![0.5, 1.0, 1.5], vec![1.5, 1.0, 0.5]];
    let interval: Vec<Vec<f64>> = [0.2, 0.6, 1.0, 1.4, 1.8].iter().map(|&v| vec![v]).collect();
    type Table = Vec<Vec<f64>>;
    let cases: [(&str, &Table, Table); 3] = [
        ("hemisphere", &hemi, vec![vec![1.0 / (2.0 * pi)]]),
        ("square", &square, vec![vec![1.0, 1.0]]),
        ("interval", &interval, vec![vec![1.0]]),
    ];
    for (k, (domain, table, wrong)) in cases.iter().enumerate() {
        let pts = table_points(table, 100_000, 300 + k as u64);
        let mut text = String::new();
        for (a, b) in &pts {
            match *domain {
                "hemisphere" => {
                    let z = *a;
                    let r = (1.0 - z * z).sqrt();
                    let ph = 2.0 * pi * b;
                    text.push_str(&format!("{},{},{}\n", r * ph.cos(), r * ph.sin(), z));
                }
                "square" => text.push_str(&format!("{a},{b}\n")),
                _ => text.push_str(&format!("{a}\n")),
            }
        }
        let samples = dir.path().join(format!("{domain}.csv"));
        std::fs::write(&samples, text).unwrap();
        let go = |t: &[Vec<f64>], scale: f64| {
            let f = dir.path().join("t.csv");
            write_table(&f, t, scale);
            cli(&[
                "--file",
                samples.to_str().unwrap(),
                "--pdf-table",
                f.to_str().unwrap(),
                "--domain",
                domain,
                "--out",
                out,
                "--no-svg",
            ])
        };
        let o = go(table, 1.0);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{domain}: {e}");
        assert!(e.contains("∫pdf = 1.000000000000"), "{e}");
        let o = go(table, 1.01);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{domain} ×1.01: {e}");
        assert!(e.contains("integrates to 1.010000000000"), "{e}");
        let o = go(wrong, 1.0);
        assert_eq!(
            o.status.code(),
            Some(1),
            "{domain} wrong: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    // A 4-band table of the cosine pdf against a true cosine sampler: the steps are the
    // claim, and 10^5 samples resolve them.
    let coarse: Vec<Vec<f64>> = (0..4).map(|i| vec![(i as f64 + 0.5) / 4.0 / pi]).collect();
    let mut u = uniforms(9);
    let mut text = String::new();
    for _ in 0..100_000 {
        let (u1, u2) = (u(), u());
        let z = (1.0 - u1).sqrt();
        let r = u1.sqrt();
        let ph = 2.0 * pi * u2;
        text.push_str(&format!("{},{},{}\n", r * ph.cos(), r * ph.sin(), z));
    }
    let samples = dir.path().join("cos.csv");
    std::fs::write(&samples, text).unwrap();
    let f = dir.path().join("coarse.csv");
    write_table(&f, &coarse, 1.0);
    let o = cli(&[
        "--file",
        samples.to_str().unwrap(),
        "--pdf-table",
        f.to_str().unwrap(),
        "--out",
        out,
        "--no-svg",
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Cell probabilities are exact: a chart rectangle's probability against the closed form,
/// the integral's error bound near 1e-16, the marginal CDF piecewise linear.
#[test]
fn table_integrals_are_exact() {
    let t = TablePdf::parse("1 3\n2 2\n", "t", "square").unwrap();
    assert_eq!(t.shape(), (2, 2));
    let (v, e) = t.exact_normalization().unwrap();
    assert!((v - 2.0).abs() < 1e-15 && e < 1e-14, "{v} ± {e}");
    // [0.25, 0.75] × [0.25, 0.75]: each quarter cell 1/16 of area: (1 + 3 + 2 + 2)/16.
    let p = t.chart_probability((0.25, 0.75), (0.25, 0.75)).unwrap();
    assert!((p - 0.5).abs() < 1e-15, "{p}");
    let p = t.chart_probability((0.0, 0.5), (0.5, 1.0)).unwrap();
    assert!((p - 0.75).abs() < 1e-15, "{p}");
    let mut out = [0.0; 2];
    t.pit(&[0.25, 0.75, 0.0], &mut out);
    // F_x(0.25) = (1 + 3)/4·0.25·… = 0.25·(4/2)/2 = 0.25; F_y(0.75) = (1·0.5 + 2·0.5 +
    // (3 + 2)·0.25)/4 = 0.6875.
    assert!(
        (out[0] - 0.25).abs() < 1e-15 && (out[1] - 0.6875).abs() < 1e-15,
        "{out:?}"
    );
    assert_eq!(t.pdf(&[0.7, 0.2, 0.0]), 2.0);
}

#[test]
fn malformed_tables_are_errors_naming_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let samples = dir.path().join("s.csv");
    let mut t = String::new();
    for k in 0..200 {
        t.push_str(&format!("{},{}\n", (k as f64 + 0.5) / 200.0, 0.5));
    }
    std::fs::write(&samples, t).unwrap();
    for (table, domain, says) in [
        (
            "1 1\n1\n",
            "square",
            "line 2: 1 values, but earlier rows have 2",
        ),
        ("1 -1\n", "square", "line 1: column 2: -1"),
        ("1 x\n", "square", "`x` is not a number"),
        ("# nothing\n", "square", "no rows"),
        ("0 0\n", "square", "zero everywhere"),
        ("1 1\n", "interval", "one column"),
    ] {
        let f = dir.path().join("t.csv");
        std::fs::write(&f, table).unwrap();
        let o = cli(&[
            "--file",
            samples.to_str().unwrap(),
            "--pdf-table",
            f.to_str().unwrap(),
            "--domain",
            domain,
            "--out",
            out,
            "-q",
        ]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{table:?}: {e}");
        assert!(e.contains(says) && e.contains("t.csv"), "{table:?}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    // --domain needs a law it applies to.
    let o = cli(&[
        "--file",
        samples.to_str().unwrap(),
        "--pdf",
        "polar-disk",
        "--domain",
        "disk",
    ]);
    assert_eq!(o.status.code(), Some(2));
}
