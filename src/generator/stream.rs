//! Raw streams of words from a file, standard input or a command, so that a generator
//! written in any language can be tested without writing Rust.
//!
//! Formats: binary words of 8, 16, 32 or 64 bits in either byte order (`u8`, `u16le`,
//! `u32le`, `u64be`, …), or text with one value per line (`text-u32`, `text-u64`: decimal or
//! `0x` hexadecimal integers that must fit the width; `text-f64`: floats in [0, 1), held as
//! 53-bit words ⌊u·2^53⌋ so they map back exactly). Blank lines and lines starting with `#`
//! are skipped in text.
//!
//! A finite stream is never rewound. When it ends, `next_word` returns `None` and the check
//! that needed more reports how many words it needed and had; a read error or a malformed
//! line ends the stream too, and is kept for [`Generator::take_error`]. A command that exits
//! with a non-zero status is an error as well, whether or not a check read its output to the
//! end: [`Generator::close`] collects the status (see [`StreamGenerator::close`] for the grace
//! period). On construction the first word is read ahead, so a missing file, an empty stream,
//! a binary file whose length is not a whole number of words, or a command that fails at once
//! is reported before any check starts.
//!
//! A command runs in its own process group, so the group (the shell and whatever it started)
//! is ended when the stream is dropped, and [`end_children`] ends every group still running
//! (the command line calls it on SIGINT/SIGTERM: a child in its own group does not get the
//! terminal's Ctrl-C). [`set_read_timeout`] bounds how long a read of a command or of stdin
//! may wait for data (`run --source-timeout`), so a stalled source ends with an error that
//! names it instead of hanging.

use super::core::Generator;
use super::uniform::UniformMap;
use crate::{Error, Result};
use std::io::{BufRead, BufReader, Read};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, sync_channel};
use std::time::{Duration, Instant};

/// The process groups of the `cmd:` children still running (their leaders' pids).
static CHILDREN: Mutex<Vec<u32>> = Mutex::new(Vec::new());

/// Set by [`end_children`]: no `cmd:` child is started after it.
static ENDING: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// The longest a read of a command or of stdin waits for data (`None`: no bound).
static READ_TIMEOUT: Mutex<Option<Duration>> = Mutex::new(None);

/// How long [`StreamGenerator::close`] waits for a command that is still running to exit by
/// itself before it is ended: long enough for a shell to finish `…; exit 3` once its output
/// is written, short enough not to be felt.
pub const EXIT_GRACE: Duration = Duration::from_millis(200);

/// Bound every later read of a `cmd:` or stdin stream opened from now on, for the whole
/// process: a read that waits longer than `timeout` for data ends the stream with an error
/// naming the source (`None`: wait for ever, the default). Files are not bounded (a read of a
/// file does not stall).
pub fn set_read_timeout(timeout: Option<Duration>) {
    *READ_TIMEOUT.lock().unwrap_or_else(|e| e.into_inner()) = timeout;
}

/// End (SIGKILL) the process group of every `cmd:` child still running. Called on an
/// interrupt, just before the process exits; streams dropped later find their child gone.
pub fn end_children() {
    let groups = {
        let mut children = CHILDREN.lock().unwrap_or_else(|e| e.into_inner());
        ENDING.store(true, std::sync::atomic::Ordering::SeqCst);
        std::mem::take(&mut *children)
    };
    for pid in groups {
        kill_group(pid);
    }
}

/// SIGKILL the process group led by `pid` (a child spawned with `process_group(0)`).
fn kill_group(pid: u32) {
    #[cfg(unix)]
    if let Ok(pid) = i32::try_from(pid) {
        let _ = nix::sys::signal::killpg(
            nix::unistd::Pid::from_raw(pid),
            nix::sys::signal::Signal::SIGKILL,
        );
    }
    #[cfg(not(unix))]
    let _ = pid;
}

fn forget_child(pid: u32) {
    CHILDREN
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .retain(|&p| p != pid);
}

/// A reader whose reads wait at most `timeout` for data: a thread reads the source in blocks
/// and hands them over a small bounded channel (so at most a few blocks are read ahead).
struct TimedReader {
    rx: Receiver<std::io::Result<Vec<u8>>>,
    block: Vec<u8>,
    at: usize,
    timeout: Duration,
    ended: bool,
}

