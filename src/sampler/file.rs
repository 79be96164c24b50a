//! Samples written by another program, tested against a built-in pdf.
//!
//! # Binary formats
//! NumPy `.npy` (recognised by its magic bytes; dtype `<f4` or `<f8`, C order, shape (n, k)
//! or (n,), k numbers a row as below), or raw little-endian floats in a file named `*.f32`
//! or `*.f64` (rows of 3 numbers on spheres and triangles, 2 on planar domains, 1 on the
//! interval, unless `--columns` says otherwise), each followed by the weight with
//! `--weighted` (a `.npy` of shape (n, k + 1), raw rows of k + 1 numbers). Same validation as
//! text, errors naming the row; no parsing, so 10^7 rows read in the time of copying them.
//!
//! # Text format
//! Text, one sample per line; fields separated by commas, semicolons, tabs or spaces; blank
//! lines and lines starting with `#` are ignored. The columns are:
//!
//! * `x,y,z` — three numbers: a point (a unit vector for directional pdfs);
//! * `theta,phi` — two numbers, radians: the direction (sin θ cos φ, sin θ sin φ, cos θ);
//! * `x,y` — two numbers: a point of a domain in the plane z = 0 (the disk, the square, a
//!   triangle there);
//! * `x` — one number: a point of the interval.
//!
//! * a last column `w` (or `weight`) — the sample's weight, for BSDF-style samples
//!   (w = f·|cos θ|/pdf; checked by [`super::weight`] when f is known): named by the header,
//!   or every row has it with `--weighted` ([`read_weighted_samples`]).
//!
//! An optional header line names them (`x,y,z`, `theta,phi` or `θ,φ`, `x,y`, `x`, each
//! optionally followed by `w`/`weight`; any case).
//! Without a header, three fields mean `x,y,z`; two mean `theta,phi` for directional pdfs and
//! `x,y` for planar ones; one means `x`. [`Columns`] overrides the guess.
//!
//! # Validation (each an error naming the line and column; never a pass)
//! A field that is not a number, a non-finite value, a line with a different number of
//! fields, a point farther than [`super::MANIFOLD_TOLERANCE`] from the domain's manifold
//! (unit length for directions, z = 0 for the disk, the plane of a triangle), and fewer than
//! [`super::chi2::MIN_SAMPLES`] samples. A point that *is* on the manifold but outside the
//! pdf's support (z < 0 for a hemisphere pdf) is not an input error: it makes the chi-square
//! fail, since the claimed pdf cannot produce it. Directions are renormalized to unit length.

use super::domain::{Domain, MANIFOLD_TOLERANCE, Point};
use super::store::Points;
use crate::{Error, Result};

/// Which columns a sample file has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Columns {
    /// From the header, or from the number of fields (see the module docs).
    #[default]
    Auto,
    /// x, y, z.
    Xyz,
    /// θ, φ in radians.
    ThetaPhi,
    /// x, y on a planar domain (the unit disk, the square, a triangle in z = 0).
    Xy,
    /// x on the interval.
    X,
}

/// The columns a header names, and whether it ends in a weight column (`w` or `weight`).
fn header_columns(fields: &[&str]) -> Option<(Columns, bool)> {
    let names: Vec<String> = fields.iter().map(|f| f.trim().to_lowercase()).collect();
    let mut names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let weighted = matches!(names.last(), Some(&"w" | &"weight"));
    if weighted {
        names.pop();
    }
    let cols = match names.as_slice() {
        ["x", "y", "z"] => Some(Columns::Xyz),
        ["theta", "phi"] | ["θ", "φ"] => Some(Columns::ThetaPhi),
        ["x", "y"] => Some(Columns::Xy),
        ["x"] => Some(Columns::X),
        _ => None,
    };
    cols.map(|c| (c, weighted))
}

/// Split a line into its fields, the first `buf.len()` into `buf` (no allocation per
/// line); returns how many fields the line has.
fn split_fields<'a>(line: &'a str, buf: &mut [&'a str; 5]) -> usize {
    let mut n = 0;
    for f in line
        .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
        .filter(|s| !s.is_empty())
    {
        if n < buf.len() {
            buf[n] = f;
        }
        n += 1;
    }
    n
}

/// Text at least this long is parsed in parallel chunks (after its first data line).
const PARALLEL_TEXT: usize = 1 << 20;

/// What the lines before have fixed: the columns, the field count, whether data has begun
/// (a header is only looked for before it).
#[derive(Clone, Copy)]
struct LineState {
    cols: Columns,
    width: Option<usize>,
    seen_data: bool,
    weighted: bool,
}

/// Samples read from a file: the points, and their weights when the file has a weight
/// column.
#[derive(Debug, Clone, Default)]
pub struct Samples {
    /// The points (in huge pages when many: [`super::store`]).
    pub points: Points,
    /// The weight of each point (BSDF-style samples), if the file has them.
    pub weights: Option<Vec<f64>>,
}

/// Parse sample text (named `source` in messages) into points of `domain`.
///
/// Long text is parsed in parallel: the lines up to the first point fix the columns and the
/// field count, then the rest is cut at line ends into chunks parsed on all cores with their
/// true line numbers; the points and the first error (in file order) are those of a
/// sequential parse.
pub fn parse_samples(
    text: &str,
    source: &str,
    domain: &Domain,
    columns: Columns,
) -> Result<Vec<Point>> {
    parse_weighted_samples(text, source, domain, columns, false).map(|s| s.points.to_vec())
}

/// [`parse_samples`] with weights: the last field of every line is the sample's weight when
/// `weighted` is set or the header's last column is `w` or `weight` (any finite or
/// non-finite number: a NaN weight is the sampler's defect, judged by the weight check, not
/// an input error).
pub fn parse_weighted_samples(
    text: &str,
    source: &str,
    domain: &Domain,
    columns: Columns,
    weighted: bool,
) -> Result<Samples> {
    let mut p = TextParser::new(source, domain, columns, weighted);
    p.feed(text)?;
    p.finish()
}

