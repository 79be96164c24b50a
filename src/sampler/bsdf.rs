//! BSDF-style adapters of the microfacet distribution: a sampler that returns a direction
//! *and* a weight, as a renderer's `BSDF::sample` does, so that both the law of the
//! directions and the weights ([`super::weight`]) are tested.
//!
//! [`GgxReflection`]: the GGX (Trowbridge–Reitz) microfacet reflection BRDF with Smith's
//! separable shadowing and no Fresnel term (F = 1), for the outgoing direction ωo = +z
//! (normal incidence):
//!
//! * a microfacet normal m is drawn with pdf D(m)·cos θ_m (the [`Ggx`] warp), and the
//!   incoming direction is the reflection ωi = 2(ωo·m)m − ωo;
//! * its pdf is D(m)·cos θ_m/(4|ωo·m|) = D(m)/4 (solid angle, on the whole sphere: m in the
//!   upper hemisphere reaches every ωi once). With c² = cos²θ_m = (1 + z)/2 for z = cos θ_i,
//!   D = α²/(π(α²c² + 1 − c²)²), a rational function of z: the chart quadrature integrates
//!   it to 1e-12;
//! * f(ωi) = D(h)·G1(ωi)·G1(ωo)/(4 cos θ_o cos θ_i) for cos θ_i > 0 (h the normalized
//!   half vector, G1(v) = 2/(1 + √(1 + α² tan²θ_v))), 0 below the horizon; so the weight
//!   f·cos θ_i/pdf is G1(ωi)·G1(ωo)·(ωo·m)/(cos θ_o cos θ_m) = G1(ωi);
//! * marginals: z = cos θ_i with F(z) = α²(1 + z)/(α²(1 + z) + 1 − z) (from
//!   P(tan²θ_m ≤ s) = s/(α² + s) with s = (1 − z)/(1 + z)), and φ/2π (φ_i = φ_m).
//!
//! Normal incidence only: at an oblique ωo the reflected pdf has an integrable singularity
//! at ωi = −ωo (|ωo·m| → 0 there) that the chart quadrature cannot integrate to the 1e-10 the
//! normalization rule asks for.
//!
//! The control (`control-ggx-reflection-microfacet-pdf`) samples the same directions but
//! divides by the pdf of the microfacet normal, D(m)·cos θ_m, instead of the direction's —
//! the forgotten reflection Jacobian 1/(4|ωo·m|), a classic bug: its weights are
//! G1(ωi)/(4 cos θ_m), off by the factor 1/(4 cos θ_m) ∈ [¼, ∞), while its directions pass
//! every distribution test.

use super::core::{Kind, MarginalInfo, Sampler};
use super::domain::{Domain, Point, azimuth_fraction};
use super::warps::Ggx;
use crate::Result;
use std::f64::consts::PI;

/// The GGX reflection BRDF at normal incidence as a BSDF-style sampler; see the
/// [module docs](self).
#[derive(Debug, Clone, Copy)]
pub struct GgxReflection {
    alpha: f64,
    normals: Ggx,
    microfacet_pdf_bug: bool,
}

impl GgxReflection {
    /// Roughness α (in [`super::warps::GGX_ALPHA_RANGE`]).
    pub fn new(alpha: f64) -> Result<Self> {
        Ok(GgxReflection {
            alpha,
            normals: Ggx::new(alpha)?,
            microfacet_pdf_bug: false,
        })
    }

    /// The control: the same directions, weights divided by the microfacet normal's pdf.
    pub fn microfacet_pdf_bug(alpha: f64) -> Result<Self> {
        Ok(GgxReflection {
            microfacet_pdf_bug: true,
            ..Self::new(alpha)?
        })
    }

    /// Smith's G1 for direction `v` (0 at or below the horizon).
    fn g1(&self, v: &Point) -> f64 {
        let z = v[2];
        if z <= 0.0 {
            return 0.0;
        }
        let tan2 = (v[0] * v[0] + v[1] * v[1]) / (z * z);
        2.0 / (1.0 + (1.0 + self.alpha * self.alpha * tan2).sqrt())
    }

    /// GGX's D(m) for a unit normal `m` in the upper hemisphere.
    fn d(&self, m: &Point) -> f64 {
        let a2 = self.alpha * self.alpha;
        let t = a2 * m[2] * m[2] + (m[0] * m[0] + m[1] * m[1]);
        a2 / (PI * t * t)
    }

    /// (1 − z)/2 for the unit vector `p`, from x² + y² near z = 1 (no cancellation).
    fn half_one_minus_z(p: &Point) -> f64 {
        let z = p[2].clamp(-1.0, 1.0);
        if z > 0.0 {
            0.5 * (p[0] * p[0] + p[1] * p[1]) / (1.0 + z)
        } else {
            0.5 * (1.0 - z)
        }
    }
}

