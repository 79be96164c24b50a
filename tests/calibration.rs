//! Null calibration: on a good generator (pcg32) seeded many ways, the first-level p-values of
//! the `smoke` profile's checks are uniform, and a good generator is judged SUSPECT or FAIL
//! no more often than the bands promise; the combined `sampler-ks` p-value is uniform.
//!
//! What is asserted, per check with a p-value (the exact checks `period`, `cycle` and
//! `lattice` have none and must simply never be SUSPECT or FAIL on a good generator):
//! * continuous statistics: the KS test of the upper-tail p-values against U(0, 1) is not
//!   rejected at [`KS_LEVEL`] = 1e-3;
//! * every statistic, continuous or discrete: the bands judge the smaller tail, so a false
//!   alarm at level α is min(p, 1 − p) ≤ α/2; its count over the seeds must not be improbably
//!   high for a rate of α — the upper binomial tail P(K ≥ k | n, α) is not below
//!   [`RATE_LEVEL`] = 1e-3 — at α = 0.01, 0.05, 0.1. For a discrete statistic (an integer
//!   count: `birthday-spacings`, `collision`, `linear-complexity`) P(min tail ≤ α/2) ≤ α is all
//!   one can ask (the p-values have atoms and are conservative, not uniform), so the KS row is
//!   printed but not asserted.
//!
//! False-alarm rates of the assertions (seeds are fixed, so every run is the same; the rates
//! are what a fresh seed would cost): ≤ 2e-3 per KS (two-sided) and ≤ 1e-3 per binomial
//! assertion; the default version makes ~25 assertions (≈ 3e-2 in all for a seed picked at
//! random — the seeds used are fixed and pass).
//!
//! The full version (`#[ignore]`, ≈ 14 min in release on a busy 2-core machine:
//! `cargo test --release --test tests calibration -- --ignored --nocapture`) runs every check
//! of `smoke` at its profile size over [`FULL_SEEDS`] seeds and prints the table quoted in the
//! README's "Calibration" paragraph, with the profile's false-alarm rate (the share of seeds
//! for which at least one check of `smoke` is SUSPECT or FAIL).

use rayon::prelude::*;
use rngharness::check::{self, Check, CheckInput, CheckParams, NoProgress};
use rngharness::generator::Seed;
use rngharness::outcome::{Outcome, Verdict};
use rngharness::profile::Profile;
use rngharness::sampler::ks::combine_marginals;
use rngharness::spec::GeneratorSpec;
use rngharness::stats::{Bands, PValue, discrete, ecdf, ks, pvalue::sidak};

/// The good generator.
const GOOD: &str = "pcg32";
/// KS of the p-values is not rejected at this level.
const KS_LEVEL: f64 = 1e-3;
/// The upper binomial tail of the false-alarm count is not below this.
const RATE_LEVEL: f64 = 1e-3;
/// Levels at which the false-alarm rate is judged.
const ALPHAS: [f64; 3] = [0.01, 0.05, 0.1];
/// Checks whose statistic is an integer count: p-values with atoms (see the module docs).
const DISCRETE: &[&str] = &["birthday-spacings", "collision", "linear-complexity"];
/// Seeds of the full version.
const FULL_SEEDS: u64 = 300;

fn build(text: &str) -> Box<dyn Check> {
    let (id, params) = CheckParams::parse(text).unwrap();
    check::build(&id, &params).unwrap_or_else(|e| panic!("{text}: {e}"))
}

/// One run of `c` on the good generator seeded with `seed`.
fn run_seeded(c: &dyn Check, seed: u64) -> Outcome {
    let spec = GeneratorSpec::parse(GOOD).unwrap();
    let mut g = spec.build(Seed::Derived(seed)).unwrap();
    let mut input = CheckInput {
        spec: &spec,
        generator: g.as_mut(),
        seed: Some(seed),
        run_samples: c.words_needed(),
        bands: Bands::default(),
        progress: &NoProgress,
    };
    c.run(&mut input)
        .unwrap_or_else(|e| panic!("{}: {e}", c.id()))
}

