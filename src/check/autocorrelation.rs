//! `autocorrelation`: bitwise autocorrelation at lags 1 … D (TestU01's `sstring_AutoCor`).
//!
//! **Defect detected**: bits that agree with (or differ from) the bit d places before them
//! more often than chance — a low bit that alternates or is stuck, a shift-register sequence
//! whose taps are close, words repeating at a short distance.
//!
//! **Statistic**: the s bits of each word (r leading bits dropped, [`Bits::field`], the most
//! significant first) are read as one bit stream b_1, b_2, …, cut into blocks of [`BLOCK`]
//! words (L = BLOCK·s bits). For each lag d = 1 … D, A_d = Σ b_i ⊕ b_(i+d) over the L − d
//! pairs inside each block, summed over the blocks.
//!
//! **Null law** (exact): for independent fair bits, the map (b_1 … b_L) ↦ (b_1 … b_d,
//! b_1 ⊕ b_(1+d), …, b_(L−d) ⊕ b_L) is a bijection of {0, 1}^L, so within a block the L − d
//! XORs are independent fair bits, and blocks are independent: A_d ~ Binomial(m_d, ½) with
//! m_d = blocks·(L − d), exactly, at any size. Each lag's two tails come from the binomial law
//! ([`crate::stats::discrete`]; discrete convention, so conservative). Different lags are
//! uncorrelated (E[(−1)^(b_i+b_(i+d)+b_j+b_(j+d'))] = 0 for d ≠ d') and jointly asymptotically
//! normal, so asymptotically independent: the reported p-value is the smallest tail over the D
//! lags adjusted by Šidák for D comparisons ([`crate::stats::pvalue::sidak`], side kept,
//! capped at ½) — exact in the limit, conservative for the discrete tails. Calibrated in
//! `tests/calibration_families.rs` (the discrete rule P(min tail ≤ α/2) ≤ α).
//!
//! **Sharding**: pairs never cross a block, so the counts are sums over blocks and shards'
//! tallies add up exactly (n is rounded up to whole blocks; D of every L pairs are not formed).
//! Cost per word: s/64 · D xor-and-popcounts of packed bits.
//!
//! **What it catches** (measured, `tests/families.rs`): the lowest bit of a power-of-two LCG
//! with odd increment, which alternates (`view=low=1` on ANSI C: A_1 = m_1, every pair
//! differs; A_2 = 0); RANDU's stuck lowest bit (A_d = 0 at every lag).
//!
//! **Streaming form** ([`accumulator`], the optional `autocorrelation` of a progressive run,
//! `run --until SIZE --accumulators +autocorrelation`): every bit of each word (s = the word's
//! width), lags 1 … [`STREAM_LAGS`] = 32, blocks of [`BLOCK`] words; the state is the 32 lag
//! sums, the blocks counted and the words of the block in progress, so the same words give
//! bitwise the same state however they are cut. The law above is exact from the first complete
//! block (before it: *not run*); a lag's binomial tails are computed exactly to m/4 = 1e10
//! (≈ 6·10^8 64-bit words, 5 GB) and from the normal limit beyond (error of order 4/m for
//! p = ½, [`lag_pvalue`]), so a long progressive run is judged at every checkpoint. Calibration: over 300 seeds each of
//! xoshiro256++ and SplitMix64 (64-bit words) and PCG32 (32-bit), 2^18 words a seed, the
//! two-sided p (twice the smaller tail, Šidák over 32 lags, capped at ½ — a discrete statistic)
//! has false-alarm rates 0.007/0.047/0.087, 0.013/0.063/0.110 and 0.007/0.040/0.107 at
//! α = 0.01/0.05/0.1, within binomial noise of α (`tests/stream_registry.rs`, `--ignored`; 80
//! seeds by default). Cost ≈ 32 xor-popcounts per 64 bits read.
//!
//! References: P. L'Ecuyer and R. Simard, TestU01 user's guide, `sstring_AutoCor`;
//! A. Menezes, P. van Oorschot and S. Vanstone, *Handbook of Applied Cryptography* (1996),
//! §5.4.4 (the autocorrelation test); Z. Šidák, *J. Amer. Statist. Assoc.* 62 (1967).

