//! Two run reports compared check by check (pure: reports → [`Comparison`]), for regression
//! gating when a generator's code changes: which verdicts changed, and how far each p-value
//! moved, in decades of its smaller tail min(p, 1 − p) — the tail the verdict is judged on —
//! so a move from p = 0.3 to p = 1e-7 reads as −6.5 decades, and one from 1 − 1e-3 to
//! 1 − 1e-12 as −9 (both towards a failure).
//!
//! A check is matched by (generator spec, check id, parameters) and, when a report holds the
//! same check twice, by its occurrence; checks present in only one report are `added` or
//! `removed`. A *regression* is a check that passed before and fails now; the exit rule
//! (`run::policy::compare_exit`) is 1 when there is one.

use super::model::{CheckReport, Report};
use crate::outcome::Verdict;
use serde::Serialize;
use std::collections::BTreeMap;

/// What happened to one check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Change {
    /// Passed before, fails now.
    Regression,
    /// Failed (or was suspect) before, passes now.
    Improvement,
    /// Another change of verdict (e.g. pass → suspect, or to or from skipped).
    Verdict,
    /// The same verdict.
    Same,
    /// Only in the new report.
    Added,
    /// Only in the old report.
    Removed,
}

/// One check in both reports.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct CheckChange {
    /// The generator's canonical spec.
    pub generator: String,
    /// The check's id.
    pub check: String,
    /// Its parameters as `key=value` words.
    pub params: String,
    /// What happened.
    pub change: Change,
    /// The old verdict's label (`None`: not in the old report).
    pub old_verdict: Option<String>,
    /// The new verdict's label (`None`: not in the new report).
    pub new_verdict: Option<String>,
    /// log10 of the old smaller tail min(p, 1 − p), if the check had a p-value.
    pub old_log10_tail: Option<f64>,
    /// log10 of the new smaller tail.
    pub new_log10_tail: Option<f64>,
    /// new − old log10 tail: negative when the p-value moved towards a tail.
    pub decades: Option<f64>,
}

/// Counts of the changes.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, schemars::JsonSchema)]
pub struct ChangeCounts {
    /// Passed, now fail.
    pub regressions: usize,
    /// Failed or suspect, now pass.
    pub improvements: usize,
    /// Other changes of verdict.
    pub verdict_changes: usize,
    /// Unchanged verdicts.
    pub same: usize,
    /// New checks.
    pub added: usize,
    /// Checks no longer run.
    pub removed: usize,
}

/// The comparison of two run reports.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Comparison {
    /// The old report (as named on the command line).
    pub old: String,
    /// The new report.
    pub new: String,
    /// Every check of either report: the old report's order, then the added ones.
    pub checks: Vec<CheckChange>,
    /// How many of each change.
    pub counts: ChangeCounts,
    /// 1 when a check regressed, else 0 (`run::policy::compare_exit`).
    pub exit_code: u8,
}

/// log10 of the smaller tail of a check's p-value.
fn log10_tail(c: &CheckReport) -> Option<f64> {
    c.outcome
        .p_value
        .as_ref()
        .map(|p| p.ln_min_tail() / std::f64::consts::LN_10)
        .filter(|x| x.is_finite())
}

fn params(c: &CheckReport) -> String {
    c.params
        .iter()
        .map(|(k, v)| format!("{k}={}", v.to_string().trim_matches('"')))
        .collect::<Vec<_>>()
        .join(" ")
}

/// What matches a check across two reports: (spec, id, params, occurrence).
type Key = (String, String, String, usize);

/// Every check of a report under its [`Key`], in report order.
fn keyed(r: &Report) -> Vec<(Key, &CheckReport)> {
    let mut seen: BTreeMap<(String, String, String), usize> = BTreeMap::new();
    r.generators
        .iter()
        .flat_map(|g| g.checks.iter().map(move |c| (g.spec.clone(), c)))
        .map(|(spec, c)| {
            let base = (spec, c.id.clone(), params(c));
            let n = seen.entry(base.clone()).or_insert(0);
            *n += 1;
            ((base.0, base.1, base.2, *n), c)
        })
        .collect()
}

