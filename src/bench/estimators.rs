//! The estimators with known answers: a small path tracer on scenes whose exact value is known
//! in closed form, so that the error of every estimate can be measured exactly.
//!
//! # `furnace`
//! A point inside a closed sphere (radius 1, centred at the origin) whose diffuse wall has
//! albedo ρ = [`FURNACE_ALBEDO`] and emits L_e = [`FURNACE_EMISSION`] everywhere. The radiance
//! is the same everywhere and in every direction and solves L = L_e + ρL; with at most K
//! scattering events the path tracer estimates the truncated Neumann series
//! L_K = L_e Σ_{k=0}^{K} ρ^k = L_e (1 − ρ^(K+1))/(1 − ρ), and without a limit L_e/(1 − ρ).
//! The tracer is real: it follows a camera ray from an interior point, intersects the sphere
//! (from a point on a unit sphere along w the next hit is at t = −2 x·w, no square root),
//! builds an orthonormal frame on the inward normal (Duff et al. 2017, branchless) and warps
//! uniforms with the harness's own samplers (`cosine-hemisphere`, `uniform-hemisphere`).
//!
//! The path weight per bounce is f·cos θ / pdf with f = ρ/π:
//! * cosine sampling (pdf = cos θ/π): the weight is ρ, constant; at fixed depth the
//!   estimator is the constant L_K, so it has **zero variance** (its only error is rounding,
//!   ~1e−16): there is no randomness left to measure, and no slope to fit.
//! * uniform sampling (pdf = 1/(2π)): the weight is 2ρ cos θ, which varies (per-path
//!   variance 0.4926 at K = 8, from E[S_k²] = 1 + 2ρE[S_{k−1}] + (4ρ²/3)E[S_{k−1}²]).
//! * Russian roulette (`-rr`): after each scattering the path survives with probability
//!   q = ρ and the weight is divided by q; there is no depth limit (a safety cap of
//!   [`RR_CAP`] bounces, reached with probability ρ^RR_CAP = 2^−10000, i.e. never). With cosine
//!   sampling the weight then stays 1, so the estimate is L_e·(N + 1) with N the geometric
//!   number of survivals: the roulette is the estimator's *only* randomness, variance
//!   L_e² ρ/(1 − ρ)² = 2. With uniform sampling the weight per surviving bounce is 2 cos θ
//!   (second moment 4/3), so the variance is finite only for 4ρ/3 < 1, i.e. ρ < 3/4 — one
//!   reason ρ = 1/2 here; it is then 5 (E[S²] = (1 + 4ρ)/(1 − 4ρ/3) = 9, less E[S]² = 4).
//!
//! Uniforms per path: 2 per bounce at fixed depth, 3 per bounce with roulette (2 for the
//! direction, 1 for the survival draw).
//!
//! # `sky`
//! A diffuse plane (albedo ρ = [`SKY_ALBEDO`], normal +z) under a sky of radiance
//! L(θ) = 1 + cos θ. Its irradiance is E = ∫ L cos θ dω = 2π ∫₀¹ (1 + μ) μ dμ
//! = 2π (1/2 + 1/3) = π + 2π/3, so the reflected radiance is ρE/π = 5ρ/3 = 1.25. One bounce,
//! 2 uniforms per path. The estimator (ρ/π) L(ω) cos θ / pdf(ω) is ρ(1 + μ) under cosine
//! sampling (μ has density 2μ: variance ρ²/18 ≈ 0.0313) and 2ρ(1 + μ)μ under uniform sampling
//! (μ uniform: variance 61ρ²/45 ≈ 0.763), a variance ratio of 24.4.
//!
//! # `lattice-trap`
//! The integral over [0,1)³ of f(u₁,u₂,u₃) = 2u₁ (1 + cos 2π(9u₁ − 6u₂ + u₃)), fed with three
//! consecutive uniforms per path (what a path tracer does when one vertex draws two
//! uniforms for a direction and one for, say, a light or texture choice). The exact value is
//! 1: ∫ 2u₁ du₁ = 1, and the cosine term integrates to 0 over u₃ for every (u₁, u₂).
//! (9, −6, 1) is RANDU's shortest dual vector in three dimensions (`spectral_test(2^31, 65539,
//! 1, 3)`: ν₃² = 118, 15 planes): RANDU's x_{n+2} = 6x_{n+1} − 9x_n (mod 2^31), and with
//! u = x/2^31 exactly, 9u₁ − 6u₂ + u₃ is an integer for every one of its triples. The cosine
//! is then always 1, RANDU estimates ∫ 4u₁ = 2 (variance 4/3 per path), a bias of +1 that no
//! number of samples removes. Any generator whose triples are not on that lattice sees
//! variance 1 per path and no bias (MINSTD included: its own short dual vectors are
//! different). The integrand is fixed: it is a trap aligned with one generator's lattice,
//! not a test that adapts to the generator.

