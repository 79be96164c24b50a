//! Kolmogorov–Smirnov test of a sampler's marginals.
//!
//! **Defect detected**: a marginal that does not follow its claimed CDF (a wrong exponent, a
//! wrong warp, a pdf claimed for the wrong samples).
//!
//! **Statistic**: each marginal value x_i of the n points is mapped through its exact CDF,
//! u_i = F(x_i) (the probability integral transform: under the null the u_i are i.i.d.
//! uniform on [0, 1]), and D_n = sup |F_n − F| is computed from the sorted u_i
//! ([`crate::stats::ecdf::ks_statistics`], bucket sort, expected linear time). √n·D_n is
//! reported too: its limit law is Kolmogorov's H(x) (the chapter's eq. 18).
//!
//! **p-value**: P(D_n ≥ d) from the exact finite-n distribution ([`crate::stats::ks::pvalue`]:
//! relative error ≤ 1e-12 up to n = 10^5; above, Pelz–Good to n^(−3/2), ≈ 5e-13 from
//! n = 10^6), both tails kept (a D_n too *small* is suspicious too).
//!
//! **Combined p-value** ([`combine_marginals`]): each marginal's two-sided p₂ = 2·min(p, 1 − p)
//! (uniform on [0, 1] under the null, since D_n is continuous); the smallest p₂ of the m
//! marginals, Šidák-adjusted, P = 1 − (1 − p₂,min)^m, is uniform on [0, 1] when the marginals
//! are independent; it is reported as a one-sided-equivalent p-value with smaller tail P/2 on
//! the worst marginal's side, so the symmetric bands judge it as they judge any other p-value
//! (P/2 < `fail` exactly when the two-sided P < 2·`fail`) and its upper tail is uniform too
//! (the side is a fair coin independent of P). Independence holds for every built-in warp:
//! their marginals are a polar and an azimuthal coordinate of a law symmetric about the axis
//! (the pdf depends on θ or r alone), or the two barycentric coordinates (β + γ)² and
//! γ/(β + γ) of a uniform triangle, independent under the target law whatever the warp's
//! mapping. Under dependence Šidák is exact for none and conservative for positively
//! dependent ones. (The earlier rule, Šidák on the smallest one-sided tail, piled a third of
//! the null p-values on ½: √n·D = 2.5 over 300 seeds.) Calibration:
//! `tests/calibration.rs`.
//!
//! **Invalid when**: a CDF that is not continuous (the KS null law assumes continuity); ties
//! from a coarse generator (a 31-bit LCG at n ≫ 2^16) make D_n slightly conservative.
//! Marginals cannot see dependence between coordinates: that is the chi-square's job
//! ([`super::chi2`]).
//!
//! **Reference**: Marsaglia, Tsang & Wang (2003), *Evaluating Kolmogorov's distribution*;
//! Simard & L'Ecuyer (2011), *Computing the two-sided Kolmogorov–Smirnov distribution*.

use super::core::MarginalInfo;
use crate::Result;
use crate::stats::kernels::ln_one_minus_exp;
use crate::stats::{PValue, ecdf, ks};
use serde::Serialize;

/// Points of the empirical CDF kept for plotting (in PIT space).
const PLOT_POINTS: usize = 400;

/// The KS test of one marginal.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct MarginalKs {
    /// The variable.
    pub name: String,
    /// Its claimed CDF.
    pub cdf: String,
    /// Sample size.
    pub n: u64,
    /// D_n.
    pub d: f64,
    /// D_n^+.
    pub d_plus: f64,
    /// D_n^-.
    pub d_minus: f64,
    /// √n·D_n.
    pub sqrt_n_d: f64,
    /// P(D_n ≥ d) (exact finite n), both tails.
    pub p_value: PValue,
    /// Prepared plot data (not serialized).
    #[serde(skip)]
    pub plot: EcdfPlot,
}