impl TimedReader {
    fn new(mut inner: impl Read + Send + 'static, timeout: Duration) -> Self {
        let (tx, rx): (SyncSender<std::io::Result<Vec<u8>>>, _) = sync_channel(4);
        std::thread::spawn(move || {
            loop {
                let mut block = vec![0u8; 1 << 16];
                match inner.read(&mut block) {
                    Ok(0) => {
                        let _ = tx.send(Ok(Vec::new()));
                        return;
                    }
                    Ok(n) => {
                        block.truncate(n);
                        if tx.send(Ok(block)).is_err() {
                            return;
                        }
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                    Err(e) => {
                        let _ = tx.send(Err(e));
                        return;
                    }
                }
            }
        });
        TimedReader {
            rx,
            block: Vec::new(),
            at: 0,
            timeout,
            ended: false,
        }
    }
}

impl Read for TimedReader {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        if self.at == self.block.len() {
            if self.ended {
                return Ok(0);
            }
            match self.rx.recv_timeout(self.timeout) {
                Ok(Ok(b)) if b.is_empty() => {
                    self.ended = true;
                    return Ok(0);
                }
                Ok(Ok(b)) => {
                    self.block = b;
                    self.at = 0;
                }
                Ok(Err(e)) => return Err(e),
                Err(RecvTimeoutError::Timeout) => {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::TimedOut,
                        format!(
                            "sent no data for {} s (--source-timeout)",
                            self.timeout.as_secs_f64()
                        ),
                    ));
                }
                Err(RecvTimeoutError::Disconnected) => {
                    self.ended = true;
                    return Ok(0);
                }
            }
        }
        let n = out.len().min(self.block.len() - self.at);
        out[..n].copy_from_slice(&self.block[self.at..self.at + n]);
        self.at += n;
        Ok(n)
    }
}

/// `inner` buffered, with reads bounded by the process's read timeout if one is set.
fn buffered(inner: impl Read + Send + 'static) -> Box<dyn BufRead + Send> {
    let timeout = *READ_TIMEOUT.lock().unwrap_or_else(|e| e.into_inner());
    match timeout {
        Some(t) => Box::new(BufReader::with_capacity(
            PIPE_BYTES,
            TimedReader::new(inner, t),
        )),
        None => Box::new(BufReader::with_capacity(PIPE_BYTES, inner)),
    }
}

/// Bytes a pipe source (stdin, a `cmd:`'s output) is asked to hold and read at a time: 1 MiB.
/// Why: through Linux's default 64 KiB pipe, a generator writing as fast as the checks read
/// made one read call and a wake-up of each side per 64 KiB, and the reader's system time
/// was as large as its checks' CPU; with a larger pipe each side runs longer between
/// switches.
const PIPE_BYTES: usize = 1 << 20;

/// Ask the kernel to enlarge the pipe `fd` reads from to [`PIPE_BYTES`] (Linux; a file, a
/// terminal or a refusal, e.g. above `/proc/sys/fs/pipe-max-size` for an unprivileged user,
/// leaves it as it is: only the speed depends on it).
fn widen_pipe(fd: impl std::os::fd::AsFd) {
    #[cfg(target_os = "linux")]
    {
        use nix::fcntl::{FcntlArg, fcntl};
        let _ = fcntl(fd, FcntlArg::F_SETPIPE_SZ(PIPE_BYTES as i32));
    }
    #[cfg(not(target_os = "linux"))]
    let _ = fd;
}

/// Where a stream's bytes come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// A file path.
    File(PathBuf),
    /// Standard input.
    Stdin,
    /// A shell command (`sh -c`) whose standard output is the stream.
    Command(String),
}

/// Byte order of binary words.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Endian {
    /// Least significant byte first.
    Little,
    /// Most significant byte first.
    Big,
}

/// How a stream's bytes become words.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Binary words of `width` bits (8, 16, 32, 64).
    Binary {
        /// Width in bits.
        width: u32,
        /// Byte order (ignored for 8-bit words).
        endian: Endian,
    },
    /// Text integers of at most `width` bits, one per line.
    TextInt {
        /// Width in bits.
        width: u32,
    },
    /// Text floats in [0, 1), one per line.
    TextFloat,
}

/// Every format name the grammar accepts (for help and suggestions).
pub const FORMAT_NAMES: &[&str] = &[
    "u8", "u16le", "u16be", "u32le", "u32be", "u64le", "u64be", "text-u8", "text-u16", "text-u32",
    "text-u64", "text-f64",
];