/// Outcomes of `seeds` runs of `c`, seeds derived from `salt` (one stream per check).
fn outcomes(c: &dyn Check, seeds: u64, salt: u64) -> Vec<Outcome> {
    (0..seeds)
        .into_par_iter()
        .map(|i| run_seeded(c, salt.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (i + 1)))
        .collect()
}

/// One row of the calibration table.
struct Row {
    label: String,
    discrete: bool,
    seeds: usize,
    /// KS D and its p-value for the upper-tail p-values (None without p-values).
    ks: Option<(f64, f64)>,
    /// Per α: the count of min tail ≤ α/2 and its upper binomial tail.
    rates: Vec<(u64, f64)>,
    suspect: usize,
    fail: usize,
}

/// KS of `u` against U(0, 1): (D, p).
fn ks_uniform(u: &[f64]) -> (f64, f64) {
    let mut u = u.to_vec();
    let st = ecdf::ks_statistics(&mut u).unwrap();
    (st.d, ks::pvalue(u.len() as u64, st.d).unwrap().p())
}

fn row(label: &str, discrete: bool, os: &[Outcome]) -> Row {
    let ps: Vec<PValue> = os.iter().filter_map(|o| o.p_value).collect();
    let n = ps.len() as u64;
    let ks = (!ps.is_empty()).then(|| ks_uniform(&ps.iter().map(|p| p.p()).collect::<Vec<_>>()));
    let rates = if ps.is_empty() {
        Vec::new()
    } else {
        ALPHAS
            .iter()
            .map(|&a| {
                let k = ps
                    .iter()
                    .filter(|p| p.ln_min_tail() <= (a / 2.0).ln())
                    .count() as u64;
                (k, discrete::binomial_pvalue(n, a, k).unwrap().p())
            })
            .collect()
    };
    Row {
        label: label.to_string(),
        discrete,
        seeds: os.len(),
        ks,
        rates,
        suspect: os.iter().filter(|o| o.verdict == Verdict::Suspect).count(),
        fail: os.iter().filter(|o| o.verdict == Verdict::Fail).count(),
    }
}

fn assert_row(r: &Row, os: &[Outcome]) {
    if r.ks.is_none() {
        // An exact check: no p-value, and never a false alarm on a good generator.
        assert_eq!(r.suspect + r.fail, 0, "{}: {:?}", r.label, os.first());
        return;
    }
    assert_eq!(
        os.iter().filter(|o| o.p_value.is_some()).count(),
        os.len(),
        "{}: some runs have no p-value",
        r.label
    );
    let (d, p) = r.ks.unwrap();
    if !r.discrete {
        assert!(
            p >= KS_LEVEL,
            "{}: p-values not uniform over {} seeds (D = {d:.4}, KS p = {p:.2e})",
            r.label,
            r.seeds
        );
    }
    for (&a, &(k, tail)) in ALPHAS.iter().zip(&r.rates) {
        assert!(
            tail >= RATE_LEVEL,
            "{}: {k} of {} seeds with min tail ≤ {} (rate {a} expected; binomial tail {tail:.2e})",
            r.label,
            r.seeds,
            a / 2.0
        );
    }
}

fn print_table(rows: &[Row]) {
    eprintln!(
        "{:<58} {:>5} {:>7} {:>9} {:>11} {:>11} {:>11} {:>7} {:>4}",
        "check", "seeds", "KS D", "KS p", "α=0.01", "α=0.05", "α=0.1", "suspect", "fail"
    );
    for r in rows {
        let (d, p) =
            r.ks.map(|(d, p)| (format!("{d:.4}"), format!("{p:.3}")))
                .unwrap_or(("-".into(), "exact".into()));
        let rate = |i: usize| {
            r.rates
                .get(i)
                .map(|(k, _)| format!("{:.4}", *k as f64 / r.seeds as f64))
                .unwrap_or("-".into())
        };
        eprintln!(
            "{:<58} {:>5} {:>7} {:>9} {:>11} {:>11} {:>11} {:>7} {:>4}{}",
            r.label,
            r.seeds,
            d,
            p,
            rate(0),
            rate(1),
            rate(2),
            r.suspect,
            r.fail,
            if r.discrete { "  (discrete)" } else { "" }
        );
    }
}

