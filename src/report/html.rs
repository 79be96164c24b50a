//! One self-contained HTML page per run (pure: data → text): a summary, a table of every
//! check (verdict colour, p-value in both tails, parameters, samples, time), the figures, the
//! plan with skipped checks and their reasons, and the exact command to rerun it.
//!
//! Self-contained: the style is inline and every figure is an `<img>` whose source is a
//! `data:image/svg+xml;base64,…` URI, so the page can be mailed, attached to a CI job or
//! opened from an artifact store with nothing beside it, and a browser that cannot decode
//! a figure shows it as a broken image (the page's own test counts the decoded images).
//! [`Page`] is the builder the other commands (`sampler`, `lattice`, `bench`, `compare`)
//! compose their pages with; [`run`] is the page of a run.

use super::envelope::Envelope;
use super::model::{CheckReport, Report};
use crate::outcome::Verdict;
use crate::stats::PValue;
use base64::Engine as _;
use std::fmt::Write;

/// `text` with `&`, `<`, `>`, `"` and `'` escaped, safe in element text and attributes.
pub fn escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&#39;"),
            c => s.push(c),
        }
    }
    s
}

/// One argument quoted for a POSIX shell: left bare when it holds only characters no shell
/// treats specially, else in single quotes (a `'` inside becomes `'\''`).
pub fn shell_word(arg: &str) -> String {
    let plain = !arg.is_empty()
        && arg
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./:=,+@%^".contains(c));
    if plain {
        arg.to_string()
    } else {
        format!("'{}'", arg.replace('\'', r"'\''"))
    }
}

/// The command line that reproduces a document: the envelope's command, shell-quoted, with
/// `--seed random` (or `-s random`) replaced by the seed the run drew, so the rerun repeats it.
pub fn rerun(command: &[String], run_seed: Option<u64>) -> String {
    let mut words: Vec<String> = Vec::with_capacity(command.len());
    let mut after_seed = false;
    for arg in command {
        let w = match (after_seed, arg.as_str(), run_seed) {
            (true, "random", Some(s)) => s.to_string(),
            (_, "--seed=random", Some(s)) => format!("--seed={s}"),
            _ => arg.clone(),
        };
        after_seed = arg == "--seed" || arg == "-s";
        words.push(shell_word(&w));
    }
    words.join(" ")
}

/// A tail probability given by its log10, as text: four significant digits down to 1e-4,
/// then `1e-11571768.0` style (the exponent from the log, so no value underflows to 0).
pub fn tail(log10: f64) -> String {
    if log10 == f64::NEG_INFINITY {
        "0".into()
    } else if log10 >= -4.0 {
        let v = 10f64.powf(log10);
        format!("{v:.4}")
    } else {
        format!("1e{log10:.1}")
    }
}

/// Both tails of a p-value as table cells: p (upper tail), and 1 − p, or for a discrete
/// statistic the lower tail P(K ≤ k), marked as such.
pub fn tails(p: &PValue) -> (String, String) {
    let lower = tail(p.log10_one_minus_p());
    let lower = if p.is_discrete() {
        format!("{lower} (P(K≤k))")
    } else {
        lower
    };
    (tail(p.log10_p()), lower)
}

/// The CSS class of a verdict (its colour).
pub fn verdict_class(v: &Verdict) -> &'static str {
    match v {
        Verdict::Pass => "pass",
        Verdict::Suspect => "suspect",
        Verdict::Fail | Verdict::Error { .. } => "fail",
        Verdict::NotRun { .. } => "notrun",
        Verdict::Skipped { .. } | Verdict::Info => "skipped",
    }
}

/// A verdict as a coloured table cell.
pub fn verdict_cell(v: &Verdict) -> String {
    format!(
        "<td class=\"v {}\">{}</td>",
        verdict_class(v),
        escape(v.label())
    )
}