impl Format {
    /// Parse a format name; `what` names the spec in errors.
    pub fn parse(s: &str, what: &str) -> Result<Self> {
        let bad_width = |w: &str| {
            Error::invalid(
                format!("{what}: format `{s}`"),
                format!("width {w} is not one of 8, 16, 32, 64"),
            )
        };
        let width = |w: &str| -> Result<u32> {
            match w.parse::<u32>() {
                Ok(n @ (8 | 16 | 32 | 64)) => Ok(n),
                _ => Err(bad_width(w)),
            }
        };
        if let Some(rest) = s.strip_prefix("text-") {
            if rest == "f64" {
                return Ok(Format::TextFloat);
            }
            if let Some(w) = rest.strip_prefix('u') {
                return Ok(Format::TextInt { width: width(w)? });
            }
        } else if let Some(rest) = s.strip_prefix('u') {
            let (w, endian) = if let Some(w) = rest.strip_suffix("le") {
                (w, Some(Endian::Little))
            } else if let Some(w) = rest.strip_suffix("be") {
                (w, Some(Endian::Big))
            } else {
                (rest, None)
            };
            if w.chars().all(|c| c.is_ascii_digit()) && !w.is_empty() {
                let width = width(w)?;
                let endian = match (width, endian) {
                    (8, e) => e.unwrap_or(Endian::Little),
                    (_, Some(e)) => e,
                    (_, None) => {
                        return Err(Error::invalid(
                            format!("{what}: format `{s}`"),
                            format!("say the byte order: u{width}le or u{width}be"),
                        ));
                    }
                };
                return Ok(Format::Binary { width, endian });
            }
        }
        Err(Error::unknown(
            "stream format",
            s,
            FORMAT_NAMES.iter().copied(),
        ))
    }

    /// The canonical name.
    pub fn name(&self) -> String {
        match *self {
            Format::Binary { width: 8, .. } => "u8".into(),
            Format::Binary { width, endian } => format!(
                "u{width}{}",
                if endian == Endian::Little { "le" } else { "be" }
            ),
            Format::TextInt { width } => format!("text-u{width}"),
            Format::TextFloat => "text-f64".into(),
        }
    }

    /// Width of the words this format yields.
    pub fn width(&self) -> u32 {
        match *self {
            Format::Binary { width, .. } | Format::TextInt { width } => width,
            Format::TextFloat => 53,
        }
    }
}

impl Source {
    /// How the source is named in messages.
    pub fn label(&self) -> String {
        match self {
            Source::File(p) => format!("file `{}`", p.display()),
            Source::Stdin => "stdin".into(),
            Source::Command(c) => format!("command `{c}`"),
        }
    }
}

/// A finite stream of words.
pub struct StreamGenerator {
    spec: String,
    label: String,
    format: Format,
    reader: Box<dyn BufRead + Send>,
    child: Option<Child>,
    peeked: Option<u64>,
    read: u64,
    line: u64,
    ended: bool,
    error: Option<Error>,
    text: String,
}

impl StreamGenerator {
    /// Open `source`, read ahead the first word, and fail with a clear message if the stream
    /// cannot be opened or is shorter than one word. `spec` is the canonical spec.
    pub fn open(source: &Source, format: Format, spec: String) -> Result<Self> {
        Self::open_part(source, format, spec, None)
    }

    /// Open share `index` of `count` of a regular file of binary words: the words
    /// [i·w/N, (i+1)·w/N) of its w words, so the shares of all the indices are disjoint and
    /// cover the file. Anything else — text words (no word boundary is known without reading
    /// up to it), stdin, a command, a FIFO — is refused with the reason.
    pub fn open_shard(
        source: &Source,
        format: Format,
        spec: String,
        index: u32,
        count: u32,
    ) -> Result<Self> {
        Self::open_part(source, format, spec, Some((index, count)))
    }

