//! The serial test on t-tuples, non-overlapping and overlapping.
//!
//! **Defect detected**: dependence between successive values — t-tuples that are not
//! uniformly spread over the d^t cells of the t-cube. RANDU's triples lie on 15 planes
//! (x_{k+2} = 6x_{k+1} − 9x_k mod 2^31), so with d^3 cells finer than the plane spacing
//! (d ≥ 16) most cells are empty; a generator whose period is shorter than the stream fills
//! the cells too evenly.
//!
//! **Values**: each word gives one value in {0, …, d − 1} from its bits r+1 … (see
//! [`super::bits::Bits`]); a tuple is t successive values, its cell the base-d number
//! they spell.
//!
//! **`serial`** (non-overlapping): n tuples from n·t words; counts O_c over d^t cells;
//! X² = Σ (O_c − n/d^t)²/(n/d^t), multinomial under the null, → χ²(d^t − 1) (Knuth
//! §3.3.2 B). p-value from [`super::chi_square::pearson_pvalue`]: both tails, the lower one
//! with the atom of the discrete statistic.
//!
//! **`serial-overlapping`**: n words, read as a circle, give n overlapping t-tuples (each
//! word starts one). Their counts are *not* multinomial and the plain X² is not chi-square
//! (its mean is not d^t − 1). Good's (1953) second difference is: with ψ²_k the plain
//! X² of the overlapping k-tuple counts of the same circle (ψ²_0 = 0),
//! ∇²ψ²_t = ψ²_t − 2ψ²_{t−1} + ψ²_{t−2} → χ²(d^t − 2d^(t−1) + d^(t−2)) = χ²(d^(t−2)(d − 1)²)
//! as n → ∞ with n/d^t fixed and large. On the circle the (t−1)- and (t−2)-tuple counts are
//! exactly the marginals of the t-tuple counts, so one count array suffices. (A value below
//! 0 is rounding of an exact 0 and is taken as 0.)
//!
//! **Validity**: expected n/d^t ≥ 5 per cell (else an error naming the fix), 2 ≤ t ≤ 8,
//! d^t ≤ 2^24 cells, n < 2^32. For the overlapping test also d^(t−2)(d − 1)² ≥ 8 degrees of
//! freedom: with d = 2 and t ≤ 3 the statistic is so discrete (on a circle the 01 and 10
//! counts are equal) that its chi-square p-values are far from uniform — 5000 null runs at
//! d = 2, t = 2 give a KS p of 1e-60, at t = 3 3e-5; from t = 4 (df 4) 0.03 and at d = 3,
//! t = 2 (df 4) 0.24 — so such parameters are refused. The chi-square approximation is then good to a few percent of
//! p in the body; calibration under the null is tested (`tests/battery_uniformity.rs`).
//!
//! Reference: Knuth, TAOCP vol. 2, §3.3.2 B; I. J. Good, "The serial test for sampling
//! numbers and other tests for randomness", Proc. Cambridge Philos. Soc. 49 (1953);
//! L'Ecuyer & Simard, TestU01 (2007), `smarsa_SerialOver`.

use super::api::{
    CLASSICAL_TEST, Check, CheckInfo, CheckInput, Counted, SceneRole, SkipReason, Split, boxed,
};
use super::bits::{Bits, KeyStream};
use super::chi_square::{
    MAX_CELLS, MIN_EXPECTED, bins_param, check_cells, counted, equal_cells_statistic,
    pearson_pvalue, r_param, reps_param, short,
};
use super::params::CheckParams;
use super::second_level::{self, Step};
use crate::generator::{BATCH, Generator};
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::tally::Tally;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[
    CheckInfo {
        id: "serial",
        description: "serial test: chi-square of n non-overlapping t-tuples of values in 0..d \
                      over d^t cells",
        params: "n=N (tuples; default 2^20), d=D or s=S (values per coordinate; default 16), \
                 t=T (2..8; default 3), r=R (leading bits dropped; default 0), N=REPS",
        build: |p| boxed(SerialCheck::from_params(p, false)),
        scene: SceneRole::Skipped {
            rank: 2,
            reason: SkipReason::Always(CLASSICAL_TEST),
        },
    },
    CheckInfo {
        id: "serial-overlapping",
        description: "overlapping serial test: Good's second difference ψ²_t − 2ψ²_(t−1) + \
                      ψ²_(t−2) of n circular overlapping t-tuples (chi-square null)",
        params: "n=N (words; default 2^20), d=D or s=S (default 16), t=T (2..8; default 3), \
                 r=R (default 0), N=REPS",
        build: |p| boxed(SerialCheck::from_params(p, true)),
        scene: SceneRole::Planned,
    },
];

