//! One pass over a sampler's points feeding both tests: the PIT columns for KS and the
//! histogram for the chi-square, O(n) memory for the columns (8 bytes per marginal per
//! point) and O(cells) for the histogram. The points come from a sampler driven by a
//! generator ([`run_sampler`]), or from anywhere else ([`Collector::push`]: files, closures).

use super::chi2::{self, Chi2Result, Grid, Histogram};
use super::ks::{self, KsResult};
use super::{Kind, MarginalInfo, Point, Sampler};
use crate::generator::Generator;
use crate::generator::draw::{Drawn, stream_uniforms};
use crate::outcome::Verdict;
use crate::stats::{Bands, PValue};
use crate::{Error, Result};
use serde::Serialize;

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
}

impl Default for SamplerOptions {
    fn default() -> Self {
        SamplerOptions {
            n: 1_000_000,
            ks: true,
            chi2: true,
            bands: Bands::default(),
        }
    }
}

/// Accumulates points for both tests.
pub struct Collector {
    marginals: Vec<MarginalInfo>,
    cols: Vec<Vec<f64>>,
    hist: Option<Histogram>,
    ks: bool,
}

impl Collector {
    /// A collector for about `n` points of `sampler` (n sizes the grid and the columns).
    pub fn new(sampler: &dyn Sampler, n: u64, ks: bool, chi2: bool) -> Result<Self> {
        let marginals = if ks { sampler.marginals() } else { Vec::new() };
        if marginals.len() > 8 {
            return Err(Error::invalid(
                format!("sampler {}", sampler.name()),
                "has more than 8 marginals",
            ));
        }
        let cap = usize::try_from(n).unwrap_or(usize::MAX).min(1 << 28);
        let cols = marginals.iter().map(|_| Vec::with_capacity(cap)).collect();
        let hist = if chi2 {
            let (na, nb) = chi2::cell_counts(n);
            let pdf = |p: &Point| sampler.pdf(p);
            Some(Histogram::new(Grid::new(&pdf, sampler.domain(), na, nb)?))
        } else {
            None
        };
        Ok(Collector {
            marginals,
            cols,
            hist,
            ks,
        })
    }

    /// Add a batch of points.
    pub fn push(&mut self, sampler: &dyn Sampler, pts: &[Point]) {
        if self.ks {
            sampler.pit_batch(pts, &mut self.cols);
        }
        if let Some(h) = &mut self.hist {
            for p in pts {
                h.add(p);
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

    /// Run the tests.
    pub fn finish(
        mut self,
        sampler: &dyn Sampler,
    ) -> Result<(Option<KsResult>, Option<Chi2Result>)> {
        let ks = if self.ks && !self.marginals.is_empty() {
            Some(ks::ks_columns(&mut self.cols, &self.marginals)?)
        } else {
            None
        };
        let chi2 = match &self.hist {
            Some(h) => {
                let pdf = |p: &Point| sampler.pdf(p);
                Some(chi2::chi2_test(h, &pdf)?)
            }
            None => None,
        };
        Ok((ks, chi2))
    }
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
            seconds: 0.0,
            not_run: None,
        }
    }

    /// Fill in test results and their verdicts.
    pub fn set_results(&mut self, ks: Option<KsResult>, chi2: Option<Chi2Result>, bands: &Bands) {
        let judge = |p: &PValue| Verdict::from_band(bands.classify(p));
        self.ks_verdict = ks.as_ref().map(|k| judge(&k.p_value));
        self.chi2_verdict = chi2.as_ref().map(|c| {
            if c.zero_pdf_samples > 0 {
                Verdict::Fail
            } else {
                judge(&c.p_value)
            }
        });
        self.ks = ks;
        self.chi2 = chi2;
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
        let vs: Vec<&Verdict> = [&self.ks_verdict, &self.chi2_verdict]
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
    let mut col = Collector::new(sampler, opts.n, opts.ks, opts.chi2)?;
    let (drawn, words) = stream_points(sampler, g, opts.n, |pts| col.push(sampler, pts))?;
    run.words = words;
    run.n = col.len();
    if let Some(o) = drawn.not_run_outcome() {
        if let Verdict::NotRun { reason } = o.verdict {
            run.not_run = Some(reason);
        }
        run.seconds = start.elapsed().as_secs_f64();
        return Ok(run);
    }
    let (ks, chi2) = col.finish(sampler)?;
    run.set_results(ks, chi2, &opts.bands);
    run.seconds = start.elapsed().as_secs_f64();
    Ok(run)
}