/// The empirical CDF at a few hundred order statistics, in PIT space, and where D_n is
/// attained: enough to draw, computed once from the sorted sample.
#[derive(Debug, Clone, Default)]
pub struct EcdfPlot {
    /// (u_(i), i/n) at evenly spaced ranks.
    pub points: Vec<(f64, f64)>,
    /// The PIT value where |F_n − F| is largest, and F_n just below and at it.
    pub worst: (f64, f64, f64),
}

/// The KS test of all marginals of a sampler.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct KsResult {
    /// One entry per marginal.
    pub marginals: Vec<MarginalKs>,
    /// The marginals combined ([`combine_marginals`]): uniform under the null.
    pub p_value: PValue,
}

/// Run KS on each column of PIT values (the columns in parallel, one per worker; each by
/// [`ks_unsorted`], which leaves the column as it is).
pub fn ks_columns(cols: &mut [Vec<f64>], infos: &[MarginalInfo]) -> Result<KsResult> {
    use rayon::prelude::*;
    let marginals = cols
        .par_iter()
        .zip(infos.par_iter())
        .map(|(col, info)| ks_unsorted(col, &info.name, &info.cdf))
        .collect::<Result<Vec<_>>>()?;
    Ok(KsResult {
        p_value: combine_marginals(&marginals.iter().map(|m| m.p_value).collect::<Vec<_>>()),
        marginals,
    })
}

/// Below this ln p₂ the Šidák adjustment is formed as ln m + ln p₂ (relative error
/// < m·p₂ < 1e-12), which stays finite below e^(−745) where exponentiating would not.
const DEEP_LN: f64 = -30.0;

/// The marginals' p-values combined into one that is uniform under the null (module docs):
/// the smallest two-sided p₂ = 2·min(p, 1 − p), Šidák-adjusted for m marginals,
/// P = 1 − (1 − p₂)^m, returned as the smaller tail P/2 on the worst marginal's side.
///
/// Method: ln P = ln(1 − exp(m·ln_1p(−p₂))) with [`ln_one_minus_exp`], a few ulp relative for
/// p₂ ≥ e^(−30); below, ln m + ln p₂ (relative error < m·p₂). One marginal is returned
/// unchanged (P/2 = min(p, 1 − p)); none gives p = ½.
pub fn combine_marginals(ps: &[PValue]) -> PValue {
    let Some(worst) = ps
        .iter()
        .min_by(|a, b| a.ln_min_tail().total_cmp(&b.ln_min_tail()))
    else {
        return PValue::from_p(0.5);
    };
    let m = ps.len();
    if m == 1 {
        return *worst;
    }
    let ln2 = std::f64::consts::LN_2;
    let ln_p2 = worst.ln_two_sided();
    let ln_adj = if ln_p2 < DEEP_LN {
        (m as f64).ln() + ln_p2
    } else {
        ln_one_minus_exp(m as f64 * (-ln_p2.exp()).ln_1p())
    };
    let ln_t = (ln_adj - ln2).min(-ln2);
    if worst.low_p_side() {
        PValue::from_ln_p(ln_t)
    } else {
        PValue::from_ln_q(ln_t)
    }
}

/// Buckets of the PIT sort: 2^16 counters (512 KiB) stay in cache, unlike one bucket per
/// value.
const SORT_BUCKETS: usize = 1 << 16;

