//! The structure checks: collision, birthday spacings, binary matrix rank, linear complexity.
//!
//! Every run uses a fixed seed. Verdict bands are the defaults (suspect below 1e-3 on either
//! tail, fail below 1e-10). For a good generator, an assertion "does not fail" has a
//! false-alarm rate of at most 2e-10 per check (both tails, conservative discrete p-values);
//! an assertion "passes" (neither suspect nor fail) at most 2e-3 per check — the fixed seeds
//! below happen to pass, and a different seed would fail such an assertion with that
//! probability. A known-bad generator's assertion "fails" cannot be a false alarm; it could
//! only miss, and the margins are shown in each test.
//!
//! Heavy tests are `#[ignore]`d; run them with
//! `cargo test --release --test tests battery_structure -- --ignored --nocapture`.

use rngharness::check::bits::Bits;
use rngharness::check::collision::{
    self, CollisionMethod, birthday_lambda, collision_distribution, collision_mean,
    collision_method, collision_pvalue, spacing_collisions,
};
use rngharness::check::linear::{
    self, gf2_rank, linear_complexity, linear_complexity_ln_pmf, linear_complexity_pvalue,
    rank_ln_deficiency_tail, rank_ln_probability,
};
use rngharness::check::{self, CheckInput, CheckParams, NoProgress};
use rngharness::generator::draw::derive_seed;
use rngharness::generator::{Generator, Seed, UniformMap};
use rngharness::outcome::{Outcome, Verdict};
use rngharness::spec::GeneratorSpec;
use rngharness::stats::Bands;
use rngharness::stats::discrete::poisson_pvalue;
use std::time::Instant;

/// Smoke-profile sizes suggested for the four checks (well under a second each in release).
const SMOKE: &[&str] = &[
    "birthday-spacings:n=2^21,d=2^30,t=2",
    "collision:n=2^20,d=2^16,t=2",
    "matrix-rank:n=2^12,l=32",
    // Below 2·19937 bits, so MT19937 passes (its finding is for the deep profile, N ≥ 39907).
    "linear-complexity:bits=2^15",
];

/// Standard-profile sizes (about SmallCrush's strength and beyond).
const STANDARD: &[&str] = &[
    "birthday-spacings:n=5000000,d=2^30,t=2",
    "birthday-spacings:n=2^18,d=2^16,t=3,r=15",
    "collision:n=5000000,d=2^16,t=2",
    "collision:n=2^21,d=2^11,t=3,r=20",
    "matrix-rank:n=2^14,l=64",
    "matrix-rank:n=2^15,l=32,r=15,s=16",
    "linear-complexity:bits=2^15",
    "linear-complexity:bits=2^15,bit=30",
];

const GOOD: &[&str] = &["mt19937", "pcg32", "xoshiro256++", "splitmix64"];

/// Run check text `check` on `g` (spec only used for the report).
fn run_on(g: &mut dyn Generator, check: &str) -> Outcome {
    let (id, params) = CheckParams::parse(check).unwrap();
    let c = check::build(&id, &params).unwrap();
    let spec = GeneratorSpec::parse("mt19937").unwrap();
    let mut input = CheckInput {
        spec: &spec,
        generator: g,
        seed: None,
        run_samples: c.words_needed(),
        bands: Bands::default(),
        progress: &NoProgress,
    };
    let o = c.run(&mut input).unwrap();
    assert_eq!(o.samples, c.words_needed().min(o.samples), "{check}");
    o
}

fn run(spec: &str, seed: Seed, check: &str) -> Outcome {
    let mut g = GeneratorSpec::parse(spec).unwrap().build(seed).unwrap();
    run_on(g.as_mut(), check)
}

fn figure_u64(o: &Outcome, name: &str) -> u64 {
    o.figures[name].as_u64().unwrap()
}

/// Marsaglia's xorshift32 (13, 17, 5): GF(2)-linear with a 32-bit state, for the matrix test.
struct Xorshift32(u32);