/// How feeding bytes to a [`TextParser`] failed.
#[derive(Debug)]
enum Fed {
    /// The byte at this offset is not UTF-8.
    Utf8(usize),
    /// A line does not parse.
    Parse(Error),
}

/// Sample text parsed piece by piece ([`TextParser::feed`], each piece ending at a line's
/// end or the input's), with the points, line numbers and errors of one
/// [`parse_weighted_samples`] over the whole text: a file is read a block at a time into
/// one reused buffer rather than whole into fresh memory.
struct TextParser<'a> {
    source: &'a str,
    domain: &'a Domain,
    st: LineState,
    /// The number of the next line.
    line: usize,
    points: Samples,
    /// The chunks' buffers, reused from block to block: fresh ones each block were faulted
    /// in page by page again (the allocator hands large freed blocks back to the system),
    /// half the reader's page faults.
    pool: Vec<Samples>,
}

impl<'a> TextParser<'a> {
    fn new(source: &'a str, domain: &'a Domain, columns: Columns, weighted: bool) -> Self {
        TextParser {
            source,
            domain,
            st: LineState {
                cols: columns,
                width: None,
                seen_data: false,
                weighted,
            },
            line: 1,
            points: Samples::default(),
            pool: Vec::new(),
        }
    }

    /// Parse the next lines: `text` ends after a '\n', or at the end of the input.
    fn feed(&mut self, text: &str) -> Result<()> {
        self.feed_bytes(text.as_bytes()).map_err(|e| match e {
            Fed::Parse(e) => e,
            Fed::Utf8(_) => unreachable!("a str is UTF-8"),
        })
    }

    /// [`TextParser::feed`] of bytes, checked to be UTF-8 as they are parsed (on all cores
    /// for long text): the first byte that is not is returned as [`Fed::Utf8`], its offset
    /// in `bytes`, whenever it comes before any line that fails to parse ([`Fed::Parse`]);
    /// after a parse error the rest of `bytes` may be unchecked.
    fn feed_bytes(&mut self, bytes: &[u8]) -> std::result::Result<(), Fed> {
        use rayon::prelude::*;
        let (source, domain) = (self.source, self.domain);
        let st = &mut self.st;
        let points = &mut self.points;
        let pool = &mut self.pool;
        fn utf8(b: &[u8], at: usize) -> std::result::Result<&str, Fed> {
            std::str::from_utf8(b).map_err(|e| Fed::Utf8(at + e.valid_up_to()))
        }
        // The head, line by line until the first point (which fixes the columns and width).
        let mut head = 0;
        if points.points.is_empty() {
            for line in bytes.split_inclusive(|&b| b == b'\n') {
                let text = utf8(line, head)?;
                parse_lines(text, self.line, source, domain, st, points).map_err(Fed::Parse)?;
                head += line.len();
                self.line += 1;
                if !points.points.is_empty() {
                    break;
                }
            }
        }
        let rest = &bytes[head..];
        if rest.len() < PARALLEL_TEXT {
            let text = utf8(rest, head)?;
            self.line +=
                parse_lines(text, self.line, source, domain, st, points).map_err(Fed::Parse)?;
            return Ok(());
        }
        let st = *st;
        let parts = rayon::current_num_threads().max(1) * 4;
        let mut cuts = vec![0];
        for k in 1..parts {
            let at = rest.len() * k / parts;
            let at = rest[at..]
                .iter()
                .position(|&b| b == b'\n')
                .map_or(rest.len(), |i| at + i + 1);
            cuts.push(at);
        }
        cuts.push(rest.len());
        cuts.dedup();
        // Each chunk is checked whole, then parsed as if it began at line 1 (its lines are
        // counted while it is parsed); the first chunk in file order that is not UTF-8 is
        // reported, else the first that fails to parse is parsed again from its true first
        // line (the lines of the chunks before it, all parsed, are known), so the error
        // names the line a sequential parse would.
        if pool.len() < cuts.len() - 1 {
            pool.resize_with(cuts.len() - 1, Samples::default);
        }
        let parsed: Vec<std::result::Result<usize, Fed>> = cuts
            .par_windows(2)
            .zip(pool.par_iter_mut())
            .map(|(w, out)| {
                let c = utf8(&rest[w[0]..w[1]], head + w[0])?;
                out.points.clear();
                out.weights = None;
                crate::cpu::vectorized(ParseChunk {
                    text: c,
                    source,
                    domain,
                    st,
                    out,
                })
                .map_err(Fed::Parse)
            })
            .collect();
        if let Some(&Err(Fed::Utf8(at))) = parsed.iter().find(|r| matches!(r, Err(Fed::Utf8(_)))) {
            return Err(Fed::Utf8(at));
        }
        let mut l = self.line;
        for ((r, w), out) in parsed.into_iter().zip(cuts.windows(2)).zip(pool.iter()) {
            let lines = match r {
                Ok(r) => r,
                Err(e) => {
                    let c = utf8(&rest[w[0]..w[1]], head + w[0])?;
                    let mut s = st;
                    let mut v = Samples::default();
                    parse_lines(c, l, source, domain, &mut s, &mut v).map_err(Fed::Parse)?;
                    // Line numbers change only the messages: not reached.
                    return Err(e);
                }
            };
            l += lines;
            points.points.extend_from_slice(&out.points);
            if let Some(w) = &out.weights {
                points
                    .weights
                    .get_or_insert_with(Vec::new)
                    .extend_from_slice(w);
            }
        }
        self.line = l;
        Ok(())
    }

    /// The samples, once the whole input was fed.
    fn finish(mut self) -> Result<Samples> {
        if self.st.weighted && self.points.weights.is_none() {
            self.points.weights = Some(Vec::new());
        }
        self.points.points = enough(self.points.points, self.source)?;
        Ok(self.points)
    }
}

