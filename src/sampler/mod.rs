//! Monte Carlo warps (samplers) and their tests.
//!
//! A path tracer turns uniforms into directions and points: θ = acos √(1 − u₁), φ = 2πu₂
//! draws cosine-weighted directions on the hemisphere (the inverse transform of the chapter's
//! §4.2). A [`Sampler`] is such a warp together with what it *claims*: its pdf with respect to
//! a stated measure (solid angle on the sphere, area on a disk or triangle), its domain, and
//! the exact CDFs of its one-dimensional marginals. The tests check the claims against the
//! samples:
//!
//! * [`ks`]: each marginal through its exact CDF (the probability integral transform), then
//!   the Kolmogorov–Smirnov statistic with the exact finite-n p-value of [`crate::stats::ks`].
//! * [`chi2`]: a histogram on the domain in a chart with constant Jacobian ((z, φ) on the
//!   sphere, (r², φ) on the disk, (s², w) on a triangle), with the expected count of every cell
//!   from the pdf integrated numerically; a sample where the pdf is zero fails outright.
//! * [`pit`]: the marginals' PIT values as a uniform stream ([`PitGenerator`]), so that the
//!   serial and lattice checks of the battery see correlations a warp introduces.
//!
//! Built-ins ([`SAMPLERS`]) include deliberately wrong *controls* that the tests must catch
//! (a cosine lobe with exponent 1.02, a warp reusing u₁ for both coordinates, a uniform
//! hemisphere that claims the cosine pdf). [`WarpTest`] runs both checks on a user's own warp
//! from `cargo test`; [`file`](mod@file) reads samples written by another program.

pub mod chi2;
pub mod controls;
pub mod custom;
pub mod file;
pub mod ks;
pub mod pit;
pub mod plots;
pub mod run;
pub mod samples;
pub mod warps;

pub use custom::{WarpResult, WarpTest};
pub use pit::PitGenerator;
pub use run::{SamplerOptions, SamplerRun, run_sampler};

use crate::{Error, Result};
use serde::Serialize;
use std::f64::consts::PI;

/// A point of a sampler's domain: a unit vector for directions, (x, y, 0) on the unit disk,
/// a point in space on a triangle.
pub type Point = [f64; 3];

/// Where a sampler's points live, and the chart with constant Jacobian used for histograms.
///
/// The chart maps the domain onto the unit square [0, 1]²; the pdf's measure is a constant
/// ([`Domain::chart_jacobian`]) times the chart's area element, so the expected count of a
/// chart cell is n·J·∫∫ pdf da db.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Domain {
    /// Unit vectors with z ≥ `z_min` (−1: the sphere, 0: the upper hemisphere, cos θ_max: a
    /// cap about +z); measure: solid angle. Chart a = (z − z_min)/(1 − z_min),
    /// b = φ/2π with φ = atan2(y, x) in [0, 2π); dω = dz dφ, so J = 2π(1 − z_min).
    Sphere {
        /// The lowest z in the domain.
        z_min: f64,
    },
    /// The unit disk in the plane z = 0; measure: area. Chart a = r², b = φ/2π;
    /// dA = r dr dφ = ½ d(r²) dφ, so J = π.
    Disk,
    /// The triangle with vertices `a`, `b`, `c`; measure: area. With barycentric weights
    /// (β, γ) of `b` and `c`, s = β + γ and w = γ/s, the chart is (s², w);
    /// dA = 2·Area·dβ dγ = 2·Area·s ds dw = Area·d(s²) dw, so J = Area.
    Triangle {
        /// First vertex.
        a: Point,
        /// Second vertex.
        b: Point,
        /// Third vertex.
        c: Point,
    },
}

/// Largest distance of a point from its domain's manifold (the unit sphere, the plane z = 0,
/// the triangle's plane) accepted as lying on it: samples printed with 7 significant digits
/// or computed in single precision are within ~1e-7 of unit length; 1e-6 leaves room for
/// both and still rejects anything that is not a normalized direction.
pub const MANIFOLD_TOLERANCE: f64 = 1e-6;

