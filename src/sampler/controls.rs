//! Known-bad controls: warps whose samples do not follow the pdf they claim. The tests must
//! catch every one of them (`tests/samplers.rs`); a harness that passes a control is broken.
//!
//! | control | what is wrong | caught by |
//! | --- | --- | --- |
//! | `control-cosine-exp1.02` | samples cos^1.02 θ (z = u₁^(1/2.02)), claims cos θ/π | KS of cos θ: the claimed F(z) = z² at the true z is u^(2/2.02), so D = max (u − u^0.990) ≈ 0.01/e = 0.0037 and √n·D ≈ 3.7 at n = 10^6, 7.4 at 4·10^6 |
//! | `control-reused-u` | φ = 2πu₁ instead of 2πu₂ | the chi-square on (cos θ, φ): every point lies on one curve. Each marginal is exact, so the KS check cannot see it, by design |
//! | `control-uniform-as-cosine` | samples the uniform hemisphere, claims cos θ/π | both: F(z) = z² at uniform z gives D = ¼ |

use super::core::{Kind, MarginalInfo, Sampler};
use super::domain::{Domain, Point};
use super::warps::{Phong, claims_law, direction};

/// The Phong lobe cos^k θ claiming to be the cosine lobe (`control-cosine-exp1.02` for
/// k = 1.02).
pub fn cosine_exponent(k: f64) -> Phong {
    Phong::claiming_cosine(k)
}

/// The cosine warp with u₁ reused for the azimuth: θ = acos √(1 − u₁), φ = 2πu₁. Its
/// marginals are exactly the cosine lobe's; the pair is degenerate. Consumes two uniforms
/// (the second is drawn and ignored, as a buggy renderer would).
#[derive(Debug, Clone, Copy, Default)]
pub struct ReusedU;

impl Sampler for ReusedU {
    claims_law!(cosine);
    fn name(&self) -> String {
        "control-reused-u".into()
    }
    fn kind(&self) -> Kind {
        Kind::Control
    }
    #[inline]
    fn sample(&self, u: &[f64]) -> Point {
        direction((1.0 - u[0]).sqrt(), u[0].sqrt(), u[0])
    }
}

/// Uniform-hemisphere samples (z = u₁, φ = 2πu₂) claiming the cosine pdf and marginals.
#[derive(Debug, Clone, Copy, Default)]
pub struct UniformAsCosine;

impl Sampler for UniformAsCosine {
    claims_law!(cosine);
    fn name(&self) -> String {
        "control-uniform-as-cosine".into()
    }
    fn kind(&self) -> Kind {
        Kind::Control
    }
    #[inline]
    fn sample(&self, u: &[f64]) -> Point {
        let z = u[0];
        direction(z, ((1.0 - z) * (1.0 + z)).sqrt(), u[1])
    }
}
