//! JUnit XML (pure: report → text), the format the test views of GitLab, Jenkins and GitHub
//! Actions' test-report actions read: one `<testsuite>` per generator, one `<testcase>` per
//! check, named by its id and parameters. A failed check is a `<failure>` whose message holds
//! both tails of its p-value and whose text holds the parameters, statistic and notes; a
//! skipped check is a `<skipped>` with the reason; a check that could not run (an error, too
//! few words) is an `<error>`, as it makes the run exit 2.
//!
//! The test view agrees with the exit status: a suspect check is a `<failure>` only under
//! `--fail-on suspect`; in a self-test (the profile's default set, where MINSTD and RANDU are
//! *expected* to fail) a known-bad generator's failed checks pass, with the failure written in
//! `<system-out>`, and each generator gets one more test case, `expectation`, which fails when
//! the generator did not do as expected. `schema/junit.xsd` is the schema the output is
//! validated against in the tests.

use super::envelope::Envelope;
use super::html::tails;
use super::model::{CheckReport, GeneratorReport, Report};
use crate::outcome::Verdict;
use std::fmt::Write;

/// `text` escaped for XML text and attribute values; characters XML 1.0 cannot hold at all
/// (controls other than tab, newline, return) become U+FFFD.
pub fn escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&apos;"),
            '\t' | '\n' | '\r' => s.push(c),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => s.push('\u{FFFD}'),
            c => s.push(c),
        }
    }
    s
}

/// What one test case reports.
enum Case {
    Passed(Option<String>),
    Failed { message: String, text: String },
    Skipped(String),
    Errored(String),
}

/// The test case's name: the check's id and its parameters (`frequency r=23 s=4`).
fn name(c: &CheckReport) -> String {
    let mut n = c.id.clone();
    for (k, v) in &c.params {
        let _ = write!(n, " {k}={}", v.to_string().trim_matches('"'));
    }
    n
}

/// The p-value in words: `p = 1e-20.7, 1 − p = 1.0000`.
fn p_text(c: &CheckReport) -> String {
    match &c.outcome.p_value {
        Some(p) => {
            let (upper, lower) = tails(p);
            format!("p = {upper}, lower tail = {lower}")
        }
        None => "no p-value".into(),
    }
}

/// Everything about a check that a failure's text shows.
fn details(c: &CheckReport) -> String {
    let mut t = format!("{}\nparameters: {}\n", p_text(c), name(c));
    if let Some(s) = &c.outcome.statistic {
        let _ = writeln!(t, "statistic: {} = {}", s.name, s.value);
    }
    let _ = writeln!(t, "samples: {}", c.outcome.samples);
    if let Some(seed) = c.seed {
        let _ = writeln!(t, "seed: {seed} ({})", c.seed_kind);
    }
    for n in &c.outcome.notes {
        let _ = writeln!(t, "note: {n}");
    }
    t
}

fn case(report: &Report, g: &GeneratorReport, c: &CheckReport) -> Case {
    let known_bad = g.expected.as_deref() == Some("fail");
    let failed = |label: &str| Case::Failed {
        message: format!("{label}: {}", p_text(c)),
        text: details(c),
    };
    match &c.outcome.verdict {
        Verdict::Fail if known_bad => Case::Passed(Some(format!(
            "expected failure of a known-bad generator\n{}",
            details(c)
        ))),
        Verdict::Fail => failed("FAIL"),
        Verdict::Suspect if report.fail_on_suspect && !known_bad => failed("suspect"),
        Verdict::Suspect => Case::Passed(Some(format!("suspect\n{}", details(c)))),
        Verdict::Skipped { reason } => Case::Skipped(reason.clone()),
        Verdict::NotRun { reason } => Case::Errored(format!("not run: {reason}")),
        Verdict::Error { message } => Case::Errored(message.clone()),
        Verdict::Pass | Verdict::Info => Case::Passed(None),
    }
}

