//! Poisson and binomial tails (for birthday-spacings, collision and other counting tests),
//! with their logarithms, and the p-value convention for a discrete statistic.
//!
//! # The p-value of an observed count
//! For a count K with observed value k the two one-sided p-values are
//! * upper: `P(K ≥ k)` — small when there are too *many* (collisions, repeats);
//! * lower: `P(K ≤ k)` — small when there are too *few*.
//!
//! Both include the atom P(K = k), so each is conservative: under the null
//! `P(upper ≤ α) ≤ α` and `P(lower ≤ α) ≤ α` for every α. They do **not** add up to 1 but to
//! `1 + P(K = k)`. [`poisson_pvalue`] and [`binomial_pvalue`] return a [`PValue`] whose
//! `ln_p()` is ln P(K ≥ k) (the p reported, as TestU01 reports it for birthday spacings)
//! and whose `ln_one_minus_p()` is ln P(K ≤ k) — the *lower-tail p-value*, not 1 − p
//! (built by [`PValue::from_discrete_tails`], so a report writes it as `log10_p_lower`).
//! That is what makes a verdict on both tails right: `Bands::classify` judges
//! min(P(K ≥ k), P(K ≤ k)). Using the complement 1 − p = P(K ≤ k − 1) as the lower tail
//! would be wrong: observing k = 0 would give 1 − p = 0, a "failure", however likely 0 is.
//!
//! # Methods
//! * Poisson: `P(K ≥ k) = P(k, λ)` and `P(K ≤ k) = Q(k + 1, λ)`, the regularized incomplete
//!   gamma ratios of [`crate::stats::special`] (Temme / series / continued fraction, each
//!   tail directly): ~1e-13 relative where ≥ 1e-300, and finite logs far beyond
//!   (λ = 27, k = 10^6: ln P(K ≥ k) = −1.17e7).
//! * Binomial: direct sums of the pmf outwards from k, each term from the previous by the
//!   ratio `(n−j)/(j+1)·p/q` and re-anchored every 256 terms; the pmf by Loader's
//!   saddle-point form (`stirling_error` and the deviance `bd0`, with k − np carried exactly),
//!   so no large terms cancel. The tail on the far side of the mode is summed directly (its
//!   terms decrease), the other is its complement (≥ ~0.4, so the complement loses ≤ 1 bit).
//!   Cost: O(√(npq)) terms near the mode, a few in the tails; n·p·(1 − p) above
//!   [`BINOMIAL_MAX_VARIANCE`] is refused rather than summed for seconds.

use crate::error::{Error, Result};
use crate::stats::PValue;
use crate::stats::kernels::{bd0_diff, ln_one_minus_exp};
use crate::stats::special::{ln_gamma_pq, stirling_error};
use std::f64::consts::PI;

fn check_lambda(lambda: f64) -> Result<()> {
    if lambda.is_finite() && lambda >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            "poisson: lambda",
            format!("must be finite and ≥ 0, got {lambda}"),
        ))
    }
}

/// (ln P(K ≥ k), ln P(K ≤ k)) for K ~ Poisson(λ).
pub fn poisson_ln_tails(lambda: f64, k: u64) -> Result<(f64, f64)> {
    check_lambda(lambda)?;
    let kf = k as f64;
    let ln_sf = if k == 0 {
        0.0
    } else if lambda == 0.0 {
        f64::NEG_INFINITY
    } else {
        ln_gamma_pq(kf, lambda).0
    };
    let ln_cdf = if lambda == 0.0 {
        0.0
    } else {
        ln_gamma_pq(kf + 1.0, lambda).1
    };
    Ok((ln_sf, ln_cdf))
}

/// P(K ≥ k) for K ~ Poisson(λ), λ ≥ 0 (λ = 0 is the point mass at 0).
pub fn poisson_sf(lambda: f64, k: u64) -> Result<f64> {
    Ok(poisson_ln_tails(lambda, k)?.0.exp())
}

/// P(K ≤ k) for K ~ Poisson(λ).
pub fn poisson_cdf(lambda: f64, k: u64) -> Result<f64> {
    Ok(poisson_ln_tails(lambda, k)?.1.exp())
}