impl Generator for Xorshift32 {
    fn name(&self) -> String {
        "xorshift32".into()
    }
    fn bits(&self) -> u32 {
        32
    }
    fn range(&self) -> (u64, u64) {
        (1, u32::MAX as u64)
    }
    fn uniform_map(&self) -> UniformMap {
        UniformMap::TopBits { bits: 32 }
    }
    fn next_word(&mut self) -> Option<u64> {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        self.0 = x;
        Some(x as u64)
    }
}

// ---------------------------------------------------------------------------------------------
// Known-bad generators fail.

#[test]
fn minstd_and_randu_fail_birthday_spacings_and_collision_at_smoke_size() {
    for spec in ["minstd", "randu"] {
        for check in [SMOKE[0], SMOKE[1]] {
            let o = run(spec, Seed::Exact(12345), check);
            assert_eq!(o.verdict, Verdict::Fail, "{spec} {check}: {o:?}");
            let p = o.p_value.unwrap();
            // p < 1e-10 on one tail (RANDU's collisions are too *few*: TestU01 reports p = 1).
            assert!(p.ln_min_tail() < 1e-10f64.ln(), "{spec} {check}");
        }
    }
    // The birthday count is in the millions of times λ = 2 (figures from this seed):
    let o = run("minstd", Seed::Exact(12345), SMOKE[0]);
    assert!(figure_u64(&o, "equal_spacings") > 1_000_000);
    assert!(o.p_value.unwrap().log10_p() < -1e6);
}

#[test]
fn mt19937_has_linear_complexity_19937_and_pcg32_does_not() {
    // MT19937's characteristic polynomial has degree 19937 and is primitive, so every output
    // bit sequence that is not zero has linear complexity exactly 19937 once N ≥ 2·19937.
    for bit in [0u32, 17, 31] {
        let o = run(
            "mt19937",
            Seed::Exact(5489),
            &format!("linear-complexity:bits=40000,bit={bit}"),
        );
        assert_eq!(figure_u64(&o, "linear_complexity"), 19937, "bit {bit}");
        assert_eq!(o.verdict, Verdict::Fail);
        // |19937 − 20000| = 63: P(L ≤ 19937) = 2^(2·19937−1−40000)·4/3 ≈ 2^−127.
        assert!(o.p_value.unwrap().log10_one_minus_p() < -37.0);
    }
    let o = run(
        "mt19937-64",
        Seed::Exact(5489),
        "linear-complexity:bits=40000",
    );
    assert_eq!(figure_u64(&o, "linear_complexity"), 19937);
    let o = run("pcg32", Seed::Exact(5489), "linear-complexity:bits=40000");
    assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
    let l = figure_u64(&o, "linear_complexity");
    assert!(l.abs_diff(20000) <= 10, "{l}");
}

#[test]
fn low_bits_of_randu_have_tiny_linear_complexity() {
    // RANDU from an odd seed: bit 0 (bit 30 from the top of 31) is always 1 → L = 1;
    // bit 1 has period 4 → L ≤ 4 (LCG mod 2^k: bit j has period ≤ 2^(j+1)).
    let o = run(
        "randu",
        Seed::Exact(12345),
        "linear-complexity:bits=1000,bit=30",
    );
    assert_eq!(figure_u64(&o, "linear_complexity"), 1);
    assert_eq!(o.verdict, Verdict::Fail);
    let o = run(
        "randu",
        Seed::Exact(12345),
        "linear-complexity:bits=1000,bit=29",
    );
    assert!(figure_u64(&o, "linear_complexity") <= 4);
    // A bit beyond the declared width is skipped as not applicable, never tested.
    let (id, p) = CheckParams::parse("linear-complexity:bit=31").unwrap();
    let c = check::build(&id, &p).unwrap();
    let mut g = GeneratorSpec::parse("randu")
        .unwrap()
        .build(Seed::Exact(1))
        .unwrap();
    let spec = GeneratorSpec::parse("randu").unwrap();
    let mut input = CheckInput {
        spec: &spec,
        generator: g.as_mut(),
        seed: None,
        run_samples: 0,
        bands: Bands::default(),
        progress: &NoProgress,
    };
    let o = c.run(&mut input).unwrap();
    assert!(matches!(o.verdict, Verdict::Skipped { .. }), "{o:?}");
    assert_eq!(o.samples, 0);
}

