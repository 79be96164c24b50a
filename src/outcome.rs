//! What a test found: the [`Verdict`], the [`Statistic`] and the [`Outcome`] that carries
//! them with the p-value, named figures and notes.
//!
//! These are the low-level result types shared by the battery's checks ([`crate::check`]),
//! the sampler runs ([`crate::sampler`]) and the reports ([`crate::report`]); they live here,
//! outside the battery, so that samplers and reports need nothing from it. A statistical
//! failure is an outcome with [`Verdict::Fail`], never an `Err` — `Err` means the test could
//! not run.

use crate::stats::{Band, Bands, PValue};
use crate::tally::Tally;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The verdict of one check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Verdict {
    /// Nothing wrong was found.
    Pass,
    /// Outside the pass band: worth replicating with fresh seeds.
    Suspect,
    /// A defect was found.
    Fail,
    /// Not applicable, or left out by the plan.
    Skipped {
        /// Why.
        reason: String,
    },
    /// Could not run to the end, e.g. a finite stream had too few words. Never a pass.
    NotRun {
        /// Why, with the numbers (words needed and had).
        reason: String,
    },
    /// Figures only, no judgement.
    Info,
    /// The check failed to run (bad parameters, an unreadable stream).
    Error {
        /// The error message.
        message: String,
    },
}

impl Verdict {
    /// From a p-value band.
    pub fn from_band(b: Band) -> Self {
        match b {
            Band::Pass => Verdict::Pass,
            Band::Suspect => Verdict::Suspect,
            Band::Fail => Verdict::Fail,
        }
    }

    /// The short label used in tables.
    pub fn label(&self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Suspect => "suspect",
            Verdict::Fail => "FAIL",
            Verdict::Skipped { .. } => "skipped",
            Verdict::NotRun { .. } => "not run",
            Verdict::Info => "info",
            Verdict::Error { .. } => "ERROR",
        }
    }
}

/// A named test statistic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Statistic {
    /// Its name (`D_n`, `chi2`, `period` …).
    pub name: String,
    /// Its value.
    pub value: f64,
}

/// What a check found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Outcome {
    /// The test statistic, if the check has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub statistic: Option<Statistic>,
    /// The p-value, if the check has one (both tails kept).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_value: Option<PValue>,
    /// The verdict.
    pub verdict: Verdict,
    /// Named figures (exact integers stay exact: u128 values are JSON numbers).
    pub figures: BTreeMap<String, serde_json::Value>,
    /// Words consumed from the generator.
    pub samples: u64,
    /// Remarks for the reader.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// The additive counts behind the result, kept by a shard of a sharded run so that
    /// `merge` can add them up and judge the sum once (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tally: Option<Tally>,
}

impl Outcome {
    /// An outcome with a verdict and nothing else yet.
    pub fn new(verdict: Verdict) -> Self {
        Outcome {
            statistic: None,
            p_value: None,
            verdict,
            figures: BTreeMap::new(),
            samples: 0,
            notes: Vec::new(),
            tally: None,
        }
    }

    /// A skipped check.
    pub fn skipped(reason: impl Into<String>) -> Self {
        Outcome::new(Verdict::Skipped {
            reason: reason.into(),
        })
    }

    /// A check that ran out of words: never a pass.
    pub fn not_run(reason: impl Into<String>, samples: u64) -> Self {
        let mut o = Outcome::new(Verdict::NotRun {
            reason: reason.into(),
        });
        o.samples = samples;
        o
    }

    /// Add a figure.
    pub fn figure(mut self, name: &str, value: impl Serialize) -> Self {
        self.figures.insert(
            name.to_string(),
            serde_json::to_value(value).unwrap_or(serde_json::Value::Null),
        );
        self
    }

    /// Add a note.
    pub fn note(mut self, text: impl Into<String>) -> Self {
        self.notes.push(text.into());
        self
    }

    /// Set the verdict from a p-value and bands.
    pub fn with_p(mut self, p: PValue, bands: &Bands) -> Self {
        self.verdict = Verdict::from_band(bands.classify(&p));
        self.p_value = Some(p);
        self
    }
}
