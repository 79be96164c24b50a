//! `sum-collector`: TestU01's `svaria_SumCollector`, the number of uniforms whose sum first
//! exceeds g.
//!
//! **Defect detected**: uniforms whose running sums grow too regularly or too irregularly — a
//! mean or a variance of u off by a little (a biased top bit, values that avoid a part of
//! [0, 1)), consecutive values that compensate each other or pile up (a short period, a
//! low-order correlation of the leading bits).
//!
//! **Statistic**: the keys of successive words (r leading bits dropped, [`Bits::fraction`])
//! are uniforms u; N = min{m : u_1 + … + u_m > g}, and the next sample starts on the next
//! word. The counts of N = 1, 2, …, K − 1 over n samples, and of N ≥ K (a sample stops after
//! K − 1 uniforms that do not pass g, so a stuck generator cannot read forever; K is the least
//! with P(N ≥ K) < 2^−60), are pooled into adjacent cells expecting ≥ 5
//! ([`crate::stats::chi2::pool_cells`]) and Pearson's X² compares them with the exact law
//! (both tails, [`super::chi_square::pearson_pvalue`]). The sums are exact integers: a key of
//! V bits is the midpoint (2·v + 1)/2^(V+1) of its cell of [0, 1), so its mean is ½ exactly,
//! and the sum is compared with g in units of 2^−(V+1) (u128, no rounding). When the selection
//! leaves fewer integer bits b than the B = ⌈log2(64·√n)⌉ a continuous law needs
//! ([`super::bits::continuous_values`]: 17 bits at n = 2^21; a `low=8` view, r close to w),
//! ⌈B/b⌉ consecutive words make one uniform, their bits concatenated (the first word's most
//! significant); the streaming form takes B = 32.
//!
//! **Null law**: P(N > m) = P(U_1 + … + U_m ≤ g), the Irwin–Hall distribution function
//! F_m(g) = (1/m!)·Σ_(k ≤ ⌊g⌋) (−1)^k C(m, k)(g − k)^m. That alternating sum loses every
//! digit for g = 10 at m ≈ 40, so it is not used: the density of U_1 + … + U_m is kept on each
//! unit interval as a polynomial in Bernstein form, whose coefficients for m + 1 are prefix
//! and suffix sums of those for m divided by m (f_(m+1)(j + t) = ∫_t^1 f_m(j − 1 + s) ds +
//! ∫_0^t f_m(j + s) ds) — sums of positive terms only —, and F_m(x) is the integral of those
//! polynomials up to x (de Casteljau's convex combinations on the last interval). Both
//! F_m(g) and 1 − F_m(g) = F_m(m − g) (the law is symmetric about m/2) come out that way, and
//! P(N = m) = F_(m−1)(g) − F_m(g) is taken as a difference of whichever pair of tails is the
//! smaller, so no cell is a difference of numbers near 1: relative error ≲ 10^−13 per cell
//! (checked against exact rationals, `fixtures/scripts/walk_laws.py`). Samples are
//! independent, the counts exactly multinomial and X² asymptotically χ² with (cells − 1)
//! degrees of freedom, every pooled cell expecting ≥ 5; n ≥ 1000 samples is required.
//! Calibrated in `tests/calibration_walks.rs` (release, `--ignored`) over 300 seeds each:
//! PCG32 at the defaults and on a `low=8` view (2 bytes a uniform), xoshiro256++ at g = 5/2
//! and at g = 16 with the least n, MT19937 at g = 1, MINSTD at r = 4 (bits of the quotient):
//! KS of the p-values p = 0.062 … 0.802, rates of min(p, 1 − p) ≤ α/2 0.000–0.020 /
//! 0.033–0.077 / 0.083–0.143 at α = 0.01 / 0.05 / 0.1 (the largest, PCG32 at the defaults,
//! 43 of 300 at α = 0.1, has an upper binomial tail of 0.01: within noise at 1e-3). The
//! law is that of continuous uniforms: keys of V ≥ B integer bits differ from it only by
//! the variance of their grid (4^−V ≤ 1/(4096·n) of 1/12, far below the noise); keys of the quotient u = x/m
//! (MINSTD) have a mean within 1/(2m) of ½ and need 2^(w−r) ≥ 64·√n values
//! ([`super::bits::continuous_values`]; skipped otherwise).
//!
//! **Cost**: an addition and a comparison per word; ≈ (2g + ⅔)·n words (E N = 2g + ⅔ for
//! large g): 2^22 samples (8.7·10^7 PCG32 words) took 1.3 s in release on this shared 2-core
//! machine (load ≈ 12), where a `frequency` count of 2^24 words took 0.20 s — about 1.2 times
//! a counted word. Not additive: a sample does not start on a fixed word (runs of variable
//! length, like `runs`), and blocks of samples cut at fixed words would drop one sample per
//! block — a size-biased one, a bias that grows with n/block against a noise of √n. A sharded
//! run runs it whole in one shard. The streaming form ([`accumulator`]) keeps the sample in
//! progress in its state (so a restored checkpoint goes on exactly) and drops it on `absorb`,
//! one sample per shard.
//!
//! **What it catches** (default bands; `run SPEC --check sum-collector:…` at the default seed,
//! asserted in `tests/family_walks.rs`): the low bits of power-of-two LCGs — RANDU's bits
//! 6 … 0 (`r=24`, bit 0 stuck at 1, three words to a uniform) p ≈ 10^−98426 at 2^18 samples;
//! ANSI C's bits 10 … 0 (`r=20`) 10^−17705 and its `low=8` view 10^−22364; RANDU's bits
//! 18 … 0 (`r=12`, one word a uniform) 10^−261, its bits 22 … 0 (`r=8`) 10^−90 at 2^21. A
//! top bit with P(1) = ½ + 1/64 (the tests' control: the mean of u up by 1/128) at 2^16. The
//! full words of RANDU, ANSI C, MINSTD, xorshift32, LFib(607, 273) and MT19937 pass at 2^21
//! samples.
//!
//! References: P. L'Ecuyer and R. Simard, TestU01 user's guide, `svaria_SumCollector`
//! (BigCrush runs it with g = 10 and n = 5·10^8); G. Ugrin-Šparac, "On a Sum Collector
//! Test", *Glasnik Matematički* 26 (1991); P. Hall, *Biometrika* 19 (1927) 240 and
//! J. O. Irwin, *ibid.* 225 (the distribution of a sum of uniforms); G. Farin, *Curves and
//! Surfaces for CAGD* (Bernstein form, de Casteljau's algorithm).