use std::f64::consts::PI;

use crate::generator::Generator;
use crate::sampler::Sampler;
use crate::{Error, Result};

/// Albedo of the furnace sphere.
pub const FURNACE_ALBEDO: f64 = 0.5;
/// Emitted radiance of the furnace wall.
pub const FURNACE_EMISSION: f64 = 1.0;
/// Maximum number of scattering events at fixed depth in the furnace.
pub const FURNACE_DEPTH: u32 = 8;
/// Safety cap on the bounces of a Russian-roulette path (never reached in practice).
pub const RR_CAP: u32 = 10_000;
/// Albedo of the plane under the sky.
pub const SKY_ALBEDO: f64 = 0.75;

/// A built-in scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Estimator {
    /// A point inside a closed diffuse emitting sphere.
    Furnace,
    /// A diffuse plane under the sky L(θ) = 1 + cos θ.
    Sky,
    /// An integrand aligned with RANDU's lattice.
    LatticeTrap,
}

/// How a path is sampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// Uniform hemisphere sampling, fixed depth.
    Uniform,
    /// Cosine importance sampling, fixed depth.
    Cosine,
    /// Uniform hemisphere sampling with Russian roulette, no depth limit.
    UniformRr,
    /// Cosine importance sampling with Russian roulette, no depth limit.
    CosineRr,
    /// Plain Monte Carlo over the unit cube (the lattice trap).
    Plain,
}

/// The scene names, for errors and `--help`.
pub const ESTIMATORS: &[&str] = &["furnace", "sky", "lattice-trap"];

impl Estimator {
    /// Parse a scene name.
    pub fn parse(name: &str) -> Result<Self> {
        match name.trim() {
            "furnace" => Ok(Estimator::Furnace),
            "sky" => Ok(Estimator::Sky),
            "lattice-trap" => Ok(Estimator::LatticeTrap),
            other if crate::scene::BUILT_IN.iter().any(|(n, _)| *n == other) => {
                Err(Error::invalid(
                    format!("bench --scene `{other}`"),
                    format!(
                        "that is a scene profile (for `plan` and `run --scene`); bench takes an \
                         estimator scene: {}",
                        ESTIMATORS.join(", ")
                    ),
                ))
            }
            other => Err(Error::unknown(
                "estimator scene",
                other,
                ESTIMATORS.iter().copied(),
            )),
        }
    }

    /// The scene's name.
    pub fn name(self) -> &'static str {
        match self {
            Estimator::Furnace => "furnace",
            Estimator::Sky => "sky",
            Estimator::LatticeTrap => "lattice-trap",
        }
    }

    /// The strategies that apply to the scene.
    pub fn strategies(self) -> &'static [Strategy] {
        match self {
            Estimator::Furnace => &[
                Strategy::Uniform,
                Strategy::Cosine,
                Strategy::UniformRr,
                Strategy::CosineRr,
            ],
            Estimator::Sky => &[Strategy::Uniform, Strategy::Cosine],
            Estimator::LatticeTrap => &[Strategy::Plain],
        }
    }

    /// The exact value the scene's estimator converges to with `strategy` (closed forms in
    /// the module docs; computed in f64, correct to rounding).
    pub fn exact(self, strategy: Strategy) -> f64 {
        match (self, strategy) {
            (Estimator::Furnace, Strategy::UniformRr | Strategy::CosineRr) => {
                FURNACE_EMISSION / (1.0 - FURNACE_ALBEDO)
            }
            (Estimator::Furnace, _) => {
                FURNACE_EMISSION * (1.0 - FURNACE_ALBEDO.powi(FURNACE_DEPTH as i32 + 1))
                    / (1.0 - FURNACE_ALBEDO)
            }
            (Estimator::Sky, _) => SKY_ALBEDO * (PI + 2.0 * PI / 3.0) / PI,
            (Estimator::LatticeTrap, _) => 1.0,
        }
    }

    /// A one-line description of the scene and its exact value, for reports.
    pub fn describe(self) -> String {
        match self {
            Estimator::Furnace => format!(
                "point inside a closed diffuse sphere, albedo {FURNACE_ALBEDO}, emission \
                 {FURNACE_EMISSION}; fixed depth K = {FURNACE_DEPTH}: L = Le(1 - rho^(K+1))/(1 - rho); \
                 Russian roulette (survival rho): L = Le/(1 - rho)"
            ),
            Estimator::Sky => format!(
                "diffuse plane, albedo {SKY_ALBEDO}, under the sky L = 1 + cos(theta): \
                 E = pi + 2pi/3, L = rho E/pi = 5 rho/3"
            ),
            Estimator::LatticeTrap => {
                "integral over [0,1)^3 of 2u1 (1 + cos 2pi(9u1 - 6u2 + u3)) = 1, \
                 aligned with RANDU's dual vector (9, -6, 1)"
                    .into()
            }
        }
    }
}