/// The serial test.
#[derive(Debug, Clone)]
pub struct SerialCheck {
    /// Tuples (non-overlapping) or words (overlapping) per replication.
    pub n: u64,
    /// Values per coordinate.
    pub d: u64,
    /// Dimension.
    pub t: u32,
    /// Leading bits dropped.
    pub r: u64,
    /// Replications.
    pub reps: u64,
    /// Overlapping tuples (Good's ∇²ψ²) or not.
    pub overlapping: bool,
}

impl SerialCheck {
    /// From `n`, `d`/`s`, `t`, `r`, `N`.
    pub fn from_params(p: &CheckParams, overlapping: bool) -> Result<Self> {
        let n = p.u64_or("n", 1 << 20)?;
        let d = bins_param(p, "serial", 4)?;
        let t = p.u64_or("t", 3)?;
        let r = r_param(p, "serial")?;
        let reps = reps_param(p)?;
        p.finish()?;
        if !(2..=8).contains(&t) {
            return Err(Error::invalid(
                "serial: t",
                format!("must be in 2..=8, got {t}"),
            ));
        }
        let c = SerialCheck {
            n,
            d,
            t: t as u32,
            r,
            reps,
            overlapping,
        };
        c.validate()?;
        Ok(c)
    }

    fn cells(&self) -> Option<u64> {
        self.d.checked_pow(self.t)
    }

    fn validate(&self) -> Result<()> {
        if self.d < 2 {
            return Err(Error::invalid(
                "serial: d",
                format!("must be ≥ 2, got {}", self.d),
            ));
        }
        let cells = match self.cells() {
            Some(c) if c <= MAX_CELLS => c,
            _ => {
                return Err(Error::invalid(
                    "serial: d^t",
                    format!(
                        "{}^{} cells is more than the 2^24 supported: lower d or t",
                        self.d, self.t
                    ),
                ));
            }
        };
        if self.overlapping && self.d.pow(self.t - 2) * (self.d - 1) * (self.d - 1) < 8 {
            return Err(Error::invalid(
                "serial-overlapping: d, t",
                format!(
                    "d = {}, t = {} give {} degrees of freedom, too discrete for the \
                     chi-square null: need d^(t−2)·(d−1)² ≥ 8 (e.g. d = 2 with t ≥ 5)",
                    self.d,
                    self.t,
                    self.d.pow(self.t - 2) * (self.d - 1) * (self.d - 1)
                ),
            ));
        }
        if (self.n as f64) < MIN_EXPECTED * cells as f64 || self.n >= 1 << 32 {
            return Err(Error::invalid(
                "serial: n",
                format!(
                    "gives {:.3} expected per cell over d^t = {cells} cells: need n ≥ 5·d^t = {} \
                     (and n < 2^32)",
                    self.n as f64 / cells as f64,
                    5 * cells
                ),
            ));
        }
        Ok(())
    }

