//! Chi-square, incomplete gamma, Poisson and binomial tails against independent references.
#![allow(clippy::excessive_precision)] // reference values keep all their printed digits

use crate::common::reference;
use crate::reference_values::ln_dec;
use rngharness::stats::{chi2, discrete};

/// Relative tolerance for every value ≥ 1e-300 (and for every logarithm relative to itself).
///
/// Justification: the acceptance bound of the issue is 1e-12. What we achieve is set by the
/// exponent: a tail near 1e-300 is `exp(−690…)`, and any double-precision evaluation of an
/// exponent of size 690 carries ≥ ½ ulp(690) ≈ 5.7e-14 of absolute, hence relative, error;
/// our exponent takes 2–4 such roundings, and the worst row measured is 2.0e-13 (df = 10^5,
/// sf = 1e-300). So 1e-12 leaves a factor 5 of headroom while still failing any real defect
/// (statrs misses it by a factor 100 at df = 10^6).
const TOL: f64 = 1e-12;
/// Below the double range only the logarithm is compared, relative to itself: the error of
/// ln sf is a few ulp of the exponent, ≤ 1e-15 relative measured (−153433.89 at df = 10^6).
const TOL_LOG: f64 = 1e-14;

/// One row of `chi2_sf.csv`; `ln_cdf` is taken from the printed decimal exponent so that it
/// is finite below the double range too.
struct Row {
    df: f64,
    x: f64,
    sf: f64,
    logsf: f64,
    cdf: f64,
    ln_cdf: f64,
}

