//! `close-pairs`: the close-pairs test in t dimensions (the idea of TestU01's
//! `snpair_ClosePairs`), the number of pairs of points closer than d on the torus [0, 1)^t.
//!
//! **Defect detected**: points made of t consecutive uniforms that lie on a lattice or
//! cluster — too many close pairs (the points crowd onto a few planes: RANDU's 15 planes in
//! t = 3) or too few (a lattice whose points keep a least distance apart: an LCG's full-period
//! lattice in t = 2 once the block is dense enough, MINSTD from about 2^17 points).
//!
//! **Statistic**: each word gives a b-bit value (r leading bits dropped, [`Bits::field`]; b =
//! 32 or the bits left, and 8 bits fewer for the bits of a quotient u = x/m, so that every
//! value takes between ⌊m/2^(r+b)⌋ and ⌈m/2^(r+b)⌉ of the m words); when b < 20 (a `low=8`
//! view), ⌈20/b⌉ consecutive values make one coordinate, their bits concatenated (the first
//! most significant). A coordinate is an integer of c = min(32, parts·b) bits on the circle
//! Z/2^c, a point is t consecutive coordinates, and the points are cut into blocks of n
//! (`points`). Two points of a block are *close* when every coordinate's circular distance
//! min(δ, 2^c − δ), δ = (x − y) mod 2^c, is below an integer radius m (the torus L∞ distance
//! below d = m/2^c). The radius is chosen once from the parameters so that the expected close
//! pairs of a block, λ = C(n, 2)·((2m − 1)/2^c)^t, is the integer closest to the target
//! `lambda` that the grid allows ([`Geometry::new`]). The close pairs of all blocks are
//! counted and their total K is compared with Poisson(B·λ) for B blocks by both exact tails,
//! P(K ≥ k) and P(K ≤ k) ([`crate::stats::discrete::poisson_pvalue`]): too many and too few
//! are both defects.
//!
//! **Null law**: for independent uniform c-bit coordinates the difference x − y mod 2^c of two
//! points' coordinates is uniform, so a pair is close with probability p = ((2m − 1)/2^c)^t
//! *exactly* (no boundary effect on the torus, no rounding on the grid). The pair events are
//! pairwise independent — the differences X_i − X_j and X_i − X_k of three independent
//! uniform points are independent —, so the count of one block has mean C(n, 2)·p = λ and
//! variance λ(1 − p) exactly, and the counts of blocks are independent. K is not exactly
//! Poisson: triangles of close pairs (probability (3/4)^t·p² per triple, not p³) make its
//! third cumulant exceed B·λ by a relative 4(3/4)^t·λ/n. The Chen–Stein bound (Arratia,
//! Goldstein and Gordon 1989; the neighbourhood of a pair is the 2n − 3 pairs sharing a
//! point, b₁ = b₂ = B·λ·(2n − 3)·p, b₃ = 0) gives d_TV(K, Poisson(B·λ)) ≤ 2(b₁ + b₂)/(B·λ)
//! ≈ 8λ/n whatever the number of blocks: every p-value is within 8λ/n of its Poisson value,
//! ≤ 2^−7 by the parameters' rule n ≥ 1024·λ (4.9·10^−4 at the defaults). The bits of a
//! quotient move p by a relative ≤ t·2^−14 (each value's share is within 2^−7 of 2^−b, and a
//! difference of two values only feels the square of that), far below what the counts can see
//! at these sizes.
//!
//! **Calibration** (measured, release, `tests/calibration_close_pairs.rs`, 300 seeds a row,
//! rates of min(p, 1 − p) ≤ α/2 at α = 0.01 / 0.05 / 0.1; the count is discrete, so the KS p
//! of the p-values is shown but not judged): PCG32 at t = 3, 2^20 points (16 blocks, λ = 8)
//! 0.010 / 0.050 / 0.097 (KS p 0.14); xoshiro256++ at t = 2 in blocks of 2^18 points 0.007 /
//! 0.020 / 0.053 (0.085); MT19937 at t = 5 0.020 / 0.047 / 0.137 (0.045; 41 of 300 at
//! α = 0.1, upper binomial tail ≈ 0.03); PCG32 at t = 8 0.013 / 0.043 / 0.083 (0.43);
//! xoshiro256++ at the regime's edge (2^20 points, λ = 1024) 0.000 / 0.017 / 0.080 (0.20)
//! and in blocks of 2^10 points with λ = 1 0.007 / 0.037 / 0.117 (0.42); the LCG mod
//! 2^64 − 59 (bits of the quotient) 0.023 / 0.050 / 0.087 (0.42; 7 of 300 at α = 0.01, tail
//! ≈ 0.03); a `low=8` view of PCG32 (24-bit coordinates of three words) 0.003 / 0.043 /
//! 0.077 (0.036). None beyond binomial noise (table in `docs/calibration.md`).
//!
//! *Not added*: TestU01's statistics on the smallest distances (the transformed distances
//! W_i = C(n, 2)·vol(D_i) of a block are nearly a unit Poisson process, so 1 − e^(−W_1) is
//! nearly uniform). Their law is the same Poisson approximation with the same Chen–Stein
//! error in every cell, and the count at the chosen radius already sees both defects above
//! (crowding and a least distance); a second statistic would need its own calibration.
//!
//! **Cost**: the points of a block are bucketed by counting sort into a grid of cells on the
//! first k coordinates, 2^g cells an axis with cell side 2^(c−g) ≥ m (a close pair is then in
//! the same or a neighbouring cell on each of those axes, the torus wrapping), k and g chosen
//! to minimise the candidate pairs, about (3^k/2)·n/2^(kg) per point, with at most 2n cells
//! ([`Search::plan`]). Every candidate is tested on all t coordinates, an integer subtraction
//! and comparison each. O(n) a block, no O(n²). Measured in release on this shared 2-core
//! machine (load ≈ 15, so CPU seconds): 2^22 points at t = 3 took 0.56 s of CPU with
//! xoshiro256++'s generation (≈ 130 ns a point, 45 ns a word), t = 2 in blocks of 2^18
//! 0.53 s; at t = 8 the radius is larger (d = 0.044 for 2^16 points) and about 40 cells are
//! visited a point: 2.2 s for 2^21 points (≈ 1 µs a point). Memory: the block's coordinates twice (n·t
//! 32-bit integers each) and the cell table: 3 MiB at the defaults (n = 2^16, t = 3), 64 MiB
//! at the largest (n = 2^20, t = 8).
//!
//! **What it catches** (default bands, the default seed of `run SPEC --check …`; asserted in
//! `tests/family_close_pairs.rs`): RANDU at t = 3, 35 018 close pairs where 512 are expected
//! at the defaults (log10 p ≈ −49 276); at t = 2 in blocks of 2^18 points the two-dimensional
//! lattices of MINSTD (no close pair where 130 are expected, log10 p ≈ −56.5), ANSI C and
//! RANDU (none of 128, −55.6); ANSI C at t = 8 (4038 of 512). SUSPECT: MINSTD at t = 3 and 5
//! (619 and 416 of 512: p ≈ 1e-5.6 and 1e-5.2), ANSI C at t = 3 and 5. Passed at 2^22
//! points, t = 2, 3, 5, 8: LFib(607, 273, +), xorshift32, the 64-bit prime-modulus LCG and
//! the 128-bit LCG's high halves (t = 2 in blocks up to 2^20 points), PCG32, xoshiro256++,
//! MT19937.
//!
//! **Sharding**: the counts are sums over blocks, so shards' tallies add up exactly; the
//! streaming form ([`accumulator`]) keeps the coordinates of the block in progress in its
//! state and drops them on `absorb`.
//!
//! References: P. L'Ecuyer, J.-F. Cordeau and R. Simard, "Close-point spatial tests and their
//! application to random number generators", *Operations Research* 48 (2000) 308–317; P.
//! L'Ecuyer and R. Simard, TestU01 user's guide, `snpair_ClosePairs`; R. Arratia, L. Goldstein
//! and L. Gordon, "Two moments suffice for Poisson approximations: the Chen–Stein method",
//! *Ann. Probab.* 17 (1989) 9–25; D. E. Knuth, *The Art of Computer Programming* vol. 2, 3rd
//! ed. (1997), §3.3.4 (the lattice of an LCG's points).

