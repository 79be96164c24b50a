//! Special functions for the distributions: ln Γ, the regularized incomplete gamma ratios
//! P(a, x) and Q(a, x) with their logarithms, erfc / erfcx, and accurate `ln(1 + x) − x`.
//!
//! Everything here is written for *relative* accuracy in both tails, because a p-value of
//! 1e-200 or 1 − 1e-20 must still be right. `statrs` is not used: measured against the
//! 60-digit references in `fixtures/reference/chi2_sf.csv` its upper incomplete gamma
//! (`gamma_ur`) is ~1e-10 relative at df = 10^6 and returns 1 − P for the upper tail of large
//! arguments (see `benches/chi2_accuracy.rs` for the figures).
//!
//! # Methods and regimes of the incomplete gamma ratios
//! With `a > 0`, `x ≥ 0`, `λ = x/a`, `η = sign(λ−1)·√(2(λ − 1 − ln λ))`:
//!
//! | regime | method | computes directly |
//! | --- | --- | --- |
//! | a ≥ 25 and \|η\| ≤ 1 (about 0.3 ≤ λ ≤ 2.3) | Temme's uniform asymptotic expansion, 10 terms in 1/a, each coefficient a 30-term power series in η | the smaller tail |
//! | x < a or x < 1.5 | power series of P (positive terms) | P; for a < 1 also Q by the alternating form Q = (1 − x^a/Γ(1+a)) + x^a/Γ(1+a)·Σ…  |
//! | otherwise | Legendre continued fraction of Q (modified Lentz) | Q |
//!
//! The other tail comes from the complement in log space (`ln(1 − e^l)`), and each regime is
//! arranged so that the directly computed tail is at most about 0.6 (the complement then loses
//! at most one bit). The prefactor `x^a e^{−x}/Γ(a+1)` is computed as
//! `exp(a·log1pmx((x−a)/a) − ½ ln(2πa) − stirling_error(a))` for a ≥ 10, so it has no
//! cancellation of large terms at large a; for a < 10 directly from `ln_gamma1p`.
//!
//! Measured on every row of `fixtures/reference/chi2_sf.csv` (221 rows, df 1 … 10^6;
//! `cargo bench --bench chi2_accuracy`, max relative error of sf and cdf over values
//! ≥ 1e-300, time for both tails on one core):
//!
//! | regime | rows | ours | ours without Temme | statrs 0.19 `gamma_ur`/`gamma_lr` |
//! | --- | --- | --- | --- | --- |
//! | Temme | 79 | 2.0e-13, 405 ns | 1.4e-13, 1209 ns | 1.1e-9, 2710 ns |
//! | series | 62 | 9.3e-14, 204 ns | (same) | 1.1e-13, 122 ns |
//! | continued fraction | 80 | 1.5e-13, 245 ns | (same) | 2.5e-13, 137 ns |
//!
//! The remaining error is the rounding of the exponent (a tail of 1e-300 is e^{−690.8}, and
//! ½ ulp(690) is already 5.7e-14). statrs is faster where its error is comparable, but gives
//! no logarithm of a tail below the double range and is 1e-9 off for large df, so one code
//! path is used throughout. The logarithms agree with the references to ~2e-16 relative far
//! below the double range.
//! The Temme coefficients come from `fixtures/scripts/temme_coefficients.py` (exact rationals), the
//! ln Γ Taylor coefficients and the erfcx grid from `fixtures/scripts/special_tables.py` (60 digits);
//! the tables are in `special/coeffs.rs`.

use crate::stats::consts::{EULER_GAMMA, LN_SQRT_2PI};
use std::f64::consts::{FRAC_2_SQRT_PI, PI};

// Kept at its old path for existing callers; the kernel lives in `kernels`.
pub use crate::stats::kernels::ln_one_minus_exp;

mod coeffs;

use coeffs::{ERFCX_GRID, LNGAMMA1P_TAYLOR, TEMME};

