//! `weight-distribution`: TestU01's `svaria_WeightDistrib`, the number of k uniforms that fall
//! in an interval.
//!
//! **Defect detected**: groups of consecutive values that land in a sub-interval [α, β) of
//! [0, 1) too regularly or too irregularly — a short period of the selected bits (the low bits
//! of a power-of-two LCG repeat exactly inside a group), values that avoid or crowd a part of
//! the unit interval in clumps.
//!
//! **Statistic**: the keys of successive words (r leading bits dropped, [`Bits::fraction`], as
//! the other checks select bits) are the uniforms u = key/2^w (w bits per key). They are cut
//! into n groups of k consecutive words; W = #{u in the group : α ≤ u < β}, with α = a/d and
//! β = b/d. The counts of W = 0 … k over the n groups are pooled into adjacent cells expecting
//! ≥ 5 each ([`crate::stats::chi2::pool_cells`]) and Pearson's X² compares them with their
//! null expectations.
//!
//! **Null law**: for independent uniform keys the indicator of [α, β) is Bernoulli(p) with
//! p = (⌈β·2^w⌉ − ⌈α·2^w⌉)/2^w exactly (the keys in the interval, counted in integers, so a
//! view of few bits keeps an exact law; p = β − α when α·2^w and β·2^w are integers), and
//! W ~ Binomial(k, p), the n groups independent: the cell counts are exactly multinomial and
//! X² is asymptotically χ² with (cells − 1) degrees of freedom — the usual chi-square regime,
//! every pooled cell expecting ≥ 5. The p-value keeps both tails
//! ([`super::chi_square::pearson_pvalue`]: too good a fit counts, with the atom at X² = 0).
//! Keys of a non-power-of-two modulus are ⌊frac(2^r·x/m)·2^53⌋, uniform to within 1/m, which
//! moves p by at most 2/m. A selection that leaves p = 0 or 1, or fewer than two pooled
//! cells, is *skipped* as not applicable. Calibrated in `tests/calibration_families.rs` (KS
//! of the p-values, treated as continuous).
//!
//! **Sharding**: groups are fixed blocks of k words, so the counts are sums over groups and
//! shards' tallies add up exactly. Cost per word: a subtraction and a comparison.
//!
//! **What it catches** (measured, `tests/families.rs`): the low bits of power-of-two LCGs,
//! whose bit j has period 2^(j+1) — RANDU and ANSI C at `r=24` (their low 7 bits; the top 3
//! of those decide u < 1/8, and a period of 2^7 divides k = 256, so W is the same in every
//! group): p ≈ 1e-2634 at 1000 groups. RANDU's bits 18 … 16 (`r=12`, period 2^17) at 2^12
//! groups: p ≈ 1e-80 (ANSI C there only 1e-2.4; at 2^16 groups 1e-243). Their full words,
//! MINSTD's, xorshift32's and LFib(607, 273)'s pass at 2^16 groups of 256.
//!
//! **Streaming form** ([`accumulator`], the optional `weight-distribution` of a progressive
//! run): BigCrush's parameters — groups of k = 256 consecutive whole words (8, 16, 32 or 64
//! bits, r = 0), the interval [0, 1/8) (the top three bits zero, p = 1/8 exactly at every
//! width) — with the k + 1 counts of W and the group in progress (its weight and length) as
//! the state. Judged on every group complete so far by the same pooled X² and the same
//! two-sided p as the fixed check, so over the same words the counts, X² and p are the fixed
//! check's (`tests/stream_registry.rs`). *Not run* below [`STREAM_MIN_GROUPS`] groups (the
//! fixed check's least n; 1000 groups pool into about 20 cells expecting ≥ 5).
//! Calibration: over 300 seeds each of xoshiro256++, SplitMix64 (64-bit words) and PCG32
//! (32-bit words) at 2^20 words (4096 groups), the p-values are uniform: KS distance 0.044,
//! 0.056 and 0.030 against the 1e-3 critical value 0.113 (`tests/stream_registry.rs`,
//! `--ignored`; 80 seeds at 2^18 words by default; `docs/calibration.md`).
//!
//! References: P. L'Ecuyer and R. Simard, TestU01 user's guide, `svaria_WeightDistrib` (and
//! BigCrush, which runs it with k = 256, α = 0, β = 1/8 at several r); P. L'Ecuyer and
//! R. Simard, *ACM Trans. Math. Softw.* 33(4) (2007), §6.

