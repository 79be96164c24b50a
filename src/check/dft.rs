//! `dft`: the discrete Fourier (spectral) test of the bit stream, with band powers whose mean
//! and covariance under the null are exact.
//!
//! **Defect detected**: periodic structure in the bits — a bit of the word that repeats with
//! a short period (the low bits of power-of-two LCGs), words that repeat at a fixed distance,
//! any excess or lack of power in a range of frequencies of the ±1 bit sequence.
//!
//! **Statistic**: the s bits of each word (r leading bits dropped, the most significant first)
//! form a bit stream, cut into blocks of [`BLOCK`] words, L = BLOCK·s bits, mapped to
//! X_i = ±1. Each block's discrete Fourier transform F_j = Σ X_i e^(−2πi·ij/L) gives the
//! periodogram P_j = |F_j|²/L at j = 1 … ⌈L/2⌉ − 1 (0 and L/2, the bit sum and the alternating
//! sum, are left out: the frequency tests see those). The ordinates are cut into B equal
//! contiguous bands of w = ⌊(⌈L/2⌉ − 1)/B⌋ (the few left over unused), and Y_b = Σ over
//! blocks and the band's ordinates of P_j.
//!
//! **Null law**: for independent fair bits, exactly (fourth moments of ±1 variables, j ≠ k
//! in range, so neither 2j nor j ± k is a multiple of L): E P_j = 1, Var P_j = 1 − 2/L,
//! Cov(P_j, P_k) = −2/L within a block (the trace of Parseval's identity Σ_j |F_j|² = L²),
//! and blocks are independent. So E Y_b = N·w, Var Y_b = N(w − 2w²/L) and
//! Cov(Y_b, Y_c) = −2N·w²/L: the standardised band powers Z_b have the known correlation
//! ρ = −2w/(L − 2w). They sum (nearly) to a constant, so the last band is dropped and the
//! quadratic form Q = ZᵀΣ⁻¹Z of the other B − 1, with Σ = (1 − ρ)I + ρJ inverted in closed
//! form, is asymptotically χ² with B − 1 degrees of freedom by the multivariate central limit
//! theorem over the N blocks (each block's band sums have all moments; the skewness of Y_b is
//! ≈ 2/√(N·w), so N·w ≥ 10^4 is required: with the defaults, 2^10 blocks of w ≈ 64).
//! Both tails are judged (too flat a spectrum is as suspect as peaks). Calibrated in
//! `tests/dft.rs` (300 seeds per row: PCG32, xoshiro256++, PCG32 at B = 64, MT19937 at s = 31,
//! PCG32 at B = 2: KS p of the p-values 0.25, 0.29, 0.70, 0.77, 0.20).
//!
//! Why not NIST SP 800-22's DFT test: it counts ordinates below a threshold as if they were
//! independent, and its variance had to be corrected twice after publication (Kim, Umeno and
//! Hasegawa 2004; Pareschi, Rovatti and Setti 2012) because they are not; the band powers'
//! covariance here is exact, so nothing is left to fit.
//!
//! **Cost**: one complex FFT of L points per block (f64, `rustfft`; rounding ≈ 1e-16·L
//! relative to the ordinates, far below the statistic's resolution): ≈ 0.1 – 0.3 µs a word.
//! Not additive (the band powers are real sums): a sharded run runs it whole in one shard.
//!
//! **Streaming form** ([`accumulator`], the optional `dft` of a progressive run, `run --until
//! SIZE --accumulators +dft`): every bit of each word (s = the word's width), blocks of
//! [`BLOCK`] words, [`STREAM_BANDS`] = 16 bands, the law above. Its band sums are kept in
//! fixed point ([`FIXED`]: a block's sum rounded to 2^−32), so they are integers: the same
//! words give bitwise the same state however they are cut, a resumed run goes on exactly, and
//! shards' states add exactly. Over whole blocks of the same words it gives the fixed check's
//! Q to within 1e-9 (`tests/stream_registry.rs`). *Not run* until blocks × w ≥ 10^4 (about
//! 80 blocks of 64-bit words). Calibration, 300 seeds × 2^16 words each of xoshiro256++,
//! SplitMix64 (64-bit words) and PCG32 (32-bit): KS distance of the p-values from uniform
//! 0.070, 0.054, 0.056 against a critical 0.113 at 1e-3 (`tests/stream_registry.rs`,
//! `--ignored`; 80 seeds by default). What it catches: the low byte of a power-of-two LCG,
//! ANSI C's lowest bit folded into words. Cost ≈ 0.6 µs a 64-bit word (the portable FFT),
//! the dearest optional accumulator.
//!
//! References: NIST SP 800-22 rev. 1a (2010), §2.6; S.-J. Kim, K. Umeno and A. Hasegawa,
//! "Corrections of the NIST statistical test suite for randomness" (2004); P. L'Ecuyer and
//! R. Simard, TestU01 user's guide, `sspectral_Fourier3` (band sums of the periodogram).

