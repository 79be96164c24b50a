//! `fpf`: floating-point frequency, the joint law of the binary exponent and the leading
//! mantissa bits of u (the idea of PractRand's `FPF`).
//!
//! **Defect detected**: uniforms whose floating-point form is not that of a uniform — small
//! values (many leading zeros) whose mantissa shows the word's low-order bits, which a
//! normalisation to [0.5, 1) brings to the front: short periods or a bias of the low bits,
//! too few or too many tiny values.
//!
//! **Statistic**: the key of each word (r leading bits dropped, [`Bits::fraction`]) is read
//! as u = key/2^w in [0, 1). Its exponent k is the number of leading zeros of the key
//! (u ∈ [2^−(k+1), 2^−k)), and its mantissa j the m bits after the leading one (default
//! m = 8). For k < E (default E = min(32, w − r − m), every exponent whose m mantissa bits are
//! bits of the key) the word falls in cell (k, j); every word with k ≥ E falls in one tail
//! cell. The counts of the E·2^m + 1 cells, exponent by exponent, are pooled into adjacent
//! cells expecting ≥ 5 each ([`crate::stats::chi2::pool_cells`]) and Pearson's X² compares
//! them with their null expectations.
//!
//! **Null law**: for a uniform key of w − r bits, P(k, j) = 2^−(k+1)·2^−m exactly (the keys
//! of cell (k, j) are an interval of 2^(w−r−k−1−m) integers), and P(k ≥ E) = 2^−E. The n
//! words are independent, so the counts are exactly multinomial and X² is asymptotically χ²
//! with (pooled cells − 1) degrees of freedom: the usual chi-square regime, every pooled
//! cell expecting ≥ 5 (n ≥ 10·2^(m+1) words for the first exponent's cells; n ≥ 1000 is
//! required). Both tails are judged ([`super::chi_square::pearson_pvalue`]). Keys of a
//! non-power-of-two modulus are u's bits, uniform to within 1/m per value. A selection with
//! fewer than m + 1 bits, or fewer than two pooled cells, is *skipped* as not applicable.
//!
//! **Calibration** (measured, release): p-values of good generators over 300 seeds
//! (`tests/calibration_gapfpf.rs`; KS p, then the rates of min(p, 1 − p) ≤ α/2 at
//! α = 0.01 / 0.05 / 0.1): PCG32 at the defaults (2^24 words) 0.249 (0.010 / 0.053 / 0.097),
//! xoshiro256++ 0.113 (0.007 / 0.043 / 0.097), MT19937 with `m=4,r=8` 0.579 (0.010 / 0.047
//! / 0.093), a `low=12` view of PCG32 at 2^20 words 0.668 (0.003 / 0.043 / 0.097).
//!
//! **Sharding**: each word is a unit, so the counts add up exactly across shards. Cost per
//! word: a leading-zero count, a shift and an increment in a table of E·2^m + 1 counts
//! (64 KiB at the defaults): `benches/gapfpf.rs`, on this 2-core machine under the load of
//! other builds, measured the whole check at 3.2 (PCG32) and 2.7 (xoshiro256++) times raw
//! generation, ≈ 10 ns a word for the streaming form alone, inflated by that load.
//!
//! **What it catches** (measured with seed 1, default bands; the asserted ones in
//! `tests/family_gapfpf.rs`): the low bits of power-of-two LCGs brought to the front —
//! RANDU's bits 14 … 0 (`r=16,m=4`) at 2^22 words (p ≈ 1e-15745: the short cycle of its low
//! bits), ANSI C's (p ≈ 1e-572 in the *lower* tail: a full period of its 15 low bits is a
//! permutation, so the cells are too even). Their full 31-bit words pass at 2^24 and fail at
//! 2^28 words, again by too even a fit (p ≈ 1e-196 and 1e-12): 2^28 is half of RANDU's period
//! and an eighth of ANSI C's, where a full-period sequence's values are spread more evenly
//! than chance. At 2^24 words PCG32, xoshiro256++, MT19937, both LFibs, MINSTD, xorshift32,
//! xorshift128+, MWC64X and LCGs mod 2^32 and 2^64 (full words) pass: the top bits of those
//! words carry their exponent and mantissa cells well.
//!
//! References: C. Doty-Humphrey, PractRand (2010–2019), the test descriptions of `FPF`
//! ("floating point frequency"); D. E. Knuth, *The Art of Computer Programming* vol. 2, 3rd
//! ed. (1997), §3.3.2 A (the frequency test).

