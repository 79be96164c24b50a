//! The `lattice` command: the spectral-test table of an LCG and the pictures that make its
//! structure visible — overlapping pairs (u_n, u_{n+k}) over the full square and in a zoomed
//! window where an LCG's lines appear (with the lines of its shortest dual vector drawn over
//! them), triples seen edge-on along the shortest 3-D dual vector (RANDU's 15 planes), and
//! S_t against t for several generators side by side.
//!
//! This module prepares plot data from a generator's stream; `report::plots` only draws.

use crate::generator::{Generator, Seed};
use crate::report::plots::{self, Scatter, Series};
use crate::spec::GeneratorSpec;
use crate::theory::spectral::{self, SpectralReport};
use crate::{Error, Result};

/// Points drawn in the full-square pair plot.
pub const PAIR_POINTS: usize = 3000;
/// Points drawn in the zoomed pair plot (at most).
pub const ZOOM_POINTS: usize = 3000;
/// Points drawn in the triple plot.
pub const TRIPLE_POINTS: usize = 5000;
/// The most pairs read while filling the zoom window.
pub const ZOOM_BUDGET: u64 = 1 << 26;

/// Draw `n` uniforms, `k` apart: (u_i, u_{i+k}) overlapping pairs.
fn lagged_tuples(g: &mut dyn Generator, n: usize, k: usize, t: usize) -> Vec<Vec<f64>> {
    let span = (t - 1) * k + 1;
    let mut ring = vec![0f64; span];
    g.fill_uniforms(&mut ring);
    let mut out = Vec::with_capacity(n);
    let mut buf = [0f64; 1];
    for _ in 0..n {
        out.push((0..t).map(|j| ring[j * k]).collect());
        ring.rotate_left(1);
        if g.fill_uniforms(&mut buf) == 0 {
            break;
        }
        ring[span - 1] = buf[0];
    }
    out
}

/// A closed interval (lo, hi) of a plot axis.
type Range2 = (f64, f64);

/// The zoom window of the pair plot and the lattice lines in it: for an LCG, a strip 6 line
/// spacings wide across the lines of its shortest dual vector h (lag k: the lattice of
/// a^k mod m); for other generators the strip u ∈ [0, 2^−12), near the width of MINSTD's
/// (6/16807 ≈ 2^−11.5, for h = (16807, −1)) but not equal to it.
fn zoom_window(spec_lattice: Option<&SpectralReport>) -> (Range2, Range2, Option<Vec<i128>>) {
    match spec_lattice.and_then(|r| r.dims.first()) {
        Some(d) => {
            let h = d.shortest.clone();
            let (h1, h2) = (h[0].unsigned_abs() as f64, h[1].unsigned_abs() as f64);
            if h1 >= h2 {
                ((0.0, 6.0 / h1), (0.0, 1.0), Some(h))
            } else {
                ((0.0, 1.0), (0.0, 6.0 / h2), Some(h))
            }
        }
        None => ((0.0, 1.0 / 4096.0), (0.0, 1.0), None),
    }
}

/// Lines h1·u + h2·v = j clipped to a window.
fn lines_in(h: &[i128], xr: (f64, f64), yr: (f64, f64)) -> Vec<((f64, f64), (f64, f64))> {
    let (h1, h2) = (h[0] as f64, h[1] as f64);
    let corners = [(xr.0, yr.0), (xr.0, yr.1), (xr.1, yr.0), (xr.1, yr.1)];
    let vals: Vec<f64> = corners.iter().map(|&(x, y)| h1 * x + h2 * y).collect();
    let lo = vals.iter().cloned().fold(f64::INFINITY, f64::min).ceil() as i64;
    let hi = vals
        .iter()
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max)
        .floor() as i64;
    let mut out = Vec::new();
    for j in lo..=hi.min(lo + 400) {
        let j = j as f64;
        let mut pts = Vec::new();
        if h2 != 0.0 {
            for x in [xr.0, xr.1] {
                let y = (j - h1 * x) / h2;
                if y >= yr.0 && y <= yr.1 {
                    pts.push((x, y));
                }
            }
        }
        if h1 != 0.0 {
            for y in [yr.0, yr.1] {
                let x = (j - h2 * y) / h1;
                if x >= xr.0 && x <= xr.1 {
                    pts.push((x, y));
                }
            }
        }
        if pts.len() >= 2 {
            out.push((pts[0], pts[pts.len() - 1]));
        }
    }
    out
}

/// The pictures of one generator.
pub struct LatticePictures {
    /// Pairs over the full square.
    pub pairs: String,
    /// Pairs in the zoom window.
    pub zoom: String,
    /// Triples edge-on.
    pub triples: String,
}

