//! The KS and Smirnov distributions at the battery's sample sizes (n = 2^17, 2^20, 2^24)
//! against `fixtures/accuracy/ks_large_n.csv`: 50-digit values computed independently of the
//! crate by `fixtures/scripts/ks_large_n.py` (the leading modes of Durbin's matrix in the
//! lower tail and centre, Smirnov's exact sum in the upper tail; the method and the size of
//! what each leaves out are columns of the file). Before, reference rows stopped at
//! n = 10^5 and the larger n were checked only against the crate's own recursion.

use crate::common::root;
use rngharness::stats::{ks, smirnov};

/// Relative error allowed on every value and every ln (the references are good to their
/// `neglected` column, at most 1e-15 relative, and to 25 printed digits). Measured: 8.9e-15
/// at worst (the test prints it with --nocapture).
const TOL: f64 = 5e-14;

struct Row {
    dist: String,
    n: u64,
    d: f64,
    x: f64,
    ln_cdf: f64,
    ln_sf: f64,
    neglected: f64,
}

fn rows() -> Vec<Row> {
    let text = std::fs::read_to_string(root().join("fixtures/accuracy/ks_large_n.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("dist,n,d,x,ln_cdf,ln_sf,method,neglected")
    );
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Row {
                dist: f[0].into(),
                n: f[1].parse().unwrap(),
                d: f[2].parse().unwrap(),
                x: f[3].parse().unwrap(),
                ln_cdf: f[4].parse().unwrap(),
                ln_sf: f[5].parse().unwrap(),
                neglected: f[7].parse().unwrap(),
            }
        })
        .collect()
}

/// Relative error of a value whose log is `got` against the log `want`.
fn rel_ln(got: f64, want: f64) -> f64 {
    if got == want {
        0.0
    } else {
        (got - want).exp_m1().abs()
    }
}

/// Relative error of a log itself (for a log near 0, whose value is a tail near 1).
fn rel(got: f64, want: f64) -> f64 {
    if got == want {
        0.0
    } else {
        ((got - want) / want).abs()
    }
}

#[test]
fn ks_and_smirnov_at_the_batterys_n_match_independent_50_digit_values() {
    let rows = rows();
    // Every battery size, both distributions, lower tail, centre and upper tail.
    for n in [1u64 << 17, 1 << 20, 1 << 24] {
        assert!(rows.iter().any(|r| r.n == n && r.dist == "ks"), "{n}");
        assert!(rows.iter().any(|r| r.n == n && r.dist == "smirnov"), "{n}");
    }
    assert!(rows.len() >= 20, "{}", rows.len());
    let mut worst = 0f64;
    let mut failures = Vec::new();
    for r in &rows {
        assert!(
            r.neglected <= 1e-15,
            "row n = {} x = {}: reference too coarse",
            r.n,
            r.x
        );
        assert!((r.d * (r.n as f64).sqrt() - r.x).abs() < 1e-12 * r.x);
        let (ln_cdf, ln_sf, cdf, sf) = match r.dist.as_str() {
            "ks" => (
                ks::ln_cdf(r.n, r.d).unwrap(),
                ks::ln_sf(r.n, r.d).unwrap(),
                ks::cdf(r.n, r.d).unwrap(),
                ks::sf(r.n, r.d).unwrap(),
            ),
            "smirnov" => (
                smirnov::ln_cdf(r.n, r.d).unwrap(),
                smirnov::ln_sf(r.n, r.d).unwrap(),
                smirnov::cdf(r.n, r.d).unwrap(),
                smirnov::sf(r.n, r.d).unwrap(),
            ),
            other => panic!("unknown distribution {other}"),
        };
        let errs = [
            ("cdf", rel_ln(cdf.ln(), r.ln_cdf)),
            ("sf", rel_ln(sf.ln(), r.ln_sf)),
            ("ln cdf", rel(ln_cdf, r.ln_cdf)),
            ("ln sf", rel(ln_sf, r.ln_sf)),
            // The values themselves through the logs (a tail as exp of its log is fine
            // here: every tail in the file is above 1e-300).
            ("exp ln cdf", rel_ln(ln_cdf, r.ln_cdf)),
            ("exp ln sf", rel_ln(ln_sf, r.ln_sf)),
        ];
        for (what, e) in errs {
            worst = worst.max(e);
            if e > TOL || e.is_nan() {
                failures.push(format!(
                    "{} n = {} x = {} {what}: relative error {e:.2e}",
                    r.dist, r.n, r.x
                ));
            }
        }
    }
    println!("KS/Smirnov at n = 2^17..2^24: worst relative error {worst:.2e}");
    assert!(failures.is_empty(), "{failures:#?}");
}
