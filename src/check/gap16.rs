//! `gap16`: the gap test on 16-bit values, every value at once (the idea of PractRand's
//! `Gap-16`; gjrand's `rda16` is a relative).
//!
//! **Defect detected**: a 16-bit value coming back too soon or too late after its previous
//! occurrence — the trace of a short dependence between words that share a value, which
//! lagged Fibonacci generators (a word is a sum of two earlier ones) and small-state
//! generators leave, and of a period or a sub-period of the selected bits near or below the
//! block.
//!
//! **Statistic**: the s-bit values (default s = 16, the top 16 bits of the word; `r` leading
//! bits dropped, [`Bits::field`], so any lane of the word can be chosen) of successive words
//! are read in blocks of B words (default 2^20). In a block, each word whose value already
//! occurred in the block gives the gap g ≥ 1 since that value's previous occurrence in the
//! block; first occurrences give none. Each gap g < 2^F (`fine=F`, default 10) has a cell of
//! its own — a lag-specific dependence shows in one cell — and longer gaps are counted on a
//! log scale, four cells per octave, [2^e + j·2^(e−2), 2^e + (j+1)·2^(e−2)) for e ≥ F,
//! j = 0 … 3 ([`Cells::of`], [`Cells::lo`]). The counts of all blocks are summed, adjacent cells
//! pooled until each expects ≥ 5 ([`crate::stats::chi2::pool_cells`]), and Pearson's X²
//! compares them with their expectations scaled to the gaps counted.
//!
//! **Null law**: for independent uniform s-bit values (p = 2^−s, q = 1 − p), the gap from a
//! fixed word to the next word with its value is geometric, P(g) = p·q^(g−1), so a gap lies
//! in [a, b) with probability q^(a−1) − q^(b−1). A block of B words completes a gap of
//! length g at each of its B − g start positions with that probability, so the expected
//! number of gaps in [a, b) in one block is exactly Σ_{g=a}^{b−1} (B − g)·p·q^(g−1)
//! = (B − a + 1 − 1/p)(q^(a−1) − q^(b−1)) + (b − a)·q^(b−1) ([`block_expectation`]; the
//! factor B − g is the geometric law seen through a window of B words, and vanishes for
//! g ≥ B). Blocks are independent, so the cell counts are sums of independent identically
//! distributed block vectors. *Dependence*: within a block the gaps are not independent —
//! each is geometric, but consecutive occurrences of one value tile the block (a value's
//! gaps sum to its span), and every word is exactly one value's occurrence. The counts are
//! therefore not multinomial: X² against χ² with (cells − 1) degrees of freedom, the
//! asymptotic treatment of PractRand's style of test, averages one too many (**Calibration**).
//! The check uses (pooled cells − 2) degrees of freedom — the total and the sum of a block's
//! gaps are both nearly fixed — an approximation *calibrated* rather than proved
//! (`tests/calibration_gapfpf.rs`, good generators over ≥ 300 seeds). The p-value keeps both tails
//! ([`super::chi_square::pearson_pvalue`]).
//!
//! **Regime**: B ≥ 16·2^s (so that a value recurs ≥ 16 times a block and the block's edge
//! effects are a small share), n ≥ B, whole blocks (n is rounded up). A word of fewer than
//! r + s usable bits is *skipped* as not applicable; s defaults to 16 or the bits left after
//! r, whichever is fewer (a `low=8` view tests 8-bit values with p = 2^−8).
//!
//! **Calibration** (measured, release): over 2000 seeds of PCG32 at s = 8 (blocks of 2^12
//! and 2^16 words, log cells), X² with (pooled cells − 1) degrees of freedom averaged
//! df − 0.96 ± 0.19 and df − 1.05 ± 0.19, its variance 2(df − 1): one direction of the cell
//! counts is (nearly) fixed, that of the sum of a block's gaps — Σ_v (last_v − first_v), which
//! fluctuates by O(2^s) per value where independent gaps would by O(2^s·√(gaps per value)).
//! With df = pooled cells − 2 the mean is 0.04 ± 0.19 and −0.05 ± 0.19 and the KS test of
//! the p-values gives p = 0.22 and 0.19 (2000 seeds; the ignored test's own seeds: 0.22 ±
//! 0.20 for PCG32, 0.21 ± 0.19 for xoshiro256++); over 300 seeds of MT19937 at the
//! default cells and s = 16 the mean is 0.40 ± 2.55. Exact cells add a smaller effect: each
//! one's variance exceeds the multinomial's by a relative O(2^−s) (how many values have age
//! g fluctuates too), so at s = 8 with `fine=10` (≈ 1000 cells) X² averaged df + 3.3 ± 1.0
//! over 2000 seeds (0.07 of its standard deviation); at s = 16 it is 256 times smaller.
//! P-values of good generators over 300 seeds (`tests/calibration_gapfpf.rs`; KS p, then the
//! rates of min(p, 1 − p) ≤ α/2 at α = 0.01 / 0.05 / 0.1), 2^24 words unless stated: PCG32
//! 0.057 (0.007 / 0.027 / 0.073), xoshiro256++ 0.487 (0.017 / 0.053 / 0.113), MT19937's low
//! 16 bits (`r=16`) 0.367 (0.017 / 0.050 / 0.093), PCG32 with `fine=2` 0.498 (0.003 / 0.053
//! / 0.103), xoshiro256++ with `fine=16` (65 551 cells) 0.045 (0.007 / 0.040 / 0.093), a
//! `low=8` view of PCG32 at 2^20 words 0.759 (0.000 / 0.050 / 0.110).
//!
//! **Sharding**: gaps are counted within blocks (a block's table of last positions starts
//! empty), so the counts are sums over blocks and shards' tallies add up exactly. The gaps
//! across a block boundary are lost: ≈ 2^s words a block (6 % at the defaults) give no gap.
//! Cost per word: a table read and write in a table of 2^s positions (256 KiB) and an
//! increment: ≈ 5 ns a word with PCG32's generation on a quiet machine (2^28 words in 1.5 s of
//! CPU, release); `benches/gapfpf.rs`, on this 2-core machine under the load of other
//! builds, measured the whole check at 4.2 (PCG32) and 5.0 (xoshiro256++) times raw
//! generation, 21–23 ns a word for the streaming form alone, all inflated by that load.
//!
//! **What it catches** (measured with seed 1, default bands; the asserted ones in
//! `tests/family_gapfpf.rs`): a short period of the selected bits — the low 16 bits of
//! power-of-two LCGs (`r=16`: ANSI C's bits 14 … 0 and those of an LCG mod 2^32, period
//! 2^15 and 2^16, so every gap is the period: log10 p ≈ −1.6·10^8 at 2^26 words, < −1000 at 2^21). ANSI C's top 16
//! bits at 2^26 words (p ≈ 1e-33; with `fine=2`, log cells only, p ≈ 1e-2.1: single gaps
//! are where it shows). RANDU's top 16 bits are SUSPECT at 2^26 (p ≈ 1e-5.0, too even a fit) and fail with
//! `fine=2` (1e-12 at 2^26, 1e-101 at 2^28: a broad distortion the log cells pool). MINSTD
//! was SUSPECT at 2^26 and 2^28 (1e-3.6 and 1e-3.2, opposite tails; not followed up).
//! *Not* the lagged Fibonacci generators: LFib(607, 273, +) on its top and its low 16 bits
//! at 2^26 words, and on its top bits at 2^28; LFib(19937, 9842, +) at 2^26 and, with
//! `fine=16` (exact cells past its lags), at 2^28 — all pass. The gap is a pairwise
//! statistic, and an additive LFib's words are pairwise independent: x_n = x_(n−607)
//! exactly when x_(n−273) = 0, probability 2^−16 as for independent words, so its
//! three-term relation leaves no trace in the gaps. Nor xorshift32 or MWC64X at 2^26.
//!
//! References: C. Doty-Humphrey, PractRand (2010–2019), the test descriptions of `Gap-16`;
//! G. Jones, gjrand, `rda16`; D. E. Knuth, *The Art of Computer Programming* vol. 2, 3rd ed.
//! (1997), §3.3.2 D (the gap test of one interval); U. M. Maurer, "A universal statistical
//! test for random bit generators", *J. Cryptology* 5 (1992), and J.-S. Coron and D. Naccache,
//! *ASIACRYPT '98* (the same gaps summed as logarithms, where the dependence between gaps
//! changes the variance by a computed factor).

