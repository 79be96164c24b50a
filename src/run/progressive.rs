//! Progressive runs (`run SPEC --until SIZE`): one stream read at doubling lengths through
//! the streaming battery ([`crate::check::stream`]), every check evaluated on everything
//! read so far at each checkpoint, stopping at the first failure — PractRand's way of
//! answering "how much output does this generator survive?".
//!
//! One generator instance (the run seed's, or the stream) feeds every check, so a length
//! means what it says: at the checkpoint of 2^k bytes every check has seen the same 2^k
//! bytes. A reader thread fills blocks of [`BLOCK`] words ahead (four in flight) while the
//! checks consume the previous block on the worker pool, so generation and testing overlap on
//! two cores. Memory is independent of the length: the blocks and the accumulators' counts.
//!
//! The accumulators are the default battery ([`stream::battery`]) or those chosen with
//! `--accumulators` ([`Options::accumulators`], ids of [`stream::registry`]); a choice is
//! recorded in the row's [`Progression::accumulators`] and the saved run, so a resume builds
//! the same ones and a merge refuses shards of different choices.
//!
//! Checkpoints are at 2^25, 2^26, … bytes (PractRand's lengths), and at the `--until`
//! length or the end of a finite stream when those are not a power of two. A run stops after
//! the first checkpoint where a check FAILs, unless `--keep-going`; a check's row in the
//! report is its outcome at the first checkpoint where it failed, else at the last one.
//!
//! False alarms: with the default bands a check is judged at every checkpoint, so a run to
//! 2^33 bytes makes 9 looks at each of 6 checks (54 p-values, not independent): by the union
//! bound a good generator's chance of some FAIL is below 54·1e-10 ≈ 5·10^−9, of some *suspect*
//! below 54·1e-3 ≈ 5 % (a suspect never stops a run).

use super::observer::RunObserver;
use super::plan::RunPlan;
use super::policy;
use crate::check::stream::{self, Accumulator};
use crate::generator::core::skip;
use crate::generator::draw::derive_seed;
use crate::generator::{Generator, Seed};
use crate::outcome::{Outcome, Verdict};
use crate::report::progression::{
    Checkpoint, CheckpointResult, FirstFailure, Progression, Stopped, Substream,
};
use crate::report::{CheckReport, GeneratorReport, Report};
use crate::stats::Bands;
use crate::{Error, Result};
use std::time::Instant;

/// Words per block handed from the reader to the checks.
pub use crate::check::stream::drive::BLOCK;

pub use super::checkpoint::{FIRST_CHECKPOINT, Options, Saved, SavedRun, Until};

/// Where a source's progressive run starts: from nothing, or from a saved checkpoint.
pub struct Start<'a> {
    /// The saved row and states of this source, if resuming it.
    pub resume: Option<&'a Saved>,
    /// What to record in each checkpoint's [`Saved`] (the run, the sources done).
    pub run: &'a SavedRun,
}

/// The bytes per word of a source the streaming battery can read: full-range words of 8,
/// 16, 32 or 64 bits (the lowest value may be missing, as 0 is from xorshift); an error
/// naming the source otherwise.
pub fn word_bytes(spec: &str, g: &dyn Generator) -> Result<u32> {
    crate::check::streamed::word_bytes(g, spec)
        .map_err(|why| Error::invalid("run --until", format!("`{spec}`: {why}")))
}

