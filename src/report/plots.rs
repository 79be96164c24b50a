//! SVG renderings of prepared plot data (pure: data → text). Nothing here computes a
//! statistic: the callers prepare the points, lines and series.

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
    /// Horizontal reference lines: (label, y).
    pub guides: Vec<(String, f64)>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Colour, marker style and line width of the i-th series: the palette's colours with
/// filled markers first, then again with hollow markers and thin lines, and so on.
fn series_style(i: usize) -> (RGBColor, ShapeStyle, u32) {
    let c = PALETTE[i % PALETTE.len()];
    if (i / PALETTE.len()).is_multiple_of(2) {
        (c, c.filled(), 2)
    } else {
        (c, c.stroke_width(1), 1)
    }
}

/// Render line series, 760×520.
pub fn series(s: &Series) -> crate::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut builder = ChartBuilder::on(&root);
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
                for (label, y) in &s.guides {
                    chart
                        .draw_series(LineSeries::new(
                            [(s.x_range.0, *y), (s.x_range.1, *y)],
                            RGBColor(150, 150, 150).stroke_width(1),
                        ))
                        .map_err(err)?
                        .label(label.clone())
                        .legend(|(x, y)| {
                            PathElement::new([(x, y), (x + 16, y)], RGBColor(150, 150, 150))
                        });
                }
                for (i, (name, pts)) in s.series.iter().enumerate() {
                    // Beyond the palette, the colours come round again with hollow
                    // markers and a thinner line, so no two series look alike.
                    let (c, marker, width) = series_style(i);
                    chart
                        .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(width)))
                        .map_err(err)?
                        .label(name.clone())
                        .legend(move |(x, y)| {
                            PathElement::new([(x, y), (x + 16, y)], c.stroke_width(width))
                        });
                    chart
                        .draw_series(pts.iter().map(|&p| Circle::new(p, 3, marker)))
                        .map_err(err)?;
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .draw()
                    .map_err(err)?;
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
        root.present().map_err(err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sixteen series are all told apart by colour, marker fill or line width.
    #[test]
    fn series_styles_differ_beyond_the_palette() {
        let keys: Vec<_> = (0..2 * PALETTE.len())
            .map(|i| {
                let (c, m, w) = series_style(i);
                (c.0, c.1, c.2, m.filled, w)
            })
            .collect();
        for (i, a) in keys.iter().enumerate() {
            for b in &keys[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }
}
