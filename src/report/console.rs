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

/// The statistic as `name=value`. A count, a period or a linear complexity is an exact
/// integer: it is printed from the check's figure of the same name when there is one (exact
/// up to 2^64 and beyond: periods are u128 figures, while the statistic is an f64 that
/// rounds 2^64 − 59 up to 2^64), else from the f64 when that is exact (an integer below
/// 2^53). Other values keep six decimals; an integral f64 beyond 2^53 with no exact figure
/// is printed in scientific notation, which does not claim digits it does not have.
fn fmt_stat(c: &crate::report::CheckReport) -> String {
    let Some(s) = &c.outcome.statistic else {
        return "-".into();
    };
    let exact = c.outcome.figures.get(&s.name).and_then(|v| match v {
        serde_json::Value::Number(n) => {
            let text = n.to_string();
            let integer = text.bytes().all(|b| b.is_ascii_digit() || b == b'-');
            // The figure is the statistic itself, not another value under the same name.
            let same = n.as_f64().is_some_and(|f| f == s.value);
            (integer && same).then_some(text)
        }
        _ => None,
    });
    match exact {
        Some(text) => format!("{}={text}", s.name),
        None if s.value.fract() == 0.0 && s.value.abs() <= (1u64 << 53) as f64 => {
            format!("{}={}", s.name, s.value as i64)
        }
        None if s.value.fract() == 0.0 => format!("{}={:.6e}", s.name, s.value),
        None => format!("{}={:.6}", s.name, s.value),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::outcome::{Outcome, Statistic};
    use crate::report::CheckReport;

    fn stat(name: &str, value: f64, figure: Option<u128>) -> String {
        let mut o = Outcome::new(Verdict::Pass);
        o.statistic = Some(Statistic {
            name: name.into(),
            value,
        });
        if let Some(f) = figure {
            o = o.figure(name, f);
        }
        fmt_stat(&CheckReport {
            id: "check".into(),
            params: Default::default(),
            seed: None,
            seed_kind: "run".into(),
            outcome: o,
            seconds: 0.0,
            replications: Vec::new(),
            adjusted_p: None,
            shard: None,
        })
    }

    #[test]
    fn exact_integers_are_printed_exactly() {
        // Before: `period=18446744073709551616.000000` for m = 2^64 − 59, a = 2^63: the f64
        // rounds the period 2^64 − 60 up to 2^64, beyond the modulus.
        let p = (1u128 << 64) - 60;
        assert_eq!(
            stat("period", p as f64, Some(p)),
            "period=18446744073709551556"
        );
        assert_eq!(stat("collisions", 123.0, None), "collisions=123");
        assert_eq!(stat("Y", 2.07e6, None), "Y=2070000");
        assert_eq!(stat("chi2", 12.5, None), "chi2=12.500000");
        // An integral f64 beyond 2^53 with no exact figure claims no exact digits.
        assert_eq!(stat("period", 2f64.powi(60), None), "period=1.152922e18");
        // A figure of the same name that is not the statistic is not printed for it.
        assert_eq!(stat("period", 12.0, Some(13)), "period=12");
    }
}
