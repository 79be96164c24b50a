//! The chi-square distribution: upper and lower tails with their logarithms, Pearson's
//! statistic, and pooling of sparse cells.
//!
//! For df = ν and statistic x, `sf(ν, x) = Q(ν/2, x/2)` and `cdf(ν, x) = P(ν/2, x/2)`, the
//! regularized incomplete gamma ratios of [`crate::stats::special`] (Temme's uniform
//! expansion for ν ≥ 50 and 0.3 ≲ x/ν ≲ 2.3, the power series of P below, Legendre's
//! continued fraction of Q above; each tail computed directly where it is the smaller one).
//!
//! Domain: any real ν > 0 (not only integers; tested from 1e-6 to 10^9) and x ≥ 0
//! (x = +∞ allowed). NaN, ν ≤ 0, ν = ∞ or x < 0 is an error.
//!
//! Accuracy, measured against every row of `fixtures/reference/chi2_sf.csv` (mpmath at
//! 60 digits; ν from 1 to 10^6, tails down to 1e-66636) and 20 extra points from
//! `fixtures/scripts/chi2_extra_reference.py` (ν from 1e-6 to 10^9): max relative error 2.0e-13 for
//! sf and 1.4e-13 for cdf where the value is ≥ 1e-300 (the rounding of an exponent near
//! −690), ≤ 7e-15 at the extra points, and ~2e-16 relative for the logarithms below the
//! double range. Time: 200–400 ns for both tails (`benches/chi2_accuracy.rs`).

use crate::error::{Error, Result};
use crate::stats::PValue;
use crate::stats::kernels::ln_one_minus_exp;
use crate::stats::special::{ln_gamma_pq, ln_gamma1p};

fn check(df: f64, x: f64) -> Result<()> {
    if !(df > 0.0 && df.is_finite()) {
        return Err(Error::invalid(
            "chi2: df",
            format!("must be finite and > 0, got {df}"),
        ));
    }
    if x.is_nan() || x < 0.0 {
        return Err(Error::invalid(
            "chi2: x",
            format!("must be ≥ 0 (a sum of squares), got {x}"),
        ));
    }
    Ok(())
}

/// (ln cdf, ln sf) of the chi-square distribution with `df` degrees of freedom at `x`.
pub fn ln_tails(df: f64, x: f64) -> Result<(f64, f64)> {
    check(df, x)?;
    let a = 0.5 * df;
    if x > 0.0 && x < TINY_X {
        // x/2 would lose bits (5e-324 / 2 rounds to 0): P(a, y) = y^a/Γ(a+1)·(1 + O(y)) with
        // y = x/2 < 1e-300, so ln P = a·(ln x − ln 2) − ln Γ(a+1) to rounding, and Q = 1 − P
        // from it (exact to rounding too: the O(y) terms are below 1e-300 of P).
        let ln_p = a * (x.ln() - std::f64::consts::LN_2) - ln_gamma1p(a);
        return Ok((ln_p, ln_one_minus_exp(ln_p)));
    }
    Ok(ln_gamma_pq(a, 0.5 * x))
}

/// Below this x the lower tail is taken from its leading term (see [`ln_tails`]).
const TINY_X: f64 = 1e-300;

/// Upper tail P(X ≥ x) (underflows to 0 below ~1e-308: use [`ln_sf`] there).
pub fn sf(df: f64, x: f64) -> Result<f64> {
    Ok(ln_tails(df, x)?.1.exp())
}

/// Lower tail P(X ≤ x).
pub fn cdf(df: f64, x: f64) -> Result<f64> {
    Ok(ln_tails(df, x)?.0.exp())
}

/// ln P(X ≥ x), finite wherever the upper tail is positive, far below the double range
/// (e.g. −153433.89 at df = 10^6, x = 2·10^6).
pub fn ln_sf(df: f64, x: f64) -> Result<f64> {
    Ok(ln_tails(df, x)?.1)
}

/// ln P(X ≤ x), finite for x > 0 however small the lower tail.
pub fn ln_cdf(df: f64, x: f64) -> Result<f64> {
    Ok(ln_tails(df, x)?.0)
}

/// The p-value of a chi-square statistic: p = P(X ≥ x) (the upper tail), with
/// 1 − p = P(X ≤ x) kept as its own logarithm, so a statistic that is too *small* (too good
/// a fit) is visible as 1 − p → 0.
pub fn pvalue(df: f64, x: f64) -> Result<PValue> {
    let (ln_cdf, ln_sf) = ln_tails(df, x)?;
    Ok(PValue::from_ln_tails(ln_sf, ln_cdf))
}

