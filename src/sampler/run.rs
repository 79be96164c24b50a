//! One pass over a sampler's points feeding both tests: the PIT columns for KS and the
//! histogram for the chi-square, O(n) memory for the columns (8 bytes per marginal per
//! point) and O(cells) for the histogram. The points come from a sampler driven by a
//! generator ([`run_sampler`]), or from anywhere else ([`Collector::push`]: files, closures).
//!
//! The pass is parallel: the generator (sequential by nature) fills the next chunk of
//! uniforms while the workers warp, transform, bin and KS-count the current one
//! ([`collect_points`]), so the points, their order and every count are those of a serial
//! pass. Each KS column is one store sized for the n points ([`super::store`]: a mapping in
//! huge pages when large), its ranges handed to the tasks, so a task writes its PIT values in
//! place (the pages are faulted in on both cores, nothing is copied), and the KS reads the
//! column in place ([`ks::ks_counted`]). (Counting the KS
//! buckets inside the pass, while the values are in cache, was tried: the 2 × 256 KiB
//! count tables evicted the tasks' scratch from L2, and it cost more than the separate
//! streaming pass.)

use super::chi2::{self, Chi2Result, Grid, Histogram};
use super::ks::{self, KsResult};
use super::store::Column;
use super::weight::{self, WeightResult, WeightTally};
use super::{Kind, MarginalInfo, Point, Sampler};
use crate::generator::Generator;
use crate::generator::draw::{Drawn, stream_uniforms};
use crate::outcome::Verdict;
use crate::stats::{Bands, PValue};
use crate::{Error, Result};
use serde::Serialize;
use std::borrow::Cow;

/// What to run.
#[derive(Debug, Clone, Copy)]
pub struct SamplerOptions {
    /// Points to draw.
    pub n: u64,
    /// Run the KS test of the marginals.
    pub ks: bool,
    /// Run the chi-square on the domain.
    pub chi2: bool,
    /// Verdict thresholds.
    pub bands: Bands,
    /// The chi-square grid (n_a, n_b); `None`: from n ([`chi2::cell_counts_for`]).
    pub resolution: Option<(usize, usize)>,
    /// The weight check's relative and absolute tolerances ([`Sampler::weighted`]
    /// samplers).
    pub weight_tolerance: (f64, f64),
}

impl Default for SamplerOptions {
    fn default() -> Self {
        SamplerOptions {
            n: 1_000_000,
            ks: true,
            chi2: true,
            bands: Bands::default(),
            resolution: None,
            weight_tolerance: (weight::RELATIVE_TOLERANCE, weight::ABSOLUTE_TOLERANCE),
        }
    }
}

/// Points a task of [`Collector`]'s parallel pass handles: large enough that the per-task
/// histogram (u32 counts) and its merge cost little, small enough that the scratch stays in
/// cache and that the two workers finish a chunk together (the one that also drew the next
/// chunk's uniforms takes fewer tasks).
pub const PART_POINTS: usize = 1 << 13;

/// What one task of the parallel pass collected.
struct Part {
    counts: Vec<u32>,
    outside: u64,
    first_outside: Option<Point>,
    weights: Option<WeightTally>,
}

impl Part {
    fn new(cells: usize, weights: Option<WeightTally>) -> Part {
        Part {
            counts: vec![0; cells],
            outside: 0,
            first_outside: None,
            weights,
        }
    }
}

/// Scratch of one task of the parallel pass: its points, their weights and azimuths.
#[derive(Default)]
struct Scratch {
    points: Vec<Point>,
    weights: Vec<f64>,
    az: Vec<f64>,
}

/// Accumulates points for both tests.
pub struct Collector {
    marginals: Vec<MarginalInfo>,
    /// Every KS column (in point order).
    cols: Vec<Column>,
    hist: Option<Histogram>,
    ks: bool,
    /// The weight check of a [`Sampler::weighted`] sampler whose f is known (an empty
    /// tally with the tolerances), and the points seen so far (the next point's index).
    weights: Option<WeightTally>,
    seen: u64,
}

