//! The uniformity checks (`ks-uniform`, `frequency`, `serial`, `serial-overlapping`, `gap`,
//! `poker`, `coupon`, `max-of-t`, `permutation`) and their second level: good generators pass,
//! known-bad ones fail, p-values are calibrated under the null, finite streams that run short
//! are *not run*.
//!
//! False-alarm rates. Every generator stream is seeded from a fixed value, so each assertion
//! is deterministic; the rates below are what the assertion would cost under the null for a
//! seed picked at random:
//! * "passes" asserts the smaller tail min(p, 1 − p) ≥ [`PASS_TAIL`] = 1e-6, i.e. a false
//!   alarm probability 2e-6 per assertion (≈ 1e-4 over the ~50 such assertions here);
//! * "fails" asserts a verdict of FAIL (p < 1e-10 on one tail);
//! * calibration asserts a KS p-value ≥ [`CALIBRATION_P`] = 1e-3 for the sample of p-values
//!   (2e-3 per check, two-sided), and for the frequency bounds a binomial tail ≥ 1e-4.
//!
//! Heavy versions (`#[ignore]`, run with
//! `cargo test --release --test tests battery_uniformity -- --ignored --nocapture`):
//! the SmallCrush-sized comparison with TestU01, the standard-size passes, 1000-run
//! calibration, and the speed table.

use rngharness::check::{self, CheckInput, CheckParams, NoProgress};
use rngharness::generator::{Generator, Seed, UniformMap};
use rngharness::outcome::{Outcome, Verdict};
use rngharness::spec::GeneratorSpec;
use rngharness::stats::{Bands, PValue, discrete, ks};

/// Smallest tail a "pass" assertion accepts (false alarm 2e-6 per assertion).
const PASS_TAIL: f64 = 1e-6;
/// Calibration KS p-value threshold (false alarm 2e-3 per calibrated check).
const CALIBRATION_P: f64 = 1e-3;

fn build(text: &str) -> Box<dyn check::Check> {
    let (id, params) = CheckParams::parse(text).unwrap();
    check::build(&id, &params).unwrap_or_else(|e| panic!("{text}: {e}"))
}

fn run_on(g: &mut dyn Generator, spec: &GeneratorSpec, text: &str) -> Outcome {
    let c = build(text);
    let mut input = CheckInput {
        spec,
        generator: g,
        seed: None,
        run_samples: c.words_needed(),
        bands: Bands::default(),
        progress: &NoProgress,
    };
    c.run(&mut input).unwrap_or_else(|e| panic!("{text}: {e}"))
}

fn run(spec: &str, seed: u64, text: &str) -> Outcome {
    let s = GeneratorSpec::parse(spec).unwrap();
    let mut g = s.build(Seed::Derived(seed)).unwrap();
    run_on(g.as_mut(), &s, text)
}

fn min_tail(o: &Outcome) -> f64 {
    o.p_value
        .map(|p| p.ln_min_tail().exp())
        .unwrap_or_else(|| panic!("no p-value: {o:?}"))
}

fn assert_pass(spec: &str, seed: u64, text: &str) {
    let o = run(spec, seed, text);
    let t = min_tail(&o);
    assert!(
        t >= PASS_TAIL,
        "{spec} {text}: smaller tail {t:e} < {PASS_TAIL:e}\n{o:?}"
    );
    let c = build(text);
    assert!(o.samples > 0 && o.samples <= c.words_needed(), "{o:?}");
}

fn assert_fail(spec: &str, seed: u64, text: &str) -> Outcome {
    let o = run(spec, seed, text);
    assert_eq!(o.verdict, Verdict::Fail, "{spec} {text}: {o:?}");
    o
}

const GOOD: &[&str] = &["mt19937", "pcg32", "xoshiro256++", "splitmix64"];

/// Smoke sizes (the suggested `smoke` profile parameters).
const SMOKE: &[&str] = &[
    "ks-uniform:n=2^17",
    "frequency:n=2^20,s=12",
    "frequency:n=2^20,s=8,r=23",
    "serial:n=2^18,d=16,t=3",
    "serial-overlapping:n=2^20,d=16,t=4",
    "serial-overlapping:n=2^16,d=10,t=3",
    "frequency:n=2^16,d=100",
    "gap:n=2^14,s=6,r=16",
    "poker:n=2^15,k=16,d=16,r=20",
    "coupon:n=2^15,d=8,r=24",
    "max-of-t:n=2^17,d=1000,t=6",
    "permutation:n=2^17,t=6",
];