/// Sort values in [0, 1] ascending: one counting pass into `SORT_BUCKETS` buckets by the
/// leading bits of the value, one scatter of the values' bit patterns (for non-negative
/// floats the bit pattern orders like the value; −0 is mapped to +0 first), then an unstable
/// integer sort inside each bucket (~n/65536 values, in cache). Expected O(n) for values
/// spread over [0, 1]; a column piled into one bucket (a badly wrong warp) degrades to
/// O(n log n), never worse. Values outside [0, 1] or NaN are left for
/// [`ecdf::ks_statistics_sorted`] to reject (they are put in the last bucket).
pub fn sort_unit(col: &mut [f64]) {
    let bucket = |v: f64| -> usize {
        let b = v * SORT_BUCKETS as f64;
        if b >= 0.0 {
            (b as usize).min(SORT_BUCKETS - 1)
        } else {
            SORT_BUCKETS - 1
        }
    };
    let mut start = vec![0usize; SORT_BUCKETS + 1];
    for &v in col.iter() {
        start[bucket(v) + 1] += 1;
    }
    for k in 0..SORT_BUCKETS {
        start[k + 1] += start[k];
    }
    let mut next = start.clone();
    let mut keys = vec![0u64; col.len()];
    for &v in col.iter() {
        let b = bucket(v);
        keys[next[b]] = (v + 0.0).to_bits();
        next[b] += 1;
    }
    for k in 0..SORT_BUCKETS {
        keys[start[k]..start[k + 1]].sort_unstable();
    }
    for (c, k) in col.iter_mut().zip(&keys) {
        *c = f64::from_bits(*k);
    }
}

/// KS of one column of PIT values (sorted in place by [`sort_unit`]; the sort is checked).
pub fn ks_one(col: &mut [f64], name: &str, cdf: &str) -> Result<MarginalKs> {
    sort_unit(col);
    let st = ecdf::ks_statistics_sorted(col)?;
    let p = ks::pvalue(st.n, st.d)?;
    Ok(MarginalKs {
        name: name.to_string(),
        cdf: cdf.to_string(),
        n: st.n,
        d: st.d,
        d_plus: st.d_plus,
        d_minus: st.d_minus,
        sqrt_n_d: (st.n as f64).sqrt() * st.d,
        p_value: p,
        plot: plot_data(col),
    })
}

/// Slack of the bucket bounds in [`ks_unsorted`]: bounds within this of the best lower bound
/// keep their bucket (a few ulps of rounding in the bounds can never drop the maximizer).
const BOUND_SLACK: f64 = 1e-12;

/// KS of one column of PIT values without sorting it, with the same D_n, D_n^±, plot points
/// and worst point as [`ks_one`] bit for bit (the same expressions evaluated at the same
/// order statistics).
///
/// Method: one counting pass into [`SORT_BUCKETS`] buckets of [0, 1] by leading bits gives
/// every value's rank up to its bucket. A bucket b holding k values after c smaller ones
/// bounds its terms (r+1)/n − u_(r) by (c+k)/n − lo_b from above and by (c+k)/n − hi_b from
/// below (its top value), and u_(r) − r/n by hi_b − c/n and lo_b − c/n; only the buckets
/// whose upper bound reaches the best lower bound can hold the maximum, and only they (with
/// the buckets of the plot's 401 ranks) are gathered in a second pass and sorted. At
/// n = 10^7 that is a few hundred buckets of ~150 values: two streaming passes instead of a
/// sort, O(n) always, plus O(m log m) for the m gathered values (all n for a column piled
/// into one bucket, a badly wrong warp: then it is a sort, never worse).
pub fn ks_unsorted(col: &[f64], name: &str, cdf: &str) -> Result<MarginalKs> {
    let mut count = vec![0u32; SORT_BUCKETS];
    let outside = count_buckets(col, &mut count);
    ks_counted(&[col], &count, outside, name, cdf)
}

/// Buckets of [`ks_counted`]'s counts (2^16 of [0, 1], by leading bits).
pub const KS_BUCKETS: usize = SORT_BUCKETS;

/// The bucket of a PIT value among [`KS_BUCKETS`] (NaN and values below 0 in the first,
/// values from 1 up in the last).
#[inline(always)]
fn bucket_of(v: f64) -> usize {
    ((v * SORT_BUCKETS as f64) as usize).min(SORT_BUCKETS - 1)
}

