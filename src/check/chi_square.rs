//! The chi-square equidistribution (frequency) test, and the chi-square helpers shared by the
//! uniformity checks.
//!
//! **Defect detected**: values that are not equally frequent — a biased generator, bits that
//! are stuck or unbalanced, a stream that repeats (a full period of an LCG makes every value
//! *exactly* equally frequent: "too uniform", caught on the other tail).
//!
//! **Statistic**: n values v ∈ {0, …, d − 1}, each made from one word (see *Bits* below);
//! counts O_v; Pearson's X² = Σ (O_v − n/d)²/(n/d).
//!
//! **Null distribution**: multinomial(n; 1/d, …, 1/d); X² → χ²(d − 1). p = P(χ² ≥ X²) and
//! the lower tail by [`pearson_pvalue`] (each tail direct from [`crate::stats::chi2`], ~1e-13
//! relative); the chi-square approximation itself is good to a few percent of p in the
//! body when every expected count n/d ≥ 5, which the check requires (it refuses otherwise).
//! X² is discrete, and near 0 — a too-regular sample — its atoms matter (with d = 2 an exact
//! balance, X² = 0, has probability ≈ 0.8/√n): the lower tail is that of a discrete
//! statistic, P(X² ≤ x) with the atom at x, approximated by P(χ² ≤ x + 2d/n), 2d/n being
//! the spacing of attainable values near 0 (the convention of [`crate::stats::discrete`]:
//! the two tails add up to a little more than 1).
//!
//! **Bits** ([`Bits::fraction`], rules in [`super::bits`]): TestU01's convention. Each word
//! becomes a uniform u by the generator's [`UniformMap`](crate::generator::UniformMap); r
//! leading bits of u are dropped, u_r = frac(2^r·u), and a value in {0, …, d − 1} is ⌊u_r·d⌋ —
//! for d = 2^s, bits (w − r − s) … (w − r − 1) of a w-bit word. Words of power-of-two
//! generators (declared width w, u = x/2^w) are handled as integers, exactly; other moduli
//! (MINSTD, m = 2^31 − 1) through u in double precision. Only the generator's declared w bits
//! are used: a test that needs more than the w − r bits left (d > 2^(w−r)) is *skipped* as not
//! applicable — MINSTD has 31 bits, and testing a 32nd would be a harness bug, not a finding.
//! Low bits of power-of-two LCGs are poor (bit k has period 2^(k+1)): r close to w tests
//! exactly those.
//!
//! **Validity**: n/d ≥ 5 (else an error naming the fix); d ≤ 2^24; the value map is exact for
//! d a power of two, and for other d has a relative bias ≤ d/2^(w−r) per cell.
//!
//! Reference: Knuth, TAOCP vol. 2, §3.3.2 A (equidistribution) and §3.3.1 (chi-square);
//! L'Ecuyer & Simard, TestU01 (2007), `sknuth`/`smultin` conventions for r and s.

use super::api::{
    CLASSICAL_TEST, Check, CheckInfo, CheckInput, Counted, SceneRole, SkipReason, Split, boxed,
};
use super::bits::{Bits, KeyStream};
use super::params::CheckParams;
use super::second_level::{self, Step};
use crate::generator::draw::Drawn;
use crate::generator::{BATCH, Generator};
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::{PValue, chi2};
use crate::tally::Tally;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "frequency",
    description: "chi-square equidistribution of n values on d bins, from bits r+1 … r+log2(d) \
                  (from the top) of each word",
    params: "n=N (values; default 2^20), d=D or s=S (bins, d = 2^s; default s=8), r=R (leading \
             bits dropped; default 0), N=REPS (replications; default 1)",
    build: |p| boxed(FrequencyCheck::from_params(p)),
    scene: SceneRole::Skipped {
        rank: 2,
        reason: SkipReason::Always(CLASSICAL_TEST),
    },
}];

/// Minimum expected count per cell for the chi-square approximation (the usual rule).
pub const MIN_EXPECTED: f64 = 5.0;

/// Largest number of cells a counting check allocates (u32 counts: 64 MiB).
pub const MAX_CELLS: u64 = 1 << 24;

