//! `runs`: Knuth's runs-up (or runs-down) test, in its form with independent run lengths.
//!
//! **Defect detected**: successive values that rise (or fall) in runs too long or too short
//! for chance — local trends, an order that a one-dimensional frequency test cannot see.
//!
//! **Statistic**: the keys of successive words (r leading bits dropped, [`Bits::fraction`],
//! compared as exact integers) are cut into runs up: a run starts at a value and goes on while
//! each value exceeds the one before; the value that ends it is *thrown away* and the next one
//! starts a new run (with `down=1`, runs down). The lengths of n such runs are counted in cells
//! 1, 2, …, 12 and ≥ 13, adjacent tail cells pooled until every cell expects ≥ 5, and Pearson's
//! X² compares the counts with their null expectations.
//!
//! **Null law**: for independent continuous uniforms a run is at least r long when its first r
//! values are increasing, probability 1/r!, so P(length = r) = 1/r! − 1/(r+1)! = r/(r+1)!
//! (½, ⅓, ⅛, 1/30, 1/144, …). Throwing the value that ends a run away makes the next run
//! start on fresh values, so the n lengths are independent (Knuth, TAOCP vol. 2, §3.3.2 G and
//! exercise 14 — the form with a covariance quadratic form is needed only when the runs share
//! their end values): the counts are exactly multinomial and X² is asymptotically χ² with
//! (cells − 1) degrees of freedom, the usual chi-square regime (every expected count ≥ 5;
//! n ≥ 1000 runs is required). The check reads words until n runs are complete, so no run is
//! cut at the end. Ties: keys are integers of w − r bits, and two equal neighbours count as
//! a descent; the check needs 2^(w − r) ≥ 3n (at most about one tie in the ≈ e·n words it
//! reads, a change of at most a couple of counts) and is skipped as not applicable otherwise
//! (a `low=8` view has ties every 256 words, which the continuous law does not describe).
//! Calibrated in `tests/calibration_families.rs`.
//!
//! **Cost**: a comparison per word; ≈ e·n words (mean run length e − 1 plus the value thrown
//! away). Not additive (runs do not start on fixed words): a sharded run runs it whole in one
//! shard.
//!
//! **What it catches** (measured, `tests/families.rs`): RANDU's bits 14 … 0 (`r=16`, period
//! 2^13) at 10^4 runs (p ≈ 1e-402), its bits 22 … 0 (`r=8`) at 2^21 runs (p from 1e-5.6 to
//! 1e-18 by seed), a control whose pairs of words are sorted. The full words of RANDU, ANSI C,
//! MINSTD, xorshift32, LFib(607, 273) and MWC64X pass at 2^20 runs: order in runs is not
//! where those fail. Fewer key bits than log2(3n) (ANSI C at `r=24`) are skipped, not judged.
//!
//! **Streaming form** ([`accumulator`], the optional `runs` of a progressive run): runs up
//! of the whole words (8, 16, 32 or 64 bits, compared as integers), the counts of the 13
//! length cells and the run in progress (its length and last value) as the state; judged on
//! every run complete so far by the same X² (chi-square regime, ≥ 1000 runs). Its regime in
//! ties is the struct's ([`RunsAccumulator`]): 32- and 64-bit words at any length, 16-bit
//! words to 2^22 runs, never 8-bit ones. Calibration: over 300 seeds each of xoshiro256++,
//! SplitMix64 and PCG32 at 2^18 words (≈ 96 000 runs), the upper-tail p-values are uniform:
//! KS distance 0.053, 0.061 and 0.034 against the 1e-3 critical value 0.113
//! (`tests/stream_registry.rs`, `--ignored`; 80 seeds by default).
//!
//! References: D. E. Knuth, *The Art of Computer Programming* vol. 2, 3rd ed. (1997), §3.3.2 G;
//! P. L'Ecuyer and R. Simard, TestU01 user's guide, `sknuth_Run`.

use super::api::{Check, CheckInfo, CheckInput, boxed};
use super::bits::{Bits, KeyStream};
use super::params::CheckParams;
use super::stream::api::{Accumulator, add_counts, count_from, counts_from, counts_json};
use crate::generator::BATCH;
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::Bands;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "runs",
    description: "runs up (or down) with the value after each run thrown away, so run lengths \
                  are independent with P(r) = r/(r+1)!: chi-square over lengths 1 … ≥ 13",
    params: "n=N (runs; default 2^20, at least 1000), r=R (leading bits dropped; default 0), \
             down=1 (runs down; default 0)",
    build: |p| boxed(RunsCheck::from_params(p)),
    scene: super::api::IN_LONG_PROFILES,
}];

/// Length cells: 1 … `CELLS − 1` and ≥ `CELLS`.
pub const CELLS: usize = 13;

