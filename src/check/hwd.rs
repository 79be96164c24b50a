//! `hwd`: Blackman and Vigna's Hamming-weight dependency test.
//!
//! **Defect detected**: the number of one bits of a word depending on the numbers of one bits
//! of the words just before it. GF(2)-linear engines leave this trace even behind a `+`
//! scrambler: xorshift128+ and xorshift64 on their full 64-bit words (not only on folds of
//! their low bits), xorshift32, and — far later — xoroshiro128+; the `++` and `**` scramblers,
//! PCG and MT19937 at ordinary lengths show nothing.
//!
//! **Statistic**: the s bits v_i of each word (r leading bits dropped, [`Bits::field`]), or
//! with `t=1` (the default, the authors' `-t` with which xorshift128+ fails) their
//! *transitions* v_i ⊕ (v_i ≪ 1) ⊕ (top bit of v_(i−1)) in s bits — adjacent bits that differ,
//! across word boundaries — have a Hamming weight h_i. Its *trit* is 0, 1 or 2 as h_i lies below, inside or above the
//! symmetric band |h − s/2| ≤ t, t the widest half-integer step (t ∈ {0, 1, …} for even s,
//! {½, 3/2, …} for odd s) whose probability under Binomial(s, ½) is at most ½ (the narrowest
//! band when none is: s = 3 has {1, 2}); for s = 64 the band is 30 ≤ h ≤ 34 (probability
//! 0.4677), for s = 32 it is 15 ≤ h ≤ 17 (0.4034) — the authors' categories. The *signature*
//! of word i is the base-3 number of the trits of the k words before it (the word at lag 1 is
//! the most significant digit). For each of the 3^k signatures σ the check sums, over the
//! words whose signature is σ, their count c_σ and the centred weights S_σ = Σ (h_i − s/2),
//! and standardises z_σ = S_σ / √(c_σ·s/4). The vector z goes through the orthonormal
//! transform that is the k-fold Kronecker power of the 3 × 3 matrix with rows
//! (1, 1, 1)/√3, (1, 0, −1)/√2, (−1, 2, −1)/√6 — a Walsh–Hadamard transform over base 3: the
//! coefficient whose index has digit 0 at a lag averages over that word's trit, digit 1
//! contrasts its low and high trits, digit 2 its middle against both ends. Coefficient 0 (the
//! overall weight bias, not a dependency) is left out. The others fall into K = ⌊k/2⌋ + 1
//! categories by the number j of nonzero digits of their index (j = 1, 2, …, K − 1 and
//! j ≥ K): dependencies on few lags, where defects show, compete with few coefficients.
//!
//! **Null law**: for independent words of independent fair bits, h_i ~ Binomial(s, ½) is
//! independent of the words before it (for transitions too: given the previous word, v ↦ its
//! transitions is a bijection of the s-bit words), and the signature of word i is a function of those
//! words; so each S_σ is a martingale whose increments have conditional variance s/4 on the
//! steps where the signature is σ and whose cross-variations vanish (one signature per step).
//! By the martingale central limit theorem (Hall and Heyde 1980, Thm 3.2 with the
//! self-normalisation c_σ, c_σ/n → π_σ by the ergodic theorem for the signature chain) the
//! z_σ are asymptotically independent N(0, 1), and so are the transformed coefficients (an
//! orthonormal map). With M_c the largest |coefficient| among the m_c of category c,
//! q_c = P(|Z| ≥ M_c) = erfc(M_c/√2) and p_c = 1 − (1 − q_c)^(m_c) exactly for independent
//! normals (the largest of m_c; Šidák's form); the categories are disjoint sets of
//! independent coefficients, so the reported p = 1 − (1 − min_c p_c)^K is uniform — the
//! multiple-comparison adjustment over all 3^k − 1 coefficients, in two exact stages. Both
//! tails are returned (ln p and ln(1 − p) computed separately, [`ln_largest_of`]); a p near 1
//! says every coefficient is too small.
//! **Regime**: asymptotic in the counts. The check is judged only when the least likely
//! signature expects at least [`MIN_EXPECTED`] = 100 words (else an error naming the n it
//! needs): for s = 64 and k = 8 that is 4.0·10^6 words, for s = 32 1.6·10^6. h is symmetric
//! about s/2, so the normal approximation's first error term is the kurtosis, O(1/c_σ).
//! Calibrated in `tests/calibration_families.rs` (p-values of pcg32, xoshiro256++ and
//! MT19937 over ≥ 200 seeds, KS not rejected at 1e-3).
//!
//! **Sharding**: the stream is read in blocks of [`BLOCK`] = 2^16 words; the first k words of a
//! block only start its signature, so the counts are sums over blocks and shards' tallies add
//! up exactly (the check's n is rounded up to whole blocks; k/2^16 of the words are not
//! counted; a block's transitions start from a zero carry). Cost per word: a popcount, a table
//! lookup, a division by 3 and two increments in a table of 3^k pairs (100 KiB for k = 8):
//! ≈ 6 ns a word with generation, release, on this shared 2-core machine.
//!
//! **What it catches** (default bands, fail below 1e-10; measured with seed 1, the tests in
//! `tests/families.rs`): xorshift128+ on its full 64-bit words from n = 2^28 (2 GB, ≈ 2 s;
//! the worst coefficient 00000012, lags 1 and 2, z = 9.9; SUSPECT at 2^27, z = 6.3), where
//! the authors report p = 10^−20 after 6·10^9 bytes; xorshift64 and xorshift32 at 2^22 words
//! (p ≈ 1e-39 and 1e-11), RANDU. Not xoroshiro128+: the authors need 5·10^12 bytes for it,
//! and neither its full words nor its low 32, 16, 8, 4 or 2 bits nor `fold=1`/`fold=8`
//! views show anything at 2^26 words, with or without transitions.
//!
//! **Streaming form** ([`accumulator`], the optional `hwd` of a progressive run): s = the
//! word's width, transitions weighed, k = [`STREAM_K`] = 8; the state is the 3^8 (count,
//! weight sum) pairs and the signature and carry in progress — one stream without blocks, so
//! every word after the first k is counted. The law and regime are the ones above, judged on
//! everything read so far (*not run* below [`MIN_EXPECTED`] for the rarest signature).
//! Calibration: over 200 seeds each of xoshiro256++ and
//! SplitMix64 at 2^22 words and PCG32 at 2^21, the p-values are uniform: KS distance 0.065,
//! 0.082 and 0.062 against the 1e-3 critical value 0.138 (`tests/stream_registry.rs`,
//! `--ignored`; 24 seeds of PCG32 by default).
//!
//! References: D. Blackman and S. Vigna, "Scrambled linear pseudorandom number generators",
//! *ACM Trans. Math. Softw.* 47(4), 2021, §5 (the test and its results); D. Blackman and
//! S. Vigna, "A new test for Hamming-weight dependencies", *ACM TOMACS* 32(3), 2022; G. Jones's
//! gjrand `z9`, the test it grew from; P. Hall and C. C. Heyde, *Martingale Limit Theory and
//! Its Application* (1980), ch. 3; Z. Šidák, *J. Amer. Statist. Assoc.* 62 (1967).

