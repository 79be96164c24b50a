//! The `lattice` command: the spectral-test table of each LCG named, its lattice pictures
//! ([`rngharness::lattice`]) and the report.

use super::output::{self, Target};
use crate::cmd::args::{LatticeArgs, LatticePlot};
use rngharness::lattice::{merit_plot, pictures};
use rngharness::outcome::Verdict;
use rngharness::report::Envelope;
use rngharness::run::policy;
use rngharness::spec::GeneratorSpec;
use rngharness::theory::spectral::{self, SpectralReport};
use rngharness::{Error, Result};

/// The spectral table as text.
pub fn table(name: &str, r: &SpectralReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{name}: spectral test (m = {}, a = {}, stride {}, multiplier a^L mod m = {})",
        r.m, r.a, r.stride, r.multiplier
    );
    let _ = writeln!(
        s,
        "{:>3} {:>22} {:>12} {:>11} {:>12} {:>10} {:>7} {:>12} {:>6}  shortest dual vector",
        "t", "nu^2", "nu", "spacing", "hyperplanes", "mu", "S_t", "Marsaglia", "Knuth"
    );
    for d in &r.dims {
        let _ = writeln!(
            s,
            "{:>3} {:>22} {:>12.2} {:>11.3e} {:>12} {:>10.3e} {:>7.4} {:>12.1} {:>6}  {:?}",
            d.t,
            d.nu2,
            d.nu,
            d.spacing,
            d.hyperplanes,
            d.mu,
            d.s,
            d.marsaglia_bound,
            match d.knuth_ok {
                Some(true) => "ok",
                Some(false) => "LOW",
                None => "-",
            },
            d.shortest
        );
    }
    let _ = writeln!(
        s,
        "M_{} = min S_t = {:.4}",
        r.dims.last().map(|d| d.t).unwrap_or(0),
        r.min_s
    );
    s
}

/// Parse `--dims`: `2..T` or `T`.
pub fn parse_dims(text: &str) -> Result<usize> {
    let t = text.trim();
    let top = match t.split_once("..") {
        Some((lo, hi)) => {
            if lo.trim() != "2" {
                return Err(Error::invalid(
                    "--dims",
                    format!("`{text}`: the spectral test starts at t = 2 (write 2..T)"),
                ));
            }
            hi.trim().trim_start_matches('=')
        }
        None => t,
    };
    let v: usize = top
        .parse()
        .map_err(|_| Error::invalid("--dims", format!("`{text}` is not 2..T or T")))?;
    if !(2..=spectral::MAX_DIM).contains(&v) {
        return Err(Error::invalid(
            "--dims",
            format!(
                "T must be in 2..={} (T < 2 has no lattice to test), got {v}",
                spectral::MAX_DIM
            ),
        ));
    }
    Ok(v)
}

/// The HTML page: one row per generator (verdict, M_T = min S_t), the spectral tables as
/// text, every picture, and the command to rerun.
fn page(
    envelope: &Envelope,
    entries: &[serde_json::Value],
    text: &str,
    files: &[(std::path::PathBuf, String)],
) -> String {
    use rngharness::report::html::{Page, cell, num, rerun, verdict_cell};
    let mut page = Page::new("rngharness lattice: the spectral test", envelope);
    let rows: Vec<Vec<String>> = entries
        .iter()
        .map(|e| {
            let verdict: Verdict =
                serde_json::from_value(e["verdict"].clone()).unwrap_or(Verdict::Info);
            let min_s = e["spectral"]["min_s"]
                .as_f64()
                .map(|s| format!("{s:.4}"))
                .unwrap_or_else(|| "-".into());
            let notes = e["notes"]
                .as_array()
                .map(|n| {
                    n.iter()
                        .filter_map(|x| x.as_str())
                        .collect::<Vec<_>>()
                        .join("; ")
                })
                .unwrap_or_default();
            let why = match &verdict {
                Verdict::Skipped { reason } => reason.clone(),
                _ => notes,
            };
            vec![
                cell(e["spec"].as_str().unwrap_or("-")),
                verdict_cell(&verdict),
                num(&min_s),
                cell(&why),
            ]
        })
        .collect();
    page.heading("Generators")
        .table(&["generator", "verdict", "min S_t", "notes"], &rows);
    page.heading("Spectral tables").pre(text);
    if !files.is_empty() {
        page.heading("Pictures");
        for (p, svg) in files {
            let name = p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            page.figure(&name, svg);
        }
    }
    page.rerun(&rerun(&envelope.command, None));
    page.render()
}

