//! The Kolmogorov–Smirnov test of uniforms.
//!
//! **Defect detected**: a distribution of u that is not uniform on [0, 1) — a bias, a gap in
//! the range, a mapping error — and a sample too close to uniform (a short period whose
//! whole cycle is drawn makes the empirical cdf hug the diagonal).
//!
//! **Statistic**: n uniforms u_r = frac(2^r·u) (the bits after the first r, see
//! [`super::bits::Bits`]); D_n = sup |F_n(x) − x|, with D_n^+ and D_n^− in the figures
//! ([`crate::stats::ecdf::ks_statistics_sorted`]).
//!
//! **Null distribution**: the exact finite-n distribution of D_n, both tails:
//! [`crate::stats::ks::pvalue`] (≤ ~1e-12 relative; see that module for the regimes). The
//! words are discrete (a w-bit generator gives multiples of 2^−w): the continuous null is
//! then exact to O(n·2^−w) in D, negligible for w − r ≥ 30 at the sizes allowed here.
//!
//! **Cost and memory**: no sort. Each uniform falls in one of n cells of width 1/n, which
//! keep their count, smallest and largest key (24n bytes; n ≤ 2^24); D_n^± follow exactly
//! from those ([`statistics`]). One pass, O(n) time whatever the input.
//! The exact p-value costs up to ~0.6 s at n = 10^5 in the body (Durbin/recursion); above
//! n = 10^5 the Pelz–Good expansion is used and costs microseconds — prefer n ≤ 10^4 or
//! n > 10^5.
//!
//! Reference: Knuth, TAOCP vol. 2, §3.3.1 B; Marsaglia, Tsang & Wang (2003); Simard &
//! L'Ecuyer (2011).

use super::api::{Check, CheckInfo, CheckInput, SceneRole, boxed};
use super::bits::{Bits, KeyStream};
use super::chi_square::{r_param, reps_param, short};
use super::params::CheckParams;
use super::second_level::{self, Step};
use crate::generator::BATCH;
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::{ecdf, ks};
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "ks-uniform",
    description: "Kolmogorov–Smirnov test of n uniforms (D_n, D_n^+, D_n^-), exact finite-n \
                  p-value",
    params: "n=N (uniforms; default 2^20, at most 2^24), r=R (leading bits dropped; default \
             0), N=REPS",
    build: |p| boxed(KsCheck::from_params(p)),
    scene: SceneRole::Planned,
}];

/// Largest sample (the keys are held in memory).
pub const MAX_N: u64 = 1 << 24;

/// The KS test of uniforms.
#[derive(Debug, Clone)]
pub struct KsCheck {
    /// Uniforms per replication.
    pub n: u64,
    /// Leading bits dropped.
    pub r: u64,
    /// Replications.
    pub reps: u64,
}

impl KsCheck {
    /// From `n`, `r`, `N`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let n = p.u64_or("n", 1 << 20)?;
        let r = r_param(p, "ks-uniform")?;
        let reps = reps_param(p)?;
        p.finish()?;
        if !(1..=MAX_N).contains(&n) {
            return Err(Error::invalid(
                "ks-uniform: n",
                format!("must be in 1..=2^24, got {n}"),
            ));
        }
        Ok(KsCheck { n, r, reps })
    }

    fn once(&self, s: &mut KeyStream<'_>, cells: &mut [Cell]) -> Result<Step> {
        cells.fill(Cell::EMPTY);
        let start = s.drawn();
        let keys = s.keys();
        let (n, bits) = (self.n as u128, keys.key_bits);
        let mut left = self.n;
        while left > 0 {
            let want = left.min(BATCH as u64);
            let batch = s.next(want)?;
            let got = batch.len() as u64;
            for &k in batch {
                let c = &mut cells[((k as u128 * n) >> bits) as usize];
                c.count += 1;
                c.min = c.min.min(k);
                c.max = c.max.max(k);
            }
            left -= got;
            if got < want {
                return Ok(short(self.n, s.drawn() - start));
            }
        }
        let st = statistics(cells, &keys, self.n);
        let p = ks::pvalue(self.n, st.d.clamp(0.0, 1.0))?;
        let mut o = Outcome::new(Verdict::Info)
            .figure("D", st.d)
            .figure("D_plus", st.d_plus)
            .figure("D_minus", st.d_minus)
            .figure("sqrt_n_D", st.d * (self.n as f64).sqrt())
            .figure("bits", keys.describe(1 << (keys.width - keys.r).min(63)));
        o.statistic = Some(Statistic {
            name: "D_n".into(),
            value: st.d,
        });
        o.p_value = Some(p);
        o.samples = s.drawn() - start;
        Ok(Step::Done {
            outcome: o,
            df: None,
        })
    }
}

