//! The registry of stream accumulators and the choice of them (`run --until SIZE
//! --accumulators …`, `stream-battery:accumulators=…`): a choice resolves by its rules, is
//! recorded in the report and the checkpoint state, survives a resume and a shard merge, and a
//! bad one is refused by name. The streaming forms of autocorrelation, runs, hwd, weight
//! distribution and dft: exact
//! (the state does not depend on how the stream is cut, a restored state goes on as the
//! uninterrupted one, absorbed states sum), judged both ways, calibrated under the null.

use crate::common::words;
use crate::common::{bin, run_in, stderr};
use rngharness::check::stream::registry::{self, ACCUMULATORS};
use rngharness::check::stream::{self, Accumulator};
use rngharness::check::{autocorrelation, dft, hwd, runs, weight_distribution};
use rngharness::generator::Seed;
use rngharness::outcome::Verdict;
use rngharness::stats::Bands;
use serde_json::Value;
use std::path::Path;

/// `run ARGS --json - -q`: exit code, report and stderr.
fn run(args: &[&str]) -> (i32, Value, String) {
    let o = bin()
        .arg("run")
        .args(args)
        .args(["--json", "-", "-q"])
        .output()
        .unwrap();
    let j = serde_json::from_slice(&o.stdout).unwrap_or(Value::Null);
    (o.status.code().unwrap_or(-1), j, stderr(&o))
}

fn ids(parts: &[&str]) -> Vec<&'static str> {
    let parts: Vec<String> = parts.iter().map(|s| s.to_string()).collect();
    registry::resolve(&parts, "test").unwrap()
}

#[test]
fn a_choice_resolves_by_its_rules() {
    let default = registry::default_ids();
    assert_eq!(
        default,
        [
            "rank-low1",
            "rank-low8",
            "weight-tuples",
            "frequency-top16",
            "frequency-low8",
            "bit-count"
        ]
    );
    // The default battery is the registry's default entries, built in the same order.
    let built: Vec<String> = stream::battery(64)
        .iter()
        .map(|a| stream::label(a.as_ref()))
        .collect();
    let via: Vec<String> = registry::build(&default, 64)
        .iter()
        .map(|a| stream::label(a.as_ref()))
        .collect();
    assert_eq!(built, via);
    assert_eq!(
        stream::battery(8).len(),
        5,
        "no low byte lane in 8-bit words"
    );
    // `+` adds to the default, whatever order; a bare list replaces it; `-` removes.
    let mut want = default.clone();
    want.extend(["gap16", "fpf"]);
    assert_eq!(ids(&["+gap16,fpf"]), want);
    assert_eq!(ids(&["+fpf", "+gap16"]), want);
    assert_eq!(ids(&["fpf,gap16"]), ["gap16", "fpf"]);
    assert_eq!(ids(&["gap16/fpf"]), ["gap16", "fpf"], "`/` separates too");
    assert_eq!(ids(&["all"]).len(), ACCUMULATORS.len());
    assert_eq!(ids(&["-bit-count"]), default[..5]);
    assert_eq!(ids(&["all,-hwd"]).len(), ACCUMULATORS.len() - 1);
    for bad in ["nosuch", "+gap16,nosuch"] {
        let e = registry::resolve(&[bad.to_string()], "run --accumulators").unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("`nosuch`") && m.contains("run --accumulators"),
            "{m}"
        );
    }
    for empty in ["", "gap16,", "+", "gap16,-gap16"] {
        assert!(
            registry::resolve(&[empty.to_string()], "t").is_err(),
            "{empty:?}"
        );
    }
    // Ids are unique, and every entry builds at every width it is registered for.
    for (i, e) in ACCUMULATORS.iter().enumerate() {
        assert!(ACCUMULATORS[..i].iter().all(|f| f.id != e.id), "{}", e.id);
        for bits in [8, 16, 32, 64] {
            if let Some(a) = (e.build)(bits) {
                assert_eq!(a.words(), 0);
            } else {
                assert!(
                    (e.id, bits) == ("frequency-low8", 8) || (e.id == "birthday64" && bits < 32),
                    "{} at {bits} bits",
                    e.id
                );
            }
        }
    }
}

