//! What a progressive run (`run SPEC --until SIZE`) records beside its checks: every
//! checkpoint (the length read, the time, each streaming check's verdict and p-value on
//! everything read so far), why it stopped and where it first failed.
//!
//! A progressive run reads one stream at doubling lengths from 2^25 bytes, as PractRand does,
//! so the answer to "how much output does this generator survive?" is
//! [`Progression::first_failure`]: the length and the check.

use crate::outcome::Verdict;
use crate::stats::PValue;
use serde::{Deserialize, Serialize};

/// The checkpoints of one source's progressive run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Progression {
    /// The length asked for (`--until`), in bytes; `None` for `--until fail` (no limit).
    pub until_bytes: Option<u64>,
    /// `--keep-going`: the run went on past its first failure.
    pub keep_going: bool,
    /// Bytes read (words × bytes per word).
    pub bytes: u64,
    /// Bytes per word of the source.
    pub word_bytes: u32,
    /// Why the run ended.
    pub stopped: Stopped,
    /// The first checkpoint at which a check failed, if any.
    pub first_failure: Option<FirstFailure>,
    /// Every checkpoint, in order.
    pub checkpoints: Vec<Checkpoint>,
    /// Wall time of the whole run, in seconds.
    pub seconds: f64,
    /// A shard's substream (`run --shard i/N --until SIZE`): how it was reached. In a merged
    /// report, the checkpoints merged and why.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub substream: Option<Substream>,
    /// The streaming checks chosen with `--accumulators` (registered ids, in battery order);
    /// absent when the run used the default battery.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accumulators: Option<Vec<String>>,
}

/// Where a progressive shard's words come from, so its share is disjoint from the others'.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Substream {
    /// `jump` (the run seed's stream from word `start_word`, reached by an exact jump),
    /// `discard` (the same, reached by drawing and dropping the words before it — short
    /// distances of MT19937), `derived seed` (a generator without a jump: a seed derived from
    /// the run seed and the shard), `byte range` (a file's range of whole words), or, in a
    /// merged report, `merged`.
    pub method: String,
    /// The first word of the run seed's stream this shard read (`jump`, `discard`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_word: Option<u64>,
    /// The seed the shard's generator was built with (`derived seed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// In a merged report: a note on the checkpoints merged (the common prefix of shards that
    /// stopped at different checkpoints).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// Why a progressive run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Stopped {
    /// A check failed (and `--keep-going` was not given).
    FirstFailure,
    /// The `--until` length was reached.
    Until,
    /// The stream ended first.
    EndOfStream,
}

/// Where a progressive run first failed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FirstFailure {
    /// The checkpoint's length in bytes.
    pub bytes: u64,
    /// log2 of it (25 for the first checkpoint).
    pub log2_bytes: f64,
    /// The failing check, `id:params` (the one with the smallest p-value when several fail).
    pub check: String,
    /// Its p-value.
    pub p_value: Option<PValue>,
}

/// One checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Checkpoint {
    /// Length read, in bytes.
    pub bytes: u64,
    /// log2 of it.
    pub log2_bytes: f64,
    /// Wall time from the start of this source's run, in seconds.
    pub seconds: f64,
    /// Every streaming check on everything read so far, in battery order.
    pub results: Vec<CheckpointResult>,
    /// A shard's accumulators' states here, in battery order, for `merge` to add checkpoint
    /// by checkpoint (shard reports only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub states: Option<Vec<serde_json::Value>>,
}

/// One check at one checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct CheckpointResult {
    /// `id:params`.
    pub check: String,
    /// Its verdict there.
    pub verdict: Verdict,
    /// Its p-value there (none while it is not yet run).
    pub p_value: Option<PValue>,
}

impl Checkpoint {
    /// The checks that were suspect or failed here.
    pub fn anomalies(&self) -> impl Iterator<Item = &CheckpointResult> {
        self.results
            .iter()
            .filter(|r| matches!(r.verdict, Verdict::Suspect | Verdict::Fail))
    }
}

/// "32 MiB", "8 GiB": a length in bytes in binary units, as the progress lines show it.
pub fn human_bytes(bytes: u64) -> String {
    const UNITS: [&str; 7] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = bytes as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if v.fract() == 0.0 {
        format!("{v} {}", UNITS[u])
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}
