//! Null calibration of `random-walk` and `sum-collector`, as `calibration_families.rs` does
//! for the other families: over many seeds of good generators (PCG32, xoshiro256++, MT19937)
//! each of the random walk's five chi-square p-values (H, M, J, R, C) and the sum collector's
//! p-value are uniform (KS not rejected at 1e-3), and the count of seeds whose reported
//! p-value has min(p, 1 − p) ≤ α/2 is not improbably high for a rate α (upper binomial tail
//! ≥ 1e-3) at α = 0.01, 0.05, 0.1 — for the random walk that is its Holm-combined p, which
//! is conservative by construction (rates below α are expected).
//!
//! False-alarm rates of the assertions: ≤ 2e-3 per KS and ≤ 1e-3 per binomial assertion (the
//! seeds are fixed, so every run is the same). The default version runs a few seconds; the
//! full one (`#[ignore]`: `cargo test --release --test tests calibration_walks -- --ignored
//! --nocapture`) runs 300 seeds per row and prints the tables quoted in the module docs.

use crate::calibration_families::calibrate;
use rayon::prelude::*;
use rngharness::outcome::Outcome;
use rngharness::stats::{discrete, ecdf, ks};

const KS_LEVEL: f64 = 1e-3;
const RATE_LEVEL: f64 = 1e-3;
const ALPHAS: [f64; 3] = [0.01, 0.05, 0.1];
const NAMES: [&str; 5] = ["H", "M", "J", "R", "C"];

fn outcomes(spec: &str, text: &str, seeds: u64, salt: u64) -> Vec<Outcome> {
    (0..seeds)
        .into_par_iter()
        .map(|i| {
            crate::families::run(
                spec,
                salt.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (i + 1),
                text,
            )
        })
        .collect()
}

fn ks_p(mut u: Vec<f64>) -> f64 {
    let st = ecdf::ks_statistics(&mut u).unwrap();
    ks::pvalue(u.len() as u64, st.d).unwrap().p()
}

/// Calibrate random-walk rows: KS of each statistic's p-values, rates of the combined one.
fn calibrate_walks(rows: &[(&str, &str)], seeds: u64) {
    eprintln!(
        "{:<14} {:<40} {:>5} {:>6} {:>6} {:>6} {:>6} {:>6} {:>7} {:>7} {:>7}",
        "generator",
        "check",
        "seeds",
        "KS H",
        "KS M",
        "KS J",
        "KS R",
        "KS C",
        "α=0.01",
        "α=0.05",
        "α=0.1"
    );
    let mut failures = Vec::new();
    for (i, &(spec, text)) in rows.iter().enumerate() {
        let os = outcomes(spec, text, seeds, 300 + i as u64);
        let ks: Vec<f64> = NAMES
            .iter()
            .map(|name| {
                let u: Vec<f64> = os
                    .iter()
                    .map(|o| {
                        o.figures[&format!("stat_{name}")]["p"]
                            .as_f64()
                            .unwrap_or_else(|| panic!("{spec} {text}: {o:?}"))
                    })
                    .collect();
                ks_p(u)
            })
            .collect();
        let rates: Vec<(u64, f64)> = ALPHAS
            .iter()
            .map(|&a| {
                let k = os
                    .iter()
                    .filter(|o| o.p_value.unwrap().ln_min_tail() <= (a / 2.0).ln())
                    .count() as u64;
                (k, discrete::binomial_pvalue(seeds, a, k).unwrap().p())
            })
            .collect();
        eprintln!(
            "{spec:<14} {text:<40} {seeds:>5} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>7.3} {:>7.3} {:>7.3}",
            ks[0],
            ks[1],
            ks[2],
            ks[3],
            ks[4],
            rates[0].0 as f64 / seeds as f64,
            rates[1].0 as f64 / seeds as f64,
            rates[2].0 as f64 / seeds as f64,
        );
        for (name, &p) in NAMES.iter().zip(&ks) {
            if p < KS_LEVEL {
                failures.push(format!("{spec} {text} {name}: KS p = {p:.2e}"));
            }
        }
        for (&a, &(k, tail)) in ALPHAS.iter().zip(&rates) {
            if tail < RATE_LEVEL {
                failures.push(format!("{spec} {text}: {k} of {seeds} at α = {a}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

#[test]
fn random_walk_is_calibrated_small() {
    calibrate_walks(&[("pcg32", "random-walk:n=2000,l=100")], 100);
}

#[test]
#[ignore = "random-walk over 300 seeds of three good generators (≈ 4 min in release on a shared 2-core machine): cargo test --release --test tests calibration_walks -- --ignored --nocapture"]
fn random_walk_is_calibrated() {
    calibrate_walks(
        &[
            ("pcg32", "random-walk"),
            ("xoshiro256++", "random-walk:n=2^12,l=10000,s=15"),
            ("mt19937", "random-walk:l=50,s=5,r=20"),
            ("pcg32", "random-walk:n=2^14,view=low=1"),
            ("xoshiro256++", "random-walk:n=1000,l=100"),
        ],
        300,
    );
}

#[test]
fn sum_collector_is_calibrated_small() {
    calibrate(&[("pcg32", "sum-collector:n=2^12", false)], 100);
}

#[test]
#[ignore = "sum-collector over 300 seeds of three good generators (≈ 4 min in release on a shared 2-core machine): cargo test --release --test tests calibration_walks -- --ignored --nocapture"]
fn sum_collector_is_calibrated() {
    calibrate(
        &[
            ("pcg32", "sum-collector", false),
            ("xoshiro256++", "sum-collector:n=2^18,g=5,d=2", false),
            ("mt19937", "sum-collector:n=2^18,g=1", false),
            ("minstd", "sum-collector:n=2^18,r=4", false),
            ("pcg32", "sum-collector:n=2^16,view=low=8", false),
            ("xoshiro256++", "sum-collector:n=1000,g=16", false),
        ],
        300,
    );
}
