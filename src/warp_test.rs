//! Testing your own warp from `cargo test`.
//!
//! Give [`WarpTest`] a sampling closure (uniforms → point), the pdf it claims (with respect
//! to the domain's measure) and, optionally, marginal CDFs (point → F(x(point))); it draws
//! points from a seeded generator, runs the chi-square on the domain and the KS test of each
//! marginal, and returns a [`WarpResult`] whose [`WarpResult::assert_ok`] panics with a
//! readable report when a test fails.
//!
//! ```
//! use rngharness::sampler::Domain;
//! use rngharness::warp_test::WarpTest;
//! use std::f64::consts::PI;
//!
//! // A cosine-weighted hemisphere warp, as a renderer would write it.
//! let warp = |u: &[f64]| {
//!     let (r, phi) = (u[0].sqrt(), 2.0 * PI * u[1]);
//!     [r * phi.cos(), r * phi.sin(), (1.0 - u[0]).sqrt()]
//! };
//! let result = WarpTest::new(Domain::hemisphere(), warp, |p: &[f64; 3]| {
//!     if p[2] >= 0.0 { p[2] / PI } else { 0.0 }
//! })
//! .marginal("cos θ", "F = cos²θ", |p: &[f64; 3]| p[2] * p[2])
//! .samples(20_000)
//! .seed(7)
//! .run()
//! .unwrap();
//! result.assert_ok();
//!
//! // The same samples claimed to be uniform on the hemisphere: caught.
//! let wrong = WarpTest::new(Domain::hemisphere(), warp, |_p: &[f64; 3]| 0.5 / PI)
//!     .samples(20_000)
//!     .seed(7)
//!     .run()
//!     .unwrap();
//! assert!(!wrong.is_ok());
//! ```
//!
//! Judgement: the same bands as `rngharness sampler` and `run` ([`Bands::default`]): a test
//! is suspect when either tail of its p-value is below 1e-3 and fails below 1e-10, so a
//! correct warp fails a run (two tests, two tails each) with probability below 4e-10; a
//! claimed pdf whose integral over the domain is not 1 within 1e-10 (plus the quadrature's
//! stated error) fails whatever the samples ([`crate::sampler::chi2::NORMALIZATION_TOLERANCE`]).
//! A seed is fixed, so a given test either always passes or always fails. [`WarpTest::bands`]
//! sets other thresholds.

use crate::generator::seed::Seed;
use crate::outcome::Verdict;
use crate::sampler::core::{Kind, MarginalInfo, Sampler};
use crate::sampler::domain::{Domain, Point};
use crate::sampler::run::{Collector, SamplerRun, collect_points};
use crate::spec::GeneratorSpec;
use crate::stats::Bands;
use crate::{Error, Result};

type SampleFn<'a> = Box<dyn Fn(&[f64]) -> Point + Send + Sync + 'a>;
type PointFn<'a> = Box<dyn Fn(&Point) -> f64 + Send + Sync + 'a>;

/// A user's warp under test; see the [module docs](self).
pub struct WarpTest<'a> {
    name: String,
    domain: Domain,
    dimension: usize,
    sample: SampleFn<'a>,
    pdf: PointFn<'a>,
    marginals: Vec<(MarginalInfo, PointFn<'a>)>,
    n: u64,
    generator: String,
    seed: u64,
    bands: Bands,
}

impl<'a> WarpTest<'a> {
    /// A warp on `domain`: `sample` maps [`WarpTest::dimension`] uniforms (default 2) to a
    /// point; `pdf` is the density it claims with respect to the domain's measure.
    /// Defaults: 10^5 samples, MT19937 seeded with 5489, the command line's bands (suspect
    /// below 1e-3, fail below 1e-10 on either tail).
    pub fn new(
        domain: Domain,
        sample: impl Fn(&[f64]) -> Point + Send + Sync + 'a,
        pdf: impl Fn(&Point) -> f64 + Send + Sync + 'a,
    ) -> Self {
        WarpTest {
            name: "user warp".into(),
            domain,
            dimension: 2,
            sample: Box::new(sample),
            pdf: Box::new(pdf),
            marginals: Vec::new(),
            n: 100_000,
            generator: "mt19937".into(),
            seed: 5489,
            bands: Bands::default(),
        }
    }