/// A chunk of sample text parsed as if it began at line 1, with the lines before it having
/// fixed `st`, compiled for the CPU ([`crate::cpu::vectorized`]): the points (into `out`,
/// empty) and the lines.
struct ParseChunk<'a> {
    text: &'a str,
    source: &'a str,
    domain: &'a Domain,
    st: LineState,
    out: &'a mut Samples,
}

impl pulp::WithSimd for ParseChunk<'_> {
    type Output = Result<usize>;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        let mut st = self.st;
        self.out.points.reserve(self.text.len() / 40);
        parse_lines(self.text, 1, self.source, self.domain, &mut st, self.out)
    }
}

/// Parse `text`'s lines (the first is line `line0` of `source`) into `points`, with the
/// columns, width and header state `st` of the lines before; returns the number of lines.
///
/// Once the columns and the width are fixed (after the first point), each line is first
/// tried by [`fast_line`] (numbers read from the bytes by `fast_float2`, no splitting);
/// any line it does not take (a comment, a blank line, a malformed or unusual one) goes
/// through [`parse_line`], which gives the same points and every error.
#[inline(always)]
fn parse_lines(
    text: &str,
    line0: usize,
    source: &str,
    domain: &Domain,
    st: &mut LineState,
    out: &mut Samples,
) -> Result<usize> {
    let bytes = text.as_bytes();
    let mut pos = 0;
    let mut lines = 0;
    while pos < bytes.len() {
        if st.seen_data
            && st.cols != Columns::Auto
            && let Some(width) = st.width
        {
            let wcol = usize::from(st.weighted);
            if let Some((vals, next)) = fast_line(bytes, pos, width + wcol) {
                let p = point_of(&vals, st.cols);
                if let Some(p) = checked_on_manifold(domain, p) {
                    out.points.push(p);
                    if st.weighted {
                        out.weights.get_or_insert_with(Vec::new).push(vals[width]);
                    }
                    pos = next;
                    lines += 1;
                    continue;
                }
            }
        }
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| pos + i);
        // `pos` and `end` are at the text's ends or next to a '\n': char boundaries.
        let line = &text[pos..end];
        parse_line(line, line0 + lines, source, domain, st, out)?;
        pos = end + 1;
        lines += 1;
    }
    Ok(lines)
}

/// Whether `b` separates fields: the ASCII bytes [`split_fields`] splits at (`,`, `;` and
/// the ASCII whitespace other than the line's end).
#[inline]
fn is_separator(b: u8) -> bool {
    matches!(b, b',' | b';' | b' ' | b'\t' | b'\r' | 0x0b | 0x0c)
}

/// The `fields` finite numbers of the line starting at byte `pos` and where the next line
/// starts, when the line is exactly that: numbers separated (and optionally surrounded) by
/// [`is_separator`] bytes, each read whole by `fast_float2` (correctly rounded, as `str::parse`
/// is, so the values are the same). `None` for anything else (fewer or more fields, a
/// non-finite value, a character that is not part of a number, non-ASCII text): the line
/// is then left to [`parse_line`].
#[inline]
fn fast_line(bytes: &[u8], mut i: usize, fields: usize) -> Option<([f64; 4], usize)> {
    let mut v = [0.0f64; 4];
    for slot in v.iter_mut().take(fields) {
        while i < bytes.len() && is_separator(bytes[i]) {
            i += 1;
        }
        let (x, len) = fast_float2::parse_partial::<f64, _>(&bytes[i..]).ok()?;
        if len == 0 || !x.is_finite() {
            return None;
        }
        i += len;
        if i < bytes.len() && !is_separator(bytes[i]) && bytes[i] != b'\n' {
            return None;
        }
        *slot = x;
    }
    while i < bytes.len() && is_separator(bytes[i]) {
        i += 1;
    }
    match bytes.get(i) {
        None => Some((v, i)),
        Some(b'\n') => Some((v, i + 1)),
        Some(_) => None,
    }
}

/// The point of a line's values in `cols` (θ, φ turned into the direction).
#[inline]
fn point_of(vals: &[f64], cols: Columns) -> Point {
    match cols {
        Columns::Xyz => [vals[0], vals[1], vals[2]],
        Columns::Xy => [vals[0], vals[1], 0.0],
        Columns::X => [vals[0], 0.0, 0.0],
        Columns::ThetaPhi => {
            let (st, ct) = vals[0].sin_cos();
            let (sp, cp) = vals[1].sin_cos();
            [st * cp, st * sp, ct]
        }
        Columns::Auto => unreachable!("the columns are resolved before a point is made"),
    }
}

/// A point already within [`MANIFOLD_TOLERANCE`] of `domain`, with directions renormalized
/// to unit length.
#[inline]
fn on_manifold(domain: &Domain, p: Point) -> Point {
    if let Domain::Sphere { .. } = domain {
        let len = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        [p[0] / len, p[1] / len, p[2] / len]
    } else {
        p
    }
}

/// [`on_manifold`] of `p` when it is within [`MANIFOLD_TOLERANCE`] of `domain`
/// ([`Domain::manifold_distance`]), the direction's length computed once for the test and
/// the renormalization (the same values as the two apart).
#[inline]
fn checked_on_manifold(domain: &Domain, p: Point) -> Option<Point> {
    if let Domain::Sphere { .. } = domain {
        let len = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        ((len - 1.0).abs() <= MANIFOLD_TOLERANCE).then(|| [p[0] / len, p[1] / len, p[2] / len])
    } else {
        (domain.manifold_distance(&p) <= MANIFOLD_TOLERANCE).then_some(p)
    }
}

