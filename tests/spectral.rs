//! The exact spectral test (`theory::spectral`): published values, brute force on small
//! moduli, an independent 2-D reduction on large moduli, invariants and bad input.
//!
//! Heavy sweep (all (a, m) with m < 2000, t ≤ 4, plane counts for m < 400; ~7 minutes):
//! `cargo test --release --test tests spectral::brute_force_full_sweep -- --ignored`

use proptest::prelude::*;
use rngharness::theory::spectral::{
    MAX_DIM, hermite_gamma, hyperplane_count, knuth_mu, knuth_nu_ok, marsaglia_bound,
    reduced_dual_basis, shortest_dual_vectors, spectral_test, stride_multiplier,
};

/// Relative tolerance for the `f64` figures of merit recomputed here by a different route
/// (direct powers instead of logarithms): both are within a few ulps of the true value, so
/// 1e-12 leaves a wide margin while catching any formula slip.
const FIG_TOL: f64 = 1e-12;

const MINSTD_M: u128 = (1 << 31) - 1;
const RANDU_M: u128 = 1 << 31;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= FIG_TOL * a.abs().max(b.abs())
}

/// Σ h_i a^(i−1) mod m.
fn residue(h: &[i128], a: u128, m: u128) -> u128 {
    let mut s = 0u128;
    let mut p = 1 % m;
    for &x in h {
        s = (s + (x.rem_euclid(m as i128) as u128) * p % m) % m;
        p = p * (a % m) % m;
    }
    s
}

#[test]
fn minstd_matches_knuth_table_1() {
    // Knuth, TAOCP vol. 2, 3rd ed., §3.3.4, Table 1, row a = 16807, m = 2^31 − 1:
    // ν_t² for t = 2..6, and μ_t printed to two decimals.
    let r = spectral_test(MINSTD_M, 16807, 1, 6).unwrap();
    let nu2: Vec<u128> = r.dims.iter().map(|d| d.nu2).collect();
    assert_eq!(nu2, vec![282475250, 408197, 21682, 4439, 895]);
    let mu_printed = [0.41, 0.51, 1.08, 3.22, 1.73];
    for (d, &p) in r.dims.iter().zip(&mu_printed) {
        assert!((d.mu - p).abs() <= 0.005, "t = {}: μ = {}", d.t, d.mu);
    }
    // t = 2: the obvious vector (a, −1) is the shortest one: 16807² + 1 = 282475250.
    assert_eq!(r.dims[0].shortest, vec![16807, -1]);
    assert_eq!(r.multiplier, 16807);
}

#[test]
fn randu_has_15_planes_in_3d() {
    // Knuth §3.3.4 (and Marsaglia 1968): RANDU's triples satisfy 9x − 6y + z ≡ 0 (mod 2^31),
    // ν_3² = 9² + 6² + 1 = 118, and they lie on 15 planes.
    let r = spectral_test(RANDU_M, 65539, 1, 3).unwrap();
    let d3 = &r.dims[1];
    assert_eq!(d3.t, 3);
    assert!(!d3.hyperplanes_exact); // m = 2^31: planes meeting the cube, see below
    assert_eq!(d3.nu2, 118);
    assert_eq!(d3.shortest, vec![9, -6, 1]);
    assert_eq!(d3.hyperplanes, 15);
    assert!(close(d3.spacing, 1.0 / 118f64.sqrt()));
}

#[test]
fn randu_planes_by_brute_force() {
    // The count 15 is an upper bound (planes meeting the cube); the first 2^20 triples of
    // RANDU from seed 1 already occupy 15 distinct planes 9u1 − 6u2 + u3 = j, so it is exact.
    let m = RANDU_M;
    let mut x = 1u128;
    let next = |x: u128| x * 65539 % m;
    let mut js = std::collections::BTreeSet::new();
    for _ in 0..(1 << 20) {
        let (y, z) = (next(x), next(next(x)));
        let v = 9 * x as i128 - 6 * y as i128 + z as i128;
        assert_eq!(v.rem_euclid(m as i128), 0);
        js.insert(v / m as i128);
        x = y;
    }
    assert_eq!(js.len(), 15);
    assert_eq!((*js.first().unwrap(), *js.last().unwrap()), (-5, 9));
}

