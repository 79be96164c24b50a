//! A 128-bit LCG truncated to its high 64 bits: x ← a·x + c mod 2^128, output ⌊x/2^64⌋ of the
//! new state, with the multiplier a = 0x2360ed051fc65da44385df649fccf645 and increment
//! c = 0x5851f42d4c957f2d14057b7ef767814f of the PCG reference library (`pcg_variants.h`:
//! `PCG_DEFAULT_MULTIPLIER_128`, `PCG_DEFAULT_INCREMENT_128`; O'Neill 2014) — the LCG under
//! PCG64, without its permutation.
//!
//! Why it is here: it passes BigCrush, and PractRand and SmokeRand expose it (the high bits
//! of a power-of-two LCG still carry its lattice, Steele & Vigna, "Computationally easy,
//! spectrally good multipliers for congruential pseudorandom number generators", Softw.
//! Pract. Exper. 52(2), 2022): power to calibrate against. Period 2^128 by Hull–Dobell (c odd,
//! a ≡ 1 mod 4).
//!
//! Seeding: the state's high and low halves are SplitMix64's first two outputs from the seed.
//! Known answers from an independent transcription are in `tests/generators.rs`.

use super::core::{Generator, infinite_batches};
use super::lfib::splitmix64;
use super::uniform::UniformMap;

/// The multiplier (PCG's `PCG_DEFAULT_MULTIPLIER_128`).
pub const LCG128_A: u128 = 0x2360_ed05_1fc6_5da4_4385_df64_9fcc_f645;
/// The increment (PCG's `PCG_DEFAULT_INCREMENT_128`).
pub const LCG128_C: u128 = 0x5851_f42d_4c95_7f2d_1405_7b7e_f767_814f;

/// The truncated 128-bit LCG (see the module docs).
#[derive(Debug, Clone)]
pub struct Lcg128High {
    x: u128,
}

impl Lcg128High {
    /// Seeded as the module docs say.
    pub fn new(seed: u64) -> Self {
        let mut st = seed;
        let hi = splitmix64(&mut st);
        let lo = splitmix64(&mut st);
        Lcg128High {
            x: ((hi as u128) << 64) | lo as u128,
        }
    }

    #[inline(always)]
    fn step(&mut self) -> u64 {
        self.x = self.x.wrapping_mul(LCG128_A).wrapping_add(LCG128_C);
        (self.x >> 64) as u64
    }
}

impl Generator for Lcg128High {
    fn name(&self) -> String {
        "lcg128hi".into()
    }
    fn bits(&self) -> u32 {
        64
    }
    fn range(&self) -> (u64, u64) {
        (0, u64::MAX)
    }
    fn uniform_map(&self) -> UniformMap {
        UniformMap::TopBits { bits: 64 }
    }
    fn small_state(&self) -> Option<u128> {
        Some(self.x)
    }
    infinite_batches!();
}
