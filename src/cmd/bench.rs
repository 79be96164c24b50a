//! The `bench` command: run time against error on a built-in scene, written as JSON, CSV and
//! two SVG plots under `--out`, with a summary table on stderr.

use super::output::{self, Target};
use super::progress::PathsBar;
use clap::Args;
use rngharness::bench::{self, BenchConfig, NoBenchProgress, Scene, Strategy};
use rngharness::report::Envelope;
use rngharness::{Error, Result};
use std::path::PathBuf;

/// `bench`: run time against error on estimators with known answers.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// The estimator scene, with a known answer: furnace, sky or lattice-trap (not a scene
    /// profile of `plan` / `run --scene`).
    #[arg(long)]
    pub scene: String,
    /// A generator spec (repeat for several). Default: mt19937, pcg32, minstd, randu.
    #[arg(long = "gen", short = 'g')]
    pub generators: Vec<String>,
    /// A strategy (repeat for several): uniform, cosine, uniform-rr, cosine-rr, plain.
    /// Default: all that apply to the scene.
    #[arg(long = "strategy")]
    pub strategies: Vec<String>,
    /// Independent seeds per point.
    #[arg(long, default_value_t = 32)]
    pub seeds: usize,
    /// Smallest number of paths per estimate.
    #[arg(long, default_value_t = 16)]
    pub min_samples: u64,
    /// Largest number of paths per estimate (counts double from --min-samples).
    #[arg(long, default_value_t = 16384)]
    pub max_samples: u64,
    /// Run seed.
    #[arg(long, short = 's', default_value_t = 1)]
    pub seed: u64,
    /// Folder for the JSON, CSV and SVG files.
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
    /// Write the JSON here instead of under --out; `-` writes it to stdout only.
    #[arg(long)]
    pub json: Option<String>,
    /// Threads, progress and summary.
    #[command(flatten)]
    pub console: crate::cmd::args::ConsoleArgs,
}

/// Run the `bench` command; returns the exit status (0; errors exit 2 through the caller).
pub fn command(args: &BenchArgs) -> Result<u8> {
    let scene = Scene::parse(&args.scene)?;
    let mut cfg = BenchConfig::new(scene);
    if !args.generators.is_empty() {
        cfg.generators = args.generators.clone();
    }
    cfg.strategies = args
        .strategies
        .iter()
        .map(|s| Strategy::parse(s))
        .collect::<Result<_>>()?;
    cfg.seeds = args.seeds;
    cfg.min_samples = args.min_samples;
    cfg.max_samples = args.max_samples;
    cfg.seed = args.seed;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.console.jobs("bench")?.unwrap_or(0))
        .build()
        .map_err(|e| Error::Other(format!("bench: thread pool: {e}")))?;
    let show = args.console.show_progress();
    let report = if show {
        let bar = indicatif::ProgressBar::new(0);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "bench {msg} [{bar:40}] {percent}% {per_sec} paths, eta {eta}",
            )
            .map_err(|e| Error::Other(format!("progress: {e}")))?
            .progress_chars("=> "),
        );
        bar.set_message(scene.name().to_string());
        let bar = PathsBar(bar);
        let r = pool.install(|| bench::run(&cfg, &bar));
        bar.0.finish_and_clear();
        r?
    } else {
        pool.install(|| bench::run(&cfg, &NoBenchProgress))?
    };
    let json = Envelope::new("bench").wrap(&report).to_json();
    let base = args.out.join(format!("bench-{}", scene.name()));
    let path = |ext: &str| PathBuf::from(format!("{}{ext}", base.display()));
    let target = Target::resolve(args.json.as_deref(), &args.out, || {
        format!("bench-{}", scene.name())
    });
    if target != Target::Stdout {
        output::file(&path(".csv"), bench::to_csv(&report)?.as_bytes())?;
        let (by_n, by_t) = bench::to_svg(&report)?;
        output::file(&path("-samples.svg"), by_n.as_bytes())?;
        output::file(&path("-time.svg"), by_t.as_bytes())?;
    }
    target.write(&json)?;
    if !args.console.quiet {
        eprint!("{}", bench::summary_text(&report));
    }
    Ok(0)
}