use super::api::{Check, CheckInfo, CheckInput, Counted, Split, boxed, count_then_judge};
use super::bits::Bits;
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
    id: "fpf",
    description: "floating-point frequency (PractRand's FPF): exponent k and the m mantissa \
                  bits of u = word/2^w, P(k, j) = 2^-(k+1)·2^-m under the null; chi-square over \
                  (exponent, mantissa) cells, tails pooled",
    params: "n=N (words; default 2^24, at least 1000), m=M (mantissa bits, 1..=16; default 8), \
             e=E (exponents with their own cells, 1..=63; default min(32, bits left − m)), r=R \
             (leading bits dropped; default 0)",
    build: |p| boxed(FpfCheck::from_params(p)),
    scene: super::api::IN_LONG_PROFILES,
}];

/// The largest m.
pub const MAX_M: u32 = 16;

/// The default m.
pub const DEFAULT_M: u32 = 8;

/// The default cap on E.
pub const DEFAULT_E: u32 = 32;

/// The cells of keys of `key_bits` bits: exponents below `e` with `m` mantissa bits each,
/// then the tail.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FpfCells {
    /// Bits of a key (the key is below 2^key_bits).
    pub key_bits: u32,
    /// Mantissa bits.
    pub m: u32,
    /// Exponents with cells of their own.
    pub e: u32,
}

impl FpfCells {
    /// How many: e·2^m + 1.
    pub fn count(self) -> usize {
        ((self.e as usize) << self.m) + 1
    }

    /// The cell of a key: k·2^m + j for k < e, e·2^m for the tail. Needs e + m ≤ key_bits.
    #[inline(always)]
    pub fn of(self, key: u64) -> usize {
        let k = key.leading_zeros() - (64 - self.key_bits);
        if k >= self.e {
            (self.e as usize) << self.m
        } else {
            // Shift the leading one out (k + 1 + 64 − key_bits ≤ 64 − m < 64).
            let j = (key << (k + 1 + 64 - self.key_bits)) >> (64 - self.m);
            ((k as usize) << self.m) + j as usize
        }
    }

    /// The null probabilities of the cells, exactly powers of two: 2^−(k+1+m), and 2^−e.
    pub fn probs(self) -> Vec<f64> {
        let mut p: Vec<f64> = (0..self.e)
            .flat_map(|k| std::iter::repeat_n(2f64.powi(-((k + 1 + self.m) as i32)), 1 << self.m))
            .collect();
        p.push(2f64.powi(-(self.e as i32)));
        p
    }
}

/// What the counts give: Pearson's X² over the pooled cells and its p-value.
pub struct Judged {
    /// X².
    pub x: f64,
    /// Degrees of freedom (pooled cells − 1).
    pub df: f64,
    /// The p-value (both tails).
    pub p: crate::stats::PValue,
}

/// Judge the counts of `cells` (`Ok(None)`: fewer than two pooled cells, or no word).
pub fn judge_counts(counts: &[u64], cells: FpfCells) -> Result<Option<Judged>> {
    let n: u64 = counts.iter().sum();
    if n == 0 {
        return Ok(None);
    }
    let expected: Vec<f64> = cells.probs().iter().map(|&q| q * n as f64).collect();
    let (obs, exp) = chi2::pool_cells(counts, &expected, super::chi_square::MIN_EXPECTED)?;
    if obs.len() < 2 {
        return Ok(None);
    }
    let x = chi2::statistic(&obs, &exp)?;
    let df = (obs.len() - 1) as f64;
    let p = super::chi_square::pearson_pvalue(df, x, n, obs.len() as u64)?;
    Ok(Some(Judged { x, df, p }))
}

/// The floating-point frequency test (see the module docs).
#[derive(Debug, Clone)]
pub struct FpfCheck {
    /// Words counted.
    pub n: u64,
    /// Mantissa bits.
    pub m: u32,
    /// Exponents with their own cells, if given.
    pub e: Option<u32>,
    /// Leading bits dropped.
    pub r: u64,
}