/// Standard sizes (the suggested `standard` profile; SmallCrush's parameters where TestU01
/// has the test).
const STANDARD: &[&str] = &[
    "ks-uniform:n=2^17,N=4",
    "frequency:n=2^24,s=16",
    "frequency:n=2^22,s=8,r=23",
    "serial:n=2^22,d=64,t=3",
    "serial-overlapping:n=2^24,d=16,t=4",
    "serial-overlapping:n=2^22,d=4,t=8,r=16",
    "gap:n=200000,s=8,r=22",
    "poker:n=400000,k=64,d=64,r=24",
    "coupon:n=500000,d=16,r=26",
    "max-of-t:n=2000000,d=100000,t=6",
    "permutation:n=2^21,t=6",
    "frequency:n=2^20,s=10,N=16",
];

#[test]
fn good_generators_pass_at_smoke_sizes() {
    for (i, g) in GOOD.iter().enumerate() {
        for (j, c) in SMOKE.iter().enumerate() {
            assert_pass(g, 1000 + (i * 100 + j) as u64, c);
        }
    }
}

#[test]
#[ignore = "standard sizes: ~1e9 words; run in release"]
fn good_generators_pass_at_standard_sizes() {
    for (i, g) in GOOD.iter().enumerate() {
        for (j, c) in STANDARD.iter().enumerate() {
            assert_pass(g, 2000 + (i * 100 + j) as u64, c);
        }
    }
}

#[test]
fn randu_fails_the_serial_test_on_triples() {
    // RANDU's triples lie on 15 planes: with 16^3 cells the empty cells are obvious at
    // 2^15 triples (8 expected per cell).
    let o = assert_fail("randu", 1, "serial:n=2^15,d=16,t=3");
    // (≈ 1.5·10^-4 of the 4096 cells would be empty for uniform triples.)
    assert!(o.figures["empty_cells"].as_u64().unwrap() > 400, "{o:?}");
    assert_fail("randu", 2, "serial-overlapping:n=2^15,d=16,t=3");
    // Values per coordinate need not be a power of two.
    assert_fail("randu", 2, "serial-overlapping:n=2^16,d=20,t=3");
    // Pairs are fine: the structure is in the triples.
    assert_pass("randu", 3, "serial-overlapping:n=2^15,d=16,t=2");
    assert_pass("randu", 4, "serial:n=2^15,d=16,t=2");
}

#[test]
fn low_bits_of_power_of_two_lcgs_fail() {
    // RANDU's bit 0 is always 1 and bit k has period 2^(k−1): bits 0..3 (r = 27, s = 4).
    assert_fail("randu", 5, "frequency:n=2^14,s=4,r=27");
    assert_pass("randu", 6, "frequency:n=2^14,s=4,r=0");
    // TestU01's SmallCrush catches RANDU with gap (r = 22), poker (r = 24), coupon (r = 26)
    // on its low bits; at a tenth of SmallCrush's sizes these already fail.
    assert_fail("randu", 7, "gap:n=20000,s=8,r=22");
    assert_fail("randu", 8, "poker:n=40000,k=64,d=64,r=24");
    assert_fail("randu", 9, "coupon:n=50000,d=16,r=26");
}

#[test]
fn short_period_lcg_fails_when_the_stream_wraps() {
    let lcg = "lcg:m=2^16,a=20077,c=12345";
    // Within its period (2^16) it looks fine …
    assert_pass(lcg, 10, "frequency:n=2^14,s=8");
    // … past it, every value comes up exactly equally often: far too uniform.
    for c in [
        "frequency:n=2^20,s=8",
        "ks-uniform:n=2^18",
        "serial-overlapping:n=2^20,d=16,t=2",
    ] {
        let o = assert_fail(lcg, 11, c);
        let p = o.p_value.unwrap();
        assert!(!p.low_p_side(), "{c}: too uniform, 1 − p small: {o:?}");
    }
}

/// A deliberately broken generator: an inner one whose words pass through `step`, which
/// may read the inner generator as it likes (the known-bad inputs of the tests below).
struct Broken {
    name: &'static str,
    inner: Box<dyn Generator>,
    pending: Option<u64>,
    step: Step,
}

