//! Writing every file the tool writes (JSON is rendered by [`super::envelope::Document`]),
//! without destroying what a path names: a regular file (or a new one) is replaced atomically;
//! a symlink is followed, so its target is written and the link stays a link; anything else
//! that exists (a device such as `/dev/null`, a FIFO, a terminal) is written in place, never
//! renamed over; a directory is refused.

use crate::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Links followed before a path is taken for a loop (Linux's own limit is 40).
const MAX_LINKS: usize = 40;

/// What a path names once its symlinks are followed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Destination {
    /// A regular file, or nothing yet: written atomically (temporary file, then rename).
    Regular(PathBuf),
    /// Something else that exists (device, FIFO, socket): opened and written in place.
    InPlace(PathBuf),
}

impl Destination {
    /// Where `path` leads: symlinks followed (a relative link is read from the link's
    /// folder), up to 40 of them.
    pub fn of(path: &Path) -> Result<Destination> {
        let mut p = path.to_path_buf();
        for _ in 0..MAX_LINKS {
            let meta = match std::fs::symlink_metadata(&p) {
                Ok(m) => m,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    return Ok(Destination::Regular(p));
                }
                Err(e) => return Err(Error::io(path.display().to_string(), e)),
            };
            let kind = meta.file_type();
            if kind.is_symlink() {
                let to =
                    std::fs::read_link(&p).map_err(|e| Error::io(p.display().to_string(), e))?;
                p = match p.parent() {
                    Some(dir) if to.is_relative() => dir.join(to),
                    _ => to,
                };
                continue;
            }
            if kind.is_file() {
                return Ok(Destination::Regular(p));
            }
            if kind.is_dir() {
                return Err(Error::invalid(
                    "output path",
                    format!("`{}` is a directory, not a file", path.display()),
                ));
            }
            return Ok(Destination::InPlace(p));
        }
        Err(Error::invalid(
            "output path",
            format!(
                "`{}`: more than {MAX_LINKS} symbolic links (a loop?)",
                path.display()
            ),
        ))
    }

    /// Whether files may be put beside it (`.csv`, `.svg`): only beside a regular file.
    pub fn is_regular(&self) -> bool {
        matches!(self, Destination::Regular(_))
    }
}

/// Write `bytes` to `path` without destroying what it names (see the module docs). A regular
/// file is written to a temporary file beside it, flushed, then renamed over it; on any error
/// the temporary file is removed and the file is untouched. A device or FIFO is opened for
/// writing (a FIFO waits for its reader) and written once.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_to(path, bytes, true)
}

/// [`write_atomic`] without waiting for the disk (no `fsync`): for a partial report, rewritten
/// after every finished check. A process that dies still leaves the last one whole (the
/// rename is atomic for every reader), only a crash of the machine could lose it, and the
/// final report is written with [`write_atomic`]. A `fsync` per check was 1–4 ms of waiting
/// each, over a hundred times in a run of `standard`, paid again by every shard.
pub fn write_atomic_unsynced(path: &Path, bytes: &[u8]) -> Result<()> {
    write_to(path, bytes, false)
}

fn write_to(path: &Path, bytes: &[u8], sync: bool) -> Result<()> {
    match Destination::of(path)? {
        Destination::InPlace(p) => std::fs::OpenOptions::new()
            .write(true)
            .open(&p)
            .and_then(|mut f| f.write_all(bytes).and_then(|_| f.flush()))
            .map_err(|e| Error::io(path.display().to_string(), e)),
        Destination::Regular(p) => replace(&p, bytes, sync),
    }
}

/// Temporary files of this process, numbered so that two threads never share one.
static TEMPORARIES: AtomicU64 = AtomicU64::new(0);

fn replace(path: &Path, bytes: &[u8], sync: bool) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(d) = dir {
        std::fs::create_dir_all(d).map_err(|e| Error::io(d.display().to_string(), e))?;
    }
    let name = path.file_name().ok_or_else(|| {
        Error::invalid("output path", format!("`{}` names no file", path.display()))
    })?;
    let tmp = path.with_file_name(format!(
        ".{}.tmp-{}-{}",
        name.to_string_lossy(),
        std::process::id(),
        TEMPORARIES.fetch_add(1, Ordering::Relaxed)
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        if sync {
            f.sync_all()?;
        }
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path.display().to_string(), e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A partial report's write, unsynced, still replaces the file whole by a rename: the
    /// new text is there, and no temporary file is left beside it.
    #[test]
    fn an_unsynced_write_replaces_the_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.json");
        write_atomic(&path, b"{\"partial\": false}").unwrap();
        write_atomic_unsynced(&path, b"{\"partial\": true}").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"{\"partial\": true}");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("r.json")]);
    }
}
