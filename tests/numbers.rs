//! The command line's numbers: one count syntax (decimal, `0x…`, `2^k±d`, `1e6`) for every
//! count option, and negative numbers reaching the range checks instead of clap's parser.

use std::process::Output;

fn run(args: &[&str]) -> Output {
    let dir = tempfile::tempdir().unwrap();
    crate::common::bin()
        .args(args)
        .current_dir(dir.path())
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn negative_numbers_reach_the_range_error() {
    for (args, names) in [
        (&["dist", "ks", "--n", "10", "--d", "-0.1"][..], "ks: d"),
        (
            &["dist", "smirnov", "--n", "10", "--d", "-1e-3"][..],
            "smirnov: d",
        ),
        (&["dist", "chi2", "--df", "-2", "--x", "1"][..], "df"),
        (&["dist", "chi2", "--df", "2", "--x", "-1"][..], "x"),
        (&["dist", "kolmogorov", "--x", "-0.5"][..], "--x"),
        (
            &["dist", "poisson", "--lambda", "-1", "--k", "1"][..],
            "lambda",
        ),
        (
            &["dist", "binomial", "--n", "10", "--p", "-0.5", "--k", "1"][..],
            "p",
        ),
    ] {
        let o = run(args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(!e.contains("unexpected argument"), "{args:?}: {e}");
        assert!(e.contains(names), "{args:?}: {e}");
    }
    // A negative count is refused by the count syntax, naming the option.
    let o = run(&["dist", "ks", "--n", "-10", "--d", "0.1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--n"), "{}", stderr(&o));
}

#[test]
fn every_count_option_takes_the_one_number_syntax() {
    let a = run(&["dist", "ks", "--n", "1e3", "--d", "0.05"]);
    let b = run(&["dist", "ks", "--n", "1000", "--d", "0.05"]);
    assert_eq!(a.status.code(), Some(0), "{}", stderr(&a));
    let (ja, jb): (serde_json::Value, serde_json::Value) = (
        serde_json::from_slice(&a.stdout).unwrap(),
        serde_json::from_slice(&b.stdout).unwrap(),
    );
    assert_eq!(ja["params"], jb["params"]);
    assert_eq!(ja["params"]["n"], 1000);
    for args in [
        &["dist", "smirnov", "--n", "2^10", "--d", "0.05"][..],
        &[
            "dist", "binomial", "--n", "1e2", "--p", "0.5", "--k", "0x10",
        ][..],
        &["dist", "poisson", "--lambda", "3", "--k", "2.5e1"][..],
    ] {
        let o = run(args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    }
    let o = run(&["gen", "mt19937", "--count", "1e1"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 10);
    // bench's counts parse the same way (a bad one is refused before anything runs).
    for opt in ["--seeds", "--min-samples", "--max-samples"] {
        let o = run(&["bench", opt, "1.5e0"]);
        assert_eq!(o.status.code(), Some(2), "{opt}");
        let e = stderr(&o);
        assert!(
            e.contains(opt) && e.contains("not a whole number"),
            "{opt}: {e}"
        );
    }
    // Not a whole count, in every option: exit 2, the option named.
    for args in [
        &["dist", "ks", "--n", "1.5e0", "--d", "0.1"][..],
        &["gen", "mt19937", "--count", "1e-3"][..],
        &["sampler", "cosine-hemisphere", "--n", "2.5"][..],
    ] {
        let o = run(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = stderr(&o);
        assert!(e.contains("--n") || e.contains("--count"), "{args:?}: {e}");
    }
}