use super::api::{Check, CheckInfo, CheckInput, Counted, Split, boxed, count_then_judge};
use super::bits::{Bits, field_or_skip};
use super::params::CheckParams;
use super::stream::api::{Accumulator, add_counts, count_from};
use crate::generator::draw::stream_words;
use crate::generator::{BATCH, Generator, UniformMap};
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::{Bands, discrete};
use crate::tally::Tally;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "close-pairs",
    description: "close pairs in t dimensions (TestU01's snpair_ClosePairs): points of t \
                  consecutive uniforms in blocks, pairs closer than d on the torus (L∞), \
                  d set for λ expected pairs a block; the total against its Poisson law, both \
                  tails",
    params: "n=N (points; default 2^22, whole blocks), points=P (points per block, 2^10..=2^20; \
             default 2^16), t=T (dimensions, 2..=8; default 3), lambda=L (expected close pairs \
             per block, 1..=P/1024; default 8, or P/1024 when fewer), r=R (leading bits dropped; default 0)",
    build: |p| boxed(ClosePairsCheck::from_params(p)),
    scene: super::api::IN_LONG_PROFILES,
}];

/// The least and largest dimension.
pub const DIMS: std::ops::RangeInclusive<u32> = 2..=8;

/// The least and largest block, in points.
pub const POINTS: std::ops::RangeInclusive<u64> = 1 << 10..=1 << 20;

