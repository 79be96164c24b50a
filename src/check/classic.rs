//! Knuth's classical empirical tests: gap, simple poker, coupon collector, maximum-of-t and
//! permutation (TAOCP vol. 2, §3.3.2 C, D, E, F(t-max), G-like order patterns).
//!
//! All take their values from the words' bits r+1 … as [`super::bits::Bits`] describes
//! (only the generator's declared width is used; a test needing more bits than are left is
//! *skipped*), end in Pearson's chi-square over cells with **exact** probabilities, adjacent
//! cells pooled to expected ≥ 5 ([`super::chi_square::pearson`]), and take the p-value from
//! [`super::chi_square::pearson_pvalue`] (both tails; "too good a fit" is a failure too; the
//! lower tail with the atom of the discrete statistic). The
//! chi-square approximation is good to a few percent of p in the body with expected ≥ 5;
//! calibration under the null is tested in `tests/battery_uniformity.rs`.
//!
//! * **`gap`** — defect: hits in an interval that cluster or avoid each other (low bits of
//!   power-of-two LCGs). Interval J = [k/2^s, (k+1)/2^s) of u_r, p = 2^−s; the gap is the
//!   number of values outside J before the next value inside; n gaps are collected (Knuth's
//!   algorithm G: the number of words is random, ≈ n/p). Null: i.i.d. geometric,
//!   P(G = j) = p(1 − p)^j, the tail G ≥ L lumped, so the counts are exactly multinomial. A
//!   word budget of n/p + 10σ√n + 40/p (exceeded with probability < 1e-17 under the null)
//!   stops a generator that never hits J: that is a failure with no p-value.
//! * **`poker`** (simple poker) — defect: too few or too many distinct values among k
//!   successive ones. n hands of k values in 0..d; the cell is the number of distinct values
//!   c. Null: P(c) = S(k, c)·d(d−1)…(d−c+1)/d^k (S: Stirling numbers of the second kind),
//!   computed by the occupancy recursion P_j(c) = P_{j−1}(c)·c/d + P_{j−1}(c−1)·(d−c+1)/d —
//!   the Stirling recurrence in probability form: positive terms only, relative error
//!   ≤ ~k·1e-16.
//! * **`coupon`** (coupon collector) — defect: values that come up unevenly over short
//!   stretches. n segments, each as long as it takes to see all d values. Null:
//!   P(L = l) = d!/d^l·S(l − 1, d − 1), from the same occupancy recursion:
//!   P(L = l) = P_{l−1}(d − 1)/d, the tail P(L > l) = Σ_{c<d} P_l(c) summed directly (no
//!   cancellation). Word budget as for `gap` (n·μ + 10σ√n + d(ln d + 40)).
//! * **`max-of-t`** — defect: the largest of t successive uniforms is too often large or
//!   small (MINSTD fails TestU01's version at n = 2·10^6, d = 10^5, t = 6). V = max of t
//!   uniforms has cdf v^t, so V^t is uniform: chi-square over d equal cells of V^t.
//! * **`permutation`** — defect: the relative order of t successive values is not uniform
//!   over the t! patterns. The pattern's index is its Lehmer code (c_i = #{j < i : x_j > x_i},
//!   index Σ c_i·i!). Null: 1/t! each. Ties (possible with discrete words) are broken by
//!   position and counted in the figures; for a w-bit generator their chance per group is
//!   ≈ t²/2^(w−r+1), negligible for w − r ≥ 30.
//!
//! Reference: Knuth, TAOCP vol. 2 (3rd ed.), §3.3.2; L'Ecuyer & Simard, TestU01 (2007),
//! `sknuth_Gap`, `sknuth_SimpPoker`, `sknuth_CouponCollector`, `sknuth_MaxOft`,
//! `sknuth_Permutation`.

