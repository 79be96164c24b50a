//! The one-sided Kolmogorov–Smirnov statistic D_n^+ = max_i (i/n − U_(i)) (Smirnov).
//!
//! D_n^- has the same distribution as D_n^+ by symmetry, so everything here serves both.
//!
//! # Method
//! * **Upper tail** P(D_n^+ ≥ d): the Birnbaum–Tingey (1951) sum
//!   `Σ_{j=0}^{⌊n(1−d)⌋} C(n,j) d (d + j/n)^(j−1) (1 − d − j/n)^(n−j)`, all terms positive.
//!   Each term is written as `a/(a+j)` times the binomial probability `b(j; n, (a+j)/n)` with
//!   `a = n·d`, and that probability is evaluated in Loader's saddle-point form
//!   (`stirlerr` and `bd0`, the offsets j − (a + j) = −a and (n − j) − (n − j − a) = a
//!   passed to bd0 exactly), so no large logarithms cancel: the log of a term is accurate
//!   to ~2e-15 absolute at n = 10^7 (checked against 45-digit arithmetic at j = 3·10^3 …
//!   10^7 − 10^4). The terms are summed in log-scaled form, so the log of the tail stays
//!   finite far below 1e-300. Three evaluations of the same sum, the first that applies:
//!   1. **Trapezoid integral** (cost 57–165 term evaluations, 5–9 µs in release, at any
//!      n). For real j the term is an analytic bell (δ = `stirlerr` of a real argument:
//!      the Stirling series from 20 on, error < 1e-17, a recurrence below); when the terms
//!      near both ends are negligible, Poisson summation makes the integer sum equal to
//!      ∫ term(j) dj up to the Fourier transform of the bell at 2π, i.e. to e^(−2π²σ²)
//!      for a width σ of many units. The integral is taken by the trapezoid rule in
//!      s = logit((a + j)/n), which sends the branch points j = −a and j = n − a to ±∞
//!      and turns the skewed bell (its left tail ~exp(−a²/2j)) into a near-Gaussian one in
//!      s, where the trapezoid rule converges geometrically. The peak comes from a
//!      safeguarded Newton iteration on ln G(s) (G = term·dj/ds, asymptotic digamma
//!      derivatives); the step is h = min(σ_s/2, ¼) with σ_s from the curvature at the
//!      peak; nodes go out from the peak until ln G is 46 below its maximum (1e-20) and
//!      falling; then the midpoints are added (h/2) and the result is accepted when the
//!      two sums agree to 1e-9 (the error of the h/2 sum is then ~1e-18: halving h at
//!      least squares the error of a geometrically convergent rule; measured, the h sum is
//!      already within rounding everywhere on the test grid). The path declines, falling
//!      back to 2. or 3., when ⌊n(1 − d)⌋ < 400 or n·d < 20, when a node still within
//!      e^(−46) of the peak has j or n − j below 20 or varies on less than ~3 units of j
//!      (|d² ln term/dj²| > 0.1: the integer sum and the integral could differ there),
//!      when a node falls outside 1 ≤ j < n − a, or when it would cost more than half the
//!      exact sum. Measured, it is taken wherever n·d ≳ 100 and d ≤ 0.7: for the
//!      two-sided KS upper tail (n·d² ≥ 5) from n = 2000 on, and in the one-sided body
//!      for n·d² ≥ 0.1 at n = 10^5, ≥ 0.01 at n = 10^6.
//!   2. **Window** (⌊n(1 − d)⌋ ≥ 400): the exact terms within e^(−46) of the largest, found
//!      by bisection on the sign of term(j + 1) − term(j) (unimodal terms) and walking out
//!      to both sides; 2·log₂ n + (width of the bell) evaluations — e.g. ~140 at
//!      n = 10^5, d = 0.9, where the bell is a few units wide next to j = 0, but all n at
//!      n·d ≲ 70.
//!   3. **Exact**: every term (⌊n(1 − d)⌋ < 400), one `exp`, two logs and a square root
//!      per term, about 50 ns each in release. It stays the reference for 1. and 2. in the
//!      tests.
//! * **Lower tail** P(D_n^+ < d): where it is below ½ and n·d ≤ [`ALT_MAX_ND`], the
//!   complementary form of the same Abel identity, a short alternating sum over k < n·d
//!   with cancellation measured below 25 (exact d(1+d)^(n−1) for n·d ≤ 1), kept where its
//!   rounding (terms · ε · Σ|t|) is below that of 1 − sf (about 5ε·sf); otherwise 1 − sf.
//!   Where the sum is used, ln sf = ln(1 − cdf) comes from it by `ln_1p` (sf is near 1
//!   there: its log from the rounded sf would be off by up to 8e-8 relative at n = 2,
//!   d = 1e-9), and `cdf` returns the sum itself, not the exp of its log.
//!
//! * **Small upper tails as values**: below ln sf = −100 ([`DIRECT_BELOW_LN`]) [`sf`] does
//!   not return exp(ln sf), which would carry |ln sf|·ε (1.1e-13 at sf = 1.2e-225), but sums
//!   the same window of terms as double-double numbers with a wide exponent
//!   ([`crate::stats::wide`]), each exact to ~1e-30, so the value is rounded once
//!   ([`sf_direct`]); `ln_cdf` is then −sf from that value. Where the window is wider than
//!   10^5 terms (n ≳ 10^6 at such tails) the value stays exp(ln sf).
//!
//! # Accuracy
//! Against every row of `fixtures/reference/ks_one_sided.csv` (n ≤ 10^5; tally printed by
//! the reference tests in `tests/ks.rs`): the values sf and cdf within 8e-14 relative
//! wherever they are ≥ 1e-300 (compared as values), ln sf to a few ulp, and ≤ 1.6 ulp
//! relative for ln sf below 1e-300; the independent 60-digit points of
//! `tests/accuracy_points.rs` (sf down to 1e-251 at n = 20000) within 1e-13 for every value
//! and every ln. The fast paths against
//! the exact sum on n = 2000 … 10^7, n·d² = 0.01 … 5000 and d up to 1 − 450/n (the
//! ignored sweep in the tests, with 400 random cases): |Δ ln sf| ≤ 4.2e-15 where
//! |ln sf| ≤ 1 and ≤ 4 ulp of |ln sf| beyond. At n = 10^6 … 10^7 both paths match an independent 45-digit evaluation
//! to a few ulp (before the exact offsets in bd0 and the less frequent rescaling of the
//! log-scaled sum, the exact sum was off by up to 1.3e-12 relative at n = 10^7).
//!
//! Domain: n ≥ 1, d ∈ [0, 1]; d = 0 gives sf = 1, d = 1 gives sf = 0. n = 0, NaN or d
//! outside [0, 1] is an error (a statistic outside [0, 1] cannot come from a sample).

