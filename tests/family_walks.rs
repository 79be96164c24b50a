//! `random-walk` and `sum-collector` (TestU01's `swalk_RandomWalk1` and
//! `svaria_SumCollector`): their exact laws against exact rationals
//! (`fixtures/scripts/walk_laws.py`), both ways on generators (good ones pass, known-bad ones
//! fail, with the p-values quoted), additive counts and sharded runs, clear errors on bad
//! parameters, and their streaming forms (a state restores exactly, two halves absorbed are
//! one run, a good stream passes, a bad one fails).
//!
//! Fixed seeds, default bands (fail below 1e-10 on either tail, suspect below 1e-3): a "passes"
//! assertion on a good generator has a false-alarm rate ≤ 2e-3 per check (the seeds below
//! pass); a "fails" assertion on a known-bad one is far beyond the band.

use crate::common::words;
use crate::common::{bin, run_in, stderr};
use crate::families::{assert_additive, assert_shards_merge, run};
use rngharness::check::stream::Accumulator;
use rngharness::check::{self, CheckInput, CheckParams, NoProgress, random_walk, sum_collector};
use rngharness::generator::{Generator, Seed, UniformMap};
use rngharness::outcome::{Outcome, Verdict};
use rngharness::spec::GeneratorSpec;
use rngharness::stats::Bands;

fn log10_p(o: &Outcome) -> f64 {
    o.p_value.unwrap().log10_p()
}

fn log10_min_tail(o: &Outcome) -> f64 {
    o.p_value.unwrap().ln_min_tail() / std::f64::consts::LN_10
}

/// A deliberately broken control: PCG32 whose top bit, when 0, is set when the low 5 bits
/// of another word are 0 — P(top bit = 1) = 1/2 + 1/64, every other bit fair.
struct LeaningTopBit {
    inner: Box<dyn Generator>,
}

impl Generator for LeaningTopBit {
    fn name(&self) -> String {
        "leaning-top-bit".into()
    }
    fn bits(&self) -> u32 {
        32
    }
    fn range(&self) -> (u64, u64) {
        (0, u32::MAX as u64)
    }
    fn uniform_map(&self) -> UniformMap {
        UniformMap::TopBits { bits: 32 }
    }
    fn next_word(&mut self) -> Option<u64> {
        let (a, b) = (self.inner.next_word()?, self.inner.next_word()?);
        Some(if b & 31 == 0 { a | 1 << 31 } else { a })
    }
}

/// `text` run on the leaning control.
fn run_leaning(text: &str) -> Outcome {
    let inner = GeneratorSpec::parse("pcg32")
        .unwrap()
        .build(Seed::Exact(7))
        .unwrap();
    let mut g = LeaningTopBit { inner };
    let (id, p) = CheckParams::parse(text).unwrap();
    let c = check::build(&id, &p).unwrap();
    let s = GeneratorSpec::parse("pcg32").unwrap();
    let mut input = CheckInput {
        spec: &s,
        generator: &mut g,
        seed: None,
        run_samples: c.words_needed(),
        bands: Bands::default(),
        progress: &NoProgress,
    };
    c.run(&mut input).unwrap()
}

/// `run pcg32 --check TEXT`: the exit code and stderr.
fn refused(text: &str) -> (Option<i32>, String) {
    let o = bin()
        .args(["run", "pcg32", "--check", text, "-q"])
        .output()
        .unwrap();
    (o.status.code(), stderr(&o))
}

// ---------------------------------------------------------------------------------------------
// random-walk

