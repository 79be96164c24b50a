//! Second-level tests: a check repeated N times on consecutive stretches of one stream, and
//! a test of its N first-level results.
//!
//! **Defect detected**: a deviation too small to show in one replication but systematic
//! across many (the N p-values are not uniform: too many small ones, or too few — "too
//! good"), and, for chi-square families, a total excess that no single replication shows.
//!
//! **Statistics and null distributions** (the N first-level p-values are i.i.d. uniform under
//! the null when the first-level statistic is continuous):
//! The first-level p-value is the upper tail p of each replication (its complement 1 − p is
//! recomputed from ln p; the stored lower tail of a discrete statistic includes its atom).
//! * KS: D_N of the p-values against U(0, 1); p-value from [`crate::stats::ks::pvalue`] (exact
//!   finite N, ~1e-13 relative; see that module).
//! * Anderson–Darling: A²_N = −N − (1/N) Σ (2i − 1)[ln u₍ᵢ₎ + ln(1 − u₍N+1−i₎)], computed from
//!   the stored logarithms of each p-value and its complement (so p = 1e-400 stays finite);
//!   p-value from [`ad_pvalue`] (asymptotic distribution by the Marsaglia–Marsaglia series,
//!   their finite-N correction, and the exact asymptotic far tail; accuracy stated there).
//! * Sum (chi-square families only): Σ X_i over the N replications is chi-square with Σ ν_i
//!   degrees of freedom exactly when each X_i is (independent replications); its p-value from
//!   [`crate::stats::chi2::pvalue`], both tails.
//!
//! **Verdict**: the smallest tail of the two or three second-level p-values, Bonferroni-adjusted
//! for their number (Holm's first step, [`crate::stats::pvalue::holm`]; valid under any
//! dependence between them), judged by the run's bands. Every component is in the figures.
//! As everywhere in [`crate::stats::pvalue`], an adjusted tail is capped at ½: a combined p
//! shown as 0.5 means "unremarkable on both sides".
//!
//! **Validity**: the first-level p-values must be continuous (chi-square, KS): for a discrete
//! statistic they are not uniform under the null, and KS/AD of them would be miscalibrated.
//! N ≥ 2 (N = 1 is the first-level check itself).
//!
//! **API** for other check modules: implement one replication as a closure returning
//! [`Step`], and call [`run_replicated`]; or call [`combine`] on [`Replicate`]s directly and
//! [`SecondLevel::apply`] to an outcome.
//!
//! Reference: L'Ecuyer & Simard, TestU01 user's guide (2007), §"second-level tests";
//! Marsaglia & Marsaglia, "Evaluating the Anderson–Darling distribution", J. Statist.
//! Software 9(2), 2004; Anderson & Darling (1954).

use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::{Bands, PValue, chi2, ecdf, ks, pvalue};
use crate::{Error, Result};

/// The most replications accepted (the p-values are kept in memory and sorted).
pub const MAX_REPLICATIONS: u64 = 1 << 20;

/// First-level p-values listed in the figures when N is at most this.
const LIST_P_UP_TO: usize = 64;

/// One first-level result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Replicate {
    /// Its p-value (continuous statistic).
    pub p: PValue,
    /// Its statistic.
    pub statistic: f64,
    /// Degrees of freedom when the statistic is chi-square distributed (enables the sum test).
    pub df: Option<f64>,
}

/// The second-level results of N replications.
#[derive(Debug, Clone, PartialEq)]
pub struct SecondLevel {
    /// N.
    pub n: usize,
    /// KS statistics of the p-values.
    pub ks: ecdf::KsStatistics,
    /// Its p-value.
    pub ks_p: PValue,
    /// Anderson–Darling A² of the p-values.
    pub ad: f64,
    /// Its p-value.
    pub ad_p: PValue,
    /// (Σ X_i, Σ ν_i, p) when every replication is chi-square.
    pub sum: Option<(f64, f64, PValue)>,
    /// The combined p-value the verdict is judged on (Bonferroni over the components).
    pub p: PValue,
}

