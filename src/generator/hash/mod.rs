//! The integer hashes renderers draw their random numbers from, one row each ([`HASHES`]),
//! and the source that evaluates one the way a renderer calls it ([`source`]).
//!
//! A GPU path tracer rarely runs one long stream: each pixel hashes its coordinates and the
//! frame index. The rows are the hashes of Jarzynski and Olano, "Hash Functions for GPU
//! Rendering" (JCGT 9(3), 2020) that renderers use, written from their published definitions
//! (see each module); `fixtures/scripts/hash_known_answers.py` computes the known answers
//! the tests hold them to, independently, from the same definitions.
//!
//! A hash takes 1 to 4 words and gives 1 to 4 words ([`HashInfo::inputs`],
//! [`HashInfo::outputs`]). How a raster's (x, y, frame) become its inputs is fixed here, in
//! [`Hash::at_pixel`], and stated in `list` and the README.

pub mod mix;
pub mod pcg;
pub mod source;
pub mod weak;

use crate::{Error, Result};

/// One built-in hash.
#[derive(Debug)]
pub struct HashInfo {
    /// The name in `hash:NAME` (`tea` takes its rounds as a suffix: `tea4`).
    pub name: &'static str,
    /// One line for `list`.
    pub description: &'static str,
    /// Words in.
    pub inputs: u8,
    /// Words out per evaluation.
    pub outputs: u8,
    /// Bits of each output word (32, the trig hash's 24).
    pub bits: u32,
    /// The function: inputs (unused ones 0) and TEA's rounds in, outputs (unused ones 0) out.
    pub eval: fn([u32; 4], u32) -> [u32; 4],
}

/// Every built-in hash, in the order `list` shows them.
pub const HASHES: &[HashInfo] = &[
    HashInfo {
        name: "pcg",
        description: "pcg_hash: one PCG step and its RXS-M-XS output (O'Neill; Jarzynski–Olano's `pcg`)",
        inputs: 1,
        outputs: 1,
        bits: 32,
        eval: |v, _| [pcg::pcg_hash(v[0]), 0, 0, 0],
    },
    HashInfo {
        name: "pcg2d",
        description: "Jarzynski–Olano pcg2d, 2 words in, 2 out",
        inputs: 2,
        outputs: 2,
        bits: 32,
        eval: |v, _| {
            let [x, y] = pcg::pcg2d(v[0], v[1]);
            [x, y, 0, 0]
        },
    },
    HashInfo {
        name: "pcg3d",
        description: "Jarzynski–Olano pcg3d, 3 words in, 3 out",
        inputs: 3,
        outputs: 3,
        bits: 32,
        eval: |v, _| {
            let [x, y, z] = pcg::pcg3d([v[0], v[1], v[2]]);
            [x, y, z, 0]
        },
    },
    HashInfo {
        name: "pcg4d",
        description: "Jarzynski–Olano pcg4d, 4 words in, 4 out",
        inputs: 4,
        outputs: 4,
        bits: 32,
        eval: |v, _| pcg::pcg4d(v),
    },
    HashInfo {
        name: "xxhash32",
        description: "xxHash32 of one word (Collet), seed 0",
        inputs: 1,
        outputs: 1,
        bits: 32,
        eval: |v, _| [mix::xxhash32(v[0]), 0, 0, 0],
    },
    HashInfo {
        name: "fmix32",
        description: "MurmurHash3's 32-bit finaliser (Appleby)",
        inputs: 1,
        outputs: 1,
        bits: 32,
        eval: |v, _| [mix::fmix32(v[0]), 0, 0, 0],
    },
    HashInfo {
        name: "wang",
        description: "Thomas Wang's 32-bit integer hash",
        inputs: 1,
        outputs: 1,
        bits: 32,
        eval: |v, _| [mix::wang(v[0]), 0, 0, 0],
    },
    HashInfo {
        name: "tea",
        description: "TEA cut to K rounds, all-zero key (Zafar et al. 2010): teaK, 2 ≤ K ≤ 64, 2 words in, 2 out",
        inputs: 2,
        outputs: 2,
        bits: 32,
        eval: |v, rounds| {
            let [x, y] = weak::tea(rounds, [v[0], v[1]]);
            [x, y, 0, 0]
        },
    },
    HashInfo {
        name: "iqint1",
        description: "Quilez's integer hash I (after Hugo Elias)",
        inputs: 1,
        outputs: 1,
        bits: 32,
        eval: |v, _| [mix::iqint1(v[0]), 0, 0, 0],
    },
    HashInfo {
        name: "iqint3",
        description: "Quilez's integer hash III, 2 words in, 1 out",
        inputs: 2,
        outputs: 1,
        bits: 32,
        eval: |v, _| [mix::iqint3(v[0], v[1]), 0, 0, 0],
    },
    HashInfo {
        name: "oaat",
        description: "Jenkins' one-at-a-time hash of the word's 4 bytes",
        inputs: 1,
        outputs: 1,
        bits: 32,
        eval: |v, _| [mix::one_at_a_time(v[0]), 0, 0, 0],
    },
    HashInfo {
        name: "lcg",
        description: "the LCG p·1664525 + 1013904223 as a hash, nested on a raster (known bad)",
        inputs: 1,
        outputs: 1,
        bits: 32,
        eval: |v, _| [weak::lcg(v[0]), 0, 0, 0],
    },
    HashInfo {
        name: "trig",
        description: "fract(sin(dot(p, (12.9898, 78.233)))·43758.5453) in float32, 24-bit words (known bad)",
        inputs: 2,
        outputs: 1,
        bits: weak::TRIG_BITS,
        eval: |v, _| [weak::trig(v[0] as f32, v[1] as f32), 0, 0, 0],
    },
];