/// Run every check of `checks` over `seeds` seeds, assert each row, print the table and the
/// profile-level false-alarm rate (seeds with at least one SUSPECT or FAIL).
fn calibrate(checks: &[Box<dyn Check>], seeds: u64) {
    let mut rows = Vec::new();
    let mut all = Vec::new();
    for (i, c) in checks.iter().enumerate() {
        let os = outcomes(c.as_ref(), seeds, 1000 + i as u64);
        let label = format!("{} {}", c.id(), serde_json::to_string(&c.params()).unwrap());
        rows.push(row(&label, DISCRETE.contains(&c.id()), &os));
        all.push(os);
    }
    print_table(&rows);
    let alarms = (0..seeds as usize)
        .filter(|&s| {
            all.iter()
                .any(|os| matches!(os[s].verdict, Verdict::Suspect | Verdict::Fail))
        })
        .count();
    let p_valued = rows.iter().filter(|r| r.ks.is_some()).count();
    eprintln!(
        "profile false-alarm rate: {alarms} of {seeds} seeds had a SUSPECT or FAIL \
         ({:.3}; {p_valued} p-valued checks at 2·1e-3 each promise at most {:.3})",
        alarms as f64 / seeds as f64,
        1.0 - (1.0 - 2e-3f64).powi(p_valued as i32)
    );
    for (r, os) in rows.iter().zip(&all) {
        assert_row(r, os);
    }
    // The profile as a whole: the count of alarmed seeds is not improbably high for the rate
    // the bands promise.
    let promised = 1.0 - (1.0 - 2e-3f64).powi(p_valued as i32);
    let tail = discrete::binomial_pvalue(seeds, promised, alarms as u64)
        .unwrap()
        .p();
    assert!(tail >= RATE_LEVEL, "{alarms} alarmed seeds (tail {tail:e})");
}

/// The smoke profile's checks.
fn smoke_checks() -> Vec<Box<dyn Check>> {
    Profile::built_in("smoke").unwrap().build_checks().unwrap()
}

#[test]
fn smoke_checks_are_calibrated_small() {
    // A few cheap checks of smoke at a reduced size, 60 seeds: a few seconds.
    let ids: Vec<String> = smoke_checks().iter().map(|c| c.id().to_string()).collect();
    for id in [
        "period",
        "ks-uniform",
        "frequency",
        "collision",
        "sampler-ks",
    ] {
        assert!(ids.iter().any(|i| i == id), "smoke has no {id}");
    }
    let checks: Vec<Box<dyn Check>> = [
        "period",
        "ks-uniform:n=2^10",
        "frequency:n=2^12,s=4",
        "serial:n=2^12,s=2,t=3",
        "gap:n=2^9,s=4,r=16",
        "collision:n=2^12,d=2^8,t=2",
        "sampler-ks:sampler=cosine-hemisphere,n=2^9",
    ]
    .iter()
    .map(|t| build(t))
    .collect();
    calibrate(&checks, 60);
}

#[test]
#[ignore = "every check of smoke over 300 seeds (~14 min in release on a busy 2-core machine): cargo test --release --test tests calibration -- --ignored --nocapture"]
fn smoke_checks_are_calibrated() {
    calibrate(&smoke_checks(), FULL_SEEDS);
}

/// The sampler-ks p-values of `seeds` seeds of `text`.
fn sampler_ks_pvalues(text: &str, seeds: u64, salt: u64) -> Vec<f64> {
    let c = build(text);
    outcomes(c.as_ref(), seeds, salt)
        .iter()
        .map(|o| o.p_value.unwrap_or_else(|| panic!("{text}: {o:?}")).p())
        .collect()
}