/// The runs test (see the module docs).
#[derive(Debug, Clone)]
pub struct RunsCheck {
    /// Runs counted.
    pub n: u64,
    /// Leading bits dropped.
    pub r: u64,
    /// Runs down instead of up.
    pub down: bool,
}

/// The null probabilities of the cells: P(length = r) = r/(r+1)! for r < [`CELLS`], and
/// P(length ≥ CELLS) = 1/CELLS!.
pub fn cell_probs() -> Vec<f64> {
    let mut f = 1.0f64; // r!
    let mut p = Vec::with_capacity(CELLS);
    for r in 1..CELLS {
        f *= r as f64;
        p.push(r as f64 / (f * (r + 1) as f64));
    }
    f *= CELLS as f64;
    p.push(1.0 / f);
    p
}

impl RunsCheck {
    /// From `n=…,r=…,down=…`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let n = p.u64_or("n", 1 << 20)?;
        let r = super::chi_square::r_param(p, "runs")?;
        let down = p.u64_or("down", 0)?;
        p.finish()?;
        if !(1000..=1 << 40).contains(&n) {
            return Err(Error::invalid(
                "runs: n",
                format!("must be in 1000..=2^40 runs, got {n}"),
            ));
        }
        if down > 1 {
            return Err(Error::invalid(
                "runs: down",
                format!("must be 0 (runs up) or 1 (runs down), got {down}"),
            ));
        }
        Ok(RunsCheck {
            n,
            r,
            down: down == 1,
        })
    }

    /// Count n runs' lengths: the counts and the words read, or the not-run outcome.
    fn count_runs(&self, s: &mut KeyStream<'_>) -> Result<std::result::Result<Vec<u64>, Outcome>> {
        let mut counts = vec![0u64; CELLS];
        let (mut done, mut len, mut prev) = (0u64, 0usize, 0u64);
        let flip = if self.down { u64::MAX } else { 0 };
        while done < self.n {
            let want = BATCH as u64;
            let batch = s.next(want)?;
            let got = batch.len() as u64;
            for &key in batch {
                if done == self.n {
                    break;
                }
                let k = key ^ flip;
                if len == 0 {
                    len = 1;
                    prev = k;
                } else if k > prev {
                    len += 1;
                    prev = k;
                } else {
                    counts[len.min(CELLS) - 1] += 1;
                    done += 1;
                    // This value ends the run and is thrown away.
                    len = 0;
                }
            }
            if got < want && done < self.n {
                return Ok(Err(Outcome::not_run(
                    format!(
                        "the stream ended after {} words with {done} of {} runs",
                        s.drawn(),
                        self.n
                    ),
                    s.drawn(),
                )));
            }
        }
        Ok(Ok(counts))
    }
}

impl Check for RunsCheck {
    fn id(&self) -> &'static str {
        "runs"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), self.n.into());
        m.insert("r".into(), self.r.into());
        m.insert("down".into(), u8::from(self.down).into());
        m
    }

    /// e·n words on average; 3n bounds it but for a vanishing chance.
    fn words_needed(&self) -> u64 {
        self.n.saturating_mul(3)
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let keys = match Bits::fraction(&*input.generator, self.r, self.n.saturating_mul(3)) {
            Ok(k) => k,
            Err(reason) => {
                return Ok(Outcome::skipped(format!(
                    "not applicable: {reason} (ties between neighbours must be rarer than one \
                     in the 3n words)"
                )));
            }
        };
        let mut s = KeyStream::new(input.generator, keys);
        let counts = match self.count_runs(&mut s)? {
            Ok(c) => c,
            Err(not_run) => return Ok(not_run),
        };
        let (x, df, p, cells) = super::chi_square::pearson(&counts, &cell_probs(), self.n)?;
        let mut o = Outcome::new(Verdict::Info)
            .figure("runs", self.n)
            .figure("direction", if self.down { "down" } else { "up" })
            .figure("length_counts", &counts)
            .figure("chi2", x)
            .figure("df", df)
            .figure("cells", cells)
            .figure("bits", keys.describe(2));
        o.statistic = Some(Statistic {
            name: "chi2".into(),
            value: x,
        });
        o = o.with_p(p, &input.bands);
        o.samples = s.drawn();
        Ok(o)
    }
}

/// Runs the streaming form needs before it is judged (as the fixed-size check's least `n`).
pub const STREAM_MIN_RUNS: u64 = 1000;