use crate::stats::PValue;
use crate::stats::consts::LN_SQRT_2PI_NEXT_DOWN;
use crate::stats::kernels::{bd0_diff, ln_one_minus_exp, nd_exact, stirlerr};
use crate::stats::wide::Wide;
use crate::{Error, Result};

/// Largest n·d for which the lower tail uses the alternating complementary sum: its
/// cancellation (largest term over the sum) is ~20 at n·d = 5 and ~5000 at n·d = 10,
/// independently of n (checked in exact rationals), so up to 8 it costs ≲ 1e-13.
pub const ALT_MAX_ND: f64 = 8.0;

pub(crate) fn check(n: u64, d: f64, what: &str) -> Result<()> {
    if n == 0 {
        return Err(Error::invalid(
            format!("{what}: n"),
            "must be at least 1, got 0",
        ));
    }
    if d.is_nan() {
        return Err(Error::invalid(format!("{what}: d"), "is NaN"));
    }
    if !(0.0..=1.0).contains(&d) {
        return Err(Error::invalid(
            format!("{what}: d"),
            format!("must be in [0, 1] (a KS statistic), got {d}"),
        ));
    }
    Ok(())
}

/// ln P(D_n^+ ≥ d) by the Birnbaum–Tingey sum, for 0 < d < 1 (no validation): the
/// trapezoid integral where it applies, else the window of significant terms, else every
/// term (see the module docs).
pub(crate) fn ln_sf_bt(n: u64, d: f64) -> f64 {
    ln_sf_bt_traced(n, d).0
}

/// Which evaluation of the Birnbaum–Tingey sum [`ln_sf_bt`] used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BtPath {
    /// Every term j = 0 … ⌊n(1 − d)⌋.
    Exact,
    /// The terms within e^(−46) of the largest, with this many term evaluations.
    Window(usize),
    /// The trapezoid integral over s = logit((n·d + j)/n), with this many term evaluations
    /// (Newton steps included).
    Trapezoid(usize),
}

/// [`ln_sf_bt`] and the path it took.
pub(crate) fn ln_sf_bt_traced(n: u64, d: f64) -> (f64, BtPath) {
    if let Some((v, evals)) = trapezoid::ln_sum(n, d, &trapezoid::Params::DEFAULT) {
        return (v, BtPath::Trapezoid(evals));
    }
    let t = IntTerms::new(n, d);
    if t.last >= WINDOW_MIN_TERMS {
        let (v, evals) = t.ln_sum_window();
        return (v, BtPath::Window(evals));
    }
    (t.ln_sum_all(), BtPath::Exact)
}

/// ln P(D_n^+ ≥ d) by the exact Birnbaum–Tingey sum, term by term (the reference for the
/// fast paths), for 0 < d < 1 (no validation).
#[cfg(test)]
pub(crate) fn ln_sf_bt_exact(n: u64, d: f64) -> f64 {
    IntTerms::new(n, d).ln_sum_all()
}

/// From this many terms (⌊n(1 − d)⌋ ≥ it) on, a sum the trapezoid path declines is
/// restricted to the window of terms within [`WINDOW_CUT`] of the largest.
const WINDOW_MIN_TERMS: u64 = 400;

/// Terms more than this far (in ln) below the largest one, in the monotone tails, are
/// left out of the windowed sum: e^(−46) = 1e-20, and the tails beyond fall faster than
/// geometrically, so the omitted mass is ≲ 1e-20 of the sum.
const WINDOW_CUT: f64 = 46.0;

/// The Birnbaum–Tingey terms for integer j, in Loader's form.
struct IntTerms {
    n: u64,
    nf: f64,
    d: f64,
    a: f64,
    a_lo: f64,
    st_n: f64,
    /// The last j with n − j − n·d > 0 (and j < n).
    last: u64,
}

impl IntTerms {
    fn new(n: u64, d: f64) -> IntTerms {
        let nf = n as f64;
        let (a, a_lo) = nd_exact(n, d);
        let mut t = IntTerms {
            n,
            nf,
            d,
            a,
            a_lo,
            st_n: stirlerr(n),
            last: 0,
        };
        // ⌊n − n·d⌋ from the floor of the rounded value, corrected by the exact sign test.
        let mut j = (((nf - a) - a_lo).floor().max(0.0) as u64).min(n - 1);
        while j + 1 < n && t.q(j + 1) > 0.0 {
            j += 1;
        }
        while j > 0 && t.q(j) <= 0.0 {
            j -= 1;
        }
        t.last = j;
        t
    }