/// Relative tolerance at which series and continued fractions stop.
const TOL: f64 = 1e-17;

/// `ln(1 + x) − x`, accurate to a few ulp relative for every x > −1 (NaN below −1, −∞ at −1).
///
/// Method: for |x| ≤ ½ the series in v = x/(2 + x),
/// `ln(1+x) − x = −x·v + 2 Σ_{j≥1} v^{2j+1}/(2j+1)` (no cancellation, |v| ≤ ⅓, ≤ 17 terms);
/// otherwise `ln_1p(x) − x`, where the two terms differ by at least a factor 2.
pub fn log1pmx(x: f64) -> f64 {
    if x.is_nan() || x < -1.0 {
        return f64::NAN;
    }
    if x.abs() <= 0.5 {
        let v = x / (2.0 + x);
        let v2 = v * v;
        let mut sum = 0.0;
        let mut p = 1.0;
        let mut j = 1.0;
        loop {
            let term = p / (2.0 * j + 1.0);
            sum += term;
            if term <= TOL * sum || j > 60.0 {
                break;
            }
            p *= v2;
            j += 1.0;
        }
        -x * v + 2.0 * v * v2 * sum
    } else {
        x.ln_1p() - x
    }
}

/// Taylor series of ln Γ(1 + x) for |x| ≤ ½ (60 terms; the last is below 1e-19).
fn ln_gamma1p_taylor(x: f64) -> f64 {
    let mut s = 0.0;
    for &c in LNGAMMA1P_TAYLOR.iter().rev() {
        s = s * x + c;
    }
    x * (-EULER_GAMMA + x * s)
}

/// ln Γ(1 + x) for x > −1, accurate relative to the result also near its zeros x = 0 and
/// x = 1 (where `ln_gamma(1.0 + x)` would lose the low bits of x).
///
/// Method: Taylor series `−γx + Σ (−1)^k ζ(k)/k x^k` for |x| ≤ ½; for −1 < x < −½,
/// `ln Γ(2 + x) − ln(1 + x)`; for ½ < x ≤ 3/2, `ln x + ln Γ(1 + (x − 1))`; beyond, [`ln_gamma`].
/// Measured against 60-digit values: ≤ 3 ulp relative on (−1, 3/2] (unit tests).
pub fn ln_gamma1p(x: f64) -> f64 {
    if x.is_nan() || x < -1.0 {
        return f64::NAN;
    }
    if x == -1.0 {
        return f64::INFINITY;
    }
    if x.abs() <= 0.5 {
        ln_gamma1p_taylor(x)
    } else if x < -0.5 {
        // 1 + x is exact here (Sterbenz).
        ln_gamma1p_taylor(1.0 + x) - x.ln_1p()
    } else if x <= 1.5 {
        x.ln() + ln_gamma1p_taylor(x - 1.0)
    } else {
        ln_gamma(1.0 + x)
    }
}

/// ln Γ(x) for x > 0 (+∞ at 0 and at +∞, NaN for x < 0 or NaN).
///
/// Method: below 2.5 the Taylor series of ln Γ(1 + y) around the nearest of 1 and 2 (so the
/// result is accurate relative to itself near the zeros at 1 and 2); on [2.5, 10) the
/// recurrence down to [1.5, 2.5] (an exact shift, one product of ≤ 8 factors); from 10 on
/// Stirling's series `(x − ½) ln x − x + ½ ln 2π + stirling_error(x)`.
/// Accuracy: ≤ 1e-15 relative (a few ulp) over (0, 1e300], measured in the unit tests against
/// 60-digit values.
pub fn ln_gamma(x: f64) -> f64 {
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x == 0.0 || x == f64::INFINITY {
        return f64::INFINITY;
    }
    if x < 0.5 {
        ln_gamma1p_taylor(x) - x.ln()
    } else if x <= 1.5 {
        ln_gamma1p_taylor(x - 1.0)
    } else if x <= 2.5 {
        let b = x - 2.0;
        b.ln_1p() + ln_gamma1p_taylor(b)
    } else if x < 10.0 {
        let mut y = x;
        let mut prod = 1.0;
        while y > 2.5 {
            y -= 1.0;
            prod *= y;
        }
        prod.ln() + ln_gamma(y)
    } else {
        (x - 0.5) * x.ln() - x + LN_SQRT_2PI + stirling_error(x)
    }
}

