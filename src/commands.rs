//! Carrying out the commands: the glue between the CLI types, the battery and the writers.

use crate::check::{
    self, Battery, BatteryOptions, CheckParams, NoProgress, Outcome, Progress, Verdict,
};
use crate::cli::{Cli, Command, Correction, FailOn, GenArgs, GenFormat, RunArgs};
use crate::generator::spec::{BUILT_INS, parse_number};
use crate::generator::stream::FORMAT_NAMES;
use crate::generator::{GeneratorSpec, Seed};
use crate::profile::{self, Profile};
use crate::report::{self, CheckReport, GeneratorReport, Report};
use crate::stats::Bands;
use crate::{Error, Result};
use clap::Parser;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::sync::Mutex;

/// The run seed when neither the command line nor the profile gives one (TestU01's
/// customary seed, also used by `../shared/reference/testu01_smallcrush.md`).
pub const DEFAULT_SEED: u64 = 12345;

/// Carry out a parsed command line; returns the exit status.
pub fn main(cli: Cli) -> u8 {
    let command = match cli.command {
        Some(c) => c,
        None => Cli::parse_from(["rngharness", "run"])
            .command
            .expect("`run` parses"),
    };
    let result = match command {
        Command::Run(args) => run(&args),
        Command::Gen(args) => gen_words(&args),
        Command::List => list(),
        Command::Plan(args) => plan(&args),
        Command::Render(args) => render(&args),
        Command::Bench(args) => crate::bench::cli::command(&args),
        Command::Sampler(args) => crate::sampler::cli::command(&args),
        Command::Lattice(args) => crate::lattice::command(&args),
        Command::Dist(args) => {
            crate::dist::dist_json(&args).and_then(|text| emit(&args.json, &text))
        }
        Command::Table(args) => crate::dist::table_text(&args).and_then(|text| emit("-", &text)),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("rngharness: error: {e}");
            2
        }
    }
}

/// Progress bars on stderr when it is a terminal: one per running check (checks run in
/// parallel, each on one worker thread, so bars are kept per thread).
struct Bar {
    multi: indicatif::MultiProgress,
    bars: Mutex<std::collections::HashMap<std::thread::ThreadId, indicatif::ProgressBar>>,
}

impl Bar {
    fn new() -> Self {
        Bar {
            multi: indicatif::MultiProgress::new(),
            bars: Mutex::new(Default::default()),
        }
    }
}

impl Progress for Bar {
    fn start(&self, message: &str, total: u64) {
        let bar = self.multi.add(indicatif::ProgressBar::new(total));
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg:32} [{bar:30}] {percent:>3}% {elapsed_precise} (eta {eta})",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(message.to_string());
        let old = self
            .bars
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(std::thread::current().id(), bar);
        if let Some(b) = old {
            b.finish_and_clear();
        }
    }
    fn set(&self, done: u64) {
        if let Some(b) = self
            .bars
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(&std::thread::current().id())
        {
            b.set_position(done);
        }
    }
    fn finish(&self) {
        if let Some(b) = self
            .bars
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .remove(&std::thread::current().id())
        {
            b.finish_and_clear();
        }
    }
}

fn parse_seed(text: &str) -> Result<u64> {
    if text == "random" {
        use std::hash::{BuildHasher, Hasher};
        let mut h = std::collections::hash_map::RandomState::new().build_hasher();
        h.write_u64(std::process::id() as u64);
        return Ok(h.finish());
    }
    let v = parse_number(text, "--seed")?;
    u64::try_from(v).map_err(|_| Error::invalid("--seed", format!("`{text}` is beyond 2^64 - 1")))
}

/// The seed for `spec`: its own, the command line's, or the default — a default that is not
/// a valid seed for this generator (e.g. 12345 ≥ m) is mapped into its valid seeds.
fn seed_for(spec: &GeneratorSpec, cli: Option<u64>, default: u64) -> Result<u64> {
    let s = spec.resolve_seed(cli, default)?;
    if let Some(p) = spec.lcg_params()
        && spec.spec_seed().is_none()
        && cli.is_none()
        && p.check_seed(s, "default").is_err()
    {
        return Ok(p.reduce_seed(s));
    }
    Ok(s)
}

fn slug(text: &str) -> String {
    let s: String = text
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    s.chars().take(60).collect()
}

