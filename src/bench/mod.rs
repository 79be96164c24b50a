//! Run time against error on estimators with known answers.
//!
//! A *configuration* is a generator and a sampling strategy on one scene
//! ([`scenes`]). For each configuration the bench traces `n` paths for doubling `n`
//! (`min_samples`, 2·`min_samples`, … ≤ `max_samples`), each `n` on `seeds` independent
//! streams, and compares the estimates with the exact value:
//!
//! * **bias** = mean of the estimates − exact, with its standard error s/√S (s the sample
//!   standard deviation of the S estimates); `bias_z` = bias / standard error;
//! * **variance** = s², the variance of one estimate at that `n`;
//! * **RMSE** = √(mean of (estimate − exact)²);
//! * **time** = mean wall time of one estimate (generator construction excluded);
//! * **efficiency** = 1/(MSE × time), the usual figure of merit: it does not depend on `n`
//!   for an unbiased estimator, and higher is better. Per point as measured; per
//!   configuration from n·MSE pooled over the points and the time per path over all runs.
//!
//! **Slope**: the least-squares fit of ln RMSE against ln n over all points; −1/2 for an
//! unbiased Monte Carlo estimator, towards 0 when a bias dominates. Its standard error comes
//! from the residuals. With S seeds the relative error of one RMSE is about 1/√(2S) (12.5 %
//! at S = 32, for estimates whose error is near normal), so over 9–11 doublings the slope's
//! standard error is about 0.015–0.02.
//!
//! **Equal time**: the budget T is the smallest of the configurations' largest mean times,
//! so that every configuration reached it; each configuration's error at T is its RMSE
//! interpolated (log-log) at the sample count it can afford in T, n_T = T × its throughput.
//!
//! A configuration whose estimates do not vary beyond rounding (cosine sampling in the
//! furnace at fixed depth: its path weight is constant) is marked `zero_variance`; it has no
//! slope and an infinite efficiency (reported as null).
//!
//! Determinism: every (configuration, n, seed) gets its own stream seeded by
//! [`derive_seed`](crate::generator::draw::derive_seed)(run seed, key), so every number except the
//! timings depends only on the run seed, not on threads or on which other configurations ran.

pub mod estimators;
pub mod noise;
pub mod picture;

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

pub use estimators::{Estimator, Strategy};

use crate::generator::Seed;
use crate::outcome::Verdict;
use crate::spec::GeneratorSpec;
use crate::{Error, Result};

/// The default generators.
pub const DEFAULT_GENERATORS: &[&str] = &["mt19937", "pcg32", "minstd", "randu"];

/// Largest accepted `max_samples` (2^32 paths per estimate).
pub const MAX_SAMPLES_LIMIT: u64 = 1 << 32;

/// Relative spread (standard deviation / |exact|) below which a configuration counts as
/// zero-variance: rounding in the path weight gives ~1e−16; any real randomness gives far
/// more than 1e−12.
pub const ZERO_VARIANCE_REL: f64 = 1e-12;

/// What to run.
#[derive(Debug, Clone)]
pub struct BenchConfig {
    /// The scene.
    pub scene: Estimator,
    /// Generator specs.
    pub generators: Vec<String>,
    /// Strategies (empty: all that apply to the scene).
    pub strategies: Vec<Strategy>,
    /// Independent seeds per point.
    pub seeds: usize,
    /// Smallest sample count.
    pub min_samples: u64,
    /// Largest sample count.
    pub max_samples: u64,
    /// Run seed.
    pub seed: u64,
}

impl BenchConfig {
    /// The default bench of `scene`: the default generators, all its strategies, 32 seeds,
    /// 16 … 16384 samples, seed 1.
    pub fn new(scene: Estimator) -> Self {
        BenchConfig {
            scene,
            generators: DEFAULT_GENERATORS.iter().map(|s| s.to_string()).collect(),
            strategies: Vec::new(),
            seeds: 32,
            min_samples: 16,
            max_samples: 1 << 14,
            seed: 1,
        }
    }