use super::api::{Check, CheckInfo, CheckInput, SceneRole, SkipReason, boxed};
use super::bits::{Bits, field_or_skip};
use super::params::CheckParams;
use super::stream::api::{Accumulator, add_counts, count_from, counts_from, counts_json};
use crate::generator::draw::stream_words;
use crate::generator::{BATCH, Generator};
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::Bands;
use crate::{Error, Result};
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "dft",
    description: "discrete Fourier test of the ±1 bit stream: periodogram power in B frequency \
                  bands over blocks of 128 words, exact mean and covariance, χ² with B − 1 df",
    params: "n=N (words; default 2^17, whole blocks of 128), b=B (bands, 2..=256; default 16), \
             r=R (leading bits dropped; default 0), s=S (bits per word; default the usable width)",
    build: |p| boxed(DftCheck::from_params(p)),
    scene: SceneRole::Skipped {
        rank: 2,
        reason: SkipReason::Always(
            "classical test not tied to a scene requirement (in the default and full profiles)",
        ),
    },
}];

/// Words per block.
pub const BLOCK: u64 = 128;

/// The least N·w (blocks × ordinates per band) for the χ² approximation.
pub const MIN_SAMPLES_PER_BAND: u64 = 10_000;

/// The spectral test (module docs).
#[derive(Debug, Clone)]
pub struct DftCheck {
    /// Blocks of [`BLOCK`] words.
    pub blocks: u64,
    /// Bands B.
    pub bands: u32,
    /// Leading bits dropped.
    pub r: u32,
    /// Bits per word, if given.
    pub s: Option<u32>,
}

/// The exact null moments of the band powers of one block of `l` bits, `w` ordinates a band:
/// (variance of a band's sum, covariance of two bands' sums), module docs.
pub fn band_moments(l: u64, w: u64) -> (f64, f64) {
    let (l, w) = (l as f64, w as f64);
    (w - 2.0 * w * w / l, -2.0 * w * w / l)
}

/// Q = zᵀΣ⁻¹z for Σ = (1 − ρ)I + ρJ of z's dimension m: Σ⁻¹ = (I − ρ/(1 + (m − 1)ρ)·J)/(1 − ρ)
/// (Sherman–Morrison), so Q = (Σz² − ρ(Σz)²/(1 + (m − 1)ρ))/(1 − ρ).
pub fn equicorrelated_form(z: &[f64], rho: f64) -> f64 {
    let m = z.len() as f64;
    let s2: f64 = z.iter().map(|x| x * x).sum();
    let s: f64 = z.iter().sum();
    (s2 - rho * s * s / (1.0 + (m - 1.0) * rho)) / (1.0 - rho)
}