use super::api::{Check, CheckInfo, CheckInput, Counted, Split, boxed, count_then_judge};
use super::bits::Bits;
use super::params::CheckParams;
use super::stream::api::{Accumulator, add_counts, count_from, counts_from, counts_json};
use crate::generator::draw::stream_words;
use crate::generator::{BATCH, Generator};
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::chi2;
use crate::tally::Tally;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "weight-distribution",
    description: "weight distribution: W = how many of k uniforms fall in [a/d, b/d), \
                  Binomial(k, p) under the null; chi-square over n groups, tails pooled",
    params: "n=N (groups; default 2^16, at least 100), k=K (uniforms per group, 1..=2^16; \
             default 256), a=A, b=B, d=D (the interval [A/D, B/D); default 0, 1, 8), r=R \
             (leading bits dropped; default 0)",
    build: |p| boxed(WeightCheck::from_params(p)),
    scene: super::api::IN_LONG_PROFILES,
}];

/// The largest group size k.
pub const MAX_K: u64 = 1 << 16;

/// The weight-distribution test (see the module docs).
#[derive(Debug, Clone)]
pub struct WeightCheck {
    /// Groups counted.
    pub n: u64,
    /// Uniforms (words) per group.
    pub k: u64,
    /// α = a/d.
    pub a: u64,
    /// β = b/d.
    pub b: u64,
    /// The denominator of α and β.
    pub d: u64,
    /// Leading bits dropped.
    pub r: u64,
}

/// The interval in keys of `key_bits` bits: [lo, lo + width) holds the keys with
/// a/d ≤ key/2^key_bits < b/d, i.e. lo = ⌈a·2^key_bits/d⌉, lo + width = ⌈b·2^key_bits/d⌉
/// (exact, in 128-bit integers). `None` when the interval holds no key or every key.
pub fn key_interval(a: u64, b: u64, d: u64, key_bits: u32) -> Option<(u64, u64)> {
    let ceil = |x: u64| ((x as u128) << key_bits).div_ceil(d as u128);
    let (lo, hi) = (ceil(a), ceil(b));
    let all = 1u128 << key_bits;
    (hi > lo && hi - lo < all).then(|| (lo as u64, (hi - lo) as u64))
}

/// P(W = w), w = 0 ..= k, for W ~ Binomial(k, p), 0 < p < 1: exp(ln C(k, w) + w ln p +
/// (k − w) ln(1 − p)), ln C by its recurrence and ln(1 − p) by `ln_1p` (relative error
/// ≈ k·2^−52, far below what a chi-square of counts can see).
pub fn binomial_pmf(k: u64, p: f64) -> Vec<f64> {
    let (lp, lq) = (p.ln(), (-p).ln_1p());
    let mut ln_c = 0.0f64;
    (0..=k)
        .map(|w| {
            if w > 0 {
                ln_c += ((k - w + 1) as f64).ln() - (w as f64).ln();
            }
            (ln_c + w as f64 * lp + (k - w) as f64 * lq).exp()
        })
        .collect()
}

