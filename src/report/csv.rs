//! The per-check table as CSV (pure: report → text).

use super::model::Report;
use crate::outcome::Verdict;

/// One row per check: generator, check, statistic, p-value (log10 p, and log10(1 − p) for a
/// continuous statistic or log10 P(K ≤ k) for a discrete one, each in its column), verdict
/// and its reason, words consumed, seconds, seed.
pub fn render(report: &Report) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let _ = w.write_record([
        "generator",
        "check",
        "statistic_name",
        "statistic",
        "p",
        "log10_p",
        "log10_one_minus_p",
        "log10_p_lower",
        "verdict",
        "reason",
        "samples",
        "seconds",
        "seed",
    ]);
    for g in &report.generators {
        for c in &g.checks {
            let (sn, sv) = match &c.outcome.statistic {
                Some(s) => (s.name.clone(), s.value.to_string()),
                None => (String::new(), String::new()),
            };
            // A discrete statistic's second tail is P(K ≤ k), not 1 − p: its own column.
            let (p, lp, lq, ll) = match &c.outcome.p_value {
                Some(p) => {
                    let other = p.log10_one_minus_p().to_string();
                    let (lq, ll) = if p.is_discrete() {
                        (String::new(), other)
                    } else {
                        (other, String::new())
                    };
                    (p.p().to_string(), p.log10_p().to_string(), lq, ll)
                }
                None => Default::default(),
            };
            let reason = match &c.outcome.verdict {
                Verdict::Skipped { reason } | Verdict::NotRun { reason } => reason.clone(),
                Verdict::Error { message } => message.clone(),
                _ => c.outcome.notes.join("; "),
            };
            let _ = w.write_record([
                g.spec.as_str(),
                &c.id,
                &sn,
                &sv,
                &p,
                &lp,
                &lq,
                &ll,
                c.outcome.verdict.label(),
                &reason,
                &c.outcome.samples.to_string(),
                &format!("{:.6}", c.seconds),
                &c.seed.map(|s| s.to_string()).unwrap_or_default(),
            ]);
        }
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}