use super::api::{Check, CheckInfo, CheckInput, Counted, Split, boxed, count_then_judge};
use super::bits::{Bits, field_or_skip};
use super::params::CheckParams;
use super::stream::api::{Accumulator, add_counts, count_from, counts_from, counts_json};
use crate::generator::draw::stream_words;
use crate::generator::{BATCH, Generator};
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::{Bands, chi2};
use crate::tally::Tally;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "gap16",
    description: "gap test on 16-bit values (PractRand's Gap-16): distance since each value's \
                  previous occurrence within blocks, geometric with p = 2^-16 seen through the \
                  block; chi-square over log-scale gap cells",
    params: "n=N (words; default 2^26, whole blocks), block=B (words per block; default 2^20, \
             16·2^s ..= 2^31), s=S (value bits, 1..=16; default 16 or the bits left), r=R \
             (leading bits dropped; default 0), fine=F (gaps below 2^F a cell each, 2..=16; \
             default 10)",
    build: |p| boxed(Gap16Check::from_params(p)),
    scene: super::api::IN_LONG_PROFILES,
}];

/// The largest value width.
pub const MAX_S: u32 = 16;

/// The default block.
pub const DEFAULT_BLOCK: u64 = 1 << 20;

/// The default fine range: gaps below 2^10 have a cell each.
pub const DEFAULT_FINE: u32 = 10;