    /// A name for messages.
    pub fn name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// Uniforms per point (default 2).
    pub fn dimension(mut self, d: usize) -> Self {
        self.dimension = d;
        self
    }

    /// A marginal with a known CDF: `pit` maps a point to F(x(point)) in [0, 1], e.g.
    /// `|p| p[2] * p[2]` for cos θ of a cosine lobe. `name` and `cdf` are for messages.
    pub fn marginal(
        mut self,
        name: &str,
        cdf: &str,
        pit: impl Fn(&Point) -> f64 + Send + Sync + 'a,
    ) -> Self {
        self.marginals
            .push((MarginalInfo::new(name, cdf), Box::new(pit)));
        self
    }

    /// Number of points (default 10^5; at least 100).
    pub fn samples(mut self, n: u64) -> Self {
        self.n = n;
        self
    }

    /// The generator spec (default `mt19937`).
    pub fn generator(mut self, spec: &str) -> Self {
        self.generator = spec.to_string();
        self
    }

    /// The generator's seed (default 5489).
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Verdict thresholds (default [`Bands::default`], as on the command line: suspect below
    /// 1e-3, fail below 1e-10, either tail).
    pub fn bands(mut self, bands: Bands) -> Self {
        self.bands = bands;
        self
    }

    /// Draw the points and run the tests. Errors: a bad generator spec, too few samples, a
    /// dimension of 0 or above 64, a pdf that integrates to 0.
    pub fn run(&self) -> Result<WarpResult> {
        if self.dimension == 0 || self.dimension > 64 {
            return Err(Error::invalid(
                "warp test: dimension",
                format!("must be in 1..=64, got {}", self.dimension),
            ));
        }
        if self.marginals.len() > 8 {
            return Err(Error::invalid("warp test: marginals", "at most 8"));
        }
        if self.n < crate::sampler::chi2::MIN_SAMPLES {
            return Err(Error::invalid(
                "warp test: samples",
                format!(
                    "too few for the test: got {}, need at least {}",
                    self.n,
                    crate::sampler::chi2::MIN_SAMPLES
                ),
            ));
        }
        let start = std::time::Instant::now();
        let mut g = GeneratorSpec::parse(&self.generator)?.build(Seed::Exact(self.seed))?;
        let mut col = Collector::new(self, self.n, !self.marginals.is_empty(), true)?;
        let (_, words) = collect_points(self, g.as_mut(), self.n, &mut col)?;
        let mut run = SamplerRun::new(self, g.name(), Some(self.seed));
        run.n = col.len();
        run.words = words;
        let (ks, chi2) = col.finish(self)?;
        run.set_results(ks, chi2, &self.bands);
        run.seconds = start.elapsed().as_secs_f64();
        Ok(WarpResult { run })
    }
}

impl Sampler for WarpTest<'_> {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn kind(&self) -> Kind {
        Kind::Warp
    }
    fn dimension(&self) -> usize {
        self.dimension
    }
    fn domain(&self) -> Domain {
        self.domain
    }
    fn sample(&self, u: &[f64]) -> Point {
        (self.sample)(u)
    }
    fn pdf(&self, p: &Point) -> f64 {
        (self.pdf)(p)
    }
    fn marginals(&self) -> Vec<MarginalInfo> {
        self.marginals.iter().map(|(m, _)| m.clone()).collect()
    }
    fn pit(&self, p: &Point, out: &mut [f64]) {
        for (o, (_, f)) in out.iter_mut().zip(&self.marginals) {
            let v = f(p);
            // A NaN would abort the KS with an error; map it to 0 so the test fails instead.
            *o = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
        }
    }
}

/// The result of a [`WarpTest`].
#[derive(Debug, Clone)]
pub struct WarpResult {
    /// Everything measured.
    pub run: SamplerRun,
}

impl WarpResult {
    /// True unless a test failed (a suspect result still passes: rerun with another seed).
    pub fn is_ok(&self) -> bool {
        !matches!(self.run.verdict(), Verdict::Fail | Verdict::NotRun { .. })
    }

    /// A readable report of both tests.
    pub fn summary(&self) -> String {
        self.run.summary()
    }

    /// Panic with the report unless [`WarpResult::is_ok`].
    #[track_caller]
    pub fn assert_ok(&self) {
        if !self.is_ok() {
            panic!(
                "the warp's samples do not follow its claimed pdf:\n{}",
                self.summary()
            );
        }
    }
}