    /// The non-overlapping test's Pearson X² of one replication's tuple counts (`counts[c]`
    /// tuples in cell c) and its d^t − 1 degrees of freedom; the p-value is
    /// [`pearson_pvalue`]`(df, X², n, d^t)`. Public so that the statistic's null law (the
    /// counts are multinomial) can be sampled directly, at sizes too large to replicate
    /// through a generator. Not the overlapping test's statistic (its counts are not
    /// multinomial).
    pub fn tuple_statistic<C: Copy + Into<u64>>(&self, counts: &[C]) -> (f64, f64) {
        let n: u64 = counts.iter().map(|&c| c.into()).sum();
        let cells = counts.len() as u64;
        (
            equal_cells_statistic(counts, n as f64 / cells as f64),
            (cells - 1) as f64,
        )
    }

    fn words_per_rep(&self) -> u64 {
        if self.overlapping {
            self.n
        } else {
            self.n.saturating_mul(self.t as u64)
        }
    }

    /// Count `n` tuples (non-overlapping) or the n overlapping tuples of a circle of `n`
    /// words into `counts` (zeroed first); `Some(step)` when the stream ended first.
    fn count_into(
        &self,
        s: &mut KeyStream<'_>,
        counts: &mut [u32],
        n: u64,
    ) -> Result<Option<Step>> {
        counts.iter_mut().for_each(|c| *c = 0);
        let keys = s.keys();
        let start = s.drawn();
        let need = if self.overlapping {
            n
        } else {
            n.saturating_mul(self.t as u64)
        };
        let (d, t) = (self.d, self.t as usize);
        let cells = counts.len() as u64;
        let top = cells / d; // d^(t−1)
        let pow2 = d.is_power_of_two();
        let shift = keys.key_bits - d.trailing_zeros();
        let sbits = d.trailing_zeros();
        let mask = cells - 1;
        let digit = |k: u64| -> u64 { if pow2 { k >> shift } else { keys.digit(k, d) } };
        // State across batches.
        let mut idx: u64 = 0;
        let mut filled = 0usize; // digits in the current tuple (non-overlapping) / warm-up
        let mut ring = [0u64; 8];
        let mut pos = 0usize;
        let mut first = [0u64; 8];
        let mut left = need;
        while left > 0 {
            let want = left.min(BATCH as u64);
            let batch = s.next(want)?;
            let got = batch.len() as u64;
            if !self.overlapping {
                for &k in batch {
                    idx = idx * d + digit(k);
                    filled += 1;
                    if filled == t {
                        counts[idx as usize] += 1;
                        idx = 0;
                        filled = 0;
                    }
                }
            } else if pow2 {
                for &k in batch {
                    let v = digit(k);
                    if filled < t - 1 {
                        first[filled] = v;
                        filled += 1;
                        idx = (idx << sbits) | v;
                        continue;
                    }
                    idx = ((idx << sbits) | v) & mask;
                    counts[idx as usize] += 1;
                }
            } else {
                for &k in batch {
                    let v = digit(k);
                    if filled < t - 1 {
                        first[filled] = v;
                        ring[filled] = v;
                        filled += 1;
                        idx = idx * d + v;
                        continue;
                    }
                    // idx holds the last t − 1 values; append v.
                    idx = idx * d + v;
                    counts[idx as usize] += 1;
                    // Drop the oldest of the t values now in idx.
                    let oldest = ring[pos];
                    idx -= oldest * top;
                    ring[pos] = v;
                    pos = if pos + 2 == t { 0 } else { pos + 1 };
                }
            }
            left -= got;
            if got < want {
                return Ok(Some(short(need, s.drawn() - start)));
            }
        }
        if self.overlapping {
            // Close the circle: the first t − 1 values follow the last.
            for &v in &first[..t - 1] {
                if pow2 {
                    idx = ((idx << sbits) | v) & mask;
                    counts[idx as usize] += 1;
                } else {
                    idx = idx * d + v;
                    counts[idx as usize] += 1;
                    let oldest = ring[pos];
                    idx -= oldest * top;
                    ring[pos] = v;
                    pos = if pos + 2 == t { 0 } else { pos + 1 };
                }
            }
        }
        Ok(None)
    }