/// Run the streaming battery on one opened source; its report row. `base` is the report of
/// the sources before it (for partial reports).
pub fn run_source(
    plan: &RunPlan,
    index: usize,
    mut g: Box<dyn Generator>,
    opts: &Options,
    base: &Report,
    start: &Start<'_>,
    observer: &dyn RunObserver,
) -> Result<GeneratorReport> {
    let source = &plan.sources[index];
    let spec = source.spec.canonical();
    let seedable = source.spec.is_seedable();
    let wb = word_bytes(&spec, g.as_ref())? as u64;
    let bits = g.bits();
    let mut accs = chosen(opts.accumulators.as_deref(), bits, "run --accumulators")?;
    let labels: Vec<String> = accs.iter().map(|a| stream::label(a.as_ref())).collect();
    let bands = plan.gate.bands;
    let mut limit_words = match opts.until {
        Until::Bytes(b) => Some(b / wb),
        Until::Fail => None,
    };
    // A shard reads its share of the run's length from its own substream.
    let substream = match plan.shard {
        Some(mark) => {
            let (i, n) = (mark.index.unwrap_or(0) as u64, mark.count as u64);
            let share = limit_words.map(|l| l / n).ok_or_else(|| {
                Error::invalid(
                    "--shard",
                    "a sharded progressive run needs a length (--until SIZE, the whole run's: \
                     each shard reads SIZE/COUNT), not --until fail",
                )
            })?;
            limit_words = Some(share);
            Some(shard_substream(source, &mut g, i, share)?)
        }
        None => None,
    };
    let mut row = GeneratorReport {
        spec: spec.clone(),
        seed: seedable.then_some(source.seed),
        bits,
        range: {
            let (a, b) = g.range();
            [a, b]
        },
        uniform_map: g.uniform_map().describe(),
        checks: Vec::new(),
        expected: None,
        as_expected: None,
        progression: Some(Progression {
            until_bytes: limit_words.map(|w| w * wb),
            keep_going: opts.keep_going,
            bytes: 0,
            word_bytes: wb as u32,
            stopped: Stopped::Until,
            first_failure: None,
            checkpoints: Vec::new(),
            seconds: 0.0,
            substream,
            accumulators: opts.accumulators.clone(),
        }),
    };
    let t0 = Instant::now();
    // The outcome each check is reported with: at its first failure, else the latest.
    let mut kept: Vec<Option<(Outcome, bool)>> = vec![None; accs.len()];
    let mut next_cp = FIRST_CHECKPOINT / wb;
    let mut words = 0u64;
    if let Some(saved) = start.resume {
        words = resume(
            saved,
            &spec,
            g.as_mut(),
            &mut accs,
            &labels,
            &mut kept,
            &mut row,
        )?;
        while next_cp <= words {
            next_cp *= 2;
        }
    }
    let t_offset = row.progression.as_ref().map_or(0.0, |p| p.seconds);
    let mut ended = Stopped::EndOfStream;
    let (err, _) = stream::drive::drive(
        g.as_mut(),
        limit_words.map(|l| l.saturating_sub(words)),
        opts.parallel,
        &mut accs,
        |accs, fed| {
            words += fed.got as u64;
            let at_limit = limit_words == Some(words);
            let short = fed.short && !at_limit;
            if !(words == next_cp || at_limit || (short && words > 0)) {
                return false;
            }
            let mut cp = checkpoint(accs, &labels, &bands, words * wb, t0, t_offset);
            if plan.shard.is_some() {
                cp.states = Some(accs.iter().map(|a| a.state()).collect());
            }
            let failed = record(&mut kept, accs, &bands, &cp, &mut row);
            observer.checkpoint(&spec, &cp);
            let prog = row.progression.as_mut().expect("a progressive row");
            prog.checkpoints.push(cp);
            prog.bytes = words * wb;
            prog.seconds = t_offset + t0.elapsed().as_secs_f64();
            row.checks = reports(accs, &kept, &row, plan);
            observer.saved(&Saved {
                run: start.run.clone(),
                done: base.generators.clone(),
                current: row.clone(),
                words,
                states: labels
                    .iter()
                    .cloned()
                    .zip(accs.iter().map(|a| a.state()))
                    .collect(),
            });
            let mut partial = base.clone();
            partial.generators.push(row.clone());
            // A shard's states go in its final report and its saved state only: `merge`
            // takes no partial report (as for the tallies of a fixed-size shard).
            for g in &mut partial.generators {
                for cp in g.progression.iter_mut().flat_map(|p| &mut p.checkpoints) {
                    cp.states = None;
                }
            }
            policy::summarize(&mut partial);
            observer.partial(&partial);
            while next_cp <= words {
                next_cp *= 2;
            }
            if failed && !opts.keep_going {
                ended = Stopped::FirstFailure;
                return true;
            }
            if at_limit {
                ended = Stopped::Until;
                return true;
            }
            false
        },
    );
    // A source ended by us (first failure, limit) is not asked for its error.
    let read_error = err.filter(|_| ended == Stopped::EndOfStream);
    row.progression.as_mut().expect("a progressive row").stopped = ended;
    if words == 0 {
        return Err(read_error
            .unwrap_or_else(|| Error::invalid("run --until", format!("`{spec}` gave no words"))));
    }
    if let Some(e) = read_error {
        return Err(e);
    }
    let prog = row.progression.as_mut().expect("a progressive row");
    prog.bytes = words * wb;
    prog.seconds = t_offset + t0.elapsed().as_secs_f64();
    row.checks = reports(&accs, &kept, &row, plan);
    Ok(row)
}

/// The accumulators of a choice (`None`: the default battery) for words of `bits` bits; an
/// error naming `what` and an id that is not registered.
fn chosen(ids: Option<&[String]>, bits: u32, what: &str) -> Result<Vec<Box<dyn Accumulator>>> {
    match ids {
        None => Ok(stream::battery(bits)),
        Some(ids) => stream::registry::build_named(ids, bits, what),
    }
}