fn render(args: &crate::cli::RenderArgs) -> Result<u8> {
    if !(8..=2048).contains(&args.size) {
        return Err(Error::invalid(
            "--size",
            format!("must be in 8..=2048, got {}", args.size),
        ));
    }
    if !(1..=4096).contains(&args.spp) {
        return Err(Error::invalid(
            "--spp",
            format!("must be in 1..=4096, got {}", args.spp),
        ));
    }
    let images = crate::bench::picture::render_all(args.size, args.spp, args.seed)?;
    let names = [
        "minstd-per-pixel",
        "mt19937-per-pixel",
        "uniform-equal-time",
        "cosine-equal-time",
        "reference",
    ];
    let mut summary = Vec::new();
    for (img, name) in images.iter().zip(names) {
        let path = args.out.join(format!("render-{name}.png"));
        report::json::write_atomic(&path, &crate::bench::picture::to_png(img)?)?;
        eprintln!(
            "{:<28} {:<62} rmse {}  {:.2}s",
            path.display(),
            img.label,
            img.rmse
                .map(|r| format!("{r:.4}"))
                .unwrap_or_else(|| "-".into()),
            img.seconds
        );
        summary.push(serde_json::json!({ "file": path.display().to_string(), "image": img }));
    }
    let mut j = serde_json::to_string_pretty(&summary).expect("plain data serializes");
    j.push('\n');
    report::json::write_atomic(&args.out.join("render.json"), j.as_bytes())?;
    Ok(0)
}

fn plan(args: &crate::cli::PlanArgs) -> Result<u8> {
    let scene = crate::scene::Scene::load(&args.scene)?;
    let plan = crate::scene::Plan::from_scene(&scene)?;
    let text = plan.to_text();
    let code = if plan.adequate() { 0 } else { 1 };
    match args.json.as_deref() {
        Some("-") => {
            eprint!("{text}");
            let mut j = serde_json::to_string_pretty(&plan).expect("plain data serializes");
            j.push('\n');
            emit("-", &j)?;
        }
        Some(path) => {
            let mut j = serde_json::to_string_pretty(&plan).expect("plain data serializes");
            j.push('\n');
            emit(path, &j)?;
            emit("-", &text)?;
        }
        None => {
            emit("-", &text)?;
        }
    }
    Ok(code)
}

