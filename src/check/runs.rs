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
//! References: D. E. Knuth, *The Art of Computer Programming* vol. 2, 3rd ed. (1997), §3.3.2 G;
//! P. L'Ecuyer and R. Simard, TestU01 user's guide, `sknuth_Run`.

use super::api::{Check, CheckInfo, CheckInput, boxed};
use super::bits::{Bits, KeyStream};
use super::params::CheckParams;
use crate::generator::BATCH;
use crate::outcome::{Outcome, Statistic, Verdict};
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
