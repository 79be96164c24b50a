//! The check interface: the [`Check`] trait, what a check is given to run ([`CheckInput`],
//! [`Progress`]) and the registry row that describes and builds it ([`CheckInfo`]).
//!
//! Every check module implements these; the registry ([`super::registry`]) and the battery
//! ([`super::battery`]) use them. Kept apart from both so that a check module depends on the
//! interface only, never on the list of all checks.

use super::params::CheckParams;
use crate::Result;
use crate::generator::Generator;
use crate::generator::draw::StreamNeed;
use crate::outcome::Outcome;
use crate::spec::GeneratorSpec;
use crate::stats::Bands;
use crate::tally::Tally;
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

    /// The CPU cost of one of its words, in nanoseconds as measured on a 2-core test machine
    /// (`standard`, release): what a sharded run balances whole checks by, so that sorting
    /// checks (birthday spacings ≈ 25 ns/word, collision ≈ 16) do not pile up in one shard
    /// beside counting checks (≈ 4 ns/word, the default). Only relative values matter.
    fn cost_per_word(&self) -> u64 {
        4
    }

    /// Run the check.
    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome>;

    /// For an *additive* check — one whose statistic is a function of counts that are sums
    /// over disjoint units of its stream (cells of a chi-square, ranks of matrices) — how its
    /// stream of one run on `g` divides into units: shard i of N counts units
    /// [i·units/N, (i+1)·units/N), which start `words_per_unit` words apart, and the shards'
    /// tallies add up to the one-run tally exactly. `None` (the default): not additive here
    /// (replications, a unit that is not a whole number of words, a statistic such as a KS
    /// distance or a collision count between units).
    fn split(&self, _g: &mut dyn Generator) -> Option<Split> {
        None
    }

    /// Count `units` units from the generator as it is (an additive check only): the tally,
    /// or the outcome that ends the check first (skipped, not run for lack of words).
    fn count(&self, _input: &mut CheckInput<'_>, _units: u64) -> Result<Counted> {
        Err(crate::Error::Other(format!(
            "check {}: not additive",
            self.id()
        )))
    }

    /// The outcome of a tally (an additive check only), the same function [`run`](Self::run)
    /// applies to the tally of its one stretch: so a sum of shards' tallies is judged exactly
    /// as one run of all the data. `input.generator` gives the word format only; no word is
    /// drawn.
    fn judge(&self, _input: &mut CheckInput<'_>, _tally: &Tally) -> Result<Outcome> {
        Err(crate::Error::Other(format!(
            "check {}: not additive",
            self.id()
        )))
    }
}

/// How an additive check's stream divides into units ([`Check::split`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Split {
    /// Units in one run.
    pub units: u64,
    /// Words of the check's generator per unit.
    pub words_per_unit: u64,
}

/// What [`Check::count`] found.
#[derive(Debug, Clone)]
pub enum Counted {
    /// The counts.
    Tally(Tally),
    /// An outcome that ends the check before it has counts (skipped, not run).
    Done(Outcome),
}

/// The whole run of a check whose result is its counts judged once (the block- and
/// group-counting families): [`Check::count`] over all `units`, then [`Check::judge`] of the
/// tally — the path a merged shard's sum takes too, so one run and a merged one are judged
/// alike.
pub fn count_then_judge(
    check: &dyn Check,
    input: &mut CheckInput<'_>,
    units: u64,
) -> Result<Outcome> {
    match check.count(input, units)? {
        Counted::Done(o) => Ok(o),
        Counted::Tally(t) => check.judge(input, &t),
    }
}

/// A check's constructor: from its parameters (every key must be used), or an error naming
/// the bad parameter.
pub type Build = fn(&CheckParams) -> Result<Box<dyn Check>>;

/// One row of the check registry ([`super::registry`]): everything known about a check
/// before it is built. Each check module lists its rows in its `CATALOG`.
#[derive(Debug, Clone, Copy)]
pub struct CheckInfo {
    /// The id used in `--check` and profiles.
    pub id: &'static str,
    /// One line for `rngharness list`.
    pub description: &'static str,
    /// The parameters it accepts.
    pub params: &'static str,
    /// Builds the check from its parameters.
    pub build: Build,
    /// What a scene plan ([`crate::scene::Plan`]) does with it.
    pub scene: SceneRole,
}

/// What the scene planner does with a check. Every check has a role, so a plan accounts for
/// every check in the catalog: planned, or listed as skipped with a reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SceneRole {
    /// Sized from the scene's numbers by the planner, which plans it or, when the scene or the
    /// generator rules it out, skips it with a reason of its own.
    Planned,
    /// Planned once for each sampler the scene's materials use; for every other sampler the
    /// plan lists these checks as skipped together, with the reason `unused`.
    PerSampler {
        /// Why they are skipped for a sampler the scene does not use.
        unused: &'static str,
    },
    /// Never planned for a scene: always listed as skipped.
    Skipped {
        /// Where its line goes among the skipped checks (ascending; rows of equal rank keep
        /// catalog order), after those the planner skips itself.
        rank: u8,
        /// Why.
        reason: SkipReason,
    },
}

/// Why a scene plan leaves a check out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SkipReason {
    /// The same reason for every generator.
    Always(&'static str),
    /// A reason depending on what is known of the generator's period.
    ByPeriod {
        /// An LCG: its exact period comes from theory.
        lcg: &'static str,
        /// Not an LCG, but its period is documented.
        documented: &'static str,
        /// Nothing is known.
        unknown: &'static str,
    },
}

/// The skip reason of the classical empirical tests, which no scene requirement asks for.
pub const CLASSICAL_TEST: &str =
    "classical test not tied to a scene requirement (run `--profile standard` for it)";

/// The scene role of the classical families that only the long profiles hold: never planned
/// for a scene, listed as skipped with one reason.
pub const IN_LONG_PROFILES: SceneRole = SceneRole::Skipped {
    rank: 2,
    reason: SkipReason::Always(
        "classical test not tied to a scene requirement (in the brief, default and full profiles)",
    ),
};

/// The skip reason of the tests of GF(2) structure.
pub const GF2_STRUCTURE: &str = "GF(2) structure of the bits does not bias floating-point \
                                 estimators at this scale (in `--profile deep`)";

/// A built check as the registry hands it out (for [`CheckInfo::build`]).
pub fn boxed<C: Check + 'static>(check: Result<C>) -> Result<Box<dyn Check>> {
    check.map(|c| Box::new(c) as Box<dyn Check>)
}
