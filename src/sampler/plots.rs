//! SVG figures of the sampler tests (pure: results → text; no statistics computed here
//! beyond evaluating the claimed CDF and H(x) for the curves).
//!
//! * [`ks_svg`]: per marginal, three panels — the empirical CDF F_n against the claimed F
//!   with D_n marked where it is attained; the scaled difference √n·(F_n − F) with the band
//!   ±√n·D_n; and Kolmogorov's H(x) with √n·D_n placed on it.
//! * [`chi2_svg`]: heat maps on the chart of the domain — observed counts, expected counts
//!   and the standardized residual (O − E)/√E ([`Chi2Result::residuals`]), with the cell
//!   of the largest |residual| outlined and named in the caption (where a failing test's
//!   defect is); cells are drawn by rank along the chart's first axis (its edges are at
//!   equal pdf mass).

use super::chi2::Chi2Result;
use super::core::Sampler;
use super::ks::KsResult;
use crate::stats::kolmogorov;
use plotters::prelude::*;

fn err<E: std::fmt::Debug>(e: E) -> crate::Error {
    crate::Error::Other(format!("plot: {e:?}"))
}

const BLUE: RGBColor = RGBColor(31, 119, 180);
const RED: RGBColor = RGBColor(214, 39, 40);
const GREY: RGBColor = RGBColor(120, 120, 120);