use super::api::{
    CLASSICAL_TEST, Check, CheckInfo, CheckInput, Counted, SceneRole, SkipReason, Split, boxed,
};
use super::bits::{Bits, KeyStream};
use super::chi_square::{
    MAX_CELLS, MIN_EXPECTED, check_cells, chi2_done, pearson, r_param, reps_param, short,
};
use super::params::CheckParams;
use super::second_level::{self, Step};
use crate::generator::{BATCH, Generator};
use crate::outcome::{Outcome, Verdict};
use crate::tally::Tally;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[
    CheckInfo {
        id: "gap",
        description: "gap test: lengths of runs outside [k/2^s, (k+1)/2^s) between hits, \
                      geometric null, chi-square",
        params: "n=N (gaps; default 2^16), s=S (interval 2^-s; default 4), k=K (which \
                 interval; default 0), r=R (default 0), N=REPS",
        build: |p| boxed(ClassicCheck::from_params(Kind::Gap, p)),
        scene: SceneRole::Skipped {
            rank: 1,
            reason: SkipReason::Always(CLASSICAL_TEST),
        },
    },
    CheckInfo {
        id: "poker",
        description: "simple poker: number of distinct values among k successive values in \
                      0..d (Stirling-number null), chi-square",
        params: "n=N (hands; default 2^16), k=K (values per hand; default 5), d=D (default 8), \
                 r=R (default 0), N=REPS",
        build: |p| boxed(ClassicCheck::from_params(Kind::Poker, p)),
        scene: SceneRole::Skipped {
            rank: 1,
            reason: SkipReason::Always(CLASSICAL_TEST),
        },
    },
    CheckInfo {
        id: "coupon",
        description: "coupon collector: segment lengths until all d values are seen \
                      (Stirling-number null), chi-square",
        params: "n=N (segments; default 2^15), d=D (default 8), r=R (default 0), N=REPS",
        build: |p| boxed(ClassicCheck::from_params(Kind::Coupon, p)),
        scene: SceneRole::Skipped {
            rank: 1,
            reason: SkipReason::Always(CLASSICAL_TEST),
        },
    },
    CheckInfo {
        id: "max-of-t",
        description: "maximum of t uniforms: chi-square of V^t over d equal cells (V^t is \
                      uniform under the null)",
        params: "n=N (groups; default 2^18), t=T (default 6), d=D (cells; default 1000), \
                 r=R (default 0), N=REPS",
        build: |p| boxed(ClassicCheck::from_params(Kind::MaxOfT, p)),
        scene: SceneRole::Skipped {
            rank: 1,
            reason: SkipReason::Always(CLASSICAL_TEST),
        },
    },
    CheckInfo {
        id: "permutation",
        description: "permutation test: order patterns of t successive values over t! cells, \
                      chi-square",
        params: "n=N (groups; default 2^18), t=T (2..10; default 5), r=R (default 0), N=REPS",
        build: |p| boxed(ClassicCheck::from_params(Kind::Permutation, p)),
        scene: SceneRole::Skipped {
            rank: 1,
            reason: SkipReason::Always(CLASSICAL_TEST),
        },
    },
];

/// Which classical test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Gap test.
    Gap,
    /// Simple poker.
    Poker,
    /// Coupon collector.
    Coupon,
    /// Maximum of t.
    MaxOfT,
    /// Permutation (order patterns).
    Permutation,
}

/// One of the classical tests, with its parameters.
#[derive(Debug, Clone)]
pub struct ClassicCheck {
    /// Which test.
    pub kind: Kind,
    /// Gaps, hands, segments or groups per replication.
    pub n: u64,
    /// Values (poker, coupon) or cells (max-of-t); 2^s for the gap test.
    pub d: u64,
    /// Hand size (poker), group size (max-of-t, permutation), interval index (gap).
    pub k: u64,
    /// Leading bits dropped.
    pub r: u64,
    /// Replications.
    pub reps: u64,
    /// Cell probabilities (before pooling), computed once.
    probs: Vec<f64>,
}

fn invalid(what: &str, problem: String) -> Error {
    Error::invalid(what, problem)
}

