//! The streaming 64-bit birthday test (`--accumulators +birthday64`): its pair count is every
//! kept word's, through the decimation it raises as the disk fills; it fails a bijection and
//! passes a good generator; it is calibrated; a resumed run takes its scratch directory back
//! (checked against the state) and a run ends by removing it; shards are refused by name.

use crate::common::words;
use crate::common::{bin, stderr};
use rngharness::check::birthday64_stream::{Birthday64Accumulator, accumulator};
use rngharness::check::stream::Accumulator;
use rngharness::outcome::{Outcome, Verdict};
use rngharness::stats::Bands;
use std::collections::HashMap;

fn figure(o: &Outcome, name: &str) -> f64 {
    o.figures
        .get(name)
        .and_then(|v| v.as_f64())
        .unwrap_or_else(|| panic!("{name} in {o:?}"))
}

/// Σ C(c, 2) over the values of `w` whose low `e` bits are zero.
fn pairs_by_hand(w: &[u64], e: u32) -> (u64, u64) {
    let mut c: HashMap<u64, u64> = HashMap::new();
    for &x in w.iter().filter(|&&x| x & ((1u64 << e) - 1) == 0) {
        *c.entry(x).or_default() += 1;
    }
    (c.values().map(|&k| k * (k - 1) / 2).sum(), c.values().sum())
}

#[test]
fn the_pairs_are_every_kept_words_through_the_decimation() {
    // 2^16 good words, then 3000 of them again and one a third time: 3002 equal pairs that a
    // uniform 64-bit stream of this length would not make by chance.
    let mut w = words("xoshiro256++", 3, 1 << 16);
    w.extend_from_within(100..3100);
    w.push(w[100]);
    for keep in [u64::MAX, 1 << 12] {
        let mut a = Birthday64Accumulator::new(64, keep);
        for c in w.chunks(1000) {
            a.feed(c);
        }
        let o = a.evaluate(&Bands::default());
        let e = figure(&o, "e") as u32;
        let (y, m) = pairs_by_hand(&w, e);
        assert_eq!(figure(&o, "equal_pairs") as u64, y, "keep {keep}");
        assert_eq!(figure(&o, "kept") as u64, m, "keep {keep}");
        assert_eq!(o.samples, w.len() as u64);
        if keep == 1 << 12 {
            // 69001 words into 2^12: the decimation went up until at most 2^12 were kept.
            assert!(e >= 5 && m <= 1 << 12, "e = {e}, m = {m}");
        } else {
            assert_eq!((e, y), (0, 3002));
        }
        assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    }
}

#[test]
fn it_fails_a_bijection_and_passes_a_good_generator() {
    // 2^21 32-bit words: λ ≈ 512, m/K = 2^-11, the edge of the Poisson regime.
    let n = 1 << 21;
    let bad = {
        let mut a = accumulator(32);
        a.feed(&words("xorshift32", 1, n));
        a.evaluate(&Bands::default())
    };
    assert_eq!(bad.verdict, Verdict::Fail, "{bad:?}");
    assert_eq!(figure(&bad, "equal_pairs"), 0.0);
    assert!(bad.notes.iter().any(|n| n.contains("bijection")), "{bad:?}");
    let mut a = accumulator(32);
    a.feed(&words("pcg32", 1, n));
    let good = a.evaluate(&Bands::default());
    assert_eq!(good.verdict, Verdict::Pass, "{good:?}");
    // One word more and 32-bit words are past the regime: not run, with the numbers.
    a.feed(&[0]);
    match a.evaluate(&Bands::default()).verdict {
        Verdict::NotRun { reason } => assert!(reason.contains("2^-11"), "{reason}"),
        v => panic!("{v:?}"),
    }
    // Narrower words have nothing to test: the registry builds it for 32 and 64 bits only.
    let e = rngharness::check::stream::registry::entry("birthday64").unwrap();
    assert!((e.build)(16).is_none() && (e.build)(32).is_some());
}

/// The p-values of `seeds` seeds of PCG32, `n` words, keeping at most `keep`.
fn null_rates(seeds: u64, n: usize, keep: u64) -> [f64; 3] {
    let mut hits = [0usize; 3];
    for s in 0..seeds {
        let mut a = Birthday64Accumulator::new(32, keep);
        a.feed(&words("pcg32", 9000 + s, n));
        let o = a.evaluate(&Bands::default());
        let p = o.p_value.unwrap_or_else(|| panic!("{o:?}"));
        for (h, a) in hits.iter_mut().zip([0.01f64, 0.05, 0.1]) {
            *h += (p.ln_p().min(p.ln_one_minus_p()) <= (a / 2.0).ln()) as usize;
        }
    }
    hits.map(|h| h as f64 / seeds as f64)
}

fn assert_calibrated(rates: [f64; 3], seeds: u64, what: &str) {
    println!(
        "birthday64 stream, {what}, {seeds} seeds: P(p ≤ .01, .05, .1) = {:.3} {:.3} {:.3}",
        rates[0], rates[1], rates[2]
    );
    for (r, a) in rates.iter().zip([0.01f64, 0.05, 0.1]) {
        let bound = a + 3.0 * (a * (1.0 - a) / seeds as f64).sqrt();
        assert!(*r <= bound, "{what}: P(p ≤ {a}) = {r}");
    }
}

