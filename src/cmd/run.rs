//! `run`: the command line turned into a [`RunPlan`], carried out by a [`Session`], with bars
//! on a terminal, a partial report rewritten after every check, and the report, its CSV table
//! and its SVG of p-values written at the end.
//!
//! SIGINT and SIGTERM are caught (by a thread reading `signal-hook`'s iterator, so no code of
//! ours runs in a signal handler): the `cmd:` children's process groups are ended, the report
//! so far is written with `interrupted: true` (and its CSV and SVG beside it), and the process
//! exits with 130 (SIGINT) or 143 (SIGTERM), the shells' convention of 128 + the signal.
//! One lock orders every write of the report, so an interrupt never meets a half-written one.

use super::output::{self, Target};
use super::plan::load_scene;
use super::progress::Bar;
use crate::cmd::args::{Correction, FailOn, RunArgs};
use rngharness::check::Progress;
use rngharness::check::stream::registry;
use rngharness::generator::stream;
use rngharness::profile::{self, Profile};
use rngharness::report::progression::{self, Checkpoint};
use rngharness::report::{self, Envelope, Format, Report};
use rngharness::run::{Overrides, RunObserver, RunPlan, Session, policy, progressive};
use rngharness::scene::Plan;
use rngharness::{Error, Result};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// `rngharness run …`.
pub fn command(args: &RunArgs) -> Result<u8> {
    // Everything is parsed and validated before anything runs or is written.
    let overrides = Overrides {
        specs: args.specs.clone(),
        checks: args.checks.clone(),
        seed: args.seed.clone(),
        suspect_below: args.suspect_below,
        fail_below: args.fail_below,
        fail_on_suspect: args.fail_on == FailOn::Suspect,
        replicate: args.replicate,
        alpha: args.alpha,
        correction: match args.correction {
            Correction::Holm => report::Correction::Holm,
            Correction::Sidak => report::Correction::Sidak,
        },
        jobs: args.console.jobs,
        shard: args.shard.clone(),
    };
    if args.resume.is_some() && !args.accumulators.is_empty() {
        return Err(Error::invalid(
            "run --accumulators",
            "a resumed run goes on with the accumulators its state records: drop the flag",
        ));
    }
    let accumulators = (!args.accumulators.is_empty())
        .then(|| {
            registry::resolve(&args.accumulators, "run --accumulators")
                .map(|ids| ids.iter().map(|s| s.to_string()).collect::<Vec<_>>())
        })
        .transpose()?;
    let resumed = args.resume.as_deref().map(read_saved).transpose()?;
    let (overrides, progressive) = match &resumed {
        Some(saved) => {
            let (mut o, mut opts) = saved.run.overrides()?;
            o.jobs = args.console.jobs;
            opts.parallel = args.console.jobs != Some(1);
            (o, Some(opts))
        }
        None => {
            let p = args
                .until
                .as_deref()
                .map(|u| {
                    Ok::<_, Error>(progressive::Options {
                        until: progressive::Until::parse(u)?,
                        keep_going: args.keep_going,
                        parallel: args.console.jobs != Some(1),
                        accumulators: accumulators.clone(),
                    })
                })
                .transpose()?;
            (overrides, p)
        }
    };
    let plan = match (&args.scene, &args.profile_file, &args.profile) {
        _ if progressive.is_some() => RunPlan::progressive(&overrides)?,
        (Some(s), _, _) => RunPlan::from_scene(Plan::from_scene(&load_scene(s)?)?, &overrides)?,
        (None, Some(f), _) => RunPlan::from_profile(Profile::from_file(f)?, &overrides)?,
        (None, None, Some(p)) => RunPlan::from_profile(Profile::built_in(p)?, &overrides)?,
        (None, None, None) => {
            RunPlan::from_profile(Profile::built_in(profile::DEFAULT_PROFILE)?, &overrides)?
        }
    };
    // A resumed run writes its report where the first run's went: `X.state.json` → `X.json`.
    let resumed_json = args.resume.as_ref().and_then(|p| {
        let name = p.to_string_lossy();
        name.strip_suffix(STATE_SUFFIX)
            .map(|stem| format!("{stem}.json"))
    });
    let json = args.json.clone().or(resumed_json);
    let target = Target::resolve(json.as_deref(), &args.out, || {
        let mut parts = plan.stem_parts();
        // A run of chosen checks is named for them, not for the profile it borrowed.
        if !args.checks.is_empty() {
            parts[0] = output::checks_label(&args.checks);
        }
        output::stem(&parts.iter().map(String::as_str).collect::<Vec<_>>())
    });
    match args.source_timeout {
        Some(t) if !(t.is_finite() && t > 0.0) => {
            return Err(Error::invalid(
                "run --source-timeout",
                format!("must be a positive number of seconds, got {t}"),
            ));
        }
        t => stream::set_read_timeout(t.map(std::time::Duration::from_secs_f64)),
    }
    let envelope = Envelope::new("run");
    let mut first = Report::new(Some(plan.profile.clone()), Some(plan.run_seed));
    policy::record_gate(&mut first, &plan.gate);
    let writer = Arc::new(Writer {
        state: Mutex::new(State {
            latest: first,
            done: false,
        }),
        envelope: envelope.clone(),
        target: target.clone(),
        regular: target.is_regular_file(),
        extra: [(Format::Html, &args.html), (Format::Junit, &args.junit)]
            .into_iter()
            .filter_map(|(f, p)| p.clone().map(|p| (f, p)))
            .collect(),
        interrupting: AtomicBool::new(false),
    });
    catch_interrupts(&writer)?;
    let saved_run = progressive
        .as_ref()
        .map(|p| progressive::SavedRun::new(&plan, &overrides, p));
    let progressive = progressive.map(|o| (o, saved_run.expect("set with the options"), resumed));
    let result = carry_out(args, &plan, progressive.as_ref(), &target, &writer);
    // An interrupt ends the children, so the run may fail here on a closed stream: leave the
    // exit to the interrupt, which writes the partial report and exits with 130 / 143.
    if writer.interrupting.load(Ordering::SeqCst) {
        loop {
            std::thread::park();
        }
    }
    result
}