    /// n − j − n·d, accurately (Sterbenz makes the first subtraction exact near 0).
    fn q(&self, j: u64) -> f64 {
        ((self.n - j) as f64 - self.a) - self.a_lo
    }

    /// ln of term j, for 0 ≤ j ≤ `last`.
    fn ln(&self, j: u64) -> f64 {
        if j == 0 {
            // (1 − d)^n.
            return self.nf * (-self.d).ln_1p();
        }
        let (a, a_lo, nf) = (self.a, self.a_lo, self.nf);
        let jf = j as f64;
        let q = self.q(j);
        let p = (jf + a) + a_lo; // n·p = a + j
        let nj = (self.n - j) as f64;
        // j − n·p = −n·d and (n − j) − q = n·d exactly: pass them to bd0 unrounded.
        let ad = a + a_lo;
        self.st_n - stirlerr(j) - stirlerr(self.n - j) - bd0_diff(jf, p, -ad) - bd0_diff(nj, q, ad)
            + (a / p * (nf / (jf * nj)).sqrt()).ln()
            - LN_SQRT_2PI_NEXT_DOWN
    }

    /// ln Σ_{j=0}^{last} term(j), every term (about 40 ns each in release).
    fn ln_sum_all(&self) -> f64 {
        let mut s = LogSum::new(self.ln(0));
        for j in 1..=self.last {
            s.add(self.ln(j));
        }
        s.ln()
    }

    /// The same sum restricted to the terms within [`WINDOW_CUT`] of the largest (see
    /// [`Self::window`]). Returns the number of terms evaluated too.
    fn ln_sum_window(&self) -> (f64, usize) {
        let (s, _, evals) = self.window();
        (s.ln(), evals)
    }

    /// The terms within [`WINDOW_CUT`] of the largest: the peak by bisection on the sign
    /// of term(j + 1) − term(j) (the terms are unimodal in j), then outward in both
    /// directions until a term is that far below the largest and falling. Returns their
    /// log-scaled sum, the range of j summed, and the number of terms evaluated.
    fn window(&self) -> (LogSum, (u64, u64), usize) {
        let (mut lo, mut hi) = (0u64, self.last);
        let mut evals = 0usize;
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if self.ln(mid + 1) > self.ln(mid) {
                lo = mid + 1;
            } else {
                hi = mid;
            }
            evals += 2;
        }
        let peak = lo;
        let mut s = LogSum::new(self.ln(peak));
        evals += 1;
        let mut walk = |range: &mut dyn Iterator<Item = u64>, s: &mut LogSum| {
            let mut prev = f64::INFINITY;
            let mut end = peak;
            for j in range {
                let l = self.ln(j);
                evals += 1;
                s.add(l);
                end = j;
                if l < s.top - WINDOW_CUT && l < prev {
                    break;
                }
                prev = l;
            }
            end
        };
        let right = walk(&mut (peak + 1..=self.last), &mut s);
        let left = walk(&mut (0..peak).rev(), &mut s);
        (s, (left, right), evals)
    }

    /// Term j as a double-double number ([`Wide`]): C(n, j)·d·(d + j/n)^(j−1)·
    /// (1 − d − j/n)^(n−j) with both bases from the exact n·d (relative error ~1e-30),
    /// given C(n, j).
    fn wide(&self, j: u64, binom: Wide) -> Wide {
        let (a, a_lo, nf) = (self.a, self.a_lo, self.nf);
        // n − j − n·d and j + n·d, each as an exact two-sum plus the low part of n·d.
        let (s, e) = two_sum((self.n - j) as f64, -a);
        let x = Wide::from_sum(s, e - a_lo).div_f64(nf);
        let power = x.powu(self.n - j);
        if j == 0 {
            // d·(d)^(−1)·(1 − d)^n.
            return power;
        }
        let (s, e) = two_sum(j as f64, a);
        let p = Wide::from_sum(s, e + a_lo).div_f64(nf);
        binom.mul_f64(self.d).mul(p.powu(j - 1)).mul(power)
    }
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// Below this ln sf, [`sf`] sums the terms as double-double numbers instead of returning
/// exp(ln sf), whose error |ln sf|·ε would exceed ~1e-14 (2.2e-14 at ln sf = −100).
pub(crate) const DIRECT_BELOW_LN: f64 = -100.0;

/// At most this many terms in the window for the double-double sum (~0.3 µs a term, plus
/// ~60 ns per unit of j to reach the window's binomial coefficient): ≲ 30 ms.
const DIRECT_MAX_TERMS: u64 = 100_000;

/// P(D_n^+ ≥ d) as a value to ~1 ulp where the tail is small (ln sf < [`DIRECT_BELOW_LN`]):
/// the terms within e^(−46) of the largest (the same window as the log-scaled sum) summed
/// as [`Wide`] numbers, each exact to ~1e-30, so the only rounding is the final one (the
/// omitted terms are below 1e-19 of the sum). `None` where the window is too wide (large
/// n at moderate tails: the value is then exp(ln sf), ~|ln sf|·2ε) or the value is not a
/// normal double.
pub(crate) fn sf_direct(n: u64, d: f64) -> Option<f64> {
    if !(d > 0.0 && d < 1.0) {
        return None;
    }
    let t = IntTerms::new(n, d);
    let (s, (left, right), _) = t.window();
    let ln = s.ln();
    if !(ln < DIRECT_BELOW_LN && ln > -700.0) || right - left >= DIRECT_MAX_TERMS {
        return None;
    }
    // C(n, left), from the nearer end (C(n, j) = C(n, n − j)).
    let k = left.min(n - left);
    let mut binom = (0..k).fold(Wide::ONE, |c, i| {
        c.mul_f64((n - i) as f64).div_f64((i + 1) as f64)
    });
    let mut sum = Wide::ZERO;
    for j in left..=right {
        sum = sum.add(t.wide(j, binom));
        binom = binom.mul_f64((n - j) as f64).div_f64((j + 1) as f64);
    }
    let v = sum.to_f64();
    (v >= f64::MIN_POSITIVE).then_some(v)
}