/// ν_t² by direct search: all (h_2..h_t) in a box [−B, B]^(t−1), h_1 the residue that the
/// congruence forces (the two representatives nearest zero), B grown until the best squared
/// length is ≤ B², at which point every shorter vector would lie inside the box.
fn brute_force_nu2(m: u128, a: u128, t: usize) -> u128 {
    let m_i = m as i128;
    let pows: Vec<i128> = (0..t)
        .scan(1 % m, |p, _| {
            let v = *p;
            *p = *p * a % m;
            Some(v as i128)
        })
        .collect();
    let mut b: i128 = 1;
    loop {
        let mut best = u128::MAX;
        let mut tail = vec![-b; t - 1];
        loop {
            let s: i128 = tail
                .iter()
                .zip(&pows[1..])
                .map(|(&h, &p)| h * p)
                .sum::<i128>()
                .rem_euclid(m_i);
            let h1 = (-s).rem_euclid(m_i);
            let tail2: u128 = tail.iter().map(|&h| (h * h) as u128).sum();
            for c in [h1, h1 - m_i] {
                if c.abs() <= b && (c != 0 || tail2 != 0) {
                    best = best.min((c * c) as u128 + tail2);
                }
            }
            // Next tail in the box (odometer).
            let mut i = 0;
            while i < t - 1 && tail[i] == b {
                tail[i] = -b;
                i += 1;
            }
            if i == t - 1 {
                break;
            }
            tail[i] += 1;
        }
        if best <= (b * b) as u128 {
            return best;
        }
        b += 1;
    }
}

/// Planes h·X/m = j actually occupied by the m points X = (x, ax, a²x, …) mod m.
fn brute_force_planes(m: u128, a: u128, h: &[i128]) -> usize {
    // i64 suffices: m < 2^16, |h_i| < 2^17, t ≤ 6.
    let (m, a) = (m as i64, a as i64);
    let mut js = std::collections::BTreeSet::new();
    for x in 0..m {
        let mut xi = x;
        let mut v: i64 = 0;
        for &hi in h {
            v += hi as i64 * xi;
            xi = xi * a % m;
        }
        assert_eq!(v.rem_euclid(m), 0);
        js.insert(v.div_euclid(m));
    }
    js.len()
}

fn check_against_brute_force(m: u128, a: u128, max_t: usize, planes: bool) {
    let r = spectral_test(m, a, 1, max_t).unwrap();
    for d in &r.dims {
        let (t, h) = (d.t, &d.shortest);
        assert_eq!(d.nu2, brute_force_nu2(m, a, t), "m = {m}, a = {a}, t = {t}");
        assert_eq!(residue(h, a, m), 0);
        assert_eq!(h.iter().map(|&v| (v * v) as u128).sum::<u128>(), d.nu2);
        if planes {
            let occupied = brute_force_planes(m, a, h);
            assert!(d.hyperplanes_exact);
            assert_eq!(
                d.hyperplanes as usize, occupied,
                "m = {m}, a = {a}, t = {t}"
            );
            // The planes meeting the cube cover all points: an upper bound, equal for t ≤ 3
            // throughout this range (see `hyperplane_count`).
            let cube = hyperplane_count(h) as usize;
            assert!(cube >= occupied, "m = {m}, a = {a}, t = {t}, h = {h:?}");
            if t <= 3 {
                assert_eq!(cube, occupied, "m = {m}, a = {a}, t = {t}, h = {h:?}");
            }
        }
    }
}

/// SplitMix64 (fixed seed) to sample (a, m) pairs reproducibly.
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E3779B97F4A7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
    z ^ (z >> 31)
}