/// Points per target pair at least (Chen–Stein: a p-value within 8λ/n ≤ 2^−7 of Poisson's).
pub const POINTS_PER_PAIR: u64 = 1024;

/// Coordinates of fewer value bits than this are made of several words' values.
pub const MIN_COORD_BITS: u32 = 20;

/// The largest coordinate width.
pub const MAX_COORD_BITS: u32 = 32;

/// Bits of a quotient u = x/m kept below the modulus, so every value's share is within
/// 2^−(QUOTIENT_MARGIN − 1) of uniform.
pub const QUOTIENT_MARGIN: u32 = 8;

/// How values become coordinates: `parts` values of `b` bits each, concatenated and cut to
/// `c` bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Coords {
    /// Bits of a value.
    pub b: u32,
    /// Values per coordinate.
    pub parts: u32,
    /// Bits of a coordinate: min(32, parts·b).
    pub c: u32,
}

impl Coords {
    /// For values of `b` bits (1 ≤ b ≤ 32): one a coordinate from 20 bits on, else ⌈20/b⌉.
    pub fn of(b: u32) -> Coords {
        let parts = if b < MIN_COORD_BITS {
            MIN_COORD_BITS.div_ceil(b)
        } else {
            1
        };
        Coords {
            b,
            parts,
            c: (parts * b).min(MAX_COORD_BITS),
        }
    }
}

/// The shape of the test: dimensions, block, coordinate bits and the radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Dimensions t.
    pub t: u32,
    /// Points per block n.
    pub points: u64,
    /// Bits of a coordinate c.
    pub c: u32,
    /// The radius m: a pair is close when every coordinate's circular distance is below m.
    pub m: u64,
}

impl Geometry {
    /// The radius m ≥ 1 whose λ = C(n, 2)·((2m − 1)/2^c)^t is closest to `lambda` in ratio
    /// (with 2m − 1 < 2^c).
    pub fn new(t: u32, points: u64, c: u32, lambda: f64) -> Geometry {
        let pairs = pairs_of(points);
        let side = 2f64.powi(c as i32) * (lambda / pairs).powf(1.0 / t as f64);
        let guess = ((side + 1.0) / 2.0).round().max(1.0) as u64;
        let most = 1u64 << (c - 1);
        let mut best = Geometry {
            t,
            points,
            c,
            m: guess.clamp(1, most),
        };
        let far = |g: &Geometry| (g.lambda() / lambda).ln().abs();
        for m in [guess.saturating_sub(1), guess + 1] {
            let g = Geometry {
                m: m.clamp(1, most),
                ..best
            };
            if far(&g) < far(&best) {
                best = g;
            }
        }
        best
    }

    /// P(a pair is close) = ((2m − 1)/2^c)^t (module docs): 2m − 1 and the power of two are
    /// exact doubles, so the one rounding is the power's, a relative few ulps.
    pub fn p(&self) -> f64 {
        ((2 * self.m - 1) as f64 / 2f64.powi(self.c as i32)).powi(self.t as i32)
    }

    /// The expected close pairs of a block, C(n, 2)·p.
    pub fn lambda(&self) -> f64 {
        pairs_of(self.points) * self.p()
    }

    /// The radius as a fraction of the side, d = m/2^c.
    pub fn d(&self) -> f64 {
        self.m as f64 / 2f64.powi(self.c as i32)
    }
}

/// C(n, 2) as a double (exact below 2^53).
fn pairs_of(n: u64) -> f64 {
    (n as f64) * (n as f64 - 1.0) / 2.0
}

/// The neighbour search of a block: a grid of 2^g cells an axis on the first k coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Search {
    /// Bucketed axes (0: every pair compared).
    pub k: u32,
    /// Bits of a cell index an axis (≥ 2, so the cells −1, 0, +1 of an axis are distinct).
    pub g: u32,
}

