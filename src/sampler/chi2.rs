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
//! 18) with absolute tolerance [`CELL_TOLERANCE`] per cell in probability. Where the chart's
//! a is a square (r² on the disk, s² on a triangle) the outer rule runs in √a, where a pdf
//! smooth on the domain is smooth (in a it has a √a cusp at 0, on which the rule recursed to
//! its depth limit: 1.9 s for 3(1 − r)/π on the disk, now 0.15 s, and 1e-13 instead of
//! 2.5e-11 on the whole disk; `tests/samplers.rs::cusped_chart_integrands_are_integrated_exactly`). On the built-in
//! pdfs (polynomial or rational in the chart) the per-cell error measured against closed
//! forms is below 1e-13 (`tests/samplers.rs::pdf_integrates_to_one`), i.e. an expected count
//! wrong by < 1e-6 at n = 10^7 — far below its Poisson spread √E. The pdf's total integral is
//! reported, and integrated once more over the whole domain to 1e-12 with an error estimate
//! ([`normalization`]); it must be 1 within [`NORMALIZATION_TOLERANCE`] (1e-10) plus 4 × that
//! estimate, else the test FAILS whatever the samples (a pdf that integrates to 1.01 is not
//! the density it claims).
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
    /// `lookup[j]` = the number of a edges ≤ j/[`LOOKUP`]: where the search for the a cell
    /// of a value in [j/L, (j+1)/L) starts (a binary search over the edges, its loads each
    /// depending on the last, was a third of the chi-square's time at 36 edges).
    #[serde(skip)]
    lookup: Vec<u32>,
}

/// Entries of a grid's a-cell lookup table.
const LOOKUP: usize = 4096;

/// The number of cells (n_a, n_b) for n samples: about 2·n^(2/5) in all (Mann and Wald's
/// order: more cells as n grows, so a local defect of fixed size is resolved once n makes
/// it significant), at most n/20 (an expected count of 20 a cell before pooling), at least
/// 2 × 2; square, with sides up to [`MAX_SIDE`].
pub fn cell_counts(n: u64) -> (usize, usize) {
    let total = auto_cells(n);
    let side = (total.sqrt().round() as usize).clamp(2, MAX_SIDE);
    (side, side)
}

/// Largest side of an automatic grid (reached at n ≈ 10^11).
pub const MAX_SIDE: usize = 256;

/// Most cells a grid may have (`--resolution` included).
pub const MAX_CELLS: usize = 1 << 20;

fn auto_cells(n: u64) -> f64 {
    (2.0 * (n as f64).powf(0.4)).min(n as f64 / 20.0).max(4.0)
}

/// [`cell_counts`] for a domain: on the interval, whose chart has one axis, all cells go to
/// it (n_b = 1).
pub fn cell_counts_for(n: u64, domain: &Domain) -> (usize, usize) {
    if domain.one_dimensional() {
        (
            (auto_cells(n).round() as usize).clamp(4, MAX_SIDE * MAX_SIDE),
            1,
        )
    } else {
        cell_counts(n)
    }
}