#[test]
fn calibrated_under_the_null_fast_subset() {
    // λ ≈ 0.5 at 2^16 words, e = 0.
    assert_calibrated(null_rates(60, 1 << 16, u64::MAX), 60, "λ ≈ 0.5");
}

#[test]
#[ignore = "the streaming birthday64 over 200 seeds (a minute in release): cargo test --release --test tests birthday64_stream -- --ignored --nocapture"]
fn calibration_table() {
    assert_calibrated(null_rates(200, 1 << 16, u64::MAX), 200, "λ ≈ 0.5, e = 0");
    // 2^20 words kept to at most 2^17: e = 3, m ≈ 2^17, K = 2^29, λ ≈ 16.
    assert_calibrated(null_rates(200, 1 << 20, 1 << 17), 200, "λ ≈ 16, e = 3");
}

#[test]
fn a_resumed_accumulator_takes_its_directory_back() {
    let w = words("xoshiro256++", 5, 1 << 15);
    let (a, b) = w.split_at(20_000);
    let mut whole = Birthday64Accumulator::new(64, 1 << 12);
    whole.feed(&w);
    let want = whole.evaluate(&Bands::default());
    // The first process: a checkpoint after 20000 words, then more words written, then it dies
    // (its destructor never runs, as when a signal ends the run).
    let mut first = Birthday64Accumulator::new(64, 1 << 12);
    first.feed(a);
    let state: serde_json::Value =
        serde_json::from_str(&serde_json::to_string(&first.state()).unwrap()).unwrap();
    first.feed(&b[..3000]);
    let _ = first.state();
    let dir = first.dir().unwrap();
    std::mem::forget(first);
    // A damaged bucket is refused, naming the checkpoint.
    let mut tampered = state.clone();
    let c: u64 = tampered["sums"][3].as_str().unwrap().parse().unwrap();
    tampered["sums"][3] = c.wrapping_add(1).to_string().into();
    let e = Birthday64Accumulator::new(64, 1 << 12)
        .restore(&tampered)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("checkpoint state") && e.contains("bucket-03"),
        "{e}"
    );
    // The resumed one cuts off the words after the checkpoint and goes on as the whole.
    let mut resumed = Birthday64Accumulator::new(64, 1 << 12);
    resumed.restore(&state).unwrap();
    resumed.feed(b);
    let got = resumed.evaluate(&Bands::default());
    for f in ["equal_pairs", "kept", "e", "lambda"] {
        assert_eq!(figure(&got, f), figure(&want, f), "{f}");
    }
    assert_eq!(got.p_value, want.p_value);
    drop(resumed);
    assert!(
        !dir.exists(),
        "a finished accumulator removes its directory"
    );
    // A state whose directory is gone is refused by name.
    let e = Birthday64Accumulator::new(64, 1 << 12)
        .restore(&state)
        .unwrap_err()
        .to_string();
    assert!(e.contains(&dir.display().to_string()), "{e}");
    // Shards cannot be merged.
    let e = accumulator(64).absorb(&state).unwrap_err().to_string();
    assert!(e.contains("cannot be merged"), "{e}");
}

#[test]
fn a_progressive_run_removes_its_scratch_and_an_interrupted_one_resumes_with_it() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    let args = [
        "run",
        "splitmix64",
        "--until",
        "2^26",
        "--accumulators",
        "birthday64",
        "--json",
        "r.json",
        "-q",
    ];
    let o = bin()
        .env("TMPDIR", tmp.path())
        .current_dir(out.path())
        .args(args)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
    let done: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.path().join("r.json")).unwrap()).unwrap();
    let cps = &done["generators"][0]["progression"]["checkpoints"];
    assert_eq!(cps.as_array().unwrap().len(), 2);
    let kept = &done["generators"][0]["checks"][0]["figures"]["kept"];
    assert_eq!(kept, &serde_json::json!(1u64 << 23), "{done}");
    // Ended by SIGTERM after its first checkpoint: the directory stays, and the resumed run
    // ends with the same pairs and removes it.
    let again = tempfile::tempdir().unwrap();
    let mut cmd = bin();
    cmd.env("TMPDIR", tmp.path())
        .current_dir(again.path())
        .args(["run", "splitmix64", "--until", "2^27"])
        .args(&args[4..]);
    let ended = crate::common::term_at_first_state(cmd, again.path());
    let said = String::from_utf8_lossy(&ended.stderr);
    assert!(said.contains("--resume"), "{said}");
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 1);
    let o = bin()
        .env("TMPDIR", tmp.path())
        .current_dir(again.path())
        .args(["run", "--resume", "r.state.json", "-q"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
    let resumed: serde_json::Value =
        serde_json::from_slice(&std::fs::read(again.path().join("r.json")).unwrap()).unwrap();
    let row = &resumed["generators"][0];
    assert_eq!(row["progression"]["bytes"], serde_json::json!(1u64 << 27));
    assert_eq!(
        row["progression"]["checkpoints"].as_array().unwrap().len(),
        3
    );
    let figures = &row["checks"][0]["figures"];
    assert_eq!(figures["kept"], serde_json::json!(1u64 << 24), "{row}");
    assert_eq!(figures["equal_pairs"], 0);
}