/// The KS figure of a sampler's marginals.
pub fn ks_svg(ks: &KsResult, sampler: &dyn Sampler) -> crate::Result<String> {
    let rows = ks.marginals.len().max(1);
    let (w, h) = (1260u32, 340 * rows as u32 + 30);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (top, body) = root.split_vertically(30);
        top.draw(&Text::new(
            format!(
                "{} — KS of each marginal through its exact CDF (n = {}, Šidák p = {:.3e})",
                sampler.name(),
                ks.marginals.first().map(|m| m.n).unwrap_or(0),
                ks.p_value.p()
            ),
            (12, 8),
            ("sans-serif", 16).into_font(),
        ))
        .map_err(err)?;
        let areas = body.split_evenly((rows, 3));
        for (i, m) in ks.marginals.iter().enumerate() {
            let q = |u: f64| sampler.marginal_quantile(i, u).unwrap_or(u);
            let x_is_pit = sampler.marginal_quantile(i, 0.5).is_none();
            let xname = if x_is_pit {
                format!("F({})", m.name)
            } else {
                m.name.clone()
            };
            // Theoretical curve and empirical points in the marginal's own variable.
            let curve: Vec<(f64, f64)> = (0..=400)
                .map(|k| k as f64 / 400.0)
                .map(|u| (q(u), u))
                .filter(|(x, _)| x.is_finite())
                .collect();
            let emp: Vec<(f64, f64)> = m
                .plot
                .points
                .iter()
                .map(|&(u, f)| (q(u), f))
                .filter(|(x, _)| x.is_finite())
                .collect();
            let xs = curve.iter().chain(&emp).map(|p| p.0);
            let (mut x0, mut x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
            // An unbounded variable (GGX tan²θ): show up to its 0.95 quantile.
            let x995 = q(0.95);
            if x995.is_finite() && x1 > x995 && q(1.0).is_infinite() {
                x1 = x995;
            }
            if x1.partial_cmp(&x0) != Some(std::cmp::Ordering::Greater) {
                x0 = 0.0;
                x1 = 1.0;
            }
            let (wu, flo, fhi) = m.plot.worst;
            let wx = q(wu);
            let area = &areas[3 * i];
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("{}: D_n = {:.3e} ({})", m.name, m.d, m.cdf),
                    ("sans-serif", 13),
                )
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(40)
                .build_cartesian_2d(x0..x1, 0.0..1.0)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc(xname.clone())
                .y_desc("CDF")
                .x_labels(5)
                .y_labels(5)
                .draw()
                .map_err(err)?;
            chart
                .draw_series(LineSeries::new(curve.iter().copied(), BLUE.stroke_width(2)))
                .map_err(err)?
                .label("claimed F")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 14, y)], BLUE));
            chart
                .draw_series(LineSeries::new(
                    emp.iter().filter(|(x, _)| *x <= x1).copied(),
                    RED.stroke_width(1),
                ))
                .map_err(err)?
                .label("empirical F_n")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 14, y)], RED));
            if wx.is_finite() && wx <= x1 {
                let (a, b) = (flo.min(wu).min(fhi), flo.max(wu).max(fhi));
                chart
                    .draw_series(LineSeries::new([(wx, a), (wx, b)], BLACK.stroke_width(3)))
                    .map_err(err)?
                    .label("D_n")
                    .legend(|(x, y)| PathElement::new([(x, y), (x + 14, y)], BLACK));
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(GREY)
                .draw()
                .map_err(err)?;

            // √n (F_n − F): the curves coincide at large n, the bridge does not.
            let sn = (m.n as f64).sqrt();
            let bridge: Vec<(f64, f64)> = m
                .plot
                .points
                .iter()
                .map(|&(u, f)| (q(u), sn * (f - u)))
                .filter(|(x, _)| x.is_finite() && *x <= x1)
                .collect();
            let ymax = (m.sqrt_n_d * 1.3).max(1.5);
            let mut chart = ChartBuilder::on(&areas[3 * i + 1])
                .caption(
                    format!("√n·(F_n − F), band ±√n·D_n = ±{:.3}", m.sqrt_n_d),
                    ("sans-serif", 13),
                )
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(40)
                .build_cartesian_2d(x0..x1, -ymax..ymax)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc(xname)
                .x_labels(5)
                .y_labels(5)
                .draw()
                .map_err(err)?;
            for s in [m.sqrt_n_d, -m.sqrt_n_d] {
                chart
                    .draw_series(LineSeries::new([(x0, s), (x1, s)], GREY.stroke_width(1)))
                    .map_err(err)?;
            }
            chart
                .draw_series(LineSeries::new(bridge, RED.stroke_width(1)))
                .map_err(err)?;
            if wx.is_finite() && wx <= x1 {
                // Where D_n is attained, on the bridge.
                let y = if fhi - wu >= wu - flo {
                    m.sqrt_n_d
                } else {
                    -m.sqrt_n_d
                };
                chart
                    .draw_series([Circle::new((wx, y), 4, BLACK.filled())])
                    .map_err(err)?;
            }

            // H(x) with √n·D_n on it.
            let xmax = (m.sqrt_n_d * 1.2).max(2.5);
            let hx: Vec<(f64, f64)> = (1..=300)
                .map(|k| xmax * k as f64 / 300.0)
                .map(|x| (x, kolmogorov::cdf(x)))
                .collect();
            let mut chart = ChartBuilder::on(&areas[3 * i + 2])
                .caption(
                    format!(
                        "H(x): √n·D_n = {:.4}, p = {:.3e}",
                        m.sqrt_n_d,
                        m.p_value.p()
                    ),
                    ("sans-serif", 13),
                )
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(40)
                .build_cartesian_2d(0.0..xmax, 0.0..1.0)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("x")
                .y_desc("H(x)")
                .x_labels(5)
                .y_labels(5)
                .draw()
                .map_err(err)?;
            chart
                .draw_series(LineSeries::new(hx, BLUE.stroke_width(2)))
                .map_err(err)?;
            let hv = kolmogorov::cdf(m.sqrt_n_d);
            chart
                .draw_series(LineSeries::new(
                    [(m.sqrt_n_d, 0.0), (m.sqrt_n_d, hv)],
                    RED.stroke_width(1),
                ))
                .map_err(err)?;
            chart
                .draw_series([Circle::new((m.sqrt_n_d, hv), 5, RED.filled())])
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

fn sequential(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    RGBColor(lerp(247.0, 8.0), lerp(251.0, 48.0), lerp(255.0, 107.0))
}

fn diverging(t: f64) -> RGBColor {
    // t in [−1, 1]: blue (too few) – white – red (too many).
    let t = t.clamp(-1.0, 1.0);
    let lerp = |a: f64, b: f64, s: f64| (a + (b - a) * s).round() as u8;
    if t < 0.0 {
        let s = -t;
        RGBColor(
            lerp(255.0, 33.0, s),
            lerp(255.0, 102.0, s),
            lerp(255.0, 172.0, s),
        )
    } else {
        RGBColor(
            lerp(255.0, 178.0, t),
            lerp(255.0, 24.0, t),
            lerp(255.0, 43.0, t),
        )
    }
}

/// Residuals beyond this many standard deviations get the darkest colour.
const RESIDUAL_SCALE: f64 = 4.0;

/// The chi-square heat maps on the chart (a horizontal, b vertical).
pub fn chi2_svg(c: &Chi2Result, title: &str, axes: (&str, &str)) -> crate::Result<String> {
    let (na, nb) = c.cells;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1260, 460)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (top, body) = root.split_vertically(30);
        let stat = c
            .statistic
            .map(|x| format!("X² = {x:.1}, df = {}", c.df))
            .unwrap_or_else(|| format!("{} samples where the pdf is 0", c.zero_pdf_samples));
        top.draw(&Text::new(
            format!(
                "{title} — chi-square on the domain: {stat}, p = {:.3e}, ∫pdf = {:.9}",
                c.p_value.p(),
                c.pdf_integral
            ),
            (12, 8),
            ("sans-serif", 16).into_font(),
        ))
        .map_err(err)?;
        let panels = body.split_evenly((1, 3));
        // One colour scale for observed and expected, from their smallest to largest value
        // (equal-probability cells make them nearly equal: a 0-based scale would be flat).
        let (lo, hi) = c
            .observed
            .iter()
            .map(|&o| o as f64)
            .chain(c.expected.iter().copied())
            .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        let span = (hi - lo).max(1.0);
        let worst = c.worst_residual();
        let worst_text = match worst {
            Some((idx, r)) => format!(
                "; max |r| {:.1} at ({}, {}), outlined",
                r.abs(),
                idx / nb.max(1),
                idx % nb.max(1)
            ),
            None => String::new(),
        };
        let names = [
            "observed".to_string(),
            "expected (pdf integrated)".to_string(),
            format!("(O − E)/√E (±{RESIDUAL_SCALE} saturates){worst_text}"),
        ];
        for (k, panel) in panels.iter().enumerate() {
            let mut chart = ChartBuilder::on(panel)
                .caption(&names[k], ("sans-serif", 13))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(40)
                .build_cartesian_2d(0.0..1.0, 0.0..1.0)
                .map_err(err)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(axes.0)
                .y_desc(axes.1)
                .x_labels(5)
                .y_labels(5)
                .draw()
                .map_err(err)?;
            let mut rects = Vec::with_capacity(na * nb);
            for i in 0..na {
                for j in 0..nb {
                    let idx = i * nb + j;
                    let o = c.observed.get(idx).copied().unwrap_or(0) as f64;
                    let e = c.expected.get(idx).copied().unwrap_or(0.0);
                    let colour = match k {
                        0 => sequential((o - lo) / span),
                        1 => sequential((e - lo) / span),
                        _ if e > 0.0 => diverging((o - e) / e.sqrt() / RESIDUAL_SCALE),
                        _ if o > 0.0 => RGBColor(0, 0, 0),
                        _ => RGBColor(230, 230, 230),
                    };
                    // Cells drawn by rank on the a axis: the a edges sit at equal pdf
                    // mass (listed in the JSON), so a peaked lobe would squeeze them.
                    let (a0, a1) = (i as f64 / na as f64, (i + 1) as f64 / na as f64);
                    let (b0, b1) = (j as f64 / nb as f64, (j + 1) as f64 / nb as f64);
                    rects.push(Rectangle::new([(a0, b0), (a1, b1)], colour.filled()));
                }
            }
            chart.draw_series(rects).map_err(err)?;
            if let (2, Some((idx, _))) = (k, worst) {
                let (i, j) = (idx / nb.max(1), idx % nb.max(1));
                let (a0, a1) = (i as f64 / na as f64, (i + 1) as f64 / na as f64);
                let (b0, b1) = (j as f64 / nb as f64, (j + 1) as f64 / nb as f64);
                chart
                    .draw_series([Rectangle::new([(a0, b0), (a1, b1)], BLACK.stroke_width(2))])
                    .map_err(err)?;
            }
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Axis labels of a domain's chart.
pub fn chart_axes(domain: &super::domain::Domain) -> (&'static str, &'static str) {
    match domain {
        super::domain::Domain::Sphere { .. } => ("z cells, equal pdf mass (z increasing)", "φ/2π"),
        super::domain::Domain::Disk => ("r² cells, equal pdf mass (r increasing)", "φ/2π"),
        super::domain::Domain::Triangle { .. } => ("s² cells, equal pdf mass", "w = γ/(β + γ)"),
        super::domain::Domain::Square => ("x cells, equal pdf mass", "y"),
        super::domain::Domain::Interval => ("x cells, equal pdf mass", "(one cell)"),
    }
}
