//! Kolmogorov–Smirnov distributions against the high-precision reference files, property
//! tests, and the statistic from samples.

use crate::common::reference;
use crate::reference_values::{LN_1E_300, ln_dec, rel_err};
use rngharness::stats::{ecdf, kolmogorov, ks, ks_table, smirnov, tables};

/// Relative tolerance for every reference value ≥ 1e-300 (the acceptance target of the
/// issue: 1e-12). The references carry ~25 digits, so this measures our error alone.
const REL_TOL: f64 = 1e-12;
/// Below 1e-300 the references are compared as logarithms, relative to |ln v|.
const LOG_REL_TOL: f64 = 1e-12;
/// The error of `ours` (a log) against the reference decimal string (see
/// [`rel_err`]), with the tolerance that applies to it: (error, tolerance).
fn err(ours_ln: f64, reference: &str) -> (f64, f64) {
    let r = ln_dec(reference);
    let tol = if r == f64::NEG_INFINITY {
        1e-300
    } else if r >= LN_1E_300 {
        REL_TOL
    } else {
        LOG_REL_TOL
    };
    (rel_err(ours_ln, r), tol)
}

/// Worst error and failing rows of one reference file, compared row by row with [`err`].
#[derive(Default)]
struct Tally {
    worst: f64,
    fails: Vec<String>,
}

impl Tally {
    /// Compare one value (given as its log) with a reference decimal; `row` names it.
    fn check(&mut self, ours: f64, refv: &str, row: impl FnOnce() -> String) {
        let (e, tol) = err(ours, refv);
        self.worst = self.worst.max(e / tol * REL_TOL);
        if e > tol {
            self.fails
                .push(format!("{}: ours ln={ours} ref={refv} err={e:.3e}", row()));
        }
    }

    /// Print the worst error and fail with every failing row.
    fn finish(self, name: &str) {
        println!("{name}: worst relative error {:.3e}", self.worst);
        assert!(
            self.fails.is_empty(),
            "{} rows fail:\n{}",
            self.fails.len(),
            self.fails.join("\n")
        );
    }
}

fn rows(name: &str) -> Vec<Vec<String>> {
    let mut rd = csv::Reader::from_path(reference(name)).unwrap();
    rd.records()
        .map(|r| r.unwrap().iter().map(|s| s.to_string()).collect())
        .collect()
}

/// Every row of `ks_two_sided.csv`, through the public p-value (each row in well under a
/// millisecond in release, whichever method its regime uses).
#[test]
fn ks_two_sided_reference() {
    let mut tally = Tally::default();
    for r in rows("ks_two_sided.csv") {
        let n: u64 = r[0].parse().unwrap();
        let d: f64 = r[1].parse().unwrap();
        let p = ks::pvalue(n, d).unwrap();
        let (lc, ls) = (p.ln_one_minus_p(), p.ln_p());
        for (ours, refv, what) in [(lc, &r[2], "cdf"), (ls, &r[3], "sf")] {
            tally.check(ours, refv, || format!("n={n} d={d} {what}"));
        }
    }
    tally.finish("ks_two_sided");
}

/// Relative error allowed for the tabulated Pelz–Good remainder against the exact
/// recursion, in either tail: the fit's residuals are ≤ 1.4e-14 and the exact recursion
/// itself is ~1e-14 at these n; a tenth of the acceptance target leaves room for both.
const TABLE_TOL: f64 = 1e-13;