/// Parse one line (line `lineno` of `source`, without its '\n') into `out`, with the state
/// `st` of the lines before: the general parser (header, comments, every error).
fn parse_line(
    raw: &str,
    lineno: usize,
    source: &str,
    domain: &Domain,
    st: &mut LineState,
    out: &mut Samples,
) -> Result<()> {
    let err = |line: usize, col: Option<usize>, problem: String| {
        let at = match col {
            Some(c) => format!("line {line}, column {c}"),
            None => format!("line {line}"),
        };
        Error::stream(source, format!("{at}: {problem}"))
    };
    let line = raw.trim();
    if line.is_empty() || line.starts_with('#') {
        return Ok(());
    }
    let mut buf = [""; 5];
    let count = split_fields(line, &mut buf);
    let fields: &[&str] = &buf[..count.min(buf.len())];
    if !st.seen_data
        && fields.iter().any(|f| f.parse::<f64>().is_err())
        && let Some((h, hw)) = header_columns(fields)
    {
        if st.weighted && !hw {
            return Err(err(
                lineno,
                None,
                "weights were asked for (--weighted) but the header names no weight \
                 column (its last column would be `w` or `weight`)"
                    .into(),
            ));
        }
        st.weighted |= hw;
        if st.cols != Columns::Auto && st.cols != h {
            return Err(err(
                lineno,
                None,
                format!(
                    "the header says {h:?} columns but {:?} was asked for",
                    st.cols
                ),
            ));
        }
        st.cols = h;
        st.seen_data = true;
        return Ok(());
    }
    st.seen_data = true;
    let mut vals = [0.0f64; 3];
    let wcol = usize::from(st.weighted);
    if count > 3 + wcol || count <= wcol {
        return Err(err(
            lineno,
            None,
            format!(
                "{} fields; a sample is x,y,z (3 fields), theta,phi or x,y (2 fields), \
                 or x (1 field){}",
                count,
                if st.weighted { ", then its weight" } else { "" }
            ),
        ));
    }
    let weight = if st.weighted {
        let c = fields.len();
        let f = fields[c - 1];
        Some(
            f.parse::<f64>()
                .map_err(|_| err(lineno, Some(c), format!("weight `{f}` is not a number")))?,
        )
    } else {
        None
    };
    let fields = &fields[..fields.len() - wcol];
    for (c, f) in fields.iter().enumerate() {
        let v: f64 = f
            .parse()
            .map_err(|_| err(lineno, Some(c + 1), format!("`{f}` is not a number")))?;
        if !v.is_finite() {
            return Err(err(
                lineno,
                Some(c + 1),
                format!("value `{f}` is not finite"),
            ));
        }
        vals[c] = v;
    }
    match st.width {
        None => st.width = Some(fields.len()),
        Some(w) if w != fields.len() => {
            return Err(err(
                lineno,
                None,
                format!("{} fields, but earlier lines have {w}", fields.len()),
            ));
        }
        _ => {}
    }
    if st.cols == Columns::Auto {
        st.cols = match (fields.len(), domain) {
            (3, _) => Columns::Xyz,
            (2, Domain::Sphere { .. }) => Columns::ThetaPhi,
            (2, d) if d.planar() => Columns::Xy,
            (2, _) => {
                return Err(err(
                    lineno,
                    None,
                    format!(
                        "x,y samples need a domain in the plane z = 0, not the {}",
                        domain.describe()
                    ),
                ));
            }
            _ => Columns::X,
        };
    }
    let need = match st.cols {
        Columns::Xyz => 3,
        Columns::X => 1,
        _ => 2,
    };
    if fields.len() != need {
        return Err(err(
            lineno,
            None,
            format!(
                "{} fields, but {:?} columns need {need}",
                fields.len(),
                st.cols
            ),
        ));
    }
    let p = point_of(&vals, st.cols);
    if st.cols == Columns::Xy && !domain.planar() {
        return Err(err(
            lineno,
            None,
            format!(
                "x,y samples need a pdf on a domain in the plane z = 0, not one on the {}",
                domain.describe()
            ),
        ));
    }
    if st.cols == Columns::X && *domain != Domain::Interval {
        return Err(err(
            lineno,
            None,
            format!(
                "one-number samples need a pdf on the interval, not one on the {}",
                domain.describe()
            ),
        ));
    }
    let dist = domain.manifold_distance(&p);
    if dist > MANIFOLD_TOLERANCE {
        return Err(err(
            lineno,
            None,
            format!(
                "the point {p:?} is not on the {} (off by {dist:.3e}; tolerance \
                 {MANIFOLD_TOLERANCE:e})",
                domain.describe()
            ),
        ));
    }
    out.points.push(on_manifold(domain, p));
    if let Some(w) = weight {
        out.weights.get_or_insert_with(Vec::new).push(w);
    }
    Ok(())
}

/// Read and parse a sample file: NumPy `.npy` (by its magic bytes), raw little-endian
/// `f32`/`f64` (by the extension `.f32`/`.f64`), else text. Weights, if the file has them,
/// are dropped (see [`read_weighted_samples`]).
pub fn read_samples(path: &std::path::Path, domain: &Domain, columns: Columns) -> Result<Points> {
    read_weighted_samples(path, domain, columns, false).map(|s| s.points)
}