/// Pearson's statistic `Σ (O_i − E_i)² / E_i`.
///
/// Errors: different lengths, no cells, or an expected count that is not finite and > 0.
/// The chi-square approximation to its distribution wants every E_i ≥ 5 (pool first with
/// [`pool_cells`]).
pub fn statistic(observed: &[u64], expected: &[f64]) -> Result<f64> {
    check_cells(observed, expected)?;
    Ok(observed
        .iter()
        .zip(expected)
        .map(|(&o, &e)| {
            let d = o as f64 - e;
            d * d / e
        })
        .sum())
}

fn check_cells(observed: &[u64], expected: &[f64]) -> Result<()> {
    if observed.len() != expected.len() {
        return Err(Error::invalid(
            "chi2: cells",
            format!(
                "observed has {} cells but expected has {}",
                observed.len(),
                expected.len()
            ),
        ));
    }
    if observed.is_empty() {
        return Err(Error::invalid("chi2: cells", "need at least one cell"));
    }
    if let Some((i, e)) = expected
        .iter()
        .enumerate()
        .find(|(_, e)| !(e.is_finite() && **e > 0.0))
    {
        return Err(Error::invalid(
            "chi2: expected",
            format!("cell {i} has expected count {e}; every expected count must be finite and > 0"),
        ));
    }
    Ok(())
}

/// Pools adjacent cells so that every pooled cell has expected count ≥ `min_expected`
/// (conventionally 5).
///
/// Rule: cells are taken in order and accumulated into the current pool until its expected
/// count reaches `min_expected`; the pool is then emitted and a new one started. A final pool
/// still short of `min_expected` is merged into the last emitted cell (or emitted alone when it
/// is the only one). Adjacent pooling keeps ordered categories (counts, gaps, bins of a
/// statistic) contiguous, which is what a tail bin wants. The totals of observed and expected
/// counts are unchanged. The degrees of freedom are then `pooled.len() − 1` minus the number
/// of estimated parameters — the caller's business.
///
/// Errors: as [`statistic`], and `min_expected` must be finite and ≥ 0.
pub fn pool_cells(
    observed: &[u64],
    expected: &[f64],
    min_expected: f64,
) -> Result<(Vec<u64>, Vec<f64>)> {
    check_cells(observed, expected)?;
    if !(min_expected.is_finite() && min_expected >= 0.0) {
        return Err(Error::invalid(
            "chi2: min_expected",
            format!("must be finite and ≥ 0, got {min_expected}"),
        ));
    }
    let mut obs = Vec::new();
    let mut exp = Vec::new();
    let (mut o_acc, mut e_acc) = (0u64, 0.0f64);
    for (&o, &e) in observed.iter().zip(expected) {
        o_acc += o;
        e_acc += e;
        if e_acc >= min_expected {
            obs.push(o_acc);
            exp.push(e_acc);
            o_acc = 0;
            e_acc = 0.0;
        }
    }
    if e_acc > 0.0 {
        match (obs.last_mut(), exp.last_mut()) {
            (Some(lo), Some(le)) => {
                *lo += o_acc;
                *le += e_acc;
            }
            _ => {
                obs.push(o_acc);
                exp.push(e_acc);
            }
        }
    }
    Ok((obs, exp))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pooling_rule() {
        let (o, e) =
            pool_cells(&[1, 2, 3, 10, 1, 1], &[1.0, 2.0, 3.0, 10.0, 1.0, 2.0], 5.0).unwrap();
        assert_eq!(o, vec![6, 12]);
        assert_eq!(e, vec![6.0, 13.0]);
        let (o, e) = pool_cells(&[1, 2], &[1.0, 2.0], 5.0).unwrap();
        assert_eq!((o, e), (vec![3], vec![3.0]));
        assert!(pool_cells(&[1], &[1.0, 2.0], 5.0).is_err());
        assert!(pool_cells(&[1], &[0.0], 5.0).is_err());
    }

    #[test]
    fn pearson() {
        // (8−10)²/10 + (12−10)²/10 = 0.8, by hand.
        assert_eq!(statistic(&[8, 12], &[10.0, 10.0]).unwrap(), 0.8);
        assert!(statistic(&[], &[]).is_err());
        assert!(statistic(&[1, 2], &[1.0, f64::NAN]).is_err());
    }

    #[test]
    fn invalid() {
        for (df, x) in [
            (0.0, 1.0),
            (-1.0, 1.0),
            (f64::NAN, 1.0),
            (1.0, -1e-300),
            (1.0, f64::NAN),
            (f64::INFINITY, 1.0),
        ] {
            assert!(sf(df, x).is_err(), "{df} {x}");
        }
        assert_eq!(sf(3.0, f64::INFINITY).unwrap(), 0.0);
        assert_eq!(cdf(3.0, 0.0).unwrap(), 0.0);
    }
}
