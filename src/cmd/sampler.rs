//! The `sampler` command: test a built-in warp with a generator, or samples from a file
//! against a built-in pdf; write JSON and SVG; exit 0 (pass), 1 (a test failed), 2 (error,
//! or not run).

use super::output::{self, Target};
use crate::cmd::args::SamplerArgs;
use rngharness::generator::Seed;
use rngharness::outcome::Verdict;
use rngharness::report::Envelope;
use rngharness::run::policy;
use rngharness::sampler::run::{SamplerOptions, SamplerRun, run_sampler};
use rngharness::sampler::samples;
use rngharness::sampler::{self, plots};
use rngharness::spec::GeneratorSpec;
use rngharness::spec::parse_count;
use rngharness::stats::Bands;
use rngharness::{Error, Result};
use serde::Serialize;
use std::io::Write;

/// The body of a sampler run's JSON document (inside the envelope, kind `sampler`).
#[derive(Debug, Serialize, schemars::JsonSchema)]
pub struct SamplerReport {
    /// The verdict (worst of the tests).
    pub verdict: Verdict,
    /// 0 pass (or suspect), 1 a test failed, 2 not run.
    pub exit_code: u8,
    /// The results.
    pub run: SamplerRun,
    /// SVG files written.
    pub figures: Vec<String>,
}

/// Bytes the KS test of `n` points holds at its peak: one column of 8-byte PIT values per
/// marginal, and the sort's 8-byte keys for one column at a time.
pub fn ks_bytes(n: u64, marginals: usize) -> u128 {
    8 * u128::from(n) * (marginals as u128 + 1)
}

