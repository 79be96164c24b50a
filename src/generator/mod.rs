//! Generators under test: the [`Generator`] trait, the built-ins, and spec parsing.
//!
//! A generator emits raw *words* of a declared width and inclusive range, and maps each word
//! to a uniform in [0, 1) by a documented [`UniformMap`]. Checks that look at bits use the
//! declared width (MINSTD has 31 bits: testing its bit 31 would be a harness bug, not a
//! finding); checks that want uniforms use the map. Generators may also describe their
//! structure ([`LcgParams`]) so that exact checks (period, spectral test) can run, and expose a
//! small state so that cycle detection can walk it.
//!
//! Words come in batches through [`Generator::fill_words`]: one dynamic call per batch keeps
//! the cost of the trait object well under the cost of generating (see `benches/generators.rs`).

pub mod adapt;
pub mod cycle;
pub mod draw;
pub mod lcg;
pub mod modern;
pub mod mt;
pub mod spec;
pub mod stream;

pub use cycle::CycleSearch;
pub use lcg::{Lcg, LcgParams};
pub use spec::{GeneratorSpec, Seed};

use serde::{Deserialize, Serialize};

/// How a generator's words become uniforms in [0, 1). Never returns 1.0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum UniformMap {
    /// u = x / m, as TestU01 maps an LCG's state (`m` ≤ 2^64). For m ≤ 2^53 this is the
    /// correctly rounded quotient, at most 1 − 1/m < 1; for larger m it is ⌊x·2^53/m⌋·2^−53,
    /// the quotient truncated to 53 bits, so that it can never round up to 1.0.
    Modulus {
        /// The modulus.
        m: u128,
    },
    /// u = x · 2^−w for w ≤ 53 (exact); for wider words the top 53 bits, u = ⌊x/2^(w−53)⌋·2^−53.
    TopBits {
        /// The word width in bits.
        bits: u32,
    },
}

impl UniformMap {
    /// Map one word to [0, 1).
    #[inline]
    pub fn map(&self, x: u64) -> f64 {
        match *self {
            UniformMap::Modulus { m } => {
                if m <= 1 << 53 {
                    x as f64 / m as f64
                } else {
                    ((((x as u128) << 53) / m) as f64) * TWO_POW_M53
                }
            }
            UniformMap::TopBits { bits } => {
                if bits <= 53 {
                    x as f64 * (2f64).powi(-(bits as i32))
                } else {
                    (x >> (bits - 53)) as f64 * TWO_POW_M53
                }
            }
        }
    }

    /// A one-line description for reports.
    pub fn describe(&self) -> String {
        match *self {
            UniformMap::Modulus { m } => format!("u = x / {m}"),
            UniformMap::TopBits { bits } if bits <= 53 => format!("u = x / 2^{bits}"),
            UniformMap::TopBits { bits } => format!("u = (x >> {}) / 2^53", bits - 53),
        }
    }
}

const TWO_POW_M53: f64 = 1.0 / (1u64 << 53) as f64;

/// Words per batch in the default `fill_*` helpers and in checks that stream.
pub const BATCH: usize = 4096;

/// A random number generator under test.
///
/// Implementors hold all their state; checks are transforms over the words. Only
/// [`next_word`](Self::next_word) and the descriptive methods are required; override
/// [`fill_words`](Self::fill_words) when a batch can be produced faster than word by word.
pub trait Generator: Send {
    /// The generator's canonical spec (e.g. `minstd`, `lcg:m=…,a=…,c=…`, `file:x.bin,u32le`).
    fn name(&self) -> String;

    /// Output width in bits: every word is < 2^bits, and bits above it are not output.
    fn bits(&self) -> u32;

    /// The inclusive range of the words, (min, max).
    fn range(&self) -> (u64, u64);

    /// How words become uniforms.
    fn uniform_map(&self) -> UniformMap;

    /// The next word, or `None` when a finite stream has ended (or failed: see
    /// [`take_error`](Self::take_error)). Built-in generators never end.
    fn next_word(&mut self) -> Option<u64>;

