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
use schemars::JsonSchema;
use serde::Serialize;

/// The `lattice` document's body (fields in alphabetical order: the order the document has
/// always had).
#[derive(Debug, Serialize, JsonSchema)]
pub struct LatticeDocument {
    /// T: the spectral test ran for t = 2..=T.
    pub dims: usize,
    /// One entry per generator named, in the order given.
    pub generators: Vec<LatticeEntry>,
    /// The lag of the pictures' tuples (`--lag`).
    pub lag: usize,
    /// The stride L: tuples of every L-th output (`--stride`).
    pub stride: u64,
}

/// One generator of the `lattice` document.
#[derive(Debug, Serialize, JsonSchema)]
pub struct LatticeEntry {
    /// The verdict's notes (why an LCG's lattice is judged poor).
    pub notes: Vec<String>,
    /// The pictures written, as paths.
    pub plots: Vec<String>,
    /// The seed of the pictures (reduced into an LCG's valid seeds when needed).
    pub seed: u64,
    /// The generator, in canonical form.
    pub spec: String,
    /// The spectral test, for an LCG; null for generators without LCG structure.
    pub spectral: Option<SpectralReport>,
    /// SKIPPED (no LCG structure), or the verdict on the lattice.
    pub verdict: Verdict,
}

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
    entries: &[LatticeEntry],
    text: &str,
    files: &[(std::path::PathBuf, String)],
) -> String {
    use rngharness::report::html::{Page, cell, num, rerun, verdict_cell};
    let mut page = Page::new("rngharness lattice: the spectral test", envelope);
    let rows: Vec<Vec<String>> = entries
        .iter()
        .map(|e| {
            let min_s = e
                .spectral
                .as_ref()
                .map(|r| format!("{:.4}", r.min_s))
                .unwrap_or_else(|| "-".into());
            let why = match &e.verdict {
                Verdict::Skipped { reason } => reason.clone(),
                _ => e.notes.join("; "),
            };
            vec![
                cell(&e.spec),
                verdict_cell(&e.verdict),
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
        entries.push(LatticeEntry {
            notes,
            plots,
            seed: seed_here,
            spec: name,
            spectral: report,
            verdict,
        });
    }
    if merits.len() >= 2 && args.plot != LatticePlot::None {
        let p = args.out.join("lattice-merit.svg");
        files.push((p, merit_plot(&merits)?));
    }
    let envelope = Envelope::new("lattice");
    let doc = LatticeDocument {
        dims: max_t,
        generators: entries,
        lag: args.lag,
        stride: args.stride,
    };
    let json_text = envelope.wrap(&doc).to_json();
    let entries = doc.generators;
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
