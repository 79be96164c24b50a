//! The 64-bit birthday test (`birthday64`): its p-value both ways at small sizes on 32-bit
//! words (where the same statistic needs only 2^20 words), its calibration under the null,
//! its stops on degenerate input, the removal of its bucket files, and — `#[ignore]`d, hours
//! on a shared 2-core machine — the `birthday64` profile's size on 64-bit generators.
//!
//! Fixed seeds, default bands (fail below 1e-10 on either tail, suspect below 1e-3). A
//! "does not fail" assertion on a good generator has a false-alarm rate ≤ 2e-10; "passes"
//! ≤ 2e-3 (the seeds below pass). A bijection's Y = 0 is certain, not random: its p-value is
//! e^(−λ) exactly as computed.

use rngharness::check::{self, CheckInput, CheckParams, NoProgress};
use rngharness::generator::draw::derive_seed;
use rngharness::generator::{Generator, Seed, UniformMap};
use rngharness::outcome::{Outcome, Verdict};
use rngharness::spec::GeneratorSpec;
use rngharness::stats::Bands;

fn run_on(g: &mut dyn Generator, text: &str) -> Outcome {
    let (id, params) = CheckParams::parse(text).unwrap();
    let c = check::build(&id, &params).unwrap();
    let spec = GeneratorSpec::parse("pcg32").unwrap();
    let mut input = CheckInput {
        spec: &spec,
        generator: g,
        seed: None,
        run_samples: c.words_needed(),
        bands: Bands::default(),
        progress: &NoProgress,
    };
    c.run(&mut input).unwrap()
}

fn run(spec: &str, seed: Seed, text: &str) -> Outcome {
    let mut g = GeneratorSpec::parse(spec).unwrap().build(seed).unwrap();
    run_on(g.as_mut(), text)
}

fn figure(o: &Outcome, name: &str) -> f64 {
    o.figures[name].as_f64().unwrap()
}

/// 2^20 32-bit words: λ = C(2^20, 2)/2^32 ≈ 128 equal pairs for a uniform generator.
const SMALL: &str = "birthday64:n=2^20";

#[test]
fn a_bijective_toy_fails_and_a_good_generator_passes() {
    // xorshift32's word is its whole 32-bit state, a bijection: no repeat in 2^20 < 2^32 − 1
    // words, so Y = 0 where λ ≈ 128: p = e^(−128).
    let o = run("xorshift32", Seed::Exact(1), SMALL);
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert_eq!(figure(&o, "equal_pairs"), 0.0);
    let ln_lower = o.p_value.unwrap().ln_one_minus_p();
    assert!((ln_lower + figure(&o, "lambda")).abs() < 1e-9, "{ln_lower}");
    assert!(figure(&o, "lambda") > 127.0);
    // PCG32's 32-bit words come from a 64-bit state: they repeat as uniform words do.
    for spec in ["pcg32", "mt19937"] {
        let o = run(spec, Seed::Exact(12345), SMALL);
        assert_eq!(o.verdict, Verdict::Pass, "{spec}: {o:?}");
        let y = figure(&o, "equal_pairs");
        assert!((80.0..180.0).contains(&y), "{spec}: {y}");
    }
}

/// PCG32 with every 64th word replaced by the word 32 places before it: about 2^14 extra
/// equal pairs on top of the ≈ 128 of chance.
struct Repeating {
    inner: Box<dyn Generator>,
    last: Vec<u64>,
    i: usize,
}

impl Generator for Repeating {
    fn name(&self) -> String {
        "repeating".into()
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
        let w = self.inner.next_word()?;
        let slot = self.i % 32;
        let w = if self.i % 64 == 63 {
            self.last[slot]
        } else {
            w
        };
        self.last[slot] = w;
        self.i += 1;
        Some(w)
    }
}

#[test]
fn a_generator_forced_to_repeat_fails_on_the_upper_tail() {
    let inner = GeneratorSpec::parse("pcg32")
        .unwrap()
        .build(Seed::Exact(7))
        .unwrap();
    let mut g = Repeating {
        inner,
        last: vec![0; 32],
        i: 0,
    };
    let o = run_on(&mut g, SMALL);
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert!(figure(&o, "equal_pairs") > 16_000.0, "{o:?}");
    assert!(o.p_value.unwrap().ln_p() < -1000.0);
}

/// Always 0: every word kept, all in one bucket.
struct Zero;

impl Generator for Zero {
    fn name(&self) -> String {
        "zero".into()
    }
    fn bits(&self) -> u32 {
        64
    }
    fn range(&self) -> (u64, u64) {
        (0, u64::MAX)
    }
    fn uniform_map(&self) -> UniformMap {
        UniformMap::TopBits { bits: 64 }
    }
    fn next_word(&mut self) -> Option<u64> {
        Some(0)
    }
}

#[test]
fn degenerate_words_stop_the_draw_before_the_disk_fills() {
    // Every word has its low 8 bits zero: the count of kept words passes its cap (expected
    // 2^12 of 2^20, cap 2^12 + 10·2^6 + 64) long before n.
    let o = run_on(&mut Zero, "birthday64:n=2^20,e=8");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert!(o.samples < 1 << 13, "{}", o.samples);
    assert!(
        o.notes[0].contains("low bits are far from uniform"),
        "{o:?}"
    );
    // With e = 0 every word is kept by design; 2^16 bytes of memory make 16 buckets of about
    // 2^12 words, and the constant word overflows bucket 0.
    let o = run_on(&mut Zero, "birthday64:n=2^16,mem=2^16");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert!(
        o.notes[0].contains("top bits are far from uniform"),
        "{o:?}"
    );
}