impl FpfCheck {
    /// From `n=…,m=…,e=…,r=…`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let n = p.u64_or("n", 1 << 24)?;
        let m = p.u64_or("m", DEFAULT_M as u64)?;
        let e = p.u64_opt("e")?;
        let r = super::chi_square::r_param(p, "fpf")?;
        p.finish()?;
        if !(1000..=1 << 44).contains(&n) {
            return Err(Error::invalid(
                "fpf: n",
                format!("must be in 1000..=2^44 words, got {n}"),
            ));
        }
        if !(1..=MAX_M as u64).contains(&m) {
            return Err(Error::invalid(
                "fpf: m",
                format!("must be in 1..=16 mantissa bits, got {m}"),
            ));
        }
        if let Some(e) = e
            && !(1..=63).contains(&e)
        {
            return Err(Error::invalid(
                "fpf: e",
                format!("must be in 1..=63 exponents, got {e}"),
            ));
        }
        Ok(FpfCheck {
            n,
            m: m as u32,
            e: e.map(|e| e as u32),
            r,
        })
    }

    /// The key selection and the cells, or the *skipped* outcome.
    fn cells_of(&self, g: &dyn Generator) -> std::result::Result<(Bits, FpfCells), Box<Outcome>> {
        let skip = |why: String| Box::new(Outcome::skipped(format!("not applicable: {why}")));
        let keys = Bits::fraction(g, self.r, 2).map_err(skip)?;
        let left = keys.width - keys.r;
        if left <= self.m {
            return Err(skip(format!(
                "{left} bits are left after dropping r = {}, fewer than m + 1 = {}",
                self.r,
                self.m + 1
            )));
        }
        let most = left - self.m;
        let e = match self.e {
            None => most.min(DEFAULT_E),
            Some(e) if e <= most => e,
            Some(e) => {
                return Err(skip(format!(
                    "e = {e} exponents with {} mantissa bits need {} bits, {left} are left",
                    self.m,
                    e + self.m
                )));
            }
        };
        Ok((
            keys,
            FpfCells {
                key_bits: keys.key_bits,
                m: self.m,
                e,
            },
        ))
    }
}

impl Check for FpfCheck {
    fn id(&self) -> &'static str {
        "fpf"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), self.n.into());
        m.insert("m".into(), self.m.into());
        if let Some(e) = self.e {
            m.insert("e".into(), e.into());
        }
        m.insert("r".into(), self.r.into());
        m
    }

    fn words_needed(&self) -> u64 {
        self.n
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        count_then_judge(self, input, self.n)
    }

    /// Every word is a unit: additive.
    fn split(&self, g: &mut dyn Generator) -> Option<Split> {
        self.cells_of(&*g).ok().map(|_| Split {
            units: self.n,
            words_per_unit: 1,
        })
    }

    fn count(&self, input: &mut CheckInput<'_>, units: u64) -> Result<Counted> {
        let (keys, cells) = match self.cells_of(&*input.generator) {
            Ok(x) => x,
            Err(o) => return Ok(Counted::Done(*o)),
        };
        let mut counts = vec![0u64; cells.count()];
        let mut vals = vec![0u64; BATCH];
        let drawn = stream_words(&mut *input.generator, units, |batch| {
            let vals = &mut vals[..batch.len()];
            keys.pick_into(batch, vals);
            for &key in vals.iter() {
                counts[cells.of(key)] += 1;
            }
        })?;
        if let Some(o) = drawn.not_run_outcome() {
            return Ok(Counted::Done(o));
        }
        Ok(Counted::Tally(Tally {
            units,
            words: units,
            cells: counts,
            extra: Default::default(),
        }))
    }

    fn judge(&self, input: &mut CheckInput<'_>, tally: &Tally) -> Result<Outcome> {
        let (keys, cells) = match self.cells_of(&*input.generator) {
            Ok(x) => x,
            Err(o) => return Ok(*o),
        };
        super::chi_square::check_cells(self.id(), tally, cells.count() as u64)?;
        let Some(j) = judge_counts(&tally.cells, cells)? else {
            return Ok(Outcome::skipped(format!(
                "not applicable: {} words leave fewer than two cells expecting ≥ {}",
                tally.units,
                super::chi_square::MIN_EXPECTED
            )));
        };
        let tail = tally.cells[cells.count() - 1];
        let mut o = Outcome::new(Verdict::Info)
            .figure("m", cells.m)
            .figure("e", cells.e)
            .figure("tail", tail)
            .figure(
                "expected_tail",
                tally.units as f64 * 2f64.powi(-(cells.e as i32)),
            )
            .figure("chi2", j.x)
            .figure("df", j.df)
            .figure("bits", keys.describe(2));
        o.statistic = Some(Statistic {
            name: "chi2".into(),
            value: j.x,
        });
        o = o.with_p(j.p, &input.bands);
        o.samples = tally.words;
        Ok(o)
    }
}

