//! `close-pairs`: exact counts on hand-placed points (the torus wrap, the strict radius), the
//! grid against every pair compared, passes good generators and fails lattice generators at
//! fixed seeds, counts additively (shards merge exactly), works through views, refuses bad
//! parameters by name (exit 2 from the command line), and has a streaming form that counts
//! what the fixed check counts over the same words and whose state round-trips and absorbs.
//! The null calibration is in `calibration_close_pairs.rs`.
//!
//! Fixed seeds, default bands (fail below 1e-10 on either tail, suspect below 1e-3): a
//! "passes" assertion on a good generator has a false-alarm rate ≤ 2e-3 per check; the
//! "fails" assertions are far beyond the band (p-values quoted).

use crate::common::words;
use crate::common::{bin, stderr};
use crate::families::{assert_additive, assert_shards_merge, run};
use rngharness::check::close_pairs::{self, Geometry, PairBlocks, Scratch, Search, count_block};
use rngharness::generator::Seed;
use rngharness::outcome::{Outcome, Verdict};
use rngharness::stats::Bands;

fn log10_tail(o: &Outcome) -> f64 {
    o.p_value.unwrap().ln_min_tail() / std::f64::consts::LN_10
}

/// `text` run on `spec` built with the exact seed `seed` (the words [`words`] gives).
fn run_exact(spec: &str, seed: u64, text: &str) -> Outcome {
    crate::common::run_check(spec, Seed::Exact(seed), text)
}

#[test]
fn hand_placed_points_give_their_exact_count() {
    // 8-bit coordinates, radius 3 (close: every circular distance ≤ 2).
    let geo = Geometry {
        t: 2,
        points: 5,
        c: 8,
        m: 3,
    };
    let points: [[u32; 2]; 5] = [
        [0, 0],
        [2, 254],   // (0, 0) across the wrap of y: distances 2, 2 — close
        [5, 0],     // 5 from (0, 0), 3 from (2, 254) in x: neither
        [255, 1],   // 1, 1 from (0, 0) across the wrap of x — close; (2, 254): 3 in x
        [128, 128], // far from all
    ];
    let coords: Vec<u32> = points.iter().flatten().copied().collect();
    let mut scratch = Scratch::default();
    for search in [
        Search { k: 0, g: 0 },
        Search { k: 1, g: 2 },
        Search { k: 2, g: 2 },
        Search { k: 2, g: 6 },
    ] {
        assert_eq!(
            count_block(&coords, &geo, search, &mut scratch),
            2,
            "{search:?}"
        );
    }
    // At the radius itself a pair is not close: (0, 0) and (3, 0) at m = 3, close at m = 4.
    let pair = [0u32, 0, 3, 0];
    assert_eq!(
        count_block(&pair, &geo, Search { k: 0, g: 0 }, &mut scratch),
        0
    );
    let wider = Geometry { m: 4, ..geo };
    assert_eq!(
        count_block(&pair, &wider, Search { k: 1, g: 2 }, &mut scratch),
        1
    );
    // Identical points at the largest coordinate, in three dimensions on 32 bits.
    let geo3 = Geometry {
        t: 3,
        points: 3,
        c: 32,
        m: 1,
    };
    let same = [u32::MAX, 7, 0, u32::MAX, 7, 0, 0, 7, 0];
    assert_eq!(
        count_block(&same, &geo3, Search { k: 0, g: 0 }, &mut scratch),
        1
    );
    // P(close) = ((2m − 1)/2^c)^t exactly: 25/65536, and λ = C(5, 2)·p.
    assert_eq!(geo.p(), 25.0 / 65536.0);
    assert_eq!(geo.lambda(), 10.0 * 25.0 / 65536.0);
}

#[test]
fn a_block_through_the_core_counts_the_grid_and_the_brute_force_alike() {
    // The core's own plan against every pair, on PCG32's words in four dimensions.
    let mut core = PairBlocks::new(4, 1 << 12, 32, 64.0);
    assert!(core.search.k > 0, "{:?}", core.search);
    let w = words("pcg32", 3, (4 << 12) * 3);
    core.feed(&w);
    assert_eq!(core.blocks, 3);
    let mut slow = 0;
    let mut scratch = Scratch::default();
    for block in w.chunks(4 << 12) {
        let coords: Vec<u32> = block.iter().map(|&x| x as u32).collect();
        slow += count_block(&coords, &core.geo, Search { k: 0, g: 0 }, &mut scratch);
    }
    assert_eq!(core.pairs, slow);
    assert!(slow > 100, "{slow}");
}

