//! `rngharness compare OLD.json NEW.json`: two run reports compared check by check
//! ([`rngharness::report::compare`]); the text on stdout (stderr with `--json -`), the JSON
//! and the HTML page where asked; exit 1 on a regression (`run::policy::compare_exit`), 2 when
//! a file cannot be read or is not a run report.

use super::args::CompareArgs;
use super::output::{self, Target};
use rngharness::report::compare::{self, Change, Comparison};
use rngharness::report::{Envelope, Report};
use rngharness::run::policy;
use rngharness::{Error, Result};
use std::path::Path;

/// A run report read from `path`; an error names the file and what is wrong with it.
fn read(path: &Path) -> Result<Report> {
    let name = format!("compare: `{}`", path.display());
    let bytes = std::fs::read(path).map_err(|e| Error::io(name.clone(), e))?;
    let j: serde_json::Value = serde_json::from_slice(&bytes)
        .map_err(|e| Error::invalid(&name, format!("not JSON: {e}")))?;
    match j.get("kind").and_then(|k| k.as_str()) {
        Some("run") => {}
        Some(k) => {
            return Err(Error::invalid(
                &name,
                format!("a `{k}` document, not a run report (kind \"run\")"),
            ));
        }
        None => return Err(Error::invalid(&name, "not a run report: no `kind` field")),
    }
    serde_json::from_value(j).map_err(|e| Error::invalid(&name, format!("not a run report: {e}")))
}

/// The page: counts, then every check with its change coloured.
fn page(c: &Comparison, envelope: &Envelope) -> String {
    use rngharness::report::html::{Page, cell, num, rerun};
    let mut page = Page::new("rngharness compare", envelope);
    let n = &c.counts;
    let verdict = if c.exit_code == 0 {
        rngharness::outcome::Verdict::Pass
    } else {
        rngharness::outcome::Verdict::Fail
    };
    page.heading("Summary").verdict(
        &verdict,
        &format!(
            "{} → {}: {} regressions, {} improvements, {} other verdict changes, {} unchanged, \
             {} added, {} removed",
            c.old,
            c.new,
            n.regressions,
            n.improvements,
            n.verdict_changes,
            n.same,
            n.added,
            n.removed
        ),
    );
    let opt = |x: Option<f64>, f: &dyn Fn(f64) -> String| x.map(f).unwrap_or_else(|| "-".into());
    let rows: Vec<Vec<String>> = c
        .checks
        .iter()
        .map(|ch| {
            let class = match ch.change {
                Change::Regression => "fail",
                Change::Improvement => "pass",
                Change::Verdict => "suspect",
                _ => "skipped",
            };
            vec![
                format!(
                    "<td class=\"v {class}\">{}</td>",
                    serde_json::to_value(ch.change)
                        .ok()
                        .and_then(|v| v.as_str().map(String::from))
                        .unwrap_or_default()
                ),
                cell(&ch.generator),
                cell(&ch.check),
                cell(&ch.params),
                cell(ch.old_verdict.as_deref().unwrap_or("-")),
                cell(ch.new_verdict.as_deref().unwrap_or("-")),
                num(&opt(ch.old_log10_tail, &|d| format!("1e{d:.1}"))),
                num(&opt(ch.new_log10_tail, &|d| format!("1e{d:.1}"))),
                num(&opt(ch.decades, &|d| format!("{d:+.1}"))),
            ]
        })
        .collect();
    page.heading("Checks").table(
        &[
            "change",
            "generator",
            "check",
            "parameters",
            "old",
            "new",
            "old min(p, 1 − p)",
            "new min(p, 1 − p)",
            "decades",
        ],
        &rows,
    );
    page.rerun(&rerun(&envelope.command, None));
    page.render()
}

/// `rngharness compare OLD NEW`.
pub fn command(args: &CompareArgs) -> Result<u8> {
    let (old, new) = (read(&args.old)?, read(&args.new)?);
    let c = compare::compare(
        &old,
        &new,
        &args.old.display().to_string(),
        &args.new.display().to_string(),
    );
    let code = policy::compare_exit(&c);
    let envelope = Envelope::new("compare");
    if let Some(p) = &args.html {
        output::file(p, page(&c, &envelope).as_bytes())?;
    }
    let text = compare::text(&c);
    match args.json.as_deref() {
        Some(j) => {
            let target = Target::resolve(Some(j), Path::new("."), String::new);
            if target == Target::Stdout {
                eprint!("{text}");
            } else {
                output::stdout(&text)?;
            }
            target.write(&envelope.wrap(&c).to_json())?;
        }
        None => output::stdout(&text)?,
    }
    Ok(code)
}