use super::api::{Check, CheckInfo, CheckInput, Counted, Split, boxed, count_then_judge};
use super::bits::{Bits, field_or_skip};
use super::params::CheckParams;
use super::stream::api::{Accumulator, add_counts, count_from, counts_from, counts_json};
use crate::generator::draw::stream_words;
use crate::generator::{BATCH, Generator};
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::special::ln_erfc;
use crate::stats::{Bands, PValue, discrete, pvalue::sidak};
use crate::tally::Tally;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "autocorrelation",
    description: "bitwise autocorrelation: A_d = Σ b_i xor b_(i+d) over the bit stream at lags \
                  d = 1 … D, each exactly Binomial(m_d, ½), the worst lag adjusted by Šidák",
    params: "n=N (words; default 2^22, whole blocks of 2^12), d=D (largest lag, 1..=256; \
             default 32), r=R (leading bits dropped; default 0), s=S (bits per word; default \
             the usable width)",
    build: |p| boxed(AutocorrelationCheck::from_params(p)),
    scene: super::api::IN_LONG_PROFILES,
}];

/// Words per block.
pub const BLOCK: u64 = 1 << 12;

/// The largest lag.
pub const MAX_LAG: u64 = 256;

/// The autocorrelation test (see the module docs).
#[derive(Debug, Clone)]
pub struct AutocorrelationCheck {
    /// Blocks of [`BLOCK`] words.
    pub blocks: u64,
    /// The largest lag D.
    pub d: u32,
    /// Leading bits dropped.
    pub r: u32,
    /// Bits per word, if given.
    pub s: Option<u32>,
}

/// A_d for d = 1 ..= `lags` over the first `bits` bits of `chunks` (bit i is bit 63 − i % 64
/// of chunk i / 64), added to `sums[d − 1]`. `chunks` must hold at least ⌈bits/64⌉ + lags/64
/// + 1 words, zero past the bits (so every partner word exists; the padding is masked off).
pub fn add_lag_sums(chunks: &[u64], bits: u64, lags: u32, sums: &mut [u64]) {
    assert!(
        chunks.len() as u64 > bits.div_ceil(64) + lags as u64 / 64,
        "add_lag_sums: chunks not padded"
    );
    for d in 1..=lags as u64 {
        if d >= bits {
            break;
        }
        let pairs = bits - d;
        let (q, sh) = ((d / 64) as usize, (d % 64) as u32);
        // Every chunk holding a first bit of a pair, the last one masked to the pairs left.
        let used = pairs.div_ceil(64) as usize;
        let rest = (pairs % 64) as u32;
        let last_mask = if rest == 0 {
            u64::MAX
        } else {
            !(u64::MAX >> rest)
        };
        let here = &chunks[..used];
        let acc: u64 = if sh == 0 {
            let there = &chunks[q..q + used];
            let body: u64 = here[..used - 1]
                .iter()
                .zip(there)
                .map(|(&a, &b)| (a ^ b).count_ones() as u64)
                .sum();
            body + ((here[used - 1] ^ there[used - 1]) & last_mask).count_ones() as u64
        } else {
            let (hi, lo) = (&chunks[q..q + used], &chunks[q + 1..q + 1 + used]);
            let partner = |j: usize| (hi[j] << sh) | (lo[j] >> (64 - sh));
            let body: u64 = here[..used - 1]
                .iter()
                .zip(hi.iter().zip(lo))
                .map(|(&a, (&h, &l))| (a ^ ((h << sh) | (l >> (64 - sh)))).count_ones() as u64)
                .sum();
            body + ((here[used - 1] ^ partner(used - 1)) & last_mask).count_ones() as u64
        };
        sums[d as usize - 1] += acc;
    }
}

