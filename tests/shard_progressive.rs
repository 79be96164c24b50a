//! Sharded progressive runs (`run SPEC --until SIZE --shard i/N`) and their `merge`: each
//! shard reads its own substream (an exact jump into the run seed's stream, a derived seed,
//! or a file's byte range) at its own doubling checkpoints and keeps every checkpoint's
//! accumulator states; `merge` adds them checkpoint by checkpoint — the merged counts are the
//! sum, bit for bit — and judges each merged checkpoint once. A known-bad generator still
//! fails after merging, a good one passes; shards that stopped at different checkpoints are
//! merged over their common prefix; a shard resumes like any progressive run.

use crate::common::{run_in, stderr};
use serde_json::Value;
use std::path::Path;

fn read(dir: &Path, name: &str) -> Value {
    serde_json::from_slice(&std::fs::read(dir.join(name)).unwrap()).unwrap()
}

/// `run ARGS --shard i/N --json shard-i.json` for every i, then `merge`; the merge's exit
/// status and the merged report.
fn shards_and_merge(dir: &Path, args: &[&str], n: u32) -> (i32, Value) {
    let mut names = Vec::new();
    for i in 0..n {
        let (spec, name) = (format!("{i}/{n}"), format!("shard-{i}.json"));
        let mut a = vec!["run"];
        a.extend_from_slice(args);
        a.extend(["--shard", &spec, "--json", &name, "-q"]);
        let o = run_in(dir, &a);
        assert_eq!(o.status.code(), Some(0), "{a:?}: {}", stderr(&o));
        names.push(name);
    }
    let mut m = vec!["merge"];
    m.extend(names.iter().map(String::as_str));
    m.extend(["--json", "merged.json"]);
    let o = run_in(dir, &m);
    (o.status.code().unwrap_or(-1), read(dir, "merged.json"))
}

fn progression(r: &Value) -> &Value {
    &r["generators"][0]["progression"]
}

/// A state's count array as integers (counts are decimal strings).
fn ints(v: &Value) -> Vec<u128> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| match x {
            Value::String(s) => s.parse().unwrap(),
            x => x.as_u64().unwrap() as u128,
        })
        .collect()
}

/// The count arrays of an accumulator's state (every array of integers in it but the block
/// in progress).
fn count_arrays(state: &Value) -> Vec<(String, Vec<u128>)> {
    state
        .as_object()
        .unwrap()
        .iter()
        .filter(|(k, v)| v.is_array() && matches!(k.as_str(), "counts" | "blocks" | "squares"))
        .map(|(k, v)| (k.clone(), ints(v)))
        .collect()
}

