//! The `bench` command: run time against error on a built-in scene, written as JSON, CSV and
//! two SVG plots under `--out`, with a summary table on stderr.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;

use super::{BenchConfig, BenchProgress, NoBenchProgress, Scene, Strategy};
use crate::{Error, Result};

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
    pub console: crate::cli::ConsoleArgs,
}

struct Bar(indicatif::ProgressBar);

impl BenchProgress for Bar {
    fn start(&self, total: u64) {
        self.0.set_length(total);
    }
    fn advance(&self, paths: u64) {
        self.0.inc(paths);
    }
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
        let bar = Bar(bar);
        let r = pool.install(|| super::run(&cfg, &bar));
        bar.0.finish_and_clear();
        r?
    } else {
        pool.install(|| super::run(&cfg, &NoBenchProgress))?
    };
    let json = super::to_json(&report);
    let stdout_json = args.json.as_deref() == Some("-");
    if !stdout_json {
        std::fs::create_dir_all(&args.out)
            .map_err(|e| Error::io(args.out.display().to_string(), e))?;
        let base = args.out.join(format!("bench-{}", scene.name()));
        let path = |ext: &str| PathBuf::from(format!("{}{ext}", base.display()));
        let json_path = match &args.json {
            Some(p) => PathBuf::from(p),
            None => path(".json"),
        };
        crate::report::json::write_atomic(&json_path, json.as_bytes())?;
        crate::report::json::write_atomic(&path(".csv"), super::to_csv(&report)?.as_bytes())?;
        let (by_n, by_t) = super::to_svg(&report)?;
        crate::report::json::write_atomic(&path("-samples.svg"), by_n.as_bytes())?;
        crate::report::json::write_atomic(&path("-time.svg"), by_t.as_bytes())?;
    } else {
        let mut so = std::io::stdout().lock();
        if let Err(e) = so.write_all(json.as_bytes()).and_then(|_| so.flush())
            && e.kind() != std::io::ErrorKind::BrokenPipe
        {
            return Err(Error::io("stdout", e));
        }
    }
    if !args.console.quiet {
        eprint!("{}", super::summary_text(&report));
    }
    Ok(0)
}
