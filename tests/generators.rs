//! Known answers for every built-in generator, each with its source, and the exactness of
//! every LCG reduction path. Independent values: `fixtures/scripts/known_answers.py`
//! implements each algorithm from its published definition (standard-library Python).

use crate::common::words;
use proptest::prelude::*;
use rngharness::generator::lcg::{self, LcgParams};
use rngharness::generator::{Generator, Seed, UniformMap};
use rngharness::spec::GeneratorSpec;

#[test]
fn minstd_10000th_output_from_seed_1() {
    // Park & Miller (1988), "Random number generators: good ones are hard to find", CACM
    // 31(10): x_10000 = 1043618065 from x_0 = 1.
    assert_eq!(words("minstd", 1, 10_000)[9_999], 1_043_618_065);
}

#[test]
fn minstd2_10000th_output_from_seed_1() {
    // Park, Miller & Stockmeyer (1993), CACM 36(7) (multiplier 48271): x_10000 = 399268537.
    assert_eq!(words("minstd2", 1, 10_000)[9_999], 399_268_537);
}

#[test]
fn randu_first_outputs_from_seed_1() {
    // RANDU x ← 65539·x mod 2^31 by hand: 65539, 65539² mod 2^31 = 393225, …
    assert_eq!(
        words("randu", 1, 6),
        [65539, 393225, 1769499, 7077969, 26542323, 95552217]
    );
}

#[test]
fn ansic_matches_the_c_standard_example_rand() {
    // ISO C §7.22.2.2's example rand(): next = next·1103515245 + 12345; return
    // (next/65536) % 32768. From srand(1): 16838, 5758, 10113, 17515, 31051, … The state
    // modulo 2^31 gives the same bits 16..30.
    let rand: Vec<u64> = words("ansic", 1, 5)
        .iter()
        .map(|x| (x >> 16) & 0x7fff)
        .collect();
    assert_eq!(rand, [16838, 5758, 10113, 17515, 31051]);
    assert_eq!(words("ansic", 1, 1)[0], 1_103_527_590);
}

#[test]
fn lcg_modulus_two_pow_64_and_general_moduli() {
    // known_answers.py: exact big-integer arithmetic.
    assert_eq!(
        words(
            "lcg:m=2^64,a=6364136223846793005,c=1442695040888963407",
            1,
            3
        ),
        [
            7806831264735756412,
            9396908728118811419,
            11960119808228829710
        ]
    );
    assert_eq!(
        words("lcg:m=1000000007,a=48271,c=11", 5, 3),
        [241366, 650978120, 364610570]
    );
    assert_eq!(
        words("lcg:m=2^61-1,a=37,c=0", 1 << 60, 2),
        [1152921504606846994, 1152921504606847660]
    );
}

#[test]
fn mt19937_reference_outputs() {
    // Matsumoto & Nishimura's mt19937ar.c, init_genrand(5489): first output 3499211612,
    // 10000th 4123659995 (C++11 [rand.predef] requires the 10000th to be 4123659995).
    let w = words("mt19937", 5489, 10_000);
    assert_eq!(w[0], 3_499_211_612);
    assert_eq!(w[9_999], 4_123_659_995);
}

#[test]
fn mt19937_64_reference_output() {
    // C++11 [rand.predef]: mt19937_64 default-seeded (5489), 10000th = 9981545732273789042.
    assert_eq!(
        words("mt19937-64", 5489, 10_000)[9_999],
        9_981_545_732_273_789_042
    );
}

#[test]
fn pcg32_reference_demo() {
    // PCG reference library, pcg32-demo: pcg32_srandom_r(42, 54), first six outputs.
    assert_eq!(
        words("pcg32:stream=54", 42, 6),
        [
            0xa15c02b7, 0x7b47f409, 0xba1d3330, 0x83d2f293, 0xbfa4784b, 0xcbed606e
        ]
    );
}

#[test]
fn splitmix64_and_xoshiro_reference() {
    // Vigna's splitmix64.c from state 1234567; xoshiro256plusplus.c with its state filled by
    // splitmix64 from 1 (known_answers.py).
    assert_eq!(
        words("splitmix64", 1234567, 3),
        [
            6457827717110365317,
            3203168211198807973,
            9817491932198370423
        ]
    );
    assert_eq!(
        words("xoshiro256++", 1, 3),
        [
            14971601782005023387,
            13781649495232077965,
            1847458086238483744
        ]
    );
}