use super::api::{
    Check, CheckInfo, CheckInput, Counted, SceneRole, SkipReason, Split, boxed, count_then_judge,
};
use super::bits::{Bits, field_or_skip};
use super::params::CheckParams;
use super::stream::api::{Accumulator, add_counts, count_from, counts_from, counts_json};
use crate::generator::draw::stream_words;
use crate::generator::{BATCH, Generator};
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::kernels::ln_one_minus_exp;
use crate::stats::special::{ln_binomial, ln_erfc};
use crate::stats::{Bands, PValue};
use crate::tally::Tally;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "hwd",
    description: "Hamming-weight dependencies (Blackman–Vigna): mean weight of a word given the \
                  weight classes of the k words before it, base-3 Walsh–Hadamard transform, \
                  largest coefficient per category against independent normals; catches \
                  xorshift128+ and xorshift64 on full words",
    params: "n=N (words; default 2^28, whole blocks of 2^16), k=K (lags in a signature, 1..=12; \
             default 8), r=R (leading bits dropped; default 0), s=S (bits per word; default \
             the usable width, at least 2), t=1 (default: weigh the transitions between adjacent \
             bits) or t=0 (weigh the bits)",
    build: |p| boxed(HwdCheck::from_params(p)),
    scene: SceneRole::Skipped {
        rank: 3,
        reason: SkipReason::Always(
            "GF(2) structure of the bits does not bias floating-point estimators at this scale \
             (in the brief, default and full profiles)",
        ),
    },
}];

