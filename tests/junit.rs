//! `run --junit`: one test case per check, validated against `schema/junit.xsd` with
//! `xmllint` (Debian's `libxml2-utils`, installed by `.ci/run` when absent). Without xmllint
//! the schema part says so loudly and is left out, unless `RNGHARNESS_REQUIRE_TOOLS=1`.

use crate::common::{root, run_in, stderr};
use std::path::Path;
use std::process::Command;

/// Whether `xmllint` accepts `file` against the committed schema; `None` without xmllint.
fn valid(file: &Path) -> Option<bool> {
    let o = Command::new("xmllint")
        .args(["--noout", "--schema"])
        .arg(root().join("schema/junit.xsd"))
        .arg(file)
        .output();
    match o {
        Ok(o) => Some(o.status.success()),
        Err(_) => {
            assert!(
                !std::env::var("RNGHARNESS_REQUIRE_TOOLS").is_ok_and(|v| v == "1"),
                "RNGHARNESS_REQUIRE_TOOLS=1 but no xmllint on PATH"
            );
            eprintln!(
                "\n*** WARNING: xmllint is not installed: JUnit XML NOT validated against \
                 schema/junit.xsd (apt-get install libxml2-utils; .ci/run does) ***\n"
            );
            None
        }
    }
}

/// The `<testcase …>…</testcase>` (or `<testcase …/>`) element named `name` of suite `class`.
fn case<'a>(xml: &'a str, class: &str, name: &str) -> &'a str {
    let open = format!("<testcase name=\"{name}");
    let at = xml
        .match_indices(&open)
        .map(|(i, _)| i)
        .find(|&i| {
            xml[i..]
                .split('>')
                .next()
                .unwrap()
                .contains(&format!("classname=\"rngharness.{class}\""))
        })
        .unwrap_or_else(|| panic!("no test case {open} of {class}\n{xml}"));
    let rest = &xml[at..];
    let tag = &rest[..=rest.find('>').unwrap()];
    if tag.ends_with("/>") {
        tag
    } else {
        &rest[..rest.find("</testcase>").unwrap()]
    }
}

#[test]
fn junit_has_a_case_per_check_and_validates() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // RANDU named: gated normally, so its failures are failures.
    let o = run_in(
        d,
        &[
            "run",
            "randu",
            "mt19937",
            "--check",
            "birthday-spacings",
            "--check",
            "frequency:r=31",
            "--check",
            "period",
            "--junit",
            "a.xml",
            "--json",
            "-",
            "-q",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let xml = std::fs::read_to_string(d.join("a.xml")).unwrap();
    let checks = j["summary"]["checks"].as_u64().unwrap() as usize;
    assert_eq!(xml.matches("<testcase ").count(), checks);
    let bs = case(&xml, "randu", "birthday-spacings d=2^30 n=2097152 r=0 t=2");
    assert!(bs.contains("<failure message=\"FAIL: p = 1e-"), "{bs}");
    assert!(bs.contains("parameters: birthday-spacings"), "{bs}");
    let ok = case(
        &xml,
        "mt19937",
        "birthday-spacings d=2^30 n=2097152 r=0 t=2",
    );
    assert!(!ok.contains("<failure"), "{ok}");
    // Bit 31 of MINSTD-width RANDU (31 bits) does not exist: skipped with the reason.
    let skipped = case(&xml, "randu", "frequency ");
    assert!(skipped.contains(" r=31"), "{skipped}");
    assert!(skipped.contains("<skipped message=\""), "{skipped}");
    let failures = xml.matches("<failure ").count();
    assert!(xml.contains(&format!("failures=\"{failures}\"")));
    // A stream too short for a check: an error (the run exits 2).
    std::fs::write(d.join("w.bin"), [7u8; 12]).unwrap();
    let o = run_in(
        d,
        &[
            "run",
            "file:w.bin,u32le",
            "--check",
            "ks-uniform",
            "--junit",
            "b.xml",
            "-q",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let b = std::fs::read_to_string(d.join("b.xml")).unwrap();
    assert!(b.contains("<error message=\"not run: "), "{b}");
    // The default job's self-test: the known-bad generators' failures are expected, so the
    // test view is green like the exit status, with an `expectation` case per generator.
    let o = run_in(d, &["run", "--junit", "c.xml", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let c = std::fs::read_to_string(d.join("c.xml")).unwrap();
    assert!(!c.contains("<failure "), "a green self-test has no failure");
    assert!(c.contains("expected failure of a known-bad generator"));
    assert_eq!(c.matches("<testcase name=\"expectation\"").count(), 3);
    for f in ["a.xml", "b.xml", "c.xml"] {
        if let Some(v) = valid(&d.join(f)) {
            assert!(
                v,
                "{f} does not validate against schema/junit.xsd:\n{}",
                std::fs::read_to_string(d.join(f)).unwrap()
            );
        }
    }
    // The schema is not a formality: a failure without its message is refused.
    let broken = xml.replacen("<failure message=", "<failure note=", 1);
    std::fs::write(d.join("broken.xml"), broken).unwrap();
    if let Some(v) = valid(&d.join("broken.xml")) {
        assert!(!v, "xmllint accepted a failure without a message");
    }
}
