//! Checks: one test each. [`Check::run`] returns an [`Outcome`]; a statistical failure is an
//! outcome with [`Verdict::Fail`], never an `Err` — `Err` means the check could not run.
//!
//! Streams: every check of a seedable generator gets a *fresh* generator seeded from
//! (run seed, check id) by [`derive_seed`], so a result does not depend on which other checks
//! ran or in what order. A finite stream (file, stdin, command) cannot be reseeded or
//! rewound: its checks read consecutive, disjoint stretches of it in plan order, and a check
//! that finds too few words left says so ([`Verdict::NotRun`]), never passing.

pub mod battery;
pub mod chi_square;
pub mod classic;
pub mod collision;
pub mod cycle;
pub mod ks;
pub mod lattice;
pub mod linear;
pub mod params;
pub mod period;
pub mod sampler;
pub mod second_level;
pub mod serial;

pub use battery::{Battery, BatteryOptions};
pub use params::CheckParams;

// Compatibility re-exports: the outcome types and the drawing helpers moved out of the
// battery (to `crate::outcome` and `crate::generator::draw`).
pub use crate::generator::draw::{Drawn, StreamNeed, derive_seed, stream_uniforms, stream_words};
pub use crate::outcome::{Outcome, Statistic, Verdict};

use crate::generator::{Generator, GeneratorSpec};
use crate::stats::Bands;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// What a check is given to run.
pub struct CheckInput<'a> {
    /// The generator's spec.
    pub spec: &'a GeneratorSpec,
    /// The generator to draw from.
    pub generator: &'a mut dyn Generator,
    /// The seed the generator was built with (`None` for a finite stream).
    pub seed: Option<u64>,
    /// The most words any check of this run draws: the run's sample budget, for rules such
    /// as "use at most √period samples".
    pub run_samples: u64,
    /// Verdict thresholds.
    pub bands: Bands,
    /// Progress reporting.
    pub progress: &'a dyn Progress,
}

/// Progress of a long check (a bar on a terminal, nothing otherwise).
pub trait Progress: Sync {
    /// Start a phase of `total` units.
    fn start(&self, message: &str, total: u64);
    /// Set the units done.
    fn set(&self, done: u64);
    /// End the phase.
    fn finish(&self);
}

/// Progress that shows nothing.
pub struct NoProgress;
impl Progress for NoProgress {
    fn start(&self, _: &str, _: u64) {}
    fn set(&self, _: u64) {}
    fn finish(&self) {}
}

/// One test.
pub trait Check: Send + Sync {
    /// The check's id (its catalog name), e.g. `period`.
    fn id(&self) -> &'static str;

    /// The key its derived seed comes from: the id and the parameters, so two instances of
    /// one check with different parameters in a profile draw unrelated streams.
    fn seed_key(&self) -> String {
        let params = self.params();
        if params.is_empty() {
            self.id().to_string()
        } else {
            format!(
                "{}:{}",
                self.id(),
                serde_json::to_string(&params).unwrap_or_default()
            )
        }
    }

    /// Its parameters, as recorded in the report.
    fn params(&self) -> BTreeMap<String, serde_json::Value>;

    /// Where its words come from.
    fn stream(&self) -> StreamNeed {
        StreamNeed::Fresh
    }

    /// The most words it will draw (for the run's sample budget), if known.
    fn words_needed(&self) -> u64 {
        0
    }

    /// Run the check.
    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome>;
}

/// A catalog entry.
#[derive(Debug, Clone, Copy)]
pub struct CheckInfo {
    /// The id used in `--check` and profiles.
    pub id: &'static str,
    /// One line for `rngharness list`.
    pub description: &'static str,
    /// The parameters it accepts.
    pub params: &'static str,
}

/// The checks of the period family, with one-line descriptions.
pub const PERIOD_CATALOG: &[CheckInfo] = &[
    CheckInfo {
        id: "period",
        description: "exact period of an LCG from its seed (φ(m), λ(m), order of a, Hull–Dobell), \
                      against the run's sample budget (use at most √period samples)",
        params: "samples=N (planned draws; default: the run's largest check)",
    },
    CheckInfo {
        id: "cycle",
        description: "empirical cycle detection: Brent's method on a small state, or a repeated \
                      window in a stream; confirms the exact period where one is known",
        params: "budget=N (steps or words; default 2^24), window=W (stream words; default 8)",
    },
];

/// A family of checks: its catalog and its builder (`None`: not one of its ids).
type Family = (
    &'static [CheckInfo],
    fn(&str, &CheckParams) -> Option<Result<Box<dyn Check>>>,
);

fn build_period_family(id: &str, params: &CheckParams) -> Option<Result<Box<dyn Check>>> {
    match id {
        "period" => Some(period::PeriodCheck::from_params(params).map(|c| Box::new(c) as _)),
        "cycle" => Some(cycle::CycleCheck::from_params(params).map(|c| Box::new(c) as _)),
        _ => None,
    }
}

/// Every family, in catalog order.
const FAMILIES: &[Family] = &[
    (PERIOD_CATALOG, build_period_family),
    (lattice::CATALOG, lattice::build),
    (ks::CATALOG, ks::build),
    (chi_square::CATALOG, chi_square::build),
    (serial::CATALOG, serial::build),
    (classic::CATALOG, classic::build),
    (collision::CATALOG, collision::build),
    (linear::CATALOG, linear::build),
    (second_level::CATALOG, second_level::build),
    (sampler::CATALOG, sampler::build),
];

/// Every check, with a one-line description.
pub fn catalog() -> Vec<CheckInfo> {
    FAMILIES
        .iter()
        .flat_map(|(c, _)| c.iter().copied())
        .collect()
}

/// Build a check from its id and parameters.
pub fn build(id: &str, params: &CheckParams) -> Result<Box<dyn Check>> {
    for (_, builder) in FAMILIES {
        if let Some(result) = builder(id, params) {
            return result;
        }
    }
    let known = catalog();
    Err(Error::unknown("check", id, known.iter().map(|c| c.id)))
}