/// The gap cells (module docs): each gap g < 2^F its own cell, then four per octave,
/// [2^e + j·2^(e−2), 2^e + (j+1)·2^(e−2)) for F ≤ e ≤ 31 and j = 0 … 3.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cells {
    /// F, 2 ≤ F ≤ 16.
    pub fine: u32,
}

impl Cells {
    /// How many: 2^F − 1 + 4(32 − F), covering every gap below 2^32.
    pub fn count(self) -> usize {
        (1usize << self.fine) - 1 + 4 * (32 - self.fine as usize)
    }

    /// The cell of gap g ≥ 1: g − 1 below 2^F, else 2^F − 1 + 4(e − F) + j with
    /// e = ⌊log2 g⌋ and j the two bits after the leading one.
    #[inline(always)]
    pub fn of(self, g: u32) -> usize {
        if g < 1 << self.fine {
            g as usize - 1
        } else {
            let e = 31 - g.leading_zeros();
            (1usize << self.fine) - 1 + 4 * (e - self.fine) as usize + ((g >> (e - 2)) & 3) as usize
        }
    }

    /// The least gap of cell c (c ≤ [`Cells::count`]; the end, c = count, is 2^32).
    pub fn lo(self, c: usize) -> u64 {
        let fine = (1usize << self.fine) - 1;
        if c < fine {
            c as u64 + 1
        } else {
            let (e, j) = (self.fine as usize + (c - fine) / 4, (c - fine) % 4);
            (4 + j as u64) << (e - 2)
        }
    }
}

/// The expected number of gaps with length in [a, b) completed in one block of `block`
/// words of independent uniform s-bit values (module docs): Σ_{g=a}^{b−1} (B − g)·p·q^(g−1),
/// by its closed form (B − a + 1 − 1/p)(q^(a−1) − q^(b−1)) + (b − a)·q^(b−1) with b cut at B.
/// q^k = exp(k·ln_1p(−p)) and the difference q^(a−1)(1 − q^(b−a)) through `exp_m1`, so every
/// term is accurate to a few ulps; the sum of the two terms loses at most a factor 2^s/(b − a)
/// to cancellation (relative error ≤ 1e-11 at s = 16), far below what counts can see.
pub fn block_expectation(a: u64, b: u64, block: u64, s: u32) -> f64 {
    let b = b.min(block);
    if a >= b {
        return 0.0;
    }
    let p = 2f64.powi(-(s as i32));
    let lq = (-p).ln_1p();
    let qa = ((a - 1) as f64 * lq).exp();
    let qb = ((b - 1) as f64 * lq).exp();
    let diff = -qa * ((b - a) as f64 * lq).exp_m1();
    (block as f64 - a as f64 + 1.0 - 1.0 / p) * diff + (b - a) as f64 * qb
}