#[test]
fn brute_force_all_small_moduli() {
    // Every (a, m) with m < 200 for t ≤ 4, hyperplane counts included: 19 900 generators.
    for m in 1..200u128 {
        for a in 0..m {
            check_against_brute_force(m, a, 4, true);
        }
    }
}

#[test]
fn brute_force_sampled_moduli_up_to_2000() {
    // 1500 pairs drawn with a fixed seed, m uniform in 200..2000, a uniform in 0..m, t ≤ 4;
    // plane counts for every tenth.
    let mut s = 20240601u64;
    for i in 0..1500 {
        let m = 200 + (splitmix(&mut s) % 1800) as u128;
        let a = (splitmix(&mut s) as u128) % m;
        check_against_brute_force(m, a, 4, i % 10 == 0);
    }
}

#[test]
#[ignore = "full sweep, ~2·10^6 generators; run in release (see the module docs)"]
fn brute_force_full_sweep() {
    for m in 1..2000u128 {
        for a in 0..m {
            check_against_brute_force(m, a, 4, m < 400);
        }
    }
}

#[test]
fn cube_count_can_exceed_the_occupied_planes() {
    // m = 41, a = 10, t = 5: h = (1, 1, 1, 1, 1) (brute force above), so Σu ∈ {0, …, 4} on
    // the cube, but the 41 points occupy only 3 of those 5 planes (counted over all seeds).
    let r = spectral_test(41, 10, 1, 5).unwrap();
    let d = &r.dims[3];
    assert_eq!(d.shortest, vec![1, 1, 1, 1, 1]);
    assert_eq!(hyperplane_count(&d.shortest), 5);
    assert_eq!(brute_force_planes(41, 10, &d.shortest), 3);
    assert_eq!((d.hyperplanes, d.hyperplanes_exact), (3, true));
}

#[test]
fn brute_force_higher_dimensions_small_moduli() {
    // t up to 6 on a few small moduli (the box search grows like (2B+1)^(t−1)).
    for (m, a) in [
        (97, 5),
        (128, 5),
        (101, 12),
        (251, 33),
        (256, 141),
        (331, 3),
    ] {
        check_against_brute_force(m, a, 6, true);
    }
}

/// The shortest vector of a 2-D lattice by Lagrange–Gauss reduction of (m, 0), (−a, 1):
/// an independent classical algorithm, exact in i128 for m < 2^62.
fn gauss_nu2(m: u128, a: u128) -> u128 {
    let n2 = |v: (i128, i128)| v.0 * v.0 + v.1 * v.1;
    let dot = |u: (i128, i128), v: (i128, i128)| u.0 * v.0 + u.1 * v.1;
    let mut u = (m as i128, 0i128);
    let mut v = (-(a as i128), 1i128);
    if n2(u) < n2(v) {
        std::mem::swap(&mut u, &mut v);
    }
    loop {
        // |v| ≤ |u|: reduce u by v.
        let q = (dot(u, v) as f64 / n2(v) as f64).round() as i128;
        // Correct the float rounding exactly: the best q minimises |u − q v|².
        let best = (q - 2..=q + 2)
            .min_by_key(|&q| n2((u.0 - q * v.0, u.1 - q * v.1)))
            .unwrap();
        u = (u.0 - best * v.0, u.1 - best * v.1);
        if n2(u) >= n2(v) {
            return n2(v) as u128;
        }
        std::mem::swap(&mut u, &mut v);
    }
}

