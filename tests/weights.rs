//! Weighted (BSDF-style) samples: the built-in GGX reflection adapter passes the law and the
//! weight check while its control (weights divided by the microfacet normal's pdf) fails the
//! weight check only; sample files with a weight column (text, `.npy`, raw) are checked
//! against `--f-expr` or a built-in's known f, both ways. The weight check compares numbers
//! (no false-alarm rate beyond rounding); the law's tests keep their stated rates (two
//! tests below 1e-10 each at the default bands).

use rngharness::generator::Seed;
use rngharness::outcome::Verdict;
use rngharness::sampler;
use rngharness::sampler::run::{SamplerOptions, run_sampler};
use rngharness::spec::GeneratorSpec;

fn run(name: &str, n: u64, seed: u64) -> rngharness::sampler::SamplerRun {
    let s = sampler::build(name).unwrap();
    let mut g = GeneratorSpec::parse("mt19937")
        .unwrap()
        .build(Seed::Exact(seed))
        .unwrap();
    let opts = SamplerOptions {
        n,
        ..Default::default()
    };
    run_sampler(s.as_ref(), g.as_mut(), Some(seed), &opts).unwrap()
}

fn cli(args: &[&str]) -> std::process::Output {
    crate::common::bin()
        .arg("sampler")
        .args(args)
        .output()
        .unwrap()
}

/// The adapter's law and weights pass; the control's law passes (the same directions) and
/// its weights fail, with the first bad sample named.
#[test]
fn ggx_reflection_passes_and_its_weight_control_fails() {
    for alpha in [0.05, 0.3, 1.5] {
        let r = run(&format!("ggx-reflection:alpha={alpha}"), 1 << 17, 7001);
        assert_eq!(r.verdict(), Verdict::Pass, "{}", r.summary());
        let w = r.weights.as_ref().expect("weights are checked");
        assert_eq!(w.checked, 1 << 17);
        assert_eq!(w.mismatches, 0);
        // f64 on both sides: the weights agree to rounding, far inside the tolerance.
        assert!(w.worst_error_ratio < 1e-6, "{}", r.summary());
        assert!(!r.chi2.as_ref().unwrap().not_normalized);
        let c = run(
            &format!("control-ggx-reflection-microfacet-pdf:alpha={alpha}"),
            1 << 17,
            7001,
        );
        assert_eq!(c.ks_verdict, Some(Verdict::Pass), "{}", c.summary());
        assert_eq!(c.chi2_verdict, Some(Verdict::Pass), "{}", c.summary());
        assert_eq!(c.weights_verdict, Some(Verdict::Fail), "{}", c.summary());
        assert_eq!(c.verdict(), Verdict::Fail);
        let w = c.weights.as_ref().unwrap();
        // Off by 1/(4 cos θ_m) = 1 only where cos θ_m = ¼: every sample above the horizon
        // mismatches (below it both weights are 0; at α = 1.5 that is most samples).
        assert!(w.mismatches > 10_000, "{}", c.summary());
        assert!(w.first_mismatch.is_some());
    }
}

/// The adapter's claims agree with one another: its pdf integrates to 1, its weight is
/// f·cos θ/pdf by the BRDF's definition (D of the half vector), its marginal CDF and
/// inverse match the warp.
#[test]
fn ggx_reflection_claims_are_consistent() {
    let s = sampler::build("ggx-reflection:alpha=0.4").unwrap();
    assert!(s.weighted());
    for i in 0..50 {
        for j in 0..7 {
            let u = [(i as f64 + 0.5) / 50.0, (j as f64 + 0.25) / 7.0];
            let (p, w) = s.sample_weighted(&u);
            let back = s.inverse(&p).unwrap();
            assert!((back[0] - u[0]).abs() < 1e-9, "{u:?} → {back:?}");
            let mut pit = [0.0; 2];
            s.pit(&p, &mut pit);
            assert!((pit[0] - (1.0 - u[0])).abs() < 1e-9);
            let f = s.f_value(&p).unwrap();
            if p[2] > 0.0 {
                let e = f * p[2] / s.pdf(&p);
                assert!((w - e).abs() < 1e-12 * e.abs().max(1.0), "{w} vs {e}");
            } else {
                assert_eq!((w, f), (0.0, 0.0));
            }
        }
    }
    let pdf = |p: &[f64; 3]| s.pdf(p);
    let (v, e) = sampler::chi2::normalization(&pdf, &s.domain());
    assert!((v - 1.0).abs() < 1e-11 && e < 1e-11, "∫pdf = {v} ± {e}");
}