/// The expected counts of every cell in one block (zero from the first cell at or past B).
pub fn block_expectations(cells: Cells, block: u64, s: u32) -> Vec<f64> {
    (0..cells.count())
        .map(|c| block_expectation(cells.lo(c), cells.lo(c + 1), block, s))
        .collect()
}

/// The counting core shared by the check and its streaming form: the s-bit values of a
/// stream, cut into blocks of `block` words, their gaps counted per block.
#[derive(Debug, Clone)]
pub struct GapBlocks {
    /// Words per block.
    pub block: u64,
    /// Value bits.
    pub s: u32,
    /// The gap cells.
    pub cells: Cells,
    /// Gap counts of the completed blocks.
    pub counts: Vec<u64>,
    /// Completed blocks.
    pub blocks: u64,
    /// Gap counts of the block in progress.
    current: Vec<u64>,
    /// Position in the block (1-based) of each value's last occurrence; 0: none yet.
    last: Vec<u32>,
    /// Words of the block in progress.
    pos: u64,
}

impl GapBlocks {
    /// Empty, for values of `s` bits in blocks of `block` words.
    pub fn new(block: u64, s: u32, cells: Cells) -> Self {
        GapBlocks {
            block,
            s,
            cells,
            counts: vec![0; cells.count()],
            blocks: 0,
            current: vec![0; cells.count()],
            last: vec![0; 1 << s],
            pos: 0,
        }
    }

    /// Feed values (each below 2^s); blocks that complete are added to `counts`.
    pub fn feed(&mut self, mut values: &[u64]) {
        while !values.is_empty() {
            let take = ((self.block - self.pos) as usize).min(values.len());
            let (now, rest) = values.split_at(take);
            let mut pos = self.pos as u32;
            let (last, current, cells) = (&mut self.last, &mut self.current, self.cells);
            for &v in now {
                pos += 1;
                let slot = &mut last[v as usize];
                if *slot != 0 {
                    current[cells.of(pos - *slot)] += 1;
                }
                *slot = pos;
            }
            self.pos = pos as u64;
            if self.pos == self.block {
                for (t, c) in self.counts.iter_mut().zip(&mut self.current) {
                    *t += std::mem::take(c);
                }
                self.blocks += 1;
                self.last.fill(0);
                self.pos = 0;
            }
            values = rest;
        }
    }
}

/// What the counts of `blocks` blocks give: Pearson's X² over the pooled cells, or the
/// reason there is nothing to judge.
pub struct Judged {
    /// X².
    pub x: f64,
    /// Degrees of freedom (pooled cells − 2: the total and the sum of the gaps are fixed,
    /// module docs).
    pub df: f64,
    /// Gaps counted.
    pub gaps: u64,
    /// The p-value (both tails).
    pub p: crate::stats::PValue,
}

/// Judge the gap counts of `blocks` blocks (module docs): `Ok(None)` when fewer than three
/// cells are left after pooling; an error when the counts do not fit the block (a gap
/// counted where none can be).
pub fn judge_counts(
    counts: &[u64],
    blocks: u64,
    block: u64,
    s: u32,
    cells: Cells,
) -> Result<Option<Judged>> {
    let per_block = block_expectations(cells, block, s);
    let used = per_block.iter().take_while(|&&e| e > 0.0).count();
    if counts.len() != cells.count() || counts[used..].iter().any(|&c| c != 0) {
        return Err(Error::invalid(
            "gap16: tally",
            format!("the gap counts do not fit blocks of {block} words"),
        ));
    }
    let gaps: u64 = counts.iter().sum();
    if gaps == 0 {
        return Ok(None);
    }
    let total_e: f64 = per_block[..used].iter().sum();
    let expected: Vec<f64> = per_block[..used]
        .iter()
        .map(|&e| e / total_e * gaps as f64)
        .collect();
    let (obs, exp) = chi2::pool_cells(&counts[..used], &expected, super::chi_square::MIN_EXPECTED)?;
    if obs.len() < 3 || blocks == 0 {
        return Ok(None);
    }
    let x = chi2::statistic(&obs, &exp)?;
    let df = (obs.len() - 2) as f64;
    let p = super::chi_square::pearson_pvalue(df, x, gaps, obs.len() as u64)?;
    Ok(Some(Judged { x, df, gaps, p }))
}