/// Points this close to the edge of the support (z = z_min, r = 1, a triangle's edge) are
/// snapped onto it rather than counted as outside: a correct warp lands exactly on the edge
/// only up to rounding (r = 1 gives x² + y² = 1 + 2e-16), and treating that as a sample
/// where the pdf is zero would fail a correct warp.
pub const SUPPORT_TOLERANCE: f64 = 1e-12;

fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: Point, b: Point) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: Point, b: Point) -> Point {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// φ/2π in [0, 1) of the point's azimuth φ = atan2(y, x).
#[inline]
pub fn azimuth_fraction(p: &Point) -> f64 {
    let f = p[1].atan2(p[0]) * (0.5 / PI);
    if f < 0.0 {
        let g = f + 1.0;
        // f in (−ε, 0) rounds to 1.0: that is φ = 0.
        if g >= 1.0 { 0.0 } else { g }
    } else {
        f
    }
}

impl Domain {
    /// The upper hemisphere (z ≥ 0).
    pub fn hemisphere() -> Self {
        Domain::Sphere { z_min: 0.0 }
    }

    /// The whole sphere.
    pub fn sphere() -> Self {
        Domain::Sphere { z_min: -1.0 }
    }

    /// The measure the pdf is taken with respect to.
    pub fn measure(&self) -> &'static str {
        match self {
            Domain::Sphere { .. } => "solid angle (sr)",
            Domain::Disk | Domain::Triangle { .. } => "area",
        }
    }

    /// A short description for reports.
    pub fn describe(&self) -> String {
        match self {
            Domain::Sphere { z_min } if *z_min == -1.0 => "unit sphere".into(),
            Domain::Sphere { z_min } if *z_min == 0.0 => "upper unit hemisphere (z ≥ 0)".into(),
            Domain::Sphere { z_min } => format!("spherical cap z ≥ {z_min}"),
            Domain::Disk => "unit disk in the plane z = 0".into(),
            Domain::Triangle { a, b, c } => format!("triangle {a:?}, {b:?}, {c:?}"),
        }
    }

    /// The chart's constant Jacobian: measure = J · da db.
    pub fn chart_jacobian(&self) -> f64 {
        match *self {
            Domain::Sphere { z_min } => 2.0 * PI * (1.0 - z_min),
            Domain::Disk => PI,
            Domain::Triangle { a, b, c } => {
                let n = cross(sub(b, a), sub(c, a));
                0.5 * dot(n, n).sqrt()
            }
        }
    }

    /// The chart coordinates (a, b) of a point; `None` when the point is outside the domain
    /// (below the cap, outside the disk or the triangle). Points are assumed to be on the
    /// manifold (see [`Domain::manifold_distance`]).
    #[inline]
    pub fn chart(&self, p: &Point) -> Option<(f64, f64)> {
        match *self {
            Domain::Sphere { z_min } => {
                let z = p[2].min(1.0);
                if z < z_min - SUPPORT_TOLERANCE {
                    return None;
                }
                let z = z.max(z_min);
                Some(((z - z_min) / (1.0 - z_min), azimuth_fraction(p)))
            }
            Domain::Disk => {
                let r2 = p[0] * p[0] + p[1] * p[1];
                if r2 > 1.0 + SUPPORT_TOLERANCE {
                    return None;
                }
                Some((r2.min(1.0), azimuth_fraction(p)))
            }
            Domain::Triangle { a, b, c } => {
                let (beta, gamma) = barycentric(a, b, c, p);
                let t = SUPPORT_TOLERANCE;
                if beta < -t || gamma < -t || beta + gamma > 1.0 + t {
                    return None;
                }
                let (beta, gamma) = (beta.max(0.0), gamma.max(0.0));
                let s = (beta + gamma).min(1.0);
                let w = if s > 0.0 {
                    (gamma / (beta + gamma)).min(1.0)
                } else {
                    0.0
                };
                Some((s * s, w))
            }
        }
    }

    /// The point at chart coordinates (a, b) in [0, 1]².
    pub fn unchart(&self, ca: f64, cb: f64) -> Point {
        match *self {
            Domain::Sphere { z_min } => {
                let z = z_min + ca * (1.0 - z_min);
                let r = (1.0 - z * z).max(0.0).sqrt();
                let (s, c) = (2.0 * PI * cb).sin_cos();
                [r * c, r * s, z]
            }
            Domain::Disk => {
                let r = ca.sqrt();
                let (s, c) = (2.0 * PI * cb).sin_cos();
                [r * c, r * s, 0.0]
            }
            Domain::Triangle { a, b, c } => {
                let s = ca.sqrt();
                let gamma = s * cb;
                let beta = s - gamma;
                let alpha = 1.0 - s;
                [
                    alpha * a[0] + beta * b[0] + gamma * c[0],
                    alpha * a[1] + beta * b[1] + gamma * c[1],
                    alpha * a[2] + beta * b[2] + gamma * c[2],
                ]
            }
        }
    }

    /// Distance of a point from the domain's manifold: | |p| − 1 | on the sphere, |z| for
    /// the disk, the distance from the triangle's plane.
    pub fn manifold_distance(&self, p: &Point) -> f64 {
        match *self {
            Domain::Sphere { .. } => (dot(*p, *p).sqrt() - 1.0).abs(),
            Domain::Disk => p[2].abs(),
            Domain::Triangle { a, b, c } => {
                let n = cross(sub(b, a), sub(c, a));
                dot(sub(*p, a), n).abs() / dot(n, n).sqrt()
            }
        }
    }
}

