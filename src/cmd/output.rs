//! The one output rule of every command: a document goes to stdout (`-`), to the path the
//! user named, or to `--out DIR` under a stem the command derives from what ran; side files
//! (CSV, SVG) go beside it. A closed stdout pipe (`… --json - | head`) is not an error.

use rngharness::report::json::write_atomic;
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
}