/// Add a piece of a column to its bucket counts (`count`: [`KS_BUCKETS`] entries); returns
/// whether any value lies outside [0, 1] or is NaN (then [`ks_counted`] errors, naming the
/// first such value). Pieces may be counted in any order and on any thread, the counts of
/// several threads summed: [`ks_counted`] needs only the column's totals.
#[inline]
pub fn count_buckets(col: &[f64], count: &mut [u32]) -> bool {
    let count = &mut count[..SORT_BUCKETS];
    // Counted and checked in one pass (a value outside [0, 1] or NaN only sets the flag).
    crate::cpu::vectorized(BucketLoop { col, count })
}

/// [`count_buckets`]' loop, compiled for the CPU ([`crate::cpu::vectorized`]).
struct BucketLoop<'a> {
    col: &'a [f64],
    count: &'a mut [u32],
}

impl pulp::WithSimd for BucketLoop<'_> {
    type Output = bool;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> bool {
        bucket_loop(self.col, self.count)
    }
}

/// [`count_buckets`]' loop.
#[inline(always)]
fn bucket_loop(col: &[f64], count: &mut [u32]) -> bool {
    let mut outside = false;
    for &v in col {
        outside |= !(0.0..=1.0).contains(&v);
        count[bucket_of(v)] += 1;
    }
    outside
}

/// [`ks_unsorted`] of a column held as consecutive `pieces`, given its bucket counts
/// ([`count_buckets`] over all of it) and whether a value was outside [0, 1]: the second
/// pass of [`ks_unsorted`] only, with the same results bit for bit (the first pass, the
/// counting, done while the values were produced, in cache).
pub fn ks_counted(
    pieces: &[&[f64]],
    count: &[u32],
    outside: bool,
    name: &str,
    cdf: &str,
) -> Result<MarginalKs> {
    let n: usize = pieces.iter().map(|p| p.len()).sum();
    if n == 0 {
        return Err(crate::Error::invalid("ks statistic: sample", "is empty"));
    }
    let nb = SORT_BUCKETS;
    let bucket = bucket_of;
    if outside
        && let Some((i, v)) = pieces
            .iter()
            .flat_map(|p| p.iter())
            .enumerate()
            .find(|(_, v)| !(0.0..=1.0).contains(*v))
    {
        return Err(crate::Error::invalid(
            "ks statistic: sample",
            format!("value {v} at index {i} is outside [0, 1]"),
        ));
    }
    let nf = n as f64;
    let mut start = vec![0usize; nb + 1];
    for b in 0..nb {
        start[b + 1] = start[b] + count[b] as usize;
    }
    let (mut lp, mut lm) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let w = 1.0 / nb as f64;
    for b in 0..nb {
        if count[b] == 0 {
            continue;
        }
        let (lo, hi) = (b as f64 * w, ((b + 1) as f64 * w).min(1.0));
        lp = lp.max(start[b + 1] as f64 / nf - hi);
        lm = lm.max(lo - start[b] as f64 / nf);
    }
    let mut want = vec![false; nb];
    for b in 0..nb {
        if count[b] == 0 {
            continue;
        }
        let (lo, hi) = (b as f64 * w, ((b + 1) as f64 * w).min(1.0));
        let up = start[b + 1] as f64 / nf - lo;
        let um = hi - start[b] as f64 / nf;
        if up >= lp - BOUND_SLACK || um >= lm - BOUND_SLACK {
            want[b] = true;
        }
    }
    let plot_ranks: Vec<usize> = (0..=PLOT_POINTS)
        .map(|k| (k * (n - 1)) / PLOT_POINTS)
        .collect();
    for &r in &plot_ranks {
        want[start.partition_point(|&s| s <= r) - 1] = true;
    }
    // Gather the wanted buckets' values, in bucket order, and sort each bucket.
    let mut gstart = vec![0usize; nb + 1];
    for b in 0..nb {
        gstart[b + 1] = gstart[b] + if want[b] { count[b] as usize } else { 0 };
    }
    let mut next = gstart.clone();
    let mut got = vec![0u64; gstart[nb]];
    for piece in pieces {
        for &v in *piece {
            let b = bucket(v);
            if want[b] {
                got[next[b]] = (v + 0.0).to_bits();
                next[b] += 1;
            }
        }
    }
    for b in 0..nb {
        if want[b] {
            got[gstart[b]..gstart[b + 1]].sort_unstable();
        }
    }
    // The statistics over the gathered order statistics, with their true ranks.
    let (mut dp, mut dm) = (0.0f64, 0.0f64);
    let mut worst = (0.0f64, 0usize, 0.0f64);
    for b in (0..nb).filter(|&b| want[b]) {
        for (j, &k) in got[gstart[b]..gstart[b + 1]].iter().enumerate() {
            let x = f64::from_bits(k);
            let i = start[b] + j;
            dp = dp.max((i + 1) as f64 / nf - x);
            dm = dm.max(x - i as f64 / nf);
            let dev = ((i + 1) as f64 / nf - x).max(x - i as f64 / nf);
            if dev > worst.0 {
                worst = (dev, i, x);
            }
        }
    }
    let value_at = |r: usize| -> f64 {
        let b = start.partition_point(|&s| s <= r) - 1;
        f64::from_bits(got[gstart[b] + (r - start[b])])
    };
    let mut points = Vec::with_capacity(PLOT_POINTS + 2);
    points.push((0.0, 0.0));
    for &i in &plot_ranks {
        points.push((value_at(i), (i + 1) as f64 / nf));
    }
    // As plot_data: the worst index defaults to 0 when no deviation is positive.
    let (i, x) = if worst.0 > 0.0 {
        (worst.1, worst.2)
    } else {
        (0, value_at(0))
    };
    let d = dp.max(dm);
    let p = ks::pvalue(n as u64, d)?;
    Ok(MarginalKs {
        name: name.to_string(),
        cdf: cdf.to_string(),
        n: n as u64,
        d,
        d_plus: dp,
        d_minus: dm,
        sqrt_n_d: nf.sqrt() * d,
        p_value: p,
        plot: EcdfPlot {
            points,
            worst: (x, i as f64 / nf, (i + 1) as f64 / nf),
        },
    })
}