/// The second-level tests of `reps` (N ≥ 2). Errors: fewer than 2 replications.
pub fn combine(reps: &[Replicate]) -> Result<SecondLevel> {
    let n = reps.len();
    if n < 2 {
        return Err(Error::invalid(
            "second level: N",
            format!("needs at least 2 replications, got {n}"),
        ));
    }
    // The upper-tail p of each replication, with 1 − p its exact complement (not the stored
    // lower tail, which for a discrete statistic includes the atom and exceeds 1 − p).
    let mut sorted: Vec<PValue> = reps.iter().map(|r| PValue::from_ln_p(r.p.ln_p())).collect();
    sorted.sort_by(|a, b| a.ln_p().total_cmp(&b.ln_p()));
    let mut u: Vec<f64> = sorted.iter().map(|p| p.p()).collect();
    let ks_stats = ecdf::ks_statistics(&mut u)?;
    let ks_p = ks::pvalue(n as u64, ks_stats.d.clamp(0.0, 1.0))?;
    let ad = ad_statistic_sorted(&sorted);
    let ad_p = ad_pvalue(n as u64, ad);
    let sum = if reps.iter().all(|r| r.df.is_some()) {
        let x: f64 = reps.iter().map(|r| r.statistic.max(0.0)).sum();
        let df: f64 = reps.iter().map(|r| r.df.unwrap_or(0.0)).sum();
        Some((x, df, chi2::pvalue(df, x)?))
    } else {
        None
    };
    let mut parts = vec![ks_p, ad_p];
    if let Some((_, _, p)) = sum {
        parts.push(p);
    }
    let adjusted = pvalue::holm(&parts);
    let p = adjusted
        .into_iter()
        .min_by(|a, b| a.ln_min_tail().total_cmp(&b.ln_min_tail()))
        .unwrap_or(ks_p);
    Ok(SecondLevel {
        n,
        ks: ks_stats,
        ks_p,
        ad,
        ad_p,
        sum,
        p,
    })
}

impl SecondLevel {
    /// Put the second-level figures, statistic, p-value and verdict on `outcome`.
    pub fn apply(&self, mut outcome: Outcome, bands: &Bands) -> Outcome {
        outcome.statistic = Some(Statistic {
            name: "A2 (second level)".into(),
            value: self.ad,
        });
        outcome = outcome
            .figure("replications", self.n)
            .figure("second_level_ks_D", self.ks.d)
            .figure("second_level_ks_D_plus", self.ks.d_plus)
            .figure("second_level_ks_D_minus", self.ks.d_minus)
            .figure("second_level_ks_p", self.ks_p)
            .figure("second_level_ad_A2", self.ad)
            .figure("second_level_ad_p", self.ad_p);
        if let Some((x, df, p)) = self.sum {
            outcome = outcome
                .figure("second_level_sum_chi2", x)
                .figure("second_level_sum_df", df)
                .figure("second_level_sum_p", p);
        }
        outcome.with_p(self.p, bands)
    }
}

/// The result of one replication in [`run_replicated`].
#[derive(Debug, Clone)]
pub enum Step {
    /// It ran: the outcome carries its statistic, p-value, figures and samples (its verdict
    /// is set by the driver); `df` when the statistic is chi-square.
    Done {
        /// The first-level outcome.
        outcome: Outcome,
        /// Degrees of freedom of a chi-square statistic.
        df: Option<f64>,
    },
    /// It could not run (stream ended, not applicable, or a verdict without a p-value): the
    /// outcome is returned as it is, with the samples of earlier replications added.
    Stop(Outcome),
}

/// The outcome of one replication judged alone, as [`run_replicated`] judges N = 1: a
/// finished step gets its verdict from its p-value and `bands`, a stopped one is returned as
/// it is. (Additive checks judge a tally through this, so a merged tally gets the verdict a
/// single run would.)
pub fn judge_single(step: Step, bands: &Bands) -> Outcome {
    match step {
        Step::Stop(o) => o,
        Step::Done { outcome, .. } => {
            let p = outcome.p_value.unwrap_or(PValue::from_p(0.5));
            outcome.with_p(p, bands)
        }
    }
}