const STYLE: &str = "body{font-family:system-ui,sans-serif;margin:1.5em;color:#222;max-width:1400px}\
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em}\
table{border-collapse:collapse;font-size:.9em}th,td{border:1px solid #ccc;padding:.25em .5em;\
text-align:left;vertical-align:top}th{background:#f2f2f2}td.num{text-align:right;\
font-variant-numeric:tabular-nums}td.v{font-weight:bold}.pass{background:#d9f2e0;color:#0a5c2b}\
.suspect{background:#fdf0cf;color:#7a5200}.fail{background:#f9d6d5;color:#8a1010}\
.skipped{background:#eee;color:#555}.notrun{background:#e4e0f5;color:#3d2a80}\
pre{background:#f6f6f6;padding:.6em;overflow-x:auto;white-space:pre-wrap}\
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ddd}\
figcaption{font-size:.9em;color:#555}.meta{color:#555;font-size:.9em}";

/// An HTML page under construction: sections of escaped text, tables, figures.
#[derive(Debug, Clone)]
pub struct Page {
    title: String,
    body: String,
}

impl Page {
    /// A page titled `title`, with the envelope's tool, kind and creation time under the title.
    pub fn new(title: &str, envelope: &Envelope) -> Self {
        let mut body = String::new();
        let _ = writeln!(
            body,
            "<h1>{}</h1>\n<p class=\"meta\">{} {} · <code>{}</code> · {}</p>",
            escape(title),
            escape(&envelope.tool.name),
            escape(&envelope.tool.version),
            escape(envelope.kind),
            escape(&envelope.created)
        );
        Page {
            title: title.to_string(),
            body,
        }
    }

    /// A section heading.
    pub fn heading(&mut self, text: &str) -> &mut Self {
        let _ = writeln!(self.body, "<h2>{}</h2>", escape(text));
        self
    }

    /// A paragraph of text.
    pub fn paragraph(&mut self, text: &str) -> &mut Self {
        let _ = writeln!(self.body, "<p>{}</p>", escape(text));
        self
    }

    /// A verdict in words, coloured: `label: text`.
    pub fn verdict(&mut self, v: &Verdict, text: &str) -> &mut Self {
        let _ = writeln!(
            self.body,
            "<p><span class=\"v {}\" style=\"padding:.2em .6em\">{}</span> {}</p>",
            verdict_class(v),
            escape(v.label()),
            escape(text)
        );
        self
    }

    /// Preformatted text (a command, a console table).
    pub fn pre(&mut self, text: &str) -> &mut Self {
        let _ = writeln!(self.body, "<pre>{}</pre>", escape(text));
        self
    }

    /// A table: `header` cells as text; each row's cells already HTML (see [`cell`],
    /// [`num`], [`verdict_cell`]).
    pub fn table(&mut self, header: &[&str], rows: &[Vec<String>]) -> &mut Self {
        self.body.push_str("<table>\n<tr>");
        for h in header {
            let _ = write!(self.body, "<th>{}</th>", escape(h));
        }
        self.body.push_str("</tr>\n");
        for r in rows {
            self.body.push_str("<tr>");
            for c in r {
                self.body.push_str(c);
            }
            self.body.push_str("</tr>\n");
        }
        self.body.push_str("</table>\n");
        self
    }

    /// An SVG figure, embedded as a data URI (base64), with a caption.
    pub fn figure(&mut self, caption: &str, svg: &str) -> &mut Self {
        let data = base64::engine::general_purpose::STANDARD.encode(svg.as_bytes());
        let _ = writeln!(
            self.body,
            "<figure><img alt=\"{0}\" src=\"data:image/svg+xml;base64,{data}\">\
             <figcaption>{0}</figcaption></figure>",
            escape(caption)
        );
        self
    }

    /// The command that reproduces the document, under its own heading.
    pub fn rerun(&mut self, command: &str) -> &mut Self {
        self.heading("Rerun").pre(command)
    }

    /// The finished page.
    pub fn render(&self) -> String {
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
             <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n{}</body>\n</html>\n",
            escape(&self.title),
            self.body
        )
    }
}

/// A text table cell.
pub fn cell(text: &str) -> String {
    format!("<td>{}</td>", escape(text))
}

/// A right-aligned numeric table cell.
pub fn num(text: &str) -> String {
    format!("<td class=\"num\">{}</td>", escape(text))
}

