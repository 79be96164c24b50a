//! How a generator is seeded: [`Seed`], an exact seed that is validated or a derived value
//! that is mapped into the generator's valid seeds.

/// How a generator is seeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seed {
    /// Exactly this seed, validated (an LCG seed must be below m, and nonzero when c = 0).
    Exact(u64),
    /// A derived 64-bit value (e.g. from the run seed and a check id), mapped into the
    /// generator's valid seeds (see [`LcgParams::reduce_seed`](super::LcgParams::reduce_seed)).
    Derived(u64),
}
