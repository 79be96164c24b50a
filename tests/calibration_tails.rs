//! Tails of the null at the `standard` profile's sizes: the false-alarm rate of every p-valued
//! check of `standard` at the suspect band (a smaller tail ≤ 1e-3, which the bands promise
//! happens with probability at most 2·10^-3).
//!
//! One `standard` run costs about 5 s of CPU on PCG32, so 10^4 replications through a
//! generator (14 h) are out of reach for most checks. Each check is measured the cheapest
//! exact way:
//! * **the statistic's null law, sampled directly** — the chi-square checks whose counts are
//!   exactly multinomial under the null (`frequency`, non-overlapping `serial`, `gap`,
//!   `poker`, `coupon`, `max-of-t`, `permutation`, `matrix-rank`): count vectors are drawn
//!   from multinomial(n; the check's own cell probabilities) by conditional binomials (BTPE,
//!   exact), and judged by the check's own statistic and p-value functions. This replaces
//!   the n words of a replication by one binomial variate per cell, and it is the exact law
//!   of the counts, so what is measured is the error of the chi-square approximation in the
//!   tail, which is what the band rests on. A view (`fold=…`) changes which words are read,
//!   not their null law, so a viewed check is measured as its inner check.
//! * **the statistic's exact law, summed** — `birthday-spacings` (its Poisson law),
//!   `collision` (Knuth's exact occupancy law, which the Poisson p-value approximates), and
//!   `linear-complexity` (Rueppel's law; the rate at N = 2^15 is asserted in
//!   `calibration.rs` and does not depend on the bit or the view).
//! * **replication through a generator** (PCG32, seeds derived as in `calibration.rs`) —
//!   `ks-uniform` (its p-value is near-exact: the finite-n KS law, four replications
//!   combined by Anderson–Darling) and `birthday-spacings` at n = 2^18 (the law it assumes is only
//!   approximately Poisson), a few thousand runs each.
//! * **not measured at `standard`'s sizes**: `serial-overlapping` (Good's statistic has no
//!   exact law and a run costs 0.12 s; at `smoke`'s size 10^4 runs are in `calibration.rs`),
//!   `sampler-chi2` (numerically integrated cells); `sampler-ks` is exact by construction
//!   (exact finite-n KS per marginal, combined by a rule whose null law is uniform:
//!   `calibration.rs`).
//!
//! Every measured rate comes with its one-sided 95 % Clopper–Pearson upper bound; a check
//! fails the test when its alarm count is improbably high for the promised 2·10^-3
//! (P(K ≥ k | R, 2·10^-3) < 10^-3, a false-alarm rate of 10^-3 per row). The default
//! version samples the multinomial laws with at most 10^4 cells 2000 times each (600 above
//! 2000 cells) and sums the Poisson laws: a few seconds. The full version, three `#[ignore]`
//! tests (10^4 draws of every multinomial law, the exact occupancy laws, the PCG32
//! replications; about 5 min of CPU in all:
//! `cargo test --release --test tests calibration_tails -- --ignored --nocapture
//! --test-threads 1`), prints the table quoted in the README.

use rand_core::SeedableRng;
use rand_distr::{Binomial, Distribution};
use rand_pcg::Pcg64;
use rayon::prelude::*;
use rngharness::check::chi_square::{FrequencyCheck, pearson, pearson_pvalue};
use rngharness::check::classic::{ClassicCheck, Kind};
use rngharness::check::collision::{
    BirthdaySpacingsCheck, CollisionCheck, birthday_lambda, collision_distribution, collision_mean,
    collision_pvalue,
};
use rngharness::check::linear::MatrixRankCheck;
use rngharness::check::params::CheckParams;
use rngharness::check::serial::SerialCheck;
use rngharness::check::{self, Check, CheckInput, NoProgress};
use rngharness::generator::Seed;
use rngharness::profile::{Profile, ProfileCheck};
use rngharness::spec::GeneratorSpec;
use rngharness::stats::{Bands, PValue, discrete};
use std::collections::BTreeMap;

/// The suspect band: a check alarms when its smaller tail is at most this.
const SUSPECT_TAIL: f64 = 1e-3;
/// The rate the bands promise at the suspect band (both tails).
const PROMISED: f64 = 2.0 * SUSPECT_TAIL;
/// A row fails when P(K ≥ k | R, PROMISED) is below this.
const RATE_LEVEL: f64 = 1e-3;

/// Whether a p-value alarms at the suspect band.
fn alarms(p: &PValue) -> bool {
    p.ln_min_tail() <= SUSPECT_TAIL.ln()
}