    fn open_part(
        source: &Source,
        format: Format,
        spec: String,
        part: Option<(u32, u32)>,
    ) -> Result<Self> {
        let label = source.label();
        if let Some((_, count)) = part {
            let why = match (source, format) {
                (Source::File(_), Format::Binary { .. }) => None,
                (Source::File(_), _) => Some("text words have no byte offsets to split at"),
                _ => Some("a pipe has no byte ranges to split"),
            };
            if let Some(why) = why {
                return Err(Error::stream(
                    label,
                    format!(
                        "cannot be split into {count} shards: {why} (write the words to a binary file)"
                    ),
                ));
            }
        }
        let (reader, child): (Box<dyn BufRead + Send>, Option<Child>) = match source {
            Source::File(p) => {
                let f = std::fs::File::open(p).map_err(|e| Error::io(label.clone(), e))?;
                let meta = f.metadata().ok();
                if meta.as_ref().is_some_and(|m| m.is_dir()) {
                    return Err(Error::stream(label, "is a directory, not a file of words"));
                }
                // A regular file's length is known: one that is not a whole number of words
                // is refused here rather than after every check has read it (a FIFO or
                // device has no length to check; its last word is checked as it is read).
                if let (Some(m), Format::Binary { width, .. }) = (&meta, format) {
                    let n = u64::from(width / 8);
                    if m.is_file() && m.len() % n != 0 {
                        return Err(Error::stream(
                            label,
                            format!(
                                "is {} bytes long, not a whole number of {n}-byte {} words \
                                 ({} bytes left over)",
                                m.len(),
                                format.name(),
                                m.len() % n
                            ),
                        ));
                    }
                }
                match (part, &meta, format) {
                    (None, _, _) => (Box::new(BufReader::with_capacity(1 << 16, f)), None),
                    (Some((i, n)), Some(m), Format::Binary { width, .. }) if m.is_file() => {
                        let bytes = u64::from(width / 8);
                        let words = (m.len() / bytes) as u128;
                        let at = |k: u32| (words * k as u128 / n as u128) as u64 * bytes;
                        let (start, end) = (at(i), at(i + 1));
                        let mut f = f;
                        std::io::Seek::seek(&mut f, std::io::SeekFrom::Start(start))
                            .map_err(|e| Error::io(label.clone(), e))?;
                        let part = std::io::Read::take(f, end - start);
                        (Box::new(BufReader::with_capacity(1 << 16, part)), None)
                    }
                    _ => {
                        return Err(Error::stream(
                            label,
                            "cannot be split into shards: it is not a regular file",
                        ));
                    }
                }
            }
            Source::Stdin => {
                widen_pipe(std::io::stdin());
                (buffered(std::io::stdin()), None)
            }
            Source::Command(cmd) => {
                let mut command = Command::new("sh");
                command
                    .arg("-c")
                    .arg(cmd)
                    .stdin(Stdio::null())
                    .stdout(Stdio::piped())
                    .stderr(Stdio::inherit());
                // Its own process group: ended as a whole when the stream is dropped or the
                // run is interrupted.
                #[cfg(unix)]
                std::os::unix::process::CommandExt::process_group(&mut command, 0);
                // Spawned and registered under one lock, so an interrupt ([`end_children`])
                // either comes first (and no child is started) or finds this one registered.
                let mut children = CHILDREN.lock().unwrap_or_else(|e| e.into_inner());
                if ENDING.load(std::sync::atomic::Ordering::SeqCst) {
                    return Err(Error::stream(
                        label,
                        "not started: the run is being interrupted",
                    ));
                }
                let mut child = command
                    .spawn()
                    .map_err(|e| Error::io(format!("{label}: could not start `sh`"), e))?;
                children.push(child.id());
                drop(children);
                let out = child.stdout.take().expect("stdout was piped");
                widen_pipe(&out);
                (buffered(out), Some(child))
            }
        };
        let mut g = StreamGenerator {
            spec,
            label,
            format,
            reader,
            child,
            peeked: None,
            read: 0,
            line: 0,
            ended: false,
            error: None,
            text: String::new(),
        };
        match g.read_word() {
            Some(w) => g.peeked = Some(w),
            None => {
                return Err(g.error.take().unwrap_or_else(|| {
                    Error::stream(
                        g.label.clone(),
                        format!("is shorter than one {} word", g.format.name()),
                    )
                }));
            }
        }
        Ok(g)
    }

    /// A stream of `format` with no words: what a check needs to judge counts it already has
    /// (the word width, range and uniform map), without the file — `merge` judges the summed
    /// counts of a file's shards on a machine that may not hold the file.
    pub fn format_only(format: Format, spec: String) -> Self {
        StreamGenerator {
            label: spec.clone(),
            spec,
            format,
            reader: Box::new(std::io::empty()),
            child: None,
            peeked: None,
            read: 0,
            line: 0,
            ended: true,
            error: None,
            text: String::new(),
        }
    }

    fn fail(&mut self, problem: String) -> Option<u64> {
        self.ended = true;
        if self.error.is_none() {
            self.error = Some(Error::stream(self.label.clone(), problem));
        }
        None
    }

