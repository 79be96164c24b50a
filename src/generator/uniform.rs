//! How words become uniforms: [`UniformMap`], the one documented map from a generator's
//! words to [0, 1) (x/m for an LCG, as TestU01 does; the top bits otherwise), which never
//! returns 1.0.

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
