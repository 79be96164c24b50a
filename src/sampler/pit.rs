//! The probability integral transform of a sampler as a uniform stream.
//!
//! A warp can introduce correlations its generator did not have (reusing a uniform, or a
//! map that folds the square) and can expose a generator's lattice structure in a new
//! projection. [`PitGenerator`] draws points of a sampler from a generator and emits, for
//! each point, the PIT values F_i(x_i) of its marginals in order, each as a 53-bit word
//! ⌊u·2^53⌋ (so `uniform_map` is `TopBits { bits: 53 }` and the uniforms are the PIT values
//! truncated to 53 bits). Under the null hypothesis — a good generator and a correct warp
//! with independent marginals — the stream is i.i.d. uniform, so every check of the battery
//! applies: the serial and lattice-style checks then test the warp's joint distribution.
//!
//! From Rust, wrap any generator: `PitGenerator::new(sampler, generator)` is a
//! [`Generator`] and can be given to a check or a `Battery`. Everywhere a generator is
//! named, `pit:SAMPLER@SPEC` is this wrapper (`rngharness run pit:ggx:alpha=0.1@pcg32
//! --profile standard`). From the command line,
//! `rngharness sampler NAME --emit-pit COUNT` writes COUNT 32-bit words (the top 32 bits of
//! each PIT value, little-endian) to stdout, for
//! `rngharness sampler control-reused-u --emit-pit 100000000 | rngharness run stdin:u32le`.
//!
//! Marginals that are not independent under the null (none of the built-ins) would make
//! the stream correlated by construction: the PIT stream tests independence as well as
//! uniformity.

use super::core::Sampler;
use super::domain::Point;
use crate::generator::{BATCH, Generator, UniformMap};

const TWO_POW_53: f64 = (1u64 << 53) as f64;

/// A sampler driven by a generator, seen as a generator of 53-bit PIT words.
pub struct PitGenerator {
    sampler: Box<dyn Sampler>,
    inner: Box<dyn Generator>,
    marginals: usize,
    uniforms: Vec<f64>,
    points: Vec<Point>,
    cols: Vec<Vec<f64>>,
    /// Pending words, in emission order.
    pending: Vec<u64>,
    next: usize,
    ended: bool,
}

impl PitGenerator {
    /// Wrap `inner`: each point of `sampler` drawn from it yields one word per marginal.
    pub fn new(sampler: Box<dyn Sampler>, inner: Box<dyn Generator>) -> Self {
        let marginals = sampler.marginals().len();
        PitGenerator {
            marginals,
            uniforms: Vec::new(),
            points: Vec::new(),
            cols: vec![Vec::new(); marginals.max(1)],
            pending: Vec::new(),
            next: 0,
            ended: false,
            sampler,
            inner,
        }
    }

    /// The PIT value as a 53-bit word.
    #[inline]
    fn word(u: f64) -> u64 {
        ((u * TWO_POW_53) as u64).min((1 << 53) - 1)
    }

    fn refill(&mut self) -> bool {
        if self.ended {
            return false;
        }
        let d = self.sampler.dimension().max(1);
        let npts = (BATCH / d).max(1);
        self.uniforms.resize(npts * d, 0.0);
        let got = self.inner.fill_uniforms(&mut self.uniforms);
        let whole = got / d;
        if got < self.uniforms.len() {
            self.ended = true;
        }
        if whole == 0 {
            return false;
        }
        self.points.resize(whole, [0.0; 3]);
        self.sampler
            .sample_batch(&self.uniforms[..whole * d], &mut self.points);
        for c in &mut self.cols {
            c.clear();
        }
        if self.marginals == 0 {
            // No marginals: nothing to emit (a degenerate sampler); end the stream.
            self.ended = true;
            return false;
        }
        self.sampler.pit_batch(&self.points, &mut self.cols);
        self.pending.clear();
        for k in 0..whole {
            for c in &self.cols {
                self.pending.push(Self::word(c[k]));
            }
        }
        self.next = 0;
        true
    }
}

impl Generator for PitGenerator {
    fn name(&self) -> String {
        format!("pit({} @ {})", self.sampler.name(), self.inner.name())
    }
    fn bits(&self) -> u32 {
        53
    }
    fn range(&self) -> (u64, u64) {
        (0, (1 << 53) - 1)
    }
    fn uniform_map(&self) -> UniformMap {
        UniformMap::TopBits { bits: 53 }
    }
    fn next_word(&mut self) -> Option<u64> {
        if self.next >= self.pending.len() && !self.refill() {
            return None;
        }
        let w = self.pending[self.next];
        self.next += 1;
        Some(w)
    }
    fn fill_words(&mut self, out: &mut [u64]) -> usize {
        let mut done = 0;
        while done < out.len() {
            if self.next >= self.pending.len() && !self.refill() {
                break;
            }
            let take = (self.pending.len() - self.next).min(out.len() - done);
            out[done..done + take].copy_from_slice(&self.pending[self.next..self.next + take]);
            self.next += take;
            done += take;
        }
        done
    }
    fn is_finite(&self) -> bool {
        self.inner.is_finite()
    }
    fn take_error(&mut self) -> Option<crate::Error> {
        self.inner.take_error()
    }
}