/// Words per block: the unit the counts are summed over (and sharded by).
pub const BLOCK: u64 = 1 << 16;

/// The least expected count of the rarest signature for the check to be judged.
pub const MIN_EXPECTED: f64 = 100.0;

/// The largest signature length (3^12 = 531441 signatures, 8.5 MB of counts).
pub const MAX_K: u32 = 12;

/// The Hamming-weight dependency test (see the module docs).
#[derive(Debug, Clone)]
pub struct HwdCheck {
    /// Blocks of [`BLOCK`] words.
    pub blocks: u64,
    /// Lags in a signature.
    pub k: u32,
    /// Leading bits dropped.
    pub r: u32,
    /// Bits per word, if given (default: the usable width after r).
    pub s: Option<u32>,
    /// Weigh the transitions between adjacent bits instead of the bits (module docs).
    pub transitions: bool,
}

/// The trit classes of s-bit weights.
#[derive(Debug, Clone)]
pub struct Classes {
    /// The trit of each weight 0..=s.
    pub trit_of: Vec<u8>,
    /// The probability of each trit under Binomial(s, ½).
    pub probs: [f64; 3],
    /// The band's lowest and highest weight (trit 1).
    pub band: (u32, u32),
}

impl Classes {
    /// The classes of s-bit words (module docs): the widest symmetric band with probability
    /// ≤ ½, or the narrowest one. s ≥ 2.
    pub fn new(s: u32) -> Classes {
        let pmf: Vec<f64> = (0..=s as u64)
            .map(|h| (ln_binomial(s as u64, h) - s as f64 * std::f64::consts::LN_2).exp())
            .collect();
        // Bands [lo, hi] = [⌈s/2 − t⌉, ⌊s/2 + t⌋], widening by one weight on each side.
        let (mut lo, mut hi) = (s / 2, s.div_ceil(2));
        let mass = |lo: u32, hi: u32| pmf[lo as usize..=hi as usize].iter().sum::<f64>();
        while lo > 1 && mass(lo - 1, hi + 1) <= 0.5 {
            lo -= 1;
            hi += 1;
        }
        let trit_of = (0..=s)
            .map(|h| {
                if h < lo {
                    0
                } else if h <= hi {
                    1
                } else {
                    2
                }
            })
            .collect::<Vec<u8>>();
        let mut probs = [0.0; 3];
        for (h, &t) in trit_of.iter().enumerate() {
            probs[t as usize] += pmf[h];
        }
        Classes {
            trit_of,
            probs,
            band: (lo, hi),
        }
    }
}

/// ln P(the largest of m independent uniforms' complements ≤ …): for the smallest of m
/// independent tail probabilities, given ln q of the one observed, the pair
/// (ln(1 − (1 − q)^m), ln((1 − q)^m)) — the p-value of the smallest and its complement, each
/// computed directly: for q < 1e-17 the first is ln m + ln q to relative 1e-16·m (the next
/// term of the expansion is (m − 1)q/2), otherwise both come from m·ln_1p(−q).
pub fn ln_largest_of(m: u64, ln_q: f64) -> (f64, f64) {
    let mf = m as f64;
    if ln_q < -40.0 {
        let q = ln_q.exp();
        ((mf).ln() + ln_q, -mf * q)
    } else {
        let l1 = mf * (-ln_q.exp()).ln_1p();
        (ln_one_minus_exp(l1), l1)
    }
}