/// [`read_samples`] with weights: with `weighted`, every row ends in the sample's weight
/// (text, `.npy` of shape (n, k + 1), raw rows of k + 1 numbers); a text header whose last
/// column is `w` or `weight` says so too.
pub fn read_weighted_samples(
    path: &std::path::Path,
    domain: &Domain,
    columns: Columns,
    weighted: bool,
) -> Result<Samples> {
    use std::io::Read as _;
    let name = path.display().to_string();
    let io = |e| Error::io(name.clone(), e);
    let mut file = std::fs::File::open(path).map_err(io)?;
    // The first block tells a `.npy` file (by its magic bytes); text is then read a block
    // at a time ([`read_text`]), binary samples whole.
    let mut buf = vec![0u8; READ_BLOCK];
    let (len, eof) = read_block(&mut file, &mut buf, 0).map_err(io)?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if buf[..len].starts_with(NPY_MAGIC) || matches!(ext, "f32" | "f64") {
        buf.truncate(len);
        if !eof {
            // Reserved to the file's size first: `read_to_end` alone grows the buffer by
            // doubling, copying what it holds (a third of the time of a 10^7-row f32 file).
            let size = file.metadata().map_or(0, |m| m.len()) as usize;
            buf.reserve_exact(size.saturating_sub(len).saturating_add(1));
            file.read_to_end(&mut buf).map_err(io)?;
        }
        let bytes = buf;
        if bytes.starts_with(NPY_MAGIC) {
            let (width, f32s, data) = npy_header(&bytes, &name)?;
            return binary_samples(data, f32s, Some(width), &name, domain, columns, weighted);
        }
        return binary_samples(&bytes, ext == "f32", None, &name, domain, columns, weighted);
    }
    read_text(&mut file, buf, len, eof, &name, domain, columns, weighted)
}

/// Bytes of sample text read at a time into [`read_text`]'s buffer (which grows only for a
/// longer line).
const READ_BLOCK: usize = 8 << 20;

/// Read from `file` into `buf[len..]` until it is full or the file ends; returns the bytes
/// now in `buf` and whether the file ended.
fn read_block(
    file: &mut std::fs::File,
    buf: &mut [u8],
    mut len: usize,
) -> std::io::Result<(usize, bool)> {
    use std::io::Read as _;
    while len < buf.len() {
        match file.read(&mut buf[len..]) {
            Ok(0) => return Ok((len, true)),
            Ok(k) => len += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok((len, false))
}

/// Read on from `file` into `buf` (whose first `len` bytes are read already, `eof`: all
/// of the file) until it holds a line's end or the file's end, growing it for a line
/// longer than it; returns the bytes in `buf`, whether the file ended, and where the text
/// to parse ends (after the last '\n', or at the file's end).
fn block_to_line_end(
    file: &mut std::fs::File,
    buf: &mut Vec<u8>,
    mut len: usize,
    mut eof: bool,
) -> std::io::Result<(usize, bool, usize)> {
    loop {
        if eof {
            return Ok((len, eof, len));
        }
        if let Some(i) = buf[..len].iter().rposition(|&b| b == b'\n') {
            return Ok((len, eof, i + 1));
        }
        if len == buf.len() {
            buf.resize(buf.len() * 2, 0);
        }
        (len, eof) = read_block(file, buf, len)?;
    }
}

/// Sample text from `file`, whose first `len` bytes are in `buf` (`eof`: all of it), read a
/// block at a time into two reused buffers and parsed up to each block's last line end
/// ([`TextParser`]; the next block is read and checked while the workers parse this one),
/// with the points and errors of [`parse_weighted_samples`] over the whole file: bytes that
/// are not UTF-8 are reported wherever they are, also after a line that does not parse
/// (whose error is kept until the file is read).
#[allow(clippy::too_many_arguments)]
fn read_text(
    file: &mut std::fs::File,
    mut buf: Vec<u8>,
    len: usize,
    eof: bool,
    name: &str,
    domain: &Domain,
    columns: Columns,
    weighted: bool,
) -> Result<Samples> {
    let io = |e| Error::io(name.to_string(), e);
    let not_utf8 = |at: usize| {
        Error::stream(
            name.to_string(),
            format!(
                "not UTF-8 text (byte {at}): binary samples need a .npy file or the \
                 extension .f32/.f64"
            ),
        )
    };
    let mut parser = TextParser::new(name, domain, columns, weighted);
    if let Ok(m) = file.metadata() {
        // Room for all the points (about 40 bytes a line or more), so they are not moved as
        // they grow.
        parser
            .points
            .points
            .reserve((m.len() / 40).min(1 << 28) as usize);
    }
    let mut next = vec![0u8; buf.len()];
    let (mut len, mut eof, mut cut) = block_to_line_end(file, &mut buf, len, eof).map_err(io)?;
    let mut deferred: Option<Error> = None;
    let mut offset = 0usize;
    loop {
        let carry = len - cut;
        if next.len() < buf.len() {
            next.resize(buf.len(), 0);
        }
        next[..carry].copy_from_slice(&buf[cut..len]);
        let block = &buf[..cut];
        let feed = || -> Result<()> {
            let fed = match deferred {
                None => parser.feed_bytes(block),
                // After a line that did not parse, the rest is only checked.
                Some(_) => std::str::from_utf8(block)
                    .map(|_| ())
                    .map_err(|e| Fed::Utf8(e.valid_up_to())),
            };
            match fed {
                Ok(()) => Ok(()),
                Err(Fed::Utf8(at)) => Err(not_utf8(offset + at)),
                Err(Fed::Parse(e)) => {
                    // Bytes that are not UTF-8 anywhere in the file come first.
                    if let Err(u) = std::str::from_utf8(block) {
                        return Err(not_utf8(offset + u.valid_up_to()));
                    }
                    deferred = Some(e);
                    Ok(())
                }
            }
        };
        let read = || -> std::io::Result<_> {
            if eof {
                return Ok(None);
            }
            let (l, e) = read_block(file, &mut next, carry)?;
            block_to_line_end(file, &mut next, l, e).map(Some)
        };
        let (fed, got) = rayon::join(feed, read);
        fed?;
        let Some(got) = got.map_err(io)? else {
            break;
        };
        offset += cut;
        std::mem::swap(&mut buf, &mut next);
        (len, eof, cut) = got;
    }
    match deferred {
        Some(e) => Err(e),
        None => parser.finish(),
    }
}

/// The magic bytes of a NumPy `.npy` file.
const NPY_MAGIC: &[u8] = b"\x93NUMPY";

/// The row width, element type (`true`: f32) and data of a `.npy` file (format versions 1–3,
/// C order, dtype `<f4` or `<f8`, shape (n,) or (n, k)). The header is the Python dict
/// literal NumPy writes (`{'descr': '<f8', 'fortran_order': False, 'shape': (n, 3), }`),
/// read by its three keys.
fn npy_header<'a>(bytes: &'a [u8], source: &str) -> Result<(usize, bool, &'a [u8])> {
    let bad = |why: String| Error::stream(source, format!("not a supported .npy file: {why}"));
    let major = *bytes.get(6).ok_or_else(|| bad("truncated".into()))?;
    let (len, start) = match major {
        1 => (
            u16::from_le_bytes([
                bytes.get(8).copied().unwrap_or(0),
                bytes.get(9).copied().unwrap_or(0),
            ]) as usize,
            10,
        ),
        2 | 3 => {
            let b = bytes.get(8..12).ok_or_else(|| bad("truncated".into()))?;
            (u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize, 12)
        }
        v => return Err(bad(format!("format version {v}"))),
    };
    let header = bytes
        .get(start..start + len)
        .ok_or_else(|| bad("truncated header".into()))?;
    let header = std::str::from_utf8(header).map_err(|_| bad("header is not text".into()))?;
    let value = |key: &str| -> Option<&str> {
        let i = header.find(&format!("'{key}'"))? + key.len() + 2;
        let rest = header[i..].trim_start().strip_prefix(':')?.trim_start();
        Some(rest)
    };
    let descr = value("descr").ok_or_else(|| bad("no 'descr'".into()))?;
    let f32s = if descr.starts_with("'<f4'") {
        true
    } else if descr.starts_with("'<f8'") {
        false
    } else {
        let d: String = descr.chars().take_while(|c| *c != ',').collect();
        return Err(bad(format!("dtype {d}; samples must be '<f4' or '<f8'")));
    };
    if !value("fortran_order").is_some_and(|v| v.starts_with("False")) {
        return Err(bad(
            "Fortran order (write it with np.ascontiguousarray)".into()
        ));
    }
    let shape = value("shape").ok_or_else(|| bad("no 'shape'".into()))?;
    let inner = shape
        .strip_prefix('(')
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| bad(format!("shape {shape}")))?;
    let dims: Vec<usize> = inner
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().map_err(|_| bad(format!("shape ({inner})"))))
        .collect::<Result<_>>()?;
    let width = match dims.as_slice() {
        [_] => 1,
        [_, k] => *k,
        _ => return Err(bad(format!("shape ({inner}); samples are (n,) or (n, k)"))),
    };
    let rows = dims[0];
    let size = if f32s { 4 } else { 8 };
    let data = &bytes[start + len..];
    if data.len() != rows * width * size {
        return Err(bad(format!(
            "{} data bytes for shape ({inner}), expected {}",
            data.len(),
            rows * width * size
        )));
    }
    Ok((width, f32s, data))
}