/// Run `once` N times and judge: N = 1 gives the first-level outcome with its verdict; N ≥ 2
/// the second level ([`combine`]) with the first-level p-values in the figures (listed when
/// N ≤ 64; their minimum and maximum always), the last replication's own figures under
/// `last_replication`, and the samples of all replications.
pub fn run_replicated(
    reps: u64,
    bands: &Bands,
    mut once: impl FnMut(u64) -> Result<Step>,
) -> Result<Outcome> {
    let mut results = Vec::with_capacity(reps.min(MAX_REPLICATIONS) as usize);
    let mut samples = 0u64;
    let mut last: Option<Outcome> = None;
    for i in 0..reps {
        match once(i)? {
            Step::Stop(mut o) => {
                o.samples += samples;
                if reps > 1 {
                    if let Verdict::NotRun { reason } = &o.verdict {
                        o.verdict = Verdict::NotRun {
                            reason: format!(
                                "replication {} of {reps}: {reason} ({} words drawn in all)",
                                i + 1,
                                o.samples
                            ),
                        };
                    }
                    o = o.figure("replications_done", i);
                }
                return Ok(o);
            }
            Step::Done { outcome, df } => {
                samples += outcome.samples;
                let p = outcome.p_value.unwrap_or(PValue::from_p(0.5));
                let statistic = outcome.statistic.as_ref().map(|s| s.value).unwrap_or(0.0);
                results.push(Replicate { p, statistic, df });
                last = Some(outcome);
            }
        }
    }
    let Some(mut last) = last else {
        return Err(Error::invalid(
            "replications N",
            "must be at least 1, got 0",
        ));
    };
    if reps == 1 {
        return Ok(judge_single(
            Step::Done {
                outcome: last,
                df: None,
            },
            bands,
        ));
    }
    let second = combine(&results)?;
    // The figures of the last replication (its statistic, cells, bits …) move under
    // `last_replication`; statistic, p-value and verdict become the second level's.
    last.samples = samples;
    last.p_value = None;
    let figures = std::mem::take(&mut last.figures);
    last = last.figure("last_replication", figures);
    let min = results
        .iter()
        .map(|r| r.p.p())
        .fold(f64::INFINITY, f64::min);
    let max = results.iter().map(|r| r.p.p()).fold(0.0, f64::max);
    last = last
        .figure("first_level_p_min", min)
        .figure("first_level_p_max", max);
    if results.len() <= LIST_P_UP_TO {
        let list: Vec<f64> = results.iter().map(|r| r.p.p()).collect();
        last = last.figure("first_level_p", list);
    }
    Ok(second.apply(last, bands))
}

/// A² of p-values already sorted by p (ascending), from their stored logarithms:
/// ln u₍ᵢ₎ = `ln_p()` of the i-th and ln(1 − u₍N+1−i₎) = `ln_one_minus_p()` of the
/// (N+1−i)-th. +∞ when some p is exactly 0 or 1.
pub fn ad_statistic_sorted(sorted: &[PValue]) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return 0.0;
    }
    let mut s = 0.0;
    for i in 0..n {
        let w = (2 * i + 1) as f64;
        s += w * (sorted[i].ln_p() + sorted[n - 1 - i].ln_one_minus_p());
    }
    -(n as f64) - s / n as f64
}

/// A² of uniforms in (0, 1) (sorted here).
pub fn ad_statistic(u: &[f64]) -> f64 {
    let mut p: Vec<PValue> = u.iter().map(|&x| PValue::from_p(x)).collect();
    p.sort_by(|a, b| a.ln_p().total_cmp(&b.ln_p()));
    ad_statistic_sorted(&p)
}

/// The asymptotic Anderson–Darling distribution function ADinf(z) = lim P(A²_n < z).
///
/// Method: the series of Marsaglia & Marsaglia (2004, §2), written from the paper's formulas:
/// ADinf(z) = (1/z) Σ_j C(−½, j)(4j + 1) f_j(z), each f_j a power series in z/8 whose
/// coefficients follow a two-term recursion started from exp(−t)/√t and erfc(√t),
/// t = (4j + 1)²π²/(8z). Terms are summed until they no longer change the sum.
/// Accuracy: the paper's claim is ~15 digits absolute; checked in the unit tests against the
/// classical critical values and against an independent evaluation (`z = 2.492 → 0.95`).
pub fn ad_inf(z: f64) -> f64 {
    if z.is_nan() {
        return f64::NAN;
    }
    if z < 0.01 {
        // ADinf(0.01) ≈ 5e-53: below it the lower tail is taken as 0 (see ad_ln_cdf_inf).
        return 0.0;
    }
    let mut r = 1.0 / z;
    let mut sum = r * ad_series_term(z, 0);
    for j in 1..100u32 {
        r *= (0.5 - j as f64) / j as f64;
        let next = sum + (4 * j + 1) as f64 * r * ad_series_term(z, j);
        if next == sum {
            break;
        }
        sum = next;
    }
    sum.clamp(0.0, 1.0)
}

