//! Progressive runs (`run SPEC --until SIZE`) and the streaming accumulators they use:
//! linear engines fail at the first checkpoint, good generators pass, the counts do not
//! depend on how the stream is cut into blocks, a checkpoint state restores exactly, every
//! accumulator catches a known-bad input and has uniform (or conservative) p-values under the
//! null, and an interrupted run leaves a valid report of the checkpoints done.

use crate::common::bin;
use crate::common::words;
use rngharness::check::stream::{self, Accumulator, bitcount, frequency, rank, weight};

use rngharness::outcome::Verdict;
use rngharness::stats::Bands;
use std::process::Stdio;

/// `run ARGS --json - -q`: exit code and report.
fn run(args: &[&str]) -> (i32, serde_json::Value) {
    let o = bin()
        .arg("run")
        .args(args)
        .args(["--json", "-", "-q"])
        .output()
        .unwrap();
    let j = serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null);
    (o.status.code().unwrap_or(-1), j)
}

#[test]
fn linear_engines_fail_at_the_first_checkpoint() {
    for g in ["xorshift128+", "xoroshiro128+", "xorshift64"] {
        let (code, j) = run(&[g, "--until", "64MB"]);
        assert_eq!(code, 1, "{g}: {j}");
        let p = &j["generators"][0]["progression"];
        assert_eq!(p["stopped"], "first_failure", "{g}");
        assert_eq!(p["first_failure"]["bytes"], 1u64 << 25, "{g}");
        assert_eq!(p["first_failure"]["log2_bytes"], 25.0);
        let check = p["first_failure"]["check"].as_str().unwrap();
        assert!(check.starts_with("rank:fold=1"), "{g}: {check}");
        assert_eq!(
            p["checkpoints"].as_array().unwrap().len(),
            1,
            "stopped at the first"
        );
        assert!(p["first_failure"]["p_value"]["log10_p"].as_f64().unwrap() < -50.0);
    }
}

#[test]
fn a_linear_engine_through_stdin_fails_as_the_built_in() {
    let bytes: Vec<u8> = words("xoroshiro128+", 7, 1 << 22)
        .iter()
        .flat_map(|w| w.to_le_bytes())
        .collect();
    let (o, j) = crate::common::pipe_into(&["run", "stdin:u64le", "--until", "fail"], &bytes);
    assert_eq!(o.status.code(), Some(1), "{j}");
    let p = &j["generators"][0]["progression"];
    assert_eq!(p["first_failure"]["bytes"], 1u64 << 25);
    assert_eq!(p["until_bytes"], serde_json::Value::Null);
}

