//! The collision test and the birthday-spacings test: n points thrown into k = d^t cells.
//!
//! Both build a point from t successive words: each word gives one coordinate
//! y ∈ {0, …, d − 1}, d = 2^s, taken as the s bits that follow the first r bits of the word's
//! *declared width* ([`Bits::field`]: ⌊u·2^(r+s)⌋ mod 2^s for the word's uniform u, which for a
//! w-bit word with the top-bits map is simply bits w−r−1 … w−r−s of the word — a 31-bit
//! generator never contributes its non-existent bit 31). The cell number is
//! c = y_0·d^(t−1) + … + y_(t−1) (TestU01's `gener_cell_serial`), so k = 2^(s·t) ≤ 2^64.
//!
//! # `collision` (Knuth, TAOCP vol. 2, §3.3.2 I)
//! **Defect detected**: points that fall into too few cells (clumping) or spread too evenly
//! over them (a lattice: an LCG's t-tuples fill the cells too regularly and collide too
//! *rarely*). **Statistic**: C = n − (number of occupied cells), the number of collisions.
//! **Null**: with n balls in k equally likely cells,
//! * *exact* — the occupancy distribution by Knuth's recurrence (Algorithm S of §3.3.2 I): after
//!   each ball, P_new(j occupied) = P(j)·j/k + P(j−1)·(k−j+1)/k. Positive terms only, so it is
//!   stable; the window of j where the probability is above 1e-300 is kept, which costs
//!   O(n·σ) for σ = √Var(C). Both tails are summed directly from the ends of that window (no
//!   complement), so p-values are good to ~n·1e-16 relative down to 1e-290. Used when the
//!   estimated work n·(77·√(E C + 1) + 10) is at most [`COLLISION_EXACT_WORK`]; an observation
//!   beyond the window (p < 1e-290) gets the Poisson tail below as its magnitude, with a note.
//! * *Poisson* — in the sparse regime n/k ≤ 2^−8 ([`COLLISION_POISSON_MAX_LOAD`]), C is
//!   approximately Poisson with the exact mean E C = n − k + k(1 − 1/k)^n (≈ n²/(2k) −
//!   n³/(6k²); a series is used when n ≤ k, the closed form would cancel). The true variance
//!   is E C·(1 − (4/3)·n/k + …) (computed exactly for n/k = 2^−12 … 2^−4), so the Poisson
//!   law is slightly too wide and its small tails are *conservative* (too large). Measured
//!   against the exact recurrence at n = 2^12 (`tests/battery_structure.rs`): |Δ ln p| ≤ 0.23
//!   for every tail above 1e-12 at the edge of the regime (n/k = 2^−8; 0.18 at the 1e-10
//!   point, i.e. p within a factor 1.2), ≤ 0.08 at n/k = 2^−10; below a tail of 0.01 Poisson
//!   is always the larger.
//!   TestU01's SmallCrush collision test (n = 5·10^6, k = 2^32: E C = 2909.25) is in this
//!   regime (n/k = 1.2·10^−3).
//!
//! Other parameters (dense and too large for the exact recurrence) are refused.
//! **p-value**: [`crate::stats::discrete`]'s convention, P(C ≥ c) and P(C ≤ c), both tails judged.
//! Memory: a bitset of k bits when that is no larger than twice the points themselves (or
//! 4 MiB), else the n cell numbers, sorted — 4·n bytes for k ≤ 2^32 (as u32), else 8·n.
//!
//! # `birthday-spacings` (Marsaglia 1985; L'Ecuyer & Simard 2001, TestU01's `smarsa_BirthdaySpacings`)
//! **Defect detected**: lattice structure — an LCG's points are a lattice, so the gaps between
//! sorted cell numbers take far too few distinct values. This is what exposes MINSTD and RANDU
//! in SmallCrush (n = 5·10^6, d = 2^30, t = 2: λ ≈ 27.1, MINSTD shows millions).
//! **Statistic**: sort the n cell numbers I_(1) ≤ … ≤ I_(n), take the n − 1 spacings
//! I_(j+1) − I_(j), sort them, and count Y = the number of spacings equal to the previous one in
//! sorted order. **Null**: Y is approximately Poisson with λ = n³/(4k). **Validity** (TestU01's
//! restriction for one replication): 8λ ≤ k^(1/4) or 4n ≤ k^(5/12); other parameters are refused.
//! The approximation error is O(n/k) and O(λ²/k^(1/4))-type terms; its calibration is tested
//! (P(p ≤ α) ≤ α within binomial error, `tests/battery_structure.rs`) at λ = 1 and λ = 16.
//! **p-value**: Poisson both tails, P(Y ≥ y) and P(Y ≤ y) (conservative).
//! Cost: two sorts of n keys in place (8·n bytes). The standard library's unstable sort
//! (pattern-defeating quicksort) measured faster here than LSD radix sorts with 8- to 16-bit
//! digits and than MSD bucket sorts (memory-bound: 5·10^6 keys in about 100 ms against 200 ms
//! for the best LSD radix, on a loaded 2-core machine), so it is used.
//!
//! References: Knuth, *The Art of Computer Programming* vol. 2, 3rd ed., §3.3.2 I and J;
//! G. Marsaglia, "A current view of random number generators" (1985); P. L'Ecuyer and
//! R. Simard, "On the performance of birthday spacings tests with certain families of random
//! number generators", *Math. Comput. Simul.* 55 (2001); the TestU01 user's guide (`smultin`,
//! `smarsa`).