/// The base-3 transform in place (module docs): at every digit position the orthonormal 3 × 3
/// map; the result's index digit d at a position is row d of the map there.
pub fn transform(x: &mut [f64], k: u32) {
    let (r3, r2, r6) = (
        1.0 / 3f64.sqrt(),
        std::f64::consts::FRAC_1_SQRT_2,
        1.0 / 6f64.sqrt(),
    );
    let mut stride = 1usize;
    for _ in 0..k {
        for base in (0..x.len()).step_by(3 * stride) {
            for i in base..base + stride {
                let (a, b, c) = (x[i], x[i + stride], x[i + 2 * stride]);
                x[i] = (a + b + c) * r3;
                x[i + stride] = (a - c) * r2;
                x[i + 2 * stride] = (2.0 * b - a - c) * r6;
            }
        }
        stride *= 3;
    }
}

/// The category of coefficient `index` (0-based, of K): its count of nonzero base-3 digits,
/// capped at K.
fn category(mut index: usize, cats: usize) -> usize {
    let mut j = 0;
    while index > 0 {
        j += usize::from(!index.is_multiple_of(3));
        index /= 3;
    }
    j.min(cats) - 1
}

/// The digits of a signature or coefficient index, from lag k down to lag 1 (the most recent
/// word last, as the authors print them).
fn digits(mut index: usize, k: u32) -> String {
    let mut d = Vec::with_capacity(k as usize);
    for _ in 0..k {
        d.push(char::from(b'0' + (index % 3) as u8));
        index /= 3;
    }
    d.into_iter().collect()
}

/// The transformed coefficients of a tally, by category (module docs).
struct Coefficients {
    /// Per category: the coefficient of largest |z| and its index.
    best: Vec<(f64, usize)>,
    /// Per category: its number of coefficients.
    sizes: Vec<u64>,
    /// Per category: ln p_c and ln(1 − p_c).
    per: Vec<(f64, f64)>,
    /// The category of the smallest p_c.
    worst: usize,
    /// ln p and ln(1 − p) of the smallest p_c adjusted for the K categories.
    ln_p: f64,
    /// See `ln_p`.
    ln_q: f64,
}

/// The coefficients of per-signature `counts` and weight `sums` of s-bit words, k lags.
fn coefficients(counts: &[u64], sums: &[u64], s: u32, k: u32) -> Coefficients {
    // z_σ = (2·S − c·s) / √(c·s), S the sum of weights (exact in i128 before rounding).
    let mut z: Vec<f64> = counts
        .iter()
        .zip(sums)
        .map(|(&c, &w)| {
            if c == 0 {
                0.0
            } else {
                let centred = 2 * w as i128 - c as i128 * s as i128;
                centred as f64 / ((c as f64) * s as f64).sqrt()
            }
        })
        .collect();
    transform(&mut z, k);
    let cats = k as usize / 2 + 1;
    let mut best = vec![(0.0f64, 0usize); cats];
    let mut sizes = vec![0u64; cats];
    for (i, &x) in z.iter().enumerate().skip(1) {
        let c = category(i, cats);
        sizes[c] += 1;
        if x.abs() > best[c].0.abs() || best[c].1 == 0 {
            best[c] = (x, i);
        }
    }
    // Per category: ln p_c and ln(1 − p_c); the smallest p_c, adjusted for K categories.
    let per: Vec<(f64, f64)> = best
        .iter()
        .zip(&sizes)
        .map(|(&(x, _), &m)| ln_largest_of(m, ln_erfc(x.abs() / std::f64::consts::SQRT_2)))
        .collect();
    let worst = (0..cats)
        .min_by(|&a, &b| per[a].0.total_cmp(&per[b].0))
        .expect("at least one category");
    let (ln_p, ln_q) = if per[worst].0 < -40.0 {
        (
            (cats as f64).ln() + per[worst].0,
            cats as f64 * per[worst].1,
        )
    } else {
        let l1 = cats as f64 * per[worst].1;
        (ln_one_minus_exp(l1), l1)
    };
    Coefficients {
        best,
        sizes,
        per,
        worst,
        ln_p,
        ln_q,
    }
}