/// Lambertian samples with weights ρ = f·cos θ/pdf for f = ρ/π: text with a `w` header,
/// `.npy` (n, 4) and raw `.f32` rows of 4 with `--weighted` pass; the weight a renderer
/// forgets to divide (ρ cos θ) fails on every form with the weight check named; a file
/// without weights given `--f-expr` is an error, weights without f are noted.
#[test]
fn weighted_sample_files_both_ways() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let rho = 0.8;
    let n = 20_000;
    // Uniforms from SplitMix64 (seed 19): a stratified set would fit too well and fail
    // the law's tests in the other tail.
    let mut state = 19u64;
    let mut uniform = move || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let rows: Vec<[f64; 4]> = (0..n)
        .map(|_| {
            let (u1, u2) = (uniform(), uniform());
            let z = (1.0 - u1).sqrt();
            let r = u1.sqrt();
            let ph = 2.0 * std::f64::consts::PI * u2;
            [r * ph.cos(), r * ph.sin(), z, rho]
        })
        .collect();
    let text = |bad: bool| {
        let mut t = String::from("x,y,z,w\n");
        for r in &rows {
            let w = if bad { rho * r[2] } else { r[3] };
            t.push_str(&format!("{},{},{},{}\n", r[0], r[1], r[2], w));
        }
        t
    };
    let npy = |bad: bool| {
        let mut data = Vec::new();
        for r in &rows {
            for (i, v) in r.iter().enumerate() {
                let v = if bad && i == 3 { rho * r[2] } else { *v };
                data.extend(v.to_le_bytes());
            }
        }
        let mut h = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({n}, 4), }}");
        while (10 + h.len() + 1) % 64 != 0 {
            h.push(' ');
        }
        h.push('\n');
        let mut b = b"\x93NUMPY\x01\x00".to_vec();
        b.extend((h.len() as u16).to_le_bytes());
        b.extend(h.as_bytes());
        b.extend(data);
        b
    };
    let f32s = |bad: bool| {
        let mut b = Vec::new();
        for r in &rows {
            for (i, v) in r.iter().enumerate() {
                let v = if bad && i == 3 { rho * r[2] } else { *v };
                b.extend((v as f32).to_le_bytes());
            }
        }
        b
    };
    for bad in [false, true] {
        for (name, bytes, extra) in [
            ("s.csv", text(bad).into_bytes(), None),
            ("s.npy", npy(bad), Some("--weighted")),
            ("s.f32", f32s(bad), Some("--weighted")),
        ] {
            let f = dir.path().join(name);
            std::fs::write(&f, &bytes).unwrap();
            let json = dir.path().join("r.json");
            let mut args = vec![
                "--file",
                f.to_str().unwrap(),
                "--pdf",
                "cosine-hemisphere",
                "--f-expr",
                "0.8/pi",
                "--out",
                out,
                "--no-svg",
                "--json",
                json.to_str().unwrap(),
            ];
            args.extend(extra);
            let o = cli(&args);
            let e = String::from_utf8_lossy(&o.stderr);
            let j: serde_json::Value =
                serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
            let w = &j["run"]["weights"];
            assert_eq!(w["checked"], n, "{name}: {e}");
            if bad {
                assert_eq!(o.status.code(), Some(1), "{name}: {e}");
                assert_eq!(j["run"]["weights_verdict"]["kind"], "fail", "{name}");
                assert_eq!(j["run"]["chi2_verdict"]["kind"], "pass", "{name}: {e}");
                assert!(
                    e.contains("weights (f = 0.8/pi)") && e.contains("FAIL"),
                    "{e}"
                );
            } else {
                assert_eq!(o.status.code(), Some(0), "{name}: {e}");
                assert_eq!(w["mismatches"], 0, "{name}");
            }
        }
    }
    // Weights checked against a built-in's own f: ggx-reflection samples from its warp.
    let s = sampler::build("ggx-reflection").unwrap();
    let mut t = String::from("x,y,z,weight\n");
    for _ in 0..5000 {
        let u = [uniform(), uniform()];
        let (p, w) = s.sample_weighted(&u);
        t.push_str(&format!(
            "{:.17e} {:.17e} {:.17e} {:.9e}\n",
            p[0], p[1], p[2], w
        ));
    }
    let f = dir.path().join("ggx.txt");
    std::fs::write(&f, &t).unwrap();
    let file = f.to_str().unwrap();
    let o = cli(&[
        "--file",
        file,
        "--pdf",
        "ggx-reflection",
        "--out",
        out,
        "--no-svg",
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{e}");
    assert!(e.contains("5000 checked, 0 off"), "{e}");
    let o = cli(&[
        "--file",
        file,
        "--pdf",
        "control-ggx-reflection-microfacet-pdf",
        "--out",
        out,
        "--no-svg",
    ]);
    assert_eq!(o.status.code(), Some(0), "the control's f is the same BRDF");
    // Weights without a known f: noted, not judged.
    let o = cli(&[
        "--file",
        dir.path().join("s.csv").to_str().unwrap(),
        "--pdf",
        "cosine-hemisphere",
        "--out",
        out,
        "--no-svg",
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{e}");
    assert!(e.contains("not checked: no f is known"), "{e}");
    // Errors name the input.
    let plain = dir.path().join("plain.csv");
    let mut t = String::from("x,y,z\n");
    for r in &rows {
        t.push_str(&format!("{},{},{}\n", r[0], r[1], r[2]));
    }
    std::fs::write(&plain, t).unwrap();
    let csv = dir.path().join("s.csv");
    for (file, args, says) in [
        (&plain, vec!["--f-expr", "1/pi"], "no weight column"),
        (&csv, vec!["--f-expr", "1/pi + q"], "unknown variable `q`"),
        (
            &csv,
            vec!["--f-expr", "1/pi", "--weight-tolerance", "2"],
            "--weight-tolerance",
        ),
        (&plain, vec!["--weighted"], "no weight column"),
    ] {
        let mut a = vec![
            "--file",
            file.to_str().unwrap(),
            "--pdf",
            "cosine-hemisphere",
            "--out",
            out,
            "-q",
        ];
        a.extend(args.iter());
        let o = cli(&a);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(says), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
}
