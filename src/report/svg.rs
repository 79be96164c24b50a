//! The run's p-values as an SVG (pure: report → text), on a two-sided log scale.
//!
//! Each p-valued check is one row, its point at log10 p when p < ½ (to the left) and
//! −log10(1 − p) when p ≥ ½ (to the right), so both tails are visible with their full range;
//! the suspect and fail bands are drawn as lines at ±log10 of their thresholds, and points
//! beyond ±16 are pinned to the edge. Colour is the verdict.

use super::model::Report;
use crate::outcome::Verdict;
use plotters::prelude::*;

/// Height of a p-value on the two-sided log scale.
pub fn two_sided_height(p: &crate::stats::PValue) -> f64 {
    if p.ln_p() <= p.ln_one_minus_p() {
        p.log10_p()
    } else {
        -p.log10_one_minus_p()
    }
}

const LIMIT: f64 = 16.0;

/// Render the p-value plot; `None` when no check has a p-value.
pub fn pvalues(report: &Report) -> Option<String> {
    let mut points: Vec<(String, f64, Verdict)> = Vec::new();
    for g in &report.generators {
        for c in &g.checks {
            if let Some(p) = &c.outcome.p_value {
                let h = two_sided_height(p).clamp(-LIMIT, LIMIT);
                let params: Vec<String> = c
                    .params
                    .iter()
                    .filter(|(k, _)| k.as_str() != "n")
                    .map(|(k, v)| format!("{k}={}", v.to_string().trim_matches('"')))
                    .collect();
                let mut label = format!("{} {} {}", g.spec, c.id, params.join(" "));
                if label.chars().count() > 48 {
                    label = label.chars().take(47).collect::<String>() + "…";
                }
                points.push((label.trim_end().to_string(), h, c.outcome.verdict.clone()));
            }
        }
    }
    if points.is_empty() {
        return None;
    }
    let mut svg = String::new();
    // One row per check (labels stay horizontal and readable), log p across.
    let height = (120 + 18 * points.len() as u32).clamp(300, 6000);
    {
        let root = SVGBackend::with_string(&mut svg, (900, height)).into_drawing_area();
        root.fill(&WHITE).ok()?;
        let n = points.len() as f64;
        let mut chart = ChartBuilder::on(&root)
            .caption("p-values (two-sided log scale)", ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(300)
            .build_cartesian_2d(-LIMIT..LIMIT, (n - 0.5)..-0.5)
            .ok()?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(points.len() + 1)
            .y_label_formatter(&|y| {
                // Label only the integer positions, one per check.
                if (y - y.round()).abs() > 1e-6 || *y < 0.0 {
                    return String::new();
                }
                points
                    .get(y.round() as usize)
                    .map(|p| p.0.clone())
                    .unwrap_or_default()
            })
            .x_desc("log10 p   (← small p     |     p near 1: −log10(1 − p) →)")
            .draw()
            .ok()?;
        let bands = report.bands;
        for (level, color) in [
            (bands.suspect.log10(), RGBColor(230, 160, 0)),
            (bands.fail.log10(), RGBColor(200, 0, 0)),
        ] {
            for x in [level, -level] {
                chart
                    .draw_series(LineSeries::new(
                        [(x, -0.5), (x, n - 0.5)],
                        color.stroke_width(1),
                    ))
                    .ok()?;
            }
        }
        chart
            .draw_series(points.iter().enumerate().map(|(i, (_, h, v))| {
                let color = match v {
                    Verdict::Pass => RGBColor(0, 140, 60),
                    Verdict::Suspect => RGBColor(230, 160, 0),
                    _ => RGBColor(200, 0, 0),
                };
                Circle::new((*h, i as f64), 5, color.filled())
            }))
            .ok()?;
        root.present().ok()?;
    }
    Some(svg)
}