/// The streaming form (module docs): runs up of the whole words, compared as integers; the run
/// in progress (its length and last value) is part of the state and is dropped by
/// [`Accumulator::absorb`].
///
/// **Regime of the streaming form**: ties. Two equal neighbours (probability 2^−w for w-bit
/// words) end a run where the continuous law would continue it half the time, so after n runs
/// a cell's count is off by at most about n·2^−w, against its noise of order √n: the shift is
/// below 1/32 of a standard deviation while n ≤ 2^(2w − 10). That holds for every length a
/// 32- or 64-bit source can be read to (2^54 runs of 32-bit words), never for 8-bit words
/// (2^6 runs) and only below the first checkpoint for 16-bit ones (2^22 runs): it is *not
/// run* outside that bound, and below [`STREAM_MIN_RUNS`] runs.
pub struct RunsAccumulator {
    bits: u32,
    counts: Vec<u64>,
    len: u64,
    prev: u64,
    words: u64,
}

/// The streaming runs-up test for words of `bits` bits (8, 16, 32 or 64).
pub fn accumulator(bits: u32) -> Box<dyn Accumulator> {
    Box::new(RunsAccumulator {
        bits,
        counts: vec![0; CELLS],
        len: 0,
        prev: 0,
        words: 0,
    })
}

impl RunsAccumulator {
    /// The most runs judged at this word width (the ties bound of the struct's docs).
    fn max_runs(&self) -> u64 {
        let e = (2 * self.bits).saturating_sub(10);
        if e >= 64 { u64::MAX } else { 1u64 << e }
    }
}

impl Accumulator for RunsAccumulator {
    fn id(&self) -> &'static str {
        "runs"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        BTreeMap::from([("direction".to_string(), "up".into())])
    }

    fn feed(&mut self, words: &[u64]) {
        self.words += words.len() as u64;
        let (mut len, mut prev) = (self.len, self.prev);
        for &k in words {
            if len == 0 {
                len = 1;
                prev = k;
            } else if k > prev {
                len += 1;
                prev = k;
            } else {
                // This value ends the run and is thrown away.
                self.counts[(len as usize).min(CELLS) - 1] += 1;
                len = 0;
            }
        }
        (self.len, self.prev) = (len, prev);
    }

    fn words(&self) -> u64 {
        self.words
    }

    fn evaluate(&self, bands: &Bands) -> Outcome {
        let runs: u64 = self.counts.iter().sum();
        if runs < STREAM_MIN_RUNS {
            return Outcome::not_run(
                format!("needs {STREAM_MIN_RUNS} complete runs, has {runs}"),
                self.words,
            );
        }
        if runs > self.max_runs() {
            return Outcome::not_run(
                format!(
                    "{runs} runs of {}-bit words: ties between neighbours (one in 2^{}) would \
                     bias the counts beyond the continuous law past 2^{} runs",
                    self.bits,
                    self.bits,
                    (2 * self.bits).saturating_sub(10)
                ),
                self.words,
            );
        }
        match super::chi_square::pearson(&self.counts, &cell_probs(), runs) {
            Ok((x, df, p, _)) => {
                let mut o = Outcome {
                    statistic: Some(Statistic {
                        name: "chi2".into(),
                        value: x,
                    }),
                    ..Outcome::new(Verdict::Info)
                }
                .with_p(p, bands)
                .figure("df", df)
                .figure("runs", runs);
                o.samples = self.words;
                o
            }
            Err(e) => Outcome::not_run(e.to_string(), self.words),
        }
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "counts": counts_json(&self.counts),
            "len": self.len.to_string(),
            "prev": self.prev.to_string(),
            "words": self.words.to_string(),
        })
    }

    fn restore(&mut self, s: &serde_json::Value) -> Result<()> {
        let counts = counts_from(s, "counts", CELLS)?;
        let (len, prev, words) = (
            count_from(s, "len")?,
            count_from(s, "prev")?,
            count_from(s, "words")?,
        );
        let full = if self.bits >= 64 {
            u64::MAX
        } else {
            (1u64 << self.bits) - 1
        };
        if prev > full || len > words {
            return Err(Error::invalid(
                "checkpoint state",
                "runs: the run in progress does not fit the words",
            ));
        }
        (self.counts, self.len, self.prev, self.words) = (counts, len, prev, words);
        Ok(())
    }

    fn absorb(&mut self, s: &serde_json::Value) -> Result<()> {
        add_counts(&mut self.counts, &counts_from(s, "counts", CELLS)?)?;
        add_counts(
            std::slice::from_mut(&mut self.words),
            &[count_from(s, "words")?],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cells_are_a_law() {
        let p = cell_probs();
        assert_eq!(p.len(), CELLS);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!((p[0] - 0.5).abs() < 1e-16 && (p[1] - 1.0 / 3.0).abs() < 1e-16);
        assert!((p[2] - 0.125).abs() < 1e-16 && (p[4] - 1.0 / 144.0).abs() < 1e-17);
    }
}