/// Stirling's error term `ln Γ(x) − [(x − ½) ln x − x + ½ ln 2π]` for x > 0 (equivalently
/// `ln Γ(x+1) − [(x + ½) ln x − x + ½ ln 2π]`).
///
/// Method: for x ≥ 10 the asymptotic series `Σ_{k=1}^{8} B_{2k} / (2k(2k−1) x^{2k−1})`
/// (truncation below 4e-17 absolute at x = 10, relative error a few ulp); below 10 the
/// difference of [`ln_gamma`] and the Stirling terms (absolute error ~1e-15, which is what
/// its callers need: it enters exponents).
pub fn stirling_error(x: f64) -> f64 {
    if x.is_nan() || x <= 0.0 {
        return f64::NAN;
    }
    if x >= 10.0 {
        const C: [f64; 8] = [
            1.0 / 12.0,
            -1.0 / 360.0,
            1.0 / 1260.0,
            -1.0 / 1680.0,
            1.0 / 1188.0,
            -691.0 / 360_360.0,
            1.0 / 156.0,
            -3617.0 / 122_400.0,
        ];
        let r = 1.0 / x;
        let r2 = r * r;
        let mut s = 0.0;
        for &c in C.iter().rev() {
            s = s * r2 + c;
        }
        s * r
    } else {
        ln_gamma(x) - ((x - 0.5) * x.ln() - x + LN_SQRT_2PI)
    }
}

/// ln of the binomial coefficient C(n, k) (−∞ when k > n).
///
/// Method: the sum of `stirling_error(n) − stirling_error(k) − stirling_error(n−k)`,
/// `−½ ln(2π k(n−k)/n)`, `k ln(n/k)` and `−(n−k) ln(1 − k/n)`; every term is positive or small, so there is no
/// cancellation of the large terms n ln n. Absolute error ≲ 1e-15·max(1, ln C) for n < 2^53.
pub fn ln_binomial(n: u64, k: u64) -> f64 {
    if k > n {
        return f64::NEG_INFINITY;
    }
    let k = k.min(n - k);
    if k == 0 {
        return 0.0;
    }
    let (nf, kf) = (n as f64, k as f64);
    let mf = (n - k) as f64;
    stirling_error(nf)
        - stirling_error(kf)
        - stirling_error(mf)
        - 0.5 * (2.0 * PI * kf * (mf / nf)).ln()
        + kf * (nf / kf).ln()
        - mf * (-kf / nf).ln_1p()
}