impl ClassicCheck {
    /// From the parameters of `kind` (see [`CATALOG`]).
    pub fn from_params(kind: Kind, p: &CheckParams) -> Result<Self> {
        let (n, d, k) = match kind {
            Kind::Gap => {
                let n = p.u64_or("n", 1 << 16)?;
                let s = p.u64_or("s", 4)?;
                if !(1..=32).contains(&s) {
                    return Err(invalid("gap: s", format!("must be in 1..=32, got {s}")));
                }
                let k = p.u64_or("k", 0)?;
                if k >= 1 << s {
                    return Err(invalid(
                        "gap: k",
                        format!("must be below 2^s = {}, got {k}", 1u64 << s),
                    ));
                }
                (n, 1u64 << s, k)
            }
            Kind::Poker => (
                p.u64_or("n", 1 << 16)?,
                p.u64_or("d", 8)?,
                p.u64_or("k", 5)?,
            ),
            Kind::Coupon => (p.u64_or("n", 1 << 15)?, p.u64_or("d", 8)?, 0),
            Kind::MaxOfT => (
                p.u64_or("n", 1 << 18)?,
                p.u64_or("d", 1000)?,
                p.u64_or("t", 6)?,
            ),
            Kind::Permutation => (p.u64_or("n", 1 << 18)?, 0, p.u64_or("t", 5)?),
        };
        let r = r_param(p, kind.id())?;
        let reps = reps_param(p)?;
        p.finish()?;
        if n == 0 || n >= 1 << 32 {
            return Err(invalid(
                &format!("{}: n", kind.id()),
                format!("must be in 1..2^32, got {n}"),
            ));
        }
        let probs = match kind {
            Kind::Gap => gap_probs(1.0 / d as f64, n),
            Kind::Poker => {
                if !(2..=1 << 20).contains(&d) || !(2..=1 << 16).contains(&k) {
                    return Err(invalid(
                        "poker: d, k",
                        format!("need 2 ≤ d ≤ 2^20 and 2 ≤ k ≤ 2^16, got d = {d}, k = {k}"),
                    ));
                }
                let occ = occupancy(d, k);
                occ[1..].to_vec()
            }
            Kind::Coupon => {
                if !(2..=1 << 12).contains(&d) {
                    return Err(invalid(
                        "coupon: d",
                        format!("must be in 2..=4096, got {d}"),
                    ));
                }
                coupon_probs(d, n)
            }
            Kind::MaxOfT => {
                if !(2..=MAX_CELLS).contains(&d) || !(1..=64).contains(&k) {
                    return Err(invalid(
                        "max-of-t: d, t",
                        format!("need 2 ≤ d ≤ 2^24 and 1 ≤ t ≤ 64, got d = {d}, t = {k}"),
                    ));
                }
                vec![1.0 / d as f64; d as usize]
            }
            Kind::Permutation => {
                if !(2..=10).contains(&k) {
                    return Err(invalid(
                        "permutation: t",
                        format!("must be in 2..=10, got {k}"),
                    ));
                }
                let f: u64 = (1..=k).product();
                vec![1.0 / f as f64; f as usize]
            }
        };
        let c = ClassicCheck {
            kind,
            n,
            d,
            k,
            r,
            reps,
            probs,
        };
        c.validate()?;
        Ok(c)
    }

    /// The cells' exact null probabilities before pooling (what [`pearson`] is given with the
    /// n counts of a replication). Public so that the statistic's null law — the counts are
    /// multinomial(n; these) — can be sampled directly at sizes too large to replicate
    /// through a generator.
    pub fn cell_probs(&self) -> &[f64] {
        &self.probs
    }

    fn validate(&self) -> Result<()> {
        let e_max = self.probs.iter().cloned().fold(0.0, f64::max) * self.n as f64;
        let total: f64 = self.probs.iter().sum::<f64>() * self.n as f64;
        // At least two pooled cells: some split of the cells has ≥ 5 expected on each side.
        let mut acc = 0.0;
        let mut cells = 0;
        for &p in &self.probs {
            acc += p * self.n as f64;
            if acc >= MIN_EXPECTED {
                cells += 1;
                acc = 0.0;
            }
        }
        let uniform_cells = matches!(self.kind, Kind::MaxOfT | Kind::Permutation);
        if cells < 2 || (uniform_cells && e_max < MIN_EXPECTED) || total < 2.0 * MIN_EXPECTED {
            let need = if uniform_cells {
                format!(
                    "need n ≥ 5·cells = {} for expected counts ≥ 5",
                    5 * self.probs.len()
                )
            } else {
                "raise n".into()
            };
            return Err(invalid(
                &format!("{}: n", self.kind.id()),
                format!(
                    "n = {} is too small for the {} cells: {need}",
                    self.n,
                    self.probs.len()
                ),
            ));
        }
        Ok(())
    }

