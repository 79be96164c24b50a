//! The accuracy points of `stats/` against `fixtures/accuracy/accuracy_points.csv` (mpmath
//! at 60+ digits, `fixtures/scripts/accuracy_points.py`): every value and every ln within
//! 1e-13 relative, and the same values from `dist` (which must not form a tail as the exp of
//! its log, nor the log of a tail near 1 from the rounded value).

use crate::common::root;
use rngharness::stats::{chi2, ks, smirnov};

/// The target: relative error of every value and every ln.
const TOL: f64 = 1e-13;

struct Row {
    dist: String,
    param: String,
    point: String,
    /// cdf, sf, ln cdf, ln sf (decimal strings: parsed to f64, which is exact to 1e-16).
    want: [f64; 4],
}

fn rows() -> Vec<Row> {
    let text =
        std::fs::read_to_string(root().join("fixtures/accuracy/accuracy_points.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let v = |i: usize| f[i].parse::<f64>().unwrap();
            Row {
                dist: f[0].into(),
                param: f[1].into(),
                point: f[2].into(),
                want: [v(3), v(4), v(5), v(6)],
            }
        })
        .collect()
}

fn rel(got: f64, want: f64) -> f64 {
    if got == want {
        0.0
    } else {
        ((got - want) / want).abs()
    }
}

fn library(r: &Row) -> [f64; 4] {
    let x: f64 = r.point.parse().unwrap();
    match r.dist.as_str() {
        "ks" => {
            let n = r.param.parse().unwrap();
            [
                ks::cdf(n, x).unwrap(),
                ks::sf(n, x).unwrap(),
                ks::ln_cdf(n, x).unwrap(),
                ks::ln_sf(n, x).unwrap(),
            ]
        }
        "smirnov" => {
            let n = r.param.parse().unwrap();
            [
                smirnov::cdf(n, x).unwrap(),
                smirnov::sf(n, x).unwrap(),
                smirnov::ln_cdf(n, x).unwrap(),
                smirnov::ln_sf(n, x).unwrap(),
            ]
        }
        "chi2" => {
            let df = r.param.parse().unwrap();
            let (lc, ls) = chi2::ln_tails(df, x).unwrap();
            [chi2::cdf(df, x).unwrap(), chi2::sf(df, x).unwrap(), lc, ls]
        }
        other => panic!("unknown distribution {other}"),
    }
}

fn dist_command(r: &Row) -> [f64; 4] {
    let (pname, xname) = match r.dist.as_str() {
        "chi2" => ("--df", "--x"),
        _ => ("--n", "--d"),
    };
    let o = crate::common::bin()
        .args(["dist", &r.dist, pname, &r.param, xname, &r.point])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let f = |k: &str| j[k].as_f64().unwrap();
    [f("cdf"), f("sf"), f("ln_cdf"), f("ln_sf")]
}

fn worst(name: &str, eval: impl Fn(&Row) -> [f64; 4]) -> Vec<String> {
    let mut bad = Vec::new();
    let labels = ["cdf", "sf", "ln_cdf", "ln_sf"];
    let mut worst = [0.0f64; 4];
    for r in rows() {
        let got = eval(&r);
        for i in 0..4 {
            let e = rel(got[i], r.want[i]);
            worst[i] = worst[i].max(e);
            if e > TOL {
                bad.push(format!(
                    "{name} {} {} {}: {} = {:e}, want {:e} (rel {e:.1e})",
                    r.dist, r.param, r.point, labels[i], got[i], r.want[i]
                ));
            }
        }
    }
    let w: Vec<String> = worst.iter().map(|e| format!("{e:.1e}")).collect();
    eprintln!("{name}: worst relative error cdf, sf, ln_cdf, ln_sf = {w:?}");
    bad
}

#[test]
fn library_tails_and_logs_are_within_1e_13() {
    let bad = worst("library", library);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn dist_prints_the_same_accuracy() {
    let bad = worst("dist", dist_command);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn cdf_and_sf_add_up_to_one_in_the_smirnov_centre() {
    // √n·d ≈ 0.13–0.26: both tails are O(1), so their sum must be 1 to a few ulp.
    for (n, d) in [(1000u64, 0.007481948943958386), (1000, 0.005), (400, 0.01)] {
        let s = smirnov::cdf(n, d).unwrap() + smirnov::sf(n, d).unwrap() - 1.0;
        assert!(s.abs() <= 4e-16, "n = {n}, d = {d}: cdf + sf − 1 = {s:e}");
    }
}

#[test]
fn dist_refuses_what_its_help_excludes() {
    // The help says λ > 0 and x finite: both were accepted (λ = 0 as the point mass).
    for (args, names) in [
        (
            &["dist", "poisson", "--lambda", "0", "--k", "1"][..],
            "--lambda",
        ),
        (&["dist", "chi2", "--df", "1", "--x", "inf"][..], "--x"),
    ] {
        let o = crate::common::bin().args(args).output().unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(names), "{args:?}: {e}");
    }
}
