//! The weight check of BSDF-style samples: a renderer's BSDF sampler returns a direction ω
//! *and* a weight w = f(ω)·|cos θ|/pdf(ω), and a wrong weight (a forgotten Jacobian, a pdf
//! of the half vector used for the direction) biases every image while the directions
//! themselves pass every distribution test.
//!
//! **Check**: given f (from the sampler itself for the built-in adapters of
//! [`super::bsdf`], or `--f-expr` for samples from a file) and the claimed pdf, every sample's
//! expected weight is e = f(ω)·|cos θ|/pdf(ω) on spheres (cos θ = z, the normal being +z) and
//! e = f(p)/pdf(p) on the other domains; the sample *mismatches* when its weight w is not
//! finite or |w − e| > rtol·|e| + atol. A sample where the pdf is 0 is not judged here (the
//! chi-square fails it as impossible).
//!
//! **Not statistical**: the rule compares numbers, so it has no false-alarm rate beyond
//! rounding. The default tolerances (rtol = [`RELATIVE_TOLERANCE`], atol =
//! [`ABSOLUTE_TOLERANCE`]) leave room for weights computed in single precision (relative
//! error ~1e-6 after a few operations, 6e-8 from printing a float with 9 digits) and still
//! see a factor as small as 1.001; the verdict is FAIL on any mismatch.

use super::domain::{Domain, Point};
use serde::Serialize;

/// Default relative tolerance of a weight (see the [module docs](self)).
pub const RELATIVE_TOLERANCE: f64 = 1e-4;

/// Default absolute tolerance of a weight, for weights near 0 (grazing directions, where
/// f·cos θ vanishes).
pub const ABSOLUTE_TOLERANCE: f64 = 1e-6;

/// The expected weight f·|cos θ|/pdf at `p` (f/pdf off the sphere), or `None` where the pdf
/// is not positive (no weight is defined there).
#[inline]
pub fn expected_weight(domain: &Domain, f: f64, pdf: f64, p: &Point) -> Option<f64> {
    if pdf.is_nan() || pdf <= 0.0 {
        return None;
    }
    let cos = match domain {
        Domain::Sphere { .. } => p[2].abs(),
        _ => 1.0,
    };
    Some(f * cos / pdf)
}

/// One sample whose weight is not the expected one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct WeightMismatch {
    /// The sample's index (0-based, in file or drawing order).
    pub index: u64,
    /// Its point.
    pub point: [f64; 3],
    /// The weight the sampler returned.
    pub weight: f64,
    /// f·|cos θ|/pdf there.
    pub expected: f64,
}

/// Running totals of the weight check (mergeable: tasks of a parallel pass keep their own).
#[derive(Debug, Clone, Copy)]
pub struct WeightTally {
    rtol: f64,
    atol: f64,
    checked: u64,
    skipped: u64,
    mismatches: u64,
    first: Option<WeightMismatch>,
    worst_ratio: f64,
    worst: Option<WeightMismatch>,
}

impl WeightTally {
    /// An empty tally with tolerances `rtol`, `atol`.
    pub fn new(rtol: f64, atol: f64) -> Self {
        WeightTally {
            rtol,
            atol,
            checked: 0,
            skipped: 0,
            mismatches: 0,
            first: None,
            worst_ratio: 0.0,
            worst: None,
        }
    }

    /// The relative tolerance.
    pub fn rtol(&self) -> f64 {
        self.rtol
    }

    /// The absolute tolerance.
    pub fn atol(&self) -> f64 {
        self.atol
    }

    /// Judge sample `index` at `p` with weight `w`, f = `f` and claimed pdf `pdf`.
    #[inline]
    pub fn add(&mut self, domain: &Domain, index: u64, p: &Point, w: f64, f: f64, pdf: f64) {
        let Some(e) = expected_weight(domain, f, pdf, p) else {
            self.skipped += 1;
            return;
        };
        self.checked += 1;
        let bound = self.rtol * e.abs() + self.atol;
        let ratio = if w.is_finite() && e.is_finite() {
            (w - e).abs() / bound
        } else {
            f64::INFINITY
        };
        let m = WeightMismatch {
            index,
            point: *p,
            weight: w,
            expected: e,
        };
        if ratio > self.worst_ratio || self.worst.is_none() {
            self.worst_ratio = ratio;
            self.worst = Some(m);
        }
        if ratio.is_nan() || ratio > 1.0 {
            self.mismatches += 1;
            if self.first.is_none_or(|f| index < f.index) {
                self.first = Some(m);
            }
        }
    }