/// The streaming form (module docs): u = word/2^bits, m = min(8, bits/2) mantissa bits and
/// E = min(32, bits − m) exponents.
pub struct FpfAccumulator {
    cells: FpfCells,
    counts: Vec<u64>,
    words: u64,
}

/// The streaming floating-point frequency test for words of `bits` bits (8, 16, 32 or 64).
pub fn accumulator(bits: u32) -> Box<dyn Accumulator> {
    Box::new(FpfAccumulator::new(bits))
}

impl FpfAccumulator {
    /// For words of `bits` bits.
    pub fn new(bits: u32) -> Self {
        let m = DEFAULT_M.min(bits / 2);
        let cells = FpfCells {
            key_bits: bits,
            m,
            e: DEFAULT_E.min(bits - m),
        };
        FpfAccumulator {
            cells,
            counts: vec![0; cells.count()],
            words: 0,
        }
    }
}

impl Accumulator for FpfAccumulator {
    fn id(&self) -> &'static str {
        "fpf"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        BTreeMap::from([
            ("m".to_string(), self.cells.m.into()),
            ("e".to_string(), self.cells.e.into()),
        ])
    }

    fn feed(&mut self, words: &[u64]) {
        self.words += words.len() as u64;
        let cells = self.cells;
        for &w in words {
            self.counts[cells.of(w)] += 1;
        }
    }

    fn words(&self) -> u64 {
        self.words
    }

    fn evaluate(&self, bands: &Bands) -> Outcome {
        match judge_counts(&self.counts, self.cells) {
            Ok(Some(j)) => {
                let mut o = Outcome {
                    statistic: Some(Statistic {
                        name: "chi2".into(),
                        value: j.x,
                    }),
                    ..Outcome::new(Verdict::Info)
                }
                .with_p(j.p, bands)
                .figure("df", j.df);
                o.samples = self.words;
                o
            }
            _ => Outcome::not_run(
                "needs two cells expecting ≥ 5 after pooling".to_string(),
                self.words,
            ),
        }
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "counts": counts_json(&self.counts),
            "words": self.words.to_string(),
        })
    }

    fn restore(&mut self, s: &serde_json::Value) -> Result<()> {
        self.counts = counts_from(s, "counts", self.cells.count())?;
        self.words = count_from(s, "words")?;
        Ok(())
    }

    fn absorb(&mut self, s: &serde_json::Value) -> Result<()> {
        add_counts(
            &mut self.counts,
            &counts_from(s, "counts", self.cells.count())?,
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
    fn cells_follow_the_exponent_and_mantissa() {
        let c = FpfCells {
            key_bits: 32,
            m: 8,
            e: 24,
        };
        // u in [1/2, 1): k = 0, the 8 bits after the top one.
        assert_eq!(c.of(0xFFFF_FFFF), 255);
        assert_eq!(c.of(0x8000_0000), 0);
        assert_eq!(c.of(0x807F_FFFF), 0);
        assert_eq!(c.of(0x8080_0000), 1);
        // u in [1/4, 1/2): k = 1.
        assert_eq!(c.of(0x4000_0000), 256);
        assert_eq!(c.of(0x7FFF_FFFF), 511);
        // The last exponent with cells, k = 23: bits 8 … 1 after the leading bit 8.
        assert_eq!(c.of(0x100), 23 << 8);
        assert_eq!(c.of(0x1FF), (23 << 8) + 255);
        // Below: the tail.
        assert_eq!(c.of(0xFF), 24 << 8);
        assert_eq!(c.of(0), 24 << 8);
        // The probabilities are a law, and each cell holds its share of keys.
        let p = c.probs();
        assert_eq!(p.len(), c.count());
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        let c = FpfCells {
            key_bits: 10,
            m: 3,
            e: 7,
        };
        let mut n = vec![0u64; c.count()];
        for key in 0..1u64 << 10 {
            n[c.of(key)] += 1;
        }
        for (i, (&k, &q)) in n.iter().zip(&c.probs()).enumerate() {
            assert_eq!(k as f64, q * 1024.0, "cell {i}");
        }
    }
}
