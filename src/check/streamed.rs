//! `stream-battery`: the streaming battery ([`super::stream::battery`]) as one fixed-size
//! check of a profile — one stream of `bytes` bytes of the check's own generator through
//! every accumulator at once, looked at the doubling lengths of a progressive run.
//!
//! **Why a check**: the brief/default/full profiles test at SmokeRand's lengths (2^35,
//! 2^37, 2^40 bytes) with the checks that are cheap enough per word to read that much — the
//! GF(2) ranks of the lowest bit and byte of every word, Hamming-weight dependencies of
//! consecutive words, the frequencies of the top 16 bits and the low byte, bit counts of
//! blocks at five scales. A progressive run (`run --until`) does the same reading but is a run
//! of its own; as a check it sits in a profile beside the fixed-size tests, in the same
//! report, shard plan and merge.
//!
//! **Accumulators**: the default battery, or a choice from the registry
//! ([`super::stream::registry`]) given as `accumulators=+gap16/fpf` (`+ID` adds to the
//! default battery, a bare list replaces it, `all`; items separated by `/`, as `,` separates
//! parameters) and recorded in the check's parameters; without it the check is as before.
//!
//! **Statistic**: every accumulator's p-value on everything read so far (its module states its
//! law and regime; an accumulator still short of its regime is left out). The check's p is the
//! smallest of the K accumulators' p-values (the smaller tail) adjusted by Šidák for K
//! comparisons; the accumulators' own p-values are recorded in the figures.
//!
//! **Looks**: the adjusted p is computed at 2^25, 2^26, … bytes and at the end; the check stops
//! at the first look where it is in the fail band (reading the rest of a failed generator is
//! wasted), records that length (`first_failure_bytes`) and the accumulator, and otherwise
//! reports the last look. Earlier looks only ever *stop* on a failure: with L looks the chance
//! of a false FAIL is at most L·fail (union bound; 16 looks to 2^40 bytes at 1e-10: 1.6e-9), and
//! the suspect band is judged on the last look alone, so its rate is the band's, ≈ 1e-3.
//! Calibrated in `tests/stream_battery.rs`.
//!
//! **Cost**: the battery's ≈ 8 ns of CPU per 64-bit word (generation overlapped on a reader
//! thread), ≈ 1 GB/s of a 64-bit built-in on two cores. Not additive (its looks are over one
//! stream): a sharded run runs it whole in one shard.
//!
//! The module also gives two of the battery's accumulators a fixed-size check of their own
//! (`bit-count`, as PractRand's `BCFN`; `weight-tuples`, as its `DC6`), for a profile or a
//! `--check` that wants that one statistic over `n` words: the accumulator's law and regime
//! are its module's ([`super::stream::bitcount`], [`super::stream::weight`]), judged once at
//! the end, so its false-alarm rate is the bands'.
//!
//! **Words**: full-range words of 8, 16, 32 or 64 bits (a generator that never gives 0, as
//! xorshift, counts as full-range); others (the 31-bit words of MINSTD and RANDU) are skipped
//! with the reason and a view that makes them readable.

use super::api::{Check, CheckInfo, CheckInput, SceneRole, SkipReason, boxed};
use super::params::CheckParams;
use super::stream::{self, Accumulator};
use crate::generator::Generator;
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::pvalue::sidak;
use crate::stats::{Band, Bands, PValue};
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The first look, in bytes (a progressive run's first checkpoint).
pub const FIRST_LOOK: u64 = 1 << 25;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[
    CheckInfo {
        id: "bit-count",
        description: "ones in blocks of 2^4 … 2^20 words against Binomial(N, ½) at five scales \
                      (PractRand's BCFN idea): drift or too-regular counts over long stretches",
        params: "n=N (words; default 2^26, at least 2^14)",
        build: |p| boxed(OneAccumulator::from_params(p, Single::BitCount)),
        scene: INSIDE_STREAM_BATTERY,
    },
    CheckInfo {
        id: "weight-tuples",
        description: "Hamming-weight classes of disjoint triples of words, chi-square over 125 \
                      cells (PractRand's DC6 idea): a word's weight telling of the next ones'",
        params: "n=N (words; default 2^26, at least 2^16)",
        build: |p| boxed(OneAccumulator::from_params(p, Single::WeightTuples)),
        scene: INSIDE_STREAM_BATTERY,
    },
    CheckInfo {
        id: "stream-battery",
        description: "the streaming battery (low-bit GF(2) ranks, Hamming-weight tuples, top and \
                  low-byte frequencies, block bit counts) over one stream of `bytes` bytes, \
                  looked at doubling lengths, stopping at the first failure",
        params: "bytes=B (bytes read; default 2^30, at least 2^25); accumulators=[+]ID[/ID…] \
                 (the stream accumulators `list` shows: `+ID` adds to the default battery, a \
                 bare list replaces it, `all`; default: the default battery)",
        build: |p| boxed(StreamBattery::from_params(p)),
        scene: LONG_STREAM,
    },
];

/// The scene role of this module's checks.
const LONG_STREAM: SceneRole = SceneRole::Skipped {
    rank: 2,
    reason: SkipReason::Always(
        "long-stream test not tied to a scene requirement (in the brief, default and full \
         profiles)",
    ),
};

/// The scene role of the single-accumulator checks, which no profile lists on their own.
const INSIDE_STREAM_BATTERY: SceneRole = SceneRole::Skipped {
    rank: 2,
    reason: SkipReason::Always(
        "long-stream test not tied to a scene requirement (run within `stream-battery` in the \
         brief, default and full profiles)",
    ),
};

/// Which accumulator a [`OneAccumulator`] check runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Single {
    /// [`stream::bitcount::BitCount`].
    BitCount,
    /// [`stream::weight::WeightTuples`].
    WeightTuples,
}

