//! The Kolmogorov distribution H(x) = lim_{n→∞} P(√n·D_n ≤ x) = P(sup |B(t)| ≤ x) for a
//! Brownian bridge B.
//!
//! # Method
//! Two convergent series, each used where it converges fastest and where it gives its own
//! tail without cancellation:
//! * below the median [`MEDIAN`] ≈ 0.8276, the Jacobi-theta form of the **cdf**,
//!   `H(x) = √(2π)/x · Σ_{k≥1} exp(−(2k−1)²π²/(8x²))`, evaluated as a log
//!   (`ln(√(2π)/x) − π²/(8x²) + ln(1 + Σ_{k≥2} …)`) so that H(0.01) ≈ 3.2e-5356 has a finite
//!   `ln_cdf`;
//! * above it, the alternating series of the **sf**, `1 − H(x) = 2 Σ_{k≥1} (−1)^(k−1)
//!   exp(−2k²x²)`, likewise kept as a log (`ln 2 − 2x² + ln(1 + …)`).
//!
//! Both loops run until a term no longer changes the sum (at most 6 terms at the median,
//! 1–3 elsewhere), never a fixed count. The other tail is 1 − (this tail) with the tail ≤ ½,
//! so it loses nothing.
//!
//! # Accuracy
//! Measured against every row of `fixtures/reference/kolmogorov_asymptotic.csv` (60-digit
//! references, x from 0.01 to 6): relative error ≤ 4e-15 for x ≥ 0.19 (both tails and
//! their logs). Below, ln H ≈ −π²/(8x²) is large and H is ill-conditioned
//! (x·H'/H ≈ π²/(4x²) ≈ 1000 at x = 0.05), so one rounding of the exponent shows: the error
//! is ≈ 1.1e-16·π²/(4x²) — 2.8e-14 at x = 0.09, 1.1e-13 at x = 0.05 (H ≈ 2e-213) — which is
//! the conditioning of the problem for a double x, not of the method. Cost: ~55 ns per
//! evaluation in release (`benches/ks_accuracy.rs`).
//!
//! # Domain
//! x ≥ 0. For x < 0 (or NaN) the functions return the values at x = 0 (cdf 0, sf 1): H is a
//! distribution function on [0, ∞) and these functions never return NaN. Validate
//! statistics before calling them; the finite-n functions in [`crate::stats::ks`] return an
//! error for an invalid statistic.

use crate::stats::PValue;
use crate::stats::consts::{LN_SQRT_2PI_NEXT_DOWN, PI_SQ};
use crate::{Error, Result};
use std::f64::consts::{LN_2, PI};

/// The median of H: H(MEDIAN) = ½ (root of the 60-digit cdf, 0.82757355518990772…). The
/// two series switch here.
pub const MEDIAN: f64 = 0.827_573_555_189_907_7;

/// Σ_{k ≥ k0} term(k) — with alternating signs (+, −, +, … from k0) when `alternate` —
/// adding terms until one no longer changes the sum: every series here converges faster
/// than geometrically, so the first term below half an ulp of the sum ends it.
#[inline]
fn sum_series(k0: f64, alternate: bool, mut term: impl FnMut(f64) -> f64) -> f64 {
    let mut s = 0.0;
    let mut k = k0;
    let mut sign = 1.0;
    loop {
        let s1 = s + sign * term(k);
        if s1 == s {
            return s;
        }
        s = s1;
        if alternate {
            sign = -sign;
        }
        k += 1.0;
    }
}

/// ln H(x) from the theta series (for 0 < x < MEDIAN).
fn ln_cdf_theta(x: f64) -> f64 {
    let c = PI_SQ / (8.0 * x * x);
    // Σ_{k≥2} exp(−((2k−1)² − 1)·c) = Σ exp(−4k(k−1)·c)
    let s = sum_series(2.0, false, |k| (-4.0 * k * (k - 1.0) * c).exp());
    LN_SQRT_2PI_NEXT_DOWN - x.ln() - c + s.ln_1p()
}