#[test]
fn xorshift32_fails_matrix_rank() {
    // 64×64 matrices from a 32-bit linear state: rank ≤ 32, every matrix.
    let o = run_on(&mut Xorshift32(2463534242), "matrix-rank:n=100,l=64");
    assert_eq!(o.verdict, Verdict::Fail);
    assert!(figure_u64(&o, "min_rank") <= 32);
    // 32×32: the rows x_1..x_32 span the Krylov space of the full-period map: always rank 32,
    // where a random matrix has rank 32 only 28.9 % of the time.
    let o = run_on(&mut Xorshift32(2463534242), "matrix-rank:n=1000,l=32");
    assert_eq!(o.verdict, Verdict::Fail);
    assert_eq!(figure_u64(&o, "max_deficiency"), 0);
    // One matrix is enough for the largest-deficiency form: P(deficiency ≥ 32) ≈ 2^−1024.
    let o = run_on(&mut Xorshift32(7), "matrix-rank:n=1,l=64");
    assert_eq!(o.verdict, Verdict::Fail);
    assert!(o.p_value.unwrap().log10_p() < -300.0);
}

#[test]
fn randu_fails_matrix_rank_on_its_low_bits() {
    // Bits 20..30 of RANDU's 31 (r = 20, s = 11): the low bits of a power-of-two LCG are
    // short linear sequences. TestU01's SmallCrush uses r = 20, s = 10 and RANDU fails.
    let o = run(
        "randu",
        Seed::Exact(12345),
        "matrix-rank:n=1000,l=32,r=20,s=11",
    );
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
}

// ---------------------------------------------------------------------------------------------
// Good generators pass.

fn good_pass(checks: &[&str]) {
    for spec in GOOD {
        for check in checks {
            let o = run(spec, Seed::Exact(20240601), check);
            assert_eq!(o.verdict, Verdict::Pass, "{spec} {check}: {o:?}");
        }
    }
}

#[test]
fn good_generators_pass_at_smoke_sizes() {
    good_pass(SMOKE);
}

#[test]
#[ignore = "standard sizes: cargo test --release --test tests good_generators_pass_at_standard -- --ignored"]
fn good_generators_pass_at_standard_sizes() {
    good_pass(STANDARD);
}

#[test]
#[ignore = "standard sizes: cargo test --release --test tests bad_generators_at_standard -- --ignored"]
fn bad_generators_at_standard_sizes() {
    for spec in ["minstd", "randu"] {
        for check in &STANDARD[..3] {
            let o = run(spec, Seed::Exact(12345), check);
            assert_eq!(o.verdict, Verdict::Fail, "{spec} {check}");
        }
    }
    // MINSTD shows millions of equal spacings at SmallCrush's size (TestU01: p = 0).
    let o = run("minstd", Seed::Exact(12345), STANDARD[0]);
    assert!(figure_u64(&o, "equal_spacings") > 1_000_000);
}

// ---------------------------------------------------------------------------------------------
// Berlekamp–Massey on known sequences.

/// n bits of the LFSR s_k = s_(k−d) + s_(k−d+a) for the primitive trinomial x^d + x^a + 1.
fn lfsr_bits(d: usize, a: usize, n: usize) -> Vec<u64> {
    let mut s = vec![0u8; n];
    s[0] = 1;
    for k in d..n {
        s[k] = s[k - d] ^ s[k - d + a];
    }
    let mut v = vec![0u64; n.div_ceil(64)];
    for (i, &b) in s.iter().enumerate() {
        v[i / 64] |= (b as u64) << (i % 64);
    }
    v
}