#[test]
fn sampler_ks_combination_is_uniform_for_independent_marginals() {
    // The exact law under the null, discretised: two independent uniform marginal p-values
    // on a 400 × 400 grid of midpoints. The combined upper-tail p must be uniform to the
    // grid's resolution; the earlier rule (Šidák on the smallest one-sided tail, capped at ½)
    // piles mass on p = ½ (D = 0.086 from U(0, 1) under this exact law) and is shown to fail
    // the same test.
    let g = 400;
    let mut new = Vec::with_capacity(g * g);
    let mut old = Vec::with_capacity(g * g);
    for i in 0..g {
        for j in 0..g {
            let a = PValue::from_p((i as f64 + 0.5) / g as f64);
            let b = PValue::from_p((j as f64 + 0.5) / g as f64);
            new.push(combine_marginals(&[a, b]).p());
            let worst = if a.ln_min_tail() <= b.ln_min_tail() {
                a
            } else {
                b
            };
            old.push(sidak(&worst, 2).p());
        }
    }
    let (d_new, _) = ks_uniform(&new);
    let (d_old, _) = ks_uniform(&old);
    assert!(
        d_new < 2.0 / g as f64,
        "combined p not uniform: D = {d_new}"
    );
    assert!(
        d_old > 0.05,
        "the earlier rule was not uniform: D = {d_old}"
    );
    // One marginal is left as it is; the far tail keeps its logarithm (m·p₂/2 = m·t).
    let p = PValue::from_p(0.3);
    assert_eq!(combine_marginals(&[p]).p(), p.p());
    let deep = PValue::from_ln_p(-5000.0);
    let c = combine_marginals(&[deep, PValue::from_p(0.5)]);
    assert!((c.ln_p() - (-5000.0 + std::f64::consts::LN_2)).abs() < 1e-9);
    // The side is the worst marginal's: a D_n too small gives a p near 1 (tail
    // (1 − (1 − 2t)²)/2 = 2t·(1 − t), ln 2 + ln t to 2e-9 at t = e^(−20)).
    let low = PValue::from_ln_q(-20.0);
    let c = combine_marginals(&[low, PValue::from_p(0.4)]);
    assert!(
        !c.low_p_side() && (c.ln_one_minus_p() - (-20.0 + std::f64::consts::LN_2)).abs() < 1e-8
    );
}

#[test]
fn sampler_ks_pvalue_is_uniform_small() {
    // 1000 seeds at n = 256 points (exact finite-n KS per marginal): under the earlier rule
    // the p-values' D is 0.086 (the exact law, above), √1000·D ≈ 2.7, KS p ≈ 1e-6.
    let u = sampler_ks_pvalues("sampler-ks:sampler=cosine-hemisphere,n=256", 1000, 7);
    let (d, p) = ks_uniform(&u);
    eprintln!("sampler-ks cosine-hemisphere n=256: 1000 seeds, D = {d:.4}, KS p = {p:.3}");
    assert!(p >= KS_LEVEL, "D = {d}, p = {p}");
    // The known-bad control still fails at a small size.
    let o = run_seeded(
        build("sampler-ks:sampler=control-uniform-as-cosine,n=2^14").as_ref(),
        5489,
    );
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
}

#[test]
#[ignore = "sampler-ks over 3000 seeds on several warps (~1 min in release): cargo test --release --test tests calibration -- --ignored --nocapture"]
fn sampler_ks_pvalue_is_uniform() {
    for (k, w) in [
        "cosine-hemisphere",
        "uniform-sphere",
        "concentric-disk",
        "ggx:alpha=0.3",
        "uniform-triangle",
    ]
    .iter()
    .enumerate()
    {
        let text = format!("sampler-ks:sampler={w},n=2^14");
        let u = sampler_ks_pvalues(&text, 3000, 100 + k as u64);
        let (d, p) = ks_uniform(&u);
        eprintln!(
            "{text}: 3000 seeds, D = {d:.4} (√n·D = {:.2}), KS p = {p:.3}",
            d * 3000f64.sqrt()
        );
        assert!(p >= KS_LEVEL, "{text}: D = {d}, p = {p}");
    }
    // The known-bad controls still fail: the exponent-1.02 lobe at 4·10^6 points, the
    // uniform hemisphere claimed as cosine at 2^16.
    for text in [
        "sampler-ks:sampler=control-cosine-exp1.02,n=4000000",
        "sampler-ks:sampler=control-uniform-as-cosine,n=2^16",
    ] {
        let o = run_seeded(build(text).as_ref(), 5489);
        eprintln!("{text}: {:?} p = {:?}", o.verdict, o.p_value);
        assert_eq!(o.verdict, Verdict::Fail, "{text}: {o:?}");
    }
}