/// One accumulator of the battery over `n` words, judged once at the end.
#[derive(Debug, Clone)]
pub struct OneAccumulator {
    /// Which.
    pub which: Single,
    /// Words.
    pub n: u64,
}

impl OneAccumulator {
    /// From `n=…`.
    pub fn from_params(p: &CheckParams, which: Single) -> Result<Self> {
        let id = Self::id_of(which);
        let least: u64 = match which {
            Single::BitCount => 1 << 14,
            Single::WeightTuples => 1 << 16,
        };
        let n = p.u64_or("n", 1 << 26)?;
        p.finish()?;
        if !(least..=1 << 44).contains(&n) {
            return Err(Error::invalid(
                format!("{id}: n"),
                format!(
                    "must be in 2^{}..=2^44 words, got {n}",
                    least.trailing_zeros()
                ),
            ));
        }
        Ok(OneAccumulator { which, n })
    }

    fn id_of(which: Single) -> &'static str {
        match which {
            Single::BitCount => "bit-count",
            Single::WeightTuples => "weight-tuples",
        }
    }

    fn make(&self, bits: u32) -> Box<dyn Accumulator> {
        match self.which {
            Single::BitCount => Box::new(stream::bitcount::BitCount::new(bits)),
            Single::WeightTuples => Box::new(stream::weight::WeightTuples::new(bits)),
        }
    }
}

impl Check for OneAccumulator {
    fn id(&self) -> &'static str {
        Self::id_of(self.which)
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        BTreeMap::from([("n".to_string(), self.n.into())])
    }

    fn words_needed(&self) -> u64 {
        self.n
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        if let Err(why) = word_bytes(&*input.generator, &input.spec.canonical()) {
            return Ok(Outcome::skipped(why));
        }
        let mut accs = vec![self.make(input.generator.bits())];
        let mut read = 0u64;
        let (err, _) = stream::drive::drive(
            &mut *input.generator,
            Some(self.n),
            false,
            &mut accs,
            |_, fed| {
                read += fed.got as u64;
                false
            },
        );
        if let Some(e) = err {
            return Err(e);
        }
        if read < self.n {
            return Ok(Outcome::not_run(
                format!("the source ended after {read} of {} words", self.n),
                read,
            ));
        }
        let mut o = accs[0].evaluate(&input.bands);
        o.samples = read;
        Ok(o)
    }
}

/// The check: the battery over `bytes` bytes.
#[derive(Debug, Clone)]
pub struct StreamBattery {
    /// Bytes to read.
    pub bytes: u64,
    /// The accumulators chosen (registered ids, in registry order); `None`: the default
    /// battery.
    pub accumulators: Option<Vec<&'static str>>,
}

impl StreamBattery {
    /// From `bytes=…` and `accumulators=…`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let bytes = p.u64_or("bytes", 1 << 30)?;
        let choice = p.str_or("accumulators", "");
        p.finish()?;
        let accumulators = if choice.is_empty() {
            None
        } else {
            Some(stream::registry::resolve(
                &[choice],
                "check stream-battery: accumulators",
            )?)
        };
        if bytes < FIRST_LOOK {
            return Err(Error::invalid(
                "stream-battery: bytes",
                format!("must be at least 2^25 (the first look), got {bytes}"),
            ));
        }
        Ok(StreamBattery {
            bytes,
            accumulators,
        })
    }
}

/// The bytes per word of a generator the battery can read, or the reason it cannot.
pub fn word_bytes(g: &dyn Generator, spec: &str) -> std::result::Result<u32, String> {
    let bits = g.bits();
    let full = if bits >= 64 {
        u64::MAX
    } else {
        (1u64 << bits) - 1
    };
    let (lo, hi) = g.range();
    if matches!(bits, 8 | 16 | 32 | 64) && lo <= 1 && hi == full {
        return Ok(bits / 8);
    }
    Err(format!(
        "the streaming battery reads whole bytes: it needs full-range words of 8, 16, 32 or 64 \
         bits, not {bits}-bit words in [{lo}, {hi}] (view the source through one to test them, \
         e.g. `low=16@{spec}` or `high=16@{spec}`)"
    ))
}