/// ln P(K ≥ k), finite far below the double range.
pub fn poisson_ln_sf(lambda: f64, k: u64) -> Result<f64> {
    Ok(poisson_ln_tails(lambda, k)?.0)
}

/// ln P(K ≤ k).
pub fn poisson_ln_cdf(lambda: f64, k: u64) -> Result<f64> {
    Ok(poisson_ln_tails(lambda, k)?.1)
}

/// The p-value of an observed Poisson count k (see the module docs):
/// `ln_p()` = ln P(K ≥ k), `ln_one_minus_p()` = ln P(K ≤ k), both conservative.
pub fn poisson_pvalue(lambda: f64, k: u64) -> Result<PValue> {
    let (sf, cdf) = poisson_ln_tails(lambda, k)?;
    Ok(PValue::from_discrete_tails(sf, cdf))
}

/// Largest n·p·(1 − p) the binomial sums accept: about 8.6·√(npq) ≈ 9e5 terms there (a few
/// ms); beyond it, use the Poisson or normal limit deliberately.
pub const BINOMIAL_MAX_VARIANCE: f64 = 1e10;

fn check_binomial(n: u64, p: f64) -> Result<()> {
    if !(0.0..=1.0).contains(&p) {
        return Err(Error::invalid(
            "binomial: p",
            format!("must be in [0, 1], got {p}"),
        ));
    }
    if n > (1u64 << 53) {
        return Err(Error::invalid(
            "binomial: n",
            format!("must be at most 2^53, got {n}"),
        ));
    }
    let var = n as f64 * p * (1.0 - p);
    if var > BINOMIAL_MAX_VARIANCE {
        return Err(Error::invalid(
            "binomial: n·p·(1−p)",
            format!(
                "is {var:e}, above the supported {BINOMIAL_MAX_VARIANCE:e}; use a normal or Poisson limit"
            ),
        ));
    }
    Ok(())
}

/// ln P(K = k) for K ~ Binomial(n, p), 0 < p < 1 (Loader's saddle-point form).
fn binomial_ln_pmf(n: u64, p: f64, k: u64) -> f64 {
    let (nf, kf) = (n as f64, k as f64);
    if k == 0 {
        return nf * (-p).ln_1p();
    }
    if k == n {
        return nf * p.ln();
    }
    // np exactly as hi + lo, so that k − np is accurate near the mode.
    let np = nf * p;
    let np_lo = nf.mul_add(p, -np);
    let d = (kf - np) - np_lo; // k − np
    let nq = nf - np - np_lo;
    let mf = (n - k) as f64;
    stirling_error(nf)
        - stirling_error(kf)
        - stirling_error(mf)
        - bd0_diff(kf, np, d)
        - bd0_diff(mf, nq, -d)
        + 0.5 * (nf / (2.0 * PI * kf * mf)).ln()
}

/// ln Σ_{j from k outwards} P(K = j): `up` sums j = k, k+1, …, n; otherwise j = k, k−1, …, 0.
fn binomial_ln_sum(n: u64, p: f64, k: u64, up: bool) -> f64 {
    let rho = p / (1.0 - p);
    let ln0 = binomial_ln_pmf(n, p, k);
    let mut sum = 1.0;
    let mut r = 1.0;
    let mut j = k;
    let mut steps = 0u32;
    loop {
        if up {
            if j == n {
                break;
            }
            r *= (n - j) as f64 / (j + 1) as f64 * rho;
            j += 1;
        } else {
            if j == 0 {
                break;
            }
            r *= j as f64 / ((n - j + 1) as f64 * rho);
            j -= 1;
        }
        steps += 1;
        if steps.is_multiple_of(256) {
            r = (binomial_ln_pmf(n, p, j) - ln0).exp();
        }
        sum += r;
        if r <= 1e-17 * sum {
            break;
        }
    }
    ln0 + sum.ln()
}