impl HwdCheck {
    /// From `n=…,k=…,r=…,s=…`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let n = p.u64_or("n", 1 << 28)?;
        let k = p.u64_or("k", 8)?;
        let r = p.u64_or("r", 0)?;
        let s = p.u64_opt("s")?;
        let t = p.u64_or("t", 1)?;
        p.finish()?;
        if t > 1 {
            return Err(Error::invalid(
                "hwd: t",
                format!("must be 0 (weigh the bits) or 1 (the transitions), got {t}"),
            ));
        }
        if n == 0 || n > 1 << 50 {
            return Err(Error::invalid(
                "hwd: n",
                format!("must be in 1..=2^50 words, got {n}"),
            ));
        }
        if !(1..=MAX_K as u64).contains(&k) {
            return Err(Error::invalid(
                "hwd: k",
                format!("must be in 1..={MAX_K} lags, got {k}"),
            ));
        }
        if r >= 64 {
            return Err(Error::invalid(
                "hwd: r",
                format!("must be below 64, got {r}"),
            ));
        }
        if let Some(s) = s
            && !(2..=64).contains(&s)
        {
            return Err(Error::invalid(
                "hwd: s",
                format!("must be in 2..=64 bits per word, got {s}"),
            ));
        }
        Ok(HwdCheck {
            blocks: n.div_ceil(BLOCK),
            k: k as u32,
            r: r as u32,
            s: s.map(|s| s as u32),
            transitions: t == 1,
        })
    }

    fn signatures(&self) -> usize {
        3usize.pow(self.k)
    }

    /// The bits taken per word and where: s, and the field picker (or the skipped outcome).
    fn bits_of(&self, g: &dyn Generator) -> std::result::Result<(u32, Bits), Box<Outcome>> {
        let usable = Bits::field_width(g);
        let s = self.s.unwrap_or(usable.saturating_sub(self.r));
        if s < 2 {
            return Err(Box::new(Outcome::skipped(format!(
                "not applicable: {usable}-bit words leave {s} bits after r = {}; the test \
                 needs at least 2",
                self.r
            ))));
        }
        field_or_skip(g, self.r, s, "hwd").map(|p| (s, p))
    }

    /// Count `blocks` blocks: the tally (counts, then weight sums, per signature) or the
    /// not-run outcome of a stream that ended first.
    fn count_blocks(&self, input: &mut CheckInput<'_>, blocks: u64) -> Result<Counted> {
        let (s, picker) = match self.bits_of(&*input.generator) {
            Ok(x) => x,
            Err(skipped) => return Ok(Counted::Done(*skipped)),
        };
        let classes = Classes::new(s);
        let trit: Vec<u32> = classes.trit_of.iter().map(|&t| t as u32).collect();
        let n_sig = self.signatures();
        let top = (n_sig / 3) as u32;
        let k = self.k as u64;
        // (count, weight sum) per signature, side by side for one cache line per update.
        let mut cs = vec![[0u64; 2]; n_sig];
        let mut vals = vec![0u64; BATCH];
        let (mut sig, mut in_block, mut carry) = (0u32, 0u64, 0u64);
        let mask = u64::MAX >> (64 - s);
        let transitions = self.transitions;
        let words = blocks.saturating_mul(BLOCK);
        let drawn = stream_words(&mut *input.generator, words, |batch| {
            let vals = &mut vals[..batch.len()];
            picker.pick_into(batch, vals);
            let mut i = 0;
            while i < vals.len() {
                if in_block == 0 {
                    sig = 0;
                    carry = 0;
                }
                let run = ((BLOCK - in_block) as usize).min(vals.len() - i);
                let seg = &mut vals[i..i + run];
                // The weights, in place.
                if transitions {
                    for v in seg.iter_mut() {
                        let x = (*v ^ (*v << 1) ^ carry) & mask;
                        carry = *v >> (s - 1);
                        *v = x.count_ones() as u64;
                    }
                } else {
                    for v in seg.iter_mut() {
                        *v = v.count_ones() as u64;
                    }
                }
                // The block's first k words only start its signature.
                let prime = (k.saturating_sub(in_block) as usize).min(run);
                for &h in &seg[..prime] {
                    sig = sig / 3 + trit[h as usize] * top;
                }
                for &h in &seg[prime..] {
                    let e = &mut cs[sig as usize];
                    e[0] += 1;
                    e[1] += h;
                    sig = sig / 3 + trit[h as usize] * top;
                }
                in_block = (in_block + run as u64) % BLOCK;
                i += run;
            }
        })?;
        if let Some(o) = drawn.not_run_outcome() {
            return Ok(Counted::Done(o));
        }
        let mut cells: Vec<u64> = cs.iter().map(|e| e[0]).collect();
        cells.extend(cs.iter().map(|e| e[1]));
        Ok(Counted::Tally(Tally {
            units: blocks,
            words,
            cells,
            extra: Default::default(),
        }))
    }

    /// The outcome of a tally of s-bit words (module docs).
    fn judge_tally(&self, s: u32, picker: &Bits, tally: &Tally, bands: &Bands) -> Result<Outcome> {
        let n_sig = self.signatures();
        super::chi_square::check_cells(self.id(), tally, 2 * n_sig as u64)?;
        let (counts, sums) = tally.cells.split_at(n_sig);
        let classes = Classes::new(s);
        let counted: u64 = counts.iter().sum();
        let pmin = classes.probs.iter().cloned().fold(1.0, f64::min);
        let least = counted as f64 * pmin.powi(self.k as i32);
        if least < MIN_EXPECTED {
            let need = (MIN_EXPECTED / pmin.powi(self.k as i32) * BLOCK as f64
                / (BLOCK - self.k as u64) as f64)
                .ceil() as u64;
            return Err(Error::invalid(
                "hwd: n",
                format!(
                    "{counted} counted words give the rarest of the 3^{} signatures an expected \
                     {least:.1} words; the normal law needs ≥ {MIN_EXPECTED}: n ≥ {need} for \
                     {s}-bit words",
                    self.k
                ),
            ));
        }
        let Coefficients {
            best,
            sizes,
            per,
            worst,
            ln_p,
            ln_q,
        } = coefficients(counts, sums, s, self.k);
        let (x, index) = best[worst];
        let mut o = Outcome::new(Verdict::Info)
            .figure("words", tally.words)
            .figure("counted_words", counted)
            .figure("k", self.k)
            .figure("bits_per_word", s)
            .figure("bits", picker.describe_field())
            .figure(
                "weighs",
                if self.transitions {
                    "transitions"
                } else {
                    "bits"
                },
            )
            .figure("band", [classes.band.0, classes.band.1])
            .figure("least_expected", least)
            .figure("category_sizes", &sizes)
            .figure(
                "category_max_abs_z",
                best.iter().map(|b| b.0.abs()).collect::<Vec<_>>(),
            )
            .figure(
                "category_log10_p",
                per.iter()
                    .map(|p| p.0 / std::f64::consts::LN_10)
                    .collect::<Vec<_>>(),
            )
            .figure("worst_coefficient", digits(index, self.k))
            .figure("worst_category", worst + 1);
        o.statistic = Some(Statistic {
            name: "max_abs_z".into(),
            value: x.abs(),
        });
        o = o.with_p(PValue::from_ln_tails(ln_p, ln_q), bands);
        o.samples = tally.words;
        Ok(o)
    }
}

