//! How a generator is seeded: [`Seed`], an exact seed that is validated or a derived value
//! that is mapped into the generator's valid seeds.

use crate::{Error, Result};

/// How a generator is seeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seed {
    /// Exactly this seed, validated (an LCG seed must be below m, and nonzero when c = 0).
    Exact(u64),
    /// A derived 64-bit value (e.g. from the run seed and a check id), mapped into the
    /// generator's valid seeds (see [`LcgParams::reduce_seed`](super::LcgParams::reduce_seed)).
    Derived(u64),
}

impl Seed {
    /// The seed for a generator that takes `bits`-bit seeds (`what` names it in errors): an
    /// exact seed must fit, a derived one keeps its low `bits` bits.
    pub fn within(self, bits: u32, what: &str) -> Result<u64> {
        match self {
            Seed::Exact(v) if bits < 64 && v >> bits != 0 => Err(Error::invalid(
                format!("{what}: seed"),
                format!("must fit in {bits} bits, got {v}"),
            )),
            Seed::Exact(v) => Ok(v),
            Seed::Derived(h) if bits < 64 => Ok(h & ((1 << bits) - 1)),
            Seed::Derived(h) => Ok(h),
        }
    }
}

/// The exact seeds a generator accepts, as its row and LCG parameters state them: `0..bound`,
/// without 0 when `nonzero`. A multiplicative LCG (c = 0) also names its modulus in
/// `coprime_to`: a seed sharing a factor with m runs on a shorter orbit (an even RANDU seed
/// halves the period, and worse), so a drawn seed avoids it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SeedSpace {
    /// Every valid seed is below this (m for an LCG, 2^bits for a `bits`-bit seed).
    pub bound: u128,
    /// Whether 0 is refused (the fixed point of a multiplicative LCG).
    pub nonzero: bool,
    /// A modulus a drawn seed should be coprime to.
    pub coprime_to: Option<u128>,
}

impl SeedSpace {
    /// A `bits`-bit seed: any value below 2^bits.
    pub fn bits(bits: u32) -> Self {
        SeedSpace {
            bound: 1u128 << bits.min(64),
            nonzero: false,
            coprime_to: None,
        }
    }

    /// Whether `seed` is valid here and coprime to the modulus, if there is one.
    pub fn admits(&self, seed: u64) -> bool {
        (seed as u128) < self.bound
            && !(self.nonzero && seed == 0)
            && self
                .coprime_to
                .is_none_or(|m| crate::theory::gcd(seed as u128, m) == 1)
    }

    /// One seed valid in every space of `spaces` (all seeds below 2^64 when it is empty),
    /// drawn from `h`: `h` reduced below the smallest bound, then moved up to the next value
    /// every space admits. 1 is admitted by every space (every bound is ≥ 2 and 1 is coprime
    /// to everything), so the walk ends, after a few steps: the gap between values coprime to
    /// the moduli is 1 for a prime modulus and 2 for a power of two.
    pub fn common(spaces: &[SeedSpace], h: u64) -> u64 {
        let bound = spaces
            .iter()
            .map(|s| s.bound)
            .min()
            .unwrap_or(1 << 64)
            .min(1 << 64);
        let mut s = (h as u128 % bound) as u64;
        while !spaces.iter().all(|sp| sp.admits(s)) {
            s = if (s as u128) + 1 >= bound { 1 } else { s + 1 };
        }
        s
    }
}
