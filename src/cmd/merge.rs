//! `rngharness merge REPORT… [--json OUT]`: the shards of a sharded run joined into one run
//! report ([`rngharness::run::merge`]), written through the one output rule; the summary on
//! stderr; the exit status the merged run's gate gives, 2 when a file cannot be read, is not
//! a shard's run report, or the shards are not the shares of one run.

use super::args::MergeArgs;
use super::output::Target;
use rngharness::report::{Envelope, console};
use rngharness::run::merge::{self, ShardFile};
use rngharness::{Error, Result};
use std::path::Path;

/// A shard's report read from `path`; an error names the file and what is wrong with it.
fn read(path: &Path) -> Result<ShardFile> {
    let name = path.display().to_string();
    let what = format!("merge: `{name}`");
    let bytes = std::fs::read(path).map_err(|e| Error::io(what.clone(), e))?;
    let j: serde_json::Value = serde_json::from_slice(&bytes)
        .map_err(|e| Error::invalid(&what, format!("not JSON: {e}")))?;
    match j.get("kind").and_then(|k| k.as_str()) {
        Some("run") => {}
        Some(k) => {
            return Err(Error::invalid(
                &what,
                format!("a `{k}` document, not a run report (kind \"run\")"),
            ));
        }
        None => return Err(Error::invalid(&what, "not a run report: no `kind` field")),
    }
    let version = j
        .pointer("/tool/version")
        .and_then(|v| v.as_str())
        .unwrap_or("unknown")
        .to_string();
    let report = serde_json::from_value(j)
        .map_err(|e| Error::invalid(&what, format!("not a run report: {e}")))?;
    Ok(ShardFile {
        name,
        version,
        report,
    })
}

/// `rngharness merge …`.
pub fn command(args: &MergeArgs) -> Result<u8> {
    let files = args
        .reports
        .iter()
        .map(|p| read(p))
        .collect::<Result<Vec<_>>>()?;
    let report = merge::merge(files)?;
    let envelope = Envelope::new("run");
    let json = envelope.wrap(&report).to_json();
    match args.json.as_deref() {
        Some(j) => Target::resolve(Some(j), Path::new("."), String::new).write(&json)?,
        None => super::output::stdout(&json)?,
    }
    eprint!("{}", console::render(&report));
    Ok(report.summary.exit_code)
}