proptest! {
    // No persistence file: a fixed seed alone decides the cases (a failure prints its input).
    #![proptest_config(ProptestConfig { cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(7), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn two_dimensions_agree_with_gauss_reduction(m in 2u128..(1 << 61), a_frac in 0.0f64..1.0) {
        let a = ((m as f64 * a_frac) as u128).min(m - 1);
        let r = shortest_dual_vectors(m, a, 2).unwrap();
        prop_assert_eq!(r[0].0, gauss_nu2(m, a));
    }

    #[test]
    fn invariants_for_64_bit_moduli(m_hi in 1u64..=(1 << 63), a_raw in any::<u64>(), t in 2usize..=8) {
        // The shortest vector is in the lattice, has length² ν², is no longer than any
        // reduced-basis vector, and Hermite's bound ν_t² ≤ γ_t m^(2/t) holds (S_t ≤ 1; the
        // γ_t are exact for t ≤ 8).
        let m = m_hi as u128 + (1 << 63); // 2^63 < m ≤ 2^64
        let a = a_raw as u128 % m;
        let r = spectral_test(m, a, 1, t).unwrap();
        let d = r.dims.last().unwrap();
        prop_assert_eq!(residue(&d.shortest, a, m), 0);
        prop_assert_eq!(d.shortest.iter().map(|&v| (v * v) as u128).sum::<u128>(), d.nu2);
        let basis = reduced_dual_basis(m, a, t).unwrap();
        for b in &basis {
            prop_assert_eq!(residue(b, a, m), 0);
            let n2: Option<u128> = b.iter().try_fold(0u128, |s, &v| {
                s.checked_add(v.unsigned_abs().checked_mul(v.unsigned_abs())?)
            });
            prop_assert!(n2.is_none_or(|n2| n2 >= d.nu2));
        }
        prop_assert!(d.s <= 1.0 + 1e-12, "S_t = {}", d.s);
        // Planes meeting the cube ≤ ‖h‖₁ ≤ √t·ν_t ≤ √(t·γ_t)·m^(1/t) (Cauchy–Schwarz, Hermite).
        let bound = (t as f64 * hermite_gamma(t).unwrap()).sqrt() * (m as f64).powf(1.0 / t as f64);
        prop_assert!(d.hyperplanes as f64 <= bound * (1.0 + 1e-12));
    }
}

#[test]
fn large_moduli_known_values() {
    // Independent cross-check: an exact-rational LLL + Fincke–Pohst enumeration in Python
    // (fixtures/scripts/spectral_exact.py: fractions.Fraction, no floating point decides
    // anything) gives these ν_t², t = 2..8.
    let cases: [(u128, u128, [u128; 7]); 2] = [
        (
            1 << 64,
            6364136223846793005,
            [
                8810664174654508192,
                6398304806574,
                4112636266,
                45662836,
                1846368,
                302470,
                53256,
            ],
        ),
        (
            (1 << 64) - 59,
            13891176665706064842,
            [
                16185841279293626813,
                5191014899981,
                3392991173,
                51789105,
                2551567,
                317886,
                74256,
            ],
        ),
    ];
    for (m, a, nu2) in cases {
        let r = spectral_test(m, a, 1, 8).unwrap();
        let got: Vec<u128> = r.dims.iter().map(|d| d.nu2).collect();
        assert_eq!(got, nu2.to_vec(), "m = {m}, a = {a}");
    }
}

#[test]
fn dimension_twelve_and_beyond() {
    // MINSTD up to t = 12 (t = 2..6 are Knuth's table; all eleven are printed by
    // fixtures/scripts/spectral_exact.py), and a
    // 64-bit modulus up to MAX_DIM to exercise the widest integers.
    let r = spectral_test(MINSTD_M, 16807, 1, 12).unwrap();
    let got: Vec<u128> = r.dims.iter().map(|d| d.nu2).collect();
    assert_eq!(
        got,
        vec![
            282475250, 408197, 21682, 4439, 895, 274, 160, 79, 64, 49, 26
        ]
    );
    let r = spectral_test(1 << 64, 6364136223846793005, 1, MAX_DIM).unwrap();
    assert_eq!(r.dims.len(), MAX_DIM - 1);
    for d in &r.dims {
        assert_eq!(residue(&d.shortest, 6364136223846793005, 1 << 64), 0);
    }
}

