//! A claimed law given as a table (`--pdf-table FILE --domain D`): pdf values on a grid of
//! the domain's chart, constant on each cell — the form a renderer's tabulated emitter or
//! measured BSDF slice takes.
//!
//! **Format**: text, one row per line, values separated by commas, semicolons, tabs or
//! spaces; blank lines and lines starting with `#` are ignored. Row i (of n_a) is the chart's
//! a cell [i/n_a, (i+1)/n_a], column j (of n_b) its b cell [j/n_b, (j+1)/n_b], both uniform
//! in the chart coordinates of [`Domain`]: (z, φ/2π) on the hemisphere (z = cos θ, so rows are
//! *z* bands from the horizon up, not θ bands) and on the sphere ((z + 1)/2), (r², φ/2π) on
//! the disk, (x, y) on the square, (s², w) on the triangle, x on the interval (one column).
//! The value is the pdf with respect to the domain's measure (solid angle, area, length),
//! finite and ≥ 0; every row has the same number of values. The chart's Jacobian is
//! constant, so every cell has the same measure J/(n_a·n_b).
//!
//! **Integral**: ∫pdf = J/(n_a·n_b)·Σ v_ij, summed with Neumaier's compensated sum: exact up
//! to ≈ 2·2^-53 relative, so the normalization rule (|∫pdf − 1| ≤ 1e-10, FAIL otherwise,
//! as for `--pdf-expr`) judges the table itself, not a quadrature. A piecewise-constant
//! table is the claim: a sampler of the smooth pdf the table approximates departs from it
//! by the table's discretization, which a large enough n resolves (use a table as fine as
//! the sampler's own).
//!
//! **Chi-square**: every cell's probability is the exact integral of the table over it
//! (bilinear interpolation of the table's summed-area nodes, exact for a piecewise-constant
//! function), not adaptive quadrature (which resolves a step poorly). **KS**: the marginal
//! CDFs of the chart coordinates are piecewise linear and exact.

use super::core::{MarginalInfo, Sampler};
use super::domain::{Domain, Point};
use crate::{Error, Result};

/// Most cells a table may have.
pub const MAX_TABLE_CELLS: usize = 1 << 24;

/// A tabulated pdf; see the [module docs](self).
#[derive(Debug, Clone)]
pub struct TablePdf {
    source: String,
    domain: Domain,
    domain_name: String,
    na: usize,
    nb: usize,
    values: Vec<f64>,
    /// Summed-area nodes: `nodes[i·(nb+1) + j]` = ∫∫ over [0, i/na] × [0, j/nb] of the
    /// table (chart area units, without J).
    nodes: Vec<f64>,
    integral: f64,
    error: f64,
}

/// Neumaier's compensated sum.
fn compensated_sum(xs: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut c) = (0.0f64, 0.0f64);
    for x in xs {
        let t = s + x;
        if s.abs() >= x.abs() {
            c += (s - t) + x;
        } else {
            c += (x - t) + s;
        }
        s = t;
    }
    s + c
}

impl TablePdf {
    /// Parse the table `text` (named `source` in messages) on the domain named `domain`.
    pub fn parse(text: &str, source: &str, domain: &str) -> Result<TablePdf> {
        let d = super::expr::domain_named(domain)?;
        let err = |line: usize, why: String| Error::stream(source, format!("line {line}: {why}"));
        let mut values = Vec::new();
        let mut nb = None;
        let mut na = 0usize;
        for (k, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line
                .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
                .filter(|s| !s.is_empty())
                .collect();
            match nb {
                None => nb = Some(fields.len()),
                Some(w) if w != fields.len() => {
                    return Err(err(
                        k + 1,
                        format!("{} values, but earlier rows have {w}", fields.len()),
                    ));
                }
                _ => {}
            }
            for (c, f) in fields.iter().enumerate() {
                let v: f64 = f
                    .parse()
                    .map_err(|_| err(k + 1, format!("column {}: `{f}` is not a number", c + 1)))?;
                if !(v.is_finite() && v >= 0.0) {
                    return Err(err(
                        k + 1,
                        format!("column {}: {f}; a pdf value must be finite and ≥ 0", c + 1),
                    ));
                }
                values.push(v);
            }
            na += 1;
            if values.len() > MAX_TABLE_CELLS {
                return Err(Error::stream(
                    source,
                    format!("more than {MAX_TABLE_CELLS} values"),
                ));
            }
        }
        let nb = nb.ok_or_else(|| Error::stream(source, "no rows: a table needs values"))?;
        if d.one_dimensional() && nb != 1 {
            return Err(Error::stream(
                source,
                format!("{nb} columns; on the interval the table is one column (x cells)"),
            ));
        }
        let (ha, hb) = (1.0 / na as f64, 1.0 / nb as f64);
        let mut nodes = vec![0.0; (na + 1) * (nb + 1)];
        for i in 0..na {
            let mut row = 0.0;
            for j in 0..nb {
                row += values[i * nb + j] * ha * hb;
                nodes[(i + 1) * (nb + 1) + j + 1] = nodes[i * (nb + 1) + j + 1] + row;
            }
        }
        let j = d.chart_jacobian();
        let sum = compensated_sum(values.iter().copied());
        let integral = j * ha * hb * sum;
        // Compensated summation: |error| ≤ 2u·|S| + O(n u²)·Σ|v| (all v ≥ 0), u = 2^-53;
        // and one rounding each for the products.
        let u = f64::EPSILON / 2.0;
        let error = integral * (6.0 * u + values.len() as f64 * u * u);
        if integral.is_nan() || integral <= 0.0 {
            return Err(Error::stream(source, "the table is zero everywhere"));
        }
        Ok(TablePdf {
            source: source.to_string(),
            domain: d,
            domain_name: domain.to_string(),
            na,
            nb,
            values,
            nodes,
            integral,
            error,
        })
    }

