//! The check families used through `--check ID` and kept out of the profiles (`hwd`): each
//! passes good generators and fails a known-bad one at fixed seeds, counts additively (two
//! consecutive shares of a stream add up to the tally of the whole, so shards merge exactly),
//! works through a view and in a sharded run, and refuses sizes outside its law's regime by
//! name.
//!
//! Fixed seeds, default bands (fail below 1e-10 on either tail, suspect below 1e-3): a "passes"
//! assertion on a good generator has a false-alarm rate ≤ 2e-3 per check (the seeds below
//! pass); a "fails" assertion on a known-bad one is far beyond the band (p-values quoted).

use crate::common::{run_in, stderr};
use rngharness::check::{self, Check, CheckInput, CheckParams, Counted, NoProgress};
use rngharness::generator::Seed;
use rngharness::outcome::{Outcome, Verdict};
use rngharness::spec::GeneratorSpec;
use rngharness::stats::Bands;
use rngharness::tally::Tally;

fn build(text: &str) -> Box<dyn Check> {
    let (id, params) = CheckParams::parse(text).unwrap();
    check::build(&id, &params).unwrap_or_else(|e| panic!("{text}: {e}"))
}

/// `text` run on `spec` seeded with `seed`.
pub(crate) fn run(spec: &str, seed: u64, text: &str) -> Outcome {
    crate::common::run_check(spec, Seed::Derived(seed), text)
}

fn log10_p(o: &Outcome) -> f64 {
    o.p_value.unwrap().log10_p()
}

/// The tally of all `units` of `text` on `spec` equals the sum of the tallies of its first
/// `units/3` units and the rest, counted one after the other from one generator; the check
/// judges the sum as its own run does.
pub(crate) fn assert_additive(spec: &str, text: &str) {
    let c = build(text);
    let s = GeneratorSpec::parse(spec).unwrap();
    let tally = |parts: &[u64]| -> Tally {
        let mut g = s.build(Seed::Derived(77)).unwrap();
        let mut total: Option<Tally> = None;
        for &units in parts {
            let mut input = CheckInput {
                spec: &s,
                generator: g.as_mut(),
                seed: Some(77),
                run_samples: c.words_needed(),
                bands: Bands::default(),
                progress: &NoProgress,
            };
            let Counted::Tally(t) = c.count(&mut input, units).unwrap() else {
                panic!("{text}: no tally");
            };
            match &mut total {
                None => total = Some(t),
                Some(sum) => sum.add(&t).unwrap(),
            }
        }
        total.unwrap()
    };
    let mut g = s.build(Seed::Derived(77)).unwrap();
    let split = c.split(g.as_mut()).expect("additive");
    let whole = tally(&[split.units]);
    let third = split.units / 3;
    assert!(third > 0, "{text}: too few units to cut");
    assert_eq!(tally(&[third, split.units - third]), whole, "{text}");
    assert_eq!(whole.units, split.units);
    assert_eq!(whole.words, split.units * split.words_per_unit);
    // The sum is judged as one run is.
    let mut input = CheckInput {
        spec: &s,
        generator: g.as_mut(),
        seed: Some(77),
        run_samples: c.words_needed(),
        bands: Bands::default(),
        progress: &NoProgress,
    };
    let judged = c.judge(&mut input, &whole).unwrap();
    let once = run(spec, 77, text);
    assert_eq!(judged.p_value, once.p_value, "{text}");
    assert_eq!(judged.verdict, once.verdict, "{text}");
}

/// Two shards of `run SPEC --check TEXT` merged give the one-process row's verdict and p.
pub(crate) fn assert_shards_merge(spec: &str, text: &str) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let base = ["run", spec, "--check", text, "-q"];
    let one = run_in(d, &[&base[..], &["--json", "one.json"]].concat());
    let code = one.status.code();
    let mut names = Vec::new();
    for i in 0..2 {
        let name = format!("s{i}.json");
        let shard = format!("{i}/2");
        let o = run_in(
            d,
            &[&base[..], &["--shard", &shard, "--json", &name]].concat(),
        );
        assert!(o.status.code().is_some(), "{}", stderr(&o));
        names.push(name);
    }
    let mut m = vec!["merge", "--json", "merged.json"];
    m.extend(names.iter().map(String::as_str));
    let merged = run_in(d, &m);
    assert_eq!(merged.status.code(), code, "{}", stderr(&merged));
    let read = |n: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(d.join(n)).unwrap()).unwrap()
    };
    let row = |j: &serde_json::Value| j["generators"][0]["checks"][0].clone();
    let (a, b) = (row(&read("one.json")), row(&read("merged.json")));
    assert_eq!(a["verdict"], b["verdict"], "{text}");
    assert_eq!(a["p_value"], b["p_value"], "{text}");
    assert_eq!(b["shard"]["rule"], "sum", "{text}: {b}");
}

