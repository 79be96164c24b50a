//! `random-walk`: TestU01's `swalk_RandomWalk1`, five statistics of random walks built from
//! the bits of the words.
//!
//! **Defect detected**: bits that lean to one value, or that follow the bits before them too
//! often or too rarely, over the stretch of a walk — a drift (H, M), a walk that stays on one
//! side (J), that comes back to 0 too often or too rarely (R) or crosses it too often or too
//! rarely (C). A stuck or alternating low bit, a short period of the selected bits (the low
//! bits of a power-of-two LCG) and a bias of a fraction of a percent in one bit position all
//! move these laws.
//!
//! **Statistic**: each word gives s bits after its r leading ones ([`Bits::field`], TestU01's
//! (r, s)), read from the most significant; a walk of length L (even) takes ⌈L/s⌉ consecutive
//! words and their first L bits (the rest of the last word is dropped), and steps +1 for a one
//! and −1 for a zero: S_0 = 0, S_i = S_(i−1) ± 1. Its statistics are TestU01's:
//! H = the number of +1 steps (S_L = 2H − L); M = max_(0 ≤ i ≤ L) S_i; J = 2·#{k ≤ L/2 :
//! S_(2k−1) > 0}, the time spent on the positive side; R = #{1 ≤ i ≤ L : S_i = 0}, the returns
//! to 0; C = #{1 ≤ i < L : S_(i−1)·S_(i+1) < 0}, the sign changes. Over n walks each
//! statistic's values are counted, adjacent cells pooled to expected counts ≥ 5
//! ([`crate::stats::chi2::pool_cells`]) and Pearson's X² taken against the exact law; the five
//! p-values (both tails, [`super::chi_square::pearson_pvalue`]) are combined by Holm's
//! step-down ([`crate::stats::pvalue::holm`], valid under any dependence — the five come from
//! the same walks): the check's p is the smallest adjusted value, min(½, 5·t) for the smallest
//! tail t of the five, on its side.
//!
//! **Null law** (exact, Feller vol. 1, ch. III; the TestU01 user's guide, `swalk`): for
//! independent fair bits, with u_(2m) = C(2m, m)/4^m and P(S_l = k) = C(l, (l + k)/2)/2^l,
//! P(H = y) = C(L, y)/2^L; P(M = y) = P(S_L = y) + P(S_L = y + 1) (the reflection principle);
//! P(J = 2k) = u_(2k)·u_(L−2k) (the discrete arc-sine law); P(R = y) = C(L − y, L/2)/2^(L−y);
//! P(C = y) = 2·P(S_(L−1) = 2y + 1), y < L/2. They are computed by products of positive
//! ratios (relative error ≤ L·2^−52, 1.5·10^−11 at the largest L) and checked against an
//! exhaustive enumeration of every walk of length ≤ 16 and against mpmath at L = 1000
//! (`fixtures/scripts/walk_laws.py`, `tests/family_walks.rs`). The walks are independent, so
//! each statistic's counts are exactly multinomial and X² is asymptotically χ² with
//! (cells − 1) degrees of freedom: the usual chi-square regime, every pooled cell expecting
//! ≥ 5; n ≥ 1000 walks is required. The five X² are dependent; Holm's bound holds whatever
//! their dependence, so P(p ≤ α) ≤ α for the combined p; the five are nearly independent,
//! so the bound is close to exact rather than conservative. Calibrated in
//! `tests/calibration_walks.rs` (release, `--ignored`) over 300 seeds each of PCG32 (the
//! defaults; a `low=1` view at 2^14 walks), xoshiro256++ (L = 10000, s = 15 at 2^12 walks;
//! L = 100 at the least n, 1000 walks) and MT19937 (BigCrush's L = 50, s = 5, r = 20): the KS
//! p of each statistic's p-values 0.022 … 0.944 (25 values), the rates of the combined
//! min(p, 1 − p) ≤ α/2 0.003–0.020 / 0.043–0.083 / 0.080–0.127 at α = 0.01 / 0.05 / 0.1
//! (none beyond binomial noise at 1e-3; the largest, 25 of 300 at α = 0.05 for the L = 50
//! row, has an upper binomial tail of 0.009).
//!
//! **Sharding**: walks are fixed blocks of ⌈L/s⌉ words, so the counts are sums over walks and
//! shards' tallies add up exactly. Cost: a few operations and branches per bit; measured in
//! release on this shared 2-core machine (load ≈ 12), 2^18 walks of the defaults (2.6·10^8
//! steps, PCG32) took 2.3 s where a `frequency` count of 2^24 words took 0.20 s: a step costs
//! about 0.7 of a counted word.
//! The streaming form ([`accumulator`]) walks L = 1024 steps over all the bits of each word.
//!
//! **What it catches** (default bands; `run SPEC --check random-walk:…` at the default seed,
//! asserted in `tests/family_walks.rs`): the short-period low bits of power-of-two LCGs —
//! RANDU's bits 9 … 0 (`r=21`, bit 0 stuck at 1) and its `low=1` view at 2^14 walks,
//! p ≈ 10^−11473154 (every walk's H and M beyond the pooled upper tail); ANSI C's bits
//! 10 … 1 (`r=20`) 10^−3270 by J, its alternating `low=1` bit 10^−6987620 by R; RANDU's
//! bits 22 … 13 (`r=8`) 10^−54 at 2^14 walks, by H (ANSI C at `r=12` only SUSPECT, 10^−5.5
//! at 2^16). A top bit with P(1) = ½ + 1/64 (a control in the tests): H, p ≈ 10^−14 at 2^14
//! walks. The full words of RANDU, ANSI C, MINSTD, xorshift32, LFib(607, 273) and MT19937,
//! and xorshift128+ at s = 64, pass at 2^16 – 2^18 walks: a walk sees bits that lean or
//! repeat, not the lattice or GF(2) structure those fail on elsewhere.
//!
//! References: P. L'Ecuyer and R. Simard, TestU01 user's guide, `swalk_RandomWalk1` (BigCrush
//! runs it at L = 50, 1000 and 10000 with s = 5, 10, 15); W. Feller, *An Introduction to
//! Probability Theory and Its Applications* vol. 1, 3rd ed. (1968), ch. III (§§ 2–7);
//! I. Vattulainen et al., *Comput. Phys. Commun.* 86 (1995) 209; S. Holm, *Scand. J. Statist.*
//! 6 (1979) 65.

