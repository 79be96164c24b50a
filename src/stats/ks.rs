//! The two-sided Kolmogorov–Smirnov statistic D_n = sup_x |F_n(x) − x| for finite n:
//! P(D_n ≤ d) and P(D_n ≥ d), both tails computed directly.
//!
//! # Regimes (after Simard & L'Ecuyer 2011, boundaries chosen by measurement)
//! Write a = n·d (kept as an exact hi + lo pair from a fused multiply-add).
//!
//! | regime | method | measured max rel. error vs `ks_two_sided.csv` |
//! | --- | --- | --- |
//! | a ≤ ½ | cdf = 0, sf = 1 (exact) | exact |
//! | ½ < a ≤ 1 | Ruben–Gambino: cdf = n!/n^n·(2a − 1)^n, 2a − 1 from the exact a | ≤ 1e-15 |
//! | d ≥ 1 − 1/n | sf = 2(1 − d)^n (exact formula) | ≤ 1e-15 |
//! | d ≥ ½, or n·d² ≥ [`UPPER_ND2`] | sf = 2·P(D_n^+ ≥ d) (Birnbaum–Tingey, [`crate::stats::smirnov`]); exact for d ≥ ½, otherwise the neglected intersection is below e^(−6nd²) ≤ 1e-13 relative | ≤ 2.3e-13 (n = 10^5), ≤ 3.4e-13 (n = 10^4; ~3 ulp of ln sf), ≤ 1.2e-13 (n ≤ 2000) |
//! | n·d² ≤ [`MATRIX_MAX_ND2`] and the matrix is cheaper | Durbin matrix power ([`method::durbin_matrix`]); sf = 1 − cdf ≥ 0.7 | ≤ 6.4e-13 (n = 10^5), ≤ 1.2e-13 (n ≤ 10^4) |
//! | the matrix is not small (> [`SMALL_MATRIX_FLOPS`], ~25 µs) and x = √n·d ∈ [0.3, 2.25) (n ≥ 700…4000 by panel) | Pelz–Good plus a tabulated 1/n² remainder fitted to the exact recursion ([`ks_table`]) | ≤ 6e-14 against the recursion (n ≤ 3·10^5 sampled), ≤ 1.8e-15 on the reference rows it serves |
//! | likewise, x ≤ [`ks_perron::X_MAX`] outside the table (the lower tail, and the centre below the table's n; any n up to m = [`ks_perron::M_MAX`]) | the Durbin matrix's leading eigenpairs, the first in double-double ([`ks_perron`]) | ≤ 1 ulp of ln P against 50-digit values; ≤ 6.6e-13 against the matrix at n = 10^5 (the matrix's own error) |
//! | otherwise, n ≤ [`EXACT_MAX_N`] | exact Poisson-process recursion with the sf summed from first crossings ([`method::poisson_recursion`]) | ≤ 1e-14 (n ≤ 10^4), ≤ 6.3e-13 (n = 10^5) |
//! | otherwise, n > [`EXACT_MAX_N`] (beyond the table and the eigenpairs: x ≥ 2.25 is the upper tail, so only the lower tail x < 0.3 past m = 4001, n ≳ 4·10^7) | the Durbin matrix while it costs ≤ 1e8 flops, Pelz–Good beyond ([`method::pelz_good`]) | Pelz–Good: ≈ 0.3/n² in the centre |
//!
//! Values: where a tail's log is below −100 and the tail has a closed form (Ruben–Gambino,
//! 2(1 − d)^n) or is 2·P(D_n^+ ≥ d), [`cdf`] and [`sf`] return it computed in double-double
//! with a wide exponent ([`crate::stats::wide`]) rather than exp of its log (which carries
//! |ln p|·ε: 1.1e-13 at n = 296, d = 0.8286), and the log of the other tail is minus that
//! value. Measured: every value ≥ 1e-300 of `ks_two_sided.csv` within 7.6e-14.
//!
//! Cost (release, `cargo bench --bench ks_accuracy`): edges ~0.3 µs; the table ~1 µs; the
//! upper tail (2·Birnbaum–Tingey) 5–9 µs once n·d ≳ 100 (its sum is then a trapezoid
//! integral of ~60–160 terms), ≤ 55 µs below that and up to 50 µs at d ≥ 0.75 for
//! n ≤ 10^5; the exact recursion is O(n·a·K) with K = 22, i.e. O(n^1.5) at a fixed
//! quantile (0.93 ms at n = 1000, 21 ms at n = 10^4, 0.58 s at n = 10^5 at d = 1.36/√n),
//! which is why the table takes over the centre from n ≈ 700; the eigenpairs cost
//! 12–240 µs at n = 10^4 and 37–540 µs at n = 10^5. Measured over a grid of x = √n·d
//! from 0.05 to 20, no p-value with n ≤ 10^5 takes more than ~0.55 ms. The recursion's sf is not
//! log-scaled, so it is used only where the sf is ≥ ~1e-5 (n·d² < 5).
//!
//! # Domain
//! n ≥ 1 and d ∈ [0, 1]; n = 0, NaN and d outside [0, 1] are errors. The distribution has
//! no atoms for d > 1/(2n), so P(D_n ≤ d) + P(D_n ≥ d) = 1 there; at and below 1/(2n)
//! P(D_n ≤ d) = 0 and P(D_n ≥ d) = 1.