// ---------------------------------------------------------------------------------------------
// hwd

#[test]
fn hwd_passes_good_generators() {
    for (spec, seed) in [
        ("pcg32", 1),
        ("xoshiro256++", 2),
        ("mt19937", 3),
        ("mt19937-64", 4),
    ] {
        for t in [0, 1] {
            let o = run(spec, seed, &format!("hwd:n=2^22,t={t}"));
            assert_eq!(o.verdict, Verdict::Pass, "{spec} t={t}: {o:?}");
        }
    }
}

#[test]
fn hwd_fails_the_unscrambled_linear_engines_on_their_full_words() {
    // xorshift64: the weight of a word follows that of the word before (coefficient
    // 00000002, z ≈ 14); xorshift32 likewise (z ≈ 7.4 at 2^22); RANDU's weights by far.
    for (spec, below) in [
        ("xorshift64", -30.0),
        ("xorshift32", -8.0),
        ("randu", -1000.0),
    ] {
        let o = run(spec, 1, "hwd:n=2^22");
        assert_eq!(o.verdict, Verdict::Fail, "{spec}: {o:?}");
        assert!(log10_p(&o) < below, "{spec}: {o:?}");
    }
    let o = run("xorshift64", 1, "hwd:n=2^22");
    assert_eq!(o.figures["worst_coefficient"], "00000002");
}

#[test]
#[ignore = "2^28 words of xorshift128+ (≈ 2 s in release, a minute in a debug build): cargo test --release --test tests hwd -- --ignored"]
fn hwd_fails_xorshift128_plus_on_its_full_words() {
    // The `+` scrambler hides the low bits' linearity from rank tests on full words, not the
    // transitions' weights at lags 1 and 2 (the authors' faulty signature 00000012).
    let o = run("xorshift128+", 1, "hwd:n=2^28");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert_eq!(o.figures["worst_coefficient"], "00000012");
    let o = run("xoshiro256++", 1, "hwd:n=2^28");
    assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
}

#[test]
fn hwd_counts_additively_through_views_and_shards() {
    assert_additive("pcg32", "hwd:n=2^18,k=4");
    assert_additive("xorshift64", "hwd:n=2^18,k=3,t=0");
    assert_additive("xoshiro256++", "hwd:n=2^18,k=3,view=low=16");
    assert_shards_merge("xorshift32", "hwd:n=2^20,k=4");
    assert_shards_merge("mt19937", "hwd:n=2^19,k=3,view=fold=8");
}

#[test]
fn hwd_refuses_sizes_outside_its_regime_by_name() {
    // k = 8 on 64-bit words needs about 4·10^6 words for the rarest signature to expect 100.
    let c = build("hwd:n=2^20");
    let s = GeneratorSpec::parse("xoshiro256++").unwrap();
    let mut g = s.build(Seed::Derived(1)).unwrap();
    let mut input = CheckInput {
        spec: &s,
        generator: g.as_mut(),
        seed: Some(1),
        run_samples: 0,
        bands: Bands::default(),
        progress: &NoProgress,
    };
    let e = c.run(&mut input).unwrap_err().to_string();
    assert!(e.contains("hwd: n") && e.contains("n ≥"), "{e}");
    for bad in [
        "hwd:k=13", "hwd:k=0", "hwd:t=2", "hwd:s=1", "hwd:n=0", "hwd:q=1",
    ] {
        let (id, p) = CheckParams::parse(bad).unwrap();
        assert!(check::build(&id, &p).is_err(), "{bad}");
    }
    // Fewer than 2 bits left: skipped as not applicable.
    let o = run("xoshiro256++", 1, "hwd:n=2^20,r=63");
    assert!(matches!(o.verdict, Verdict::Skipped { .. }), "{o:?}");
}

