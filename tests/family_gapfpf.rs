//! `gap16` and `fpf`: each passes good generators and fails a known-bad one at fixed seeds,
//! counts additively (shards merge exactly), works through views, refuses bad parameters by
//! name (exit 2 from the command line), matches its exact cell law against an independent
//! mpmath reference (`fixtures/scripts/gapfpf_reference.py`), and has a streaming form whose
//! state round-trips and absorbs.
//!
//! Fixed seeds, default bands (fail below 1e-10, suspect below 1e-3): a "passes" assertion on
//! a good generator has a false-alarm rate ≤ 2e-3 per check; the "fails" assertions are far
//! beyond the band (p-values quoted).

use crate::common::words;
use crate::common::{bin, stderr};
use crate::families::{assert_additive, assert_shards_merge, run};
use rngharness::check::fpf::{self, FpfCells};
use rngharness::check::gap16::{self, Cells};
use rngharness::check::stream::Accumulator;
use rngharness::check::{self, CheckParams};
use rngharness::outcome::Verdict;
use rngharness::stats::Bands;

fn log10_p(o: &rngharness::outcome::Outcome) -> f64 {
    o.p_value.unwrap().log10_p()
}

/// `run SPEC --check TEXT` exits 2 with a message naming `what`.
fn assert_refused(text: &str, what: &str) {
    let o = bin()
        .args(["run", "pcg32", "--check", text, "-q", "--json", "-"])
        .output()
        .unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{text}: {e}");
    assert!(e.contains(what), "{text}: {e}");
}

// ---------------------------------------------------------------------------------------------
// gap16

#[test]
fn gap16_cells_match_the_mpmath_reference() {
    // (a, b, B, s, Σ_{g=a}^{b−1} (B − g) p q^(g−1)) from fixtures/scripts/gapfpf_reference.py.
    let reference: [(u64, u64, u64, u32, f64); 10] = [
        (1, 2, 1048576, 16, 15.999984741210938),
        (607, 608, 1048576, 16, 15.843554755536168),
        (1023, 1024, 1048576, 16, 15.737053634616545),
        (1024, 1280, 1048576, 16, 4020.3038041038653),
        (65536, 81920, 1048576, 16, 79356.83550113524),
        (786432, 917504, 1048576, 16, 1.1534243768617984),
        (917504, 1048576, 1048576, 16, 0.061865113565759196),
        (3, 4, 4096, 8, 15.86361676454544),
        (2048, 2560, 4096, 8, 0.5372040907014805),
        (3584, 4096, 4096, 8, 0.00023665951358100285),
    ];
    for (a, b, block, s, want) in reference {
        let got = gap16::block_expectation(a, b, block, s);
        assert!(
            ((got - want) / want).abs() < 1e-11,
            "[{a}, {b}) B = {block} s = {s}: {got} against {want}"
        );
    }
    // The cells these are: the default binning's, and the last one is cut by the block.
    let c = Cells {
        fine: gap16::DEFAULT_FINE,
    };
    assert_eq!((c.lo(606), c.lo(607)), (607, 608));
    assert_eq!((c.lo(1023), c.lo(1024)), (1024, 1280));
    let e = gap16::block_expectations(c, 1 << 20, 16);
    assert!(e[c.of((1 << 20) - 1)] > 0.0 && e[c.of(1 << 20)] == 0.0);
}

#[test]
fn gap16_passes_good_generators() {
    for (spec, seed) in [("pcg32", 1), ("xoshiro256++", 2), ("mt19937", 3)] {
        let o = run(spec, seed, "gap16:n=2^24");
        assert_eq!(o.verdict, Verdict::Pass, "{spec}: {o:?}");
        let o = run(spec, seed, "gap16:n=2^24,r=16");
        assert_eq!(o.verdict, Verdict::Pass, "{spec} r=16: {o:?}");
    }
    // Through a view: 8-bit values (s defaults to the 8 bits there are).
    let o = run("pcg32", 4, "gap16:n=2^22,view=low=8");
    assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
    assert_eq!(o.figures["s"], 8);
}

