//! The command line: acceptance values of the period check, the default job, `gen`, streams,
//! and every kind of bad input (exit 2, a message naming the input, no file left behind).

use crate::common::{bin, pipe_into, run_in, stderr};
use std::process::{Output, Stdio};

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout is not JSON ({e}): {}\nstderr: {}",
            String::from_utf8_lossy(&o.stdout),
            stderr(o)
        )
    })
}

fn period_figures(spec: &str) -> (serde_json::Value, i32) {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(
        dir.path(),
        &["run", spec, "--check", "period", "--json", "-"],
    );
    let j = json(&o);
    let c = &j["generators"][0]["checks"][0];
    assert_eq!(c["id"], "period");
    (c.clone(), o.status.code().unwrap())
}

#[test]
fn minstd_period_is_2_pow_31_minus_2() {
    // ERRATA.md item 1: 2^31 − 1 is prime and 16807 a primitive root, so φ = λ = period.
    let (c, code) = period_figures("minstd");
    assert_eq!(code, 0, "{c}");
    assert_eq!(c["figures"]["period"], 2147483646u64);
    assert_eq!(c["figures"]["phi"], 2147483646u64);
    assert_eq!(c["figures"]["lambda"], 2147483646u64);
    assert_eq!(c["figures"]["primitive_root"], true);
    assert_eq!(c["verdict"]["kind"], "pass");
}

#[test]
fn randu_period_is_carmichael_lambda_of_2_pow_31() {
    // λ(2^31) = 2^29 (Carmichael), the longest period of any multiplicative LCG mod 2^31.
    let (c, _) = period_figures("randu");
    assert_eq!(c["figures"]["period"], 536870912u64);
    assert_eq!(c["figures"]["lambda"], 536870912u64);
    assert_eq!(c["figures"]["phi"], 1073741824u64);
    assert_eq!(c["figures"]["maximal"], true);
}

#[test]
fn hull_dobell_full_period_lcg() {
    // m = 2^32, a = 69069 (a − 1 = 4·17·1015 divisible by 2 and 4), c = 1: period m.
    let (c, _) = period_figures("lcg:m=2^32,a=69069,c=1");
    assert_eq!(c["figures"]["period"], 4294967296u64);
    assert_eq!(c["figures"]["hull_dobell"]["full_period"], true);
}

#[test]
fn the_chapters_modulus_2_pow_31_reaches_only_2_pow_28() {
    // ERRATA.md item 1: 16807 ≡ 7 (mod 8), so LCG[2^31, 16807, 0] has period 2^28 < λ = 2^29.
    let (c, code) = period_figures("lcg:m=2^31,a=16807,c=0,seed=1");
    assert_eq!(c["figures"]["period"], 268435456u64);
    assert_eq!(c["figures"]["maximal"], false);
    assert_eq!(c["verdict"]["kind"], "suspect");
    assert_eq!(code, 0);
}