use super::api::{Check, CheckInfo, CheckInput, Counted, Split, boxed, count_then_judge};
use super::bits::{Bits, field_or_skip};
use super::params::CheckParams;
use super::stream::api::{Accumulator, add_counts, count_from, counts_from, counts_json};
use crate::generator::draw::stream_words;
use crate::generator::{BATCH, Generator};
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::{Bands, PValue, chi2, pvalue};
use crate::tally::Tally;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "random-walk",
    description: "random walks (TestU01's swalk_RandomWalk1): L steps ±1 from the bits of the \
                  words; final position, maximum, time on the positive side, returns to 0 and \
                  sign changes against their exact laws, chi-square each, Holm-combined",
    params: "n=N (walks; default 2^16, at least 1000), l=L (steps per walk, even, 4..=2^16; \
             default 1000), s=S (bits per word; default 10, or the usable bits when fewer), \
             r=R (leading bits dropped; default 0)",
    build: |p| boxed(WalkCheck::from_params(p)),
    scene: super::api::IN_LONG_PROFILES,
}];

/// The largest walk length.
pub const MAX_L: u64 = 1 << 16;

/// The least number of walks.
pub const MIN_WALKS: u64 = 1000;

/// The statistics' names, in the order of their cells.
pub const NAMES: [&str; 5] = ["H", "M", "J", "R", "C"];