/// f_j(z) of the series: Σ_i c_i (z/8)^i / i! with c_i from the two-term recursion
/// c_i = ((i − ½ − t)·c_{i−1} + t·c_{i−2})/i, started from c₀ = (π/√2)e^{−t}/√t and
/// c₁ = (π^{3/2}/√2)·erfc(√t).
fn ad_series_term(z: f64, j: u32) -> f64 {
    const PI2_OVER_8: f64 = std::f64::consts::PI * std::f64::consts::PI / 8.0;
    let k = (4 * j + 1) as f64;
    let t = k * k * PI2_OVER_8 / z;
    if t > 150.0 {
        return 0.0;
    }
    let pi = std::f64::consts::PI;
    let mut a = pi / std::f64::consts::SQRT_2 * (-t).exp() / t.sqrt();
    let mut b = pi * pi.sqrt() / std::f64::consts::SQRT_2 * crate::stats::special::erfc(t.sqrt());
    let mut r = z * 0.125;
    let mut f = a + b * r;
    for i in 1..200u32 {
        let fi = i as f64;
        let c = ((fi - 0.5 - t) * b + t * a) / fi;
        a = b;
        b = c;
        r *= z / (8.0 * fi + 8.0);
        if r.abs() < 1e-40 || c.abs() < 1e-40 {
            break;
        }
        let next = f + c * r;
        if next == f {
            break;
        }
        f = next;
    }
    f
}

/// Upper tail of the asymptotic distribution, P(A²_∞ ≥ z), accurate relative to itself.
///
/// For z < 8, 1 − [`ad_inf`] (≥ 1.1e-4, so the ~1e-16 absolute error of the series is below
/// 1e-11 relative). From z = 8 on, the exact leading tail of Σ_j Z_j²/(j(j + 1)):
/// √3·erfc(√z) (the largest weight ½ gives P(χ²₁ > 2z) = erfc(√z), and the other weights the
/// factor Π_{j≥2}(1 − 2/(j(j+1)))^(−½) = √3), times (1 + 0.3023/z − 0.0285/z²), a correction
/// fitted to the series at z = 8 … 20, where it matches 1 − ADinf to ≤ 4.5e-5 relative.
pub fn ad_sf_inf(z: f64) -> f64 {
    ad_ln_sf_inf(z).exp()
}

/// ln of [`ad_sf_inf`] (finite far below the double range).
pub fn ad_ln_sf_inf(z: f64) -> f64 {
    if z <= 0.01 {
        return 0.0;
    }
    if z < 8.0 {
        return (-ad_inf(z)).ln_1p();
    }
    let corr = 1.0 + 0.3023 / z - 0.0285 / (z * z);
    0.5 * 3f64.ln() + crate::stats::special::ln_erfc(z.sqrt()) + corr.ln()
}

/// Marsaglia & Marsaglia's (2004, §3) correction for finite n, added to x = ADinf(z):
/// P(A²_n < z) ≈ x + errfix(n, x). Three pieces in x with the crossing points c(n) =
/// 0.01265 + 0.1757/n and 0.8, fitted by the authors to empirical cdfs from 10^10 samples;
/// they state the corrected cdf is good to about the fourth or fifth digit (absolute).
pub fn ad_errfix(n: u64, x: f64) -> f64 {
    let nf = n as f64;
    let c = 0.01265 + 0.1757 / nf;
    if x < c {
        let t = x / c;
        let g1 = t.sqrt() * (1.0 - t) * (49.0 * t - 102.0);
        g1 * (0.0037 / (nf * nf) + 0.00078 / nf + 0.00006) / nf
    } else if x < 0.8 {
        let t = (x - c) / (0.8 - c);
        let g2 =
            -0.00022633 + (6.54034 - (14.6538 - (14.458 - (8.259 - 1.91864 * t) * t) * t) * t) * t;
        g2 * (0.04213 / nf + 0.01365 / (nf * nf))
    } else {
        g3(x) / nf
    }
}