/// Σ exp(l_i) kept as r + ln Σ exp(l_i − r) with Neumaier's compensation (up to 10^7
/// terms), so that the log stays finite however small the terms. The reference r moves up
/// only when a term exceeds it by [`LOGSUM_SLACK`]: rescaling the sum at every new
/// maximum (10^6 times on the way up to the peak at n = 10^7) cost 3e-14 in rounding.
struct LogSum {
    /// The reference r.
    r: f64,
    /// The largest l so far.
    top: f64,
    sum: f64,
    comp: f64,
}

/// How far a term may exceed the reference before the sum is rescaled: e^40 ≈ 2e17, so
/// the scaled sum stays below ~1e25 for 10^7 terms.
const LOGSUM_SLACK: f64 = 40.0;

impl LogSum {
    fn new(l0: f64) -> LogSum {
        LogSum {
            r: l0,
            top: l0,
            sum: 1.0,
            comp: 0.0,
        }
    }

    fn add(&mut self, l: f64) {
        self.top = self.top.max(l);
        if l > self.r + LOGSUM_SLACK {
            let f = (self.r - l).exp();
            self.sum *= f;
            self.comp *= f;
            self.r = l;
        }
        let term = (l - self.r).exp();
        let t = self.sum + term;
        self.comp += if self.sum >= term {
            (self.sum - t) + term
        } else {
            (term - t) + self.sum
        };
        self.sum = t;
    }

    fn ln(&self) -> f64 {
        self.r + (self.sum + self.comp).ln()
    }
}

/// P(D_n^+ < d) by the alternating complementary sum (for small n·d; no validation), with
/// the sum of the absolute values of its terms and their number (its rounding error is
/// about terms·ε·Σ|t|).
fn cdf_alternating(n: u64, d: f64) -> (f64, f64, u64) {
    let nf = n as f64;
    let (a, a_lo) = nd_exact(n, d);
    let mut s = 0.0;
    let mut abs = 0.0;
    let mut binom = 1.0; // C(n, k)
    let mut k: u64 = 0;
    while (k as f64) < a && k < n {
        let kf = k as f64;
        let r = ((a - kf) + a_lo) / nf; // d − k/n > 0
        let t = binom * d * ((nf - kf - 1.0) * r.ln_1p()).exp() * r.powi(k as i32);
        if k.is_multiple_of(2) {
            s += t;
        } else {
            s -= t;
        }
        abs += t;
        binom *= (nf - kf) / (kf + 1.0);
        k += 1;
    }
    (s, abs, k)
}

/// Both tails as logs: (ln P(D_n^+ ≥ d), ln P(D_n^+ < d)), each computed where it is
/// accurate.
fn ln_tails(n: u64, d: f64) -> (f64, f64) {
    if d == 0.0 {
        return (0.0, f64::NEG_INFINITY);
    }
    if d >= 1.0 {
        return (f64::NEG_INFINITY, 0.0);
    }
    let ln_sf = ln_sf_bt(n, d);
    if let Some(c) = small_cdf(n, d, ln_sf) {
        // sf = 1 − c is near 1: its log from the complement, never from the rounded sum.
        return ((-c).ln_1p().min(0.0), c.ln().min(0.0));
    }
    (ln_sf.min(0.0), ln_one_minus_exp(ln_sf).min(0.0))
}

/// P(D_n^+ < d) by the alternating sum where it is the small tail (sf > ½,
/// n·d ≤ [`ALT_MAX_ND`]) and more accurate than 1 − sf; `None` elsewhere.
///
/// The sum's error is about k·ε·Σ|t| (k terms), that of 1 − sf about 5ε·sf (the sf's own
/// few ulp); the sum is kept where k·Σ|t| < 5·sf. So a lower tail of 1e-9 (n = 2,
/// d = 1e-9) comes from the sum, exact to rounding, while in the centre (√n·d ≈ 0.13–0.26,
/// lower tail ≈ 0.01–0.1, cancellation ~20) 1 − sf is the better one (the sum was
/// ~1e-13 off there, and cdf + sf − 1 reached 2e-14).
fn small_cdf(n: u64, d: f64, ln_sf: f64) -> Option<f64> {
    if n as f64 * d > ALT_MAX_ND || ln_sf <= -std::f64::consts::LN_2 {
        return None;
    }
    let (c, abs, k) = cdf_alternating(n, d);
    (k as f64 * abs < 5.0 * ln_sf.exp()).then_some(c)
}

/// P(D_n^+ ≥ d), exact (Birnbaum–Tingey; see the module docs for method and accuracy): a
/// small tail as a value summed in double-double ([`sf_direct`]), not exp of its log.
pub fn sf(n: u64, d: f64) -> Result<f64> {
    let l = ln_sf(n, d)?;
    if l < DIRECT_BELOW_LN
        && let Some(v) = sf_direct(n, d)
    {
        return Ok(v);
    }
    Ok(l.exp())
}

/// ln P(D_n^+ ≥ d): finite however small the tail (e.g. ≈ −2nd² for large n·d²).
pub fn ln_sf(n: u64, d: f64) -> Result<f64> {
    check(n, d, "smirnov")?;
    Ok(ln_tails(n, d).0)
}