impl Search {
    /// The cheapest grid for `geo` (module docs): cell side 2^(c−g) ≥ m, at most 2n cells,
    /// cost n·(3^k + 1)/2·n/2^(kg) candidate pairs plus one visit a cell.
    pub fn plan(geo: &Geometry) -> Search {
        let n = geo.points as f64;
        let mut best = (n * n / 2.0, Search { k: 0, g: 0 });
        let radius_bits = 64 - (geo.m - 1).leading_zeros(); // ⌈log2 m⌉
        let most_g = geo.c.saturating_sub(radius_bits);
        let most_cells = (2 * geo.points).next_power_of_two().trailing_zeros();
        for k in 1..=geo.t {
            for g in 2..=most_g {
                if k * g > most_cells {
                    break;
                }
                let cells = 2f64.powi((k * g) as i32);
                let cost = n * (3f64.powi(k as i32) + 1.0) / 2.0 * (n / cells) + cells;
                if cost < best.0 {
                    best = (cost, Search { k, g });
                }
            }
        }
        best.1
    }
}

/// The close pairs of one block of points (`coords`: n·t coordinates, point by point, each
/// below 2^c), found through the grid of `search`; `scratch` holds the sorted copy and the
/// cell table between calls.
pub fn count_block(coords: &[u32], geo: &Geometry, search: Search, scratch: &mut Scratch) -> u64 {
    let t = geo.t as usize;
    let n = coords.len() / t;
    let mask: u32 = if geo.c >= 32 {
        u32::MAX
    } else {
        (1u32 << geo.c) - 1
    };
    let (lo, span) = ((geo.m - 1) as u32, (2 * geo.m - 2) as u32);
    let close = |a: &[u32], b: &[u32]| {
        a.iter()
            .zip(b)
            .all(|(&x, &y)| (x.wrapping_sub(y).wrapping_add(lo) & mask) <= span)
    };
    if search.k == 0 {
        let mut pairs = 0u64;
        for i in 0..n {
            let a = &coords[i * t..(i + 1) * t];
            for j in i + 1..n {
                pairs += u64::from(close(a, &coords[j * t..(j + 1) * t]));
            }
        }
        return pairs;
    }
    let (k, g) = (search.k as usize, search.g);
    let axis = (1usize << g) - 1;
    let shift = geo.c - g;
    let cells = 1usize << (k as u32 * g);
    let cell_of = |p: &[u32]| -> usize {
        p[..k].iter().enumerate().fold(0usize, |acc, (a, &x)| {
            acc | ((x >> shift) as usize) << (a as u32 * g)
        })
    };
    // Counting sort of the points by cell.
    let start = &mut scratch.start;
    start.clear();
    start.resize(cells + 1, 0);
    for p in coords.chunks_exact(t) {
        start[cell_of(p) + 1] += 1;
    }
    for i in 0..cells {
        start[i + 1] += start[i];
    }
    let fill = &mut scratch.fill;
    fill.clear();
    fill.extend_from_slice(&start[..cells]);
    let sorted = &mut scratch.sorted;
    sorted.clear();
    sorted.resize(coords.len(), 0);
    for p in coords.chunks_exact(t) {
        let c = cell_of(p);
        let at = fill[c] as usize * t;
        sorted[at..at + t].copy_from_slice(p);
        fill[c] += 1;
    }
    // The forward half of the neighbour offsets: the first nonzero component is +1.
    let offsets: Vec<Vec<isize>> = (0..3usize.pow(k as u32))
        .map(|mut code| {
            (0..k)
                .map(|_| {
                    let d = (code % 3) as isize - 1;
                    code /= 3;
                    d
                })
                .collect::<Vec<isize>>()
        })
        .filter(|o| o.iter().find(|&&d| d != 0) == Some(&1))
        .collect();
    let mut pairs = 0u64;
    for cell in 0..cells {
        let (s, e) = (start[cell] as usize, start[cell + 1] as usize);
        if s == e {
            continue;
        }
        let here = &sorted[s * t..e * t];
        for (i, a) in here.chunks_exact(t).enumerate() {
            for b in here[(i + 1) * t..].chunks_exact(t) {
                pairs += u64::from(close(a, b));
            }
        }
        for o in &offsets {
            let mut other = 0usize;
            for (a, &d) in o.iter().enumerate() {
                let digit = (cell >> (a as u32 * g)) & axis;
                other |= (digit.wrapping_add_signed(d) & axis) << (a as u32 * g);
            }
            let (s2, e2) = (start[other] as usize, start[other + 1] as usize);
            if s2 == e2 {
                continue;
            }
            let there = &sorted[s2 * t..e2 * t];
            for a in here.chunks_exact(t) {
                for b in there.chunks_exact(t) {
                    pairs += u64::from(close(a, b));
                }
            }
        }
    }
    pairs
}