    /// Read and parse the table file `path`.
    pub fn read(path: &std::path::Path, domain: &str) -> Result<TablePdf> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(name.clone(), e))?;
        Self::parse(&text, &name, domain)
    }

    /// (n_a, n_b): the table's rows and columns.
    pub fn shape(&self) -> (usize, usize) {
        (self.na, self.nb)
    }

    /// ∫∫ of the table over [0, a] × [0, b] of the chart (without J): bilinear in each
    /// cell, exact for a piecewise-constant function.
    fn cumulative(&self, a: f64, b: f64) -> f64 {
        let (na, nb) = (self.na, self.nb);
        let sa = a.clamp(0.0, 1.0) * na as f64;
        let sb = b.clamp(0.0, 1.0) * nb as f64;
        let i = (sa as usize).min(na - 1);
        let j = (sb as usize).min(nb - 1);
        let (t, u) = (sa - i as f64, sb - j as f64);
        let w = nb + 1;
        let n00 = self.nodes[i * w + j];
        let n10 = self.nodes[(i + 1) * w + j];
        let n01 = self.nodes[i * w + j + 1];
        let n11 = self.nodes[(i + 1) * w + j + 1];
        n00 * (1.0 - t) * (1.0 - u) + n10 * t * (1.0 - u) + n01 * (1.0 - t) * u + n11 * t * u
    }
}

impl Sampler for TablePdf {
    fn name(&self) -> String {
        format!(
            "pdf-table:{} ({}×{}) on {}",
            self.source, self.na, self.nb, self.domain_name
        )
    }
    fn domain(&self) -> Domain {
        self.domain
    }
    fn sample(&self, _u: &[f64]) -> Point {
        [f64::NAN; 3]
    }
    fn pdf(&self, p: &Point) -> f64 {
        let Some((a, b)) = self.domain.chart(p) else {
            return 0.0;
        };
        let i = ((a * self.na as f64) as usize).min(self.na - 1);
        let j = ((b * self.nb as f64) as usize).min(self.nb - 1);
        self.values[i * self.nb + j]
    }
    fn chart_probability(&self, (a0, a1): (f64, f64), (b0, b1): (f64, f64)) -> Option<f64> {
        let c = |a, b| self.cumulative(a, b);
        let v = c(a1, b1) - c(a0, b1) - c(a1, b0) + c(a0, b0);
        Some((self.domain.chart_jacobian() * v).max(0.0))
    }
    fn exact_normalization(&self) -> Option<(f64, f64)> {
        Some((self.integral, self.error))
    }
    fn marginals(&self) -> Vec<MarginalInfo> {
        let (a, b) = match self.domain {
            Domain::Sphere { .. } => ("z (chart a)", "φ/2π"),
            Domain::Disk => ("r²", "φ/2π"),
            Domain::Square => ("x", "y"),
            Domain::Triangle { .. } => ("s²", "w = γ/(β + γ)"),
            Domain::Interval => ("x", ""),
        };
        let cdf = "F piecewise linear (the table summed, exact)";
        let mut m = vec![MarginalInfo::new(a, cdf)];
        if !self.domain.one_dimensional() {
            m.push(MarginalInfo::new(b, cdf));
        }
        m
    }
    fn pit(&self, p: &Point, out: &mut [f64]) {
        let (a, b) = self.domain.chart(p).unwrap_or((0.0, 0.0));
        let total = self.cumulative(1.0, 1.0);
        out[0] = (self.cumulative(a, 1.0) / total).clamp(0.0, 1.0);
        if out.len() > 1 {
            out[1] = (self.cumulative(1.0, b) / total).clamp(0.0, 1.0);
        }
    }
}
