//! Running a list of checks on a generator and collecting the report.
//!
//! For a seedable generator every check gets its own generator (seeded from the run seed and
//! the check's key), so checks are independent and run in parallel on all cores (`rayon`);
//! the report keeps plan order. A finite stream is read by one check after another, in plan
//! order. A suspect check can be replicated with fresh seeds (`replicate`), as TestU01
//! advises; the battery only runs and records the replications — what they decide (fail if
//! any is outside the pass band again, pass if all pass) is the verdict policy's
//! (`run::policy::settle_replications`).

use super::api::{Check, CheckInput, Counted, NoProgress, Progress, Split};
use crate::Result;
use crate::generator::core::skip;
use crate::generator::draw::{StreamNeed, derive_seed};
use crate::generator::{Generator, Seed};
use crate::outcome::{Outcome, Verdict};
use crate::report::{CheckReport, CheckShard, GeneratorReport, MergeRule, Replication, ShardMark};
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
    /// This run's share of a sharded run (`run --shard i/N`), if it is one.
    pub shard: Option<ShardMark>,
    /// A sharded run's estimated load of each shard so far (nanoseconds of whole checks,
    /// discards and jumps), carried from one source to the next: a source's whole checks
    /// then even out what the sources before it left uneven, instead of each source tipping
    /// the same way (`standard`'s three generators left one shard ≈ 0.15 s of checks ahead).
    /// Every shard takes the sources in the same order, so every shard computes the same
    /// assignment. `None`: each source balanced on its own.
    pub shard_load: Option<&'a Mutex<Vec<u64>>>,
}

