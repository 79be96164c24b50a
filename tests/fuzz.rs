//! Fuzz test of every parser: generator specs, check specs, profile TOML, scene TOML, sample
//! files, stream formats (bytes read through `file:PATH,FORMAT`) and the number syntax.
//!
//! Property: a parser never panics; what it refuses is an `Err` with a non-empty message;
//! what it accepts can be used (a spec builds or refuses to build, a generator yields words,
//! a profile's or scene's checks build or refuse to). Inputs are valid seeds (the built-in
//! profiles' and scenes' TOML, every built-in generator, the profiles' check specs, valid
//! numbers and sample files) put through a few random edits — insert, delete, replace a
//! character from an alphabet of the grammars' punctuation, duplicate or truncate — and
//! random strings.
//!
//! proptest with a fixed seed ([`SEED`]), ChaCha, no failure persistence and no forking: the
//! same inputs on every run. The default suite runs [`CASES`] inputs per parser (a few
//! seconds in all); `fuzz_parsers_long` (`#[ignore]`) runs [`LONG_CASES`].

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed, TestRunner};
use rngharness::check::{self, CheckParams};
use rngharness::generator::Seed;
use rngharness::profile::{self, Profile};
use rngharness::sampler::Domain;
use rngharness::sampler::file::{Columns, read_samples};
use rngharness::scene::{self, Plan, Scene};
use rngharness::spec::{GeneratorSpec, parse_number};

/// The runner's seed.
const SEED: u64 = 0x5EED_F022;
/// Inputs per parser in the default suite.
const CASES: u32 = 256;
/// Inputs per parser in the long version.
const LONG_CASES: u32 = 20_000;

/// Characters an edit inserts or substitutes: the grammars' punctuation, digits, letters of
/// the number syntax, TOML's brackets and quotes, whitespace, a NUL and non-ASCII.
const ALPHABET: &[char] = &[
    ':', ',', '=', ';', '^', '+', '-', '.', '/', 'x', 'e', 'E', 'i', 'n', 'f', '0', '1', '2', '9',
    '[', ']', '{', '}', '"', '\'', '#', '\n', ' ', '\t', '\0', 'é', '∞', '_', 'a', 'z',
];

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: None,
        max_shrink_iters: 200,
        ..Config::default()
    }
}

/// One edit: (position, kind, character).
type Edit = (usize, u8, char);

/// Apply edits to `seed` (positions taken modulo the current length, on character
/// boundaries).
fn mutate(seed: &str, edits: &[Edit]) -> String {
    let mut s: Vec<char> = seed.chars().collect();
    for &(pos, kind, c) in edits {
        let n = s.len();
        let at = if n == 0 { 0 } else { pos % (n + 1) };
        match kind % 5 {
            0 => s.insert(at, c),
            1 if at < n => {
                s.remove(at);
            }
            2 if at < n => s[at] = c,
            3 => {
                let end = (at + 1 + pos % 17).min(n);
                let piece: Vec<char> = s[at.min(end)..end].to_vec();
                for (k, ch) in piece.into_iter().enumerate() {
                    s.insert(end + k, ch);
                }
            }
            _ => s.truncate(at),
        }
    }
    s.into_iter().collect()
}

/// Valid seeds mutated, or random text (printable, or any Unicode).
fn inputs(seeds: Vec<String>) -> impl Strategy<Value = String> {
    let edit = (any::<usize>(), any::<u8>(), prop::sample::select(ALPHABET));
    prop_oneof![
        6 => (prop::sample::select(seeds), prop::collection::vec(edit, 0..6))
            .prop_map(|(s, e)| mutate(&s, &e)),
        2 => "[ -~]{0,48}",
        1 => any::<String>(),
    ]
}

/// An `Err`'s message must say something.
fn refused<T>(what: &str, input: &str, r: rngharness::Result<T>) -> Option<T> {
    match r {
        Ok(v) => Some(v),
        Err(e) => {
            assert!(
                !e.to_string().trim().is_empty(),
                "{what} `{input:?}`: empty error"
            );
            None
        }
    }
}