    /// The doubling sample counts.
    pub fn sample_counts(&self) -> Vec<u64> {
        let mut v = Vec::new();
        let mut n = self.min_samples;
        while n <= self.max_samples {
            v.push(n);
            n *= 2;
        }
        v
    }

    fn validate(&self) -> Result<()> {
        if self.seeds < 2 {
            return Err(Error::invalid(
                "bench --seeds",
                format!(
                    "needs at least 2 seeds for a standard error, got {}",
                    self.seeds
                ),
            ));
        }
        if self.min_samples == 0 {
            return Err(Error::invalid(
                "bench --min-samples",
                "must be at least 1, got 0",
            ));
        }
        if self.max_samples == 0 {
            return Err(Error::invalid(
                "bench --max-samples",
                "must be at least 1, got 0",
            ));
        }
        if self.max_samples < self.min_samples {
            return Err(Error::invalid(
                "bench --max-samples",
                format!(
                    "must be at least --min-samples ({}), got {}",
                    self.min_samples, self.max_samples
                ),
            ));
        }
        if self.max_samples > MAX_SAMPLES_LIMIT {
            return Err(Error::invalid(
                "bench --max-samples",
                format!("must be at most 2^32, got {}", self.max_samples),
            ));
        }
        if self.generators.is_empty() {
            return Err(Error::invalid("bench --gen", "give at least one generator"));
        }
        Ok(())
    }
}

/// One (configuration, sample count) point.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct Point {
    /// Paths per estimate.
    pub samples: u64,
    /// Mean of the estimates.
    pub mean: f64,
    /// Mean − exact.
    pub bias: f64,
    /// Standard error of the bias, s/√S.
    pub bias_se: f64,
    /// Sample variance of one estimate.
    pub variance: f64,
    /// Root mean square error against the exact value.
    pub rmse: f64,
    /// Mean wall time of one estimate, seconds.
    pub time_s: f64,
    /// 1/(MSE × time); null when MSE or time is 0.
    pub efficiency: Option<f64>,
    /// Paths per second.
    pub paths_per_s: f64,
}

/// The error each configuration reaches within a common time budget.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct EqualTime {
    /// The budget, seconds.
    pub budget_s: f64,
    /// Paths affordable in the budget at the configuration's throughput.
    pub samples: f64,
    /// RMSE interpolated (log-log) at that many paths; extrapolated along the fitted slope
    /// outside the measured range.
    pub rmse: f64,
    /// Whether `samples` was outside the measured range.
    pub extrapolated: bool,
}

/// The results of one configuration.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct ConfigResult {
    /// Generator spec (canonical).
    pub generator: String,
    /// Strategy name.
    pub strategy: String,
    /// Exact value.
    pub exact: f64,
    /// Fitted slope of ln RMSE against ln n; null for zero-variance configurations.
    pub slope: Option<f64>,
    /// Standard error of the slope (from the residuals); null with fewer than 3 points.
    pub slope_se: Option<f64>,
    /// Bias at the largest sample count.
    pub bias: f64,
    /// Its standard error.
    pub bias_se: f64,
    /// bias / bias_se; null when the standard error is 0.
    pub bias_z: Option<f64>,
    /// Efficiency 1/(MSE × time) from n × MSE pooled over all points and the configuration's
    /// time per path (null: infinite, i.e. zero variance, or unmeasurable).
    pub efficiency: Option<f64>,
    /// Paths per second over all runs of the configuration.
    pub paths_per_s: f64,
    /// Whether the estimates do not vary beyond rounding ([`ZERO_VARIANCE_REL`]).
    pub zero_variance: bool,
    /// Error at the common time budget.
    pub equal_time: Option<EqualTime>,
    /// Every point.
    pub points: Vec<Point>,
    /// Pass or fail by the bias gate (`bench_exit` of the run layer's policy sets it; `None`
    /// until judged).
    pub verdict: Option<Verdict>,
}