use crate::Result;
use crate::stats::kernels::{ln_factorial_over_power, ln_one_minus_exp, nd_exact};
use crate::stats::wide::Wide;
use crate::stats::{PValue, ks_perron, ks_table, smirnov};

pub mod method;

use method::KTRUNC;

/// From this n·d² on, sf = 2·P(D_n^+ ≥ d): the chance of crossing both boundaries is
/// below e^(−6nd²) = 9e-14 of the sf (Brownian-bridge estimate, confirmed against the
/// reference rows at n·d² = 5.5 … 370 for n ≤ 2000).
pub const UPPER_ND2: f64 = 5.0;

/// Up to this n·d² the Durbin matrix power may be used (when cheaper): its cdf is then
/// below ~0.3, so sf = 1 − cdf loses nothing.
pub const MATRIX_MAX_ND2: f64 = 0.5;

/// Largest n for the exact recursion in the central regime. Above it the table and the
/// eigenpairs serve the centre and the lower tail; Pelz–Good (error ~0.3/n², below 1e-12
/// from n ≈ 6·10^5) remains only where neither reaches (lower tail, n ≳ 4·10^7).
pub const EXACT_MAX_N: u64 = 100_000;

/// Above [`EXACT_MAX_N`], the matrix power is still used in the lower tail while it costs
/// at most this many flops (~20 ms); Pelz–Good beyond.
const MATRIX_BUDGET: f64 = 1e8;

/// Up to this cost (flops of the matrix power, ≈ 25 µs, m ≲ 21) the Durbin matrix is
/// faster than the eigenpairs of [`ks_perron`] (measured: 22 vs 25 µs at m = 21, n = 300;
/// 35 vs 29 µs at m = 25), so it is kept there.
const SMALL_MATRIX_FLOPS: f64 = 2e5;

/// (ln P(D_n ≤ d), ln P(D_n ≥ d)) — both tails in logs, each computed where accurate.
fn ln_tails(n: u64, d: f64) -> (f64, f64) {
    let nf = n as f64;
    let (a, a_lo) = nd_exact(n, d);
    // 2a − 1 exactly enough: (2a_hi − 1) is exact near the edge (Sterbenz), then + 2a_lo.
    let t = (2.0 * a - 1.0) + 2.0 * a_lo;
    if t <= 0.0 {
        return (f64::NEG_INFINITY, 0.0);
    }
    if d >= 1.0 {
        return (0.0, f64::NEG_INFINITY);
    }
    if a + a_lo <= 1.0 {
        // Ruben–Gambino: P(D_n ≤ d) = n!/n^n (2nd − 1)^n for 1/(2n) < d ≤ 1/n.
        let lc = ln_factorial_over_power(n) + nf * t.ln();
        return (lc, ln_one_minus_exp(lc));
    }
    // n(1 − d) ≤ 1: P(D_n ≥ d) = 2(1 − d)^n.
    let q = (nf - a) - a_lo;
    if q <= 1.0 {
        let ls = std::f64::consts::LN_2 + nf * (-d).ln_1p();
        return (ln_one_minus_exp(ls), ls);
    }
    let nd2 = (a + a_lo) * d;
    if d >= 0.5 || nd2 >= UPPER_ND2 {
        let ls = std::f64::consts::LN_2 + smirnov::ln_sf_bt(n, d);
        return (ln_one_minus_exp(ls), ls);
    }
    let (k, _, _) = method::split(n, d);
    let m = (2 * k - 1) as f64;
    let matrix_cost = 2.0 * m * m * m * (nf.log2() + 1.0);
    let recursion_cost = nf * (m * KTRUNC as f64 + (KTRUNC * KTRUNC) as f64 / 2.0 + 60.0);
    let matrix_ok = nd2 <= MATRIX_MAX_ND2
        && matrix_cost < recursion_cost
        && (n <= EXACT_MAX_N || matrix_cost <= MATRIX_BUDGET);
    // The fastest method that meets the target (measured, `cargo bench --bench ks_accuracy`):
    // a small matrix (a few µs), else the tabulated centre (0.5 µs), else the lower tail's
    // eigenpairs (which beat the matrix from m ≈ 25 on), else the exact methods.
    let small_matrix = matrix_ok && matrix_cost <= SMALL_MATRIX_FLOPS;
    if !small_matrix && let Some(t) = ks_table::ln_tails(n, d).or_else(|| ks_perron::ln_tails(n, d))
    {
        return t;
    }
    if matrix_ok {
        let lc = method::durbin_matrix(n, d);
        return (lc, ln_one_minus_exp(lc));
    }
    if n > EXACT_MAX_N {
        return method::pelz_good(n, d);
    }
    method::poisson_recursion(n, d)
}