#[test]
fn close_pairs_pass_good_generators() {
    for (spec, seed) in [("pcg32", 1), ("xoshiro256++", 2), ("mt19937", 3)] {
        for text in [
            "close-pairs:n=2^20",
            "close-pairs:n=2^20,t=2,points=2^18",
            "close-pairs:n=2^18,t=5,points=2^14,lambda=16",
        ] {
            let o = run(spec, seed, text);
            assert_eq!(o.verdict, Verdict::Pass, "{spec} {text}: {o:?}");
        }
    }
    // Through views: 8-bit words three to a coordinate, 16-bit halves two.
    let o = run("pcg32", 4, "close-pairs:n=2^18,view=low=8");
    assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
    assert_eq!(
        (
            o.figures["words_per_coordinate"].as_u64(),
            o.figures["coordinate_bits"].as_u64()
        ),
        (Some(3), Some(24))
    );
    let o = run("xoshiro256++", 5, "close-pairs:n=2^18,view=halves");
    assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
}

#[test]
fn close_pairs_fail_lattice_generators() {
    // RANDU's points of three words lie on 15 planes: 35 018 close pairs where 512 are
    // expected at the defaults (log10 p ≈ −49 300); at 2^18 points, ≈ 2200 for 32.
    let o = run("randu", 1, "close-pairs:n=2^18");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert!(log10_tail(&o) < -1000.0, "{o:?}");
    // MINSTD's and ANSI C's two-dimensional lattices keep their points apart: no close pair
    // in blocks of 2^18 points (130 and 128 expected at 2^22 points, log10 p ≈ −56; at 2^20
    // points 32 expected, p = e^−32 ≈ 1e-14).
    for spec in ["minstd", "ansic"] {
        let o = run(spec, 1, "close-pairs:n=2^20,t=2,points=2^18");
        assert_eq!(o.verdict, Verdict::Fail, "{spec}: {o:?}");
        assert_eq!(o.figures["pairs"].as_u64(), Some(0), "{spec}: {o:?}");
    }
}

#[test]
fn close_pairs_count_additively_and_refuse_bad_parameters() {
    assert_additive("pcg32", "close-pairs:n=2^13,points=2^10");
    assert_additive(
        "xoshiro256++",
        "close-pairs:n=3000,points=2^10,t=4,view=low=12",
    );
    assert_shards_merge("randu", "close-pairs:n=2^16,points=2^13");
    for (text, what) in [
        ("close-pairs:t=1", "close-pairs: t"),
        ("close-pairs:t=9", "close-pairs: t"),
        ("close-pairs:points=1000", "close-pairs: points"),
        ("close-pairs:points=2^21", "close-pairs: points"),
        ("close-pairs:lambda=0", "close-pairs: lambda"),
        ("close-pairs:points=2^12,lambda=5", "close-pairs: lambda"),
        ("close-pairs:n=2^15", "close-pairs: n"),
        ("close-pairs:r=64", "close-pairs: r"),
        ("close-pairs:d=1", "d"),
    ] {
        let o = bin()
            .args(["run", "pcg32", "--check", text, "-q", "--json", "-"])
            .output()
            .unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{text}: {e}");
        assert!(e.contains(what), "{text}: {e}");
    }
    // r = 32 leaves no bits of a 32-bit word, and the quotient of MINSTD no bits at r = 23:
    // skipped.
    for (spec, text) in [
        ("pcg32", "close-pairs:n=2^16,r=32"),
        ("minstd", "close-pairs:n=2^16,r=23"),
    ] {
        let o = run(spec, 1, text);
        assert!(
            matches!(o.verdict, Verdict::Skipped { .. }),
            "{spec}: {o:?}"
        );
    }
    let o = run("minstd", 1, "close-pairs:n=2^16,r=22");
    assert_eq!(o.figures["coordinate_bits"].as_u64(), Some(20), "{o:?}");
}