/// The random-walk test (see the module docs).
#[derive(Debug, Clone)]
pub struct WalkCheck {
    /// Walks counted.
    pub n: u64,
    /// Steps per walk (even).
    pub l: u64,
    /// Bits per word, if given (default: 10, or the usable bits after r when fewer).
    pub s: Option<u32>,
    /// Leading bits dropped.
    pub r: u32,
}

/// The number of cells of each statistic for walks of length `l`: H and M take 0 ..= L,
/// J/2 and R 0 ..= L/2, C 0 ..= L/2 − 1.
pub fn cell_counts(l: u64) -> [usize; 5] {
    let (l, h) = (l as usize, (l / 2) as usize);
    [l + 1, l + 1, h + 1, h + 1, h]
}

/// The exact null laws of H, M, J/2, R and C for walks of length `l` (even, ≥ 2), each a
/// probability vector over the cells of [`cell_counts`]. Computed from u_l = C(l, l/2)/2^l and
/// the binomial pmf by products of positive ratios: relative error ≤ l·2^−52 per value.
pub fn laws(l: u64) -> [Vec<f64>; 5] {
    assert!(l >= 2 && l.is_multiple_of(2), "walk length {l}");
    let half = (l / 2) as usize;
    // u[m] = u_(2m) = C(2m, m)/4^m, m = 0 ..= l/2.
    let mut u = vec![1.0f64; half + 1];
    for m in 1..=half {
        u[m] = u[m - 1] * (2 * m - 1) as f64 / (2 * m) as f64;
    }
    let h = super::weight_distribution::binomial_pmf(l, 0.5);
    // P(S_l = k) = h[(l + k)/2] for k of l's parity.
    let s_l = |k: usize| -> f64 {
        let i = l as usize + k;
        if i.is_multiple_of(2) && i / 2 <= l as usize {
            h[i / 2]
        } else {
            0.0
        }
    };
    let m: Vec<f64> = (0..=l as usize).map(|y| s_l(y) + s_l(y + 1)).collect();
    let j: Vec<f64> = (0..=half).map(|k| u[k] * u[half - k]).collect();
    // P(R = 0) = u_l; P(R = y + 1)/P(R = y) = 2·(l/2 − y)/(l − y).
    let mut r = vec![0.0f64; half + 1];
    r[0] = u[half];
    for y in 0..half {
        r[y + 1] = r[y] * 2.0 * (half - y) as f64 / (l as usize - y) as f64;
    }
    // P(C = 0) = 2·C(l − 1, l/2)/2^(l−1) = 2·u_l; P(C = y + 1)/P(C = y) =
    // (l/2 − 1 − y)/(l/2 + 1 + y).
    let mut c = vec![0.0f64; half];
    c[0] = 2.0 * u[half];
    for y in 0..half - 1 {
        c[y + 1] = c[y] * (half - 1 - y) as f64 / (half + 1 + y) as f64;
    }
    [h, m, j, r, c]
}

/// One walk in progress: its step count and the running values of the five statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Walker {
    /// Steps taken.
    pub step: u32,
    /// The position S_step.
    pub pos: i32,
    /// +1 steps so far.
    pub up: u32,
    /// The maximum position so far.
    pub max: i32,
    /// Odd epochs with S > 0 so far.
    pub positive: u32,
    /// Returns to 0 so far.
    pub returns: u32,
    /// Sign changes so far.
    pub changes: u32,
    /// At a zero after an even step: 1 + the direction of that step (1 down, 2 up); else 0.
    pub at_zero: u8,
}