/// The bench's report; this struct is its JSON schema.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct BenchReport {
    /// Estimator name.
    pub scene: String,
    /// What the scene is and its exact value.
    pub scene_description: String,
    /// Run seed.
    pub seed: u64,
    /// Seeds per point.
    pub seeds: usize,
    /// The sample counts.
    pub sample_counts: Vec<u64>,
    /// How the slope, bias and efficiency are defined.
    pub method: String,
    /// The common time budget of the equal-time comparison, seconds.
    pub equal_time_budget_s: Option<f64>,
    /// Total wall time of the bench, seconds.
    pub wall_s: f64,
    /// One entry per configuration.
    pub configs: Vec<ConfigResult>,
    /// The rule the verdicts follow, in words (set with them).
    pub gate: Option<String>,
}

/// Progress of a bench, in paths.
pub trait BenchProgress: Sync {
    /// Called with the total number of paths before the first run.
    fn start(&self, _total: u64) {}
    /// Called after each run with its number of paths.
    fn advance(&self, _paths: u64) {}
}

/// No progress display.
pub struct NoBenchProgress;
impl BenchProgress for NoBenchProgress {}

/// Run the bench.
///
/// Errors: invalid sizes, an unknown generator or strategy, a strategy that does not apply
/// to the scene, a generator seed that cannot be used.
pub fn run(cfg: &BenchConfig, progress: &dyn BenchProgress) -> Result<BenchReport> {
    cfg.validate()?;
    let scene = cfg.scene;
    let strategies: Vec<Strategy> = if cfg.strategies.is_empty() {
        scene.strategies().to_vec()
    } else {
        cfg.strategies.clone()
    };
    for s in &strategies {
        if !scene.strategies().contains(s) {
            let ok: Vec<&str> = scene.strategies().iter().map(|s| s.name()).collect();
            return Err(Error::invalid(
                "bench --strategy",
                format!(
                    "`{}` does not apply to scene `{}`; it takes: {}",
                    s.name(),
                    scene.name(),
                    ok.join(", ")
                ),
            ));
        }
    }
    let mut specs = Vec::new();
    for g in &cfg.generators {
        let spec = GeneratorSpec::parse(g)?;
        // Fail early on a spec that cannot be built.
        spec.build(Seed::Derived(1))?;
        specs.push(spec);
    }
    let counts = cfg.sample_counts();
    // Configurations are interleaved (the innermost loop), so that a burst of load on the
    // machine slows all of them alike instead of one configuration's whole block.
    let mut jobs = Vec::new();
    for (ni, &n) in counts.iter().enumerate() {
        for k in 0..cfg.seeds {
            for (gi, spec) in specs.iter().enumerate() {
                for (si, st) in strategies.iter().enumerate() {
                    let key = format!(
                        "bench/{}/{}/{}/n={n}/seed={k}",
                        scene.name(),
                        spec.canonical(),
                        st.name()
                    );
                    jobs.push((
                        gi,
                        si,
                        ni,
                        n,
                        crate::generator::draw::derive_seed(cfg.seed, &key),
                    ));
                }
            }
        }
    }
    let total: u64 = jobs.iter().map(|j| j.3).sum();
    progress.start(total);
    let t0 = Instant::now();
    let results: Vec<Result<(f64, f64)>> = jobs
        .par_iter()
        .map(|&(gi, si, _, n, seed)| {
            let mut g = specs[gi].build(Seed::Derived(seed))?;
            let start = Instant::now();
            let e = estimators::estimate(scene, strategies[si], g.as_mut(), n)?;
            let dt = start.elapsed().as_secs_f64();
            progress.advance(n);
            Ok((e, dt))
        })
        .collect();
    let wall_s = t0.elapsed().as_secs_f64();
    let mut est = vec![vec![vec![Vec::new(); counts.len()]; strategies.len()]; specs.len()];
    for (job, r) in jobs.iter().zip(results) {
        est[job.0][job.1][job.2].push(r?);
    }
    let mut configs = Vec::new();
    for (gi, spec) in specs.iter().enumerate() {
        for (si, st) in strategies.iter().enumerate() {
            let exact = scene.exact(*st);
            let points: Vec<Point> = counts
                .iter()
                .zip(&est[gi][si])
                .map(|(&n, runs)| point(n, exact, runs))
                .collect();
            configs.push(summarise(spec.canonical(), st.name(), exact, points));
        }
    }
    let budget = equal_time(&mut configs);
    Ok(BenchReport {
        scene: scene.name().into(),
        scene_description: scene.describe(),
        seed: cfg.seed,
        seeds: cfg.seeds,
        sample_counts: counts,
        method: "per point: S independent estimates of n paths; bias = mean - exact \
                 (se = sd/sqrt(S)); rmse = sqrt(mean (e - exact)^2); efficiency = \
                 1/(rmse^2 * mean time); slope = least-squares slope of ln rmse on ln n; \
                 equal time: rmse interpolated at n = budget * paths_per_s"
            .into(),
        equal_time_budget_s: budget,
        wall_s,
        configs,
        gate: None,
    })
}