use super::api::{Check, CheckInfo, CheckInput, SceneRole, boxed};
use super::bits::{Bits, field_or_skip};
use super::params::CheckParams;
use crate::generator::draw::{Drawn, stream_words};
use crate::generator::{BATCH, Generator};
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::PValue;
use crate::stats::discrete::poisson_pvalue;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[
    CheckInfo {
        id: "collision",
        description: "collision test: n points in d^t cells, number of collisions against the \
                      exact occupancy law (small n) or Poisson (sparse); both tails",
        params: "n=N (points; default 2^20), d=2^s (cells per coordinate; default 2^16), \
                 t=T (dimension; default 2), r=R (leading bits dropped; default 0)",
        build: |p| boxed(CollisionCheck::from_params(p)),
        scene: SceneRole::Planned,
    },
    CheckInfo {
        id: "birthday-spacings",
        description: "birthday spacings: equal gaps between sorted cell numbers of n points in \
                      d^t cells, Poisson with λ = n³/(4k); exposes LCG lattices (MINSTD, RANDU)",
        params: "n=N (points; default 2^21), d=2^s (default 2^30), t=T (default 2), \
                 r=R (leading bits dropped; default 0)",
        build: |p| boxed(BirthdaySpacingsCheck::from_params(p)),
        scene: SceneRole::Planned,
    },
];

// ---------------------------------------------------------------------------------------------
// Parameters shared by both checks.

/// Points, cells and bits of a check on points in d^t cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellParams {
    /// Number of points.
    pub n: u64,
    /// Bits per coordinate: d = 2^s.
    pub s: u32,
    /// Dimension.
    pub t: u32,
    /// Leading bits of each word dropped.
    pub r: u32,
}

/// The most points either check accepts (memory 8·n bytes for the sort).
pub const MAX_POINTS: u64 = 1 << 28;

impl CellParams {
    fn from_params(p: &CheckParams, what: &str, n: u64, d: u64) -> Result<Self> {
        let n = p.u64_or("n", n)?;
        let d = p.u128_or("d", d as u128)?;
        let t = p.u64_or("t", 2)?;
        let r = p.u64_or("r", 0)?;
        p.finish()?;
        if !(2..=MAX_POINTS).contains(&n) {
            return Err(Error::invalid(
                format!("{what}: n"),
                format!("must be in 2..=2^28 points, got {n}"),
            ));
        }
        if d < 2 || !d.is_power_of_two() {
            return Err(Error::invalid(
                format!("{what}: d"),
                format!("must be a power of two ≥ 2 (cells per coordinate), got {d}"),
            ));
        }
        let s = d.trailing_zeros();
        if t == 0 || t * s as u64 > 64 {
            return Err(Error::invalid(
                format!("{what}: t"),
                format!(
                    "need 1 ≤ t and t·log2(d) ≤ 64 (cell numbers in 64 bits), got t = {t}, d = 2^{s}"
                ),
            ));
        }
        if r >= 64 {
            return Err(Error::invalid(
                format!("{what}: r"),
                format!("must be below 64, got {r}"),
            ));
        }
        Ok(CellParams {
            n,
            s,
            t: t as u32,
            r: r as u32,
        })
    }

    /// log2 of the number of cells k.
    pub fn cells_log2(&self) -> u32 {
        self.s * self.t
    }

    /// k as an `f64` (exact: a power of two).
    pub fn cells(&self) -> f64 {
        2f64.powi(self.cells_log2() as i32)
    }