impl Walker {
    /// Take the top `nbits` bits of `v` (an `nbits`-bit value) as steps, most significant
    /// first; a walk that reaches `l` steps is counted into `counts` (the five statistics'
    /// cells side by side, at `offsets`) and a new one starts.
    #[inline]
    pub fn steps(&mut self, v: u64, nbits: u32, l: u32, offsets: &[usize; 5], counts: &mut [u64]) {
        let mut w = *self;
        for b in (0..nbits).rev() {
            let x = ((v >> b) & 1) as u32;
            w.pos += 2 * x as i32 - 1;
            w.up += x;
            w.step += 1;
            w.max = w.max.max(w.pos);
            if w.at_zero != 0 {
                // A sign change at the zero: this step goes on in the direction of the last.
                w.changes += u32::from(w.at_zero == 1 + x as u8);
                w.at_zero = 0;
            }
            if w.step & 1 == 1 {
                w.positive += u32::from(w.pos > 0);
            } else if w.pos == 0 {
                w.returns += 1;
                w.at_zero = 1 + x as u8;
            }
            if w.step == l {
                counts[offsets[0] + w.up as usize] += 1;
                counts[offsets[1] + w.max as usize] += 1;
                counts[offsets[2] + w.positive as usize] += 1;
                counts[offsets[3] + w.returns as usize] += 1;
                counts[offsets[4] + w.changes as usize] += 1;
                w = Walker::default();
            }
        }
        *self = w;
    }

    fn to_json(self) -> serde_json::Value {
        serde_json::json!([
            self.step,
            self.pos,
            self.up,
            self.max,
            self.positive,
            self.returns,
            self.changes,
            self.at_zero
        ])
    }

    fn from_json(v: &serde_json::Value, l: u32) -> Result<Walker> {
        let bad = || Error::invalid("checkpoint state", "`walk` is not a walk in progress");
        let a = v.get("walk").and_then(|a| a.as_array()).ok_or_else(bad)?;
        let n: Vec<i64> = a.iter().filter_map(|x| x.as_i64()).collect();
        if n.len() != 8 {
            return Err(bad());
        }
        let u = |i: usize| u32::try_from(n[i]).map_err(|_| bad());
        let w = Walker {
            step: u(0)?,
            pos: i32::try_from(n[1]).map_err(|_| bad())?,
            up: u(2)?,
            max: i32::try_from(n[3]).map_err(|_| bad())?,
            positive: u(4)?,
            returns: u(5)?,
            changes: u(6)?,
            at_zero: u8::try_from(n[7]).map_err(|_| bad())?,
        };
        let consistent = w.step < l
            && w.up <= w.step
            && w.pos == 2 * w.up as i32 - w.step as i32
            && w.max >= w.pos.max(0)
            && w.max <= w.step as i32
            && w.positive <= w.step.div_ceil(2)
            && 2 * w.returns <= w.step
            && w.changes <= w.returns
            && w.at_zero <= 2;
        if !consistent {
            return Err(bad());
        }
        Ok(w)
    }
}

/// The cell offsets of the five statistics in a tally of walks of length `l`.
pub fn offsets(l: u64) -> [usize; 5] {
    let c = cell_counts(l);
    let mut o = [0usize; 5];
    for i in 1..5 {
        o[i] = o[i - 1] + c[i - 1];
    }
    o
}

/// What the five chi-squares of a walk tally say: per statistic (X², df, p), and the
/// Holm-combined p-value (the smallest adjusted one) with the index of its statistic.
pub struct Judged {
    /// Per statistic: X², degrees of freedom, p-value; `None` when fewer than two pooled cells
    /// are left.
    pub each: Vec<Option<(f64, f64, PValue)>>,
    /// The combined p-value and the statistic it came from.
    pub combined: Option<(PValue, usize)>,
}