/// One of the n cells [b/n, (b+1)/n) of the unit interval: how many keys fell in it and the
/// smallest and largest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cell {
    /// Smallest key (u64::MAX when empty).
    pub min: u64,
    /// Largest key.
    pub max: u64,
    /// Keys in the cell.
    pub count: u32,
}

impl Cell {
    /// No keys yet.
    pub const EMPTY: Cell = Cell {
        min: u64::MAX,
        max: 0,
        count: 0,
    };
}

/// D_n, D_n^+, D_n^− from the n cells of width 1/n, without sorting.
///
/// Within a cell the sorted values v₁ ≤ … ≤ v_c are less than 1/n apart, so with C values in
/// the cells before, the candidates (C + j)/n − v_j of D^+ increase with j and those
/// v_j − (C + j − 1)/n of D^− decrease: the cell's contributions are (C + c)/n − v_c and
/// v₁ − C/n, from its largest and smallest value only. Exact (the same as sorting, up to the
/// rounding of the uniforms; keys wider than 53 bits are rounded down to 53, which moves D by
/// at most 2^−53).
pub fn statistics(cells: &[Cell], keys: &Bits, n: u64) -> ecdf::KsStatistics {
    let nf = n as f64;
    let (mut dp, mut dm) = (0.0f64, 0.0f64);
    let mut cum = 0u64;
    for c in cells.iter().filter(|c| c.count > 0) {
        dm = dm.max(keys.uniform(c.min) - cum as f64 / nf);
        cum += c.count as u64;
        dp = dp.max(cum as f64 / nf - keys.uniform(c.max));
    }
    ecdf::KsStatistics {
        n,
        d: dp.max(dm),
        d_plus: dp,
        d_minus: dm,
    }
}

impl Check for KsCheck {
    fn id(&self) -> &'static str {
        "ks-uniform"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), self.n.into());
        m.insert("r".into(), self.r.into());
        m.insert("N".into(), self.reps.into());
        m
    }

    fn cost_per_word(&self) -> u64 {
        34
    }

    fn words_needed(&self) -> u64 {
        self.n.saturating_mul(self.reps)
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        // Enough distinct values that the grid does not move D ([`continuous_values`]).
        let values = super::bits::continuous_values(self.n);
        let keys = match Bits::fraction(&*input.generator, self.r, values) {
            Ok(k) => k,
            Err(reason) => return Ok(Outcome::skipped(reason)),
        };
        let mut s = KeyStream::new(input.generator, keys);
        let mut cells = vec![Cell::EMPTY; self.n as usize];
        second_level::run_replicated(self.reps, &input.bands, |_| self.once(&mut s, &mut cells))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generator::Seed;
    use crate::spec::GeneratorSpec;

    #[test]
    fn cells_give_the_sorted_statistics() {
        // Against the sorting implementation, on uniforms and on clumped keys, at several
        // widths (32-bit words, 64-bit words, MINSTD's double path) and sizes.
        for (spec, n) in [
            ("pcg32", 1000u64),
            ("splitmix64", 777),
            ("minstd", 4096),
            ("randu", 50),
        ] {
            let s = GeneratorSpec::parse(spec).unwrap();
            let mut g = s.build(Seed::Derived(3)).unwrap();
            let keys = super::super::bits::Bits::fraction(g.as_ref(), 0, 2).unwrap();
            let mut words = vec![0u64; n as usize];
            g.fill_words(&mut words);
            for clump in [false, true] {
                let mut k = vec![0u64; n as usize];
                keys.pick_into(&words, &mut k);
                if clump {
                    // Squeeze the keys into the bottom tenth: D near 0.9, many per cell.
                    k.iter_mut().for_each(|x| *x /= 10);
                }
                let mut cells = vec![Cell::EMPTY; n as usize];
                for &x in &k {
                    let c = &mut cells[((x as u128 * n as u128) >> keys.key_bits) as usize];
                    c.count += 1;
                    c.min = c.min.min(x);
                    c.max = c.max.max(x);
                }
                let got = statistics(&cells, &keys, n);
                let mut u: Vec<f64> = k.iter().map(|&x| keys.uniform(x)).collect();
                let want = ecdf::ks_statistics(&mut u).unwrap();
                for (a, b) in [(got.d_plus, want.d_plus), (got.d_minus, want.d_minus)] {
                    assert!((a - b).abs() < 1e-15, "{spec} {clump}: {a} vs {b}");
                }
            }
        }
    }
}