fn clamp_ln(x: f64) -> f64 {
    if x.is_nan() {
        f64::NEG_INFINITY
    } else {
        x.min(0.0)
    }
}

fn tails_checked(n: u64, d: f64) -> Result<(f64, f64)> {
    smirnov::check(n, d, "ks")?;
    let (c, s) = ln_tails(n, d);
    Ok((clamp_ln(c), clamp_ln(s)))
}

/// The small tail as a value where it has a closed form or a sum of positive terms that
/// [`Wide`] numbers carry to ~1e-30, for tails whose log is below
/// [`smirnov::DIRECT_BELOW_LN`]: exp(ln p) would carry |ln p|·ε (1.1e-13 at ln p = −518).
/// Returns (cdf, sf), each `None` where it is not computed so (then exp of its log).
fn direct_tails(n: u64, d: f64) -> (Option<f64>, Option<f64>) {
    let nf = n as f64;
    let (a, a_lo) = nd_exact(n, d);
    let t_hi = 2.0 * a - 1.0;
    if t_hi + 2.0 * a_lo <= 0.0 || d >= 1.0 {
        return (None, None);
    }
    if a + a_lo <= 1.0 {
        // Ruben–Gambino: n!/n^n·(2nd − 1)^n, the factorial as an exact product.
        let fact = (2..=n).fold(Wide::ONE, |f, i| f.mul_f64(i as f64));
        let t = Wide::from_sum(t_hi, 2.0 * a_lo);
        let v = fact
            .mul(t.powu(n))
            .mul(Wide::ONE.div_f64(nf).powu(n))
            .to_f64();
        return ((v >= f64::MIN_POSITIVE).then_some(v), None);
    }
    if (nf - a) - a_lo <= 1.0 {
        // 2(1 − d)^n, 1 − d exact (d ≥ ½ here, Sterbenz).
        let v = Wide::from_f64(1.0 - d).powu(n).mul_f64(2.0).to_f64();
        return (None, (v >= f64::MIN_POSITIVE).then_some(v));
    }
    if d >= 0.5 || (a + a_lo) * d >= UPPER_ND2 {
        return (None, smirnov::sf_direct(n, d).map(|v| 2.0 * v));
    }
    (None, None)
}

/// P(D_n ≤ d) (relative error ≤ 1e-12 where ≥ 1e-300; see the module table).
pub fn cdf(n: u64, d: f64) -> Result<f64> {
    let l = tails_checked(n, d)?.0;
    if l < smirnov::DIRECT_BELOW_LN
        && let (Some(v), _) = direct_tails(n, d)
    {
        return Ok(v);
    }
    Ok(l.exp())
}

/// ln P(D_n ≤ d): finite far below 1e-300 (e.g. ≈ −1.25e6 at n = 10^5, d = 5.00005e-6).
pub fn ln_cdf(n: u64, d: f64) -> Result<f64> {
    let (c, s) = tails_checked(n, d)?;
    if s < smirnov::DIRECT_BELOW_LN
        && let (_, Some(v)) = direct_tails(n, d)
    {
        // ln(1 − sf) = −sf to the last bit when sf < e^(−100).
        return Ok(-v);
    }
    Ok(c)
}

