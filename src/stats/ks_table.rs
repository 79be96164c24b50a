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

use crate::stats::kernels::ln_one_minus_exp;
use crate::stats::ks::method;

#[allow(clippy::unreadable_literal)]
mod data;

/// One x panel: G(x, s) = Σ_p (s/s_max)^p Σ_q coef[p·nx + q]·T_q(t), t ∈ [−1, 1] the
/// panel's x rescaled.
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

/// The panel covering (n, x), if any.
fn panel(n: u64, x: f64) -> Option<&'static Panel> {
    data::PANELS
        .iter()
        .find(|p| p.x_lo <= x && x < p.x_hi && n >= p.n_min)
}

/// The covered domain, panel by panel: (x_lo, x_hi, n_min) with x = √n·d ∈ [x_lo, x_hi)
/// for every n ≥ n_min.
pub fn domain() -> Vec<(f64, f64, u64)> {
    data::PANELS
        .iter()
        .map(|p| (p.x_lo, p.x_hi, p.n_min))
        .collect()
}

/// Whether the table covers (n, d).
pub fn covers(n: u64, d: f64) -> bool {
    panel(n, (n as f64).sqrt() * d).is_some()
}

/// Σ_q c_q T_q(t) by Clenshaw's recurrence.
fn clenshaw(c: &[f64], t: f64) -> f64 {
    let (mut b1, mut b2) = (0.0, 0.0);
    for &cq in c.iter().skip(1).rev() {
        let b0 = 2.0 * t * b1 - b2 + cq;
        b2 = b1;
        b1 = b0;
    }
    t * b1 - b2 + c[0]
}

/// The tabulated remainder G(x, s) = (ln P_exact − ln P_PG)·n² of the panel's tail.
fn remainder(p: &Panel, n: u64, x: f64) -> f64 {
    let t = (2.0 * x - (p.x_lo + p.x_hi)) / (p.x_hi - p.x_lo);
    let u = 1.0 / (n as f64).sqrt() / p.s_max;
    p.coef
        .chunks(p.nx)
        .rev()
        .fold(0.0, |acc, c| acc * u + clenshaw(c, t))
}

/// (ln P(D_n ≤ d), ln P(D_n ≥ d)) from Pelz–Good plus the tabulated remainder, where the
/// table covers (n, d); `None` elsewhere.
pub fn ln_tails(n: u64, d: f64) -> Option<(f64, f64)> {
    let x = (n as f64).sqrt() * d;
    let p = panel(n, x)?;
    let g = remainder(p, n, x) / (n as f64 * n as f64);
    let (lc, ls) = method::pelz_good(n, d);
    Some(if p.sf {
        let ls = (ls + g).min(0.0);
        (ln_one_minus_exp(ls), ls)
    } else {
        let lc = (lc + g).min(0.0);
        (lc, ln_one_minus_exp(lc))
    })
}