impl WeightCheck {
    /// From `n=…,k=…,a=…,b=…,d=…,r=…`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let n = p.u64_or("n", 1 << 16)?;
        let k = p.u64_or("k", 256)?;
        let a = p.u64_or("a", 0)?;
        let b = p.u64_or("b", 1)?;
        let d = p.u64_or("d", 8)?;
        let r = super::chi_square::r_param(p, "weight-distribution")?;
        p.finish()?;
        if !(100..=1 << 40).contains(&n) {
            return Err(Error::invalid(
                "weight-distribution: n",
                format!("must be in 100..=2^40 groups, got {n}"),
            ));
        }
        if !(1..=MAX_K).contains(&k) {
            return Err(Error::invalid(
                "weight-distribution: k",
                format!("must be in 1..=2^16 uniforms per group, got {k}"),
            ));
        }
        if !(2..=1 << 32).contains(&d) {
            return Err(Error::invalid(
                "weight-distribution: d",
                format!("must be in 2..=2^32, got {d}"),
            ));
        }
        if !(a < b && b <= d) || (a == 0 && b == d) {
            return Err(Error::invalid(
                "weight-distribution: a, b",
                format!(
                    "need 0 ≤ a < b ≤ d and [a/d, b/d) smaller than [0, 1), got a = {a}, \
                     b = {b}, d = {d}"
                ),
            ));
        }
        Ok(WeightCheck { n, k, a, b, d, r })
    }

    /// The key selection and the interval in keys, or the *skipped* outcome.
    fn keys_of(&self, g: &dyn Generator) -> std::result::Result<(Bits, u64, u64), Box<Outcome>> {
        let skip = |why: String| Box::new(Outcome::skipped(format!("not applicable: {why}")));
        let keys = Bits::fraction(g, self.r, 2).map_err(skip)?;
        let (lo, width) = key_interval(self.a, self.b, self.d, keys.key_bits).ok_or_else(|| {
            skip(format!(
                "[{}/{}, {}/{}) holds no key or every key of {} bits",
                self.a, self.d, self.b, self.d, keys.key_bits
            ))
        })?;
        Ok((keys, lo, width))
    }

    fn count_groups(&self, input: &mut CheckInput<'_>, groups: u64) -> Result<Counted> {
        let (keys, lo, width) = match self.keys_of(&*input.generator) {
            Ok(x) => x,
            Err(skipped) => return Ok(Counted::Done(*skipped)),
        };
        let mut counts = vec![0u64; self.k as usize + 1];
        let mut vals = vec![0u64; BATCH];
        let (mut w, mut in_group) = (0usize, 0u64);
        let k = self.k;
        let words = groups.saturating_mul(k);
        let drawn = stream_words(&mut *input.generator, words, |batch| {
            let vals = &mut vals[..batch.len()];
            keys.pick_into(batch, vals);
            for &key in vals.iter() {
                w += usize::from(key.wrapping_sub(lo) < width);
                in_group += 1;
                if in_group == k {
                    counts[w] += 1;
                    (w, in_group) = (0, 0);
                }
            }
        })?;
        if let Some(o) = drawn.not_run_outcome() {
            return Ok(Counted::Done(o));
        }
        Ok(Counted::Tally(Tally {
            units: groups,
            words,
            cells: counts,
            extra: Default::default(),
        }))
    }

    fn judge_tally(
        &self,
        key_bits: u32,
        bits: String,
        width: u64,
        tally: &Tally,
        bands: &crate::stats::Bands,
    ) -> Result<Outcome> {
        super::chi_square::check_cells(self.id(), tally, self.k + 1)?;
        let p = width as f64 / 2f64.powi(key_bits as i32);
        let expected: Vec<f64> = binomial_pmf(self.k, p)
            .iter()
            .map(|&q| q * tally.units as f64)
            .collect();
        let (obs, exp) =
            chi2::pool_cells(&tally.cells, &expected, super::chi_square::MIN_EXPECTED)?;
        if obs.len() < 2 {
            return Ok(Outcome::skipped(format!(
                "not applicable: {} groups leave one cell after pooling to expected counts \
                 ≥ {} (raise n)",
                tally.units,
                super::chi_square::MIN_EXPECTED
            )));
        }
        let x = chi2::statistic(&obs, &exp)?;
        let df = (obs.len() - 1) as f64;
        let pv = super::chi_square::pearson_pvalue(df, x, tally.units, obs.len() as u64)?;
        let mean = tally
            .cells
            .iter()
            .enumerate()
            .map(|(w, &c)| w as f64 * c as f64)
            .sum::<f64>()
            / tally.units as f64;
        let mut o = Outcome::new(Verdict::Info)
            .figure("groups", tally.units)
            .figure("k", self.k)
            .figure("p", p)
            .figure("mean_w", mean)
            .figure("expected_mean_w", self.k as f64 * p)
            .figure("chi2", x)
            .figure("df", df)
            .figure("cells", obs.len())
            .figure("bits", bits);
        o.statistic = Some(Statistic {
            name: "chi2".into(),
            value: x,
        });
        o = o.with_p(pv, bands);
        o.samples = tally.words;
        Ok(o)
    }
}