/// Barycentric weights (β, γ) of `b` and `c` for the projection of `p` on the plane of the
/// triangle (a, b, c), from cross products with the normal n = (b − a) × (c − a):
/// β = ((p − a) × (c − a))·n / |n|², γ = ((b − a) × (p − a))·n / |n|². The Gram form
/// (d00·d11 − d01²) computes |n|² as a difference of near-equal products and loses
/// ~log10(longest edge² / area) digits on a sliver (2.5e-11 at 1000:1, enough to push edge
/// points outside the support tolerance); the cross products do not.
fn barycentric(a: Point, b: Point, c: Point, p: &Point) -> (f64, f64) {
    let v0 = sub(b, a);
    let v1 = sub(c, a);
    let v2 = sub(*p, a);
    let n = cross(v0, v1);
    let nn = dot(n, n);
    (dot(cross(v2, v1), n) / nn, dot(cross(v0, v2), n) / nn)
}

/// One marginal a sampler knows the exact CDF of.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MarginalInfo {
    /// The variable, e.g. `cos θ`.
    pub name: String,
    /// Its CDF, e.g. `F(cos θ) = cos²θ`.
    pub cdf: String,
}

impl MarginalInfo {
    /// A marginal named `name` with CDF `cdf` (both for reports).
    pub fn new(name: impl Into<String>, cdf: impl Into<String>) -> Self {
        MarginalInfo {
            name: name.into(),
            cdf: cdf.into(),
        }
    }
}

/// Whether a built-in is a correct warp or a deliberately wrong control.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A correct warp: its samples follow its pdf.
    Warp,
    /// A known-bad control: its samples do not follow the pdf it claims.
    Control,
}

/// A Monte Carlo warp: uniforms in, points out, with the pdf and marginal CDFs it claims.
///
/// The batch methods have default implementations that call the per-point ones; since a
/// default method is compiled for each implementing type, one dynamic call per batch is all
/// a `Box<dyn Sampler>` costs.
pub trait Sampler: Send + Sync {
    /// The canonical spec (`phong:exponent=20`).
    fn name(&self) -> String;

    /// Warp or control.
    fn kind(&self) -> Kind {
        Kind::Warp
    }

    /// Uniforms consumed per point.
    fn dimension(&self) -> usize {
        2
    }

    /// The domain and its measure.
    fn domain(&self) -> Domain;