    /// At the end of the bytes: a command must have exited with status 0.
    fn finish(&mut self) -> Option<u64> {
        self.ended = true;
        if let Some(mut child) = self.child.take() {
            forget_child(child.id());
            match child.wait() {
                Ok(status) if !status.success() => {
                    return self.fail(format!(
                        "{} after {} words",
                        how_it_ended(status),
                        self.read
                    ));
                }
                Ok(_) => {}
                Err(e) => return self.fail(format!("could not wait for it: {e}")),
            }
        }
        None
    }

    /// The end of the run on this stream: the error it ended with if no check took it, or
    /// the exit status of a command that no check read to its end. A command still running
    /// gets [`EXIT_GRACE`] to exit by itself (its output may sit unread in the pipe while the
    /// shell finishes `…; exit 3`); a non-zero status is an error; one still running after
    /// that is ended with its group and is not an error (the checks read all they needed).
    pub fn close(&mut self) -> Option<Error> {
        if let Some(e) = self.error.take() {
            return Some(e);
        }
        let mut child = self.child.take()?;
        let pid = child.id();
        let deadline = Instant::now() + EXIT_GRACE;
        let status = loop {
            match child.try_wait() {
                Ok(Some(status)) => break Some(status),
                Ok(None) if Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(2));
                }
                _ => break None,
            }
        };
        kill_group(pid);
        forget_child(pid);
        let _ = child.wait();
        match status {
            Some(s) if !s.success() => Some(Error::stream(
                self.label.clone(),
                format!(
                    "{} (its output was read for {} words, not to its end)",
                    how_it_ended(s),
                    self.words_read().unwrap_or(self.read)
                ),
            )),
            _ => None,
        }
    }

    fn read_word(&mut self) -> Option<u64> {
        if self.ended {
            return None;
        }
        match self.format {
            Format::Binary { width, endian } => {
                let n = (width / 8) as usize;
                let mut buf = [0u8; 8];
                let mut got = 0;
                while got < n {
                    match self.reader.read(&mut buf[got..n]) {
                        Ok(0) => break,
                        Ok(k) => got += k,
                        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                        Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {
                            let read = self.read;
                            return self.fail(format!("{e} after {read} words"));
                        }
                        Err(e) => return self.fail(format!("read error: {e}")),
                    }
                }
                if got == 0 {
                    return self.finish();
                }
                if got < n {
                    let at = self.read * n as u64;
                    let r = self.finish();
                    if self.error.is_none() {
                        return self.fail(format!(
                            "ends in the middle of a word: {got} of {n} bytes at byte offset {at}"
                        ));
                    }
                    return r;
                }
                let mut w = 0u64;
                for i in 0..n {
                    let b = if endian == Endian::Little {
                        buf[i]
                    } else {
                        buf[n - 1 - i]
                    };
                    w |= (b as u64) << (8 * i);
                }
                self.read += 1;
                Some(w)
            }
            Format::TextInt { .. } | Format::TextFloat => loop {
                self.text.clear();
                match self.reader.read_line(&mut self.text) {
                    Ok(0) => return self.finish(),
                    Ok(_) => {}
                    Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {
                        return self.fail(format!("{e} after line {}", self.line));
                    }
                    Err(e) => {
                        return self.fail(format!("read error after line {}: {e}", self.line));
                    }
                }
                self.line += 1;
                let t = self.text.trim();
                if t.is_empty() || t.starts_with('#') {
                    continue;
                }
                let parsed = parse_text_value(t, self.format);
                return match parsed {
                    Ok(w) => {
                        self.read += 1;
                        Some(w)
                    }
                    Err(problem) => {
                        let line = self.line;
                        self.fail(format!("line {line}: {problem}"))
                    }
                };
            },
        }
    }
}

/// Decode whole binary words of `width` bits from `bytes` into `out` (equal counts).
fn decode(bytes: &[u8], out: &mut [u64], width: u32, endian: Endian) {
    let little = endian == Endian::Little;
    match width {
        8 => out.iter_mut().zip(bytes).for_each(|(o, &b)| *o = b as u64),
        16 => {
            for (o, c) in out.iter_mut().zip(bytes.chunks_exact(2)) {
                let a = [c[0], c[1]];
                *o = if little {
                    u16::from_le_bytes(a)
                } else {
                    u16::from_be_bytes(a)
                } as u64;
            }
        }
        32 => {
            for (o, c) in out.iter_mut().zip(bytes.chunks_exact(4)) {
                let a = [c[0], c[1], c[2], c[3]];
                *o = if little {
                    u32::from_le_bytes(a)
                } else {
                    u32::from_be_bytes(a)
                } as u64;
            }
        }
        _ => {
            for (o, c) in out.iter_mut().zip(bytes.chunks_exact(8)) {
                let mut a = [0u8; 8];
                a.copy_from_slice(c);
                *o = if little {
                    u64::from_le_bytes(a)
                } else {
                    u64::from_be_bytes(a)
                };
            }
        }
    }
}

