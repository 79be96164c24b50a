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
//! with a non-zero status after its output ends is an error as well. On construction the first
//! word is read ahead, so a missing file, an empty stream or a command that fails at once is
//! reported before any check starts.

use super::core::Generator;
use super::uniform::UniformMap;
use crate::{Error, Result};
use std::io::{BufRead, BufReader, Read};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};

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
        let label = source.label();
        let (reader, child): (Box<dyn BufRead + Send>, Option<Child>) = match source {
            Source::File(p) => {
                let f = std::fs::File::open(p).map_err(|e| Error::io(label.clone(), e))?;
                if f.metadata().map(|m| m.is_dir()).unwrap_or(false) {
                    return Err(Error::stream(label, "is a directory, not a file of words"));
                }
                (Box::new(BufReader::with_capacity(1 << 16, f)), None)
            }
            Source::Stdin => (
                Box::new(BufReader::with_capacity(1 << 16, std::io::stdin())),
                None,
            ),
            Source::Command(cmd) => {
                let mut child = Command::new("sh")
                    .arg("-c")
                    .arg(cmd)
                    .stdin(Stdio::null())
                    .stdout(Stdio::piped())
                    .stderr(Stdio::inherit())
                    .spawn()
                    .map_err(|e| Error::io(format!("{label}: could not start `sh`"), e))?;
                let out = child.stdout.take().expect("stdout was piped");
                (
                    Box::new(BufReader::with_capacity(1 << 16, out)),
                    Some(child),
                )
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
            match child.wait() {
                Ok(status) if !status.success() => {
                    let how = match status.code() {
                        Some(127) => "exited with status 127 (command not found?)".to_string(),
                        Some(c) => format!("exited with status {c}"),
                        None => "was killed by a signal".to_string(),
                    };
                    return self.fail(format!("{how} after {} words", self.read));
                }
                Ok(_) => {}
                Err(e) => return self.fail(format!("could not wait for it: {e}")),
            }
        }
        None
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
        if let Some(mut child) = self.child.take() {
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
    fn words_read(&self) -> Option<u64> {
        Some(self.read - self.peeked.is_some() as u64)
    }
    fn is_finite(&self) -> bool {
        true
    }
    fn take_error(&mut self) -> Option<Error> {
        self.error.take()
    }
}