/// The outcome of the standardised band powers `z` of `blocks` blocks of `l` bits, `w`
/// ordinates a band: Q over all bands but the last, χ² with B − 1 df (module docs).
fn judge_bands(z: Vec<f64>, l: u64, w: u64, blocks: u64, bands: &Bands) -> Result<Outcome> {
    let (var, cov) = band_moments(l, w);
    let rho = cov / var;
    let m = z.len() - 1;
    let q = equicorrelated_form(&z[..m], rho);
    let p = crate::stats::chi2::pvalue(m as f64, q)?;
    let (wi, wz) = z
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .map(|(i, &v)| (i, v))
        .expect("at least two bands");
    Ok(Outcome {
        statistic: Some(Statistic {
            name: "Q".into(),
            value: q,
        }),
        ..Outcome::new(Verdict::Info)
    }
    .with_p(p, bands)
    .figure("df", m)
    .figure("block_bits", l)
    .figure("ordinates_per_band", w)
    .figure("blocks", blocks)
    .figure("z", &z)
    .figure("largest_z_band", wi)
    .figure("largest_z", wz))
}

impl DftCheck {
    /// From `n=…,b=…,r=…,s=…`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let n = p.u64_or("n", 1 << 17)?;
        let bands = p.u64_or("b", 16)?;
        let r = super::chi_square::r_param(p, "dft")?;
        let s = p.u64_opt("s")?;
        p.finish()?;
        if !(BLOCK..=1 << 40).contains(&n) {
            return Err(Error::invalid(
                "dft: n",
                format!("must be in 128..=2^40 words, got {n}"),
            ));
        }
        if !(2..=256).contains(&bands) {
            return Err(Error::invalid(
                "dft: b",
                format!("must be in 2..=256 bands, got {bands}"),
            ));
        }
        if let Some(s) = s
            && !(1..=64).contains(&s)
        {
            return Err(Error::invalid(
                "dft: s",
                format!("must be in 1..=64 bits per word, got {s}"),
            ));
        }
        Ok(DftCheck {
            blocks: n.div_ceil(BLOCK),
            bands: bands as u32,
            r: r as u32,
            s: s.map(|s| s as u32),
        })
    }

    fn bits_of(&self, g: &dyn Generator) -> std::result::Result<(u32, Bits), Box<Outcome>> {
        let usable = Bits::field_width(g);
        let s = self.s.unwrap_or(usable.saturating_sub(self.r)).max(1);
        field_or_skip(g, self.r, s, "dft").map(|p| (s, p))
    }
}

