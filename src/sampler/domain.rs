//! Where a sampler's points live: the [`Domain`]s (sphere caps, the unit disk, triangles),
//! their measures and the charts with constant Jacobian that the χ² test bins in, with the
//! tolerances for points that are on the manifold or the support's edge only up to rounding.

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
    /// The unit square [0, 1]² in the plane z = 0; measure: area. Chart (a, b) = (x, y),
    /// J = 1.
    Square,
    /// The unit interval [0, 1] on the x axis; measure: length. Chart a = x; b is unused
    /// (the pdf does not depend on it, so ∫ db = 1 and J = 1); grids on it have one b cell.
    Interval,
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

/// φ/2π in [0, 1) of the point's azimuth φ = atan2(y, x) ([`super::trig::atan2`], within
/// a few units in the last place of libm's).
#[inline]
pub fn azimuth_fraction(p: &Point) -> f64 {
    fraction_of_angle(super::trig::atan2(p[1], p[0]))
}

/// φ/2π in [0, 1) of an angle in (−π, π] (a negative one wrapped by adding 1; one that
/// rounds to 1.0 that way is φ = 0), without a branch.
#[inline(always)]
fn fraction_of_angle(phi: f64) -> f64 {
    use super::trig::select;
    let f = phi * (0.5 / PI);
    let g = f + 1.0;
    select(f < 0.0, select(g >= 1.0, 0.0, g), f)
}

/// [`azimuth_fraction`] of every point, written to `out` (same length), bit for bit: one
/// branch-free pass ([`super::trig::atan2_regular`]), then the rare special points (on the
/// axis, or not finite) redone through libm's atan2.
pub fn azimuth_fractions(pts: &[Point], out: &mut [f64]) {
    crate::cpu::vectorized(AzimuthLoop { pts, out });
}

/// [`azimuth_fractions`]' loops, compiled for the CPU ([`crate::cpu::vectorized`]).
struct AzimuthLoop<'a> {
    pts: &'a [Point],
    out: &'a mut [f64],
}

impl pulp::WithSimd for AzimuthLoop<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        azimuth_loop(self.pts, self.out)
    }
}