    /// Words consumed: n·t.
    pub fn words(&self) -> u64 {
        self.n * self.t as u64
    }

    fn record(&self, m: &mut BTreeMap<String, serde_json::Value>) {
        m.insert("n".into(), serde_json::json!(self.n));
        m.insert("d".into(), serde_json::json!(format!("2^{}", self.s)));
        m.insert("t".into(), serde_json::json!(self.t));
        m.insert("r".into(), serde_json::json!(self.r));
    }
}

/// Draws n points and hands each cell number to `sink`; a short stream is reported as such.
fn draw_cells(
    g: &mut dyn Generator,
    cp: &CellParams,
    picker: Bits,
    mut sink: impl FnMut(u64),
) -> Result<Drawn> {
    let (t, s) = (cp.t, cp.s);
    let mut ys = vec![0u64; BATCH];
    let mut cur = 0u64;
    let mut pos = 0u32;
    let drawn = stream_words(g, cp.words(), |batch| {
        picker.pick_into(batch, &mut ys);
        for &y in &ys[..batch.len()] {
            // pos > 0 only when t ≥ 2, so s ≤ 32 and the shift is in range.
            cur = if pos == 0 { y } else { (cur << s) | y };
            pos += 1;
            if pos == t {
                sink(cur);
                cur = 0;
                pos = 0;
            }
        }
    })?;
    Ok(drawn)
}

// ---------------------------------------------------------------------------------------------
// The collision distribution.

/// Largest estimated work (cell updates) for the exact recurrence: about 40 ms in release.
pub const COLLISION_EXACT_WORK: f64 = 4e7;

/// Largest load n/k for the Poisson approximation (see the module docs for its error).
pub const COLLISION_POISSON_MAX_LOAD: f64 = 1.0 / 256.0;

/// Below this a probability in the recurrence is dropped from the window.
const EXACT_TINY: f64 = 1e-300;

/// E C = n − k + k(1 − 1/k)^n, the exact mean number of collisions of n balls in k cells.
/// For n ≤ k by its alternating series Σ_{j≥2} (−1)^j C(n, j)/k^(j−1) (terms shrink by at
/// least 3 each step; no cancellation), else by the closed form. Relative error ~1e-15.
pub fn collision_mean(n: u64, k: f64) -> f64 {
    let nf = n as f64;
    if n < 2 {
        return 0.0;
    }
    if nf <= k {
        let mut term = nf * (nf - 1.0) / (2.0 * k);
        let mut sum = term;
        let mut j = 2.0;
        while term.abs() > 1e-17 * sum.abs() && j < nf {
            term = -term * (nf - j) / ((j + 1.0) * k);
            sum += term;
            j += 1.0;
        }
        sum
    } else {
        nf - k * (-(nf * (-1.0 / k).ln_1p()).exp_m1())
    }
}

/// How the collision p-value is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CollisionMethod {
    /// Knuth's exact occupancy recurrence.
    Exact,
    /// Poisson with the exact mean (sparse regime).
    Poisson,
}

impl CollisionMethod {
    /// A label for reports.
    pub fn label(&self) -> &'static str {
        match self {
            CollisionMethod::Exact => "exact (Knuth's occupancy recurrence)",
            CollisionMethod::Poisson => "Poisson with the exact mean (sparse regime)",
        }
    }
}

/// The estimated cost of [`collision_distribution`] in cell updates.
pub fn collision_exact_work(n: u64, k: f64) -> f64 {
    n as f64 * (77.0 * (collision_mean(n, k) + 1.0).sqrt() + 10.0)
}

/// The method the collision check uses for n points in k cells, or `None` when neither is
/// valid (dense and too costly to compute exactly).
pub fn collision_method(n: u64, k: f64) -> Option<CollisionMethod> {
    if collision_exact_work(n, k) <= COLLISION_EXACT_WORK {
        Some(CollisionMethod::Exact)
    } else if n as f64 <= COLLISION_POISSON_MAX_LOAD * k {
        Some(CollisionMethod::Poisson)
    } else {
        None
    }
}

/// The exact distribution of the number of collisions C: `pmf[i]` = P(C = `first` + i).
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionDistribution {
    /// The smallest C in the table.
    pub first: u64,
    /// Probabilities (values below 1e-300 at the ends are dropped).
    pub pmf: Vec<f64>,
}