impl Check for HwdCheck {
    fn id(&self) -> &'static str {
        "hwd"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), serde_json::json!(self.blocks * BLOCK));
        m.insert("k".into(), serde_json::json!(self.k));
        m.insert("r".into(), serde_json::json!(self.r));
        if let Some(s) = self.s {
            m.insert("s".into(), serde_json::json!(s));
        }
        m.insert("t".into(), serde_json::json!(u8::from(self.transitions)));
        m
    }

    fn words_needed(&self) -> u64 {
        self.blocks.saturating_mul(BLOCK)
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        count_then_judge(self, input, self.blocks)
    }

    /// Blocks of [`BLOCK`] words, each counted on its own: additive.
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

/// Lags in the streaming form's signature (the fixed-size check's default).
pub const STREAM_K: u32 = 8;

/// The streaming form (module docs): every bit of each word (s = the word's width), their
/// transitions weighed (`t=1`), k = [`STREAM_K`] lags. One stream has no blocks: the first k
/// words only start the signature and every later word is counted, its signature carried
/// across feeds (with the transition carry) in the state. [`Accumulator::absorb`] adds
/// another stream's counts — each of its counted words had its k predecessors from its own
/// stream, so the law is the same — and drops its signature in progress. *Not run* until the
/// rarest signature expects [`MIN_EXPECTED`] words (4.0·10^6 words for s = 64, 1.6·10^6 for
/// s = 32).
pub struct HwdAccumulator {
    bits: u32,
    trit: Vec<u32>,
    least_prob: f64,
    /// (count, weight sum) per signature.
    cs: Vec<[u64; 2]>,
    sig: u32,
    carry: u64,
    primed: u64,
    words: u64,
}