#[test]
fn gap16_fails_the_low_lanes_of_power_of_two_lcgs() {
    // Bits 15 … 0 of an LCG mod 2^32 (ANSI C's bits 14 … 0) have period 2^16 (2^15): every
    // gap is the period.
    for (spec, text) in [
        ("ansic", "gap16:n=2^21,r=16"),
        ("lcg:m=2^32,a=1664525,c=1013904223", "gap16:n=2^21,r=16"),
    ] {
        let o = run(spec, 1, text);
        assert_eq!(o.verdict, Verdict::Fail, "{spec}: {o:?}");
        assert!(log10_p(&o) < -1000.0, "{spec}: {o:?}");
    }
    // ANSI C's top 16 bits at 2^26 words (p ≈ 1e-33 with the default fine range).
    let o = run("ansic", 1, "gap16:n=2^26");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
}

#[test]
fn gap16_counts_additively_through_views_and_shards() {
    assert_additive("pcg32", "gap16:n=2^16,block=2^14,s=10");
    assert_additive("xoshiro256++", "gap16:n=2^15,block=2^12,view=low=8");
    assert_shards_merge("ansic", "gap16:n=2^21,r=16");
}

#[test]
fn gap16_refuses_bad_parameters_by_name() {
    for (text, what) in [
        ("gap16:s=0", "gap16: s"),
        ("gap16:s=17", "gap16: s"),
        ("gap16:fine=1", "gap16: fine"),
        ("gap16:fine=17", "gap16: fine"),
        ("gap16:block=2^19,s=16", "gap16: block"),
        ("gap16:block=2^32", "gap16: block"),
        ("gap16:n=2^19", "gap16: n"),
        ("gap16:r=64", "gap16: r"),
        ("gap16:k=1", "k"),
    ] {
        assert_refused(text, what);
    }
    // A block too small for the bits a view leaves is skipped, not judged; so is r = 31.
    let o = run("pcg32", 1, "gap16:n=2^20,block=2^12,view=low=12");
    assert!(matches!(o.verdict, Verdict::Skipped { .. }), "{o:?}");
    let o = run("pcg32", 1, "gap16:n=2^20,s=16,r=20");
    assert!(matches!(o.verdict, Verdict::Skipped { .. }), "{o:?}");
}

// ---------------------------------------------------------------------------------------------
// fpf

#[test]
fn fpf_passes_good_generators() {
    for (spec, seed) in [("pcg32", 1), ("xoshiro256++", 2), ("mt19937", 3)] {
        for text in ["fpf:n=2^22", "fpf:n=2^22,m=4,r=8", "fpf:n=2^20,view=low=12"] {
            let o = run(spec, seed, text);
            assert_eq!(o.verdict, Verdict::Pass, "{spec} {text}: {o:?}");
        }
    }
}

#[test]
fn fpf_fails_the_low_bits_of_power_of_two_lcgs() {
    // RANDU's bits 14 … 0 (r = 16) have period 2^13 (bit k: 2^(k+1)): the mantissas of the
    // small values there come from a cycle of 2^13 words.
    let o = run("randu", 1, "fpf:n=2^22,r=16,m=4");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert!(log10_p(&o) < -100.0, "{o:?}");
}

#[test]
fn fpf_counts_additively_and_refuses_bad_parameters() {
    assert_additive("pcg32", "fpf:n=3000");
    assert_additive("xoshiro256++", "fpf:n=3000,m=3,view=low=10");
    assert_shards_merge("randu", "fpf:n=2^18,r=16,m=4");
    for (text, what) in [
        ("fpf:n=999", "fpf: n"),
        ("fpf:m=0", "fpf: m"),
        ("fpf:m=17", "fpf: m"),
        ("fpf:e=0", "fpf: e"),
        ("fpf:e=64", "fpf: e"),
        ("fpf:r=64", "fpf: r"),
        ("fpf:s=1", "s"),
    ] {
        assert_refused(text, what);
    }
    // More exponents than the bits allow, or fewer bits than m + 1: skipped.
    let o = run("pcg32", 1, "fpf:n=2^12,e=25");
    assert!(matches!(o.verdict, Verdict::Skipped { .. }), "{o:?}");
    let o = run("pcg32", 1, "fpf:n=2^12,view=low=8");
    assert!(matches!(o.verdict, Verdict::Skipped { .. }), "{o:?}");
    // The default cells of a 32-bit word: 24 exponents of 256 mantissas and the tail.
    let (id, p) = CheckParams::parse("fpf").unwrap();
    assert!(check::build(&id, &p).is_ok());
    let c = FpfCells {
        key_bits: 32,
        m: 8,
        e: 24,
    };
    assert_eq!(c.count(), 24 * 256 + 1);
}