fn classify(old: Option<&Verdict>, new: Option<&Verdict>) -> Change {
    match (old, new) {
        (None, _) => Change::Added,
        (_, None) => Change::Removed,
        (Some(a), Some(b)) if a == b => Change::Same,
        (Some(Verdict::Pass), Some(Verdict::Fail)) => Change::Regression,
        (Some(Verdict::Fail | Verdict::Suspect), Some(Verdict::Pass)) => Change::Improvement,
        (Some(a), Some(b)) if a.label() == b.label() => Change::Same,
        _ => Change::Verdict,
    }
}

/// Compare `old` with `new` (named `old_name`, `new_name` in the result).
pub fn compare(old: &Report, new: &Report, old_name: &str, new_name: &str) -> Comparison {
    let olds = keyed(old);
    let news = keyed(new);
    let new_by_key: BTreeMap<_, _> = news.iter().map(|(k, c)| (k.clone(), *c)).collect();
    let old_keys: std::collections::BTreeSet<_> = olds.iter().map(|(k, _)| k.clone()).collect();
    let mut checks = Vec::new();
    let mut push = |key: &Key, a: Option<&CheckReport>, b: Option<&CheckReport>| {
        let (ta, tb) = (a.and_then(log10_tail), b.and_then(log10_tail));
        checks.push(CheckChange {
            generator: key.0.clone(),
            check: key.1.clone(),
            params: key.2.clone(),
            change: classify(a.map(|c| &c.outcome.verdict), b.map(|c| &c.outcome.verdict)),
            old_verdict: a.map(|c| c.outcome.verdict.label().to_string()),
            new_verdict: b.map(|c| c.outcome.verdict.label().to_string()),
            old_log10_tail: ta,
            new_log10_tail: tb,
            decades: ta.zip(tb).map(|(x, y)| y - x),
        });
    };
    for (k, a) in &olds {
        push(k, Some(a), new_by_key.get(k).copied());
    }
    for (k, b) in &news {
        if !old_keys.contains(k) {
            push(k, None, Some(b));
        }
    }
    let mut counts = ChangeCounts::default();
    for c in &checks {
        *match c.change {
            Change::Regression => &mut counts.regressions,
            Change::Improvement => &mut counts.improvements,
            Change::Verdict => &mut counts.verdict_changes,
            Change::Same => &mut counts.same,
            Change::Added => &mut counts.added,
            Change::Removed => &mut counts.removed,
        } += 1;
    }
    Comparison {
        old: old_name.to_string(),
        new: new_name.to_string(),
        exit_code: u8::from(counts.regressions > 0),
        checks,
        counts,
    }
}

/// The comparison as a text table: changed checks first, then a count of the unchanged.
pub fn text(c: &Comparison) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "compare {} -> {}", c.old, c.new);
    let dec = |x: Option<f64>| x.map(|d| format!("{d:+.1}")).unwrap_or_else(|| "-".into());
    let tail = |x: Option<f64>| x.map(|d| format!("1e{d:.1}")).unwrap_or_else(|| "-".into());
    let _ = writeln!(
        s,
        "{:<12} {:<14} {:<22} {:<24} {:>9} {:>9} {:>12} {:>12} {:>8}",
        "change", "generator", "check", "params", "old", "new", "old tail", "new tail", "decades"
    );
    for ch in &c.checks {
        let label = match ch.change {
            Change::Regression => "REGRESSION",
            Change::Improvement => "improvement",
            Change::Verdict => "verdict",
            Change::Same => "same",
            Change::Added => "added",
            Change::Removed => "removed",
        };
        let moved = ch.decades.is_some_and(|d| d.abs() >= 1.0);
        if ch.change == Change::Same && !moved {
            continue;
        }
        let _ = writeln!(
            s,
            "{:<12} {:<14} {:<22} {:<24} {:>9} {:>9} {:>12} {:>12} {:>8}",
            label,
            ch.generator,
            ch.check,
            ch.params,
            ch.old_verdict.as_deref().unwrap_or("-"),
            ch.new_verdict.as_deref().unwrap_or("-"),
            tail(ch.old_log10_tail),
            tail(ch.new_log10_tail),
            dec(ch.decades)
        );
    }
    let n = &c.counts;
    let _ = writeln!(
        s,
        "{} regressions, {} improvements, {} other verdict changes, {} unchanged \
         (shown above when the p-value moved by a decade or more), {} added, {} removed",
        n.regressions, n.improvements, n.verdict_changes, n.same, n.added, n.removed
    );
    s
}