/// P(D_n^+ < d) = P(D_n^+ ≤ d) (the distribution is continuous for d > 0), computed
/// directly in the lower tail.
pub fn cdf(n: u64, d: f64) -> Result<f64> {
    check(n, d, "smirnov")?;
    if d > 0.0
        && d < 1.0
        && let Some(c) = small_cdf(n, d, ln_sf_bt(n, d))
    {
        // The sum itself, not exp(ln c) (which would add |ln c|·ε: 2.4e-14 at d = 1e-300).
        return Ok(c.min(1.0));
    }
    Ok(ln_tails(n, d).1.exp())
}

/// ln P(D_n^+ ≤ d).
pub fn ln_cdf(n: u64, d: f64) -> Result<f64> {
    check(n, d, "smirnov")?;
    let (s, c) = ln_tails(n, d);
    if s < DIRECT_BELOW_LN
        && let Some(v) = sf_direct(n, d)
    {
        // ln(1 − sf) = −sf to the last bit when sf < e^(−100).
        return Ok(-v);
    }
    Ok(c)
}

/// The p-value of an observed D_n^+ = d: p = P(D_n^+ ≥ d), 1 − p = P(D_n^+ < d), each tail
/// computed directly.
pub fn pvalue(n: u64, d: f64) -> Result<PValue> {
    check(n, d, "smirnov")?;
    let (s, c) = ln_tails(n, d);
    Ok(PValue::from_ln_tails(s, c))
}

/// Asymptotic P(D_n^+ ≥ d) ≈ exp(−(6nd + 1)² / (18n)) = exp(−2nd² − 2d/3 − 1/(18n)).
///
/// The plain limit exp(−2nd²) with the first finite-n correction of Smirnov's expansion
/// (the −2d/3 term, i.e. the factor 1 − 2x/(3√n) at x = √n·d, exponentiated) — cheap and
/// good to a few parts in 10^3 at n = 100 and ~1e-4 relative at n = 10^4 in the centre
/// (measured in `benches/ks_accuracy.rs`); not for verdicts that need more digits.
pub fn asymptotic_sf(n: u64, d: f64) -> Result<f64> {
    check(n, d, "smirnov")?;
    let nf = n as f64;
    let t = 6.0 * nf * d + 1.0;
    Ok((-(t * t) / (18.0 * nf)).exp().min(1.0))
}

/// The fast path of [`ln_sf_bt`]: the sum of the Birnbaum–Tingey terms as an integral,
/// by the trapezoid rule in the variable s = logit(u), u = (n·d + j)/n.
mod trapezoid {
    use crate::stats::consts::LN_SQRT_2PI_NEXT_DOWN;
    use crate::stats::kernels::{STIRLERR_SERIES_MIN, bd0_diff, nd_exact, stirlerr, stirlerr_real};

    /// Largest curvature |d² ln term/dj²| allowed at the outermost nodes that carry weight
    /// (ln G within `cut` of the peak): there the terms vary on a scale of ≥ 1/√0.1 ≈ 3
    /// units of j, so the integer sum and the integral agree to ~e^(−2π²·10) locally.
    const CURV_MAX: f64 = 0.1;

    /// Tuning of the fast path (a struct so that the tests can vary it).
    #[derive(Debug, Clone, Copy)]
    pub(super) struct Params {
        /// Initial step as a fraction of the peak's standard deviation in s.
        pub c_h: f64,
        /// Largest initial step in s.
        pub h_max: f64,
        /// Nodes are added outward until ln G falls this far below its maximum.
        pub cut: f64,
        /// Accept level k when |S_k − S_(k−1)| ≤ tol·S_k.
        pub tol: f64,
        /// Most halvings of the step.
        pub max_level: u32,
        /// Fewest terms ⌊n(1 − d)⌋ + 1 for which the fast path is tried.
        pub min_terms: u64,
        /// Smallest n·d for which it is tried (below it the j ≈ 0 terms matter).
        pub min_nd: f64,
    }

    impl Params {
        pub(super) const DEFAULT: Params = Params {
            c_h: 0.5,
            h_max: 0.25,
            cut: 46.0,
            tol: 1e-9,
            max_level: 4,
            min_terms: 400,
            min_nd: 20.0,
        };
    }

    /// The terms as a function of a real j, and the change of variable.
    struct Terms {
        nf: f64,
        ln_n: f64,
        a: f64,
        a_lo: f64,
        st_n: f64,
    }

    /// One node: j and x = n − j (exactly), and ln G = ln term(j) + ln dj/ds.
    struct Node {
        j: f64,
        x: f64,
        u: f64,
        v: f64,
        ln_jac: f64,
    }

    impl Terms {
        /// The node at s: u = 1/(1 + e^(−s)), v = 1 − u, j = n·u − n·d, snapped so that
        /// n − j is exact (the snap moves j by at most half an ulp of n).
        fn node(&self, s: f64) -> Node {
            let e = (-s.abs()).exp();
            let (u, v) = if s >= 0.0 {
                (1.0 / (1.0 + e), e / (1.0 + e))
            } else {
                (e / (1.0 + e), 1.0 / (1.0 + e))
            };
            let j0 = if u <= 0.5 {
                (self.nf * u - self.a) - self.a_lo
            } else {
                ((self.nf - self.a) - self.a_lo) - self.nf * v
            };
            let x = self.nf - j0;
            let j = self.nf - x;
            let ln_jac = self.ln_n - s.abs() - 2.0 * e.ln_1p();
            Node { j, x, u, v, ln_jac }
        }

