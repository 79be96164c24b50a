//! Views (`low=K@`, `fold=K@`, …) and the linear engines they expose: the words a view
//! emits, its refusals, and the verdicts that depend on it — the `+` engines fail the
//! built-in profiles through their packed low bits, built in and through stdin, while good
//! 64-bit generators pass.

use crate::common::{bin, pipe_into, stderr};
use serde_json::Value;

fn gen_words(spec: &str, n: &str) -> Vec<u64> {
    let o = bin()
        .args(["gen", spec, "-n", n, "-f", "u64"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect()
}

#[test]
fn views_emit_their_definition_through_gen() {
    let words = gen_words("xoroshiro128+", "64");
    let low4 = gen_words("low=4@xoroshiro128+", "64");
    assert_eq!(low4, words.iter().map(|w| w & 15).collect::<Vec<_>>());
    let top8 = gen_words("high=8@xoroshiro128+", "64");
    assert_eq!(top8, words.iter().map(|w| w >> 56).collect::<Vec<_>>());
    let halves = gen_words("halves@xoroshiro128+", "4");
    assert_eq!(
        halves,
        [
            words[0] & 0xffff_ffff,
            words[0] >> 32,
            words[1] & 0xffff_ffff,
            words[1] >> 32
        ]
    );
    let fold = gen_words("fold=1@xoroshiro128+", "2");
    let packed = |ws: &[u64]| ws.iter().fold(0u64, |v, w| (v << 1) | (w & 1));
    assert_eq!(fold, [packed(&words[..32]), packed(&words[32..64])]);
    // Nested: the low byte of the high halves' … and the names say what was applied.
    let o = bin()
        .args([
            "run",
            "fold=8@halves@splitmix64",
            "--check",
            "frequency",
            "--json",
            "-",
            "-q",
        ])
        .output()
        .unwrap();
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["generators"][0]["spec"], "fold=8@halves@splitmix64");
    assert_eq!(j["generators"][0]["bits"], 32);
}

#[test]
fn views_that_do_not_fit_the_source_are_refused_by_name() {
    for (spec, says) in [
        ("halves@mt19937", "halves needs 64-bit words"),
        ("low=32@mt19937", "fewer than the source's 32 bits"),
        ("fold=3@mt19937", "fold takes 1, 2, 4, 8 or 16 bits"),
        ("byte=3@minstd", "at least 32 bits"),
        ("low=1@", "unknown"),
    ] {
        let o = bin()
            .args(["run", spec, "--check", "frequency"])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{spec}");
        let e = stderr(&o);
        assert!(e.contains(says), "{spec}: {e}");
        assert!(!e.contains("panicked"), "{spec}: {e}");
    }
    // A check's `view=` is validated with the check.
    let o = bin()
        .args(["run", "mt19937", "--check", "frequency:view=sideways"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not a view"), "{}", stderr(&o));
}

fn failing_checks(j: &Value) -> Vec<String> {
    j["generators"][0]["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["verdict"]["kind"] == "fail")
        .map(|c| {
            format!(
                "{}{}",
                c["id"].as_str().unwrap(),
                c["params"]
                    .get("view")
                    .map(|v| format!("@{}", v.as_str().unwrap_or_default()))
                    .unwrap_or_default()
            )
        })
        .collect()
}

/// The `+` engines and xorshift64 fail `smoke`, and through the packed low bits (the full
/// words pass the rest); good 64-bit generators pass it (fixed seed; the profile's
/// false-alarm rate at the default bands is ~1e-3 per judged check, so ~2 % for 20 checks).
#[test]
fn smoke_fails_the_linear_engines_by_their_low_bits_and_passes_good_64_bit_ones() {
    for g in ["xorshift128+", "xoroshiro128+", "xorshift64"] {
        let o = bin()
            .args(["run", g, "--json", "-", "-q"])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{g}: {}", stderr(&o));
        let j: Value = serde_json::from_slice(&o.stdout).unwrap();
        let f = failing_checks(&j);
        assert!(f.contains(&"matrix-rank@fold=1".to_string()), "{g}: {f:?}");
        assert!(
            f.contains(&"linear-complexity@fold=1".to_string()),
            "{g}: {f:?}"
        );
    }
    for g in ["pcg32", "xoshiro256++", "splitmix64", "mt19937-64"] {
        let o = bin()
            .args(["run", g, "--json", "-", "-q"])
            .output()
            .unwrap();
        let j: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(o.status.code(), Some(0), "{g}: {:?}", failing_checks(&j));
    }
}

/// The same verdict when the words arrive as raw 64-bit words on stdin, as a user's own
/// generator does: the view applies to any source.
#[test]
fn the_low_bit_rank_fails_xorshift128_plus_through_stdin() {
    let o = bin()
        .args(["gen", "xorshift128+", "-n", "2^23", "-f", "bin"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let check = "matrix-rank:view=fold=1,n=100,l=256,s=32";
    let (out, j) = pipe_into(&["run", "stdin:u64le", "--check", check], &o.stdout);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let c = &j["generators"][0]["checks"][0];
    assert_eq!(c["verdict"]["kind"], "fail");
    // samples are source words: 100 matrices of 256 rows of 8 32-bit words, 32 words each.
    assert_eq!(c["samples"], 100 * 256 * 8 * 32);
    let o = bin()
        .args(["gen", "xoshiro256++", "-n", "2^23", "-f", "bin"])
        .output()
        .unwrap();
    let (out, _) = pipe_into(&["run", "stdin:u64le", "--check", check], &o.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

/// A few-bit view is skipped by the checks that need continuous uniforms (it failed them on
/// its grid: `low=8@xoroshiro128+` failed permutation at p = 1e-128 and the warps), and
/// passes the checks that count its values.
#[test]
fn few_bit_views_are_skipped_where_a_grid_would_fail_them() {
    let o = bin()
        .args([
            "run",
            "low=8@xoroshiro128+",
            "--check",
            "ks-uniform:n=2^17",
            "--check",
            "permutation",
            "--check",
            "sampler-ks:sampler=cosine-hemisphere,n=2^16",
            "--check",
            "serial:n=2^20,d=16,t=2",
            "--json",
            "-",
            "-q",
        ])
        .output()
        .unwrap();
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    let kinds: Vec<&str> = j["generators"][0]["checks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["verdict"]["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        ["skipped", "skipped", "skipped", "pass"],
        "{}",
        stderr(&o)
    );
}

/// Native 64-bit words: the cell tests take d = 2^64 (every bit of a word as one
/// coordinate), rank rows of 64 bits, and linear complexity the lowest bit (63 from the top);
/// each catches the linear engine it should and passes a good one.
#[test]
fn native_64_bit_checks_use_every_bit() {
    let run = |g: &str, check: &str| -> (Option<i32>, Value) {
        let o = bin()
            .args(["run", g, "--check", check, "--json", "-", "-q"])
            .output()
            .unwrap();
        let j: Value = serde_json::from_slice(&o.stdout)
            .unwrap_or_else(|e| panic!("{g} {check}: {e} {}", stderr(&o)));
        (o.status.code(), j["generators"][0]["checks"][0].clone())
    };
    let (code, c) = run("xoshiro256++", "birthday-spacings:n=2^20,d=2^64,t=1");
    assert_eq!(code, Some(0));
    assert_eq!(c["figures"]["cells_log2"], 64);
    let (code, _) = run("xoshiro256++", "collision:n=2^20,d=2^64,t=1");
    assert_eq!(code, Some(0));
    let (code, _) = run("xorshift64", "matrix-rank:n=500,l=64,s=64");
    assert_eq!(code, Some(1));
    let (code, _) = run("splitmix64", "matrix-rank:n=500,l=64,s=64");
    assert_eq!(code, Some(0));
    let (code, c) = run("xorshift128+", "linear-complexity:bit=63,bits=2^12");
    assert_eq!(code, Some(1), "{c}");
    let (code, _) = run("xorshift128+", "linear-complexity:bit=0,bits=2^12");
    assert_eq!(code, Some(0), "the top bit of a + engine is not linear");
    let o = bin()
        .args(["run", "splitmix64", "--check", "collision:d=2^65,t=1"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("beyond 2^64"), "{}", stderr(&o));
}
