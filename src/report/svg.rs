//! The run's p-values as an SVG (pure: report → text), on a two-sided log scale.
//!
//! Each p-valued check is one row, its point at log10 p when p < ½ (to the left) and
//! −log10(1 − p) when p ≥ ½ (to the right), so both tails are visible with their full range;
//! the suspect and fail bands are drawn as lines at ±log10 of their thresholds, and points
//! beyond ±16 are pinned to the edge as triangles with their true value written beside them.
//! Colour is the verdict; a legend above the chart names the colours, the band lines and the
//! clipped marker.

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

/// The legend strip above the chart: the verdict colours, the two band lines and the marker
/// of a clipped value.
fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    report: &Report,
    [pass, suspect, fail]: [RGBColor; 3],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let font = ("sans-serif", 12).into_font();
    let y = 15;
    let mut x = 12;
    for (c, label) in [(pass, "pass"), (suspect, "suspect"), (fail, "fail")] {
        area.draw(&Circle::new((x + 5, y), 5, c.filled()))?;
        area.draw(&Text::new(label, (x + 14, y - 7), font.clone()))?;
        x += 80;
    }
    let b = report.bands;
    for (c, label) in [
        (
            suspect,
            format!("suspect band: p or 1 − p < {:e}", b.suspect),
        ),
        (fail, format!("fail band: < {:e}", b.fail)),
    ] {
        area.draw(&PathElement::new(
            [(x, y - 7), (x, y + 7)],
            c.stroke_width(1),
        ))?;
        area.draw(&Text::new(label.clone(), (x + 6, y - 7), font.clone()))?;
        x += 7 * label.chars().count() as i32 + 24;
    }
    area.draw(&TriangleMarker::new((x + 5, y), 6, BLACK.filled()))?;
    area.draw(&Text::new(
        format!("beyond ±{LIMIT}: clipped, value written"),
        (x + 14, y - 7),
        font,
    ))?;
    Ok(())
}

/// Render the p-value plot; `None` when no check has a p-value.
pub fn pvalues(report: &Report) -> Option<String> {
    // (label, height clamped to the plot, the true height, verdict).
    let mut points: Vec<(String, f64, f64, Verdict)> = Vec::new();
    for g in &report.generators {
        for c in &g.checks {
            if let Some(p) = &c.outcome.p_value {
                let raw = two_sided_height(p);
                let h = raw.clamp(-LIMIT, LIMIT);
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
                points.push((
                    label.trim_end().to_string(),
                    h,
                    raw,
                    c.outcome.verdict.clone(),
                ));
            }
        }
    }
    if points.is_empty() {
        return None;
    }
    let mut svg = String::new();
    // One row per check (labels stay horizontal and readable), log p across.
    let height = (150 + 18 * points.len() as u32).clamp(330, 6000);
    let (pass, suspect, fail) = (
        RGBColor(0, 140, 60),
        RGBColor(230, 160, 0),
        RGBColor(200, 0, 0),
    );
    let colour = |v: &Verdict| match v {
        Verdict::Pass => pass,
        Verdict::Suspect => suspect,
        _ => fail,
    };
    {
        let root = SVGBackend::with_string(&mut svg, (900, height)).into_drawing_area();
        root.fill(&WHITE).ok()?;
        let (key, body) = root.split_vertically(30);
        legend(&key, report, [pass, suspect, fail]).ok()?;
        let n = points.len() as f64;
        let mut chart = ChartBuilder::on(&body)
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
        for (level, color) in [(bands.suspect.log10(), suspect), (bands.fail.log10(), fail)] {
            for x in [level, -level] {
                chart
                    .draw_series(LineSeries::new(
                        [(x, -0.5), (x, n - 0.5)],
                        color.stroke_width(1),
                    ))
                    .ok()?;
            }
        }
        let inside = points.iter().enumerate().filter(|(_, p)| p.1 == p.2);
        chart
            .draw_series(
                inside.map(|(i, (_, h, _, v))| Circle::new((*h, i as f64), 5, colour(v).filled())),
            )
            .ok()?;
        // Clipped values: a triangle at the edge, the true log10 written inside the plot.
        for (i, (_, h, raw, v)) in points.iter().enumerate().filter(|(_, p)| p.1 != p.2) {
            let y = i as f64;
            chart
                .draw_series(std::iter::once(TriangleMarker::new(
                    (*h, y),
                    6,
                    colour(v).filled(),
                )))
                .ok()?;
            let text = if *raw < 0.0 {
                format!("p = 1e{raw:.0}")
            } else {
                format!("1 − p = 1e{:.0}", -raw)
            };
            let x = if *raw < 0.0 {
                -LIMIT + 0.6
            } else {
                LIMIT - 5.5
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    text,
                    (x, y - 0.3),
                    ("sans-serif", 11).into_font().color(&colour(v)),
                )))
                .ok()?;
        }
        root.present().ok()?;
    }
    Some(svg)
}