/// The buffers [`count_block`] reuses.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    start: Vec<u32>,
    fill: Vec<u32>,
    sorted: Vec<u32>,
}

/// The counting core shared by the check and its streaming form: values made into
/// coordinates, coordinates into points, points into blocks, close pairs counted a block at
/// a time.
#[derive(Debug, Clone)]
pub struct PairBlocks {
    /// The test's shape.
    pub geo: Geometry,
    /// How values become coordinates.
    pub coords: Coords,
    /// The grid.
    pub search: Search,
    /// Close pairs of the completed blocks.
    pub pairs: u64,
    /// Completed blocks.
    pub blocks: u64,
    /// Coordinates of the block in progress.
    current: Vec<u32>,
    /// The coordinate in progress: its values so far, and how many.
    acc: u64,
    got: u32,
    scratch: Scratch,
}

impl PairBlocks {
    /// Empty, for `t` dimensions, blocks of `points` points, values of `b` bits, a target of
    /// `lambda` pairs a block.
    pub fn new(t: u32, points: u64, b: u32, lambda: f64) -> PairBlocks {
        let coords = Coords::of(b);
        let geo = Geometry::new(t, points, coords.c, lambda);
        PairBlocks {
            geo,
            coords,
            search: Search::plan(&geo),
            pairs: 0,
            blocks: 0,
            current: Vec::with_capacity((points * t as u64) as usize),
            acc: 0,
            got: 0,
            scratch: Scratch::default(),
        }
    }

    /// Words (values) per block.
    pub fn values_per_block(&self) -> u64 {
        self.geo.points * self.geo.t as u64 * self.coords.parts as u64
    }

    /// Feed values (each below 2^b); blocks that complete are counted.
    pub fn feed(&mut self, values: &[u64]) {
        let Coords { b, parts, c } = self.coords;
        let drop = parts * b - c;
        let per_block = (self.geo.points * self.geo.t as u64) as usize;
        for &v in values {
            self.acc = if parts == 1 { v } else { (self.acc << b) | v };
            self.got += 1;
            if self.got < parts {
                continue;
            }
            self.current.push((self.acc >> drop) as u32);
            (self.acc, self.got) = (0, 0);
            if self.current.len() == per_block {
                self.pairs += count_block(&self.current, &self.geo, self.search, &mut self.scratch);
                self.blocks += 1;
                self.current.clear();
            }
        }
    }
}

/// The outcome of `pairs` close pairs in `blocks` blocks of `geo` (module docs), over `words`
/// words.
fn judge_pairs(
    geo: &Geometry,
    pairs: u64,
    blocks: u64,
    words: u64,
    bands: &Bands,
) -> Result<Outcome> {
    let expected = blocks as f64 * geo.lambda();
    let pv = discrete::poisson_pvalue(expected, pairs)?;
    let mut o = Outcome::new(Verdict::Info)
        .figure("blocks", blocks)
        .figure("points", geo.points)
        .figure("t", geo.t)
        .figure("pairs", pairs)
        .figure("expected_pairs", expected)
        .figure("lambda", geo.lambda())
        .figure("d", geo.d())
        .figure("radius", geo.m)
        .figure("coordinate_bits", geo.c);
    o.statistic = Some(Statistic {
        name: "pairs".into(),
        value: pairs as f64,
    });
    o = o.with_p(pv, bands);
    o.samples = words;
    Ok(o)
}

/// The close-pairs test (see the module docs).
#[derive(Debug, Clone)]
pub struct ClosePairsCheck {
    /// Blocks counted.
    pub blocks: u64,
    /// Points per block.
    pub points: u64,
    /// Dimensions.
    pub t: u32,
    /// The target of expected close pairs per block.
    pub lambda: u64,
    /// Leading bits dropped.
    pub r: u32,
}