    /// Words per replication: exact for poker, max-of-t, permutation; the budget for gap and
    /// coupon (whose word counts are random).
    pub fn words_per_rep(&self) -> u64 {
        let n = self.n as f64;
        match self.kind {
            Kind::Poker | Kind::MaxOfT | Kind::Permutation => self.n.saturating_mul(self.k),
            Kind::Gap => {
                let p = 1.0 / self.d as f64;
                let sd = ((1.0 - p).sqrt() / p) * n.sqrt();
                (n / p + 10.0 * sd + 40.0 / p).ceil() as u64
            }
            Kind::Coupon => {
                let d = self.d as f64;
                let (mut mu, mut var) = (0.0, 0.0);
                for i in 1..=self.d {
                    let q = i as f64 / d;
                    mu += 1.0 / q;
                    var += (1.0 - q) / (q * q);
                }
                (n * mu + 10.0 * (n * var).sqrt() + d * (d.ln() + 40.0)).ceil() as u64
            }
        }
    }

    fn values_needed(&self) -> u64 {
        match self.kind {
            // Values in 0..d need log2(d) bits; max-of-t needs at least as many distinct
            // uniforms as cells; permutation enough values that a group of t has a tie
            // less than once in the whole run (n·t(t−1)/2 pairs; a tie is an ordering the
            // null law does not have, and 8-bit words fail on ties alone).
            Kind::Gap | Kind::Poker | Kind::Coupon | Kind::MaxOfT => self.d,
            Kind::Permutation => self
                .n
                .saturating_mul(self.k * self.k.saturating_sub(1) / 2)
                .max(1 << 8),
        }
    }

