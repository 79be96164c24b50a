//! The battery end to end through the command line: the issue's acceptance runs, with the
//! built-in profiles and fixed seeds (each profile's own default seed).
//!
//! False alarms: a good generator "passes" a profile when no check is below 1e-10 on either
//! tail (the fail band). With about 20 p-valued checks per profile the chance that a good
//! generator fails by accident is about 20·2e-10 = 4e-9 per run, and the seeds are fixed, so
//! these tests are deterministic.

use crate::common::pipe_into;
use std::process::{Command, Output};

fn bin() -> Command {
    crate::common::bin()
}

fn run(args: &[&str]) -> (Output, serde_json::Value) {
    let dir = tempfile::tempdir().unwrap();
    let mut full: Vec<&str> = args.to_vec();
    full.extend(["--json", "-", "--quiet"]);
    let o = bin().args(&full).current_dir(dir.path()).output().unwrap();
    let j = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "{args:?}: not JSON ({e}); stderr: {}",
            String::from_utf8_lossy(&o.stderr)
        )
    });
    (o, j)
}

fn verdicts(g: &serde_json::Value) -> Vec<(String, String)> {
    g["checks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["id"].as_str().unwrap().to_string(),
                c["verdict"]["kind"].as_str().unwrap().to_string(),
            )
        })
        .collect()
}

#[test]
fn randu_fails_smoke_on_exactly_its_known_defects() {
    // Before: "more than half of the judged checks failed", which RANDU met by one check.
    // Now the exact list (fixed seed 12345): its lattice, the point-set tests, the low bits
    // (r = 16..24 look at bits 8..15 of 31) and GF(2) rank; its period is suspect by the
    // √period rule; its packed lowest bits (fold=1: bit 0 of a power-of-two LCG alternates)
    // fail rank and linear complexity; the tests of its high bits pass.
    let (o, j) = run(&["run", "randu", "--profile", "smoke"]);
    assert_eq!(o.status.code(), Some(1));
    let checks = j["generators"][0]["checks"].as_array().unwrap();
    let verdict_of = |c: &serde_json::Value| {
        let r = c["params"].get("r").and_then(|r| r.as_u64()).unwrap_or(0);
        let view = c["params"]
            .get("view")
            .and_then(|v| v.as_str())
            .map(|v| format!("@{v}"))
            .unwrap_or_default();
        (
            format!("{}{view}:r={r}", c["id"].as_str().unwrap()),
            c["verdict"]["kind"].as_str().unwrap().to_string(),
        )
    };
    let got: Vec<(String, String)> = checks.iter().map(verdict_of).collect();
    let of = |k: &str| -> Vec<&str> {
        got.iter()
            .filter(|(_, v)| v == k)
            .map(|(id, _)| id.as_str())
            .collect()
    };
    assert_eq!(
        of("fail"),
        [
            "lattice:r=0",
            "birthday-spacings:r=0",
            "collision:r=0",
            "frequency:r=23",
            "serial:r=0",
            "serial-overlapping:r=0",
            "gap:r=16",
            "poker:r=20",
            "coupon:r=24",
            "matrix-rank:r=20",
            "matrix-rank@fold=1:r=0",
            "linear-complexity@fold=1:r=0",
        ],
        "{got:?}"
    );
    assert_eq!(of("suspect"), ["period:r=0"], "{got:?}");
    assert_eq!(
        of("pass"),
        [
            "cycle:r=0",
            "ks-uniform:r=0",
            "frequency:r=0",
            "max-of-t:r=0",
            "permutation:r=0",
            "linear-complexity:r=0",
            "sampler-ks:r=0",
            "sampler-chi2:r=0",
        ],
        "{got:?}"
    );
}

