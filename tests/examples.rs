//! The committed examples in `reports/examples/` are what the tool writes today: the smoke
//! report is rerun from its own recorded command and compared field by field, timings and
//! the envelope's `command` and `created` aside (the only fields that may differ between
//! two runs of the same command).

use crate::common::root;
use serde_json::Value;

/// Drop what may differ between two runs of one command.
fn comparable(mut j: Value) -> Value {
    let o = j.as_object_mut().unwrap();
    o.remove("command");
    o.remove("created");
    for g in o["generators"].as_array_mut().unwrap() {
        for c in g["checks"].as_array_mut().unwrap() {
            c.as_object_mut().unwrap().remove("seconds");
        }
    }
    j
}

#[test]
fn the_committed_smoke_report_is_current() {
    let path = root().join("reports/examples/smoke-minstd-randu-mt19937.json");
    let committed: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    // Its own command, with the report on stdout instead of under --out.
    let command: Vec<String> = committed["command"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap().to_string())
        .collect();
    assert_eq!(command[..2], ["rngharness", "run"], "{command:?}");
    let mut args = Vec::new();
    let mut rest = command[1..].iter();
    while let Some(a) = rest.next() {
        match a.as_str() {
            "--out" | "--json" => {
                rest.next();
            }
            "-q" | "--quiet" => {}
            _ => args.push(a.clone()),
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let out = crate::common::bin()
        .args(&args)
        .args(["--json", "-", "--quiet"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let now: Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!("{e}: {}", String::from_utf8_lossy(&out.stderr));
    });
    assert_eq!(
        out.status.code(),
        committed["summary"]["exit_code"].as_i64().map(|c| c as i32)
    );
    let (now, committed) = (comparable(now), comparable(committed));
    if now != committed {
        let (a, b) = (now.to_string(), committed.to_string());
        let at = a.chars().zip(b.chars()).take_while(|(x, y)| x == y).count();
        let around =
            |t: &str| -> String { t.chars().skip(at.saturating_sub(200)).take(400).collect() };
        panic!(
            "reports/examples/smoke-minstd-randu-mt19937.json is stale: regenerate it with \
             `rngharness run minstd randu mt19937 --profile smoke --out reports/examples -q`\n\
             now:       …{}\ncommitted: …{}",
            around(&a),
            around(&b)
        );
    }
}

/// The README's stream example works as written (`gen … --format bin > words.bin`, then
/// `run file:words.bin,u32le`: before, the file was read as u64be and was too short), and the
/// README states how many words `smoke` reads from a stream: the sum of the words every check
/// consumed, to three significant digits.
#[test]
fn the_readme_stream_example_works_and_states_the_words_smoke_reads() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let gen_line = "rngharness gen mt19937 --count 2^25 --format bin > words.bin";
    let run_line = "rngharness run file:words.bin,u32le";
    assert!(readme.contains(gen_line) && readme.contains(run_line));
    let dir = tempfile::tempdir().unwrap();
    let file = std::fs::File::create(dir.path().join("words.bin")).unwrap();
    let status = crate::common::bin()
        .args(["gen", "mt19937", "--count", "2^25", "--format", "bin"])
        .stdout(file)
        .status()
        .unwrap();
    assert!(status.success());
    let out = crate::common::bin()
        .args(["run", "file:words.bin,u32le", "--json", "-", "--quiet"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["profile"], "smoke");
    let checks = j["generators"][0]["checks"].as_array().unwrap();
    assert!(checks.iter().all(|c| c["verdict"]["kind"] != "not_run"));
    let read: u64 = checks
        .iter()
        .map(|c| c["samples"].as_u64().unwrap_or(0))
        .sum();
    let text = format!("{:.2}·10^7", read as f64 / 1e7);
    assert!(
        readme.contains(&format!("| `smoke` | {text} ")),
        "README: smoke reads {read} words ({text})"
    );
}