/// Parse a `--resolution`: `N` (N × N cells; N × 1 on the interval) or `NAxNB`, each side
/// ≥ 1 and at most [`MAX_CELLS`] cells in all, with at least 2 cells.
pub fn parse_resolution(text: &str, domain: &Domain) -> Result<(usize, usize)> {
    let bad = |why: &str| Error::invalid("--resolution", format!("`{text}`: {why}"));
    let side = |t: &str| -> Result<usize> {
        t.trim()
            .parse::<usize>()
            .ok()
            .filter(|&v| v >= 1)
            .ok_or_else(|| bad("each side must be a whole number ≥ 1"))
    };
    let (na, nb) = match text.split_once(['x', 'X', '×']) {
        Some((a, b)) => (side(a)?, side(b)?),
        None => {
            let v = side(text)?;
            (v, if domain.one_dimensional() { 1 } else { v })
        }
    };
    if domain.one_dimensional() && nb != 1 {
        return Err(bad("the interval has one chart axis: give N or Nx1"));
    }
    if na.saturating_mul(nb) > MAX_CELLS || na * nb < 2 {
        return Err(bad(&format!("need 2 to {MAX_CELLS} cells in all")));
    }
    Ok((na, nb))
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

fn simpson_rec(f: &dyn Fn(f64) -> f64, p: Panel, eps: f64, depth: u32) -> (f64, f64) {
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
        // |delta|/15 estimates the error of the uncorrected halves; the Richardson-corrected
        // value is better still, so the estimate is conservative for smooth integrands.
        return (left + right + delta / 15.0, delta.abs() / 15.0);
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
    let (vl, el) = simpson_rec(f, l, eps / 2.0, depth - 1);
    let (vr, er) = simpson_rec(f, r, eps / 2.0, depth - 1);
    (vl + vr, el + er)
}

/// ∫_a^b f by adaptive Simpson with absolute tolerance `eps`, over 4 panels first.
pub fn adaptive_simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, eps: f64) -> f64 {
    adaptive_simpson_err(f, a, b, eps).0
}

/// [`adaptive_simpson`] with its error estimate: the sum over the accepted panels of
/// |S(left) + S(right) − S(whole)|/15, the classical estimate of the error of the uncorrected
/// rule (the returned value is Richardson-corrected, so for integrands with four continuous
/// derivatives the estimate bounds its error with margin; for a kink or a step it is only an
/// estimate). Panels that hit the depth limit count with their whole estimate.
pub fn adaptive_simpson_err(f: &dyn Fn(f64) -> f64, a: f64, b: f64, eps: f64) -> (f64, f64) {
    let panels = 4;
    let h = (b - a) / panels as f64;
    let mut total = 0.0;
    let mut error = 0.0;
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
        let (v, e) = simpson_rec(f, p, eps / panels as f64, MAX_DEPTH);
        total += v;
        error += e;
    }
    (total, error)
}

/// The probability J·∫∫ pdf of the chart rectangle [a0, a1] × [b0, b1], and whether the pdf
/// was zero at every node (a zero-pdf cell).
pub fn cell_probability(
    pdf: &dyn Fn(&Point) -> f64,
    domain: &Domain,
    a: (f64, f64),
    b: (f64, f64),
) -> (f64, bool) {
    let (p, zero, _) = rect_probability(pdf, domain, a, b, CELL_TOLERANCE);
    (p, zero)
}

/// The probability J·∫∫ pdf of the chart rectangle [a0, a1] × [b0, b1] to absolute
/// tolerance `tol` (for tabulating CDFs; [`cell_probability`] uses [`CELL_TOLERANCE`]).
pub fn rect_probability_tol(
    pdf: &dyn Fn(&Point) -> f64,
    domain: &Domain,
    a: (f64, f64),
    b: (f64, f64),
    tol: f64,
) -> f64 {
    rect_probability(pdf, domain, a, b, tol).0
}

/// As [`cell_probability`] with absolute tolerance `tol`, and the integration's error
/// estimate: J·(the outer rule's estimate + (a1 − a0)·the largest inner estimate), the
/// inner integrals being the outer rule's integrand.
fn rect_probability(
    pdf: &dyn Fn(&Point) -> f64,
    domain: &Domain,
    (a0, a1): (f64, f64),
    (b0, b1): (f64, f64),
    tol: f64,
) -> (f64, bool, f64) {
    let j = domain.chart_jacobian();
    let any = std::cell::Cell::new(false);
    let inner_err = std::cell::Cell::new(0.0f64);
    let inner = |ca: f64| {
        let g = |cb: f64| {
            let v = pdf(&domain.unchart(ca, cb));
            if v != 0.0 {
                any.set(true);
            }
            if v.is_finite() { v } else { 0.0 }
        };
        let (v, e) = adaptive_simpson_err(&g, b0, b1, tol / (j * (a1 - a0)).max(1e-300) / 4.0);
        inner_err.set(inner_err.get().max(e));
        v
    };
    let eps = tol / j.max(1e-300) / 2.0;
    let (v, e) = if domain.a_is_square() {
        // ∫ inner(a) da over [a0, a1] = ∫ inner(s²)·2s ds over [√a0, √a1].
        let in_root = |s: f64| 2.0 * s * inner(s * s);
        adaptive_simpson_err(&in_root, a0.sqrt(), a1.sqrt(), eps)
    } else {
        adaptive_simpson_err(&inner, a0, a1, eps)
    };
    let err = j * (e + (a1 - a0) * inner_err.get());
    ((j * v).max(0.0), !any.get(), err)
}

