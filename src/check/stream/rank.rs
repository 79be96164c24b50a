//! `rank` (streaming): the GF(2) rank of square bit matrices filled from the low `fold` bits
//! of consecutive words — PractRand's `BRank` on its `Low1`/`Low8` folds.
//!
//! **Defect detected**: bits that are linear functions of a small state. The low bit of
//! xorshift128+ and xoroshiro128+ is a linear recurrence of order 128, and every bit of
//! xorshift64 one of order 64, so a 256×256 matrix of their consecutive low bits has rank
//! at most 128 (deficiency ≥ 128) where a random matrix has deficiency 0, 1 or 2 with
//! probability 0.995 — the first matrix already fails.
//! **Statistic**: bits are packed in stream order, `fold` bits from each word (its lowest);
//! each run of L² bits is one L×L matrix, filled row after row (L = [`ROWS`] = 256; a matrix
//! takes L²/fold words: 65536 words for `fold=1`, 8192 for `fold=8`). The counts of
//! deficiencies 0, 1, 2, ≥ 3 and the largest deficiency seen are kept.
//! **Null**: the exact rank law of a random matrix ([`rank_ln_probability`],
//! [`rank_ln_deficiency_tail`]; P(def 0) = 0.2887880951538, P(1) = 0.5775761901732,
//! P(2) = 0.1283502644232 for large L). **p-value**: from n ≥ 38 matrices, Pearson's
//! chi-square over the deficiency cells pooled to expected counts ≥ 5 (the usual chi-square
//! regime; a matrix of deficiency 128 lands in the "≥ 3" cell, whose expected share is 0.5 %,
//! so a linear generator's matrices give chi-square values in the hundreds); below 38
//! matrices, the exact law of the largest deficiency D (P(max ≥ D) = 1 − (1 − q_D)^n,
//! discrete, both tails), which is also shown as a figure. *Not run* before the first matrix is complete.
//! Cost: elimination is ~L³/128 word operations per matrix: ≈ 2 per word at `fold=1`.
//!
//! Reference: G. Marsaglia and L.-H. Tsay (1985); the rank law of Kovalenko (1972); see
//! `check::linear` for the fixed-size form.

use super::api::{Accumulator, add_counts, count_from, counts_from, counts_json};
use crate::Result;
use crate::check::linear::{gf2_rank, rank_ln_deficiency_tail, rank_ln_probability};
use crate::outcome::{Outcome, Statistic};
use crate::stats::{Bands, PValue, chi2};
use std::collections::BTreeMap;

/// Rows (= columns) of every matrix.
pub const ROWS: u32 = 256;

/// Matrices needed before the chi-square over deficiencies is used (n·P(def ≥ 2) ≥ 5).
const CHI_SQUARE_FROM: u64 = 38;

/// The streaming rank accumulator (module docs).
pub struct FoldRank {
    fold: u32,
    l: u32,
    acc: u64,
    nacc: u32,
    matrix: Vec<u64>,
    fill: usize,
    /// Matrices with deficiency 0, 1, 2, ≥ 3.
    counts: [u64; 4],
    max_deficiency: u32,
    words: u64,
    /// One matrix in `stride` is ranked; the words of the others are passed over.
    stride: u32,
    /// Words still to pass over before the next ranked matrix begins.
    skip: u64,
    /// The packed words of a feed (reused: no allocation per block).
    packed: Vec<u64>,
}

impl FoldRank {
    /// Matrices of `l`×`l` bits (`l` a multiple of 64) from the low `fold` bits (a divisor of
    /// 64, at most `bits`) of words of `bits` bits.
    pub fn new(bits: u32, fold: u32, l: u32) -> Self {
        FoldRank::strided(bits, fold, l, 1)
    }

    /// As [`FoldRank::new`], ranking one matrix in every `stride` (the words of the others
    /// are not used): a fixed subsample that bounds the cost per word (elimination costs
    /// ≈ L·fold/128 word operations per word read, /stride).
    pub fn strided(bits: u32, fold: u32, l: u32, stride: u32) -> Self {
        assert!(fold >= 1 && 64 % fold == 0 && fold <= bits && l.is_multiple_of(64) && stride >= 1);
        FoldRank {
            fold,
            l,
            acc: 0,
            nacc: 0,
            matrix: vec![0; (l as usize * l as usize) / 64],
            fill: 0,
            counts: [0; 4],
            max_deficiency: 0,
            words: 0,
            stride,
            skip: 0,
            packed: Vec::new(),
        }
    }