    /// The point for `u` (length [`Sampler::dimension`], values in [0, 1)).
    fn sample(&self, u: &[f64]) -> Point;

    /// The claimed pdf at `p` with respect to the domain's measure (0 outside its support).
    fn pdf(&self, p: &Point) -> f64;

    /// The marginals whose exact CDFs are known, in the order [`Sampler::pit`] writes them.
    fn marginals(&self) -> Vec<MarginalInfo>;

    /// The probability integral transform of each marginal at `p`: F_i(x_i(p)) in [0, 1],
    /// written to `out` (length = number of marginals).
    fn pit(&self, p: &Point, out: &mut [f64]);

    /// The quantile of marginal `i` (its variable's value where F_i = q), for plots; `None`
    /// when unknown (plots are then drawn against F_i itself).
    fn marginal_quantile(&self, _i: usize, _q: f64) -> Option<f64> {
        None
    }

    /// The uniforms that give `p`, where the warp has an inverse.
    fn inverse(&self, _p: &Point) -> Option<Vec<f64>> {
        None
    }

    /// Warp a batch: `u` holds `out.len()` consecutive groups of [`Sampler::dimension`]
    /// uniforms.
    fn sample_batch(&self, u: &[f64], out: &mut [Point]) {
        let d = self.dimension();
        for (o, chunk) in out.iter_mut().zip(u.chunks_exact(d)) {
            *o = self.sample(chunk);
        }
    }

    /// The PIT values of a batch: `cols[i][k]` gets marginal i of point k (each column is
    /// extended by `pts.len()` values).
    fn pit_batch(&self, pts: &[Point], cols: &mut [Vec<f64>]) {
        let m = cols.len();
        let mut buf = [0.0f64; 8];
        for p in pts {
            self.pit(p, &mut buf[..m]);
            for (c, &v) in cols.iter_mut().zip(&buf[..m]) {
                c.push(v);
            }
        }
    }
}

impl std::fmt::Debug for dyn Sampler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Sampler({})", self.name())
    }
}

/// A catalog entry of the built-in samplers.
#[derive(Debug, Clone, Copy)]
pub struct SamplerInfo {
    /// The name used on the command line.
    pub name: &'static str,
    /// Warp or control.
    pub kind: Kind,
    /// One line for listings.
    pub description: &'static str,
    /// Its parameters, with defaults.
    pub params: &'static str,
}