/// The ids a recorded choice stands for (`None`: the default battery's), to compare choices
/// written either way.
fn resolved(ids: Option<&[String]>) -> Vec<String> {
    match ids {
        Some(ids) => ids.to_vec(),
        None => stream::registry::default_ids()
            .into_iter()
            .map(String::from)
            .collect(),
    }
}

/// A choice of accumulators as a message names it.
fn choice_text(ids: Option<&[String]>) -> String {
    match ids {
        None => "the default battery".to_string(),
        Some(ids) => format!("`{}`", ids.join(",")),
    }
}

/// Put shard `i`'s generator at its substream: a seeded built-in with a jump reads the run
/// seed's stream from word i·share (exactly where a single run of the whole length would
/// be); one without gets a seed derived from (run seed, shard); a file was opened at its
/// byte range by the session.
fn shard_substream(
    source: &super::plan::PlannedSource,
    g: &mut Box<dyn Generator>,
    i: u64,
    share: u64,
) -> Result<Substream> {
    if !source.spec.is_seedable() {
        return Ok(Substream {
            method: "byte range".into(),
            start_word: None,
            seed: None,
            note: None,
        });
    }
    if g.advance(0) {
        let start = i.saturating_mul(share);
        let (how, _) = skip(g.as_mut(), start);
        return Ok(Substream {
            method: how.into(),
            start_word: Some(start),
            seed: None,
            note: None,
        });
    }
    let derived = derive_seed(source.seed, &format!("progressive shard {i}"));
    *g = source.spec.build(Seed::Derived(derived))?;
    Ok(Substream {
        method: "derived seed".into(),
        start_word: None,
        seed: Some(derived),
        note: None,
    })
}

/// Go on from a saved checkpoint: check that it belongs to this source and battery, pass
/// over the words already tested (a seeded built-in regenerates them — cheap beside testing
/// them —, a stream must deliver the same bytes from its start), restore every accumulator
/// and the row so far; the words already read.
fn resume(
    saved: &Saved,
    spec: &str,
    g: &mut dyn Generator,
    accs: &mut [Box<dyn Accumulator>],
    labels: &[String],
    kept: &mut [Option<(Outcome, bool)>],
    row: &mut GeneratorReport,
) -> Result<u64> {
    let bad = |why: String| Error::invalid("run --resume", why);
    if saved.current.spec != spec {
        return Err(bad(format!(
            "the saved checkpoint is of `{}`, not `{spec}`",
            saved.current.spec
        )));
    }
    let recorded = saved
        .current
        .progression
        .as_ref()
        .and_then(|p| p.accumulators.as_deref());
    if resolved(recorded) != resolved(saved.run.accumulators.as_deref()) {
        return Err(bad(format!(
            "the saved checkpoint's row ran {} but its run asks for {}",
            choice_text(recorded),
            choice_text(saved.run.accumulators.as_deref())
        )));
    }
    if saved.states.len() != accs.len() || saved.states.iter().zip(labels).any(|((l, _), m)| l != m)
    {
        let saved_labels: Vec<&str> = saved.states.iter().map(|(l, _)| l.as_str()).collect();
        return Err(bad(format!(
            "the saved checkpoint holds the accumulators `{}`, not the `{}` this run builds \
             (another choice, or another version)",
            saved_labels.join(", "),
            labels.join(", ")
        )));
    }
    for (a, (_, st)) in accs.iter_mut().zip(&saved.states) {
        a.restore(st)?;
    }
    if accs.iter().any(|a| a.words() != saved.words) {
        return Err(bad(
            "the saved states disagree on the words read".to_string()
        ));
    }
    let mut scratch = vec![0u64; BLOCK];
    let mut left = saved.words;
    while left > 0 {
        let want = left.min(BLOCK as u64) as usize;
        let got = g.fill_words(&mut scratch[..want]);
        left -= got as u64;
        if got < want {
            return Err(g.take_error().unwrap_or_else(|| {
                bad(format!(
                    "`{spec}` ended {left} words before the saved checkpoint's {} words",
                    saved.words
                ))
            }));
        }
    }
    *row = saved.current.clone();
    // A check that failed before keeps the outcome it failed with.
    for (i, k) in kept.iter_mut().enumerate() {
        let failed_before = row.progression.as_ref().is_some_and(|p| {
            p.checkpoints
                .iter()
                .any(|c| c.results.get(i).is_some_and(|r| r.verdict == Verdict::Fail))
        });
        if failed_before && let Some(c) = row.checks.get(i) {
            *k = Some((c.outcome.clone(), true));
        }
    }
    Ok(saved.words)
}

