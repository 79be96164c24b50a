//! Null calibration of every check of the built-in profiles `smoke`, `standard` and `deep`,
//! through the same one-seed runner as `calibration_families.rs` (`families::run`).
//!
//! **Rows.** Each profile entry is reduced to its *shape*: its id and parameters without the
//! size (`n`, `bits`). One row per shape, at `standard`'s parameters where `standard` has
//! the shape (smoke's shapes all are in `standard`, by design), else at `deep`'s — except
//! where 200 seeds of `deep`'s size would cost more than a few seconds of CPU per seed: those
//! are run at a smaller size in the same validity regime, listed in [`REDUCED`] with the
//! reason (each check refuses parameters outside its regime, so a reduced row that builds and
//! runs is in it). `period`, `cycle` and `lattice` are exact theory with no p-value under a
//! null and have no row.
//!
//! **Null.** [`SEEDS`] seeds per row, alternately PCG32 and xoshiro256++ (a 32-bit and a
//! 64-bit good generator; seeds derived as in `calibration.rs`, one salt per row).
//!
//! **Rules** (false alarm = what the bands judge: the smaller tail min(p, 1 − p) ≤ α/2):
//! * *continuous* statistics (chi-square, KS): the KS test of the 200 upper-tail p-values
//!   against U(0, 1) is not rejected at [`KS_LEVEL`] = 1e-3;
//! * every row, and the only rule for *discrete* statistics (integer counts with atoms:
//!   birthday spacings, collisions, linear complexity, the largest rank deficiency of a few
//!   matrices) and for *combined* ones (N ≥ 2 replications: the Holm-adjusted smallest of
//!   the second-level KS/AD/sum p-values, conservative by construction and capped at ½):
//!   the count k of false alarms at α ∈ {0.01, 0.05, 0.1} is not improbably high for a rate
//!   α — a one-sided binomial test, P(K ≥ k | 200, α) ≥ [`RATE_LEVEL`] = 1e-3 — and the
//!   same at the default suspect band (smaller tail ≤ 1e-3, a rate of 2e-3), where 200
//!   seeds can only see a gross excess.
//!
//! The full table (`#[ignore]`: `cargo test --release --test tests calibration_checks --
//! --ignored --nocapture`, about 17 min of CPU: 9 min of wall time on 2 free cores) is quoted in
//! `docs/calibration.md`, with the false-alarm rate of each profile at the default bands.
//! The default suite runs small versions of the three kinds of row and checks that the rows
//! cover every entry of the three profiles.

use crate::families;
use rayon::prelude::*;
use rngharness::outcome::{Outcome, Verdict};
use rngharness::profile::Profile;
use rngharness::stats::{Bands, PValue, discrete, ecdf, ks};

/// Seeds per row of the full table.
const SEEDS: u64 = 200;
/// The good generators, seeds alternating between them.
const GOOD: [&str; 2] = ["pcg32", "xoshiro256++"];
/// KS of the p-values of a continuous statistic is not rejected at this level.
const KS_LEVEL: f64 = 1e-3;
/// The upper binomial tail of a false-alarm count is not below this.
const RATE_LEVEL: f64 = 1e-3;
/// Levels at which the false-alarm rate is judged.
const ALPHAS: [f64; 3] = [0.01, 0.05, 0.1];
/// The profiles calibrated, in the order their entries claim a shape (standard's first).
const PROFILES: [&str; 3] = ["standard", "smoke", "deep"];
/// Checks without a p-value under a null (exact theory).
const EXACT: [&str; 3] = ["period", "cycle", "lattice"];
/// Checks whose statistic is an integer count (p-values with atoms).
const DISCRETE: [&str; 3] = ["birthday-spacings", "collision", "linear-complexity"];
/// Size parameters: two entries that differ only in these have the same shape.
const SIZES: [&str; 2] = ["n", "bits"];

