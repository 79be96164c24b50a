//! The registry of streaming checks ([`ACCUMULATORS`]): every [`Accumulator`] a progressive run
//! (`run SPEC --until SIZE --accumulators …`) or the `stream-battery` check
//! (`stream-battery:accumulators=…`) can be asked for, by id, and which of them make the
//! default battery ([`super::battery`]).
//!
//! Why a registry: the default battery is the set cheap enough per word to read 2^40 bytes
//! (≈ 8 ns per 64-bit word); the families with a streaming form of their own (random walks,
//! sum collector, gap-16, floating-point frequency, autocorrelation, runs up and down, …) cost
//! more or see defects the default already covers, so they are optional: added to the default
//! (`+gap16`), or chosen alone (`gap16,fpf`), or all at once (`all`).
//!
//! A choice resolves to ids in registry order whatever order it was written in, so two runs
//! asked the same set in different words build the same accumulators in the same order — what
//! a resumed run and a merge of shards compare.

use super::api::Accumulator;
use super::bitcount::BitCount;
use super::frequency::{Frequency, Lane};
use super::rank::{FoldRank, ROWS};
use super::weight::WeightTuples;
use crate::{Error, Result};

/// One registered streaming check.
pub struct Entry {
    /// Its id in a choice (`rank-low1`, `gap16`, …).
    pub id: &'static str,
    /// One line: what it counts and what it sees.
    pub description: &'static str,
    /// Build it for words of `bits` bits (8, 16, 32 or 64); `None` when it has nothing to read
    /// in words that narrow (the low byte of an 8-bit word is the top-16 lane's).
    pub build: fn(u32) -> Option<Box<dyn Accumulator>>,
    /// In the default battery.
    pub default: bool,
}

/// Every streaming check, the default battery's first, in battery order.
pub const ACCUMULATORS: &[Entry] = &[
    Entry {
        id: "rank-low1",
        description: "GF(2) rank of 256×256 matrices of the lowest bit of every word \
                      (PractRand's BRank on Low1): linear recurrences in the low bit",
        build: |bits| Some(Box::new(FoldRank::new(bits, 1, ROWS))),
        default: true,
    },
    Entry {
        id: "rank-low8",
        description: "GF(2) rank of matrices of the low byte of one word in eight (BRank on \
                      Low8): linear recurrences in the low bits",
        build: |bits| Some(Box::new(FoldRank::strided(bits, 8.min(bits), ROWS, 8))),
        default: true,
    },
    Entry {
        id: "weight-tuples",
        description: "Hamming-weight classes of disjoint triples of words, chi-square over 125 \
                      cells (PractRand's DC6 idea)",
        build: |bits| Some(Box::new(WeightTuples::new(bits))),
        default: true,
    },
    Entry {
        id: "frequency-top16",
        description: "frequency of the top 16 bits (all bits of narrower words)",
        build: |bits| Some(Box::new(Frequency::new(bits, Lane::Top))),
        default: true,
    },
    Entry {
        id: "frequency-low8",
        description: "frequency of the low byte (words wider than 8 bits)",
        build: |bits| {
            (bits > 8)
                .then(|| Box::new(Frequency::new(bits, Lane::LowByte)) as Box<dyn Accumulator>)
        },
        default: true,
    },
    Entry {
        id: "bit-count",
        description: "ones in blocks of 2^4 … 2^20 words against Binomial at five scales \
                      (PractRand's BCFN idea)",
        build: |bits| Some(Box::new(BitCount::new(bits))),
        default: true,
    },
    Entry {
        id: "random-walk",
        description: "walks of 1024 ±1 steps over every bit: the H, M, J, R, C statistics of \
                      TestU01's RandomWalk1",
        build: |bits| Some(crate::check::random_walk::accumulator(bits)),
        default: false,
    },
    Entry {
        id: "sum-collector",
        description: "counts of how many uniforms it takes to exceed g = 10 (TestU01's \
                      SumCollector)",
        build: |bits| Some(crate::check::sum_collector::accumulator(bits)),
        default: false,
    },
    Entry {
        id: "gap16",
        description: "gaps between repeats of the top 16 bits, in blocks (gjrand's rda16 / \
                      PractRand's Gap-16)",
        build: |bits| Some(crate::check::gap16::accumulator(bits)),
        default: false,
    },
    Entry {
        id: "fpf",
        description: "exponent and leading mantissa bits of u = word/2^bits (PractRand's FPF)",
        build: |bits| Some(crate::check::fpf::accumulator(bits)),
        default: false,
    },
    Entry {
        id: "autocorrelation",
        description: "bitwise autocorrelation at lags 1 … 32 over every bit, each lag exactly \
                      Binomial (TestU01's AutoCor)",
        build: |bits| Some(crate::check::autocorrelation::accumulator(bits)),
        default: false,
    },
    Entry {
        id: "hwd",
        description: "Hamming-weight dependencies of the bit transitions on the weight classes \
                      of the 8 words before (Blackman–Vigna)",
        build: |bits| Some(crate::check::hwd::accumulator(bits)),
        default: false,
    },
    Entry {
        id: "runs",
        description: "lengths of runs up of whole words, the value after each run thrown away \
                      (Knuth's runs test; 32- and 64-bit words)",
        build: |bits| Some(crate::check::runs::accumulator(bits)),
        default: false,
    },
    Entry {
        id: "close-pairs",
        description: "pairs of points of 3 consecutive words closer than d on the torus, in \
                      blocks of 2^14 points, against Poisson (TestU01's ClosePairs)",
        build: |bits| Some(crate::check::close_pairs::accumulator(bits)),
        default: false,
    },
    Entry {
        id: "weight-distribution",
        description: "how many of 256 consecutive words fall in [0, 1/8), chi-square against \
                      Binomial(256, 1/8) (TestU01's WeightDistrib)",
        build: |bits| Some(crate::check::weight_distribution::accumulator(bits)),
        default: false,
    },
    Entry {
        id: "dft",
        description: "periodogram power of the ±1 bit stream in 16 frequency bands over blocks \
                      of 128 words, exact covariance, χ² (the discrete Fourier test)",
        build: |bits| Some(crate::check::dft::accumulator(bits)),
        default: false,
    },
    Entry {
        id: "birthday64",
        description: "equal pairs among every word read so far, kept on disk (≤ 8 GiB, \
                      decimated as it fills), Poisson; a bijection of the word's width repeats \
                      none (32- and 64-bit words)",
        build: |bits| (bits >= 32).then(|| crate::check::birthday64_stream::accumulator(bits)),
        default: false,
    },
];

