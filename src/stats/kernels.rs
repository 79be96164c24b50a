//! Small numerical kernels shared by several distributions: the complement of a probability
//! given by its logarithm, Loader's saddle-point pieces (the Stirling error δ and the
//! deviance bd0) with the factorial and Poisson terms built from them, and n·d as an exact
//! two-part product.
//!
//! Loader's form (C. Loader, "Fast and accurate computation of binomial probabilities",
//! 2000) writes a binomial or Poisson probability as exp(−δ terms − bd0 terms) over a
//! square root, so that no large logarithms (n ln n against ln n!) cancel: its error is a
//! few ulp of the (small) result's logarithm rather than of n ln n.
//!
//! The operations (and their order) are those the Kolmogorov–Smirnov code of `smirnov`,
//! `ks` and `ks_perron` was measured with; the binomial pmf of `discrete` uses the same
//! `bd0_diff`.

use crate::stats::consts::LN_SQRT_2PI_NEXT_DOWN;

mod stirlerr_table;

use stirlerr_table::STIRLERR;

/// `ln(1 − e^l)` for l ≤ 0: the logarithm of the complement of a probability given by its
/// logarithm.
///
/// Method (Mächler's switch at −ln 2): `ln(−expm1(l))` for l > −ln 2, where e^l is near 1
/// and 1 − e^l would cancel; `ln_1p(−e^l)` below, where e^l ≤ ½ and ln_1p keeps the small
/// complement's digits. Accuracy: a few ulp relative over the whole range; −∞ at l = 0,
/// 0 at l = −∞, NaN for l > 0 or NaN.
pub fn ln_one_minus_exp(l: f64) -> f64 {
    if l > -std::f64::consts::LN_2 {
        (-l.exp_m1()).ln()
    } else {
        (-l.exp()).ln_1p()
    }
}

/// Smallest argument at which [`stirlerr_real`] takes δ from its series (the fast path of
/// the Birnbaum–Tingey sum in `smirnov`; error < 1e-17 there, see [`stirlerr_series`]).
pub(crate) const STIRLERR_SERIES_MIN: f64 = 20.0;

/// δ(n) = ln n! − (n + ½) ln n + n − ½ ln 2π for integer n ≥ 1: a table up to 30 (within
/// 4e-18 of δ, see `stirlerr_table`), the asymptotic series (five terms, truncation error
/// < 1e-22 for n > 30) above.
pub(crate) fn stirlerr(n: u64) -> f64 {
    if n <= 30 {
        return STIRLERR[n as usize];
    }
    stirlerr_series(n as f64)
}

/// δ(x) for real x ≥ 1: the series from [`STIRLERR_SERIES_MIN`] on, below it the
/// recurrence δ(y) = δ(y + 1) + (y + ½) ln(1 + 1/y) − 1 up to there (absolute error
/// ≲ 5e-15, each step losing up to an ulp of 1; used only where the terms are negligible).
pub(crate) fn stirlerr_real(x: f64) -> f64 {
    let mut y = x;
    let mut s = 0.0;
    while y < STIRLERR_SERIES_MIN {
        s += (y + 0.5) * (1.0 / y).ln_1p() - 1.0;
        y += 1.0;
    }
    s + stirlerr_series(y)
}

/// δ(x) = ln Γ(x + 1) − (x + ½) ln x + x − ½ ln 2π for real x ≥ [`STIRLERR_SERIES_MIN`]:
/// five terms of the Stirling series 1/(12x) − 1/(360x³) + 1/(1260x⁵) − 1/(1680x⁷) +
/// 1/(1188x⁹). For real x > 0 the error has the sign of, and is smaller than, the first
/// omitted term 691/(360360 x¹¹): below 9.4e-18 at x = 20 and 1.1e-19 at x = 30.
fn stirlerr_series(x: f64) -> f64 {
    let r = 1.0 / x;
    let r2 = r * r;
    r * (1.0 / 12.0 - r2 * (1.0 / 360.0 - r2 * (1.0 / 1260.0 - r2 * (1.0 / 1680.0 - r2 / 1188.0))))
}

/// Loader's deviance term bd0(x, m) = x ln(x/m) + m − x ≥ 0, accurate to a few ulp even
/// when x ≈ m (series in v = (x − m)/(x + m)).
pub(crate) fn bd0(x: f64, m: f64) -> f64 {
    bd0_diff(x, m, x - m)
}

/// [`bd0`] given diff = x − m separately, so that it keeps its relative accuracy when m is
/// x plus a small offset rounded to the ulp of x (as m = j + n·d is for the
/// Birnbaum–Tingey terms: at j ~ 10^6 that rounding alone cost 1e-13 in bd0).
///
/// Method: for |diff| < 0.1·(x + m) the series diff·v + 2x·Σ_{j≥1} v^(2j+1)/(2j + 1),
/// v = diff/(x + m) (|v| < 0.1: every term at least 100 times the next, summed until one
/// no longer changes the sum), so no terms cancel; otherwise the closed form
/// x ln(x/m) − diff, whose cancellation is at most a factor ~11 (at the switch). bd0(0, m)
/// = m, and +∞ for m ≤ 0 (x > 0).
pub(crate) fn bd0_diff(x: f64, m: f64, diff: f64) -> f64 {
    if x == 0.0 {
        return m;
    }
    if m <= 0.0 {
        return f64::INFINITY;
    }
    if diff.abs() < 0.1 * (x + m) {
        let v = diff / (x + m);
        let v2 = v * v;
        let mut s = diff * v;
        let mut ej = 2.0 * x * v;
        let mut j = 1.0;
        loop {
            ej *= v2;
            let s1 = s + ej / (2.0 * j + 1.0);
            if s1 == s {
                return s;
            }
            s = s1;
            j += 1.0;
        }
    }
    x * (x / m).ln() - diff
}