#[test]
fn good_generators_pass_two_checkpoints() {
    for g in ["pcg32", "xoshiro256++"] {
        let (code, j) = run(&[g, "--until", "64MB", "--seed", "3"]);
        assert_eq!(code, 0, "{g}: {j}");
        let p = &j["generators"][0]["progression"];
        assert_eq!(p["stopped"], "until");
        let cps: Vec<u64> = p["checkpoints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["bytes"].as_u64().unwrap())
            .collect();
        assert_eq!(cps, vec![1 << 25, 1 << 26], "{g}");
        assert_eq!(p["bytes"], 1u64 << 26);
        assert_eq!(p["first_failure"], serde_json::Value::Null);
        // Every check ran on the same words: all of them, at the last checkpoint.
        let words = (1u64 << 26) / p["word_bytes"].as_u64().unwrap();
        for c in j["generators"][0]["checks"].as_array().unwrap() {
            assert_eq!(c["samples"], words, "{g}: {c}");
            assert_eq!(c["verdict"]["kind"], "pass", "{g}: {c}");
        }
    }
}

#[test]
fn keep_going_reads_past_the_first_failure_and_still_fails() {
    let (code, j) = run(&["xorshift64", "--until", "64MB", "--keep-going"]);
    assert_eq!(code, 1);
    let p = &j["generators"][0]["progression"];
    assert_eq!(p["stopped"], "until");
    assert_eq!(p["checkpoints"].as_array().unwrap().len(), 2);
    assert_eq!(p["first_failure"]["bytes"], 1u64 << 25);
}

#[test]
fn a_finite_stream_ends_with_a_checkpoint_at_its_length() {
    let n = 10_000_000usize;
    let bytes: Vec<u8> = words("pcg32", 1, n)
        .iter()
        .flat_map(|w| (*w as u32).to_le_bytes())
        .collect();
    let (o, j) = crate::common::pipe_into(&["run", "stdin", "--until", "fail"], &bytes);
    assert_eq!(o.status.code(), Some(0), "{j}");
    let p = &j["generators"][0]["progression"];
    assert_eq!(p["stopped"], "end_of_stream");
    let last = p["checkpoints"].as_array().unwrap().last().unwrap().clone();
    assert_eq!(last["bytes"], 4 * n as u64);
    assert_eq!(p["checkpoints"][0]["bytes"], 1u64 << 25);
}

#[test]
fn bad_until_sources_and_combinations_are_refused() {
    for (args, needle) in [
        (
            vec!["pcg32", "--until", "1MB"],
            "below the first checkpoint",
        ),
        (vec!["pcg32", "--until", "lots"], "is not a size"),
        (vec!["minstd", "--until", "1GB"], "low=16@minstd"),
        (vec!["--until", "1GB"], "name the source"),
    ] {
        let o = bin().arg("run").args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let o = bin()
        .args(["run", "pcg32", "--until", "1GB", "--profile", "smoke"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = bin()
        .args(["run", "pcg32", "--keep-going"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn sizes_parse_in_binary_units() {
    use rngharness::run::progressive::Until;
    assert_eq!(Until::parse("64GB").unwrap(), Until::Bytes(64 << 30));
    assert_eq!(Until::parse("1TiB").unwrap(), Until::Bytes(1 << 40));
    assert_eq!(Until::parse("2^33").unwrap(), Until::Bytes(1 << 33));
    assert_eq!(Until::parse("1e9").unwrap(), Until::Bytes(1_000_000_000));
    assert_eq!(Until::parse("32mb").unwrap(), Until::Bytes(1 << 25));
    assert_eq!(Until::parse("FAIL").unwrap(), Until::Fail);
    assert!(Until::parse("20000PB").is_err());
    assert!(Until::parse("0x10").is_err());
}

/// The whole battery fed `w` in blocks of `cut` words.
fn fed(bits: u32, w: &[u64], cut: usize) -> Vec<serde_json::Value> {
    let mut accs = stream::battery(bits);
    for block in w.chunks(cut) {
        accs.iter_mut().for_each(|a| a.feed(block));
    }
    accs.iter().map(|a| a.state()).collect()
}

#[test]
fn states_do_not_depend_on_how_the_stream_is_cut() {
    // 300 000 words: partial matrices, tuples and blocks at every scale are in progress.
    let w = words("splitmix64", 5, 300_000);
    let whole = fed(64, &w, w.len());
    for cut in [1usize, 3, 17, 4096, 65_536, 99_999] {
        assert_eq!(fed(64, &w, cut), whole, "blocks of {cut}");
    }
    let w32: Vec<u64> = w.iter().map(|x| x >> 32).collect();
    assert_eq!(fed(32, &w32, 7), fed(32, &w32, w32.len()));
}

#[test]
fn a_restored_state_goes_on_exactly_as_the_uninterrupted_run() {
    let w = words("pcg32", 9, 400_000);
    let bands = Bands::default();
    let (a, b) = w.split_at(123_457);
    let mut straight = stream::battery(32);
    straight.iter_mut().for_each(|x| x.feed(&w));
    let mut first = stream::battery(32);
    first.iter_mut().for_each(|x| x.feed(a));
    let saved: Vec<serde_json::Value> = first.iter().map(|x| x.state()).collect();
    // Through JSON text, as a checkpoint file holds it.
    let text = serde_json::to_string(&saved).unwrap();
    let saved: Vec<serde_json::Value> = serde_json::from_str(&text).unwrap();
    let mut resumed = stream::battery(32);
    for (r, s) in resumed.iter_mut().zip(&saved) {
        r.restore(s).unwrap();
        r.feed(b);
    }
    for (s, r) in straight.iter().zip(&resumed) {
        assert_eq!(s.state(), r.state(), "{}", stream::label(s.as_ref()));
        assert_eq!(s.evaluate(&bands), r.evaluate(&bands));
    }
    // A state of other parameters is refused, naming the checkpoint.
    let mut other = rank::FoldRank::new(32, 1, 256);
    let bad = other.restore(&serde_json::json!({"counts": [1, 2]}));
    assert!(bad.unwrap_err().to_string().contains("checkpoint state"));
}

/// Builds a fresh accumulator.
type Make = dyn Fn() -> Box<dyn Accumulator>;

/// p-values of one accumulator over `seeds` seeds of a good generator, `n` words each.
fn null_pvalues(
    make: &dyn Fn() -> Box<dyn Accumulator>,
    spec: &str,
    seeds: u64,
    n: usize,
) -> Vec<f64> {
    let bands = Bands::default();
    (0..seeds)
        .map(|s| {
            let mut a = make();
            a.feed(&words(spec, 1000 + s, n));
            let o = a.evaluate(&bands);
            o.p_value
                .unwrap_or_else(|| panic!("{}: {o:?}", stream::label(a.as_ref())))
                .p()
        })
        .collect()
}

/// KS distance of `p` from uniform.
fn ks_uniform(mut p: Vec<f64>) -> f64 {
    p.sort_by(f64::total_cmp);
    let n = p.len() as f64;
    p.iter()
        .enumerate()
        .map(|(i, &x)| (x - i as f64 / n).max((i + 1) as f64 / n - x))
        .fold(0.0, f64::max)
}

#[test]
fn continuous_accumulators_are_uniform_under_the_null() {
    // 120 seeds of xoshiro256++ at 2^17 words; the KS critical value at 1e-3 for n = 120 is
    // 1.95/√120 = 0.178. Fixed seeds: a failure here is reproducible.
    let cases: Vec<(&str, Box<Make>)> = vec![
        (
            "weight",
            Box::new(|| Box::new(weight::WeightTuples::new(64))),
        ),
        (
            "low8",
            Box::new(|| Box::new(frequency::Frequency::new(64, frequency::Lane::LowByte))),
        ),
        (
            "top16",
            Box::new(|| Box::new(frequency::Frequency::new(64, frequency::Lane::Top))),
        ),
        (
            "bitcount",
            Box::new(|| Box::new(bitcount::BitCount::new(64))),
        ),
    ];
    for (name, make) in &cases {
        let p = null_pvalues(make.as_ref(), "xoshiro256++", 120, 1 << 19);
        let d = ks_uniform(p);
        assert!(d < 0.178, "{name}: KS distance {d}");
    }
}

#[test]
fn the_rank_accumulator_is_conservative_under_the_null() {
    // 64×64 matrices of the low bit (4096 words each), 60 per seed (chi-square regime),
    // 150 seeds: the discrete p-values satisfy P(p ≤ α) ≤ α up to binomial noise (+3σ).
    let make = || Box::new(rank::FoldRank::new(64, 1, 64)) as Box<dyn Accumulator>;
    let p = null_pvalues(&make, "splitmix64", 150, 60 * 4096);
    for alpha in [0.05, 0.1, 0.25] {
        let k = p.iter().filter(|&&x| x <= alpha).count() as f64;
        let bound = 150.0 * alpha + 3.0 * (150.0 * alpha * (1.0 - alpha)).sqrt();
        assert!(k <= bound, "P(p ≤ {alpha}) = {}/150", k);
    }
}

#[test]
fn every_accumulator_catches_a_known_bad_input() {
    let bands = Bands::default();
    let good = words("xoshiro256++", 1, 1 << 20);
    let judge = |a: &mut dyn Accumulator, w: &[u64]| {
        a.feed(w);
        a.evaluate(&bands).verdict
    };
    // rank: xorshift64's low bits are an LFSR of order 64.
    let lin = words("xorshift64", 1, 1 << 20);
    assert_eq!(
        judge(&mut rank::FoldRank::new(64, 1, 256), &lin),
        Verdict::Fail
    );
    assert_eq!(
        judge(&mut rank::FoldRank::new(64, 1, 256), &good),
        Verdict::Pass
    );
    // weight-tuples: a word's weight repeated in the next (w, then w rotated).
    let echo: Vec<u64> = good.iter().flat_map(|&w| [w, w.rotate_left(17)]).collect();
    assert_eq!(
        judge(&mut weight::WeightTuples::new(64), &echo),
        Verdict::Fail
    );
    assert_eq!(
        judge(&mut weight::WeightTuples::new(64), &good),
        Verdict::Pass
    );
    // frequency: a top lane that misses one value in 64 (the top 6 bits never all ones).
    let holes: Vec<u64> = good
        .iter()
        .map(|&w| if w >> 58 == 63 { w ^ (1 << 63) } else { w })
        .collect();
    let top = || frequency::Frequency::new(64, frequency::Lane::Top);
    assert_eq!(judge(&mut top(), &holes), Verdict::Fail);
    assert_eq!(judge(&mut top(), &good), Verdict::Pass);
    let low = || frequency::Frequency::new(64, frequency::Lane::LowByte);
    let odd: Vec<u64> = good.iter().map(|&w| w | 1).collect();
    assert_eq!(judge(&mut low(), &odd), Verdict::Fail);
    assert_eq!(judge(&mut low(), &good), Verdict::Pass);
    // bit-count: one bit in 64 set with probability ¼ (an AND of two words' bit 0).
    let biased: Vec<u64> = good
        .chunks_exact(2)
        .map(|c| (c[0] & !1) | (c[0] & c[1] & 1))
        .collect();
    assert_eq!(
        judge(&mut bitcount::BitCount::new(64), &biased),
        Verdict::Fail
    );
    assert_eq!(
        judge(&mut bitcount::BitCount::new(64), &good),
        Verdict::Pass
    );
}

#[test]
fn an_interrupted_progressive_run_reports_its_checkpoints() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = bin()
        .args(["run", "pcg32", "--until", "fail", "--json", "r.json", "-q"])
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let path = dir.path().join("r.json");
    let t0 = std::time::Instant::now();
    loop {
        if let Ok(text) = std::fs::read_to_string(&path)
            && let Ok(j) = serde_json::from_str::<serde_json::Value>(&text)
            && j["generators"][0]["progression"]["checkpoints"]
                .as_array()
                .is_some_and(|c| !c.is_empty())
        {
            break;
        }
        assert!(t0.elapsed().as_secs() < 60, "no checkpoint written");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    signal(&child, "-INT");
    assert_eq!(child.wait().unwrap().code(), Some(130));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(j["interrupted"], true);
    assert_eq!(j["partial"], true);
    let cps = j["generators"][0]["progression"]["checkpoints"]
        .as_array()
        .unwrap();
    assert!(!cps.is_empty());
    assert_eq!(cps[0]["bytes"], 1u64 << 25);
    assert_eq!(j["generators"][0]["checks"].as_array().unwrap().len(), 6);
}

/// The must-hold of the progressive battery at full length: the good 64-bit and 32-bit
/// generators read to 2^33 bytes without a FAIL (fixed seed). About a minute on two cores.
#[test]
#[ignore]
fn good_generators_pass_to_2_33_bytes() {
    for g in ["pcg32", "xoshiro256++", "splitmix64", "mt19937-64"] {
        let (code, j) = run(&[g, "--until", "8GB"]);
        assert_eq!(code, 0, "{g}: {j}");
        assert_eq!(j["generators"][0]["progression"]["bytes"], 1u64 << 33);
    }
}

/// Send `sig` (`-INT`, `-TERM`) to `child`.
fn signal(child: &std::process::Child, sig: &str) {
    let k = std::process::Command::new("kill")
        .arg(sig)
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(k.success());
}

/// A report without what differs between two runs of the same work: timings and the
/// envelope's command line and date.
fn timeless(v: &serde_json::Value) -> serde_json::Value {
    match v {
        serde_json::Value::Object(m) => m
            .iter()
            .filter(|(k, _)| !matches!(k.as_str(), "seconds" | "created" | "command"))
            .map(|(k, v)| (k.clone(), timeless(v)))
            .collect(),
        serde_json::Value::Array(a) => a.iter().map(timeless).collect(),
        v => v.clone(),
    }
}

#[test]
fn a_resumed_run_ends_with_the_uninterrupted_report() {
    let args = ["run", "pcg32", "--seed", "11", "--until", "128MB", "-q"];
    let whole = tempfile::tempdir().unwrap();
    let o = bin()
        .args(args)
        .args(["--json", "r.json"])
        .current_dir(whole.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let want: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.path().join("r.json")).unwrap())
            .unwrap();
    // The same run, killed after its first checkpoint's state is written.
    let dir = tempfile::tempdir().unwrap();
    crate::common::run_until_first_state_then_term(
        dir.path(),
        &[&args[..], &["--json", "r.json"]].concat(),
    );
    let cut: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).unwrap()).unwrap();
    let done = cut["generators"][0]["progression"]["checkpoints"]
        .as_array()
        .map_or(0, |c| c.len());
    assert!(
        done < 3,
        "the run was cut before its last checkpoint ({done} done)"
    );
    let o = bin()
        .args(["run", "--resume", "r.state.json", "-q"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let got: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).unwrap()).unwrap();
    assert_eq!(timeless(&got), timeless(&want));
    // A state of another kind, or a damaged one, is refused with the file's name.
    std::fs::write(dir.path().join("bad.json"), "{\"kind\": \"run\"}").unwrap();
    let o = bin()
        .args(["run", "--resume", "bad.json"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.json"));
}
