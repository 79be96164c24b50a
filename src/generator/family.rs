//! A source made of many streams of one generator, as a renderer gives each pixel (or
//! thread) its own ([`FamilyGenerator`]): stream k seeded with base + k, with a hash of
//! base + k, as PCG32 stream k, or as the k-th jump-ahead substream of one sequence.
//!
//! The streams are read in tiles of N streams × D outputs, in one of two orders: *across*
//! (output j of stream 0, 1, …, N − 1, then output j + 1: the order a warp consumes them) or
//! *serial* (stream after stream, D outputs each). The next tile is streams N … 2N − 1, and
//! so on, so the source never ends. A tile is built one stream at a time into a buffer of
//! N·D words (at most [`MAX_TILE`]), so memory does not grow with the generator's state.

use super::builtin::BuiltInSpec;
use super::core::Generator;
use super::hash::Hash;
use super::seed::Seed;
use super::uniform::UniformMap;
use crate::{Error, Result};

/// The most words in one tile (N·D), 32 MiB of buffer.
pub const MAX_TILE: u64 = 1 << 22;

/// How stream k is seeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seeding {
    /// Seed base + k (`base`: the spec's, or else the source's seed).
    Seq {
        /// A base fixed by the spec (`seq=1`: pixel k seeded with k + 1, as `render` does).
        base: Option<u64>,
    },
    /// Seed hash(base + k mod 2^32), the hash's first output word on a counter.
    Hashed(Hash),
    /// PCG32 with state seed base and stream (increment selector) k.
    PcgStream,
    /// The generator from seed base, jumped ahead k·J steps: J = ⌊m/N⌋ for an LCG, so the
    /// N streams split its cycle; 2^128 (its published `jump`) for xoshiro256++.
    Jump,
}

impl Seeding {
    /// The text after `@` in the spec.
    pub fn canonical(&self) -> String {
        match self {
            Seeding::Seq { base: None } => "seq".into(),
            Seeding::Seq { base: Some(b) } => format!("seq={b}"),
            Seeding::Hashed(h) => format!("hash={}", h.name()),
            Seeding::PcgStream => "stream".into(),
            Seeding::Jump => "jump".into(),
        }
    }
}

/// The order words leave a tile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Order {
    /// Output j of every stream, then output j + 1.
    Across,
    /// Stream after stream.
    Serial,
}

impl Order {
    /// `across` or `serial`.
    pub fn name(&self) -> &'static str {
        match self {
            Order::Across => "across",
            Order::Serial => "serial",
        }
    }
}

/// A family of streams as a spec names it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Family {
    /// The generator each stream runs.
    pub inner: BuiltInSpec,
    /// How stream k is seeded.
    pub seeding: Seeding,
    /// Streams per tile, N.
    pub streams: u64,
    /// Outputs per stream in a tile, D.
    pub depth: u64,
    /// The order.
    pub order: Order,
}

impl Family {
    /// Validate: the seeding fits the generator, the tile fits in memory. `what` names the
    /// spec in errors.
    pub fn new(
        inner: BuiltInSpec,
        seeding: Seeding,
        streams: u64,
        depth: u64,
        order: Order,
        what: &str,
    ) -> Result<Self> {
        if streams < 2 {
            return Err(Error::invalid(
                format!("{what}: streams"),
                format!("a family needs at least 2 streams, got {streams}"),
            ));
        }
        if depth == 0 {
            return Err(Error::invalid(
                format!("{what}: depth"),
                "must be at least 1",
            ));
        }
        if streams.saturating_mul(depth) > MAX_TILE {
            return Err(Error::invalid(
                format!("{what}: streams × depth"),
                format!(
                    "a tile of {streams} × {depth} words is more than 2^22: fewer streams or a \
                     smaller depth"
                ),
            ));
        }
        match seeding {
            Seeding::PcgStream if inner.name() != "pcg32" => {
                return Err(Error::invalid(
                    what.to_string(),
                    format!(
                        "`stream` seeding selects PCG32 streams; {} has none",
                        inner.name()
                    ),
                ));
            }
            Seeding::Jump if inner.lcg_params().is_none() && inner.name() != "xoshiro256++" => {
                return Err(Error::invalid(
                    what.to_string(),
                    format!(
                        "`jump` seeding needs a jump-ahead: an LCG row or xoshiro256++, not {}",
                        inner.name()
                    ),
                ));
            }
            _ => {}
        }
        if let (Seeding::Seq { base: Some(b) }, Some(p)) = (seeding, inner.lcg_params()) {
            // The first tile's seeds must be the generator's own: MINSTD refuses 0 and m.
            p.check_seed(b, what)?;
            p.check_seed(b.saturating_add(streams - 1), what)?;
        }
        Ok(Family {
            inner,
            seeding,
            streams,
            depth,
            order,
        })
    }

