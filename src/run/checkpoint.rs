//! What a progressive run is asked ([`Until`], [`Options`]) and what its checkpoints save
//! for `run --resume` ([`Saved`], [`SavedRun`]): the types the engine
//! ([`super::progressive`]) and its observers share.

use super::plan::RunPlan;
use crate::report::GeneratorReport;
use crate::{Error, Result};

/// The first checkpoint, in bytes (2^25 = 32 MiB, as PractRand).
pub const FIRST_CHECKPOINT: u64 = 1 << 25;

/// How long a progressive run goes on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Until {
    /// Up to this many bytes.
    Bytes(u64),
    /// Until the first failure (or the end of the stream): no limit.
    Fail,
}

impl Until {
    /// Parse `--until`: `fail`, or a size: a number of bytes (`1e9`, `2^33`) or one with a
    /// binary unit, `KB`/`KiB` = 2^10, `MB`/`MiB` = 2^20, `GB`/`GiB` = 2^30, `TB`/`TiB` = 2^40,
    /// `PB`/`PiB` = 2^50 (PractRand's convention: its "GB" is 2^30 bytes), case-insensitive.
    pub fn parse(text: &str) -> Result<Until> {
        let t = text.trim();
        if t.eq_ignore_ascii_case("fail") {
            return Ok(Until::Fail);
        }
        let bad = |why: &str| {
            Error::invalid(
                "run --until",
                format!(
                    "`{text}` {why}: give `fail` or a size such as 64GB, 1TB, 2^33 (bytes), \
                     at least 2^25 = 32MB"
                ),
            )
        };
        let lower = t.to_ascii_lowercase();
        let units: [(&str, u32); 10] = [
            ("kib", 10),
            ("mib", 20),
            ("gib", 30),
            ("tib", 40),
            ("pib", 50),
            ("kb", 10),
            ("mb", 20),
            ("gb", 30),
            ("tb", 40),
            ("pb", 50),
        ];
        let (num, shift) = units
            .iter()
            .find_map(|(u, s)| lower.strip_suffix(u).map(|n| (n.trim(), *s)))
            .unwrap_or_else(|| match lower.strip_suffix('b') {
                Some(n) if !lower.starts_with("0x") => (n.trim(), 0),
                _ => (lower.as_str(), 0),
            });
        let n = crate::spec::parse_count(num, "run --until").map_err(|_| bad("is not a size"))?;
        let bytes = n
            .checked_mul(1u64 << shift)
            .ok_or_else(|| bad("is beyond 2^64 bytes"))?;
        if bytes < FIRST_CHECKPOINT {
            return Err(bad("is below the first checkpoint"));
        }
        Ok(Until::Bytes(bytes))
    }
}

/// What a progressive run is asked to do.
#[derive(Debug, Clone)]
pub struct Options {
    /// How far.
    pub until: Until,
    /// Go on past the first failure.
    pub keep_going: bool,
    /// Feed the checks on the worker pool (else on the calling thread).
    pub parallel: bool,
    /// `--accumulators`: the streaming checks chosen, registered ids in registry order
    /// ([`crate::check::stream::registry::resolve`]); `None`: the default battery.
    pub accumulators: Option<Vec<String>>,
}

/// A progressive run's state at a checkpoint: enough to go on from there (`run --resume`)
/// and end with the report an uninterrupted run would have written (timings aside).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Saved {
    /// What the run was asked: the overrides that rebuild its plan.
    pub run: SavedRun,
    /// The report rows of the sources already finished.
    pub done: Vec<GeneratorReport>,
    /// The row of the source in progress, up to this checkpoint.
    pub current: GeneratorReport,
    /// Words of the current source read and tested.
    pub words: u64,
    /// Each accumulator's state, in battery order, with its label.
    pub states: Vec<(String, serde_json::Value)>,
}

/// The command-line choices a resumed run needs (its plan is rebuilt from them).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct SavedRun {
    /// Every source's spec, as given.
    pub specs: Vec<String>,
    /// The run seed.
    pub seed: u64,
    /// `--until` in bytes (`None`: `fail`).
    pub until_bytes: Option<u64>,
    /// `--keep-going`.
    pub keep_going: bool,
    /// The suspect band.
    pub suspect_below: f64,
    /// The fail band.
    pub fail_below: f64,
    /// `--fail-on suspect`.
    pub fail_on_suspect: bool,
    /// `--alpha` and its correction (`holm` or `sidak`).
    pub alpha: Option<(f64, String)>,
    /// `--shard INDEX/COUNT` of a sharded progressive run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
    /// `--accumulators`: the streaming checks chosen (registered ids); absent for the
    /// default battery.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accumulators: Option<Vec<String>>,
}

impl SavedRun {
    /// What a run of `plan` with these overrides and options records.
    pub fn new(plan: &RunPlan, o: &super::plan::Overrides, opts: &Options) -> Self {
        SavedRun {
            specs: o.specs.clone(),
            seed: plan.run_seed,
            until_bytes: match opts.until {
                Until::Bytes(b) => Some(b),
                Until::Fail => None,
            },
            keep_going: opts.keep_going,
            suspect_below: o.suspect_below,
            fail_below: o.fail_below,
            fail_on_suspect: o.fail_on_suspect,
            alpha: o.alpha.map(|a| {
                let c = match o.correction {
                    crate::report::Correction::Holm => "holm",
                    crate::report::Correction::Sidak => "sidak",
                };
                (a, c.to_string())
            }),
            shard: o.shard.clone(),
            accumulators: opts.accumulators.clone(),
        }
    }

    /// The overrides that rebuild the plan, and the run's options.
    pub fn overrides(&self) -> Result<(super::plan::Overrides, Options)> {
        let correction = match self.alpha.as_ref().map(|(_, c)| c.as_str()) {
            None | Some("holm") => crate::report::Correction::Holm,
            Some("sidak") => crate::report::Correction::Sidak,
            Some(other) => {
                return Err(Error::invalid(
                    "run --resume",
                    format!("unknown correction `{other}` in the saved state"),
                ));
            }
        };
        let o = super::plan::Overrides {
            specs: self.specs.clone(),
            seed: Some(self.seed.to_string()),
            suspect_below: self.suspect_below,
            fail_below: self.fail_below,
            fail_on_suspect: self.fail_on_suspect,
            alpha: self.alpha.as_ref().map(|(a, _)| *a),
            correction,
            shard: self.shard.clone(),
            ..Default::default()
        };
        let opts = Options {
            until: self.until_bytes.map_or(Until::Fail, Until::Bytes),
            keep_going: self.keep_going,
            parallel: true,
            accumulators: self.accumulators.clone(),
        };
        Ok((o, opts))
    }
}