/// One word of a [`Broken`] generator from its inner one (and a word held back).
type Step = fn(&mut dyn Generator, &mut Option<u64>) -> Option<u64>;

impl Generator for Broken {
    fn name(&self) -> String {
        format!("{}({})", self.name, self.inner.name())
    }
    fn bits(&self) -> u32 {
        self.inner.bits()
    }
    fn range(&self) -> (u64, u64) {
        self.inner.range()
    }
    fn uniform_map(&self) -> UniformMap {
        self.inner.uniform_map()
    }
    fn next_word(&mut self) -> Option<u64> {
        (self.step)(self.inner.as_mut(), &mut self.pending)
    }
}

/// Every word of the inner generator twice (x, x, y, y, …).
fn repeat_step(g: &mut dyn Generator, pending: &mut Option<u64>) -> Option<u64> {
    match pending.take() {
        Some(w) => Some(w),
        None => {
            let w = g.next_word()?;
            *pending = Some(w);
            Some(w)
        }
    }
}

/// The top bit cleared whenever the low 4 bits are zero: P(top bit) = 15/32 instead of 1/2.
fn biased_step(g: &mut dyn Generator, _: &mut Option<u64>) -> Option<u64> {
    let w = g.next_word()?;
    let top = 1u64 << (g.bits() - 1);
    Some(if w & 15 == 0 { w & !top } else { w })
}

fn broken(kind: &str, seed: u64) -> (GeneratorSpec, Box<dyn Generator>) {
    let spec = GeneratorSpec::parse("pcg32").unwrap();
    let inner = spec.build(Seed::Derived(seed)).unwrap();
    let (name, step): (_, Step) = match kind {
        "repeat" => ("repeat", repeat_step),
        _ => ("biased", biased_step),
    };
    let g: Box<dyn Generator> = Box::new(Broken {
        name,
        inner,
        pending: None,
        step,
    });
    (spec, g)
}

#[test]
fn broken_generators_fail() {
    // Repeated words: too few distinct values per hand, gaps of 0 after every hit, ties.
    for c in [
        "poker:n=2^13,k=8,d=16",
        "gap:n=2^12,s=4",
        "coupon:n=2^12,d=8",
        "permutation:n=2^14,t=4",
        "max-of-t:n=2^14,d=100,t=6",
        "serial:n=2^14,d=8,t=2",
    ] {
        let (spec, mut g) = broken("repeat", 20);
        let o = run_on(g.as_mut(), &spec, c);
        assert_eq!(o.verdict, Verdict::Fail, "repeat {c}: {o:?}");
    }
    // Even the frequency test sees it: counts come in pairs, so X² ≈ 2·df (overdispersed).
    let (spec, mut g) = broken("repeat", 21);
    let o = run_on(g.as_mut(), &spec, "frequency:n=2^16,s=8");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    let x = o.statistic.as_ref().unwrap().value;
    assert!((x / (2.0 * 255.0) - 1.0).abs() < 0.2, "{x}");
    // A biased top bit: frequency and KS see it.
    for c in [
        "frequency:n=2^16,s=1",
        "frequency:n=2^18,s=8",
        "ks-uniform:n=2^16",
    ] {
        let (spec, mut g) = broken("biased", 22);
        let o = run_on(g.as_mut(), &spec, c);
        assert_eq!(o.verdict, Verdict::Fail, "biased {c}: {o:?}");
    }
}

#[test]
fn minstd_uses_its_31_bits_only() {
    // 31 bits: r + s = 32 would test a bit MINSTD does not have: not applicable.
    let o = run("minstd", 30, "frequency:n=2^12,s=8,r=24");
    assert!(matches!(o.verdict, Verdict::Skipped { .. }), "{o:?}");
    assert_pass("minstd", 31, "frequency:n=2^14,s=8,r=23");
    assert_pass("minstd", 32, "gap:n=2^12,s=8,r=22");
}