fn g3(x: f64) -> f64 {
    -130.2137 + (745.2337 - (1705.091 - (1950.646 - (1116.360 - 255.7844 * x) * x) * x) * x) * x
}

/// Where the upper tail leaves the finite-n corrected body for the scaled asymptotic tail.
const AD_TAIL_SWITCH: f64 = 0.999;

/// The p-value of an Anderson–Darling statistic of n uniforms: p = P(A²_n ≥ z) and
/// 1 − p = P(A²_n ≤ z), each tail computed directly.
///
/// * Body (c(n) ≤ ADinf(z) ≤ 0.999): the asymptotic cdf plus [`ad_errfix`], as the paper
///   gives it: absolute error ≲ 1e-5 (n ≥ 8), so ≲ 1% relative at p = 1e-3.
/// * Lower tail (ADinf(z) < c(n), "too uniform"): the asymptotic cdf itself. The paper's
///   correction is negative there (g₁ < 0): the finite-n lower tail is thinner, so the
///   reported lower-tail p is *larger* than the true one — conservative.
/// * Upper tail beyond 1e-3 (ADinf(z) > 0.999): the asymptotic tail [`ad_ln_sf_inf`] scaled by
///   the finite-n ratio at the switch, 1 + 1.065/n (the correction is continuous there). For
///   large n this is the asymptote (≤ 1e-4 relative); for small n (≲ 20) the true finite-n
///   tail grows heavier further out (at n = 1 by a factor ~√z), so the reported p is too small
///   by up to a few-fold in the far tail: a fail at 1e-10 stays a clear failure, but for
///   N < 20 replications read a suspect verdict with that in mind.
///
/// Measured (10^6 samples of A²_n per n, `anderson_darling_tail_calibration`): P(p ≤ α) for
/// α = 0.1, 0.01, 1e-3, 1e-4, 1e-5 is 0.0998, 0.0100, 9.8e-4, 1.14e-4, 1.9e-5 at n = 5;
/// 0.1003, 0.0099, 9.3e-4, 9.2e-5, 1.3e-5 at n = 10; 0.1006, 0.0101, 9.4e-4, 8.7e-5, 5e-6 at
/// n = 50; 0.1001, 0.0100, 1.06e-3, 1.1e-4, 1.3e-5 at n = 200 — within binomial error except
/// n = 5 at 1e-5 (19 of 10 expected: the heavier small-n tail described above). The lower
/// tail P(1 − p ≤ α) is 1.3e-4 at α = 1e-3 for n = 5 and 6.9e-4 for n = 10 (conservative, as
/// designed), and matches α from n = 50 on.
pub fn ad_pvalue(n: u64, z: f64) -> PValue {
    if z.is_nan() {
        return PValue::from_p(0.0);
    }
    if z == f64::INFINITY {
        return PValue::from_ln_tails(f64::NEG_INFINITY, 0.0);
    }
    let n = n.max(1);
    let x = ad_inf(z);
    let c = 0.01265 + 0.1757 / n as f64;
    if x < c {
        let ln_cdf = ad_ln_cdf_inf(z, x);
        return PValue::from_ln_tails((-x).ln_1p(), ln_cdf);
    }
    if x <= AD_TAIL_SWITCH {
        let cdf = (x + ad_errfix(n, x)).clamp(0.0, 1.0);
        return PValue::from_ln_tails((-cdf).ln_1p(), cdf.ln());
    }
    let scale = 1.0 - g3(AD_TAIL_SWITCH) / (n as f64 * (1.0 - AD_TAIL_SWITCH));
    let ln_sf = ad_ln_sf_inf(z) + scale.ln();
    PValue::from_ln_p(ln_sf.min(0.0))
}