impl Grid {
    /// A grid of `na` × `nb` cells whose a edges split the pdf's a-marginal into equal
    /// probabilities. Errors when the pdf integrates to 0 or is not finite.
    pub fn new(
        pdf: &(dyn Fn(&Point) -> f64 + Sync),
        domain: Domain,
        na: usize,
        nb: usize,
    ) -> Result<Grid> {
        let rect =
            |a: (f64, f64), b: (f64, f64)| rect_probability(pdf, &domain, a, b, EDGE_TOLERANCE).0;
        Self::from_probability(&rect, domain, na, nb)
    }

    /// [`Grid::new`] for a law whose chart rectangles' probabilities are known exactly
    /// (`prob(a, b)` = J·∫∫ pdf over [a0, a1] × [b0, b1]; a tabulated pdf). The strips'
    /// integrals and the edges' bisections run in parallel (each is independent of the others;
    /// the strips are summed in order afterwards), so the grid is the serial loops', bit for bit.
    pub fn from_probability(
        prob: &(dyn Fn((f64, f64), (f64, f64)) -> f64 + Sync),
        domain: Domain,
        na: usize,
        nb: usize,
    ) -> Result<Grid> {
        use rayon::prelude::*;
        let strips: Vec<f64> = (0..EDGE_STRIPS)
            .into_par_iter()
            .map(|k| {
                let a0 = k as f64 / EDGE_STRIPS as f64;
                let a1 = (k + 1) as f64 / EDGE_STRIPS as f64;
                prob((a0, a1), (0.0, 1.0))
            })
            .collect();
        let mut cum = Vec::with_capacity(EDGE_STRIPS + 1);
        cum.push(0.0);
        let mut acc = 0.0;
        for p in strips {
            acc += p;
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
        let inner: Vec<f64> = (1..na)
            .into_par_iter()
            .map(|i| {
                let target = acc * i as f64 / na as f64;
                let k = cum.partition_point(|&c| c < target).clamp(1, EDGE_STRIPS);
                // Bisect inside the strip on the integral from its start (a peaked lobe puts
                // most of its mass in a few strips, where interpolation would be poor).
                let a_lo = (k - 1) as f64 / EDGE_STRIPS as f64;
                let (mut lo, mut hi) = (a_lo, k as f64 / EDGE_STRIPS as f64);
                for _ in 0..EDGE_BISECTIONS {
                    let mid = 0.5 * (lo + hi);
                    let m = cum[k - 1] + prob((a_lo, mid), (0.0, 1.0));
                    if m < target {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                0.5 * (lo + hi)
            })
            .collect();
        let mut a_edges = Vec::with_capacity(na + 1);
        a_edges.push(0.0);
        for e in inner {
            let last = *a_edges.last().expect("not empty");
            // Keep edges strictly increasing (a double edge would make an empty cell).
            a_edges.push(if e > last { e } else { last + 1e-9 });
        }
        a_edges.push(1.0);
        let lookup = (0..LOOKUP)
            .map(|j| a_edges.partition_point(|&e| e <= j as f64 / LOOKUP as f64) as u32)
            .collect();
        Ok(Grid {
            domain,
            a_edges,
            nb,
            lookup,
        })
    }

    /// Cells on the a axis.
    pub fn na(&self) -> usize {
        self.a_edges.len() - 1
    }

    /// The probability of every cell (row-major: a index major) and which cells have pdf 0.
    pub fn probabilities(&self, pdf: &(dyn Fn(&Point) -> f64 + Sync)) -> (Vec<f64>, Vec<bool>) {
        let (probs, zero, _) = self.probabilities_with_error(pdf);
        (probs, zero)
    }

    /// [`Grid::probabilities`] and the sum of the cells' integration error estimates
    /// ([`adaptive_simpson_err`]): an estimate of the error of ∫pdf summed over the cells.
    /// The rows are integrated in parallel (each cell on its own, as before) and the errors
    /// summed in row-major order afterwards, so every figure is the serial loop's, bit for bit.
    pub fn probabilities_with_error(
        &self,
        pdf: &(dyn Fn(&Point) -> f64 + Sync),
    ) -> (Vec<f64>, Vec<bool>, f64) {
        use rayon::prelude::*;
        let rows: Vec<Vec<(f64, bool, f64)>> = (0..self.na())
            .into_par_iter()
            .map(|i| {
                (0..self.nb)
                    .map(|k| {
                        rect_probability(
                            pdf,
                            &self.domain,
                            (self.a_edges[i], self.a_edges[i + 1]),
                            (k as f64 / self.nb as f64, (k + 1) as f64 / self.nb as f64),
                            CELL_TOLERANCE,
                        )
                    })
                    .collect()
            })
            .collect();
        let mut probs = Vec::with_capacity(self.na() * self.nb);
        let mut zero = Vec::with_capacity(self.na() * self.nb);
        let mut error = 0.0;
        for (p, z, e) in rows.into_iter().flatten() {
            probs.push(p);
            zero.push(z || p == 0.0);
            error += e;
        }
        (probs, zero, error)
    }

    /// The probability of every cell (row-major) from exact rectangle probabilities, and
    /// which cells have probability 0.
    pub fn probabilities_exact(
        &self,
        prob: &dyn Fn((f64, f64), (f64, f64)) -> f64,
    ) -> (Vec<f64>, Vec<bool>) {
        let mut probs = Vec::with_capacity(self.na() * self.nb);
        for i in 0..self.na() {
            for k in 0..self.nb {
                probs.push(prob(
                    (self.a_edges[i], self.a_edges[i + 1]),
                    (k as f64 / self.nb as f64, (k + 1) as f64 / self.nb as f64),
                ));
            }
        }
        let zero = probs.iter().map(|&p| p <= 0.0).collect();
        (probs, zero)
    }

    /// Count a batch of points into `counts` (this grid's cells, row-major); returns the
    /// points outside the domain and the first of them. On spheres and the disk each point's
    /// azimuth fraction is written to `az` (one per point, outside ones too), for the PIT to
    /// reuse; elsewhere `az` is left empty. One tight loop per batch: nothing but the cell
    /// arithmetic between points, so consecutive points' work overlaps.
    pub fn count_batch(
        &self,
        pts: &[Point],
        counts: &mut [u32],
        az: &mut Vec<f64>,
    ) -> (u64, Option<Point>) {
        crate::cpu::vectorized(CountLoop {
            grid: self,
            pts,
            counts,
            az,
        })
    }

    /// [`Grid::count_batch`]'s loop.
    #[inline(always)]
    fn count_loop(
        grid: &Grid,
        pts: &[Point],
        counts: &mut [u32],
        az: &mut Vec<f64>,
    ) -> (u64, Option<Point>) {
        let mut outside = 0u64;
        let mut first = None;
        let finder = grid.finder();
        let domain = grid.domain;
        if domain.azimuthal() {
            az.clear();
            az.resize(pts.len(), 0.0);
            super::domain::azimuth_fractions(pts, az);
            // In blocks: first every point's chart and table indices (no branch, so the
            // loop runs on vectors), then the lookups and counts.
            const BLOCK: usize = 256;
            for (pb, zb) in pts.chunks(BLOCK).zip(az.chunks(BLOCK)) {
                let mut av = [0.0f64; BLOCK];
                let mut jv = [0u32; BLOCK];
                let mut kv = [0u32; BLOCK];
                let mut inside = [false; BLOCK];
                // One loop per domain (the domain a constant in each), so none holds a branch.
                let bufs = (&mut inside[..], &mut av[..], &mut jv[..], &mut kv[..]);
                match domain {
                    Domain::Sphere { z_min } => chart_slots(&finder, pb, zb, bufs, |p| {
                        Domain::Sphere { z_min }.azimuthal_a(p)
                    }),
                    Domain::Disk => {
                        chart_slots(&finder, pb, zb, bufs, |p| Domain::Disk.azimuthal_a(p))
                    }
                    _ => chart_slots(&finder, pb, zb, bufs, |p| domain.azimuthal_a(p)),
                }
                for (((p, &ok), &a), (&j, &k)) in
                    pb.iter().zip(&inside).zip(&av).zip(jv.iter().zip(&kv))
                {
                    if ok {
                        counts[finder.a_cell(a, j) * finder.nb + k as usize] += 1;
                    } else {
                        outside += 1;
                        first.get_or_insert(*p);
                    }
                }
            }
        } else {
            az.clear();
            for p in pts {
                match domain.chart(p) {
                    Some(ab) => counts[finder.cell(ab)] += 1,
                    None => {
                        outside += 1;
                        first.get_or_insert(*p);
                    }
                }
            }
        }
        (outside, first)
    }

    /// The cell index of a point, or `None` outside the domain.
    #[inline]
    pub fn cell(&self, p: &Point) -> Option<usize> {
        Some(self.cell_of_chart(self.domain.chart(p)?))
    }

    /// The cell index of chart coordinates (a, b) in [0, 1]².
    #[inline]
    pub fn cell_of_chart(&self, ab: (f64, f64)) -> usize {
        self.finder().cell(ab)
    }

    /// The grid's cell search with its tables borrowed.
    #[inline(always)]
    fn finder(&self) -> CellFinder<'_> {
        CellFinder {
            lookup: self.lookup[..]
                .try_into()
                .expect("the lookup table has LOOKUP entries"),
            edges: &self.a_edges,
            na: self.na(),
            nb: self.nb,
            nb_f: self.nb as f64,
        }
    }
}

/// [`Grid::cell_of_chart`]'s search with the grid's tables as slices and its sizes as
/// values. Why: in the counting loop, reached through `&Grid`, every table's address and
/// length was loaded again from memory at each point (the store of a count might have
/// changed them, as far as the compiler could tell); copied out once they stay in registers,
/// and the lookup table's fixed length drops its bounds check.
#[derive(Clone, Copy)]
struct CellFinder<'g> {
    lookup: &'g [u32; LOOKUP],
    edges: &'g [f64],
    na: usize,
    nb: usize,
    nb_f: f64,
}

impl CellFinder<'_> {
    /// The cell of (a, b): the number of a edges ≤ a (as `partition_point(|e| e <= a)`),
    /// from the table's start and a short scan (the edges are sorted), and b's uniform cell.
    #[inline(always)]
    fn cell(&self, (a, b): (f64, f64)) -> usize {
        self.a_cell(a, self.a_slot(a)) * self.nb + self.b_cell(b) as usize
    }