impl ClosePairsCheck {
    /// From `n=…,points=…,t=…,lambda=…,r=…`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let n = p.u64_or("n", 1 << 22)?;
        let points = p.u64_or("points", 1 << 16)?;
        let t = p.u64_or("t", 3)?;
        let lambda = p.u64_or("lambda", (points / POINTS_PER_PAIR).clamp(1, 8))?;
        let r = super::chi_square::r_param(p, "close-pairs")? as u32;
        p.finish()?;
        if !(*DIMS.start() as u64..=*DIMS.end() as u64).contains(&t) {
            return Err(Error::invalid(
                "close-pairs: t",
                format!("must be in 2..=8 dimensions, got {t}"),
            ));
        }
        if !POINTS.contains(&points) {
            return Err(Error::invalid(
                "close-pairs: points",
                format!("must be in 2^10..=2^20 points a block, got {points}"),
            ));
        }
        let most = points / POINTS_PER_PAIR;
        if !(1..=most).contains(&lambda) {
            return Err(Error::invalid(
                "close-pairs: lambda",
                format!(
                    "must be in 1..=points/1024 = {most} expected pairs a block (the Poisson \
                     law's error is ≤ 8·lambda/points), got {lambda}"
                ),
            ));
        }
        if !(points..=1 << 40).contains(&n) {
            return Err(Error::invalid(
                "close-pairs: n",
                format!("must be in points..=2^40 points (points = {points}), got {n}"),
            ));
        }
        Ok(ClosePairsCheck {
            blocks: n.div_ceil(points),
            points,
            t: t as u32,
            lambda,
            r,
        })
    }

    /// The value selection and the counting core, or the *skipped* outcome.
    fn core_of(&self, g: &dyn Generator) -> std::result::Result<(Bits, PairBlocks), Box<Outcome>> {
        let quotient = match g.uniform_map() {
            UniformMap::TopBits { .. } => false,
            UniformMap::Modulus { m } => !(m.is_power_of_two() && m <= 1u128 << 64),
        };
        let margin = if quotient { QUOTIENT_MARGIN } else { 0 };
        let left = Bits::field_width(g).saturating_sub(self.r + margin);
        if left == 0 {
            return Err(Box::new(Outcome::skipped(format!(
                "not applicable: r = {} leaves no bits{}",
                self.r,
                if quotient {
                    format!(" ({QUOTIENT_MARGIN} of the quotient's kept below the modulus)")
                } else {
                    String::new()
                }
            ))));
        }
        let b = left.min(MAX_COORD_BITS);
        let bits = field_or_skip(g, self.r, b, "close-pairs")?;
        Ok((
            bits,
            PairBlocks::new(self.t, self.points, b, self.lambda as f64),
        ))
    }

    fn count_blocks(&self, input: &mut CheckInput<'_>, units: u64) -> Result<Counted> {
        let (bits, mut core) = match self.core_of(&*input.generator) {
            Ok(x) => x,
            Err(o) => return Ok(Counted::Done(*o)),
        };
        let words = units.saturating_mul(core.values_per_block());
        let mut vals = vec![0u64; BATCH];
        let drawn = stream_words(&mut *input.generator, words, |batch| {
            let vals = &mut vals[..batch.len()];
            bits.pick_into(batch, vals);
            core.feed(vals);
        })?;
        if let Some(o) = drawn.not_run_outcome() {
            return Ok(Counted::Done(o));
        }
        Ok(Counted::Tally(Tally {
            units: core.blocks,
            words,
            cells: vec![core.pairs],
            extra: Default::default(),
        }))
    }
}

impl Check for ClosePairsCheck {
    fn id(&self) -> &'static str {
        "close-pairs"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), (self.blocks * self.points).into());
        m.insert("points".into(), self.points.into());
        m.insert("t".into(), self.t.into());
        m.insert("lambda".into(), self.lambda.into());
        m.insert("r".into(), self.r.into());
        m
    }

    /// t words a point (more for words of fewer than 20 bits).
    fn words_needed(&self) -> u64 {
        self.blocks
            .saturating_mul(self.points)
            .saturating_mul(self.t as u64)
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        count_then_judge(self, input, self.blocks)
    }

    /// Blocks of n points, pairs counted within each: additive.
    fn split(&self, g: &mut dyn Generator) -> Option<Split> {
        self.core_of(&*g).ok().map(|(_, core)| Split {
            units: self.blocks,
            words_per_unit: core.values_per_block(),
        })
    }

    fn count(&self, input: &mut CheckInput<'_>, units: u64) -> Result<Counted> {
        self.count_blocks(input, units)
    }

    fn judge(&self, input: &mut CheckInput<'_>, tally: &Tally) -> Result<Outcome> {
        let (bits, core) = match self.core_of(&*input.generator) {
            Ok(x) => x,
            Err(o) => return Ok(*o),
        };
        super::chi_square::check_cells(self.id(), tally, 1)?;
        Ok(judge_pairs(
            &core.geo,
            tally.cells[0],
            tally.units,
            tally.words,
            &input.bands,
        )?
        .figure("bits", bits.describe_field())
        .figure("words_per_coordinate", core.coords.parts))
    }
}