/// One look: each accumulator's outcome, and the battery's adjusted p over those in regime.
struct Look {
    outcomes: Vec<Outcome>,
    worst: Option<(usize, PValue)>,
    adjusted: Option<PValue>,
}

fn look(accs: &[Box<dyn Accumulator>], bands: &Bands) -> Look {
    let outcomes: Vec<Outcome> = accs.iter().map(|a| a.evaluate(bands)).collect();
    let judged: Vec<(usize, PValue)> = outcomes
        .iter()
        .enumerate()
        .filter_map(|(i, o)| o.p_value.map(|p| (i, p)))
        .collect();
    let worst = judged
        .iter()
        .copied()
        .min_by(|a, b| a.1.ln_min_tail().total_cmp(&b.1.ln_min_tail()));
    let adjusted = worst.map(|(_, p)| sidak(&p, judged.len()));
    Look {
        outcomes,
        worst,
        adjusted,
    }
}

impl Check for StreamBattery {
    fn id(&self) -> &'static str {
        "stream-battery"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut p = BTreeMap::from([("bytes".to_string(), self.bytes.into())]);
        if let Some(ids) = &self.accumulators {
            p.insert("accumulators".to_string(), ids.join("/").into());
        }
        p
    }

    fn words_needed(&self) -> u64 {
        // In 64-bit words: the budget rule's unit is a word of the generator.
        self.bytes / 8
    }

    fn cost_per_word(&self) -> u64 {
        8
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let wb = match word_bytes(&*input.generator, &input.spec.canonical()) {
            Ok(b) => b as u64,
            Err(why) => return Ok(Outcome::skipped(why)),
        };
        let bits = input.generator.bits();
        let total = self.bytes / wb;
        let mut accs = match &self.accumulators {
            None => stream::battery(bits),
            Some(ids) => stream::registry::build(ids, bits),
        };
        let labels: Vec<String> = accs.iter().map(|a| stream::label(a.as_ref())).collect();
        let bands = input.bands;
        let mut words = 0u64;
        let mut next = FIRST_LOOK / wb;
        let mut failed_at: Option<(u64, Look)> = None;
        let mut last: Option<Look> = None;
        input.progress.start(
            "stream-battery",
            total.div_ceil(stream::drive::BLOCK as u64),
        );
        let (err, _) = stream::drive::drive(
            &mut *input.generator,
            Some(total),
            true,
            &mut accs,
            |accs, fed| {
                words += fed.got as u64;
                input.progress.set(words / stream::drive::BLOCK as u64);
                let end = words == total || fed.short;
                if words < next && !end {
                    return false;
                }
                while next <= words {
                    next *= 2;
                }
                let l = look(accs, &bands);
                let fail = l.adjusted.is_some_and(|p| bands.classify(&p) == Band::Fail);
                if fail {
                    failed_at = Some((words * wb, l));
                    return true;
                }
                last = Some(l);
                false
            },
        );
        input.progress.finish();
        if let Some(e) = err {
            return Err(e);
        }
        let (l, first_failure) = match (failed_at, last) {
            (Some((at, l)), _) => (l, Some(at)),
            (None, Some(l)) => (l, None),
            (None, None) => return Ok(Outcome::not_run("the source gave no words", 0)),
        };
        if words * wb < FIRST_LOOK {
            return Ok(Outcome::not_run(
                format!(
                    "the source ended after {} bytes, before the first look at 2^25",
                    words * wb
                ),
                words,
            ));
        }
        let Some(adjusted) = l.adjusted else {
            return Ok(Outcome::not_run(
                "no accumulator reached its law's regime",
                words,
            ));
        };
        let per_check: Vec<serde_json::Value> = labels
            .iter()
            .zip(&l.outcomes)
            .map(|(label, o)| {
                serde_json::json!({
                    "check": label,
                    "verdict": o.verdict.label(),
                    "p_value": o.p_value,
                })
            })
            .collect();
        let (wi, wp) = l.worst.expect("set with the adjusted p");
        let mut o = Outcome {
            statistic: Some(Statistic {
                name: "min p".into(),
                value: wp.ln_min_tail().exp(),
            }),
            ..Outcome::new(Verdict::Info)
        }
        .with_p(adjusted, &bands)
        .figure("bytes", words * wb)
        .figure("worst", labels[wi].clone())
        .figure("checks", per_check);
        if let Some(at) = first_failure {
            o = o
                .figure("first_failure_bytes", at)
                .figure("first_failure_log2_bytes", (at as f64).log2())
                .note(format!(
                    "failed at 2^{:.1} bytes on {} (stopped there)",
                    (at as f64).log2(),
                    labels[wi]
                ));
        }
        o.samples = words;
        Ok(o)
    }
}
