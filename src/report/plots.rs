//! SVG renderings of prepared plot data (pure: data → text). Nothing here computes a
//! statistic: the callers prepare the points, lines and series.

use plotters::element::DashedPathElement;
use plotters::prelude::*;

/// A scatter plot with optional overlaid line segments.
#[derive(Debug, Clone, Default)]
pub struct Scatter {
    /// Title.
    pub title: String,
    /// Axis labels.
    pub x_label: String,
    /// Axis labels.
    pub y_label: String,
    /// Plot ranges.
    pub x_range: (f64, f64),
    /// Plot ranges.
    pub y_range: (f64, f64),
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// Segments drawn over the points (e.g. the lattice lines of an LCG).
    pub lines: Vec<((f64, f64), (f64, f64))>,
    /// A note drawn under the title.
    pub note: String,
}

fn err<E: std::fmt::Debug>(e: E) -> crate::Error {
    crate::Error::Other(format!("plot: {e:?}"))
}

/// Render a scatter plot, 640×640.
pub fn scatter(s: &Scatter) -> crate::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 660)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (top, body) = root.split_vertically(20);
        top.draw(&Text::new(
            s.note.clone(),
            (60, 4),
            ("sans-serif", 12).into_font().color(&RGBColor(90, 90, 90)),
        ))
        .map_err(err)?;
        let mut chart = ChartBuilder::on(&body)
            .caption(&s.title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d(s.x_range.0..s.x_range.1, s.y_range.0..s.y_range.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&s.x_label)
            .y_desc(&s.y_label)
            .x_labels(5)
            .y_labels(5)
            .draw()
            .map_err(err)?;
        for &(a, b) in &s.lines {
            chart
                .draw_series(LineSeries::new(
                    [a, b],
                    RGBColor(220, 60, 40).stroke_width(1),
                ))
                .map_err(err)?;
        }
        chart
            .draw_series(
                s.points
                    .iter()
                    .map(|&p| Circle::new(p, 1, RGBColor(20, 60, 160).filled())),
            )
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Several named series of (x, y) points joined by lines, with markers.
#[derive(Debug, Clone, Default)]
pub struct Series {
    /// Title.
    pub title: String,
    /// Axis labels.
    pub x_label: String,
    /// Axis labels.
    pub y_label: String,
    /// Plot ranges.
    pub x_range: (f64, f64),
    /// Plot ranges.
    pub y_range: (f64, f64),
    /// Log scale on both axes.
    pub log_log: bool,
    /// (name, points).
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// Horizontal reference lines: (label, y), drawn in neutral grey.
    pub guides: Vec<(String, f64)>,
    /// Reference lines through points (a slope of −½, say): (label, points), drawn dashed in
    /// neutral grey, so they never look like data.
    pub references: Vec<(String, Vec<(f64, f64)>)>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// The neutral grey of guides and reference lines (no series uses it).
const GUIDE: RGBColor = RGBColor(128, 128, 128);

/// Dash patterns, (dash, gap) in pixels; `None` is a solid line. Five patterns against eight
/// colours: series i and j differ in colour or dash for every i ≠ j below 40.
const DASHES: [Option<(u32, u32)>; 5] = [
    None,
    Some((10, 5)),
    Some((3, 3)),
    Some((14, 4)),
    Some((6, 3)),
];

/// The style of the i-th series: its colour, marker (filled for the first 40, hollow for the
/// next 40), line width and dash pattern.
fn series_style(i: usize) -> (RGBColor, ShapeStyle, u32, Option<(u32, u32)>) {
    let c = PALETTE[i % PALETTE.len()];
    let dash = DASHES[i % DASHES.len()];
    let round = PALETTE.len() * DASHES.len();
    if (i / round).is_multiple_of(2) {
        (c, c.filled(), 2, dash)
    } else {
        (c, c.stroke_width(1), 1, dash)
    }
}

/// A polyline in the given style: solid, or dashed by `dash`.
fn line<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'_, DB, CT>,
    pts: Vec<CT::From>,
    style: ShapeStyle,
    dash: Option<(u32, u32)>,
) -> crate::Result<()>
where
    CT::From: Clone + 'static,
{
    match dash {
        None => chart.draw_series(LineSeries::new(pts, style)).map(|_| ()),
        Some((on, off)) => chart
            .draw_series(DashedLineSeries::new(pts, on, off, style))
            .map(|_| ()),
    }
    .map_err(err)
}

/// Render line series, 960×520: the chart on the left, the legend in its own column on the
/// right, outside the data.
pub fn series(s: &Series) -> crate::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (960, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (plot, legend) = root.split_horizontally(720);
        let mut builder = ChartBuilder::on(&plot);
        builder
            .caption(&s.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70);
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(&s.x_label)
                    .y_desc(&s.y_label)
                    .draw()
                    .map_err(err)?;
                for (_, y) in &s.guides {
                    let pts = vec![(s.x_range.0, *y), (s.x_range.1, *y)];
                    line(&mut chart, pts, GUIDE.stroke_width(1), None)?;
                }
                for (_, pts) in &s.references {
                    line(&mut chart, pts.clone(), GUIDE.stroke_width(1), Some((6, 4)))?;
                }
                for (i, (_, pts)) in s.series.iter().enumerate() {
                    let (c, marker, width, dash) = series_style(i);
                    line(&mut chart, pts.clone(), c.stroke_width(width), dash)?;
                    chart
                        .draw_series(pts.iter().map(|&p| Circle::new(p, 3, marker)))
                        .map_err(err)?;
                }
            }};
        }
        if s.log_log {
            draw!(
                builder
                    .build_cartesian_2d(
                        (s.x_range.0..s.x_range.1).log_scale(),
                        (s.y_range.0..s.y_range.1).log_scale()
                    )
                    .map_err(err)?
            );
        } else {
            draw!(
                builder
                    .build_cartesian_2d(s.x_range.0..s.x_range.1, s.y_range.0..s.y_range.1)
                    .map_err(err)?
            );
        }
        // The legend: one row per series, then the guides and references.
        let font = ("sans-serif", 13).into_font();
        let mut y = 50;
        let mut row = |label: &str, style: ShapeStyle, dash: Option<(u32, u32)>, marker| {
            let seg = vec![(8, y), (48, y)];
            let r = match dash {
                None => legend.draw(&PathElement::new(seg, style)),
                Some((on, off)) => legend.draw(&DashedPathElement::new(seg, on, off, style)),
            };
            r.map_err(err)?;
            if let Some(m) = marker {
                legend.draw(&Circle::new((28, y), 3, m)).map_err(err)?;
            }
            legend
                .draw(&Text::new(label.to_string(), (56, y - 7), font.clone()))
                .map_err(err)?;
            y += 20;
            Ok::<(), crate::Error>(())
        };
        for (i, (name, _)) in s.series.iter().enumerate() {
            let (c, marker, width, dash) = series_style(i);
            row(name, c.stroke_width(width), dash, Some(marker))?;
        }
        for (label, _) in &s.guides {
            row(label, GUIDE.stroke_width(1), None, None)?;
        }
        for (label, _) in &s.references {
            row(label, GUIDE.stroke_width(1), Some((6, 4)), None)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eighty series are all told apart by colour, dash pattern, marker fill or line width,
    /// and none is drawn in the guides' grey.
    #[test]
    fn series_styles_differ_beyond_the_palette() {
        let keys: Vec<_> = (0..2 * PALETTE.len() * DASHES.len())
            .map(|i| {
                let (c, m, w, d) = series_style(i);
                assert_ne!(c, GUIDE);
                (c.0, c.1, c.2, m.filled, w, d)
            })
            .collect();
        for (i, a) in keys.iter().enumerate() {
            for b in &keys[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }
}