/// The streaming Hamming-weight dependency test for words of `bits` bits (8, 16, 32 or 64).
pub fn accumulator(bits: u32) -> Box<dyn Accumulator> {
    let classes = Classes::new(bits);
    let pmin = classes.probs.iter().cloned().fold(1.0, f64::min);
    Box::new(HwdAccumulator {
        bits,
        trit: classes.trit_of.iter().map(|&t| t as u32).collect(),
        least_prob: pmin.powi(STREAM_K as i32),
        cs: vec![[0; 2]; 3usize.pow(STREAM_K)],
        sig: 0,
        carry: 0,
        primed: 0,
        words: 0,
    })
}

impl Accumulator for HwdAccumulator {
    fn id(&self) -> &'static str {
        "hwd"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        BTreeMap::from([
            ("k".to_string(), STREAM_K.into()),
            ("t".to_string(), 1.into()),
        ])
    }

    fn feed(&mut self, words: &[u64]) {
        self.words += words.len() as u64;
        let s = self.bits;
        let mask = u64::MAX >> (64 - s);
        let top = (self.cs.len() / 3) as u32;
        let (mut sig, mut carry) = (self.sig, self.carry);
        let prime = (STREAM_K as u64)
            .saturating_sub(self.primed)
            .min(words.len() as u64) as usize;
        self.primed += prime as u64;
        let mut weight = |v: u64| {
            let x = (v ^ (v << 1) ^ carry) & mask;
            carry = v >> (s - 1);
            x.count_ones()
        };
        for &v in &words[..prime] {
            sig = sig / 3 + self.trit[weight(v) as usize] * top;
        }
        for &v in &words[prime..] {
            let h = weight(v);
            let e = &mut self.cs[sig as usize];
            e[0] += 1;
            e[1] += h as u64;
            sig = sig / 3 + self.trit[h as usize] * top;
        }
        (self.sig, self.carry) = (sig, carry);
    }

    fn words(&self) -> u64 {
        self.words
    }

    fn evaluate(&self, bands: &Bands) -> Outcome {
        let counted: u64 = self.cs.iter().map(|e| e[0]).sum();
        let least = counted as f64 * self.least_prob;
        if least < MIN_EXPECTED {
            return Outcome::not_run(
                format!(
                    "the rarest of the 3^{STREAM_K} signatures expects {least:.1} words; the \
                     normal law needs ≥ {MIN_EXPECTED} (≈ {:.0} words)",
                    MIN_EXPECTED / self.least_prob
                ),
                self.words,
            );
        }
        let (counts, sums): (Vec<u64>, Vec<u64>) = self.cs.iter().map(|e| (e[0], e[1])).unzip();
        let c = coefficients(&counts, &sums, self.bits, STREAM_K);
        let (x, index) = c.best[c.worst];
        let mut o = Outcome {
            statistic: Some(Statistic {
                name: "max_abs_z".into(),
                value: x.abs(),
            }),
            ..Outcome::new(Verdict::Info)
        }
        .with_p(PValue::from_ln_tails(c.ln_p, c.ln_q), bands)
        .figure("counted_words", counted)
        .figure("worst_coefficient", digits(index, STREAM_K))
        .figure("worst_category", c.worst + 1);
        o.samples = self.words;
        o
    }

    fn state(&self) -> serde_json::Value {
        let (counts, sums): (Vec<u64>, Vec<u64>) = self.cs.iter().map(|e| (e[0], e[1])).unzip();
        serde_json::json!({
            "counts": counts_json(&counts),
            "sums": counts_json(&sums),
            "sig": self.sig,
            "carry": self.carry,
            "primed": self.primed,
            "words": self.words.to_string(),
        })
    }

    fn restore(&mut self, s: &serde_json::Value) -> Result<()> {
        let n = self.cs.len();
        let counts = counts_from(s, "counts", n)?;
        let sums = counts_from(s, "sums", n)?;
        let (sig, carry, primed, words) = (
            count_from(s, "sig")?,
            count_from(s, "carry")?,
            count_from(s, "primed")?,
            count_from(s, "words")?,
        );
        if sig >= n as u64 || carry > 1 || primed > STREAM_K as u64 || primed > words {
            return Err(Error::invalid(
                "checkpoint state",
                "hwd: the signature in progress does not fit its parameters",
            ));
        }
        for (e, (c, w)) in self.cs.iter_mut().zip(counts.into_iter().zip(sums)) {
            *e = [c, w];
        }
        (self.sig, self.carry, self.primed, self.words) = (sig as u32, carry, primed, words);
        Ok(())
    }

    fn absorb(&mut self, s: &serde_json::Value) -> Result<()> {
        let n = self.cs.len();
        let (counts, sums) = (counts_from(s, "counts", n)?, counts_from(s, "sums", n)?);
        for (e, (c, w)) in self.cs.iter_mut().zip(counts.into_iter().zip(sums)) {
            let mut pair = *e;
            add_counts(&mut pair, &[c, w])?;
            *e = pair;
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
    fn classes_are_the_authors_bands() {
        let c = Classes::new(64);
        assert_eq!(c.band, (30, 34));
        assert!(
            (c.probs[1] - 0.467_691_223_972_157_9).abs() < 1e-12,
            "{:?}",
            c.probs
        );
        let c = Classes::new(32);
        assert_eq!(c.band, (15, 17));
        assert!(
            (c.probs[1] - 0.403_385_104_145_854_7).abs() < 1e-12,
            "{:?}",
            c.probs
        );
        // Small widths keep three classes with positive probability.
        for s in 2..=64 {
            let c = Classes::new(s);
            assert!(c.probs.iter().all(|&p| p > 0.0), "{s}: {:?}", c.probs);
            assert!((c.probs.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        assert_eq!(Classes::new(3).band, (1, 2));
        assert_eq!(Classes::new(2).band, (1, 1));
    }

    #[test]
    fn the_transform_is_orthonormal() {
        // Its rows are orthonormal: the transform of each unit vector has norm 1, and
        // distinct unit vectors map to orthogonal vectors (k = 3: 27 × 27).
        let k = 3;
        let n = 27;
        let cols: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let mut e = vec![0.0; n];
                e[i] = 1.0;
                transform(&mut e, k);
                e
            })
            .collect();
        for i in 0..n {
            for j in 0..n {
                let dot: f64 = cols[i].iter().zip(&cols[j]).map(|(a, b)| a * b).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((dot - want).abs() < 1e-12, "{i} {j} {dot}");
            }
        }
        // A constant vector goes to coefficient 0 alone.
        let mut c = vec![1.0; n];
        transform(&mut c, k);
        assert!((c[0] - 27f64.sqrt()).abs() < 1e-12);
        assert!(c[1..].iter().all(|x| x.abs() < 1e-12));
    }

    #[test]
    fn largest_of_m_has_both_tails() {
        // m = 10, q = 0.01: 1 − 0.99^10.
        let (lp, lq) = ln_largest_of(10, 0.01f64.ln());
        assert!((lp.exp() - (1.0 - 0.99f64.powi(10))).abs() < 1e-15);
        assert!((lq - 10.0 * 0.99f64.ln()).abs() < 1e-14);
        // A far tail keeps its logarithm.
        let (lp, lq) = ln_largest_of(1000, -2000.0);
        assert!((lp - (1000f64.ln() - 2000.0)).abs() < 1e-12);
        assert_eq!(lq, 0.0);
        assert_eq!(category(1, 5), 0);
        assert_eq!(category(3 * 3 + 2, 5), 1);
        assert_eq!(category(3usize.pow(8) - 1, 5), 4);
        assert_eq!(digits(3 * 2 + 1, 4), "1200");
    }
}