#[test]
fn figures_of_merit_follow_their_definitions() {
    let m = MINSTD_M;
    let r = spectral_test(m, 48271, 1, 10).unwrap();
    let mut min_s = f64::INFINITY;
    for d in &r.dims {
        let t = d.t as i32;
        let nu = (d.nu2 as f64).sqrt();
        assert!(close(d.nu, nu));
        assert!(close(d.spacing, 1.0 / nu));
        // Γ(t/2 + 1) by the recurrence from Γ(1) = 1 or Γ(1/2) = √π.
        let mut gamma = if t % 2 == 0 {
            1.0
        } else {
            std::f64::consts::PI.sqrt()
        };
        let mut x = if t % 2 == 0 { 1.0 } else { 0.5 };
        while x < t as f64 / 2.0 + 1.0 - 1e-9 {
            gamma *= x;
            x += 1.0;
        }
        let mu = std::f64::consts::PI.powf(t as f64 / 2.0) * nu.powi(t) / (gamma * m as f64);
        assert!(close(d.mu, mu), "t = {t}: {} vs {mu}", d.mu);
        let s = nu / (hermite_gamma(d.t).unwrap().sqrt() * (m as f64).powf(1.0 / t as f64));
        assert!(close(d.s, s));
        let fact: f64 = (1..=t).map(|k| k as f64).product();
        assert!(close(
            d.marsaglia_bound,
            (fact * m as f64).powf(1.0 / t as f64)
        ));
        assert_eq!(d.hyperplanes, hyperplane_count(&d.shortest));
        assert!(!d.hyperplanes_exact);
        assert!(close(knuth_mu(d.t, d.nu2, m), d.mu));
        min_s = min_s.min(d.s);
    }
    assert_eq!(r.min_s, min_s);
}

#[test]
fn hermite_constants() {
    // Exact values for t ≤ 8 (γ_t^t = 4/3, 2, 4, 8, 64/3, 64, 256), Conway–Sloane best known
    // lattices for 9..12 (512, 4096/3, 4^11/972, 4^12/729), Leech lattice γ_24 = 4.
    let pow = [
        (2, 4.0 / 3.0),
        (3, 2.0),
        (4, 4.0),
        (5, 8.0),
        (6, 64.0 / 3.0),
        (7, 64.0),
        (8, 256.0),
        (9, 512.0),
        (10, 4096.0 / 3.0),
        (11, 4f64.powi(11) / 972.0),
        (12, 4f64.powi(12) / 729.0),
    ];
    for (t, p) in pow {
        assert!(
            close(hermite_gamma(t).unwrap().powi(t as i32), p),
            "t = {t}"
        );
    }
    assert!(close(hermite_gamma(24).unwrap(), 4.0));
    assert_eq!(hermite_gamma(0), None);
    assert_eq!(hermite_gamma(25), None);
}

#[test]
fn knuth_threshold() {
    // ν_t ≥ 2^(30/t) for 2 ≤ t ≤ 6 (Knuth §3.3.4), i.e. ν_t² ≥ 2^30, 2^20, 2^15, 2^12, 2^10.
    assert_eq!(knuth_nu_ok(2, 1 << 30), Some(true));
    assert_eq!(knuth_nu_ok(2, (1 << 30) - 1), Some(false));
    assert_eq!(knuth_nu_ok(3, 1 << 20), Some(true));
    assert_eq!(knuth_nu_ok(6, 1023), Some(false));
    assert_eq!(knuth_nu_ok(6, 1024), Some(true));
    assert_eq!(knuth_nu_ok(1, 1 << 60), None);
    assert_eq!(knuth_nu_ok(7, 1 << 60), None);
    // RANDU fails at t = 3 (118 < 2^20); the report carries the same verdicts.
    let r = spectral_test(RANDU_M, 65539, 1, 8).unwrap();
    let ok: Vec<Option<bool>> = r.dims.iter().map(|d| d.knuth_ok).collect();
    assert_eq!(ok[1], Some(false));
    assert_eq!(ok[5], None);
    assert!((marsaglia_bound(3, RANDU_M) - (6.0 * 2f64.powi(31)).cbrt()).abs() < 1e-9);
}