/// The TEA rounds accepted (`tea2` … `tea64`).
pub const TEA_ROUNDS: std::ops::RangeInclusive<u32> = 2..=64;

/// A hash as a spec names it: its row, and TEA's rounds.
#[derive(Debug, Clone, Copy)]
pub struct Hash {
    info: &'static HashInfo,
    rounds: u32,
}

impl PartialEq for Hash {
    fn eq(&self, other: &Self) -> bool {
        self.info.name == other.info.name && self.rounds == other.rounds
    }
}

impl Eq for Hash {}

impl Hash {
    /// The hash named `name` (`pcg3d`, `tea4`); an unknown name lists the known ones.
    pub fn parse(name: &str) -> Result<Self> {
        let name = name.trim();
        if let Some(k) = name.strip_prefix("tea") {
            let rounds: u32 = k.parse().map_err(|_| {
                Error::invalid(
                    format!("hash `{name}`"),
                    "TEA takes its rounds as a suffix: tea2 … tea64 (Jarzynski–Olano test tea2–tea5)",
                )
            })?;
            if !TEA_ROUNDS.contains(&rounds) {
                return Err(Error::invalid(
                    format!("hash `{name}`"),
                    format!("TEA's rounds must be in 2..=64, got {rounds}"),
                ));
            }
            return Ok(Hash {
                info: find("tea").expect("tea is a row"),
                rounds,
            });
        }
        match find(name) {
            Some(info) => Ok(Hash { info, rounds: 0 }),
            None => Err(Error::unknown(
                "hash",
                name,
                HASHES
                    .iter()
                    .map(|h| if h.name == "tea" { "tea4" } else { h.name }),
            )),
        }
    }

    /// Its row.
    pub fn info(&self) -> &'static HashInfo {
        self.info
    }

    /// The name that rebuilds it (`pcg3d`, `tea4`).
    pub fn name(&self) -> String {
        if self.info.name == "tea" {
            format!("tea{}", self.rounds)
        } else {
            self.info.name.to_string()
        }
    }

    /// The hash of `inputs` (unused components 0).
    #[inline]
    pub fn eval(&self, inputs: [u32; 4]) -> [u32; 4] {
        (self.info.eval)(inputs, self.rounds)
    }

    /// The hash of a counter value k: inputs (k, 0, 0, 0).
    #[inline]
    pub fn at_counter(&self, k: u32) -> [u32; 4] {
        self.eval([k, 0, 0, 0])
    }

    /// h(y + h(f)): what a 1-word hash adds to x on row y of frame f.
    #[inline]
    pub fn row_offset(&self, y: u32, f: u32) -> u32 {
        let h = |v: u32| self.eval([v, 0, 0, 0])[0];
        h(y.wrapping_add(h(f)))
    }

    /// The hash at pixel (x, y) of frame f of a raster `height` rows high, as a renderer
    /// calls it: a 1-word hash nested, h(x + h(y + h(f))) (Jarzynski and Olano's way of
    /// giving a 1-D hash more inputs); a 2-word hash on (x, y + height·f), frames stacked as
    /// further rows; a 3-word hash on (x, y, f); a 4-word hash on (x, y, f, 0). Modulo 2^32.
    #[inline]
    pub fn at_pixel(&self, x: u32, y: u32, f: u32, height: u32) -> [u32; 4] {
        match self.info.inputs {
            1 => self.eval([x.wrapping_add(self.row_offset(y, f)), 0, 0, 0]),
            2 => self.eval([x, y.wrapping_add(height.wrapping_mul(f)), 0, 0]),
            _ => self.eval([x, y, f, 0]),
        }
    }
}

/// The row named `name`.
pub fn find(name: &str) -> Option<&'static HashInfo> {
    HASHES.iter().find(|h| h.name == name)
}

/// How a raster's pixels become a hash's inputs, for listings.
pub const RASTER_INPUTS: &str = "1-word hashes nested h(x + h(y + h(f))); 2-word hashes on \
                                 (x, y + H·f); 3-word on (x, y, f); 4-word on (x, y, f, 0)";