fn write_case(out: &mut String, class: &str, name: &str, seconds: f64, case: &Case) {
    let _ = write!(
        out,
        "    <testcase name=\"{}\" classname=\"{}\" time=\"{seconds:.6}\"",
        escape(name),
        escape(class)
    );
    match case {
        Case::Passed(None) => out.push_str("/>\n"),
        Case::Passed(Some(note)) => {
            let _ = write!(
                out,
                ">\n      <system-out>{}</system-out>\n    </testcase>\n",
                escape(note)
            );
        }
        Case::Failed { message, text } => {
            let _ = write!(
                out,
                ">\n      <failure message=\"{}\" type=\"fail\">{}</failure>\n    </testcase>\n",
                escape(message),
                escape(text)
            );
        }
        Case::Skipped(reason) => {
            let _ = write!(
                out,
                ">\n      <skipped message=\"{}\"/>\n    </testcase>\n",
                escape(reason)
            );
        }
        Case::Errored(message) => {
            let _ = write!(
                out,
                ">\n      <error message=\"{}\" type=\"error\"/>\n    </testcase>\n",
                escape(message)
            );
        }
    }
}

/// The report as JUnit XML.
pub fn render(report: &Report, envelope: &Envelope) -> String {
    let mut suites = String::new();
    let (mut tests, mut failures, mut errors, mut skipped, mut time) = (0, 0, 0, 0, 0.0);
    for g in &report.generators {
        let class = format!("rngharness.{}", g.spec);
        let mut cases: Vec<(String, f64, Case)> = g
            .checks
            .iter()
            .map(|c| (name(c), c.seconds, case(report, g, c)))
            .collect();
        if let (Some(e), Some(ok)) = (&g.expected, g.as_expected) {
            let what = if e == "fail" {
                "a known-bad generator fails at least one check"
            } else {
                "a good generator fails no check"
            };
            cases.push((
                "expectation".into(),
                0.0,
                if ok {
                    Case::Passed(Some(what.into()))
                } else {
                    Case::Failed {
                        message: format!("not as expected: {what}"),
                        text: format!("expected: {e}\n"),
                    }
                },
            ));
        }
        let count = |f: fn(&Case) -> bool| cases.iter().filter(|c| f(&c.2)).count();
        let (f, e, s) = (
            count(|c| matches!(c, Case::Failed { .. })),
            count(|c| matches!(c, Case::Errored(_))),
            count(|c| matches!(c, Case::Skipped(_))),
        );
        let t: f64 = cases.iter().map(|c| c.1).sum();
        let _ = writeln!(
            suites,
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{f}\" errors=\"{e}\" \
             skipped=\"{s}\" time=\"{t:.6}\" timestamp=\"{}\">",
            escape(&g.spec),
            cases.len(),
            escape(envelope.created.trim_end_matches('Z')),
        );
        suites.push_str("    <properties>\n");
        let mut props = vec![
            ("bits", g.bits.to_string()),
            ("uniform_map", g.uniform_map.clone()),
        ];
        if let Some(seed) = g.seed {
            props.push(("seed", seed.to_string()));
        }
        if let Some(p) = &report.profile {
            props.push(("profile", p.clone()));
        }
        for (k, v) in props {
            let _ = writeln!(
                suites,
                "      <property name=\"{k}\" value=\"{}\"/>",
                escape(&v)
            );
        }
        suites.push_str("    </properties>\n");
        for (n, secs, c) in &cases {
            write_case(&mut suites, &class, n, *secs, c);
        }
        suites.push_str("  </testsuite>\n");
        tests += cases.len();
        failures += f;
        errors += e;
        skipped += s;
        time += t;
    }
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"rngharness\" \
         tests=\"{tests}\" failures=\"{failures}\" errors=\"{errors}\" skipped=\"{skipped}\" \
         time=\"{time:.6}\">\n{suites}</testsuites>\n"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_what_xml_cannot_hold() {
        assert_eq!(escape("a<b&\"c'\u{1}"), "a&lt;b&amp;&quot;c&apos;\u{FFFD}");
    }
}
