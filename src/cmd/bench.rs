//! The `bench` command: run time against error on a built-in scene, written as JSON, CSV and
//! two SVG plots under `--out`, with a summary table on stderr.

use super::output::{self, Target};
use super::progress::PathsBar;
use crate::cmd::args::BenchArgs;
use rngharness::bench::{self, BenchConfig, Estimator, NoBenchProgress, Strategy};
use rngharness::report::Envelope;
use rngharness::{Error, Result};
use std::path::PathBuf;

/// The HTML page: one row per (generator, strategy) with its error slope, bias and verdict,
/// the two plots, the summary and the command to rerun.
fn page(r: &bench::BenchReport, envelope: &Envelope, code: u8, svgs: &[String; 2]) -> String {
    use rngharness::outcome::Verdict;
    use rngharness::report::html::{Page, cell, num, rerun, verdict_cell};
    let mut page = Page::new(&format!("rngharness bench: {}", r.scene), envelope);
    let overall = if code == 0 {
        Verdict::Pass
    } else {
        Verdict::Fail
    };
    page.heading("Summary").verdict(
        &overall,
        &format!(
            "exit status {code}: {} ({}), {} seeds, seed {}",
            r.scene, r.scene_description, r.seeds, r.seed
        ),
    );
    let opt = |x: Option<f64>, digits: usize| {
        x.map(|v| format!("{v:.digits$}"))
            .unwrap_or_else(|| "-".into())
    };
    let rows: Vec<Vec<String>> = r
        .configs
        .iter()
        .map(|c| {
            vec![
                cell(&c.generator),
                cell(&c.strategy),
                c.verdict
                    .as_ref()
                    .map(verdict_cell)
                    .unwrap_or_else(|| cell("-")),
                num(&opt(c.slope, 3)),
                num(&format!("{:.3e}", c.bias)),
                num(&opt(c.bias_z, 2)),
                num(&format!("{:.3e}", c.paths_per_s)),
            ]
        })
        .collect();
    page.heading("Configurations").table(
        &[
            "generator",
            "strategy",
            "verdict",
            "RMSE slope",
            "bias",
            "bias z",
            "paths/s",
        ],
        &rows,
    );
    page.pre(&bench::summary_text(r));
    page.heading("Figures")
        .figure("RMSE against samples", &svgs[0])
        .figure("RMSE against time", &svgs[1]);
    page.rerun(&rerun(&envelope.command, None));
    page.render()
}

/// Run the `bench` command; returns the exit status (1 when a configuration's bias fails the
/// gate of `run::policy::bench_exit`, else 0; errors exit 2 through the caller).
pub fn command(args: &BenchArgs) -> Result<u8> {
    let scene = Estimator::parse(&args.scene)?;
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
    let mut report = if show {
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
    let code = rngharness::run::policy::bench_exit(&mut report);
    let envelope = Envelope::new("bench");
    let json = envelope.wrap(&report).to_json();
    let base = args.out.join(format!("bench-{}", scene.name()));
    let path = |ext: &str| PathBuf::from(format!("{}{ext}", base.display()));
    let target = Target::resolve(args.json.as_deref(), &args.out, || {
        format!("bench-{}", scene.name())
    });
    let (by_n, by_t) = bench::to_svg(&report)?;
    let mut pages: Vec<PathBuf> = args.html.clone().into_iter().collect();
    if target != Target::Stdout {
        output::file(&path(".csv"), bench::to_csv(&report)?.as_bytes())?;
        output::file(&path("-samples.svg"), by_n.as_bytes())?;
        output::file(&path("-time.svg"), by_t.as_bytes())?;
        pages.push(path(".html"));
    }
    let html = page(&report, &envelope, code, &[by_n, by_t]);
    for p in &pages {
        output::file(p, html.as_bytes())?;
    }
    target.write(&json)?;
    if !args.console.quiet {
        eprint!("{}", bench::summary_text(&report));
    }
    // The paths even with -q: a CI log says where the reports are.
    for p in target
        .path()
        .into_iter()
        .chain(pages.iter().map(PathBuf::as_path))
    {
        eprintln!("report: {}", p.display());
    }
    Ok(code)
}
