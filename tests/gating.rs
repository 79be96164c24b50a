//! The flags users gate CI on, end to end, each both ways on small runs (fixed default seed
//! 12345, so every outcome here is deterministic): `--alpha` with Holm and Šidák, the bands,
//! `--fail-on suspect`, `--replicate`, `--profile-file`.

use serde_json::Value;

/// Run the binary in `dir` with `args` and `--json - --quiet`: exit status and report.
fn run_in(dir: &std::path::Path, args: &[&str]) -> (i32, Value) {
    let o = crate::common::bin()
        .args(args)
        .args(["--json", "-", "--quiet", "--no-progress"])
        .current_dir(dir)
        .output()
        .unwrap();
    let j = serde_json::from_slice(&o.stdout).unwrap_or(Value::Null);
    (o.status.code().unwrap_or(-1), j)
}

fn run(args: &[&str]) -> (i32, Value) {
    let dir = tempfile::tempdir().unwrap();
    run_in(dir.path(), args)
}

/// Cheap p-valued checks; RANDU fails the first (its low bits have short periods).
const CHECKS: &[&str] = &[
    "--check",
    "frequency:n=2^14,s=3,r=27",
    "--check",
    "ks-uniform:n=1000",
    "--check",
    "collision:n=2^12,d=2^8",
];

fn checks(j: &Value) -> Vec<&Value> {
    j["generators"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|g| g["checks"].as_array().unwrap())
        .collect()
}

fn verdict(c: &Value) -> &str {
    c["verdict"]["kind"].as_str().unwrap()
}

/// log10 of the smaller tail of a p-value as the report writes it.
fn min_tail(p: &Value) -> f64 {
    p["log10_p"]
        .as_f64()
        .unwrap()
        .min(p["log10_one_minus_p"].as_f64().unwrap_or(0.0))
}

fn with(specs: &[&str], extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = std::iter::once("run")
        .chain(specs.iter().copied())
        .chain(CHECKS.iter().copied())
        .chain(extra.iter().copied())
        .map(String::from)
        .collect();
    a.shrink_to_fit();
    a
}

fn run_args(a: &[String]) -> (i32, Value) {
    run(&a.iter().map(String::as_str).collect::<Vec<_>>())
}

#[test]
fn family_gate_holm_and_sidak_both_ways() {
    for correction in ["holm", "sidak"] {
        let gate = ["--alpha", "0.01", "--correction", correction];
        // Good generators: nothing fails.
        let (code, j) = run_args(&with(&["pcg32", "xoshiro256++"], &gate));
        assert_eq!(code, 0, "{correction}: {j}");
        assert!(checks(&j).iter().all(|c| verdict(c) == "pass"));
        // One planted bad check: the run fails, on that check only.
        let (code, j) = run_args(&with(&["pcg32", "randu"], &gate));
        assert_eq!(code, 1, "{correction}");
        let cs = checks(&j);
        let failed: Vec<_> = cs.iter().filter(|c| verdict(c) == "fail").collect();
        assert_eq!(failed.len(), 1, "{correction}: {cs:?}");
        assert_eq!(failed[0]["id"], "frequency");
        assert_eq!(j["family"]["correction"], correction);
        assert_eq!(j["family"]["family_size"], cs.len());
        // The adjusted p-values are the documented ones, recomputed here from the raw ones.
        let m = cs.len();
        let raw: Vec<f64> = cs.iter().map(|c| min_tail(&c["p_value"])).collect();
        let want: Vec<f64> = match correction {
            "holm" => {
                let mut order: Vec<usize> = (0..m).collect();
                order.sort_by(|&a, &b| raw[a].total_cmp(&raw[b]));
                let mut w = vec![0.0; m];
                let mut running = f64::NEG_INFINITY;
                for (k, &i) in order.iter().enumerate() {
                    running = running
                        .max(((m - k) as f64).log10() + raw[i])
                        .min(0.5f64.log10());
                    w[i] = running;
                }
                w
            }
            _ => raw
                .iter()
                .map(|&t| {
                    let t = 10f64.powf(t);
                    if t < 1e-300 {
                        (m as f64).log10() + t.log10()
                    } else {
                        (1.0 - (1.0 - t).powi(m as i32)).min(0.5).log10()
                    }
                })
                .collect(),
        };
        for (c, w) in cs.iter().zip(&want) {
            let got = min_tail(&c["adjusted_p"]);
            let tol = if w.abs() > 100.0 {
                1e-9 * w.abs()
            } else {
                1e-9
            };
            assert!(
                (got - w).abs() <= tol,
                "{correction} {}: {got} vs {w}",
                c["id"]
            );
        }
    }
}