// ---------------------------------------------------------------------------------------------
// runs

#[test]
fn runs_pass_good_generators() {
    for (spec, seed) in [("pcg32", 1), ("xoshiro256++", 2), ("mt19937", 3)] {
        for down in [0, 1] {
            let o = run(spec, seed, &format!("runs:n=2^18,down={down}"));
            assert_eq!(o.verdict, Verdict::Pass, "{spec} down={down}: {o:?}");
        }
    }
}

#[test]
fn runs_refuse_bad_sizes_and_skip_tied_keys() {
    for bad in ["runs:n=999", "runs:down=2", "runs:k=1"] {
        let (id, p) = CheckParams::parse(bad).unwrap();
        assert!(check::build(&id, &p).is_err(), "{bad}");
    }
    // 8-bit keys tie every 256 words: the continuous law does not hold, so not applicable.
    let o = run("pcg32", 1, "runs:n=2^16,view=low=8");
    assert!(matches!(o.verdict, Verdict::Skipped { .. }), "{o:?}");
}

/// A deliberately broken control: PCG32 with every pair of words put in increasing order —
/// each word is uniform, but a run up is at least 2 long whenever it starts on a pair.
struct SortedPairs {
    inner: Box<dyn rngharness::generator::Generator>,
    held: Option<u64>,
}

impl rngharness::generator::Generator for SortedPairs {
    fn name(&self) -> String {
        "sorted-pairs".into()
    }
    fn bits(&self) -> u32 {
        32
    }
    fn range(&self) -> (u64, u64) {
        (0, u32::MAX as u64)
    }
    fn uniform_map(&self) -> rngharness::generator::UniformMap {
        rngharness::generator::UniformMap::TopBits { bits: 32 }
    }
    fn next_word(&mut self) -> Option<u64> {
        if let Some(w) = self.held.take() {
            return Some(w);
        }
        let (a, b) = (self.inner.next_word()?, self.inner.next_word()?);
        self.held = Some(a.max(b));
        Some(a.min(b))
    }
}

#[test]
fn runs_fail_randu_s_low_bits() {
    // Bits 14 … 0 of RANDU's words (r = 16) have period 2^13: 10^4 runs read 2^15 words, so
    // the run lengths repeat and their counts are far from multinomial.
    let o = run("randu", 1, "runs:n=10000,r=16");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert!(log10_p(&o) < -100.0, "{o:?}");
    // Bits 22 … 0 (r = 8) at 2^21 runs: no longer periodic, still not uniform in order.
    let o = run("randu", 1, "runs:n=2^21,r=8");
    assert_ne!(o.verdict, Verdict::Pass, "{o:?}");
}

#[test]
fn runs_fail_a_control_with_sorted_pairs() {
    let inner = GeneratorSpec::parse("pcg32")
        .unwrap()
        .build(Seed::Exact(7))
        .unwrap();
    let mut g = SortedPairs { inner, held: None };
    let c = build("runs:n=2^16");
    let s = GeneratorSpec::parse("pcg32").unwrap();
    let mut input = CheckInput {
        spec: &s,
        generator: &mut g,
        seed: None,
        run_samples: c.words_needed(),
        bands: Bands::default(),
        progress: &NoProgress,
    };
    let o = c.run(&mut input).unwrap();
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert!(log10_p(&o) < -100.0, "{o:?}");
}

// ---------------------------------------------------------------------------------------------
// autocorrelation

#[test]
fn autocorrelation_passes_good_generators() {
    for (spec, seed) in [("pcg32", 1), ("xoshiro256++", 2), ("mt19937", 3)] {
        let o = run(spec, seed, "autocorrelation:n=2^18");
        assert_eq!(o.verdict, Verdict::Pass, "{spec}: {o:?}");
        let o = run(spec, seed, "autocorrelation:n=2^18,view=low=1,d=8");
        assert_eq!(o.verdict, Verdict::Pass, "{spec} low bit: {o:?}");
    }
}