    /// The lookup table's entry for a: ⌊a·L⌋ clamped to [0, L − 1] (NaN: 0).
    #[inline(always)]
    fn a_slot(&self, a: f64) -> u32 {
        floor_index(a * LOOKUP as f64, (LOOKUP - 1) as f64)
    }

    /// b's cell: ⌊b·n_b⌋ clamped to [0, n_b − 1] (NaN: 0).
    #[inline(always)]
    fn b_cell(&self, b: f64) -> u32 {
        floor_index(b * self.nb_f, (self.nb - 1) as f64)
    }

    /// a's cell from its lookup entry `j`: the edges ≤ a counted from the table's start
    /// with a short scan.
    #[inline(always)]
    fn a_cell(&self, a: f64, j: u32) -> usize {
        let mut c = self.lookup[j as usize % LOOKUP] as usize;
        while c < self.edges.len() && self.edges[c] <= a {
            c += 1;
        }
        c.clamp(1, self.na) - 1
    }
}

/// The first phase of [`Grid::count_batch`]'s blocks on spheres and the disk: every point's
/// inside flag and chart a (`chart_a`), a's lookup entry and b's cell from the azimuth
/// fractions `az`, in one loop without a branch (it runs on vectors).
#[inline(always)]
fn chart_slots(
    finder: &CellFinder<'_>,
    pts: &[Point],
    az: &[f64],
    (inside, av, jv, kv): (&mut [bool], &mut [f64], &mut [u32], &mut [u32]),
    chart_a: impl Fn(&Point) -> (bool, f64),
) {
    for ((p, &b), ((ok, a), (j, k))) in pts.iter().zip(az).zip(
        inside
            .iter_mut()
            .zip(av.iter_mut())
            .zip(jv.iter_mut().zip(kv.iter_mut())),
    ) {
        let (o, x) = chart_a(p);
        *ok = o;
        *a = x;
        *j = finder.a_slot(x);
        *k = finder.b_cell(b);
    }
}