impl Check for WeightCheck {
    fn id(&self) -> &'static str {
        "weight-distribution"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), self.n.into());
        m.insert("k".into(), self.k.into());
        m.insert("a".into(), self.a.into());
        m.insert("b".into(), self.b.into());
        m.insert("d".into(), self.d.into());
        m.insert("r".into(), self.r.into());
        m
    }

    fn words_needed(&self) -> u64 {
        self.n.saturating_mul(self.k)
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        count_then_judge(self, input, self.n)
    }

    /// Groups of k words: additive.
    fn split(&self, g: &mut dyn Generator) -> Option<Split> {
        self.keys_of(&*g).ok().map(|_| Split {
            units: self.n,
            words_per_unit: self.k,
        })
    }

    fn count(&self, input: &mut CheckInput<'_>, units: u64) -> Result<Counted> {
        self.count_groups(input, units)
    }

    fn judge(&self, input: &mut CheckInput<'_>, tally: &Tally) -> Result<Outcome> {
        let (keys, _, width) = match self.keys_of(&*input.generator) {
            Ok(x) => x,
            Err(skipped) => return Ok(*skipped),
        };
        self.judge_tally(keys.key_bits, keys.describe(2), width, tally, &input.bands)
    }
}

/// Groups the streaming form needs before it is judged (as the fixed check's least `n`).
pub const STREAM_MIN_GROUPS: u64 = 100;

/// Words per group of the streaming form (BigCrush's k).
const STREAM_K: u64 = 256;

/// The streaming form (module docs): groups of 256 whole words, the interval [0, 1/8); the
/// group in progress is part of the state and is dropped by [`Accumulator::absorb`].
pub struct WeightAccumulator {
    bits: u32,
    /// Groups by weight W = 0 ..= k.
    counts: Vec<u64>,
    /// Weight of the group in progress.
    w: u64,
    /// Words of the group in progress.
    in_group: u64,
    words: u64,
}

/// The streaming form for words of `bits` bits (8, 16, 32 or 64).
pub fn accumulator(bits: u32) -> Box<dyn Accumulator> {
    Box::new(WeightAccumulator {
        bits,
        counts: vec![0; STREAM_K as usize + 1],
        w: 0,
        in_group: 0,
        words: 0,
    })
}

impl WeightAccumulator {
    /// The keys in [0, 1/8): those below 2^(bits − 3).
    fn width(&self) -> u64 {
        1u64 << (self.bits - 3)
    }
}