impl Collector {
    /// A collector for about `n` points of `sampler` (n sizes the grid and the columns).
    pub fn new(sampler: &dyn Sampler, n: u64, ks: bool, chi2: bool) -> Result<Self> {
        Self::with_resolution(sampler, n, ks, chi2, None)
    }

    /// [`Collector::new`] with the chi-square grid given (`None`: from n).
    pub fn with_resolution(
        sampler: &dyn Sampler,
        n: u64,
        ks: bool,
        chi2: bool,
        resolution: Option<(usize, usize)>,
    ) -> Result<Self> {
        let marginals = if ks { sampler.marginals() } else { Vec::new() };
        if marginals.len() > 8 {
            return Err(Error::invalid(
                format!("sampler {}", sampler.name()),
                "has more than 8 marginals",
            ));
        }
        let cap = usize::try_from(n).unwrap_or(usize::MAX);
        let cols = marginals
            .iter()
            .map(|_| Column::with_capacity(cap))
            .collect();
        let hist = if chi2 {
            let (na, nb) =
                resolution.unwrap_or_else(|| chi2::cell_counts_for(n, &sampler.domain()));
            let pdf = |p: &Point| sampler.pdf(p);
            let grid = if sampler.chart_probability((0.0, 1.0), (0.0, 1.0)).is_some() {
                let prob = |a, b| sampler.chart_probability(a, b).unwrap_or(0.0);
                Grid::from_probability(&prob, sampler.domain(), na, nb)?
            } else {
                Grid::new(&pdf, sampler.domain(), na, nb)?
            };
            Some(Histogram::new(grid))
        } else {
            None
        };
        let weights = (sampler.weighted() && sampler.f_value(&[0.0, 0.0, 1.0]).is_some())
            .then(|| WeightTally::new(weight::RELATIVE_TOLERANCE, weight::ABSOLUTE_TOLERANCE));
        Ok(Collector {
            marginals,
            cols,
            hist,
            ks,
            weights,
            seen: 0,
        })
    }

    /// Set the weight check's tolerances (relative, absolute); no effect on an unweighted
    /// sampler.
    pub fn set_weight_tolerance(&mut self, rtol: f64, atol: f64) {
        if let Some(w) = &mut self.weights {
            *w = WeightTally::new(rtol, atol);
        }
    }

    /// The weight check's result ([`Sampler::weighted`] samplers whose f is known), with f
    /// described as the sampler describes it.
    pub fn weights(&self, sampler: &dyn Sampler) -> Option<WeightResult> {
        self.weights
            .as_ref()
            .map(|w| w.finish(&sampler.describe_f()))
    }

    /// Add a batch of points (PIT values and cells in parallel, [`PART_POINTS`] a task).
    pub fn push(&mut self, sampler: &dyn Sampler, pts: &[Point]) {
        self.absorb(sampler, pts.len(), |range, _buf| {
            (Cow::Borrowed(&pts[range]), None)
        });
    }

    /// Warp a batch of uniforms (consecutive groups of [`Sampler::dimension`]; a trailing
    /// partial group is ignored) and add the points: warping, PIT values and cells in one
    /// parallel pass over the batch, each task warping [`PART_POINTS`] points into a buffer
    /// of its own (no allocation per point). A weighted sampler's weights are drawn with the
    /// points and judged in the same pass.
    pub fn push_uniforms(&mut self, sampler: &dyn Sampler, u: &[f64]) {
        let d = sampler.dimension().max(1);
        let count = u.len() / d;
        let weighted = self.weights.is_some();
        self.absorb(sampler, count, |range, buf| {
            let src = &u[range.start * d..range.end * d];
            buf.points.clear();
            buf.points.resize(range.len(), [0.0; 3]);
            if weighted {
                buf.weights.clear();
                for (o, chunk) in buf.points.iter_mut().zip(src.chunks_exact(d)) {
                    let (p, w) = sampler.sample_weighted(chunk);
                    *o = p;
                    buf.weights.push(w);
                }
                (
                    Cow::Owned(std::mem::take(&mut buf.points)),
                    Some(std::mem::take(&mut buf.weights)),
                )
            } else {
                sampler.sample_batch(src, &mut buf.points);
                (Cow::Owned(std::mem::take(&mut buf.points)), None)
            }
        });
    }

