//! Modern controls from well-kept crates, through the `rand_core` adapter: PCG32
//! (O'Neill 2014; `rand_pcg`), xoshiro256++ and SplitMix64 (Blackman & Vigna 2018;
//! `rand_xoshiro`). Good generators that a correct battery must pass.

use super::adapt::{RandCore, seeded};
use super::core::Generator;

/// The stream (increment selector) PCG32 uses when none is given: the PCG reference
/// library's default increment 1442695040888963407 is 2·stream + 1 for this stream.
pub const PCG32_DEFAULT_STREAM: u64 = 0x0a02_bdbf_7bb3_c0a7;

/// PCG32 (XSH-RR 64/32) at `pcg32_srandom(state, stream)`.
pub fn pcg32(state: u64, stream: u64) -> RandCore<rand_pcg::Pcg32> {
    RandCore::u32("pcg32", rand_pcg::Pcg32::new(state, stream))
}

/// xoshiro256++ with its state filled from `seed` by SplitMix64, as its authors recommend.
pub fn xoshiro256pp(seed: u64) -> RandCore<rand_xoshiro::Xoshiro256PlusPlus> {
    RandCore::u64("xoshiro256++", seeded(seed))
}

/// SplitMix64 with state `seed`.
pub fn splitmix64(seed: u64) -> RandCore<rand_xoshiro::SplitMix64> {
    RandCore::u64("splitmix64", seeded(seed))
}

/// Boxed constructors for the registry.
pub(crate) fn boxed(g: impl Generator + 'static) -> Box<dyn Generator> {
    Box::new(g)
}