fn rows() -> Vec<Row> {
    let text = std::fs::read_to_string(reference("chi2_sf.csv")).expect("chi2_sf.csv");
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let v: Vec<f64> = f.iter().map(|s| s.parse().unwrap()).collect();
            Row {
                df: v[0],
                x: v[1],
                sf: v[2],
                logsf: v[3],
                cdf: v[4],
                ln_cdf: ln_dec(f[4]),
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

#[test]
fn every_reference_row() {
    let rows = rows();
    assert_eq!(rows.len(), 221);
    let mut worst = [0.0f64; 4];
    for r in &rows {
        let sf = chi2::sf(r.df, r.x).unwrap();
        let cdf = chi2::cdf(r.df, r.x).unwrap();
        let lsf = chi2::ln_sf(r.df, r.x).unwrap();
        let lcdf = chi2::ln_cdf(r.df, r.x).unwrap();
        let at = format!("df = {}, x = {}", r.df, r.x);
        if r.sf >= 1e-300 {
            let e = rel(sf, r.sf);
            assert!(e <= TOL, "sf {at}: {sf:e} vs {:e} ({e:e})", r.sf);
            worst[0] = worst[0].max(e);
        }
        if r.cdf >= 1e-300 {
            let e = rel(cdf, r.cdf);
            assert!(e <= TOL, "cdf {at}: {cdf:e} vs {:e} ({e:e})", r.cdf);
            worst[1] = worst[1].max(e);
        }
        // ln sf relative to itself: where sf ≈ 1 this is the relative error of the cdf.
        let tol = if r.logsf.abs() < 1e-290 {
            TOL_LOG.max(TOL)
        } else {
            TOL
        };
        let e = rel(lsf, r.logsf);
        assert!(e <= tol, "ln sf {at}: {lsf:e} vs {:e} ({e:e})", r.logsf);
        worst[2] = worst[2].max(e);
        if r.cdf < 1e-300 {
            let e = rel(lcdf, r.ln_cdf);
            assert!(
                e <= TOL_LOG,
                "ln cdf {at}: {lcdf:e} vs {:e} ({e:e})",
                r.ln_cdf
            );
            worst[3] = worst[3].max(e);
        }
        let p = chi2::pvalue(r.df, r.x).unwrap();
        assert_eq!(p.ln_p(), lsf);
        assert_eq!(p.ln_one_minus_p(), lcdf);
    }
    println!(
        "worst relative errors: sf {:e}, cdf {:e}, ln sf {:e}, ln cdf (< 1e-300) {:e}",
        worst[0], worst[1], worst[2], worst[3]
    );
}

/// Points outside the shared file (tiny and non-integer df, df up to 10^9), from
/// `fixtures/scripts/chi2_extra_reference.py` (power series in 150-digit decimal arithmetic; columns
/// df, x, sf, cdf, each df and x the double nearest the decimal).
const EXTRA: &[(f64, f64, f64, f64)] = &[
    (
        1e-6,
        1e-3,
        3.5120874041720863052720857e-6,
        9.9999648791259582791369473e-1,
    ),
    (
        1e-6,
        1.0,
        2.7988687073298859715164603e-7,
        9.9999972011312926701140285e-1,
    ),
    (
        1e-6,
        10.0,
        5.7414846652445034110761093e-10,
        9.9999999942585153347554966e-1,
    ),
    (
        0.3,
        0.01,
        5.1620446569814684010609728e-1,
        4.8379553430185315989390272e-1,
    ),
    (
        0.3,
        2.0,
        3.7763688610867346864046198e-2,
        9.6223631138913265313595380e-1,
    ),
    (
        0.3,
        40.0,
        2.4953418726347904964954429e-11,
        9.9999999997504658127365210e-1,
    ),
    (
        2.5,
        0.7,
        8.0346526363312007229989593e-1,
        1.9653473636687992770010407e-1,
    ),
    (
        2.5,
        30.0,
        6.7474918520058690904769677e-7,
        9.9999932525081479941309095e-1,
    ),
    (
        7.5,
        7.2,
        4.6210313696544259708548258e-1,
        5.3789686303455740291451742e-1,
    ),
    (
        49.0,
        48.0,
        5.1363622802620780701072081e-1,
        4.8636377197379219298927919e-1,
    ),
    (
        51.0,
        50.3,
        5.0138971945496002619254788e-1,
        4.9861028054503997380745212e-1,
    ),
    (
        55.0,
        90.0,
        2.0270161275640925913422516e-3,
        9.9797298387243590740865775e-1,
    ),
    (
        60.0,
        30.0,
        9.9958155033167231302981415e-1,
        4.1844966832768697018584826e-4,
    ),
    (
        1e7,
        1e7,
        4.9994052919606216232137949e-1,
        5.0005947080393783767862051e-1,
    ),
    (
        1e7,
        1.003e7,
        1.0303501300675823536374148e-11,
        9.9999999998969649869932418e-1,
    ),
    (
        1e9,
        1e9,
        4.9999405291961275801761420e-1,
        5.0000594708038724198238580e-1,
    ),
    (
        1e9,
        999900000.0,
        9.8732829333373949492171254e-1,
        1.2671706666260505078287455e-2,
    ),
    (
        1e9,
        1000100000.0,
        1.2675611994935556605488053e-2,
        9.8732438800506444339451195e-1,
    ),
    (
        1e9,
        1000300000.0,
        9.8960841157289777449855518e-12,
        9.9999999999010391588427102e-1,
    ),
    (
        1e9,
        999700000.0,
        9.9999999999019246040340201e-1,
        9.8075395965979874970511940e-12,
    ),
];

#[test]
fn extra_points() {
    for &(df, x, want_sf, want_cdf) in EXTRA {
        let sf = chi2::sf(df, x).unwrap();
        let cdf = chi2::cdf(df, x).unwrap();
        println!("{df} {x} {:e} {:e}", rel(sf, want_sf), rel(cdf, want_cdf));
        assert!(
            rel(sf, want_sf) <= TOL,
            "sf df = {df}, x = {x}: {sf:e} vs {want_sf:e}"
        );
        assert!(
            rel(cdf, want_cdf) <= TOL,
            "cdf df = {df}, x = {x}: {cdf:e} vs {want_cdf:e}"
        );
    }
}

/// Exact binomial tails: `fixtures/scripts/discrete_exact.py` (exact rational sums with p the binary
/// value of the double). Columns n, p, k, P(K ≥ k), P(K ≤ k).
const BINOMIAL_EXACT: &[(u64, f64, u64, f64, f64)] = &[
    (
        10,
        0.3,
        0,
        1.0000000000000000000000000e+0,
        2.8247524900000004480150362e-2,
    ),
    (
        10,
        0.3,
        3,
        6.1721721359999997037614863e-1,
        6.4961071840000002962385137e-1,
    ),
    (
        10,
        0.3,
        9,
        1.4368589999999995410970843e-4,
        9.9999409510000000000218525e-1,
    ),
    (
        20,
        0.5,
        15,
        2.0694732666015625000000000e-2,
        9.9409103393554687500000000e-1,
    ),
    (
        50,
        0.1,
        20,
        2.3685993581841883402145622e-8,
        9.9999999629262537435779282e-1,
    ),
    (
        100,
        0.25,
        25,
        5.3832886791858856825965231e-1,
        5.5347082384824821985278906e-1,
    ),
    (
        100,
        0.25,
        5,
        9.9999998236570956032413981e-1,
        1.1700149154089136472332254e-7,
    ),
    (
        200,
        0.01,
        12,
        1.0788252295397801526058552e-6,
        9.9999984437059481519254116e-1,
    ),
    (
        1000,
        0.5,
        600,
        1.3642320780330092128043904e-10,
        9.9999999990991587293719642e-1,
    ),
    (
        1000,
        0.5,
        100,
        1.0000000000000000000000000e+0,
        6.7017177900062963406833166e-162,
    ),
];

/// Poisson tails: `fixtures/scripts/discrete_exact.py` (exact rational partial sums times e^{−λ} at
/// 80 digits, each tail summed directly). Columns λ, k, P(K ≥ k), P(K ≤ k).
const POISSON_EXACT: &[(f64, u64, f64, f64)] = &[
    (
        0.5,
        0,
        1.0000000000000000000000000e+0,
        6.0653065971263342360379953e-1,
    ),
    (
        0.5,
        3,
        1.4387677966970686643825756e-2,
        9.9824837744370917634792007e-1,
    ),
    (
        2.5,
        1,
        9.1791500137610120483047133e-1,
        2.8729749518364578309335036e-1,
    ),
    (
        2.5,
        7,
        1.4187311990913351979318227e-2,
        9.9575330451065549315433044e-1,
    ),
    (
        27.0,
        10,
        9.9994215234185275017397452e-1,
        1.6448850797136460357085953e-4,
    ),
    (
        27.0,
        27,
        5.2559698734916760199067623e-1,
        5.5094290198135402384926742e-1,
    ),
    (
        27.0,
        40,
        1.1339987237132511974548442e-2,
        9.9279957567050397332147406e-1,
    ),
    (
        27.0,
        100,
        3.7579773400291589556992614e-27,
        1.0000000000000000000000000e+0,
    ),
    (
        100.0,
        60,
        9.9999365849657263122924653e-1,
        1.0812218170244076841473903e-5,
    ),
    (
        0.1,
        30,
        3.4222643183804370592248867e-63,
        1.0000000000000000000000000e+0,
    ),
];

#[test]
fn binomial_against_exact_rationals() {
    let mut worst = 0.0f64;
    for &(n, p, k, up, lo) in BINOMIAL_EXACT {
        let (s, c) = (
            discrete::binomial_sf(n, p, k).unwrap(),
            discrete::binomial_cdf(n, p, k).unwrap(),
        );
        assert!(
            rel(s, up) <= TOL,
            "binomial sf n = {n}, p = {p}, k = {k}: {s:e} vs {up:e}"
        );
        assert!(
            rel(c, lo) <= TOL,
            "binomial cdf n = {n}, p = {p}, k = {k}: {c:e} vs {lo:e}"
        );
        worst = worst.max(rel(s, up)).max(rel(c, lo));
        let pv = discrete::binomial_pvalue(n, p, k).unwrap();
        assert!(rel(pv.p(), up) <= TOL && rel(pv.one_minus_p(), lo) <= TOL);
    }
    println!("binomial: worst relative error {worst:e}");
}

#[test]
fn poisson_against_exact_rationals() {
    let mut worst = 0.0f64;
    for &(lambda, k, up, lo) in POISSON_EXACT {
        let (s, c) = (
            discrete::poisson_sf(lambda, k).unwrap(),
            discrete::poisson_cdf(lambda, k).unwrap(),
        );
        worst = worst.max(rel(s, up)).max(rel(c, lo));
        assert!(
            rel(s, up) <= TOL,
            "poisson sf λ = {lambda}, k = {k}: {s:e} vs {up:e}"
        );
        assert!(
            rel(c, lo) <= TOL,
            "poisson cdf λ = {lambda}, k = {k}: {c:e} vs {lo:e}"
        );
    }
    println!("poisson: worst relative error {worst:e}");
    // Far tail, finite in logs: ln P(K ≥ 10^6) at λ = 27, from the same script (60 digits).
    let l = discrete::poisson_ln_sf(27.0, 1_000_000).unwrap();
    assert!(rel(l, -9.51970851862684021256e+6) <= TOL_LOG, "{l}");
}

#[test]
fn discrete_identities() {
    // Binomial(n, p) with large n and small p against Poisson is not an identity; these are:
    // P(K ≥ k) + P(K ≤ k − 1) = 1, and Poisson P(K ≤ k) = chi2 sf(2(k+1), 2λ).
    for &(lambda, k) in &[(3.0, 5u64), (27.0, 40), (500.0, 450), (1e6, 1_001_000)] {
        let c = discrete::poisson_cdf(lambda, k).unwrap();
        let x = chi2::sf(2.0 * (k as f64 + 1.0), 2.0 * lambda).unwrap();
        assert!(rel(c, x) <= TOL);
        let s = discrete::poisson_sf(lambda, k + 1).unwrap();
        assert!((s + c - 1.0).abs() <= 4e-16);
    }
    for &(n, p, k) in &[
        (30u64, 0.2, 7u64),
        (5000, 0.37, 1900),
        (1_000_000, 1e-3, 1100),
    ] {
        let s = discrete::binomial_sf(n, p, k + 1).unwrap();
        let c = discrete::binomial_cdf(n, p, k).unwrap();
        assert!((s + c - 1.0).abs() <= 1e-15, "n = {n}: {s} + {c}");
    }
    // Symmetry: K ~ Bin(n, p) ⇔ n − K ~ Bin(n, 1 − p); p = 0.25 and 0.75 are exact.
    for k in [0u64, 10, 25, 40, 100] {
        let a = discrete::binomial_sf(100, 0.25, k).unwrap();
        let b = discrete::binomial_cdf(100, 0.75, 100 - k).unwrap();
        assert!(rel(a, b) <= TOL, "k = {k}: {a:e} vs {b:e}");
    }
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    /// df log-uniform over [1e-6, 1e9] plus the edges.
    fn df() -> impl Strategy<Value = f64> {
        prop_oneof![
            (-6.0f64..9.0).prop_map(|e| 10f64.powf(e)),
            Just(1.0),
            Just(1e9),
        ]
    }

    /// x: 0, 1e-300, 1e12, log-uniform, or near the df (where the regimes meet).
    fn x_for(df: f64) -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(0.0),
            Just(1e-300),
            Just(1e12),
            (-300.0f64..12.0).prop_map(|e| 10f64.powf(e)),
            (-6.0f64..6.0).prop_map(move |z| (df + z * (2.0 * df).sqrt()).max(0.0)),
        ]
    }

    fn in_unit(v: f64) -> bool {
        (0.0..=1.0).contains(&v)
    }

    proptest! {
        // Fixed seed (reproducible); 2000 cases run in well under a second. Checked once with
        // 20000 cases and random seeds.
        #![proptest_config(ProptestConfig {
            cases: 2000,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_c415),
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

        #[test]
        fn chi2_tails_are_probabilities_that_sum_to_one(
            (df, x) in df().prop_flat_map(|d| (Just(d), x_for(d)))
        ) {
            let s = chi2::sf(df, x).unwrap();
            let c = chi2::cdf(df, x).unwrap();
            prop_assert!(in_unit(s) && in_unit(c), "df = {df}, x = {x}: {s} {c}");
            // Each tail is computed directly or as the complement of the other through
            // logarithms: a few ulp of 1.
            prop_assert!((s + c - 1.0).abs() <= 1e-15, "df = {df}, x = {x}: {s} + {c}");
            let (ls, lc) = (chi2::ln_sf(df, x).unwrap(), chi2::ln_cdf(df, x).unwrap());
            prop_assert!(ls <= 0.0 && lc <= 0.0 && !ls.is_nan() && !lc.is_nan());
            if x > 0.0 && x.is_finite() {
                prop_assert!(lc > f64::NEG_INFINITY, "ln cdf must stay finite: df = {df}, x = {x}");
                prop_assert!(ls > f64::NEG_INFINITY, "ln sf must stay finite: df = {df}, x = {x}");
            }
        }

        #[test]
        fn chi2_cdf_is_monotone_in_x(
            (df, x1, x2) in df().prop_flat_map(|d| (Just(d), x_for(d), x_for(d)))
        ) {
            let (lo, hi) = if x1 <= x2 { (x1, x2) } else { (x2, x1) };
            let (l1, l2) = (chi2::ln_cdf(df, lo).unwrap(), chi2::ln_cdf(df, hi).unwrap());
            let (s1, s2) = (chi2::ln_sf(df, lo).unwrap(), chi2::ln_sf(df, hi).unwrap());
            // Slack: the rounding of the logs (1e-13 relative covers the regime switches).
            let ok = |a: f64, b: f64| a <= b || a - b <= 1e-13 * b.abs();
            prop_assert!(ok(l1, l2), "ln cdf df = {df}: {lo} {l1} > {hi} {l2}");
            prop_assert!(ok(s2, s1), "ln sf df = {df}: {lo} {s1} < {hi} {s2}");
        }

        #[test]
        fn chi2_invalid_parameters_are_errors(df in -10.0f64..=0.0, x in -1e6f64..-1e-300) {
            prop_assert!(chi2::sf(df, 1.0).is_err());
            prop_assert!(chi2::pvalue(1.0, x).is_err());
            prop_assert!(chi2::ln_cdf(f64::NAN, 1.0).is_err() && chi2::cdf(1.0, f64::NAN).is_err());
        }

        #[test]
        fn poisson_tails_are_consistent(lambda in prop_oneof![0.0f64..50.0, 1.0f64..1e6], k in 0u64..2_000_000) {
            let k = if lambda > 100.0 { k } else { k % 200 };
            let s = discrete::poisson_sf(lambda, k + 1).unwrap();
            let c = discrete::poisson_cdf(lambda, k).unwrap();
            prop_assert!(in_unit(s) && in_unit(c));
            prop_assert!((s + c - 1.0).abs() <= 1e-15, "λ = {lambda}, k = {k}: {s} + {c}");
            let pv = discrete::poisson_pvalue(lambda, k).unwrap();
            // Both one-sided p-values include the atom: they add up to at least 1.
            prop_assert!(pv.p() + pv.one_minus_p() >= 1.0 - 1e-15);
        }

        #[test]
        fn binomial_tails_are_consistent(n in 1u64..100_000, p in 0.0f64..=1.0, f in 0.0f64..=1.0) {
            let k = (f * n as f64) as u64;
            let s = discrete::binomial_sf(n, p, k + 1).unwrap();
            let c = discrete::binomial_cdf(n, p, k).unwrap();
            prop_assert!(in_unit(s) && in_unit(c));
            prop_assert!((s + c - 1.0).abs() <= 1e-14, "n = {n}, p = {p}, k = {k}: {s} + {c}");
        }
    }
}

#[test]
fn sidak_keeps_far_tails_finite() {
    use rngharness::stats::PValue;
    use rngharness::stats::pvalue::sidak;
    // 1 − (1 − p)^m ≈ m·p for tiny p: ln p = −2000 (p = e^−2000, below the double range),
    // m = 10 gives ln 10 − 2000 exactly to rounding.
    let p = PValue::from_ln_p(-2000.0);
    let s = sidak(&p, 10);
    assert!(
        (s.ln_p() - (10f64.ln() - 2000.0)).abs() < 1e-9,
        "{}",
        s.ln_p()
    );
    // Just above the switch the general formula agrees with the asymptote to O(m·p).
    let p = PValue::from_ln_p(-690.0);
    let s = sidak(&p, 1000);
    assert!(
        (s.ln_p() - (1000f64.ln() - 690.0)).abs() < 1e-9,
        "{}",
        s.ln_p()
    );
    // And in the body: p = 0.01, m = 5: 1 − 0.99^5 = 0.0490099501.
    let s = sidak(&PValue::from_p(0.01), 5);
    assert!((s.p() - 0.049_009_950_1).abs() < 1e-12, "{}", s.p());
}