#[test]
fn progressive_shards_merge_checkpoint_by_checkpoint_to_the_sum_of_their_counts() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let args = ["xoshiro256++", "--seed", "3", "--until", "128MB"];
    let (code, merged) = shards_and_merge(d, &args, 2);
    assert_eq!(code, 0, "a good generator passes: {merged}");
    let shards = [read(d, "shard-0.json"), read(d, "shard-1.json")];
    // Shard i jumps to word i·(2^27 / 8 / 2) of the run seed's stream.
    for (i, s) in shards.iter().enumerate() {
        let sub = &progression(s)["substream"];
        assert_eq!(sub["method"], "jump");
        assert_eq!(sub["start_word"], (i as u64) << 23);
    }
    let m = progression(&merged);
    let cps = m["checkpoints"].as_array().unwrap();
    assert_eq!(cps.len(), 2);
    assert_eq!(m["bytes"], 1u64 << 27);
    for (j, cp) in cps.iter().enumerate() {
        assert_eq!(cp["bytes"], 1u64 << (26 + j));
        let states = cp["states"].as_array().unwrap();
        for (a, merged_state) in states.iter().enumerate() {
            let parts: Vec<&Value> = shards
                .iter()
                .map(|s| &progression(s)["checkpoints"][j]["states"][a])
                .collect();
            for (key, got) in count_arrays(merged_state) {
                let mut want = vec![0u128; got.len()];
                for p in &parts {
                    for (w, x) in want.iter_mut().zip(ints(&p[&key])) {
                        *w += x;
                    }
                }
                assert_eq!(got, want, "checkpoint {j}, accumulator {a}, {key}: the sum");
            }
            let words: u128 = parts
                .iter()
                .map(|p| ints(&Value::Array(vec![p["words"].clone()]))[0])
                .sum();
            assert_eq!(
                ints(&Value::Array(vec![merged_state["words"].clone()]))[0],
                words
            );
        }
        for r in cp["results"].as_array().unwrap() {
            assert_eq!(r["verdict"]["kind"], "pass", "checkpoint {j}: {r}");
        }
    }
    // The shards' substreams are the single run's words [0, 2^23) and [2^23, 2^24): the
    // merged frequency counts of the last checkpoint are one process's over all of them.
    let one_dir = tempfile::tempdir().unwrap();
    let o = run_in(
        one_dir.path(),
        &[
            "run",
            "xoshiro256++",
            "--seed",
            "3",
            "--until",
            "128MB",
            "--shard",
            "0/1",
            "--json",
            "one.json",
            "-q",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let one = read(one_dir.path(), "one.json");
    let last = |r: &Value| {
        let c = progression(r)["checkpoints"].as_array().unwrap();
        c[c.len() - 1]["states"].clone()
    };
    let (a, b) = (last(&merged), last(&one));
    let labels = |r: &Value| -> Vec<String> {
        let c = progression(r)["checkpoints"].as_array().unwrap();
        c[c.len() - 1]["results"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x["check"].as_str().unwrap().to_string())
            .collect()
    };
    let mut compared = 0;
    for (k, label) in labels(&merged).iter().enumerate() {
        if label.starts_with("frequency") || label.starts_with("rank:fold=1") {
            assert_eq!(a[k]["counts"], b[k]["counts"], "{label}");
            compared += 1;
        }
    }
    assert_eq!(compared, 3);
}

#[test]
fn a_known_bad_generator_fails_after_merging_and_a_derived_seed_one_passes() {
    let dir = tempfile::tempdir().unwrap();
    let (code, merged) = shards_and_merge(dir.path(), &["xorshift64", "--until", "64MB"], 2);
    assert_eq!(code, 1, "{merged}");
    let m = progression(&merged);
    assert_eq!(m["stopped"], "first_failure");
    assert_eq!(m["first_failure"]["bytes"], 1u64 << 26);
    // The low bit's rank, the engine's linear signature, fails on the merged counts.
    let rank = &m["checkpoints"][0]["results"][0];
    assert!(rank["check"].as_str().unwrap().starts_with("rank:fold=1"));
    assert_eq!(rank["verdict"]["kind"], "fail", "{rank}");
    // splitmix64 has no jump: each shard gets a seed derived from the run seed and its index.
    let dir = tempfile::tempdir().unwrap();
    let (code, merged) = shards_and_merge(
        dir.path(),
        &["splitmix64", "--seed", "5", "--until", "64MB"],
        2,
    );
    assert_eq!(code, 0, "{merged}");
    let seeds: Vec<Value> = (0..2)
        .map(|i| {
            let s = read(dir.path(), &format!("shard-{i}.json"));
            let sub = progression(&s)["substream"].clone();
            assert_eq!(sub["method"], "derived seed");
            sub["seed"].clone()
        })
        .collect();
    assert_ne!(seeds[0], seeds[1]);
}

#[test]
fn shards_stopped_at_different_checkpoints_merge_over_their_common_prefix() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (_, whole) = shards_and_merge(d, &["xoshiro256++", "--seed", "3", "--until", "128MB"], 2);
    assert_eq!(
        progression(&whole)["checkpoints"].as_array().unwrap().len(),
        2
    );
    // Shard 1 as if it had stopped after its first checkpoint.
    let mut s1 = read(d, "shard-1.json");
    let p = s1["generators"][0]["progression"].as_object_mut().unwrap();
    p.get_mut("checkpoints")
        .unwrap()
        .as_array_mut()
        .unwrap()
        .pop();
    p.insert("stopped".into(), "end_of_stream".into());
    std::fs::write(d.join("shard-1.json"), s1.to_string()).unwrap();
    let o = run_in(
        d,
        &["merge", "shard-0.json", "shard-1.json", "--json", "m.json"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let m = read(d, "m.json");
    let p = progression(&m);
    assert_eq!(p["checkpoints"].as_array().unwrap().len(), 1);
    assert_eq!(p["checkpoints"][0], progression(&whole)["checkpoints"][0]);
    assert_eq!(p["stopped"], "end_of_stream");
    let note = p["substream"]["note"].as_str().unwrap();
    assert!(note.contains("different checkpoints"), "{note}");
}

#[test]
fn a_file_is_shared_by_byte_ranges_and_until_fail_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = run_in(d, &["gen", "xoshiro256++", "-n", "4194304", "-f", "bin"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::write(d.join("w.bin"), &o.stdout).unwrap();
    let (code, merged) = shards_and_merge(d, &["file:w.bin,u64le", "--until", "32MB"], 2);
    assert_eq!(code, 0, "{merged}");
    let s0 = read(d, "shard-0.json");
    assert_eq!(progression(&s0)["substream"]["method"], "byte range");
    assert_eq!(progression(&s0)["bytes"], 1u64 << 24);
    assert_eq!(progression(&merged)["bytes"], 1u64 << 25);
    let o = run_in(
        d,
        &["run", "pcg32", "--until", "fail", "--shard", "0/2", "-q"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--until SIZE"), "{}", stderr(&o));
}

/// A report without timings and the envelope's command line and date.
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

#[test]
fn a_killed_shard_resumes_to_the_uninterrupted_shard_report() {
    let args = [
        "run",
        "xoshiro256++",
        "--seed",
        "11",
        "--until",
        "256MB",
        "--shard",
        "1/2",
        "-q",
    ];
    let whole = tempfile::tempdir().unwrap();
    let mut a = args.to_vec();
    a.extend(["--json", "r.json"]);
    let o = run_in(whole.path(), &a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let want = read(whole.path(), "r.json");
    let dir = tempfile::tempdir().unwrap();
    crate::common::run_until_first_state_then_term(dir.path(), &a);
    let cut = read(dir.path(), "r.json");
    let done = progression(&cut)["checkpoints"]
        .as_array()
        .map_or(0, |c| c.len());
    assert!(done < 3, "cut before its last checkpoint ({done} done)");
    let o = run_in(dir.path(), &["run", "--resume", "r.state.json", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let got = read(dir.path(), "r.json");
    assert_eq!(timeless(&got), timeless(&want));
    assert_eq!(got["shard"]["index"], 1);
}

#[test]
fn absorbing_states_sums_the_counts_and_refuses_a_damaged_state() {
    use rngharness::check::stream;
    use rngharness::generator::Seed;
    use rngharness::spec::GeneratorSpec;
    let fed = |seed: u64| {
        let mut g = GeneratorSpec::parse("xoshiro256++")
            .unwrap()
            .build(Seed::Exact(seed))
            .unwrap();
        let mut w = vec![0u64; 100_003];
        g.fill_words(&mut w);
        let mut b = stream::battery(64);
        b.iter_mut().for_each(|a| a.feed(&w));
        b
    };
    let (a, b) = (fed(1), fed(2));
    let mut m = stream::battery(64);
    for (k, acc) in m.iter_mut().enumerate() {
        acc.absorb(&a[k].state()).unwrap();
        acc.absorb(&b[k].state()).unwrap();
        assert_eq!(acc.words(), a[k].words() + b[k].words());
        for (key, got) in count_arrays(&acc.state()) {
            let want: Vec<u128> = ints(&a[k].state()[&key])
                .iter()
                .zip(ints(&b[k].state()[&key]))
                .map(|(x, y)| x + y)
                .collect();
            assert_eq!(got, want, "{} {key}", acc.id());
        }
    }
    for acc in m.iter_mut() {
        let err = acc.absorb(&serde_json::json!({"counts": "lots"}));
        assert!(err.is_err(), "{}", acc.id());
    }
}