impl Check for DftCheck {
    fn id(&self) -> &'static str {
        "dft"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), serde_json::json!(self.blocks * BLOCK));
        m.insert("b".into(), serde_json::json!(self.bands));
        m.insert("r".into(), serde_json::json!(self.r));
        if let Some(s) = self.s {
            m.insert("s".into(), serde_json::json!(s));
        }
        m
    }

    fn words_needed(&self) -> u64 {
        self.blocks.saturating_mul(BLOCK)
    }

    fn cost_per_word(&self) -> u64 {
        200
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let (s, picker) = match self.bits_of(&*input.generator) {
            Ok(x) => x,
            Err(skipped) => return Ok(*skipped),
        };
        let l = BLOCK * s as u64;
        let ordinates = l.div_ceil(2) - 1;
        let w = ordinates / self.bands as u64;
        if w == 0 {
            return Ok(Outcome::skipped(format!(
                "not applicable: {} bands need at least {} ordinates, a block of {l} bits has \
                 {ordinates}",
                self.bands, self.bands
            )));
        }
        if self.blocks * w < MIN_SAMPLES_PER_BAND {
            return Ok(Outcome::not_run(
                format!(
                    "{} blocks of {w} ordinates a band: the χ² approximation needs blocks × \
                     ordinates ≥ {MIN_SAMPLES_PER_BAND}",
                    self.blocks
                ),
                0,
            ));
        }
        let fft = FftPlanner::<f64>::new().plan_fft_forward(l as usize);
        let mut buf = vec![Complex::new(0.0, 0.0); l as usize];
        let mut scratch = vec![Complex::new(0.0, 0.0); fft.get_inplace_scratch_len()];
        let mut sums = vec![0.0f64; self.bands as usize];
        let mut vals = vec![0u64; BATCH];
        let (mut filled, mut done) = (0usize, 0u64);
        let words = self.blocks * BLOCK;
        let drawn = stream_words(&mut *input.generator, words, |batch| {
            let vals = &mut vals[..batch.len()];
            picker.pick_into(batch, vals);
            for &v in vals.iter() {
                for k in (0..s).rev() {
                    buf[filled].re = if (v >> k) & 1 == 1 { 1.0 } else { -1.0 };
                    buf[filled].im = 0.0;
                    filled += 1;
                }
                if filled == l as usize {
                    fft.process_with_scratch(&mut buf, &mut scratch);
                    for (b, sum) in sums.iter_mut().enumerate() {
                        let lo = 1 + b * w as usize;
                        *sum += buf[lo..lo + w as usize]
                            .iter()
                            .map(|c| c.norm_sqr())
                            .sum::<f64>()
                            / l as f64;
                    }
                    filled = 0;
                    done += 1;
                }
            }
        })?;
        if let Some(o) = drawn.not_run_outcome() {
            return Ok(o);
        }
        let n = done as f64;
        let var = band_moments(l, w).0;
        let z: Vec<f64> = sums
            .iter()
            .map(|&y| (y - n * w as f64) / (n * var).sqrt())
            .collect();
        let mut o =
            judge_bands(z, l, w, done, &input.bands)?.figure("bits", picker.describe_field());
        o.samples = words;
        Ok(o)
    }
}

/// Bands of the streaming form.
pub const STREAM_BANDS: u32 = 16;

/// The fixed-point scale of the streaming form's band sums: each block's band sum (an f64
/// below L ≤ 2^13) is rounded to a multiple of 2^−32 and added as an integer, so the sums do
/// not depend on the order they are added in (a resumed run and a merge of shards hold exactly
/// one run's counts). The rounding moves a block's band sum by at most 2^−33, against its
/// standard deviation of about √w ≥ 5: the statistic over N blocks moves by at most
/// N·2^−33/√(N·w), below 1e-6 of a standard deviation for every N below 2^60.
const FIXED: f64 = 4_294_967_296.0;

/// The streaming form (module docs): every bit of each word (s = the word's width, r = 0,
/// most significant first), blocks of [`BLOCK`] words, [`STREAM_BANDS`] bands. Its state is
/// the bands' sums in fixed point ([`FIXED`]), the blocks counted and the words of the block in
/// progress, so the same words give bitwise the same state however they are cut. *Not run*
/// until blocks × ordinates per band ≥ [`MIN_SAMPLES_PER_BAND`] (the χ² regime).
pub struct DftAccumulator {
    bits: u32,
    sums: Vec<u128>,
    blocks: u64,
    pending: Vec<u64>,
    words: u64,
    fft: std::sync::Arc<dyn rustfft::Fft<f64>>,
    buf: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

/// The streaming spectral test for words of `bits` bits (8, 16, 32 or 64).
pub fn accumulator(bits: u32) -> Box<dyn Accumulator> {
    Box::new(DftAccumulator::new(bits))
}

impl DftAccumulator {
    /// For words of `bits` bits.
    pub fn new(bits: u32) -> Self {
        let l = (BLOCK * bits as u64) as usize;
        let fft = FftPlanner::<f64>::new().plan_fft_forward(l);
        let scratch = vec![Complex::new(0.0, 0.0); fft.get_inplace_scratch_len()];
        DftAccumulator {
            bits,
            sums: vec![0; STREAM_BANDS as usize],
            blocks: 0,
            pending: Vec::with_capacity(BLOCK as usize),
            words: 0,
            fft,
            buf: vec![Complex::new(0.0, 0.0); l],
            scratch,
        }
    }