/// The one-sided 95 % Clopper–Pearson upper bound on a rate from k alarms in r trials:
/// the p with P(K ≤ k | r, p) = 0.05, by bisection (to 1e-4 relative).
fn upper_bound(k: u64, r: u64) -> f64 {
    let (mut lo, mut hi) = (k as f64 / r as f64, 1.0f64);
    while hi - lo > 1e-4 * hi {
        let mid = 0.5 * (lo + hi);
        let cdf = discrete::binomial_pvalue(r, mid, k).unwrap().one_minus_p();
        if cdf > 0.05 { lo = mid } else { hi = mid }
    }
    hi
}

/// P(K ≥ k) for k alarms in r trials at the promised rate.
fn excess_tail(k: u64, r: u64) -> f64 {
    discrete::binomial_pvalue(r, PROMISED, k).unwrap().p()
}

/// A profile entry's parameters as the registry sees them, without the view (a view changes
/// the words read, not their null law).
fn params_of(c: &ProfileCheck) -> CheckParams {
    let values: BTreeMap<String, String> = c
        .params
        .iter()
        .filter(|(k, _)| k.as_str() != "view")
        .map(|(k, v)| {
            let s = match v {
                toml::Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            (k.clone(), s)
        })
        .collect();
    CheckParams::from_map(&c.id, values)
}

/// A profile entry's label: its id and parameters as written in the profile.
fn label_of(c: &ProfileCheck) -> String {
    let ps: Vec<String> = c
        .params
        .iter()
        .map(|(k, v)| match v {
            toml::Value::String(s) => format!("{k}={s}"),
            other => format!("{k}={other}"),
        })
        .collect();
    format!("{} {}", c.id, ps.join(","))
}

/// A check's own p-value of a vector of cell counts.
type CountsPValue = Box<dyn Fn(&[u64]) -> PValue + Sync>;

/// A check's null law as multinomial counts: n observations over cells with these
/// probabilities, and the check's own p-value of a count vector.
struct Multinomial {
    n: u64,
    probs: Vec<f64>,
    pvalue: CountsPValue,
}

/// The multinomial law of a `standard` entry, if its counts are multinomial under the null.
fn multinomial_law(c: &ProfileCheck) -> Option<Multinomial> {
    let p = params_of(c);
    let classic = |kind: Kind| {
        let ck = ClassicCheck::from_params(kind, &p).unwrap();
        let (n, probs) = (ck.n, ck.cell_probs().to_vec());
        let pv = probs.clone();
        Multinomial {
            n,
            probs,
            pvalue: Box::new(move |counts| pearson(counts, &pv, n).unwrap().2),
        }
    };
    Some(match c.id.as_str() {
        "frequency" => {
            let f = FrequencyCheck::from_params(&p).unwrap();
            let (n, d) = (f.n, f.d);
            Multinomial {
                n,
                probs: vec![1.0 / d as f64; d as usize],
                pvalue: Box::new(move |counts| {
                    let c32: Vec<u32> = counts.iter().map(|&c| c as u32).collect();
                    let (x, df) = f.statistic(&c32);
                    pearson_pvalue(df, x, n, d).unwrap()
                }),
            }
        }
        "serial" => {
            let s = SerialCheck::from_params(&p, false).unwrap();
            let cells = s.d.pow(s.t);
            let n = s.n;
            Multinomial {
                n,
                probs: vec![1.0 / cells as f64; cells as usize],
                pvalue: Box::new(move |counts| {
                    let c32: Vec<u32> = counts.iter().map(|&c| c as u32).collect();
                    let (x, df) = s.tuple_statistic(&c32);
                    pearson_pvalue(df, x, n, cells).unwrap()
                }),
            }
        }
        "gap" => classic(Kind::Gap),
        "poker" => classic(Kind::Poker),
        "coupon" => classic(Kind::Coupon),
        "max-of-t" => classic(Kind::MaxOfT),
        "permutation" => classic(Kind::Permutation),
        "matrix-rank" => {
            let m = MatrixRankCheck::from_params(&p).unwrap();
            assert!(
                m.uses_chi_square(),
                "{}: not the chi-square form",
                label_of(c)
            );
            let probs = m.cell_probs();
            Multinomial {
                n: m.n,
                probs,
                pvalue: Box::new(move |counts| m.chi_square(counts).unwrap().2),
            }
        }
        _ => return None,
    })
}

/// Multinomial(n; probs) counts into `out` by conditional binomials: cell i gets
/// Binomial(n left, p_i / mass left), the mass left taken from suffix sums (no drift).
fn multinomial(rng: &mut Pcg64, n: u64, probs: &[f64], suffix: &[f64], out: &mut [u64]) {
    let mut left = n;
    for i in 0..probs.len() {
        if i + 1 == probs.len() || left == 0 {
            out[i] = left;
            out[i + 1..].iter_mut().for_each(|c| *c = 0);
            return;
        }
        let q = (probs[i] / suffix[i]).clamp(0.0, 1.0);
        let c = Binomial::new(left, q).unwrap().sample(rng);
        out[i] = c;
        left -= c;
    }
}

/// Alarms in `reps` draws of the law's counts (fixed seeds from `salt`, in parallel chunks
/// of 50 draws, so the result does not depend on the number of threads).
fn law_alarms(law: &Multinomial, reps: u64, salt: u64) -> u64 {
    let k = law.probs.len();
    let mut suffix = vec![0.0; k];
    let mut acc = 0.0;
    for i in (0..k).rev() {
        acc += law.probs[i];
        suffix[i] = acc;
    }
    let chunk = 50u64;
    (0..reps.div_ceil(chunk))
        .into_par_iter()
        .map(|j| {
            let mut rng = Pcg64::seed_from_u64(salt.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ j);
            let mut counts = vec![0u64; k];
            (j * chunk..((j + 1) * chunk).min(reps))
                .filter(|_| {
                    multinomial(&mut rng, law.n, &law.probs, &suffix, &mut counts);
                    debug_assert_eq!(counts.iter().sum::<u64>(), law.n);
                    alarms(&(law.pvalue)(&counts))
                })
                .count() as u64
        })
        .sum()
}

/// One measured row.
struct Row {
    label: String,
    how: String,
    /// Alarms and trials (None for a rate summed from an exact law).
    count: Option<(u64, u64)>,
    rate: f64,
}

impl Row {
    fn replicated(label: String, how: &str, k: u64, r: u64) -> Row {
        Row {
            label,
            how: how.into(),
            count: Some((k, r)),
            rate: k as f64 / r as f64,
        }
    }

    /// The row, printed (rows are printed as they are measured, so a long run shows them).
    fn printed(self) -> Row {
        self.print();
        self
    }

    fn print(&self) {
        match self.count {
            Some((k, r)) => eprintln!(
                "{:<62} {:<26} {k:>4} / {r:<6} {:.2e}  ≤ {:.2e}  P(K≥k) {:.3}",
                self.label,
                self.how,
                self.rate,
                upper_bound(k, r),
                excess_tail(k, r)
            ),
            None => eprintln!(
                "{:<62} {:<26} {:>13} {:.3e}  (exact)",
                self.label, self.how, "", self.rate
            ),
        }
    }

    /// Too many alarms for the promised rate (or an exact rate above it).
    fn excessive(&self) -> bool {
        match self.count {
            Some((k, r)) => excess_tail(k, r) < RATE_LEVEL,
            None => self.rate > PROMISED * (1.0 + 1e-9),
        }
    }
}

fn standard() -> Profile {
    Profile::built_in("standard").unwrap()
}

/// Rows for every multinomial-law entry of `standard`, `reps` draws each.
fn multinomial_rows(reps: impl Fn(&Multinomial) -> u64) -> Vec<Row> {
    standard()
        .checks
        .iter()
        .enumerate()
        .filter_map(|(i, c)| {
            let law = multinomial_law(c)?;
            let r = reps(&law);
            let k = law_alarms(&law, r, 7000 + i as u64);
            Some(Row::replicated(label_of(c), "multinomial law", k, r).printed())
        })
        .collect()
}

/// Rows summed from exact laws: birthday spacings under Poisson(λ), collision under the exact
/// occupancy law when `occupancy` (else under its Poisson approximation, the check's own law).
fn exact_rows(occupancy: bool) -> Vec<Row> {
    let mut rows = Vec::new();
    for c in &standard().checks {
        let p = params_of(c);
        match c.id.as_str() {
            "birthday-spacings" => {
                let cp = BirthdaySpacingsCheck::from_params(&p).unwrap().cells;
                let lambda = birthday_lambda(cp.n, cp.cells());
                let mut pmf = (-lambda).exp();
                let mut rate = 0.0;
                for y in 0..(lambda * 10.0 + 100.0) as u64 {
                    if alarms(&discrete::poisson_pvalue(lambda, y).unwrap()) {
                        rate += pmf;
                    }
                    pmf *= lambda / (y + 1) as f64;
                }
                rows.push(
                    Row {
                        label: label_of(c),
                        how: format!("Poisson law, λ = {lambda:.2}"),
                        count: None,
                        rate,
                    }
                    .printed(),
                );
            }
            "collision" if occupancy => {
                let cp = CollisionCheck::from_params(&p).unwrap().cells;
                let (n, k) = (cp.n, cp.cells());
                let exact = collision_distribution(n, k);
                let rate: f64 = exact
                    .pmf
                    .iter()
                    .enumerate()
                    .filter(|&(i, _)| {
                        alarms(&collision_pvalue(n, k, exact.first + i as u64).unwrap().0)
                    })
                    .map(|(_, &pr)| pr)
                    .sum();
                rows.push(
                    Row {
                        label: label_of(c),
                        how: format!("occupancy law, E C = {:.1}", collision_mean(n, k)),
                        count: None,
                        rate,
                    }
                    .printed(),
                );
            }
            _ => {}
        }
    }
    rows
}

/// One run of `c` on PCG32 seeded with `seed`.
fn run_seeded(c: &dyn Check, seed: u64) -> PValue {
    let spec = GeneratorSpec::parse("pcg32").unwrap();
    let mut g = spec.build(Seed::Derived(seed)).unwrap();
    let mut input = CheckInput {
        spec: &spec,
        generator: g.as_mut(),
        seed: Some(seed),
        run_samples: c.words_needed(),
        bands: Bands::default(),
        progress: &NoProgress,
    };
    let o = c.run(&mut input).unwrap();
    o.p_value.unwrap_or_else(|| panic!("{}: {o:?}", c.id()))
}

/// Rows replicated through PCG32: the entries of `standard` to which `reps` gives a number
/// of seeds.
fn generator_rows(reps: impl Fn(&ProfileCheck) -> Option<u64>) -> Vec<Row> {
    let mut rows = Vec::new();
    for (i, c) in standard().checks.iter().enumerate() {
        let Some(reps) = reps(c) else {
            continue;
        };
        let built = check::build(&c.id, &params_of(c)).unwrap();
        let salt = 9000 + i as u64;
        let k = (0..reps)
            .into_par_iter()
            .filter(|s| {
                alarms(&run_seeded(
                    built.as_ref(),
                    salt.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (s + 1),
                ))
            })
            .count() as u64;
        rows.push(Row::replicated(label_of(c), "PCG32 runs", k, reps).printed());
    }
    rows
}

fn header() {
    eprintln!(
        "{:<62} {:<26} {:>13} {:<9} {:<10} excess",
        "check (standard)", "measured by", "alarms/trials", "rate", "95% bound"
    );
}

/// Fails when a row has more alarms than the band promises.
fn assert_rows(rows: &[Row]) {
    let bad: Vec<&str> = rows
        .iter()
        .filter(|r| r.excessive())
        .map(|r| r.label.as_str())
        .collect();
    assert!(
        bad.is_empty(),
        "more alarms than the band promises: {bad:?}"
    );
}

#[test]
fn multinomial_sampler_draws_the_law() {
    // The counts sum to n, and each cell's mean and variance over 4000 draws are the
    // multinomial's (n p, n p (1 − p)) within 5 standard errors.
    let probs = [0.5, 0.25, 0.125, 0.0625, 0.0625];
    let mut suffix = [0.0; 5];
    let mut acc = 0.0;
    for i in (0..5).rev() {
        acc += probs[i];
        suffix[i] = acc;
    }
    let (n, reps) = (1000u64, 4000usize);
    let mut rng = Pcg64::seed_from_u64(1);
    let mut counts = [0u64; 5];
    let mut sums = [0.0f64; 5];
    let mut squares = [0.0f64; 5];
    for _ in 0..reps {
        multinomial(&mut rng, n, &probs, &suffix, &mut counts);
        assert_eq!(counts.iter().sum::<u64>(), n);
        for i in 0..5 {
            sums[i] += counts[i] as f64;
            squares[i] += (counts[i] as f64).powi(2);
        }
    }
    for i in 0..5 {
        let mean = sums[i] / reps as f64;
        let var = squares[i] / reps as f64 - mean * mean;
        let (m, v) = (n as f64 * probs[i], n as f64 * probs[i] * (1.0 - probs[i]));
        assert!(
            (mean - m).abs() < 5.0 * (v / reps as f64).sqrt(),
            "{i}: {mean} vs {m}"
        );
        // The variance's standard error is about v·√(2/reps).
        assert!(
            (var - v).abs() < 5.0 * v * (2.0 / reps as f64).sqrt(),
            "{i}: {var} vs {v}"
        );
    }
}

#[test]
fn the_excess_rule_catches_an_anticonservative_pvalue() {
    // The rule fails a row with too many alarms: the frequency law of `standard`
    // (n = 2^24, d = 256) judged with one bin's expectation 2 % too low (the p-value of a
    // model the counts do not follow) alarms far more often than 2·10^-3, and is caught;
    // the same draws judged by the check itself are not.
    let entry = standard()
        .checks
        .into_iter()
        .find(|c| c.id == "frequency" && c.params.contains_key("r"))
        .unwrap();
    let law = multinomial_law(&entry).unwrap();
    let d = law.probs.len();
    let mut wrong = law.probs.clone();
    wrong[0] *= 0.98;
    wrong[1] += law.probs[0] * 0.02;
    let n = law.n;
    let biased = Multinomial {
        n,
        probs: law.probs.clone(),
        pvalue: Box::new(move |counts| pearson(counts, &wrong, n).unwrap().2),
    };
    assert_eq!(d, 256);
    let reps = 400;
    let bad = law_alarms(&biased, reps, 1);
    let good = law_alarms(&law, reps, 1);
    let bad_row = Row::replicated("biased".into(), "", bad, reps);
    let good_row = Row::replicated("check".into(), "", good, reps);
    assert!(bad_row.excessive(), "{bad} alarms of {reps}");
    assert!(!good_row.excessive(), "{good} alarms of {reps}");
}

#[test]
fn standard_tails_at_the_suspect_band_small() {
    // Every multinomial-law check of `standard` with at most 10^4 cells at its size, 2000
    // draws of its law (600 above 2000 cells), and the exact Poisson laws of birthday
    // spacings: a few seconds. (max-of-t's 10^5 cells and serial's 65 536 are drawn in the
    // full version only.)
    header();
    let mut rows = multinomial_rows(|law| match law.probs.len() {
        0..=2000 => 2000,
        2001..=10_000 => 600,
        _ => 0,
    });
    rows.retain(|r| r.count.is_some_and(|(_, n)| n > 0));
    rows.extend(exact_rows(false));
    // Every p-valued check of standard is measured somewhere (here or in the full version).
    let covered = [
        "frequency",
        "serial",
        "gap",
        "poker",
        "coupon",
        "max-of-t",
        "permutation",
        "matrix-rank",
        "birthday-spacings",
    ];
    let elsewhere = [
        "collision",          // occupancy law: the full version
        "ks-uniform",         // near-exact p-value; replicated: the full version
        "serial-overlapping", // 0.12 s a run: measured at smoke's size only (calibration.rs)
        "linear-complexity",  // Rueppel's law: calibration.rs
        "sampler-ks",         // exact by construction: calibration.rs
        "sampler-chi2",       // not measured (numerically integrated cells)
        "period",
        "cycle",
        "lattice",
    ];
    for c in &standard().checks {
        assert!(
            covered.contains(&c.id.as_str()) || elsewhere.contains(&c.id.as_str()),
            "{}: no tail calibration",
            c.id
        );
        let drawn_here = multinomial_law(c).is_none_or(|l| l.probs.len() <= 10_000);
        if covered.contains(&c.id.as_str()) && drawn_here {
            assert!(
                rows.iter().any(|r| r.label == label_of(c)),
                "{}",
                label_of(c)
            );
        }
    }
    assert_rows(&rows);
}

// The full version, in three parts (each under ~10 min in release on a busy 2-core machine;
// the rates are quoted in the README):
// `cargo test --release --test tests calibration_tails -- --ignored --nocapture --test-threads 1`.

#[test]
#[ignore = "10^4 draws of each multinomial law of standard (~3 min of CPU in release): cargo test --release --test tests calibration_tails -- --ignored --nocapture --test-threads 1"]
fn standard_tails_multinomial_laws() {
    header();
    let rows = multinomial_rows(|_| 10_000);
    assert_rows(&rows);
}

#[test]
#[ignore = "the exact laws of standard's birthday spacings and collisions (~30 s of CPU in release): cargo test --release --test tests calibration_tails -- --ignored --nocapture --test-threads 1"]
fn standard_tails_exact_laws() {
    header();
    assert_rows(&exact_rows(true));
}

#[test]
#[ignore = "PCG32 replications of standard's ks-uniform and small birthday spacings (~1.5 min of CPU in release): cargo test --release --test tests calibration_tails -- --ignored --nocapture --test-threads 1"]
fn standard_tails_replicated() {
    header();
    // Birthday spacings at n = 2^18 (0.03 s a run; the n = 5·10^6 one costs 0.6 s): what a
    // busy machine affords in a few minutes.
    let rows = generator_rows(|c| match c.id.as_str() {
        "ks-uniform" => Some(2_000),
        "birthday-spacings" if label_of(c).contains("n=2^18") => Some(1_500),
        _ => None,
    });
    assert_rows(&rows);
}
