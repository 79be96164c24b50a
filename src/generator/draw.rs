//! Drawing words for a test: batched streams of words or uniforms ([`stream_words`],
//! [`stream_uniforms`]), how a draw ended ([`Drawn`]), and the per-test seed
//! ([`derive_seed`]).
//!
//! Streams: every check of a seedable generator gets a *fresh* generator seeded from
//! (run seed, check id) by [`derive_seed`], so a result does not depend on which other checks
//! ran or in what order ([`StreamNeed::Fresh`]). A finite stream (file, stdin, command) cannot
//! be reseeded or rewound: its tests read consecutive, disjoint stretches of it, and a test
//! that finds too few words left says so ([`Drawn::Short`], then
//! [`Verdict::NotRun`](crate::outcome::Verdict::NotRun)), never passing. Memory is O(1) in the
//! number of words: they come in batches of at most [`BATCH`].

use super::{BATCH, Generator};
use crate::Result;
use crate::outcome::Outcome;

/// Where a check's words come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StreamNeed {
    /// A fresh generator seeded from (run seed, check id).
    Fresh,
    /// The generator at exactly the run's seed (the period from *the given* seed).
    RunSeed,
}

/// How a draw from a generator ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drawn {
    /// All the words asked for were delivered.
    Complete,
    /// A finite stream ended first.
    Short {
        /// Words asked for.
        needed: u64,
        /// Words delivered.
        had: u64,
    },
}

impl Drawn {
    /// The outcome of a check whose stream ran out: *not run*, with the numbers.
    pub fn not_run_outcome(&self) -> Option<Outcome> {
        match *self {
            Drawn::Complete => None,
            Drawn::Short { needed, had } => Some(Outcome::not_run(
                format!("needed {needed} words, the stream had {had} left"),
                had,
            )),
        }
    }
}

/// Feed `n` items to `f` in batches of at most [`BATCH`] (O(1) memory),
/// filling each batch with `fill`.
fn stream_with<T: Copy + Default>(
    g: &mut dyn Generator,
    n: u64,
    fill: fn(&mut dyn Generator, &mut [T]) -> usize,
    mut f: impl FnMut(&[T]),
) -> Result<Drawn> {
    let mut buf = vec![T::default(); BATCH.min(n.max(1) as usize)];
    let mut done = 0u64;
    while done < n {
        let want = (n - done).min(buf.len() as u64) as usize;
        let got = fill(g, &mut buf[..want]);
        f(&buf[..got]);
        done += got as u64;
        if got < want {
            if let Some(e) = g.take_error() {
                return Err(e);
            }
            return Ok(Drawn::Short {
                needed: n,
                had: done,
            });
        }
    }
    Ok(Drawn::Complete)
}

/// Feed `n` words to `f` in batches of at most [`BATCH`] (O(1) memory).
/// A stream error is returned as `Err`; a stream that ends early as [`Drawn::Short`].
pub fn stream_words(g: &mut dyn Generator, n: u64, f: impl FnMut(&[u64])) -> Result<Drawn> {
    stream_with(g, n, |g, b| g.fill_words(b), f)
}

/// Feed `n` uniforms in [0, 1) to `f` in batches, as [`stream_words`].
pub fn stream_uniforms(g: &mut dyn Generator, n: u64, f: impl FnMut(&[f64])) -> Result<Drawn> {
    stream_with(g, n, |g, b| g.fill_uniforms(b), f)
}

/// The seed of check `id` in a run with seed `run_seed`: SplitMix64's finaliser applied to
/// the run seed combined with a 64-bit FNV-1a hash of the id. Distinct ids give unrelated
/// seeds; the same (run seed, id) always gives the same seed.
pub fn derive_seed(run_seed: u64, id: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in id.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    let mut z = run_seed ^ h.rotate_left(29);
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}
