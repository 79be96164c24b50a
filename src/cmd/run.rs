//! `run`: the command line turned into a [`RunPlan`], carried out by a [`Session`], with bars
//! on a terminal, a partial report rewritten after every check, and the report, its CSV table
//! and its SVG of p-values written at the end.

use super::output::{self, Target};
use super::plan::load_scene;
use super::progress::Bar;
use crate::cmd::args::{Correction, FailOn, RunArgs};
use rngharness::Result;
use rngharness::check::Progress;
use rngharness::profile::{self, Profile};
use rngharness::report::{self, Envelope, Format, Report};
use rngharness::run::{Overrides, RunObserver, RunPlan, Session};
use rngharness::scene::Plan;
use std::sync::Mutex;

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
    };
    let plan = match (&args.scene, &args.profile_file, &args.profile) {
        (Some(s), _, _) => RunPlan::from_scene(Plan::from_scene(&load_scene(s)?)?, &overrides)?,
        (None, Some(f), _) => RunPlan::from_profile(Profile::from_file(f)?, &overrides)?,
        (None, None, Some(p)) => RunPlan::from_profile(Profile::built_in(p)?, &overrides)?,
        (None, None, None) => {
            RunPlan::from_profile(Profile::built_in(profile::DEFAULT_PROFILE)?, &overrides)?
        }
    };
    let session = Session::open(&plan)?;
    let target = Target::resolve(args.json.as_deref(), &args.out, || {
        let parts = plan.stem_parts();
        output::stem(&parts.iter().map(String::as_str).collect::<Vec<_>>())
    });
    let envelope = Envelope::new("run");
    let show = args.console.show_progress();
    let observer = Console {
        bar: Bar::new(),
        overall: Mutex::new(None),
        show,
        envelope: &envelope,
        target: target.path(),
        partial_error: Mutex::new(None),
    };
    let report = session.run(&observer)?;
    if let Some(e) = observer
        .partial_error
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
    {
        eprintln!("rngharness: warning: a partial report could not be written: {e}");
    }
    let json = envelope.wrap(&report).to_json();
    if let Some(p) = target.path() {
        for f in Format::SIDE_FILES {
            if let Some(bytes) = f.render(&report, &envelope) {
                output::file(&p.with_extension(f.extension()), bytes.as_bytes())?;
            }
        }
        output::file(p, json.as_bytes())?;
    }
    if !args.console.quiet {
        eprint!("{}", report::console::render(&report));
        if let Some(p) = target.path() {
            eprintln!("report: {}", p.display());
        }
    }
    if target == Target::Stdout {
        output::stdout(&json)?;
    }
    Ok(report.summary.exit_code)
}

/// The run on the console: bars on a terminal, the partial report rewritten after each check.
struct Console<'a> {
    bar: Bar,
    overall: Mutex<Option<indicatif::ProgressBar>>,
    show: bool,
    envelope: &'a Envelope,
    target: Option<&'a std::path::Path>,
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
        if let Some(p) = self.target
            && let Err(e) = output::file(p, self.envelope.wrap(report).to_json().as_bytes())
        {
            let mut slot = self.partial_error.lock().unwrap_or_else(|e| e.into_inner());
            slot.get_or_insert(e);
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