#[test]
fn parameters_outside_the_law_are_not_run_or_refused() {
    // 2^24 32-bit words: m/K = 2^-8, beyond the Chen–Stein bound's 2^-11.
    let o = run("pcg32", Seed::Exact(1), "birthday64:n=2^24");
    assert!(matches!(o.verdict, Verdict::NotRun { .. }), "{o:?}");
    for bad in [
        "birthday64:n=1",
        "birthday64:e=63",
        "birthday64:mem=100",
        "birthday64:n=2^40,mem=2^16",
        "birthday64:size=3",
    ] {
        let (id, p) = CheckParams::parse(bad).unwrap();
        let e = check::build(&id, &p).err().expect(bad).to_string();
        assert!(e.contains("birthday64"), "{bad}: {e}");
    }
}

#[test]
fn calibrated_under_the_null() {
    // PCG32 at n = 185364 32-bit words: λ = C(n, 2)/2^32 ≈ 4.0, 200 seeds. For each tail and
    // α ∈ {0.01, 0.05, 0.1}, P(p ≤ α) ≤ α + 3.5 binomial standard deviations (discrete
    // p-values are conservative, so only the upper bound is asserted).
    let text = "birthday64:n=185364";
    let runs = 200;
    let alphas = [0.01f64, 0.05, 0.1];
    let (mut low, mut high) = ([0usize; 3], [0usize; 3]);
    for i in 0..runs {
        let o = run("pcg32", Seed::Derived(derive_seed(i, text)), text);
        let p = o.p_value.unwrap();
        for (j, &a) in alphas.iter().enumerate() {
            low[j] += (p.ln_p() <= a.ln()) as usize;
            high[j] += (p.ln_one_minus_p() <= a.ln()) as usize;
        }
    }
    for (j, &a) in alphas.iter().enumerate() {
        let sd = (a * (1.0 - a) / runs as f64).sqrt();
        let (fl, fh) = (low[j] as f64 / runs as f64, high[j] as f64 / runs as f64);
        assert!(fl <= a + 3.5 * sd, "P(p ≤ {a}) = {fl}");
        assert!(fh <= a + 3.5 * sd, "P(1 − p ≤ {a}) = {fh}");
    }
}

#[test]
fn bucket_files_are_removed_afterwards() {
    let tmp = tempfile::tempdir().unwrap();
    // 2^20 words in 2^16 bytes of memory: 2^8 bucket files.
    let o = crate::common::bin()
        .env("TMPDIR", tmp.path())
        .args([
            "run",
            "pcg32",
            "--check",
            "birthday64:n=2^20,mem=2^16",
            "--json",
            "-",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", crate::common::stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let text = j.to_string();
    assert!(text.contains("\"bucket_bits\":8"), "{text}");
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
}

/// The `birthday64` profile's check, at its size: 2^39 words, 1 in 2^8 kept (≈ 2^31 words,
/// 16 GB under TMPDIR), λ ≈ 32. About 20 CPU minutes per generator at the 2.2 ns a word
/// measured here; run with
/// `cargo test --release --test tests birthday64_profile_size -- --ignored --nocapture`.
#[test]
#[ignore = "the birthday64 profile's size: 2^39 words and 16 GB of disk per generator"]
fn birthday64_profile_size() {
    let profile = rngharness::profile::Profile::built_in("birthday64").unwrap();
    let c = &profile.checks[0];
    let text = format!(
        "birthday64:{}",
        c.params
            .iter()
            .map(|(k, v)| format!("{k}={}", v.as_str().unwrap()))
            .collect::<Vec<_>>()
            .join(",")
    );
    let o = run("splitmix64", Seed::Exact(12345), &text);
    println!("splitmix64: {o:?}");
    assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    assert_eq!(figure(&o, "equal_pairs"), 0.0);
    let o = run("xoshiro256++", Seed::Exact(12345), &text);
    println!("xoshiro256++: {o:?}");
    assert!(o.verdict != Verdict::Fail, "{o:?}");
    assert!(figure(&o, "lambda") > 23.1);
}

#[test]
#[cfg(unix)]
fn an_interrupted_run_removes_its_bucket_files() {
    use std::time::{Duration, Instant};
    // A draw of 2^36 words takes minutes: SIGTERM arrives while the bucket directory exists,
    // and the run exits with 143 having removed it (its process exit runs no destructor).
    let tmp = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    let mut child = crate::common::bin()
        .env("TMPDIR", tmp.path())
        .current_dir(out.path())
        .args([
            "run",
            "splitmix64",
            "--check",
            "birthday64:n=2^36,e=10",
            "--json",
            "r.json",
            "--no-progress",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while std::fs::read_dir(tmp.path()).unwrap().next().is_none() {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "no bucket directory"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let k = std::process::Command::new("kill")
        .arg("-TERM")
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(k.success());
    assert_eq!(child.wait().unwrap().code(), Some(143));
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
}