/// ln ADinf(z) in the lower tail: the series value, or where it underflows (z < 0.01) the
/// logarithm of the leading part of the j = 0 term
/// of the series, (1/z)·f₀(z), whose dominant part is (π/√2)e^{−t}/√t with t = π²/(8z).
fn ad_ln_cdf_inf(z: f64, x: f64) -> f64 {
    if x > 0.0 {
        return x.ln();
    }
    let z = z.max(1e-300);
    let t = std::f64::consts::PI * std::f64::consts::PI / (8.0 * z);
    (std::f64::consts::PI / std::f64::consts::SQRT_2).ln() - t - 0.5 * t.ln() - z.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference values of ADinf from fixtures/scripts/ad_inf_reference.py (Anderson and
    // Darling's series with its integrals by quadrature, mpmath at 40 digits) and the
    // classical asymptotic critical values of A² (Anderson & Darling 1954; Stephens 1974):
    // 1.933 → 0.90, 2.492 → 0.95, 3.070 → 0.975, 3.857 → 0.99.
    /// Relative error bounds of the tail at z = 8 and z = 20 against the 40-digit reference:
    /// the fitted asymptotic tail of [`ad_ln_sf_inf`] is documented to ≤ 4.5e-5 and measures
    /// −4.3e-5 and −3.0e-5 there (the test prints them with --nocapture).
    const TAIL_TOL_8: f64 = 4.5e-5;
    const TAIL_TOL_20: f64 = 4.5e-5;

    #[test]
    #[allow(clippy::excessive_precision)] // reference values keep their printed digits
    fn asymptotic_distribution() {
        for (z, want) in [
            (0.5, 0.253_185_626_469_655_515_6),
            (1.0, 0.642_733_326_785_980_914_0),
            (2.0, 0.908_163_225_058_747_883_3),
            (4.0, 0.991_281_813_086_086_713_1),
            (8.0, 0.999_886_185_844_273_417_0),
        ] {
            let got = ad_inf(z);
            assert!(
                (got - want).abs() < 1e-13,
                "ADinf({z}) = {got}, want {want}"
            );
        }
        for (z, want) in [(1.933, 0.90), (2.492, 0.95), (3.070, 0.975), (3.857, 0.99)] {
            // The classical table is rounded to ~3 digits of z: agreement to 5e-4 in the cdf.
            assert!((ad_inf(z) - want).abs() < 5e-4, "critical value at {z}");
        }
        // The upper tail, from the same script: at the switch z = 8 and far out at z = 20.
        for (z, want, tol) in [
            (8.0, 1.138_141_557_265_830_076e-4, TAIL_TOL_8),
            (20.0, 4.465_071_538_311_921_828e-10, TAIL_TOL_20),
        ] {
            let a = ad_sf_inf(z);
            eprintln!(
                "ADinf tail at {z}: {a:e}, relative error {:e}",
                a / want - 1.0
            );
            assert!(
                (a / want - 1.0).abs() < tol,
                "tail at {z}: {a:e} vs {want:e}"
            );
        }
        assert!(ad_ln_sf_inf(1000.0).is_finite());
    }

    #[test]
    fn pvalue_sides_and_limits() {
        let p = ad_pvalue(100, 2.492);
        assert!((p.p() - 0.05).abs() < 5e-4, "{}", p.p());
        let hi = ad_pvalue(100, 40.0);
        assert!(hi.ln_p() < -35.0 && hi.ln_p().is_finite());
        let lo = ad_pvalue(100, 0.05);
        assert!(lo.one_minus_p() < 1e-9 && lo.p() > 0.99);
        assert_eq!(ad_pvalue(10, f64::INFINITY).p(), 0.0);
        // A sample of exactly spaced points is very uniform: A² small, the lower tail small.
        let u: Vec<f64> = (0..50).map(|i| (i as f64 + 0.5) / 50.0).collect();
        let a = ad_statistic(&u);
        assert!(a < 0.05, "{a}");
    }

    #[test]
    fn combine_needs_two() {
        let r = Replicate {
            p: PValue::from_p(0.3),
            statistic: 1.0,
            df: Some(1.0),
        };
        assert!(combine(&[r]).is_err());
        let s = combine(&[r, r]).unwrap();
        assert!(s.sum.is_some());
    }
}