/// The entry of `id`, if registered.
pub fn entry(id: &str) -> Option<&'static Entry> {
    ACCUMULATORS.iter().find(|e| e.id == id)
}

/// The default battery's ids, in battery order.
pub fn default_ids() -> Vec<&'static str> {
    ACCUMULATORS
        .iter()
        .filter(|e| e.default)
        .map(|e| e.id)
        .collect()
}

/// Resolve a choice of accumulators, written as items separated by `,` or `/` (the form a
/// check's parameter takes, where `,` separates parameters; several `parts` are joined, as a
/// repeated flag's values): `ID` chooses one, `+ID` adds one to what is chosen so
/// far, `-ID` removes one, `all` chooses every registered one and `default` the default
/// battery's. A choice that opens with `+` or `-` starts from the default battery, one that
/// opens with a bare id or `all` from nothing. The ids in registry order; an error naming
/// `what` and the unknown id, or an empty choice.
pub fn resolve(parts: &[String], what: &str) -> Result<Vec<&'static str>> {
    let items: Vec<&str> = parts
        .iter()
        .flat_map(|p| p.split([',', '/']))
        .map(str::trim)
        .collect();
    let known = || {
        let ids: Vec<&str> = ACCUMULATORS.iter().map(|e| e.id).collect();
        format!("{}, all, default", ids.join(", "))
    };
    if items.is_empty() || items.iter().any(|i| i.is_empty() || *i == "+" || *i == "-") {
        return Err(Error::invalid(
            what,
            format!(
                "`{}` has an empty item: give ID[,ID…] with ids from {}",
                parts.join(","),
                known()
            ),
        ));
    }
    let mut on = vec![false; ACCUMULATORS.len()];
    if items[0].starts_with(['+', '-']) {
        for (o, e) in on.iter_mut().zip(ACCUMULATORS) {
            *o = e.default;
        }
    }
    for item in &items {
        let (add, name) = match item.as_bytes()[0] {
            b'+' => (true, &item[1..]),
            b'-' => (false, &item[1..]),
            _ => (true, *item),
        };
        let select: Vec<bool> = match name {
            "all" => vec![true; ACCUMULATORS.len()],
            "default" => ACCUMULATORS.iter().map(|e| e.default).collect(),
            id => {
                let i = ACCUMULATORS
                    .iter()
                    .position(|e| e.id == id)
                    .ok_or_else(|| {
                        Error::invalid(
                            what,
                            format!("unknown accumulator `{id}`: known are {}", known()),
                        )
                    })?;
                (0..ACCUMULATORS.len()).map(|j| j == i).collect()
            }
        };
        for (o, s) in on.iter_mut().zip(select) {
            if s {
                *o = add;
            }
        }
    }
    let ids: Vec<&'static str> = ACCUMULATORS
        .iter()
        .zip(&on)
        .filter(|(_, o)| **o)
        .map(|(e, _)| e.id)
        .collect();
    if ids.is_empty() {
        return Err(Error::invalid(
            what,
            format!("`{}` chooses no accumulator", parts.join(",")),
        ));
    }
    Ok(ids)
}

/// Build the accumulators of `ids` (registered ids, as [`resolve`] gives) for words of `bits`
/// bits, in that order, leaving out those with nothing to read at that width.
pub fn build(ids: &[&str], bits: u32) -> Vec<Box<dyn Accumulator>> {
    ids.iter()
        .filter_map(|id| entry(id).and_then(|e| (e.build)(bits)))
        .collect()
}

/// Build from ids read back from a report or a saved state: an error naming `what` and an id
/// no longer registered.
pub fn build_named(ids: &[String], bits: u32, what: &str) -> Result<Vec<Box<dyn Accumulator>>> {
    let mut known = Vec::with_capacity(ids.len());
    for id in ids {
        let e = entry(id).ok_or_else(|| {
            Error::invalid(
                what,
                format!("unknown accumulator `{id}` in the recorded choice"),
            )
        })?;
        known.push(e.id);
    }
    Ok(build(&known, bits))
}
