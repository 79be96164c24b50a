//! Streaming checks for progressive runs: [`Accumulator`]s that are fed a source's words a
//! block at a time, keep counts whose size does not grow with the length read, and give a
//! p-value on *everything read so far* whenever asked — at each checkpoint of a progressive
//! run (`run SPEC --until SIZE`, [`crate::run::progressive`]).
//!
//! Why a second kind of check: a [`Check`](super::Check) draws its own fixed number of words
//! from a fresh generator, so a run has one size. PractRand's way of testing — one stream, read
//! at doubling lengths until the first failure — needs statistics that can be updated, and
//! that is what these are. Every accumulator's state is plain counts (integers), so two runs
//! over the same words hold bitwise equal states, and its [`Accumulator::state`] is what a
//! checkpoint records.
//!
//! The battery ([`battery`]) is chosen to be cheap per word (a few operations, so a 64-bit
//! built-in streams at the order of a GB/s on two cores) and to see what the fixed-size profiles
//! see in 64-bit words' low bits: the GF(2) rank of the lowest bit and the lowest byte of every
//! word packed into matrices (PractRand's `BRank` on its `Low1`/`Low8` folds), Hamming-weight
//! dependencies of consecutive words (as PractRand's `DC6`), the frequency of the top 16 bits
//! and of the low byte, and bit counts of blocks at five scales (as `BCFN`).
//!
//! Every accumulator states its null law and validity regime in its module, evaluates to
//! *not run* until it has enough data for that law, and is calibrated in
//! `tests/progressive.rs` (p-values of good generators over many seeds).

pub mod api;
pub mod bitcount;
pub mod drive;
pub mod frequency;
pub mod rank;
pub mod registry;
pub mod weight;

pub use api::{Accumulator, label};

/// The progressive battery for words of `bits` bits (8, 16, 32 or 64): the default ids of
/// [`registry::ACCUMULATORS`], in its order.
pub fn battery(bits: u32) -> Vec<Box<dyn Accumulator>> {
    registry::build(&registry::default_ids(), bits)
}

/// Words for the `wide_*` unit tests of the dispatched loops: SplitMix64 output, then a few of
/// every weight's extremes (all zeros, all ones, single bits, alternating bits), so a loop
/// that miscounts at a boundary differs from its baseline.
#[cfg(test)]
pub(crate) fn test_words(n: usize) -> Vec<u64> {
    let mut x = 0x9e37_79b9_7f4a_7c15u64;
    let mut v: Vec<u64> = (0..n)
        .map(|_| {
            x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        })
        .collect();
    v.extend([
        0,
        u64::MAX,
        1,
        1 << 63,
        0x5555_5555_5555_5555,
        0,
        0,
        u64::MAX,
        7,
    ]);
    v
}