use super::api::{Check, CheckInfo, CheckInput, boxed};
use super::bits::{Bits, KeyStream, continuous_values};
use super::params::CheckParams;
use super::stream::api::{Accumulator, add_counts, count_from, counts_from, counts_json};
use crate::generator::{BATCH, Generator};
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::{Bands, chi2};
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "sum-collector",
    description: "sum collector (TestU01's svaria_SumCollector): N = how many uniforms it takes \
                  for their sum to pass g, against its exact Irwin–Hall law; chi-square over n \
                  samples, tails pooled",
    params: "n=N (samples; default 2^21, at least 1000), g=G, d=D (the threshold G/D, in \
             (0, 16]; default 10, 1), r=R (leading bits dropped; default 0)",
    build: |p| boxed(SumCheck::from_params(p)),
    scene: super::api::IN_LONG_PROFILES,
}];

/// The least number of samples.
pub const MIN_SAMPLES: u64 = 1000;

/// The cap cell's probability bound: K is the least with P(N ≥ K) < 2^−60.
const CAP_TAIL: f64 = 8.673_617_379_884_035e-19;

/// The sum-collector test (see the module docs).
#[derive(Debug, Clone)]
pub struct SumCheck {
    /// Samples counted.
    pub n: u64,
    /// The threshold's numerator.
    pub g: u64,
    /// The threshold's denominator.
    pub d: u64,
    /// Leading bits dropped.
    pub r: u64,
}

/// The density of U_1 + … + U_m on each unit interval [j, j + 1), j < m, in Bernstein form of
/// degree m − 1.
#[derive(Debug, Clone)]
struct Density {
    coeffs: Vec<Vec<f64>>,
}

impl Density {
    /// U_1: 1 on [0, 1).
    fn one() -> Density {
        Density {
            coeffs: vec![vec![1.0]],
        }
    }