/// Open the sources, run, write the report; the exit status.
fn carry_out(
    args: &RunArgs,
    plan: &RunPlan,
    progressive: Option<&(
        progressive::Options,
        progressive::SavedRun,
        Option<progressive::Saved>,
    )>,
    target: &Target,
    writer: &Writer,
) -> Result<u8> {
    // Opening may block (a stalled `cmd:` source): an interrupt here writes the empty report.
    let session = Session::open(plan)?;
    // A progressive run prints a line per checkpoint instead of bars and per-check lines.
    let show = args.console.show_progress() && progressive.is_none();
    let observer = Console {
        bar: Bar::new(),
        overall: Mutex::new(None),
        show,
        lines: (args.console.progress_lines() && progressive.is_none())
            .then(|| Mutex::new(Lines::default())),
        checkpoint_lines: progressive.is_some() && !args.console.quiet,
        writer,
        partial_error: Mutex::new(None),
    };
    let report = match progressive {
        Some((opts, run, resume)) => {
            session.run_progressive(opts, run, resume.as_ref(), &observer)?
        }
        None => session.run(&observer)?,
    };
    if let Some(e) = observer
        .partial_error
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
    {
        eprintln!("rngharness: warning: a partial report could not be written: {e}");
    }
    let json = {
        let mut state = writer.lock();
        // An interrupt that began before this lock ended the children, and the run may have
        // ended only because its stream closed: the interrupt thread writes the partial report
        // and owns the exit, so this report (not interrupted, not partial) must not replace it.
        if writer.interrupting.load(Ordering::SeqCst) {
            return Ok(report.summary.exit_code);
        }
        state.done = true;
        writer.write_files(&report)?
    };
    if !args.console.quiet {
        eprint!("{}", report::console::render(&report));
    }
    // The paths even with -q: a CI log says where the reports are.
    if let Some(p) = target.path() {
        eprintln!("report: {}", p.display());
        if writer.regular {
            eprintln!(
                "report: {}",
                p.with_extension(Format::Html.extension()).display()
            );
        }
    }
    for (_, p) in &writer.extra {
        eprintln!("report: {}", p.display());
    }
    if *target == Target::Stdout {
        output::stdout(&json)?;
    }
    Ok(report.summary.exit_code)
}