#[test]
fn lcg64prime_100000th_output_from_seed_1() {
    // x ← 13891176665706064842·x mod 2^64 − 59 (L'Ecuyer 1999's multiplier for this modulus)
    // from x_0 = 1: x_100000 = 3072923337735042611, the value SmokeRand's lcg64prime self-test
    // states, and known_answers.py's exact arithmetic.
    assert_eq!(
        words("lcg64prime", 1, 100_000)[99_999],
        3_072_923_337_735_042_611
    );
}

#[test]
fn lagged_fibonacci_known_answers() {
    // known_answers.py: x_k = x_(k−r) + x_(k−s) mod 2^32 from the seeding the module states.
    let w = words("lfib607", 1, 1000);
    assert_eq!(w[..3], [7104118, 3539848993, 3614938827]);
    assert_eq!(w[999], 656730794);
    let w = words("lfib19937", 1, 30_000);
    assert_eq!(w[..3], [3006650904, 2411472297, 1395947576]);
    assert_eq!(w[29_999], 3470818761);
}

#[test]
fn lcg128hi_and_mwc64x_known_answers() {
    // known_answers.py: PCG's 128-bit multiplier and increment, high halves; Thomas's MWC64X.
    assert_eq!(
        words("lcg128hi", 1, 3),
        [
            3666298418617061414,
            10626989209520861097,
            5889763411789139913
        ]
    );
    let w = words("mwc64x", 1, 1000);
    assert_eq!(w[..3], [403206445, 1953694467, 2847833958]);
    assert_eq!(w[999], 510302940);
}

#[test]
fn splitmix64_is_a_native_64_bit_stream() {
    // SplitMix64 is read as full 64-bit words (`next_u64`), the form in which its output is a
    // bijection of its 64-bit state: what `birthday64` tests.
    let g = GeneratorSpec::parse("splitmix64")
        .unwrap()
        .build(Seed::Exact(1))
        .unwrap();
    assert_eq!((g.bits(), g.range()), (64, (0, u64::MAX)));
}

#[test]
fn trait_and_direct_calls_agree() {
    let mut direct = lcg::minstd(1);
    let via = words("minstd", 1, 1000);
    for w in via {
        assert_eq!(direct.step(), w);
    }
}

#[test]
fn declared_widths_and_ranges() {
    let g = GeneratorSpec::parse("minstd")
        .unwrap()
        .build(Seed::Exact(1))
        .unwrap();
    assert_eq!((g.bits(), g.range()), (31, (1, (1 << 31) - 2)));
    let g = GeneratorSpec::parse("ansic")
        .unwrap()
        .build(Seed::Exact(1))
        .unwrap();
    assert_eq!((g.bits(), g.range()), (31, (0, (1 << 31) - 1)));
    let g = GeneratorSpec::parse("mt19937")
        .unwrap()
        .build(Seed::Exact(1))
        .unwrap();
    assert_eq!((g.bits(), g.range()), (32, (0, u32::MAX as u64)));
    let g = GeneratorSpec::parse("lcg:m=2^64,a=5,c=1")
        .unwrap()
        .build(Seed::Exact(1))
        .unwrap();
    assert_eq!(g.bits(), 64);
}

#[test]
fn uniforms_never_reach_one() {
    // The largest word of each map must stay below 1.0 (x/m for m ≤ 2^53 is correctly
    // rounded and ≤ 1 − 2^−53; beyond, the quotient is truncated to 53 bits).
    for m in [
        2u128,
        7,
        (1 << 31) - 1,
        1 << 31,
        (1 << 53) - 1,
        1 << 53,
        (1 << 53) + 1,
        (1 << 64) - 59,
        1 << 64,
    ] {
        let u = UniformMap::Modulus { m }.map((m - 1) as u64);
        assert!(u < 1.0 && u > 0.0, "m = {m}: u = {u}");
    }
    for bits in [8, 31, 32, 53, 63, 64] {
        let max = if bits == 64 {
            u64::MAX
        } else {
            (1 << bits) - 1
        };
        assert!(UniformMap::TopBits { bits }.map(max) < 1.0);
        assert_eq!(UniformMap::TopBits { bits }.map(0), 0.0);
    }
    // x/m exactly for MINSTD, as TestU01 computes it.
    assert_eq!(
        UniformMap::Modulus { m: (1 << 31) - 1 }.map(16807),
        16807.0 / 2147483647.0
    );
}

#[test]
fn derived_seeds_are_valid_and_on_longest_orbits() {
    let p = LcgParams::new(1 << 31, 65539, 0, "t").unwrap();
    for h in [0u64, 1, 2, u64::MAX, 1 << 40] {
        let s = p.reduce_seed(h);
        assert!(s % 2 == 1 && (s as u128) < p.m, "{h} → {s}");
    }
    let p = LcgParams::new((1 << 31) - 1, 16807, 0, "t").unwrap();
    for h in [0u64, (1 << 31) - 2, u64::MAX] {
        let s = p.reduce_seed(h);
        assert!(s >= 1 && (s as u128) < p.m);
    }
}

