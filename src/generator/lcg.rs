//! Linear congruential generators x ← (a·x + c) mod m, for any modulus up to 2^64.
//!
//! The step is exact for every valid (m, a, c): the product a·x is formed in 128 bits. Four
//! reductions are chosen once, at construction, so the hot loop has no branch on the modulus:
//! m = 2^64 (wrapping arithmetic), m = 2^k (a mask), a Mersenne modulus m = 2^k − 1 (two
//! folds, no division: MINSTD's step costs about as much as an MT19937 output), and any
//! other modulus (a 128-bit remainder). The word output is the new state, as TestU01 does,
//! and the uniform is x/m.

pub mod params;

pub use params::{LcgParams, TWO_POW_64, pretty_modulus};

use super::core::Generator;
use super::cycle::{self, CycleSearch};
use super::uniform::UniformMap;
use crate::theory::gcd;

impl LcgParams {
    /// Build the generator with the fastest exact reduction for this modulus.
    pub fn build(&self, seed: u64, name: String) -> Box<dyn Generator> {
        let m = self.m;
        if m == TWO_POW_64 {
            Box::new(Lcg::new(*self, seed, name, Wrap64))
        } else if m.is_power_of_two() {
            Box::new(Lcg::new(*self, seed, name, Pow2((m - 1) as u64)))
        } else if (m + 1).is_power_of_two() && m < (1 << 32) {
            let k = (m + 1).trailing_zeros();
            Box::new(Lcg::new(*self, seed, name, Mersenne32 { k, m: m as u64 }))
        } else if (m + 1).is_power_of_two() && m < (1 << 63) {
            let k = (m + 1).trailing_zeros();
            Box::new(Lcg::new(*self, seed, name, Mersenne64 { k, m: m as u64 }))
        } else {
            Box::new(Lcg::new(*self, seed, name, General(m as u64)))
        }
    }
}

impl Pow2 {
    /// For m = 2^k, k < 64.
    pub fn new(k: u32) -> Self {
        assert!(k < 64, "Pow2 takes k < 64; use Wrap64 for 2^64");
        Pow2((1u64 << k) - 1)
    }
}

impl Mersenne32 {
    /// For m = 2^k − 1, 2 ≤ k ≤ 32.
    pub fn new(k: u32) -> Self {
        assert!((2..=32).contains(&k), "Mersenne32 takes 2 ≤ k ≤ 32");
        Mersenne32 {
            k,
            m: (1u64 << k) - 1,
        }
    }
}

impl Mersenne64 {
    /// For m = 2^k − 1, 33 ≤ k ≤ 63.
    pub fn new(k: u32) -> Self {
        assert!((33..=63).contains(&k), "Mersenne64 takes 33 ≤ k ≤ 63");
        Mersenne64 {
            k,
            m: (1u64 << k) - 1,
        }
    }
}

impl General {
    /// For any modulus 2 ≤ m < 2^64.
    pub fn new(m: u64) -> Self {
        assert!(m >= 2, "a modulus is at least 2");
        General(m)
    }
}

/// One exact step x ← (a·x + c) mod m, specialised to a class of moduli.
pub trait Reduce: Copy + Send + 'static {
    /// (a·x + c) mod m for x, a, c < m.
    fn step(&self, x: u64, a: u64, c: u64) -> u64;
}

/// m = 2^64: wrapping arithmetic is the reduction.
#[derive(Clone, Copy, Debug)]
pub struct Wrap64;
impl Reduce for Wrap64 {
    #[inline(always)]
    fn step(&self, x: u64, a: u64, c: u64) -> u64 {
        a.wrapping_mul(x).wrapping_add(c)
    }
}

/// m = 2^k, k < 64: wrapping arithmetic, then a mask.
#[derive(Clone, Copy, Debug)]
pub struct Pow2(u64);
impl Reduce for Pow2 {
    #[inline(always)]
    fn step(&self, x: u64, a: u64, c: u64) -> u64 {
        a.wrapping_mul(x).wrapping_add(c) & self.0
    }
}

/// m = 2^k − 1 with k ≤ 32: the product fits in 64 bits; 2^k ≡ 1 (mod m), so the high part
/// folds onto the low part. Two folds and one conditional subtraction give the exact residue.
#[derive(Clone, Copy, Debug)]
pub struct Mersenne32 {
    k: u32,
    m: u64,
}
impl Reduce for Mersenne32 {
    #[inline(always)]
    fn step(&self, x: u64, a: u64, c: u64) -> u64 {
        // a, x, c ≤ 2^32 − 2, so a·x + c < 2^64.
        let p = a * x + c;
        let r = (p & self.m) + (p >> self.k); // < 2^(k+1)
        let r = (r & self.m) + (r >> self.k); // ≤ 2^k = m + 1
        if r >= self.m { r - self.m } else { r }
    }
}

/// m = 2^k − 1 with 32 < k ≤ 63 (2^64 − 1 takes the general path): as [`Mersenne32`] with a 128-bit product.
#[derive(Clone, Copy, Debug)]
pub struct Mersenne64 {
    k: u32,
    m: u64,
}
impl Reduce for Mersenne64 {
    #[inline(always)]
    fn step(&self, x: u64, a: u64, c: u64) -> u64 {
        let p = a as u128 * x as u128 + c as u128; // < 2^(2k) + 2^k
        let m = self.m as u128;
        let r = (p & m) + (p >> self.k); // < 2^(k+1) + small
        let r = ((r & m) + (r >> self.k)) as u64; // ≤ m + 2
        let r = if r >= self.m { r - self.m } else { r };
        if r >= self.m { r - self.m } else { r }
    }
}