/// A check's parameters as `key=value` words.
fn params(c: &CheckReport) -> String {
    c.params
        .iter()
        .map(|(k, v)| format!("{k}={}", v.to_string().trim_matches('"')))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Why a check did not pass, or its notes.
fn reason(c: &CheckReport) -> String {
    match &c.outcome.verdict {
        Verdict::Skipped { reason } | Verdict::NotRun { reason } => reason.clone(),
        Verdict::Error { message } => message.clone(),
        _ => c.outcome.notes.join("; "),
    }
}

/// The page of a run: summary, every check, the p-value figure, the scene's plan and the
/// skipped checks with their reasons, and the command to rerun it.
pub fn run(report: &Report, envelope: &Envelope) -> String {
    let s = &report.summary;
    let title = match &report.profile {
        Some(p) => format!("rngharness run: {p}"),
        None => "rngharness run".to_string(),
    };
    let mut page = Page::new(&title, envelope);
    let overall = if s.exit_code == 0 {
        Verdict::Pass
    } else {
        Verdict::Fail
    };
    page.heading("Summary").verdict(
        &overall,
        &format!(
            "exit status {}: {} checks, {} pass, {} suspect, {} fail, {} skipped, {} not run, \
             {} info, {} error{}",
            s.exit_code,
            s.checks,
            s.pass,
            s.suspect,
            s.fail,
            s.skipped,
            s.not_run,
            s.info,
            s.error,
            if report.partial {
                " (partial report: the run had not finished)"
            } else {
                ""
            }
        ),
    );
    let mut facts = vec![format!(
        "bands: suspect outside [{:e}, 1 − {:e}], fail outside [{:e}, 1 − {:e}]",
        report.bands.suspect, report.bands.suspect, report.bands.fail, report.bands.fail
    )];
    if let Some(seed) = report.run_seed {
        facts.push(format!("run seed {seed}"));
    }
    if report.fail_on_suspect {
        facts.push("suspect results fail the run".into());
    }
    if let Some(f) = &report.family {
        facts.push(format!(
            "family-wise gate: {:?} at α = {} over {} p-values",
            f.correction, f.alpha, f.family_size
        ));
    }
    page.paragraph(&facts.join("; "));
    let rows: Vec<Vec<String>> = report
        .generators
        .iter()
        .map(|g| {
            let fails = g
                .checks
                .iter()
                .filter(|c| c.outcome.verdict == Verdict::Fail)
                .count();
            vec![
                cell(&g.spec),
                num(&g.seed.map(|s| s.to_string()).unwrap_or_else(|| "-".into())),
                num(&g.bits.to_string()),
                num(&g.checks.len().to_string()),
                num(&fails.to_string()),
                cell(g.expected.as_deref().unwrap_or("-")),
                cell(match g.as_expected {
                    Some(true) => "yes",
                    Some(false) => "NO",
                    None => "-",
                }),
            ]
        })
        .collect();
    page.heading("Generators").table(
        &[
            "generator",
            "seed",
            "bits",
            "checks",
            "failed",
            "expected",
            "as expected",
        ],
        &rows,
    );
    let rows: Vec<Vec<String>> = report
        .generators
        .iter()
        .flat_map(|g| g.checks.iter().map(move |c| (g, c)))
        .map(|(g, c)| {
            let (p, q) = match &c.outcome.p_value {
                Some(p) => tails(p),
                None => ("-".into(), "-".into()),
            };
            let stat = match &c.outcome.statistic {
                Some(st) if st.value.fract() == 0.0 && st.value.abs() < 9e15 => {
                    format!("{} = {}", st.name, st.value)
                }
                Some(st) => format!("{} = {:.6}", st.name, st.value),
                None => "-".into(),
            };
            vec![
                cell(&g.spec),
                cell(&c.id),
                verdict_cell(&c.outcome.verdict),
                num(&p),
                num(&q),
                cell(&stat),
                cell(&params(c)),
                num(&c.outcome.samples.to_string()),
                num(&format!("{:.3}", c.seconds)),
                cell(&reason(c)),
            ]
        })
        .collect();
    page.heading("Checks").table(
        &[
            "generator",
            "check",
            "verdict",
            "p (upper tail)",
            "1 − p (lower tail)",
            "statistic",
            "parameters",
            "samples",
            "seconds",
            "notes",
        ],
        &rows,
    );
    if let Some(svg) = super::svg::pvalues(report) {
        page.heading("p-values")
            .figure("p-values of every check (two-sided log scale)", &svg);
    }
    if let Some(plan) = &report.plan {
        plan_section(&mut page, plan);
    }
    let skipped: Vec<Vec<String>> = report
        .generators
        .iter()
        .flat_map(|g| g.checks.iter().map(move |c| (g, c)))
        .filter(|(_, c)| matches!(c.outcome.verdict, Verdict::Skipped { .. }))
        .map(|(g, c)| vec![cell(&g.spec), cell(&c.id), cell(&reason(c))])
        .collect();
    if !skipped.is_empty() {
        page.heading("Skipped checks")
            .table(&["generator", "check", "reason"], &skipped);
    }
    page.rerun(&rerun(&envelope.command, report.run_seed));
    page.render()
}

/// A scene's plan (the JSON of `scene::Plan`): requirements, planned and skipped checks.
fn plan_section(page: &mut Page, plan: &serde_json::Value) {
    let text = |v: &serde_json::Value, k: &str| match v.get(k) {
        Some(serde_json::Value::String(s)) => s.clone(),
        Some(serde_json::Value::Null) | None => "-".into(),
        Some(other) => other.to_string(),
    };
    let list = |k: &str| plan.get(k).and_then(|v| v.as_array()).cloned();
    page.heading("Plan");
    if let Some(scene) = plan.get("scene") {
        page.paragraph(&format!(
            "scene {}: {}; {} draws, {} dimensions per path",
            text(scene, "name"),
            text(scene, "description"),
            text(plan, "draws"),
            text(plan, "dims_per_path")
        ));
    }
    if let Some(reqs) = list("requirements") {
        let rows: Vec<Vec<String>> = reqs
            .iter()
            .map(|r| {
                vec![
                    cell(&text(r, "name")),
                    cell(&text(r, "holds")),
                    cell(&text(r, "detail")),
                ]
            })
            .collect();
        page.table(&["requirement", "holds", "detail"], &rows);
    }
    if let Some(checks) = list("checks") {
        let rows: Vec<Vec<String>> = checks
            .iter()
            .map(|c| vec![cell(&text(c, "check")), cell(&text(c, "why"))])
            .collect();
        page.paragraph("Planned checks:")
            .table(&["check", "why"], &rows);
    }
    if let Some(skipped) = list("skipped") {
        let rows: Vec<Vec<String>> = skipped
            .iter()
            .map(|c| vec![cell(&text(c, "check")), cell(&text(c, "reason"))])
            .collect();
        page.paragraph("Skipped by the plan:")
            .table(&["check", "reason"], &rows);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_and_quotes() {
        assert_eq!(
            escape("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
        assert_eq!(shell_word("minstd"), "minstd");
        assert_eq!(shell_word("lcg:m=2^31-1,a=16807"), "lcg:m=2^31-1,a=16807");
        assert_eq!(shell_word("cmd:cat x | y"), "'cmd:cat x | y'");
        assert_eq!(shell_word("it's"), r"'it'\''s'");
        assert_eq!(shell_word(""), "''");
    }

    #[test]
    fn rerun_fixes_a_random_seed() {
        let cmd: Vec<String> = ["rngharness", "run", "--seed", "random", "pcg32"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(rerun(&cmd, Some(42)), "rngharness run --seed 42 pcg32");
        assert_eq!(rerun(&cmd, None), "rngharness run --seed random pcg32");
    }

    #[test]
    fn tails_keep_their_range() {
        assert_eq!(tail(-11571768.04), "1e-11571768.0");
        assert_eq!(tail(0.5f64.log10()), "0.5000");
        assert_eq!(tail(f64::NEG_INFINITY), "0");
        let p = PValue::from_ln_tails(-1e6, -(1e-6f64));
        assert_eq!(
            tails(&p).0,
            format!("1e{:.1}", -1e6 / std::f64::consts::LN_10)
        );
    }
}