impl Strategy {
    /// Parse a strategy name.
    pub fn parse(name: &str) -> Result<Self> {
        match name.trim() {
            "uniform" => Ok(Strategy::Uniform),
            "cosine" => Ok(Strategy::Cosine),
            "uniform-rr" => Ok(Strategy::UniformRr),
            "cosine-rr" => Ok(Strategy::CosineRr),
            "plain" => Ok(Strategy::Plain),
            other => Err(Error::unknown(
                "strategy",
                other,
                ["uniform", "cosine", "uniform-rr", "cosine-rr", "plain"],
            )),
        }
    }

    /// The strategy's name.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Uniform => "uniform",
            Strategy::Cosine => "cosine",
            Strategy::UniformRr => "uniform-rr",
            Strategy::CosineRr => "cosine-rr",
            Strategy::Plain => "plain",
        }
    }

    fn roulette(self) -> bool {
        matches!(self, Strategy::UniformRr | Strategy::CosineRr)
    }

    fn sampler(self) -> Result<Option<Box<dyn Sampler>>> {
        Ok(match self {
            Strategy::Uniform | Strategy::UniformRr => {
                Some(crate::sampler::build("uniform-hemisphere")?)
            }
            Strategy::Cosine | Strategy::CosineRr => {
                Some(crate::sampler::build("cosine-hemisphere")?)
            }
            Strategy::Plain => None,
        })
    }
}

/// Uniforms from a generator, drawn in batches.
struct Uniforms<'a> {
    g: &'a mut dyn Generator,
    buf: Vec<f64>,
    pos: usize,
    ended: bool,
}

impl<'a> Uniforms<'a> {
    fn new(g: &'a mut dyn Generator) -> Self {
        Uniforms {
            g,
            buf: vec![0.0; crate::generator::BATCH],
            pos: crate::generator::BATCH,
            ended: false,
        }
    }

    #[inline]
    fn next(&mut self) -> f64 {
        if self.pos == self.buf.len() {
            let got = self.g.fill_uniforms(&mut self.buf);
            if got < self.buf.len() {
                self.ended = true;
                self.buf[got..].fill(0.5);
            }
            self.pos = 0;
        }
        let u = self.buf[self.pos];
        self.pos += 1;
        u
    }
}

type V3 = [f64; 3];

#[inline]
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Local direction `l` (z along `n`) to world coordinates; `n` is a unit vector. Frame of
/// Duff et al., "Building an orthonormal basis, revisited" (JCGT 2017).
#[inline]
fn to_world(n: V3, l: V3) -> V3 {
    let s = 1f64.copysign(n[2]);
    let a = -1.0 / (s + n[2]);
    let b = n[0] * n[1] * a;
    let t = [1.0 + s * n[0] * n[0] * a, s * b, -s * n[0]];
    let bt = [b, s + n[1] * n[1] * a, -n[1]];
    [
        l[0] * t[0] + l[1] * bt[0] + l[2] * n[0],
        l[0] * t[1] + l[1] * bt[1] + l[2] * n[1],
        l[0] * t[2] + l[1] * bt[2] + l[2] * n[2],
    ]
}

/// The first hit on the unit sphere of the ray from interior point `o` along unit `d`.
#[inline]
fn hit_from_inside(o: V3, d: V3) -> V3 {
    let b = dot(o, d);
    let c = dot(o, o) - 1.0;
    let t = -b + (b * b - c).sqrt();
    unit([o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]])
}

#[inline]
fn unit(v: V3) -> V3 {
    let r = dot(v, v).sqrt();
    [v[0] / r, v[1] / r, v[2] / r]
}

/// The interior point the furnace camera looks from, and its (fixed) view direction.
const FURNACE_EYE: V3 = [0.3, -0.2, 0.1];
const FURNACE_VIEW: V3 = [0.0, 0.0, 1.0];