/// Above this variance m/4 the binomial routine's regime ends ([`discrete::binomial_pvalue`]
/// supports n·p·(1−p) ≤ 1e10) and the lag's tails come from the normal limit.
const NORMAL_ABOVE: f64 = 1e10;

/// Both tails of A ~ Binomial(m, ½) at `a`: exact to m/4 = 1e10 (≈ 6·10^8 words of 64 bits
/// a lag), then the normal limit with continuity correction, whose error for p = ½ (no skew:
/// the Edgeworth term of order 1/√(m/4) vanishes) is of order 4/m < 1e-10 in each tail.
fn lag_pvalue(m: u64, a: u64) -> Result<PValue> {
    let var = m as f64 / 4.0;
    if var <= NORMAL_ABOVE {
        return discrete::binomial_pvalue(m, 0.5, a);
    }
    let (mean, sd) = (m as f64 / 2.0, var.sqrt());
    let z_hi = (a as f64 - 0.5 - mean) / sd;
    let z_lo = (a as f64 + 0.5 - mean) / sd;
    let ln2 = std::f64::consts::LN_2;
    let sf = ln_erfc(z_hi / std::f64::consts::SQRT_2) - ln2;
    let cdf = ln_erfc(-z_lo / std::f64::consts::SQRT_2) - ln2;
    Ok(PValue::from_discrete_tails(sf, cdf))
}

/// The lag whose A_d is least likely (the smaller binomial tail), that tail, and every lag's
/// z-score, for lag sums `sums` (A_1 … A_D) over `blocks` blocks of `block_bits` bits each.
fn worst_lag(sums: &[u64], blocks: u64, block_bits: u64) -> Result<(usize, PValue, Vec<f64>)> {
    let mut worst: Option<(usize, PValue)> = None;
    let mut z = Vec::with_capacity(sums.len());
    for (i, &a) in sums.iter().enumerate() {
        let m = blocks * (block_bits - (i as u64 + 1));
        let p = lag_pvalue(m, a)?;
        z.push((a as f64 - m as f64 / 2.0) / (m as f64 / 4.0).sqrt());
        if worst.is_none_or(|(_, w)| p.ln_min_tail() < w.ln_min_tail()) {
            worst = Some((i, p));
        }
    }
    let (i, p) = worst.ok_or_else(|| Error::invalid("autocorrelation", "no lag"))?;
    Ok((i, p, z))
}

