//! `bit-count` (streaming): the number of one bits in blocks of 2^4, 2^8, 2^12, 2^16 and 2^20
//! consecutive words — the idea of PractRand's `BCFN` (bit-count frequencies at many scales).
//!
//! **Defect detected**: a bias or a slow drift of the proportion of ones that shows only
//! over long stretches (a generator whose output wanders, a counter leaking through), or
//! block counts too regular to be chance.
//! **Statistic**: for each scale j, with blocks of N_j = b·2^(4j) bits, S = the ones in a
//! block and μ = N_j/2, σ² = N_j/4: X_j = Σ (S − μ)²/σ² over the B_j complete blocks (the
//! squares summed exactly in integers).
//! **Null**: S ~ Binomial(N_j, ½) exactly, so E X_j = B_j exactly and X_j is approximately
//! chi-square with B_j degrees of freedom (its variance is 2B_j(1 − 1/N_j); N_j ≥ 128, so the
//! approximation's relative error in the variance is < 1 %). A scale is judged once it has
//! ≥ 8 blocks; the run's p-value is the most extreme scale's, Šidák-adjusted for the scales
//! judged (conservative: the scales are positively dependent).
//! Cost: one `popcount` and an addition per word.

use super::api::{Accumulator, add_counts, count_from, counts_from, counts_json};
use crate::Result;
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::{Bands, PValue, chi2, pvalue::sidak};
use std::collections::BTreeMap;

/// Scales: blocks of 2^(4j) words, j = 1..=5.
const SCALES: usize = 5;
/// Blocks a scale needs before it is judged.
const MIN_BLOCKS: u64 = 8;

/// The streaming multi-scale bit-count accumulator (module docs).
pub struct BitCount {
    bits: u32,
    /// Ones in the block in progress at each scale.
    open: [u64; SCALES],
    /// Words in the block in progress at the finest scale and blocks at each coarser.
    fill: [u64; SCALES],
    /// Complete blocks at each scale, and Σ (S − μ)² over them (exact integers: μ = N/2 is an
    /// integer, N = b·2^(4j) being even).
    blocks: [u64; SCALES],
    squares: [u128; SCALES],
    words: u64,
    /// The finest blocks' counts of a feed (reused: no allocation per block).
    scratch: Vec<u64>,
}

impl BitCount {
    /// For words of `bits` bits.
    pub fn new(bits: u32) -> Self {
        BitCount {
            bits,
            open: [0; SCALES],
            fill: [0; SCALES],
            blocks: [0; SCALES],
            squares: [0; SCALES],
            words: 0,
            scratch: Vec::new(),
        }
    }

    /// Bits in a block of scale j (0-based: 2^(4(j+1)) words).
    fn block_bits(&self, j: usize) -> u64 {
        (self.bits as u64) << (4 * (j + 1))
    }

    /// Close the block of scale j with `ones` one bits, and carry it up.
    fn close(&mut self, mut j: usize, mut ones: u64) {
        loop {
            let mu = self.block_bits(j) / 2;
            let d = ones.abs_diff(mu) as u128;
            self.squares[j] += d * d;
            self.blocks[j] += 1;
            if j + 1 == SCALES {
                return;
            }
            j += 1;
            self.open[j] += ones;
            self.fill[j] += 1;
            if self.fill[j] < 16 {
                return;
            }
            ones = std::mem::take(&mut self.open[j]);
            self.fill[j] = 0;
        }
    }
}

/// [`BitCount`]'s count of ones per 16 words, compiled for the CPU
/// ([`crate::cpu::vectorized`]): the popcount instruction, or AVX2's table lookups, where the
/// CPU has them. Same counts either way.
struct OnesLoop<'a> {
    words: &'a [u64],
    ones: &'a mut [u64],
}

impl pulp::WithSimd for OnesLoop<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        ones_loop(self.words, self.ones)
    }
}

/// `ones[i]` = the ones in words 16i … 16i + 15.
#[inline(always)]
fn ones_loop(words: &[u64], ones: &mut [u64]) {
    for (o, c) in ones.iter_mut().zip(words.chunks_exact(16)) {
        *o = c.iter().map(|w| w.count_ones() as u64).sum();
    }
}