/// Render the pictures of `spec` (seeded with `seed`), pairs and triples at lag `lag`.
pub fn pictures(spec: &GeneratorSpec, seed: u64, lag: usize) -> Result<LatticePictures> {
    let name = spec.canonical();
    let lcg = spec.lcg_params();
    let lattice2 = match lcg {
        Some(p) => Some(spectral::spectral_test(p.m, p.a as u128, lag as u64, 3)?),
        None => None,
    };
    let mut g = spec.build(Seed::Exact(seed))?;
    let lag_label = if lag == 1 {
        "u_{n+1}".to_string()
    } else {
        format!("u_{{n+{lag}}}")
    };
    let full: Vec<(f64, f64)> = lagged_tuples(g.as_mut(), PAIR_POINTS, lag, 2)
        .into_iter()
        .map(|v| (v[0], v[1]))
        .collect();
    let pairs = plots::scatter(&Scatter {
        title: format!("{name}: pairs (u_n, {lag_label})"),
        x_label: "u_n".into(),
        y_label: lag_label.clone(),
        x_range: (0.0, 1.0),
        y_range: (0.0, 1.0),
        points: full,
        lines: Vec::new(),
        note: format!("{PAIR_POINTS} overlapping pairs, seed {seed}"),
    })?;
    // Zoom: read pairs until the window holds enough points.
    let (xr, yr, h) = zoom_window(lattice2.as_ref());
    let mut pts = Vec::new();
    let mut read = 0u64;
    let mut ring = vec![0f64; lag + 1];
    g.fill_uniforms(&mut ring);
    let mut buf = vec![0f64; 4096];
    'fill: while read < ZOOM_BUDGET && pts.len() < ZOOM_POINTS {
        let got = g.fill_uniforms(&mut buf);
        for &u in &buf[..got] {
            let (x, y) = (ring[0], ring[lag]);
            if x >= xr.0 && x < xr.1 && y >= yr.0 && y < yr.1 {
                pts.push((x, y));
                if pts.len() >= ZOOM_POINTS {
                    break 'fill;
                }
            }
            ring.rotate_left(1);
            ring[lag] = u;
        }
        read += got as u64;
        if got < buf.len() {
            break;
        }
    }
    let (lines, note) = match (&h, &lattice2) {
        (Some(h), Some(r)) => (
            lines_in(h, xr, yr),
            format!(
                "{} pairs in the window; lines {}·u + {}·v = j, 1/ν₂ = {:.3e} apart (red)",
                pts.len(),
                h[0],
                h[1],
                r.dims[0].spacing
            ),
        ),
        _ => (
            Vec::new(),
            format!(
                "{} pairs in the window (from {read} read); no LCG lattice to draw",
                pts.len()
            ),
        ),
    };
    let zoom = plots::scatter(&Scatter {
        title: format!("{name}: pairs, zoomed window"),
        x_label: "u_n".into(),
        y_label: lag_label,
        x_range: xr,
        y_range: yr,
        points: pts,
        lines,
        note,
    })?;
    // Triples edge-on: coordinate s along the normal h (planes become vertical lines at
    // s = j/|h|), coordinate t along a unit vector orthogonal to h.
    let h3: Vec<f64> = match &lattice2 {
        Some(r) => r.dims[1].shortest.iter().map(|&v| v as f64).collect(),
        None => vec![9.0, -6.0, 1.0],
    };
    let norm = h3.iter().map(|v| v * v).sum::<f64>().sqrt();
    let n = [h3[0] / norm, h3[1] / norm, h3[2] / norm];
    let helper = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let mut e = [
        n[1] * helper[2] - n[2] * helper[1],
        n[2] * helper[0] - n[0] * helper[2],
        n[0] * helper[1] - n[1] * helper[0],
    ];
    let en = e.iter().map(|v| v * v).sum::<f64>().sqrt();
    e.iter_mut().for_each(|v| *v /= en);
    let tri: Vec<(f64, f64)> = lagged_tuples(g.as_mut(), TRIPLE_POINTS, lag, 3)
        .into_iter()
        .map(|p| {
            (
                n[0] * p[0] + n[1] * p[1] + n[2] * p[2],
                e[0] * p[0] + e[1] * p[1] + e[2] * p[2],
            )
        })
        .collect();
    let (smin, smax) = tri
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let (tmin, tmax) = tri
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let dir = format!("({}, {}, {})", h3[0], h3[1], h3[2]);
    let note = match &lattice2 {
        Some(r) => format!(
            "{TRIPLE_POINTS} triples seen along their shortest dual vector {dir}: {} planes, {:.3e} apart",
            r.dims[1].hyperplanes, r.dims[1].spacing
        ),
        None => format!(
            "{TRIPLE_POINTS} triples seen along {dir} (RANDU's plane normal), for comparison"
        ),
    };
    let triples = plots::scatter(&Scatter {
        title: format!("{name}: triples edge-on"),
        x_label: format!("h·u / |h|, h = {dir}"),
        y_label: "orthogonal coordinate".into(),
        x_range: (smin - 0.02, smax + 0.02),
        y_range: (tmin - 0.02, tmax + 0.02),
        points: tri,
        lines: Vec::new(),
        note,
    })?;
    Ok(LatticePictures {
        pairs,
        zoom,
        triples,
    })
}

/// S_t against t for several LCGs side by side.
pub fn merit_plot(reports: &[(String, SpectralReport)]) -> Result<String> {
    if reports.is_empty() {
        return Err(Error::invalid("lattice", "no LCG to plot S_t for"));
    }
    let tmax = reports
        .iter()
        .flat_map(|(_, r)| r.dims.iter().map(|d| d.t))
        .max()
        .unwrap_or(2);
    plots::series(&Series {
        title: "normalised spectral merit S_t".into(),
        x_label: "dimension t".into(),
        y_label: "S_t = ν_t / (γ_t^½ m^(1/t))".into(),
        x_range: (1.5, tmax as f64 + 0.5),
        y_range: (0.0, 1.05),
        log_log: false,
        series: reports
            .iter()
            .map(|(n, r)| {
                (
                    n.clone(),
                    r.dims.iter().map(|d| (d.t as f64, d.s)).collect(),
                )
            })
            .collect(),
        guides: Vec::new(),
        references: Vec::new(),
    })
}