fn fuzz(cases: u32, seeds: Vec<String>, test: impl Fn(&str)) {
    let mut runner = TestRunner::new(config(cases));
    let r = runner.run(&inputs(seeds), |s| {
        test(&s);
        Ok(())
    });
    if let Err(e) = r {
        panic!("{e}");
    }
}

/// Generator specs: every built-in with its parameters, and a few written out.
fn generator_seeds() -> Vec<String> {
    let mut v: Vec<String> = rngharness::generator::registry::GENERATORS
        .iter()
        .map(|g| g.name.to_string())
        .collect();
    v.extend(
        [
            "lcg:m=2^31-1,a=16807,c=0",
            "lcg:m=2^64-59,a=2^63,c=0",
            "lcg:m=2^32,a=69069,c=1",
            "pit:cosine-hemisphere",
            "pit:ggx:alpha=0.2",
            "file:words.bin,u64be",
            "stdin,text-u32",
        ]
        .map(String::from),
    );
    v
}

/// Only built-in generators are built (a mutated `file:`, `stdin` or `cmd:` spec is parsed,
/// never opened or run).
fn generator_spec(s: &str) {
    let Some(spec) = refused("spec", s, GeneratorSpec::parse(s)) else {
        return;
    };
    let canon = spec.canonical();
    assert!(!canon.is_empty(), "{s:?}");
    let external = ["file:", "stdin", "cmd:"]
        .iter()
        .any(|p| canon.starts_with(p) || s.trim_start().starts_with(p));
    if external {
        return;
    }
    // What was accepted rebuilds from its canonical text.
    GeneratorSpec::parse(&canon).unwrap_or_else(|e| panic!("{s:?} → {canon:?}: {e}"));
    if let Some(mut g) = refused("build", s, spec.build(Seed::Derived(1))) {
        let mut w = [0u64; 16];
        g.fill_words(&mut w);
    }
}

/// The built-in profiles' checks as `id:key=value,…`.
fn check_seeds() -> Vec<String> {
    let mut v = Vec::new();
    for (name, _) in profile::BUILT_IN {
        for c in Profile::built_in(name).unwrap().checks {
            let params: Vec<String> = c
                .params
                .iter()
                .map(|(k, v)| match v {
                    toml::Value::String(s) => format!("{k}={s}"),
                    other => format!("{k}={other}"),
                })
                .collect();
            v.push(if params.is_empty() {
                c.id.clone()
            } else {
                format!("{}:{}", c.id, params.join(","))
            });
        }
    }
    v
}

fn check_spec(s: &str) {
    if let Some((id, params)) = refused("check", s, CheckParams::parse(s)) {
        refused("check", s, check::build(&id, &params));
    }
}

fn profile_seeds() -> Vec<String> {
    profile::BUILT_IN
        .iter()
        .map(|(_, t)| t.to_string())
        .collect()
}

fn profile_toml(s: &str) {
    if let Some(p) = refused("profile", s, Profile::parse(s, "fuzz.toml")) {
        refused("profile checks", s, p.build_checks());
        for g in &p.generators {
            refused("expect", s, p.expects_failure(g));
        }
    }
}

fn scene_seeds() -> Vec<String> {
    scene::BUILT_IN.iter().map(|(_, t)| t.to_string()).collect()
}

fn scene_toml(s: &str) {
    if let Some(sc) = refused("scene", s, Scene::parse(s, "fuzz.toml"))
        && let Some(plan) = refused("scene plan", s, Plan::from_scene(&sc))
    {
        refused("scene checks", s, plan.build_checks());
    }
}

fn sample_seeds() -> Vec<String> {
    vec![
        "x,y,z\n0,0,1\n0.6,0,0.8\n0,0.6,0.8\n".repeat(40),
        "theta,phi\n0.1,0.2\n0.5,3.0\n1.2,6.0\n".repeat(40),
        "0.1 0.2\n0.3 0.4\n".repeat(60),
        "# comment\n0;0;1\n0.0,0.6,0.8\n".repeat(60),
    ]
}

