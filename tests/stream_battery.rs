//! The `stream-battery` check (the streaming battery as one fixed-size check of the brief,
//! default and full profiles): passes good generators, fails the `+`-scrambled linear engines
//! at its first look (2^25 bytes, as PractRand does), skips words it cannot read with the
//! reason, refuses sizes below its first look, and is calibrated under the null.
//!
//! Fixed seeds, default bands (fail below 1e-10, suspect below 1e-3): each "passes" assertion on
//! a good generator has a false-alarm rate of about 2e-3 (the seeds below pass).

use crate::common::run_in;
use crate::families::run;
use rngharness::outcome::Verdict;

#[test]
fn good_generators_pass_at_two_looks() {
    for spec in ["xoshiro256++", "pcg32", "splitmix64"] {
        let o = run(spec, 5, "stream-battery:bytes=2^26");
        assert_eq!(o.verdict, Verdict::Pass, "{spec}: {o:?}");
        assert!(!o.figures.contains_key("first_failure_bytes"), "{spec}");
        // Every accumulator's p-value is recorded, and the battery read the whole length.
        let checks = o.figures["checks"].as_array().unwrap();
        assert!(checks.len() >= 5, "{spec}: {checks:?}");
        assert_eq!(o.figures["bytes"], serde_json::json!(1u64 << 26), "{spec}");
    }
}

#[test]
fn plus_scrambled_linear_engines_fail_at_the_first_look() {
    for spec in ["xorshift128+", "xoroshiro128+"] {
        let o = run(spec, 5, "stream-battery:bytes=2^30");
        assert_eq!(o.verdict, Verdict::Fail, "{spec}: {o:?}");
        // It stopped at 2^25 bytes instead of reading the 2^30 asked for.
        assert_eq!(
            o.figures["first_failure_bytes"],
            serde_json::json!(1u64 << 25),
            "{spec}"
        );
        assert!(o.p_value.unwrap().log10_p() < -50.0, "{spec}: {o:?}");
        assert!(
            o.figures["worst"].as_str().unwrap().starts_with("rank"),
            "{spec}: {:?}",
            o.figures["worst"]
        );
    }
}

#[test]
fn words_it_cannot_read_are_skipped_with_the_reason() {
    // MINSTD's words are 31-bit values in [1, 2^31 − 2]: not whole bytes.
    let o = run("minstd", 5, "stream-battery:bytes=2^25");
    assert!(matches!(o.verdict, Verdict::Skipped { .. }), "{o:?}");
    let text = format!("{o:?}");
    assert!(text.contains("full-range words"), "{text}");
}

#[test]
fn a_size_below_the_first_look_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &["run", "pcg32", "--check", "stream-battery:bytes=2^24", "-q"],
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("stream-battery: bytes") && err.contains("2^25"),
        "{err}"
    );
}

/// The adjusted p-values of `seeds` seeds of xoshiro256++ at the first look.
fn first_look_pvalues(seeds: u64) -> Vec<f64> {
    (0..seeds)
        .map(|s| {
            let o = run("xoshiro256++", 1000 + s, "stream-battery:bytes=2^25");
            assert_ne!(o.verdict, Verdict::Fail, "seed {s}: {o:?}");
            o.p_value.unwrap().p()
        })
        .collect()
}

/// Šidák's minimum over K accumulators that are not all independent is conservative, and
/// its tail is capped at ½: so under the null P(p ≤ α) ≤ α is what holds (not uniformity),
/// checked at α ∈ {0.01, 0.05, 0.1} with a one-sided binomial allowance of 3 standard
/// deviations.
fn assert_rates(ps: &[f64]) {
    let n = ps.len() as f64;
    for alpha in [0.01, 0.05, 0.1] {
        let k = ps.iter().filter(|&&p| p <= alpha).count() as f64;
        let allowance = alpha * n + 3.0 * (n * alpha * (1.0 - alpha)).sqrt() + 1.0;
        assert!(
            k <= allowance,
            "{k} of {n} p-values ≤ {alpha} (allowed {allowance:.1})"
        );
    }
}

#[test]
fn calibrated_at_the_first_look_fast_subset() {
    assert_rates(&first_look_pvalues(12));
}

#[test]
#[ignore = "calibration table: 300 seeds at 2^25 bytes (about a minute in release)"]
fn calibration_table() {
    let ps = first_look_pvalues(300);
    let n = ps.len() as f64;
    println!("stream-battery, xoshiro256++, 300 seeds at 2^25 bytes:");
    for alpha in [0.001, 0.01, 0.05, 0.1, 0.25] {
        let k = ps.iter().filter(|&&p| p <= alpha).count();
        println!("  P(p ≤ {alpha}) = {:.4} ({k})", k as f64 / n);
    }
    assert_rates(&ps);
}

#[test]
fn the_single_accumulator_checks_pass_good_words_and_fail_known_bad_ones() {
    for spec in ["pcg32", "xoshiro256++"] {
        for check in ["bit-count:n=2^20", "weight-tuples:n=2^20"] {
            let o = run(spec, 9, check);
            assert_eq!(o.verdict, Verdict::Pass, "{spec} {check}: {o:?}");
            assert_eq!(o.samples, 1 << 20, "{spec} {check}");
        }
    }
    // The xorshift engines' weights depend on the words before (DC6 finds them at once).
    for spec in ["xorshift32", "xorshift64"] {
        let o = run(spec, 9, "weight-tuples:n=2^20");
        assert_eq!(o.verdict, Verdict::Fail, "{spec}: {o:?}");
    }
    // RANDU's lowest bit is always 1: its packed low bits are all ones.
    let o = run("fold=1@randu", 9, "bit-count:n=2^16");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    let e = rngharness::check::build(
        "bit-count",
        &rngharness::check::CheckParams::parse("bit-count:n=100")
            .unwrap()
            .1,
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("bit-count: n") && e.contains("2^14"), "{e}");
}

/// The p-values of `seeds` seeds of PCG32 through `check`.
fn pvalues(check: &str, seeds: u64) -> Vec<f64> {
    (0..seeds)
        .map(|s| run("pcg32", 2000 + s, check).p_value.unwrap().p())
        .collect()
}

#[test]
#[ignore = "calibration table of bit-count and weight-tuples: 300 seeds at 2^20 words"]
fn single_accumulator_calibration_table() {
    for check in ["bit-count:n=2^20", "weight-tuples:n=2^20"] {
        let ps = pvalues(check, 300);
        let mut sorted = ps.clone();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len() as f64;
        let d = sorted
            .iter()
            .enumerate()
            .map(|(i, &p)| (p - i as f64 / n).max((i + 1) as f64 / n - p))
            .fold(0.0, f64::max);
        // weight-tuples is one chi-square (uniform p: D below the 1e-3 critical value);
        // bit-count's p is a Šidák minimum over scales capped at ½, so it is judged by its
        // rates (its D reflects the cap, not a miscalibration).
        let rates: Vec<f64> = [0.01, 0.05, 0.1]
            .iter()
            .map(|&a| ps.iter().filter(|&&p| p <= a).count() as f64 / n)
            .collect();
        println!(
            "{check}, PCG32, 300 seeds: KS D = {d:.4} (1e-3 critical ≈ {:.4}), \
             P(p ≤ 0.01 / 0.05 / 0.1) = {rates:.3?}",
            1.95 / n.sqrt()
        );
        assert_rates(&ps);
    }
}
