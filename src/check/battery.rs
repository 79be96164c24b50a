//! Running a list of checks on a generator and collecting the report.
//!
//! For a seedable generator every check gets its own generator (seeded from the run seed and
//! the check's key), so checks are independent and run in parallel on all cores (`rayon`);
//! the report keeps plan order. A finite stream is read by one check after another, in plan
//! order. A suspect check can be replicated with fresh seeds (`replicate`), as TestU01
//! advises; the battery only runs and records the replications — what they decide (fail if
//! any is outside the pass band again, pass if all pass) is the verdict policy's
//! (`run::policy::settle_replications`).

use super::api::{Check, CheckInput, NoProgress, Progress};
use crate::Result;
use crate::generator::draw::{StreamNeed, derive_seed};
use crate::generator::{Generator, Seed};
use crate::outcome::{Outcome, Verdict};
use crate::report::{CheckReport, GeneratorReport, Replication};
use crate::spec::GeneratorSpec;
use crate::stats::Bands;
use rayon::prelude::*;
use std::sync::Mutex;
use std::time::Instant;

/// How a battery runs.
pub struct BatteryOptions<'a> {
    /// Verdict thresholds.
    pub bands: Bands,
    /// Progress display for long checks.
    pub progress: &'a dyn Progress,
    /// Fresh-seed replications of a suspect check (0: none).
    pub replicate: u32,
    /// Run the checks of a seedable generator in parallel.
    pub parallel: bool,
}

impl Default for BatteryOptions<'_> {
    fn default() -> Self {
        BatteryOptions {
            bands: Bands::default(),
            progress: &NoProgress,
            replicate: 0,
            parallel: true,
        }
    }
}

/// An ordered list of checks.
pub struct Battery {
    /// The checks, in plan order.
    pub checks: Vec<Box<dyn Check>>,
}

fn outcome_of(check: &dyn Check, input: &mut CheckInput<'_>) -> Outcome {
    match check.run(input) {
        Ok(o) => o,
        Err(e) => Outcome::new(Verdict::Error {
            message: e.to_string(),
        }),
    }
}

impl Battery {
    /// The most words any check draws: the run's sample budget.
    pub fn run_samples(&self) -> u64 {
        self.checks
            .iter()
            .map(|c| c.words_needed())
            .max()
            .unwrap_or(0)
    }

    /// Run one check of a seedable generator on its own fresh generator.
    fn run_seeded(
        &self,
        check: &dyn Check,
        spec: &GeneratorSpec,
        seed: u64,
        opts: &BatteryOptions<'_>,
    ) -> CheckReport {
        let run_samples = self.run_samples();
        let (gen_seed, used, kind) = match check.stream() {
            StreamNeed::RunSeed => (Seed::Exact(seed), seed, "run"),
            StreamNeed::Fresh => {
                let s = derive_seed(seed, &check.seed_key());
                (Seed::Derived(s), s, "derived")
            }
        };
        let t0 = Instant::now();
        let run = |gs: Seed, used: u64| -> Outcome {
            match spec.build(gs) {
                Err(e) => Outcome::new(Verdict::Error {
                    message: e.to_string(),
                }),
                Ok(mut g) => outcome_of(
                    check,
                    &mut CheckInput {
                        spec,
                        generator: g.as_mut(),
                        seed: Some(used),
                        run_samples,
                        bands: opts.bands,
                        progress: opts.progress,
                    },
                ),
            }
        };
        let outcome = run(gen_seed, used);
        let mut replications = Vec::new();
        if outcome.verdict == Verdict::Suspect
            && outcome.p_value.is_some()
            && check.stream() == StreamNeed::Fresh
        {
            for r in 1..=opts.replicate {
                let s = derive_seed(seed, &format!("{}#replicate{r}", check.seed_key()));
                let o = run(Seed::Derived(s), s);
                replications.push(Replication {
                    seed: s,
                    p_value: o.p_value,
                    verdict: o.verdict,
                });
            }
        }
        CheckReport {
            id: check.id().to_string(),
            params: check.params(),
            seed: Some(used),
            seed_kind: kind.to_string(),
            outcome,
            seconds: t0.elapsed().as_secs_f64(),
            replications,
            adjusted_p: None,
        }
    }

    /// Run every check on `spec` with run seed `seed` (ignored for finite streams).
    /// `shared` is the generator built once with `Seed::Exact(seed)` — building it validates
    /// the seed and opens a stream, so do it before anything runs; finite streams are read
    /// from it, seedable generators get fresh instances per check. `after` is called with
    /// the report so far after each check (for partial reports; with parallel checks, the
    /// finished ones in plan order). An error that stops one check is recorded in its row and
    /// the run goes on.
    pub fn run(
        &self,
        spec: &GeneratorSpec,
        seed: u64,
        mut shared: Box<dyn Generator>,
        opts: &BatteryOptions<'_>,
        after: impl FnMut(&GeneratorReport) + Send,
    ) -> Result<GeneratorReport> {
        let seedable = spec.is_seedable();
        let mut report = GeneratorReport {
            spec: spec.canonical(),
            seed: seedable.then_some(seed),
            bits: shared.bits(),
            range: {
                let (a, b) = shared.range();
                [a, b]
            },
            uniform_map: shared.uniform_map().describe(),
            checks: Vec::new(),
            expected: None,
            as_expected: None,
            progression: None,
        };
        if seedable {
            let slots: Mutex<(Vec<Option<CheckReport>>, _)> =
                Mutex::new((vec![None; self.checks.len()], after));
            let one = |i: usize| {
                let r = self.run_seeded(self.checks[i].as_ref(), spec, seed, opts);
                let mut guard = slots.lock().unwrap_or_else(|e| e.into_inner());
                guard.0[i] = Some(r);
                let mut partial = report.clone();
                partial.checks = guard.0.iter().flatten().cloned().collect();
                (guard.1)(&partial);
            };
            if opts.parallel {
                (0..self.checks.len()).into_par_iter().for_each(one);
            } else {
                (0..self.checks.len()).for_each(one);
            }
            let (done, _) = slots.into_inner().unwrap_or_else(|e| e.into_inner());
            report.checks = done.into_iter().flatten().collect();
            return Ok(report);
        }
        let mut after = after;
        let run_samples = self.run_samples();
        for check in &self.checks {
            let t0 = Instant::now();
            let outcome = outcome_of(
                check.as_ref(),
                &mut CheckInput {
                    spec,
                    generator: shared.as_mut(),
                    seed: None,
                    run_samples,
                    bands: opts.bands,
                    progress: opts.progress,
                },
            );
            report.checks.push(CheckReport {
                id: check.id().to_string(),
                params: check.params(),
                seed: None,
                seed_kind: "stream".to_string(),
                outcome,
                seconds: t0.elapsed().as_secs_f64(),
                replications: Vec::new(),
                adjusted_p: None,
            });
            after(&report);
        }
        // A command that exited non-zero is an error even if no check read to its end.
        if let Some(e) = shared.close() {
            report.checks.push(CheckReport {
                id: "source".to_string(),
                params: Default::default(),
                seed: None,
                seed_kind: "stream".to_string(),
                outcome: Outcome::new(Verdict::Error {
                    message: e.to_string(),
                }),
                seconds: 0.0,
                replications: Vec::new(),
                adjusted_p: None,
            });
            after(&report);
        }
        Ok(report)
    }
}