#[test]
fn invalid_parameters_are_errors() {
    for text in [
        "frequency:n=100,s=8",
        "frequency:d=1",
        "frequency:d=16,s=4",
        "serial:n=1000,d=16,t=3",
        "serial:t=9",
        "serial-overlapping:n=2^12,d=2,t=3",
        "serial:d=4096,t=3",
        "ks-uniform:n=0",
        "permutation:t=11",
        "permutation:n=100,t=6",
        "max-of-t:n=100,d=1000",
        "gap:s=0",
        "gap:s=4,k=16",
        "poker:d=1",
        "frequency:N=0",
        "frequency:bogus=1",
    ] {
        let (id, params) = CheckParams::parse(text).unwrap();
        let e = check::build(&id, &params);
        assert!(e.is_err(), "{text} was accepted");
    }
    let (id, params) = CheckParams::parse("serial:n=1000,d=16,t=3").unwrap();
    let msg = check::build(&id, &params).err().unwrap().to_string();
    assert!(msg.contains("20480"), "the fix is named: {msg}");
}

#[test]
fn parameters_and_samples_are_recorded() {
    let c = build("poker:n=1000,k=5,d=8,N=3");
    let p = c.params();
    assert_eq!(p["n"], 1000);
    assert_eq!(p["k"], 5);
    assert_eq!(p["N"], 3);
    assert_eq!(c.words_needed(), 15_000);
    let o = run("pcg32", 40, "poker:n=1000,k=5,d=8,N=3");
    assert_eq!(o.samples, 15_000);
    assert_eq!(o.figures["replications"], 3);
    // Random-length checks draw at most their budget and record what they drew.
    let c = build("gap:n=1000,s=4");
    let o = run("pcg32", 41, "gap:n=1000,s=4");
    assert!(o.samples >= 1000 && o.samples <= c.words_needed(), "{o:?}");
    // n gaps need n hits: about n·2^s words.
    assert!(
        (o.samples as f64 / 16_000.0 - 1.0).abs() < 0.1,
        "{}",
        o.samples
    );
}

#[test]
fn a_short_finite_stream_is_not_run() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("words.bin");
    let bytes: Vec<u8> = (0u32..1000)
        .flat_map(|i| i.wrapping_mul(2_654_435_761).to_le_bytes())
        .collect();
    std::fs::write(&path, bytes).unwrap();
    let spec_text = format!("file:{},u32le", path.display());
    for (c, needed) in [
        ("frequency:n=4096,s=8", "4096"),
        ("ks-uniform:n=2000", "2000"),
        ("serial:n=2000,d=4,t=3", "6000"),
        ("permutation:n=1000,t=3", "3000"),
        ("gap:n=1000,s=4", ""),
        ("coupon:n=500,d=4", ""),
    ] {
        let spec = GeneratorSpec::parse(&spec_text).unwrap();
        let mut g = spec.build(Seed::Exact(0)).unwrap();
        let o = run_on(g.as_mut(), &spec, c);
        match &o.verdict {
            Verdict::NotRun { reason } => {
                assert!(
                    reason.contains(needed) && reason.contains("1000"),
                    "{c}: {reason}"
                )
            }
            v => panic!("{c}: {v:?}"),
        }
        assert_eq!(o.samples, 1000, "{c}");
        assert!(o.p_value.is_none());
    }
    // With replications, the reason says which one ran short.
    let spec = GeneratorSpec::parse(&spec_text).unwrap();
    let mut g = spec.build(Seed::Exact(0)).unwrap();
    let o = run_on(g.as_mut(), &spec, "frequency:n=640,s=7,N=2");
    match &o.verdict {
        Verdict::NotRun { reason } => assert!(reason.contains("replication 2 of 2"), "{reason}"),
        v => panic!("{v:?}"),
    }
}

/// p-values of `runs` runs of check `text` on pcg32 with derived seeds.
fn null_pvalues(text: &str, runs: u64, salt: u64) -> Vec<PValue> {
    (0..runs)
        .map(|i| {
            let o = run("pcg32", salt * 1_000_003 + i, text);
            o.p_value.unwrap_or_else(|| panic!("{text}: {o:?}"))
        })
        .collect()
}

/// KS p-value of upper-tail p-values against U(0, 1).
fn ks_of(ps: &[PValue]) -> f64 {
    let mut u: Vec<f64> = ps.iter().map(|p| p.p()).collect();
    let st = rngharness::stats::ecdf::ks_statistics(&mut u).unwrap();
    ks::pvalue(u.len() as u64, st.d).unwrap().p()
}