fn point(n: u64, exact: f64, runs: &[(f64, f64)]) -> Point {
    let s = runs.len() as f64;
    let mean = runs.iter().map(|r| r.0).sum::<f64>() / s;
    let variance = runs.iter().map(|r| (r.0 - mean).powi(2)).sum::<f64>() / (s - 1.0);
    let mse = runs.iter().map(|r| (r.0 - exact).powi(2)).sum::<f64>() / s;
    let time_s = runs.iter().map(|r| r.1).sum::<f64>() / s;
    let efficiency = (mse > 0.0 && time_s > 0.0).then(|| 1.0 / (mse * time_s));
    Point {
        samples: n,
        mean,
        bias: mean - exact,
        bias_se: (variance / s).sqrt(),
        variance,
        rmse: mse.sqrt(),
        time_s,
        efficiency,
        paths_per_s: if time_s > 0.0 { n as f64 / time_s } else { 0.0 },
    }
}

/// Least-squares slope of y on x and its standard error (None with < 3 points).
fn fit(xy: &[(f64, f64)]) -> Option<(f64, Option<f64>)> {
    let k = xy.len() as f64;
    if xy.len() < 2 {
        return None;
    }
    let mx = xy.iter().map(|p| p.0).sum::<f64>() / k;
    let my = xy.iter().map(|p| p.1).sum::<f64>() / k;
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if sxx == 0.0 {
        return None;
    }
    let b = sxy / sxx;
    let se = (xy.len() >= 3).then(|| {
        let rss: f64 = xy.iter().map(|p| (p.1 - my - b * (p.0 - mx)).powi(2)).sum();
        (rss / (k - 2.0) / sxx).sqrt()
    });
    Some((b, se))
}

fn summarise(generator: String, strategy: &str, exact: f64, points: Vec<Point>) -> ConfigResult {
    let zero_variance = points
        .iter()
        .all(|p| p.variance.sqrt() <= ZERO_VARIANCE_REL * exact.abs().max(1e-300));
    let (slope, slope_se) = if zero_variance {
        (None, None)
    } else {
        let xy: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.rmse > 0.0)
            .map(|p| ((p.samples as f64).ln(), p.rmse.ln()))
            .collect();
        match fit(&xy) {
            Some((b, se)) => (Some(b), se),
            None => (None, None),
        }
    };
    let last = points.last().expect("at least one sample count");
    let total_paths: f64 = points.iter().map(|p| p.samples as f64).sum();
    let total_time: f64 = points.iter().map(|p| p.time_s).sum();
    // n × MSE, pooled over the points: constant in n for an unbiased estimator, so pooling
    // gives the efficiency 1/(MSE × time) with the noise of all points instead of one.
    let nmse = points
        .iter()
        .map(|p| p.samples as f64 * p.rmse * p.rmse)
        .sum::<f64>()
        / points.len() as f64;
    ConfigResult {
        generator,
        strategy: strategy.into(),
        exact,
        slope,
        slope_se,
        bias: last.bias,
        bias_se: last.bias_se,
        bias_z: (last.bias_se > 0.0).then(|| last.bias / last.bias_se),
        efficiency: if zero_variance || nmse <= 0.0 || total_time <= 0.0 {
            None
        } else {
            Some(total_paths / (nmse * total_time))
        },
        paths_per_s: if total_time > 0.0 {
            total_paths / total_time
        } else {
            0.0
        },
        zero_variance,
        equal_time: None,
        points,
        verdict: None,
    }
}