#[test]
fn berlekamp_massey_known_sequences() {
    // x^31 + x^3 + 1, x^89 + x^38 + 1 and x^607 + x^273 + 1 are primitive trinomials (Zierler
    // & Brillhart's table): their m-sequences have linear complexity equal to the degree.
    for (d, a) in [(31, 3), (89, 38), (607, 273)] {
        assert_eq!(
            linear_complexity(&lfsr_bits(d, a, 4 * d), 4 * d),
            d,
            "degree {d}"
        );
    }
    // All zeros: 0. A single 1 at the end: n (only a length-n register can stay silent n−1
    // steps and then emit 1). A single 1 at the start: 1 (s_k = 0·s_(k−1)).
    let n = 1000;
    let zeros = vec![0u64; n / 64 + 1];
    assert_eq!(linear_complexity(&zeros, n), 0);
    let mut last = zeros.clone();
    last[(n - 1) / 64] |= 1 << ((n - 1) % 64);
    assert_eq!(linear_complexity(&last, n), n);
    let mut first = zeros.clone();
    first[0] = 1;
    assert_eq!(linear_complexity(&first, n), 1);
}

#[test]
fn linear_complexity_law() {
    // Rueppel's law sums to 1 and the p-value tails are consistent with it.
    for n in [1u64, 2, 7, 64, 1001, 40000] {
        let s: f64 = (0..=n).map(|l| linear_complexity_ln_pmf(n, l).exp()).sum();
        assert!((s - 1.0).abs() < 1e-13, "n = {n}");
        for l in [0, 1, n / 2, n.div_ceil(2), n / 2 + 3, n] {
            let p = linear_complexity_pvalue(n, l);
            if l > n {
                continue;
            }
            let up: f64 = (l..=n).map(|j| linear_complexity_ln_pmf(n, j).exp()).sum();
            let low: f64 = (0..=l).map(|j| linear_complexity_ln_pmf(n, j).exp()).sum();
            assert!((p.p() - up).abs() < 1e-13 && (p.one_minus_p() - low).abs() < 1e-13);
        }
    }
    // Far tail in log space: N = 40000, L = 19937: P(L ≤ l) = 2^(2l−1−N)·(1 + 1/4 + …)
    // = 2^(−127)·4/3 (geometric sum, by hand).
    let ln = linear_complexity_pvalue(40000, 19937).ln_one_minus_p();
    let want = -127.0 * std::f64::consts::LN_2 + (4.0f64 / 3.0).ln();
    assert!((ln - want).abs() < 1e-12 * want.abs(), "{ln} {want}");
}

// ---------------------------------------------------------------------------------------------
// Exact probabilities.

#[test]
#[allow(clippy::excessive_precision)] // reference values keep their printed digits
fn rank_probabilities_sum_to_one() {
    for l in [2u32, 3, 5, 8, 31, 32, 60, 64, 1000, 19968] {
        let s: f64 = (0..=l).map(|r| rank_ln_probability(l, l, r).exp()).sum();
        assert!((s - 1.0).abs() < 1e-14, "L = {l}: {s}");
        // Tail of deficiency ≥ 2 agrees with 1 − P(L) − P(L−1).
        let t = rank_ln_deficiency_tail(l, 2).exp();
        let c = 1.0 - rank_ln_probability(l, l, l).exp() - rank_ln_probability(l, l, l - 1).exp();
        assert!((t - c).abs() < 1e-14);
    }
    // Rectangular: 3×2 matrices over GF(2): 64 in all; rank 0: 1, rank 1: 21, rank 2: 42
    // (count by hand: rank 1 = (2^3 − 1)(2^2 − 1) = 21 nonzero outer products).
    for (r, c) in [(0u32, 1.0f64), (1, 21.0), (2, 42.0)] {
        assert!((rank_ln_probability(3, 2, r).exp() - c / 64.0).abs() < 1e-15);
    }
    // The 32×32 values, exact rationals printed to 25 digits by
    // fixtures/scripts/rank_exact.py (Marsaglia & Tsay (1985) quote only 0.2888, 0.5776,
    // 0.1284, 0.0053); the product formula in logs is good to a few ulps.
    let p = |r| rank_ln_probability(32, 32, r).exp();
    let rel = |got: f64, want: f64| ((got - want) / want).abs();
    assert!(rel(p(32), 0.288_788_095_153_841_139_3) < 1e-14, "{}", p(32));
    assert!(rel(p(31), 0.577_576_190_173_204_842_5) < 1e-14, "{}", p(31));
    assert!(rel(p(30), 0.128_350_264_423_166_660_1) < 1e-14, "{}", p(30));
    let t = rank_ln_deficiency_tail(32, 3).exp();
    assert!(rel(t, 0.005_285_450_249_787_358_035) < 1e-13, "{t}");
}