/// Judge the cells of `walks` walks of length `l` (module docs).
pub fn judge_cells(cells: &[u64], walks: u64, l: u64) -> Result<Judged> {
    let laws = laws(l);
    let offs = offsets(l);
    let mut each = Vec::with_capacity(5);
    for (i, law) in laws.iter().enumerate() {
        let obs = &cells[offs[i]..offs[i] + law.len()];
        // Far tails underflow (2^−L at L > 1074): a cell of probability below the smallest
        // normal double is given that (a change of the total below 10^−300), so it pools with
        // its neighbours and an observation there still counts.
        let expected: Vec<f64> = law
            .iter()
            .map(|&q| q.max(f64::MIN_POSITIVE) * walks as f64)
            .collect();
        let (o, e) = chi2::pool_cells(obs, &expected, super::chi_square::MIN_EXPECTED)?;
        if o.len() < 2 {
            each.push(None);
            continue;
        }
        let x = chi2::statistic(&o, &e)?;
        let df = (o.len() - 1) as f64;
        let p = super::chi_square::pearson_pvalue(df, x, walks, o.len() as u64)?;
        each.push(Some((x, df, p)));
    }
    let judged: Vec<(usize, PValue)> = each
        .iter()
        .enumerate()
        .filter_map(|(i, e)| e.map(|(_, _, p)| (i, p)))
        .collect();
    let ps: Vec<PValue> = judged.iter().map(|&(_, p)| p).collect();
    let adjusted = pvalue::holm(&ps);
    let combined = adjusted
        .iter()
        .zip(&judged)
        .min_by(|a, b| a.0.ln_min_tail().total_cmp(&b.0.ln_min_tail()))
        .map(|(p, &(i, _))| (*p, i));
    Ok(Judged { each, combined })
}

/// The outcome of a judged tally: per-statistic figures, the combined p.
fn outcome_of(j: &Judged, walks: u64, words: u64, bands: &Bands) -> Outcome {
    let mut o = Outcome::new(Verdict::Info).figure("walks", walks);
    for (i, e) in j.each.iter().enumerate() {
        let name = NAMES[i];
        o = match e {
            Some((x, df, p)) => o.figure(
                &format!("stat_{name}"),
                serde_json::json!({
                    "chi2": x,
                    "df": df,
                    "p": p.p(),
                    "log10_min_tail": p.ln_min_tail() / std::f64::consts::LN_10,
                }),
            ),
            None => o.figure(&format!("stat_{name}"), "one cell after pooling"),
        };
    }
    let Some((p, worst)) = j.combined else {
        return Outcome::skipped(format!(
            "not applicable: {walks} walks leave every statistic one cell after pooling"
        ));
    };
    let (x, _, _) = j.each[worst].expect("judged");
    o.statistic = Some(Statistic {
        name: format!("chi2_{}", NAMES[worst]),
        value: x,
    });
    o = o.figure("worst", NAMES[worst]).with_p(p, bands);
    o.samples = words;
    o
}

