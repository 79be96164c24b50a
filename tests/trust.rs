//! What a run may be trusted with: paths it must not destroy, report names that say what
//! ran, sources that fail loudly, bounded resources and clean interrupts.

use crate::common::{bin, run_in, stderr};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn json_to_a_device_a_fifo_or_a_symlink_keeps_what_the_path_names() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A device (a null device of our own, `mknod n c 1 3`, where we may make one): written in
    // place, still a device, nothing beside it.
    let made = Command::new("mknod")
        .args(["n", "c", "1", "3"])
        .current_dir(d)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if made {
        let o = run_in(
            d,
            &["run", "minstd", "--check", "period", "--json", "n", "-q"],
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let m = std::fs::symlink_metadata(d.join("n")).unwrap();
        assert!(m.file_type().is_char_device());
        assert!(!d.join("n.csv").exists() && !d.join("n.svg").exists());
    }
    // A FIFO: its reader gets the one final document; it stays a FIFO.
    let fifo = d.join("fifo");
    let mk = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(mk.success());
    let f = fifo.clone();
    let reader = std::thread::spawn(move || std::fs::read_to_string(f).unwrap());
    let o = run_in(
        d,
        &["run", "minstd", "--check", "period", "--json", "fifo", "-q"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = reader.join().unwrap();
    let j: serde_json::Value = serde_json::from_str(&text).expect("one JSON document");
    assert_eq!(j["partial"], false);
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    assert!(!d.join("fifo.csv").exists() && !d.join("fifo.svg").exists());
    // A symlink: followed, its target replaced, the link kept.
    std::fs::write(d.join("real.json"), "old").unwrap();
    std::os::unix::fs::symlink("real.json", d.join("link.json")).unwrap();
    let o = run_in(
        d,
        &[
            "run",
            "minstd",
            "--check",
            "period",
            "--json",
            "link.json",
            "-q",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let link = std::fs::symlink_metadata(d.join("link.json")).unwrap();
    assert!(link.file_type().is_symlink());
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("real.json")).unwrap()).unwrap();
    assert_eq!(j["kind"], "run");
    assert!(d.join("link.csv").exists());
}

#[test]
fn a_run_of_chosen_checks_does_not_take_the_profiles_report_name() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(dir.path(), &["run", "minstd", "--check", "period", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let reports = dir.path().join("reports");
    assert!(reports.join("checks-period-minstd.json").exists());
    assert!(!reports.join("smoke-minstd.json").exists());
}

#[test]
fn a_command_that_exits_non_zero_is_an_error_even_when_not_read_to_its_end() {
    let dir = tempfile::tempdir().unwrap();
    let cmd = "cmd:head -c 2000 /dev/urandom; exit 3";
    let o = run_in(
        dir.path(),
        &[
            "run",
            cmd,
            "--check",
            "ks-uniform:n=100",
            "--json",
            "-",
            "-q",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = j["generators"][0]["checks"].as_array().unwrap();
    let msg = rows
        .iter()
        .find(|c| c["verdict"]["kind"] == "error")
        .expect("an error row")["verdict"]["message"]
        .to_string();
    assert!(
        msg.contains("head -c 2000") && msg.contains("exited with status 3"),
        "{msg}"
    );
    // A command that succeeds and is not read to its end is no error.
    let o = run_in(
        dir.path(),
        &[
            "run",
            "cmd:cat /dev/urandom",
            "--check",
            "ks-uniform:n=100",
            "-q",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_stream_shorter_than_the_cycle_budget_is_not_run() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(
        dir.path(),
        &[
            "run",
            "cmd:seq 1 20,text-u32",
            "--check",
            "cycle",
            "--json",
            "-",
            "-q",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &j["generators"][0]["checks"][0];
    assert_eq!(c["verdict"]["kind"], "not_run", "{c}");
    assert!(
        c["verdict"]["reason"]
            .as_str()
            .unwrap()
            .contains("needed 16777216 words for the budget, the stream had 20")
    );
    // A budget the stream covers is searched as asked: a pass.
    let o = run_in(
        dir.path(),
        &[
            "run",
            "cmd:seq 1 20,text-u32",
            "--check",
            "cycle:budget=20",
            "-q",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn resources_are_bounded_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(dir.path(), &["sampler", "cosine-hemisphere", "--n", "1e12"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    if Path::new("/proc/meminfo").exists() {
        let e = stderr(&o);
        assert!(e.contains("--n") && e.contains("TB"), "{e}");
    }
    for cmd in [
        vec!["run", "minstd", "--check", "period", "--jobs", "100000"],
        vec!["bench", "--scene", "lattice-trap", "--jobs", "100000"],
    ] {
        let o = run_in(dir.path(), &cmd);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("--jobs") && stderr(&o).contains("at most"));
    }
}

/// Whether process `pid` still runs (a zombie left for a parent that is gone does not).
fn running(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Ok(s) => !s
            .rsplit(')')
            .next()
            .unwrap_or("")
            .trim_start()
            .starts_with('Z'),
        Err(_) => false,
    }
}

/// The children of `pid`, from /proc.
fn children(pid: u32) -> Vec<u32> {
    std::fs::read_to_string(format!("/proc/{pid}/task/{pid}/children"))
        .unwrap_or_default()
        .split_whitespace()
        .filter_map(|s| s.parse().ok())
        .collect()
}

#[test]
fn an_interrupt_writes_the_partial_report_and_ends_the_child() {
    for (signal, code) in [("-TERM", 143), ("-INT", 130)] {
        let dir = tempfile::tempdir().unwrap();
        let mut child = bin()
            .args(["run", "cmd:sleep 30", "--check", "ks-uniform:n=100"])
            .args(["--json", "r.json", "--no-progress", "-q"])
            .current_dir(dir.path())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let t0 = Instant::now();
        let kids = loop {
            let k = children(child.id());
            if !k.is_empty() || t0.elapsed() > Duration::from_secs(20) {
                break k;
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        assert!(!kids.is_empty(), "the source was never started");
        let k = Command::new("kill")
            .arg(signal)
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(k.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(code));
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).unwrap())
                .unwrap();
        assert_eq!(j["partial"], true);
        assert_eq!(j["interrupted"], true);
        assert_eq!(j["summary"]["exit_code"], code);
        let t0 = Instant::now();
        while kids.iter().any(|&p| running(p)) && t0.elapsed() < Duration::from_secs(5) {
            std::thread::sleep(Duration::from_millis(20));
        }
        assert!(!kids.iter().any(|&p| running(p)), "the child still runs");
    }
}

#[test]
fn a_stalled_source_ends_with_an_error_after_the_timeout() {
    let dir = tempfile::tempdir().unwrap();
    let t0 = Instant::now();
    let o = run_in(
        dir.path(),
        &[
            "run",
            "cmd:sleep 30",
            "--check",
            "ks-uniform:n=100",
            "--source-timeout",
            "0.5",
        ],
    );
    assert!(t0.elapsed() < Duration::from_secs(20));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("sleep 30") && e.contains("no data for 0.5 s"),
        "{e}"
    );
    let o = run_in(
        dir.path(),
        &[
            "run",
            "minstd",
            "--check",
            "period",
            "--source-timeout",
            "0",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--source-timeout"));
}