/// P(D_n ≥ d), computed directly (never as 1 − cdf where it is the small tail).
pub fn sf(n: u64, d: f64) -> Result<f64> {
    let l = tails_checked(n, d)?.1;
    if l < smirnov::DIRECT_BELOW_LN
        && let (_, Some(v)) = direct_tails(n, d)
    {
        return Ok(v);
    }
    Ok(l.exp())
}

/// ln P(D_n ≥ d): finite far below 1e-300.
pub fn ln_sf(n: u64, d: f64) -> Result<f64> {
    let (c, s) = tails_checked(n, d)?;
    if c < smirnov::DIRECT_BELOW_LN
        && let (Some(v), _) = direct_tails(n, d)
    {
        return Ok(-v);
    }
    Ok(s)
}

/// The p-value of an observed D_n = d: p = P(D_n ≥ d), 1 − p = P(D_n < d), each from the
/// tail that is computed directly.
pub fn pvalue(n: u64, d: f64) -> Result<PValue> {
    let (c, s) = tails_checked(n, d)?;
    Ok(PValue::from_ln_tails(s, c))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid() {
        assert!(cdf(0, 0.1).is_err());
        assert!(cdf(10, -0.1).is_err());
        assert!(cdf(10, f64::NAN).is_err());
        assert!(sf(10, 1.5).is_err());
    }

    /// n = 1: D_1 = max(U, 1 − U), so P(D_1 ≤ d) = 2d − 1 on [½, 1].
    #[test]
    fn n_one() {
        assert_eq!(cdf(1, 0.5).unwrap(), 0.0);
        assert!((cdf(1, 0.75).unwrap() - 0.5).abs() < 1e-16);
        assert!((sf(1, 0.9).unwrap() - 0.2).abs() < 1e-15);
        assert_eq!(sf(1, 1.0).unwrap(), 0.0);
    }

    #[test]
    fn matrix_and_recursion_agree() {
        for &(n, d) in &[(10u64, 0.15), (50, 0.08), (100, 0.05), (35, 0.2)] {
            let lm = method::durbin_matrix(n, d);
            let (lc, ls) = method::poisson_recursion(n, d);
            assert!((lm - lc).abs() < 1e-13, "n={n} d={d}: {lm} vs {lc}");
            assert!((lc.exp() + ls.exp() - 1.0).abs() < 1e-14);
        }
    }
}

#[cfg(test)]
mod timing {
    use super::*;

    /// Wall time per call of `smirnov::ln_sf_bt` and of the two-sided `ks::sf` on a grid of
    /// n and n·d²; prints a table (no assertion: a measurement, not a check). Run with
    /// `cargo test --release --lib stats::ks::timing -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn bt_timing_table() {
        use std::time::Instant;
        fn per_call(f: &dyn Fn() -> f64) -> (f64, f64) {
            let mut reps = 0u32;
            let mut v = 0.0;
            let t0 = Instant::now();
            while reps == 0 || (t0.elapsed().as_secs_f64() < 0.2 && reps < 100_000) {
                v = std::hint::black_box(f());
                reps += 1;
            }
            (t0.elapsed().as_secs_f64() / reps as f64, v)
        }
        println!("n, n*d^2, ln_sf_bt [us], ks::sf [us], ln_sf_bt, ks::sf");
        for &n in &[1_000u64, 10_000, 100_000, 1_000_000, 10_000_000] {
            let nf = n as f64;
            // The n·d² grid, then d = 0.75 and 0.9 (the window path), given as n·d².
            for &x in &[
                0.5f64,
                2.0,
                5.0,
                20.0,
                200.0,
                2000.0,
                0.5625 * nf,
                0.81 * nf,
            ] {
                let d = (x / nf).sqrt();
                if d >= 1.0 {
                    continue;
                }
                let (tb, vb) = per_call(&|| smirnov::ln_sf_bt(std::hint::black_box(n), d));
                let (tk, vk) = per_call(&|| sf(std::hint::black_box(n), d).unwrap());
                println!(
                    "{n}, {x}, {:.2}, {:.2}, {vb:.15e}, {vk:.15e}",
                    tb * 1e6,
                    tk * 1e6
                );
            }
        }
    }
}