/// ln(1 − H(x)) from the alternating series (for x ≥ MEDIAN).
fn ln_sf_alternating(x: f64) -> f64 {
    let x2 = x * x;
    // 1 + Σ_{k≥2} (−1)^(k−1) exp(−2(k²−1)x²)
    let s = -sum_series(2.0, true, |k| (-2.0 * (k * k - 1.0) * x2).exp());
    LN_2 - 2.0 * x2 + s.ln_1p()
}

/// (ln cdf, ln sf) at x.
fn ln_tails(x: f64) -> (f64, f64) {
    // `!(x > 0)` also catches NaN.
    if x.is_nan() || x <= 0.0 {
        return (f64::NEG_INFINITY, 0.0);
    }
    if x < MEDIAN {
        let lc = ln_cdf_theta(x);
        (lc, (-lc.exp()).ln_1p())
    } else {
        let ls = ln_sf_alternating(x);
        ((-ls.exp()).ln_1p(), ls)
    }
}

/// H(x) = P(sup|B| ≤ x), relative accuracy ~1e-15 (underflows to 0 below x ≈ 0.04; use
/// [`ln_cdf`] there).
pub fn cdf(x: f64) -> f64 {
    ln_tails(x).0.exp()
}

/// 1 − H(x), relative accuracy ~1e-15 (underflows to 0 above x ≈ 19.3; use [`ln_sf`]).
pub fn sf(x: f64) -> f64 {
    ln_tails(x).1.exp()
}

/// ln H(x), finite for every x > 0 (ln H(0.01) ≈ −12332.6).
pub fn ln_cdf(x: f64) -> f64 {
    ln_tails(x).0
}

/// ln(1 − H(x)), finite for every finite x (≈ ln 2 − 2x² for large x).
pub fn ln_sf(x: f64) -> f64 {
    ln_tails(x).1
}

/// The density H'(x) (used by [`quantile`]); 0 for x ≤ 0.
pub fn pdf(x: f64) -> f64 {
    if x.is_nan() || x <= 0.0 {
        return 0.0;
    }
    if x < MEDIAN {
        // d/dx √(2π)/x Σ e^{−c_k/x²} = √(2π) Σ e^{−c_k/x²} (2c_k/x⁴ − 1/x²)
        let x2 = x * x;
        let s = sum_series(1.0, false, |k| {
            let ck = (2.0 * k - 1.0).powi(2) * PI * PI / 8.0;
            (-ck / x2).exp() * (2.0 * ck / (x2 * x2) - 1.0 / x2)
        });
        (2.0 * PI).sqrt() * s
    } else {
        // −d/dx 2Σ(−1)^(k−1) e^{−2k²x²} = 8x Σ (−1)^(k−1) k² e^{−2k²x²}
        let s = sum_series(1.0, true, |k| k * k * (-2.0 * k * k * x * x).exp());
        8.0 * x * s
    }
}

/// The x with H(x) = p, for p ∈ [0, 1] (p = 0 gives 0, p = 1 gives +∞).
///
/// Newton's method on ln H (p ≤ ½) or on ln(1 − H) (p > ½), safeguarded by bisection, so
/// quantiles far in either tail keep full relative accuracy (~1e-15, checked against
/// `fixtures/reference/kolmogorov_asymptotic_quantiles.csv`). Errors for NaN or p outside
/// [0, 1].
pub fn quantile(p: f64) -> Result<f64> {
    quantile_of(p, false, "kolmogorov quantile: p")
}

/// The x with 1 − H(x) = q (the critical value at level q), for q ∈ [0, 1]; accurate for
/// tiny q where 1 − q rounds to 1.
pub fn quantile_sf(q: f64) -> Result<f64> {
    quantile_of(q, true, "kolmogorov quantile_sf: q")
}

/// The x where the cdf (or, with `sf`, the sf) equals t, solved on the log of whichever
/// tail is the smaller there.
fn quantile_of(t: f64, sf: bool, what: &str) -> Result<f64> {
    if !(0.0..=1.0).contains(&t) {
        return Err(Error::invalid(what, format!("must be in [0, 1], got {t}")));
    }
    if t == 0.0 || t == 1.0 {
        // cdf 0 and sf 1 at x = 0; cdf 1 and sf 0 at x = ∞.
        return Ok(if (t == 0.0) == sf { f64::INFINITY } else { 0.0 });
    }
    // The given tail is solved directly while it is the smaller one (the cdf up to ½ itself).
    if t < 0.5 || (t == 0.5 && !sf) {
        Ok(solve(t.ln(), !sf))
    } else {
        Ok(solve((-t).ln_1p(), sf))
    }
}