/// `exp(x²)·erfc(x)` (the scaled complementary error function), accurate to a few ulp
/// relative for every x (+∞ below about −26.6).
///
/// Method: for 0 ≤ x < 4 a Taylor expansion around the nearest point of a grid of step 1/8
/// (values at 60 digits); the coefficients follow from the differential equation
/// `y′ = 2xy − 2/√π`, `(n+1) c_{n+1} = 2 x₀ c_n + 2 c_{n−1}`, which is stable forwards for
/// |h| ≤ 1/16 (≤ 14 terms). From 4 on the continued fraction
/// `1/√π · 1/(x + ½/(x + 1/(x + (3/2)/(x + …))))` (modified Lentz, ≤ 30 steps).
/// For x < 0, `2 exp(x²) − erfcx(−x)`.
pub fn erfcx(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        if x < -26.7 {
            return f64::INFINITY;
        }
        return 2.0 * exp_of_square(x) - erfcx(-x);
    }
    if x < 4.0 {
        let i = (x * 8.0).round();
        let z0 = i / 8.0;
        let h = x - z0;
        let mut c_prev = ERFCX_GRID[i as usize];
        let mut c = 2.0 * z0 * c_prev - FRAC_2_SQRT_PI;
        let mut sum = c_prev + c * h;
        let mut hn = h;
        for n in 1..40 {
            let c_next = (2.0 * z0 * c + 2.0 * c_prev) / (n as f64 + 1.0);
            hn *= h;
            let term = c_next * hn;
            sum += term;
            if term.abs() <= TOL * sum.abs() {
                break;
            }
            c_prev = c;
            c = c_next;
        }
        sum
    } else {
        // erfcx(x) = 1/√π · 1/K, K = x + (1/2)/(x + (2/2)/(x + (3/2)/(x + …))).
        let f = lentz(x, 500, |n| (n * 0.5, x));
        1.0 / (f * PI.sqrt())
    }
}

/// `exp(x²)` with x² split exactly into high and low parts (so the rounding of x² does not
/// cost x²·ε relative at large |x|).
fn exp_of_square(x: f64) -> f64 {
    let hi = x * x;
    let lo = x.mul_add(x, -hi);
    hi.exp() * (1.0 + lo)
}

/// ln erfc(x), finite for every finite x (erfc underflows from x ≈ 26.6 on).
pub fn ln_erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return erfc(x).ln();
    }
    let hi = x * x;
    let lo = x.mul_add(x, -hi);
    erfcx(x).ln() - hi - lo
}

/// erfc(x), accurate to a few ulp relative for every x (from [`erfcx`]; x² split exactly).
pub fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x > 27.3 {
        return 0.0;
    }
    let hi = x * x;
    let lo = x.mul_add(x, -hi);
    erfcx(x) * (-hi).exp() * (1.0 - lo)
}

/// ln of the prefactor `x^a e^{−x} / Γ(a + 1)` (the Poisson probability of a when a is an
/// integer), without cancellation of large terms at large a.
pub fn ln_gamma_prefactor(a: f64, x: f64) -> f64 {
    if x == 0.0 {
        return f64::NEG_INFINITY;
    }
    if a < 10.0 {
        return a * x.ln() - x - ln_gamma1p(a);
    }
    let t = (x - a) / a;
    let body = if t.abs() <= 0.5 {
        a * log1pmx(t)
    } else {
        let r = x / a;
        let l = if r > 1e-300 { r.ln() } else { x.ln() - a.ln() };
        a * l - (x - a)
    };
    body - 0.5 * (2.0 * PI * a).ln() - stirling_error(a)
}

/// Which regime [`ln_gamma_pq`] uses for (a, x); public so the benchmark can report per regime.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GammaMethod {
    /// x = 0 or x = ∞: exact.
    Trivial,
    /// Temme's uniform asymptotic expansion.
    Temme,
    /// Power series of P (with the alternating form of Q for a < 1).
    Series,
    /// Continued fraction of Q.
    ContinuedFraction,
}

/// Smallest a for Temme's expansion: with 10 terms in 1/a the truncation there is below
/// 1e-16 relative (the term C_9(η)/a^9·e^{−aη²/2}/√(2πa) against Q); below it the series and
/// the continued fraction need at most a few hundred terms near λ = 1.
pub const TEMME_MIN_A: f64 = 25.0;
/// Largest |η| for Temme's expansion: the 30-term power series of each C_k(η) has radius of
/// convergence 2√π ≈ 3.5; at |η| = 1 its truncation is below 1e-17.
pub const TEMME_MAX_ETA: f64 = 1.0;

