//! Chi-square test of a sampler on its whole domain.
//!
//! **Defect detected**: any departure of the joint distribution from the claimed pdf,
//! including dependence between coordinates that every marginal misses (a warp reusing u₁),
//! samples where the pdf is zero, and a pdf that does not integrate to 1.
//!
//! **Statistic**: the points are binned in the domain's chart with constant Jacobian
//! ([`super::domain::Domain`]: (z, φ) on spheres, (r², φ) on the disk, (s², w) on a triangle), on a
//! grid of n_a × n_b cells. The b edges are uniform; the a edges are put at equal-probability
//! points of the pdf's own a-marginal (bracketed among 256 strips, then bisected), so a peaked
//! lobe (Phong, GGX) is resolved as well as a flat one. The expected count of a cell is
//! n·J·∫∫ pdf da db; cells are pooled in row-major order until each has expected ≥ 5
//! ([`crate::stats::chi2::pool_cells`]), and Pearson's X² = Σ (O − E)²/E is formed.
//!
//! **Integration**: nested adaptive Simpson (the cell split into 4×4 panels first, so that a
//! narrow feature is not missed by the first 5-point estimate; Richardson-corrected; depth ≤
//! 18) with absolute tolerance [`CELL_TOLERANCE`] per cell in probability. On the built-in
//! pdfs (polynomial or rational in the chart) the per-cell error measured against closed
//! forms is below 1e-13 (`tests/samplers.rs::pdf_integrates_to_one`), i.e. an expected count
//! wrong by < 1e-6 at n = 10^7 — far below its Poisson spread √E. The pdf's total integral is
//! reported (it must be 1 within 1e-9; a note is added otherwise).
//!
//! **Null distribution and p-value**: X² is approximately χ² with (pooled cells − 1) degrees
//! of freedom; p = P(χ² ≥ X²) with 1 − p kept ([`crate::stats::chi2::pvalue`]; a fit too good
//! is suspicious too). The number of cells is about 2·n^(2/5) (Mann and Wald's order), at most
//! n/20, at least 4.
//!
//! **Zero-pdf samples**: a point outside the domain's support (below a cap, outside the disk
//! or triangle) or in a cell whose pdf integral is exactly 0 is impossible under the null: the
//! test fails at once with p = 0, and the count is reported.
//!
//! **Invalid when**: n is below [`MIN_SAMPLES`] (fewer than 4 cells of expected ≥ 5): an
//! error, never a pass.
//!
//! **Reference**: Mann & Wald (1942), *On the choice of the number of class intervals in the
//! application of the chi square test*; the Mitsuba/`warptest` practice of binning warps in
//! (cos θ, φ) with numerically integrated expected counts.

use super::domain::{Domain, Point};
use crate::stats::{PValue, chi2};
use crate::{Error, Result};
use serde::Serialize;

/// Absolute tolerance of each cell's probability integral.
pub const CELL_TOLERANCE: f64 = 1e-12;

/// Fewest samples the chi-square accepts (4 cells of expected count 5, with margin).
pub const MIN_SAMPLES: u64 = 100;

/// Strips used to place the a edges at equal-probability points.
const EDGE_STRIPS: usize = 256;

/// Integration tolerance while placing edges: edges only balance the cells (every cell is
/// then integrated to [`CELL_TOLERANCE`]), so a looser rule is enough.
const EDGE_TOLERANCE: f64 = 1e-9;

/// Bisection steps placing an edge inside its strip (2^-32 of a strip: far finer than
/// needed, since the edges only balance the cells and every cell is integrated exactly).
const EDGE_BISECTIONS: usize = 32;

/// Largest recursion depth of adaptive Simpson.
const MAX_DEPTH: u32 = 18;

/// Minimum expected count per pooled cell.
pub const MIN_EXPECTED: f64 = 5.0;

/// A grid of cells on a domain's chart.
#[derive(Debug, Clone, Serialize)]
pub struct Grid {
    /// The domain.
    pub domain: Domain,
    /// Cell edges on the chart's a axis (n_a + 1 values from 0 to 1).
    pub a_edges: Vec<f64>,
    /// Number of cells on the b axis (uniform edges).
    pub nb: usize,
}

/// The number of cells (n_a, n_b) for n samples: about 2·n^(2/5) in all, at most n/20, at
/// least 2 × 2.
pub fn cell_counts(n: u64) -> (usize, usize) {
    let total = (2.0 * (n as f64).powf(0.4)).min(n as f64 / 20.0).max(4.0);
    let side = (total.sqrt().round() as usize).clamp(2, 64);
    (side, side)
}