    /// The density of one more uniform: f'(j + t) = ∫_t^1 f(j − 1 + s) ds + ∫_0^t f(j + s) ds;
    /// in Bernstein form, ∫_0^t B_(i,d) = Σ_(k > i) B_(k,d+1)(t)/(d + 1) and ∫_t^1 B_(i,d) =
    /// Σ_(k ≤ i) B_(k,d+1)(t)/(d + 1): prefix and suffix sums.
    fn add_uniform(&self) -> Density {
        let m = self.coeffs.len();
        let d1 = m as f64; // d + 1, d = m − 1 the degree now
        let mut next = Vec::with_capacity(m + 1);
        for j in 0..=m {
            let mut c = vec![0.0f64; m + 1];
            if j < m {
                let mut pre = 0.0;
                for (k, ck) in c.iter_mut().enumerate().skip(1) {
                    pre += self.coeffs[j][k - 1];
                    *ck += pre;
                }
            }
            if j > 0 {
                let mut suf = 0.0;
                for k in (0..m).rev() {
                    suf += self.coeffs[j - 1][k];
                    c[k] += suf;
                }
            }
            for ck in &mut c {
                *ck /= d1;
            }
            next.push(c);
        }
        Density { coeffs: next }
    }

    /// P(U_1 + … + U_m ≤ x), x ≥ 0: whole intervals below ⌊x⌋ (∫ B_(i,d) = 1/(d + 1)) and
    /// ∫_0^τ on the last one as the Bernstein polynomial of degree d + 1 with prefix-sum
    /// coefficients, evaluated by de Casteljau (convex combinations).
    fn cdf(&self, x: f64) -> f64 {
        let m = self.coeffs.len();
        if x >= m as f64 {
            return 1.0;
        }
        let whole = x.floor() as usize;
        let d1 = m as f64;
        let mut p: f64 = self.coeffs[..whole]
            .iter()
            .map(|c| c.iter().sum::<f64>() / d1)
            .sum();
        let tau = x - whole as f64;
        if tau > 0.0 {
            let c = &self.coeffs[whole];
            let mut b = Vec::with_capacity(m + 1);
            let mut pre = 0.0;
            b.push(0.0);
            for &ci in c {
                pre += ci;
                b.push(pre / d1);
            }
            for r in 1..b.len() {
                for i in 0..b.len() - r {
                    b[i] = b[i] * (1.0 - tau) + b[i + 1] * tau;
                }
            }
            p += b[0];
        }
        p.min(1.0)
    }
}

/// The exact law of N for threshold x > 0: P(N = m) for m = 1 … K − 1 and P(N ≥ K) last (K
/// the least with P(N ≥ K) < 2^−60), so `law(x)[i]` is the cell of N = i + 1. Relative error
/// ≲ 10^−13 per cell (module docs). `None` when K would exceed 4096 (x far above 16).
pub fn law(x: f64) -> Option<Vec<f64>> {
    // f holds the density of S_m; p[m] = F_m(x), q[m] = 1 − F_m(x) = F_m(m − x).
    let mut f = Density::one();
    let (mut p, mut q) = (vec![1.0f64], vec![0.0f64]);
    loop {
        let m = f.coeffs.len();
        p.push(f.cdf(x));
        q.push(if x < m as f64 {
            f.cdf(m as f64 - x)
        } else {
            0.0
        });
        if p[m] < CAP_TAIL {
            break;
        }
        if m >= 4096 {
            return None;
        }
        f = f.add_uniform();
    }
    let k = p.len(); // p[k − 1] = P(S_(k−1) ≤ x) = P(N ≥ K) with K = k
    let mut cells: Vec<f64> = (1..k)
        .map(|m| {
            let c = if p[m - 1] <= 0.5 {
                p[m - 1] - p[m]
            } else {
                q[m] - q[m - 1]
            };
            c.max(0.0)
        })
        .collect();
    // After N = 1 … K − 1, the cap N ≥ K: P(S_(K−1) ≤ x).
    cells.push(p[k - 1]);
    Some(cells)
}

/// A sample in progress and how uniforms are made (module docs): values of `b` bits, `parts`
/// of them to a uniform of V = parts·b bits, compared with g in units of 2^−(V+1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Collector {
    b: u32,
    parts: u32,
    /// ⌊G·2^(V+1)/D⌋: the sum passes g when it exceeds this.
    threshold: u128,
    /// K − 1: uniforms after which a sample stops in the cap cell.
    cap: u32,
    sum: u128,
    uniforms: u32,
    acc: u64,
    got: u32,
}

impl Collector {
    /// For values of `b` bits (1 ≤ b ≤ 64), uniforms of at least `min_bits` bits (≤ 32),
    /// threshold g/d, `cells` = K cells.
    pub fn new(b: u32, min_bits: u32, g: u64, d: u64, cells: usize) -> Collector {
        let parts = if b < min_bits {
            min_bits.div_ceil(b)
        } else {
            1
        };
        let v = parts * b;
        Collector {
            b,
            parts,
            threshold: ((g as u128) << (v + 1)) / d as u128,
            cap: cells as u32 - 1,
            sum: 0,
            uniforms: 0,
            acc: 0,
            got: 0,
        }
    }