/// Any other modulus below 2^64: a 128-bit product and remainder.
#[derive(Clone, Copy, Debug)]
pub struct General(u64);
impl Reduce for General {
    #[inline(always)]
    fn step(&self, x: u64, a: u64, c: u64) -> u64 {
        ((a as u128 * x as u128 + c as u128) % self.0 as u128) as u64
    }
}

/// Outputs produced per block in [`Lcg`]'s batch path.
const LANES: usize = cycle::BLOCK;

/// An LCG with a reduction chosen for its modulus. Outputs the new state.
///
/// Batches are produced by jumping ahead: from the state x, the next `LANES` outputs are
/// x_k = (a_k·x + c_k) mod m with a_k = a^k and c_k = c·(a^(k−1) + … + 1), all independent of
/// each other, so the processor computes them in parallel instead of waiting out the latency
/// of one multiply-and-reduce per word. The sequence is exactly the one `step` gives.
#[derive(Clone, Debug)]
pub struct Lcg<R: Reduce> {
    params: LcgParams,
    name: String,
    x: u64,
    r: R,
    jump: [(u64, u64); LANES],
}

impl<R: Reduce> Lcg<R> {
    /// A generator at state `seed` (not validated here: see [`LcgParams::check_seed`]).
    pub fn new(params: LcgParams, seed: u64, name: String, r: R) -> Self {
        let (a, c) = (params.a, params.c);
        let mut jump = [(a, c); LANES];
        for k in 1..LANES {
            let (ak, ck) = jump[k - 1];
            jump[k] = (r.step(ak, a, 0), r.step(ck, a, c));
        }
        Lcg {
            params,
            name,
            x: seed,
            r,
            jump,
        }
    }

    /// Fill `out` with the next words, `LANES` at a time by jumping ahead.
    #[inline]
    fn fill_with(&mut self, out: &mut [u64]) {
        let mut blocks = out.chunks_exact_mut(LANES);
        for block in &mut blocks {
            let x = self.x;
            for (slot, &(ak, ck)) in block.iter_mut().zip(&self.jump) {
                *slot = self.r.step(x, ak, ck);
            }
            self.x = block[LANES - 1];
        }
        for slot in blocks.into_remainder() {
            *slot = self.step();
        }
    }

    /// Advance and return the new state.
    #[inline(always)]
    pub fn step(&mut self) -> u64 {
        self.x = self.r.step(self.x, self.params.a, self.params.c);
        self.x
    }
}

/// MINSTD, LCG[2^31 − 1, 16807, 0], as a concrete type for direct (non-trait) use.
pub fn minstd(seed: u64) -> Lcg<Mersenne32> {
    let params = LcgParams {
        m: (1 << 31) - 1,
        a: 16807,
        c: 0,
    };
    Lcg::new(
        params,
        seed,
        "minstd".into(),
        Mersenne32 {
            k: 31,
            m: (1 << 31) - 1,
        },
    )
}

impl<R: Reduce> Generator for Lcg<R> {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn bits(&self) -> u32 {
        self.params.bits()
    }
    fn range(&self) -> (u64, u64) {
        self.params.word_range()
    }
    fn uniform_map(&self) -> UniformMap {
        UniformMap::Modulus { m: self.params.m }
    }
    #[inline]
    fn next_word(&mut self) -> Option<u64> {
        Some(self.step())
    }
    fn fill_words(&mut self, out: &mut [u64]) -> usize {
        self.fill_with(out);
        out.len()
    }
    fn fill_uniforms(&mut self, out: &mut [f64]) -> usize {
        let map = self.uniform_map();
        let mut words = [0u64; 256];
        for chunk in out.chunks_mut(words.len()) {
            let w = &mut words[..chunk.len()];
            self.fill_with(w);
            for (o, &x) in chunk.iter_mut().zip(w.iter()) {
                *o = map.map(x);
            }
        }
        out.len()
    }
    fn lcg_params(&self) -> Option<LcgParams> {
        Some(self.params)
    }
    fn small_state(&self) -> Option<u128> {
        Some(self.x as u128)
    }
    /// x ↦ A·x + C with (A, C) the step (a, c) composed `words` times, by squaring: the
    /// powers of one affine map commute, so the composition order does not matter; every
    /// product is reduced mod m as a step is, so the state is exactly the drawn one.
    fn advance(&mut self, words: u64) -> bool {
        let r = self.r;
        // (a1, c1) then (a2, c2): x ↦ a2·(a1·x + c1) + c2.
        let then =
            |(a1, c1): (u64, u64), (a2, c2): (u64, u64)| (r.step(a1, a2, 0), r.step(c1, a2, c2));
        let (mut total, mut power, mut k) = ((1u64, 0u64), (self.params.a, self.params.c), words);
        while k > 0 {
            if k & 1 == 1 {
                total = then(total, power);
            }
            power = then(power, power);
            k >>= 1;
        }
        self.x = r.step(self.x, total.0, total.1);
        true
    }
    fn find_state_cycle(&self, search: &CycleSearch<'_>) -> Option<cycle::CycleResult> {
        let (a, c, r) = (self.params.a, self.params.c, self.r);
        // With gcd(a, m) = 1 the step is a bijection of Z/m, so every orbit is a pure cycle.
        let invertible = gcd(a as u128, self.params.m) == 1;
        let jump = self.jump;
        let block = move |x: u64, out: &mut [u64; cycle::BLOCK]| {
            for (o, &(ak, ck)) in out.iter_mut().zip(&jump) {
                *o = r.step(x, ak, ck);
            }
        };
        Some(cycle::brent_blocked(
            self.x,
            |x| r.step(x, a, c),
            Some(block),
            invertible,
            search,
        ))
    }
}