    /// Bits a block, and ordinates a band.
    fn shape(&self) -> (u64, u64) {
        let l = BLOCK * self.bits as u64;
        (l, (l.div_ceil(2) - 1) / STREAM_BANDS as u64)
    }

    /// Transform the complete block and add its band sums.
    fn close_block(&mut self) {
        let (l, w) = self.shape();
        let mut i = 0;
        for &v in &self.pending {
            for k in (0..self.bits).rev() {
                self.buf[i] = Complex::new(if (v >> k) & 1 == 1 { 1.0 } else { -1.0 }, 0.0);
                i += 1;
            }
        }
        self.fft
            .process_with_scratch(&mut self.buf, &mut self.scratch);
        for (b, sum) in self.sums.iter_mut().enumerate() {
            let lo = 1 + b * w as usize;
            let y = self.buf[lo..lo + w as usize]
                .iter()
                .map(|c| c.norm_sqr())
                .sum::<f64>()
                / l as f64;
            *sum += (y * FIXED).round() as u128;
        }
        self.blocks += 1;
        self.pending.clear();
    }
}

/// `u128` counts as decimal strings.
fn wide_json(c: &[u128]) -> serde_json::Value {
    serde_json::Value::Array(c.iter().map(|x| x.to_string().into()).collect())
}

/// `len` `u128` counts written by [`wide_json`].
fn wide_from(v: &serde_json::Value, key: &str, len: usize) -> Result<Vec<u128>> {
    let bad = || {
        Error::invalid(
            "checkpoint state",
            format!("dft: `{key}` is not {len} sums"),
        )
    };
    let a = v.get(key).and_then(|a| a.as_array()).ok_or_else(bad)?;
    if a.len() != len {
        return Err(bad());
    }
    a.iter()
        .map(|x| x.as_str().and_then(|s| s.parse::<u128>().ok()))
        .collect::<Option<Vec<u128>>>()
        .ok_or_else(bad)
}

impl Accumulator for DftAccumulator {
    fn id(&self) -> &'static str {
        "dft"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        BTreeMap::from([
            ("block".to_string(), BLOCK.into()),
            ("b".to_string(), STREAM_BANDS.into()),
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
        let (l, w) = self.shape();
        if self.blocks.saturating_mul(w) < MIN_SAMPLES_PER_BAND {
            return Outcome::not_run(
                format!(
                    "{} blocks of {w} ordinates a band: the χ² approximation needs blocks × \
                     ordinates ≥ {MIN_SAMPLES_PER_BAND}",
                    self.blocks
                ),
                self.words,
            );
        }
        let n = self.blocks as f64;
        let var = band_moments(l, w).0;
        // Y_b − N·w exactly, in fixed point, then scaled: no cancellation in f64.
        let centre = (self.blocks as u128 * w as u128) << 32;
        let z: Vec<f64> = self
            .sums
            .iter()
            .map(|&y| {
                let d = if y >= centre {
                    (y - centre) as f64
                } else {
                    -((centre - y) as f64)
                };
                d / FIXED / (n * var).sqrt()
            })
            .collect();
        match judge_bands(z, l, w, self.blocks, bands) {
            Ok(mut o) => {
                o.samples = self.words;
                o
            }
            Err(e) => Outcome::not_run(e.to_string(), self.words),
        }
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "sums": wide_json(&self.sums),
            "blocks": self.blocks.to_string(),
            "pending": counts_json(&self.pending),
            "words": self.words.to_string(),
        })
    }