/// `rngharness lattice …`; returns the exit status.
pub fn command(args: &LatticeArgs) -> Result<u8> {
    use serde_json::json;
    let max_t = parse_dims(&args.dims)?;
    if args.stride == 0 {
        return Err(Error::invalid(
            "--stride",
            "must be at least 1 (1 = consecutive outputs)",
        ));
    }
    if args.lag == 0 || args.lag > 1 << 20 {
        return Err(Error::invalid(
            "--lag",
            format!("must be in 1..=2^20, got {}", args.lag),
        ));
    }
    let specs = args
        .specs
        .iter()
        .map(|s| GeneratorSpec::parse(s))
        .collect::<Result<Vec<_>>>()?;
    let seed = args.seed.unwrap_or(rngharness::profile::DEFAULT_SEED);
    let to_stdout = args.json.as_deref() == Some("-");
    let mut text = String::new();
    let mut entries = Vec::new();
    let mut merits = Vec::new();
    let mut files: Vec<(std::path::PathBuf, String)> = Vec::new();
    let mut verdicts = Vec::new();
    for spec in &specs {
        let name = spec.canonical();
        let slug = output::slug(&name);
        let seed_here = match spec.lcg_params() {
            Some(p) if p.check_seed(seed, "lattice").is_err() => p.reduce_seed(seed),
            _ => seed,
        };
        let report = match spec.lcg_params() {
            Some(p) => Some(spectral::spectral_test(
                p.m,
                p.a as u128,
                args.stride,
                max_t,
            )?),
            None => None,
        };
        let (verdict, notes) = match &report {
            Some(r) => {
                let (v, n) = rngharness::check::lattice::judge(r);
                (v, n)
            }
            None => (
                Verdict::Skipped {
                    reason: "not applicable: no LCG structure (pictures only)".into(),
                },
                Vec::new(),
            ),
        };
        verdicts.push(verdict.clone());
        match &report {
            Some(r) => {
                text.push_str(&table(&name, r));
                for n in &notes {
                    text.push_str(&format!("  {n}\n"));
                }
                text.push_str(&format!("verdict: {}\n\n", verdict.label()));
                merits.push((name.clone(), r.clone()));
            }
            None => text.push_str(&format!(
                "{name}: not applicable: the spectral test needs LCG structure\n\n"
            )),
        }
        let mut plots = Vec::new();
        if args.plot != LatticePlot::None {
            let pics = pictures(spec, seed_here, args.lag)?;
            let mut add = |suffix: &str, svg: String| {
                let p = args.out.join(format!("lattice-{slug}-{suffix}.svg"));
                plots.push(p.display().to_string());
                files.push((p, svg));
            };
            if matches!(args.plot, LatticePlot::All | LatticePlot::Pairs) {
                add("pairs", pics.pairs);
                add("zoom", pics.zoom);
            }
            if matches!(args.plot, LatticePlot::All | LatticePlot::Triples) {
                add("triples", pics.triples);
            }
        }
        entries.push(json!({
            "spec": name,
            "seed": seed_here,
            "spectral": report,
            "verdict": verdict,
            "notes": notes,
            "plots": plots,
        }));
    }
    if merits.len() >= 2 && args.plot != LatticePlot::None {
        let p = args.out.join("lattice-merit.svg");
        files.push((p, merit_plot(&merits)?));
    }
    let doc = json!({
        "dims": max_t,
        "stride": args.stride,
        "lag": args.lag,
        "generators": entries,
    });
    let envelope = Envelope::new("lattice");
    let json_text = envelope.wrap(&doc).to_json();
    for (p, svg) in &files {
        output::file(p, svg.as_bytes())?;
    }
    let stem = {
        let names: Vec<String> = specs.iter().map(|s| s.canonical()).collect();
        let mut parts = vec!["lattice"];
        parts.extend(names.iter().map(String::as_str));
        output::stem(&parts)
    };
    let target = Target::resolve(args.json.as_deref(), &args.out, || stem.clone());
    let html = page(&envelope, &entries, &text, &files);
    let mut pages: Vec<std::path::PathBuf> = args.html.clone().into_iter().collect();
    if target != Target::Stdout {
        pages.push(args.out.join(format!("{stem}.html")));
    }
    for p in pages {
        output::file(&p, html.as_bytes())?;
    }
    if target != Target::Stdout {
        target.write(&json_text)?;
    }
    if to_stdout {
        eprint!("{text}");
        output::stdout(&json_text)?;
    } else {
        output::stdout(&text)?;
    }
    Ok(policy::lattice_exit(&verdicts))
}