    /// Bits of a uniform.
    pub fn uniform_bits(&self) -> u32 {
        self.parts * self.b
    }

    /// Words (values) per uniform.
    pub fn parts(&self) -> u32 {
        self.parts
    }

    /// Take one value; a finished sample is counted into `counts` (cell N − 1; the cap
    /// last). Returns whether a sample ended.
    #[inline]
    pub fn push(&mut self, value: u64, counts: &mut [u64]) -> bool {
        self.acc = if self.parts == 1 {
            value
        } else {
            (self.acc << self.b) | value
        };
        self.got += 1;
        if self.got < self.parts {
            return false;
        }
        self.sum += 2 * self.acc as u128 + 1;
        self.uniforms += 1;
        (self.acc, self.got) = (0, 0);
        if self.sum > self.threshold || self.uniforms == self.cap {
            let cell = if self.sum > self.threshold {
                self.uniforms as usize - 1
            } else {
                self.cap as usize
            };
            counts[cell] += 1;
            (self.sum, self.uniforms) = (0, 0);
            return true;
        }
        false
    }

    fn to_json(self) -> serde_json::Value {
        serde_json::json!({
            "sum": self.sum.to_string(),
            "uniforms": self.uniforms,
            "acc": self.acc.to_string(),
            "got": self.got,
        })
    }

    fn restore(&mut self, v: &serde_json::Value) -> Result<()> {
        let bad = || Error::invalid("checkpoint state", "`sample` is not a sample in progress");
        let s = v.get("sample").ok_or_else(bad)?;
        let sum: u128 = s
            .get("sum")
            .and_then(|x| x.as_str())
            .and_then(|x| x.parse().ok())
            .ok_or_else(bad)?;
        let uniforms = count_from(s, "uniforms")?;
        let acc = count_from(s, "acc")?;
        let got = count_from(s, "got")?;
        if sum > self.threshold
            || uniforms >= self.cap as u64
            || got >= self.parts as u64
            || (self.b < 64 && acc >> (self.b as u64 * got) != 0)
        {
            return Err(bad());
        }
        (self.sum, self.uniforms, self.acc, self.got) = (sum, uniforms as u32, acc, got as u32);
        Ok(())
    }

    fn reset(&mut self) {
        (self.sum, self.uniforms, self.acc, self.got) = (0, 0, 0, 0);
    }
}

/// The bits a uniform needs for n samples: ⌈log2⌉ of [`continuous_values`] (module docs).
pub fn min_bits(n: u64) -> u32 {
    64 - (continuous_values(n) - 1).leading_zeros()
}

/// The outcome of the counts of `samples` samples against `probs`.
fn judge_counts(
    counts: &[u64],
    probs: &[f64],
    samples: u64,
    words: u64,
    bands: &Bands,
) -> Result<Outcome> {
    let expected: Vec<f64> = probs
        .iter()
        .map(|&q| q.max(f64::MIN_POSITIVE) * samples as f64)
        .collect();
    let (obs, exp) = chi2::pool_cells(counts, &expected, super::chi_square::MIN_EXPECTED)?;
    if obs.len() < 2 {
        return Ok(Outcome::skipped(format!(
            "not applicable: {samples} samples leave one cell after pooling (raise n)"
        )));
    }
    let x = chi2::statistic(&obs, &exp)?;
    let df = (obs.len() - 1) as f64;
    let pv = super::chi_square::pearson_pvalue(df, x, samples, obs.len() as u64)?;
    let mean = counts
        .iter()
        .enumerate()
        .map(|(i, &c)| (i + 1) as f64 * c as f64)
        .sum::<f64>()
        / samples as f64;
    let expected_mean: f64 = probs
        .iter()
        .enumerate()
        .map(|(i, &q)| (i + 1) as f64 * q)
        .sum();
    let mut o = Outcome::new(Verdict::Info)
        .figure("samples", samples)
        .figure("mean_n", mean)
        .figure("expected_mean_n", expected_mean)
        .figure("chi2", x)
        .figure("df", df)
        .figure("cells", obs.len());
    o.statistic = Some(Statistic {
        name: "chi2".into(),
        value: x,
    });
    o = o.with_p(pv, bands);
    o.samples = words;
    Ok(o)
}