    /// Count `n` units (gaps, hands, segments, groups) into `counts` (zeroed first) and the
    /// named additive counts; `Err(step)` when the check ends first (the stream ran out, the
    /// word budget of gap or coupon was spent).
    fn count_into(
        &self,
        s: &mut KeyStream<'_>,
        counts: &mut [u32],
        scratch: &mut [u32],
        n: u64,
    ) -> Result<std::result::Result<Vec<(&'static str, u64)>, Step>> {
        counts.iter_mut().for_each(|c| *c = 0);
        let start = s.drawn();
        let mut extra: Vec<(&'static str, u64)> = Vec::new();
        let budget = self.words_per_rep();
        match self.kind {
            Kind::Gap => {
                let keys = s.keys();
                let sbits = self.d.trailing_zeros();
                let shift = keys.key_bits - sbits;
                let target = self.k;
                let last = counts.len() - 1;
                let mut left = self.n;
                let mut cur = 0usize;
                while left > 0 {
                    let drawn = s.drawn() - start;
                    if drawn >= budget {
                        return Ok(Err(Step::Stop(self.budget_fail(drawn, self.n - left))));
                    }
                    let want = left.min(BATCH as u64).min(budget - drawn);
                    let batch = s.next(want)?;
                    let got = batch.len() as u64;
                    for &key in batch {
                        if key >> shift == target {
                            counts[cur.min(last)] += 1;
                            cur = 0;
                            left -= 1;
                        } else {
                            cur += 1;
                        }
                    }
                    if got < want {
                        return Ok(Err(short(self.n.saturating_mul(self.d), s.drawn() - start)));
                    }
                }
            }
            Kind::Poker => {
                let keys = s.keys();
                let d = self.d;
                let k = self.k as usize;
                let stamps = scratch;
                stamps.iter_mut().for_each(|x| *x = 0);
                let mut hand: u32 = 1;
                let mut in_hand = 0usize;
                let mut distinct = 0usize;
                // d ≤ 64: the values seen form a bit mask; otherwise a stamp per value,
                // updated without a data-dependent branch.
                let mut seen = 0u64;
                let small = d <= 64;
                let shift = if d.is_power_of_two() {
                    Some(keys.key_bits - d.trailing_zeros())
                } else {
                    None
                };
                let need = n * self.k;
                let mut left = need;
                while left > 0 {
                    let want = left.min(BATCH as u64);
                    let batch = s.next(want)?;
                    let got = batch.len() as u64;
                    match (small, shift) {
                        (true, Some(sh)) => {
                            for &key in batch {
                                seen |= 1u64 << (key >> sh);
                                in_hand += 1;
                                if in_hand == k {
                                    counts[seen.count_ones() as usize - 1] += 1;
                                    seen = 0;
                                    in_hand = 0;
                                }
                            }
                        }
                        (true, None) => {
                            for &key in batch {
                                seen |= 1u64 << keys.digit(key, d);
                                in_hand += 1;
                                if in_hand == k {
                                    counts[seen.count_ones() as usize - 1] += 1;
                                    seen = 0;
                                    in_hand = 0;
                                }
                            }
                        }
                        (false, _) => {
                            for &key in batch {
                                let v = keys.digit(key, d) as usize;
                                distinct += (stamps[v] != hand) as usize;
                                stamps[v] = hand;
                                in_hand += 1;
                                if in_hand == k {
                                    counts[distinct - 1] += 1;
                                    in_hand = 0;
                                    distinct = 0;
                                    hand += 1;
                                }
                            }
                        }
                    }
                    left -= got;
                    if got < want {
                        return Ok(Err(short(need, s.drawn() - start)));
                    }
                }
            }
            Kind::Coupon => {
                let keys = s.keys();
                let d = self.d;
                let du = d as usize;
                let stamps = scratch;
                stamps.iter_mut().for_each(|x| *x = 0);
                let mut seg: u32 = 1;
                let mut len = 0usize;
                let mut distinct = 0usize;
                // d ≤ 64: the values seen form a bit mask (complete when all d bits are set).
                let small = d <= 64;
                let full = if d == 64 { u64::MAX } else { (1u64 << d) - 1 };
                let mut seen = 0u64;
                let last = counts.len() - 1;
                let mut left = self.n;
                while left > 0 {
                    let drawn = s.drawn() - start;
                    if drawn >= budget {
                        return Ok(Err(Step::Stop(self.budget_fail(drawn, self.n - left))));
                    }
                    // Never draw past the end: each remaining segment needs ≥ d words more.
                    if small {
                        distinct = seen.count_ones() as usize;
                    }
                    let floor = (left - 1) * d + (d - distinct as u64);
                    let want = floor.min(BATCH as u64).min(budget - drawn);
                    let batch = s.next(want)?;
                    let got = batch.len() as u64;
                    if small && d.is_power_of_two() {
                        let shift = keys.key_bits - d.trailing_zeros();
                        for &key in batch {
                            seen |= 1u64 << (key >> shift);
                            len += 1;
                            if seen == full {
                                counts[(len - du).min(last)] += 1;
                                seen = 0;
                                len = 0;
                                left -= 1;
                            }
                        }
                    } else if small {
                        for &key in batch {
                            seen |= 1u64 << keys.digit(key, d);
                            len += 1;
                            if seen == full {
                                counts[(len - du).min(last)] += 1;
                                seen = 0;
                                len = 0;
                                left -= 1;
                            }
                        }
                    } else {
                        for &key in batch {
                            let v = keys.digit(key, d) as usize;
                            len += 1;
                            distinct += (stamps[v] != seg) as usize;
                            stamps[v] = seg;
                            if distinct == du {
                                counts[(len - du).min(last)] += 1;
                                seg += 1;
                                len = 0;
                                distinct = 0;
                                left -= 1;
                            }
                        }
                    }
                    if got < want {
                        return Ok(Err(short(budget, s.drawn() - start)));
                    }
                }
            }
            Kind::MaxOfT => {
                let keys = s.keys();
                let t = self.k as usize;
                let (d, df) = (self.d, self.d as f64);
                let tt = self.k as i32;
                let need = n * self.k;
                let mut left = need;
                // Whole groups per batch: the batch size is a multiple of t.
                let per = (BATCH - BATCH % t) as u64;
                while left > 0 {
                    let want = left.min(per);
                    let batch = s.next(want)?;
                    let got = batch.len() as u64;
                    if got < want {
                        return Ok(Err(short(need, s.drawn() - start)));
                    }
                    for g in batch.chunks_exact(t) {
                        let mx = g.iter().copied().fold(0u64, u64::max);
                        let y = keys.uniform(mx).powi(tt);
                        let c = ((y * df) as u64).min(d - 1);
                        counts[c as usize] += 1;
                    }
                    left -= got;
                }
            }
            Kind::Permutation => {
                let t = self.k as usize;
                let mut ties = 0u64;
                let need = n * self.k;
                let mut left = need;
                // Whole groups per batch: the batch size is a multiple of t.
                let per = (BATCH - BATCH % t) as u64;
                while left > 0 {
                    let want = left.min(per);
                    let batch = s.next(want)?;
                    let got = batch.len() as u64;
                    if got < want {
                        return Ok(Err(short(need, s.drawn() - start)));
                    }
                    ties += match t {
                        2 => permutation_codes::<2>(batch, counts),
                        3 => permutation_codes::<3>(batch, counts),
                        4 => permutation_codes::<4>(batch, counts),
                        5 => permutation_codes::<5>(batch, counts),
                        6 => permutation_codes::<6>(batch, counts),
                        7 => permutation_codes::<7>(batch, counts),
                        8 => permutation_codes::<8>(batch, counts),
                        9 => permutation_codes::<9>(batch, counts),
                        _ => permutation_codes::<10>(batch, counts),
                    };
                    left -= got;
                }
                extra.push(("groups_with_ties", ties));
            }
        }
        Ok(Ok(extra))
    }

    /// One replication's result from its counts of `n` units and the named counts, read
    /// from `samples` words.
    fn judge_counts(
        &self,
        keys: Bits,
        counts: &[u64],
        extra: &[(&'static str, u64)],
        n: u64,
        samples: u64,
    ) -> Result<Step> {
        let (x, df, p, cells) = pearson(counts, &self.probs, n)?;
        let mut o = Outcome::new(Verdict::Info)
            .figure("chi2", x)
            .figure("df", df)
            .figure("cells_pooled", cells)
            .figure("cells", self.probs.len())
            .figure("bits", keys.describe(self.values_needed()));
        for &(k, v) in extra {
            o = o.figure(k, v);
        }
        Ok(chi2_done(o, x, p, samples, df))
    }

    fn once(&self, s: &mut KeyStream<'_>, counts: &mut [u32], scratch: &mut [u32]) -> Result<Step> {
        let start = s.drawn();
        let extra = match self.count_into(s, counts, scratch, self.n)? {
            Ok(extra) => extra,
            Err(stop) => return Ok(stop),
        };
        let wide: Vec<u64> = counts.iter().map(|&c| c as u64).collect();
        self.judge_counts(s.keys(), &wide, &extra, self.n, s.drawn() - start)
    }

    fn budget_fail(&self, drawn: u64, done: u64) -> Outcome {
        let what = if self.kind == Kind::Gap {
            "gaps"
        } else {
            "segments"
        };
        let mut o = Outcome::new(Verdict::Fail)
            .figure("completed", done)
            .figure("word_budget", drawn)
            .note(format!(
                "only {done} of {} {what} completed within the budget of {drawn} words, which a \
                 uniform source exceeds with probability below 1e-17",
                self.n
            ));
        o.samples = drawn;
        o
    }
}

impl Kind {
    /// The check id.
    pub fn id(&self) -> &'static str {
        match self {
            Kind::Gap => "gap",
            Kind::Poker => "poker",
            Kind::Coupon => "coupon",
            Kind::MaxOfT => "max-of-t",
            Kind::Permutation => "permutation",
        }
    }
}

/// Count the order pattern (Lehmer code c_i = #{j < i : x_j > x_i}, index Σ c_i·i!) of each
/// group of `T` keys of `batch` (a multiple of T long); returns the groups with ties.
fn permutation_codes<const T: usize>(batch: &[u64], counts: &mut [u32]) -> u64 {
    let mut fact = [1u64; T];
    for i in 1..T {
        fact[i] = fact[i - 1] * i as u64;
    }
    let mut ties = 0u64;
    for g in batch.chunks_exact(T) {
        let mut code = 0u64;
        let mut tie = false;
        for i in 1..T {
            let xi = g[i];
            let mut c = 0u64;
            for &xj in &g[..i] {
                c += (xj > xi) as u64;
                tie |= xj == xi;
            }
            code += c * fact[i];
        }
        ties += tie as u64;
        counts[code as usize] += 1;
    }
    ties
}

/// Gap-length cell probabilities: P(G = j) = p(1 − p)^j for j < L and the tail P(G ≥ L) =
/// (1 − p)^L, with L the first j where n·p(1 − p)^j < 1 (the tail cells are pooled later).
fn gap_probs(p: f64, n: u64) -> Vec<f64> {
    let q = 1.0 - p;
    let mut out = Vec::new();
    let mut qj = 1.0f64; // (1 − p)^j
    loop {
        let pj = p * qj;
        if n as f64 * pj < 1.0 || out.len() >= 1 << 20 {
            out.push(qj);
            break;
        }
        out.push(pj);
        qj *= q;
    }
    out
}

/// P(exactly c distinct values among k uniform draws from d), c = 0 ..= min(k, d): the
/// occupancy recursion (Stirling numbers of the second kind in probability form).
pub fn occupancy(d: u64, k: u64) -> Vec<f64> {
    let m = k.min(d) as usize;
    let df = d as f64;
    let mut p = vec![0.0f64; m + 1];
    p[0] = 1.0;
    for j in 1..=k as usize {
        let top = j.min(m);
        for c in (1..=top).rev() {
            p[c] = p[c] * (c as f64 / df) + p[c - 1] * ((df - c as f64 + 1.0) / df);
        }
        p[0] = 0.0;
    }
    p
}

/// Coupon-collector segment-length probabilities P(L = l) for l = d, d+1, …, T and the tail
/// P(L > T), with T the first length where n·P(L > T) < 1.
fn coupon_probs(d: u64, n: u64) -> Vec<f64> {
    let du = d as usize;
    let df = d as f64;
    let mut q = vec![0.0f64; du + 1]; // q[c] = P(c distinct after l draws)
    q[0] = 1.0;
    let mut out = Vec::new();
    let mut l = 0usize;
    loop {
        // P(L = l + 1) = q_l(d − 1)/d.
        let p_next = q[du - 1] / df;
        if l + 1 >= du {
            out.push(p_next);
        }
        // Advance to l + 1 draws.
        for c in (1..=du).rev() {
            q[c] = q[c] * (c as f64 / df) + q[c - 1] * ((df - c as f64 + 1.0) / df);
        }
        q[0] = 0.0;
        l += 1;
        if l >= du {
            let tail: f64 = q[..du].iter().sum();
            if n as f64 * tail < 1.0 || out.len() >= 1 << 20 {
                out.push(tail);
                break;
            }
        }
    }
    out
}

impl Check for ClassicCheck {
    fn id(&self) -> &'static str {
        self.kind.id()
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), self.n.into());
        m.insert("r".into(), self.r.into());
        m.insert("N".into(), self.reps.into());
        match self.kind {
            Kind::Gap => {
                m.insert("s".into(), self.d.trailing_zeros().into());
                m.insert("k".into(), self.k.into());
            }
            Kind::Poker => {
                m.insert("d".into(), self.d.into());
                m.insert("k".into(), self.k.into());
            }
            Kind::Coupon => {
                m.insert("d".into(), self.d.into());
            }
            Kind::MaxOfT => {
                m.insert("d".into(), self.d.into());
                m.insert("t".into(), self.k.into());
            }
            Kind::Permutation => {
                m.insert("t".into(), self.k.into());
            }
        }
        m
    }

    fn words_needed(&self) -> u64 {
        self.words_per_rep().saturating_mul(self.reps)
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let keys = match Bits::fraction(&*input.generator, self.r, self.values_needed()) {
            Ok(k) => k,
            Err(reason) => return Ok(Outcome::skipped(reason)),
        };
        let mut s = KeyStream::new(input.generator, keys);
        let mut counts = vec![0u32; self.probs.len()];
        let scratch_len = match self.kind {
            Kind::Poker | Kind::Coupon => self.d as usize,
            _ => 0,
        };
        let mut scratch = vec![0u32; scratch_len];
        second_level::run_replicated(self.reps, &input.bands, |_| {
            self.once(&mut s, &mut counts, &mut scratch)
        })
    }

    /// Poker hands, max-of-t and permutation groups are k consecutive words each: additive
    /// with one replication. Gaps and coupon segments have random lengths: a shard could not
    /// know where its first unit starts without reading all before it.
    fn split(&self, g: &mut dyn Generator) -> Option<Split> {
        let fixed = matches!(self.kind, Kind::Poker | Kind::MaxOfT | Kind::Permutation);
        (fixed && self.reps == 1 && Bits::fraction(&*g, self.r, self.values_needed()).is_ok())
            .then_some(Split {
                units: self.n,
                words_per_unit: self.k,
            })
    }

    fn count(&self, input: &mut CheckInput<'_>, units: u64) -> Result<Counted> {
        let keys = match Bits::fraction(&*input.generator, self.r, self.values_needed()) {
            Ok(k) => k,
            Err(reason) => return Ok(Counted::Done(Outcome::skipped(reason))),
        };
        let mut s = KeyStream::new(input.generator, keys);
        let mut counts = vec![0u32; self.probs.len()];
        let mut scratch = vec![
            0u32;
            if self.kind == Kind::Poker {
                self.d as usize
            } else {
                0
            }
        ];
        match self.count_into(&mut s, &mut counts, &mut scratch, units)? {
            Err(stop) => Ok(Counted::Done(second_level::judge_single(
                stop,
                &input.bands,
            ))),
            Ok(extra) => Ok(Counted::Tally(Tally {
                units,
                words: s.drawn(),
                cells: counts.iter().map(|&c| c as u64).collect(),
                extra: extra.into_iter().map(|(k, v)| (k.to_string(), v)).collect(),
            })),
        }
    }

    fn judge(&self, input: &mut CheckInput<'_>, tally: &Tally) -> Result<Outcome> {
        let keys = match Bits::fraction(&*input.generator, self.r, self.values_needed()) {
            Ok(k) => k,
            Err(reason) => return Ok(Outcome::skipped(reason)),
        };
        check_cells(self.id(), tally, self.probs.len() as u64)?;
        let extra: Vec<(&'static str, u64)> = match self.kind {
            Kind::Permutation => vec![(
                "groups_with_ties",
                tally.extra.get("groups_with_ties").copied().unwrap_or(0),
            )],
            _ => Vec::new(),
        };
        let step = self.judge_counts(keys, &tally.cells, &extra, tally.units, tally.words)?;
        Ok(second_level::judge_single(step, &input.bands))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-15 * b.abs().max(1e-300)
    }

    #[test]
    fn occupancy_is_stirling() {
        // d = 4, k = 3: P(c) = S(3, c)·4!/(4 − c)!/4^3 with S(3,1) = 1, S(3,2) = 3, S(3,3) = 1:
        // 4/64, 36/64, 24/64 (by hand).
        let p = occupancy(4, 3);
        assert_eq!(p[0], 0.0);
        for (c, want) in [(1, 4.0 / 64.0), (2, 36.0 / 64.0), (3, 24.0 / 64.0)] {
            assert!(close(p[c], want), "{c}: {}", p[c]);
        }
        // Sums to 1 at SmallCrush's d = k = 64.
        let s: f64 = occupancy(64, 64).iter().sum();
        assert!((s - 1.0).abs() < 1e-14, "{s}");
    }

    #[test]
    fn coupon_lengths_are_stirling() {
        // P(L = l) = d!/d^l·S(l − 1, d − 1). d = 2: 2/2^l; d = 3: 6/27·S(2,2), 6/81·S(3,2),
        // 6/243·S(4,2) = 2/9, 2/9, 42/243 (S(3,2) = 3, S(4,2) = 7).
        let p = coupon_probs(2, 1000);
        for (i, &x) in p[..5].iter().enumerate() {
            assert!(close(x, 2.0 / (1u64 << (i + 2)) as f64), "{i}: {x}");
        }
        let p = coupon_probs(3, 1000);
        for (i, want) in [2.0 / 9.0, 2.0 / 9.0, 42.0 / 243.0].into_iter().enumerate() {
            assert!(close(p[i], want), "{i}: {}", p[i]);
        }
        let p16 = coupon_probs(16, 500_000);
        let s: f64 = p16.iter().sum();
        assert!((s - 1.0).abs() < 1e-13, "{s}");
        // The last cell is the tail P(L > T), T the first length with n·P(L > T) < 1.
        let tail = *p16.last().unwrap();
        assert!(500_000.0 * tail < 1.0 && 500_000.0 * (tail + p16[p16.len() - 2]) >= 1.0);
    }

    #[test]
    fn gap_cells_sum_to_one() {
        let p = gap_probs(1.0 / 256.0, 200_000);
        let s: f64 = p.iter().sum();
        assert!((s - 1.0).abs() < 1e-12, "{s}");
        assert!(200_000.0 * p.last().unwrap() < 256.0);
    }

    #[test]
    fn permutation_codes_are_a_bijection() {
        // All 24 orders of 4 distinct keys get distinct codes in 0..24.
        let mut perms = Vec::new();
        let items = [10u64, 20, 30, 40];
        for a in 0..4 {
            for b in 0..4 {
                for c in 0..4 {
                    for d in 0..4 {
                        let idx = [a, b, c, d];
                        let mut seen = [false; 4];
                        if idx.iter().all(|&i| !std::mem::replace(&mut seen[i], true)) {
                            perms.extend(idx.iter().map(|&i| items[i]));
                        }
                    }
                }
            }
        }
        let mut counts = vec![0u32; 24];
        let ties = permutation_codes::<4>(&perms, &mut counts);
        assert_eq!(ties, 0);
        assert!(counts.iter().all(|&c| c == 1), "{counts:?}");
        let mut counts = vec![0u32; 2];
        assert_eq!(permutation_codes::<2>(&[5, 5, 1, 2], &mut counts), 1);
    }
}