/// The regime used for (a, x); see the module table.
pub fn gamma_method(a: f64, x: f64) -> GammaMethod {
    if x == 0.0 || x == f64::INFINITY {
        GammaMethod::Trivial
    } else if a >= TEMME_MIN_A && temme_eta(a, x).abs() <= TEMME_MAX_ETA {
        GammaMethod::Temme
    } else if x < a || x < 1.5 {
        GammaMethod::Series
    } else {
        GammaMethod::ContinuedFraction
    }
}

/// η and log1pmx((x − a)/a) for Temme's expansion.
fn temme_eta(a: f64, x: f64) -> f64 {
    let t = (x - a) / a;
    if !(-0.9..=10.0).contains(&t) {
        return if t < 0.0 { -10.0 } else { 10.0 };
    }
    let e = (-2.0 * log1pmx(t)).sqrt();
    if t < 0.0 { -e } else { e }
}

/// (ln P(a, x), ln Q(a, x)): the logarithms of both regularized incomplete gamma ratios,
/// `P = γ(a, x)/Γ(a)`, `Q = Γ(a, x)/Γ(a)`, for a > 0 and x ≥ 0 (NaNs otherwise).
///
/// Each is finite wherever the true value is positive (far below the double range too),
/// with relative error of the value ≲ 1e-13 where it is ≥ 1e-300 (see the module docs for
/// the regimes and `stats::chi2` for the measured figures).
pub fn ln_gamma_pq(a: f64, x: f64) -> (f64, f64) {
    if a.is_nan() || x.is_nan() || a <= 0.0 || x < 0.0 || a == f64::INFINITY {
        return (f64::NAN, f64::NAN);
    }
    ln_gamma_pq_by(a, x, gamma_method(a, x))
}

/// (ln P, ln Q) by a given method, whatever the regime — for benchmarks and cross-checks
/// only: outside its regime a method may be slow (the series and the continued fraction
/// need O(√a) terms near x = a, up to 10^5) or inaccurate (Temme far from λ = 1 or at small
/// a). Use [`ln_gamma_pq`] for results.
pub fn ln_gamma_pq_by(a: f64, x: f64, method: GammaMethod) -> (f64, f64) {
    if a.is_nan() || x.is_nan() || a <= 0.0 || x < 0.0 || a == f64::INFINITY {
        return (f64::NAN, f64::NAN);
    }
    if x == 0.0 || x == f64::INFINITY {
        return ln_gamma_pq_trivial(x);
    }
    match method {
        GammaMethod::Trivial => ln_gamma_pq_trivial(x),
        GammaMethod::Temme => temme(a, x),
        GammaMethod::Series => {
            let ln_p = ln_p_series(a, x);
            if a < 1.0 && x <= 1.5 && ln_p > -std::f64::consts::LN_2 {
                // P > ½: Q directly (for a < 1 it can be tiny while x < a).
                (ln_p, q_small_a(a, x).ln())
            } else {
                (ln_p, ln_one_minus_exp(ln_p))
            }
        }
        GammaMethod::ContinuedFraction => {
            let ln_q = ln_q_cf(a, x);
            (ln_one_minus_exp(ln_q), ln_q)
        }
    }
}

fn ln_gamma_pq_trivial(x: f64) -> (f64, f64) {
    if x == 0.0 {
        (f64::NEG_INFINITY, 0.0)
    } else {
        (0.0, f64::NEG_INFINITY)
    }
}

/// Regularized lower incomplete gamma P(a, x) = γ(a, x)/Γ(a) (see [`ln_gamma_pq`]).
pub fn gamma_p(a: f64, x: f64) -> f64 {
    ln_gamma_pq(a, x).0.exp()
}

/// Regularized upper incomplete gamma Q(a, x) = Γ(a, x)/Γ(a) (see [`ln_gamma_pq`]).
pub fn gamma_q(a: f64, x: f64) -> f64 {
    ln_gamma_pq(a, x).1.exp()
}