#[test]
fn walk_laws_match_exact_rationals() {
    // fixtures/scripts/walk_laws.py: exact integers through mpmath (and every walk of length
    // ≤ 12 enumerated there; ≤ 16 in the unit test).
    let reference: [(usize, usize, f64); 15] = [
        (0, 500, 0.0252250181783608),
        (0, 450, 0.00016939724527711568),
        (0, 560, 1.8642776113082095e-05),
        (1, 0, 0.0252250181783608),
        (1, 30, 0.016090333129578815),
        (1, 120, 1.8642776113082095e-05),
        (2, 0, 0.0252250181783608),
        (2, 250, 0.0012719669424460203),
        (2, 500, 0.0252250181783608),
        (3, 0, 0.0252250181783608),
        (3, 20, 0.020781120064086153),
        (3, 80, 0.0008111032291057873),
        (4, 0, 0.0504500363567216),
        (4, 10, 0.04048644923304357),
        (4, 40, 0.0018915335341346906),
    ];
    let laws = random_walk::laws(1000);
    for (i, y, want) in reference {
        let got = laws[i][y];
        assert!(
            (got / want - 1.0).abs() < 1e-12,
            "{} = {y}: {got} vs {want}",
            random_walk::NAMES[i]
        );
    }
    for law in &laws {
        assert!((law.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn random_walk_passes_good_generators() {
    for (spec, seed) in [("pcg32", 1), ("xoshiro256++", 2), ("mt19937", 3)] {
        for text in [
            "random-walk:n=2^14",
            "random-walk:n=2^12,l=10000,s=15",
            "random-walk:n=2^14,l=50,s=5,r=20",
            "random-walk:n=4000,l=100,view=low=1",
        ] {
            let o = run(spec, seed, text);
            assert_eq!(o.verdict, Verdict::Pass, "{spec} {text}: {o:?}");
        }
    }
}

#[test]
fn random_walk_fails_the_low_bits_of_power_of_two_lcgs_and_a_leaning_bit() {
    // RANDU's and ANSI C's bits 10 … 0 have period ≤ 2^11 words: the walks repeat.
    for (spec, text, below) in [
        ("randu", "random-walk:n=2^14,r=21", -10_000.0),
        ("ansic", "random-walk:n=2^14,r=20", -1000.0),
        ("randu", "random-walk:n=2^14,view=low=1", -10_000.0),
        ("ansic", "random-walk:n=2^14,view=low=1", -10_000.0),
    ] {
        let o = run(spec, 1, text);
        assert_eq!(o.verdict, Verdict::Fail, "{spec} {text}: {o:?}");
        assert!(log10_p(&o) < below, "{spec} {text}: {o:?}");
    }
    // RANDU's bits 22 … 13 (r = 8): p ≈ 1e-70 at 2^14 walks, by H.
    let o = run("randu", 1, "random-walk:n=2^14,r=8");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    // A top bit with P(1) = 1/2 + 1/64: the final position drifts by 100/32 steps a walk.
    let o = run_leaning("random-walk:n=2^14");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert!(log10_p(&o) < -12.0, "{o:?}");
    assert_eq!(o.figures["worst"], "H", "{o:?}");
    // Their full words, and ANSI C's at r = 8, pass at this size.
    for (spec, text) in [
        ("randu", "random-walk:n=2^14"),
        ("ansic", "random-walk:n=2^14"),
        ("minstd", "random-walk:n=2^14"),
    ] {
        let o = run(spec, 1, text);
        assert_eq!(o.verdict, Verdict::Pass, "{spec} {text}: {o:?}");
    }
}

#[test]
fn random_walk_counts_additively_through_views_and_shards() {
    assert_additive("pcg32", "random-walk:n=3000,l=100");
    assert_additive("xoshiro256++", "random-walk:n=3000,l=64,s=7,view=low=20");
    assert_additive("ansic", "random-walk:n=3000,l=30,view=low=1");
    assert_shards_merge("ansic", "random-walk:n=2^12,r=20");
    assert_shards_merge("pcg32", "random-walk:n=2^12,l=200,view=fold=8");
}

#[test]
fn random_walk_refuses_bad_parameters_by_name() {
    for (text, says) in [
        ("random-walk:l=5", "random-walk: l"),
        ("random-walk:l=2", "random-walk: l"),
        ("random-walk:l=2^17", "random-walk: l"),
        ("random-walk:n=999", "random-walk: n"),
        ("random-walk:s=0", "random-walk: s"),
        ("random-walk:s=65", "random-walk: s"),
        ("random-walk:r=64", "random-walk: r"),
        ("random-walk:L=100", "unknown parameter"),
        ("random-walk:n=ten", "random-walk: n"),
    ] {
        let (code, err) = refused(text);
        assert_eq!(code, Some(2), "{text}: {err}");
        assert!(err.contains(says), "{text}: {err}");
    }
    // More bits than the words have: skipped as not applicable, not judged.
    let o = run("pcg32", 1, "random-walk:n=1000,s=20,r=20");
    assert!(matches!(o.verdict, Verdict::Skipped { .. }), "{o:?}");
}

/// Feed `w` to a fresh accumulator in blocks of `cut` words.
fn fed(
    make: fn(u32) -> Box<dyn Accumulator>,
    bits: u32,
    w: &[u64],
    cut: usize,
) -> Box<dyn Accumulator> {
    let mut a = make(bits);
    for block in w.chunks(cut) {
        a.feed(block);
    }
    a
}

/// The streaming form's state does not depend on the blocks, restores exactly through JSON
/// text, and two halves cut at `cut` absorbed into a fresh accumulator judge as one run.
fn assert_stream_exact(make: fn(u32) -> Box<dyn Accumulator>, w: &[u64], cut: usize) {
    let bands = Bands::default();
    let whole = fed(make, 32, w, w.len());
    for block in [1usize, 7, 4096] {
        assert_eq!(
            fed(make, 32, w, block).state(),
            whole.state(),
            "blocks of {block}"
        );
    }
    let (a, b) = w.split_at(w.len() / 3 + 5);
    let first = fed(make, 32, a, a.len());
    let text = serde_json::to_string(&first.state()).unwrap();
    let mut resumed = make(32);
    resumed
        .restore(&serde_json::from_str(&text).unwrap())
        .unwrap();
    resumed.feed(b);
    assert_eq!(resumed.state(), whole.state());
    assert_eq!(resumed.evaluate(&bands), whole.evaluate(&bands));
    // Two halves cut where no unit is in progress.
    let (a, b) = w.split_at(cut);
    let mut merged = make(32);
    merged.absorb(&fed(make, 32, a, a.len()).state()).unwrap();
    merged.absorb(&fed(make, 32, b, b.len()).state()).unwrap();
    assert_eq!(merged.state()["counts"], whole.state()["counts"]);
    assert_eq!(merged.words(), whole.words());
    assert_eq!(merged.evaluate(&bands), whole.evaluate(&bands));
    // A state of other parameters is refused, naming the checkpoint.
    let e = make(32)
        .restore(&serde_json::json!({"counts": [1, 2]}))
        .unwrap_err();
    assert!(e.to_string().contains("checkpoint state"), "{e}");
    let mut bad = whole.state();
    bad["words"] = "x".into();
    assert!(make(32).restore(&bad).is_err());
}

#[test]
fn the_streaming_walk_is_exact_and_judges_both_ways() {
    let bands = Bands::default();
    // 2^17 32-bit words: 4096 walks of 1024 steps (32 words each); the cut is at a walk's
    // end.
    let w = words("pcg32", 3, (1 << 17) + 11);
    assert_stream_exact(random_walk::accumulator, &w, 32 * 1500);
    let o = fed(random_walk::accumulator, 32, &w, 65_536).evaluate(&bands);
    assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
    let w64 = words("xoshiro256++", 4, 1 << 17);
    let o = fed(random_walk::accumulator, 64, &w64, 65_536).evaluate(&bands);
    assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
    // Too few walks: not run.
    let o = fed(random_walk::accumulator, 32, &w[..1000], 1000).evaluate(&bands);
    assert!(matches!(o.verdict, Verdict::NotRun { .. }), "{o:?}");
    // The low byte of RANDU's words (period 2^8 in its top bit): the walks repeat.
    let low: Vec<u64> = words("randu", 5, 1 << 17)
        .iter()
        .map(|x| x & 0xff)
        .collect();
    let o = fed(random_walk::accumulator, 8, &low, 65_536).evaluate(&bands);
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert!(log10_p(&o) < -100.0, "{o:?}");
}

// ---------------------------------------------------------------------------------------------
// sum-collector

#[test]
fn sum_collector_law_matches_exact_rationals() {
    // fixtures/scripts/walk_laws.py: the Irwin–Hall distribution function in exact rationals.
    let reference: [(f64, usize, f64); 15] = [
        (10.0, 11, 2.505210838544172e-08),
        (10.0, 15, 0.009833266744125706),
        (10.0, 20, 0.1533465508689912),
        (10.0, 21, 0.14631134361571738),
        (10.0, 25, 0.03745885551262393),
        (10.0, 30, 0.0010495414587912229),
        (10.0, 40, 1.7056466411209002e-08),
        (10.0, 50, 9.667010738033682e-15),
        (2.5, 1, 0.0),
        (2.5, 2, 0.0),
        (2.5, 3, 0.020833333333333332),
        (2.5, 4, 0.1796875),
        (2.5, 6, 0.2555121527777778),
        (2.5, 9, 0.0232028106743276),
        (2.5, 14, 1.9297234452313705e-05),
    ];
    for (g, m, want) in reference {
        let got = sum_collector::law(g).unwrap()[m - 1];
        if want == 0.0 {
            assert_eq!(got, 0.0, "g={g} N={m}");
        } else {
            assert!(
                (got / want - 1.0).abs() < 1e-12,
                "g={g} N={m}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn sum_collector_passes_good_generators() {
    for (spec, seed) in [
        ("pcg32", 1),
        ("xoshiro256++", 2),
        ("mt19937", 3),
        ("minstd", 4),
    ] {
        for text in [
            "sum-collector:n=2^18",
            "sum-collector:n=2^16,g=5,d=2",
            "sum-collector:n=2^16,g=1,r=8",
        ] {
            let o = run(spec, seed, text);
            assert_eq!(o.verdict, Verdict::Pass, "{spec} {text}: {o:?}");
        }
    }
    let o = run("pcg32", 5, "sum-collector:n=2^16,view=low=8");
    assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
    assert_eq!(o.figures["words_per_uniform"], 2, "{o:?}");
}

#[test]
fn sum_collector_fails_low_bits_and_a_leaning_bit() {
    // RANDU's bits 6 … 0 (r = 24; bit 0 is always 1, three words to a uniform) and
    // ANSI C's lowest byte (`low=8`: two bytes a uniform, of period 2^8 and 2^7 …).
    for (spec, text, below) in [
        ("randu", "sum-collector:n=2^18,r=24", -10_000.0),
        ("ansic", "sum-collector:n=2^18,r=20", -1000.0),
        ("ansic", "sum-collector:n=2^18,view=low=8", -10_000.0),
        ("randu", "sum-collector:n=2^18,r=12", -100.0),
    ] {
        let o = run(spec, 1, text);
        assert_eq!(o.verdict, Verdict::Fail, "{spec} {text}: {o:?}");
        assert!(log10_p(&o) < below, "{spec} {text}: {o:?}");
    }
    // A top bit with P(1) = 1/2 + 1/64 raises the mean of u by 1/128.
    let o = run_leaning("sum-collector:n=2^16");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert!(log10_min_tail(&o) < -20.0, "{o:?}");
    // Their full words pass.
    for spec in ["randu", "ansic"] {
        let o = run(spec, 1, "sum-collector:n=2^18");
        assert_eq!(o.verdict, Verdict::Pass, "{spec}: {o:?}");
    }
}

#[test]
fn sum_collector_runs_whole_in_a_sharded_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let base = ["run", "pcg32", "--check", "sum-collector:n=2^14", "-q"];
    let one = run_in(d, &[&base[..], &["--json", "one.json"]].concat());
    for i in 0..2 {
        let (shard, name) = (format!("{i}/2"), format!("s{i}.json"));
        let o = run_in(
            d,
            &[&base[..], &["--shard", &shard, "--json", &name]].concat(),
        );
        assert!(o.status.code().is_some(), "{}", stderr(&o));
    }
    let merged = run_in(d, &["merge", "--json", "merged.json", "s0.json", "s1.json"]);
    assert_eq!(
        merged.status.code(),
        one.status.code(),
        "{}",
        stderr(&merged)
    );
    let read = |n: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(d.join(n)).unwrap()).unwrap()
    };
    let row = |j: &serde_json::Value| j["generators"][0]["checks"][0].clone();
    let (a, b) = (row(&read("one.json")), row(&read("merged.json")));
    assert_eq!(a["p_value"], b["p_value"]);
    assert_eq!(b["shard"]["rule"], "whole", "{b}");
}

#[test]
fn sum_collector_refuses_bad_parameters_by_name() {
    for (text, says) in [
        ("sum-collector:g=0", "sum-collector: g"),
        ("sum-collector:g=17", "sum-collector: g"),
        ("sum-collector:g=33,d=2", "sum-collector: g"),
        ("sum-collector:d=0", "sum-collector: d"),
        ("sum-collector:d=2^17", "sum-collector: d"),
        ("sum-collector:n=999", "sum-collector: n"),
        ("sum-collector:r=64", "sum-collector: r"),
        ("sum-collector:k=3", "unknown parameter"),
    ] {
        let (code, err) = refused(text);
        assert_eq!(code, Some(2), "{text}: {err}");
        assert!(err.contains(says), "{text}: {err}");
    }
    // MINSTD's bits of u = x/m after r = 16 are too few for the continuous law: skipped.
    let o = run("minstd", 1, "sum-collector:n=2^20,r=16");
    assert!(matches!(o.verdict, Verdict::Skipped { .. }), "{o:?}");
}

#[test]
fn the_streaming_sum_collector_is_exact_and_judges_both_ways() {
    let bands = Bands::default();
    let w = words("pcg32", 3, (1 << 17) + 11);
    // A cut where no sample is in progress: after the word that ends a sample.
    let mut a = sum_collector::accumulator(32);
    let mut cut = 40_000;
    a.feed(&w[..cut]);
    while a.state()["sample"]["uniforms"] != 0 {
        a.feed(&w[cut..cut + 1]);
        cut += 1;
    }
    assert_stream_exact(sum_collector::accumulator, &w, cut);
    let o = fed(sum_collector::accumulator, 32, &w, 65_536).evaluate(&bands);
    assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
    let w64 = words("xoshiro256++", 4, 1 << 17);
    let o = fed(sum_collector::accumulator, 64, &w64, 65_536).evaluate(&bands);
    assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
    let bytes: Vec<u64> = w64.iter().map(|x| x >> 56).collect();
    let o = fed(sum_collector::accumulator, 8, &bytes, 65_536).evaluate(&bands);
    assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
    // Too few samples: not run.
    let o = fed(sum_collector::accumulator, 32, &w[..1000], 1000).evaluate(&bands);
    assert!(matches!(o.verdict, Verdict::NotRun { .. }), "{o:?}");
    // The low byte of ANSI C's words, four to a uniform: far from the law.
    let low: Vec<u64> = words("ansic", 5, 1 << 18)
        .iter()
        .map(|x| x & 0xff)
        .collect();
    let o = fed(sum_collector::accumulator, 8, &low, 65_536).evaluate(&bands);
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
}