#[test]
fn gf2_rank_matches_brute_force_on_small_matrices() {
    // Every 3×3 matrix over GF(2) (512): ranks counted by the elimination agree with the law
    // (rank 0: 1, 1: 49, 2: 294, 3: 168 — P(rank) · 512, the product formula).
    let mut counts = [0u64; 4];
    for m in 0u64..512 {
        let mut rows = [m & 7, (m >> 3) & 7, (m >> 6) & 7];
        counts[gf2_rank(&mut rows, 1, 3)] += 1;
    }
    for (r, &c) in counts.iter().enumerate() {
        let want = rank_ln_probability(3, 3, r as u32).exp() * 512.0;
        assert!((c as f64 - want).abs() < 1e-9, "rank {r}: {c} vs {want}");
    }
    // Multi-word rows: a 130×130 identity has rank 130; duplicate a row, rank 129.
    let w = 3;
    let mut id = vec![0u64; 130 * w];
    for i in 0..130 {
        id[i * w + i / 64] |= 1 << (i % 64);
    }
    assert_eq!(gf2_rank(&mut id.clone(), w, 130), 130);
    for j in 0..w {
        id[5 * w + j] = id[77 * w + j];
    }
    assert_eq!(gf2_rank(&mut id, w, 130), 129);
}

/// Stirling numbers of the second kind S(n, j), exactly.
fn stirling2(n: usize) -> Vec<u128> {
    let mut s = vec![0u128; n + 1];
    s[0] = 1;
    for i in 1..=n {
        for j in (1..=i).rev() {
            s[j] = j as u128 * s[j] + s[j - 1];
        }
        s[0] = 0;
    }
    s
}

#[test]
fn collision_distribution_is_exact() {
    // Brute force: every assignment of n balls to k cells (k^n of them), collisions counted.
    for (n, k) in [(5usize, 5usize), (6, 4), (7, 3), (4, 10), (8, 6)] {
        let total = k.pow(n as u32);
        let mut counts = vec![0u64; n + 1];
        for code in 0..total {
            let mut seen = vec![false; k];
            let mut c = code;
            let mut coll = 0;
            for _ in 0..n {
                let cell = c % k;
                c /= k;
                coll += seen[cell] as usize;
                seen[cell] = true;
            }
            counts[coll] += 1;
        }
        let d = collision_distribution(n as u64, k as f64);
        for (c, &cnt) in counts.iter().enumerate() {
            let want = cnt as f64 / total as f64;
            let got = if (c as u64) >= d.first && ((c as u64 - d.first) as usize) < d.pmf.len() {
                d.pmf[c - d.first as usize]
            } else {
                0.0
            };
            assert!(
                (got - want).abs() < 1e-14,
                "n={n} k={k} C={c}: {got} vs {want}"
            );
        }
    }
    // Exact enumeration by Stirling numbers: P(C = n − j) = S(n, j)·k!/(k−j)!/k^n, for
    // n = 30, k = 2^10 (values down to 1e-40 relative agree to 1e-12).
    let (n, k) = (30usize, 1024f64);
    let s = stirling2(n);
    let d = collision_distribution(n as u64, k);
    for (j, &s_nj) in s.iter().enumerate().skip(1) {
        let ln_ff: f64 = (0..j).map(|i| (k - i as f64).ln()).sum();
        let ln_want = (s_nj as f64).ln() + ln_ff - n as f64 * k.ln();
        let c = (n - j) as u64;
        if c < d.first || c >= d.first + d.pmf.len() as u64 {
            assert!(ln_want < (1e-290f64).ln());
            continue;
        }
        let got = d.pmf[(c - d.first) as usize];
        assert!(
            (got.ln() - ln_want).abs() < 1e-12,
            "j={j}: {got} vs {}",
            ln_want.exp()
        );
    }
    // Mean of the table against the closed form.
    let d = collision_distribution(4096, 2f64.powi(20));
    let m: f64 = d
        .pmf
        .iter()
        .enumerate()
        .map(|(i, p)| (d.first + i as u64) as f64 * p)
        .sum();
    assert!((m - collision_mean(4096, 2f64.powi(20))).abs() < 1e-9);
}

