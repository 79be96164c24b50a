//! MWC64X (D. B. Thomas, "The MWC64X random number generator", 2011, after Marsaglia's
//! multiply-with-carry): a 32-bit multiply-with-carry step (x, c) ← (A·x + c mod 2^32,
//! ⌊(A·x + c)/2^32⌋) with A = 4294883355, whose output is x ⊕ c of the state before the
//! step. 32-bit words from a 64-bit state.
//!
//! Period: p = A·2^32 − 1 and (p − 1)/2 are prime (checked in
//! `fixtures/scripts/known_answers.py`), and 2^32 is a square modulo p, so the order of 2^32
//! modulo p — the period of the MWC sequence — is (p − 1)/2 = A·2^31 − 1 ≈ 2^63 (Marsaglia's
//! theory of MWC: the generator is an LCG of modulus p and multiplier 2^−32 in disguise).
//!
//! Seeding (Thomas publishes none): x is the low half and c the high half, reduced modulo A,
//! of SplitMix64's first output from the seed; the next output is taken while (x, c) is one of
//! the two fixed points (0, 0) and (2^32 − 1, A − 1). Known answers from an independent
//! transcription are in `tests/generators.rs`.

use super::core::{Generator, infinite_batches};
use super::lfib::splitmix64;
use super::uniform::UniformMap;

/// MWC64X's multiplier.
pub const MWC64X_A: u64 = 4_294_883_355;

/// MWC64X (see the module docs).
#[derive(Debug, Clone)]
pub struct Mwc64x {
    x: u32,
    c: u32,
}

impl Mwc64x {
    /// Seeded as the module docs say.
    pub fn new(seed: u64) -> Self {
        let mut st = seed;
        loop {
            let w = splitmix64(&mut st);
            let (x, c) = (w as u32, ((w >> 32) % MWC64X_A) as u32);
            let fixed = (x == 0 && c == 0) || (x == u32::MAX && c as u64 == MWC64X_A - 1);
            if !fixed {
                return Mwc64x { x, c };
            }
        }
    }

    #[inline(always)]
    fn step(&mut self) -> u64 {
        let out = self.x ^ self.c;
        let t = MWC64X_A * self.x as u64 + self.c as u64;
        self.x = t as u32;
        self.c = (t >> 32) as u32;
        out as u64
    }
}

impl Generator for Mwc64x {
    fn name(&self) -> String {
        "mwc64x".into()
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
    fn small_state(&self) -> Option<u128> {
        Some(((self.c as u128) << 32) | self.x as u128)
    }
    infinite_batches!();
}