impl Default for BatteryOptions<'_> {
    fn default() -> Self {
        BatteryOptions {
            bands: Bands::default(),
            progress: &NoProgress,
            replicate: 0,
            parallel: true,
            shard: None,
            shard_load: None,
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

/// How a sharded run shares one check of a seedable source.
#[derive(Debug, Clone, Copy)]
enum Share {
    /// Additive: every shard counts its units.
    Split(Split),
    /// Run whole by this shard.
    Whole(u32),
}

/// Count `units` units of an additive check and judge them alone, keeping the tally on the
/// outcome for `merge`; an error or an early end is the row's outcome.
fn counted_outcome(check: &dyn Check, input: &mut CheckInput<'_>, units: u64) -> Outcome {
    let judged = check.count(input, units).map(|c| match c {
        Counted::Done(o) => o,
        Counted::Tally(t) => {
            // A share too small to be judged alone (a few units of many shards) still
            // keeps its counts: only their sum is judged.
            let mut o = check.judge(input, &t).unwrap_or_else(|e| {
                let mut o = Outcome::new(Verdict::Info)
                    .note(format!("this shard's share alone cannot be judged: {e}"));
                o.samples = t.words;
                o
            });
            o.tally = Some(t);
            o
        }
    });
    judged.unwrap_or_else(|e| {
        Outcome::new(Verdict::Error {
            message: e.to_string(),
        })
    })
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

    /// How a sharded run shares each check of a seedable source (read off `g`, the source at
    /// the run seed, without drawing from it): an additive check is split by units in every
    /// shard; every other check goes whole to one shard, the checks taken by decreasing
    /// cost (words needed × [`Check::cost_per_word`]), each to the shard with the least cost
    /// so far (ties to the lowest index; the words a shard discards to reach its shares and
    /// its jumps count as cost; `carried`, the loads left by the run's earlier sources, is
    /// where they start and is updated) — deterministic, so every shard computes the same
    /// assignment.
    fn shares(
        &self,
        g: &mut dyn Generator,
        count: u32,
        carried: Option<&Mutex<Vec<u64>>>,
    ) -> Vec<Share> {
        let mut shares: Vec<Share> = self
            .checks
            .iter()
            .map(|c| match c.split(g) {
                Some(split) => Share::Split(split),
                None => Share::Whole(0),
            })
            .collect();
        let mut whole: Vec<usize> = (0..shares.len())
            .filter(|&i| matches!(shares[i], Share::Whole(_)))
            .collect();
        let cost = |i: usize| {
            let c = &self.checks[i];
            c.words_needed().max(1).saturating_mul(c.cost_per_word())
        };
        whole.sort_by_key(|&i| (std::cmp::Reverse(cost(i)), i));
        // A shard that cannot jump discards the words before its share of every split check
        // (≈ 2 ns each, raw generation): counted in its load, so whole checks go elsewhere. A
        // generator that jumps only from `min_jump` words on (MT19937) discards shorter
        // distances, and they count the same way.
        let mut load = discard_load(g, &shares, count);
        if let Some(c) = carried {
            let c = c.lock().unwrap_or_else(|e| e.into_inner());
            for (l, c) in load.iter_mut().zip(c.iter()) {
                *l = l.saturating_add(*c);
            }
        }
        for i in whole {
            let (k, _) = load
                .iter()
                .enumerate()
                .min_by_key(|&(k, &l)| (l, k))
                .expect("at least one shard");
            load[k] = load[k].saturating_add(cost(i));
            shares[i] = Share::Whole(k as u32);
        }
        if let Some(c) = carried {
            *c.lock().unwrap_or_else(|e| e.into_inner()) = load;
        }
        shares
    }

    /// Shard `shard.index` of an additive check on a seedable source: its units
    /// [i·u/N, (i+1)·u/N) of the check's one-run stream, reached by a jump or by discarding,
    /// counted, judged alone, with the tally kept for `merge`.
    fn run_split(
        &self,
        check: &dyn Check,
        split: Split,
        spec: &GeneratorSpec,
        seed: u64,
        opts: &BatteryOptions<'_>,
        shard: ShardMark,
    ) -> CheckReport {
        let t0 = Instant::now();
        let used = derive_seed(seed, &check.seed_key());
        let (i, n) = (shard.index.unwrap_or(0) as u128, shard.count as u128);
        let start = (split.units as u128 * i / n) as u64;
        let end = (split.units as u128 * (i + 1) / n) as u64;
        let mut advance = None;
        let outcome = match spec.build(Seed::Derived(used)) {
            Err(e) => Outcome::new(Verdict::Error {
                message: e.to_string(),
            }),
            Ok(mut g) => {
                let (how, _) = skip(g.as_mut(), start.saturating_mul(split.words_per_unit));
                advance = Some(how.to_string());
                let mut input = CheckInput {
                    spec,
                    generator: g.as_mut(),
                    seed: Some(used),
                    run_samples: self.run_samples(),
                    bands: opts.bands,
                    progress: opts.progress,
                };
                counted_outcome(check, &mut input, end - start)
            }
        };
        CheckReport {
            id: check.id().to_string(),
            params: check.params(),
            seed: Some(used),
            seed_kind: "derived".to_string(),
            outcome,
            seconds: t0.elapsed().as_secs_f64(),
            replications: Vec::new(),
            adjusted_p: None,
            shard: Some(CheckShard {
                rule: MergeRule::Sum,
                units: Some([start, end]),
                advance,
                owner: None,
            }),
        }
    }

    /// One check's row in shard `shard` of a seedable source.
    fn run_share(
        &self,
        check: &dyn Check,
        share: Share,
        spec: &GeneratorSpec,
        seed: u64,
        opts: &BatteryOptions<'_>,
        shard: ShardMark,
    ) -> CheckReport {
        match share {
            Share::Split(split) => self.run_split(check, split, spec, seed, opts, shard),
            Share::Whole(owner) => {
                let mut r = if Some(owner) == shard.index {
                    self.run_seeded(check, spec, seed, opts)
                } else {
                    CheckReport {
                        id: check.id().to_string(),
                        params: check.params(),
                        seed: None,
                        seed_kind: "none".to_string(),
                        outcome: Outcome::skipped(format!(
                            "runs whole in shard {owner} of {}",
                            shard.count
                        )),
                        seconds: 0.0,
                        replications: Vec::new(),
                        adjusted_p: None,
                        shard: None,
                    }
                };
                r.shard = Some(CheckShard {
                    rule: MergeRule::Whole,
                    units: None,
                    advance: None,
                    owner: Some(owner),
                });
                r
            }
        }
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
            shard: None,
        }
    }

    /// Run every check on `spec` with run seed `seed` (ignored for finite streams).
    /// `shared` is the generator built once with `Seed::Exact(seed)` — building it validates
    /// the seed and opens a stream, so do it before anything runs; finite streams are read
    /// from it, seedable generators get fresh instances per check. `after` is called with
    /// the report so far after each check (for partial reports; with parallel checks, the
    /// finished ones in plan order; a seedable source's rows there carry no tallies, which
    /// only the returned report needs). An error that stops one check is recorded in its row and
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
            let shares = opts
                .shard
                .map(|s| self.shares(shared.as_mut(), s.count, opts.shard_load));
            // The rows so far, and the same rows without their tallies (the counts an
            // additive check's shard keeps for `merge`, up to megabytes): a partial report
            // after each check is built from the light rows, so a tally is copied once, not
            // once per later check.
            type Slots<F> = (Vec<Option<CheckReport>>, Vec<Option<CheckReport>>, F);
            let n = self.checks.len();
            let slots: Mutex<Slots<_>> = Mutex::new((vec![None; n], vec![None; n], after));
            let one = |i: usize| {
                let check = self.checks[i].as_ref();
                let r = match (&shares, opts.shard) {
                    (Some(shares), Some(shard)) => {
                        self.run_share(check, shares[i], spec, seed, opts, shard)
                    }
                    _ => self.run_seeded(check, spec, seed, opts),
                };
                let mut light = r.clone();
                light.outcome.tally = None;
                let mut guard = slots.lock().unwrap_or_else(|e| e.into_inner());
                guard.0[i] = Some(r);
                guard.1[i] = Some(light);
                let mut partial = report.clone();
                partial.checks = guard.1.iter().flatten().cloned().collect();
                (guard.2)(&partial);
            };
            if opts.parallel {
                (0..self.checks.len()).into_par_iter().for_each(one);
            } else {
                (0..self.checks.len()).for_each(one);
            }
            let (done, _, _) = slots.into_inner().unwrap_or_else(|e| e.into_inner());
            report.checks = done.into_iter().flatten().collect();
            return Ok(report);
        }
        let mut after = after;
        let run_samples = self.run_samples();
        for check in &self.checks {
            let t0 = Instant::now();
            // A shard of a stream (a byte range of a file): an additive check keeps its
            // counts for `merge` to add; any other is merged by a second-level test.
            let split = opts.shard.and_then(|_| check.split(shared.as_mut()));
            let mut input = CheckInput {
                spec,
                generator: shared.as_mut(),
                seed: None,
                run_samples,
                bands: opts.bands,
                progress: opts.progress,
            };
            let outcome = match split {
                Some(split) => counted_outcome(check.as_ref(), &mut input, split.units),
                None => outcome_of(check.as_ref(), &mut input),
            };
            report.checks.push(CheckReport {
                id: check.id().to_string(),
                params: check.params(),
                seed: None,
                seed_kind: "stream".to_string(),
                outcome,
                seconds: t0.elapsed().as_secs_f64(),
                replications: Vec::new(),
                adjusted_p: None,
                shard: opts.shard.map(|_| CheckShard {
                    rule: if split.is_some() {
                        MergeRule::Sum
                    } else {
                        MergeRule::SecondLevel
                    },
                    units: None,
                    advance: None,
                    owner: None,
                }),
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
                shard: None,
            });
            after(&report);
        }
        Ok(report)
    }
}

