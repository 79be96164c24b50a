//! `list`: every generator, check, profile and sampler, from their registries.

use super::output;
use rngharness::Result;
use rngharness::check;
use rngharness::generator::stream::FORMAT_NAMES;
use rngharness::profile::{self, Profile};
use rngharness::spec::BUILT_INS;

/// `rngharness list`.
pub fn command() -> Result<u8> {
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
    out.push_str(&rngharness::sampler::list_text());
    output::stdout(&out)?;
    Ok(0)
}