fn run(args: &RunArgs) -> Result<u8> {
    // Everything is parsed and validated before anything runs or is written.
    let scene_plan = match &args.scene {
        Some(s) => Some(crate::scene::Plan::from_scene(&crate::scene::Scene::load(
            s,
        )?)?),
        None => None,
    };
    let profile = match (&args.profile_file, &args.profile, &scene_plan) {
        (_, _, Some(p)) => Profile {
            name: format!("scene-{}", p.scene.name),
            description: format!("the checks scene `{}` needs", p.scene.name),
            seed: None,
            generators: vec![p.scene.generator.clone()],
            expect: Default::default(),
            checks: Vec::new(),
        },
        (Some(f), _, None) => Profile::from_file(f)?,
        (None, Some(p), None) => Profile::built_in(p)?,
        (None, None, None) => Profile::built_in(profile::DEFAULT_PROFILE)?,
    };
    let checks = if let Some(p) = &scene_plan {
        p.build_checks()?
    } else if args.checks.is_empty() {
        profile.build_checks()?
    } else {
        args.checks
            .iter()
            .map(|c| {
                let (id, params) = CheckParams::parse(c)?;
                check::build(&id, &params)
            })
            .collect::<Result<Vec<_>>>()?
    };
    let default_set = args.specs.is_empty();
    let names: Vec<String> = if default_set {
        profile.generators.clone()
    } else {
        args.specs.clone()
    };
    // The default set runs as a self-test when the profile says what each should do.
    let expectations: Vec<Option<bool>> = names
        .iter()
        .map(|n| {
            if default_set {
                profile.expects_failure(n)
            } else {
                Ok(None)
            }
        })
        .collect::<Result<_>>()?;
    if names.is_empty() {
        return Err(Error::invalid(
            "run",
            format!(
                "no generator named, and profile `{}` lists none",
                profile.name
            ),
        ));
    }
    let specs = names
        .iter()
        .map(|n| GeneratorSpec::parse(n))
        .collect::<Result<Vec<_>>>()?;
    let stdin_uses = specs.iter().filter(|s| s.reads_stdin()).count();
    if stdin_uses > 1 {
        return Err(Error::invalid(
            "run",
            "stdin can be read only once: name it once",
        ));
    }
    let cli_seed = args.seed.as_deref().map(parse_seed).transpose()?;
    let default_seed = profile.seed.unwrap_or(DEFAULT_SEED);
    let seeds = specs
        .iter()
        .map(|s| seed_for(s, cli_seed, default_seed))
        .collect::<Result<Vec<_>>>()?;
    if let Some(a) = args.alpha
        && !(a > 0.0 && a < 1.0)
    {
        return Err(Error::invalid(
            "--alpha",
            format!("must be in (0, 1), got {a}"),
        ));
    }
    if !(args.fail_below > 0.0 && args.fail_below <= args.suspect_below && args.suspect_below < 0.5)
    {
        return Err(Error::invalid(
            "--fail-below/--suspect-below",
            format!(
                "need 0 < fail ≤ suspect < 0.5, got fail {} and suspect {}",
                args.fail_below, args.suspect_below
            ),
        ));
    }
    // Build every generator now: bad seeds, missing files and empty streams stop the run
    // before anything is written.
    let mut built = specs
        .iter()
        .zip(&seeds)
        .map(|(s, &seed)| s.build(Seed::Exact(seed)).map(Some))
        .collect::<Result<Vec<_>>>()?;
    let bands = Bands {
        suspect: args.suspect_below,
        fail: args.fail_below,
    };
    let to_stdout = args.json.as_deref() == Some("-");
    let path: Option<PathBuf> = match args.json.as_deref() {
        Some("-") => None,
        Some(p) => Some(PathBuf::from(p)),
        None => {
            let gens: Vec<String> = specs.iter().map(|s| slug(&s.canonical())).collect();
            let mut name = format!("{}-{}", profile.name, gens.join("-"));
            name.truncate(100);
            Some(args.out.join(format!("{name}.json")))
        }
    };

    let command: Vec<String> = std::env::args().collect();
    let mut report = Report::new(
        command,
        Some(profile.name.clone()),
        Some(cli_seed.unwrap_or(default_seed)),
    );
    report.bands = bands;
    report.fail_on_suspect = args.fail_on == FailOn::Suspect;
    let bar = Bar::new();
    let jobs = args.console.jobs("run")?;
    let show = args.console.show_progress();
    let progress: &dyn Progress = if show { &bar } else { &NoProgress };
    let battery = Battery { checks };
    let opts = BatteryOptions {
        bands,
        progress,
        replicate: args.replicate,
        parallel: jobs != Some(1),
    };
    if let Some(j) = jobs {
        // The global pool can be set once per process; a second call is harmless to ignore.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(j)
            .build_global();
    }
    let write_partial = |r: &Report| -> Result<()> {
        if let Some(p) = &path {
            report::json::write_atomic(p, report::json::render(r).as_bytes())?;
        }
        Ok(())
    };
    // The run's own bar: checks finished out of all planned (per-check bars appear beneath it
    // for long checks such as Brent's walk).
    let total = (specs.len() * battery.checks.len()) as u64;
    let overall = show.then(|| {
        let b = bar.multi.add(indicatif::ProgressBar::new(total));
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg:32} [{bar:30}] {pos}/{len} checks {elapsed_precise} (eta {eta})",
        ) {
            b.set_style(style.progress_chars("=> "));
        }
        b
    });
    for ((spec, seed), shared) in specs.iter().zip(seeds).zip(built.iter_mut()) {
        let done = report.generators.clone();
        let shared = shared.take().expect("each generator runs once");
        if let Some(b) = &overall {
            b.set_message(spec.canonical());
        }
        let base = done.iter().map(|g| g.checks.len() as u64).sum::<u64>();
        let result = battery.run(spec, seed, shared, &opts, |g| {
            if let Some(b) = &overall {
                b.set_position(base + g.checks.len() as u64);
            }
            let mut partial = report.clone();
            partial.generators = done.clone();
            partial.generators.push(g.clone());
            partial.summarize();
            let _ = write_partial(&partial);
        });
        let g = result.unwrap_or_else(|e| GeneratorReport {
            spec: spec.canonical(),
            seed: spec.is_seedable().then_some(seed),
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
            }],
            expected: None,
            as_expected: None,
        });
        report.generators.push(g);
    }
    for (g, e) in report.generators.iter_mut().zip(&expectations) {
        g.expected = e.map(|fail| {
            if fail {
                "fail".to_string()
            } else {
                "pass".to_string()
            }
        });
    }
    if let Some(b) = &overall {
        b.finish_and_clear();
    }
    if let Some(alpha) = args.alpha {
        let correction = match args.correction {
            Correction::Holm => "holm",
            Correction::Sidak => "sidak",
        };
        report.apply_family_gate(correction, alpha);
    }
    report.partial = false;
    report.summarize();
    if let Some(p) = &scene_plan {
        report.plan = serde_json::to_value(p).ok();
        if !p.adequate() && report.summary.exit_code == 0 {
            // A requirement known from theory (period, equidistribution) fails the scene.
            report.summary.exit_code = 1;
        }
    }
    let json = report::json::render(&report);
    if let Some(p) = &path {
        report::json::write_atomic(
            &p.with_extension("csv"),
            report::csv::render(&report).as_bytes(),
        )?;
        if let Some(svg) = report::svg::pvalues(&report) {
            report::json::write_atomic(&p.with_extension("svg"), svg.as_bytes())?;
        }
        report::json::write_atomic(p, json.as_bytes())?;
    }
    if !args.console.quiet {
        eprint!("{}", report::console::render(&report));
        if let Some(p) = &path {
            eprintln!("report: {}", p.display());
        }
    }
    if to_stdout {
        let mut out = std::io::stdout().lock();
        if let Err(e) = out.write_all(json.as_bytes()).and_then(|_| out.flush())
            && e.kind() != std::io::ErrorKind::BrokenPipe
        {
            return Err(Error::io("stdout", e));
        }
    }
    Ok(report.summary.exit_code)
}