/// Fixed-seed points (x, n) in every panel of the table, with n from the panel's smallest
/// up to `n_max`.
fn table_points(per_panel: usize, n_cap: f64, seed: u64) -> Vec<(u64, f64)> {
    let mut st = seed;
    let mut rnd = || {
        st = st
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (st >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut pts = Vec::new();
    for (lo, hi, n_min) in ks_table::domain() {
        let (a, b) = ((n_min as f64).ln(), n_cap.max(n_min as f64).ln());
        for _ in 0..per_panel {
            let x = lo + (hi - lo) * rnd();
            let n = (a + (b - a) * rnd()).exp().round() as u64;
            pts.push((n, x / (n as f64).sqrt()));
        }
    }
    pts
}

fn check_table(pts: &[(u64, f64)]) {
    let mut worst = 0.0f64;
    for &(n, d) in pts {
        let (tc, ts) = ks_table::ln_tails(n, d).expect("inside the table's domain");
        let (c, s) = ks::method::poisson_recursion(n, d);
        let e = (tc - c).exp_m1().abs().max((ts - s).exp_m1().abs());
        worst = worst.max(e);
        assert!(
            e <= TABLE_TOL,
            "n={n} d={d}: table {tc}/{ts}, exact {c}/{s}, err {e:.2e}"
        );
    }
    println!(
        "table vs exact recursion: {} points, worst {worst:.2e}",
        pts.len()
    );
}

/// The tabulated remainder reproduces the exact recursion it was fitted to, between the
/// fit's nodes (so a stale or hand-edited table fails here), at small n.
#[test]
fn table_matches_the_exact_recursion() {
    check_table(&table_points(6, 2500.0, 7));
}

/// The same over n up to 10^5 (about 10 s in release):
/// `cargo test --release --test tests ks::table_matches_the_exact_recursion_to_1e5 -- --ignored`.
#[test]
#[ignore]
fn table_matches_the_exact_recursion_to_1e5() {
    check_table(&table_points(12, 1e5, 11));
}

/// The table is used exactly where the exact methods are slow: the centre at large n.
#[test]
fn table_covers_the_slow_centre() {
    for &(n, x) in &[
        (1000u64, 1.0),
        (10_000, 0.4),
        (100_000, 2.2),
        (1_000_000, 0.9),
    ] {
        assert!(ks_table::covers(n, x / (n as f64).sqrt()), "n={n} x={x}");
    }
    for &(n, x) in &[(500u64, 1.0), (100_000, 2.3), (1000, 0.4)] {
        assert!(!ks_table::covers(n, x / (n as f64).sqrt()), "n={n} x={x}");
    }
}

#[test]
fn ks_one_sided_reference() {
    let mut tally = Tally::default();
    for r in rows("ks_one_sided.csv") {
        let n: u64 = r[0].parse().unwrap();
        let d: f64 = r[1].parse().unwrap();
        let ls = smirnov::ln_sf(n, d).unwrap();
        let lc = smirnov::ln_cdf(n, d).unwrap();
        for (ours, refv, what) in [(ls, &r[2], "sf"), (lc, &r[3], "cdf")] {
            tally.check(ours, refv, || format!("n={n} d={d} {what}"));
        }
    }
    tally.finish("ks_one_sided");
}

#[test]
fn kolmogorov_reference() {
    let mut tally = Tally::default();
    for r in rows("kolmogorov_asymptotic.csv") {
        let x: f64 = r[0].parse().unwrap();
        for (ours, refv, what) in [
            (kolmogorov::ln_cdf(x), &r[1], "cdf"),
            (kolmogorov::ln_sf(x), &r[2], "sf"),
        ] {
            tally.check(ours, refv, || format!("x={x} {what}"));
        }
    }
    tally.finish("kolmogorov");
}

/// Quantiles of H against `kolmogorov_asymptotic_quantiles.csv` (60-digit root finding).
#[test]
fn kolmogorov_quantiles_reference() {
    for r in rows("kolmogorov_asymptotic_quantiles.csv") {
        let p: f64 = r[0].parse().unwrap();
        let x: f64 = r[1].parse().unwrap();
        let alpha: f64 = r[2].parse().unwrap();
        let q = kolmogorov::quantile(p).unwrap();
        let qs = kolmogorov::quantile_sf(alpha).unwrap();
        // p is the double nearest the decimal, so x is known to |dx| ≈ ε·p/(x·pdf):
        // allow that conditioning on top of REL_TOL.
        let cond = f64::EPSILON * p / (x * kolmogorov::pdf(x));
        assert!(
            ((q - x) / x).abs() <= REL_TOL + 4.0 * cond,
            "p={p}: {q} vs {x}"
        );
        assert!(
            ((qs - x) / x).abs() <= REL_TOL + 4.0 * cond,
            "alpha={alpha}: {qs} vs {x}"
        );
    }
}

/// Exact finite-n critical values against `ks_critical_values.csv`, which prints them to
/// 12 significant digits: the tolerance is that rounding (6e-13 relative at d ≈ 0.2 … 1).
#[test]
fn ks_critical_values_reference() {
    const PRINTED_TOL: f64 = 5e-12;
    for r in rows("ks_critical_values.csv") {
        let n: u64 = r[0].parse().unwrap();
        for (col, alpha) in [(1, 0.05), (3, 0.01)] {
            let want: f64 = r[col].parse().unwrap();
            let got = tables::ks_critical_value(n, alpha).unwrap();
            assert!(
                ((got - want) / want).abs() < PRINTED_TOL,
                "n={n} alpha={alpha}: {got} vs {want}"
            );
        }
    }
    let t = tables::ks_critical_table(&[1, 2, 10], &[0.05, 0.01]).unwrap();
    assert!((t.values[0][0] - 0.975).abs() < 1e-14);
    assert!(t.to_csv().starts_with("n,d_alpha0.05,d_alpha0.01\n1,"));
    assert!(t.to_text().contains("0.975000"));
}

/// The table serialises (JSON through serde).
#[test]
fn kolmogorov_table_json() {
    let t = tables::kolmogorov_table();
    let j = serde_json::to_value(&t).unwrap();
    assert_eq!(j["rows"].as_array().unwrap().len(), 281);
    assert!((j["critical"][1]["x"].as_f64().unwrap() - 1.358_098_639_322_550_6).abs() < 1e-13);
}

/// Brute force: D+ and D− straight from the definition over all sample points, O(n²).
fn brute(u: &[f64]) -> (f64, f64) {
    let n = u.len() as f64;
    let (mut dp, mut dm) = (0.0f64, 0.0f64);
    for &x in u {
        let below = u.iter().filter(|&&y| y <= x).count() as f64; // F_n(x)
        let strictly = u.iter().filter(|&&y| y < x).count() as f64; // F_n(x−)
        dp = dp.max(below / n - x);
        dm = dm.max(x - strictly / n);
    }
    (dp, dm)
}

#[test]
fn statistic_matches_brute_force() {
    // A fixed-seed LCG (Knuth's MMIX constants) for reproducible samples.
    let mut s: u64 = 12345;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    for &n in &[1usize, 2, 3, 10, 63, 64, 65, 500] {
        for _ in 0..5 {
            // Squared values: not uniform, so the buckets are uneven.
            let mut u: Vec<f64> = (0..n).map(|_| next().powi(2)).collect();
            let (bp, bm) = brute(&u);
            let st = ecdf::ks_statistics(&mut u).unwrap();
            assert!((st.d_plus - bp).abs() < 1e-15 && (st.d_minus - bm).abs() < 1e-15);
            assert_eq!(st.d, st.d_plus.max(st.d_minus));
            assert!(u.windows(2).all(|w| w[0] <= w[1]));
            assert_eq!(ecdf::ks_statistics_sorted(&u).unwrap(), st);
        }
    }
    // Ties and the endpoints: u = {0, 0, 1}: F_n jumps to 2/3 at 0 → D+ = 2/3; D− = 1 − 2/3.
    let mut u = [1.0, 0.0, 0.0];
    let st = ecdf::ks_statistics(&mut u).unwrap();
    assert!((st.d_plus - 2.0 / 3.0).abs() < 1e-15);
    assert!((st.d_minus - 1.0 / 3.0).abs() < 1e-15);
}

/// n = 10^7 evaluations in every regime are cheap by construction (no O(n²) method runs
/// there): exact at the support's edges, complementary and monotone in between, and on the
/// Kolmogorov limit with its 1/(6√n) shift.
#[test]
fn huge_n_sanity() {
    let n = 10_000_000u64;
    let ds = [
        0.0,
        4e-8,
        5e-8,
        5.0000001e-8,
        1e-7,
        2e-7,
        3e-6,
        1e-5,
        1e-4,
        3e-4,
        5e-4,
        1e-3,
        1.0,
    ];
    let mut last_cdf = 0.0;
    for &d in &ds {
        let p = ks::pvalue(n, d).unwrap();
        let (c, s) = (p.one_minus_p(), p.p());
        // D_n ≥ 1/(2n) = 5e-8 always, and D_n ≤ 1: the edges are exact.
        if d <= 5e-8 {
            assert_eq!((c, s), (0.0, 1.0), "d={d}");
        } else if d >= 1.0 {
            assert_eq!((c, s), (1.0, 0.0), "d={d}");
        } else {
            // In the lower tail the cdf underflows (x = √n·d < 0.04 here), never its log.
            assert!(c >= 0.0 && s > 0.0, "d={d}: {c}, {s}");
            let ln_c = ks::ln_cdf(n, d).unwrap();
            assert!(ln_c.is_finite() && ln_c < 0.0, "d={d}: ln cdf {ln_c}");
            if c > 1e-300 {
                assert!((ln_c - c.ln()).abs() < 1e-12 * ln_c.abs().max(1.0), "d={d}");
            }
            assert!((c + s - 1.0).abs() < 1e-12, "d={d}: {c} + {s}");
        }
        assert!(c >= last_cdf, "cdf not monotone at d={d}: {c} < {last_cdf}");
        last_cdf = c;
    }
    // The limit with the first-order correction: P(D_n ≥ x/√n) = 1 − H(x + 1/(6√n)) + O(1/n)
    // (Stephens' shift; before, only |sf − (1 − H(x))| < 1e-4 was asked, which the 1/√n term
    // alone nearly fills: 5.3e-5·H'(1) ≈ 5e-5). At n = 10^7 the remainder is ~1e-7.
    let x = 1.0;
    let rn = (n as f64).sqrt();
    let s = ks::sf(n, x / rn).unwrap();
    let shifted = kolmogorov::sf(x + 1.0 / (6.0 * rn));
    assert!((s - shifted).abs() < 1e-6, "{s} vs {shifted}");
    assert!(
        (s - kolmogorov::sf(x)).abs() > 1e-5,
        "the 1/√n term is visible"
    );
}

mod props {
    use super::*;
    use proptest::prelude::*;

    /// Sizes that keep each case cheap in the dev profile (the exact recursion is
    /// O(n^1.5) in the centre); n = 1 and n = 10^7 are covered explicitly.
    fn small_n() -> impl Strategy<Value = u64> {
        prop_oneof![Just(1u64), Just(2), 3u64..60, 60u64..400]
    }

    proptest! {
        // A fixed seed and no persistence file: every run tries the same cases, so a failure
        // is reproducible (proptest prints the shrunk input).
        #![proptest_config(ProptestConfig {
            cases: 64,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x6b5_0064),
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

        #[test]
        fn ks_tails_sum_to_one(n in small_n(), d in 0.0f64..=1.0) {
            let c = ks::cdf(n, d).unwrap();
            let s = ks::sf(n, d).unwrap();
            prop_assert!((0.0..=1.0).contains(&c) && (0.0..=1.0).contains(&s));
            // No atoms above 1/(2n): the two tails add to 1 within rounding.
            if d * n as f64 > 0.5 {
                prop_assert!((c + s - 1.0).abs() < 1e-13, "n={} d={}: {} {}", n, d, c, s);
            }
        }

        #[test]
        fn ks_monotone(n in small_n(), d in 0.0f64..0.999, h in 1e-6f64..1e-3) {
            let d2 = (d + h).min(1.0);
            prop_assert!(ks::cdf(n, d2).unwrap() >= ks::cdf(n, d).unwrap() * (1.0 - 1e-13));
            prop_assert!(ks::ln_sf(n, d2).unwrap() <= ks::ln_sf(n, d).unwrap() + 1e-13);
        }

        #[test]
        fn smirnov_tails(n in small_n(), d in 0.0f64..=1.0) {
            let c = smirnov::cdf(n, d).unwrap();
            let s = smirnov::sf(n, d).unwrap();
            prop_assert!((0.0..=1.0).contains(&c) && (0.0..=1.0).contains(&s));
            if d > 0.0 {
                prop_assert!((c + s - 1.0).abs() < 1e-13);
            }
            let a = smirnov::asymptotic_sf(n, d).unwrap();
            prop_assert!((0.0..=1.0).contains(&a));
            // Not only a probability: close to the exact tail (documented: a few parts in
            // 10^3 at n = 100), here within 5e-3 absolute from n = 60 on (was: range only).
            if n >= 60 {
                prop_assert!((a - s).abs() < 5e-3, "n={} d={}: {} vs {}", n, d, a, s);
            }
        }

        #[test]
        fn kolmogorov_total(x in prop_oneof![0.0f64..3.0, 3.0f64..1e6, Just(0.0), Just(1e6)]) {
            let c = kolmogorov::cdf(x);
            let s = kolmogorov::sf(x);
            prop_assert!((0.0..=1.0).contains(&c) && (0.0..=1.0).contains(&s));
            prop_assert!((c + s - 1.0).abs() <= 2.0 * f64::EPSILON);
            prop_assert!(!kolmogorov::ln_sf(x).is_nan() && !kolmogorov::ln_cdf(x).is_nan());
            prop_assert!(kolmogorov::cdf(x * 1.001 + 1e-9) >= c);
        }

        #[test]
        fn invalid_parameters_error(n in 0u64..5, d in prop_oneof![
            -1e300f64..-1e-300, 1.0000001f64..1e300, Just(f64::NAN), Just(f64::INFINITY)]) {
            prop_assert!(ks::cdf(n.max(1), d).is_err());
            prop_assert!(ks::pvalue(n.max(1), d).is_err());
            prop_assert!(smirnov::sf(n.max(1), d).is_err());
            prop_assert!(ks::sf(0, 0.5).is_err());
            prop_assert!(smirnov::cdf(0, 0.5).is_err());
        }
    }
}

#[test]
fn unsorted_statistics_equal_the_sorted_ones() {
    // The one-pass cell statistic against sorting: uniform samples, clustered ones (many per
    // cell, D near 1), ties, and the end points 0 and 1. Tolerance 1e-15 absolute: the cell
    // index ⌊x·n⌋ can stretch a cell by a few ulp (see the doc of ks_statistics_unsorted).
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for n in [1usize, 2, 3, 10, 100, 1000, 4097] {
        for kind in 0..4 {
            let mut u: Vec<f64> = (0..n)
                .map(|i| match kind {
                    0 => next(),
                    1 => next() * 0.1,
                    2 => (next() * 8.0).floor() / 8.0,
                    _ => {
                        if i % 3 == 0 {
                            1.0
                        } else if i % 3 == 1 {
                            0.0
                        } else {
                            next()
                        }
                    }
                })
                .collect();
            let fast = ecdf::ks_statistics_unsorted(&u).unwrap();
            let slow = ecdf::ks_statistics(&mut u).unwrap();
            for (a, b) in [
                (fast.d, slow.d),
                (fast.d_plus, slow.d_plus),
                (fast.d_minus, slow.d_minus),
            ] {
                assert!((a - b).abs() <= 1e-15, "n = {n}, kind {kind}: {a} vs {b}");
            }
        }
    }
    assert!(ecdf::ks_statistics_unsorted(&[0.5, f64::NAN]).is_err());
    assert!(ecdf::ks_statistics_unsorted(&[]).is_err());
}

/// Largest third difference of ln(small tail) allowed across a regime switch. Four points
/// x_b + (k − 1.5)·h, h = 1e-6·x_b, straddle the boundary: the smooth part of the third
/// difference is ~L'''·h³ < 1e-16 here, rounding noise of four values each within ~1e-14 is
/// ≤ 8e-14, and a step J between the methods at the boundary (between the middle two
/// points) shows as 2J. So 2e-12 flags any step above the 1e-12 target (checked: a 2e-12
/// offset in the table's remainder fails it at 4.0e-12).
const SWITCH_TOL: f64 = 2e-12;

/// Every switch between methods of the two-sided KS dispatch is seamless at the 1e-12
/// level: the tabulated panels' edges, the table's change of fitted tail at the median,
/// the eigenpairs' x limit, the small-matrix cost limit and the upper-tail switch at
/// n·d² = 5, each at several n.
#[test]
fn ks_regime_switches_are_seamless() {
    let mut cases: Vec<(u64, f64)> = Vec::new();
    for n in [5_000u64, 20_000, 100_000] {
        for x in [0.3, 0.5, kolmogorov::MEDIAN, 1.4, 2.0, 5f64.sqrt()] {
            cases.push((n, x));
        }
    }
    // Below the table's n: the eigenpairs' limit x = 0.8 and the upper switch.
    cases.extend([(500, 0.8), (500, 5f64.sqrt()), (1000, 0.8)]);
    // The small matrix against the eigenpairs: m = 2⌈n·d⌉ − 1 crosses 21 at n·d = 11.
    cases.push((300, 11.0 / 300f64.sqrt()));
    let mut worst = 0.0f64;
    for (n, xb) in cases {
        let h = 1e-6 * xb;
        let l: Vec<f64> = (0..4)
            .map(|k| {
                let x = xb + (k as f64 - 1.5) * h;
                let d = x / (n as f64).sqrt();
                // One tail for all four points (the smaller one at the boundary; at the
                // median both are ~½).
                if xb <= kolmogorov::MEDIAN {
                    ks::ln_cdf(n, d).unwrap()
                } else {
                    ks::ln_sf(n, d).unwrap()
                }
            })
            .collect();
        let d3 = (l[3] - 3.0 * l[2] + 3.0 * l[1] - l[0]).abs();
        worst = worst.max(d3);
        assert!(
            d3 <= SWITCH_TOL,
            "n={n} x={xb}: third difference {d3:.2e}, {l:?}"
        );
    }
    println!("KS regime switches: worst third difference {worst:.2e}");
}

/// Every reference value ≥ 1e-300 of both KS files as a *value* (`cdf`, `sf`), within
/// 1e-13 relative: tails far below 1 are returned directly, not as exp of their logs
/// (which carried |ln p|·ε, up to 1.1e-13 at ln p = −518). The decimals parse to the
/// nearest double, so the comparison adds no error of its own.
#[test]
fn reference_values_as_values_are_within_1e_13() {
    let mut errs: Vec<(f64, String)> = Vec::new();
    for (file, two_sided) in [("ks_two_sided.csv", true), ("ks_one_sided.csv", false)] {
        for r in rows(file) {
            let n: u64 = r[0].parse().unwrap();
            let d: f64 = r[1].parse().unwrap();
            // Columns: two-sided n,d,cdf,sf; one-sided n,d,sf,cdf.
            let (a, b) = if two_sided {
                (ks::cdf(n, d).unwrap(), ks::sf(n, d).unwrap())
            } else {
                (smirnov::sf(n, d).unwrap(), smirnov::cdf(n, d).unwrap())
            };
            for (ours, refv, col) in [(a, &r[2], 2), (b, &r[3], 3)] {
                let want: f64 = refv.parse().unwrap();
                if want < 1e-300 {
                    continue;
                }
                let e = ((ours - want) / want).abs();
                errs.push((
                    e,
                    format!("{file} n={n} d={d} column {col}: {ours:e}, want {refv}"),
                ));
            }
        }
    }
    errs.sort_by(|a, b| b.0.total_cmp(&a.0));
    println!(
        "KS values: worst relative error {:.2e} ({})",
        errs[0].0, errs[0].1
    );
    let bad: Vec<String> = errs
        .iter()
        .filter(|e| e.0.is_nan() || e.0 > 1e-13)
        .map(|e| format!("{:.2e} {}", e.0, e.1))
        .collect();
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