        /// n − j − n·d, accurate (x is exact).
        fn q(&self, x: f64) -> f64 {
            (x - self.a) - self.a_lo
        }

        /// Whether the term at this node may be evaluated by [`Terms::ln_g`].
        fn valid(&self, nd: &Node) -> bool {
            nd.j >= 1.0 && nd.x >= 1.0 && self.q(nd.x) > 0.0
        }

        /// Whether a node that carries weight is where the integer sum equals the
        /// integral: δ by its series (j, n − j ≥ [`STIRLERR_SERIES_MIN`]) and the terms smooth on
        /// the unit scale (|d² ln term/dj²| ≤ [`CURV_MAX`]).
        fn smooth(&self, nd: &Node) -> bool {
            nd.j >= STIRLERR_SERIES_MIN
                && nd.x >= STIRLERR_SERIES_MIN
                && self.lj_derivs(nd).1.abs() <= CURV_MAX
        }

        /// ln G(s) = ln term(j) + ln(dj/ds), in Loader's form as in the exact sum.
        fn ln_g(&self, nd: &Node) -> f64 {
            let (j, x) = (nd.j, nd.x);
            let p = (j + self.a) + self.a_lo;
            let q = self.q(x);
            let ad = self.a + self.a_lo;
            self.st_n
                - stirlerr_real(j)
                - stirlerr_real(x)
                - bd0_diff(j, p, -ad)
                - bd0_diff(x, q, ad)
                + (self.a / p * (self.nf / (j * x)).sqrt()).ln()
                - LN_SQRT_2PI_NEXT_DOWN
                + nd.ln_jac
        }

        /// (d/dj, d²/dj²) of ln term(j), from asymptotic digamma and trigamma values
        /// (relative error O(j^-4); only used to place the peak, set the step and check
        /// smoothness — the sum does not depend on their accuracy).
        fn lj_derivs(&self, nd: &Node) -> (f64, f64) {
            let (j, x, a) = (nd.j, nd.x, self.a);
            let p = (j + a) + self.a_lo;
            let q = self.q(x);
            // ψ(y + 1) − ln y and ψ'(y + 1), to O(y^-4).
            let psi_r = |y: f64| 0.5 / y - 1.0 / (12.0 * y * y);
            let tri = |y: f64| 1.0 / y - 0.5 / (y * y) + 1.0 / (6.0 * y * y * y);
            let l1 = (x * p / (j * q)).ln() + psi_r(x) - psi_r(j) - (a + 1.0) / p - a / q;
            let l2 = -tri(x) - tri(j) + 1.0 / p + (a + 1.0) / (p * p) + 1.0 / q - a / (q * q);
            (l1, l2)
        }

        /// (d/ds, d²/ds²) of ln G.
        fn derivs(&self, nd: &Node) -> (f64, f64) {
            let (l1, l2) = self.lj_derivs(nd);
            let jac = self.nf * nd.u * nd.v;
            let w = nd.v - nd.u;
            (
                l1 * jac + w,
                l2 * jac * jac + l1 * jac * w - 2.0 * nd.u * nd.v,
            )
        }
    }