impl AutocorrelationCheck {
    /// From `n=…,d=…,r=…,s=…`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let n = p.u64_or("n", 1 << 22)?;
        let d = p.u64_or("d", 32)?;
        let r = p.u64_or("r", 0)?;
        let s = p.u64_opt("s")?;
        p.finish()?;
        if n == 0 || n > 1 << 44 {
            return Err(Error::invalid(
                "autocorrelation: n",
                format!("must be in 1..=2^44 words, got {n}"),
            ));
        }
        if !(1..=MAX_LAG).contains(&d) {
            return Err(Error::invalid(
                "autocorrelation: d",
                format!("must be in 1..={MAX_LAG}, got {d}"),
            ));
        }
        if r >= 64 {
            return Err(Error::invalid(
                "autocorrelation: r",
                format!("must be below 64, got {r}"),
            ));
        }
        if let Some(s) = s
            && !(1..=64).contains(&s)
        {
            return Err(Error::invalid(
                "autocorrelation: s",
                format!("must be in 1..=64 bits per word, got {s}"),
            ));
        }
        Ok(AutocorrelationCheck {
            blocks: n.div_ceil(BLOCK),
            d: d as u32,
            r: r as u32,
            s: s.map(|s| s as u32),
        })
    }

    fn bits_of(&self, g: &dyn Generator) -> std::result::Result<(u32, Bits), Box<Outcome>> {
        let usable = Bits::field_width(g);
        let s = self.s.unwrap_or(usable.saturating_sub(self.r)).max(1);
        field_or_skip(g, self.r, s, "autocorrelation").map(|p| (s, p))
    }

    /// Bits per block, L = BLOCK·s.
    fn block_bits(s: u32) -> u64 {
        BLOCK * s as u64
    }

    fn count_blocks(&self, input: &mut CheckInput<'_>, blocks: u64) -> Result<Counted> {
        let (s, picker) = match self.bits_of(&*input.generator) {
            Ok(x) => x,
            Err(skipped) => return Ok(Counted::Done(*skipped)),
        };
        let bits = Self::block_bits(s);
        let mut chunks = vec![0u64; (bits.div_ceil(64) + self.d as u64 / 64 + 2) as usize];
        let mut sums = vec![0u64; self.d as usize];
        let mut vals = vec![0u64; BATCH];
        let (mut filled, mut acc, mut nacc, mut words_in) = (0usize, 0u128, 0u32, 0u64);
        let lags = self.d;
        let words = blocks.saturating_mul(BLOCK);
        let drawn = stream_words(&mut *input.generator, words, |batch| {
            let vals = &mut vals[..batch.len()];
            picker.pick_into(batch, vals);
            for &v in vals.iter() {
                // Append s bits, most significant first.
                acc = (acc << s) | v as u128;
                nacc += s;
                if nacc >= 64 {
                    nacc -= 64;
                    chunks[filled] = (acc >> nacc) as u64;
                    filled += 1;
                    acc &= (1u128 << nacc) - 1;
                }
                words_in += 1;
                if words_in == BLOCK {
                    if nacc > 0 {
                        chunks[filled] = (acc << (64 - nacc)) as u64;
                    }
                    add_lag_sums(&chunks, bits, lags, &mut sums);
                    (filled, acc, nacc, words_in) = (0, 0, 0, 0);
                }
            }
        })?;
        if let Some(o) = drawn.not_run_outcome() {
            return Ok(Counted::Done(o));
        }
        Ok(Counted::Tally(Tally {
            units: blocks,
            words,
            cells: sums,
            extra: Default::default(),
        }))
    }

    fn judge_tally(&self, s: u32, picker: &Bits, tally: &Tally, bands: &Bands) -> Result<Outcome> {
        super::chi_square::check_cells(self.id(), tally, self.d as u64)?;
        let (i, p, z) = worst_lag(&tally.cells, tally.units, Self::block_bits(s))?;
        let mut o = Outcome::new(Verdict::Info)
            .figure("words", tally.words)
            .figure("bits_per_word", s)
            .figure("bits", picker.describe_field())
            .figure("lags", self.d)
            .figure("worst_lag", i + 1)
            .figure(
                "worst_lag_log10_min_tail",
                p.ln_min_tail() / std::f64::consts::LN_10,
            )
            .figure("z", &z);
        o.statistic = Some(Statistic {
            name: "A_d".into(),
            value: tally.cells[i] as f64,
        });
        o = o.with_p(sidak(&p, self.d as usize), bands);
        o.samples = tally.words;
        Ok(o)
    }
}

impl Check for AutocorrelationCheck {
    fn id(&self) -> &'static str {
        "autocorrelation"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), serde_json::json!(self.blocks * BLOCK));
        m.insert("d".into(), serde_json::json!(self.d));
        m.insert("r".into(), serde_json::json!(self.r));
        if let Some(s) = self.s {
            m.insert("s".into(), serde_json::json!(s));
        }
        m
    }

    fn words_needed(&self) -> u64 {
        self.blocks.saturating_mul(BLOCK)
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        count_then_judge(self, input, self.blocks)
    }

    /// Blocks of [`BLOCK`] words, pairs inside a block only: additive.
    fn split(&self, g: &mut dyn Generator) -> Option<Split> {
        self.bits_of(&*g).ok().map(|_| Split {
            units: self.blocks,
            words_per_unit: BLOCK,
        })
    }

    fn count(&self, input: &mut CheckInput<'_>, units: u64) -> Result<Counted> {
        self.count_blocks(input, units)
    }

    fn judge(&self, input: &mut CheckInput<'_>, tally: &Tally) -> Result<Outcome> {
        let (s, picker) = match self.bits_of(&*input.generator) {
            Ok(x) => x,
            Err(skipped) => return Ok(*skipped),
        };
        self.judge_tally(s, &picker, tally, &input.bands)
    }
}