impl CollisionDistribution {
    /// (ln P(C ≥ c), ln P(C ≤ c)), each summed directly; `None` for a side whose tail lies
    /// beyond the table (below ~1e-290).
    pub fn ln_tails(&self, c: u64) -> (Option<f64>, Option<f64>) {
        let last = self.first + self.pmf.len() as u64 - 1;
        let upper = if c <= self.first {
            Some(0.0)
        } else if c > last {
            None
        } else {
            let i = (c - self.first) as usize;
            Some(self.pmf[i..].iter().rev().sum::<f64>().ln())
        };
        let lower = if c >= last {
            Some(0.0)
        } else if c < self.first {
            None
        } else {
            let i = (c - self.first) as usize;
            Some(self.pmf[..=i].iter().sum::<f64>().ln())
        };
        (upper, lower)
    }
}

/// The exact law of C for n balls in k cells by Knuth's recurrence on the number of occupied
/// cells (see the module docs); cost ≈ [`collision_exact_work`]. Accuracy: ~n·1e-16 relative.
pub fn collision_distribution(n: u64, k: f64) -> CollisionDistribution {
    if n == 0 {
        return CollisionDistribution {
            first: 0,
            pmf: vec![1.0],
        };
    }
    let n_us = n as usize;
    let inv_k = 1.0 / k;
    // a[j] = P(j cells occupied), j = 0..=n, non-zero only on lo..=hi.
    let mut a = vec![0f64; n_us + 2];
    a[1] = 1.0;
    let (mut lo, mut hi) = (1usize, 1usize);
    for _ball in 2..=n {
        let top = (hi + 1).min(k as usize).max(hi);
        // Downwards, so a[j − 1] is still the previous ball's value; a[lo − 1] is 0.
        for j in (lo..=top).rev() {
            a[j] = a[j] * (j as f64 * inv_k) + a[j - 1] * (1.0 - (j - 1) as f64 * inv_k);
        }
        hi = top;
        while a[lo] < EXACT_TINY && lo < hi {
            a[lo] = 0.0;
            lo += 1;
        }
        while a[hi] < EXACT_TINY && hi > lo {
            a[hi] = 0.0;
            hi -= 1;
        }
    }
    // C = n − j: j = hi gives the smallest C.
    let pmf: Vec<f64> = (lo..=hi).rev().map(|j| a[j]).collect();
    CollisionDistribution {
        first: n - hi as u64,
        pmf,
    }
}

/// The p-value of c collisions of n balls in k cells, with the method used, and a note when
/// the exact table had to be extended by the Poisson tail.
pub fn collision_pvalue(
    n: u64,
    k: f64,
    c: u64,
) -> Result<(PValue, CollisionMethod, Option<String>)> {
    let mean = collision_mean(n, k);
    match collision_method(n, k) {
        Some(CollisionMethod::Exact) => {
            let dist = collision_distribution(n, k);
            let (up, low) = dist.ln_tails(c);
            let pois = poisson_pvalue(mean, c)?;
            let note = (up.is_none() || low.is_none()).then(|| {
                "the observed count lies beyond the exact table (p < 1e-290): its tail is the \
                 Poisson magnitude"
                    .to_string()
            });
            let p = PValue::from_discrete_tails(
                up.unwrap_or(pois.ln_p()),
                low.unwrap_or(pois.ln_one_minus_p()),
            );
            Ok((p, CollisionMethod::Exact, note))
        }
        Some(CollisionMethod::Poisson) => {
            Ok((poisson_pvalue(mean, c)?, CollisionMethod::Poisson, None))
        }
        None => Err(collision_regime_error(n, k)),
    }
}

fn collision_regime_error(n: u64, k: f64) -> Error {
    Error::invalid(
        "collision: n, d, t",
        format!(
            "n = {n} points in k = {k:e} cells: load n/k = {:.3e} is too dense for the Poisson \
             law (needs ≤ 1/256) and too large for the exact recurrence; use fewer points \
             or more cells",
            n as f64 / k
        ),
    )
}

// ---------------------------------------------------------------------------------------------
// The collision check.

/// The collision test (see the module docs).
#[derive(Debug, Clone)]
pub struct CollisionCheck {
    /// Points, cells, bits.
    pub cells: CellParams,
}

impl CollisionCheck {
    /// From `n=…,d=2^s,t=…,r=…`; refuses parameters where no valid null law is available.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let cells = CellParams::from_params(p, "collision", 1 << 20, 1 << 16)?;
        // Refuse now, not after drawing, when no valid null law exists.
        if collision_method(cells.n, cells.cells()).is_none() {
            return Err(collision_regime_error(cells.n, cells.cells()));
        }
        Ok(CollisionCheck { cells })
    }
}

