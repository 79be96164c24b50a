//! Null calibration of `close-pairs`, by the method of `calibration_families.rs`: over many
//! seeds of good generators, the share of seeds with min(p, 1 − p) ≤ α/2 is not improbably
//! high at α = 0.01, 0.05, 0.1 (the count is discrete, so its p-values have atoms and the KS
//! column is printed, not asserted), and the standardised count z = (K − Bλ)/√(Bλ) has mean
//! 0 within 4 standard errors and variance 1 within 4 standard errors (the exact mean and
//! variance of the module docs; false-alarm rate ≈ 1e-4 per assertion).
//!
//! The default version runs a few seconds; the full one (`#[ignore]`: `cargo test --release
//! --test tests close_pairs -- --ignored --nocapture`) runs 300 seeds per row and prints the
//! table quoted in the module docs and `docs/calibration.md`.

use crate::calibration_families::calibrate;
use rayon::prelude::*;

/// The standardised counts of `seeds` seeds of `spec` have mean 0 and variance 1 within 4
/// standard errors each (the variance's standard error √(2/(seeds − 1)), its normal value).
fn assert_moments(spec: &str, text: &str, seeds: u64) {
    let z: Vec<f64> = (0..seeds)
        .into_par_iter()
        .map(|i| {
            let o = crate::families::run(spec, 9000 + i, text);
            let k = o.figures["pairs"].as_f64().unwrap();
            let e = o.figures["expected_pairs"].as_f64().unwrap();
            (k - e) / e.sqrt()
        })
        .collect();
    let n = z.len() as f64;
    let mean = z.iter().sum::<f64>() / n;
    let var = z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let (se_mean, se_var) = ((1.0 / n).sqrt(), (2.0 / (n - 1.0)).sqrt());
    eprintln!(
        "{spec} {text}: z mean {mean:.3} ± {se_mean:.3}, variance {var:.3} ± {se_var:.3} over \
         {seeds} seeds"
    );
    assert!(mean.abs() < 4.0 * se_mean, "{spec} {text}: mean {mean}");
    assert!(
        (var - 1.0).abs() < 4.0 * se_var,
        "{spec} {text}: variance {var}"
    );
}

#[test]
fn close_pairs_are_calibrated_small() {
    calibrate(
        &[
            ("pcg32", "close-pairs:n=2^18,points=2^14", true),
            (
                "xoshiro256++",
                "close-pairs:n=2^16,points=2^12,t=5,lambda=4",
                true,
            ),
        ],
        100,
    );
    assert_moments("pcg32", "close-pairs:n=2^17,points=2^13,t=2", 100);
}

/// The rows of the full calibration.
const ROWS: [(&str, &str); 8] = [
    ("pcg32", "close-pairs:n=2^20"),
    ("xoshiro256++", "close-pairs:n=2^20,t=2,points=2^18"),
    ("mt19937", "close-pairs:n=2^20,t=5"),
    ("pcg32", "close-pairs:n=2^20,t=8"),
    ("xoshiro256++", "close-pairs:n=2^21,points=2^20,lambda=1024"),
    ("xoshiro256++", "close-pairs:n=2^16,points=2^10,lambda=1"),
    ("lcg64prime", "close-pairs:n=2^20"),
    ("pcg32", "close-pairs:n=2^18,view=low=8"),
];

#[test]
#[ignore = "close-pairs over 300 seeds of good generators (minutes in release): cargo test --release --test tests close_pairs -- --ignored --nocapture"]
fn close_pairs_are_calibrated() {
    let table: Vec<_> = ROWS.iter().map(|&(s, t)| (s, t, true)).collect();
    calibrate(&table, 300);
}

#[test]
#[ignore = "close-pairs' standardised counts over 300 seeds per row (minutes in release): cargo test --release --test tests close_pairs -- --ignored --nocapture"]
fn close_pairs_have_their_exact_moments() {
    for (spec, text) in ROWS {
        assert_moments(spec, text, 300);
    }
}
