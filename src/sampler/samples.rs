//! Testing samples written by another program (a renderer's own warp) against a built-in's
//! pdf and marginals: the file is read once ([`super::file`]), then binned and sorted by the
//! same collectors as a built-in warp's points.

use super::Sampler;
use super::file::{self, Columns};
use super::run::{Collector, SamplerRun};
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
    let start = std::time::Instant::now();
    let points = file::read_samples(path, &s.domain(), columns)?;
    let mut col = Collector::with_resolution(s, points.len() as u64, ks, chi2, resolution)?;
    col.push(s, &points);
    let mut run = SamplerRun::new(s, format!("file:{}", path.display()), None);
    run.n = points.len() as u64;
    let (k, c) = col.finish(s)?;
    run.set_results(k, c, bands);
    run.seconds = start.elapsed().as_secs_f64();
    Ok(run)
}
