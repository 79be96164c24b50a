//! Samples written by another program, tested against a built-in pdf.
//!
//! # Format
//! Text, one sample per line; fields separated by commas, semicolons, tabs or spaces; blank
//! lines and lines starting with `#` are ignored. The columns are:
//!
//! * `x,y,z` — three numbers: a point (a unit vector for directional pdfs);
//! * `theta,phi` — two numbers, radians: the direction (sin θ cos φ, sin θ sin φ, cos θ);
//! * `x,y` — two numbers: a point of a domain in the plane z = 0 (the disk, the square, a
//!   triangle there);
//! * `x` — one number: a point of the interval.
//!
//! An optional header line names them (`x,y,z`, `theta,phi` or `θ,φ`, `x,y`, `x`; any case).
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

fn header_columns(fields: &[&str]) -> Option<Columns> {
    let names: Vec<String> = fields.iter().map(|f| f.trim().to_lowercase()).collect();
    let names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    match names.as_slice() {
        ["x", "y", "z"] => Some(Columns::Xyz),
        ["theta", "phi"] | ["θ", "φ"] => Some(Columns::ThetaPhi),
        ["x", "y"] => Some(Columns::Xy),
        ["x"] => Some(Columns::X),
        _ => None,
    }
}

fn split_fields(line: &str) -> Vec<&str> {
    line.split(|c: char| c == ',' || c == ';' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .collect()
}

/// Parse sample text (named `source` in messages) into points of `domain`.
pub fn parse_samples(
    text: &str,
    source: &str,
    domain: &Domain,
    columns: Columns,
) -> Result<Vec<Point>> {
    let err = |line: usize, col: Option<usize>, problem: String| {
        let at = match col {
            Some(c) => format!("line {line}, column {c}"),
            None => format!("line {line}"),
        };
        Error::stream(source, format!("{at}: {problem}"))
    };
    let mut cols = columns;
    let mut width: Option<usize> = None;
    let mut points = Vec::new();
    let mut seen_data = false;
    for (i, raw) in text.lines().enumerate() {
        let lineno = i + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields = split_fields(line);
        if !seen_data
            && fields.iter().any(|f| f.parse::<f64>().is_err())
            && let Some(h) = header_columns(&fields)
        {
            if cols != Columns::Auto && cols != h {
                return Err(err(
                    lineno,
                    None,
                    format!("the header says {h:?} columns but {cols:?} was asked for"),
                ));
            }
            cols = h;
            seen_data = true;
            continue;
        }
        seen_data = true;
        let mut vals = [0.0f64; 3];
        if fields.len() > 3 || fields.is_empty() {
            return Err(err(
                lineno,
                None,
                format!(
                    "{} fields; a sample is x,y,z (3 fields), theta,phi or x,y (2 fields), \
                     or x (1 field)",
                    fields.len()
                ),
            ));
        }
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
        match width {
            None => width = Some(fields.len()),
            Some(w) if w != fields.len() => {
                return Err(err(
                    lineno,
                    None,
                    format!("{} fields, but earlier lines have {w}", fields.len()),
                ));
            }
            _ => {}
        }
        if cols == Columns::Auto {
            cols = match (fields.len(), domain) {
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
        let need = match cols {
            Columns::Xyz => 3,
            Columns::X => 1,
            _ => 2,
        };
        if fields.len() != need {
            return Err(err(
                lineno,
                None,
                format!("{} fields, but {cols:?} columns need {need}", fields.len()),
            ));
        }
        let mut p = match cols {
            Columns::Xyz => vals,
            Columns::Xy => [vals[0], vals[1], 0.0],
            Columns::X => [vals[0], 0.0, 0.0],
            Columns::ThetaPhi => {
                let (st, ct) = vals[0].sin_cos();
                let (sp, cp) = vals[1].sin_cos();
                [st * cp, st * sp, ct]
            }
            Columns::Auto => unreachable!("resolved above"),
        };
        if cols == Columns::Xy && !domain.planar() {
            return Err(err(
                lineno,
                None,
                format!(
                    "x,y samples need a pdf on a domain in the plane z = 0, not one on the {}",
                    domain.describe()
                ),
            ));
        }
        if cols == Columns::X && *domain != Domain::Interval {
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
        if let Domain::Sphere { .. } = domain {
            let len = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            p = [p[0] / len, p[1] / len, p[2] / len];
        }
        points.push(p);
    }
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

/// Read and parse a sample file.
pub fn read_samples(
    path: &std::path::Path,
    domain: &Domain,
    columns: Columns,
) -> Result<Vec<Point>> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(name.clone(), e))?;
    parse_samples(&text, &name, domain, columns)
}