/// P(p ≤ α) ≤ α within binomial error, on both tails (the upper-tail p and the lower-tail
/// p = `one_minus_p`): the count of p ≤ α is not improbably high (binomial tail ≥ 1e-4).
fn assert_not_anticonservative(text: &str, ps: &[PValue]) {
    let n = ps.len() as u64;
    for alpha in [0.01, 0.05, 0.1, 0.25] {
        for (side, k) in [
            ("p", ps.iter().filter(|p| p.p() <= alpha).count() as u64),
            (
                "lower",
                ps.iter().filter(|p| p.one_minus_p() <= alpha).count() as u64,
            ),
        ] {
            let tail = discrete::binomial_pvalue(n, alpha, k).unwrap().p();
            assert!(
                tail >= 1e-4,
                "{text}: {k} of {n} {side} p-values ≤ {alpha} (binomial tail {tail:e})"
            );
        }
    }
}

/// Tiny sizes for the default calibration (each run a few thousand words).
const CALIBRATION: &[&str] = &[
    "ks-uniform:n=500",
    "frequency:n=2048,s=6",
    "serial:n=1024,d=4,t=3",
    "serial-overlapping:n=2048,d=4,t=3",
    "serial-overlapping:n=1024,d=8,t=2",
    "serial-overlapping:n=4000,d=5,t=3",
    "serial:n=1000,d=3,t=4",
    "gap:n=500,s=3",
    "poker:n=500,k=5,d=8",
    "coupon:n=300,d=5",
    "max-of-t:n=1000,d=50,t=4",
    "permutation:n=1000,t=4",
];

#[test]
fn calibration_under_the_null() {
    for (i, c) in CALIBRATION.iter().enumerate() {
        let ps = null_pvalues(c, 200, 7 + i as u64);
        let p = ks_of(&ps);
        assert!(
            p >= CALIBRATION_P,
            "{c}: KS of 200 null p-values gives {p:e}"
        );
        assert_not_anticonservative(c, &ps);
    }
}

#[test]
fn two_cells_are_not_anticonservative() {
    // One degree of freedom: X² is very discrete (exact balance has probability ≈ 0.8/√n),
    // so p-values cannot be uniform; both tails must still be conservative.
    for (i, c) in ["frequency:n=1000,d=2", "frequency:n=1024,s=1,r=31"]
        .iter()
        .enumerate()
    {
        let ps = null_pvalues(c, 400, 50 + i as u64);
        assert_not_anticonservative(c, &ps);
    }
}

#[test]
fn second_level_is_calibrated() {
    // The combined p-value is a Bonferroni minimum of KS, AD and the sum test: not uniform
    // but conservative, P(p ≤ α) ≤ α.
    let text = "frequency:n=640,s=7,N=10";
    let ps = null_pvalues(text, 200, 99);
    assert_not_anticonservative(text, &ps);
    // The AD p-value alone is uniform: A² of n uniforms (n = 5, 20, 100), 400 each.
    for (j, n) in [5usize, 20, 100].into_iter().enumerate() {
        let s = GeneratorSpec::parse("splitmix64").unwrap();
        let mut g = s.build(Seed::Derived(500 + j as u64)).unwrap();
        let ps: Vec<PValue> = (0..400)
            .map(|_| {
                let mut u = vec![0.0; n];
                g.fill_uniforms(&mut u);
                let a = check::second_level::ad_statistic(&u);
                check::second_level::ad_pvalue(n as u64, a)
            })
            .collect();
        let p = ks_of(&ps);
        assert!(
            p >= CALIBRATION_P,
            "AD n = {n}: KS of 400 p-values gives {p:e}"
        );
    }
}

#[test]
fn second_level_catches_a_small_bias_repeated() {
    // The biased generator at a size where one replication rarely fails …
    let (spec, mut g) = broken("biased", 60);
    let one = run_on(g.as_mut(), &spec, "frequency:n=2^11,s=1");
    assert_ne!(one.verdict, Verdict::Fail, "{one:?}");
    // … fails when 200 replications are combined (the sum of chi-squares sees it).
    let (spec, mut g) = broken("biased", 61);
    let o = run_on(g.as_mut(), &spec, "frequency:n=2^11,s=1,N=200");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert!(o.figures.contains_key("second_level_sum_p"));
    assert!(o.figures.contains_key("second_level_ad_p"));
}