/// One furnace path; returns its radiance estimate.
#[inline]
fn furnace_path(u: &mut Uniforms, s: &dyn Sampler, roulette: bool) -> f64 {
    let mut x = hit_from_inside(FURNACE_EYE, FURNACE_VIEW);
    let mut beta = 1.0;
    let mut total = FURNACE_EMISSION;
    let f = FURNACE_ALBEDO / PI;
    let limit = if roulette { RR_CAP } else { FURNACE_DEPTH };
    for _ in 0..limit {
        let l = s.sample(&[u.next(), u.next()]);
        let pdf = s.pdf(&l);
        if pdf <= 0.0 || l[2] <= 0.0 {
            break;
        }
        beta *= f * l[2] / pdf;
        if roulette {
            let q = FURNACE_ALBEDO;
            if u.next() >= q {
                break;
            }
            beta /= q;
        }
        let n = [-x[0], -x[1], -x[2]];
        let w = to_world(n, l);
        // From x on the unit sphere along w (pointing inwards) the next hit is at t = −2 x·w.
        let t = -2.0 * dot(x, w);
        x = unit([x[0] + t * w[0], x[1] + t * w[1], x[2] + t * w[2]]);
        total += beta * FURNACE_EMISSION;
    }
    total
}

#[inline]
fn sky_path(u: &mut Uniforms, s: &dyn Sampler) -> f64 {
    let l = s.sample(&[u.next(), u.next()]);
    let pdf = s.pdf(&l);
    if pdf <= 0.0 || l[2] <= 0.0 {
        return 0.0;
    }
    let sky = 1.0 + l[2];
    SKY_ALBEDO / PI * sky * l[2] / pdf
}

#[inline]
fn trap_path(u: &mut Uniforms) -> f64 {
    let (u1, u2, u3) = (u.next(), u.next(), u.next());
    // Exact in f64 for uniforms on a 2^-53 grid or coarser (|9u1 − 6u2 + u3| < 16).
    let t = 9.0 * u1 - 6.0 * u2 + u3;
    let frac = t - t.floor();
    2.0 * u1 * (1.0 + (2.0 * PI * frac).cos())
}

/// The mean of `n` paths of `scene` under `strategy`, drawing uniforms from `g`.
///
/// Errors: `n` = 0, a strategy that does not apply to the scene, or a finite stream that ran
/// out of words.
pub fn estimate(
    scene: Estimator,
    strategy: Strategy,
    g: &mut dyn Generator,
    n: u64,
) -> Result<f64> {
    if n == 0 {
        return Err(Error::invalid(
            "bench: samples",
            "must be at least 1, got 0",
        ));
    }
    if !scene.strategies().contains(&strategy) {
        return Err(Error::invalid(
            format!("bench: strategy `{}`", strategy.name()),
            format!(
                "does not apply to scene `{}` (it takes: {})",
                scene.name(),
                scene
                    .strategies()
                    .iter()
                    .map(|s| s.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    let name = g.name();
    let sampler = strategy.sampler()?;
    let mut u = Uniforms::new(g);
    let mut sum = 0.0;
    match (scene, sampler) {
        (Estimator::Furnace, Some(s)) => {
            let rr = strategy.roulette();
            for _ in 0..n {
                sum += furnace_path(&mut u, s.as_ref(), rr);
            }
        }
        (Estimator::Sky, Some(s)) => {
            for _ in 0..n {
                sum += sky_path(&mut u, s.as_ref());
            }
        }
        _ => {
            for _ in 0..n {
                sum += trap_path(&mut u);
            }
        }
    }
    if u.ended {
        return Err(Error::stream(
            name,
            format!("ended before {n} paths were traced; give a longer stream or fewer samples"),
        ));
    }
    Ok(sum / n as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_orthonormal_and_maps_z_to_n() {
        for n in [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], unit([0.3, -0.4, 0.2])] {
            let z = to_world(n, [0.0, 0.0, 1.0]);
            let x = to_world(n, [1.0, 0.0, 0.0]);
            let y = to_world(n, [0.0, 1.0, 0.0]);
            for (a, b) in [(z, n)] {
                for i in 0..3 {
                    assert!((a[i] - b[i]).abs() < 1e-15);
                }
            }
            assert!(dot(x, y).abs() < 1e-15 && dot(x, z).abs() < 1e-15);
            assert!((dot(x, x) - 1.0).abs() < 1e-15 && (dot(y, y) - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn exact_values() {
        // Closed forms of the module docs.
        assert_eq!(
            Estimator::Furnace.exact(Strategy::Cosine),
            2.0 * (1.0 - 1.0 / 512.0)
        );
        assert_eq!(Estimator::Furnace.exact(Strategy::CosineRr), 2.0);
        assert!((Estimator::Sky.exact(Strategy::Cosine) - 1.25).abs() < 1e-15);
    }
}