    /// One replication's result from the counts of `n` tuples, read from `samples` words.
    fn judge_counts<C: Copy + Into<u64>>(
        &self,
        keys: Bits,
        counts: &[C],
        n: u64,
        samples: u64,
    ) -> Result<Step> {
        let d = self.d;
        let t = self.t as usize;
        let cells = counts.len() as u64;
        let (x, df, extra) = if self.overlapping {
            let n = n as f64;
            let psi_t = equal_cells_statistic(counts, n / cells as f64);
            let m1 = marginal(counts, d);
            let psi_t1 = equal_cells_statistic(&m1, n / (cells / d) as f64);
            let psi_t2 = if t >= 3 {
                let m2 = marginal(&m1, d);
                equal_cells_statistic(&m2, n / (cells / d / d) as f64)
            } else {
                0.0
            };
            let nabla2 = psi_t - 2.0 * psi_t1 + psi_t2;
            let df = ((d - 1) * (d - 1) * (cells / d / d)) as f64;
            (
                nabla2,
                df,
                vec![
                    ("psi2_t", psi_t),
                    ("psi2_t-1", psi_t1),
                    ("psi2_t-2", psi_t2),
                ],
            )
        } else {
            let (x, df) = self.tuple_statistic(counts);
            (x, df, vec![])
        };
        let p = pearson_pvalue(df, x, n, cells)?;
        let empty = counts.iter().filter(|&&c| c.into() == 0).count();
        let mut o = Outcome::new(Verdict::Info)
            .figure(
                if self.overlapping {
                    "nabla2_psi2"
                } else {
                    "chi2"
                },
                x,
            )
            .figure("df", df)
            .figure("cells", cells)
            .figure("expected_per_cell", n as f64 / cells as f64)
            .figure("empty_cells", empty)
            .figure("bits", keys.describe(d));
        for (k, v) in extra {
            o = o.figure(k, v);
        }
        o.statistic = Some(Statistic {
            name: if self.overlapping {
                "nabla2_psi2".into()
            } else {
                "chi2".into()
            },
            value: x,
        });
        o.p_value = Some(p);
        o.samples = samples;
        Ok(Step::Done {
            outcome: o,
            df: Some(df),
        })
    }

    fn once(&self, s: &mut KeyStream<'_>, counts: &mut [u32]) -> Result<Step> {
        let start = s.drawn();
        if let Some(stop) = self.count_into(s, counts, self.n)? {
            return Ok(stop);
        }
        self.judge_counts(s.keys(), counts, self.n, s.drawn() - start)
    }
}

/// Counts of (k−1)-tuples from counts of k-tuples: sum over the last value.
fn marginal<C: Copy + Into<u64>>(counts: &[C], d: u64) -> Vec<u64> {
    counts
        .chunks(d as usize)
        .map(|c| c.iter().map(|&x| x.into()).sum::<u64>())
        .collect()
}

