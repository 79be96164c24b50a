//! Partial reports: a run stopped mid-way leaves valid JSON with `partial: true` and the
//! checks that finished, and a partial report that cannot be written is reported, not
//! swallowed.

use crate::common::bin;
use std::process::Stdio;
use std::time::{Duration, Instant};

/// Poll `path` until it holds a JSON report with at least `checks` finished checks.
fn wait_for_report(path: &std::path::Path, checks: usize) -> serde_json::Value {
    let t0 = Instant::now();
    loop {
        if let Ok(text) = std::fs::read_to_string(path)
            && let Ok(j) = serde_json::from_str::<serde_json::Value>(&text)
            && j["summary"]["checks"].as_u64().unwrap_or(0) >= checks as u64
        {
            return j;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "no partial report with {checks} checks at {}",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn a_run_killed_mid_way_leaves_the_finished_checks() {
    // The source sends 1000 words and stalls: the first check (a cycle search over 1000
    // words) finishes, the second blocks waiting for more; then SIGTERM.
    let dir = tempfile::tempdir().unwrap();
    let mut child = bin()
        .args([
            "run",
            "cmd:seq 1 1000; sleep 30,text-u32",
            "--check",
            "cycle:budget=1000",
            "--check",
            "ks-uniform:n=5000",
            "--json",
            "r.json",
            "--no-progress",
            "-q",
        ])
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let path = dir.path().join("r.json");
    let j = wait_for_report(&path, 1);
    assert_eq!(j["partial"], true, "{j}");
    assert_eq!(j["kind"], "run");
    let k = std::process::Command::new("kill")
        .arg("-TERM")
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(k.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(143));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(j["partial"], true);
    assert_eq!(j["interrupted"], true);
    assert_eq!(j["summary"]["exit_code"], 143);
    let checks = j["generators"][0]["checks"].as_array().unwrap();
    assert_eq!(checks.len(), 1, "only the finished check: {j}");
    assert_eq!(checks[0]["id"], "cycle");
    assert_eq!(checks[0]["verdict"]["kind"], "pass");
    assert_eq!(checks[0]["samples"], 1000);
    assert_eq!(j["summary"]["checks"], 1);
    // Its CSV is beside it, and no temporary file is left behind (every write is a rename).
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(names.contains(&"r.csv".to_string()), "{names:?}");
    assert!(
        names
            .iter()
            .all(|n| ["r.json", "r.csv", "r.svg", "r.html"].contains(&n.as_str())),
        "{names:?}"
    );
}

#[test]
fn a_partial_report_that_cannot_be_written_is_reported() {
    // After the first partial report, the report's path becomes a directory: the next
    // partial write fails, and the run says so on stderr (the final write fails too: exit 2).
    let dir = tempfile::tempdir().unwrap();
    let child = bin()
        .args([
            "run",
            "cmd:seq 1 1000; sleep 3; seq 1001 2000,text-u32",
            "--check",
            "cycle:budget=1000",
            "--check",
            "cycle:budget=1000,window=4",
            "--json",
            "r.json",
            "--no-progress",
            "-q",
        ])
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let path = dir.path().join("r.json");
    wait_for_report(&path, 1);
    std::fs::remove_file(&path).unwrap();
    std::fs::create_dir(&path).unwrap();
    std::fs::write(path.join("keep"), b"").unwrap();
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("a partial report could not be written"),
        "{err}"
    );
    assert_eq!(o.status.code(), Some(2), "{err}");
    // What the path named is left alone.
    assert!(path.join("keep").exists());
}