// ---------------------------------------------------------------------------------------
// Tails of the null at the suspect band (min tail ≤ 1e-3, so a rate of 2e-3 per check for
// an exact continuous p-value and at most that for a discrete one), at the profiles' sizes:
// through the statistic's exact law where replication would cost minutes, and by 10^4
// replications (ignored, below) for the chi-square checks, whose law is only asymptotic.

/// The suspect band: a check alarms when its smaller tail is at most this.
const SUSPECT_TAIL: f64 = 1e-3;

/// Σ P(value) over the values the band alarms on: the exact false-alarm rate of a discrete
/// statistic at the suspect band, given its law as (value, probability) pairs.
fn band_rate(law: impl Iterator<Item = (u64, f64)>, p_of: impl Fn(u64) -> PValue) -> f64 {
    law.filter(|&(v, _)| p_of(v).ln_min_tail() <= SUSPECT_TAIL.ln())
        .map(|(_, pr)| pr)
        .sum()
}

#[test]
fn collision_tail_at_smoke_size_from_the_exact_occupancy_law() {
    // smoke: n = 2^20 points in k = 2^32 cells, judged by Poisson with the exact mean
    // (E C = 127.99). Its true law is the occupancy law (Knuth's recurrence, which the check
    // itself uses only for small n): summing it over the counts Poisson calls suspect gives
    // the real false-alarm rate at the band.
    use rngharness::check::collision::{collision_distribution, collision_pvalue};
    let (n, k) = (1u64 << 20, 2f64.powi(32));
    let exact = collision_distribution(n, k);
    let total: f64 = exact.pmf.iter().sum();
    assert!((total - 1.0).abs() < 1e-9, "{total}");
    let law = exact
        .pmf
        .iter()
        .enumerate()
        .map(|(i, &p)| (exact.first + i as u64, p));
    let rate = band_rate(law, |c| collision_pvalue(n, k, c).unwrap().0);
    eprintln!("collision n=2^20 k=2^32: false-alarm rate at the suspect band {rate:.3e}");
    // Poisson is slightly too wide here (variance E C·(1 − (4/3)·n/k)), so conservative, and
    // the count is discrete: at most 2e-3, and not far below it (1.95e-3).
    assert!((1.9e-3..=2e-3).contains(&rate), "{rate}");
}

#[test]
fn birthday_spacings_tail_at_smoke_size_under_its_poisson_law() {
    // smoke: n = 2^21, d = 2^30, t = 2, so λ = n³/(4k) = 2 exactly. Under the Poisson law the
    // check assumes (its approximation error is measured at λ = 1 and 16 in
    // battery_structure.rs), the band alarms on Y ≥ 9 only (P(Y ≤ 0) = e^-2 is never below
    // 1e-3): rate P(Y ≥ 9 | 2) = 2.37e-4, the discreteness making it conservative.
    let lambda = 2.0f64;
    let mut pmf = (-lambda).exp();
    let law = (0u64..60).map(move |y| {
        let p = pmf;
        pmf *= lambda / (y + 1) as f64;
        (y, p)
    });
    let rate = band_rate(law, |y| discrete::poisson_pvalue(lambda, y).unwrap());
    let want: f64 = 1.0
        - (0..9)
            .map(|y| (-lambda).exp() * lambda.powi(y) / (1..=y).product::<i32>().max(1) as f64)
            .sum::<f64>();
    eprintln!("birthday-spacings λ=2: false-alarm rate at the suspect band {rate:.3e}");
    assert!((rate - want).abs() < 1e-12 * want, "{rate} vs {want}");
    assert!((rate - 2.374e-4).abs() < 1e-7, "{rate}");
}