/// The report so far, and whether the final one is being written.
struct State {
    latest: Report,
    done: bool,
}

/// Every write of the report goes through here, under one lock.
struct Writer {
    state: Mutex<State>,
    envelope: Envelope,
    target: Target,
    /// The target is (or leads to) a regular file: partial reports and side files are
    /// written; a device or FIFO gets the final document only.
    regular: bool,
    /// `--html` and `--junit`: formats written at the end to the paths the user named.
    extra: Vec<(Format, std::path::PathBuf)>,
    /// A signal arrived: the interrupt thread owns the exit.
    interrupting: AtomicBool,
}

impl Writer {
    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The side files (beside a regular file only) and the JSON file; the JSON text.
    fn write_files(&self, report: &Report) -> Result<String> {
        let json = self.envelope.wrap(report).to_json();
        if let Some(p) = self.target.path() {
            if self.regular {
                for f in Format::SIDE_FILES {
                    if let Some(bytes) = f.render(report, &self.envelope) {
                        output::file(&p.with_extension(f.extension()), bytes.as_bytes())?;
                    }
                }
            }
            output::file(p, json.as_bytes())?;
        }
        for (f, p) in &self.extra {
            if let Some(text) = f.render(report, &self.envelope) {
                output::file(p, text.as_bytes())?;
            }
        }
        Ok(json)
    }

    /// A partial report, rewritten in place of the last (a regular file only).
    fn partial(&self, report: &Report) -> Result<()> {
        let mut state = self.lock();
        if self.interrupting.load(Ordering::SeqCst) {
            // What finishes after a signal finished because of it (see `interrupted`).
            return Ok(());
        }
        state.latest = report.clone();
        match self.target.path() {
            Some(p) if self.regular && !state.done => {
                output::partial_file(p, self.envelope.wrap(report).to_json().as_bytes())
            }
            _ => Ok(()),
        }
    }

    /// A progressive run's checkpoint state, beside a regular report file
    /// (`X.json` → `X.state.json`), rewritten atomically at every checkpoint.
    fn saved(&self, state: &progressive::Saved) -> Result<()> {
        let _state = self.lock();
        match self.target.path() {
            Some(p) if self.regular => {
                let doc = Envelope::new(STATE_KIND).wrap(state).to_json();
                output::file(&state_path(p), doc.as_bytes())
            }
            _ => Ok(()),
        }
    }

    /// SIGINT (2) or SIGTERM (15) arrived: end the children, write what finished with
    /// `interrupted: true`, and exit with 128 + the signal.
    fn interrupted(&self, signal: i32) -> ! {
        self.interrupting.store(true, Ordering::SeqCst);
        // The report so far is held before the children end: a check that ends only because
        // its stream closed when they did has not finished, and must not enter the partial
        // report (it did, now and then, when the machine was busy).
        let state = self.lock();
        stream::end_children();
        rngharness::check::birthday64::remove_scratch();
        for dir in rngharness::check::birthday64_stream::live_scratch() {
            eprintln!(
                "rngharness: the streaming birthday64 leaves its kept words in `{}` for `run \
                 --resume`; remove that directory if the run will not be resumed",
                dir.display()
            );
        }
        let code = u8::try_from(128 + signal).unwrap_or(130);
        let name = if signal == signal_hook::consts::SIGTERM {
            "SIGTERM"
        } else {
            "SIGINT"
        };
        if !state.done {
            let mut report = state.latest.clone();
            report.partial = true;
            report.interrupted = true;
            policy::summarize(&mut report);
            report.summary.exit_code = code;
            match self.write_files(&report) {
                Ok(json) => {
                    if self.target == Target::Stdout {
                        let _ = output::stdout(&json);
                    }
                    let at = self.target.path().map(Path::display);
                    match at {
                        Some(p) => eprintln!(
                            "rngharness: interrupted by {name}: partial report ({} checks \
                             finished): {p}",
                            report.summary.checks
                        ),
                        None => eprintln!("rngharness: interrupted by {name}"),
                    }
                }
                Err(e) => eprintln!(
                    "rngharness: interrupted by {name}; the partial report could not be \
                     written: {e}"
                ),
            }
        }
        std::process::exit(i32::from(code));
    }
}