fn gen_words(args: &GenArgs) -> Result<u8> {
    let spec = GeneratorSpec::parse(&args.spec)?;
    let count = u64::try_from(parse_number(&args.count, "--count")?)
        .map_err(|_| Error::invalid("--count", "is beyond 2^64 - 1"))?;
    let seed = seed_for(&spec, args.seed, DEFAULT_SEED)?;
    let mut g = spec.build(Seed::Exact(seed))?;
    let bits = g.bits();
    if args.format == GenFormat::U32 && bits > 32 {
        return Err(Error::invalid(
            "--format u32",
            format!(
                "`{}` emits {bits}-bit words: use --format u64, hex or bin",
                spec
            ),
        ));
    }
    let map = g.uniform_map();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
    let mut buf = vec![0u64; crate::generator::BATCH];
    let mut left = count;
    let mut line = String::new();
    let result: std::io::Result<()> = (|| {
        while left > 0 {
            let want = left.min(buf.len() as u64) as usize;
            let got = g.fill_words(&mut buf[..want]);
            for &w in &buf[..got] {
                match args.format {
                    GenFormat::U32 | GenFormat::U64 => {
                        line.clear();
                        use std::fmt::Write as _;
                        let _ = writeln!(line, "{w}");
                        out.write_all(line.as_bytes())?;
                    }
                    GenFormat::Hex => writeln!(out, "{w:#x}")?,
                    GenFormat::F64 => writeln!(out, "{:.17e}", map.map(w))?,
                    GenFormat::Bin if bits <= 32 => out.write_all(&(w as u32).to_le_bytes())?,
                    GenFormat::Bin => out.write_all(&w.to_le_bytes())?,
                }
            }
            left -= got as u64;
            if got < want {
                break;
            }
        }
        out.flush()
    })();
    match result {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(0),
        Err(e) => return Err(Error::io("stdout", e)),
        Ok(()) => {}
    }
    if let Some(e) = g.take_error() {
        return Err(e);
    }
    if left > 0 {
        return Err(Error::stream(
            spec.canonical(),
            format!("ended after {} of {count} words", count - left),
        ));
    }
    Ok(0)
}

/// Write `text` to stdout (`-`) or atomically to a file; a closed stdout pipe is not an error.
fn emit(target: &str, text: &str) -> Result<u8> {
    if target != "-" {
        report::json::write_atomic(std::path::Path::new(target), text.as_bytes())?;
        return Ok(0);
    }
    let mut so = std::io::stdout().lock();
    match so.write_all(text.as_bytes()).and_then(|_| so.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Error::io("stdout", e)),
        _ => Ok(0),
    }
}

fn list() -> Result<u8> {
    let mut out = String::new();
    use std::fmt::Write as _;
    let _ = writeln!(out, "generators (SPEC[:key=value,...]):");
    for b in BUILT_INS {
        let _ = writeln!(out, "  {:<14} {}", b.name, b.description);
    }
    let _ = writeln!(out, "  stream formats: {}", FORMAT_NAMES.join(", "));
    let _ = writeln!(out, "\nchecks (--check ID[:key=value,...]):");
    for c in check::catalog() {
        let _ = writeln!(out, "  {:<14} {}", c.id, c.description);
        let _ = writeln!(out, "  {:<14}   params: {}", "", c.params);
    }
    let _ = writeln!(out, "\nprofiles (--profile NAME):");
    for (name, _) in profile::BUILT_IN {
        let p = Profile::built_in(name)?;
        let _ = writeln!(out, "  {:<14} {}", p.name, p.description);
    }
    let _ = writeln!(out, "\nsamplers (rngharness sampler NAME[:key=value,...]):");
    out.push_str(&crate::sampler::list_text());
    let mut so = std::io::stdout().lock();
    match so.write_all(out.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Error::io("stdout", e)),
        _ => Ok(0),
    }
}

impl crate::cli::ConsoleArgs {
    /// Progress bars: on a terminal, unless `--no-progress`.
    pub fn show_progress(&self) -> bool {
        !self.no_progress && std::io::stderr().is_terminal()
    }

    /// `--jobs`, validated (`command` names the command in the error).
    pub fn jobs(&self, command: &str) -> Result<Option<usize>> {
        match self.jobs {
            Some(0) => Err(Error::invalid(
                format!("{command} --jobs"),
                "must be at least 1, got 0",
            )),
            j => Ok(j),
        }
    }
}