/// ωo = +z.
const WO: Point = [0.0, 0.0, 1.0];

impl Sampler for GgxReflection {
    fn name(&self) -> String {
        if self.microfacet_pdf_bug {
            format!("control-ggx-reflection-microfacet-pdf:alpha={}", self.alpha)
        } else {
            format!("ggx-reflection:alpha={}", self.alpha)
        }
    }
    fn kind(&self) -> Kind {
        if self.microfacet_pdf_bug {
            Kind::Control
        } else {
            Kind::Warp
        }
    }
    fn domain(&self) -> Domain {
        Domain::sphere()
    }
    #[inline]
    fn sample(&self, u: &[f64]) -> Point {
        self.sample_weighted(u).0
    }
    fn weighted(&self) -> bool {
        true
    }
    #[inline]
    fn sample_weighted(&self, u: &[f64]) -> (Point, f64) {
        let m = self.normals.sample(u);
        let k = 2.0 * m[2];
        let wi = [k * m[0], k * m[1], (k * m[2] - 1.0).clamp(-1.0, 1.0)];
        let w = if wi[2] <= 0.0 {
            0.0
        } else if self.microfacet_pdf_bug {
            // f·cos θ_i / (D(m) cos θ_m), f = D·G/(4 cos θ_o cos θ_i).
            self.g1(&wi) * self.g1(&WO) / (4.0 * WO[2] * m[2])
        } else {
            // f·cos θ_i / (D(m) cos θ_m/(4 ωo·m)).
            self.g1(&wi) * self.g1(&WO) * m[2] / (WO[2] * m[2])
        };
        (wi, w)
    }
    fn f_value(&self, p: &Point) -> Option<f64> {
        if p[2] <= 0.0 {
            return Some(0.0);
        }
        let h = [p[0] + WO[0], p[1] + WO[1], p[2] + WO[2]];
        let len = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        let h = [h[0] / len, h[1] / len, h[2] / len];
        Some(self.d(&h) * self.g1(p) * self.g1(&WO) / (4.0 * WO[2] * p[2]))
    }
    fn describe_f(&self) -> String {
        format!(
            "GGX reflection BRDF D·G1·G1/(4 cos θo cos θi), α = {}, ωo = +z",
            self.alpha
        )
    }
    fn pdf(&self, p: &Point) -> f64 {
        // c² = (1 + z)/2, 1 − c² = (1 − z)/2.
        let s2 = Self::half_one_minus_z(p);
        let c2 = 1.0 - s2;
        let a2 = self.alpha * self.alpha;
        let t = a2 * c2 + s2;
        a2 / (4.0 * PI * t * t)
    }
    fn marginals(&self) -> Vec<MarginalInfo> {
        vec![
            MarginalInfo::new("z = cos θ_i", "F(z) = α²(1 + z)/(α²(1 + z) + 1 − z)"),
            MarginalInfo::new("φ", "F(φ) = φ/2π"),
        ]
    }
    #[inline]
    fn pit(&self, p: &Point, out: &mut [f64]) {
        let s2 = Self::half_one_minus_z(p);
        let a2c2 = self.alpha * self.alpha * (1.0 - s2);
        out[0] = (a2c2 / (a2c2 + s2)).clamp(0.0, 1.0);
        out[1] = azimuth_fraction(p);
    }
    fn pit_given_azimuth(&self, p: &Point, az: f64, out: &mut [f64]) {
        let s2 = Self::half_one_minus_z(p);
        let a2c2 = self.alpha * self.alpha * (1.0 - s2);
        out[0] = (a2c2 / (a2c2 + s2)).clamp(0.0, 1.0);
        out[1] = az;
    }
    fn marginal_quantile(&self, i: usize, q: f64) -> Option<f64> {
        let a2 = self.alpha * self.alpha;
        match i {
            0 => Some((q - a2 * (1.0 - q)) / (a2 * (1.0 - q) + q)),
            1 => Some(2.0 * PI * q),
            _ => None,
        }
    }
    fn inverse(&self, p: &Point) -> Option<Vec<f64>> {
        // u₁ = 1 − F(z) = (1 − c²)/(α²c² + 1 − c²), formed directly (no cancellation).
        let s2 = Self::half_one_minus_z(p);
        let a2c2 = self.alpha * self.alpha * (1.0 - s2);
        Some(vec![
            (s2 / (a2c2 + s2)).clamp(0.0, 1.0),
            azimuth_fraction(p),
        ])
    }
}
