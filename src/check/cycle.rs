//! The cycle check: empirical period detection for black boxes, and a confirmation of the
//! exact theory.
//!
//! **Defect detected**: a generator (or a stream) that repeats within the budget.
//!
//! **Method**: for a generator with a small state (LCGs), Brent's cycle detection on the state
//! from the run's seed ([`crate::generator::cycle::brent`]); for an LCG the period found must
//! equal the exact period from `theory` — a mismatch is a harness bug and is reported as an
//! error. For a finite stream, the first `window` words are sought again within `budget`
//! words. For generators whose state is too large to walk (MT19937), the check is skipped.
//!
//! **Verdict**: a stream that repeats FAILS; a stream that ends before the budget without a
//! repeat is NOT RUN (it was not searched as far as asked); a state cycle is judged against the run's
//! planned draws exactly as the `period` check judges it; no cycle within the budget PASSES
//! with the proven lower bound μ + λ ≥ P recorded.
//!
//! Walking MINSTD's full period (2^31 − 2 steps) takes a few seconds:
//! `rngharness run minstd --check cycle:budget=2^33`.

use super::api::{Check, CheckInfo, CheckInput, SceneRole, SkipReason, boxed};
use super::params::CheckParams;
use super::period::judge_period;
use crate::generator::CycleSearch;
use crate::generator::cycle::find_stream_repeat;
use crate::generator::draw::StreamNeed;
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::{Error, Result, theory};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "cycle",
    description: "empirical cycle detection: Brent's method on a small state, or a repeated \
                  window in a stream; confirms the exact period where one is known",
    params: "budget=N (steps or words; default 2^24), window=W (stream words; default 8)",
    build: |p| boxed(CycleCheck::from_params(p)),
    scene: SceneRole::Skipped {
        rank: 4,
        reason: SkipReason::ByPeriod {
            lcg: "the exact period is known from theory",
            documented: "the period is known by construction",
            unknown: "kept out of scene plans; run --check cycle for a black box",
        },
    },
}];

/// Default step (or word) budget: 2^24.
pub const DEFAULT_BUDGET: u64 = 1 << 24;

/// The empirical cycle check.
#[derive(Debug, Clone)]
pub struct CycleCheck {
    /// Most steps (state walk) or words (stream) to look through.
    pub budget: u64,
    /// Words in the stream window sought again.
    pub window: usize,
}

impl CycleCheck {
    /// From `budget=N,window=W`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let budget = p.u64_or("budget", DEFAULT_BUDGET)?;
        let window = p.u64_or("window", 8)?;
        p.finish()?;
        if budget == 0 {
            return Err(Error::invalid("check cycle: budget", "must be at least 1"));
        }
        if !(1..=1 << 16).contains(&window) {
            return Err(Error::invalid(
                "check cycle: window",
                format!("must be in 1..=65536, got {window}"),
            ));
        }
        Ok(CycleCheck {
            budget,
            window: window as usize,
        })
    }
}

impl Check for CycleCheck {
    fn id(&self) -> &'static str {
        "cycle"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("budget".into(), serde_json::json!(self.budget));
        m.insert("window".into(), serde_json::json!(self.window));
        m
    }

    fn stream(&self) -> StreamNeed {
        StreamNeed::RunSeed
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let g = &mut *input.generator;
        if g.is_finite() {
            input.progress.start("looking for a repeat", self.budget);
            let before = g.words_read().unwrap_or(0);
            let found = find_stream_repeat(|| g.next_word(), self.window, self.budget);
            input.progress.finish();
            if let Some(e) = g.take_error() {
                return Err(e);
            }
            let used = g.words_read().unwrap_or(0) - before;
            let mut o = match found.period {
                Some(p) => Outcome::new(Verdict::Fail)
                    .figure("period", p)
                    .note(format!(
                        "the stream's first {} words recur at offset {p}",
                        self.window
                    )),
                None if (found.words as usize) < self.window => {
                    return Ok(Outcome::not_run(
                        format!(
                            "needed at least {} words for the window, the stream had {}",
                            self.window, found.words
                        ),
                        used,
                    ));
                }
                // A stream that ended before the budget was not searched as asked: that is
                // not a pass (a short file proves nothing about the period).
                None if found.ended => {
                    let mut o = Outcome::not_run(
                        format!(
                            "needed {} words for the budget, the stream had {} (no repeat \
                             of the first {} words within them)",
                            self.budget, found.words, self.window
                        ),
                        used,
                    );
                    o = o.figure("words_searched", found.words);
                    return Ok(o);
                }
                None => Outcome::new(Verdict::Pass).note(format!(
                    "no repeat of the first {} words within {} words",
                    self.window, found.words
                )),
            };
            o.samples = used;
            return Ok(o.figure("words_searched", found.words));
        }
        let start = g.small_state();
        // Only a generator with a small state can be walked: others are skipped at once,
        // without showing a progress bar for a walk that never starts.
        let result = start.and_then(|_| {
            let progress = |steps: u64| input.progress.set(steps);
            input
                .progress
                .start("walking the state (Brent)", self.budget);
            let search = CycleSearch {
                budget: self.budget,
                progress: Some(&progress),
            };
            let r = g.find_state_cycle(&search);
            input.progress.finish();
            r
        });
        let Some(r) = result else {
            return Ok(Outcome::skipped(match input.spec.documented_period() {
                Some(doc) => format!(
                    "the state is too large to walk; the period {} is known by construction",
                    doc.text
                ),
                None => "the generator exposes no small state to walk".to_string(),
            }));
        };
        let mut o = Outcome::new(Verdict::Pass)
            .figure("steps", r.steps)
            .figure("budget", self.budget);
        o.samples = 0;
        match r.period {
            None => {
                o = o.figure("lower_bound", r.lower_bound).note(format!(
                    "no cycle within {} steps: tail + period ≥ {}",
                    r.steps, r.lower_bound
                ));
            }
            Some(period) => {
                o.statistic = Some(Statistic {
                    name: "period".into(),
                    value: period as f64,
                });
                o = o
                    .figure("period", period)
                    .figure("tail", r.tail)
                    .figure("tail_from_bijection", r.tail_from_bijection);
                if let (Some(p), Some(seed)) = (g.lcg_params(), start) {
                    let t = theory::analyze_lcg(p.m, p.a as u128, p.c as u128, seed)?;
                    if t.orbit.period != period as u128
                        || Some(t.orbit.tail) != r.tail.map(|x| x as u128)
                    {
                        return Ok(Outcome::new(Verdict::Error {
                            message: format!(
                                "harness bug: Brent found period {period} (tail {:?}) but the \
                                 exact theory gives {} (tail {})",
                                r.tail, t.orbit.period, t.orbit.tail
                            ),
                        }));
                    }
                    o = o.note("confirms the exact period from theory");
                }
                judge_period(period as u128, input.run_samples, &mut o);
            }
        }
        Ok(o)
    }
}