    /// ln Σ_j term(j) as ln ∫ G(s) ds by the trapezoid rule, with the number of term
    /// evaluations; `None` where the fast path does not apply (see the module docs).
    pub(super) fn ln_sum(n: u64, d: f64, prm: &Params) -> Option<(f64, usize)> {
        let nf = n as f64;
        let (a, a_lo) = nd_exact(n, d);
        let terms_exact = ((nf - a) - a_lo).floor() + 1.0;
        if a < prm.min_nd || terms_exact < prm.min_terms as f64 {
            return None;
        }
        let t = Terms {
            nf,
            ln_n: nf.ln(),
            a,
            a_lo,
            st_n: stirlerr(n),
        };
        // At most half the exact cost, else the exact sum is the better buy.
        let budget = (terms_exact / 2.0) as usize;
        let mut evals = 0usize;

        // Peak of ln G: safeguarded Newton from the middle of the range, u = (1 + d)/2.
        let mut s = 2.0 * d.atanh();
        let mut l2 = -1.0;
        let mut converged = false;
        for _ in 0..60 {
            let nd = t.node(s);
            if !t.valid(&nd) {
                return None;
            }
            let (g1, g2) = t.derivs(&nd);
            evals += 1;
            l2 = g2;
            let step = if g2 < 0.0 {
                -g1 / g2
            } else {
                0.5 * g1.signum()
            };
            let step = step.clamp(-1.0, 1.0);
            s += step;
            if g2 < 0.0 && step.abs() < 1e-3 / (-g2).sqrt() {
                converged = true;
                break;
            }
        }
        if !converged {
            return None;
        }
        let sigma = 1.0 / (-l2).sqrt();
        let h0 = (prm.c_h * sigma).min(prm.h_max);
        let peak = t.node(s);
        if !t.valid(&peak) || !t.smooth(&peak) {
            return None;
        }
        let l_peak = t.ln_g(&peak);
        evals += 1;

        // Level 0: walk out from the peak until ln G is `cut` below its maximum and falling.
        let mut lmax = l_peak;
        let mut sum0 = 1.0;
        let mut ends = [0i64; 2];
        for (k, dir) in [1i64, -1].into_iter().enumerate() {
            let mut prev = l_peak;
            let mut last_weighty = t.node(s);
            let mut i = 0i64;
            loop {
                i += dir;
                let nd = t.node(s + i as f64 * h0);
                if !t.valid(&nd) || evals >= budget {
                    return None;
                }
                let l = t.ln_g(&nd);
                evals += 1;
                if !l.is_finite() {
                    return None;
                }
                lmax = lmax.max(l);
                sum0 += (l - l_peak).exp();
                if l < lmax - prm.cut && l < prev {
                    break;
                }
                prev = l;
                last_weighty = nd;
            }
            if !t.smooth(&last_weighty) {
                return None;
            }
            ends[k] = i;
        }
        let (i_lo, i_hi) = (ends[1], ends[0]);

        // Levels 1, 2, …: the midpoints of the previous grid, until two levels agree.
        let mut total = sum0;
        let mut h = h0;
        let mut prev_s = h0 * sum0;
        for level in 1..=prm.max_level {
            let per = 1i64 << (level - 1); // previous-level intervals per level-0 interval
            h *= 0.5;
            let mut add = 0.0;
            for m in (i_lo * per)..(i_hi * per) {
                if evals >= budget {
                    return None;
                }
                let nd = t.node(s + (2 * m + 1) as f64 * h);
                let l = t.ln_g(&nd);
                evals += 1;
                add += (l - l_peak).exp();
            }
            total += add;
            let cur = h * total;
            if (cur - prev_s).abs() <= prm.tol * cur {
                return Some((l_peak + cur.ln(), evals));
            }
            prev_s = cur;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact values for n = 1: D^+ = 1 − U, so P(D^+ ≥ d) = 1 − d.
    #[test]
    fn n_one() {
        for &d in &[0.1, 0.5, 0.9] {
            assert!((sf(1, d).unwrap() - (1.0 - d)).abs() < 1e-15);
            assert!((cdf(1, d).unwrap() - d).abs() < 1e-15);
        }
    }
}

#[cfg(test)]
mod fast_path_tests {
    use super::*;

    /// Fast paths against the exact term-by-term sum: |Δ ln sf| ≤ [`ABS_TOL`] +
    /// [`ULP_TOL`]·ε·|ln sf|. Δ ln sf is the relative error of the sf. Where ln sf is
    /// large the log itself carries ulp(|ln sf|) and every term's log is a sum of
    /// O(|ln sf|)-sized parts (bd0) rounded to a few ulps of |ln sf|, in either path: e.g. at
    /// n = 10^5, d = 0.0587 (ln sf = −345) both paths differ from the 320-bit reference
    /// by the same −5.7e-13 (3.8 ulp). Measured worst over the ignored sweep below: see
    /// its doc comment.
    const ABS_TOL: f64 = 1e-14;
    /// See [`ABS_TOL`].
    const ULP_TOL: f64 = 8.0;

    /// (|Δ ln sf| / allowed, path) of the default evaluation against the exact sum.
    fn check(n: u64, d: f64) -> (f64, BtPath) {
        let ex = ln_sf_bt_exact(n, d);
        let (v, path) = ln_sf_bt_traced(n, d);
        let allowed = ABS_TOL + ULP_TOL * f64::EPSILON * ex.abs();
        let r = (v - ex).abs() / allowed;
        assert!(
            r <= 1.0,
            "n={n} d={d} ({path:?}): {v} vs exact {ex}, |Δ| = {:.2e} > {allowed:.2e}",
            (v - ex).abs()
        );
        (r, path)
    }

    /// The statistics of the grid: n·d² from 0.01 to 5000 and d from ½ to 1 − 450/n.
    fn grid(n: u64) -> Vec<f64> {
        let nf = n as f64;
        let mut ds: Vec<f64> = [
            0.01, 0.03, 0.1, 0.3, 0.5, 1.0, 2.0, 3.7, 5.0, 9.0, 20.0, 57.0, 200.0, 700.0, 2000.0,
            5000.0,
        ]
        .iter()
        .map(|x| (x / nf).sqrt())
        .collect();
        ds.extend([
            0.5,
            0.62,
            0.7,
            0.75,
            0.8,
            0.9,
            0.97,
            1.0 - 1000.0 / nf,
            1.0 - 450.0 / nf,
        ]);
        ds.retain(|&d| d > 0.0 && d < 1.0);
        ds
    }

    /// Default suite: n = 2000, 10^4, 10^5 on the grid, and three statistics at n = 10^6
    /// (~0.3 s in the dev profile, nearly all of it the exact sums).
    #[test]
    fn fast_paths_match_exact_sum() {
        for n in [2_000u64, 10_000, 100_000] {
            for d in grid(n) {
                check(n, d);
            }
        }
        for x in [0.3, 5.0, 2000.0] {
            check(1_000_000, (x / 1e6f64).sqrt());
        }
    }

    /// The full sweep (~1 min in release): the grid at n = 2000 … 10^7 plus irregular
    /// n·d² = 0.05·1.37^k, then 400 pseudo-random cases (fixed xorshift seed) with n
    /// log-uniform in [2000, 10^7] and n·d² log-uniform in [0.005, n]. Run with
    /// `cargo test --release --lib smirnov::fast_path_tests -- --ignored --nocapture`.
    /// Measured: worst |Δ| / allowed 0.50 (4 ulp of |ln sf|, e.g. 3.9 ulp at n = 3593,
    /// d = 0.1138, ln sf ≈ −92); |Δ| ≤ 4.2e-15 where |ln sf| ≤ 1; the trapezoid path
    /// takes ≤ 165 evaluations.
    #[test]
    #[ignore]
    fn fast_paths_match_exact_sum_sweep() {
        let mut worst = 0.0f64;
        let mut most_evals = 0usize;
        let mut cases: Vec<(u64, f64)> = Vec::new();
        for n in [
            2_000u64, 3_000, 5_000, 10_000, 30_000, 100_000, 300_000, 1_000_000, 10_000_000,
        ] {
            let mut ds = grid(n);
            let mut x = 0.05f64;
            while x < 6000.0 {
                ds.push((x / n as f64).sqrt());
                x *= 1.37;
            }
            cases.extend(ds.into_iter().map(|d| (n, d)));
        }
        let mut st = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = || {
            st ^= st << 13;
            st ^= st >> 7;
            st ^= st << 17;
            (st >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..400 {
            let n = (2000.0 * 5000f64.powf(uniform())) as u64;
            let x = 0.005 * (n as f64 / 0.005).powf(uniform());
            cases.push((n, (x / n as f64).sqrt()));
        }
        for (n, d) in cases {
            if d >= 1.0 {
                continue;
            }
            let (r, path) = check(n, d);
            worst = worst.max(r);
            if let BtPath::Trapezoid(e) = path {
                most_evals = most_evals.max(e);
            }
        }
        println!("worst |Δ|/allowed {worst:.3}, trapezoid evaluations ≤ {most_evals}");
    }

    /// The trapezoid path is taken, with O(100) evaluations, wherever the terms near both
    /// ends are negligible — in particular for every two-sided KS upper tail with
    /// n·d² ≥ 5 and n ≥ 2000, d ≤ 0.7 — and the result stays a finite log at n·d² = 5000.
    #[test]
    fn trapezoid_taken_where_expected() {
        for n in [2_000u64, 10_000, 100_000, 1_000_000, 10_000_000] {
            for x in [5.0, 20.0, 200.0, 2000.0, 5000.0] {
                let d = (x / n as f64).sqrt();
                if d > 0.7 {
                    continue;
                }
                let (v, path) = ln_sf_bt_traced(n, d);
                match path {
                    BtPath::Trapezoid(e) => assert!(e <= 150, "n={n} x={x}: {e} evaluations"),
                    p => panic!("n={n} x={x}: {p:?}"),
                }
                // ln sf ≈ −2n·d² (Brownian limit; within 6 % here, the worst at d = 0.45).
                assert!(v.is_finite() && (v / (-2.0 * x) - 1.0).abs() < 0.1, "{v}");
            }
        }
        // The one-sided body: n·d = 100 … 1000 at n ≥ 10^5.
        for (n, x) in [(100_000u64, 0.1), (1_000_000, 0.01), (1_000_000, 1.0)] {
            let d = (x / n as f64).sqrt();
            assert!(matches!(ln_sf_bt_traced(n, d).1, BtPath::Trapezoid(_)));
        }
    }

    /// Near the ends the trapezoid declines: when the j ≈ 0 terms matter (n·d = 32 or
    /// 55: the term at j = 0 is within e^(−46) of the largest) and when the bell is a
    /// few units wide next to j = 0 (d = 0.9); the windowed exact sum takes over, and
    /// below 400 terms the plain exact sum.
    #[test]
    fn direct_values_agree_with_the_log_scaled_sum() {
        // Two independent evaluations of the same tail: Loader's form summed in logs, and
        // the plain products in double-double. Their logs agree to a few ulp of ln sf.
        for (n, d) in [
            (148u64, 0.8286241816),
            (1000, 0.5),
            (3000, 0.3),
            (20000, 0.12),
            (700, 0.6),
            (5000, 0.16),
        ] {
            let ln = ln_sf_bt(n, d);
            let v = sf_direct(n, d).expect("direct path");
            let diff = (v.ln() - ln).abs();
            assert!(
                diff <= 6.0 * f64::EPSILON * ln.abs(),
                "n={n} d={d}: {diff:e}"
            );
        }
        // Outside its regime it declines: a moderate tail, a value below the doubles.
        assert_eq!(sf_direct(100, 0.1), None);
        assert_eq!(sf_direct(2000, 0.5), None);
    }

    #[test]
    fn ends_fall_back() {
        let p = trapezoid::Params::DEFAULT;
        for (n, d) in [
            (10_000u64, 0.0032),
            (10_000, 0.0055),
            (100_000, 0.9),
            (10_000, 0.95),
        ] {
            assert!(trapezoid::ln_sum(n, d, &p).is_none(), "n={n} d={d}");
            assert!(matches!(ln_sf_bt_traced(n, d).1, BtPath::Window(_)));
        }
        // d = 0.9 at n = 10^5: about 140 of the 10^4 terms are evaluated.
        match ln_sf_bt_traced(100_000, 0.9).1 {
            BtPath::Window(e) => assert!(e < 200, "{e}"),
            p => panic!("{p:?}"),
        }
        assert_eq!(ln_sf_bt_traced(1_000, 0.7).1, BtPath::Exact);
        assert_eq!(ln_sf_bt_traced(300, 0.2).1, BtPath::Exact);
    }

    /// Halving the initial step (and its cap) changes the trapezoid result by no more than
    /// rounding: the accepted step is already converged.
    #[test]
    fn halving_the_step_changes_nothing() {
        let p = trapezoid::Params::DEFAULT;
        let fine = trapezoid::Params {
            c_h: p.c_h / 2.0,
            h_max: p.h_max / 2.0,
            ..p
        };
        for (n, x) in [
            (10_000u64, 1.0),
            (10_000, 5.0),
            (100_000, 200.0),
            (1_000_000, 0.3),
        ] {
            let d = (x / n as f64).sqrt();
            let (a, ea) = trapezoid::ln_sum(n, d, &p).unwrap();
            let (b, eb) = trapezoid::ln_sum(n, d, &fine).unwrap();
            assert!(eb > ea);
            assert!(
                (a - b).abs() <= ABS_TOL + ULP_TOL * f64::EPSILON * a.abs(),
                "{a} {b}"
            );
        }
    }
}