/// Every built-in sampler, warps first, then controls.
pub const SAMPLERS: &[SamplerInfo] = &[
    SamplerInfo {
        name: "cosine-hemisphere",
        kind: Kind::Warp,
        description: "cosine-weighted hemisphere by the inverse transform: θ = acos √(1 − u₁), \
                      φ = 2πu₂; pdf cos θ/π (solid angle)",
        params: "",
    },
    SamplerInfo {
        name: "cosine-hemisphere-malley",
        kind: Kind::Warp,
        description: "cosine-weighted hemisphere by Malley's method: concentric disk, lifted \
                      to z = √(1 − r²); pdf cos θ/π (solid angle)",
        params: "",
    },
    SamplerInfo {
        name: "uniform-hemisphere",
        kind: Kind::Warp,
        description: "uniform on the hemisphere: z = u₁, φ = 2πu₂; pdf 1/2π (solid angle)",
        params: "",
    },
    SamplerInfo {
        name: "uniform-sphere",
        kind: Kind::Warp,
        description: "uniform on the sphere: z = 1 − 2u₁, φ = 2πu₂; pdf 1/4π (solid angle)",
        params: "",
    },
    SamplerInfo {
        name: "concentric-disk",
        kind: Kind::Warp,
        description: "uniform on the unit disk by Shirley and Chiu's concentric map; pdf 1/π \
                      (area)",
        params: "",
    },
    SamplerInfo {
        name: "polar-disk",
        kind: Kind::Warp,
        description: "uniform on the unit disk: r = √u₁, φ = 2πu₂; pdf 1/π (area)",
        params: "",
    },
    SamplerInfo {
        name: "spherical-cap",
        kind: Kind::Warp,
        description: "uniform on the cap z ≥ cos_max: z = 1 − u₁(1 − cos_max), φ = 2πu₂; pdf \
                      1/(2π(1 − cos_max)) (solid angle)",
        params: "cos_max=0.5 (in (−1, 1))",
    },
    SamplerInfo {
        name: "phong",
        kind: Kind::Warp,
        description: "Phong lobe cos^k θ about +z: z = u₁^(1/(k+1)), φ = 2πu₂; pdf \
                      (k + 1) cos^k θ/2π (solid angle)",
        params: "exponent=20 (k ≥ 0)",
    },
    SamplerInfo {
        name: "ggx",
        kind: Kind::Warp,
        description: "GGX / Trowbridge–Reitz normals with pdf D(m) cos θ_m: tan²θ_m = \
                      α²u₁/(1 − u₁), φ = 2πu₂ (solid angle)",
        params: "alpha=0.3 (α > 0)",
    },
    SamplerInfo {
        name: "uniform-triangle",
        kind: Kind::Warp,
        description: "uniform on a triangle ABC (default A = (0,0,0), B = (1,0,0), \
                      C = (0.2,0.9,0.4)): β = √u₁(1 − u₂), γ = √u₁·u₂; pdf 1/Area (area)",
        params: "a=x/y/z, b=x/y/z, c=x/y/z (vertices; not on one line)",
    },
    SamplerInfo {
        name: "control-cosine-exp1.02",
        kind: Kind::Control,
        description: "CONTROL: samples the lobe cos^1.02 θ but claims the cosine pdf and \
                      marginals (KS: √n·D_n ≈ 0.0037·√n)",
        params: "",
    },
    SamplerInfo {
        name: "control-reused-u",
        kind: Kind::Control,
        description: "CONTROL: cosine warp that reuses u₁ for φ (θ = acos √(1 − u₁), \
                      φ = 2πu₁): exact marginals, wrong joint distribution",
        params: "",
    },
    SamplerInfo {
        name: "control-uniform-as-cosine",
        kind: Kind::Control,
        description: "CONTROL: uniform hemisphere samples claiming the cosine pdf and marginals",
        params: "",
    },
];

/// A parsed sampler spec: `name[:key=value,…]` (`;` also separates parameters, so a spec
/// fits inside a check's parameter list).
#[derive(Debug, Clone, PartialEq)]
pub struct SamplerSpec {
    /// The built-in's name.
    pub name: String,
    /// Its parameters, in order.
    pub params: Vec<(String, String)>,
}

impl SamplerSpec {
    /// Parse `name[:key=value,…]`.
    pub fn parse(text: &str) -> Result<Self> {
        let (name, rest) = match text.split_once(':') {
            Some((n, r)) => (n.trim(), r),
            None => (text.trim(), ""),
        };
        if !SAMPLERS.iter().any(|s| s.name == name) {
            return Err(Error::unknown(
                "sampler",
                name,
                SAMPLERS.iter().map(|s| s.name),
            ));
        }
        let mut params = Vec::new();
        for item in rest.split([',', ';']).filter(|s| !s.trim().is_empty()) {
            let Some((k, v)) = item.split_once('=') else {
                return Err(Error::invalid(
                    format!("sampler `{text}`"),
                    format!("`{item}` is not key=value"),
                ));
            };
            params.push((k.trim().to_string(), v.trim().to_string()));
        }
        Ok(SamplerSpec {
            name: name.to_string(),
            params,
        })
    }

    /// A floating-point parameter, or `default`; unknown keys are rejected by
    /// [`SamplerSpec::finish`].
    fn f64_or(&self, key: &str, default: f64) -> Result<f64> {
        match self.params.iter().find(|(k, _)| k == key) {
            None => Ok(default),
            Some((_, v)) => v.parse::<f64>().map_err(|_| {
                Error::invalid(
                    format!("sampler {}: {key}", self.name),
                    format!("`{v}` is not a number"),
                )
            }),
        }
    }

