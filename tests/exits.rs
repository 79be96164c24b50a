//! The exit status of every subcommand, each for success, failure (where the command has
//! one) and bad input, as the README's "Exit status" section states them; and the rule that
//! a failure outranks an error, in a self-test as outside one. Small runs, fixed seeds.

use crate::common::{bin, stderr};
use std::path::Path;

/// Run in a fresh directory; the exit status and stderr.
fn status(args: &[&str]) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    status_in(dir.path(), args)
}

fn status_in(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let o = bin().args(args).current_dir(dir).output().unwrap();
    (o.status.code(), stderr(&o))
}

/// `args` exits with `code`; for bad input (2) stderr names `names` and nothing panicked.
fn expect(args: &[&str], code: i32, names: &str) {
    let (got, err) = status(args);
    assert_eq!(got, Some(code), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    if code == 2 {
        assert!(err.contains(names), "{args:?} should name `{names}`: {err}");
    }
}

#[test]
fn list_gen_dist_table() {
    expect(&["list"], 0, "");
    expect(&["list", "--markdown"], 0, "");
    expect(&["list", "--bogus"], 2, "--bogus");
    expect(&["gen", "mt19937", "--count", "10"], 0, "");
    expect(&["gen", "nosuch", "--count", "10"], 2, "nosuch");
    expect(&["gen", "mt19937"], 2, "--count");
    expect(&["dist", "ks", "--n", "100", "--d", "0.1"], 0, "");
    expect(&["dist", "ks", "--n", "0", "--d", "0.1"], 2, "n");
    expect(&["dist", "chi2", "--df", "10", "--x", "inf"], 2, "x");
    expect(&["table", "kolmogorov"], 0, "");
    expect(&["table", "ks-critical", "--n", "1..5"], 0, "");
    expect(&["table", "ks-critical", "--n", "0..3"], 2, "--n");
}

#[test]
fn lattice_plan_sampler_bench_render() {
    // lattice: MINSTD passes its spectral test, RANDU fails it (μ_3 ≈ 1e-6).
    expect(&["lattice", "minstd", "--json", "-"], 0, "");
    expect(&["lattice", "randu", "--json", "-"], 1, "");
    expect(&["lattice", "nosuch", "--json", "-"], 2, "nosuch");
    // plan: the thumbnail is fine with MINSTD, full HD breaks its period rule.
    expect(&["plan", "--scene", "tiny", "--json", "-"], 0, "");
    expect(&["plan", "--scene", "fullhd-64spp", "--json", "-"], 1, "");
    expect(&["plan", "--scene", "nosuch", "--json", "-"], 2, "nosuch");
    // sampler: a good warp passes, the uniform-as-cosine control fails (p ≈ 1e-900 at 2^14).
    let s = ["--n", "2^14", "--json", "-", "--no-svg", "-q"];
    expect(&[&["sampler", "cosine-hemisphere"], &s[..]].concat(), 0, "");
    expect(
        &[&["sampler", "control-uniform-as-cosine"], &s[..]].concat(),
        1,
        "",
    );
    expect(&[&["sampler", "nosuch"], &s[..]].concat(), 2, "nosuch");
    expect(
        &["sampler", "cosine-hemisphere", "--n", "10", "--json", "-"],
        2,
        "n",
    );
    // bench: MT19937 on the furnace is unbiased, RANDU on the lattice trap is not.
    let b = ["--seeds", "8", "--max-samples", "256", "--json", "-", "-q"];
    expect(
        &[&["bench", "--scene", "furnace", "--gen", "mt19937"], &b[..]].concat(),
        0,
        "",
    );
    expect(
        &[
            &["bench", "--scene", "lattice-trap", "--gen", "randu"],
            &b[..],
        ]
        .concat(),
        1,
        "",
    );
    expect(
        &[&["bench", "--scene", "nosuch"], &b[..]].concat(),
        2,
        "nosuch",
    );
    // render: no failure state; a bad size is refused.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let out = out.to_str().unwrap();
    expect(
        &["render", "--size", "16", "--spp", "2", "--out", out],
        0,
        "",
    );
    expect(&["render", "--size", "0", "--out", out], 2, "--size");
}

#[test]
fn run_and_run_scene() {
    let q = ["--json", "-", "--quiet", "--no-progress"];
    expect(
        &[&["run", "pcg32", "--check", "ks-uniform:n=1000"], &q[..]].concat(),
        0,
        "",
    );
    expect(
        &[
            &["run", "randu", "--check", "frequency:n=2^14,s=3,r=27"],
            &q[..],
        ]
        .concat(),
        1,
        "",
    );
    expect(&[&["run", "nosuch"], &q[..]].concat(), 2, "nosuch");
    expect(
        &[&["run", "pcg32", "--check", "ks-uniform:n=0"], &q[..]].concat(),
        2,
        "ks-uniform",
    );
    // A scene whose plan is adequate passes; one that is not (MINSTD at full HD breaks the
    // √period rule) fails even when its checks pass.
    expect(&[&["run", "--scene", "tiny"], &q[..]].concat(), 0, "");
    expect(
        &[&["run", "--scene", "fullhd-64spp"], &q[..]].concat(),
        1,
        "",
    );
    expect(
        &[&["run", "--scene", "nosuch"], &q[..]].concat(),
        2,
        "nosuch",
    );
}

#[test]
fn a_failure_outranks_an_error() {
    let q = ["--json", "-", "--quiet", "--no-progress"];
    // Outside a self-test: RANDU fails, and a 100-word stream is too short for the check.
    let short = "cmd:seq 1 100,text-u32";
    let check = ["--check", "frequency:n=2^14,s=3,r=27"];
    let (code, err) = status(&[&["run", "randu", short], &check[..], &q[..]].concat());
    assert_eq!(code, Some(1), "{err}");
    // The same short stream alone: the harness could not do its job.
    let (code, err) = status(&[&["run", short], &check[..], &q[..]].concat());
    assert_eq!(code, Some(2), "{err}");
    // A self-test (a profile's default set with expectations) with the same error.
    let dir = tempfile::tempdir().unwrap();
    let profile = |expect_pcg32: &str| {
        let p = dir.path().join(format!("selftest-{expect_pcg32}.toml"));
        std::fs::write(
            &p,
            format!(
                "name = \"selftest\"\ndescription = \"a self-test with an error\"\nseed = 1\n\
                 generators = [\"pcg32\", \"{short}\"]\n[expect]\npcg32 = \"{expect_pcg32}\"\n\
                 \"{short}\" = \"pass\"\n[[checks]]\nid = \"frequency\"\n\
                 params = {{ n = \"2^14\", s = \"3\", r = \"27\" }}\n"
            ),
        )
        .unwrap();
        p.to_str().unwrap().to_string()
    };
    // Every generator as expected, one check not run: 2.
    let p = profile("pass");
    let (code, err) = status_in(
        dir.path(),
        &[&["run", "--profile-file", &p], &q[..]].concat(),
    );
    assert_eq!(code, Some(2), "{err}");
    // PCG32 expected to fail but passing is the self-test's failure, and it outranks the
    // error (before: the error won, exit 2, against the README).
    let p = profile("fail");
    let (code, err) = status_in(
        dir.path(),
        &[&["run", "--profile-file", &p], &q[..]].concat(),
    );
    assert_eq!(code, Some(1), "{err}");
}