fn naive(m: u128, a: u128, c: u128, x: u128) -> u128 {
    (a * x + c) % m
}

fn check_steps(m: u128, a: u128, c: u128, x0: u128) {
    let p = LcgParams::new(m, a, c, "t").unwrap();
    let mut g = p.build(x0 as u64, "t".into());
    let mut x = x0;
    for _ in 0..64 {
        x = naive(m, a, c, x);
        assert_eq!(g.next_word().unwrap() as u128, x, "m={m} a={a} c={c}");
    }
}

#[test]
fn every_reduction_is_exact_at_the_extremes() {
    // Largest operands for each path: Mersenne 2^31−1, 2^32−1, 2^61−1, 2^63−1, 2^64−1
    // (general), powers of two, and a general modulus near 2^64.
    for m in [
        (1u128 << 31) - 1,
        (1 << 32) - 1,
        (1 << 61) - 1,
        (1 << 63) - 1,
        (1 << 64) - 1,
        1 << 31,
        1 << 63,
        1 << 64,
        (1 << 64) - 59,
        3,
    ] {
        check_steps(m, m - 1, m - 1, m - 1);
        check_steps(m, m - 1, 0, m - 2);
        check_steps(m, 1, m - 1, 0);
    }
}

proptest! {
    // A fixed seed and no persistence file: every run tries the same cases, so a failure
    // is reproducible (proptest prints the shrunk input).
    #![proptest_config(ProptestConfig {
        cases: 400,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x9e2a_0400),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]
    /// Any text is a spec or an error, never a panic — including the grammar's own pieces
    /// glued at random (`pit:`, `@`, `lcg:`, `=`, `,`, numbers).
    #[test]
    fn spec_parsing_never_panics(
        junk in "\\PC{0,40}",
        parts in proptest::collection::vec(
            prop_oneof![
                Just("pit:"), Just("@"), Just("lcg:"), Just("m="), Just("a="), Just(","),
                Just("2^31"), Just("-1"), Just("cosine-hemisphere"), Just("ggx:alpha="),
                Just("mt19937"), Just("seed="), Just("stdin:"), Just("0"), Just("file:"),
            ],
            0..12,
        ),
    ) {
        let _ = GeneratorSpec::parse(&junk);
        let glued: String = parts.concat();
        if let Ok(s) = GeneratorSpec::parse(&glued) {
            // A parsed spec prints as a spec that parses to itself.
            prop_assert_eq!(GeneratorSpec::parse(&s.canonical()).unwrap().canonical(), s.canonical());
        }
    }

    /// Canonical numbers are the shortest exact form and parse back to themselves: near
    /// powers of two (where `2^k±d` forms win) and anywhere below 2^64.
    #[test]
    fn canonical_numbers_round_trip(k in 1u32..=64, off in 0u64..5000, any in any::<u64>(), which in 0u8..3) {
        let p = 1u128 << k;
        let v = match which {
            0 => p.saturating_sub(off as u128),
            1 => (p + off as u128).min(1 << 64),
            _ => any as u128,
        };
        let text = lcg::pretty_modulus(v);
        prop_assert_eq!(rngharness::spec::parse_number(&text, "v").unwrap(), v, "{}", text);
        prop_assert!(text.len() <= v.to_string().len(), "{} is longer than {}", text, v);
        // A spec with these numbers prints as a spec that parses to itself.
        if v >= 2 {
            let spec = format!("lcg:m={text},a=1,c={}", lcg::pretty_modulus(v - 1));
            let s = GeneratorSpec::parse(&spec).unwrap();
            prop_assert_eq!(s.canonical(), spec.clone());
            prop_assert_eq!(GeneratorSpec::parse(&s.canonical()).unwrap(), s);
        }
    }

    #[test]
    fn lcg_step_equals_naive_formula(k in 2u32..=64, kind in 0u8..3, a in any::<u64>(), c in any::<u64>(), x in any::<u64>(), off in 1u64..1000) {
        let m: u128 = match kind {
            0 => 1 << k,
            1 => (1u128 << k) - 1,
            _ => (1u128 << k).saturating_sub(off as u128).max(2),
        };
        prop_assume!(m >= 2);
        let a = (a as u128 % (m - 1)) + 1;
        check_steps(m, a, c as u128 % m, x as u128 % m);
    }
}

