//! What only the ignored tests showed, in the default suite at reduced size (the full-size
//! versions stay ignored): the subtle sampler control, MINSTD failing max-of-t and RANDU
//! failing permutation with the real generators, the `standard` profile's self-test, and one
//! check per family that only `deep` runs. Fixed seeds; a few seconds each.

use crate::common::{bin, stderr};
use serde_json::Value;

/// `run` with `args` plus `--json - --quiet`: status and report.
fn run(args: &[&str]) -> (Option<i32>, Value) {
    let dir = tempfile::tempdir().unwrap();
    let o = bin()
        .args(args)
        .args(["--json", "-", "--quiet", "--no-progress"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let j = serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{args:?}: {e}: {}", stderr(&o)));
    (o.status.code(), j)
}

/// The verdict of every check of the first generator, in order.
fn verdicts(j: &Value) -> Vec<String> {
    j["generators"][0]["checks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["verdict"]["kind"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn minstd_fails_max_of_t_and_randu_fails_permutation_with_the_real_generators() {
    // Before, only the repeating toy generator showed these in the default suite (and the
    // SmallCrush-sized runs are ignored). max-of-t at a ninth of SmallCrush's words with
    // 10^4 cells: MINSTD p ≈ 1e-15; permutation of 6 at 2^20 groups: RANDU p ≈ 1e-13.
    let max_of_t = "max-of-t:n=2^18,t=6,d=10000";
    let permutation = "permutation:n=2^20,t=6";
    let (code, j) = run(&["run", "minstd", "--check", max_of_t]);
    assert_eq!((code, verdicts(&j)), (Some(1), vec!["fail".to_string()]));
    let (code, j) = run(&["run", "randu", "--check", permutation]);
    assert_eq!((code, verdicts(&j)), (Some(1), vec!["fail".to_string()]));
    // The same checks pass a good generator.
    let (code, j) = run(&[
        "run",
        "mt19937",
        "--check",
        max_of_t,
        "--check",
        permutation,
    ]);
    assert_eq!(code, Some(0), "{j}");
    assert_eq!(verdicts(&j), ["pass", "pass"]);
}

#[test]
fn the_subtle_sampler_control_fails_ks_at_a_million() {
    // control-cosine-exp1.02 samples cos^1.02 θ but claims the cosine lobe: √n·D ≈ 0.0037·√n,
    // 4.27 at n = 2^20 (p ≈ 3e-16). The chi-square needs 4·10^6 (ignored test).
    let dir = tempfile::tempdir().unwrap();
    let sampler = |name: &str| {
        let o = bin()
            .args(["sampler", name, "--n", "2^20", "--ks-only", "--no-svg"])
            .args(["--json", "-", "-q"])
            .current_dir(dir.path())
            .output()
            .unwrap();
        let j: Value = serde_json::from_slice(&o.stdout).unwrap();
        (o.status.code(), j)
    };
    let (code, j) = sampler("control-cosine-exp1.02");
    assert_eq!(code, Some(1), "{j}");
    let m = &j["run"]["ks"]["marginals"][0];
    assert_eq!(m["name"], "cos θ");
    let log10_p = m["p_value"]["log10_p"].as_f64().unwrap();
    assert!(log10_p < -10.0, "{m}");
    let x = m["sqrt_n_d"].as_f64().unwrap();
    assert!((x - 0.0037 * 1024.0).abs() < 0.5, "√n·D = {x}");
    // The true cosine warp on the same stream passes.
    let (code, j) = sampler("cosine-hemisphere");
    assert_eq!(code, Some(0), "{j}");
}

#[test]
fn the_standard_self_test_at_an_eighth_of_its_sizes() {
    // The standard profile run as its self-test (its default set and expectations), every
    // `n` an eighth (max-of-t keeps its size: 10^5 cells need n ≥ 5·10^5, and MINSTD's
    // failure there is the point): MINSTD and RANDU fail, MT19937 passes, exit 0.
    let (_, text) = rngharness::profile::BUILT_IN
        .iter()
        .find(|(n, _)| *n == "standard")
        .unwrap();
    let mut t: toml::Table = text.parse().unwrap();
    t.insert("name".into(), "standard-eighth".into());
    let checks = t["checks"].as_array_mut().unwrap();
    let mut scaled = 0;
    for c in checks.iter_mut() {
        if c["id"].as_str() == Some("max-of-t") {
            continue;
        }
        if let Some(p) = c.get_mut("params").and_then(|p| p.as_table_mut())
            && let Some(n) = p.get("n").and_then(|n| n.as_str())
        {
            let n = rngharness::spec::parse_count(n, "n").unwrap();
            p.insert("n".into(), (n / 8).to_string().into());
            scaled += 1;
        }
    }
    assert!(scaled >= 20, "{scaled}");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("standard-eighth.toml");
    std::fs::write(&path, toml::to_string(&t).unwrap()).unwrap();
    let (code, j) = run(&["run", "--profile-file", path.to_str().unwrap()]);
    let gens = j["generators"].as_array().unwrap();
    let specs: Vec<_> = gens.iter().map(|g| g["spec"].as_str().unwrap()).collect();
    assert_eq!(specs, ["minstd", "randu", "mt19937"]);
    for g in gens {
        assert_eq!(g["as_expected"], true, "{}", g["spec"]);
    }
    let fails = |i: usize| -> Vec<&str> {
        gens[i]["checks"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|c| c["verdict"]["kind"] == "fail")
            .map(|c| c["id"].as_str().unwrap())
            .collect()
    };
    assert_eq!(
        fails(0),
        ["birthday-spacings", "max-of-t", "birthday-spacings"],
        "MINSTD"
    );
    assert!(fails(1).len() >= 15, "RANDU: {:?}", fails(1));
    assert!(fails(2).is_empty(), "MT19937: {:?}", fails(2));
    assert_eq!(code, Some(0));
}

#[test]
fn one_deep_only_check_per_family_at_reduced_size() {
    // Replicated checks with their second level (classical, serial, ks, collision families),
    // and linear complexity beyond 2·19937 bits (linear family). `deep`'s sizes, reduced;
    // RANDU (or MT19937, for the linear family) fails each, PCG32 passes each.
    let rows: &[(&str, &str, bool)] = &[
        ("gap:n=2^13,s=8,r=22,N=4", "randu", true),
        ("serial-overlapping:n=2^21,s=3,t=6,N=4", "randu", true),
        ("collision:n=2^20,d=2^11,t=3,r=20", "randu", false),
        ("ks-uniform:n=2^17,N=8", "", true),
        ("linear-complexity:bits=2^16", "mt19937", false),
        ("linear-complexity:bits=2^16,bit=30", "randu", false),
    ];
    for &(check, bad, second_level) in rows {
        let (code, j) = run(&["run", "pcg32", "--check", check]);
        assert_eq!(code, Some(0), "pcg32 {check}: {j}");
        let figures = &j["generators"][0]["checks"][0]["figures"];
        if second_level {
            for f in ["second_level_ks_p", "second_level_ad_p"] {
                let p = figures[f]["p"].as_f64().unwrap_or(-1.0);
                assert!(p > 1e-3 && p < 1.0, "pcg32 {check}: {f} = {p}");
            }
        }
        if !bad.is_empty() {
            let (code, j) = run(&["run", bad, "--check", check]);
            assert_eq!(code, Some(1), "{bad} {check}: {j}");
            assert_eq!(verdicts(&j), ["fail"], "{bad} {check}");
        }
    }
}