/// One Simpson panel: its ends, its midpoint values and its 3-point estimate.
#[derive(Clone, Copy)]
struct Panel {
    a: f64,
    b: f64,
    fa: f64,
    fm: f64,
    fb: f64,
    whole: f64,
}

fn simpson_rec(f: &dyn Fn(f64) -> f64, p: Panel, eps: f64, depth: u32) -> f64 {
    let Panel {
        a,
        b,
        fa,
        fm,
        fb,
        whole,
    } = p;
    let m = 0.5 * (a + b);
    let flm = f(0.5 * (a + m));
    let frm = f(0.5 * (m + b));
    let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
    let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
    let delta = left + right - whole;
    if depth == 0 || delta.abs() <= 15.0 * eps {
        return left + right + delta / 15.0;
    }
    let l = Panel {
        a,
        b: m,
        fa,
        fm: flm,
        fb: fm,
        whole: left,
    };
    let r = Panel {
        a: m,
        b,
        fa: fm,
        fm: frm,
        fb,
        whole: right,
    };
    simpson_rec(f, l, eps / 2.0, depth - 1) + simpson_rec(f, r, eps / 2.0, depth - 1)
}

/// ∫_a^b f by adaptive Simpson with absolute tolerance `eps`, over 4 panels first.
pub fn adaptive_simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, eps: f64) -> f64 {
    let panels = 4;
    let h = (b - a) / panels as f64;
    let mut total = 0.0;
    for k in 0..panels {
        let x0 = a + k as f64 * h;
        let x1 = if k + 1 == panels { b } else { x0 + h };
        let fa = f(x0);
        let fb = f(x1);
        let fm = f(0.5 * (x0 + x1));
        let whole = (x1 - x0) / 6.0 * (fa + 4.0 * fm + fb);
        let p = Panel {
            a: x0,
            b: x1,
            fa,
            fm,
            fb,
            whole,
        };
        total += simpson_rec(f, p, eps / panels as f64, MAX_DEPTH);
    }
    total
}

/// The probability J·∫∫ pdf of the chart rectangle [a0, a1] × [b0, b1], and whether the pdf
/// was zero at every node (a zero-pdf cell).
pub fn cell_probability(
    pdf: &dyn Fn(&Point) -> f64,
    domain: &Domain,
    a: (f64, f64),
    b: (f64, f64),
) -> (f64, bool) {
    rect_probability(pdf, domain, a, b, CELL_TOLERANCE)
}

/// As [`cell_probability`] with absolute tolerance `tol`.
fn rect_probability(
    pdf: &dyn Fn(&Point) -> f64,
    domain: &Domain,
    (a0, a1): (f64, f64),
    (b0, b1): (f64, f64),
    tol: f64,
) -> (f64, bool) {
    let j = domain.chart_jacobian();
    let any = std::cell::Cell::new(false);
    let inner = |ca: f64| {
        let g = |cb: f64| {
            let v = pdf(&domain.unchart(ca, cb));
            if v != 0.0 {
                any.set(true);
            }
            if v.is_finite() { v } else { 0.0 }
        };
        adaptive_simpson(&g, b0, b1, tol / (j * (a1 - a0)).max(1e-300) / 4.0)
    };
    let eps = tol / j.max(1e-300) / 2.0;
    let v = j * adaptive_simpson(&inner, a0, a1, eps);
    (v.max(0.0), !any.get())
}

