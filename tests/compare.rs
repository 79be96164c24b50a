//! `compare OLD NEW`: per check, the change of verdict and how many decades the smaller tail
//! moved; exit 1 exactly when a check that passed now fails.

use crate::common::{run_in, stderr};
use serde_json::Value;

#[test]
fn a_check_that_passed_and_now_fails_is_a_regression() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let checks = [
        "--check",
        "birthday-spacings",
        "--check",
        "ks-uniform:n=2^16",
    ];
    let run = |spec: &str, out: &str| {
        let mut args = vec!["run", spec];
        args.extend(checks);
        args.extend(["--json", out, "-q"]);
        run_in(d, &args)
    };
    assert_eq!(run("mt19937", "old.json").status.code(), Some(0));
    assert_eq!(run("randu", "bad.json").status.code(), Some(1));
    // The "new version" of the generator: RANDU's results under MT19937's name, as if its
    // code had been changed into RANDU.
    let mut new: Value =
        serde_json::from_slice(&std::fs::read(d.join("bad.json")).unwrap()).unwrap();
    new["generators"][0]["spec"] = "mt19937".into();
    std::fs::write(d.join("new.json"), new.to_string()).unwrap();
    let o = run_in(
        d,
        &[
            "compare", "old.json", "new.json", "--json", "c.json", "--html", "c.html",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("REGRESSION"), "{text}");
    let c: Value = serde_json::from_slice(&std::fs::read(d.join("c.json")).unwrap()).unwrap();
    assert_eq!(c["kind"], "compare");
    assert_eq!(c["counts"]["regressions"], 1, "{c}");
    let bs = c["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["check"] == "birthday-spacings")
        .unwrap();
    assert_eq!(bs["change"], "regression");
    assert_eq!(
        (bs["old_verdict"].as_str(), bs["new_verdict"].as_str()),
        (Some("pass"), Some("FAIL"))
    );
    let (a, b) = (
        bs["old_log10_tail"].as_f64().unwrap(),
        bs["new_log10_tail"].as_f64().unwrap(),
    );
    assert!(
        b < -1e6,
        "RANDU's birthday spacings p is about 1e-11571768: {b}"
    );
    assert!((bs["decades"].as_f64().unwrap() - (b - a)).abs() < 1e-6 * b.abs());
    let html = std::fs::read_to_string(d.join("c.html")).unwrap();
    assert!(html.contains("regression") && html.contains("birthday-spacings"));
    // The same report twice: nothing changed, exit 0.
    let o = run_in(d, &["compare", "old.json", "old.json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("0 regressions"));
    // The other way round is an improvement, not a regression.
    let o = run_in(d, &["compare", "new.json", "old.json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn compare_refuses_what_is_not_a_run_report() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = run_in(
        d,
        &[
            "dist",
            "ks",
            "--n",
            "10",
            "--d",
            "0.2",
            "--json",
            "dist.json",
        ],
    );
    assert!(o.status.success());
    let o = run_in(d, &["compare", "dist.json", "dist.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("`dist.json`: a `dist` document, not a run report"),
        "{}",
        stderr(&o)
    );
    let o = run_in(d, &["compare", "missing.json", "dist.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("missing.json"), "{}", stderr(&o));
}
