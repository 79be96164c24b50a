//! The `dft` check (band powers of the bit stream's periodogram): good generators pass, the
//! periodic low bits of power-of-two LCGs fail, sizes outside the χ² regime are not judged,
//! bad parameters are refused by name, and the p-values are uniform under the null.
//!
//! Fixed seeds, default bands: each "passes" assertion has a false-alarm rate of about 2e-3.

use crate::common::run_in;
use crate::families::run;
use rngharness::outcome::Verdict;

#[test]
fn good_generators_pass_and_periodic_low_bits_fail() {
    for spec in ["pcg32", "xoshiro256++", "mt19937"] {
        let o = run(spec, 3, "dft");
        assert_eq!(o.verdict, Verdict::Pass, "{spec}: {o:?}");
    }
    // RANDU and ANSI C: bit k of the word has period 2^(k+1) (RANDU's lowest is stuck), so
    // the bit stream carries power at multiples of L/(2^(k+1)·s).
    for (spec, below) in [("randu", -500.0), ("ansic", -10.0), ("fold=1@ansic", -1e5)] {
        let o = run(spec, 3, "dft");
        assert_eq!(o.verdict, Verdict::Fail, "{spec}: {o:?}");
        let lp = o.p_value.unwrap().log10_p();
        assert!(lp < below, "{spec}: log10 p = {lp}");
    }
}

#[test]
fn too_few_blocks_for_the_law_are_not_judged_and_bad_parameters_are_refused() {
    // 2^10 words = 8 blocks of 64 ordinates a band: N·w = 512 < 10^4.
    let o = run("pcg32", 3, "dft:n=2^10");
    assert!(matches!(o.verdict, Verdict::NotRun { .. }), "{o:?}");
    let dir = tempfile::tempdir().unwrap();
    for (arg, key) in [
        ("dft:b=1", "dft: b"),
        ("dft:n=5", "dft: n"),
        ("dft:s=65", "dft: s"),
    ] {
        let out = run_in(dir.path(), &["run", "pcg32", "--check", arg, "-q"]);
        assert_eq!(out.status.code(), Some(2), "{arg}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(key), "{arg}: {err}");
    }
}

/// The p-values of `seeds` seeds of `spec` through `check`.
fn pvalues(spec: &str, check: &str, seeds: u64) -> Vec<f64> {
    (0..seeds)
        .map(|s| run(spec, 500 + s, check).p_value.unwrap().p())
        .collect()
}

/// The Kolmogorov–Smirnov distance of `ps` from the uniform law.
fn ks_distance(ps: &[f64]) -> f64 {
    let mut v = ps.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    v.iter()
        .enumerate()
        .map(|(i, &p)| (p - i as f64 / n).max((i + 1) as f64 / n - p))
        .fold(0.0, f64::max)
}

#[test]
fn calibrated_fast_subset() {
    // 40 seeds at the smallest judged size: D below the 1e-3 critical value 1.95/√40.
    let ps = pvalues("pcg32", "dft:n=2^14,b=4", 40);
    let d = ks_distance(&ps);
    assert!(d < 1.95 / 40f64.sqrt(), "D = {d}");
}

#[test]
#[ignore = "calibration table: 300 seeds per row (about a minute in release)"]
fn calibration_table() {
    for (spec, check) in [
        ("pcg32", "dft"),
        ("xoshiro256++", "dft"),
        ("pcg32", "dft:b=64,n=2^19"),
        ("mt19937", "dft:s=31,b=8"),
        ("pcg32", "dft:b=2,n=2^14"),
    ] {
        let ps = pvalues(spec, check, 300);
        let d = ks_distance(&ps);
        println!(
            "{spec:14} {check:18} 300 seeds: KS D = {d:.4} (1e-3 critical {:.4})",
            1.95 / 300f64.sqrt()
        );
        assert!(d < 1.95 / 300f64.sqrt(), "{spec} {check}: D = {d}");
    }
}