impl Grid {
    /// A grid of `na` × `nb` cells whose a edges split the pdf's a-marginal into equal
    /// probabilities. Errors when the pdf integrates to 0 or is not finite.
    pub fn new(pdf: &dyn Fn(&Point) -> f64, domain: Domain, na: usize, nb: usize) -> Result<Grid> {
        let mut cum = Vec::with_capacity(EDGE_STRIPS + 1);
        cum.push(0.0);
        let mut acc = 0.0;
        for k in 0..EDGE_STRIPS {
            let a0 = k as f64 / EDGE_STRIPS as f64;
            let a1 = (k + 1) as f64 / EDGE_STRIPS as f64;
            acc += rect_probability(pdf, &domain, (a0, a1), (0.0, 1.0), EDGE_TOLERANCE).0;
            cum.push(acc);
        }
        if !(acc.is_finite() && acc > 0.0) {
            return Err(Error::invalid(
                "chi-square: pdf",
                format!(
                    "integrates to {acc} over {}; it must be finite and > 0",
                    domain.describe()
                ),
            ));
        }
        let mut a_edges = Vec::with_capacity(na + 1);
        a_edges.push(0.0);
        for i in 1..na {
            let target = acc * i as f64 / na as f64;
            let k = cum.partition_point(|&c| c < target).clamp(1, EDGE_STRIPS);
            // Bisect inside the strip on the integral from its start (a peaked lobe puts
            // most of its mass in a few strips, where interpolation would be poor).
            let a_lo = (k - 1) as f64 / EDGE_STRIPS as f64;
            let (mut lo, mut hi) = (a_lo, k as f64 / EDGE_STRIPS as f64);
            for _ in 0..EDGE_BISECTIONS {
                let mid = 0.5 * (lo + hi);
                let m = cum[k - 1]
                    + rect_probability(pdf, &domain, (a_lo, mid), (0.0, 1.0), EDGE_TOLERANCE).0;
                if m < target {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let e = 0.5 * (lo + hi);
            let last = *a_edges.last().expect("not empty");
            // Keep edges strictly increasing (a double edge would make an empty cell).
            a_edges.push(if e > last { e } else { last + 1e-9 });
        }
        a_edges.push(1.0);
        Ok(Grid {
            domain,
            a_edges,
            nb,
        })
    }

    /// Cells on the a axis.
    pub fn na(&self) -> usize {
        self.a_edges.len() - 1
    }

    /// The probability of every cell (row-major: a index major) and which cells have pdf 0.
    pub fn probabilities(&self, pdf: &dyn Fn(&Point) -> f64) -> (Vec<f64>, Vec<bool>) {
        let mut probs = Vec::with_capacity(self.na() * self.nb);
        let mut zero = Vec::with_capacity(self.na() * self.nb);
        for i in 0..self.na() {
            for k in 0..self.nb {
                let (p, z) = cell_probability(
                    pdf,
                    &self.domain,
                    (self.a_edges[i], self.a_edges[i + 1]),
                    (k as f64 / self.nb as f64, (k + 1) as f64 / self.nb as f64),
                );
                probs.push(p);
                zero.push(z || p == 0.0);
            }
        }
        (probs, zero)
    }

    /// The cell index of a point, or `None` outside the domain.
    #[inline]
    pub fn cell(&self, p: &Point) -> Option<usize> {
        let (a, b) = self.domain.chart(p)?;
        let na = self.na();
        let i = (self.a_edges.partition_point(|&e| e <= a)).clamp(1, na) - 1;
        let k = ((b * self.nb as f64) as usize).min(self.nb - 1);
        Some(i * self.nb + k)
    }
}

/// Counts of points in the cells of a grid.
#[derive(Debug, Clone)]
pub struct Histogram {
    /// The grid.
    pub grid: Grid,
    /// Count per cell, row-major.
    pub counts: Vec<u64>,
    /// Points outside the domain's support (impossible under the pdf).
    pub outside: u64,
    /// The first such point.
    pub first_outside: Option<Point>,
}

impl Histogram {
    /// An empty histogram on `grid`.
    pub fn new(grid: Grid) -> Self {
        let cells = grid.na() * grid.nb;
        Histogram {
            grid,
            counts: vec![0; cells],
            outside: 0,
            first_outside: None,
        }
    }

    /// Count a point.
    #[inline]
    pub fn add(&mut self, p: &Point) {
        match self.grid.cell(p) {
            Some(c) => self.counts[c] += 1,
            None => {
                self.outside += 1;
                if self.first_outside.is_none() {
                    self.first_outside = Some(*p);
                }
            }
        }
    }

    /// Points counted (inside and outside).
    pub fn total(&self) -> u64 {
        self.counts.iter().sum::<u64>() + self.outside
    }
}

/// What the chi-square found.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct Chi2Result {
    /// Sample size.
    pub n: u64,
    /// Grid cells on each chart axis.
    pub cells: (usize, usize),
    /// Cells after pooling to expected ≥ 5.
    pub pooled_cells: usize,
    /// Degrees of freedom (pooled cells − 1).
    pub df: usize,
    /// Pearson's X² (`None` when the test failed on a zero-pdf sample).
    pub statistic: Option<f64>,
    /// Its p-value (0 for a zero-pdf sample).
    pub p_value: PValue,
    /// J·∫∫ pdf over the whole chart (should be 1).
    pub pdf_integral: f64,
    /// Samples where the pdf is zero (outside the support or in a zero-pdf cell).
    pub zero_pdf_samples: u64,
    /// Smallest expected count of a pooled cell.
    pub min_expected: f64,
    /// Notes for the reader.
    pub notes: Vec<String>,
    /// The a edges of the grid.
    pub a_edges: Vec<f64>,
    /// Observed counts per cell (row-major), for the heat map.
    #[serde(skip)]
    pub observed: Vec<u64>,
    /// Expected counts per cell.
    #[serde(skip)]
    pub expected: Vec<f64>,
}

/// Tolerance on the pdf's total integral before a note says it is not normalized: the
/// integration is good to ~1e-12, so 1e-9 only flags real errors in the pdf.
pub const NORMALIZATION_TOLERANCE: f64 = 1e-9;

/// The chi-square test of a filled histogram against the pdf.
pub fn chi2_test(hist: &Histogram, pdf: &dyn Fn(&Point) -> f64) -> Result<Chi2Result> {
    let (probs, zero) = hist.grid.probabilities(pdf);
    chi2_test_with(hist, &probs, &zero)
}

/// The chi-square test of a filled histogram against cell probabilities already integrated
/// by [`Grid::probabilities`] (to test many samples on one grid without integrating again).
pub fn chi2_test_with(hist: &Histogram, probs: &[f64], zero: &[bool]) -> Result<Chi2Result> {
    let n = hist.total();
    if n < MIN_SAMPLES {
        return Err(Error::invalid(
            "chi-square: samples",
            format!("too few for the test: got {n}, need at least {MIN_SAMPLES}"),
        ));
    }
    if probs.len() != hist.counts.len() || zero.len() != hist.counts.len() {
        return Err(Error::invalid(
            "chi-square: cells",
            "probabilities and histogram have different cell counts",
        ));
    }
    let integral: f64 = probs.iter().sum();
    let mut notes = Vec::new();
    if (integral - 1.0).abs() > NORMALIZATION_TOLERANCE {
        notes.push(format!(
            "the pdf integrates to {integral:.12} over the domain, not 1: expected counts use \
             it as given"
        ));
    }
    let nf = n as f64;
    let expected: Vec<f64> = probs.iter().map(|p| p * nf).collect();
    let mut zero_hits = hist.outside;
    let mut obs = Vec::new();
    let mut exp = Vec::new();
    for ((&o, &e), &z) in hist.counts.iter().zip(&expected).zip(zero) {
        if z {
            zero_hits += o;
        } else {
            obs.push(o);
            exp.push(e);
        }
    }
    let base = |statistic, p_value, pooled: usize, min_e| Chi2Result {
        n,
        cells: (hist.grid.na(), hist.grid.nb),
        pooled_cells: pooled,
        df: pooled.saturating_sub(1),
        statistic,
        p_value,
        pdf_integral: integral,
        zero_pdf_samples: zero_hits,
        min_expected: min_e,
        notes: notes.clone(),
        a_edges: hist.grid.a_edges.clone(),
        observed: hist.counts.clone(),
        expected: expected.clone(),
    };
    if zero_hits > 0 {
        let mut r = base(None, PValue::from_ln_tails(f64::NEG_INFINITY, 0.0), 0, 0.0);
        let where_ = hist
            .first_outside
            .map(|p| format!(" (first outside the support: {p:?})"))
            .unwrap_or_default();
        r.notes.push(format!(
            "{zero_hits} of {n} samples fall where the pdf is zero{where_}: impossible under \
             the claimed pdf"
        ));
        return Ok(r);
    }
    if exp.is_empty() {
        return Err(Error::invalid("chi-square: pdf", "is zero on every cell"));
    }
    let (po, pe) = chi2::pool_cells(&obs, &exp, MIN_EXPECTED)?;
    if po.len() < 2 {
        return Err(Error::invalid(
            "chi-square: samples",
            format!("too few for the test: {n} samples give only one pooled cell"),
        ));
    }
    let x = chi2::statistic(&po, &pe)?;
    let df = po.len() - 1;
    let p = chi2::pvalue(df as f64, x)?;
    let min_e = pe.iter().copied().fold(f64::INFINITY, f64::min);
    Ok(base(Some(x), p, po.len(), min_e))
}
