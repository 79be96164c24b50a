//! Helpers shared by the test modules.
#![allow(dead_code)]

use std::path::PathBuf;

/// The crate root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A reference file: `fixtures/reference/NAME` (values from independent tools; see
/// `fixtures/README.md`).
pub fn reference(name: &str) -> PathBuf {
    root().join("fixtures/reference").join(name)
}

/// Run the binary with `args` (plus `--json - --quiet`) in a fresh directory, writing
/// `bytes` to its stdin from a thread (the harness may stop reading early: a closed pipe is
/// not an error); the output and the JSON report (null when stdout is not JSON).
pub fn pipe_into(args: &[&str], bytes: &[u8]) -> (std::process::Output, serde_json::Value) {
    use std::io::Write as _;
    use std::process::{Command, Stdio};
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_rngharness"))
        .args(args)
        .args(["--json", "-", "--quiet"])
        .current_dir(dir.path())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let data = bytes.to_vec();
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&data);
    });
    let o = child.wait_with_output().unwrap();
    writer.join().unwrap();
    let j = serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null);
    (o, j)
}

/// The binary under test.
pub fn bin() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_rngharness"))
}

/// Run the binary with `args` in `dir` and wait for it.
pub fn run_in(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    bin()
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

/// What the binary printed on stderr.
pub fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Start the binary with `args` in `dir`, wait for the progressive run's first checkpoint
/// state (`r.state.json`, within 60 s), end it with SIGTERM and check it exits 143: the
/// interrupted run that the resume tests go on with.
pub fn run_until_first_state_then_term(dir: &std::path::Path, args: &[&str]) {
    let mut cmd = bin();
    cmd.args(args).current_dir(dir);
    term_at_first_state(cmd, dir);
}

/// [`run_until_first_state_then_term`] for a prepared command (its environment set) whose
/// run writes `dir/r.state.json`; returns what it printed (stderr piped, stdout dropped).
pub fn term_at_first_state(
    mut cmd: std::process::Command,
    dir: &std::path::Path,
) -> std::process::Output {
    use std::process::Stdio;
    let child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let state = dir.join("r.state.json");
    let t0 = std::time::Instant::now();
    while !state.exists() {
        assert!(t0.elapsed().as_secs() < 60, "no checkpoint state written");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let k = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(k.success());
    let ended = child.wait_with_output().unwrap();
    assert_eq!(
        ended.status.code(),
        Some(143),
        "killed mid-way: {}",
        stderr(&ended)
    );
    ended
}

/// The first `n` words of the built-in `spec` from `seed` (the generator's full word width).
pub fn words(spec: &str, seed: u64, n: usize) -> Vec<u64> {
    let mut g = rngharness::spec::GeneratorSpec::parse(spec)
        .unwrap()
        .build(rngharness::generator::Seed::Exact(seed))
        .unwrap();
    let mut v = vec![0u64; n];
    assert_eq!(g.fill_words(&mut v), n);
    v
}

/// The check `text` (id and parameters) run on the built-in `spec` built from `seed`, at the
/// check's own size; panics naming the check if it cannot be built or run.
pub fn run_check(
    spec: &str,
    seed: rngharness::generator::Seed,
    text: &str,
) -> rngharness::outcome::Outcome {
    use rngharness::check::{self, CheckInput, CheckParams, NoProgress};
    let (id, params) = CheckParams::parse(text).unwrap_or_else(|e| panic!("{text}: {e}"));
    let c = check::build(&id, &params).unwrap_or_else(|e| panic!("{text}: {e}"));
    let s = rngharness::spec::GeneratorSpec::parse(spec).unwrap();
    let mut g = s.build(seed).unwrap();
    let (rngharness::generator::Seed::Exact(v) | rngharness::generator::Seed::Derived(v)) = seed;
    let mut input = CheckInput {
        spec: &s,
        generator: g.as_mut(),
        seed: Some(v),
        run_samples: c.words_needed(),
        bands: rngharness::stats::Bands::default(),
        progress: &NoProgress,
    };
    c.run(&mut input).unwrap_or_else(|e| panic!("{text}: {e}"))
}
