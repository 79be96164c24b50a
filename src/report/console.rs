//! The console summary: a table for humans, written to stderr so stdout stays clean.

use super::model::Report;
use crate::outcome::Verdict;
use std::fmt::Write;

fn fmt_p(c: &crate::report::CheckReport) -> String {
    match &c.outcome.p_value {
        None => "-".into(),
        Some(p) => {
            let (lp, lq) = (p.log10_p(), p.log10_one_minus_p());
            if lp < -4.0 {
                format!("1e{lp:.1}")
            } else if lq < -4.0 && p.is_discrete() {
                // The lower tail P(K ≤ k) of a count, not 1 − p.
                format!("lo 1e{lq:.1}")
            } else if lq < -4.0 {
                format!("1-1e{lq:.1}")
            } else {
                format!("{:.4}", p.p())
            }
        }
    }
}

fn fmt_stat(c: &crate::report::CheckReport) -> String {
    match &c.outcome.statistic {
        None => "-".into(),
        Some(s) if s.value.abs() >= 1e6 && s.value.fract() == 0.0 && s.value < 1.8e19 => {
            format!("{}={}", s.name, s.value as u64)
        }
        Some(s) => format!("{}={:.6}", s.name, s.value),
    }
}

/// The summary table, one row per check, with the reasons for anything not passed.
pub fn render(report: &Report) -> String {
    let mut rows: Vec<[String; 6]> = Vec::new();
    let mut notes = String::new();
    for g in &report.generators {
        for c in &g.checks {
            rows.push([
                g.spec.clone(),
                c.id.clone(),
                fmt_stat(c),
                fmt_p(c),
                c.outcome.verdict.label().to_string(),
                format!("{:.2}s", c.seconds),
            ]);
            let why = match &c.outcome.verdict {
                Verdict::Skipped { reason } | Verdict::NotRun { reason } => Some(reason.clone()),
                Verdict::Error { message } => Some(message.clone()),
                Verdict::Fail | Verdict::Suspect => Some(c.outcome.notes.join("; ")),
                _ => None,
            };
            if let Some(w) = why.filter(|w| !w.is_empty()) {
                let _ = writeln!(notes, "  {} / {}: {}", g.spec, c.id, w);
            }
        }
    }
    let header = [
        "generator",
        "check",
        "statistic",
        "p-value",
        "verdict",
        "time",
    ];
    let mut width = header.map(|h| h.len());
    for r in &rows {
        for (w, cell) in width.iter_mut().zip(r) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let mut out = String::new();
    let line = |out: &mut String, cells: &[String]| {
        for (i, (cell, w)) in cells.iter().zip(width).enumerate() {
            let pad = w - cell.chars().count();
            if i > 0 {
                out.push_str("  ");
            }
            out.push_str(cell);
            out.push_str(&" ".repeat(pad));
        }
        let trimmed = out.trim_end().len();
        out.truncate(trimmed);
        out.push('\n');
    };
    line(&mut out, &header.map(String::from));
    for r in &rows {
        line(&mut out, r);
    }
    if !notes.is_empty() {
        out.push_str("notes:\n");
        out.push_str(&notes);
    }
    for g in &report.generators {
        if let (Some(e), Some(ok)) = (&g.expected, g.as_expected) {
            let _ = writeln!(
                out,
                "self-test: {} expected to {e}: {}",
                g.spec,
                if ok { "as expected" } else { "NOT as expected" }
            );
        }
    }
    let s = &report.summary;
    let _ = writeln!(
        out,
        "{} checks: {} pass, {} suspect, {} fail, {} skipped, {} not run, {} info, {} error → exit {}",
        s.checks, s.pass, s.suspect, s.fail, s.skipped, s.not_run, s.info, s.error, s.exit_code
    );
    out
}
