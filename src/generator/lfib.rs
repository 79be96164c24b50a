//! Additive lagged Fibonacci generators x_k = x_(k−r) + x_(k−s) mod 2^32 (Knuth, TAOCP vol. 2,
//! §3.2.2, with the lags of its Table 1 there; Marsaglia's `LFIB4` family): LFib(607, 273, +)
//! and the large-lag LFib(19937, 9842, +).
//!
//! Why they are here: they are fast, pass the classical tests at small sizes, and fail tests
//! that look at the three-term relation x_k − x_(k−r) − x_(k−s) = 0 (gjrand's rda16, PractRand's
//! Gap-16, the birthday-spacings test in high dimension): power to calibrate against.
//!
//! Period: with x^r + x^s + 1 primitive over GF(2) and the r starting words not all even, the
//! period is (2^r − 1)·2^31 (Brent, "On the periods of generalized Fibonacci recurrences",
//! Math. Comp. 63(207), 1994). x^607 + x^273 + 1 is in Knuth's table of primitive trinomials;
//! x^19937 + x^9842 + 1 is one of the primitive trinomials of the Mersenne exponent 19937
//! (Kumada, Leeb, Kurita & Matsumoto, "New primitive t-nomials (t = 3, 5) over GF(2) whose
//! degree is a Mersenne exponent", Math. Comp. 69(230), 2000).
//!
//! Seeding (there is no one published seeding): the r starting words x_0 … x_(r−1) are the
//! high 32 bits of the first r outputs of SplitMix64 from the seed, as xoshiro's authors seed
//! large states, with the lowest bit of x_0 set so that not every word is even. Known answers
//! from an independent transcription (`fixtures/scripts/known_answers.py`) are in
//! `tests/generators.rs`.

use super::core::{Generator, infinite_batches};
use super::uniform::UniformMap;

/// SplitMix64 (Steele, Lea & Flood 2014), the expansion of a seed into starting words.
pub(crate) fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// An additive lagged Fibonacci generator with lags r > s, 32-bit words.
#[derive(Debug, Clone)]
pub struct LaggedFibonacci {
    name: &'static str,
    /// The last r words; `buf[i]` is x_(k−r) for the next k.
    buf: Vec<u32>,
    /// Where x_(k−r) is.
    i: usize,
    /// Where x_(k−s) is.
    j: usize,
}

impl LaggedFibonacci {
    /// LFib(r, s, +) named `name`, seeded as the module docs say.
    pub fn new(name: &'static str, r: usize, s: usize, seed: u64) -> Self {
        assert!(r > s && s > 0, "lags need r > s > 0");
        let mut st = seed;
        let mut buf: Vec<u32> = (0..r).map(|_| (splitmix64(&mut st) >> 32) as u32).collect();
        buf[0] |= 1;
        LaggedFibonacci {
            name,
            buf,
            i: 0,
            j: r - s,
        }
    }

    /// LFib(607, 273, +).
    pub fn lfib607(seed: u64) -> Self {
        Self::new("lfib607", 607, 273, seed)
    }

    /// LFib(19937, 9842, +).
    pub fn lfib19937(seed: u64) -> Self {
        Self::new("lfib19937", 19937, 9842, seed)
    }

    #[inline(always)]
    fn step(&mut self) -> u64 {
        let r = self.buf.len();
        let v = self.buf[self.i].wrapping_add(self.buf[self.j]);
        self.buf[self.i] = v;
        self.i += 1;
        if self.i == r {
            self.i = 0;
        }
        self.j += 1;
        if self.j == r {
            self.j = 0;
        }
        v as u64
    }
}

impl Generator for LaggedFibonacci {
    fn name(&self) -> String {
        self.name.into()
    }
    fn bits(&self) -> u32 {
        32
    }
    fn range(&self) -> (u64, u64) {
        (0, u32::MAX as u64)
    }
    fn uniform_map(&self) -> UniformMap {
        UniformMap::TopBits { bits: 32 }
    }
    infinite_batches!();
}
