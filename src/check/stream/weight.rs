//! `weight-tuples` (streaming): Hamming-weight dependencies between consecutive words, as
//! PractRand's `DC6` and TestU01's `HammingIndep` look for them.
//!
//! **Defect detected**: the number of one bits of a word telling something about the next
//! words' — the trace linear engines (xorshift, LFSRs with few taps) and weak scramblers leave.
//! **Statistic**: each word's Hamming weight w is put in one of five classes cut at
//! b/2 ± ½σ and b/2 ± 3σ/2 (σ = √b/2 for b-bit words); consecutive *disjoint* triples of
//! words give one of 125 cells, and Pearson's chi-square compares the cell counts with their
//! expected counts.
//! **Null**: for independent words of independent fair bits, w ~ Binomial(b, ½) exactly, the
//! class probabilities π_c are sums of its pmf, and a triple's cell has probability
//! π_a·π_b·π_c; disjoint triples are independent, so the counts are multinomial and the
//! statistic is asymptotically chi-square with 124 degrees of freedom. *Not run* until every
//! cell expects ≥ 5 (the usual regime; ≈ 2·10^4 triples for 64-bit words).
//! Cost: one `popcount`, a table lookup and every third word one increment.

use super::api::{
    Accumulator, add_counts, chi_square_outcome, count_from, counts_from, counts_json,
};
use crate::Result;
use crate::outcome::Outcome;
use crate::stats::kernels::ln_factorial;
use crate::stats::{Bands, chi2};
use std::collections::BTreeMap;

/// Weight classes.
const CLASSES: usize = 5;
/// Words per tuple.
const TUPLE: usize = 3;
/// Cells: CLASSES^TUPLE.
const CELLS: usize = 125;

/// The streaming Hamming-weight tuple accumulator (module docs).
pub struct WeightTuples {
    bits: u32,
    class_of: Vec<u8>,
    probs: [f64; CLASSES],
    counts: Vec<u64>,
    /// The cell index of the tuple in progress and how many of its words are in.
    partial: usize,
    in_tuple: usize,
    words: u64,
}

impl WeightTuples {
    /// For words of `bits` bits.
    pub fn new(bits: u32) -> Self {
        let b = bits as f64;
        let (mu, sigma) = (b / 2.0, b.sqrt() / 2.0);
        let cuts = [
            mu - 1.5 * sigma,
            mu - 0.5 * sigma,
            mu + 0.5 * sigma,
            mu + 1.5 * sigma,
        ];
        let mut class_of = vec![0u8; bits as usize + 1];
        let mut probs = [0.0; CLASSES];
        for (w, c) in class_of.iter_mut().enumerate() {
            let wf = w as f64;
            *c = cuts.iter().filter(|&&x| wf > x).count() as u8;
            // C(b, w) / 2^b, in logs (exact to ~1e-15 relative).
            let ln = ln_factorial(bits as u64)
                - ln_factorial(w as u64)
                - ln_factorial((bits as usize - w) as u64)
                - b * std::f64::consts::LN_2;
            probs[*c as usize] += ln.exp();
        }
        WeightTuples {
            bits,
            class_of,
            probs,
            counts: vec![0; CELLS],
            partial: 0,
            in_tuple: 0,
            words: 0,
        }
    }

    fn expected(&self) -> Vec<f64> {
        let n = self.counts.iter().sum::<u64>() as f64;
        (0..CELLS)
            .map(|cell| {
                let (a, b, c) = (cell / 25, (cell / 5) % 5, cell % 5);
                n * self.probs[a] * self.probs[b] * self.probs[c]
            })
            .collect()
    }
}

/// [`WeightTuples`]' loop over whole triples, compiled for the CPU
/// ([`crate::cpu::vectorized`]): the popcount instruction where the CPU has it (the baseline
/// x86-64 target counts bits with a dozen shifts and adds). Same counts either way.
struct TupleLoop<'a> {
    words: &'a [u64],
    class_of: &'a [u8],
    counts: &'a mut [u64],
}

