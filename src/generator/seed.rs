//! How a generator is seeded: [`Seed`], an exact seed that is validated or a derived value
//! that is mapped into the generator's valid seeds.

use crate::{Error, Result};

/// How a generator is seeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seed {
    /// Exactly this seed, validated (an LCG seed must be below m, and nonzero when c = 0).
    Exact(u64),
    /// A derived 64-bit value (e.g. from the run seed and a check id), mapped into the
    /// generator's valid seeds (see [`LcgParams::reduce_seed`](super::LcgParams::reduce_seed)).
    Derived(u64),
}

impl Seed {
    /// The seed for a generator that takes `bits`-bit seeds (`what` names it in errors): an
    /// exact seed must fit, a derived one keeps its low `bits` bits.
    pub fn within(self, bits: u32, what: &str) -> Result<u64> {
        match self {
            Seed::Exact(v) if bits < 64 && v >> bits != 0 => Err(Error::invalid(
                format!("{what}: seed"),
                format!("must fit in {bits} bits, got {v}"),
            )),
            Seed::Exact(v) => Ok(v),
            Seed::Derived(h) if bits < 64 => Ok(h & ((1 << bits) - 1)),
            Seed::Derived(h) => Ok(h),
        }
    }
}