/// ⌊x⌋ clamped to [0, hi] (NaN: 0) for hi < 2^31, as `(x as usize).min(hi)` gives it, by
/// arithmetic that runs on vectors: clamped, floored, and read from the bits of ⌊x⌋ + 2^52
/// (exact for integers below 2^52, whose value then fills the low mantissa bits).
#[inline(always)]
fn floor_index(x: f64, hi: f64) -> u32 {
    const MAGIC: f64 = 4_503_599_627_370_496.0; // 2^52
    let v = x.max(0.0).min(hi).floor() + MAGIC;
    (v.to_bits() - MAGIC.to_bits()) as u32
}

/// [`Grid::count_batch`]'s loop, compiled for the CPU ([`crate::cpu::vectorized`]).
struct CountLoop<'a> {
    grid: &'a Grid,
    pts: &'a [Point],
    counts: &'a mut [u32],
    az: &'a mut Vec<f64>,
}

impl pulp::WithSimd for CountLoop<'_> {
    type Output = (u64, Option<Point>);
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        Grid::count_loop(self.grid, self.pts, self.counts, self.az)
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
    /// ∫pdf over the domain in one adaptive integration ([`normalization`], absolute
    /// tolerance [`NORMALIZATION_QUADRATURE`]), independent of the grid: what the
    /// normalization is judged on (`pdf_integral` when the cell probabilities were given).
    pub normalization_integral: f64,
    /// Its estimated error ([`adaptive_simpson_err`]; 0 when the cell probabilities were
    /// given).
    pub normalization_error: f64,
    /// Whether |∫pdf − 1| exceeds [`NORMALIZATION_TOLERANCE`] + 4 × its estimated error: the
    /// claimed pdf is not a density, and the test fails whatever the samples.
    pub not_normalized: bool,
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