/// The measured difference between the Poisson approximation (with the exact mean) and the
/// exact law, as the largest |Δ ln p| over both tails where the exact tail is above 1e-12,
/// for n = 2^12 points (E C ≈ 8) at loads n/k = 2^−8 (the edge of the Poisson regime) and
/// 2^−10: 0.23 and 0.08 (measured by `poisson_regime_against_exact` below, which prints the
/// worst |Δ ln p| over c = 0..60 for each load with `--nocapture`; the bounds here leave ~10 %
/// over it; the error grows with the load and the depth of the tail). Below a tail of 0.01 Poisson is always the larger, i.e. conservative.
const POISSON_LN_ERROR: [(f64, f64); 2] = [(20.0, 0.25), (22.0, 0.09)];

#[test]
fn poisson_regime_against_exact() {
    let n = 4096u64;
    for (log2k, bound) in POISSON_LN_ERROR {
        let k = 2f64.powf(log2k);
        let d = collision_distribution(n, k);
        let mean = collision_mean(n, k);
        let mut worst = 0f64;
        for c in 0..=60u64 {
            let (up, low) = d.ln_tails(c);
            let pois = poisson_pvalue(mean, c).unwrap();
            let (up, low) = (up.unwrap(), low.unwrap());
            for (e, a) in [(up, pois.ln_p()), (low, pois.ln_one_minus_p())] {
                if e > (1e-12f64).ln() {
                    worst = worst.max((e - a).abs());
                }
                if e < (0.01f64).ln() && e > (1e-290f64).ln() {
                    assert!(a >= e, "Poisson not conservative at c = {c}, k = 2^{log2k}");
                }
            }
        }
        println!("n/k = {}: worst |Δ ln p| = {worst:.4}", n as f64 / k);
        assert!(worst < bound, "k = 2^{log2k}: worst |Δ ln p| = {worst}");
    }
    let (n, k) = (4096u64, 2f64.powi(20));
    // Regimes: these sizes go to the exact law; SmallCrush's to Poisson; dense ones nowhere.
    assert_eq!(collision_method(n, k), Some(CollisionMethod::Exact));
    assert_eq!(
        collision_method(5_000_000, 2f64.powi(32)),
        Some(CollisionMethod::Poisson)
    );
    assert_eq!(collision_method(1 << 22, 2f64.powi(24)), None);
    assert!(collision_pvalue(1 << 22, 2f64.powi(24), 0).is_err());
}