/// TestU01 1.2.3's SmallCrush p-values (fixtures/reference/testu01_smallcrush.txt, `PVAL
/// generator index test p` lines): generator → test → p.
fn testu01_smallcrush()
-> std::collections::BTreeMap<String, std::collections::BTreeMap<String, f64>> {
    let text = std::fs::read_to_string(crate::common::reference("testu01_smallcrush.txt")).unwrap();
    let mut out: std::collections::BTreeMap<String, std::collections::BTreeMap<String, f64>> =
        Default::default();
    for line in text.lines().filter(|l| l.starts_with("PVAL ")) {
        let f: Vec<&str> = line.split_whitespace().collect();
        let p: f64 = f[f.len() - 1].parse().unwrap();
        let test = f[3..f.len() - 1].join(" ");
        out.entry(f[1].to_string()).or_default().insert(test, p);
    }
    out
}

/// TestU01's reading of a p-value: flagged outside [0.001, 0.999].
fn testu01_flags(p: f64) -> bool {
    !(0.001..=0.999).contains(&p)
}

/// Our checks at SmallCrush's sizes, with the SmallCrush test each stands for.
const SMALLCRUSH_SIZED: [(&str, &str); 4] = [
    ("Gap", "gap:n=200000,s=8,r=22"),
    ("SimpPoker", "poker:n=400000,k=64,d=64,r=24"),
    ("CouponCollector", "coupon:n=500000,d=16,r=26"),
    ("MaxOft", "max-of-t:n=2000000,d=100000,t=6"),
];

#[test]
fn testu01_reference_pvalues_are_the_ones_calibrated_against() {
    // The file the SmallCrush-sized comparison (ignored, below) takes its expectations from:
    // 15 statistics for each of the three generators, and the pattern the docs state —
    // MINSTD flagged on birthday spacings, collision and max-of-t only; RANDU on 14 of 15
    // (not MaxOft AD); MT19937 on none.
    let t = testu01_smallcrush();
    assert_eq!(t.keys().collect::<Vec<_>>(), ["minstd", "mt19937", "randu"]);
    for (g, tests) in &t {
        assert_eq!(tests.len(), 15, "{g}");
        assert!(tests.values().all(|p| (0.0..=1.0).contains(p)), "{g}");
    }
    let flagged = |g: &str| -> Vec<&str> {
        t[g].iter()
            .filter(|(_, p)| testu01_flags(**p))
            .map(|(n, _)| n.as_str())
            .collect()
    };
    assert_eq!(
        flagged("minstd"),
        ["BirthdaySpacings", "Collision", "MaxOft"]
    );
    assert_eq!(flagged("randu").len(), 14);
    assert!(!flagged("randu").contains(&"MaxOft AD"));
    assert!(flagged("mt19937").is_empty(), "{:?}", flagged("mt19937"));
    for (name, _) in SMALLCRUSH_SIZED {
        assert!(t["minstd"].contains_key(name), "{name}");
    }
}

#[test]
#[ignore = "SmallCrush sizes; run in release"]
fn smallcrush_sizes_agree_with_testu01() {
    // TestU01 1.2.3 SmallCrush (fixtures/reference/testu01_smallcrush.txt, read here): at
    // its sizes each of our checks passes where TestU01's p is in [0.001, 0.999] and fails
    // where it is flagged — MINSTD fails MaxOft and passes Gap, SimpPoker, CouponCollector;
    // RANDU fails all four; MT19937 passes all.
    let t = testu01_smallcrush();
    // At the standard profile's sizes RANDU also fails the permutation test.
    assert_fail("randu", 79, "permutation:n=2^21,t=6");
    for (i, (name, text)) in SMALLCRUSH_SIZED.iter().enumerate() {
        for (g, base) in [("mt19937", 70u64), ("randu", 80), ("minstd", 90)] {
            if testu01_flags(t[g][*name]) {
                assert_fail(g, base + i as u64, text);
            } else {
                assert_pass(g, base + i as u64, text);
            }
        }
    }
}

