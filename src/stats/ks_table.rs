//! A tabulated correction to the Pelz–Good expansion of the two-sided KS distribution, for
//! the central regime at large n, where the exact recursion costs milliseconds.
//!
//! # Why
//! Pelz & Good's expansion of P(√n·D_n ≤ x) to n^(−3/2) leaves a remainder of order 1/n²
//! (4.7e-11 at n = 10^5, 2.5e-8 at n = 10^3 near the centre) — too large for the 1e-12
//! target — while the exact recursion costs O(n^1.5) (0.6 s at n = 10^5). The remainder
//! itself is smooth: written as G(x, s) = (ln P_exact − ln P_PG)·n² with s = 1/√n, it varies
//! slowly in both x and s (e.g. at x = 1, G = −0.03467 at n = 1000 and −0.03548 at
//! n = 8000, smooth from one n to the next to 1e-9). So G is tabulated: per x panel, a
//! Chebyshev series in x for each coefficient of a degree-4 polynomial in s, fitted by
//! weighted least squares to the exact recursion at 9–10 values of n (`examples/ks_table.rs`
//! generates `ks_table/data.rs`). Only the small tail's log is corrected (the cdf below the
//! median of H, the sf above it); the other tail follows as ln(1 − p).
//!
//! # Accuracy and regime
//! The error in ln P is the error of G divided by n², so the demand on G falls as 1/n²:
//! 1e-7 at n = 10^3, 1e-3 at n = 10^5. The fit is extrapolated in s towards 0 (n → ∞),
//! where G tends to the next expansion coefficient; beyond the sampled n the error only
//! shrinks (÷ n²). Measured against the exact recursion and `ks_two_sided.csv`: see the
//! tests (`tests/ks.rs`) and `cargo bench --bench ks_accuracy`.
//!
//! Cost: one Pelz–Good evaluation (~1 µs) and ≤ 5 Chebyshev sums of ≤ 28 terms.

#[allow(clippy::unreadable_literal)]
mod data;
mod evaluate;

pub use evaluate::{covers, domain, ln_tails};

/// One x panel: G(x, s) = Σ_p (s/s_max)^p Σ_q coef[p·nx + q]·T_q(t), t ∈ [−1, 1] the
/// panel's x rescaled. Defined in the module root because the generated `data.rs` names it
/// `super::Panel`; `evaluate.rs` sums it.
pub(crate) struct Panel {
    pub(crate) x_lo: f64,
    pub(crate) x_hi: f64,
    /// The corrected tail: the sf (true) or the cdf.
    pub(crate) sf: bool,
    /// Smallest n the panel was fitted (and may be used) for.
    pub(crate) n_min: u64,
    /// 1/√n_min: the scale of the polynomial variable.
    pub(crate) s_max: f64,
    pub(crate) nx: usize,
    pub(crate) coef: &'static [f64],
}