#[test]
fn parameters_are_validated() {
    for bad in [
        "collision:d=3",
        "collision:n=1",
        "collision:n=2^22,d=2^12",
        "collision:t=5,d=2^16",
        "birthday-spacings:n=2^24,d=2^16",
        "birthday-spacings:d=0",
        "matrix-rank:l=1",
        "matrix-rank:s=65",
        "linear-complexity:bits=0",
        "linear-complexity:bits=2^21",
        "linear-complexity:nbits=5",
    ] {
        let (id, p) = CheckParams::parse(bad).unwrap();
        assert!(check::build(&id, &p).is_err(), "{bad}");
    }
    // Bits beyond the declared width are refused (MINSTD has 31 bits).
    let g = GeneratorSpec::parse("minstd")
        .unwrap()
        .build(Seed::Exact(1))
        .unwrap();
    assert!(Bits::field(g.as_ref(), 0, 31, "t").is_ok());
    assert!(Bits::field(g.as_ref(), 1, 31, "t").is_err());
    // MINSTD's top 30 bits are ⌊u·2^30⌋ of u = x/m.
    let p = Bits::field(g.as_ref(), 0, 30, "t").unwrap();
    let m = (1u64 << 31) - 1;
    for x in [1u64, 2, 3, m / 2, m - 1] {
        assert_eq!(p.pick(x), ((x as f64 / m as f64) * 2f64.powi(30)) as u64);
    }
    assert_eq!(p.pick(m - 1), (1 << 30) - 1);
}

#[test]
fn a_short_stream_is_not_run() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("w.bin");
    std::fs::write(&path, vec![7u8; 4000]).unwrap();
    let spec = format!("file:{},u32le", path.display());
    let mut g = GeneratorSpec::parse(&spec)
        .unwrap()
        .build(Seed::Exact(0))
        .unwrap();
    for check in [
        "birthday-spacings:n=2^12,d=2^16",
        "collision:n=2^12,d=2^12",
        "matrix-rank:n=100",
        "linear-complexity:bits=2000",
    ] {
        let o = run_on(g.as_mut(), check);
        assert!(matches!(o.verdict, Verdict::NotRun { .. }), "{check}");
    }
}

// ---------------------------------------------------------------------------------------------
// Calibration under the null.

/// Runs `check` `runs` times on `spec` with seeds derived from (base, run index) and asserts,
/// for each tail and each α, that the fraction of p-values ≤ α is at most α plus 3.5 binomial
/// standard deviations (false alarm ≈ 2.3e-4 per comparison under exact calibration; 8
/// comparisons per call). The discrete p-values are conservative, so only the upper bound is
/// asserted; the fractions are printed for the report.
fn calibrate(spec: &str, check: &str, runs: usize) -> Vec<(f64, f64, f64)> {
    let alphas = [0.01f64, 0.05, 0.1, 0.25];
    let mut low = [0usize; 4];
    let mut high = [0usize; 4];
    for i in 0..runs {
        let o = run(spec, Seed::Derived(derive_seed(i as u64, check)), check);
        let p = o.p_value.unwrap();
        for (j, &a) in alphas.iter().enumerate() {
            low[j] += (p.ln_p() <= a.ln()) as usize;
            high[j] += (p.ln_one_minus_p() <= a.ln()) as usize;
        }
    }
    let mut out = Vec::new();
    for (j, &a) in alphas.iter().enumerate() {
        let sd = (a * (1.0 - a) / runs as f64).sqrt();
        let (fl, fh) = (low[j] as f64 / runs as f64, high[j] as f64 / runs as f64);
        assert!(fl <= a + 3.5 * sd, "{check}: P(p ≤ {a}) = {fl}");
        assert!(fh <= a + 3.5 * sd, "{check}: P(1−p ≤ {a}) = {fh}");
        out.push((a, fl, fh));
    }
    println!("{spec} {check} ({runs} runs): (α, P(p≤α), P(1−p≤α)) = {out:?}");
    out
}

/// Cheap calibration sizes (a few hundred ms in the dev profile).
const CALIBRATION_SMALL: &[&str] = &[
    "collision:n=2^12,d=2^10,t=2",         // exact law, E C = 7.99
    "birthday-spacings:n=2^10,d=2^14,t=2", // λ = 1
    "birthday-spacings:n=2^12,d=2^15,t=2", // λ = 16
    "matrix-rank:n=200,l=32",              // chi-square, 4 cells
    "linear-complexity:bits=1000",
];