/// Entries of `deep` run at a smaller size: (the entry as [`label`] writes it, the parameter
/// changed, its value here, why the regime is the same). Every one is checked to name a
/// real entry (`calibration_checks_cover_the_profiles`).
const REDUCED: &[(&str, &str, &str, &str)] = &[
    (
        "birthday-spacings d=2^31,n=20000000,t=2",
        "n",
        "10000000",
        "λ = 54 (deep: 434); Poisson with 8λ ≤ k^(1/4) either way",
    ),
    (
        "matrix-rank l=19968,n=1",
        "l",
        "4096",
        "one matrix, largest deficiency: its law is the L → ∞ limit to 1e-16 for both L",
    ),
    (
        "gap N=4,n=1000000,r=22,s=8",
        "n",
        "100000",
        "chi-square, cells pooled to ≥ 5 expected",
    ),
    (
        "gap N=4,n=1000000,r=16,s=6",
        "n",
        "200000",
        "chi-square, cells pooled to ≥ 5 expected",
    ),
    (
        "poker N=4,d=64,k=64,n=1000000,r=24",
        "n",
        "200000",
        "chi-square, cells pooled to ≥ 5 expected",
    ),
    (
        "coupon N=4,d=16,n=2000000,r=26",
        "n",
        "200000",
        "chi-square, cells pooled to ≥ 5 expected",
    ),
    (
        "coupon N=4,d=8,n=2000000,r=24",
        "n",
        "400000",
        "chi-square, cells pooled to ≥ 5 expected",
    ),
    (
        "max-of-t N=8,d=100000,n=2000000,t=6",
        "n",
        "1000000",
        "chi-square, 10 expected per cell (deep: 20)",
    ),
    (
        "max-of-t N=8,d=1000,n=2000000,t=6",
        "n",
        "500000",
        "chi-square, 500 expected per cell",
    ),
    (
        "ks-uniform N=8,n=2^24",
        "n",
        "2^18",
        "exact KS law, Pelz–Good above n = 10^5 for both",
    ),
    (
        "frequency N=8,n=2^24,s=12",
        "n",
        "2^22",
        "chi-square, 1024 expected per cell",
    ),
    (
        "frequency N=8,n=2^24,r=23,s=8",
        "n",
        "2^22",
        "chi-square, 2^14 expected per cell",
    ),
    (
        "frequency N=8,n=2^24,s=8",
        "n",
        "2^22",
        "chi-square, 2^14 expected per cell",
    ),
    (
        "serial N=4,n=2^24,s=4,t=5",
        "n",
        "2^23",
        "chi-square, 8 expected per cell (deep: 16)",
    ),
    (
        "serial N=4,n=2^24,s=6,t=2",
        "n",
        "2^22",
        "chi-square, 1024 expected per cell",
    ),
    (
        "serial N=4,n=2^24,s=4,t=4",
        "n",
        "2^22",
        "chi-square, 64 expected per cell",
    ),
    (
        "serial N=4,n=2^24,s=4,t=3",
        "n",
        "2^22",
        "chi-square, 1024 expected per cell",
    ),
    (
        "serial-overlapping N=4,n=2^24,s=3,t=6",
        "n",
        "2^22",
        "Good's ∇²ψ², 16 expected per t-cell",
    ),
    (
        "serial-overlapping N=4,n=2^24,s=4,t=4",
        "n",
        "2^22",
        "Good's ∇²ψ², 64 expected per t-cell",
    ),
    (
        "serial-overlapping N=4,n=2^24,r=24,s=2,t=8",
        "n",
        "2^22",
        "Good's ∇²ψ², 64 expected per t-cell",
    ),
    (
        "serial-overlapping N=4,n=2^24,s=4,t=3",
        "n",
        "2^22",
        "Good's ∇²ψ², 1024 expected per t-cell",
    ),
    (
        "permutation N=4,n=2^22,t=8",
        "n",
        "2^20",
        "chi-square, 26 expected per cell",
    ),
    (
        "permutation N=4,n=2^22,t=6",
        "n",
        "2^20",
        "chi-square, 1456 expected per cell",
    ),
    (
        "permutation N=4,n=2^22,t=5",
        "n",
        "2^20",
        "chi-square, 8738 expected per cell",
    ),
];

