//! The built-in samplers, one row each ([`SAMPLERS`]): name, kind, description, parameters
//! and constructor, and the spec grammar `name[:key=value,…]` that picks one. Adding a warp
//! is its implementation (in [`warps`](super::warps) or [`controls`]) and a
//! row here; listings, name suggestions and the parser read the rows.

use super::bsdf::GgxReflection;
use super::controls;
use super::core::{Kind, Sampler};
use super::domain::Point;
use super::warps::{
    ConcentricDisk, CosineHemisphere, Ggx, MalleyCosine, Phong, PolarDisk, SphericalCap,
    UniformHemisphere, UniformSphere, UniformTriangle,
};
use crate::{Error, Result};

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
    /// Its constructor: reads the spec's parameters, rejects any it does not take, and builds
    /// the warp.
    pub build: fn(&SamplerSpec) -> Result<Box<dyn Sampler>>,
}

/// Every built-in sampler, warps first, then controls.
pub const SAMPLERS: &[SamplerInfo] = &[
    SamplerInfo {
        name: "cosine-hemisphere",
        kind: Kind::Warp,
        description: "cosine-weighted hemisphere by the inverse transform: θ = acos √(1 − u₁), \
                      φ = 2πu₂; pdf cos θ/π (solid angle)",
        params: "",
        build: |s| s.plain(CosineHemisphere),
    },
    SamplerInfo {
        name: "cosine-hemisphere-malley",
        kind: Kind::Warp,
        description: "cosine-weighted hemisphere by Malley's method: concentric disk, lifted \
                      to z = √(1 − r²); pdf cos θ/π (solid angle)",
        params: "",
        build: |s| s.plain(MalleyCosine),
    },
    SamplerInfo {
        name: "uniform-hemisphere",
        kind: Kind::Warp,
        description: "uniform on the hemisphere: z = u₁, φ = 2πu₂; pdf 1/2π (solid angle)",
        params: "",
        build: |s| s.plain(UniformHemisphere),
    },
    SamplerInfo {
        name: "uniform-sphere",
        kind: Kind::Warp,
        description: "uniform on the sphere: z = 1 − 2u₁, φ = 2πu₂; pdf 1/4π (solid angle)",
        params: "",
        build: |s| s.plain(UniformSphere),
    },
    SamplerInfo {
        name: "concentric-disk",
        kind: Kind::Warp,
        description: "uniform on the unit disk by Shirley and Chiu's concentric map; pdf 1/π \
                      (area)",
        params: "",
        build: |s| s.plain(ConcentricDisk),
    },
    SamplerInfo {
        name: "polar-disk",
        kind: Kind::Warp,
        description: "uniform on the unit disk: r = √u₁, φ = 2πu₂; pdf 1/π (area)",
        params: "",
        build: |s| s.plain(PolarDisk),
    },
    SamplerInfo {
        name: "spherical-cap",
        kind: Kind::Warp,
        description: "uniform on the cap z ≥ cos_max: z = 1 − u₁(1 − cos_max), φ = 2πu₂; pdf \
                      1/(2π(1 − cos_max)) (solid angle)",
        params: "cos_max=0.5 (in (−1, 1))",
        build: |s| {
            let c = s.f64_or("cos_max", 0.5)?;
            s.finish(&["cos_max"])?;
            Ok(Box::new(SphericalCap::new(c)?))
        },
    },
    SamplerInfo {
        name: "phong",
        kind: Kind::Warp,
        description: "Phong lobe cos^k θ about +z: z = u₁^(1/(k+1)), φ = 2πu₂; pdf \
                      (k + 1) cos^k θ/2π (solid angle)",
        params: "exponent=20 (k ≥ 0)",
        build: |s| {
            let k = s.f64_or("exponent", 20.0)?;
            s.finish(&["exponent"])?;
            Ok(Box::new(Phong::new(k)?))
        },
    },
    SamplerInfo {
        name: "ggx",
        kind: Kind::Warp,
        description: "GGX / Trowbridge–Reitz normals with pdf D(m) cos θ_m: tan²θ_m = \
                      α²u₁/(1 − u₁), φ = 2πu₂ (solid angle)",
        params: "alpha=0.3 (α > 0)",
        build: |s| {
            let a = s.f64_or("alpha", 0.3)?;
            s.finish(&["alpha"])?;
            Ok(Box::new(Ggx::new(a)?))
        },
    },
    SamplerInfo {
        name: "ggx-reflection",
        kind: Kind::Warp,
        description: "BSDF-style: GGX reflection at normal incidence (ωo = +z), ωi = 2(ωo·m)m − \
                      ωo for m of the `ggx` warp, pdf D(m)/4 on the sphere, weight \
                      f·cos θ_i/pdf = G1(ωi) checked against the BRDF D·G1·G1/(4 cos θo cos θi)",
        params: "alpha=0.3 (α > 0)",
        build: |s| {
            let a = s.f64_or("alpha", 0.3)?;
            s.finish(&["alpha"])?;
            Ok(Box::new(GgxReflection::new(a)?))
        },
    },
    SamplerInfo {
        name: "uniform-triangle",
        kind: Kind::Warp,
        description: "uniform on a triangle ABC (default A = (0,0,0), B = (1,0,0), \
                      C = (0.2,0.9,0.4)): β = √u₁(1 − u₂), γ = √u₁·u₂; pdf 1/Area (area)",
        params: "a=x/y/z, b=x/y/z, c=x/y/z (vertices; not on one line)",
        build: |s| {
            let a = s.point_or("a", UniformTriangle::A)?;
            let b = s.point_or("b", UniformTriangle::B)?;
            let c = s.point_or("c", UniformTriangle::C)?;
            s.finish(&["a", "b", "c"])?;
            Ok(Box::new(UniformTriangle::new(a, b, c)?))
        },
    },
    SamplerInfo {
        name: "control-cosine-exp1.02",
        kind: Kind::Control,
        description: "CONTROL: samples the lobe cos^1.02 θ but claims the cosine pdf and \
                      marginals (KS: √n·D_n ≈ 0.0037·√n)",
        params: "",
        build: |s| s.plain(controls::cosine_exponent(1.02)),
    },
    SamplerInfo {
        name: "control-reused-u",
        kind: Kind::Control,
        description: "CONTROL: cosine warp that reuses u₁ for φ (θ = acos √(1 − u₁), \
                      φ = 2πu₁): exact marginals, wrong joint distribution",
        params: "",
        build: |s| s.plain(controls::ReusedU),
    },
    SamplerInfo {
        name: "control-uniform-as-cosine",
        kind: Kind::Control,
        description: "CONTROL: uniform hemisphere samples claiming the cosine pdf and marginals",
        params: "",
        build: |s| s.plain(controls::UniformAsCosine),
    },
    SamplerInfo {
        name: "control-ggx-reflection-microfacet-pdf",
        kind: Kind::Control,
        description: "CONTROL: `ggx-reflection`'s directions (their law is right), weights \
                      divided by the microfacet normal's pdf D(m) cos θ_m instead of the \
                      direction's (the forgotten Jacobian 1/(4 ωo·m)): the weight check fails",
        params: "alpha=0.3 (α > 0)",
        build: |s| {
            let a = s.f64_or("alpha", 0.3)?;
            s.finish(&["alpha"])?;
            Ok(Box::new(GgxReflection::microfacet_pdf_bug(a)?))
        },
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
        if find(name).is_none() {
            return Err(unknown(name));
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

    /// Reject any parameter not in `accepted` (the keys the constructor read).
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

    /// Build the sampler by its row's constructor.
    pub fn build(&self) -> Result<Box<dyn Sampler>> {
        match find(&self.name) {
            Some(info) => (info.build)(self),
            None => Err(unknown(&self.name)),
        }
    }

    /// A warp that takes no parameters, boxed once the spec is checked to give none.
    fn plain(&self, sampler: impl Sampler + 'static) -> Result<Box<dyn Sampler>> {
        self.finish(&[])?;
        Ok(Box::new(sampler))
    }
}

/// The row of the built-in named `name`.
pub fn find(name: &str) -> Option<&'static SamplerInfo> {
    SAMPLERS.iter().find(|s| s.name == name)
}

/// The error for a name no row has, with the closest name as a suggestion.
fn unknown(name: &str) -> Error {
    Error::unknown("sampler", name, SAMPLERS.iter().map(|s| s.name))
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