/// Every check's verdict and p-value on what its accumulator holds.
fn judged(
    accs: &[Box<dyn Accumulator>],
    labels: &[String],
    bands: &Bands,
) -> Vec<CheckpointResult> {
    accs.iter()
        .zip(labels)
        .map(|(a, l)| {
            let o = a.evaluate(bands);
            CheckpointResult {
                check: l.clone(),
                verdict: o.verdict,
                p_value: o.p_value,
            }
        })
        .collect()
}

/// Evaluate every check on everything read so far.
fn checkpoint(
    accs: &[Box<dyn Accumulator>],
    labels: &[String],
    bands: &Bands,
    bytes: u64,
    t0: Instant,
    t_offset: f64,
) -> Checkpoint {
    let results = judged(accs, labels, bands);
    Checkpoint {
        bytes,
        log2_bytes: (bytes as f64).log2(),
        seconds: t_offset + t0.elapsed().as_secs_f64(),
        results,
        states: None,
    }
}

/// Keep each check's outcome (its first failure sticks); note the run's first failure.
/// True when a check failed at this checkpoint.
fn record(
    kept: &mut [Option<(Outcome, bool)>],
    accs: &[Box<dyn Accumulator>],
    bands: &Bands,
    cp: &Checkpoint,
    row: &mut GeneratorReport,
) -> bool {
    for (k, a) in kept.iter_mut().zip(accs) {
        if matches!(k, Some((_, true))) {
            continue;
        }
        let o = a.evaluate(bands);
        let failed = o.verdict == Verdict::Fail;
        *k = Some((o, failed));
    }
    let worst = cp
        .results
        .iter()
        .filter(|r| r.verdict == Verdict::Fail)
        .min_by(|a, b| {
            let t = |r: &CheckpointResult| r.p_value.map_or(0.0, |p| p.ln_min_tail());
            t(a).total_cmp(&t(b))
        });
    let prog = row.progression.as_mut().expect("a progressive row");
    if let (Some(w), None) = (worst, &prog.first_failure) {
        prog.first_failure = Some(FirstFailure {
            bytes: cp.bytes,
            log2_bytes: cp.log2_bytes,
            check: w.check.clone(),
            p_value: w.p_value,
        });
    }
    worst.is_some()
}

/// The report rows of the checks.
fn reports(
    accs: &[Box<dyn Accumulator>],
    kept: &[Option<(Outcome, bool)>],
    row: &GeneratorReport,
    plan: &RunPlan,
) -> Vec<CheckReport> {
    rows_of(accs, kept, row, &plan.gate.bands)
}

/// [`reports`] with the bands given.
fn rows_of(
    accs: &[Box<dyn Accumulator>],
    kept: &[Option<(Outcome, bool)>],
    row: &GeneratorReport,
    bands: &Bands,
) -> Vec<CheckReport> {
    let seconds = row.progression.as_ref().map_or(0.0, |p| p.seconds);
    accs.iter()
        .zip(kept)
        .map(|(a, k)| CheckReport {
            id: a.id().to_string(),
            params: a.params(),
            seed: row.seed,
            seed_kind: if row.seed.is_some() {
                "run seed: one stream through every check".to_string()
            } else {
                "stream".to_string()
            },
            outcome: k
                .as_ref()
                .map(|(o, _)| o.clone())
                .unwrap_or_else(|| a.evaluate(bands)),
            seconds,
            replications: Vec::new(),
            adjusted_p: None,
            shard: None,
        })
        .collect()
}