impl Accumulator for BitCount {
    fn id(&self) -> &'static str {
        "bit-count"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        BTreeMap::from([("scales".to_string(), "2^4..2^20 words".into())])
    }

    fn feed(&mut self, words: &[u64]) {
        self.words += words.len() as u64;
        let mut rest = words;
        while self.fill[0] != 0 && !rest.is_empty() {
            self.open[0] += rest[0].count_ones() as u64;
            self.fill[0] += 1;
            rest = &rest[1..];
            if self.fill[0] == 16 {
                self.fill[0] = 0;
                let ones = std::mem::take(&mut self.open[0]);
                self.close(0, ones);
            }
        }
        let whole = rest.len() / 16 * 16;
        let mut ones = std::mem::take(&mut self.scratch);
        ones.resize(whole / 16, 0);
        crate::cpu::vectorized(OnesLoop {
            words: &rest[..whole],
            ones: &mut ones,
        });
        for &o in &ones {
            self.close(0, o);
        }
        self.scratch = ones;
        for &w in &rest[whole..] {
            self.open[0] += w.count_ones() as u64;
            self.fill[0] += 1;
        }
    }

    fn words(&self) -> u64 {
        self.words
    }

    fn evaluate(&self, bands: &Bands) -> Outcome {
        let judged: Vec<(usize, f64, PValue)> = (0..SCALES)
            .filter(|&j| self.blocks[j] >= MIN_BLOCKS)
            .map(|j| {
                // X = Σ (S − μ)² / (N/4) = 4 Σ (S − μ)² / N.
                let x = 4.0 * self.squares[j] as f64 / self.block_bits(j) as f64;
                let p = chi2::pvalue(self.blocks[j] as f64, x).unwrap_or(PValue::from_p(0.5));
                (j, x, p)
            })
            .collect();
        let Some(&(j, x, p)) = judged
            .iter()
            .min_by(|a, b| a.2.ln_min_tail().total_cmp(&b.2.ln_min_tail()))
        else {
            return Outcome::not_run(
                format!(
                    "needs {} words for {MIN_BLOCKS} blocks of 16",
                    16 * MIN_BLOCKS
                ),
                self.words,
            );
        };
        let per_scale: Vec<serde_json::Value> = judged
            .iter()
            .map(|(j, x, p)| {
                serde_json::json!({"block_words": 1u64 << (4 * (j + 1)), "blocks": self.blocks[*j], "chi2": x, "p": p.p()})
            })
            .collect();
        let mut o = Outcome {
            statistic: Some(Statistic {
                name: format!("chi2[block 2^{} words]", 4 * (j + 1)),
                value: x,
            }),
            ..Outcome::new(Verdict::Info)
        }
        .with_p(sidak(&p, judged.len()), bands)
        .figure("scales", per_scale);
        o.samples = self.words;
        o
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "open": counts_json(&self.open),
            "fill": counts_json(&self.fill),
            "blocks": counts_json(&self.blocks),
            "squares": self.squares.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
            "words": self.words.to_string(),
        })
    }

    fn restore(&mut self, s: &serde_json::Value) -> Result<()> {
        let bad =
            || crate::Error::invalid("checkpoint state", "bit-count squares are not 5 integers");
        self.open.copy_from_slice(&counts_from(s, "open", SCALES)?);
        self.fill.copy_from_slice(&counts_from(s, "fill", SCALES)?);
        self.blocks
            .copy_from_slice(&counts_from(s, "blocks", SCALES)?);
        let sq = s
            .get("squares")
            .and_then(|a| a.as_array())
            .ok_or_else(bad)?;
        if sq.len() != SCALES {
            return Err(bad());
        }
        for (d, v) in self.squares.iter_mut().zip(sq) {
            *d = v.as_str().and_then(|t| t.parse().ok()).ok_or_else(bad)?;
        }
        self.words = count_from(s, "words")?;
        if self.fill.iter().any(|&f| f >= 16) {
            return Err(crate::Error::invalid(
                "checkpoint state",
                "a bit-count block overfull",
            ));
        }
        Ok(())
    }

    fn absorb(&mut self, s: &serde_json::Value) -> Result<()> {
        let bad =
            || crate::Error::invalid("checkpoint state", "bit-count squares are not 5 integers");
        add_counts(&mut self.blocks, &counts_from(s, "blocks", SCALES)?)?;
        let sq = s
            .get("squares")
            .and_then(|a| a.as_array())
            .filter(|a| a.len() == SCALES)
            .ok_or_else(bad)?;
        for (d, v) in self.squares.iter_mut().zip(sq) {
            let add: u128 = v.as_str().and_then(|t| t.parse().ok()).ok_or_else(bad)?;
            *d = d.checked_add(add).ok_or_else(bad)?;
        }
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
    fn wide_ones_match_the_baseline() {
        let w = crate::check::stream::test_words(32_000);
        let (mut a, mut b) = (vec![0u64; 2000], vec![0u64; 2000]);
        crate::cpu::vectorized(OnesLoop {
            words: &w,
            ones: &mut a,
        });
        ones_loop(&w, &mut b);
        assert_eq!(a, b);
        let direct: u64 = w[..32_000].iter().map(|x| x.count_ones() as u64).sum();
        assert_eq!(a.iter().sum::<u64>(), direct);
    }
}