#[test]
fn calibrated_under_the_null_small() {
    for check in CALIBRATION_SMALL {
        calibrate("splitmix64", check, 200);
    }
}

#[test]
#[ignore = "calibration at larger sizes, minutes: cargo test --release --test tests calibrated_under_the_null_large -- --ignored --nocapture"]
fn calibrated_under_the_null_large() {
    for (spec, check) in [
        ("pcg32", "collision:n=2^18,d=2^16,t=2"), // Poisson regime, E C = 8
        ("pcg32", "collision:n=2^14,d=2^10,t=2"), // exact, E C = 127.8
        ("xoshiro256++", "birthday-spacings:n=2^12,d=2^10,t=3"), // λ = 16, k = 2^30
        ("pcg32", "birthday-spacings:n=2^12,d=2^15,t=2"), // λ = 16, k = 2^30
        ("pcg32", "birthday-spacings:n=2^16,d=2^23,t=2"), // λ = 1, k = 2^46
        ("splitmix64", "birthday-spacings:n=2^18,d=2^16,t=3"), // λ = 16, k = 2^48
        ("splitmix64", "matrix-rank:n=2000,l=64"),
        ("pcg32", "matrix-rank:n=1,l=32"), // largest-deficiency form
        ("splitmix64", "linear-complexity:bits=20000,bit=7"),
    ] {
        calibrate(spec, check, 2000);
    }
}

// ---------------------------------------------------------------------------------------------
// Speed and the big matrix.

#[test]
#[ignore = "timing: cargo test --release --test tests structure_speed -- --ignored --nocapture"]
fn structure_speed() {
    let spec = GeneratorSpec::parse("mt19937").unwrap();
    let mut g = spec.build(Seed::Exact(5489)).unwrap();
    let mut buf = vec![0u64; 1 << 16];
    let t = Instant::now();
    let reps = 400;
    for _ in 0..reps {
        g.fill_words(&mut buf);
    }
    let raw = t.elapsed().as_secs_f64() * 1e9 / (reps * buf.len()) as f64;
    println!("raw mt19937: {raw:.2} ns/word");
    for check in SMOKE.iter().chain(STANDARD) {
        let mut g = spec.build(Seed::Exact(5489)).unwrap();
        let t = Instant::now();
        let o = run_on(g.as_mut(), check);
        let s = t.elapsed().as_secs_f64();
        println!(
            "{check}: {:.1} ms, {} words, {:.2} ns/word ({:.1}× raw), {}",
            s * 1e3,
            o.samples,
            s * 1e9 / o.samples as f64,
            s * 1e9 / o.samples as f64 / raw,
            o.verdict.label()
        );
    }
    // Sorting alone.
    let mut x = 88172645463325252u64;
    let mut v: Vec<u64> = (0..5_000_000)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x >> 4
        })
        .collect();
    let t = Instant::now();
    let y = spacing_collisions(&mut v);
    println!(
        "spacings of 5e6 60-bit keys (two sorts): {:.1} ms, Y = {y}",
        t.elapsed().as_secs_f64() * 1e3
    );
    let _ = birthday_lambda(1, 1.0);
    let _ = (collision::CATALOG, linear::CATALOG);
}

#[test]
#[ignore = "one 19968×19968 matrix, tens of seconds: cargo test --release --test tests mt19937_fails_a_huge_matrix -- --ignored --nocapture"]
fn mt19937_fails_a_huge_matrix() {
    // 19968 = 624·32 > 19937: every row is 624 outputs, all linear in the 19937-bit state.
    let t = Instant::now();
    let o = run("mt19937", Seed::Exact(5489), "matrix-rank:n=1,l=19968");
    println!(
        "mt19937 19968×19968: {:.1} s, {:?}",
        t.elapsed().as_secs_f64(),
        o.figures
    );
    assert_eq!(o.verdict, Verdict::Fail);
    assert!(figure_u64(&o, "min_rank") <= 19937);
}
