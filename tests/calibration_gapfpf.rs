//! Null calibration of `gap16` and `fpf`, by the method of `calibration_families.rs` (KS of
//! the p-values of good generators over many seeds not rejected at 1e-3; the share of seeds
//! with min(p, 1 − p) ≤ α/2 not improbably high at α = 0.01, 0.05, 0.1).
//!
//! `gap16` also checks the mean of X² − df over the seeds: its gaps are dependent (module
//! docs), and with (pooled cells − 1) degrees of freedom X² averaged one less than its df
//! (−0.96 ± 0.19 and −1.05 ± 0.19 over 2000 seeds); with (cells − 2) the mean must be 0 within
//! 4 standard errors (false-alarm rate 6e-5 per row). The rows use log cells (`fine=2`) at
//! s = 8: with `fine=10` at s = 8 each exact cell's variance exceeds the multinomial's by a
//! relative O(2^−s) and X² averaged df + 3.3 ± 1.0 (module docs); at s = 16 that is 256
//! times smaller, and the s = 16 row keeps the default cells.
//!
//! The default versions run a few seconds; the full ones (`#[ignore]`: `cargo test --release
//! --test tests calibration_gapfpf -- --ignored --nocapture`) run ≥ 300 seeds per row and
//! print the table quoted in the modules' docs.

use crate::calibration_families::calibrate;
use rayon::prelude::*;

/// The mean of X² − df over `seeds` seeds of `spec` is 0 within 4 standard errors.
fn assert_chi2_mean(spec: &str, text: &str, seeds: u64) {
    let xs: Vec<f64> = (0..seeds)
        .into_par_iter()
        .map(|i| {
            let o = crate::families::run(spec, 7000 + i, text);
            o.statistic.unwrap().value - o.figures["df"].as_f64().unwrap()
        })
        .collect();
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let se = (var / n).sqrt();
    eprintln!("{spec} {text}: mean X² − df = {mean:.3} ± {se:.3} over {seeds} seeds");
    assert!(mean.abs() < 4.0 * se, "{spec} {text}: {mean} ± {se}");
}

#[test]
fn gap16_and_fpf_are_calibrated_small() {
    calibrate(
        &[
            ("pcg32", "gap16:n=2^18,block=2^12,s=8", false),
            ("xoshiro256++", "fpf:n=2^16", false),
        ],
        100,
    );
}

#[test]
#[ignore = "gap16 and fpf over 300 seeds of three good generators (minutes in release): cargo test --release --test tests calibration_gapfpf -- --ignored --nocapture"]
fn gap16_and_fpf_are_calibrated() {
    calibrate(
        &[
            ("pcg32", "gap16:n=2^24", false),
            ("xoshiro256++", "gap16:n=2^24", false),
            ("mt19937", "gap16:n=2^24,r=16", false),
            ("pcg32", "gap16:n=2^24,fine=2", false),
            ("xoshiro256++", "gap16:n=2^24,fine=16", false),
            ("pcg32", "gap16:n=2^20,view=low=8", false),
            ("pcg32", "fpf", false),
            ("xoshiro256++", "fpf", false),
            ("mt19937", "fpf:m=4,r=8", false),
            ("pcg32", "fpf:n=2^20,view=low=12", false),
        ],
        300,
    );
}

#[test]
#[ignore = "gap16's X² − df averaged over 2000 seeds (a few minutes in release): cargo test --release --test tests calibration_gapfpf -- --ignored --nocapture"]
fn gap16_has_cells_minus_two_degrees_of_freedom() {
    assert_chi2_mean("pcg32", "gap16:n=2^18,block=2^12,s=8,fine=2", 2000);
    assert_chi2_mean("xoshiro256++", "gap16:n=2^18,block=2^16,s=8,fine=2", 2000);
    assert_chi2_mean("mt19937", "gap16:n=2^23", 300);
}