    fn push(&mut self, v: u64) {
        self.matrix[self.fill] = v;
        self.fill += 1;
        if self.fill == self.matrix.len() {
            let l = self.l as usize;
            // (256 × 256, the default, goes to the fixed-width elimination, `linear::rank256`.)
            let rank = gf2_rank(&mut self.matrix, l / 64, l) as u32;
            let d = self.l - rank;
            self.counts[d.min(3) as usize] += 1;
            self.max_deficiency = self.max_deficiency.max(d);
            self.fill = 0;
            self.skip = (self.stride as u64 - 1) * self.words_per_matrix();
        }
    }

    /// Words that fill one matrix.
    fn words_per_matrix(&self) -> u64 {
        self.matrix.len() as u64 * (64 / self.fold) as u64
    }

    fn matrices(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// ln P(deficiency ≥ d) of one matrix.
    fn ln_tail(&self, d: u32) -> f64 {
        rank_ln_deficiency_tail(self.l, d)
    }

    /// The exact p-value of the largest deficiency over n matrices (discrete, both tails).
    fn max_pvalue(&self, n: u64) -> PValue {
        let nf = n as f64;
        let d = self.max_deficiency;
        // P(max ≥ d) = 1 − (1 − q_d)^n; P(max ≤ d) = (1 − q_{d+1})^n.
        let ln_q = self.ln_tail(d);
        let ln_upper = if d == 0 {
            0.0
        } else if ln_q + nf.ln() < -40.0 {
            // 1 − (1 − q)^n = n·q·(1 + O(n·q)), n·q < e^−40: exact to rounding in logs, and
            // finite however small q is (deficiency 128 has ln q ≈ −11000).
            nf.ln() + ln_q
        } else {
            crate::stats::kernels::ln_one_minus_exp(nf * (-ln_q.exp()).ln_1p())
        };
        let ln_lower = nf * (-self.ln_tail(d + 1).exp()).ln_1p();
        PValue::from_discrete_tails(ln_upper, ln_lower)
    }
}

impl FoldRank {
    /// Pack and rank `words`, none of which lies in a skipped matrix.
    fn feed_packed(&mut self, words: &[u64], mask: u64, per: usize) {
        let k = self.fold;
        let mut rest = words;
        // Finish a packed word in progress one word at a time.
        while self.nacc != 0 && !rest.is_empty() {
            self.acc |= (rest[0] & mask) << self.nacc;
            self.nacc = (self.nacc + k) % 64;
            rest = &rest[1..];
            if self.nacc == 0 {
                let v = std::mem::take(&mut self.acc);
                self.push(v);
            }
        }
        let whole = rest.len() / per * per;
        let mut packed = std::mem::take(&mut self.packed);
        packed.resize(whole / per, 0);
        crate::cpu::vectorized(PackLoop {
            words: &rest[..whole],
            packed: &mut packed,
            mask,
            k,
        });
        for &v in &packed {
            self.push(v);
        }
        self.packed = packed;
        for &w in &rest[whole..] {
            self.acc |= (w & mask) << self.nacc;
            self.nacc += k;
        }
    }
}

impl Accumulator for FoldRank {
    fn id(&self) -> &'static str {
        "rank"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::from([
            ("fold".to_string(), self.fold.into()),
            ("l".to_string(), self.l.into()),
        ]);
        if self.stride > 1 {
            m.insert("stride".to_string(), self.stride.into());
        }
        m
    }

    fn feed(&mut self, words: &[u64]) {
        self.words += words.len() as u64;
        let k = self.fold;
        let mask = if k == 64 { u64::MAX } else { (1u64 << k) - 1 };
        let per = (64 / k) as usize;
        let mut rest = words;
        loop {
            // Pass over the words of unranked matrices; a skip always starts and ends on a
            // packed-word boundary (it follows a complete matrix).
            let s = self.skip.min(rest.len() as u64) as usize;
            self.skip -= s as u64;
            rest = &rest[s..];
            if rest.is_empty() {
                return;
            }
            let room = if self.stride > 1 {
                ((self.matrix.len() - self.fill) * per - (self.nacc / k) as usize).min(rest.len())
            } else {
                rest.len()
            };
            let (now, later) = rest.split_at(room);
            self.feed_packed(now, mask, per);
            rest = later;
        }
    }

    fn words(&self) -> u64 {
        self.words
    }