/// How a row's p-values are judged.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Law {
    /// A continuous statistic: uniform p-values (KS) and the rates.
    Continuous,
    /// An integer count: the rates only.
    Discrete,
    /// N ≥ 2 replications combined (Holm over KS/AD/sum, capped at ½): the rates only.
    Combined,
}

impl Law {
    fn name(self) -> &'static str {
        match self {
            Law::Continuous => "continuous",
            Law::Discrete => "discrete",
            Law::Combined => "combined",
        }
    }
}

/// A profile entry's parameters as text, keys in order.
fn params_of(c: &rngharness::profile::ProfileCheck) -> Vec<(String, String)> {
    c.params
        .iter()
        .map(|(k, v)| {
            let s = match v {
                toml::Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            (k.clone(), s)
        })
        .collect()
}

/// `id k=v,k=v` (keys sorted).
fn label(id: &str, params: &[(String, String)]) -> String {
    let ps: Vec<String> = params.iter().map(|(k, v)| format!("{k}={v}")).collect();
    format!("{id} {}", ps.join(","))
}

/// The entry's shape: its label without the size parameters.
fn shape(id: &str, params: &[(String, String)]) -> String {
    let kept: Vec<(String, String)> = params
        .iter()
        .filter(|(k, _)| !SIZES.contains(&k.as_str()))
        .cloned()
        .collect();
    label(id, &kept)
}

/// One row of the table: a check as it is run, and where its shape occurs.
#[derive(Debug, Clone)]
struct Case {
    id: String,
    params: Vec<(String, String)>,
    shape: String,
    law: Law,
    /// (profile, the entry's label) of every entry with this shape.
    entries: Vec<(&'static str, String)>,
    /// Why the row is not at a profile's size, when it is not.
    reduced: Option<String>,
}

impl Case {
    fn new(id: &str, params: Vec<(String, String)>) -> Case {
        let get = |k: &str| params.iter().find(|(p, _)| p == k).map(|(_, v)| v.as_str());
        let reps = get("N").map_or(1, |v| v.parse::<u64>().unwrap());
        // The rank check judges fewer than 38 matrices on their largest deficiency.
        let few_matrices =
            id == "matrix-rank" && get("n").is_some_and(|v| v.parse::<u64>().is_ok_and(|n| n < 38));
        let law = if reps > 1 {
            Law::Combined
        } else if DISCRETE.contains(&id) || few_matrices {
            Law::Discrete
        } else {
            Law::Continuous
        };
        Case {
            id: id.to_string(),
            shape: shape(id, &params),
            params,
            law,
            entries: Vec::new(),
            reduced: None,
        }
    }

    /// The check as `--check` text.
    fn text(&self) -> String {
        let ps: Vec<String> = self
            .params
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        format!("{}:{}", self.id, ps.join(","))
    }

    fn label(&self) -> String {
        label(&self.id, &self.params)
    }
}

/// The rows for the three profiles, and the exact checks they hold.
fn cases() -> (Vec<Case>, Vec<String>) {
    let mut cases: Vec<Case> = Vec::new();
    let mut exact: Vec<String> = Vec::new();
    for profile in PROFILES {
        for c in Profile::built_in(profile).unwrap().checks {
            let params = params_of(&c);
            let entry = label(&c.id, &params);
            if EXACT.contains(&c.id.as_str()) {
                if !exact.contains(&c.id) {
                    exact.push(c.id.clone());
                }
                continue;
            }
            let sh = shape(&c.id, &params);
            if let Some(case) = cases.iter_mut().find(|k| k.shape == sh) {
                case.entries.push((profile, entry));
                continue;
            }
            let mut params = params;
            let mut reduced = None;
            if let Some(&(_, key, value, why)) = REDUCED.iter().find(|r| r.0 == entry) {
                let slot = params.iter_mut().find(|(k, _)| k == key).unwrap();
                reduced = Some(format!("{key}={value} for {profile}'s {}: {why}", slot.1));
                slot.1 = value.to_string();
            }
            let mut case = Case::new(&c.id, params);
            // The entry's shape, also when the row runs it at another `l`.
            case.shape = sh;
            case.reduced = reduced;
            case.entries.push((profile, entry));
            cases.push(case);
        }
    }
    (cases, exact)
}

/// The outcomes of `seeds` seeds of `text`, alternating between the good generators.
fn outcomes(text: &str, seeds: u64, salt: u64) -> Vec<Outcome> {
    (0..seeds)
        .into_par_iter()
        .map(|i| {
            families::run(
                GOOD[(i % 2) as usize],
                salt.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (i + 1),
                text,
            )
        })
        .collect()
}

/// A row's figures.
struct Row {
    ks: (f64, f64),
    /// Per α: the false-alarm count and its upper binomial tail.
    rates: Vec<(u64, f64)>,
    suspect: usize,
    fail: usize,
    /// What is wrong with it (empty: calibrated).
    faults: Vec<String>,
}

fn judge(law: Law, os: &[Outcome]) -> Row {
    let ps: Vec<_> = os
        .iter()
        .map(|o| o.p_value.unwrap_or_else(|| panic!("no p-value: {o:?}")))
        .collect();
    let n = ps.len() as u64;
    let mut u: Vec<f64> = ps.iter().map(|p| p.p()).collect();
    let st = ecdf::ks_statistics(&mut u).unwrap();
    let ks_p = ks::pvalue(n, st.d).unwrap().p();
    let rates: Vec<(u64, f64)> = ALPHAS
        .iter()
        .map(|&a| {
            let k = ps
                .iter()
                .filter(|p| p.ln_min_tail() <= (a / 2.0).ln())
                .count() as u64;
            (k, discrete::binomial_pvalue(n, a, k).unwrap().p())
        })
        .collect();
    let mut faults = Vec::new();
    if law == Law::Continuous && ks_p < KS_LEVEL {
        faults.push(format!("KS p = {ks_p:.1e}"));
    }
    for (&a, &(k, tail)) in ALPHAS.iter().zip(&rates) {
        if tail < RATE_LEVEL {
            faults.push(format!("{k}/{n} at α = {a} (tail {tail:.1e})"));
        }
    }
    // The suspect band itself (smaller tail ≤ 1e-3: a rate of at most 2e-3), by the same
    // rule; 200 seeds see only a gross excess there.
    let band = Bands::default().suspect;
    let k = ps.iter().filter(|p| p.ln_min_tail() <= band.ln()).count() as u64;
    let tail = discrete::binomial_pvalue(n, 2.0 * band, k).unwrap().p();
    if tail < RATE_LEVEL {
        faults.push(format!("{k}/{n} at the suspect band (tail {tail:.1e})"));
    }
    Row {
        ks: (st.d, ks_p),
        rates,
        suspect: os.iter().filter(|o| o.verdict == Verdict::Suspect).count(),
        fail: os.iter().filter(|o| o.verdict == Verdict::Fail).count(),
        faults,
    }
}

fn header() {
    eprintln!(
        "| check | law | profiles | seeds | KS D | KS p | α=0.01 | α=0.05 | α=0.1 | suspect | fail | verdict |"
    );
    eprintln!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
}

fn print_row(case: &Case, r: &Row, seeds: u64) {
    let mut profiles: Vec<&str> = case.entries.iter().map(|e| e.0).collect();
    profiles.dedup();
    let rate = |i: usize| format!("{:.3}", r.rates[i].0 as f64 / seeds as f64);
    let ks_p = if case.law == Law::Continuous {
        format!("{:.3}", r.ks.1)
    } else {
        format!("({:.3})", r.ks.1)
    };
    let verdict = if r.faults.is_empty() {
        "ok".to_string()
    } else {
        format!("MISCALIBRATED: {}", r.faults.join("; "))
    };
    let note = case
        .reduced
        .as_ref()
        .map(|w| format!(" — reduced: {w}"))
        .unwrap_or_default();
    eprintln!(
        "| `{}` | {} | {} | {seeds} | {:.4} | {ks_p} | {} | {} | {} | {} | {} | {verdict}{note} |",
        case.label(),
        case.law.name(),
        profiles.join(", "),
        r.ks.0,
        rate(0),
        rate(1),
        rate(2),
        r.suspect,
        r.fail,
    );
}

/// Run and judge every case over `seeds` seeds; print the table; return the faults and, per
/// case, the verdicts by seed.
fn calibrate(cases: &[Case], seeds: u64, salt: u64) -> (Vec<String>, Vec<Vec<Verdict>>) {
    header();
    let mut faults = Vec::new();
    let mut verdicts = Vec::new();
    for (i, case) in cases.iter().enumerate() {
        let os = outcomes(&case.text(), seeds, salt + i as u64);
        let r = judge(case.law, &os);
        print_row(case, &r, seeds);
        faults.extend(r.faults.iter().map(|f| format!("{}: {f}", case.label())));
        verdicts.push(os.into_iter().map(|o| o.verdict).collect());
    }
    (faults, verdicts)
}

#[test]
fn calibration_checks_cover_the_profiles() {
    let (cases, exact) = cases();
    // Every entry of the three profiles is exact theory or has its shape's row.
    let mut entries = 0;
    for profile in PROFILES {
        for c in Profile::built_in(profile).unwrap().checks {
            entries += 1;
            let params = params_of(&c);
            assert!(
                EXACT.contains(&c.id.as_str())
                    || cases.iter().any(|k| k.shape == shape(&c.id, &params)
                        && k.entries.iter().any(|e| e.0 == profile)),
                "{profile}: {} has no row",
                label(&c.id, &params)
            );
        }
    }
    assert!(entries > 90, "{entries}");
    assert_eq!(exact, ["period", "cycle", "lattice"]);
    // Each reduction names a real entry of deep, and the reduced check builds (a check
    // refuses parameters outside its regime).
    for &(entry, ..) in REDUCED {
        let case = cases
            .iter()
            .find(|k| k.entries.first().is_some_and(|e| e.1 == entry))
            .unwrap_or_else(|| panic!("{entry} is not a row of its own"));
        assert!(case.reduced.is_some(), "{entry}");
        let (id, params) = rngharness::check::CheckParams::parse(&case.text()).unwrap();
        rngharness::check::build(&id, &params).unwrap_or_else(|e| panic!("{entry}: {e}"));
    }
    // Each row's first entry is standard's when standard has the shape.
    for k in &cases {
        if k.entries.iter().any(|e| e.0 == "standard") {
            assert_eq!(k.entries[0].0, "standard", "{}", k.label());
        }
    }
    let combined = cases.iter().filter(|k| k.law == Law::Combined).count();
    let discrete = cases.iter().filter(|k| k.law == Law::Discrete).count();
    assert!(combined >= 20 && discrete >= 5, "{combined} {discrete}");
}

#[test]
fn calibration_checks_small() {
    // One small row of each kind and of the families the smoke subset of `calibration.rs`
    // leaves out, 200 seeds each: about a second in debug.
    let rows: Vec<Case> = [
        "frequency:N=4,n=2^11,s=6",
        "poker:d=16,k=16,n=2^10,r=20",
        "coupon:d=8,n=2^9,r=24",
        "permutation:n=2^11,t=4",
        "serial-overlapping:n=2^12,s=2,t=4",
        "max-of-t:d=100,n=2^11,t=6",
        "birthday-spacings:d=2^16,n=2^12,t=2",
        "linear-complexity:bits=2^10",
        "matrix-rank:l=128,n=1",
    ]
    .iter()
    .map(|t| {
        let (id, rest) = t.split_once(':').unwrap();
        let params = rest
            .split(',')
            .map(|kv| {
                let (k, v) = kv.split_once('=').unwrap();
                (k.to_string(), v.to_string())
            })
            .collect();
        Case::new(id, params)
    })
    .collect();
    let laws: Vec<Law> = rows.iter().map(|k| k.law).collect();
    assert_eq!(laws[0], Law::Combined);
    assert_eq!(laws[1], Law::Continuous);
    assert_eq!(&laws[6..], [Law::Discrete; 3]);
    let (faults, _) = calibrate(&rows, 200, 40_000);
    assert!(faults.is_empty(), "{faults:?}");
}

#[test]
fn calibration_rules_catch_a_miscalibrated_pvalue() {
    // 200 p-values on an exact grid: uniform ones pass both rules; u² (too many small p:
    // an anticonservative test, 7 % of smaller tails below 0.005 where 1 % belong) fails
    // the KS rule and the rates; as a discrete law only the rates judge it.
    let outcomes = |power: f64| -> Vec<Outcome> {
        (0..200)
            .map(|i| {
                let p = PValue::from_p(((i as f64 + 0.5) / 200.0).powf(power));
                Outcome::new(Verdict::Pass).with_p(p, &Bands::default())
            })
            .collect()
    };
    assert!(judge(Law::Continuous, &outcomes(1.0)).faults.is_empty());
    let bad = judge(Law::Continuous, &outcomes(2.0));
    assert!(
        bad.faults.iter().any(|f| f.starts_with("KS")),
        "{:?}",
        bad.faults
    );
    let rates = judge(Law::Discrete, &outcomes(2.0)).faults;
    assert!(
        !rates.is_empty() && rates.iter().all(|f| !f.starts_with("KS")),
        "{rates:?}"
    );
}

#[test]
#[ignore = "every check of smoke, standard and deep over 200 seeds (≈ 17 min of CPU in release: 9 min on 2 free cores): cargo test --release --test tests calibration_checks -- --ignored --nocapture"]
fn calibration_checks_table() {
    let (cases, exact) = cases();
    let (faults, verdicts) = calibrate(&cases, SEEDS, 20_000);
    eprintln!(
        "exact theory, no p-value under a null (not calibrated): {}",
        exact.join(", ")
    );
    // Per profile: its p-valued entries m, the union bounds at the default bands (a check
    // is SUSPECT when its smaller tail is below 1e-3, FAIL below 1e-10: at most 2e-3 and
    // 2e-10 per check), and the share of the 200 seed indices at which some row holding one
    // of the profile's entries was SUSPECT or FAIL (each row's seed i is an independent run,
    // as each check of a run has its own derived seed; exact for standard, whose entries are
    // all rows at its sizes, and a proxy at other sizes for smoke and deep).
    for profile in ["smoke", "standard", "deep"] {
        let rows: Vec<usize> = cases
            .iter()
            .enumerate()
            .filter(|(_, k)| k.entries.iter().any(|e| e.0 == profile))
            .map(|(i, _)| i)
            .collect();
        let m: usize = cases
            .iter()
            .map(|k| k.entries.iter().filter(|e| e.0 == profile).count())
            .sum();
        let alarmed = |bad: &dyn Fn(&Verdict) -> bool| {
            (0..SEEDS as usize)
                .filter(|&s| rows.iter().any(|&r| bad(&verdicts[r][s])))
                .count()
        };
        let suspect_or_fail = alarmed(&|v| matches!(v, Verdict::Suspect | Verdict::Fail));
        let fail = alarmed(&|v| matches!(v, Verdict::Fail));
        eprintln!(
            "{profile}: {m} p-valued checks; union bound P(some SUSPECT or FAIL) ≤ {:.3}, \
             P(some FAIL) ≤ {:.1e}; measured: {suspect_or_fail} of {SEEDS} seeds with a \
             SUSPECT or FAIL, {fail} with a FAIL",
            m as f64 * 2e-3,
            m as f64 * 2e-10,
        );
    }
    assert!(faults.is_empty(), "{faults:?}");
}