/// ln P(a, x) (see [`ln_gamma_pq`]).
pub fn ln_gamma_p(a: f64, x: f64) -> f64 {
    ln_gamma_pq(a, x).0
}

/// ln Q(a, x) (see [`ln_gamma_pq`]).
pub fn ln_gamma_q(a: f64, x: f64) -> f64 {
    ln_gamma_pq(a, x).1
}

/// ln P by the series `P = x^a e^{−x}/Γ(a+1) · Σ_{n≥0} x^n/((a+1)…(a+n))` (positive terms).
fn ln_p_series(a: f64, x: f64) -> f64 {
    let mut sum = 1.0;
    let mut term = 1.0;
    let mut n = 1.0;
    while n < 100_000.0 {
        term *= x / (a + n);
        sum += term;
        if term <= TOL * sum {
            break;
        }
        n += 1.0;
    }
    ln_gamma_prefactor(a, x) + sum.ln()
}

/// Q for a < 1 and x ≤ 1.5 without forming 1 − P:
/// `Q = u + v`, `u = 1 − x^a/Γ(1+a) = −expm1(a ln x − ln Γ(1+a))`,
/// `v = x^a/Γ(1+a) · a Σ_{n≥1} (−1)^{n+1} x^n/(n!(a+n))`.
fn q_small_a(a: f64, x: f64) -> f64 {
    let w = a * x.ln() - ln_gamma1p(a);
    let u = -w.exp_m1();
    let mut s = 0.0;
    let mut t = x; // (−1)^{n+1} x^n / n!
    let mut n = 1.0;
    loop {
        let term = t / (a + n);
        s += term;
        if term.abs() <= TOL * s.abs() || n > 200.0 {
            break;
        }
        n += 1.0;
        t *= -x / n;
    }
    let v = w.exp() * a * s;
    u + v
}

/// The continued fraction b₀ + a₁/(b₁ + a₂/(b₂ + …)) by the modified Lentz method, with
/// (aₙ, bₙ) = `term(n)` for n = 1, 2, …, until a step changes the value by ≤ 1e-16
/// relative or `max_terms` terms are used. Zero denominators are replaced by 1e-300
/// (Lentz's device), so a fraction that terminates exactly (bₙ + … = 0) does not divide
/// by zero.
fn lentz(b0: f64, max_terms: u32, mut term: impl FnMut(f64) -> (f64, f64)) -> f64 {
    let tiny = 1e-300;
    let mut f = if b0 == 0.0 { tiny } else { b0 };
    let mut c = f;
    let mut d = 0.0;
    for n in 1..max_terms {
        let (an, bn) = term(n as f64);
        d = bn + an * d;
        if d == 0.0 {
            d = tiny;
        }
        c = bn + an / c;
        if c == 0.0 {
            c = tiny;
        }
        d = 1.0 / d;
        let delta = c * d;
        f *= delta;
        if (delta - 1.0).abs() <= 1e-16 {
            break;
        }
    }
    f
}

/// ln Q by Legendre's continued fraction
/// `Q = x^a e^{−x}/Γ(a+1) · a / (x+1−a − 1(1−a)/(x+3−a − 2(2−a)/(x+5−a − …)))`
/// (modified Lentz; it terminates exactly for integer a).
fn ln_q_cf(a: f64, x: f64) -> f64 {
    let f = lentz(x + 1.0 - a, 100_000, |n| {
        (-n * (n - a), x + 2.0 * n + 1.0 - a)
    });
    ln_gamma_prefactor(a, x) + a.ln() - f.ln()
}