/// ln n! (Stirling with the exact small-n table), relative accuracy ~1e-16.
pub fn ln_factorial(n: u64) -> f64 {
    if n < 2 {
        return 0.0;
    }
    let x = n as f64;
    stirlerr(n) + (x + 0.5) * x.ln() - x + LN_SQRT_2PI_NEXT_DOWN
}

/// ln(n!/n^n), without the cancellation of ln n! against n ln n:
/// δ(n) + ½ ln(2πn) − n (for n ≤ 18 from the exact product n!, where the cancellation is
/// mild). Error a few ulp of the result.
pub(crate) fn ln_factorial_over_power(n: u64) -> f64 {
    let x = n as f64;
    if n <= 18 {
        // n! is exact in f64 up to 18!, and the cancellation is mild; exactly 0 at n = 1.
        let f: f64 = (1..=n).map(|i| i as f64).product();
        return f.ln() - x * x.ln();
    }
    stirlerr(n) + 0.5 * x.ln() + LN_SQRT_2PI_NEXT_DOWN - x
}

/// ln of the Poisson probability P(N = x) for N ~ Poisson(lambda), in Loader's form
/// −δ(x) − bd0(x, λ) − ½ ln(2πx) (−λ at x = 0): accurate to a few ulp of the result
/// however large x and λ.
pub(crate) fn ln_dpois(x: u64, lambda: f64) -> f64 {
    if x == 0 {
        return -lambda;
    }
    let xf = x as f64;
    -stirlerr(x) - bd0(xf, lambda) - 0.5 * xf.ln() - LN_SQRT_2PI_NEXT_DOWN
}

/// `n·d` as an unevaluated sum hi + lo (exact: the low part comes from a fused
/// multiply-add), so that n − j − n·d and 2n·d − 1 keep their digits near the support
/// edges of the Kolmogorov–Smirnov statistics.
pub(crate) fn nd_exact(n: u64, d: f64) -> (f64, f64) {
    let nf = n as f64;
    let hi = nf * d;
    let lo = nf.mul_add(d, -hi);
    (hi, lo)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::consts::LN_SQRT_2PI;

    #[test]
    fn stirlerr_matches_series_at_the_seam() {
        // The series at n = 30 against the table entry (50-digit value).
        let x = 30.0f64;
        let r = 1.0 / x;
        let r2 = r * r;
        let s = r
            * (1.0 / 12.0
                - r2 * (1.0 / 360.0 - r2 * (1.0 / 1260.0 - r2 * (1.0 / 1680.0 - r2 / 1188.0))));
        assert!((s - STIRLERR[30]).abs() < 1e-18);
    }

    #[test]
    fn ln_factorial_small() {
        // ln 10! = ln 3628800.
        assert!((ln_factorial(10) - 3_628_800f64.ln()).abs() < 1e-14);
        assert_eq!(ln_factorial(0), 0.0);
    }

    #[test]
    fn bd0_near_equal() {
        // bd0(x, x(1+e)) ≈ x e²/2 for small e.
        let x = 1e6;
        let e = 1e-9;
        let b = bd0(x, x * (1.0 + e));
        assert!((b / (x * e * e / 2.0) - 1.0).abs() < 1e-6);
    }

    /// The real-argument δ: at integers it meets the 50-digit table; at half-integers
    /// x = k − ½ it meets δ from Γ(k + ½) = (2k)!·√π / (4^k·k!) (products exact to an
    /// ulp for k ≤ 10); and the recurrence from 19.5 meets the series taken directly there
    /// (whose own error is < 2e-17).
    #[test]
    fn stirlerr_real_matches() {
        for n in [1u64, 2, 7, 19, 20, 25, 30] {
            assert!((stirlerr_real(n as f64) - stirlerr(n)).abs() < 5e-15, "{n}");
        }
        for k in 1..=10u32 {
            let fact = |m: u32| (1..=m).map(f64::from).product::<f64>();
            let x = f64::from(k) - 0.5;
            let ln_gamma = fact(2 * k).ln() + 0.5 * std::f64::consts::PI.ln()
                - f64::from(k) * 4f64.ln()
                - fact(k).ln();
            let delta = ln_gamma - (x + 0.5) * x.ln() + x - LN_SQRT_2PI;
            assert!((stirlerr_real(x) - delta).abs() < 1e-14, "x={x}");
        }
        assert!((stirlerr_real(19.5) - stirlerr_series(19.5)).abs() < 5e-16);
    }
}