impl Accumulator for WeightAccumulator {
    fn id(&self) -> &'static str {
        "weight-distribution"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        BTreeMap::from([
            ("k".to_string(), STREAM_K.into()),
            ("a".to_string(), 0.into()),
            ("b".to_string(), 1.into()),
            ("d".to_string(), 8.into()),
        ])
    }

    fn feed(&mut self, words: &[u64]) {
        self.words += words.len() as u64;
        let width = self.width();
        let (mut w, mut in_group) = (self.w, self.in_group);
        for &x in words {
            w += u64::from(x < width);
            in_group += 1;
            if in_group == STREAM_K {
                self.counts[w as usize] += 1;
                (w, in_group) = (0, 0);
            }
        }
        (self.w, self.in_group) = (w, in_group);
    }

    fn words(&self) -> u64 {
        self.words
    }

    fn evaluate(&self, bands: &crate::stats::Bands) -> Outcome {
        let groups: u64 = self.counts.iter().sum();
        if groups < STREAM_MIN_GROUPS {
            return Outcome::not_run(
                format!(
                    "needs {STREAM_MIN_GROUPS} complete groups of {STREAM_K} words, has {groups}"
                ),
                self.words,
            );
        }
        let check = WeightCheck {
            n: groups,
            k: STREAM_K,
            a: 0,
            b: 1,
            d: 8,
            r: 0,
        };
        let tally = Tally {
            units: groups,
            words: self.words,
            cells: self.counts.clone(),
            extra: Default::default(),
        };
        let bits = format!("the whole {}-bit word", self.bits);
        match check.judge_tally(self.bits, bits, self.width(), &tally, bands) {
            Ok(o) => match o.verdict {
                Verdict::Skipped { reason } => Outcome::not_run(reason, self.words),
                _ => o,
            },
            Err(e) => Outcome::not_run(e.to_string(), self.words),
        }
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "counts": counts_json(&self.counts),
            "w": self.w.to_string(),
            "in_group": self.in_group.to_string(),
            "words": self.words.to_string(),
        })
    }

    fn restore(&mut self, s: &serde_json::Value) -> Result<()> {
        let counts = counts_from(s, "counts", STREAM_K as usize + 1)?;
        let (w, in_group, words) = (
            count_from(s, "w")?,
            count_from(s, "in_group")?,
            count_from(s, "words")?,
        );
        if in_group >= STREAM_K || w > in_group || in_group > words {
            return Err(Error::invalid(
                "checkpoint state",
                "weight-distribution: the group in progress does not fit the words",
            ));
        }
        (self.counts, self.w, self.in_group, self.words) = (counts, w, in_group, words);
        Ok(())
    }

    fn absorb(&mut self, s: &serde_json::Value) -> Result<()> {
        add_counts(
            &mut self.counts,
            &counts_from(s, "counts", STREAM_K as usize + 1)?,
        )?;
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
    fn the_interval_counts_its_keys() {
        // [0, 1/8) of 3-bit keys is key 0; of 32-bit keys, 2^29 keys.
        assert_eq!(key_interval(0, 1, 8, 3), Some((0, 1)));
        assert_eq!(key_interval(0, 1, 8, 32), Some((0, 1 << 29)));
        // [1/3, 2/3) of 2-bit keys: keys 2 (0.5) only; of 64-bit keys, exact ceilings.
        assert_eq!(key_interval(1, 2, 3, 2), Some((2, 1)));
        let (lo, w) = key_interval(1, 2, 3, 64).unwrap();
        assert_eq!(lo, (1u128 << 64).div_ceil(3) as u64);
        assert_eq!(w, ((2u128 << 64).div_ceil(3) - lo as u128) as u64);
        // [0, 1/8) of 2-bit keys holds key 0 (u = 0), [1/8, 2/8) none; [1/8, 1) of 1-bit
        // keys holds key 1 only, and [0, 7/8) of 1-bit keys both (p = 1: not applicable).
        assert_eq!(key_interval(0, 1, 8, 2), Some((0, 1)));
        assert_eq!(key_interval(1, 2, 8, 2), None);
        assert_eq!(key_interval(1, 8, 8, 1), Some((1, 1)));
        assert_eq!(key_interval(0, 7, 8, 1), None);
    }

    #[test]
    fn the_binomial_is_a_law() {
        let q = binomial_pmf(256, 0.125);
        assert!((q.iter().sum::<f64>() - 1.0).abs() < 1e-13);
        // P(W = 0) = (7/8)^256, by hand in logarithms.
        assert!((q[0] / (256.0 * (0.875f64).ln()).exp() - 1.0).abs() < 1e-13);
        let q = binomial_pmf(4, 0.5);
        for (w, c) in [1.0, 4.0, 6.0, 4.0, 1.0].iter().enumerate() {
            assert!((q[w] - c / 16.0).abs() < 1e-16, "{w}");
        }
    }
}