/// (ln P(K ≥ k), ln P(K ≤ k)) for K ~ Binomial(n, p).
pub fn binomial_ln_tails(n: u64, p: f64, k: u64) -> Result<(f64, f64)> {
    check_binomial(n, p)?;
    let ln_sf = binomial_ln_upper(n, p, k);
    let ln_cdf = if k >= n || p == 0.0 {
        0.0
    } else if p == 1.0 {
        f64::NEG_INFINITY
    } else if (k as f64) < mode(n, p) {
        // P(K ≤ k) directly: it is the small side.
        binomial_ln_sum(n, p, k, false)
    } else {
        ln_one_minus_exp(binomial_ln_sum(n, p, k + 1, true))
    };
    Ok((ln_sf, ln_cdf))
}

fn mode(n: u64, p: f64) -> f64 {
    ((n as f64 + 1.0) * p).floor()
}

/// ln P(K ≥ k) (no validation).
fn binomial_ln_upper(n: u64, p: f64, k: u64) -> f64 {
    if k == 0 {
        return 0.0;
    }
    if k > n || p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return 0.0;
    }
    if k as f64 > mode(n, p) {
        binomial_ln_sum(n, p, k, true)
    } else {
        ln_one_minus_exp(binomial_ln_sum(n, p, k - 1, false))
    }
}

/// P(K ≥ k) for K ~ Binomial(n, p), p in [0, 1].
pub fn binomial_sf(n: u64, p: f64, k: u64) -> Result<f64> {
    Ok(binomial_ln_tails(n, p, k)?.0.exp())
}

/// P(K ≤ k) for K ~ Binomial(n, p).
pub fn binomial_cdf(n: u64, p: f64, k: u64) -> Result<f64> {
    Ok(binomial_ln_tails(n, p, k)?.1.exp())
}

/// ln P(K ≥ k), finite far below the double range.
pub fn binomial_ln_sf(n: u64, p: f64, k: u64) -> Result<f64> {
    Ok(binomial_ln_tails(n, p, k)?.0)
}

/// ln P(K ≤ k).
pub fn binomial_ln_cdf(n: u64, p: f64, k: u64) -> Result<f64> {
    Ok(binomial_ln_tails(n, p, k)?.1)
}

/// The p-value of an observed binomial count k (see the module docs):
/// `ln_p()` = ln P(K ≥ k), `ln_one_minus_p()` = ln P(K ≤ k), both conservative.
pub fn binomial_pvalue(n: u64, p: f64, k: u64) -> Result<PValue> {
    let (sf, cdf) = binomial_ln_tails(n, p, k)?;
    Ok(PValue::from_discrete_tails(sf, cdf))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degenerate_and_invalid() {
        assert_eq!(poisson_sf(0.0, 0).unwrap(), 1.0);
        assert_eq!(poisson_sf(0.0, 1).unwrap(), 0.0);
        assert_eq!(poisson_cdf(0.0, 0).unwrap(), 1.0);
        assert!(poisson_sf(-1.0, 1).is_err() && poisson_sf(f64::NAN, 1).is_err());
        assert_eq!(binomial_sf(10, 0.0, 1).unwrap(), 0.0);
        assert_eq!(binomial_cdf(10, 1.0, 9).unwrap(), 0.0);
        assert_eq!(binomial_sf(10, 1.0, 10).unwrap(), 1.0);
        assert_eq!(binomial_sf(10, 0.3, 11).unwrap(), 0.0);
        assert_eq!(binomial_cdf(10, 0.3, 10).unwrap(), 1.0);
        assert!(binomial_sf(10, 1.5, 1).is_err() && binomial_sf(10, f64::NAN, 1).is_err());
        assert!(binomial_sf(1 << 50, 0.5, 1).is_err());
    }

    #[test]
    fn two_tails_of_an_atom_are_both_conservative() {
        // k = 0 with λ = 0.5: P(K ≤ 0) = e^{−0.5} is large, so no lower-tail alarm.
        let pv = poisson_pvalue(0.5, 0).unwrap();
        assert_eq!(pv.p(), 1.0);
        assert!((pv.one_minus_p() - (-0.5f64).exp()).abs() < 1e-15);
        assert_eq!(
            crate::stats::Bands::default().classify(&pv),
            crate::stats::Band::Pass
        );
    }
}