/// Counts collisions among cell numbers by a bitset over the cells.
struct BitsetCounter {
    bits: Vec<u64>,
    collisions: u64,
}

impl Check for CollisionCheck {
    fn id(&self) -> &'static str {
        "collision"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        self.cells.record(&mut m);
        m
    }

    fn cost_per_word(&self) -> u64 {
        16
    }

    fn words_needed(&self) -> u64 {
        self.cells.words()
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let cp = self.cells;
        let k = cp.cells();
        let kbits = cp.cells_log2();
        // A bitset when it is no bigger than the sort's two arrays (or 4 MiB).
        let bitset_words = if kbits >= 6 { 1u64 << (kbits - 6) } else { 1 };
        let use_bitset = kbits < 64 && bitset_words <= (2 * cp.n).max(1 << 19);
        let picker = match field_or_skip(input.generator, cp.r, cp.s, "collision") {
            Ok(p) => p,
            Err(skipped) => return Ok(*skipped),
        };
        let (drawn, collisions) = if use_bitset {
            let mut bc = BitsetCounter {
                bits: vec![0u64; bitset_words as usize],
                collisions: 0,
            };
            let drawn = draw_cells(input.generator, &cp, picker, |c| {
                let w = &mut bc.bits[(c >> 6) as usize];
                let b = 1u64 << (c & 63);
                bc.collisions += (*w & b != 0) as u64;
                *w |= b;
            })?;
            (drawn, bc.collisions)
        } else if kbits <= 32 {
            // Cell numbers below 2^32 sort as u32: half the memory (SmallCrush's n = 5·10^6,
            // k = 2^32: 20 MB, not 40) and half the memory traffic, which two shards running
            // at once share, for the same count of equal neighbours.
            let mut cells = Vec::with_capacity(cp.n as usize);
            let drawn = draw_cells(input.generator, &cp, picker, |c| cells.push(c as u32))?;
            (drawn, equal_neighbours(&mut cells))
        } else {
            let mut cells = Vec::with_capacity(cp.n as usize);
            let drawn = draw_cells(input.generator, &cp, picker, |c| cells.push(c))?;
            (drawn, equal_neighbours(&mut cells))
        };
        if let Some(o) = drawn.not_run_outcome() {
            return Ok(o);
        }
        let (p, method, note) = collision_pvalue(cp.n, k, collisions)?;
        let mean = collision_mean(cp.n, k);
        let mut o = Outcome::new(Verdict::Pass)
            .figure("collisions", collisions)
            .figure("expected", mean)
            .figure("lambda_n2_over_2k", (cp.n as f64).powi(2) / (2.0 * k))
            .figure("cells_log2", kbits)
            .figure("load", cp.n as f64 / k)
            .figure("method", method.label())
            .figure("bits", picker.describe_field())
            .with_p(p, &input.bands);
        o.statistic = Some(Statistic {
            name: "collisions".into(),
            value: collisions as f64,
        });
        o.samples = cp.words();
        if let Some(n) = note {
            o = o.note(n);
        }
        Ok(o)
    }
}

// ---------------------------------------------------------------------------------------------
// Birthday spacings.

/// λ = n³/(4k), the Poisson mean of the birthday-spacings count.
pub fn birthday_lambda(n: u64, k: f64) -> f64 {
    (n as f64).powi(3) / (4.0 * k)
}

/// Whether the Poisson approximation is accepted (TestU01's restriction for N = 1):
/// 8λ ≤ k^(1/4) or 4n ≤ k^(5/12).
pub fn birthday_valid(n: u64, k: f64) -> bool {
    8.0 * birthday_lambda(n, k) <= k.powf(0.25) || 4.0 * n as f64 <= k.powf(5.0 / 12.0)
}

/// The number of values equal to their predecessor once `cells` is sorted (in place): the
/// collisions among the cell numbers.
fn equal_neighbours<T: Ord>(cells: &mut [T]) -> u64 {
    cells.sort_unstable();
    cells.windows(2).filter(|w| w[0] == w[1]).count() as u64
}

