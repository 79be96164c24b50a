//! Testing samples written by another program (a renderer's own warp) against a built-in's
//! pdf and marginals: the file is read once ([`super::file`]), then binned and sorted by the
//! same collectors as a built-in warp's points.

use super::Sampler;
use super::file::{self, Columns};
use super::run::{Collector, SamplerRun};
use super::weight;
use crate::Result;
use crate::stats::Bands;
use std::path::Path;

/// Test samples from a file against a built-in's pdf and marginals.
pub fn test_file(path: &Path, pdf: &str, columns: Columns, bands: &Bands) -> Result<SamplerRun> {
    let s = super::build(pdf)?;
    test_points_file(path, s.as_ref(), columns, bands, true, true)
}

/// [`test_file`] with a sampler already built and a choice of tests (KS, chi-square).
pub fn test_points_file(
    path: &Path,
    s: &dyn Sampler,
    columns: Columns,
    bands: &Bands,
    ks: bool,
    chi2: bool,
) -> Result<SamplerRun> {
    test_points_file_at(path, s, columns, bands, ks, chi2, None)
}

/// [`test_points_file`] with the chi-square grid given (`None`: from n).
pub fn test_points_file_at(
    path: &Path,
    s: &dyn Sampler,
    columns: Columns,
    bands: &Bands,
    ks: bool,
    chi2: bool,
    resolution: Option<(usize, usize)>,
) -> Result<SamplerRun> {
    let weights = Weights::default();
    test_weighted_file(path, s, columns, bands, ks, chi2, resolution, &weights)
}

/// A function of a point, shared across the threads of the weight check.
pub type PointFn<'a> = &'a (dyn Fn(&super::Point) -> f64 + Sync);

/// How a file's weights are read and checked.
pub struct Weights<'a> {
    /// Every row ends in a weight (a text header ending in `w` or `weight` says so too).
    pub weighted: bool,
    /// The f the weights must be f·|cos θ|/pdf of, and its description; `None`: the claimed
    /// law's own ([`Sampler::f_value`]), if it has one.
    pub f: Option<(PointFn<'a>, String)>,
    /// Relative and absolute tolerance ([`super::weight`]).
    pub tolerance: (f64, f64),
}

impl Default for Weights<'_> {
    fn default() -> Self {
        Weights {
            weighted: false,
            f: None,
            tolerance: (weight::RELATIVE_TOLERANCE, weight::ABSOLUTE_TOLERANCE),
        }
    }
}

/// [`test_points_file_at`] with weights: the law of the points as before, and, when the
/// file has weights and f is known (given, or the claimed built-in's), the weight check.
/// Weights without a known f are noted as not checked.
#[allow(clippy::too_many_arguments)]
pub fn test_weighted_file(
    path: &Path,
    s: &dyn Sampler,
    columns: Columns,
    bands: &Bands,
    ks: bool,
    chi2: bool,
    resolution: Option<(usize, usize)>,
    w: &Weights,
) -> Result<SamplerRun> {
    let start = std::time::Instant::now();
    let domain = s.domain();
    let samples = file::read_weighted_samples(path, &domain, columns, w.weighted)?;
    let points = &samples.points;
    let mut col = Collector::with_resolution(s, points.len() as u64, ks, chi2, resolution)?;
    col.push(s, points);
    let mut run = SamplerRun::new(s, format!("file:{}", path.display()), None);
    run.n = points.len() as u64;
    let own = |p: &super::Point| s.f_value(p).unwrap_or(f64::NAN);
    let f: Option<(PointFn, String)> = match &w.f {
        Some((f, name)) => Some((*f, name.clone())),
        None if s.f_value(&[0.0, 0.0, 1.0]).is_some() => Some((&own, s.describe_f())),
        None => None,
    };
    match (&samples.weights, f) {
        (Some(ws), Some((f, name))) => {
            let pdf = |p: &super::Point| s.pdf(p);
            let t = weight::check_weights(points, ws, f, &pdf, &domain, w.tolerance);
            run.set_weights(Some(t.finish(&name)));
        }
        (Some(_), None) => run.notes.push(
            "the samples carry weights, but they are not checked: no f is known (give \
             --f-expr EXPR, or a --pdf whose f is known)"
                .into(),
        ),
        (None, Some((_, name))) if w.f.is_some() => {
            return Err(crate::Error::invalid(
                "--f-expr",
                format!(
                    "f = {name} is given but {} has no weight column (a header ending in `w`, \
                     or --weighted)",
                    path.display()
                ),
            ));
        }
        (None, _) => {}
    }
    let (k, c) = col.finish(s)?;
    run.set_results(k, c, bands);
    run.seconds = start.elapsed().as_secs_f64();
    Ok(run)
}