/// The gap-16 test (see the module docs).
#[derive(Debug, Clone)]
pub struct Gap16Check {
    /// Blocks counted.
    pub blocks: u64,
    /// Words per block.
    pub block: u64,
    /// Value bits, if given (default: 16 or the bits left after r).
    pub s: Option<u32>,
    /// Leading bits dropped.
    pub r: u32,
    /// The gap cells.
    pub cells: Cells,
}

impl Gap16Check {
    /// From `n=…,block=…,s=…,r=…,fine=…`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let n = p.u64_or("n", 1 << 26)?;
        let block = p.u64_or("block", DEFAULT_BLOCK)?;
        let s = p.u64_opt("s")?;
        let r = super::chi_square::r_param(p, "gap16")? as u32;
        let fine = p.u64_or("fine", DEFAULT_FINE as u64)?;
        p.finish()?;
        if !(2..=16).contains(&fine) {
            return Err(Error::invalid(
                "gap16: fine",
                format!("must be in 2..=16 (gaps below 2^fine get a cell each), got {fine}"),
            ));
        }
        if let Some(s) = s
            && !(1..=MAX_S as u64).contains(&s)
        {
            return Err(Error::invalid(
                "gap16: s",
                format!("must be in 1..=16 value bits, got {s}"),
            ));
        }
        let s = s.map(|s| s as u32);
        let least = 16u64 << s.unwrap_or(1);
        if !(least..=1 << 31).contains(&block) {
            return Err(Error::invalid(
                "gap16: block",
                format!(
                    "must be in 16·2^s..=2^31 words (≥ {least} for s = {}), got {block}",
                    s.map_or("its least".to_string(), |s| s.to_string())
                ),
            ));
        }
        if !(block..=1 << 44).contains(&n) {
            return Err(Error::invalid(
                "gap16: n",
                format!("must be in block..=2^44 words (block = {block}), got {n}"),
            ));
        }
        Ok(Gap16Check {
            blocks: n.div_ceil(block),
            block,
            s,
            r,
            cells: Cells { fine: fine as u32 },
        })
    }

    /// The value selection, or the *skipped* outcome.
    fn bits_of(&self, g: &dyn Generator) -> std::result::Result<Bits, Box<Outcome>> {
        let s = match self.s {
            Some(s) => s,
            None => {
                let left = Bits::field_width(g).saturating_sub(self.r);
                if left == 0 {
                    return Err(Box::new(Outcome::skipped(format!(
                        "not applicable: r = {} leaves no bits",
                        self.r
                    ))));
                }
                left.min(MAX_S)
            }
        };
        let bits = field_or_skip(g, self.r, s, "gap16")?;
        if self.block < 16 << s {
            return Err(Box::new(Outcome::skipped(format!(
                "not applicable: a block of {} words is below 16·2^{s}",
                self.block
            ))));
        }
        Ok(bits)
    }

    fn count_blocks(&self, input: &mut CheckInput<'_>, units: u64) -> Result<Counted> {
        let bits = match self.bits_of(&*input.generator) {
            Ok(b) => b,
            Err(o) => return Ok(Counted::Done(*o)),
        };
        let mut core = GapBlocks::new(self.block, bits.s, self.cells);
        let mut vals = vec![0u64; BATCH];
        let words = units.saturating_mul(self.block);
        let drawn = stream_words(&mut *input.generator, words, |batch| {
            let vals = &mut vals[..batch.len()];
            bits.pick_into(batch, vals);
            core.feed(vals);
        })?;
        if let Some(o) = drawn.not_run_outcome() {
            return Ok(Counted::Done(o));
        }
        Ok(Counted::Tally(Tally {
            units: core.blocks,
            words,
            cells: core.counts,
            extra: Default::default(),
        }))
    }
}