/// The streaming form's dimensions.
pub const STREAM_T: u32 = 3;

/// The streaming form's block (its coordinates in progress are part of a checkpoint's state:
/// 3·2^14 integers).
pub const STREAM_POINTS: u64 = 1 << 14;

/// The streaming form's target of expected pairs a block.
pub const STREAM_LAMBDA: u64 = 4;

/// The streaming close-pairs test (module docs): t = [`STREAM_T`], blocks of
/// [`STREAM_POINTS`] points, λ ≈ [`STREAM_LAMBDA`], the top min(32, bits) bits of each word a
/// value (three 8-bit words a coordinate); *not run* until a block is complete.
pub struct PairsAccumulator {
    bits: u32,
    core: PairBlocks,
    words: u64,
    vals: Vec<u64>,
}

/// The streaming close-pairs test for words of `bits` bits (8, 16, 32 or 64).
pub fn accumulator(bits: u32) -> Box<dyn Accumulator> {
    Box::new(PairsAccumulator {
        bits,
        core: PairBlocks::new(
            STREAM_T,
            STREAM_POINTS,
            bits.min(MAX_COORD_BITS),
            STREAM_LAMBDA as f64,
        ),
        words: 0,
        vals: Vec::new(),
    })
}

impl PairsAccumulator {
    /// What a state must match: t, the block, the coordinates and the radius.
    fn shape(&self) -> serde_json::Value {
        let (geo, co) = (&self.core.geo, &self.core.coords);
        serde_json::json!([geo.t, geo.points, co.b, co.parts, geo.c, geo.m])
    }
}