impl Chi2Result {
    /// The standardized residual (O − E)/√E of every grid cell (row-major, before pooling;
    /// `None` where E = 0): what the heat map shows. Under the null each is approximately
    /// N(0, 1) when E is large, so the largest |r| of k cells exceeds 4.5 with probability
    /// ≈ k·6.8e-6 (1.4e-3 on 200 cells).
    pub fn residuals(&self) -> Vec<Option<f64>> {
        self.observed
            .iter()
            .zip(&self.expected)
            .map(|(&o, &e)| (e > 0.0).then(|| (o as f64 - e) / e.sqrt()))
            .collect()
    }

    /// The cell (index, row-major) of the largest |(O − E)/√E| and that residual.
    pub fn worst_residual(&self) -> Option<(usize, f64)> {
        self.residuals()
            .into_iter()
            .enumerate()
            .filter_map(|(i, r)| r.map(|r| (i, r)))
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
    }
}

/// Tolerance on the pdf's total integral, beyond its estimated integration error, before the
/// test fails for normalization: a pdf off by more than 1e-10 (plus 4 × the quadrature's own
/// error estimate, below 1e-11 for the smooth built-in pdfs) is not the density it claims
/// to be. A wrong constant is a bug in the pdf whatever n is, so this failure does not
/// depend on the samples (a pdf off by 1% is invisible to the chi-square below n ≈ 10^5).
pub const NORMALIZATION_TOLERANCE: f64 = 1e-10;