#[test]
fn list_shows_every_accumulator() {
    let o = bin().arg("list").output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    let section = text
        .split("\nstream accumulators")
        .nth(1)
        .expect("a section");
    for e in ACCUMULATORS {
        let line = section
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{} ", e.id)))
            .unwrap_or_else(|| panic!("{} listed", e.id));
        assert_eq!(line.contains(" * "), e.default, "{line}");
    }
}

#[test]
fn a_chosen_battery_passes_a_good_generator_and_is_recorded() {
    let (code, j, err) = run(&[
        "xoshiro256++",
        "--seed",
        "5",
        "--until",
        "2^27",
        "--stream",
        "+gap16,fpf",
    ]);
    assert_eq!(code, 0, "{err}");
    let g = &j["generators"][0];
    let mut want: Vec<Value> = registry::default_ids()
        .into_iter()
        .map(Value::from)
        .collect();
    want.extend(["gap16".into(), "fpf".into()]);
    assert_eq!(g["progression"]["accumulators"], Value::Array(want));
    let checks: Vec<&str> = g["checks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["id"].as_str().unwrap())
        .collect();
    assert_eq!(checks.len(), 8);
    assert_eq!(&checks[6..], ["gap16", "fpf"]);
    let cps = g["progression"]["checkpoints"].as_array().unwrap();
    assert_eq!(cps.len(), 3);
    assert_eq!(cps[2]["bytes"], 1u64 << 27);
    for c in g["checks"].as_array().unwrap() {
        assert_ne!(c["verdict"]["kind"], "fail", "{c}");
    }
    // Without the flag nothing is recorded: the report is as before.
    let (code, j, _) = run(&["xoshiro256++", "--until", "2^25"]);
    assert_eq!(code, 0);
    assert!(
        j["generators"][0]["progression"]
            .get("accumulators")
            .is_none()
    );
    assert_eq!(j["generators"][0]["checks"].as_array().unwrap().len(), 6);
}

#[test]
fn a_chosen_accumulator_names_the_first_failure() {
    // The random walk alone on a power-of-two LCG's 32-bit words (its low bits have short
    // periods): it fails at the first checkpoint, and the report says so by name.
    for (spec, id) in [
        ("lcg:m=2^32,a=1664525,c=1013904223", "random-walk"),
        ("high=16@randu", "gap16"),
        ("lcg:m=2^32,a=1664525,c=1013904223", "autocorrelation"),
        ("lcg:m=2^32,a=1664525,c=1013904223", "hwd"),
    ] {
        let (code, j, err) = run(&[spec, "--until", "2^26", "--accumulators", id]);
        assert_eq!(code, 1, "{spec} {id}: {err}");
        let p = &j["generators"][0]["progression"];
        assert_eq!(p["stopped"], "first_failure");
        let first = p["first_failure"]["check"].as_str().unwrap();
        assert!(first.starts_with(&format!("{id}:")), "{spec}: {first}");
        assert_eq!(p["first_failure"]["bytes"], 1u64 << 25);
    }
}

#[test]
fn bad_choices_are_refused_by_name() {
    let cases: [&[&str]; 4] = [
        &["pcg32", "--until", "2^25", "--accumulators", "gap16,nosuch"],
        &["pcg32", "--until", "2^25", "--stream", "+nosuch"],
        &["pcg32", "--check", "stream-battery:accumulators=+nosuch"],
        &["pcg32", "--until", "2^25", "--accumulators", ","],
    ];
    for args in cases {
        let (code, _, err) = run(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        let named = if args.last() == Some(&",") {
            "empty item"
        } else {
            "nosuch"
        };
        assert!(err.contains(named), "{args:?}: {err}");
    }
    // Without --until there is no progressive run to choose for.
    let (code, _, err) = run(&["pcg32", "--accumulators", "gap16"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--until"), "{err}");
}

#[test]
fn the_stream_battery_check_takes_the_choice() {
    let (code, j, err) = run(&[
        "xoshiro256++",
        "--seed",
        "2",
        "--check",
        "stream-battery:bytes=2^25,accumulators=+autocorrelation/runs",
    ]);
    assert_eq!(code, 0, "{err}");
    let c = &j["generators"][0]["checks"][0];
    assert_eq!(c["params"]["accumulators"], {
        let mut v = registry::default_ids();
        v.extend(["autocorrelation", "runs"]);
        v.join("/")
    });
    let per = c["figures"]["checks"].as_array().unwrap();
    assert_eq!(per.len(), 8);
    assert!(
        per[6]["check"]
            .as_str()
            .unwrap()
            .starts_with("autocorrelation")
    );
    // A chosen accumulator catches what it sees: the LCG's autocorrelation alone.
    let (code, j, _) = run(&[
        "lcg:m=2^32,a=1664525,c=1013904223",
        "--check",
        "stream-battery:bytes=2^25,accumulators=autocorrelation",
    ]);
    assert_eq!(code, 1);
    let c = &j["generators"][0]["checks"][0];
    assert_eq!(c["verdict"]["kind"], "fail");
    assert!(
        c["figures"]["worst"]
            .as_str()
            .unwrap()
            .starts_with("autocorrelation")
    );
    // The default has no `accumulators` parameter in its report.
    let (_, j, _) = run(&["pcg32", "--check", "stream-battery:bytes=2^25"]);
    assert!(
        j["generators"][0]["checks"][0]["params"]
            .get("accumulators")
            .is_none()
    );
}

/// A report without what differs between two runs of the same work.
fn timeless(v: &Value) -> Value {
    match v {
        Value::Object(m) => m
            .iter()
            .filter(|(k, _)| !matches!(k.as_str(), "seconds" | "created" | "command"))
            .map(|(k, v)| (k.clone(), timeless(v)))
            .collect(),
        Value::Array(a) => a.iter().map(timeless).collect(),
        v => v.clone(),
    }
}

fn read(dir: &Path, name: &str) -> Value {
    serde_json::from_slice(&std::fs::read(dir.join(name)).unwrap()).unwrap()
}

#[test]
fn a_resumed_chosen_battery_ends_with_the_uninterrupted_report() {
    let args = [
        "run",
        "pcg32",
        "--seed",
        "11",
        "--until",
        "128MB",
        "--accumulators",
        "+gap16,autocorrelation,runs,hwd",
        "-q",
    ];
    let whole = tempfile::tempdir().unwrap();
    let o = run_in(whole.path(), &[&args[..], &["--json", "r.json"]].concat());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let want = read(whole.path(), "r.json");
    let dir = tempfile::tempdir().unwrap();
    crate::common::run_until_first_state_then_term(
        dir.path(),
        &[&args[..], &["--json", "r.json"]].concat(),
    );
    let saved = read(dir.path(), "r.state.json");
    assert_eq!(
        saved["run"]["accumulators"],
        want["generators"][0]["progression"]["accumulators"]
    );
    let o = run_in(dir.path(), &["run", "--resume", "r.state.json", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(timeless(&read(dir.path(), "r.json")), timeless(&want));
    // A state whose choice was changed is refused, naming both.
    let mut edited = saved.clone();
    edited["run"]["accumulators"] = serde_json::json!(["gap16"]);
    std::fs::write(dir.path().join("e.state.json"), edited.to_string()).unwrap();
    let o = run_in(dir.path(), &["run", "--resume", "e.state.json", "-q"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("`gap16`"), "{}", stderr(&o));
    // A flag beside --resume is refused: the choice is the saved run's.
    let o = run_in(
        dir.path(),
        &["run", "--resume", "r.state.json", "--accumulators", "fpf"],
    );
    assert_eq!(o.status.code(), Some(2));
}

/// An accumulator's count array `key` in a state, as integers.
fn ints(state: &Value, key: &str) -> Vec<u128> {
    state[key]
        .as_array()
        .unwrap_or_else(|| panic!("`{key}` in {state}"))
        .iter()
        .map(|x| match x {
            Value::String(s) => s.parse().unwrap(),
            x => x.as_u64().unwrap() as u128,
        })
        .collect()
}

#[test]
fn shards_of_a_chosen_battery_merge_to_one_runs_counts() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let base = [
        "xoshiro256++",
        "--seed",
        "3",
        "--until",
        "128MB",
        "--accumulators",
        "fpf,gap16,autocorrelation",
    ];
    for i in 0..2 {
        let (spec, name) = (format!("{i}/2"), format!("shard-{i}.json"));
        let mut a = vec!["run"];
        a.extend_from_slice(&base);
        a.extend(["--shard", &spec, "--json", &name, "-q"]);
        let o = run_in(d, &a);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    let o = run_in(
        d,
        &["merge", "shard-0.json", "shard-1.json", "--json", "m.json"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let merged = read(d, "m.json");
    let mp = &merged["generators"][0]["progression"];
    assert_eq!(
        mp["accumulators"],
        serde_json::json!(["gap16", "fpf", "autocorrelation"])
    );
    // The shards read the single run's words [0, 2^23) and [2^23, 2^24): whole blocks of
    // every chosen accumulator, so the merged counts are one run's over all of them.
    let one = tempfile::tempdir().unwrap();
    let mut a = vec!["run"];
    a.extend_from_slice(&base);
    a.extend(["--shard", "0/1", "--json", "one.json", "-q"]);
    let o = run_in(one.path(), &a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let single = read(one.path(), "one.json");
    let last = |r: &Value| -> Value {
        let cps = r["generators"][0]["progression"]["checkpoints"]
            .as_array()
            .unwrap()
            .clone();
        cps.last().unwrap()["states"].clone()
    };
    let (ms, ss) = (last(&merged), last(&single));
    for (a, key) in [(0, "counts"), (1, "counts"), (2, "sums")] {
        assert_eq!(
            ints(&ms[a], key),
            ints(&ss[a], key),
            "accumulator {a} {key}"
        );
    }
    assert_eq!(
        merged["generators"][0]["checks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["p_value"].clone())
            .collect::<Vec<_>>(),
        single["generators"][0]["checks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["p_value"].clone())
            .collect::<Vec<_>>(),
        "the merged p-values are one run's"
    );
    // Shards of different choices are refused, naming both choices.
    let mut a = vec!["run", "xoshiro256++", "--seed", "3", "--until", "128MB"];
    a.extend(["--shard", "1/2", "--json", "other.json", "-q"]);
    let o = run_in(d, &a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = run_in(
        d,
        &["merge", "shard-0.json", "other.json", "--json", "x.json"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("different runs") && e.contains("gap16"), "{e}");
    // The default battery chosen by name is the default battery: its shards merge with
    // shards run without the flag.
    let mut a = vec!["run", "xoshiro256++", "--seed", "3", "--until", "128MB"];
    a.extend([
        "--accumulators",
        "default",
        "--shard",
        "0/2",
        "--json",
        "named.json",
        "-q",
    ]);
    let o = run_in(d, &a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = run_in(
        d,
        &["merge", "named.json", "other.json", "--json", "y.json"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// An accumulator fed `w` in blocks of `block` words.
fn fed(
    make: fn(u32) -> Box<dyn Accumulator>,
    bits: u32,
    w: &[u64],
    block: usize,
) -> Box<dyn Accumulator> {
    let mut a = make(bits);
    for c in w.chunks(block.max(1)) {
        a.feed(c);
    }
    a
}

/// Same words ⇒ bitwise equal state, however cut; a state written as JSON and restored goes
/// on as the uninterrupted accumulator; absorbed states sum their counts (`keys`); a damaged
/// state is refused naming the checkpoint.
fn assert_exact(make: fn(u32) -> Box<dyn Accumulator>, bits: u32, w: &[u64], keys: &[&str]) {
    let bands = Bands::default();
    let whole = fed(make, bits, w, w.len());
    for block in [1usize, 7, 4096, 65536] {
        assert_eq!(
            fed(make, bits, w, block).state(),
            whole.state(),
            "blocks of {block}"
        );
    }
    for cut in [1, 4095, 4096, w.len() / 3 + 5] {
        let (a, b) = w.split_at(cut);
        let text = serde_json::to_string(&fed(make, bits, a, a.len()).state()).unwrap();
        let mut resumed = make(bits);
        resumed
            .restore(&serde_json::from_str(&text).unwrap())
            .unwrap();
        resumed.feed(b);
        assert_eq!(resumed.state(), whole.state(), "cut at {cut}");
        assert_eq!(resumed.evaluate(&bands), whole.evaluate(&bands));
        assert_eq!(resumed.words(), w.len() as u64);
        let (sa, sb) = (
            fed(make, bits, a, a.len()).state(),
            fed(make, bits, b, b.len()).state(),
        );
        let mut merged = make(bits);
        merged.absorb(&sa).unwrap();
        merged.absorb(&sb).unwrap();
        let ms = merged.state();
        for key in keys {
            let want: Vec<u128> = ints(&sa, key)
                .iter()
                .zip(ints(&sb, key))
                .map(|(x, y)| x + y)
                .collect();
            assert_eq!(ints(&ms, key), want, "{key}, cut at {cut}");
        }
        assert_eq!(merged.words(), w.len() as u64);
    }
    let e = make(bits)
        .restore(&serde_json::json!({"counts": [1, 2]}))
        .unwrap_err();
    assert!(e.to_string().contains("checkpoint state"), "{e}");
    let mut bad = whole.state();
    bad["words"] = "x".into();
    assert!(make(bits).restore(&bad).is_err());
}

#[test]
fn the_new_streaming_forms_are_exact() {
    let w64 = words("xoshiro256++", 7, 3 << 16);
    let w32 = words("pcg32", 7, 3 << 16);
    assert_exact(autocorrelation::accumulator, 64, &w64, &["sums"]);
    assert_exact(autocorrelation::accumulator, 32, &w32, &["sums"]);
    assert_exact(runs::accumulator, 64, &w64, &["counts"]);
    assert_exact(runs::accumulator, 32, &w32, &["counts"]);
    assert_exact(hwd::accumulator, 64, &w64, &["counts", "sums"]);
    assert_exact(hwd::accumulator, 32, &w32, &["counts", "sums"]);
    // Autocorrelation over whole blocks: the sums are the fixed-size check's, which counts the
    // same bits in the same blocks.
    let mut a = autocorrelation::accumulator(64);
    a.feed(&w64[..1 << 12]);
    let mut sums = vec![0u64; 32];
    let mut chunks = w64[..1 << 12].to_vec();
    chunks.extend([0, 0]);
    autocorrelation::add_lag_sums(&chunks, 1 << 18, 32, &mut sums);
    let got: Vec<u64> = ints(&a.state(), "sums").iter().map(|&x| x as u64).collect();
    assert_eq!(got, sums);
}

#[test]
fn the_streaming_weight_distribution_is_exact_and_the_fixed_checks() {
    let w64 = words("xoshiro256++", 7, 3 << 16);
    let w32 = words("pcg32", 7, 3 << 16);
    let w8 = words("low=8@randu", 7, 3 << 16);
    assert_exact(weight_distribution::accumulator, 64, &w64, &["counts"]);
    assert_exact(weight_distribution::accumulator, 32, &w32, &["counts"]);
    assert_exact(weight_distribution::accumulator, 8, &w8, &["counts"]);
    // Over the same words (768 groups of 256, r = 0, [0, 1/8)) the fixed check's statistic,
    // cells and p-value are the streaming form's.
    for (spec, bits) in [("xoshiro256++", 64), ("pcg32", 32), ("low=8@randu", 8)] {
        let w = words(spec, 7, 3 << 16);
        let mut a = weight_distribution::accumulator(bits);
        a.feed(&w);
        let streamed = a.evaluate(&Bands::default());
        let fixed = fixed_outcome(spec, "weight-distribution:n=768");
        assert_eq!(streamed.statistic, fixed.statistic, "{spec}");
        assert_eq!(streamed.p_value, fixed.p_value, "{spec}");
        assert_eq!(streamed.verdict, fixed.verdict, "{spec}");
        for f in ["cells", "df", "groups", "mean_w"] {
            assert_eq!(streamed.figures.get(f), fixed.figures.get(f), "{spec} {f}");
        }
        assert_eq!(streamed.samples, fixed.samples);
    }
}

#[test]
fn the_streaming_weight_distribution_passes_good_words_and_fails_known_bad_ones() {
    let make = weight_distribution::accumulator;
    let good64 = words("xoshiro256++", 1, 1 << 20);
    let good32 = words("pcg32", 1, 1 << 20);
    assert_eq!(judge(make, 64, &good64).verdict, Verdict::Pass);
    assert_eq!(judge(make, 32, &good32).verdict, Verdict::Pass);
    // RANDU's low byte: its top three bits (bits 7 … 5) have period 2^8, which divides 256,
    // so every group has the same weight.
    let bad = judge(make, 8, &words("low=8@randu", 1, 1 << 18));
    assert_eq!(bad.verdict, Verdict::Fail, "{bad:?}");
    // Below 100 complete groups it is not run, with the reason.
    let short = judge(make, 64, &good64[..100 * 256 - 1]);
    match &short.verdict {
        Verdict::NotRun { reason } => assert!(reason.contains("100 complete groups"), "{reason}"),
        v => panic!("{v:?}"),
    }
    assert_eq!(short.samples, 100 * 256 - 1);
}

/// The fixed check `check` (id and parameters) run on `spec` seeded 7.
fn fixed_outcome(spec: &str, check: &str) -> rngharness::outcome::Outcome {
    crate::common::run_check(spec, Seed::Exact(7), check)
}

#[test]
fn the_streaming_dft_is_exact_and_the_fixed_check() {
    let w64 = words("xoshiro256++", 7, 3 << 16);
    let w32 = words("pcg32", 7, 3 << 16);
    assert_exact(dft::accumulator, 64, &w64, &["sums"]);
    assert_exact(dft::accumulator, 32, &w32, &["sums"]);
    // Over the same whole blocks (r = 0, every bit, 16 bands) the fixed check's Q and p, to
    // the fixed point's rounding.
    for (spec, bits, n) in [("xoshiro256++", 64, 1 << 16), ("pcg32", 32, 1 << 17)] {
        let w = words(spec, 7, n);
        let mut a = dft::accumulator(bits);
        a.feed(&w);
        let streamed = a.evaluate(&Bands::default());
        let fixed = fixed_outcome(spec, &format!("dft:n={n},b=16"));
        let (qs, qf) = (
            streamed.statistic.as_ref().unwrap().value,
            fixed.statistic.as_ref().unwrap().value,
        );
        assert!(
            (qs - qf).abs() <= 1e-9 * qf.max(1.0),
            "{spec}: {qs} vs {qf}"
        );
        let (ps, pf) = (streamed.p_value.unwrap().p(), fixed.p_value.unwrap().p());
        assert!((ps - pf).abs() < 1e-9, "{spec}: {ps} vs {pf}");
        assert_eq!(streamed.verdict, fixed.verdict, "{spec}");
        for f in ["df", "blocks", "block_bits", "ordinates_per_band"] {
            assert_eq!(streamed.figures.get(f), fixed.figures.get(f), "{spec} {f}");
        }
        assert_eq!(streamed.samples, n as u64);
    }
}

#[test]
fn the_streaming_dft_passes_good_words_and_fails_known_bad_ones() {
    let make = dft::accumulator;
    assert_eq!(
        judge(make, 64, &words("xoshiro256++", 1, 1 << 17)).verdict,
        Verdict::Pass
    );
    assert_eq!(
        judge(make, 32, &words("pcg32", 1, 1 << 17)).verdict,
        Verdict::Pass
    );
    // The low byte of a power-of-two LCG: bit k has period 2^(k+1) words, peaks in the
    // spectrum; and ANSI C's lowest bit packed into words, which alternates.
    for (spec, bits) in [
        ("low=8@lcg:m=2^32,a=1664525,c=1013904223", 8),
        ("fold=1@ansic", 32),
    ] {
        let bad = judge(make, bits, &words(spec, 1, 1 << 16));
        assert_eq!(bad.verdict, Verdict::Fail, "{spec}: {bad:?}");
    }
    // The whole words of that LCG pass: its short periods sit in one bit of 32 and spread
    // over every band alike, which this test cannot see.
    assert_eq!(
        judge(
            make,
            32,
            &words("lcg:m=2^32,a=1664525,c=1013904223", 1, 1 << 15)
        )
        .verdict,
        Verdict::Pass
    );
    // Below blocks × w = 10^4 it is not run, with the reason.
    let short = judge(make, 64, &words("xoshiro256++", 1, 128 * 39));
    match &short.verdict {
        Verdict::NotRun { reason } => assert!(reason.contains("≥ 10000"), "{reason}"),
        v => panic!("{v:?}"),
    }
}

/// One accumulator's outcome on `w`.
fn judge(
    make: fn(u32) -> Box<dyn Accumulator>,
    bits: u32,
    w: &[u64],
) -> rngharness::outcome::Outcome {
    let mut a = make(bits);
    a.feed(w);
    a.evaluate(&Bands::default())
}

#[test]
fn the_new_streaming_forms_pass_good_words_and_fail_known_bad_ones() {
    let good64 = words("xoshiro256++", 1, 1 << 22);
    let good32 = words("pcg32", 1, 1 << 21);
    let lcg = words("lcg:m=2^32,a=1664525,c=1013904223", 1, 1 << 21);
    for (make, bits, w) in [
        (
            autocorrelation::accumulator as fn(u32) -> Box<dyn Accumulator>,
            64,
            &good64[..1 << 18],
        ),
        (runs::accumulator, 64, &good64[..1 << 18]),
        (runs::accumulator, 32, &good32[..1 << 18]),
        (hwd::accumulator, 64, &good64[..]),
        (hwd::accumulator, 32, &good32[..]),
    ] {
        let o = judge(make, bits, w);
        assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
    }
    // The LCG's low bits alternate (autocorrelation) and its words' weights depend on the
    // words before (hwd).
    for make in [
        autocorrelation::accumulator as fn(u32) -> Box<dyn Accumulator>,
        hwd::accumulator,
    ] {
        let o = judge(make, 32, &lcg);
        assert_eq!(o.verdict, Verdict::Fail, "{o:?}");
    }
    // Runs: every pair of words sorted makes runs of two or more far too common.
    let mut sorted = good64[..1 << 18].to_vec();
    for p in sorted.chunks_mut(2) {
        p.sort_unstable();
    }
    assert_eq!(judge(runs::accumulator, 64, &sorted).verdict, Verdict::Fail);
    // Below their regimes they are not run, with the reason.
    let not_run = |o: &rngharness::outcome::Outcome| matches!(o.verdict, Verdict::NotRun { .. });
    let short = judge(hwd::accumulator, 64, &good64[..1 << 20]);
    assert!(not_run(&short), "{short:?}");
    assert!(not_run(&judge(
        autocorrelation::accumulator,
        64,
        &good64[..4095]
    )));
    assert!(not_run(&judge(runs::accumulator, 64, &good64[..2000])));
    // 16-bit words tie too often for the continuous law past 2^22 runs.
    let w16 = words("high=16@pcg32", 1, 1 << 24);
    assert_eq!(
        judge(runs::accumulator, 16, &w16[..1 << 16]).verdict,
        Verdict::Pass
    );
    let o = judge(runs::accumulator, 16, &w16);
    assert!(not_run(&o), "{o:?}");
}

/// The p-values of `make` over `seeds` seeds of `spec`, `n` words each: the smaller tail
/// doubled (discrete statistics) or the upper tail (continuous ones).
fn null(
    make: fn(u32) -> Box<dyn Accumulator>,
    bits: u32,
    spec: &str,
    seeds: u64,
    n: usize,
) -> Vec<(f64, f64)> {
    (0..seeds)
        .map(|s| {
            let o = judge(make, bits, &words(spec, 5000 + s, n));
            let p = o.p_value.unwrap_or_else(|| panic!("{spec}: {o:?}"));
            (p.p(), (2.0 * p.ln_min_tail().exp()).min(1.0))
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

/// One calibration row: KS distance (continuous) and the rates P(p ≤ α) for α = 0.01, 0.05,
/// 0.1 of the two-sided discrete p.
fn calibrate(
    name: &str,
    make: fn(u32) -> Box<dyn Accumulator>,
    bits: u32,
    spec: &str,
    seeds: u64,
    n: usize,
    continuous: bool,
) {
    let ps = null(make, bits, spec, seeds, n);
    let ks = ks_uniform(ps.iter().map(|p| p.0).collect());
    let crit = 1.95 / (seeds as f64).sqrt();
    let rates: Vec<f64> = [0.01, 0.05, 0.1]
        .iter()
        .map(|&a| ps.iter().filter(|p| p.1 <= a).count() as f64 / seeds as f64)
        .collect();
    println!(
        "{name:<16} {spec:<14} {seeds:>4} seeds × 2^{:.1} words: KS {ks:.3} (1e-3 critical {crit:.3}); P(p ≤ .01, .05, .1) = {:.3} {:.3} {:.3}",
        (n as f64).log2(),
        rates[0],
        rates[1],
        rates[2]
    );
    if continuous {
        assert!(ks < crit, "{name} {spec}: KS {ks}");
    } else {
        for (&a, &r) in [0.01, 0.05, 0.1].iter().zip(&rates) {
            let bound = a + 3.0 * (a * (1.0 - a) / seeds as f64).sqrt();
            assert!(r <= bound, "{name} {spec}: P(p ≤ {a}) = {r}");
        }
    }
}

#[test]
fn the_new_streaming_forms_are_calibrated_fast_subset() {
    calibrate(
        "autocorrelation",
        autocorrelation::accumulator,
        64,
        "xoshiro256++",
        80,
        1 << 14,
        false,
    );
    calibrate(
        "runs",
        runs::accumulator,
        64,
        "xoshiro256++",
        80,
        1 << 14,
        true,
    );
    calibrate("hwd", hwd::accumulator, 32, "pcg32", 24, 1_700_000, true);
    calibrate(
        "weight-dist",
        weight_distribution::accumulator,
        64,
        "xoshiro256++",
        80,
        1 << 18,
        true,
    );
    calibrate(
        "dft",
        dft::accumulator,
        64,
        "xoshiro256++",
        80,
        1 << 14,
        true,
    );
}

#[test]
#[ignore = "the streaming autocorrelation, runs and hwd over 200+ seeds (a minute in release): cargo test --release --test tests stream_registry -- --ignored --nocapture"]
fn the_new_streaming_forms_calibration_table() {
    for spec in ["xoshiro256++", "splitmix64"] {
        calibrate(
            "autocorrelation",
            autocorrelation::accumulator,
            64,
            spec,
            300,
            1 << 18,
            false,
        );
        calibrate("runs", runs::accumulator, 64, spec, 300, 1 << 18, true);
        calibrate("hwd", hwd::accumulator, 64, spec, 200, 1 << 22, true);
    }
    calibrate(
        "autocorrelation",
        autocorrelation::accumulator,
        32,
        "pcg32",
        300,
        1 << 18,
        false,
    );
    calibrate("runs", runs::accumulator, 32, "pcg32", 300, 1 << 18, true);
    calibrate("hwd", hwd::accumulator, 32, "pcg32", 200, 1 << 21, true);
    // The other optional accumulators, streaming forms of families calibrated at fixed size.
    use rngharness::check::{fpf, gap16, random_walk, sum_collector};
    calibrate(
        "random-walk",
        random_walk::accumulator,
        64,
        "xoshiro256++",
        200,
        1 << 20,
        false,
    );
    calibrate(
        "sum-collector",
        sum_collector::accumulator,
        64,
        "xoshiro256++",
        200,
        1 << 20,
        true,
    );
    calibrate(
        "gap16",
        gap16::accumulator,
        64,
        "xoshiro256++",
        200,
        1 << 21,
        true,
    );
    calibrate(
        "fpf",
        fpf::accumulator,
        64,
        "xoshiro256++",
        200,
        1 << 20,
        true,
    );
}

#[test]
#[ignore = "the streaming weight distribution over 300 seeds (seconds in release): cargo test --release --test tests stream_registry -- --ignored --nocapture"]
fn the_streaming_weight_distribution_calibration_table() {
    for (spec, bits) in [("xoshiro256++", 64), ("splitmix64", 64), ("pcg32", 32)] {
        calibrate(
            "weight-dist",
            weight_distribution::accumulator,
            bits,
            spec,
            300,
            1 << 20,
            true,
        );
    }
}

#[test]
#[ignore = "the streaming dft over 300 seeds (half a minute in release): cargo test --release --test tests stream_registry -- --ignored --nocapture"]
fn the_streaming_dft_calibration_table() {
    for (spec, bits) in [("xoshiro256++", 64), ("splitmix64", 64), ("pcg32", 32)] {
        calibrate("dft", dft::accumulator, bits, spec, 300, 1 << 16, true);
    }
}