/// A thread that waits for SIGINT or SIGTERM and then stops the run through `writer`.
fn catch_interrupts(writer: &Arc<Writer>) -> Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])
        .map_err(|e| Error::io("run: SIGINT/SIGTERM handler", e))?;
    let writer = Arc::clone(writer);
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            writer.interrupted(signal);
        }
    });
    Ok(())
}

/// Off a terminal, one line per finished check: the checks already printed.
#[derive(Default)]
struct Lines {
    printed: std::collections::HashSet<(usize, String, String, Option<u64>)>,
    total: u64,
}

impl Lines {
    /// A line for every check of `report` not printed yet: `[k/N] spec check params: verdict
    /// p=… (seconds)`.
    fn print_new(&mut self, report: &Report) {
        for (i, g) in report.generators.iter().enumerate() {
            for c in &g.checks {
                let params = serde_json::to_string(&c.params).unwrap_or_default();
                if !self.printed.insert((i, c.id.clone(), params, c.seed)) {
                    continue;
                }
                let p = match &c.outcome.p_value {
                    Some(p) => {
                        let (upper, lower) = report::html::tails(p);
                        format!(" p={upper} lower={lower}")
                    }
                    None => String::new(),
                };
                let words: Vec<String> = c
                    .params
                    .iter()
                    .map(|(k, v)| format!("{k}={}", v.to_string().trim_matches('"')))
                    .collect();
                let words = if words.is_empty() {
                    String::new()
                } else {
                    format!(" {}", words.join(","))
                };
                eprintln!(
                    "[{}/{}] {} {}{words}: {}{p} ({:.2}s)",
                    self.printed.len(),
                    self.total,
                    g.spec,
                    c.id,
                    c.outcome.verdict.label(),
                    c.seconds
                );
            }
        }
    }
}

/// The run on the console: bars on a terminal, the partial report rewritten after each check.
struct Console<'a> {
    bar: Bar,
    overall: Mutex<Option<indicatif::ProgressBar>>,
    show: bool,
    /// Off a terminal (unless `--no-progress` or `-q`): a line per finished check.
    lines: Option<Mutex<Lines>>,
    /// A progressive run (unless `-q`): a line per checkpoint, on a terminal or not.
    checkpoint_lines: bool,
    writer: &'a Writer,
    partial_error: Mutex<Option<rngharness::Error>>,
}