#[test]
fn autocorrelation_fails_the_low_bits_of_power_of_two_lcgs() {
    // ANSI C's lowest bit alternates: every pair at lag 1 differs, none at lag 2.
    let o = run("ansic", 1, "autocorrelation:n=2^16,view=low=1,d=4");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert!(o.figures["z"][0].as_f64().unwrap() > 200.0, "{o:?}");
    assert!(o.figures["z"][1].as_f64().unwrap() < -200.0, "{o:?}");
    // RANDU's lowest bit is stuck at 1: no pair differs at any lag.
    let o = run("randu", 1, "autocorrelation:n=2^16,view=low=1,d=4");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert!(o.figures["z"][3].as_f64().unwrap() < -200.0, "{o:?}");
}

#[test]
fn autocorrelation_counts_additively_and_refuses_bad_lags() {
    assert_additive("pcg32", "autocorrelation:n=2^16,d=70");
    assert_additive("xoshiro256++", "autocorrelation:n=2^16,d=3,view=low=5");
    assert_shards_merge("ansic", "autocorrelation:n=2^16,d=2,view=low=3");
    for bad in [
        "autocorrelation:d=0",
        "autocorrelation:d=257",
        "autocorrelation:s=65",
    ] {
        let (id, p) = CheckParams::parse(bad).unwrap();
        assert!(check::build(&id, &p).is_err(), "{bad}");
    }
}

// ---------------------------------------------------------------------------------------------
// weight-distribution

#[test]
fn weight_distribution_passes_good_generators() {
    for (spec, seed) in [("pcg32", 1), ("xoshiro256++", 2), ("mt19937", 3)] {
        let o = run(spec, seed, "weight-distribution:n=2^12");
        assert_eq!(o.verdict, Verdict::Pass, "{spec}: {o:?}");
        let o = run(spec, seed, "weight-distribution:n=2^12,r=8,a=1,b=3,d=5");
        assert_eq!(o.verdict, Verdict::Pass, "{spec} r=8 [1/5, 3/5): {o:?}");
        let o = run(spec, seed, "weight-distribution:n=2^12,k=64,view=low=2");
        assert_eq!(o.verdict, Verdict::Pass, "{spec} low=2: {o:?}");
    }
}

#[test]
fn weight_distribution_fails_the_low_bits_of_power_of_two_lcgs() {
    // At r = 24 the top 3 bits of the 7 left repeat every 2^7 words, which divides k = 256:
    // W is the same in every group.
    for spec in ["randu", "ansic"] {
        let o = run(spec, 1, "weight-distribution:n=1000,r=24");
        assert_eq!(o.verdict, Verdict::Fail, "{spec}: {o:?}");
        assert!(log10_p(&o) < -1000.0, "{spec}: {o:?}");
    }
    // RANDU's bits 18 … 16 (r = 12), period 2^17 words, at 2^12 groups (2^20 words).
    let o = run("randu", 1, "weight-distribution:n=2^12,r=12");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    // Its full words pass.
    let o = run("randu", 1, "weight-distribution:n=2^12");
    assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
}

#[test]
fn weight_distribution_counts_additively_and_refuses_bad_intervals() {
    assert_additive("pcg32", "weight-distribution:n=300,k=100");
    assert_additive(
        "xoshiro256++",
        "weight-distribution:n=300,a=1,b=2,d=3,view=low=5",
    );
    assert_shards_merge("ansic", "weight-distribution:n=2^10,r=20");
    for bad in [
        "weight-distribution:n=99",
        "weight-distribution:k=0",
        "weight-distribution:k=65537",
        "weight-distribution:a=2,b=2",
        "weight-distribution:b=9",
        "weight-distribution:a=0,b=8,d=8",
        "weight-distribution:d=1",
        "weight-distribution:r=64",
    ] {
        let (id, p) = CheckParams::parse(bad).unwrap();
        assert!(check::build(&id, &p).is_err(), "{bad}");
    }
    // [1/8, 2/8) holds no key of a 2-bit view: skipped, not judged.
    let o = run("pcg32", 1, "weight-distribution:n=1000,a=1,b=2,view=low=2");
    assert!(matches!(o.verdict, Verdict::Skipped { .. }), "{o:?}");
}