/// [`azimuth_fractions`]' loops.
#[inline(always)]
fn azimuth_loop(pts: &[Point], out: &mut [f64]) {
    use super::trig::{atan2_regular, atan2_special};
    for (o, p) in out.iter_mut().zip(pts) {
        *o = fraction_of_angle(atan2_regular(p[1], p[0]));
    }
    for (o, p) in out.iter_mut().zip(pts) {
        if atan2_special(p[1], p[0]) {
            *o = azimuth_fraction(p);
        }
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

    /// The unit right triangle (0, 0), (1, 0), (0, 1) in the plane z = 0.
    pub fn unit_triangle() -> Self {
        Domain::Triangle {
            a: [0.0, 0.0, 0.0],
            b: [1.0, 0.0, 0.0],
            c: [0.0, 1.0, 0.0],
        }
    }

    /// Whether the domain lies in the plane z = 0 (so samples may be given as x, y).
    pub fn planar(&self) -> bool {
        match self {
            Domain::Disk | Domain::Square => true,
            Domain::Triangle { a, b, c } => a[2] == 0.0 && b[2] == 0.0 && c[2] == 0.0,
            Domain::Sphere { .. } | Domain::Interval => false,
        }
    }

    /// The measure the pdf is taken with respect to.
    pub fn measure(&self) -> &'static str {
        match self {
            Domain::Sphere { .. } => "solid angle (sr)",
            Domain::Disk | Domain::Triangle { .. } | Domain::Square => "area",
            Domain::Interval => "length",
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
            Domain::Square => "unit square [0, 1]² in the plane z = 0".into(),
            Domain::Interval => "unit interval [0, 1]".into(),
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
            Domain::Square | Domain::Interval => 1.0,
        }
    }

    /// Whether the chart's a coordinate is the square of a coordinate the point moves
    /// smoothly with (a = r² on the disk, a = s² on a triangle). A pdf smooth on the domain is
    /// then a smooth function of √a, but behaves like √a at a = 0, where a quadrature rule in
    /// a converges slowly (adaptive Simpson recursed to its depth limit at every strip that
    /// touches a = 0); integrating in √a (da = 2√a d√a) is exact and smooth.
    pub fn a_is_square(&self) -> bool {
        matches!(self, Domain::Disk | Domain::Triangle { .. })
    }

    /// Whether the chart's b axis is unused (one b cell; the interval).
    pub fn one_dimensional(&self) -> bool {
        matches!(self, Domain::Interval)
    }

    /// Whether the chart's b coordinate is the azimuth fraction φ/2π (spheres and the disk).
    pub fn azimuthal(&self) -> bool {
        matches!(self, Domain::Sphere { .. } | Domain::Disk)
    }

    /// [`Domain::chart`] on a sphere or the disk given the point's azimuth fraction `az`
    /// ([`azimuth_fraction`] of `p`, computed once for the chart and the PIT); on the other
    /// domains `az` is ignored.
    #[inline]
    pub fn chart_given_azimuth(&self, p: &Point, az: f64) -> Option<(f64, f64)> {
        match *self {
            Domain::Sphere { z_min } => {
                let z = p[2].min(1.0);
                if z < z_min - SUPPORT_TOLERANCE {
                    return None;
                }
                let z = z.max(z_min);
                Some(((z - z_min) / (1.0 - z_min), az))
            }
            Domain::Disk => {
                let r2 = p[0] * p[0] + p[1] * p[1];
                if r2 > 1.0 + SUPPORT_TOLERANCE {
                    return None;
                }
                Some((r2.min(1.0), az))
            }
            _ => self.chart(p),
        }
    }

    /// On a sphere or the disk, whether `p` is inside and its chart a coordinate, as
    /// [`Domain::chart_given_azimuth`] gives them (a is meaningless outside), computed
    /// without a branch so that a loop of it runs on vectors; on the other domains
    /// [`Domain::chart`]'s.
    #[inline(always)]
    pub fn azimuthal_a(&self, p: &Point) -> (bool, f64) {
        match *self {
            Domain::Sphere { z_min } => {
                // z is never NaN (min with 1 drops a NaN), so ≥ is the negated <.
                let z = p[2].min(1.0);
                let inside = z >= z_min - SUPPORT_TOLERANCE;
                (inside, (z.max(z_min) - z_min) / (1.0 - z_min))
            }
            Domain::Disk => {
                let r2 = p[0] * p[0] + p[1] * p[1];
                // A NaN r² is not > the limit: inside, as in `chart_given_azimuth`.
                let inside = r2 <= 1.0 + SUPPORT_TOLERANCE || r2.is_nan();
                (inside, r2.min(1.0))
            }
            _ => self.chart(p).map_or((false, 0.0), |(a, _)| (true, a)),
        }
    }

    /// The chart coordinates (a, b) of a point; `None` when the point is outside the domain
    /// (below the cap, outside the disk or the triangle). Points are assumed to be on the
    /// manifold (see [`Domain::manifold_distance`]).
    #[inline]
    pub fn chart(&self, p: &Point) -> Option<(f64, f64)> {
        match *self {
            Domain::Sphere { .. } | Domain::Disk => {
                self.chart_given_azimuth(p, azimuth_fraction(p))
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
            Domain::Square => {
                let t = SUPPORT_TOLERANCE;
                let inside = |v: f64| (-t..=1.0 + t).contains(&v);
                if !(inside(p[0]) && inside(p[1])) {
                    return None;
                }
                Some((p[0].clamp(0.0, 1.0), p[1].clamp(0.0, 1.0)))
            }
            Domain::Interval => {
                let t = SUPPORT_TOLERANCE;
                if !(-t..=1.0 + t).contains(&p[0]) {
                    return None;
                }
                Some((p[0].clamp(0.0, 1.0), 0.0))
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
            Domain::Square => [ca, cb, 0.0],
            Domain::Interval => [ca, 0.0, 0.0],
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
            Domain::Square => p[2].abs(),
            Domain::Interval => p[1].hypot(p[2]),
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

#[cfg(test)]
mod wide_tests {
    use super::*;

    /// [`azimuth_fractions`] runs its loops through `crate::cpu::vectorized`; called directly
    /// here they are compiled for the baseline target: the same bits, special points included.
    #[test]
    fn wide_azimuths_match_the_baseline_bit_for_bit() {
        let mut pts: Vec<Point> = (0..5000)
            .map(|i| {
                let t = i as f64 * 0.001_234_567;
                let r = [1e-300, 1e-8, 0.3, 1.0][i % 4];
                [r * (7.0 * t).cos(), r * (3.0 * t).sin(), t.cos()]
            })
            .collect();
        pts.extend([
            [0.0, 0.0, 1.0],
            [-0.0, 0.0, 1.0],
            [0.0, -0.0, -1.0],
            [f64::NAN, 1.0, 0.0],
            [f64::INFINITY, 1.0, 0.0],
            [1.0, -1.0, 0.0],
            [-1.0, 1e-320, 0.0],
        ]);
        let (mut wide, mut base) = (vec![0.0; pts.len()], vec![0.0; pts.len()]);
        azimuth_fractions(&pts, &mut wide);
        azimuth_loop(&pts, &mut base);
        let bits = |v: &[f64]| -> Vec<u64> { v.iter().map(|x| x.to_bits()).collect() };
        assert_eq!(bits(&wide), bits(&base));
    }
}