impl SumCheck {
    /// From `n=…,g=…,d=…,r=…`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let n = p.u64_or("n", 1 << 21)?;
        let g = p.u64_or("g", 10)?;
        let d = p.u64_or("d", 1)?;
        let r = super::chi_square::r_param(p, "sum-collector")?;
        p.finish()?;
        if !(MIN_SAMPLES..=1 << 40).contains(&n) {
            return Err(Error::invalid(
                "sum-collector: n",
                format!("must be in {MIN_SAMPLES}..=2^40 samples, got {n}"),
            ));
        }
        if !(1..=1 << 16).contains(&d) {
            return Err(Error::invalid(
                "sum-collector: d",
                format!("must be in 1..=2^16, got {d}"),
            ));
        }
        if g == 0 || g > 16 * d {
            return Err(Error::invalid(
                "sum-collector: g",
                format!("the threshold g/d must be in (0, 16], got {g}/{d}"),
            ));
        }
        Ok(SumCheck { n, g, d, r })
    }

    fn threshold(&self) -> f64 {
        self.g as f64 / self.d as f64
    }

    /// The selection and the value bits b per key, or the skipped outcome.
    fn keys_of(&self, g: &dyn Generator) -> std::result::Result<(Bits, u32), Box<Outcome>> {
        let skip = |why: String| Box::new(Outcome::skipped(format!("not applicable: {why}")));
        let keys = Bits::fraction(g, self.r, 2).map_err(skip)?;
        if keys.integer_bits() {
            Ok((keys, keys.key_bits - keys.r))
        } else {
            let keys = Bits::fraction(g, self.r, continuous_values(self.n)).map_err(|e| {
                skip(format!(
                    "{e} (the bits of u = x/m must give 64·√n values for the continuous law)"
                ))
            })?;
            Ok((keys, keys.key_bits))
        }
    }
}

impl Check for SumCheck {
    fn id(&self) -> &'static str {
        "sum-collector"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), self.n.into());
        m.insert("g".into(), self.g.into());
        m.insert("d".into(), self.d.into());
        m.insert("r".into(), self.r.into());
        m
    }

    /// About (2g + 1)·n words (E N = 2g + ⅔); words of fewer than 32 bits several times
    /// that.
    fn words_needed(&self) -> u64 {
        let per = (2.0 * self.threshold() + 1.0).ceil() as u64;
        self.n.saturating_mul(per)
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let (keys, b) = match self.keys_of(&*input.generator) {
            Ok(x) => x,
            Err(skipped) => return Ok(*skipped),
        };
        let probs = law(self.threshold()).expect("g/d ≤ 16");
        let mut c = Collector::new(b, min_bits(self.n), self.g, self.d, probs.len());
        let mut counts = vec![0u64; probs.len()];
        let shift = if keys.integer_bits() { keys.r } else { 0 };
        let mut s = KeyStream::new(input.generator, keys);
        let mut done = 0u64;
        while done < self.n {
            let want = BATCH as u64;
            let batch = s.next(want)?;
            let got = batch.len() as u64;
            for &key in batch {
                if done == self.n {
                    break;
                }
                done += u64::from(c.push(key >> shift, &mut counts));
            }
            if got < want && done < self.n {
                return Ok(Outcome::not_run(
                    format!(
                        "the stream ended after {} words with {done} of {} samples",
                        s.drawn(),
                        self.n
                    ),
                    s.drawn(),
                ));
            }
        }
        Ok(
            judge_counts(&counts, &probs, self.n, s.drawn(), &input.bands)?
                .figure("g", self.threshold())
                .figure("uniform_bits", c.uniform_bits())
                .figure("words_per_uniform", c.parts())
                .figure("counts", &counts)
                .figure("bits", keys.describe(2)),
        )
    }
}

/// The streaming sum collector's threshold: BigCrush's g = 10.
pub const STREAM_G: u64 = 10;

/// The streaming sum collector (module docs): every word's bits (⌈32/b⌉ words to a uniform
/// for b < 32, valid to n = 2^52 samples), g = [`STREAM_G`]; *not run* until [`MIN_SAMPLES`] samples.
pub struct SumAccumulator {
    bits: u32,
    probs: Vec<f64>,
    collector: Collector,
    counts: Vec<u64>,
    words: u64,
}

/// The streaming sum collector for words of `bits` bits (8, 16, 32 or 64).
pub fn accumulator(bits: u32) -> Box<dyn Accumulator> {
    let probs = law(STREAM_G as f64).expect("g = 10");
    Box::new(SumAccumulator {
        bits,
        collector: Collector::new(bits, 32, STREAM_G, 1, probs.len()),
        counts: vec![0; probs.len()],
        probs,
        words: 0,
    })
}

