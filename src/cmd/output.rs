//! The one output rule of every command: a document goes to stdout (`-`), to the path the
//! user named, or to `--out DIR` under a stem the command derives from what ran; side files
//! (CSV, SVG) go beside it. A closed stdout pipe (`… --json - | head`) is not an error.
//!
//! Nothing a path names is destroyed ([`write_atomic`]): a symlink is followed, a device or
//! FIFO (`--json /dev/null`, `--json fifo`) is written in place, once, with the final
//! document only — no partial reports and no side files, as for `--json -`; side files go
//! beside a regular file only.

use rngharness::report::json::{Destination, write_atomic, write_atomic_unsynced};
use rngharness::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Where a command's main document goes.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// Standard output (`--json -`).
    Stdout,
    /// A file: the user's path, or `--out DIR/STEM.json`.
    File(PathBuf),
}

impl Target {
    /// `json` as given (`-`, a path, or absent: `dir/stem.json`).
    pub fn resolve(json: Option<&str>, dir: &Path, stem: impl FnOnce() -> String) -> Target {
        match json {
            Some("-") => Target::Stdout,
            Some(p) => Target::File(PathBuf::from(p)),
            None => Target::File(dir.join(format!("{}.json", stem()))),
        }
    }

    /// The file, if the document goes to one.
    pub fn path(&self) -> Option<&Path> {
        match self {
            Target::Stdout => None,
            Target::File(p) => Some(p),
        }
    }

    /// Whether side files and partial reports may be written beside and to it: a path that
    /// is, or leads through symlinks to, a regular file or nothing yet (not stdout, not a
    /// device or a FIFO).
    pub fn is_regular_file(&self) -> bool {
        match self {
            Target::Stdout => false,
            Target::File(p) => Destination::of(p).is_ok_and(|d| d.is_regular()),
        }
    }

    /// Write `text` here.
    pub fn write(&self, text: &str) -> Result<()> {
        match self {
            Target::Stdout => stdout(text),
            Target::File(p) => write_atomic(p, text.as_bytes()),
        }
    }
}

/// Write `text` to stdout and flush; a closed pipe is not an error.
pub fn stdout(text: &str) -> Result<()> {
    let mut so = std::io::stdout().lock();
    match so.write_all(text.as_bytes()).and_then(|_| so.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Error::io("stdout", e)),
        _ => Ok(()),
    }
}

/// Write a side file (CSV, SVG, PNG) atomically.
pub fn file(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic(path, bytes)
}

/// Write a partial report atomically, without waiting for the disk
/// ([`write_atomic_unsynced`]): it is rewritten after every check, and the final report is
/// synced.
pub fn partial_file(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_unsynced(path, bytes)
}

/// A name made safe for a file name: ASCII letters, digits, `-` and `.` kept (a leading `.`
/// becomes `_`, so no slug is hidden, `.` or `..`), anything else `_`, at most 80 characters.
pub fn slug(text: &str) -> String {
    text.chars()
        .enumerate()
        .map(|(i, c)| {
            if c.is_ascii_alphanumeric() || c == '-' || (c == '.' && i > 0) {
                c
            } else {
                '_'
            }
        })
        .take(80)
        .collect()
}

/// A stem joined from slugged parts (`smoke-minstd-randu`), cut to 100 characters: every
/// name that becomes a path goes through [`slug`], so `../x` cannot leave the folder.
pub fn stem(parts: &[&str]) -> String {
    let name: Vec<String> = parts.iter().map(|p| slug(p)).collect();
    name.join("-").chars().take(100).collect()
}

/// The first part of a run's stem when `--check` chose the checks: `checks-` and the checks
/// as given (`checks-period-cycle`), so a run of a few checks never takes the name of the
/// profile's full run (`smoke-minstd`). A list longer than 48 characters is named by a stable
/// 64-bit FNV-1a hash of the list instead (`checks-3f2a…`, 16 hex digits), so the name stays
/// bounded and still differs between lists.
pub fn checks_label(checks: &[String]) -> String {
    let joined = format!("checks-{}", checks.join("-"));
    if joined.chars().count() <= 48 {
        return joined;
    }
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in checks.join("\n").bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("checks-{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets() {
        let d = Path::new("out");
        assert_eq!(Target::resolve(Some("-"), d, || "x".into()), Target::Stdout);
        assert_eq!(
            Target::resolve(Some("a.json"), d, || "x".into()),
            Target::File("a.json".into())
        );
        assert_eq!(
            Target::resolve(None, d, || "x".into()),
            Target::File("out/x.json".into())
        );
    }

    #[test]
    fn slugs() {
        assert_eq!(slug("lcg:m=2^31,a=1"), "lcg_m_2_31_a_1");
        assert_eq!(slug(&"a".repeat(90)).len(), 80);
        assert_eq!(slug("ggx:alpha=0.1"), "ggx_alpha_0.1");
        assert_eq!(slug(".."), "_.");
        assert_eq!(stem(&["a", "b"]), "a-b");
        assert_eq!(stem(&["../../x", "minstd"]), "_._.._x-minstd");
    }

    #[test]
    fn checks_labels() {
        let l = |c: &[&str]| checks_label(&c.iter().map(|s| s.to_string()).collect::<Vec<_>>());
        assert_eq!(l(&["period", "cycle"]), "checks-period-cycle");
        assert_eq!(
            stem(&[&l(&["ks-uniform:n=100"]), "minstd"]),
            "checks-ks-uniform_n_100-minstd"
        );
        let long = l(&["ks-uniform:n=1000", "frequency:n=10000", "period", "cycle"]);
        assert_eq!(long.len(), "checks-".len() + 16);
        assert_eq!(
            long,
            l(&["ks-uniform:n=1000", "frequency:n=10000", "period", "cycle"])
        );
        assert_ne!(
            long,
            l(&["ks-uniform:n=1001", "frequency:n=10000", "period", "cycle"])
        );
    }
}