impl Check for SerialCheck {
    fn id(&self) -> &'static str {
        if self.overlapping {
            "serial-overlapping"
        } else {
            "serial"
        }
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), self.n.into());
        m.insert("d".into(), self.d.into());
        m.insert("t".into(), self.t.into());
        m.insert("r".into(), self.r.into());
        m.insert("N".into(), self.reps.into());
        m
    }

    fn words_needed(&self) -> u64 {
        self.words_per_rep().saturating_mul(self.reps)
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let keys = match Bits::fraction(&*input.generator, self.r, self.d) {
            Ok(k) => k,
            Err(reason) => return Ok(Outcome::skipped(reason)),
        };
        let cells = self.cells().unwrap_or(0) as usize;
        let mut s = KeyStream::new(input.generator, keys);
        let mut counts = vec![0u32; cells];
        second_level::run_replicated(self.reps, &input.bands, |_| self.once(&mut s, &mut counts))
    }

    /// Non-overlapping tuples are t consecutive words each: additive with one replication.
    /// Overlapping tuples cross any boundary between shards and close a circle through the
    /// stream's first words, so that check is not split.
    fn split(&self, g: &mut dyn Generator) -> Option<Split> {
        (!self.overlapping && self.reps == 1 && Bits::fraction(&*g, self.r, self.d).is_ok())
            .then_some(Split {
                units: self.n,
                words_per_unit: self.t as u64,
            })
    }

    fn count(&self, input: &mut CheckInput<'_>, units: u64) -> Result<Counted> {
        let keys = match Bits::fraction(&*input.generator, self.r, self.d) {
            Ok(k) => k,
            Err(reason) => return Ok(Counted::Done(Outcome::skipped(reason))),
        };
        let cells = self.cells().unwrap_or(0) as usize;
        let mut s = KeyStream::new(input.generator, keys);
        let mut counts = vec![0u32; cells];
        let stop = self.count_into(&mut s, &mut counts, units)?;
        Ok(counted(stop, &counts, units, s.drawn(), &input.bands))
    }

    fn judge(&self, input: &mut CheckInput<'_>, tally: &Tally) -> Result<Outcome> {
        let keys = match Bits::fraction(&*input.generator, self.r, self.d) {
            Ok(k) => k,
            Err(reason) => return Ok(Outcome::skipped(reason)),
        };
        check_cells(self.id(), tally, self.cells().unwrap_or(0))?;
        let step = self.judge_counts(keys, &tally.cells, tally.units, tally.words)?;
        Ok(second_level::judge_single(step, &input.bands))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::api::{CheckInput, NoProgress};
    use crate::generator::{Generator, UniformMap};
    use crate::spec::GeneratorSpec;
    use crate::stats::Bands;

    /// 16-bit words from a fixed multiplicative hash.
    struct Fixed(u64);
    impl Generator for Fixed {
        fn name(&self) -> String {
            "fixed".into()
        }
        fn bits(&self) -> u32 {
            16
        }
        fn range(&self) -> (u64, u64) {
            (0, 65535)
        }
        fn uniform_map(&self) -> UniformMap {
            UniformMap::TopBits { bits: 16 }
        }
        fn next_word(&mut self) -> Option<u64> {
            self.0 += 1;
            Some((self.0.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 48) & 0xffff)
        }
    }

    /// ψ² of circular overlapping k-tuples, by brute force.
    fn psi2(v: &[u64], d: u64, k: usize) -> f64 {
        if k == 0 {
            return 0.0;
        }
        let n = v.len();
        let cells = d.pow(k as u32) as usize;
        let mut c = vec![0f64; cells];
        for i in 0..n {
            let mut idx = 0u64;
            for j in 0..k {
                idx = idx * d + v[(i + j) % n];
            }
            c[idx as usize] += 1.0;
        }
        let e = n as f64 / cells as f64;
        c.iter().map(|&o| (o - e) * (o - e) / e).sum()
    }

    #[test]
    fn overlapping_counts_match_brute_force() {
        for (d, t) in [(4u64, 3u32), (5, 3), (3, 4), (6, 2), (2, 5)] {
            let n = 5 * d.pow(t) + 7;
            let c = SerialCheck {
                n,
                d,
                t,
                r: 0,
                reps: 1,
                overlapping: true,
            };
            let digits: Vec<u64> = {
                let mut g = Fixed(0);
                (0..n).map(|_| (g.next_word().unwrap() * d) >> 16).collect()
            };
            let spec = GeneratorSpec::parse("pcg32").unwrap();
            let mut g = Fixed(0);
            let mut input = CheckInput {
                spec: &spec,
                generator: &mut g,
                seed: None,
                run_samples: n,
                bands: Bands::default(),
                progress: &NoProgress,
            };
            let o = c.run(&mut input).unwrap();
            let t = t as usize;
            let want =
                psi2(&digits, d, t) - 2.0 * psi2(&digits, d, t - 1) + psi2(&digits, d, t - 2);
            let got = o.statistic.unwrap().value;
            assert!(
                (got - want).abs() < 1e-9 * want.abs().max(1.0),
                "d={d} t={t}: {got} vs {want}"
            );
            assert_eq!(o.samples, n);
        }
    }
}