/// Points from binary rows of `width` numbers (`None`: from `columns`, or from the domain:
/// 3 on spheres and triangles off the plane z = 0, 2 on planar domains, 1 on the interval).
/// The same checks as text (finite values, on the manifold, directions renormalized),
/// errors naming the row.
fn binary_samples(
    data: &[u8],
    f32s: bool,
    width: Option<usize>,
    source: &str,
    domain: &Domain,
    columns: Columns,
    weighted: bool,
) -> Result<Samples> {
    let size = if f32s { 4 } else { 8 };
    let wcol = usize::from(weighted);
    let width_of_point = width.map(|w| w.saturating_sub(wcol));
    let cols = match (columns, width_of_point) {
        (Columns::Auto, Some(3)) => Columns::Xyz,
        (Columns::Auto, Some(2)) if matches!(domain, Domain::Sphere { .. }) => Columns::ThetaPhi,
        (Columns::Auto, Some(2)) => Columns::Xy,
        (Columns::Auto, Some(1)) => Columns::X,
        (Columns::Auto, None) if matches!(domain, Domain::Interval) => Columns::X,
        (Columns::Auto, None) if domain.planar() => Columns::Xy,
        (Columns::Auto, None) => Columns::Xyz,
        (c, _) => c,
    };
    let need = match cols {
        Columns::Xyz => 3,
        Columns::X => 1,
        _ => 2,
    };
    let per_row = need + wcol;
    let weight_note = if weighted { " and a weight" } else { "" };
    if let Some(w) = width
        && w != per_row
    {
        return Err(Error::stream(
            source,
            format!("{w} numbers a row, but {cols:?} columns{weight_note} need {per_row}"),
        ));
    }
    let row = per_row * size;
    if !data.len().is_multiple_of(row) {
        return Err(Error::stream(
            source,
            format!(
                "{} bytes is not a whole number of {per_row}-number rows of {size}-byte \
                 floats",
                data.len()
            ),
        ));
    }
    let read = |b: &[u8]| -> f64 {
        if f32s {
            f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        } else {
            f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]])
        }
    };
    // Rows `r0..` of `bytes` into `pts` (and their weights into `ws`), the first bad row an
    // error naming it.
    let convert = |r0: usize, bytes: &[u8], pts: &mut [Point], ws: &mut [f64]| -> Result<()> {
        for (i, chunk) in bytes.chunks_exact(row).enumerate() {
            let r = r0 + i;
            let mut v = [0.0f64; 3];
            let (chunk, wb) = chunk.split_at(need * size);
            if weighted {
                ws[i] = read(wb);
            }
            for (k, b) in chunk.chunks_exact(size).enumerate() {
                v[k] = read(b);
                if !v[k].is_finite() {
                    return Err(Error::stream(
                        source,
                        format!(
                            "row {}, column {}: value {} is not finite",
                            r + 1,
                            k + 1,
                            v[k]
                        ),
                    ));
                }
            }
            let p = point_of(&v, cols);
            let Some(q) = checked_on_manifold(domain, p) else {
                let dist = domain.manifold_distance(&p);
                return Err(Error::stream(
                    source,
                    format!(
                        "row {}: the point {p:?} is not on the {} (off by {dist:.3e}; \
                         tolerance {MANIFOLD_TOLERANCE:e})",
                        r + 1,
                        domain.describe()
                    ),
                ));
            };
            pts[i] = q;
        }
        Ok(())
    };
    // Converted in parallel, blocks of rows written in place (the output's pages first
    // touched by the thread that fills them); the first error in row order is the one
    // reported, as a serial pass would.
    use rayon::prelude::*;
    let n = data.len() / row;
    let mut points = Points::zeroed(n);
    let mut weights = vec![0.0f64; if weighted { n } else { 0 }];
    let blocks = data
        .par_chunks(row * BINARY_ROWS_PER_TASK)
        .zip(points.par_chunks_mut(BINARY_ROWS_PER_TASK))
        .enumerate();
    let done: Vec<Result<()>> = if weighted {
        blocks
            .zip(weights.par_chunks_mut(BINARY_ROWS_PER_TASK))
            .map(|((t, (b, p)), w)| convert(t * BINARY_ROWS_PER_TASK, b, p, w))
            .collect()
    } else {
        blocks
            .map(|(t, (b, p))| convert(t * BINARY_ROWS_PER_TASK, b, p, &mut []))
            .collect()
    };
    done.into_iter().collect::<Result<Vec<()>>>()?;
    Ok(Samples {
        points: enough(points, source)?,
        weights: weighted.then_some(weights),
    })
}