/// Fill each configuration's equal-time figure; returns the budget.
fn equal_time(configs: &mut [ConfigResult]) -> Option<f64> {
    let budget = configs
        .iter()
        .filter_map(|c| c.points.last().map(|p| p.time_s))
        .filter(|t| *t > 0.0)
        .fold(f64::INFINITY, f64::min);
    if !budget.is_finite() {
        return None;
    }
    for c in configs.iter_mut() {
        if c.paths_per_s <= 0.0 {
            continue;
        }
        let n = budget * c.paths_per_s;
        if c.zero_variance {
            let worst = c.points.iter().map(|p| p.rmse).fold(0.0, f64::max);
            c.equal_time = Some(EqualTime {
                budget_s: budget,
                samples: n,
                rmse: worst,
                extrapolated: false,
            });
            continue;
        }
        let pts: Vec<(f64, f64)> = c
            .points
            .iter()
            .map(|p| ((p.samples as f64).ln(), p.rmse.max(f64::MIN_POSITIVE).ln()))
            .collect();
        let x = n.ln();
        let slope = c.slope.unwrap_or(0.0);
        let (first, last) = (pts[0], pts[pts.len() - 1]);
        let (y, extrapolated) = if x <= first.0 {
            (first.1 + slope * (x - first.0), x < first.0)
        } else if x >= last.0 {
            (last.1 + slope * (x - last.0), x > last.0)
        } else {
            let i = pts.iter().position(|p| p.0 >= x).expect("inside the range");
            let (a, b) = (pts[i - 1], pts[i]);
            (a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0), false)
        };
        c.equal_time = Some(EqualTime {
            budget_s: budget,
            samples: n,
            rmse: y.exp(),
            extrapolated,
        });
    }
    Some(budget)
}

/// Every point as CSV (one row per configuration and sample count).
pub fn to_csv(r: &BenchReport) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let e = |e: csv::Error| Error::Other(format!("csv: {e}"));
    w.write_record([
        "scene",
        "generator",
        "strategy",
        "samples",
        "exact",
        "mean",
        "bias",
        "bias_se",
        "variance",
        "rmse",
        "time_s",
        "efficiency",
        "paths_per_s",
    ])
    .map_err(e)?;
    for c in &r.configs {
        for p in &c.points {
            w.write_record([
                r.scene.clone(),
                c.generator.clone(),
                c.strategy.clone(),
                p.samples.to_string(),
                c.exact.to_string(),
                p.mean.to_string(),
                p.bias.to_string(),
                p.bias_se.to_string(),
                p.variance.to_string(),
                p.rmse.to_string(),
                p.time_s.to_string(),
                p.efficiency.map(|v| v.to_string()).unwrap_or_default(),
                p.paths_per_s.to_string(),
            ])
            .map_err(e)?;
        }
    }
    let bytes = w
        .into_inner()
        .map_err(|e| Error::Other(format!("csv: {e}")))?;
    String::from_utf8(bytes).map_err(|e| Error::Other(format!("csv: {e}")))
}