/// Absolute tolerance of the normalization integral ([`normalization`]).
pub const NORMALIZATION_QUADRATURE: f64 = 1e-12;

/// Strips of the chart's a axis the normalization integral is split into (so that a peaked
/// lobe's mass is found by the first estimates).
const NORMALIZATION_STRIPS: usize = 16;

/// ∫pdf over the whole domain and its estimated error: nested adaptive Simpson on the chart,
/// over [`NORMALIZATION_STRIPS`] strips in a, each to [`NORMALIZATION_QUADRATURE`] /
/// strips, so the requested total accuracy is 1e-12; the returned estimate is the sum of the
/// strips' ([`adaptive_simpson_err`]), below 3e-11 for every built-in pdf and ≈ 1e-14 for a
/// smooth user pdf. Costs about as much as a few grid cells. The strips are integrated in
/// parallel and summed in order afterwards (the serial loop's figures, bit for bit).
pub fn normalization(pdf: &(dyn Fn(&Point) -> f64 + Sync), domain: &Domain) -> (f64, f64) {
    use rayon::prelude::*;
    let k = NORMALIZATION_STRIPS;
    let tol = NORMALIZATION_QUADRATURE / k as f64;
    let strips: Vec<(f64, f64)> = (0..k)
        .into_par_iter()
        .map(|i| {
            let a = (i as f64 / k as f64, (i + 1) as f64 / k as f64);
            let (v, _, e) = rect_probability(pdf, domain, a, (0.0, 1.0), tol);
            (v, e)
        })
        .collect();
    strips
        .into_iter()
        .fold((0.0, 0.0), |(v, e), (dv, de)| (v + dv, e + de))
}

/// The chi-square test of a filled histogram against the pdf; the pdf's normalization is
/// judged on [`normalization`].
pub fn chi2_test(hist: &Histogram, pdf: &(dyn Fn(&Point) -> f64 + Sync)) -> Result<Chi2Result> {
    let (probs, zero) = hist.grid.probabilities(pdf);
    let norm = normalization(pdf, &hist.grid.domain);
    chi2_test_checked(hist, &probs, &zero, Some(norm))
}

/// The chi-square test of a filled histogram against cell probabilities already integrated
/// by [`Grid::probabilities`] (to test many samples on one grid without integrating again);
/// the probabilities are taken as exact for the normalization check.
pub fn chi2_test_with(hist: &Histogram, probs: &[f64], zero: &[bool]) -> Result<Chi2Result> {
    chi2_test_checked(hist, probs, zero, None)
}