impl WalkCheck {
    /// From `n=…,l=…,s=…,r=…`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let n = p.u64_or("n", 1 << 16)?;
        let l = p.u64_or("l", 1000)?;
        let s = p.u64_opt("s")?;
        let r = super::chi_square::r_param(p, "random-walk")?;
        p.finish()?;
        if !(MIN_WALKS..=1 << 40).contains(&n) {
            return Err(Error::invalid(
                "random-walk: n",
                format!("must be in {MIN_WALKS}..=2^40 walks, got {n}"),
            ));
        }
        if !(4..=MAX_L).contains(&l) || !l.is_multiple_of(2) {
            return Err(Error::invalid(
                "random-walk: l",
                format!("must be an even number of steps in 4..=2^16, got {l}"),
            ));
        }
        if let Some(s) = s
            && !(1..=64).contains(&s)
        {
            return Err(Error::invalid(
                "random-walk: s",
                format!("must be in 1..=64 bits per word, got {s}"),
            ));
        }
        Ok(WalkCheck {
            n,
            l,
            s: s.map(|s| s as u32),
            r: r as u32,
        })
    }

    /// The bits taken per word and where (or the skipped outcome).
    fn bits_of(&self, g: &dyn Generator) -> std::result::Result<Bits, Box<Outcome>> {
        let usable = Bits::field_width(g).saturating_sub(self.r);
        let s = self.s.unwrap_or(usable.min(10));
        if s == 0 {
            return Err(Box::new(Outcome::skipped(format!(
                "not applicable: r = {} drops every usable bit",
                self.r
            ))));
        }
        field_or_skip(g, self.r, s, "random-walk")
    }

    fn words_per_walk(&self, s: u32) -> u64 {
        self.l.div_ceil(s as u64)
    }

    fn count_walks(&self, input: &mut CheckInput<'_>, walks: u64) -> Result<Counted> {
        let bits = match self.bits_of(&*input.generator) {
            Ok(b) => b,
            Err(skipped) => return Ok(Counted::Done(*skipped)),
        };
        let s = bits.s;
        let per = self.words_per_walk(s);
        let last = (self.l - (per - 1) * s as u64) as u32;
        let offs = offsets(self.l);
        let mut counts = vec![0u64; cell_counts(self.l).iter().sum()];
        let mut vals = vec![0u64; BATCH];
        let mut w = Walker::default();
        let (mut in_walk, l) = (0u64, self.l as u32);
        let words = walks.saturating_mul(per);
        let drawn = stream_words(&mut *input.generator, words, |batch| {
            let vals = &mut vals[..batch.len()];
            bits.pick_into(batch, vals);
            for &v in vals.iter() {
                in_walk += 1;
                if in_walk == per {
                    // The last word of a walk: its first `last` bits only.
                    w.steps(v >> (s - last), last, l, &offs, &mut counts);
                    in_walk = 0;
                } else {
                    w.steps(v, s, l, &offs, &mut counts);
                }
            }
        })?;
        if let Some(o) = drawn.not_run_outcome() {
            return Ok(Counted::Done(o));
        }
        Ok(Counted::Tally(Tally {
            units: walks,
            words,
            cells: counts,
            extra: Default::default(),
        }))
    }
}

impl Check for WalkCheck {
    fn id(&self) -> &'static str {
        "random-walk"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), self.n.into());
        m.insert("l".into(), self.l.into());
        if let Some(s) = self.s {
            m.insert("s".into(), s.into());
        }
        m.insert("r".into(), self.r.into());
        m
    }

    fn words_needed(&self) -> u64 {
        // At most L words a walk (one bit each); ⌈L/10⌉ at the default s.
        self.n
            .saturating_mul(self.words_per_walk(self.s.unwrap_or(1)))
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        count_then_judge(self, input, self.n)
    }

    /// Walks of ⌈L/s⌉ words: additive.
    fn split(&self, g: &mut dyn Generator) -> Option<Split> {
        self.bits_of(&*g).ok().map(|b| Split {
            units: self.n,
            words_per_unit: self.words_per_walk(b.s),
        })
    }

    fn count(&self, input: &mut CheckInput<'_>, units: u64) -> Result<Counted> {
        self.count_walks(input, units)
    }

    fn judge(&self, input: &mut CheckInput<'_>, tally: &Tally) -> Result<Outcome> {
        let bits = match self.bits_of(&*input.generator) {
            Ok(b) => b,
            Err(skipped) => return Ok(*skipped),
        };
        let cells: usize = cell_counts(self.l).iter().sum();
        super::chi_square::check_cells(self.id(), tally, cells as u64)?;
        let j = judge_cells(&tally.cells, tally.units, self.l)?;
        Ok(outcome_of(&j, tally.units, tally.words, &input.bands)
            .figure("l", self.l)
            .figure("bits", bits.describe_field()))
    }
}

/// The walk length of the streaming form: 1024 steps, a whole number of words of 8, 16, 32
/// or 64 bits.
pub const STREAM_L: u64 = 1024;

