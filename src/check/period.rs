//! The period check: exact period theory for linear congruential generators.
//!
//! **Defect detected**: a period too short for the run (the stream would repeat, or — by the
//! rule the chapter states — a run drawing more than √period numbers already sees the
//! lattice and birthday structure of a full-period LCG), and a multiplier that does not reach
//! the longest period its modulus allows.
//!
//! **Method** (no sampling, exact integer arithmetic in `theory`): factor m; Euler φ(m);
//! Carmichael λ(m); the multiplicative order of a; for c ≠ 0 the Hull–Dobell conditions; and
//! the exact tail and period of the orbit from the seed, which accounts for seeds sharing
//! factors with m (RANDU from an even seed has a shorter period). The longest period of the
//! modulus class is λ(m) for c = 0 and m for c ≠ 0 — not φ(m) (the chapter's erratum 2).
//!
//! **Verdict**: FAIL when the run's planned draws reach the period (the stream wraps) or the
//! period is 1; SUSPECT when they exceed √period, or the period is below the class maximum;
//! PASS otherwise. There is no p-value: this is arithmetic, exact.
//!
//! **Not applicable** to generators without LCG structure: those with a documented period
//! report it as `info`; others are skipped (use the `cycle` check).
//!
//! Reference: Knuth, TAOCP vol. 2, §3.2.1.2–3; Hull & Dobell (1962); Park & Miller (1988).

use super::api::{Check, CheckInfo, CheckInput, SceneRole, boxed};
use super::params::CheckParams;
use crate::Result;
use crate::generator::draw::StreamNeed;
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::theory;
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "period",
    description: "exact period of an LCG from its seed (φ(m), λ(m), order of a, Hull–Dobell), \
                  against the run's sample budget (use at most √period samples)",
    params: "samples=N (planned draws; default: the run's largest check)",
    build: |p| boxed(PeriodCheck::from_params(p)),
    scene: SceneRole::Planned,
}];

/// The exact period check.
#[derive(Debug, Clone)]
pub struct PeriodCheck {
    /// Planned draws to judge the period against (`None`: the run's budget).
    pub samples: Option<u64>,
}

impl PeriodCheck {
    /// From `samples=N`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let samples = p.u64_opt("samples")?;
        p.finish()?;
        Ok(PeriodCheck { samples })
    }
}

/// ⌊√n⌋ exactly.
pub fn isqrt(n: u128) -> u128 {
    if n < 2 {
        return n;
    }
    let mut x = (n as f64).sqrt() as u128;
    while x * x > n {
        x -= 1;
    }
    while (x + 1) * (x + 1) <= n {
        x += 1;
    }
    x
}

/// Judge a period against planned draws: the shared rule of `period` and `cycle`.
pub fn judge_period(period: u128, samples: u64, outcome: &mut Outcome) {
    let root = isqrt(period);
    outcome
        .figures
        .insert("sqrt_period".into(), serde_json::json!(root));
    outcome
        .figures
        .insert("samples_planned".into(), serde_json::json!(samples));
    if period <= 1 {
        outcome.verdict = Verdict::Fail;
        outcome
            .notes
            .push("the seed is a fixed point: every output is the same".into());
    } else if samples as u128 >= period {
        outcome.verdict = Verdict::Fail;
        outcome.notes.push(format!(
            "the run draws {samples} numbers but the period is {period}: the stream repeats"
        ));
    } else if samples as u128 > root {
        if outcome.verdict == Verdict::Pass {
            outcome.verdict = Verdict::Suspect;
        }
        outcome.notes.push(format!(
            "the run draws {samples} numbers, more than √period = {root}: by the √period rule \
             the structure of the generator becomes visible"
        ));
    }
}

impl Check for PeriodCheck {
    fn id(&self) -> &'static str {
        "period"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        if let Some(s) = self.samples {
            m.insert("samples".into(), serde_json::json!(s));
        }
        m
    }

    fn stream(&self) -> StreamNeed {
        StreamNeed::RunSeed
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let samples = self.samples.unwrap_or(input.run_samples);
        let Some(p) = input.generator.lcg_params() else {
            return Ok(match input.spec.documented_period() {
                Some(doc) => Outcome::new(Verdict::Info)
                    .figure("period", doc.text)
                    .figure("log2_period", doc.log2)
                    .note(format!(
                        "no LCG structure: the period {} is known by construction ({})",
                        doc.text, doc.source
                    )),
                None => Outcome::skipped(
                    "no LCG structure and no documented period: use the `cycle` check",
                ),
            });
        };
        let seed = input.generator.small_state().unwrap_or(0);
        let t = theory::analyze_lcg(p.m, p.a as u128, p.c as u128, seed)?;
        let period = t.orbit.period;
        let mut o = Outcome::new(Verdict::Pass);
        o.statistic = Some(Statistic {
            name: "period".into(),
            value: period as f64,
        });
        o = o
            .figure("m", p.m)
            .figure("a", p.a)
            .figure("c", p.c)
            .figure("seed", seed)
            .figure("factorization_of_m", &t.factorization_text)
            .figure("phi", t.phi)
            .figure("lambda", t.lambda)
            .figure("max_period", t.max_period)
            .figure("order_of_a", t.order_of_a)
            .figure("primitive_root", t.primitive_root)
            .figure("period", period)
            .figure("tail", t.orbit.tail)
            .figure("log2_period", (period as f64).log2())
            .figure("maximal", period == t.max_period);
        if let Some(hd) = &t.hull_dobell {
            o = o.figure("hull_dobell", hd);
        }
        if period < t.max_period {
            o.verdict = Verdict::Suspect;
            o.notes.push(format!(
                "period {period} is below the longest period {} this modulus allows{}",
                t.max_period,
                if p.c == 0 {
                    " (λ(m))"
                } else {
                    " (m, by Hull–Dobell)"
                }
            ));
        }
        judge_period(period, samples, &mut o);
        Ok(o)
    }
}