/// Temme: `Q = ½ erfc(η√(a/2)) + e^{−aη²/2}/√(2πa) · Σ_k C_k(η) a^{−k}` and
/// `P = ½ erfc(−η√(a/2)) − (same)`; the tail on the side of η is computed directly in the
/// scaled form `e^{−aη²/2}(½ erfcx(|z|) ± S/√(2πa))`, the other by complement.
fn temme(a: f64, x: f64) -> (f64, f64) {
    let t = (x - a) / a;
    let l1 = log1pmx(t);
    let y = -a * l1; // aη²/2
    let eta = {
        let e = (-2.0 * l1).sqrt();
        if t < 0.0 { -e } else { e }
    };
    let z = y.sqrt();
    let ra = 1.0 / a;
    let mut s = 0.0;
    for ck in TEMME.iter().rev() {
        let mut c = 0.0;
        for &coef in ck.iter().rev() {
            c = c * eta + coef;
        }
        s = s * ra + c;
    }
    let r = s / (2.0 * PI * a).sqrt();
    if t >= 0.0 {
        let ln_q = -y + (0.5 * erfcx(z) + r).ln();
        (ln_one_minus_exp(ln_q), ln_q)
    } else {
        let ln_p = -y + (0.5 * erfcx(z) - r).ln();
        (ln_p, ln_one_minus_exp(ln_p))
    }
}

#[cfg(test)]
#[allow(clippy::excessive_precision)] // reference values keep all their printed digits
mod tests {
    use super::*;

    /// A few ulp: these are elementary-function-level routines.
    const TOL: f64 = 4e-16;

    fn rel(a: f64, b: f64) -> f64 {
        if a == b { 0.0 } else { ((a - b) / b).abs() }
    }

    // Expected values: fixtures/scripts/chi2_extra_reference.py's `ln_gamma` (Stirling at z + 60 with
    // 25 Bernoulli terms, 150 digits) and fixtures/scripts/special_tables.py's `erfcx` (Maclaurin
    // series of erf, 60 digits); erfcx at 10 and 1000 from the asymptotic series in 60 digits
    // (64 and 8 terms, truncation below 1e-40); log1pmx from decimal ln at 60 digits.

    #[test]
    fn ln_gamma_values() {
        let cases = [
            (0.1, 2.25271265173420590201e+0),
            (0.5, 5.72364942924700087072e-1),
            (1.00000001, -5.77215653168851219004e-9),
            (1.5, -1.20782237635245222346e-1),
            (1.999999999, -4.22784369757332791191e-10),
            (2.5, 2.84682870472919159632e-1),
            (3.7, 1.42807232666538812920e+0),
            (9.9, 1.25771799042198796842e+1),
            (10.5, 1.39406252194037636332e+1),
            (100.25, 3.60284559637764234968e+2),
            (1000000.5, 1.28155114769027656421e+7),
            (1e15, 3.35387763949106689098e+16),
        ];
        for (x, want) in cases {
            let got = ln_gamma(x);
            assert!(
                rel(got, want) <= 2.0 * TOL,
                "ln_gamma({x}) = {got:e}, want {want:e}"
            );
        }
        let cases1p = [
            (1e-10, -5.77215664819286178297e-11),
            (-0.3, 2.60867246531666500841e-1),
            (0.7, -9.58076974070658737883e-2),
            (-0.9, 2.25271265173420619132e+0),
        ];
        for (x, want) in cases1p {
            let got = ln_gamma1p(x);
            assert!(
                rel(got, want) <= 2.0 * TOL,
                "ln_gamma1p({x}) = {got:e}, want {want:e}"
            );
        }
        assert!(ln_gamma(-1.0).is_nan() && ln_gamma(0.0) == f64::INFINITY);
    }

    #[test]
    fn erfcx_values() {
        let cases = [
            (0.0, 1.0),
            (0.3, 7.34599334567655149920e-1),
            (1.7, 2.91663297075343472527e-1),
            (3.99, 1.37324040914229704324e-1),
            (4.01, 1.36676367429949153696e-1),
            (10.0, 5.61409927438225858575e-2),
            (1000.0, 5.64189301453387654200e-4),
        ];
        for (x, want) in cases {
            let got = erfcx(x);
            assert!(
                rel(got, want) <= 2.0 * TOL,
                "erfcx({x}) = {got:e}, want {want:e}"
            );
        }
        // erfc(x) + erfc(−x) = 2 and the log form far out (erfc(30) = erfcx(30)·e^{−900}).
        assert!(rel(erfc(-0.3) + erfc(0.3), 2.0) <= TOL);
        assert!(rel(ln_erfc(30.0), erfcx(30.0).ln() - 900.0) <= TOL);
    }