    /// A point parameter `x/y/z` (`/` because `,` and `;` separate parameters), or
    /// `default`.
    fn point_or(&self, key: &str, default: Point) -> Result<Point> {
        let Some((_, v)) = self.params.iter().find(|(k, _)| k == key) else {
            return Ok(default);
        };
        let bad = || {
            Error::invalid(
                format!("sampler {}: {key}", self.name),
                format!("`{v}` is not a point x/y/z (e.g. 0.2/0.9/0.4)"),
            )
        };
        let xs: Vec<f64> = v
            .split('/')
            .map(|t| t.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| bad())?;
        match xs[..] {
            [x, y, z] => Ok([x, y, z]),
            _ => Err(bad()),
        }
    }

    fn finish(&self, accepted: &[&str]) -> Result<()> {
        for (k, _) in &self.params {
            if !accepted.contains(&k.as_str()) {
                let hint = crate::error::closest(k, accepted.iter().copied())
                    .map(|s| format!(" (did you mean `{s}`?)"))
                    .unwrap_or_default();
                let takes = if accepted.is_empty() {
                    "it takes none".to_string()
                } else {
                    format!("it takes {}", accepted.join(", "))
                };
                return Err(Error::invalid(
                    format!("sampler {}: `{k}`", self.name),
                    format!("unknown parameter{hint}; {takes}"),
                ));
            }
        }
        Ok(())
    }

    /// Build the sampler.
    pub fn build(&self) -> Result<Box<dyn Sampler>> {
        use warps::*;
        let s: Box<dyn Sampler> = match self.name.as_str() {
            "cosine-hemisphere" => Box::new(CosineHemisphere),
            "cosine-hemisphere-malley" => Box::new(MalleyCosine),
            "uniform-hemisphere" => Box::new(UniformHemisphere),
            "uniform-sphere" => Box::new(UniformSphere),
            "concentric-disk" => Box::new(ConcentricDisk),
            "polar-disk" => Box::new(PolarDisk),
            "uniform-triangle" => {
                let a = self.point_or("a", UniformTriangle::A)?;
                let b = self.point_or("b", UniformTriangle::B)?;
                let c = self.point_or("c", UniformTriangle::C)?;
                self.finish(&["a", "b", "c"])?;
                return Ok(Box::new(UniformTriangle::new(a, b, c)?));
            }
            "spherical-cap" => {
                let c = self.f64_or("cos_max", 0.5)?;
                self.finish(&["cos_max"])?;
                return Ok(Box::new(SphericalCap::new(c)?));
            }
            "phong" => {
                let k = self.f64_or("exponent", 20.0)?;
                self.finish(&["exponent"])?;
                return Ok(Box::new(Phong::new(k)?));
            }
            "ggx" => {
                let a = self.f64_or("alpha", 0.3)?;
                self.finish(&["alpha"])?;
                return Ok(Box::new(Ggx::new(a)?));
            }
            "control-cosine-exp1.02" => Box::new(controls::cosine_exponent(1.02)),
            "control-reused-u" => Box::new(controls::ReusedU),
            "control-uniform-as-cosine" => Box::new(controls::UniformAsCosine),
            other => {
                return Err(Error::unknown(
                    "sampler",
                    other,
                    SAMPLERS.iter().map(|s| s.name),
                ));
            }
        };
        self.finish(&[])?;
        Ok(s)
    }
}

/// Build a built-in sampler from its spec (`ggx:alpha=0.1`).
pub fn build(spec: &str) -> Result<Box<dyn Sampler>> {
    SamplerSpec::parse(spec)?.build()
}

/// The built-in samplers as text, for listings.
pub fn list_text() -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    for s in SAMPLERS {
        let _ = writeln!(out, "  {:<26} {}", s.name, s.description);
        if !s.params.is_empty() {
            let _ = writeln!(out, "  {:<26}   params: {}", "", s.params);
        }
    }
    out
}
