//! Hot loops compiled twice: for the portable x86-64 baseline (SSE2) and with AVX2 and FMA,
//! the second chosen at run time on CPUs that have them ([`vectorized`]).
//!
//! Why: the warps, azimuths, cell searches and PIT values of a sampler test are branch-free
//! polynomial loops that the compiler vectorizes two lanes wide on the baseline target and four
//! wide with AVX2 (which also brings SSE4.1's rounding instructions, missing from the
//! baseline). A binary built for the baseline still runs everywhere. The dispatch is the
//! `pulp` crate's (a well-kept, safe wrapper: the crate itself keeps `unsafe_code = "forbid"`).
//!
//! Accuracy: none is traded. Rust never fuses a multiplication and an addition on its own (no
//! contraction without fast-math flags), so enabling FMA changes no rounding; an explicit
//! `mul_add` is exact either way; square roots and divisions are correctly rounded at every
//! width; the vectorizer does not reorder floating-point sums. Every value the wide version
//! computes is the baseline's, bit for bit: the `wide_*` unit tests of `sampler::core`,
//! `sampler::domain`, `sampler::chi2`, `sampler::ks` and the streaming checks `check::stream::{weight, bitcount, rank}` and the rank `check::linear` compare each dispatched loop with the
//! same loop called directly (so built for the baseline); they mean most in an optimized
//! build, where the loops are vectorized, and `.ci/run` also runs them with `--release`.

use std::sync::OnceLock;

/// The instruction sets detected on this CPU (once).
fn arch() -> pulp::Arch {
    static ARCH: OnceLock<pulp::Arch> = OnceLock::new();
    *ARCH.get_or_init(pulp::Arch::new)
}

/// Run `op` ([`pulp::WithSimd`]) compiled with the widest instruction set `pulp` finds on this
/// CPU (AVX2 and FMA on x86-64 where present). `op.with_simd` should be `#[inline(always)]`
/// and call the loop by name (an `#[inline(always)]` function, not a closure or a generic
/// function value, which the compiler need not inline): the loop is then inlined into a
/// function that enables those features, so it and what it inlines are compiled for them.
/// Calls it makes through a pointer or a `dyn` are not: wrap the callee's own loop.
#[inline(always)]
pub fn vectorized<Op: pulp::WithSimd>(op: Op) -> Op::Output {
    arch().dispatch(op)
}