#[test]
fn linear_complexity_tail_at_smoke_size_from_rueppels_law() {
    // smoke: N = 2^15 bits. The law of L for fair bits is Rueppel's count (written out here
    // independently: 2^(2L−1−N) for 1 ≤ L ≤ N/2, 2^(2(N−L)−N) above); the band alarms on
    // the L whose tail is ≤ 1e-3.
    use rngharness::check::linear::linear_complexity_pvalue;
    let n = 1u64 << 15;
    let law = (n / 2 - 40..=n / 2 + 40).map(|l| {
        let e = if l <= n / 2 {
            2 * l as i64 - 1 - n as i64
        } else {
            2 * (n - l) as i64 - n as i64
        };
        (l, 2f64.powi(e as i32))
    });
    let rate = band_rate(law, |l| linear_complexity_pvalue(n, l));
    eprintln!("linear-complexity N=2^15: false-alarm rate at the suspect band {rate:.3e}");
    // P(L ≤ N/2 − 5) = (2/3)·2^−10 = 6.5e-4 and P(L ≥ N/2 + 6) = (4/3)·2^−12 = 3.3e-4; one
    // step nearer the mode in either tail would exceed 1e-3: rate 2^−10 = 9.8e-4, exactly.
    let want = (2.0 / 3.0) * 2f64.powi(-10) + (1.0 / 3.0) * 2f64.powi(-10);
    assert!((rate - want).abs() < 1e-12, "{rate} vs {want}");
}

/// The smoke checks whose null is a chi-square approximation, with the seeds each gets:
/// 10^4 where a run costs a few milliseconds, 3000 for the dearer ones (linear complexity's
/// rate is exact, above; it is replicated as a cross-check).
const TAIL_REPLICATED: &[(&str, u64)] = &[
    ("frequency", 10_000),
    ("serial", 3_000),
    ("serial-overlapping", 10_000),
    ("gap", 10_000),
    ("poker", 10_000),
    ("coupon", 10_000),
    ("max-of-t", 3_000),
    ("permutation", 3_000),
    ("matrix-rank", 3_000),
    ("linear-complexity", 3_000),
];

#[test]
#[ignore = "10^4 or 3000 seeds of ten smoke checks at their sizes (32 min in release on a busy 2-core machine; the rates are quoted in the README): cargo test --release --test tests tail_calibration -- --ignored --nocapture"]
fn tail_calibration_at_the_suspect_band() {
    let rate = 2.0 * SUSPECT_TAIL;
    let mut failures = Vec::new();
    for (i, c) in smoke_checks().iter().enumerate() {
        let Some(&(_, seeds)) = TAIL_REPLICATED.iter().find(|(id, _)| *id == c.id()) else {
            continue;
        };
        let os = outcomes(c.as_ref(), seeds, 5000 + i as u64);
        let k = os
            .iter()
            .filter(|o| {
                o.p_value
                    .is_some_and(|p| p.ln_min_tail() <= SUSPECT_TAIL.ln())
            })
            .count() as u64;
        let over = discrete::binomial_pvalue(seeds, rate, k).unwrap().p();
        let label = format!("{} {}", c.id(), serde_json::to_string(&c.params()).unwrap());
        eprintln!(
            "{label:<70} {k:>3} of {seeds} alarmed: rate {:.2e} (band 2e-3; P(K ≥ k) {over:.3})",
            k as f64 / seeds as f64
        );
        if over < RATE_LEVEL {
            failures.push(label);
        }
    }
    assert!(failures.is_empty(), "too many alarms: {failures:?}");
}