    /// The canonical spec: `family:minstd@seq=1,streams=4096,depth=16,order=across`.
    pub fn canonical(&self) -> String {
        format!(
            "family:{}@{},streams={},depth={},order={}",
            self.inner.canonical(),
            self.seeding.canonical(),
            self.streams,
            self.depth,
            self.order.name()
        )
    }

    /// The family from the source's seed.
    pub fn build(&self, seed: Seed) -> Result<FamilyGenerator> {
        let base = match seed {
            Seed::Exact(s) | Seed::Derived(s) => s,
        };
        let probe = self.stream(base, 0, None)?;
        let jump = match (self.seeding, self.inner.lcg_params()) {
            (Seeding::Jump, Some(p)) => {
                let d = (p.m / self.streams as u128).max(1);
                Some(affine_power(p.m, p.a as u128, p.c as u128, d))
            }
            _ => None,
        };
        Ok(FamilyGenerator {
            bits: probe.bits(),
            range: probe.range(),
            map: probe.uniform_map(),
            family: self.clone(),
            base,
            jump,
            last_state: None,
            tile: 0,
            buf: Vec::new(),
            pos: 0,
            error: None,
        })
    }

    /// Stream `k`'s generator. `state` is the previous stream's starting state, for `jump`.
    fn stream(&self, base: u64, k: u64, state: Option<u64>) -> Result<Box<dyn Generator>> {
        let seed_for = |s: u64| {
            if self.inner.seed_space().admits(s) {
                Seed::Exact(s)
            } else {
                Seed::Derived(s)
            }
        };
        match self.seeding {
            Seeding::Seq { base: b } => self
                .inner
                .build(seed_for(b.unwrap_or(base).wrapping_add(k))),
            Seeding::Hashed(h) => {
                let s = h.at_counter(base.wrapping_add(k) as u32)[0] as u64;
                self.inner.build(seed_for(s))
            }
            Seeding::PcgStream => Ok(Box::new(super::modern::pcg32(base, k))),
            Seeding::Jump => match self.inner.lcg_params() {
                Some(p) => Ok(p.build(
                    state.unwrap_or_else(|| p.reduce_seed(base)),
                    self.inner.canonical(),
                )),
                None => {
                    let mut rng: rand_xoshiro::Xoshiro256PlusPlus = super::adapt::seeded(base);
                    for _ in 0..k {
                        rng.jump();
                    }
                    Ok(Box::new(super::adapt::RandCore::u64("xoshiro256++", rng)))
                }
            },
        }
    }
}

/// (A, C) with x ↦ A·x + C mod m the d-th power of x ↦ a·x + c mod m (square and multiply,
/// exact in 128-bit arithmetic for m ≤ 2^64).
fn affine_power(m: u128, a: u128, c: u128, mut d: u128) -> (u128, u128) {
    // x, y < m ≤ 2^64, so x·y < 2^128.
    let mul = |x: u128, y: u128| x * y % m;
    let (mut ra, mut rc) = (1u128 % m, 0u128);
    let (mut pa, mut pc) = (a % m, c % m);
    while d > 0 {
        if d & 1 == 1 {
            // r ← p ∘ r: x ↦ pa·(ra·x + rc) + pc.
            ra = mul(pa, ra);
            rc = (mul(pa, rc) + pc) % m;
        }
        // p ← p ∘ p.
        pc = (mul(pa, pc) + pc) % m;
        pa = mul(pa, pa);
        d >>= 1;
    }
    (ra, rc)
}

/// A family of streams as one source of words.
pub struct FamilyGenerator {
    family: Family,
    base: u64,
    bits: u32,
    range: (u64, u64),
    map: UniformMap,
    /// The LCG jump map (A, C) between consecutive substreams.
    jump: Option<(u128, u128)>,
    /// The starting state of the last substream built, for `jump` on an LCG.
    last_state: Option<u64>,
    /// The next tile's index.
    tile: u64,
    buf: Vec<u64>,
    pos: usize,
    error: Option<Error>,
}