/// Rows of a binary sample file converted by one task of [`binary_samples`]: enough that a
/// task's start costs nothing beside it, few enough that both cores get many.
const BINARY_ROWS_PER_TASK: usize = 1 << 14;

/// The samples read, or an error naming `source` when there are too few for the tests.
fn enough(points: Points, source: &str) -> Result<Points> {
    if (points.len() as u64) < super::chi2::MIN_SAMPLES {
        return Err(Error::stream(
            source,
            format!(
                "too few samples for the tests: {} found, at least {} needed",
                points.len(),
                super::chi2::MIN_SAMPLES
            ),
        ));
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lines through [`parse_line`] alone (the general parser, never [`fast_line`]).
    fn general(text: &str, domain: &Domain, weighted: bool) -> Result<Samples> {
        let mut st = LineState {
            cols: Columns::Auto,
            width: None,
            seen_data: false,
            weighted,
        };
        let mut out = Samples::default();
        for (i, line) in text.lines().enumerate() {
            parse_line(line, i + 1, "t", domain, &mut st, &mut out)?;
        }
        Ok(out)
    }

    fn bits(s: &Samples) -> (Vec<[u64; 3]>, Option<Vec<u64>>) {
        (
            s.points.iter().map(|p| p.map(f64::to_bits)).collect(),
            s.weights
                .as_ref()
                .map(|w| w.iter().map(|v| v.to_bits()).collect()),
        )
    }

    /// The fast path gives the general parser's points and weights bit for bit, and its
    /// errors word for word, on lines written every way the format allows (and some it
    /// does not), in the sequential and the parallel (chunked) parse.
    #[test]
    fn fast_lines_agree_with_the_general_parser() {
        use rand_core::Rng as _;
        let mut g = rand_pcg::Pcg64::new(0x5eed, 0x0dd_c0ffee);
        let unit = |w: u64| (w >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        let seps = [",", ", ", " ", "\t", ";", " ,  ", ",,"];
        let hemi = Domain::hemisphere();
        let mut lines = vec!["# written by a test".to_string(), "x,y,z,w".to_string()];
        for i in 0..40_000 {
            let (a, b) = (unit(g.next_u64()), unit(g.next_u64()));
            let (s, c) = (2.0 * std::f64::consts::PI * b).sin_cos();
            let (r, z) = (a.sqrt(), (1.0 - a).sqrt());
            let v = [r * c, r * s, z, unit(g.next_u64()) * 3.0];
            let fmt = |x: f64, k: u64| match k % 6 {
                0 => format!("{x:e}"),
                1 => format!("{x}"),
                2 => format!("{x:.6}"),
                3 => format!("{x:+E}"),
                4 => format!("{x:.3e}"),
                _ => format!("{x:.17}"),
            };
            let k = g.next_u64();
            let sep = seps[(k % seps.len() as u64) as usize];
            let mut line = v
                .iter()
                .map(|&x| fmt(x, g.next_u64()))
                .collect::<Vec<_>>()
                .join(sep);
            match i % 997 {
                5 => line.push('\r'),
                6 => line = format!("  {line}  "),
                7 => line = String::new(),
                8 => line = "# comment".into(),
                9 => line.push_str(" # trailing"),
                10 => line = line.replacen('.', ",", 1),
                11 => line = line.replacen("e", "x", 1),
                12 => line.push_str(",inf"),
                13 => line = line.replacen('0', "\u{a0}0", 1),
                14 => line = format!("{line}\u{3000}"),
                15 => line = ".5e-0,0.,.8660254037844386,1".into(),
                _ => {}
            }
            lines.push(line);
        }
        // Every line alone after a valid head (errors are per line), then the whole
        // text (sequential below PARALLEL_TEXT, chunked above).
        let head = format!("{}\n{}\n{}\n", lines[0], lines[1], lines[2]);
        for line in &lines[3..] {
            let text = format!("{head}{line}\n0,0,1,1\n");
            let fast = parse_weighted_samples(&text, "t", &hemi, Columns::Auto, false);
            let slow = general(&text, &hemi, false).and_then(|s| {
                Ok(Samples {
                    points: enough(s.points, "t")?,
                    weights: s.weights,
                })
            });
            match (&fast, &slow) {
                (Ok(f), Ok(s)) => assert_eq!(bits(f), bits(s), "{line:?}"),
                (Err(f), Err(s)) => assert_eq!(f.to_string(), s.to_string(), "{line:?}"),
                _ => panic!("{line:?}: {fast:?} vs {slow:?}"),
            }
        }
        let good: Vec<&String> = lines[3..]
            .iter()
            .filter(|l| general(&format!("{head}{l}\n"), &hemi, false).is_ok())
            .collect();
        let mut text = head.clone();
        while text.len() < 2 * PARALLEL_TEXT {
            for l in &good {
                text.push_str(l);
                text.push('\n');
            }
        }
        let fast = parse_weighted_samples(&text, "t", &hemi, Columns::Auto, false).unwrap();
        let slow = general(&text, &hemi, false).unwrap();
        assert_eq!(bits(&fast), bits(&slow));
        // An error deep in the parallel parse names its true line.
        let bad_at = text.len() * 2 / 3;
        let cut = bad_at + text[bad_at..].find('\n').unwrap() + 1;
        let line_no = text[..cut].matches('\n').count() + 1;
        let broken = format!("{}1,2,oops,1\n{}", &text[..cut], &text[cut..]);
        let e = parse_weighted_samples(&broken, "t", &hemi, Columns::Auto, false).unwrap_err();
        assert!(
            e.to_string().contains(&format!("line {line_no}, column 3")),
            "{e}"
        );
    }

    /// Text read a block at a time (blocks far smaller than the lines here, so every kind of
    /// cut is met: inside a number, at a line end, a line longer than the block) gives the
    /// samples and errors of one parse of the whole text, bytes that are not UTF-8 included.
    #[test]
    fn text_read_in_blocks_matches_one_parse() {
        let dir = tempfile::tempdir().unwrap();
        let hemi = Domain::hemisphere();
        let mut body = String::from("# written by a test\nx,y,z,w\n");
        for i in 0..3000 {
            let t = i as f64 * 0.001;
            let (s, c) = t.sin_cos();
            let r = (1.0 - 0.25f64).sqrt();
            body.push_str(&format!("{:.17e},{:.17e},0.5,{}\n", r * c, r * s, i));
            if i % 700 == 0 {
                body.push_str("# a comment\n\n");
            }
        }
        let long = format!("# {}\n", "x".repeat(5000));
        let cases: Vec<Vec<u8>> = vec![
            body.clone().into_bytes(),
            body.trim_end().to_string().into_bytes(),
            format!("{long}{body}").into_bytes(),
            format!("{body}0.1,0.2,oops,1\n{body}").into_bytes(),
            {
                let mut b = format!("{body}0.1,0.2,oops,1\n{body}").into_bytes();
                b.extend([b'#', 0xff, b'\n']);
                b
            },
            {
                let mut b = body.clone().into_bytes();
                b.insert(b.len() / 2, 0xc3);
                b
            },
            b"x,y,z\n".to_vec(),
            Vec::new(),
        ];
        // Text long enough for blocks parsed in parallel chunks: whole, with a byte that is
        // not UTF-8 deep inside, and with a bad line before it.
        let mut big = body.clone();
        while big.len() < 3 * PARALLEL_TEXT {
            big.push_str(&body[body.find("w\n").unwrap() + 2..]);
        }
        let mut cases = cases;
        cases.push(big.clone().into_bytes());
        let mut b = big.clone().into_bytes();
        b.insert(b.len() * 5 / 6, 0xff);
        cases.push(b.clone());
        let at = big.len() / 4;
        let at = at + big[at..].find('\n').unwrap() + 1;
        b.splice(at..at, b"0.1,0.2,oops,1\n".iter().copied());
        cases.push(b);
        let mut b = big.clone().into_bytes();
        b.splice(at..at, b"0.1,0.2,oops,1\n".iter().copied());
        cases.push(b);
        for (k, bytes) in cases.iter().enumerate() {
            let path = dir.path().join(format!("s{k}.csv"));
            std::fs::write(&path, bytes).unwrap();
            let whole = match String::from_utf8(bytes.clone()) {
                Ok(t) => parse_weighted_samples(
                    &t,
                    &path.display().to_string(),
                    &hemi,
                    Columns::Auto,
                    false,
                )
                .map(|s| bits(&s))
                .map_err(|e| e.to_string()),
                Err(e) => Err(format!("(byte {})", e.utf8_error().valid_up_to())),
            };
            let blocks: &[usize] = if bytes.len() > PARALLEL_TEXT {
                &[PARALLEL_TEXT + 4099, 2 * PARALLEL_TEXT]
            } else {
                &[7, 64, 1000]
            };
            for &block in blocks {
                let mut f = std::fs::File::open(&path).unwrap();
                let mut buf = vec![0u8; block];
                let (len, eof) = read_block(&mut f, &mut buf, 0).unwrap();
                let name = path.display().to_string();
                let got = read_text(&mut f, buf, len, eof, &name, &hemi, Columns::Auto, false)
                    .map(|s| bits(&s))
                    .map_err(|e| e.to_string());
                match (&whole, &got) {
                    (Ok(a), Ok(b)) => assert_eq!(a, b, "case {k}, block {block}"),
                    (Err(a), Err(b)) => assert!(
                        b.contains(a.as_str()) || a == b,
                        "case {k}, block {block}: {a} vs {b}"
                    ),
                    _ => panic!("case {k}, block {block}: {whole:?} vs {got:?}"),
                }
            }
            let via_path = read_weighted_samples(&path, &hemi, Columns::Auto, false)
                .map(|s| bits(&s))
                .map_err(|e| e.to_string());
            assert_eq!(whole.is_ok(), via_path.is_ok(), "case {k}");
        }
    }
}