impl RunObserver for Console<'_> {
    fn checks(&self) -> &dyn Progress {
        if self.show {
            &self.bar
        } else {
            &rngharness::check::NoProgress
        }
    }
    fn begin(&self, total: u64) {
        if let Some(l) = &self.lines {
            l.lock().unwrap_or_else(|e| e.into_inner()).total = total;
        }
        if !self.show {
            return;
        }
        // The run's own bar: checks finished out of all planned (per-check bars appear
        // beneath it for long checks such as Brent's walk).
        let b = self.bar.multi.add(indicatif::ProgressBar::new(total));
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg:32} [{bar:30}] {pos}/{len} checks {elapsed_precise} (eta {eta})",
        ) {
            b.set_style(style.progress_chars("=> "));
        }
        *self.overall.lock().unwrap_or_else(|e| e.into_inner()) = Some(b);
    }
    fn source(&self, spec: &str) {
        if let Some(b) = &*self.overall.lock().unwrap_or_else(|e| e.into_inner()) {
            b.set_message(spec.to_string());
        }
    }
    fn finished(&self, done: u64) {
        if let Some(b) = &*self.overall.lock().unwrap_or_else(|e| e.into_inner()) {
            b.set_position(done);
        }
    }
    fn partial(&self, report: &Report) {
        if let Some(l) = &self.lines {
            l.lock()
                .unwrap_or_else(|e| e.into_inner())
                .print_new(report);
        }
        if let Err(e) = self.writer.partial(report) {
            let mut slot = self.partial_error.lock().unwrap_or_else(|e| e.into_inner());
            slot.get_or_insert(e);
        }
    }
    fn saved(&self, state: &progressive::Saved) {
        if let Err(e) = self.writer.saved(state) {
            let mut slot = self.partial_error.lock().unwrap_or_else(|e| e.into_inner());
            slot.get_or_insert(e);
        }
    }
    fn checkpoint(&self, spec: &str, cp: &Checkpoint) {
        if self.checkpoint_lines {
            eprintln!("{}", checkpoint_line(spec, cp));
        }
    }
    fn end(&self) {
        if let Some(b) = self
            .overall
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
        {
            b.finish_and_clear();
        }
    }
}

/// One checkpoint of a progressive run, as PractRand prints it: the source, the length, the
/// time, and the anomalies (suspect or failed checks with their p-values) or "no anomalies".
fn checkpoint_line(spec: &str, cp: &Checkpoint) -> String {
    let anomalies: Vec<String> = cp
        .anomalies()
        .map(|r| {
            let p = r
                .p_value
                .map(|p| format!(" {}", short_p(&p)))
                .unwrap_or_default();
            format!("{} {}{p}", r.verdict.label(), r.check)
        })
        .collect();
    let power = if cp.bytes.is_power_of_two() {
        format!("2^{}", cp.bytes.trailing_zeros())
    } else {
        format!("2^{:.2}", cp.log2_bytes)
    };
    format!(
        "rngharness: {spec}: {power} bytes ({}) in {:.1} s: {}",
        progression::human_bytes(cp.bytes),
        cp.seconds,
        if anomalies.is_empty() {
            "no anomalies".to_string()
        } else {
            anomalies.join("; ")
        }
    )
}

/// `p=1.2e-5`, `p=1e-798` (beyond f64, from the log), or `1-p=3e-12` for a too-regular value.
fn short_p(p: &rngharness::stats::PValue) -> String {
    let (name, l10) = if p.low_p_side() {
        ("p", p.log10_p())
    } else {
        ("1-p", p.log10_one_minus_p())
    };
    if l10 < -300.0 {
        format!("{name}=1e{:.0}", l10)
    } else {
        format!("{name}={:.2e}", 10f64.powf(l10))
    }
}

/// The kind of a progressive run's checkpoint state document.
const STATE_KIND: &str = "run-state";

/// What a report's checkpoint state file is named after: `X.json` → `X.state.json`.
const STATE_SUFFIX: &str = ".state.json";

/// The checkpoint state file beside a report.
fn state_path(report: &Path) -> std::path::PathBuf {
    report.with_extension(&STATE_SUFFIX[1..])
}

/// Read a checkpoint state written by a progressive run of this version; an error names the
/// file and what is wrong with it.
fn read_saved(path: &Path) -> Result<progressive::Saved> {
    let what = format!("run --resume {}", path.display());
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(what.clone(), e))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| Error::invalid(what.clone(), format!("not JSON: {e}")))?;
    if v["kind"] != STATE_KIND {
        return Err(Error::invalid(
            what,
            format!(
                "not a progressive run's checkpoint state (kind {}, want \"{STATE_KIND}\")",
                v["kind"]
            ),
        ));
    }
    let version = env!("CARGO_PKG_VERSION");
    if v["tool"]["version"] != version {
        return Err(Error::invalid(
            what,
            format!(
                "written by version {} of the tool, this is {version}: rerun from the start",
                v["tool"]["version"]
            ),
        ));
    }
    serde_json::from_value(v).map_err(|e| Error::invalid(what, format!("damaged state: {e}")))
}