/// Solve ln(tail(x)) = target, where tail is the cdf (`lower`) or the sf.
fn solve(target: f64, lower: bool) -> f64 {
    let f = |x: f64| {
        let (lc, ls) = ln_tails(x);
        if lower { lc - target } else { ls - target }
    };
    // Bracket: the cdf increases, the sf decreases.
    let (mut lo, mut hi) = (1e-3f64, 1.0f64);
    while (f(hi) < 0.0) == lower {
        hi *= 2.0;
    }
    while (f(lo) > 0.0) == lower && lo > 1e-300 {
        lo *= 0.5;
    }
    // Start from the leading-term inversion.
    let mut x = if lower {
        (PI / (-8.0 * target).sqrt()).clamp(lo, hi)
    } else {
        ((LN_2 - target) / 2.0).sqrt().clamp(lo, hi)
    };
    for _ in 0..100 {
        let (lc, ls) = ln_tails(x);
        let g = if lower { lc - target } else { ls - target };
        if g == 0.0 {
            return x;
        }
        if (g < 0.0) == lower {
            lo = x;
        } else {
            hi = x;
        }
        // d ln cdf/dx = pdf/cdf; d ln sf/dx = −pdf/sf.
        let dens = pdf(x);
        let slope = if lower {
            dens / lc.exp()
        } else {
            -dens / ls.exp()
        };
        let mut next = x - g / slope;
        if !(next > lo && next < hi && slope.is_finite()) {
            next = 0.5 * (lo + hi);
        }
        if (next - x).abs() <= 2.0 * f64::EPSILON * x {
            return next;
        }
        x = next;
    }
    x
}

/// The p-value of a scaled statistic x = √n·D_n under the limiting distribution:
/// p = 1 − H(x) and 1 − p = H(x), each tail computed directly.
pub fn pvalue(x: f64) -> PValue {
    let (lc, ls) = ln_tails(x);
    PValue::from_ln_tails(ls, lc)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_is_half() {
        assert!((cdf(MEDIAN) - 0.5).abs() < 2e-16);
        assert!((sf(MEDIAN) - 0.5).abs() < 2e-16);
    }

    #[test]
    fn edges() {
        assert_eq!(cdf(0.0), 0.0);
        assert_eq!(sf(0.0), 1.0);
        assert_eq!(cdf(-1.0), 0.0);
        assert_eq!(sf(f64::NAN), 1.0);
        assert_eq!(cdf(1e6), 1.0);
        assert!((ln_sf(1e6) - (LN_2 - 2e12)).abs() < 1e-3);
        assert!(quantile(f64::NAN).is_err());
        assert!(quantile(1.5).is_err());
        assert!(quantile_sf(f64::NAN).is_err());
        assert!(quantile_sf(-0.1).is_err());
        assert_eq!(quantile(0.0).unwrap(), 0.0);
        assert_eq!(quantile(1.0).unwrap(), f64::INFINITY);
        assert_eq!(quantile_sf(0.0).unwrap(), f64::INFINITY);
        assert_eq!(quantile_sf(1.0).unwrap(), 0.0);
        // Both ends of the median agree: H(x_½) = ½ whichever tail is given.
        assert!((quantile(0.5).unwrap() - MEDIAN).abs() < 1e-15);
        assert!((quantile_sf(0.5).unwrap() - MEDIAN).abs() < 1e-15);
    }

    #[test]
    fn pdf_matches_difference_quotient() {
        for &x in &[0.3, 0.6, 0.82, 0.83, 1.2, 2.0] {
            let h = 1e-6;
            let num = (cdf(x + h) - cdf(x - h)) / (2.0 * h);
            assert!((num / pdf(x) - 1.0).abs() < 1e-7, "x = {x}");
        }
    }
}
