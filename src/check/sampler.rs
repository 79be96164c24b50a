//! Sampler checks: a Monte Carlo warp driven by the generator under test.
//!
//! **Defect detected**: a generator whose defects survive (or are amplified by) the warp a
//! renderer puts it through — e.g. a short-period or lattice-structured generator producing
//! directions that are not cosine-distributed — and, with a deliberately wrong control
//! sampler, a harness that cannot see a bad warp.
//!
//! * `sampler-ks`: n points of the sampler; each marginal through its exact CDF; the
//!   Kolmogorov–Smirnov D_n with the exact finite-n p-value; the marginals' two-sided
//!   p-values combined by Šidák's correction, uniform under the null (see [`crate::sampler::ks`] for the statistic, null law, accuracy and
//!   validity).
//! * `sampler-chi2`: the same points binned on the domain's chart with constant Jacobian,
//!   expected counts from the pdf integrated numerically, pooled to expected ≥ 5; Pearson's X²
//!   against χ²(cells − 1); a point where the pdf is zero fails at once (see
//!   [`crate::sampler::chi2`]).
//!
//! Both consume n × (uniforms per point) words. Invalid: n below 100 (an error). A finite
//! stream that runs out makes the check *not run*. Reference: the chapter's §4.2 (inverse
//! transform and KS against H(x)); Mann & Wald (1942) for the cell count.

use super::api::{Check, CheckInfo, CheckInput, SceneRole, boxed};
use super::params::CheckParams;
use crate::Result;
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::sampler::run::{SamplerOptions, run_sampler};
use crate::sampler::{self, Sampler};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[
    CheckInfo {
        id: "sampler-ks",
        description: "KS of a Monte Carlo warp's marginals (through their exact CDFs) with the \
                      generator driving the warp; exact finite-n p-value",
        params: "sampler=NAME[:key=value;…] (default cosine-hemisphere), n=N points (default 2^20)",
        build: |p| boxed(SamplerCheck::from_params("sampler-ks", p)),
        scene: SceneRole::PerSampler {
            unused: "the scene's materials do not use this sampler",
        },
    },
    CheckInfo {
        id: "sampler-chi2",
        description: "chi-square of a Monte Carlo warp's points on its domain (unit-Jacobian \
                      chart, pdf integrated per cell, zero-pdf samples fail)",
        params: "sampler=NAME[:key=value;…] (default cosine-hemisphere), n=N points (default 2^20)",
        build: |p| boxed(SamplerCheck::from_params("sampler-chi2", p)),
        scene: SceneRole::PerSampler {
            unused: "the scene's materials do not use this sampler",
        },
    },
];

/// Default points per sampler check.
pub const DEFAULT_N: u64 = 1 << 20;

/// A sampler check (KS or chi-square).
pub struct SamplerCheck {
    id: &'static str,
    spec: String,
    sampler: Box<dyn Sampler>,
    n: u64,
}

impl SamplerCheck {
    /// `sampler-ks` or `sampler-chi2` from parameters.
    pub fn from_params(id: &'static str, params: &CheckParams) -> Result<Self> {
        let spec = params.str_or("sampler", "cosine-hemisphere");
        let n = params.u64_or("n", DEFAULT_N)?;
        params.finish()?;
        let sampler = sampler::build(&spec)?;
        if n < sampler::chi2::MIN_SAMPLES {
            return Err(crate::Error::invalid(
                format!("check {id}: n"),
                format!("must be at least {}, got {n}", sampler::chi2::MIN_SAMPLES),
            ));
        }
        Ok(SamplerCheck {
            id,
            spec: sampler.name(),
            sampler,
            n,
        })
    }
}

impl Check for SamplerCheck {
    fn id(&self) -> &'static str {
        self.id
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("sampler".into(), self.spec.clone().into());
        m.insert("n".into(), self.n.into());
        m
    }

    fn cost_per_word(&self) -> u64 {
        60
    }

    fn words_needed(&self) -> u64 {
        self.n.saturating_mul(self.sampler.dimension() as u64)
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        // The warp reads the words as continuous uniforms: enough distinct values that the
        // grid does not show in the chart (a few-bit view would fail on its grid alone).
        let values = super::bits::continuous_values(self.n);
        if let Err(reason) = super::bits::Bits::fraction(&*input.generator, 0, values) {
            return Ok(Outcome::skipped(reason));
        }
        let ks = self.id == "sampler-ks";
        let opts = SamplerOptions {
            n: self.n,
            ks,
            chi2: !ks,
            bands: input.bands,
            resolution: None,
            ..Default::default()
        };
        let run = run_sampler(self.sampler.as_ref(), input.generator, input.seed, &opts)?;
        if let Some(reason) = &run.not_run {
            return Ok(Outcome::not_run(reason.clone(), run.words));
        }
        let mut o = if let Some(k) = &run.ks {
            let worst = k
                .marginals
                .iter()
                .max_by(|a, b| a.d.total_cmp(&b.d))
                .expect("a sampler has marginals");
            let mut o = Outcome::new(Verdict::Info)
                .with_p(k.p_value, &input.bands)
                .figure("sqrt_n_d_max", worst.sqrt_n_d);
            o.statistic = Some(Statistic {
                name: format!("D_n ({})", worst.name),
                value: worst.d,
            });
            for m in &k.marginals {
                o = o
                    .figure(&format!("d_n[{}]", m.name), m.d)
                    .figure(&format!("p[{}]", m.name), m.p_value);
            }
            o.note(format!(
                "p-value: the smallest of {} marginal two-sided KS p-values, Šidák-adjusted, \
                 halved onto the worst marginal's side",
                k.marginals.len()
            ))
        } else if let Some(c) = &run.chi2 {
            let mut o = Outcome::new(Verdict::Info).with_p(c.p_value, &input.bands);
            if c.zero_pdf_samples > 0 {
                o.verdict = Verdict::Fail;
            }
            if let Some(x) = c.statistic {
                o.statistic = Some(Statistic {
                    name: "chi2".into(),
                    value: x,
                });
            }
            let mut o = o
                .figure("df", c.df)
                .figure("cells", [c.cells.0, c.cells.1])
                .figure("pooled_cells", c.pooled_cells)
                .figure("pdf_integral", c.pdf_integral)
                .figure("zero_pdf_samples", c.zero_pdf_samples);
            for n in &c.notes {
                o = o.note(n.clone());
            }
            o
        } else {
            Outcome::new(Verdict::Info)
        };
        o.samples = run.words;
        Ok(o)
    }
}