/// One source's row of a merged progressive run from its shards' rows (in shard order):
/// at each checkpoint every shard reached, a fresh battery absorbs the shards' states there
/// (their counts summed exactly) and is judged once, as one run over all those words would
/// be; the rows of the checks, the first failure and the stop follow as in a single run.
///
/// Shards that stopped at different checkpoints (one failed first, or ran out of its byte
/// range) are merged over the checkpoints they all reached — the common prefix —, and the
/// merged row says so in `progression.substream.note`.
pub fn merge_shards(rows: &[&GeneratorReport], bands: &Bands) -> Result<GeneratorReport> {
    let refuse = |why: String| Error::invalid("merge", why);
    let g0 = rows[0];
    let progs: Vec<&Progression> = rows
        .iter()
        .map(|g| {
            g.progression.as_ref().ok_or_else(|| {
                refuse(format!(
                    "`{}`: a progressive shard's row has no checkpoints",
                    g.spec
                ))
            })
        })
        .collect::<Result<_>>()?;
    let shortest = progs.iter().map(|p| p.checkpoints.len()).min().unwrap_or(0);
    let common = (0..shortest)
        .take_while(|&j| {
            progs
                .iter()
                .all(|p| p.checkpoints[j].bytes == progs[0].checkpoints[j].bytes)
        })
        .count();
    if common == 0 {
        return Err(refuse(format!(
            "`{}`: the shards have no checkpoint in common",
            g0.spec
        )));
    }
    let choice = progs[0].accumulators.as_deref();
    if let Some(k) = progs
        .iter()
        .position(|p| resolved(p.accumulators.as_deref()) != resolved(choice))
    {
        return Err(refuse(format!(
            "`{}`: shard 0 ran {} but shard {k} ran {}: merge shards of one choice of \
             accumulators",
            g0.spec,
            choice_text(choice),
            choice_text(progs[k].accumulators.as_deref())
        )));
    }
    let mut accs = chosen(choice, g0.bits, "merge")?;
    let labels: Vec<String> = accs.iter().map(|a| stream::label(a.as_ref())).collect();
    let p0 = progs[0];
    let mut row = GeneratorReport {
        checks: Vec::new(),
        as_expected: None,
        progression: Some(Progression {
            until_bytes: progs.iter().map(|p| p.until_bytes).sum::<Option<u64>>(),
            keep_going: p0.keep_going,
            bytes: 0,
            word_bytes: p0.word_bytes,
            stopped: Stopped::Until,
            first_failure: None,
            checkpoints: Vec::new(),
            seconds: progs.iter().map(|p| p.seconds).sum(),
            substream: None,
            accumulators: p0.accumulators.clone(),
        }),
        ..g0.clone()
    };
    let mut kept: Vec<Option<(Outcome, bool)>> = vec![None; accs.len()];
    let mut stopped_early = false;
    for j in 0..common {
        accs = chosen(choice, g0.bits, "merge")?;
        for (k, p) in progs.iter().enumerate() {
            let states = p.checkpoints[j].states.as_ref().ok_or_else(|| {
                refuse(format!(
                    "`{}`: shard {k}'s checkpoint {j} holds no accumulator states",
                    g0.spec
                ))
            })?;
            if states.len() != accs.len()
                || p.checkpoints[j]
                    .results
                    .iter()
                    .zip(&labels)
                    .any(|(r, l)| &r.check != l)
            {
                return Err(refuse(format!(
                    "`{}`: shard {k} ran another streaming battery (another version)",
                    g0.spec
                )));
            }
            for (a, s) in accs.iter_mut().zip(states) {
                a.absorb(s)?;
            }
        }
        let bytes: u64 = progs.iter().map(|p| p.checkpoints[j].bytes).sum();
        let cp = Checkpoint {
            bytes,
            log2_bytes: (bytes as f64).log2(),
            seconds: progs
                .iter()
                .map(|p| p.checkpoints[j].seconds)
                .fold(0.0, f64::max),
            results: judged(&accs, &labels, bands),
            states: Some(accs.iter().map(|a| a.state()).collect()),
        };
        let failed = record(&mut kept, &accs, bands, &cp, &mut row);
        let prog = row.progression.as_mut().expect("a progressive row");
        prog.bytes = bytes;
        prog.checkpoints.push(cp);
        if failed && !p0.keep_going {
            prog.stopped = Stopped::FirstFailure;
            stopped_early = j + 1 < common || progs.iter().any(|p| p.checkpoints.len() > j + 1);
            break;
        }
    }
    let prog = row.progression.as_mut().expect("a progressive row");
    let merged = prog.checkpoints.len();
    if prog.stopped != Stopped::FirstFailure {
        // The stop of a shard that went no further than the merge.
        prog.stopped = progs
            .iter()
            .find(|p| p.checkpoints.len() == common)
            .map_or(Stopped::Until, |p| p.stopped);
    }
    let counts: Vec<String> = progs
        .iter()
        .map(|p| p.checkpoints.len().to_string())
        .collect();
    let uneven = progs.iter().any(|p| p.checkpoints.len() != common);
    prog.substream = Some(Substream {
        method: "merged".into(),
        start_word: None,
        seed: None,
        note: Some(if uneven && !stopped_early {
            format!(
                "the shards stopped at different checkpoints ({} of them): merged over the \
                 {common} every shard reached",
                counts.join(", ")
            )
        } else {
            format!(
                "{merged} checkpoint{} merged from {} shards",
                if merged == 1 { "" } else { "s" },
                progs.len()
            )
        }),
    });
    row.checks = rows_of(&accs, &kept, &row, bands);
    Ok(row)
}