impl Check for Gap16Check {
    fn id(&self) -> &'static str {
        "gap16"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), (self.blocks * self.block).into());
        m.insert("block".into(), self.block.into());
        if let Some(s) = self.s {
            m.insert("s".into(), s.into());
        }
        m.insert("r".into(), self.r.into());
        m.insert("fine".into(), self.cells.fine.into());
        m
    }

    fn words_needed(&self) -> u64 {
        self.blocks.saturating_mul(self.block)
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        count_then_judge(self, input, self.blocks)
    }

    /// Blocks of B words, gaps counted within each: additive.
    fn split(&self, g: &mut dyn Generator) -> Option<Split> {
        self.bits_of(&*g).ok().map(|_| Split {
            units: self.blocks,
            words_per_unit: self.block,
        })
    }

    fn count(&self, input: &mut CheckInput<'_>, units: u64) -> Result<Counted> {
        self.count_blocks(input, units)
    }

    fn judge(&self, input: &mut CheckInput<'_>, tally: &Tally) -> Result<Outcome> {
        let bits = match self.bits_of(&*input.generator) {
            Ok(b) => b,
            Err(o) => return Ok(*o),
        };
        super::chi_square::check_cells(self.id(), tally, self.cells.count() as u64)?;
        let Some(j) = judge_counts(&tally.cells, tally.units, self.block, bits.s, self.cells)?
        else {
            return Ok(Outcome::skipped(format!(
                "not applicable: {} blocks leave fewer than three cells expecting ≥ {}",
                tally.units,
                super::chi_square::MIN_EXPECTED
            )));
        };
        let mut o = Outcome::new(Verdict::Info)
            .figure("blocks", tally.units)
            .figure("block", self.block)
            .figure("gaps", j.gaps)
            .figure("s", bits.s)
            .figure("chi2", j.x)
            .figure("df", j.df)
            .figure("bits", bits.describe_field());
        o.statistic = Some(Statistic {
            name: "chi2".into(),
            value: j.x,
        });
        o = o.with_p(j.p, &input.bands);
        o.samples = tally.words;
        Ok(o)
    }
}

/// The streaming form (module docs): the top min(16, bits) bits of each word, gaps counted in
/// blocks of [`DEFAULT_BLOCK`] words; the block in progress is part of the state (its table of
/// last positions too) and is dropped by [`Accumulator::absorb`].
pub struct GapAccumulator {
    bits: u32,
    core: GapBlocks,
    words: u64,
    vals: Vec<u64>,
}

/// The streaming gap-16 test for words of `bits` bits (8, 16, 32 or 64).
pub fn accumulator(bits: u32) -> Box<dyn Accumulator> {
    Box::new(GapAccumulator::new(bits))
}

impl GapAccumulator {
    /// For words of `bits` bits.
    pub fn new(bits: u32) -> Self {
        GapAccumulator {
            bits,
            core: GapBlocks::new(DEFAULT_BLOCK, bits.min(MAX_S), Cells { fine: DEFAULT_FINE }),
            words: 0,
            vals: Vec::new(),
        }
    }
}