    #[test]
    fn log1pmx_values() {
        let cases = [
            (1e-8, -4.99999996666666712589e-17),
            (-0.3, -5.66749439387323741545e-2),
            (0.5, -9.45348918918356180220e-2),
            (3.0, -1.61370563888010938117e+0),
            (-0.999, -5.90875527898213616476e+0),
        ];
        for (x, want) in cases {
            let got = log1pmx(x);
            assert!(
                rel(got, want) <= 2.0 * TOL,
                "log1pmx({x}) = {got:e}, want {want:e}"
            );
        }
    }

    #[test]
    fn binomial_coefficients() {
        // Exact integers: C(10, 3) = 120, C(60, 30) = 118264581564861424, C(1000, 1) = 1000.
        assert!(rel(ln_binomial(10, 3), 120f64.ln()) <= 4.0 * TOL);
        assert!(rel(ln_binomial(60, 30), 118_264_581_564_861_424f64.ln()) <= 4.0 * TOL);
        assert!(rel(ln_binomial(1000, 999), 1000f64.ln()) <= 4.0 * TOL);
        assert_eq!(ln_binomial(5, 0), 0.0);
        assert_eq!(ln_binomial(5, 6), f64::NEG_INFINITY);
    }

    #[test]
    fn gamma_identities() {
        // Q(1, x) = e^{−x} exactly; P(½, x) = erf(√x).
        // The tolerance grows with the exponent: a value e^{−l} computed through its
        // logarithm carries ~ulp(l) of relative error (here l = x, or ln(1/x) for P ≈ x).
        for x in [1e-300f64, 1e-5, 0.5, 1.0, 3.0, 40.0, 700.0] {
            let tol = 4.0 * TOL * (1.0 + x + x.ln().abs());
            assert!(rel(gamma_q(1.0, x), (-x).exp()) <= tol, "Q(1, {x})");
            assert!(rel(ln_gamma_q(1.0, x), -x) <= tol, "ln Q(1, {x})");
        }
        for x in [0.01f64, 0.7, 2.0, 20.0] {
            let tol = 8.0 * TOL * (1.0 + x);
            let (q, e) = (gamma_q(0.5, x), erfc(x.sqrt()));
            assert!(rel(q, e) <= tol, "Q(½, {x}) = {q:e}, erfc = {e:e}");
        }
        assert!(ln_gamma_pq(0.0, 1.0).0.is_nan() && ln_gamma_pq(1.0, -1.0).1.is_nan());
    }

    #[test]
    fn temme_agrees_with_series_and_fraction_at_the_switch() {
        // At a = TEMME_MIN_A both methods are valid near λ = 1; they must agree closely.
        for a in [TEMME_MIN_A, 40.0, 100.0] {
            for lam in [0.5, 0.9, 0.99, 1.0, 1.01, 1.1, 1.8] {
                let x = a * lam;
                let t = temme(a, x);
                let other = if x < a {
                    let lp = ln_p_series(a, x);
                    (lp, ln_one_minus_exp(lp))
                } else {
                    let lq = ln_q_cf(a, x);
                    (ln_one_minus_exp(lq), lq)
                };
                let (p, q) = (t.0.exp(), t.1.exp());
                assert!(rel(p, other.0.exp()) <= 2e-14, "P a = {a}, λ = {lam}");
                assert!(rel(q, other.1.exp()) <= 2e-14, "Q a = {a}, λ = {lam}");
            }
        }
    }
}