impl pulp::WithSimd for TupleLoop<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        tuple_loop(self.words, self.class_of, self.counts)
    }
}

/// Count the cells of the triples of `words` (a multiple of [`TUPLE`] long).
#[inline(always)]
fn tuple_loop(words: &[u64], cls: &[u8], counts: &mut [u64]) {
    for c in words.chunks_exact(TUPLE) {
        let i = (cls[c[0].count_ones() as usize] as usize * CLASSES
            + cls[c[1].count_ones() as usize] as usize)
            * CLASSES
            + cls[c[2].count_ones() as usize] as usize;
        counts[i] += 1;
    }
}

impl Accumulator for WeightTuples {
    fn id(&self) -> &'static str {
        "weight-tuples"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        BTreeMap::from([
            ("classes".to_string(), CLASSES.into()),
            ("t".to_string(), TUPLE.into()),
        ])
    }

    fn feed(&mut self, words: &[u64]) {
        self.words += words.len() as u64;
        let mut rest = words;
        while self.in_tuple != 0 && !rest.is_empty() {
            self.partial =
                self.partial * CLASSES + self.class_of[rest[0].count_ones() as usize] as usize;
            self.in_tuple = (self.in_tuple + 1) % TUPLE;
            rest = &rest[1..];
            if self.in_tuple == 0 {
                self.counts[std::mem::take(&mut self.partial)] += 1;
            }
        }
        let whole = rest.len() / TUPLE * TUPLE;
        crate::cpu::vectorized(TupleLoop {
            words: &rest[..whole],
            class_of: &self.class_of,
            counts: &mut self.counts,
        });
        for &w in &rest[whole..] {
            self.partial = self.partial * CLASSES + self.class_of[w.count_ones() as usize] as usize;
            self.in_tuple += 1;
        }
    }

    fn words(&self) -> u64 {
        self.words
    }

    fn evaluate(&self, bands: &Bands) -> Outcome {
        let expected = self.expected();
        let least = expected.iter().cloned().fold(f64::INFINITY, f64::min);
        if least.is_nan() || least < 5.0 {
            let pmin = self.probs.iter().cloned().fold(1.0, f64::min);
            let need = (5.0 / pmin.powi(TUPLE as i32)).ceil() as u64 * TUPLE as u64;
            return Outcome::not_run(
                format!("needs {need} words so that every cell expects ≥ 5"),
                self.words,
            );
        }
        let x = chi2::statistic(&self.counts, &expected).expect("positive expected counts");
        chi_square_outcome(x, (CELLS - 1) as f64, bands, self.words).figure("bits", self.bits)
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "counts": counts_json(&self.counts),
            "partial": self.partial,
            "in_tuple": self.in_tuple,
            "words": self.words.to_string(),
        })
    }

    fn restore(&mut self, s: &serde_json::Value) -> Result<()> {
        self.counts = counts_from(s, "counts", CELLS)?;
        self.partial = count_from(s, "partial")? as usize;
        self.in_tuple = count_from(s, "in_tuple")? as usize;
        self.words = count_from(s, "words")?;
        if self.in_tuple >= TUPLE || self.partial >= CLASSES.pow(self.in_tuple as u32) {
            return Err(crate::Error::invalid(
                "checkpoint state",
                "a weight tuple in progress does not fit its parameters",
            ));
        }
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
    fn wide_tuple_counts_match_the_baseline() {
        let w = crate::check::stream::test_words(30_003);
        let t = WeightTuples::new(64);
        let (mut a, mut b) = (vec![0u64; CELLS], vec![0u64; CELLS]);
        crate::cpu::vectorized(TupleLoop {
            words: &w,
            class_of: &t.class_of,
            counts: &mut a,
        });
        tuple_loop(&w, &t.class_of, &mut b);
        assert_eq!(a, b);
        assert_eq!(a.iter().sum::<u64>(), (w.len() / TUPLE) as u64);
    }
}