/// The memory the system says is available (`MemAvailable` of `/proc/meminfo`), if known.
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// Bytes in words: `24.0 TB`.
fn human_bytes(b: u128) -> String {
    let units = ["bytes", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut v = b as f64;
    let mut u = 0;
    while v >= 1000.0 && u + 1 < units.len() {
        v /= 1000.0;
        u += 1;
    }
    if u == 0 {
        format!("{b} bytes")
    } else {
        format!("{v:.1} {}", units[u])
    }
}

/// Refuse up front a KS run whose columns would not fit in `available` bytes (an allocation
/// failure aborts the process instead of returning an error). With `available` unknown,
/// nothing is refused here.
pub fn check_memory(n: u64, marginals: usize, available: Option<u64>) -> Result<()> {
    let need = ks_bytes(n, marginals);
    match available {
        Some(have) if marginals > 0 && need > u128::from(have) => Err(Error::invalid(
            "--n",
            format!(
                "{n} points need about {} for the KS test ({marginals} marginal columns and \
                 the sort's keys, 8 bytes a point each), more than the {} available: use a \
                 smaller --n, or --chi2-only (a histogram only)",
                human_bytes(need),
                human_bytes(u128::from(have))
            ),
        )),
        _ => Ok(()),
    }
}

fn emit_pit(args: &SamplerArgs, name: &str, seed: u64) -> Result<u8> {
    let count = parse_count(args.emit_pit.as_deref().unwrap_or("0"), "--emit-pit")?;
    let sampler = sampler::build(name)?;
    let g = GeneratorSpec::parse(&args.generator)?.build(Seed::Exact(seed))?;
    let mut pit = sampler::PitGenerator::new(sampler, g);
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
    let mut buf = vec![0u64; rngharness::generator::BATCH];
    let mut left = count;
    use rngharness::generator::Generator as _;
    let r: std::io::Result<()> = (|| {
        while left > 0 {
            let want = left.min(buf.len() as u64) as usize;
            let got = pit.fill_words(&mut buf[..want]);
            for &w in &buf[..got] {
                out.write_all(&((w >> 21) as u32).to_le_bytes())?;
            }
            left -= got as u64;
            if got < want {
                break;
            }
        }
        out.flush()
    })();
    match r {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(0),
        Err(e) => Err(Error::io("stdout", e)),
        Ok(()) if left > 0 => Err(Error::stream(
            pit.name(),
            format!("ended after {} of {count} words", count - left),
        )),
        Ok(()) => Ok(0),
    }
}

/// The HTML page of a sampler run: the verdict, one row per test (the combined KS, each
/// marginal's KS, the chi-square), the figures and the command to rerun.
fn page(report: &SamplerReport, envelope: &Envelope, svgs: &[(&str, String)]) -> String {
    use rngharness::report::html::{Page, cell, num, rerun, tails, verdict_cell};
    let r = &report.run;
    let mut page = Page::new(&format!("rngharness sampler: {}", r.sampler), envelope);
    page.heading("Summary").verdict(
        &report.verdict,
        &format!(
            "exit status {}: {} (pdf with respect to {} on {}), n = {} points from {}",
            report.exit_code, r.sampler, r.measure, r.domain, r.n, r.source
        ),
    );
    let row = |test: &str, v: Option<&Verdict>, p: &rngharness::stats::PValue, stat: String| {
        let (upper, lower) = tails(p);
        vec![
            cell(test),
            v.map(verdict_cell).unwrap_or_else(|| cell("-")),
            num(&upper),
            num(&lower),
            cell(&stat),
        ]
    };
    let mut rows = Vec::new();
    if let Some(k) = &r.ks {
        rows.push(row(
            "KS, marginals combined",
            r.ks_verdict.as_ref(),
            &k.p_value,
            format!("{} marginals", k.marginals.len()),
        ));
        for m in &k.marginals {
            rows.push(row(
                &format!("KS marginal {} ({})", m.name, m.cdf),
                None,
                &m.p_value,
                format!("D_n = {:.3e}, √n·D_n = {:.4}", m.d, m.sqrt_n_d),
            ));
        }
    }
    if let Some(c) = &r.chi2 {
        rows.push(row(
            "chi-square on the domain",
            r.chi2_verdict.as_ref(),
            &c.p_value,
            format!(
                "chi2 = {}, df = {}, {}×{} cells",
                c.statistic.map(|x| format!("{x:.3}")).unwrap_or("-".into()),
                c.df,
                c.cells.0,
                c.cells.1
            ),
        ));
    }
    if let Some(w) = &r.weights {
        rows.push(vec![
            cell("weights w = f·cos θ/pdf"),
            r.weights_verdict
                .as_ref()
                .map(verdict_cell)
                .unwrap_or_else(|| cell("-")),
            cell("-"),
            cell("-"),
            cell(&format!(
                "{} of {} off, worst error ratio {:.3e}",
                w.mismatches, w.checked, w.worst_error_ratio
            )),
        ]);
    }
    page.heading("Tests").table(
        &[
            "test",
            "verdict",
            "p (upper tail)",
            "1 − p (lower tail)",
            "statistic",
        ],
        &rows,
    );
    page.pre(&r.summary());
    if !svgs.is_empty() {
        page.heading("Figures");
        for (suffix, svg) in svgs {
            let what = if *suffix == "ks" {
                "the marginals' empirical CDFs in PIT space (KS)"
            } else {
                "observed against expected counts on the domain (chi-square)"
            };
            page.figure(&format!("{}: {what}", r.sampler), svg);
        }
    }
    page.rerun(&rerun(&envelope.command, None));
    page.render()
}

/// `--weight-tolerance` (relative) and the fixed absolute tolerance.
fn weight_tolerance(args: &SamplerArgs) -> Result<(f64, f64)> {
    let r = args.weight_tolerance;
    if !(r > 0.0 && r < 1.0) {
        return Err(Error::invalid(
            "--weight-tolerance",
            format!("must be in (0, 1), got {r}"),
        ));
    }
    Ok((r, sampler::weight::ABSOLUTE_TOLERANCE))
}

/// Run the `sampler` command; returns the exit status.
pub fn command(args: &SamplerArgs) -> Result<u8> {
    if args.list {
        print!("{}", sampler::list_text());
        return Ok(0);
    }
    let bands = Bands::new(args.suspect_below, args.fail_below).map_err(|_| {
        Error::invalid(
            "--fail-below/--suspect-below",
            format!(
                "need 0 < --fail-below ≤ --suspect-below < 0.5, got --fail-below {} and \
                 --suspect-below {}",
                args.fail_below, args.suspect_below
            ),
        )
    })?;
    let (ks, chi2) = (!args.chi2_only, !args.ks_only);
    let seed = args.seed.unwrap_or(rngharness::profile::DEFAULT_SEED);
    let claimed: Option<Box<dyn sampler::Sampler>> =
        match (&args.pdf, &args.pdf_expr, &args.pdf_table) {
            (Some(pdf), _, _) => Some(sampler::build(pdf)?),
            (None, Some(e), _) => Some(Box::new(sampler::expr::ExprPdf::new(e, &args.domain)?)),
            (None, None, Some(t)) => {
                Some(Box::new(sampler::table::TablePdf::read(t, &args.domain)?))
            }
            (None, None, None) => None,
        };
    let resolution = |s: &dyn sampler::Sampler| -> Result<Option<(usize, usize)>> {
        args.resolution
            .as_deref()
            .map(|r| sampler::chi2::parse_resolution(r, &s.domain()))
            .transpose()
    };
    let (run, sampler) = match (&args.file, claimed, &args.name) {
        (Some(f), Some(s), _) => {
            let res = resolution(s.as_ref())?;
            let tolerance = weight_tolerance(args)?;
            let domain = s.domain();
            let domain_name = if args.pdf_expr.is_some() || args.pdf_table.is_some() {
                args.domain.clone()
            } else {
                domain.describe()
            };
            let f_expr = args
                .f_expr
                .as_deref()
                .map(|e| sampler::expr::PointExpr::new(e, &domain, &domain_name, "--f-expr"))
                .transpose()?;
            let f_of = |p: &sampler::Point| f_expr.as_ref().map_or(f64::NAN, |e| e.value(p));
            let weights = samples::Weights {
                weighted: args.weighted,
                f: f_expr.as_ref().map(|e| {
                    (
                        &f_of as &(dyn Fn(&sampler::Point) -> f64 + Sync),
                        e.text().into(),
                    )
                }),
                tolerance,
            };
            (
                samples::test_weighted_file(
                    f,
                    s.as_ref(),
                    args.columns.into(),
                    &bands,
                    ks,
                    chi2,
                    res,
                    &weights,
                )?,
                s,
            )
        }
        (None, _, Some(name)) => {
            if args.emit_pit.is_some() {
                return emit_pit(args, name, seed);
            }
            let n = parse_count(&args.n, "--n")?;
            let s = sampler::build(name)?;
            if ks {
                check_memory(n, s.marginals().len(), available_memory())?;
            }
            let spec = GeneratorSpec::parse(&args.generator)?;
            let mut g = spec.build(Seed::Exact(seed))?;
            let opts = SamplerOptions {
                n,
                ks,
                chi2,
                bands,
                resolution: resolution(s.as_ref())?,
                weight_tolerance: weight_tolerance(args)?,
            };
            let seed = spec.is_seedable().then_some(seed);
            (run_sampler(s.as_ref(), g.as_mut(), seed, &opts)?, s)
        }
        (Some(_), None, _) => {
            return Err(Error::invalid(
                "--file",
                "give the claimed law: --pdf NAME (a built-in), --pdf-expr EXPR or --pdf-table FILE \
                 (with --domain D)",
            ));
        }
        _ => {
            return Err(Error::invalid(
                "sampler",
                "name a built-in sampler (`rngharness sampler --list`), or give --file and \
                 --pdf (or --pdf-expr)",
            ));
        }
    };
    let stem = match &args.file {
        Some(f) => format!(
            "sampler-file-{}-{}",
            output::slug(
                &f.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default()
            ),
            output::slug(&sampler.name())
        ),
        None => format!(
            "sampler-{}-{}",
            output::slug(&sampler.name()),
            output::slug(&args.generator)
        ),
    };
    let mut figures = Vec::new();
    let mut svgs = Vec::new();
    if let Some(k) = &run.ks {
        svgs.push(("ks", plots::ks_svg(k, sampler.as_ref())?));
    }
    if let Some(c) = &run.chi2 {
        let axes = plots::chart_axes(&sampler.domain());
        svgs.push(("chi2", plots::chi2_svg(c, &sampler.name(), axes)?));
    }
    if !args.no_svg {
        for (suffix, svg) in &svgs {
            let p = args.out.join(format!("{stem}-{suffix}.svg"));
            output::file(&p, svg.as_bytes())?;
            figures.push(p.display().to_string());
        }
    }
    let verdict = run.verdict();
    let code = policy::sampler_exit(&verdict);
    let report = SamplerReport {
        verdict,
        exit_code: code,
        run,
        figures,
    };
    let target = Target::resolve(args.json.as_deref(), &args.out, || stem.clone());
    let envelope = Envelope::new("sampler");
    let html = page(&report, &envelope, &svgs);
    let mut pages = args.html.clone().into_iter().collect::<Vec<_>>();
    if target != Target::Stdout {
        pages.push(args.out.join(format!("{stem}.html")));
    }
    for p in &pages {
        output::file(p, html.as_bytes())?;
    }
    target.write(&envelope.wrap(&report).to_json())?;
    // The paths even with -q: a CI log says where the reports are.
    if let (None, Some(p)) = (&args.json, target.path()) {
        eprintln!("report: {}", p.display());
    }
    for p in &pages {
        eprintln!("report: {}", p.display());
    }
    if !args.quiet {
        eprint!("{}", report.run.summary());
        for f in &report.figures {
            eprintln!("figure: {f}");
        }
    }
    Ok(code)
}