    /// The parallel pass: `count` points, produced task by task by `points` (a range of
    /// point indices and a scratch buffer; with their weights for a weighted sampler), each
    /// task writing its PIT values, counts and weight tally into a part of its own; the
    /// parts are appended in order (so the columns are in point order, as sequential
    /// collection would leave them).
    fn absorb<'p, F>(&mut self, sampler: &dyn Sampler, count: usize, points: F)
    where
        F: Fn(std::ops::Range<usize>, &mut Scratch) -> (Cow<'p, [Point]>, Option<Vec<f64>>) + Sync,
    {
        use rayon::prelude::*;
        let m = if self.ks { self.cols.len() } else { 0 };
        let grid = self.hist.as_ref().map(|h| &h.grid);
        let cells = self.hist.as_ref().map_or(0, |h| h.counts.len());
        let tasks = count.div_ceil(PART_POINTS);
        let tally = self.weights;
        let seen = self.seen;
        let domain = sampler.domain();
        let azimuthal = domain.azimuthal();
        // Every task's ranges of the KS columns, in task order: the task writes its PIT
        // values straight into them.
        let mut ranges: Vec<Vec<&mut [f64]>> = (0..tasks).map(|_| Vec::with_capacity(m)).collect();
        for c in self.cols.iter_mut().take(m) {
            for (r, piece) in ranges.iter_mut().zip(c.reserve(count, PART_POINTS)) {
                r.push(piece);
            }
        }
        let parts: Vec<Part> = ranges
            .into_par_iter()
            .enumerate()
            .map_init(Scratch::default, |buf, (t, mut slices)| {
                let range = t * PART_POINTS..((t + 1) * PART_POINTS).min(count);
                let first = seen + range.start as u64;
                let (pts, ws) = points(range, buf);
                let mut part = Part::new(
                    if grid.is_some() { cells } else { 0 },
                    tally.map(|t| WeightTally::new(t.rtol(), t.atol())),
                );
                if let (Some(t), Some(ws)) = (&mut part.weights, &ws) {
                    for (i, (p, &w)) in pts.iter().zip(ws).enumerate() {
                        let f = sampler.f_value(p).unwrap_or(f64::NAN);
                        t.add(&domain, first + i as u64, p, w, f, sampler.pdf(p));
                    }
                }
                // The cells first: on spheres and the disk they need the azimuth, which
                // the PIT of a warp with an azimuthal marginal then reuses.
                let mut az = std::mem::take(&mut buf.az);
                az.clear();
                if let Some(g) = grid {
                    (part.outside, part.first_outside) =
                        g.count_batch(&pts, &mut part.counts, &mut az);
                } else if m > 0 && azimuthal {
                    // KS alone: the azimuths in one batch all the same (the vectorized
                    // form, not the per-point one inside the PIT).
                    az.resize(pts.len(), 0.0);
                    super::domain::azimuth_fractions(&pts, &mut az);
                }
                if m > 0 {
                    // The task's ranges of the columns, first touched here (in parallel).
                    let known = (azimuthal && az.len() == pts.len()).then_some(&az[..]);
                    sampler.pit_into(&pts, known, &mut slices);
                }
                buf.az = az;
                if let Cow::Owned(v) = pts {
                    buf.points = v;
                }
                if let Some(w) = ws {
                    buf.weights = w;
                }
                part
            })
            .collect();
        self.seen += count as u64;
        for c in self.cols.iter_mut().take(m) {
            c.commit(count);
        }
        for part in parts {
            if let Some(h) = &mut self.hist {
                for (a, b) in h.counts.iter_mut().zip(&part.counts) {
                    *a += u64::from(*b);
                }
                h.outside += part.outside;
                if h.first_outside.is_none() {
                    h.first_outside = part.first_outside;
                }
            }
            if let (Some(w), Some(pw)) = (&mut self.weights, &part.weights) {
                w.merge(pw);
            }
        }
    }

    /// Points collected.
    pub fn len(&self) -> u64 {
        match (&self.hist, self.cols.first()) {
            (Some(h), _) => h.total(),
            (None, Some(c)) => c.len() as u64,
            (None, None) => 0,
        }
    }

    /// Whether nothing was collected.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Run the tests: the KS of the columns and the chi-square's cell integrals side by side
    /// (`rayon::join`: the integrals are serial, the columns one a worker).
    pub fn finish(self, sampler: &dyn Sampler) -> Result<(Option<KsResult>, Option<Chi2Result>)> {
        let run_ks = self.ks && !self.marginals.is_empty();
        let (cols, marginals, hist) = (&self.cols, &self.marginals, &self.hist);
        let (ks, chi2) = rayon::join(
            || run_ks.then(|| ks_of_pieces(cols, marginals)).transpose(),
            || {
                hist.as_ref()
                    .map(|h| {
                        let pdf = |p: &Point| sampler.pdf(p);
                        match sampler.exact_normalization() {
                            Some(norm) => {
                                let prob = |a, b| sampler.chart_probability(a, b).unwrap_or(0.0);
                                let (probs, zero) = h.grid.probabilities_exact(&prob);
                                chi2::chi2_test_checked(h, &probs, &zero, Some(norm))
                            }
                            None => chi2::chi2_test(h, &pdf),
                        }
                    })
                    .transpose()
            },
        );
        Ok((ks?, chi2?))
    }
}

/// The KS test of every column from its pieces (the columns one a worker), bit for bit
/// [`ks::ks_columns`] of the whole columns.
fn ks_of_pieces(cols: &[Column], infos: &[MarginalInfo]) -> Result<KsResult> {
    use rayon::prelude::*;
    let marginals = cols
        .par_iter()
        .zip(infos.par_iter())
        .map(|(col, info)| {
            let mut count = vec![0u32; ks::KS_BUCKETS];
            let mut outside = false;
            let pieces = col.pieces();
            for p in &pieces {
                outside |= ks::count_buckets(p, &mut count);
            }
            ks::ks_counted(&pieces, &count, outside, &info.name, &info.cdf)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(KsResult {
        p_value: ks::combine_marginals(&marginals.iter().map(|m| m.p_value).collect::<Vec<_>>()),
        marginals,
    })
}

/// Warp the uniforms of `g` into points, `BATCH` at a time, and hand them to `f`; returns how
/// the stream ended and the words consumed.
pub fn stream_points(
    sampler: &dyn Sampler,
    g: &mut dyn Generator,
    n: u64,
    mut f: impl FnMut(&[Point]),
) -> Result<(Drawn, u64)> {
    let d = sampler.dimension().max(1);
    let words = n
        .checked_mul(d as u64)
        .ok_or_else(|| Error::invalid("sampler: n", "n × dimension overflows"))?;
    let mut pts = vec![[0.0; 3]; crate::generator::BATCH / d + 1];
    let mut carry: Vec<f64> = Vec::with_capacity(d);
    let mut consumed = 0u64;
    let drawn = stream_uniforms(g, words, |batch| {
        consumed += batch.len() as u64;
        let mut rest = batch;
        if !carry.is_empty() {
            let take = (d - carry.len()).min(rest.len());
            carry.extend_from_slice(&rest[..take]);
            rest = &rest[take..];
            if carry.len() == d {
                let p = sampler.sample(&carry);
                f(&[p]);
                carry.clear();
            }
        }
        let whole = rest.len() / d;
        sampler.sample_batch(&rest[..whole * d], &mut pts[..whole]);
        f(&pts[..whole]);
        carry.extend_from_slice(&rest[whole * d..]);
    })?;
    Ok((drawn, consumed))
}

/// Points of a chunk of [`collect_points`]: the uniforms of one chunk are warped, binned and
/// counted while the generator draws the next. A multiple of [`crate::generator::BATCH`],
/// so the generator is asked for exactly the batches [`stream_points`] asks for; a chunk's
/// uniforms (1 MiB at two a point) stay in the cache shared by the cores.
pub const CHUNK_POINTS: usize = 1 << 16;

/// Fill `buf` from `g` in requests of [`crate::generator::BATCH`] uniforms (as
/// [`stream_uniforms`] makes them); returns how many were written (fewer than `buf.len()`:
/// the stream ended).
fn fill_chunk(g: &mut dyn Generator, buf: &mut [f64]) -> usize {
    let mut done = 0;
    while done < buf.len() {
        let want = (buf.len() - done).min(crate::generator::BATCH);
        let got = g.fill_uniforms(&mut buf[done..done + want]);
        done += got;
        if got < want {
            break;
        }
    }
    done
}

/// Draw `n` points of `sampler` from `g` into `col`: the uniforms are drawn in order, a
/// chunk of [`CHUNK_POINTS`] points at a time (the generator being sequential), and while
/// the generator fills the next chunk the current one is warped, transformed and binned in
/// parallel ([`Collector::push_uniforms`]; `rayon::join`, so the thread that drew takes
/// its share of the tasks when done). The points and their order are those of
/// [`stream_points`]; returns how the stream ended and the words consumed.
pub fn collect_points(
    sampler: &dyn Sampler,
    g: &mut dyn Generator,
    n: u64,
    col: &mut Collector,
) -> Result<(Drawn, u64)> {
    let d = sampler.dimension().max(1);
    let words = n
        .checked_mul(d as u64)
        .ok_or_else(|| Error::invalid("sampler: n", "n × dimension overflows"))?;
    let chunk = (CHUNK_POINTS * d) as u64;
    let size = chunk.min(words) as usize;
    let (mut cur, mut next) = (vec![0.0; size], vec![0.0; size]);
    let mut done = 0u64;
    let want = chunk.min(words) as usize;
    let mut got = fill_chunk(g, &mut cur[..want]);
    done += got as u64;
    let mut ended = got < want;
    while got > 0 {
        if ended && let Some(e) = g.take_error() {
            return Err(e);
        }
        let want = if ended {
            0
        } else {
            chunk.min(words - done) as usize
        };
        let cur_batch = &cur[..got];
        let next_batch = &mut next[..want];
        let (got_next, ()) = rayon::join(
            || fill_chunk(g, next_batch),
            || col.push_uniforms(sampler, cur_batch),
        );
        done += got_next as u64;
        ended |= got_next < want;
        std::mem::swap(&mut cur, &mut next);
        got = got_next;
    }
    if ended && let Some(e) = g.take_error() {
        return Err(e);
    }
    let drawn = if ended {
        Drawn::Short {
            needed: words,
            had: done,
        }
    } else {
        Drawn::Complete
    };
    Ok((drawn, done))
}

/// The result of testing a sampler (built-in, external samples or a user's warp).
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct SamplerRun {
    /// The sampler (or the claimed pdf, for external samples).
    pub sampler: String,
    /// Warp or control.
    pub kind: Kind,
    /// Its domain.
    pub domain: String,
    /// The measure of its pdf.
    pub measure: String,
    /// Where the points came from: a generator spec or a file.
    pub source: String,
    /// The generator's seed, if any.
    pub seed: Option<u64>,
    /// Points tested.
    pub n: u64,
    /// Uniforms consumed.
    pub words: u64,
    /// The KS test of the marginals.
    pub ks: Option<KsResult>,
    /// Its verdict.
    pub ks_verdict: Option<Verdict>,
    /// The chi-square on the domain.
    pub chi2: Option<Chi2Result>,
    /// Its verdict.
    pub chi2_verdict: Option<Verdict>,
    /// The weight check of BSDF-style samples (w = f·|cos θ|/pdf), when the samples carry
    /// weights and f is known ([`super::weight`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<WeightResult>,
    /// Its verdict: FAIL on any weight out of tolerance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights_verdict: Option<Verdict>,
    /// Notes for the reader (weights read but not checked, …).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// Seconds spent sampling and testing.
    pub seconds: f64,
    /// Why the run did not complete, if it did not (a finite stream ran out).
    pub not_run: Option<String>,
}

impl SamplerRun {
    /// An empty result for `sampler` (no tests yet).
    pub fn new(sampler: &dyn Sampler, source: String, seed: Option<u64>) -> Self {
        let domain = sampler.domain();
        SamplerRun {
            sampler: sampler.name(),
            kind: sampler.kind(),
            domain: domain.describe(),
            measure: domain.measure().to_string(),
            source,
            seed,
            n: 0,
            words: 0,
            ks: None,
            ks_verdict: None,
            chi2: None,
            chi2_verdict: None,
            weights: None,
            weights_verdict: None,
            notes: Vec::new(),
            seconds: 0.0,
            not_run: None,
        }
    }

    /// Fill in test results and their verdicts.
    pub fn set_results(&mut self, ks: Option<KsResult>, chi2: Option<Chi2Result>, bands: &Bands) {
        let judge = |p: &PValue| Verdict::from_band(bands.classify(p));
        self.ks_verdict = ks.as_ref().map(|k| judge(&k.p_value));
        self.chi2_verdict = chi2.as_ref().map(|c| {
            if c.zero_pdf_samples > 0 || c.not_normalized {
                Verdict::Fail
            } else {
                judge(&c.p_value)
            }
        });
        self.ks = ks;
        self.chi2 = chi2;
    }

    /// Fill in the weight check and its verdict.
    pub fn set_weights(&mut self, w: Option<WeightResult>) {
        self.weights_verdict = w.as_ref().map(|w| {
            if w.passed() {
                Verdict::Pass
            } else {
                Verdict::Fail
            }
        });
        self.weights = w;
    }

    /// The p-values, by test name (`ks`, `chi2`).
    pub fn p_values(&self) -> Vec<(&'static str, PValue)> {
        let mut v = Vec::new();
        if let Some(k) = &self.ks {
            v.push(("ks", k.p_value));
        }
        if let Some(c) = &self.chi2 {
            v.push(("chi2", c.p_value));
        }
        v
    }

    /// The worst verdict: Fail if any test failed, then Suspect, then Pass; NotRun when the
    /// stream ran out.
    pub fn verdict(&self) -> Verdict {
        if let Some(r) = &self.not_run {
            return Verdict::NotRun { reason: r.clone() };
        }
        let vs: Vec<&Verdict> = [&self.ks_verdict, &self.chi2_verdict, &self.weights_verdict]
            .into_iter()
            .flatten()
            .collect();
        if vs.contains(&&Verdict::Fail) {
            Verdict::Fail
        } else if vs.contains(&&Verdict::Suspect) {
            Verdict::Suspect
        } else if vs.is_empty() {
            Verdict::Info
        } else {
            Verdict::Pass
        }
    }

    /// A few lines for the console.
    pub fn summary(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "sampler {} ({:?}) on {}, n = {}, source {}",
            self.sampler, self.kind, self.domain, self.n, self.source
        );
        if let Some(k) = &self.ks {
            for m in &k.marginals {
                let _ = writeln!(
                    s,
                    "  KS {:<14} D_n = {:.3e}  √n·D_n = {:.4}  p = {}  ({})",
                    m.name,
                    m.d,
                    m.sqrt_n_d,
                    format_p(&m.p_value),
                    m.cdf
                );
            }
            let _ = writeln!(
                s,
                "  KS (two-sided, Šidák over {} marginals): p = {}, 1 − p = {:.4e} → {}",
                k.marginals.len(),
                format_p(&k.p_value),
                k.p_value.one_minus_p(),
                self.ks_verdict.as_ref().map(|v| v.label()).unwrap_or("")
            );
        }
        if let Some(c) = &self.chi2 {
            let stat = c
                .statistic
                .map(|x| format!("{x:.2}"))
                .unwrap_or_else(|| "—".into());
            let _ = writeln!(
                s,
                "  chi-square: X² = {stat}, df = {} ({}×{} cells, {} pooled), p = {}, \
                 1 − p = {:.4e}, ∫pdf = {:.12}, zero-pdf samples {} → {}",
                c.df,
                c.cells.0,
                c.cells.1,
                c.pooled_cells,
                format_p(&c.p_value),
                c.p_value.one_minus_p(),
                c.pdf_integral,
                c.zero_pdf_samples,
                self.chi2_verdict.as_ref().map(|v| v.label()).unwrap_or("")
            );
            for note in &c.notes {
                let _ = writeln!(s, "    note: {note}");
            }
        }
        if let Some(w) = &self.weights {
            let _ = writeln!(
                s,
                "  {} → {}",
                w.line(),
                self.weights_verdict
                    .as_ref()
                    .map(|v| v.label())
                    .unwrap_or("")
            );
        }
        for n in &self.notes {
            let _ = writeln!(s, "  note: {n}");
        }
        if let Some(r) = &self.not_run {
            let _ = writeln!(s, "  NOT RUN: {r}");
        }
        let _ = writeln!(s, "  verdict: {}", self.verdict().label());
        s
    }
}

/// A p-value for the console: `1.234e-5`, or `10^-54888.7` below the `f64` range.
pub fn format_p(p: &PValue) -> String {
    let v = p.p();
    if v >= 1e-300 {
        format!("{v:.4e}")
    } else if p.ln_p().is_finite() {
        format!("10^{:.1}", p.log10_p())
    } else {
        "0".into()
    }
}

/// Draw `opts.n` points of `sampler` from `g` and run the requested tests in one pass.
/// A finite stream that runs out gives a run marked *not run*, never a pass.
pub fn run_sampler(
    sampler: &dyn Sampler,
    g: &mut dyn Generator,
    seed: Option<u64>,
    opts: &SamplerOptions,
) -> Result<SamplerRun> {
    let start = std::time::Instant::now();
    if opts.n < chi2::MIN_SAMPLES && opts.chi2 {
        return Err(Error::invalid(
            "sampler: n",
            format!(
                "too few samples for the chi-square: got {}, need at least {}",
                opts.n,
                chi2::MIN_SAMPLES
            ),
        ));
    }
    if opts.n == 0 {
        return Err(Error::invalid("sampler: n", "must be at least 1"));
    }
    let mut run = SamplerRun::new(sampler, g.name(), seed);
    let mut col = Collector::with_resolution(sampler, opts.n, opts.ks, opts.chi2, opts.resolution)?;
    col.set_weight_tolerance(opts.weight_tolerance.0, opts.weight_tolerance.1);
    let (drawn, words) = collect_points(sampler, g, opts.n, &mut col)?;
    run.words = words;
    run.n = col.len();
    if let Some(o) = drawn.not_run_outcome() {
        if let Verdict::NotRun { reason } = o.verdict {
            run.not_run = Some(reason);
        }
        run.seconds = start.elapsed().as_secs_f64();
        return Ok(run);
    }
    let weights = col.weights(sampler);
    let (ks, chi2) = col.finish(sampler)?;
    run.set_results(ks, chi2, &opts.bands);
    run.set_weights(weights);
    run.seconds = start.elapsed().as_secs_f64();
    Ok(run)
}