// ---------------------------------------------------------------------------------------------
// The streaming form

#[test]
fn the_streaming_form_counts_what_the_check_counts() {
    // The accumulator's shape is the check's `points=2^14,t=3,lambda=4`; on 32-bit words
    // (PCG32) and on the top halves of 64-bit ones (xoshiro256++) both read the same values.
    let bands = Bands::default();
    for (spec, bits) in [("pcg32", 32), ("xoshiro256++", 64)] {
        let o = run_exact(spec, 9, "close-pairs:n=2^17,points=2^14,lambda=4");
        let mut a = close_pairs::accumulator(bits);
        a.feed(&words(spec, 9, 3 << 17));
        let e = a.evaluate(&bands);
        assert_eq!(e.figures["pairs"], o.figures["pairs"], "{spec}");
        assert_eq!(
            e.figures["expected_pairs"], o.figures["expected_pairs"],
            "{spec}"
        );
        assert_eq!(e.p_value, o.p_value, "{spec}");
        assert_eq!(e.verdict, Verdict::Pass, "{spec}: {e:?}");
    }
}

#[test]
fn the_streaming_form_round_trips_absorbs_passes_and_fails() {
    let bands = Bands::default();
    let w = words("pcg32", 5, 7 << 14);
    // Same words, any cut: bitwise the same state; a restored state goes on exactly.
    let mut whole = close_pairs::accumulator(32);
    whole.feed(&w);
    for cut in [1, 777, 3 << 14, (3 << 14) + 1] {
        let mut first = close_pairs::accumulator(32);
        first.feed(&w[..cut]);
        let mut cuts = close_pairs::accumulator(32);
        cuts.feed(&w[..cut]);
        cuts.feed(&w[cut..]);
        assert_eq!(cuts.state(), whole.state(), "cut {cut}");
        let mut second = close_pairs::accumulator(32);
        second.restore(&first.state()).unwrap();
        second.feed(&w[cut..]);
        assert_eq!(second.state(), whole.state(), "cut {cut}");
        assert_eq!(
            second.evaluate(&bands).p_value,
            whole.evaluate(&bands).p_value
        );
        assert_eq!(second.words(), w.len() as u64);
    }
    // Absorbing two shards' states sums their whole blocks.
    let (a, b) = w.split_at(3 << 14);
    let (mut sa, mut sb) = (close_pairs::accumulator(32), close_pairs::accumulator(32));
    sa.feed(a);
    sb.feed(b);
    let mut merged = close_pairs::accumulator(32);
    merged.absorb(&sa.state()).unwrap();
    merged.absorb(&sb.state()).unwrap();
    let mut one = close_pairs::accumulator(32);
    one.feed(&w[..6 << 14]);
    assert_eq!(
        merged.evaluate(&bands).figures["pairs"],
        one.evaluate(&bands).figures["pairs"]
    );
    // A state of other parameters (8-bit words: 24-bit coordinates) is refused, with or
    // without a block in progress.
    let mut partial = close_pairs::accumulator(32);
    partial.feed(&w[..1000]);
    for state in [sa.state(), partial.state()] {
        let mut other = close_pairs::accumulator(8);
        assert!(other.restore(&state).is_err());
    }
    // Too few words: not run. RANDU's triples fail; 8-bit words of PCG32 pass.
    let mut short = close_pairs::accumulator(32);
    short.feed(&w[..1000]);
    assert!(matches!(
        short.evaluate(&bands).verdict,
        Verdict::NotRun { .. }
    ));
    let mut randu = close_pairs::accumulator(32);
    randu.feed(&words("randu", 1, 3 << 16));
    assert_eq!(randu.evaluate(&bands).verdict, Verdict::Fail);
    let mut bytes = close_pairs::accumulator(8);
    bytes.feed(
        &words("pcg32", 6, 9 << 16)
            .iter()
            .map(|x| x & 0xFF)
            .collect::<Vec<_>>(),
    );
    assert_eq!(bytes.evaluate(&bands).verdict, Verdict::Pass);
}
