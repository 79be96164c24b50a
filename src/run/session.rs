//! [`Session`]: carries out one [`RunPlan`]. It opens every source first (a missing file, an
//! empty stream or a bad seed stops the run before anything is written), then runs the
//! plan's battery on each source in turn, telling a [`RunObserver`] of progress and of every
//! partial report, and hands the outcomes to [`policy`](super::policy) for the verdicts.

use super::observer::RunObserver;
use super::plan::RunPlan;
use super::policy;
use crate::check::BatteryOptions;
use crate::generator::{Generator, Seed};
use crate::outcome::{Outcome, Verdict};
use crate::report::{CheckReport, GeneratorReport, Report};
use crate::spec::StreamPart;
use crate::{Error, Result};

/// A plan with its sources open, ready to run.
pub struct Session<'p> {
    plan: &'p RunPlan,
    opened: Vec<Box<dyn Generator>>,
}

impl<'p> Session<'p> {
    /// Open every source of `plan` (this reads the first block of a stream).
    pub fn open(plan: &'p RunPlan) -> Result<Self> {
        let opened = plan
            .sources
            .iter()
            .map(|s| {
                let part = plan
                    .shard
                    .map(|m| StreamPart::Shard(m.index.unwrap_or(0), m.count));
                match part {
                    Some(part) if !s.spec.is_seedable() => {
                        s.spec.build_part(Seed::Exact(s.seed), Some(part))
                    }
                    _ => s.spec.build(Seed::Exact(s.seed)),
                }
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Session { plan, opened })
    }

    /// A progressive run (`run --until`) of every source in turn: the streaming battery read
    /// at doubling lengths ([`super::progressive`]); the finished report, verdicts and exit
    /// status applied. A source that cannot be read progressively (or fails mid-run) is
    /// an error: nothing is written.
    ///
    /// `resume`: a state saved at a checkpoint of the same run (`run --resume`): its finished
    /// sources are taken as they are and the source in progress goes on from there.
    pub fn run_progressive(
        self,
        opts: &super::progressive::Options,
        run: &super::progressive::SavedRun,
        resume: Option<&super::progressive::Saved>,
        observer: &dyn RunObserver,
    ) -> Result<Report> {
        let plan = self.plan;
        let mut report = Report::new(Some(plan.profile.clone()), Some(plan.run_seed));
        policy::record_gate(&mut report, &plan.gate);
        report.shard = plan.shard;
        observer.begin(plan.sources.len() as u64);
        let skip = resume.map_or(0, |r| r.done.len());
        if let Some(r) = resume {
            if skip >= plan.sources.len() {
                return Err(Error::invalid(
                    "run --resume",
                    "the saved state has no source in progress",
                ));
            }
            report.generators = r.done.clone();
        }
        for (i, g) in self.opened.into_iter().enumerate().skip(skip) {
            observer.source(&plan.sources[i].spec.canonical());
            let start = super::progressive::Start {
                resume: resume.filter(|_| i == skip),
                run,
            };
            let row = super::progressive::run_source(plan, i, g, opts, &report, &start, observer)?;
            report.generators.push(row);
            observer.finished(i as u64 + 1);
        }
        observer.end();
        policy::finish(&mut report, plan);
        Ok(report)
    }

    /// Run every check on every source; the finished report, verdicts and exit status
    /// applied. A source that fails mid-run is recorded as an error entry, not a lost run.
    pub fn run(self, observer: &dyn RunObserver) -> Result<Report> {
        let plan = self.plan;
        let pool = match plan.jobs {
            Some(j) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(j)
                    .build()
                    .map_err(|e| Error::Other(format!("run: thread pool: {e}")))?,
            ),
            None => None,
        };
        let mut report = Report::new(Some(plan.profile.clone()), Some(plan.run_seed));
        policy::record_gate(&mut report, &plan.gate);
        report.shard = plan.shard;
        let shard_load = std::sync::Mutex::new(Vec::new());
        let opts = BatteryOptions {
            bands: plan.gate.bands,
            progress: observer.checks(),
            replicate: plan.gate.replicate,
            parallel: plan.jobs != Some(1),
            shard: plan.shard,
            shard_load: plan.shard.map(|_| &shard_load),
        };
        let battery = &plan.battery;
        observer.begin((plan.sources.len() * battery.checks.len()) as u64);
        for (source, shared) in plan.sources.iter().zip(self.opened) {
            let spec = &source.spec;
            observer.source(&spec.canonical());
            // A shard's counts go in its final report only: `merge` takes no partial report,
            // and rewriting megabytes of counts after every check would cost a shard more
            // than its checks. So the report so far is copied once per source without them
            // (the battery's rows come without them too), not cloned whole after every check.
            let head = {
                let done = std::mem::take(&mut report.generators);
                let mut head = report.clone();
                head.generators = done.iter().map(without_tallies).collect();
                report.generators = done;
                head
            };
            let base = head
                .generators
                .iter()
                .map(|g| g.checks.len() as u64)
                .sum::<u64>();
            let after = |g: &GeneratorReport| {
                observer.finished(base + g.checks.len() as u64);
                let mut partial = head.clone();
                partial.generators.push(without_tallies(g));
                policy::summarize(&mut partial);
                observer.partial(&partial);
            };
            let go = || battery.run(spec, source.seed, shared, &opts, after);
            let result = match &pool {
                Some(p) => p.install(go),
                None => go(),
            };
            let g = result.unwrap_or_else(|e| GeneratorReport {
                spec: spec.canonical(),
                seed: spec.is_seedable().then_some(source.seed),
                bits: 0,
                range: [0, 0],
                uniform_map: String::new(),
                checks: vec![CheckReport {
                    id: "generator".into(),
                    params: Default::default(),
                    seed: None,
                    seed_kind: "none".into(),
                    outcome: Outcome::new(Verdict::Error {
                        message: e.to_string(),
                    }),
                    seconds: 0.0,
                    replications: Vec::new(),
                    adjusted_p: None,
                    shard: None,
                }],
                expected: None,
                as_expected: None,
                progression: None,
            });
            report.generators.push(g);
        }
        observer.end();
        policy::finish(&mut report, plan);
        Ok(report)
    }
}

/// A copy of a generator's rows without their tallies, for a partial report.
fn without_tallies(g: &GeneratorReport) -> GeneratorReport {
    let mut g = g.clone();
    for c in &mut g.checks {
        c.outcome.tally = None;
    }
    g
}