impl Accumulator for GapAccumulator {
    fn id(&self) -> &'static str {
        "gap16"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        BTreeMap::from([
            ("block".to_string(), self.core.block.into()),
            ("s".to_string(), self.core.s.into()),
            ("fine".to_string(), self.core.cells.fine.into()),
        ])
    }

    fn feed(&mut self, words: &[u64]) {
        self.words += words.len() as u64;
        let shift = self.bits - self.core.s;
        let mask = (1u64 << self.core.s) - 1;
        self.vals.clear();
        self.vals.extend(words.iter().map(|&w| (w >> shift) & mask));
        self.core.feed(&self.vals);
    }

    fn words(&self) -> u64 {
        self.words
    }

    fn evaluate(&self, bands: &Bands) -> Outcome {
        let judged = judge_counts(
            &self.core.counts,
            self.core.blocks,
            self.core.block,
            self.core.s,
            self.core.cells,
        );
        match judged {
            Ok(Some(j)) => {
                let mut o = Outcome {
                    statistic: Some(Statistic {
                        name: "chi2".into(),
                        value: j.x,
                    }),
                    ..Outcome::new(Verdict::Info)
                }
                .with_p(j.p, bands)
                .figure("df", j.df)
                .figure("blocks", self.core.blocks)
                .figure("gaps", j.gaps);
                o.samples = self.words;
                o
            }
            _ => Outcome::not_run(
                format!(
                    "needs a complete block of {} words with three cells expecting ≥ 5",
                    self.core.block
                ),
                self.words,
            ),
        }
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "counts": counts_json(&self.core.counts),
            "blocks": self.core.blocks.to_string(),
            "current": counts_json(&self.core.current),
            "last": self.core.last,
            "pos": self.core.pos.to_string(),
            "words": self.words.to_string(),
        })
    }

    fn restore(&mut self, s: &serde_json::Value) -> Result<()> {
        let bad = |what: &str| Error::invalid("checkpoint state", format!("gap16: {what}"));
        let cells = self.core.cells.count();
        let counts = counts_from(s, "counts", cells)?;
        let current = counts_from(s, "current", cells)?;
        let pos = count_from(s, "pos")?;
        let last: Vec<u32> = s
            .get("last")
            .and_then(|v| serde_json::from_value(v.clone()).ok())
            .ok_or_else(|| bad("`last` is not a table of positions"))?;
        if last.len() != 1 << self.core.s || pos >= self.core.block {
            return Err(bad("the block in progress does not fit its parameters"));
        }
        if last.iter().any(|&l| l as u64 > pos) {
            return Err(bad("a last position lies past the block in progress"));
        }
        self.core.counts = counts;
        self.core.current = current;
        self.core.last = last;
        self.core.pos = pos;
        self.core.blocks = count_from(s, "blocks")?;
        self.words = count_from(s, "words")?;
        Ok(())
    }

    fn absorb(&mut self, s: &serde_json::Value) -> Result<()> {
        add_counts(
            &mut self.core.counts,
            &counts_from(s, "counts", self.core.cells.count())?,
        )?;
        add_counts(
            std::slice::from_mut(&mut self.core.blocks),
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
    fn cells_tile_the_gaps() {
        for fine in [2, 3, 10, 16] {
            let cells = Cells { fine };
            let n = cells.count();
            for c in 0..n {
                let (lo, hi) = (cells.lo(c), cells.lo(c + 1));
                assert!(lo < hi, "{fine} {c}");
                assert_eq!(cells.of(lo as u32), c, "{fine} {c} lo");
                assert_eq!(cells.of((hi - 1) as u32), c, "{fine} {c} hi");
            }
            assert_eq!(cells.lo(n), 1 << 32);
            assert_eq!(cells.of(u32::MAX), n - 1);
        }
        let c = Cells { fine: 2 };
        assert_eq!((c.lo(3), c.lo(4), c.lo(7), c.lo(8)), (4, 5, 8, 10));
        let c = Cells { fine: 10 };
        assert_eq!((c.lo(1022), c.lo(1023), c.lo(1024)), (1023, 1024, 1280));
    }

    #[test]
    fn the_block_expectation_is_the_direct_sum() {
        // Σ (B − g) p q^(g−1) term by term, for small s where the sum is short.
        for (s, block) in [(4u32, 256u64), (6, 1024)] {
            let p = 2f64.powi(-(s as i32));
            let direct = |a: u64, b: u64| -> f64 {
                (a..b.min(block))
                    .map(|g| (block - g) as f64 * p * (1.0 - p).powi(g as i32 - 1))
                    .sum()
            };
            let cells = Cells { fine: 3 };
            for c in 0..cells.count() {
                let (a, b) = (cells.lo(c), cells.lo(c + 1));
                let e = block_expectation(a, b, block, s);
                let d = direct(a, b);
                assert!(
                    (e - d).abs() <= 1e-12 * d.max(1e-300) + 1e-300,
                    "{s} {c}: {e} {d}"
                );
            }
            // All gaps of a block: B − (expected distinct values).
            let all: f64 = block_expectations(cells, block, s).iter().sum();
            let m = 2f64.powi(s as i32);
            let distinct = m * (1.0 - (1.0 - p).powi(block as i32));
            assert!((all - (block as f64 - distinct)).abs() < 1e-9 * block as f64);
        }
    }
}