#[test]
fn minstd_fails_smoke_on_birthday_spacings_and_collisions() {
    let (o, j) = run(&["run", "minstd", "--profile", "smoke"]);
    assert_eq!(o.status.code(), Some(1));
    for id in ["birthday-spacings", "collision"] {
        let c = j["generators"][0]["checks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == id)
            .unwrap_or_else(|| panic!("smoke has no {id}"));
        assert_eq!(c["verdict"]["kind"], "fail", "{id}: {c}");
        let lp = c["p_value"]["log10_p"].as_f64().unwrap_or(0.0);
        // A count's lower tail P(K ≤ k) is `log10_p_lower` (the p-value convention).
        let lq = c["p_value"]["log10_p_lower"].as_f64().unwrap_or(0.0);
        assert!(
            lp.min(lq) < -10.0,
            "{id}: p not below 1e-10 on either tail: {c}"
        );
    }
}

/// Every good generator passes `profile`: nothing fails, errs or lacks data; exit 0.
fn good_generators_pass(profile: &str) {
    let (o, j) = run(&[
        "run",
        "mt19937",
        "pcg32",
        "xoshiro256++",
        "splitmix64",
        "--profile",
        profile,
    ]);
    for g in j["generators"].as_array().unwrap() {
        let bad: Vec<_> = verdicts(g)
            .into_iter()
            .filter(|(_, k)| k == "fail" || k == "error" || k == "not_run")
            .collect();
        assert!(bad.is_empty(), "{profile}: {}: {bad:?}", g["spec"]);
    }
    assert_eq!(o.status.code(), Some(0));
}

#[test]
fn good_generators_pass_smoke() {
    good_generators_pass("smoke");
}

#[test]
#[ignore = "the standard profile takes minutes in the test profile; run with --release -- --ignored"]
fn good_generators_pass_standard() {
    good_generators_pass("standard");
}

#[test]
fn mt19937_has_linear_complexity_19937_and_pcg32_does_not() {
    // MT19937's output bits satisfy a linear recurrence of order 19937 (Matsumoto & Nishimura
    // 1998), so Berlekamp–Massey on ≥ 40 000 bits finds exactly 19937.
    let (o, j) = run(&["run", "mt19937", "--check", "linear-complexity:bits=40000"]);
    assert_eq!(o.status.code(), Some(1));
    let c = &j["generators"][0]["checks"][0];
    assert_eq!(c["verdict"]["kind"], "fail");
    assert_eq!(c["statistic"]["value"].as_f64(), Some(19937.0), "{c}");
    let (o, j) = run(&["run", "pcg32", "--check", "linear-complexity:bits=40000"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        j["generators"][0]["checks"][0]
    );
}

#[test]
#[ignore = "100 MB from /dev/urandom through smoke; run with --release -- --ignored"]
fn urandom_on_stdin_passes_smoke() {
    // The issue's command: head -c 100000000 /dev/urandom | rngharness run stdin:u32le --profile smoke
    let mut bytes = vec![0u8; 100_000_000];
    std::io::Read::read_exact(
        &mut std::fs::File::open("/dev/urandom").unwrap(),
        &mut bytes,
    )
    .unwrap();
    let (o, j) = pipe_into(&["run", "stdin:u32le", "--profile", "smoke"], &bytes);
    assert_eq!(o.status.code(), Some(0), "{j}");
}

#[test]
fn a_short_stream_leaves_checks_not_run_never_passed() {
    // 40 000 words of MT19937 on stdin: smoke wants more, so the checks that run out are
    // "not run" with the numbers, the status is 2, and nothing that lacked data passed.
    let words = bin()
        .args(["gen", "mt19937", "--count", "40000", "--format", "bin"])
        .output()
        .unwrap()
        .stdout;
    let (o, j) = pipe_into(&["run", "stdin:u32le", "--profile", "smoke"], &words);
    assert_eq!(o.status.code(), Some(2), "{j}");
    let checks = j["generators"][0]["checks"].as_array().unwrap();
    let not_run: Vec<_> = checks
        .iter()
        .filter(|c| c["verdict"]["kind"] == "not_run")
        .collect();
    assert!(!not_run.is_empty());
    for c in not_run {
        assert!(
            c["verdict"]["reason"].as_str().unwrap().contains("needed"),
            "{c}"
        );
    }
}

#[test]
fn every_built_in_profile_builds() {
    // A profile with invalid parameters would stop every run that names it (exit 2).
    for (name, _) in rngharness::profile::BUILT_IN {
        let p = rngharness::profile::Profile::built_in(name).unwrap();
        let checks = p
            .build_checks()
            .unwrap_or_else(|e| panic!("profile {name}: {e}"));
        assert!(!checks.is_empty(), "{name}");
        for g in &p.generators {
            rngharness::GeneratorSpec::parse(g).unwrap();
            p.expects_failure(g).unwrap();
        }
    }
}

/// The parameters of a check that set its sample size: a stronger profile may raise them.
/// Every other parameter (bits s, r, d, t, k, l, bit, the sampler, the view) names *which*
/// test it is and must be equal.
const SIZE_PARAMS: &[&str] = &["n", "N", "bits", "budget", "dims", "bytes"];

/// A check of a profile as it is built: its id and its recorded parameters (defaults filled
/// in, the view included).
fn built_checks(profile: &str) -> Vec<(String, std::collections::BTreeMap<String, String>)> {
    let p = rngharness::profile::Profile::built_in(profile).unwrap();
    p.build_checks()
        .unwrap()
        .iter()
        .map(|c| {
            let params = c
                .params()
                .into_iter()
                .map(|(k, v)| (k, v.as_str().map_or_else(|| v.to_string(), str::to_string)))
                .collect();
            (c.id().to_string(), params)
        })
        .collect()
}

/// A size parameter as a number (`N` defaults to one replication).
fn size(params: &std::collections::BTreeMap<String, String>, key: &str) -> u128 {
    params.get(key).map_or(1, |v| {
        rngharness::spec::parse_number(v, key).unwrap_or_else(|e| panic!("{key} = {v}: {e}"))
    })
}

/// Whether `strong` is the check `weak` at least at its sample size: the same id, the same
/// parameters apart from the sizes, and every size at least as large.
fn covers(
    strong: &(String, std::collections::BTreeMap<String, String>),
    weak: &(String, std::collections::BTreeMap<String, String>),
) -> bool {
    let same = |k: &String| !SIZE_PARAMS.contains(&k.as_str());
    strong.0 == weak.0
        && strong
            .1
            .iter()
            .filter(|(k, _)| same(k))
            .eq(weak.1.iter().filter(|(k, _)| same(k)))
        && SIZE_PARAMS
            .iter()
            .all(|k| size(&strong.1, k) >= size(&weak.1, k))
}

#[test]
fn profiles_nest_smoke_standard_deep() {
    // Each profile is at least as strong as the one before on every defect: every check of
    // the weaker appears in the stronger with at least its sample size and the same view
    // (`covers`), so a generator that fails a check of `smoke` meets that check again, at
    // least as large, in `standard` and in `deep`; and so on along the long profiles
    // (standard ⊆ brief ⊆ default ⊆ full, deep ⊆ default).
    let pairs = [
        ("smoke", "standard"),
        ("standard", "deep"),
        ("standard", "brief"),
        ("brief", "default"),
        ("deep", "default"),
        ("default", "full"),
    ];
    for pair in pairs.map(|(a, b)| [a, b]) {
        let (weak, strong) = (built_checks(pair[0]), built_checks(pair[1]));
        let missing: Vec<_> = weak
            .iter()
            .filter(|w| !strong.iter().any(|s| covers(s, w)))
            .collect();
        assert!(
            missing.is_empty(),
            "{} lacks these checks of {} at their size: {missing:#?}",
            pair[1],
            pair[0]
        );
    }
}

#[test]
fn the_nesting_rule_tells_sizes_from_shapes() {
    let c = |id: &str, kv: &[(&str, &str)]| {
        (
            id.to_string(),
            kv.iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect::<std::collections::BTreeMap<_, _>>(),
        )
    };
    let weak = c("gap", &[("n", "200000"), ("s", "8"), ("r", "22")]);
    assert!(covers(
        &c(
            "gap",
            &[("n", "1000000"), ("s", "8"), ("r", "22"), ("N", "4")]
        ),
        &weak
    ));
    assert!(!covers(
        &c("gap", &[("n", "100000"), ("s", "8"), ("r", "22")]),
        &weak
    ));
    assert!(!covers(
        &c("gap", &[("n", "1000000"), ("s", "8"), ("r", "20")]),
        &weak
    ));
    assert!(!covers(
        &c("poker", &[("n", "1000000"), ("s", "8"), ("r", "22")]),
        &weak
    ));
    let folded = c("matrix-rank", &[("n", "400"), ("view", "fold=1")]);
    assert!(!covers(
        &c("matrix-rank", &[("n", "1000"), ("view", "fold=8")]),
        &folded
    ));
}