/// A child's exit status in words.
fn how_it_ended(status: std::process::ExitStatus) -> String {
    match status.code() {
        Some(127) => "exited with status 127 (command not found?)".to_string(),
        Some(c) => format!("exited with status {c}"),
        None => "was killed by a signal".to_string(),
    }
}

fn parse_text_value(t: &str, format: Format) -> std::result::Result<u64, String> {
    match format {
        Format::TextInt { width } => {
            let v = if let Some(h) = t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
                u64::from_str_radix(h, 16)
            } else {
                t.parse::<u64>()
            }
            .map_err(|_| format!("`{t}` is not an unsigned integer"))?;
            if width < 64 && v >> width != 0 {
                return Err(format!("{v} does not fit in {width} bits"));
            }
            Ok(v)
        }
        Format::TextFloat => {
            let u: f64 = t.parse().map_err(|_| format!("`{t}` is not a number"))?;
            if !(0.0..1.0).contains(&u) {
                return Err(format!("{t} is not in [0, 1)"));
            }
            Ok((u * (1u64 << 53) as f64) as u64)
        }
        Format::Binary { .. } => unreachable!("binary formats are not parsed as text"),
    }
}

impl Drop for StreamGenerator {
    fn drop(&mut self) {
        // A check that read enough does not wait for a command that would run forever.
        // The whole group: a shell's own children too.
        if let Some(mut child) = self.child.take() {
            kill_group(child.id());
            forget_child(child.id());
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

impl Generator for StreamGenerator {
    fn name(&self) -> String {
        self.spec.clone()
    }
    fn bits(&self) -> u32 {
        self.format.width()
    }
    fn range(&self) -> (u64, u64) {
        let w = self.format.width();
        (0, if w == 64 { u64::MAX } else { (1 << w) - 1 })
    }
    fn uniform_map(&self) -> UniformMap {
        UniformMap::TopBits {
            bits: self.format.width(),
        }
    }
    fn next_word(&mut self) -> Option<u64> {
        if let Some(w) = self.peeked.take() {
            return Some(w);
        }
        self.read_word()
    }
    /// Binary words are decoded straight out of the reader's buffer, a buffer at a time
    /// (no per-word call through the reader): what makes a user's generator on stdin cost
    /// about what a built-in does. A word split across two buffers, the end, and every
    /// error go through [`StreamGenerator::read_word`], so they are reported the same way.
    fn fill_words(&mut self, out: &mut [u64]) -> usize {
        let mut done = 0;
        if !out.is_empty()
            && let Some(w) = self.peeked.take()
        {
            out[0] = w;
            done = 1;
        }
        let Format::Binary { width, endian } = self.format else {
            while done < out.len() {
                match self.read_word() {
                    Some(w) => out[done] = w,
                    None => break,
                }
                done += 1;
            }
            return done;
        };
        let n = (width / 8) as usize;
        while done < out.len() && !self.ended {
            let whole = match self.reader.fill_buf() {
                Ok(buf) => {
                    let k = (buf.len() / n).min(out.len() - done);
                    decode(&buf[..k * n], &mut out[done..done + k], width, endian);
                    k
                }
                Err(_) => 0,
            };
            if whole == 0 {
                match self.read_word() {
                    Some(w) => {
                        out[done] = w;
                        done += 1;
                    }
                    None => break,
                }
                continue;
            }
            self.reader.consume(whole * n);
            self.read += whole as u64;
            done += whole;
        }
        done
    }
    fn words_read(&self) -> Option<u64> {
        Some(self.read - self.peeked.is_some() as u64)
    }
    fn is_finite(&self) -> bool {
        true
    }
    fn take_error(&mut self) -> Option<Error> {
        self.error.take()
    }
    fn close(&mut self) -> Option<Error> {
        StreamGenerator::close(self)
    }
}