/// The largest lag of the streaming form.
pub const STREAM_LAGS: u32 = 32;

/// The streaming form (module docs): every bit of each word (s = the word's width, r = 0),
/// lags 1 … [`STREAM_LAGS`], blocks of [`BLOCK`] words; the words of the block in progress are
/// part of the state and are dropped by [`Accumulator::absorb`]. *Not run* until one block is
/// complete (the law is exact from there).
pub struct AutocorrelationAccumulator {
    bits: u32,
    sums: Vec<u64>,
    blocks: u64,
    pending: Vec<u64>,
    chunks: Vec<u64>,
    words: u64,
}

/// The streaming autocorrelation test for words of `bits` bits (8, 16, 32 or 64).
pub fn accumulator(bits: u32) -> Box<dyn Accumulator> {
    Box::new(AutocorrelationAccumulator::new(bits))
}

impl AutocorrelationAccumulator {
    /// For words of `bits` bits.
    pub fn new(bits: u32) -> Self {
        let block_bits = BLOCK * bits as u64;
        AutocorrelationAccumulator {
            bits,
            sums: vec![0; STREAM_LAGS as usize],
            blocks: 0,
            pending: Vec::with_capacity(BLOCK as usize),
            chunks: vec![0; (block_bits.div_ceil(64) + STREAM_LAGS as u64 / 64 + 2) as usize],
            words: 0,
        }
    }

    /// Pack the complete block (most significant bit of each word first) and add its lag sums.
    fn close_block(&mut self) {
        let s = self.bits;
        if s == 64 {
            self.chunks[..BLOCK as usize].copy_from_slice(&self.pending);
        } else {
            let per = (64 / s) as usize;
            for (c, group) in self.chunks.iter_mut().zip(self.pending.chunks(per)) {
                *c = group.iter().fold(0u64, |acc, &w| (acc << s) | w);
            }
        }
        add_lag_sums(&self.chunks, BLOCK * s as u64, STREAM_LAGS, &mut self.sums);
        self.blocks += 1;
        self.pending.clear();
    }
}