impl Accumulator for SumAccumulator {
    fn id(&self) -> &'static str {
        "sum-collector"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        BTreeMap::from([("g".to_string(), STREAM_G.into())])
    }

    fn feed(&mut self, words: &[u64]) {
        self.words += words.len() as u64;
        let mask = u64::MAX >> (64 - self.bits);
        for &x in words {
            self.collector.push(x & mask, &mut self.counts);
        }
    }

    fn words(&self) -> u64 {
        self.words
    }

    fn evaluate(&self, bands: &Bands) -> Outcome {
        let samples: u64 = self.counts.iter().sum();
        if samples < MIN_SAMPLES {
            return Outcome::not_run(
                format!(
                    "needs {MIN_SAMPLES} samples (about {} words)",
                    MIN_SAMPLES * 21
                ),
                self.words,
            );
        }
        match judge_counts(&self.counts, &self.probs, samples, self.words, bands) {
            Ok(o) => o.figure("bits", self.bits),
            Err(e) => Outcome::not_run(format!("cannot judge: {e}"), self.words),
        }
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "counts": counts_json(&self.counts),
            "sample": self.collector.to_json(),
            "words": self.words.to_string(),
        })
    }

    fn restore(&mut self, s: &serde_json::Value) -> Result<()> {
        let counts = counts_from(s, "counts", self.counts.len())?;
        let mut c = self.collector;
        c.restore(s)?;
        self.words = count_from(s, "words")?;
        self.counts = counts;
        self.collector = c;
        Ok(())
    }

    fn absorb(&mut self, s: &serde_json::Value) -> Result<()> {
        let add = counts_from(s, "counts", self.counts.len())?;
        add_counts(&mut self.counts, &add)?;
        add_counts(
            std::slice::from_mut(&mut self.words),
            &[count_from(s, "words")?],
        )?;
        // The sample in progress here (if any) is dropped, as at the end of a stream.
        self.collector.reset();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_law_is_a_law_with_known_cells() {
        for x in [0.25, 1.0, 2.5, 10.0, 16.0] {
            let q = law(x).unwrap();
            assert!((q.iter().sum::<f64>() - 1.0).abs() < 1e-13, "{x}");
            assert!(*q.last().unwrap() < CAP_TAIL, "{x}");
        }
        // g = 1: P(N > m) = 1/m!, so P(N = m) = (m − 1)/m!.
        let q = law(1.0).unwrap();
        assert_eq!(q[0], 0.0);
        let mut f = 1.0;
        for (i, &c) in q.iter().enumerate().take(q.len() - 2).skip(1) {
            let m = (i + 1) as f64;
            f *= m;
            assert!((c / ((m - 1.0) / f) - 1.0).abs() < 1e-13, "m={m}");
        }
        // g = 10: N ≥ 11, P(N = 11) = P(S_11 > 10) = 1/11!.
        let q = law(10.0).unwrap();
        assert!(q[..10].iter().all(|&c| c == 0.0));
        assert!((q[10] * 39_916_800.0 - 1.0).abs() < 1e-12, "{}", q[10]);
    }

    #[test]
    fn a_collector_counts_samples_in_integers() {
        // 2-bit values (midpoints 1/8, 3/8, 5/8, 7/8) to uniforms of 32 bits: 16 values each.
        let c = Collector::new(2, 32, 1, 1, 5);
        assert_eq!((c.parts(), c.uniform_bits()), (16, 32));
        let c = Collector::new(7, 17, 1, 1, 5);
        assert_eq!((c.parts(), c.uniform_bits()), (3, 21));
        // 1-bit keys of a 64-bit word: thresholds in units of 2^−65.
        let mut c = Collector::new(64, 32, 1, 1, 5);
        let mut counts = vec![0u64; 5];
        // u = ½ + 2^−65, then ½ + 2^−65: passes 1 at the second (sum = 1 + 2^−64).
        assert!(!c.push(1 << 63, &mut counts));
        assert!(c.push(1 << 63, &mut counts));
        assert_eq!(counts, [0, 1, 0, 0, 0]);
        // Zeros never pass: the sample stops in the cap cell after K − 1 = 4 uniforms.
        for _ in 0..3 {
            assert!(!c.push(0, &mut counts));
        }
        assert!(c.push(0, &mut counts));
        assert_eq!(counts, [0, 1, 0, 0, 1]);
    }
}