/// [`chi2_test_with`], judging the normalization on `norm` = (∫pdf, its estimated error)
/// when given (from [`normalization`]), else on the cells' sum taken as exact.
pub fn chi2_test_checked(
    hist: &Histogram,
    probs: &[f64],
    zero: &[bool],
    norm: Option<(f64, f64)>,
) -> Result<Chi2Result> {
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
    let (norm_integral, norm_error) = norm.unwrap_or((integral, 0.0));
    let not_normalized = (norm_integral - 1.0).abs() > NORMALIZATION_TOLERANCE + 4.0 * norm_error;
    if not_normalized {
        notes.push(format!(
            "FAIL: the pdf integrates to {norm_integral:.12} (estimated quadrature error \
             {norm_error:.1e}) over the domain, not 1 within {NORMALIZATION_TOLERANCE:e} + \
             4 × that error: it is not a normalized density (expected counts use it as given)"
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
        normalization_integral: norm_integral,
        normalization_error: norm_error,
        not_normalized,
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

#[cfg(test)]
mod wide_tests {
    use super::*;

    /// [`floor_index`] is `(x as usize).min(hi)` (the saturating conversion) wherever the
    /// cell search uses it: x from a coordinate in [0, 1] times a table size, and the odd
    /// values around it (NaN, negative, ±0, integers and the floats just below them, values
    /// past hi, infinities).
    #[test]
    fn floor_index_is_the_saturating_conversion() {
        let mut xs = vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -1.0,
            -0.0,
            0.0,
            f64::MIN_POSITIVE,
            1e300,
        ];
        for k in 0..=40 {
            let v = k as f64;
            xs.extend([v, v.next_down(), v.next_up(), v + 0.5]);
        }
        for i in 0..100_000 {
            let u = (i as f64 * 0.618_033_988_749_895).fract();
            xs.extend([u * LOOKUP as f64, u * 36.0, u * 256.0]);
        }
        for hi in [0usize, 1, 35, 255, LOOKUP - 1] {
            for &x in &xs {
                assert_eq!(
                    floor_index(x, hi as f64) as usize,
                    (x as usize).min(hi),
                    "x = {x:e}, hi = {hi}"
                );
            }
        }
    }

    /// [`Grid::count_batch`] through `crate::cpu::vectorized` and its loop compiled for the
    /// baseline target give the same counts, azimuths and outside points, on a hemisphere
    /// (azimuthal chart) and on the square.
    #[test]
    fn wide_cell_counts_match_the_baseline() {
        let hemi = |p: &Point| {
            if p[2] >= 0.0 {
                p[2] / std::f64::consts::PI
            } else {
                0.0
            }
        };
        let square = |_: &Point| 1.0;
        type Pdf<'a> = &'a (dyn Fn(&Point) -> f64 + Sync);
        let cases: [(Pdf, Domain); 2] = [(&hemi, Domain::hemisphere()), (&square, Domain::Square)];
        for (pdf, domain) in cases {
            let grid = Grid::new(pdf, domain, 17, 23).expect("a grid");
            let pts: Vec<Point> = (0..20_000)
                .map(|i| {
                    let a = (i as f64 * 0.618_033_988_749_895).fract();
                    let b = (i as f64 * 0.414_213_562_373_095).fract();
                    match domain {
                        Domain::Square => [a, b, 0.0],
                        _ => {
                            let z = 2.0 * a - 0.1;
                            let r = (1.0 - z * z).max(0.0).sqrt();
                            let phi = std::f64::consts::TAU * b;
                            [r * phi.cos(), r * phi.sin(), z]
                        }
                    }
                })
                .collect();
            let cells = grid.na() * grid.nb;
            let (mut ca, mut cb) = (vec![0u32; cells], vec![0u32; cells]);
            let (mut aa, mut ab) = (Vec::new(), Vec::new());
            let wide = grid.count_batch(&pts, &mut ca, &mut aa);
            let base = Grid::count_loop(&grid, &pts, &mut cb, &mut ab);
            assert_eq!(ca, cb);
            assert_eq!(wide.0, base.0);
            assert_eq!(
                wide.1.map(|p| p.map(f64::to_bits)),
                base.1.map(|p| p.map(f64::to_bits))
            );
            let bits = |v: &[f64]| -> Vec<u64> { v.iter().map(|x| x.to_bits()).collect() };
            assert_eq!(bits(&aa), bits(&ab));
            // And every point is in the cell of the plain per-point chart and search.
            let mut cc = vec![0u32; cells];
            let mut out = 0u64;
            for p in &pts {
                match grid.cell(p) {
                    Some(c) => cc[c] += 1,
                    None => out += 1,
                }
            }
            assert_eq!(ca, cc);
            assert_eq!(wide.0, out);
        }
    }
}