// ---------------------------------------------------------------------------------------------
// The streaming forms

/// Feeding `w` in one go, or cut at `cut` with the state written and restored into a fresh
/// accumulator, ends in the same state and outcome.
fn assert_round_trip(make: fn(u32) -> Box<dyn Accumulator>, bits: u32, w: &[u64], cut: usize) {
    let mut whole = make(bits);
    whole.feed(w);
    let mut first = make(bits);
    first.feed(&w[..cut]);
    let state = first.state();
    let mut second = make(bits);
    second.restore(&state).unwrap();
    second.feed(&w[cut..]);
    assert_eq!(second.state(), whole.state());
    let bands = Bands::default();
    assert_eq!(
        second.evaluate(&bands).p_value,
        whole.evaluate(&bands).p_value
    );
    assert_eq!(second.words(), w.len() as u64);
}

#[test]
fn the_streaming_forms_round_trip_absorb_pass_and_fail() {
    let bands = Bands::default();
    let w = words("pcg32", 5, 3 << 20);
    assert_round_trip(gap16::accumulator, 32, &w, (1 << 20) + 12345);
    assert_round_trip(fpf::accumulator, 32, &w, 777);
    // Absorbing two shards' states (whole blocks each) sums their counts: the same outcome
    // as one accumulator over both stretches.
    for make in [gap16::accumulator, fpf::accumulator] {
        let (a, b) = w.split_at(2 << 20);
        let (mut sa, mut sb, mut one) = (make(32), make(32), make(32));
        sa.feed(a);
        sb.feed(b);
        one.feed(&w);
        let mut merged = make(32);
        merged.absorb(&sa.state()).unwrap();
        merged.absorb(&sb.state()).unwrap();
        assert_eq!(merged.words(), one.words());
        assert_eq!(
            merged.evaluate(&bands).p_value,
            one.evaluate(&bands).p_value
        );
        // A state of other parameters is refused.
        let mut other = make(8);
        assert!(other.restore(&sa.state()).is_err());
    }
    // Good words pass; the period-2^16 low half of an LCG mod 2^32 (as 16-bit words) fails
    // the gap test, and words with their low 20 bits cleared fail fpf (small values have
    // zero mantissas).
    for make in [gap16::accumulator, fpf::accumulator] {
        let mut a = make(32);
        a.feed(
            &words("xoshiro256++", 6, 1 << 22)
                .iter()
                .map(|x| x >> 32)
                .collect::<Vec<_>>(),
        );
        assert_eq!(a.evaluate(&bands).verdict, Verdict::Pass, "{}", a.id());
    }
    let mut g = gap16::accumulator(16);
    let lcg = words("lcg:m=2^32,a=1664525,c=1013904223", 7, 1 << 21);
    g.feed(&lcg.iter().map(|x| x & 0xFFFF).collect::<Vec<_>>());
    assert_eq!(g.evaluate(&bands).verdict, Verdict::Fail);
    let mut f = fpf::accumulator(32);
    f.feed(&w.iter().map(|x| x & !0xF_FFFF).collect::<Vec<_>>());
    assert_eq!(f.evaluate(&bands).verdict, Verdict::Fail);
    // Too few words: not run.
    let mut g = gap16::accumulator(32);
    g.feed(&w[..1000]);
    assert!(matches!(g.evaluate(&bands).verdict, Verdict::NotRun { .. }));
}