#[test]
fn a_run_longer_than_the_period_fails() {
    // LCG[64, 5, 1] has full period 64; planning 1000 draws wraps it. Alone, the period
    // check plans no draws (samples 0): it passes.
    let (c, code) = period_figures("lcg:m=64,a=5,c=1");
    assert_eq!(c["figures"]["period"], 64);
    assert_eq!(code, 0, "{c}");
    assert_eq!(c["verdict"]["kind"], "pass", "{c}");
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(
        dir.path(),
        &[
            "run",
            "lcg:m=64,a=5,c=1",
            "--check",
            "period:samples=1000",
            "--json",
            "-",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(
        json(&o)["generators"][0]["checks"][0]["verdict"]["kind"],
        "fail"
    );
}

#[test]
fn cycle_check_confirms_theory_on_small_and_stops_at_budget() {
    let dir = tempfile::tempdir().unwrap();
    // ANSI C's multiplier mod 2^16 (1103515245 mod 65536 = 20077, a − 1 ≡ 0 mod 4) with an
    // odd c: full period 2^16 by Hull–Dobell, walked exactly.
    let o = run_in(
        dir.path(),
        &[
            "run",
            "lcg:m=2^16,a=20077,c=12345",
            "--check",
            "cycle",
            "--json",
            "-",
        ],
    );
    let c = &json(&o)["generators"][0]["checks"][0];
    assert_eq!(c["figures"]["period"], 65536, "{c}");
    // A multiplier sharing a factor with m: a tail exists and is walked, and matches theory.
    let o = run_in(
        dir.path(),
        &[
            "run",
            "lcg:m=1000,a=10,c=3,seed=7",
            "--check",
            "cycle",
            "--json",
            "-",
        ],
    );
    let c = &json(&o)["generators"][0]["checks"][0];
    assert_ne!(c["verdict"]["kind"], "error", "{c}");
    assert!(c["notes"].to_string().contains("confirms"), "{c}");
    // MINSTD within 2^20 steps: no cycle, with the proven bound.
    let o = run_in(
        dir.path(),
        &[
            "run",
            "minstd",
            "--check",
            "cycle:budget=2^20",
            "--json",
            "-",
        ],
    );
    let c = &json(&o)["generators"][0]["checks"][0];
    assert_eq!(c["figures"]["lower_bound"], 1 << 19);
    assert_eq!(o.status.code(), Some(0));
}

#[test]
#[ignore = "walks 2^32 steps: about 10 s in release; run with --release -- --ignored"]
fn brent_walks_minstd_full_period() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(
        dir.path(),
        &[
            "run",
            "minstd:seed=1",
            "--check",
            "cycle:budget=2^33",
            "--json",
            "-",
        ],
    );
    let c = &json(&o)["generators"][0]["checks"][0];
    assert_eq!(c["figures"]["period"], 2147483646u64, "{c}");
    assert!(c["notes"].to_string().contains("confirms the exact period"));
}

#[test]
fn default_job_writes_a_report_and_exits_zero() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(dir.path(), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let path = dir.path().join("reports/smoke-minstd-randu-mt19937.json");
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    assert_eq!(j["schema_version"], 2);
    assert_eq!(j["partial"], false);
    assert_eq!(j["generators"].as_array().unwrap().len(), 3);
    // A self-test: RANDU (a known-bad control) must fail, the others pass.
    for g in j["generators"].as_array().unwrap() {
        assert_eq!(g["as_expected"], true, "{}", g["spec"]);
    }
    assert_eq!(j["generators"][1]["spec"], "randu");
    assert_eq!(j["generators"][1]["expected"], "fail");
    assert!(stderr(&o).contains("minstd"), "summary table on stderr");
    assert!(o.stdout.is_empty(), "stdout stays clean");
    // The CSV table and the p-value plot beside it, and no temporary files left.
    let mut names: Vec<String> = std::fs::read_dir(dir.path().join("reports"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "smoke-minstd-randu-mt19937.csv",
            "smoke-minstd-randu-mt19937.html",
            "smoke-minstd-randu-mt19937.json",
            "smoke-minstd-randu-mt19937.svg"
        ]
    );
}

#[test]
fn gen_writes_words_and_survives_a_closed_pipe() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(
        dir.path(),
        &[
            "gen", "minstd", "--count", "3", "--seed", "1", "--format", "u32",
        ],
    );
    // 16807, 16807² mod (2^31 − 1) = 282475249, then 1622650073 (Park & Miller 1988).
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        "16807\n282475249\n1622650073\n"
    );
    let o = run_in(
        dir.path(),
        &["gen", "mt19937-64", "--count", "1", "--format", "u32"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("64-bit words"));
    // A reader that stops early: exit 0, no panic message.
    let mut child = bin()
        .args(["gen", "mt19937", "--count", "100000000", "--format", "hex"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = child.stdout.take().unwrap();
    let mut buf = [0u8; 64];
    std::io::Read::read_exact(&mut out, &mut buf).unwrap();
    drop(out);
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"));
}

#[test]
fn stdin_and_file_streams_feed_the_battery() {
    let dir = tempfile::tempdir().unwrap();
    let words = bin()
        .args(["gen", "mt19937", "--count", "100000", "--format", "bin"])
        .output()
        .unwrap()
        .stdout;
    assert_eq!(words.len(), 400_000);
    let (o, j) = pipe_into(
        &["run", "stdin:u32le", "--check", "cycle:budget=50000"],
        &words,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let c = &j["generators"][0]["checks"][0];
    assert_eq!(c["samples"], 50000);
    // A file that repeats itself is caught.
    let path = dir.path().join("loop.bin");
    let block = &words[..4000];
    std::fs::write(&path, [block, block, block].concat()).unwrap();
    let spec = format!("file:{},u32le", path.display());
    let o = run_in(
        dir.path(),
        &["run", &spec, "--check", "cycle", "--json", "-"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(
        json(&o)["generators"][0]["checks"][0]["figures"]["period"],
        1000
    );
    // Text: one integer per line; a command as the source.
    let o = run_in(
        dir.path(),
        &[
            "run",
            "cmd:seq 1 20,text-u32",
            "--check",
            "cycle:budget=20",
            "--json",
            "-",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(json(&o)["generators"][0]["checks"][0]["samples"], 20);
}

#[test]
fn a_stream_too_short_for_a_check_is_not_run_not_passed() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(
        dir.path(),
        &[
            "run",
            "cmd:seq 1 3,text-u32",
            "--check",
            "cycle:window=8",
            "--json",
            "-",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let c = &json(&o)["generators"][0]["checks"][0];
    assert_eq!(c["verdict"]["kind"], "not_run");
    assert!(
        c["verdict"]["reason"]
            .as_str()
            .unwrap()
            .contains("needed at least 8 words")
    );
}

/// Each bad input: exit 2, the message names the input, and no report is left in --out.
#[test]
fn bad_input_gets_a_clear_error_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty.bin");
    std::fs::write(&empty, b"").unwrap();
    let short = dir.path().join("short.bin");
    std::fs::write(&short, b"abc").unwrap();
    let bad_text = dir.path().join("bad.txt");
    std::fs::write(&bad_text, "1\n2\nthree\n").unwrap();
    let file = |p: &std::path::Path, f: &str| format!("file:{},{f}", p.display());
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["run".into(), "minstd3".into()], "did you mean `minstd"),
        (
            vec!["run".into(), "mt19973".into()],
            "did you mean `mt19937`",
        ),
        (
            vec![
                "run".into(),
                "minstd".into(),
                "--check".into(),
                "perod".into(),
            ],
            "did you mean `period`",
        ),
        (vec!["run".into(), "lcg:m=0,a=1,c=0".into()], "lcg: m"),
        (vec!["run".into(), "lcg:m=100,a=100,c=0".into()], "lcg: a"),
        (vec!["run".into(), "lcg:m=100,a=7,c=100".into()], "lcg: c"),
        (vec!["run".into(), "lcg:m=100,a=7".into()], "missing `c=`"),
        (
            vec!["run".into(), "lcg:m=ten,a=7,c=0".into()],
            "`ten` is not a non-negative integer",
        ),
        (
            vec!["run".into(), "lcg:m=2^65,a=7,c=0".into()],
            "beyond 2^64",
        ),
        (
            vec!["run".into(), "lcg:m=99999999999999999999999,a=7,c=0".into()],
            "beyond 2^64",
        ),
        (vec!["run".into(), "minstd:seed=0".into()], "fixed point"),
        (
            vec!["run".into(), "minstd".into(), "--seed".into(), "0".into()],
            "fixed point",
        ),
        (
            vec![
                "run".into(),
                "minstd:seed=5".into(),
                "--seed".into(),
                "6".into(),
            ],
            "conflicts",
        ),
        (
            vec!["run".into(), "minstd:sed=5".into()],
            "did you mean `seed`",
        ),
        (
            vec!["run".into(), "mt19937:seed=5000000000".into()],
            "32 bits",
        ),
        (
            vec!["run".into(), "file:/no/such/file,u32le".into()],
            "/no/such/file",
        ),
        (
            vec!["run".into(), file(&empty, "u32le")],
            "shorter than one u32le word",
        ),
        (
            vec!["run".into(), file(&short, "u32le")],
            "is 3 bytes long, not a whole number of 4-byte u32le words",
        ),
        (
            vec!["run".into(), file(&empty, "u24le")],
            "width 24 is not one of 8, 16, 32, 64",
        ),
        (vec!["run".into(), file(&empty, "u32")], "byte order"),
        (
            vec!["run".into(), "cmd:no-such-program-xyz,u32le".into()],
            "status 127",
        ),
        (
            vec!["run".into(), "cmd:exit 3,u32le".into()],
            "exited with status 3",
        ),
        (
            vec![
                "run".into(),
                "minstd".into(),
                "--check".into(),
                "cycle:budget=0".into(),
            ],
            "budget",
        ),
        (
            vec![
                "run".into(),
                "minstd".into(),
                "--check".into(),
                "cycle:bugdet=5".into(),
            ],
            "did you mean `budget`",
        ),
        (
            vec![
                "run".into(),
                "minstd".into(),
                "--profile".into(),
                "smok".into(),
            ],
            "did you mean `smoke`",
        ),
        (
            vec!["gen".into(), "minstd".into(), "--count".into(), "-1".into()],
            "--count",
        ),
        (
            vec![
                "gen".into(),
                "stdin:u64le".into(),
                "--count".into(),
                "5".into(),
            ],
            "stdin",
        ),
    ];
    for (args, needle) in cases {
        let out = dir.path().join("out");
        let mut full = args.clone();
        full.extend(["--out".to_string(), out.display().to_string()]);
        if full[0] == "gen" {
            full.truncate(args.len());
        }
        let o = bin()
            .args(&full)
            .current_dir(dir.path())
            .stdin(Stdio::null())
            .output()
            .unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(needle), "{args:?}: expected `{needle}` in: {e}");
        assert!(!e.contains("panicked"), "{args:?}: {e}");
        assert!(
            !out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(),
            "{args:?} left a file"
        );
    }
    // A stream that goes bad part-way: the check that met it records the error (the run goes
    // on), the report is complete and says so, and the exit status is 2.
    let out = dir.path().join("out2");
    let o = bin()
        .args([
            "run",
            &file(&bad_text, "text-u32"),
            "--check",
            "cycle",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("line 3: `three` is not an unsigned integer"),
        "{}",
        stderr(&o)
    );
    let report = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "json"))
        .expect("a JSON report");
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(report).unwrap()).unwrap();
    assert_eq!(j["partial"], false);
    assert_eq!(j["generators"][0]["checks"][0]["verdict"]["kind"], "error");
}

fn dist(args: &[&str]) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let mut full = vec!["dist"];
    full.extend_from_slice(args);
    let o = run_in(dir.path(), &full);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    json(&o)
}

fn close(a: &serde_json::Value, b: f64, tol: f64) {
    let a = a.as_f64().unwrap();
    assert!(((a - b) / b).abs() <= tol, "{a} vs {b}");
}

#[test]
#[allow(clippy::excessive_precision)] // reference values keep their printed digits
fn dist_prints_the_library_values_as_json() {
    // Rows of fixtures/reference (ks_two_sided.csv, kolmogorov_asymptotic.csv, chi2_sf.csv);
    // the library tests compare every row, this checks the command passes them through.
    let v = dist(&["ks", "--n", "1000", "--d", "0.0221359"]);
    close(&v["cdf"], 0.2974162175420590227451678, 1e-12);
    close(&v["sf"], 0.7025837824579409772548322, 1e-12);
    let v = dist(&["kolmogorov", "--x", "1.21"]);
    close(&v["sf"], 0.1069701020755133496860973, 1e-14);
    let v = dist(&["chi2", "--df", "10", "--x", "262.995621"]);
    close(&v["sf"], 9.999999811998351932270772e-51, 1e-12);
    close(&v["ln_sf"], -115.1292546685024491843956, 1e-14);
    // Poisson(27) at k = 40: both tails include the atom.
    let v = dist(&["poisson", "--lambda", "27", "--k", "40"]);
    let (lo, hi) = (v["cdf"].as_f64().unwrap(), v["sf"].as_f64().unwrap());
    assert!(lo + hi > 1.0 && lo + hi < 1.01, "{lo} + {hi}");
    // Smirnov's D_n^+ (before: only sf > 0 was checked): the Birnbaum–Tingey sum at 40
    // digits (mpmath, d the double nearest 0.05) gives 6.506037390545165805154368e-3.
    let v = dist(&["smirnov", "--n", "1000", "--d", "0.05"]);
    close(&v["sf"], 6.506037390545165805154368e-3, 1e-13);
    // A tail far below the double range stays finite in log space.
    let v = dist(&["poisson", "--lambda", "27", "--k", "1000000"]);
    assert!(v["ln_sf"].as_f64().unwrap() < -9e6);
    // Bad parameters: exit 2 with the parameter named.
    let dir = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (vec!["dist", "ks", "--n", "0", "--d", "0.1"], "n"),
        (vec!["dist", "ks", "--n", "10", "--d", "-0.1"], "d"),
        (vec!["dist", "chi2", "--df", "0", "--x", "1"], "df"),
        (vec!["dist", "kolmogorov", "--x", "NaN"], "--x"),
    ] {
        let o = run_in(dir.path(), &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn table_kolmogorov_prints_the_classic_table() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(dir.path(), &["table", "kolmogorov"]);
    let text = String::from_utf8_lossy(&o.stdout);
    // Critical values of H: 1.3581 (α = 0.05), 1.6276 (0.01), 1.9495 (0.001)
    // (kolmogorov_asymptotic_quantiles.csv: x_0.95 = 1.35809863932255…).
    for needle in ["1.3581", "1.6276", "1.9495", "0.2 "] {
        assert!(text.contains(needle), "{needle} in\n{text}");
    }
    let o = run_in(dir.path(), &["table", "kolmogorov", "--format", "json"]);
    let j = json(&o);
    assert_eq!(j["rows"].as_array().unwrap().len(), 281);
    let o = run_in(dir.path(), &["table", "kolmogorov", "--format", "csv"]);
    assert!(String::from_utf8_lossy(&o.stdout).lines().count() > 281);
    let o = run_in(
        dir.path(),
        &["table", "ks-critical", "--n", "1..5", "--format", "csv"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // n = 1, α = 0.05: d = 0.975 (ks_critical_values.csv).
    assert!(String::from_utf8_lossy(&o.stdout).contains("0.975"));
}

#[test]
fn periods_beyond_u64_are_exact_json_numbers() {
    // Knuth's MMIX LCG (m = 2^64, Hull–Dobell holds): period 2^64 = 18446744073709551616.
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(
        dir.path(),
        &[
            "run",
            "lcg:m=2^64,a=6364136223846793005,c=1442695040888963407",
            "--check",
            "period",
            "--json",
            "-",
        ],
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("\"period\": 18446744073709551616"), "{text}");
    assert!(text.contains("\"m\": 18446744073709551616"), "{text}");
}

#[test]
fn lattice_command_prints_the_spectral_table_and_writes_pictures() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(
        dir.path(),
        &[
            "lattice", "minstd", "randu", "mt19937", "--dims", "2..6", "--json", "-",
        ],
    );
    // RANDU fails (μ_3 ≈ 2.5e-6), so the status is 1.
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let j = json(&o);
    let g = j["generators"].as_array().unwrap();
    // Knuth TAOCP vol. 2 §3.3.4 Table 1, the row of 16807: ν_t² for t = 2..6.
    let nu2: Vec<u64> = g[0]["spectral"]["dims"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["nu2"].as_u64().unwrap())
        .collect();
    assert_eq!(nu2, [282475250, 408197, 21682, 4439, 895]);
    // RANDU's triples: 15 planes, normal ±(9, −6, 1).
    let d3 = &g[1]["spectral"]["dims"][1];
    assert_eq!(d3["nu2"], 118);
    assert_eq!(d3["hyperplanes"], 15);
    assert_eq!(d3["shortest"], serde_json::json!([9, -6, 1]));
    assert_eq!(g[1]["verdict"]["kind"], "fail");
    assert_eq!(g[2]["verdict"]["kind"], "skipped");
    assert!(
        g[2]["verdict"]["reason"]
            .as_str()
            .unwrap()
            .contains("not applicable")
    );
    assert!(
        stderr(&o).contains("282475250"),
        "the table goes to stderr with --json -"
    );
    for f in [
        "lattice-randu-triples.svg",
        "lattice-minstd-zoom.svg",
        "lattice-mt19937-pairs.svg",
        "lattice-merit.svg",
    ] {
        let text = std::fs::read_to_string(dir.path().join("reports").join(f)).unwrap();
        assert!(text.starts_with("<svg"), "{f}");
    }
    // Bad input.
    for (args, needle) in [
        (vec!["lattice", "minstd", "--dims", "1"], "T < 2"),
        (vec!["lattice", "minstd", "--dims", "2..99"], "2..=24"),
        (vec!["lattice", "minstd", "--stride", "0"], "--stride"),
        (vec!["lattice", "minsdt"], "did you mean `minstd`"),
    ] {
        let o = run_in(dir.path(), &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn lattice_check_in_the_battery() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(
        dir.path(),
        &[
            "run",
            "randu",
            "mt19937",
            "--check",
            "lattice:dims=4",
            "--json",
            "-",
        ],
    );
    let j = json(&o);
    assert_eq!(j["generators"][0]["checks"][0]["verdict"]["kind"], "fail");
    assert_eq!(
        j["generators"][1]["checks"][0]["verdict"]["kind"],
        "skipped"
    );
    // A stride: every 2nd output of MINSTD is the lattice of 16807² mod m.
    let o = run_in(
        dir.path(),
        &[
            "run",
            "minstd",
            "--check",
            "lattice:dims=3,stride=2",
            "--json",
            "-",
        ],
    );
    let c = &json(&o)["generators"][0]["checks"][0];
    assert_eq!(c["figures"]["spectral"]["multiplier"], 282475249);
    let o = run_in(
        dir.path(),
        &["run", "minstd", "--check", "lattice:stride=0"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("stride"));
}

#[test]
fn named_generators_are_gated_normally() {
    // Naming RANDU outside the self-test: its lattice failure makes the run exit 1.
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(dir.path(), &["run", "randu", "--json", "-"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(json(&o)["generators"][0].get("expected").is_none());
}

/// The two kinds of scene are told apart: naming one where the other is expected says so.
#[test]
fn scene_kinds_are_told_apart() {
    let dir = tempfile::tempdir().unwrap();
    let bench = run_in(dir.path(), &["bench", "--scene", "fullhd-64spp"]);
    assert_eq!(bench.status.code(), Some(2));
    assert!(
        stderr(&bench).contains("is a scene profile"),
        "{}",
        stderr(&bench)
    );
    let run = run_in(dir.path(), &["run", "--scene", "furnace"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(
        stderr(&run).contains("is an estimator scene"),
        "{}",
        stderr(&run)
    );
}

/// `--jobs 0` is refused by both long-running commands, naming the command.
#[test]
fn zero_jobs_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    for (args, says) in [
        (&["run", "minstd", "--jobs", "0"][..], "run --jobs"),
        (
            &["bench", "--scene", "sky", "--jobs", "0"][..],
            "bench --jobs",
        ),
    ] {
        let o = run_in(dir.path(), args);
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains(says), "{}", stderr(&o));
    }
}

/// The verdicts, statistics, p-values, figures and seeds of a run report, without timings.
fn results(j: &serde_json::Value) -> Vec<serde_json::Value> {
    j["generators"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| {
            let mut g = g.clone();
            for c in g["checks"].as_array_mut().unwrap() {
                c.as_object_mut().unwrap().remove("seconds");
            }
            g
        })
        .collect()
}

#[test]
fn seed_random_draws_a_seed_every_generator_accepts_and_a_rerun_reproduces_it() {
    // Before: `--seed random` drew 64 bits and MT19937 refused them (exit 2, "must fit in
    // 32 bits"), and every LCG refused them too. Now one seed valid for every source is
    // drawn: below 1000 (the smallest modulus), odd and not a multiple of 5 (coprime to
    // the moduli of the multiplicative LCGs), and recorded as the run seed.
    let specs = ["mt19937", "minstd", "randu", "lcg:m=1000,a=3,c=0", "pcg32"];
    let checks = ["--check", "period", "--check", "ks-uniform:n=1000"];
    let dir = tempfile::tempdir().unwrap();
    let mut seeds = std::collections::BTreeSet::new();
    for _ in 0..3 {
        let mut args = vec!["run"];
        args.extend(specs);
        args.extend(checks);
        args.extend(["--seed", "random", "--json", "-", "--quiet"]);
        let o = run_in(dir.path(), &args);
        assert_ne!(o.status.code(), Some(2), "{}", stderr(&o));
        let j = json(&o);
        let n = j["run_seed"].as_u64().expect("the drawn seed is recorded");
        assert!(
            n > 0 && n < 1000 && !n.is_multiple_of(2) && !n.is_multiple_of(5),
            "{n}"
        );
        for g in j["generators"].as_array().unwrap() {
            assert_eq!(g["seed"], n, "drawn seed {n}: {}", g["spec"]);
        }
        seeds.insert(n);
        // `--seed N` reproduces it, and so does `seed=N` in every spec.
        let n_text = n.to_string();
        let mut again = vec!["run"];
        again.extend(specs);
        again.extend(checks);
        again.extend(["--seed", &n_text, "--json", "-", "--quiet"]);
        let r = run_in(dir.path(), &again);
        // Every message names the drawn seed, so a failure can be rerun with `--seed N`.
        assert_eq!(r.status.code(), o.status.code(), "drawn seed {n}");
        let rj = json(&r);
        assert_eq!(rj["run_seed"], n);
        assert_eq!(results(&rj), results(&j), "drawn seed {n}");
        let seeded: Vec<String> = specs
            .iter()
            .map(|s| {
                let sep = if s.contains(':') { ',' } else { ':' };
                format!("{s}{sep}seed={n}")
            })
            .collect();
        let mut per_spec: Vec<&str> = vec!["run"];
        per_spec.extend(seeded.iter().map(String::as_str));
        per_spec.extend(checks);
        per_spec.extend(["--json", "-", "--quiet"]);
        let p = run_in(dir.path(), &per_spec);
        assert_eq!(p.status.code(), o.status.code(), "drawn seed {n}");
        assert_eq!(results(&json(&p)), results(&j), "drawn seed {n}");
    }
    // The draw is random: three equal draws among the 400 valid seeds have probability
    // 1/400² = 6e-6.
    assert!(seeds.len() > 1, "{seeds:?}");
}

#[test]
fn seed_random_runs_every_32_bit_generator_and_keeps_a_specs_own_seed() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(
        dir.path(),
        &[
            "run",
            "mt19937",
            "minstd:seed=7",
            "--check",
            "period",
            "--seed",
            "random",
            "--json",
            "-",
            "--quiet",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j = json(&o);
    let n = j["run_seed"].as_u64().unwrap();
    assert!(n < 1 << 32, "{n}");
    assert_eq!(j["generators"][0]["seed"], n);
    assert_eq!(j["generators"][1]["seed"], 7, "the spec's own seed is kept");
}

#[test]
fn mt19937_fails_linear_complexity_from_the_bits_list_and_the_profiles_state() {
    // L = 19937 against N/2: the lower tail P(L ≤ 19937) = 2^(39874−N)·2/3 is below the
    // fail band 1e-10 from N = 39907 = 2·19937 + 33, not before. `list` and the profiles'
    // comments said 39 907 and 39 874; both now state the first failing N, checked here.
    let dir = tempfile::tempdir().unwrap();
    let verdict = |bits: u32| {
        let check = format!("linear-complexity:bits={bits}");
        let o = run_in(
            dir.path(),
            &[
                "run", "mt19937", "--check", &check, "--json", "-", "--quiet",
            ],
        );
        let j = json(&o);
        let c = &j["generators"][0]["checks"][0];
        assert_eq!(c["statistic"]["value"], 19937.0, "{c}");
        c["verdict"]["kind"].as_str().unwrap().to_string()
    };
    assert_eq!(verdict(39906), "suspect");
    assert_eq!(verdict(39907), "fail");
    let list = String::from_utf8(run_in(dir.path(), &["list"]).stdout).unwrap();
    assert!(list.contains("from N ≥ 39907"), "{list}");
    for toml in [
        include_str!("../src/profiles/smoke.toml"),
        include_str!("../src/profiles/standard.toml"),
    ] {
        assert!(toml.contains("39 907") && !toml.contains("39 874"));
    }
}

#[test]
fn help_completions_and_man_page() {
    let help = crate::common::bin().arg("--help").output().unwrap();
    let text = String::from_utf8_lossy(&help.stdout);
    assert!(
        text.contains("With no command, `rngharness` runs the default job"),
        "{text}"
    );
    for shell in ["bash", "zsh", "fish", "powershell"] {
        let o = crate::common::bin()
            .args(["completions", shell])
            .output()
            .unwrap();
        assert!(o.status.success(), "{shell}");
        let script = String::from_utf8_lossy(&o.stdout);
        for sub in ["compare", "lattice", "sampler"] {
            assert!(script.contains(sub), "{shell} completion lacks `{sub}`");
        }
    }
    let o = crate::common::bin()
        .args(["completions", "tcsh"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "an unknown shell is refused");
    let o = crate::common::bin().arg("man").output().unwrap();
    assert!(o.status.success());
    let man = String::from_utf8_lossy(&o.stdout);
    assert!(
        man.starts_with(".ie \\n(.g .ds Aq") || man.contains(".TH rngharness 1"),
        "{man}"
    );
    assert!(
        man.contains(".SH SUBCOMMANDS") && man.contains("compare"),
        "{man}"
    );
}

/// Off a terminal (the tests' stderr is a pipe), `run` prints one line per finished check,
/// so a CI log shows progress; `-q` drops them and the table but keeps the report paths.
#[test]
fn off_a_terminal_each_finished_check_is_a_line() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "run",
        "pcg32",
        "minstd",
        "--check",
        "period",
        "--check",
        "ks-uniform:n=1000",
    ];
    let o = run_in(dir.path(), &args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with('[')).collect();
    assert_eq!(lines.len(), 4, "{err}");
    for k in 1..=4 {
        assert!(
            lines.iter().any(|l| l.starts_with(&format!("[{k}/4] "))),
            "{err}"
        );
    }
    assert!(
        lines
            .iter()
            .any(|l| l.contains("pcg32 ks-uniform N=1,n=1000,r=0: pass p=")),
        "{err}"
    );
    let mut quiet = args.to_vec();
    quiet.push("-q");
    let o = run_in(dir.path(), &quiet);
    let err = stderr(&o);
    assert!(!err.contains("[1/4]"), "{err}");
    assert!(
        err.contains("report: reports/checks-period-ks-uniform_n_1000-pcg32-minstd.json"),
        "{err}"
    );
    assert!(err.contains(".html"), "{err}");
    let mut silent = args.to_vec();
    silent.push("--no-progress");
    assert!(!stderr(&run_in(dir.path(), &silent)).contains("[1/4]"));
}