fn sample_file(dir: &std::path::Path, s: &str) {
    let path = dir.join("samples.csv");
    std::fs::write(&path, s).unwrap();
    for domain in [Domain::hemisphere(), Domain::sphere(), Domain::Disk] {
        for columns in [Columns::Auto, Columns::Xyz, Columns::ThetaPhi, Columns::Xy] {
            refused("samples", s, read_samples(&path, &domain, columns));
        }
    }
}

/// Bytes read through every stream format (the input's UTF-8 bytes; the text formats see
/// mutated text, the binary ones raw bytes of every length).
fn stream_bytes(dir: &std::path::Path, s: &str) {
    let path = dir.join("words.bin");
    std::fs::write(&path, s.as_bytes()).unwrap();
    for f in rngharness::generator::stream::FORMAT_NAMES {
        let text = format!("file:{},{f}", path.display());
        let Some(spec) = refused("stream spec", s, GeneratorSpec::parse(&text)) else {
            continue;
        };
        if let Some(mut g) = refused("stream", s, spec.build(Seed::Derived(1))) {
            let mut w = [0u64; 64];
            while g.fill_words(&mut w) == w.len() {}
        }
    }
}

fn stream_seeds() -> Vec<String> {
    vec![
        "1\n2\n3\n4294967295\n".into(),
        "0.5\n0.25\n1e-3\n0\n".into(),
        "18446744073709551615\n0x10\n".into(),
        "abcdefgh".repeat(9),
        String::new(),
    ]
}

fn number_seeds() -> Vec<String> {
    [
        "0",
        "1",
        "12345",
        "1e6",
        "2.5e3",
        "2^20",
        "2^64-59",
        "2^31-1",
        "2^63+5",
        "0x7fffffff",
        "0xFFFFFFFFFFFFFFFF",
        "1_000_000",
        "2^127",
        "340282366920938463463374607431768211455",
    ]
    .map(String::from)
    .to_vec()
}

fn number(s: &str) {
    refused("number", s, parse_number(s, "fuzz"));
}

fn all(cases: u32) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_path_buf();
    fuzz(cases, generator_seeds(), generator_spec);
    fuzz(cases, check_seeds(), check_spec);
    fuzz(cases / 4, profile_seeds(), profile_toml);
    fuzz(cases / 4, scene_seeds(), scene_toml);
    fuzz(cases, sample_seeds(), |s| sample_file(&d, s));
    fuzz(cases, stream_seeds(), |s| stream_bytes(&d, s));
    fuzz(cases * 4, number_seeds(), number);
}

#[test]
fn fuzz_parsers() {
    all(CASES);
}

#[test]
#[ignore = "20 000 inputs per parser (about 2 min in release): cargo test --release --test tests fuzz -- --ignored"]
fn fuzz_parsers_long() {
    all(LONG_CASES);
}

#[test]
fn mutation_is_deterministic_and_edits() {
    // The edit kinds do what they say (a broken mutator would fuzz nothing).
    assert_eq!(mutate("abc", &[(1, 0, 'x')]), "axbc");
    assert_eq!(mutate("abc", &[(1, 1, 'x')]), "ac");
    assert_eq!(mutate("abc", &[(1, 2, 'x')]), "axc");
    assert_eq!(mutate("abc", &[(1, 4, 'x')]), "a");
    assert_eq!(mutate("abc", &[(1, 3, 'x')]), "abcbc");
}

#[test]
fn every_property_test_has_a_fixed_seed() {
    // A property test that draws its cases from a fresh seed (proptest's default) cannot be
    // rerun when it fails; every `proptest!` block of the suite names a fixed seed and keeps
    // no persistence file (which would replay other cases first).
    let dir = crate::common::root().join("tests");
    let mut blocks = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_none_or(|x| x != "rs") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let marker = ["proptest", "! {"].concat();
        for (at, _) in text.match_indices(&marker) {
            blocks += 1;
            let head: String = text[at..].chars().take(600).collect();
            let config = head.split("#[test]").next().unwrap();
            assert!(
                config.contains("RngSeed::Fixed(") && config.contains("failure_persistence: None"),
                "{}: a proptest! block without a fixed seed and `failure_persistence: None`",
                path.display()
            );
        }
    }
    assert!(blocks >= 5, "found {blocks} proptest! blocks");
}