    /// Fill `out` with words; returns how many were written (fewer only at the end of a
    /// finite stream).
    fn fill_words(&mut self, out: &mut [u64]) -> usize {
        for (i, slot) in out.iter_mut().enumerate() {
            match self.next_word() {
                Some(w) => *slot = w,
                None => return i,
            }
        }
        out.len()
    }

    /// Fill `out` with uniforms in [0, 1); returns how many were written.
    fn fill_uniforms(&mut self, out: &mut [f64]) -> usize {
        let map = self.uniform_map();
        let mut words = [0u64; 256];
        let mut done = 0;
        while done < out.len() {
            let want = (out.len() - done).min(words.len());
            let got = self.fill_words(&mut words[..want]);
            for (o, &w) in out[done..done + got].iter_mut().zip(&words[..got]) {
                *o = map.map(w);
            }
            done += got;
            if got < want {
                break;
            }
        }
        done
    }

    /// The structure of a linear congruential generator, for exact checks.
    fn lcg_params(&self) -> Option<LcgParams> {
        None
    }

    /// The whole state when it fits in 128 bits (LCGs, SplitMix64), for reports.
    fn small_state(&self) -> Option<u128> {
        None
    }

    /// Walk the generator's state from where it is now looking for a cycle (Brent's method),
    /// without consuming this generator; `None` when the state is not small enough to
    /// compare (MT19937, streams). See [`cycle`].
    fn find_state_cycle(&self, _search: &CycleSearch<'_>) -> Option<cycle::CycleResult> {
        None
    }

    /// Words consumed so far, for finite streams (built-ins may return `None`).
    fn words_read(&self) -> Option<u64> {
        None
    }

    /// Whether the stream is finite (a file, stdin or a command): a finite stream is never
    /// rewound, and checks that run out of it report what they needed.
    fn is_finite(&self) -> bool {
        false
    }

    /// The error that ended a finite stream early, if any (taken once).
    fn take_error(&mut self) -> Option<crate::Error> {
        None
    }
}

impl<G: Generator + ?Sized> Generator for Box<G> {
    fn name(&self) -> String {
        (**self).name()
    }
    fn bits(&self) -> u32 {
        (**self).bits()
    }
    fn range(&self) -> (u64, u64) {
        (**self).range()
    }
    fn uniform_map(&self) -> UniformMap {
        (**self).uniform_map()
    }
    #[inline]
    fn next_word(&mut self) -> Option<u64> {
        (**self).next_word()
    }
    fn fill_words(&mut self, out: &mut [u64]) -> usize {
        (**self).fill_words(out)
    }
    fn fill_uniforms(&mut self, out: &mut [f64]) -> usize {
        (**self).fill_uniforms(out)
    }
    fn lcg_params(&self) -> Option<LcgParams> {
        (**self).lcg_params()
    }
    fn small_state(&self) -> Option<u128> {
        (**self).small_state()
    }
    fn find_state_cycle(&self, search: &CycleSearch<'_>) -> Option<cycle::CycleResult> {
        (**self).find_state_cycle(search)
    }
    fn words_read(&self) -> Option<u64> {
        (**self).words_read()
    }
    fn is_finite(&self) -> bool {
        (**self).is_finite()
    }
    fn take_error(&mut self) -> Option<crate::Error> {
        (**self).take_error()
    }
}

/// Implements the batch methods of [`Generator`] for an infinite generator with an inherent
/// `#[inline] fn step(&mut self) -> u64`, so the per-word work is inlined in the loop.
macro_rules! infinite_batches {
    () => {
        #[inline]
        fn next_word(&mut self) -> Option<u64> {
            Some(self.step())
        }

        fn fill_words(&mut self, out: &mut [u64]) -> usize {
            for slot in out.iter_mut() {
                *slot = self.step();
            }
            out.len()
        }

        fn fill_uniforms(&mut self, out: &mut [f64]) -> usize {
            let map = self.uniform_map();
            for slot in out.iter_mut() {
                *slot = map.map(self.step());
            }
            out.len()
        }
    };
}
pub(crate) use infinite_batches;
