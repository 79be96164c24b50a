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
#[derive(Debug, Serialize)]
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
    let claimed: Option<Box<dyn sampler::Sampler>> = match (&args.pdf, &args.pdf_expr) {
        (Some(pdf), _) => Some(sampler::build(pdf)?),
        (None, Some(e)) => Some(Box::new(sampler::expr::ExprPdf::new(e, &args.domain)?)),
        (None, None) => None,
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
            (
                samples::test_points_file_at(
                    f,
                    s.as_ref(),
                    args.columns.into(),
                    &bands,
                    ks,
                    chi2,
                    res,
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
            };
            let seed = spec.is_seedable().then_some(seed);
            (run_sampler(s.as_ref(), g.as_mut(), seed, &opts)?, s)
        }
        (Some(_), None, _) => {
            return Err(Error::invalid(
                "--file",
                "give the claimed law: --pdf NAME (a built-in) or --pdf-expr EXPR --domain D",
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
    if !args.no_svg {
        if let Some(k) = &run.ks {
            let p = args.out.join(format!("{stem}-ks.svg"));
            output::file(&p, plots::ks_svg(k, sampler.as_ref())?.as_bytes())?;
            figures.push(p.display().to_string());
        }
        if let Some(c) = &run.chi2 {
            let p = args.out.join(format!("{stem}-chi2.svg"));
            let svg = plots::chi2_svg(c, &sampler.name(), plots::chart_axes(&sampler.domain()))?;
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
    target.write(&Envelope::new("sampler").wrap(&report).to_json())?;
    if let (None, Some(p)) = (&args.json, target.path())
        && !args.quiet
    {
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