#[test]
fn bands_and_fail_on_suspect_both_ways() {
    // With the pass band narrowed to tails ≥ 0.45, most checks of a good generator are
    // suspect: they pass the run by default …
    let narrow = ["--suspect-below", "0.45"];
    let (code, j) = run_args(&with(&["pcg32"], &narrow));
    let suspects = checks(&j)
        .iter()
        .filter(|c| verdict(c) == "suspect")
        .count();
    assert!(suspects > 0, "no suspect to test with: {j}");
    assert_eq!(code, 0);
    assert_eq!(j["bands"]["suspect"], 0.45);
    // … and fail it with --fail-on suspect.
    let (code, j) = run_args(&with(
        &["pcg32"],
        &[&narrow[..], &["--fail-on", "suspect"]].concat(),
    ));
    assert_eq!(code, 1);
    assert_eq!(j["fail_on_suspect"], true);
    // Moving the fail threshold up to the same tail makes them failures.
    let (code, j) = run_args(&with(
        &["pcg32"],
        &["--suspect-below", "0.45", "--fail-below", "0.45"],
    ));
    assert_eq!(code, 1);
    assert!(checks(&j).iter().any(|c| verdict(c) == "fail"));
    // The default bands pass the same generator.
    let (code, _) = run_args(&with(&["pcg32"], &[]));
    assert_eq!(code, 0);
    // Bands out of order are refused, naming the flags.
    let o = crate::common::bin()
        .args([
            "run",
            "pcg32",
            "--check",
            "period",
            "--fail-below",
            "0.1",
            "--suspect-below",
            "0.01",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--fail-below/--suspect-below"));
}

#[test]
fn replicate_settles_suspects_by_the_documented_rule() {
    let (_, j) = run_args(&with(
        &["pcg32"],
        &["--suspect-below", "0.45", "--replicate", "3"],
    ));
    let mut replicated = 0;
    for c in checks(&j) {
        let reps = c["replications"].as_array().map(|r| r.len()).unwrap_or(0);
        if reps == 0 {
            assert_ne!(verdict(c), "suspect", "a suspect left unreplicated: {c}");
            continue;
        }
        replicated += 1;
        assert_eq!(reps, 3);
        let all_pass = c["replications"]
            .as_array()
            .unwrap()
            .iter()
            .all(|r| r["verdict"]["kind"] == "pass");
        // A suspect that recovers (every replication passes) passes; one that does not fails.
        assert_eq!(verdict(c), if all_pass { "pass" } else { "fail" }, "{c}");
        let seeds: Vec<_> = c["replications"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| &r["seed"])
            .collect();
        assert!(
            seeds[0] != seeds[1] && seeds[1] != seeds[2],
            "fresh seeds: {seeds:?}"
        );
    }
    assert!(replicated > 0, "nothing was replicated: {j}");
    // Without --replicate, no replications are run.
    let (_, j) = run_args(&with(&["pcg32"], &["--suspect-below", "0.45"]));
    assert!(checks(&j).iter().all(|c| c.get("replications").is_none()));
}

#[test]
fn profile_file_runs_and_its_name_cannot_escape_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    let profile = dir.path().join("mine.toml");
    std::fs::write(
        &profile,
        "name = \"../../escape\"\ndescription = \"a test profile\"\nseed = 7\n\
         generators = [\"pcg32\"]\n[[checks]]\nid = \"ks-uniform\"\nparams = { n = 2000 }\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = crate::common::bin()
        .args(["run", "--profile-file"])
        .arg(&profile)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--no-progress"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let written: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let json = written
        .iter()
        .find(|n| n.ends_with(".json"))
        .expect("a report in --out");
    assert!(!json.contains('/'), "{json}");
    assert!(!dir.path().join("escape-pcg32.json").exists());
    let j: Value = serde_json::from_slice(&std::fs::read(out.join(json)).unwrap()).unwrap();
    assert_eq!(j["profile"], "../../escape");
    assert_eq!(j["run_seed"], 7);
    assert_eq!(checks(&j).len(), 1);
    assert_eq!(checks(&j)[0]["id"], "ks-uniform");
}

#[test]
fn alpha_out_of_range_is_refused() {
    let (code, _) = run(&["run", "pcg32", "--check", "period", "--alpha", "1"]);
    assert_eq!(code, 2);
}

#[test]
fn replicate_both_ways_in_one_run() {
    // With the suspect band at 0.1 (fixed seeds), four good generators give suspects of both
    // kinds: some recover (both fresh-seed replications pass: the check passes), some do not
    // (one is suspect again: the check fails, and so does the run). Without --replicate the
    // same suspects pass the run.
    let specs = ["pcg32", "xoshiro256++", "splitmix64", "mt19937"];
    let band = ["--suspect-below", "0.1"];
    let (code, j) = run_args(&with(&specs, &[&band[..], &["--replicate", "2"]].concat()));
    let replicated: Vec<_> = checks(&j)
        .into_iter()
        .filter(|c| c.get("replications").is_some())
        .collect();
    let recovered = replicated.iter().filter(|c| verdict(c) == "pass").count();
    let not = replicated.iter().filter(|c| verdict(c) == "fail").count();
    assert!(
        recovered >= 1 && not >= 1,
        "{recovered} recovered, {not} not: {replicated:?}"
    );
    assert_eq!(recovered + not, replicated.len());
    assert_eq!(code, 1);
    let (code, j) = run_args(&with(&specs, &band));
    assert!(checks(&j).iter().any(|c| verdict(c) == "suspect"));
    assert!(checks(&j).iter().all(|c| verdict(c) != "fail"));
    assert_eq!(code, 0);
}