/// The two log-log plots: (error against samples, error against time), as SVG. Zero-variance
/// configurations are left out (their error is rounding); a dashed n^(−1/2) guide is drawn
/// through the first configuration's first point.
pub fn to_svg(r: &BenchReport) -> Result<(String, String)> {
    use crate::report::plots::{Series, series};
    let shown: Vec<&ConfigResult> = r.configs.iter().filter(|c| !c.zero_variance).collect();
    let omitted = r.configs.len() - shown.len();
    let note = if omitted > 0 {
        format!(" ({omitted} zero-variance omitted)")
    } else {
        String::new()
    };
    let make = |by_time: bool| -> Result<String> {
        let mut all: Vec<(String, Vec<(f64, f64)>)> = shown
            .iter()
            .map(|c| {
                let pts = c
                    .points
                    .iter()
                    .filter(|p| p.rmse > 0.0 && (!by_time || p.time_s > 0.0))
                    .map(|p| {
                        let x = if by_time { p.time_s } else { p.samples as f64 };
                        (x, p.rmse)
                    })
                    .collect();
                (format!("{} {}", c.generator, c.strategy), pts)
            })
            .collect();
        let mut references = Vec::new();
        if let Some((_, first)) = all.iter().find(|s| s.1.len() >= 2) {
            let (x0, y0) = first[0];
            let x1 = first[first.len() - 1].0;
            references.push((
                "slope −½ (Monte Carlo rate)".to_string(),
                vec![(x0, y0), (x1, y0 * (x1 / x0).powf(-0.5))],
            ));
        }
        all.extend(references.iter().cloned());
        let xs = all.iter().flat_map(|s| s.1.iter().map(|p| p.0));
        let ys = all.iter().flat_map(|s| s.1.iter().map(|p| p.1));
        let (xmin, xmax) = xs.fold((f64::INFINITY, 0f64), |a, x| (a.0.min(x), a.1.max(x)));
        let (ymin, ymax) = ys.fold((f64::INFINITY, 0f64), |a, y| (a.0.min(y), a.1.max(y)));
        let (xmin, xmax, ymin, ymax) = if xmin.is_finite() && xmax > 0.0 {
            (xmin / 1.5, xmax * 1.5, ymin / 1.5, ymax * 1.5)
        } else {
            (1.0, 10.0, 1.0, 10.0)
        };
        series(&Series {
            title: format!(
                "{}: RMSE against {}{note}",
                r.scene,
                if by_time { "time" } else { "samples" }
            ),
            x_label: if by_time {
                "wall time per estimate (s)".into()
            } else {
                "paths per estimate".into()
            },
            y_label: "RMSE".into(),
            x_range: (xmin, xmax),
            y_range: (ymin, ymax),
            log_log: true,
            series: all[..all.len() - references.len()].to_vec(),
            guides: Vec::new(),
            references,
        })
    };
    Ok((make(false)?, make(true)?))
}

/// A console summary table.
pub fn summary_text(r: &BenchReport) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "bench {} (seed {}, {} seeds, n = {}..{}): {}",
        r.scene,
        r.seed,
        r.seeds,
        r.sample_counts.first().unwrap_or(&0),
        r.sample_counts.last().unwrap_or(&0),
        r.scene_description
    );
    let _ = writeln!(
        s,
        "{:<14} {:<11} {:>8} {:>11} {:>10} {:>8} {:>11} {:>12} {:>11}  verdict",
        "generator",
        "strategy",
        "slope",
        "bias",
        "bias_se",
        "z",
        "efficiency",
        "eq-time rmse",
        "paths/s/thread"
    );
    let opt = |v: Option<f64>, p: usize| v.map_or("-".to_string(), |v| format!("{v:.p$}"));
    for c in &r.configs {
        let _ = writeln!(
            s,
            "{:<14} {:<11} {:>8} {:>11.3e} {:>10.2e} {:>8} {:>11} {:>12} {:>11.3e}  {}",
            c.generator,
            c.strategy,
            if c.zero_variance {
                "zero-var".into()
            } else {
                opt(c.slope, 3)
            },
            c.bias,
            c.bias_se,
            opt(c.bias_z, 1),
            c.efficiency.map_or(
                if c.zero_variance { "inf" } else { "-" }.into(),
                |v| format!("{v:.3e}")
            ),
            c.equal_time
                .as_ref()
                .map_or("-".into(), |e| format!("{:.3e}", e.rmse)),
            c.paths_per_s,
            c.verdict.as_ref().map_or("-", Verdict::label)
        );
    }
    if let Some(b) = r.equal_time_budget_s {
        let _ = writeln!(
            s,
            "equal-time budget: {b:.3e} s per estimate; wall {:.2} s",
            r.wall_s
        );
    }
    if let Some(g) = &r.gate {
        let _ = writeln!(s, "gate: {g}");
    }
    s
}