    fn evaluate(&self, bands: &Bands) -> Outcome {
        let n = self.matrices();
        if n == 0 {
            return Outcome::not_run(
                format!(
                    "no {0}×{0} matrix complete yet: one takes {1} words",
                    self.l,
                    self.words_per_matrix() * self.stride as u64
                ),
                self.words,
            );
        }
        let max_p = self.max_pvalue(n);
        let mut o = if n >= CHI_SQUARE_FROM {
            let nf = n as f64;
            let l = self.l;
            let probs = [
                rank_ln_probability(l, l, l).exp(),
                rank_ln_probability(l, l, l - 1).exp(),
                rank_ln_probability(l, l, l - 2).exp(),
                self.ln_tail(3).exp(),
            ];
            let expected: Vec<f64> = probs.iter().map(|p| p * nf).collect();
            let (obs, exp) = chi2::pool_cells(&self.counts, &expected, 5.0)
                .expect("four cells with positive expected counts");
            let x = chi2::statistic(&obs, &exp).expect("pooled cells");
            let df = (obs.len() - 1).max(1) as f64;
            let chi = chi2::pvalue(df, x).unwrap_or(PValue::from_p(0.5));
            Outcome {
                statistic: Some(Statistic {
                    name: "chi2".into(),
                    value: x,
                }),
                ..Outcome::new(crate::outcome::Verdict::Info)
            }
            .with_p(chi, bands)
            .figure("df", df)
            .figure("max_deficiency_p", max_p.p())
        } else {
            Outcome {
                statistic: Some(Statistic {
                    name: "max_deficiency".into(),
                    value: self.max_deficiency as f64,
                }),
                ..Outcome::new(crate::outcome::Verdict::Info)
            }
            .with_p(max_p, bands)
        };
        o.samples = self.words;
        o.figure("matrices", n)
            .figure("deficiency_counts", self.counts)
            .figure("max_deficiency", self.max_deficiency)
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "counts": counts_json(&self.counts),
            "max_deficiency": self.max_deficiency,
            "words": self.words.to_string(),
            "acc": self.acc.to_string(),
            "nacc": self.nacc,
            "matrix": counts_json(&self.matrix[..self.fill]),
            "skip": self.skip.to_string(),
        })
    }

    fn restore(&mut self, s: &serde_json::Value) -> Result<()> {
        let c = counts_from(s, "counts", 4)?;
        self.counts.copy_from_slice(&c);
        self.max_deficiency = count_from(s, "max_deficiency")? as u32;
        self.words = count_from(s, "words")?;
        self.acc = count_from(s, "acc")?;
        self.nacc = count_from(s, "nacc")? as u32;
        let len = s
            .get("matrix")
            .and_then(|m| m.as_array())
            .map_or(0, |m| m.len());
        if len >= self.matrix.len() || self.nacc >= 64 || !self.nacc.is_multiple_of(self.fold) {
            return Err(crate::Error::invalid(
                "checkpoint state",
                "a rank matrix in progress does not fit its parameters",
            ));
        }
        self.skip = count_from(s, "skip")?;
        if self.skip > (self.stride as u64 - 1) * self.words_per_matrix() {
            return Err(crate::Error::invalid(
                "checkpoint state",
                "a rank skip longer than its stride allows",
            ));
        }
        let m = counts_from(s, "matrix", len)?;
        self.matrix[..len].copy_from_slice(&m);
        self.fill = len;
        Ok(())
    }

    fn absorb(&mut self, s: &serde_json::Value) -> Result<()> {
        add_counts(&mut self.counts, &counts_from(s, "counts", 4)?)?;
        self.max_deficiency = self
            .max_deficiency
            .max(count_from(s, "max_deficiency")? as u32);
        add_counts(
            std::slice::from_mut(&mut self.words),
            &[count_from(s, "words")?],
        )
    }
}

/// Pack `k` low bits (`mask`) of each word of `words`, `64/k` words a packed word, the first
/// lowest, into `packed`; compiled for the CPU ([`crate::cpu::vectorized`]: AVX2 shifts four
/// lanes by four amounts at once).
struct PackLoop<'a> {
    words: &'a [u64],
    packed: &'a mut [u64],
    mask: u64,
    k: u32,
}

impl pulp::WithSimd for PackLoop<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        pack_loop(self.words, self.packed, self.mask, self.k)
    }
}

#[inline(always)]
fn pack_loop(words: &[u64], packed: &mut [u64], mask: u64, k: u32) {
    let per = (64 / k) as usize;
    for (p, c) in packed.iter_mut().zip(words.chunks_exact(per)) {
        let mut v = 0u64;
        for (i, &w) in c.iter().enumerate() {
            v |= (w & mask) << (i as u32 * k);
        }
        *p = v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wide_packing_matches_the_baseline() {
        let w = crate::check::stream::test_words(1 << 16);
        for k in [1u32, 4, 8, 16, 64] {
            let mask = if k == 64 { u64::MAX } else { (1u64 << k) - 1 };
            let n = w.len() / (64 / k as usize);
            let (mut a, mut b) = (vec![0u64; n], vec![0u64; n]);
            crate::cpu::vectorized(PackLoop {
                words: &w,
                packed: &mut a,
                mask,
                k,
            });
            pack_loop(&w, &mut b, mask, k);
            assert_eq!(a, b, "k = {k}");
        }
    }
}
