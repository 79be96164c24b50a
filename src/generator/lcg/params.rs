//! The structure of a linear congruential generator, [`LcgParams`]: validated (m, a, c),
//! valid and derived seeds, and the canonical `lcg:` spec. Plain data with no generator in
//! it, so that the [`Generator`](crate::generator::Generator) trait can speak of it and the
//! exact theory can use it without building anything.

use crate::theory::gcd;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// The structure of an LCG: x ← (a·x + c) mod m, with 2 ≤ m ≤ 2^64, a < m, c < m.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct LcgParams {
    /// The modulus, 2 ≤ m ≤ 2^64.
    pub m: u128,
    /// The multiplier, 0 < a < m.
    pub a: u64,
    /// The increment, c < m (0 for a multiplicative generator).
    pub c: u64,
}

/// 2^64 as a modulus.
pub const TWO_POW_64: u128 = 1 << 64;

impl LcgParams {
    /// Validate and build; `what` names the input in error messages (e.g. `lcg`).
    pub fn new(m: u128, a: u128, c: u128, what: &str) -> Result<Self> {
        if !(2..=TWO_POW_64).contains(&m) {
            return Err(Error::invalid(
                format!("{what}: m"),
                format!("the modulus must be in 2..=2^64, got {m}"),
            ));
        }
        if a == 0 || a >= m {
            return Err(Error::invalid(
                format!("{what}: a"),
                format!("the multiplier must be in 1..m (m = {m}), got {a}"),
            ));
        }
        if c >= m {
            return Err(Error::invalid(
                format!("{what}: c"),
                format!("the increment must be below m = {m}, got {c}"),
            ));
        }
        Ok(LcgParams {
            m,
            a: a as u64,
            c: c as u64,
        })
    }

    /// The smallest and largest word the generator can output: 1..m−1 for a multiplicative
    /// generator (0 is its fixed point), 0..m−1 otherwise.
    pub fn word_range(&self) -> (u64, u64) {
        let lo = if self.c == 0 { 1 } else { 0 };
        (lo, (self.m - 1) as u64)
    }

    /// Bits needed for the largest word (31 for MINSTD and RANDU).
    pub fn bits(&self) -> u32 {
        128 - (self.m - 1).leading_zeros()
    }

    /// Check that `seed` is a valid starting state: below m, and nonzero for a multiplicative
    /// generator (0 is a fixed point: every output would be 0).
    pub fn check_seed(&self, seed: u64, what: &str) -> Result<u64> {
        if seed as u128 >= self.m {
            return Err(Error::invalid(
                format!("{what}: seed"),
                format!("must be below the modulus {}, got {seed}", self.m),
            ));
        }
        if self.c == 0 && seed == 0 {
            return Err(Error::invalid(
                format!("{what}: seed"),
                "0 is the fixed point of a multiplicative LCG (c = 0): use a seed in 1..m",
            ));
        }
        Ok(seed)
    }

    /// Map an arbitrary 64-bit value (a derived per-check seed) to a good starting state:
    /// uniform over 0..m for c ≠ 0; for c = 0 over 1..m, moved up to the next value coprime
    /// to m so that the stream runs on a longest orbit (an even seed of RANDU would halve the
    /// period, and worse).
    pub fn reduce_seed(&self, h: u64) -> u64 {
        if self.c != 0 {
            return (h as u128 % self.m) as u64;
        }
        let span = self.m - 1;
        let mut s = 1 + (h as u128 % span);
        while gcd(s, self.m) != 1 {
            s = if s + 1 >= self.m { 1 } else { s + 1 };
        }
        s as u64
    }

    /// The canonical spec `lcg:m=…,a=…,c=…`, every number in its shortest exact form
    /// ([`pretty_modulus`]: `2^32`, `2^31-1`, `69069`, `2^63`).
    pub fn spec(&self) -> String {
        format!(
            "lcg:m={},a={},c={}",
            pretty_modulus(self.m),
            pretty_modulus(self.a as u128),
            pretty_modulus(self.c as u128)
        )
    }
}

/// The shortest exact text for `v` in the spec grammar's number syntax: decimal, `2^k`,
/// `2^k-d` or `2^k+d` (with 2^k the power of two just below or just above `v`), decimal
/// when it is not longer. `2^31-1` and `2^32` are shorter than their decimals; `2` is not
/// written `2^2-2` (it used to be: every m within 2^10 below a power of two was), nor 65539
/// `2^16+3`. The text parses back to `v` (a property test in `tests/generators.rs`).
pub fn pretty_modulus(v: u128) -> String {
    let decimal = v.to_string();
    if v < 2 {
        return decimal;
    }
    let k = 127 - v.leading_zeros();
    let below = 1u128 << k;
    let mut candidates = vec![if v == below {
        format!("2^{k}")
    } else {
        format!("2^{k}+{}", v - below)
    }];
    if k < 127 && v != below {
        candidates.push(format!("2^{}-{}", k + 1, (below << 1) - v));
    }
    candidates
        .into_iter()
        .filter(|c| c.len() < decimal.len())
        .min_by_key(String::len)
        .unwrap_or(decimal)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_take_their_shortest_exact_form() {
        // Before: 2 was `2^2-2`, 1000 `2^10-24`, 1020 `2^10-4`.
        for (v, text) in [
            (0u128, "0"),
            (1, "1"),
            (2, "2"),
            (1000, "1000"),
            (1020, "1020"),
            (65539, "65539"),
            (69069, "69069"),
            (1 << 31, "2^31"),
            ((1 << 31) - 1, "2^31-1"),
            (1 << 32, "2^32"),
            ((1 << 64) - 59, "2^64-59"),
            (1 << 63, "2^63"),
            ((1 << 40) + 5, "2^40+5"),
            (1_000_000_007, "1000000007"),
            (1 << 64, "2^64"),
        ] {
            assert_eq!(pretty_modulus(v), text, "{v}");
        }
    }
}