fn plot_data(sorted: &[f64]) -> EcdfPlot {
    let n = sorted.len();
    let nf = n as f64;
    let mut points = Vec::with_capacity(PLOT_POINTS + 2);
    points.push((0.0, 0.0));
    for k in 0..=PLOT_POINTS {
        let i = (k * (n - 1)) / PLOT_POINTS;
        points.push((sorted[i], (i + 1) as f64 / nf));
    }
    let mut best = (0.0f64, 0usize);
    for (i, &u) in sorted.iter().enumerate() {
        let dev = ((i + 1) as f64 / nf - u).max(u - i as f64 / nf);
        if dev > best.0 {
            best = (dev, i);
        }
    }
    let i = best.1;
    EcdfPlot {
        points,
        worst: (sorted[i], i as f64 / nf, (i + 1) as f64 / nf),
    }
}

#[cfg(test)]
mod wide_tests {
    use super::*;

    /// [`count_buckets`] through `crate::cpu::vectorized` and its loop compiled for the
    /// baseline target count alike, outside values and NaN included.
    #[test]
    fn wide_bucket_counts_match_the_baseline() {
        let mut v: Vec<f64> = (0..100_000)
            .map(|i| ((i as f64) * 0.618_033_988_749_895).fract())
            .collect();
        v.extend([0.0, 1.0, -0.0, 1.0 - f64::EPSILON]);
        let (mut a, mut b) = (vec![0u32; KS_BUCKETS], vec![0u32; KS_BUCKETS]);
        assert!(!count_buckets(&v, &mut a));
        assert!(!bucket_loop(&v, &mut b));
        assert_eq!(a, b);
        v.extend([f64::NAN, 1.5, -0.25]);
        let (mut a, mut b) = (vec![0u32; KS_BUCKETS], vec![0u32; KS_BUCKETS]);
        assert!(count_buckets(&v, &mut a) && bucket_loop(&v, &mut b));
        assert_eq!(a, b);
    }
}