impl Accumulator for AutocorrelationAccumulator {
    fn id(&self) -> &'static str {
        "autocorrelation"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        BTreeMap::from([
            ("block".to_string(), BLOCK.into()),
            ("d".to_string(), STREAM_LAGS.into()),
        ])
    }

    fn feed(&mut self, words: &[u64]) {
        self.words += words.len() as u64;
        crate::check::stream::api::feed_in_blocks(
            self,
            words,
            BLOCK as usize,
            |a| &mut a.pending,
            Self::close_block,
        );
    }

    fn words(&self) -> u64 {
        self.words
    }

    fn evaluate(&self, bands: &Bands) -> Outcome {
        if self.blocks == 0 {
            return Outcome::not_run(
                format!("needs a complete block of {BLOCK} words"),
                self.words,
            );
        }
        let block_bits = BLOCK * self.bits as u64;
        match worst_lag(&self.sums, self.blocks, block_bits) {
            Ok((i, p, _)) => {
                let mut o = Outcome {
                    statistic: Some(Statistic {
                        name: "A_d".into(),
                        value: self.sums[i] as f64,
                    }),
                    ..Outcome::new(Verdict::Info)
                }
                .with_p(sidak(&p, self.sums.len()), bands)
                .figure("blocks", self.blocks)
                .figure("worst_lag", i + 1)
                .figure(
                    "worst_lag_log10_min_tail",
                    p.ln_min_tail() / std::f64::consts::LN_10,
                );
                o.samples = self.words;
                o
            }
            Err(e) => Outcome::not_run(e.to_string(), self.words),
        }
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "sums": counts_json(&self.sums),
            "blocks": self.blocks.to_string(),
            "pending": counts_json(&self.pending),
            "words": self.words.to_string(),
        })
    }

    fn restore(&mut self, s: &serde_json::Value) -> Result<()> {
        let bad =
            |what: &str| Error::invalid("checkpoint state", format!("autocorrelation: {what}"));
        let sums = counts_from(s, "sums", STREAM_LAGS as usize)?;
        let blocks = count_from(s, "blocks")?;
        let words = count_from(s, "words")?;
        let left = s
            .get("pending")
            .and_then(|p| p.as_array())
            .map(Vec::len)
            .filter(|&l| (l as u64) < BLOCK && blocks.saturating_mul(BLOCK) + l as u64 <= words)
            .ok_or_else(|| bad("the block in progress does not fit the words read"))?;
        let pending = counts_from(s, "pending", left)?;
        let full = if self.bits >= 64 {
            u64::MAX
        } else {
            (1u64 << self.bits) - 1
        };
        if pending.iter().any(|&w| w > full) {
            return Err(bad(
                "a word of the block in progress is wider than the words",
            ));
        }
        self.sums = sums;
        self.blocks = blocks;
        self.pending = pending;
        self.words = words;
        Ok(())
    }

    fn absorb(&mut self, s: &serde_json::Value) -> Result<()> {
        add_counts(
            &mut self.sums,
            &counts_from(s, "sums", STREAM_LAGS as usize)?,
        )?;
        add_counts(
            std::slice::from_mut(&mut self.blocks),
            &[count_from(s, "blocks")?],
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
    fn the_normal_limit_meets_the_binomial_at_its_bound() {
        // Just inside the binomial routine's regime, the normal limit agrees with it to far
        // below the bands' resolution, at the centre and 5 sd out.
        let m = 39_999_000_000u64;
        let sd = (m as f64 / 4.0).sqrt();
        for off in [0.0, 1.0, -3.0, 5.0, -5.0] {
            let a = (m as f64 / 2.0 + off * sd) as u64;
            let exact = discrete::binomial_pvalue(m, 0.5, a).unwrap();
            let (mean, ln2) = (m as f64 / 2.0, std::f64::consts::LN_2);
            let sf = ln_erfc((a as f64 - 0.5 - mean) / sd / std::f64::consts::SQRT_2) - ln2;
            let cdf = ln_erfc(-(a as f64 + 0.5 - mean) / sd / std::f64::consts::SQRT_2) - ln2;
            let normal = PValue::from_discrete_tails(sf, cdf);
            let (e, n) = (exact.ln_min_tail(), normal.ln_min_tail());
            assert!((e - n).abs() < 1e-4 * e.abs().max(1.0), "{off}: {e} {n}");
        }
        // Beyond it, the lag's p-value is the normal one (not an error).
        let m = 1u64 << 40;
        assert!(lag_pvalue(m, m / 2).is_ok());
        assert!(lag_pvalue(m, m / 2 + (1 << 22)).unwrap().ln_min_tail() < -20.0);
    }

    #[test]
    fn lag_sums_match_a_bit_by_bit_count() {
        // 300 bits of a fixed pattern, every lag to 130, against the definition.
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let mut chunks: Vec<u64> = (0..5)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                x
            })
            .collect();
        let n = 300;
        // Zero past the 300 bits, and padded for lags up to 130.
        chunks[4] &= !(u64::MAX >> (n - 256));
        chunks.extend([0, 0, 0]);
        let bit = |i: u64| (chunks[(i / 64) as usize] >> (63 - i % 64)) & 1;
        let mut sums = vec![0u64; 130];
        add_lag_sums(&chunks, n, 130, &mut sums);
        for d in 1..=130u64 {
            let want: u64 = (0..n - d).map(|i| bit(i) ^ bit(i + d)).sum();
            assert_eq!(sums[d as usize - 1], want, "lag {d}");
        }
    }
}