/// Y, the number of equal spacings, of cell numbers `cells` (any order; sorted in place, then
/// overwritten by the sorted spacings): sorts, takes the n − 1 spacings I_(j+1) − I_(j) in
/// place, sorts those, counts equal neighbours.
pub fn spacing_collisions(cells: &mut Vec<u64>) -> u64 {
    if cells.len() < 3 {
        return 0;
    }
    cells.sort_unstable();
    for j in 0..cells.len() - 1 {
        cells[j] = cells[j + 1] - cells[j];
    }
    cells.pop();
    cells.sort_unstable();
    cells.windows(2).filter(|w| w[0] == w[1]).count() as u64
}

/// The birthday-spacings test (see the module docs).
#[derive(Debug, Clone)]
pub struct BirthdaySpacingsCheck {
    /// Points, cells, bits.
    pub cells: CellParams,
}

impl BirthdaySpacingsCheck {
    /// From `n=…,d=2^s,t=…,r=…`; refuses parameters outside the Poisson regime.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let cells = CellParams::from_params(p, "birthday-spacings", 1 << 21, 1 << 30)?;
        let (n, k) = (cells.n, cells.cells());
        if !birthday_valid(n, k) {
            return Err(Error::invalid(
                "birthday-spacings: n, d, t",
                format!(
                    "λ = n³/(4k) = {:.4e} for n = {n}, k = 2^{}: the Poisson law needs \
                     8λ ≤ k^(1/4) = {:.4e} or 4n ≤ k^(5/12) = {:.4e}; use fewer points or more cells",
                    birthday_lambda(n, k),
                    cells.cells_log2(),
                    k.powf(0.25),
                    k.powf(5.0 / 12.0)
                ),
            ));
        }
        Ok(BirthdaySpacingsCheck { cells })
    }
}

impl Check for BirthdaySpacingsCheck {
    fn id(&self) -> &'static str {
        "birthday-spacings"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        self.cells.record(&mut m);
        m
    }

    fn cost_per_word(&self) -> u64 {
        25
    }

    fn words_needed(&self) -> u64 {
        self.cells.words()
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let cp = self.cells;
        let k = cp.cells();
        let picker = match field_or_skip(input.generator, cp.r, cp.s, "birthday-spacings") {
            Ok(p) => p,
            Err(skipped) => return Ok(*skipped),
        };
        let mut cells = Vec::with_capacity(cp.n as usize);
        let drawn = draw_cells(input.generator, &cp, picker, |c| cells.push(c))?;
        if let Some(o) = drawn.not_run_outcome() {
            return Ok(o);
        }
        let y = spacing_collisions(&mut cells);
        let lambda = birthday_lambda(cp.n, k);
        let p = poisson_pvalue(lambda, y)?;
        let mut o = Outcome::new(Verdict::Pass)
            .figure("equal_spacings", y)
            .figure("lambda", lambda)
            .figure("cells_log2", cp.cells_log2())
            .figure("bits", picker.describe_field())
            .with_p(p, &input.bands);
        o.statistic = Some(Statistic {
            name: "Y".into(),
            value: y as f64,
        });
        o.samples = cp.words();
        Ok(o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cell numbers below 2^32 counted as u32 give the u64 count: values repeated 1, 2 and 3
    /// times over, in any order, with 2^32 − 1 at the top, make 0 + 1 + 2 collisions.
    #[test]
    fn collisions_count_the_same_as_u32_and_u64() {
        let top = u32::MAX as u64;
        let cells = [top, 7, 9, 7, top, 0, top];
        let mut wide = cells.to_vec();
        let mut narrow: Vec<u32> = cells.iter().map(|&c| c as u32).collect();
        assert_eq!(equal_neighbours(&mut wide), 3);
        assert_eq!(equal_neighbours(&mut narrow), 3);
    }

    #[test]
    fn mean_series_matches_closed_form() {
        // Where the closed form does not cancel badly (n/k = 1/4), both agree.
        let (n, k) = (1u64 << 10, 4096.0f64);
        let closed = n as f64 - k * (-(n as f64 * (-1.0 / k).ln_1p()).exp_m1());
        assert!((collision_mean(n, k) - closed).abs() < 1e-10 * closed);
        // SmallCrush's collision test: expected 2909.25 (TestU01 documentation, reference md).
        assert!((collision_mean(5_000_000, 2f64.powi(32)) - 2909.2534).abs() < 1e-3);
    }

    #[test]
    fn spacing_collisions_by_hand() {
        // cells 0, 3, 6, 7, 10: spacings 3, 3, 1, 3 → sorted 1, 3, 3, 3 → Y = 2.
        let mut c = vec![10, 0, 7, 3, 6];
        assert_eq!(spacing_collisions(&mut c), 2);
    }
}