#[test]
fn reference_copies_match_their_recorded_digests() {
    // fixtures/reference/ holds reference values copied unchanged from independent tools
    // (fixtures/README.md); the SHA-256 of every file at copy time is in
    // fixtures/reference.sha256 (`sha256sum` format, so `cd fixtures/reference && sha256sum
    // -c ../reference.sha256` checks it by hand). The copies are checked against the digests
    // always, with nothing outside the repository needed.
    use sha2::{Digest, Sha256};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let digest = |p: &std::path::Path| -> String {
        let bytes = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        Sha256::digest(bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
    };
    let manifest = std::fs::read_to_string(root.join("fixtures/reference.sha256")).unwrap();
    let recorded: std::collections::BTreeMap<String, String> = manifest
        .lines()
        .map(|l| {
            let (h, name) = l.split_once("  ").expect("`HASH  NAME` lines");
            (name.to_string(), h.to_string())
        })
        .collect();
    let names = |dir: &std::path::Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let copies = root.join("fixtures/reference");
    assert_eq!(
        names(&copies),
        recorded.keys().cloned().collect::<Vec<_>>(),
        "fixtures/reference/ and its digests list different files"
    );
    for (name, h) in &recorded {
        assert_eq!(
            &digest(&copies.join(name)),
            h,
            "fixtures/reference/{name} changed"
        );
    }
}

#[test]
fn blocked_brent_agrees_with_exact_theory_on_every_small_lcg() {
    // Every (m, a, c, seed) with m ≤ 40: the jump-ahead walk (8 states per block) must find
    // exactly the tail and period of rngharness::theory::lcg_orbit (itself checked against
    // brute-force walks in tests/theory.rs), including periods shorter than a block.
    use rngharness::generator::CycleSearch;
    let search = CycleSearch {
        budget: 1 << 20,
        progress: None,
    };
    let mut cases = 0;
    for m in 2u128..=40 {
        for a in 1..m {
            for c in 0..m {
                for seed in 0..m {
                    if c == 0 && seed == 0 {
                        continue;
                    }
                    let p = LcgParams::new(m, a, c, "t").unwrap();
                    let g = p.build(seed as u64, "t".into());
                    let r = g.find_state_cycle(&search).unwrap();
                    let o = rngharness::theory::lcg_orbit(m, a, c, seed).unwrap();
                    assert_eq!(
                        r.period.map(u128::from),
                        Some(o.period),
                        "m={m} a={a} c={c} x0={seed}"
                    );
                    assert_eq!(
                        r.tail.map(u128::from),
                        Some(o.tail),
                        "m={m} a={a} c={c} x0={seed}"
                    );
                    cases += 1;
                }
            }
        }
    }
    assert!(cases > 500_000);
}

/// `pit:SAMPLER@SPEC` is a generator: the PIT words of the sampler driven by SPEC, seeded
/// through SPEC, equal to wrapping the generator by hand.
#[test]
fn pit_spec_is_the_wrapped_sampler() {
    let spec = GeneratorSpec::parse("pit:ggx:alpha=0.3@pcg32:seed=9").unwrap();
    assert_eq!(spec.canonical(), "pit:ggx:alpha=0.3@pcg32");
    assert_eq!(spec.spec_seed(), Some(9));
    assert!(spec.is_seedable() && !spec.reads_stdin());
    let mut g = spec.build(Seed::Exact(9)).unwrap();
    assert_eq!(g.bits(), 53);
    let inner = GeneratorSpec::parse("pcg32")
        .unwrap()
        .build(Seed::Exact(9))
        .unwrap();
    let mut by_hand = rngharness::sampler::PitGenerator::new(
        rngharness::sampler::build("ggx:alpha=0.3").unwrap(),
        inner,
    );
    for _ in 0..1000 {
        assert_eq!(g.next_word(), by_hand.next_word());
    }
    // The default driver is MT19937; a stream driver reads stdin.
    let d = GeneratorSpec::parse("pit:cosine-hemisphere").unwrap();
    assert_eq!(d.canonical(), "pit:cosine-hemisphere@mt19937");
    assert!(
        GeneratorSpec::parse("pit:uniform-sphere@stdin:u64le")
            .unwrap()
            .reads_stdin()
    );
    // Bad parts are named.
    for (bad, says) in [
        ("pit:", "no sampler"),
        ("pit:@mt19937", "no sampler"),
        ("pit:nonsense@mt19937", "nonsense"),
        ("pit:cosine-hemisphere@mt1993", "mt1993"),
        (&"pit:cosine-hemisphere@".repeat(9), "nested"),
    ] {
        let e = GeneratorSpec::parse(bad).unwrap_err().to_string();
        assert!(e.contains(says), "{bad}: {e}");
    }
}