/// A finished replication of a chi-square check: statistic X² = `x` with `df` degrees of
/// freedom, p-value `p`, `samples` words consumed (the second level sums the X² and the df).
pub fn chi2_done(mut o: Outcome, x: f64, p: PValue, samples: u64, df: f64) -> Step {
    o.statistic = Some(Statistic {
        name: "chi2".into(),
        value: x,
    });
    o.p_value = Some(p);
    o.samples = samples;
    Step::Done {
        outcome: o,
        df: Some(df),
    }
}

/// The outcome of a replication that ran out of words: *not run*, with the numbers.
pub fn short(needed: u64, had: u64) -> Step {
    let o = Drawn::Short { needed, had }
        .not_run_outcome()
        .unwrap_or_else(|| Outcome::not_run("the stream ended", had));
    Step::Stop(o)
}

/// Pearson's chi-square of `counts` against cell probabilities `probs` (summing to 1) for
/// `total` observations, adjacent cells pooled to expected ≥ [`MIN_EXPECTED`]
/// ([`chi2::pool_cells`]); returns (X², df, p, cells after pooling).
/// Errors: fewer than 2 cells after pooling (the sample is too small for the cells).
pub fn pearson(counts: &[u64], probs: &[f64], total: u64) -> Result<(f64, f64, PValue, usize)> {
    let expected: Vec<f64> = probs.iter().map(|&p| p * total as f64).collect();
    let (obs, exp) = chi2::pool_cells(counts, &expected, MIN_EXPECTED)?;
    if obs.len() < 2 {
        return Err(Error::invalid(
            "chi-square cells",
            format!(
                "after pooling to expected counts ≥ {MIN_EXPECTED} only {} cell is left: \
                 raise n",
                obs.len()
            ),
        ));
    }
    let x = chi2::statistic(&obs, &exp)?;
    let df = (obs.len() - 1) as f64;
    Ok((
        x,
        df,
        pearson_pvalue(df, x, total, obs.len() as u64)?,
        obs.len(),
    ))
}

/// The p-value of a Pearson-type statistic `x` with `df` degrees of freedom from `total`
/// observations over `cells` cells: p = P(χ² ≥ x), and the lower tail as for a discrete
/// statistic, with its atom: P(χ² ≤ x + 2·cells/total). Near X² = 0, moving one observation
/// between two cells of expectation E changes X² by about 2/E, so 2·cells/total is the
/// spacing of the attainable values there; without it an exactly balanced sample (probability
/// ≈ 0.8/√n for two cells) would get a lower tail of 0, a false "too uniform" failure. For
/// large df the shift only makes the lower tail slightly conservative. Values below 0 (the
/// rounding of an exact 0) are taken as 0.
pub fn pearson_pvalue(df: f64, x: f64, total: u64, cells: u64) -> Result<PValue> {
    let x = x.max(0.0);
    let h = 2.0 * cells as f64 / total.max(1) as f64;
    let ln_sf = chi2::ln_sf(df, x)?;
    let ln_cdf = chi2::ln_cdf(df, x + h)?;
    Ok(PValue::from_discrete_tails(ln_sf, ln_cdf))
}

/// X² of counts that all expect `e` (no pooling), computed in one pass.
pub fn equal_cells_statistic<C: Copy + Into<u64>>(counts: &[C], e: f64) -> f64 {
    let mut s = 0.0;
    for &c in counts {
        let d = c.into() as f64 - e;
        s += d * d;
    }
    s / e
}

/// The common parameters of the uniformity checks: `N` (replications, 1 ≤ N ≤ 2^20) and `r`.
pub fn reps_param(p: &CheckParams) -> Result<u64> {
    let n = p.u64_or("N", 1)?;
    if n == 0 || n > second_level::MAX_REPLICATIONS {
        return Err(Error::invalid(
            "N (replications)",
            format!("must be in 1..={}, got {n}", second_level::MAX_REPLICATIONS),
        ));
    }
    Ok(n)
}

/// `r`, the leading bits dropped (0 ≤ r < 64).
pub fn r_param(p: &CheckParams, what: &str) -> Result<u64> {
    let r = p.u64_or("r", 0)?;
    if r >= 64 {
        return Err(Error::invalid(
            format!("{what}: r"),
            format!("must be below 64, got {r}"),
        ));
    }
    Ok(r)
}

