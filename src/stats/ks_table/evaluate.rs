//! The tabulated correction evaluated: the panel lookup, Clenshaw's sums of the Chebyshev
//! series and the corrected tails (see the parent module for the method and accuracy).

use super::Panel;
use super::data::PANELS;
use crate::stats::kernels::ln_one_minus_exp;
use crate::stats::ks::method;

/// The panel covering (n, x), if any.
fn panel(n: u64, x: f64) -> Option<&'static Panel> {
    PANELS
        .iter()
        .find(|p| p.x_lo <= x && x < p.x_hi && n >= p.n_min)
}

/// The covered domain, panel by panel: (x_lo, x_hi, n_min) with x = √n·d ∈ [x_lo, x_hi)
/// for every n ≥ n_min.
pub fn domain() -> Vec<(f64, f64, u64)> {
    PANELS.iter().map(|p| (p.x_lo, p.x_hi, p.n_min)).collect()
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