impl FamilyGenerator {
    /// Build the next tile into the buffer.
    fn next_tile(&mut self) -> Result<()> {
        let (n, d) = (self.family.streams as usize, self.family.depth as usize);
        self.buf.resize(n * d, 0);
        let mut column = vec![0u64; d];
        for k in 0..n {
            let index = self.tile * n as u64 + k as u64;
            let state = match (self.jump, self.family.inner.lcg_params()) {
                (Some((a, c)), Some(p)) => {
                    let s = match self.last_state {
                        None => p.reduce_seed(self.base),
                        Some(prev) => ((a * prev as u128 % p.m + c) % p.m) as u64,
                    };
                    self.last_state = Some(s);
                    Some(s)
                }
                _ => None,
            };
            let mut g = self.family.stream(self.base, index, state)?;
            g.fill_words(&mut column);
            match self.family.order {
                Order::Serial => self.buf[k * d..(k + 1) * d].copy_from_slice(&column),
                Order::Across => {
                    for (j, &w) in column.iter().enumerate() {
                        self.buf[j * n + k] = w;
                    }
                }
            }
        }
        self.tile += 1;
        self.pos = 0;
        Ok(())
    }
}

impl Generator for FamilyGenerator {
    fn name(&self) -> String {
        self.family.canonical()
    }
    fn bits(&self) -> u32 {
        self.bits
    }
    fn range(&self) -> (u64, u64) {
        self.range
    }
    fn uniform_map(&self) -> UniformMap {
        self.map
    }
    fn next_word(&mut self) -> Option<u64> {
        let mut w = [0u64];
        (self.fill_words(&mut w) == 1).then_some(w[0])
    }
    fn fill_words(&mut self, out: &mut [u64]) -> usize {
        let mut done = 0;
        while done < out.len() {
            if self.pos == self.buf.len() {
                if self.error.is_some() {
                    return done;
                }
                if let Err(e) = self.next_tile() {
                    self.error = Some(e);
                    return done;
                }
            }
            let take = (out.len() - done).min(self.buf.len() - self.pos);
            out[done..done + take].copy_from_slice(&self.buf[self.pos..self.pos + take]);
            self.pos += take;
            done += take;
        }
        done
    }
    fn take_error(&mut self) -> Option<Error> {
        self.error.take()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::GeneratorSpec;

    fn inner(spec: &str) -> BuiltInSpec {
        GeneratorSpec::parse(spec)
            .unwrap()
            .built_in()
            .unwrap()
            .clone()
    }

    #[test]
    fn across_is_the_transpose_of_serial() {
        let mk = |order| {
            Family::new(
                inner("minstd"),
                Seeding::Seq { base: Some(1) },
                5,
                3,
                order,
                "t",
            )
            .unwrap()
            .build(Seed::Exact(9))
            .unwrap()
        };
        let (mut a, mut s) = (mk(Order::Across), mk(Order::Serial));
        let (mut wa, mut ws) = (vec![0; 15], vec![0; 15]);
        a.fill_words(&mut wa);
        s.fill_words(&mut ws);
        for k in 0..5 {
            for j in 0..3 {
                assert_eq!(wa[j * 5 + k], ws[k * 3 + j]);
            }
        }
        // Stream k is MINSTD seeded with k + 1: its first output is 16807·(k + 1).
        assert_eq!(&wa[..5], &[16807, 33614, 50421, 67228, 84035]);
    }

    #[test]
    fn lcg_jump_streams_are_one_sequence_cut_in_pieces() {
        let f = Family::new(
            inner("lcg:m=2^16,a=3533,c=1"),
            Seeding::Jump,
            4,
            3,
            Order::Serial,
            "t",
        )
        .unwrap();
        let mut g = f.build(Seed::Exact(5)).unwrap();
        let mut w = vec![0; 12];
        g.fill_words(&mut w);
        let mut one = inner("lcg:m=2^16,a=3533,c=1")
            .build(Seed::Exact(5))
            .unwrap();
        let mut seq = vec![0; 3 * (1 << 14) + 3];
        one.fill_words(&mut seq);
        // Substream k starts 2^14·k steps into the sequence.
        for k in 0..4 {
            assert_eq!(
                &w[3 * k..3 * k + 3],
                &seq[k << 14..(k << 14) + 3],
                "stream {k}"
            );
        }
    }
}