    fn restore(&mut self, s: &serde_json::Value) -> Result<()> {
        let sums = wide_from(s, "sums", STREAM_BANDS as usize)?;
        let blocks = count_from(s, "blocks")?;
        let words = count_from(s, "words")?;
        let left = s
            .get("pending")
            .and_then(|p| p.as_array())
            .map(Vec::len)
            .filter(|&l| (l as u64) < BLOCK && blocks.saturating_mul(BLOCK) + l as u64 <= words)
            .ok_or_else(|| {
                Error::invalid(
                    "checkpoint state",
                    "dft: the block in progress does not fit the words read",
                )
            })?;
        let pending = counts_from(s, "pending", left)?;
        if self.bits < 64 && pending.iter().any(|&w| w >> self.bits != 0) {
            return Err(Error::invalid(
                "checkpoint state",
                "dft: a word of the block in progress is wider than the words",
            ));
        }
        self.sums = sums;
        self.blocks = blocks;
        self.pending = pending;
        self.words = words;
        Ok(())
    }

    fn absorb(&mut self, s: &serde_json::Value) -> Result<()> {
        let add = wide_from(s, "sums", STREAM_BANDS as usize)?;
        for (a, b) in self.sums.iter_mut().zip(add) {
            *a = a
                .checked_add(b)
                .ok_or_else(|| Error::invalid("merge", "the dft band sums overflow 2^128"))?;
        }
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
    fn the_band_moments_are_those_of_every_sequence_of_a_small_block() {
        // All 2^12 sequences of L = 12 bits, bands of w = 2 ordinates (j = 1, 2 and 3, 4):
        // the exact mean, variance and covariance of the band sums over the uniform law.
        let l = 12usize;
        let (w, bands) = (2usize, 2usize);
        let (mut m, mut v, mut c) = ([0.0f64; 2], [0.0f64; 2], 0.0f64);
        for x in 0u32..1 << l {
            let y: Vec<f64> = (0..bands)
                .map(|b| {
                    (1 + b * w..1 + (b + 1) * w)
                        .map(|j| {
                            let (mut re, mut im) = (0.0f64, 0.0f64);
                            for i in 0..l {
                                let s = if (x >> i) & 1 == 1 { 1.0 } else { -1.0 };
                                let a = -2.0 * std::f64::consts::PI * (i * j) as f64 / l as f64;
                                re += s * a.cos();
                                im += s * a.sin();
                            }
                            (re * re + im * im) / l as f64
                        })
                        .sum()
                })
                .collect();
            for b in 0..bands {
                m[b] += y[b];
                v[b] += (y[b] - w as f64).powi(2);
            }
            c += (y[0] - w as f64) * (y[1] - w as f64);
        }
        let count = (1u32 << l) as f64;
        let (var, cov) = band_moments(l as u64, w as u64);
        for b in 0..bands {
            assert!(
                (m[b] / count - w as f64).abs() < 1e-12,
                "mean {}",
                m[b] / count
            );
            assert!(
                (v[b] / count - var).abs() < 1e-12,
                "{} vs {var}",
                v[b] / count
            );
        }
        assert!((c / count - cov).abs() < 1e-12, "{} vs {cov}", c / count);
    }

    #[test]
    fn the_closed_form_inverse_matches_a_solved_system() {
        // Σ = (1 − ρ)I + ρJ in 3 dimensions, ρ = −0.2: zᵀΣ⁻¹z by Cramer's rule.
        let rho = -0.2;
        let z = [0.3, -1.1, 2.0];
        let s = |i: usize, j: usize| if i == j { 1.0 } else { rho };
        let det3 = |a: [[f64; 3]; 3]| {
            a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
        };
        let sigma = [
            [s(0, 0), s(0, 1), s(0, 2)],
            [s(1, 0), s(1, 1), s(1, 2)],
            [s(2, 0), s(2, 1), s(2, 2)],
        ];
        let d = det3(sigma);
        let x: Vec<f64> = (0..3)
            .map(|k| {
                let mut a = sigma;
                for (i, row) in a.iter_mut().enumerate() {
                    row[k] = z[i];
                }
                det3(a) / d
            })
            .collect();
        let want: f64 = z.iter().zip(&x).map(|(a, b)| a * b).sum();
        assert!((equicorrelated_form(&z, rho) - want).abs() < 1e-12);
    }
}