#[test]
#[ignore = "1000 runs per check at moderate sizes; run in release"]
fn calibration_under_the_null_heavy() {
    let heavy = [
        "ks-uniform:n=10000",
        "frequency:n=2^16,s=10",
        "serial:n=2^16,d=16,t=3",
        "serial-overlapping:n=2^16,d=16,t=3",
        "serial-overlapping:n=2^16,d=4,t=6",
        "gap:n=5000,s=6",
        "poker:n=5000,k=16,d=16",
        "coupon:n=5000,d=16",
        "max-of-t:n=20000,d=1000,t=6",
        "permutation:n=50000,t=6",
        "frequency:n=640,s=7,N=30",
    ];
    for (i, c) in heavy.iter().enumerate() {
        let ps = null_pvalues(c, 1000, 300 + i as u64);
        let p = ks_of(&ps);
        println!("{c:40} KS p of 1000 null p-values = {p:.4}");
        if c.contains("N=") {
            assert_not_anticonservative(c, &ps);
        } else {
            assert!(p >= CALIBRATION_P, "{c}: {p:e}");
            assert_not_anticonservative(c, &ps);
        }
    }
}

#[test]
#[ignore = "timing; run in release"]
fn uniformity_speed() {
    // Best of 3 for the raw generation and for each check: the machine is shared, and the
    // minimum is the least disturbed figure.
    let spec = GeneratorSpec::parse("mt19937").unwrap();
    let mut g = spec.build(Seed::Derived(1)).unwrap();
    let mut buf = vec![0u64; 4096];
    let words = 1u64 << 26;
    let mut raw = f64::INFINITY;
    let mut acc = 0u64;
    for _ in 0..3 {
        let t0 = std::time::Instant::now();
        for _ in 0..words / 4096 {
            g.fill_words(&mut buf);
            acc ^= buf[17];
        }
        raw = raw.min(t0.elapsed().as_secs_f64() * 1e9 / words as f64);
    }
    println!("raw mt19937 generation: {raw:.2} ns/word ({acc})");
    let (mut all_words, mut all_ns) = (0u64, 0.0);
    for c in STANDARD {
        let mut best = f64::INFINITY;
        let mut samples = 0;
        for _ in 0..3 {
            let t0 = std::time::Instant::now();
            let o = run("mt19937", 5, c);
            best = best.min(t0.elapsed().as_secs_f64());
            samples = o.samples;
        }
        let ns = best * 1e9 / samples as f64;
        all_words += samples;
        all_ns += best * 1e9;
        println!(
            "{c:40} {samples:>11} words {ns:>7.2} ns/word total, {:>6.2} over generation",
            ns - raw
        );
    }
    let per = all_ns / all_words as f64;
    println!(
        "standard list: {all_words} words, {per:.2} ns/word total, {:.2} over generation, ratio {:.2}",
        per - raw,
        per / raw
    );
}

#[test]
#[ignore = "10^6 Anderson–Darling statistics per n; run in release"]
fn anderson_darling_tail_calibration() {
    // P(p ≤ α) against α in the tails, where the finite-n correction and the asymptotic tail
    // take over: the counts should be binomial(10^6, α). Figures recorded in the docs of
    // `second_level::ad_pvalue`.
    for (j, n) in [5usize, 10, 50, 200].into_iter().enumerate() {
        let s = GeneratorSpec::parse("xoshiro256++").unwrap();
        let mut g = s.build(Seed::Derived(900 + j as u64)).unwrap();
        let runs = 1_000_000u64;
        let alphas = [1e-1, 1e-2, 1e-3, 1e-4, 1e-5];
        let mut hi = [0u64; 5];
        let mut lo = [0u64; 5];
        let mut u = vec![0.0; n];
        for _ in 0..runs {
            g.fill_uniforms(&mut u);
            let a = check::second_level::ad_statistic(&u);
            let p = check::second_level::ad_pvalue(n as u64, a);
            for (i, &al) in alphas.iter().enumerate() {
                hi[i] += (p.p() <= al) as u64;
                lo[i] += (p.one_minus_p() <= al) as u64;
            }
        }
        for (i, &al) in alphas.iter().enumerate() {
            println!(
                "AD n = {n:4}: α = {al:e}: P(p ≤ α) = {:.3e}, P(1 − p ≤ α) = {:.3e}",
                hi[i] as f64 / runs as f64,
                lo[i] as f64 / runs as f64
            );
        }
        // The upper tail is not anticonservative beyond binomial error down to α = 1e-4
        // (binomial tail ≥ 1e-4: false alarm ≤ 1e-4 per α).
        for (i, &al) in alphas[..4].iter().enumerate() {
            let t = discrete::binomial_pvalue(runs, al, hi[i]).unwrap().p();
            assert!(t >= 1e-4, "n = {n}, α = {al}: {} of {runs}", hi[i]);
        }
    }
}