#[test]
fn stride_is_the_lattice_of_the_power() {
    // Tuples of every L-th output form the lattice of a^L mod m.
    for (m, a, l) in [
        (MINSTD_M, 16807u128, 2u64),
        (1 << 64, 6364136223846793005, 3),
        (1 << 64, 6364136223846793005, 1 << 40),
        (RANDU_M, 65539, 7),
    ] {
        let r = spectral_test(m, a, l, 6).unwrap();
        let p = stride_multiplier(m, a, l).unwrap();
        assert_eq!(r.multiplier, p);
        let direct = spectral_test(m, p, 1, 6).unwrap();
        assert_eq!(r.dims, direct.dims);
        assert_eq!(r.stride, l);
    }
    // RANDU, stride 2: a = 2^16 + 3, so a² = 2^32 + 6·2^16 + 9 ≡ 6a − 9 (mod 2^31).
    assert_eq!(stride_multiplier(RANDU_M, 65539, 2).unwrap(), 6 * 65539 - 9);
}

#[test]
fn degenerate_multipliers_do_not_panic() {
    // a = 0: h_1 ≡ 0, so (0, …, 0, 1) is shortest; a = 1: (0, …, 1, −1) with ν² = 2;
    // m = 1: every h, ν² = 1; a^L ≡ 0 (mod 2^64) for even a and L ≥ 64.
    let r = spectral_test(1 << 64, 0, 1, 5).unwrap();
    assert!(r.dims.iter().all(|d| d.nu2 == 1));
    let r = spectral_test(1 << 64, 1, 1, 5).unwrap();
    assert!(r.dims.iter().all(|d| d.nu2 == 2));
    assert_eq!(r.dims[3].shortest, vec![0, 0, 0, 1, -1]);
    let r = spectral_test(1, 0, 1, 4).unwrap();
    assert!(r.dims.iter().all(|d| d.nu2 == 1));
    let r = spectral_test(1 << 64, 6, 64, 4).unwrap();
    assert_eq!(r.multiplier, 0);
    let r = spectral_test(1 << 64, (1 << 64) - 1, 1, 4).unwrap();
    assert!(r.dims.iter().all(|d| d.nu2 == 2)); // a = −1: (1, 1, 0, …)
}

#[test]
fn bad_input_is_an_error() {
    let cases = [
        spectral_test(0, 0, 1, 4),
        spectral_test((1 << 64) + 1, 5, 1, 4),
        spectral_test(100, 100, 1, 4),
        spectral_test(100, 3, 0, 4),
        spectral_test(100, 3, 1, 1),
        spectral_test(100, 3, 1, MAX_DIM + 1),
    ];
    let expect = ["m", "m", "a", "stride", "max_t", "max_t"];
    for (r, what) in cases.into_iter().zip(expect) {
        let e = r.unwrap_err().to_string();
        assert!(e.starts_with(&format!("spectral: {what}")), "{e}");
    }
}

#[test]
fn report_serialises_big_integers_as_numbers() {
    // serde_json writes u128 as plain JSON numbers (serde_json::Value could not hold 2^64
    // without its arbitrary-precision feature, so write text).
    let r = spectral_test(1 << 64, 6364136223846793005, 1, 2).unwrap();
    let j = serde_json::to_string(&r).unwrap();
    assert!(j.contains("\"m\":18446744073709551616,"), "{j}");
    assert!(j.contains("\"nu2\":8810664174654508192,"), "{j}");
    assert!(j.contains("\"shortest\":[1381628436,2627121436]"), "{j}");
}