/// `d` or `s` (d = 2^s), with a default s.
pub fn bins_param(p: &CheckParams, what: &str, default_s: u32) -> Result<u64> {
    let d = p.u64_opt("d")?;
    let s = p.u64_opt("s")?;
    match (d, s) {
        (Some(_), Some(_)) => Err(Error::invalid(
            format!("{what}: d, s"),
            "give d (cells) or s (d = 2^s), not both",
        )),
        (Some(d), None) => Ok(d),
        (None, Some(s)) if s < 63 => Ok(1 << s),
        (None, Some(s)) => Err(Error::invalid(
            format!("{what}: s"),
            format!("must be below 63, got {s}"),
        )),
        (None, None) => Ok(1 << default_s),
    }
}

/// The chi-square frequency test.
#[derive(Debug, Clone)]
pub struct FrequencyCheck {
    /// Values per replication.
    pub n: u64,
    /// Bins.
    pub d: u64,
    /// Leading bits dropped.
    pub r: u64,
    /// Replications.
    pub reps: u64,
}

impl FrequencyCheck {
    /// From `n`, `d` or `s`, `r`, `N`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let n = p.u64_or("n", 1 << 20)?;
        let d = bins_param(p, "frequency", 8)?;
        let r = r_param(p, "frequency")?;
        let reps = reps_param(p)?;
        p.finish()?;
        let c = FrequencyCheck { n, d, r, reps };
        c.validate()?;
        Ok(c)
    }

    fn validate(&self) -> Result<()> {
        if !(2..=MAX_CELLS).contains(&self.d) {
            return Err(Error::invalid(
                "frequency: d",
                format!("must be in 2..=2^24, got {}", self.d),
            ));
        }
        if (self.n as f64) < MIN_EXPECTED * self.d as f64 || self.n >= 1 << 32 {
            return Err(Error::invalid(
                "frequency: n",
                format!(
                    "gives expected count n/d = {:.3} per bin: need n ≥ 5·d = {} (and n < 2^32)",
                    self.n as f64 / self.d as f64,
                    5 * self.d
                ),
            ));
        }
        Ok(())
    }

    /// Count `n` values into `counts` (zeroed first); `Some(step)` when the stream ended
    /// first.
    fn count_values(
        &self,
        s: &mut KeyStream<'_>,
        counts: &mut [u32],
        n: u64,
    ) -> Result<Option<Step>> {
        counts.iter_mut().for_each(|c| *c = 0);
        let keys = s.keys();
        let start = s.drawn();
        let (d, bits) = (self.d, keys.key_bits);
        let mut left = n;
        while left > 0 {
            let want = left.min(BATCH as u64);
            let batch = s.next(want)?;
            let got = batch.len() as u64;
            if d.is_power_of_two() {
                let shift = bits - d.trailing_zeros();
                for &k in batch {
                    counts[(k >> shift) as usize] += 1;
                }
            } else {
                for &k in batch {
                    counts[keys.digit(k, d) as usize] += 1;
                }
            }
            left -= got;
            if got < want {
                return Ok(Some(short(n, s.drawn() - start)));
            }
        }
        Ok(None)
    }

    /// Pearson's X² of one replication's bin counts (`counts[v]` values in bin v) and its
    /// d − 1 degrees of freedom; the p-value is [`pearson_pvalue`]`(df, X², n, d)`. Public so
    /// that the statistic's null law can be sampled from multinomial counts directly, at
    /// sizes too large to replicate through a generator.
    pub fn statistic<C: Copy + Into<u64>>(&self, counts: &[C]) -> (f64, f64) {
        let n: u64 = counts.iter().map(|&c| c.into()).sum();
        (
            equal_cells_statistic(counts, n as f64 / self.d as f64),
            (self.d - 1) as f64,
        )
    }

    /// One replication's result from its counts of `n` values, read from `samples` words.
    fn judge_counts<C: Copy + Into<u64>>(
        &self,
        keys: Bits,
        counts: &[C],
        n: u64,
        samples: u64,
    ) -> Result<Step> {
        let d = self.d;
        let e = n as f64 / d as f64;
        let (x, df) = self.statistic(counts);
        let p = pearson_pvalue(df, x, n, d)?;
        let (min, max) = counts.iter().fold((u64::MAX, 0), |(a, b), &c| {
            (a.min(c.into()), b.max(c.into()))
        });
        let o = Outcome::new(Verdict::Info)
            .figure("chi2", x)
            .figure("df", df)
            .figure("expected_per_bin", e)
            .figure("min_count", min)
            .figure("max_count", max)
            .figure("bits", keys.describe(d));
        Ok(chi2_done(o, x, p, samples, df))
    }

    fn once(&self, s: &mut KeyStream<'_>, counts: &mut [u32]) -> Result<Step> {
        let start = s.drawn();
        if let Some(stop) = self.count_values(s, counts, self.n)? {
            return Ok(stop);
        }
        self.judge_counts(s.keys(), counts, self.n, s.drawn() - start)
    }
}