/// Each shard's cost (≈ 2 ns a word) of the words it discards to reach its units of the
/// split checks: every word before them where `g` cannot jump, the distances below its
/// [`Generator::min_jump`] where it jumps only from there on, nothing where it jumps always;
/// and for each jump from `min_jump` words on, the cost of discarding `min_jump` words.
fn discard_load(g: &mut dyn Generator, shares: &[Share], count: u32) -> Vec<u64> {
    let mut load = vec![0u64; count as usize];
    let (jumps, min_jump) = (g.advance(0), g.min_jump());
    for share in shares {
        if let Share::Split(split) = share {
            for (k, l) in load.iter_mut().enumerate() {
                let before = split.units.saturating_mul(k as u64) / count as u64;
                let words = before.saturating_mul(split.words_per_unit);
                if !jumps || words < min_jump {
                    *l = l.saturating_add(words.saturating_mul(2));
                } else if words > 0 {
                    // A jump costs about what discarding `min_jump` words does (that is
                    // where jumping starts to pay): MT19937's 7–11 ms, against 2^22 × 2 ns.
                    *l = l.saturating_add(min_jump.saturating_mul(2));
                }
            }
        }
    }
    load
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load_of(spec: &str, words_per_unit: u64) -> Vec<u64> {
        let spec = GeneratorSpec::parse(spec).unwrap();
        let mut g = spec.build(Seed::Derived(1)).unwrap();
        let shares = [Share::Split(Split {
            units: 1000,
            words_per_unit,
        })];
        discard_load(g.as_mut(), &shares, 2)
    }

    /// MT19937 jumps only from 2^22 words on: a shard 500 000 words in discards them and is
    /// charged for it; at 5·10^8 words in it jumps, charged as 2^22 discarded words; an LCG
    /// jumps every distance at no charge; a generator without a jump always discards.
    #[test]
    fn discarded_words_count_in_a_shards_load() {
        assert_eq!(load_of("mt19937", 1000), vec![0, 1_000_000]);
        assert_eq!(load_of("mt19937", 1_000_000), vec![0, 2 << 22]);
        assert_eq!(load_of("minstd", 1000), vec![0, 0]);
        assert_eq!(load_of("lfib607", 1000), vec![0, 1_000_000]);
    }

    /// The owner of each source's one whole check, for two sources of one run.
    fn owners(carried: Option<&Mutex<Vec<u64>>>) -> Vec<u32> {
        let (id, params) =
            crate::check::CheckParams::parse("birthday-spacings:n=2^18,d=2^30,t=2").unwrap();
        let battery = Battery {
            checks: vec![crate::check::build(&id, &params).unwrap()],
        };
        let spec = GeneratorSpec::parse("minstd").unwrap();
        let mut g = spec.build(Seed::Exact(1)).unwrap();
        (0..2)
            .map(|_| match battery.shares(g.as_mut(), 2, carried)[0] {
                Share::Whole(k) => k,
                Share::Split(_) => panic!("birthday spacings is not additive"),
            })
            .collect()
    }

    /// Balanced source by source, two sources with one whole check each put both in shard 0;
    /// with the load carried from the first source, the second's goes to shard 1.
    #[test]
    fn later_sources_even_out_the_load_earlier_ones_left() {
        assert_eq!(owners(None), vec![0, 0]);
        let carried = Mutex::new(Vec::new());
        assert_eq!(owners(Some(&carried)), vec![0, 1]);
        let load = carried.into_inner().unwrap();
        assert_eq!(load.len(), 2);
        assert_eq!(load[0], load[1], "{load:?}");
    }
}
