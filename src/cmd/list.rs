//! `list`: every generator, check, stream accumulator, profile and sampler, from their registries — as text, or
//! (`--markdown`) as the README's catalog tables, which a test keeps in step with the rows.

use super::output;
use crate::cmd::args::ListArgs;
use rngharness::Result;
use rngharness::check;
use rngharness::check::stream::registry::ACCUMULATORS;
use rngharness::generator::GENERATORS;
use rngharness::generator::hash::{HASHES, RASTER_INPUTS};
use rngharness::generator::stream::FORMAT_NAMES;
use rngharness::profile::{self, Profile};
use rngharness::sampler::SAMPLERS;
use rngharness::spec::{BUILT_INS, FORMS, VIEWS};
use std::fmt::Write as _;

/// `rngharness list [--markdown]`.
pub fn command(args: &ListArgs) -> Result<u8> {
    let out = if args.markdown { markdown()? } else { text()? };
    output::stdout(&out)?;
    Ok(0)
}

fn text() -> Result<String> {
    let mut out = String::new();
    let _ = writeln!(out, "generators (SPEC[:key=value,...]):");
    for b in BUILT_INS {
        let _ = writeln!(out, "  {:<14} {}", b.name, b.description);
    }
    let _ = writeln!(out, "  stream formats: {}", FORMAT_NAMES.join(", "));
    let _ = writeln!(
        out,
        "\nviews (VIEW@SPEC, on any generator or stream, nestable):"
    );
    for (form, what) in VIEWS {
        let _ = writeln!(out, "  {form:<14} {what}");
    }
    let _ = writeln!(out, "\nhashes (hash:NAME[@LAYOUT], family:SPEC@hash=NAME):");
    for h in HASHES {
        let _ = writeln!(
            out,
            "  {:<14} {} ({} in, {} out, {} bits)",
            h.name, h.description, h.inputs, h.outputs, h.bits
        );
    }
    let _ = writeln!(out, "  on a raster: {RASTER_INPUTS}");
    let _ = writeln!(out, "\nchecks (--check ID[:key=value,...]):");
    for c in check::catalog() {
        let _ = writeln!(out, "  {:<14} {}", c.id, c.description);
        let _ = writeln!(out, "  {:<14}   params: {}", "", c.params);
    }
    let _ = writeln!(
        out,
        "\nstream accumulators (run --until SIZE --accumulators [+]ID[,...]; * = default):"
    );
    for e in ACCUMULATORS {
        let id = format!("{}{}", e.id, if e.default { " *" } else { "" });
        let _ = writeln!(out, "  {id:<18} {}", e.description);
    }
    let _ = writeln!(out, "\nprofiles (--profile NAME):");
    for (name, _) in profile::BUILT_IN {
        let p = Profile::built_in(name)?;
        let _ = writeln!(out, "  {:<14} {}", p.name, p.description);
    }
    let _ = writeln!(out, "\nsamplers (rngharness sampler NAME[:key=value,...]):");
    out.push_str(&rngharness::sampler::list_text());
    Ok(out)
}

/// A table cell: pipes escaped, never empty.
fn cell(text: &str) -> String {
    if text.is_empty() {
        "–".into()
    } else {
        text.replace('|', "\\|")
    }
}

/// The catalog tables, one row per registry row.
fn markdown() -> Result<String> {
    let mut out = String::new();
    let _ = writeln!(out, "#### Generators\n");
    let _ = writeln!(out, "| name | what | parameters | bits | period |");
    let _ = writeln!(out, "| --- | --- | --- | --- | --- |");
    for g in GENERATORS {
        let params: Vec<String> = g
            .params
            .iter()
            .map(|p| format!("`{}` {}", p.key, p.meaning))
            .collect();
        let period = match (&g.period, &g.lcg) {
            (Some(p), _) => p.text.to_string(),
            (None, Some(_)) => "exact, from (m, a, c) and the seed".into(),
            (None, None) => String::new(),
        };
        let _ = writeln!(
            out,
            "| `{}` | {} | {} | {} | {} |",
            g.name,
            cell(g.description),
            cell(&params.join("; ")),
            g.bits
                .map(|b| b.to_string())
                .unwrap_or_else(|| "⌈log2 m⌉".into()),
            cell(&period)
        );
    }
    for f in FORMS {
        let _ = writeln!(
            out,
            "| `{}` | {} | – | – | – |",
            f.name,
            cell(f.description)
        );
    }
    let _ = writeln!(out, "\n#### Views\n");
    let _ = writeln!(out, "| view | what |");
    let _ = writeln!(out, "| --- | --- |");
    for (form, what) in VIEWS {
        let _ = writeln!(out, "| `{form}` | {} |", cell(what));
    }
    let _ = writeln!(out, "\n#### Hashes\n");
    let _ = writeln!(out, "On a raster: {RASTER_INPUTS}.\n");
    let _ = writeln!(out, "| hash | what | words in | words out | bits |");
    let _ = writeln!(out, "| --- | --- | --- | --- | --- |");
    for h in HASHES {
        let _ = writeln!(
            out,
            "| `{}` | {} | {} | {} | {} |",
            h.name,
            cell(h.description),
            h.inputs,
            h.outputs,
            h.bits
        );
    }
    let _ = writeln!(out, "\n#### Checks\n");
    let _ = writeln!(out, "| check | what | parameters |");
    let _ = writeln!(out, "| --- | --- | --- |");
    for c in check::catalog() {
        let _ = writeln!(
            out,
            "| `{}` | {} | {} |",
            c.id,
            cell(c.description),
            cell(c.params)
        );
    }
    let _ = writeln!(out, "\n#### Stream accumulators\n");
    let _ = writeln!(out, "| accumulator | what | in the default battery |");
    let _ = writeln!(out, "| --- | --- | --- |");
    for e in ACCUMULATORS {
        let _ = writeln!(
            out,
            "| `{}` | {} | {} |",
            e.id,
            cell(e.description),
            if e.default { "yes" } else { "no" }
        );
    }
    let _ = writeln!(out, "\n#### Profiles\n");
    let _ = writeln!(out, "| profile | what |");
    let _ = writeln!(out, "| --- | --- |");
    for (name, _) in profile::BUILT_IN {
        let p = Profile::built_in(name)?;
        let _ = writeln!(out, "| `{}` | {} |", p.name, cell(&p.description));
    }
    let _ = writeln!(out, "\n#### Samplers\n");
    let _ = writeln!(out, "| sampler | what | parameters |");
    let _ = writeln!(out, "| --- | --- | --- |");
    for s in SAMPLERS {
        let _ = writeln!(
            out,
            "| `{}` | {} | {} |",
            s.name,
            cell(s.description),
            cell(s.params)
        );
    }
    Ok(out)
}