/// The streaming random walk: walks of [`STREAM_L`] steps over every bit of the words, most
/// significant first (module docs); *not run* until [`MIN_WALKS`] walks are complete.
pub struct WalkAccumulator {
    bits: u32,
    walker: Walker,
    offsets: [usize; 5],
    counts: Vec<u64>,
    walks: u64,
    words: u64,
}

/// The streaming random walk for words of `bits` bits (8, 16, 32 or 64).
pub fn accumulator(bits: u32) -> Box<dyn Accumulator> {
    Box::new(WalkAccumulator {
        bits,
        walker: Walker::default(),
        offsets: offsets(STREAM_L),
        counts: vec![0; cell_counts(STREAM_L).iter().sum()],
        walks: 0,
        words: 0,
    })
}

impl WalkAccumulator {
    fn walks_in(&self, counts: &[u64]) -> u64 {
        counts[..cell_counts(STREAM_L)[0]].iter().sum()
    }
}

impl Accumulator for WalkAccumulator {
    fn id(&self) -> &'static str {
        "random-walk"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        BTreeMap::from([("l".to_string(), STREAM_L.into())])
    }

    fn feed(&mut self, words: &[u64]) {
        self.words += words.len() as u64;
        let mask = u64::MAX >> (64 - self.bits);
        for &x in words {
            self.walker.steps(
                x & mask,
                self.bits,
                STREAM_L as u32,
                &self.offsets,
                &mut self.counts,
            );
        }
        self.walks = self.walks_in(&self.counts);
    }

    fn words(&self) -> u64 {
        self.words
    }

    fn evaluate(&self, bands: &Bands) -> Outcome {
        if self.walks < MIN_WALKS {
            return Outcome::not_run(
                format!(
                    "needs {MIN_WALKS} walks of {STREAM_L} steps ({} words of {} bits)",
                    MIN_WALKS * STREAM_L / self.bits as u64,
                    self.bits
                ),
                self.words,
            );
        }
        match judge_cells(&self.counts, self.walks, STREAM_L) {
            Ok(j) => outcome_of(&j, self.walks, self.words, bands).figure("bits", self.bits),
            Err(e) => Outcome::not_run(format!("cannot judge: {e}"), self.words),
        }
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "counts": counts_json(&self.counts),
            "walk": self.walker.to_json(),
            "words": self.words.to_string(),
        })
    }

    fn restore(&mut self, s: &serde_json::Value) -> Result<()> {
        let counts = counts_from(s, "counts", self.counts.len())?;
        let walker = Walker::from_json(s, STREAM_L as u32)?;
        self.words = count_from(s, "words")?;
        self.walks = self.walks_in(&counts);
        self.counts = counts;
        self.walker = walker;
        Ok(())
    }

    fn absorb(&mut self, s: &serde_json::Value) -> Result<()> {
        let add = counts_from(s, "counts", self.counts.len())?;
        add_counts(&mut self.counts, &add)?;
        add_counts(
            std::slice::from_mut(&mut self.words),
            &[count_from(s, "words")?],
        )?;
        self.walks = self.walks_in(&self.counts);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every walk of length l, counted through [`Walker`]: exactly 2^l times the laws.
    #[test]
    fn the_laws_are_those_of_every_walk() {
        for l in [2u64, 4, 6, 10, 16] {
            let offs = offsets(l);
            let mut counts = vec![0u64; cell_counts(l).iter().sum()];
            for v in 0..1u64 << l {
                let mut w = Walker::default();
                w.steps(v, l as u32, l as u32, &offs, &mut counts);
                assert_eq!(w, Walker::default());
            }
            let total = (1u64 << l) as f64;
            for (i, law) in laws(l).iter().enumerate() {
                assert!((law.iter().sum::<f64>() - 1.0).abs() < 1e-14, "l={l} {i}");
                for (y, &q) in law.iter().enumerate() {
                    let c = counts[offs[i] + y] as f64;
                    assert!((c - q * total).abs() < 1e-9, "l={l} {} = {y}", NAMES[i]);
                }
            }
        }
    }
}