impl Accumulator for PairsAccumulator {
    fn id(&self) -> &'static str {
        "close-pairs"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        BTreeMap::from([
            ("points".to_string(), self.core.geo.points.into()),
            ("t".to_string(), self.core.geo.t.into()),
            ("lambda".to_string(), STREAM_LAMBDA.into()),
        ])
    }

    fn feed(&mut self, words: &[u64]) {
        self.words += words.len() as u64;
        let b = self.core.coords.b;
        let shift = self.bits - b;
        let mask = u64::MAX >> (64 - b);
        self.vals.clear();
        self.vals.extend(words.iter().map(|&w| (w >> shift) & mask));
        let vals = std::mem::take(&mut self.vals);
        self.core.feed(&vals);
        self.vals = vals;
    }

    fn words(&self) -> u64 {
        self.words
    }

    fn evaluate(&self, bands: &Bands) -> Outcome {
        if self.core.blocks == 0 {
            return Outcome::not_run(
                format!(
                    "needs a complete block of {} words",
                    self.core.values_per_block()
                ),
                self.words,
            );
        }
        match judge_pairs(
            &self.core.geo,
            self.core.pairs,
            self.core.blocks,
            self.words,
            bands,
        ) {
            Ok(o) => o.figure("bits", self.bits),
            Err(e) => Outcome::not_run(format!("cannot judge: {e}"), self.words),
        }
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "shape": self.shape(),
            "pairs": self.core.pairs.to_string(),
            "blocks": self.core.blocks.to_string(),
            "current": self.core.current,
            "acc": self.core.acc.to_string(),
            "got": self.core.got,
            "words": self.words.to_string(),
        })
    }

    fn restore(&mut self, s: &serde_json::Value) -> Result<()> {
        let bad = |what: &str| Error::invalid("checkpoint state", format!("close-pairs: {what}"));
        if s.get("shape") != Some(&self.shape()) {
            return Err(bad(
                "the state is of another shape (dimensions, block, coordinates or radius)",
            ));
        }
        let current: Vec<u32> = s
            .get("current")
            .and_then(|v| serde_json::from_value(v.clone()).ok())
            .ok_or_else(|| bad("`current` is not a list of coordinates"))?;
        let Coords { b, parts, c } = self.core.coords;
        let (acc, got) = (count_from(s, "acc")?, count_from(s, "got")?);
        let per_block = (self.core.geo.points * self.core.geo.t as u64) as usize;
        if current.len() >= per_block
            || (c < 32 && current.iter().any(|&x| x >> c != 0))
            || got >= parts as u64
            || (b as u64 * got < 64 && acc >> (b as u64 * got) != 0)
        {
            return Err(bad("the block in progress does not fit its parameters"));
        }
        self.core.pairs = count_from(s, "pairs")?;
        self.core.blocks = count_from(s, "blocks")?;
        self.words = count_from(s, "words")?;
        self.core.current = current;
        (self.core.acc, self.core.got) = (acc, got as u32);
        Ok(())
    }

    fn absorb(&mut self, s: &serde_json::Value) -> Result<()> {
        add_counts(
            std::slice::from_mut(&mut self.core.pairs),
            &[count_from(s, "pairs")?],
        )?;
        add_counts(
            std::slice::from_mut(&mut self.core.blocks),
            &[count_from(s, "blocks")?],
        )?;
        add_counts(
            std::slice::from_mut(&mut self.words),
            &[count_from(s, "words")?],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64, for test points.
    fn mix(x: &mut u64) -> u64 {
        *x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *x;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    #[test]
    fn the_grid_finds_every_close_pair_the_brute_force_finds() {
        let mut s = 1u64;
        for (t, points, c, lambda) in [
            (2u32, 4000u64, 32u32, 200.0),
            (3, 3000, 32, 300.0),
            (3, 2000, 20, 50.0),
            (4, 3000, 24, 400.0),
            (5, 2500, 32, 100.0),
            (8, 2000, 32, 300.0),
            (2, 3000, 8, 100.0),
        ] {
            let geo = Geometry::new(t, points, c, lambda);
            let search = Search::plan(&geo);
            assert!(
                search.k > 0 || points < 3000,
                "{t} {points} {c}: {search:?}"
            );
            let mut scratch = Scratch::default();
            for _ in 0..3 {
                let coords: Vec<u32> = (0..points * t as u64)
                    .map(|_| (mix(&mut s) >> (64 - c)) as u32)
                    .collect();
                let fast = count_block(&coords, &geo, search, &mut scratch);
                let slow = count_block(&coords, &geo, Search { k: 0, g: 0 }, &mut scratch);
                assert_eq!(fast, slow, "t={t} n={points} c={c} {geo:?} {search:?}");
                assert!(slow > 0, "t={t}: {geo:?}");
            }
        }
    }

    #[test]
    fn the_radius_gives_the_target_within_the_grid() {
        for (t, points, c) in [
            (2u32, 1u64 << 16, 32u32),
            (3, 1 << 16, 32),
            (8, 1 << 20, 32),
            (3, 1 << 14, 24),
        ] {
            let geo = Geometry::new(t, points, c, 8.0);
            let one = Geometry {
                m: geo.m + 1,
                ..geo
            };
            assert!((geo.lambda() / 8.0).ln().abs() <= (one.lambda() / 8.0).ln().abs());
            assert!(
                (geo.lambda() / 8.0 - 1.0).abs() < 0.01,
                "{geo:?}: {}",
                geo.lambda()
            );
        }
        // A coarse grid: 16-bit coordinates in two dimensions at 2^16 points: m = 2 gives
        // λ = 4.5, m = 3 gives 12.5, nearer 8 in ratio.
        let geo = Geometry::new(2, 1 << 16, 16, 8.0);
        assert_eq!(geo.m, 3, "{geo:?}");
        assert_eq!(geo.p(), ((2 * geo.m - 1) as f64 / 65536.0).powi(2));
    }

    #[test]
    fn coordinates_concatenate_narrow_values() {
        assert_eq!(
            Coords::of(32),
            Coords {
                b: 32,
                parts: 1,
                c: 32
            }
        );
        assert_eq!(
            Coords::of(23),
            Coords {
                b: 23,
                parts: 1,
                c: 23
            }
        );
        assert_eq!(
            Coords::of(16),
            Coords {
                b: 16,
                parts: 2,
                c: 32
            }
        );
        assert_eq!(
            Coords::of(8),
            Coords {
                b: 8,
                parts: 3,
                c: 24
            }
        );
        assert_eq!(
            Coords::of(1),
            Coords {
                b: 1,
                parts: 20,
                c: 20
            }
        );
        // Two 16-bit values a coordinate, the first the high half.
        let mut core = PairBlocks::new(2, 1024, 16, 1.0);
        core.feed(&[0x1234, 0x5678, 0x9abc]);
        assert_eq!(core.current, [0x1234_5678]);
        assert_eq!((core.acc, core.got), (0x9abc, 1));
    }
}