impl Check for FrequencyCheck {
    fn id(&self) -> &'static str {
        "frequency"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), self.n.into());
        m.insert("d".into(), self.d.into());
        m.insert("r".into(), self.r.into());
        m.insert("N".into(), self.reps.into());
        m
    }

    fn words_needed(&self) -> u64 {
        self.n.saturating_mul(self.reps)
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let keys = match Bits::fraction(&*input.generator, self.r, self.d) {
            Ok(k) => k,
            Err(reason) => return Ok(Outcome::skipped(reason)),
        };
        let mut s = KeyStream::new(input.generator, keys);
        let mut counts = vec![0u32; self.d as usize];
        second_level::run_replicated(self.reps, &input.bands, |_| self.once(&mut s, &mut counts))
    }

    /// One value per word: additive when there is one replication.
    fn split(&self, g: &mut dyn Generator) -> Option<Split> {
        (self.reps == 1 && Bits::fraction(&*g, self.r, self.d).is_ok()).then_some(Split {
            units: self.n,
            words_per_unit: 1,
        })
    }

    fn count(&self, input: &mut CheckInput<'_>, units: u64) -> Result<Counted> {
        let keys = match Bits::fraction(&*input.generator, self.r, self.d) {
            Ok(k) => k,
            Err(reason) => return Ok(Counted::Done(Outcome::skipped(reason))),
        };
        let mut s = KeyStream::new(input.generator, keys);
        let mut counts = vec![0u32; self.d as usize];
        let stop = self.count_values(&mut s, &mut counts, units)?;
        Ok(counted(stop, &counts, units, s.drawn(), &input.bands))
    }

    fn judge(&self, input: &mut CheckInput<'_>, tally: &Tally) -> Result<Outcome> {
        let keys = match Bits::fraction(&*input.generator, self.r, self.d) {
            Ok(k) => k,
            Err(reason) => return Ok(Outcome::skipped(reason)),
        };
        check_cells(self.id(), tally, self.d)?;
        let step = self.judge_counts(keys, &tally.cells, tally.units, tally.words)?;
        Ok(second_level::judge_single(step, &input.bands))
    }
}

/// A tally of `cells` cells for check `id`, or an error naming the mismatch.
pub fn check_cells(id: &str, tally: &Tally, cells: u64) -> Result<()> {
    if tally.cells.len() as u64 != cells {
        return Err(Error::invalid(
            format!("{id}: tally"),
            format!("has {} cells, the check counts {cells}", tally.cells.len()),
        ));
    }
    Ok(())
}

/// What a counting check's pass found: its cell counts as a [`Tally`] of `units` units read
/// from `words` words, or, when the stream ended first (`stop`), the outcome that says so.
pub(crate) fn counted(
    stop: Option<Step>,
    counts: &[u32],
    units: u64,
    words: u64,
    bands: &crate::stats::Bands,
) -> Counted {
    match stop {
        Some(stop) => Counted::Done(second_level::judge_single(stop, bands)),
        None => Counted::Tally(Tally {
            units,
            words,
            cells: counts.iter().map(|&c| c as u64).collect(),
            extra: Default::default(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exact_balance_is_not_a_failure() {
        // Two cells, n = 2^16, counts exactly n/2: X² = 0. The exact probability of this is
        // C(n, n/2)/2^n ≈ √(2/(πn)) = 0.00312; the lower tail reported must be of that order
        // (not 0, which would be a "too uniform" failure).
        let p = pearson_pvalue(1.0, 0.0, 1 << 16, 2).unwrap();
        let lower = p.one_minus_p();
        assert!(lower > 0.003 && lower < 0.01, "{lower}");
        assert_eq!(p.p(), 1.0);
        // For many degrees of freedom the shift is negligible in the body.
        let a = pearson_pvalue(255.0, 250.0, 1 << 20, 256).unwrap();
        let b = chi2::pvalue(255.0, 250.0).unwrap();
        assert_eq!(a.p(), b.p());
        assert!((a.one_minus_p() / b.one_minus_p() - 1.0).abs() < 1e-2);
    }
}