    /// Add another tally's totals (its samples come after or before this one's: the first
    /// mismatch is the one of smallest index).
    pub fn merge(&mut self, o: &WeightTally) {
        self.checked += o.checked;
        self.skipped += o.skipped;
        self.mismatches += o.mismatches;
        if let Some(f) = o.first
            && self.first.is_none_or(|s| f.index < s.index)
        {
            self.first = Some(f);
        }
        if o.worst.is_some() && (self.worst.is_none() || o.worst_ratio > self.worst_ratio) {
            self.worst_ratio = o.worst_ratio;
            self.worst = o.worst;
        }
    }

    /// The result, f described by `f` (for the report).
    pub fn finish(&self, f: &str) -> WeightResult {
        WeightResult {
            f: f.to_string(),
            rule: "w = f·|cos θ|/pdf on spheres (f/pdf elsewhere), |w − e| ≤ rtol·|e| + atol"
                .into(),
            rtol: self.rtol,
            atol: self.atol,
            checked: self.checked,
            skipped_zero_pdf: self.skipped,
            mismatches: self.mismatches,
            worst_error_ratio: self.worst_ratio,
            first_mismatch: self.first,
            worst: self.worst,
        }
    }
}

/// What the weight check found.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct WeightResult {
    /// The f the weights were checked against (`--f-expr`, or the built-in's BSDF).
    pub f: String,
    /// The rule.
    pub rule: String,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Samples whose weight was judged.
    pub checked: u64,
    /// Samples where the pdf is 0 (no weight is defined; the chi-square fails them).
    pub skipped_zero_pdf: u64,
    /// Samples whose weight is off (or not finite).
    pub mismatches: u64,
    /// The largest |w − e|/(rtol·|e| + atol) (≤ 1 passes; infinite for a non-finite weight).
    pub worst_error_ratio: f64,
    /// The first sample that mismatched.
    pub first_mismatch: Option<WeightMismatch>,
    /// The sample of the largest error ratio.
    pub worst: Option<WeightMismatch>,
}

impl WeightResult {
    /// Whether every weight is within tolerance (and at least one was judged).
    pub fn passed(&self) -> bool {
        self.mismatches == 0 && self.checked > 0
    }

    /// One line for the console.
    pub fn line(&self) -> String {
        let worst = match &self.first_mismatch {
            Some(m) => format!(
                "; first at sample {} {:?}: w = {:.6e}, f·cos/pdf = {:.6e}",
                m.index, m.point, m.weight, m.expected
            ),
            None => String::new(),
        };
        format!(
            "weights (f = {}): {} checked, {} off by more than {:e}·|e| + {:e}, worst error \
             ratio {:.3e}{worst}",
            self.f, self.checked, self.mismatches, self.rtol, self.atol, self.worst_error_ratio
        )
    }
}

/// Check the weights `ws` of the points `pts` against f and the claimed pdf on `domain`, in
/// parallel; indices are positions in `pts`.
pub fn check_weights(
    pts: &[Point],
    ws: &[f64],
    f: &(dyn Fn(&Point) -> f64 + Sync),
    pdf: &(dyn Fn(&Point) -> f64 + Sync),
    domain: &Domain,
    (rtol, atol): (f64, f64),
) -> WeightTally {
    use rayon::prelude::*;
    const PART: usize = 1 << 15;
    pts.par_chunks(PART)
        .zip(ws.par_chunks(PART))
        .enumerate()
        .map(|(k, (p, w))| {
            let mut t = WeightTally::new(rtol, atol);
            for (i, (p, &w)) in p.iter().zip(w).enumerate() {
                t.add(domain, (k * PART + i) as u64, p, w, f(p), pdf(p));
            }
            t
        })
        .reduce(
            || WeightTally::new(rtol, atol),
            |mut a, b| {
                a.merge(&b);
                a
            },
        )
}
