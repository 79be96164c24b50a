//! Scenes: check only what a path-tracing scene needs.
//!
//! A scene profile (TOML) says how the renderer draws: resolution, samples per pixel, bounces,
//! Russian roulette, how many random numbers the camera and each bounce take, which samplers
//! its materials use, the generator and how streams are laid out. [`Plan::from_scene`] turns
//! that into the numbers that decide adequacy — draws per frame n, dimensions per path d, the
//! period the √period rule asks for (period ≥ n²), the dimensions (and stride) of the lattice
//! the renderer actually sees — and into the checks worth running, each skipped check listed
//! with its reason. `rngharness plan --scene …` prints it; `run --scene …` runs exactly it.
//!
//! ```toml
//! name = "fullhd-64spp"
//! resolution = [1920, 1080]
//! samples_per_pixel = 64
//! max_bounces = 8
//! russian_roulette = { enabled = true, start_depth = 3 }
//! dims_camera = 6          # default 6: pbrt-v4's camera sample (film 2, lens 2, time, filter)
//! dims_per_bounce = 7      # default 7: pbrt-v4 draws 6–7 per bounce (light choice 1, light
//!                          # position 2, BSDF lobe 1, direction 2, Russian roulette 1)
//! samplers = ["cosine-hemisphere", "ggx:alpha=0.2"]
//! generator = "minstd"
//! streams = "global"       # "global", "per-pixel", or { stride = L }
//! ```
//!
//! The chapter counts 2 numbers per bounce (one direction); real renderers draw more
//! (ERRATA.md item 3), so the count is a field with pbrt-v4's as the default.

use crate::check::api::{CheckInfo, SceneRole, SkipReason};
use crate::check::{self, Check, CheckParams};
use crate::spec::GeneratorSpec;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Default numbers drawn by the camera per path (pbrt-v4: film 2, lens 2, time 1, filter 1).
pub const DEFAULT_DIMS_CAMERA: u64 = 6;
/// Default numbers drawn per bounce (pbrt-v4: light choice, light position ×2, lobe, direction
/// ×2, Russian roulette).
pub const DEFAULT_DIMS_PER_BOUNCE: u64 = 7;

/// Russian roulette settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RussianRoulette {
    /// Whether paths are terminated at random.
    pub enabled: bool,
    /// The first bounce at which roulette may end a path.
    #[serde(default)]
    pub start_depth: u64,
}

/// How random numbers are assigned to pixels and dimensions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum Streams {
    /// `"global"` (one sequence for the whole frame) or `"per-pixel"` (a stream per pixel,
    /// for an LCG all on one cycle).
    Named(String),
    /// `{ stride = L }`: dimension j of a path takes every L-th output (the lattice of a^L).
    Stride {
        /// The stride.
        stride: u64,
    },
}

/// A scene profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Its name.
    pub name: String,
    /// What it is.
    #[serde(default)]
    pub description: String,
    /// Width and height in pixels.
    pub resolution: [u64; 2],
    /// Samples per pixel.
    pub samples_per_pixel: u64,
    /// The most bounces a path makes.
    pub max_bounces: u64,
    /// Russian roulette.
    #[serde(default = "no_roulette")]
    pub russian_roulette: RussianRoulette,
    /// Random numbers the camera draws per path.
    #[serde(default = "default_dims_camera")]
    pub dims_camera: u64,
    /// Random numbers each bounce draws.
    #[serde(default = "default_dims_per_bounce")]
    pub dims_per_bounce: u64,
    /// The samplers the materials use (names as in `rngharness list`).
    #[serde(default)]
    pub samplers: Vec<String>,
    /// The generator spec.
    pub generator: String,
    /// Stream layout.
    #[serde(default = "global_streams")]
    pub streams: Streams,
}

fn no_roulette() -> RussianRoulette {
    RussianRoulette {
        enabled: false,
        start_depth: 0,
    }
}
fn default_dims_camera() -> u64 {
    DEFAULT_DIMS_CAMERA
}
fn default_dims_per_bounce() -> u64 {
    DEFAULT_DIMS_PER_BOUNCE
}
fn global_streams() -> Streams {
    Streams::Named("global".into())
}

/// The built-in scenes: (name, TOML).
pub const BUILT_IN: &[(&str, &str)] = &[
    (
        "fullhd-64spp",
        include_str!("profiles/scenes/fullhd-64spp.toml"),
    ),
    (
        "deep-bounces",
        include_str!("profiles/scenes/deep-bounces.toml"),
    ),
    ("tiny", include_str!("profiles/scenes/tiny.toml")),
    (
        "per-pixel-minstd",
        include_str!("profiles/scenes/per-pixel-minstd.toml"),
    ),
    (
        "hash-pcg3d",
        include_str!("profiles/scenes/hash-pcg3d.toml"),
    ),
];

/// The 1-based line of `key = …` in `text`, for error messages.
fn line_of(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let t = l.trim_start();
            t.starts_with(key) && t[key.len()..].trim_start().starts_with('=')
        })
        .map(|i| i + 1)
}

impl Scene {
    /// Parse and validate; `origin` names the source in errors (which also give the line).
    pub fn parse(text: &str, origin: &str) -> Result<Self> {
        let s: Scene =
            toml::from_str(text).map_err(|e| Error::invalid(origin.to_string(), e.to_string()))?;
        let bad = |key: &str, problem: String| {
            let at = line_of(text, key)
                .map(|l| format!(", line {l}"))
                .unwrap_or_default();
            Error::invalid(format!("{origin}: `{key}`{at}"), problem)
        };
        if s.resolution[0] == 0 || s.resolution[1] == 0 {
            return Err(bad(
                "resolution",
                format!("must be positive, got {:?}", s.resolution),
            ));
        }
        if s.samples_per_pixel == 0 {
            return Err(bad("samples_per_pixel", "must be at least 1, got 0".into()));
        }
        if s.dims_camera + s.dims_per_bounce == 0 {
            return Err(bad(
                "dims_per_bounce",
                "a path must draw at least one number".into(),
            ));
        }
        if let Streams::Named(n) = &s.streams
            && n != "global"
            && n != "per-pixel"
        {
            return Err(bad(
                "streams",
                format!("must be \"global\", \"per-pixel\" or {{ stride = L }}, got \"{n}\""),
            ));
        }
        if let Streams::Stride { stride: 0 } = s.streams {
            return Err(bad("streams", "stride must be at least 1".into()));
        }
        GeneratorSpec::parse(&s.generator).map_err(|e| bad("generator", e.to_string()))?;
        for name in &s.samplers {
            crate::sampler::build(name).map_err(|e| bad("samplers", e.to_string()))?;
        }
        Ok(s)
    }

    /// A built-in scene by name, or a scene file by path.
    pub fn load(name_or_path: &str) -> Result<Self> {
        if let Some((n, text)) = BUILT_IN.iter().find(|(n, _)| *n == name_or_path) {
            return Scene::parse(text, &format!("built-in scene `{n}`"));
        }
        let path = std::path::Path::new(name_or_path);
        if !path.exists() && !name_or_path.contains('/') && !name_or_path.ends_with(".toml") {
            return Err(Error::unknown(
                "scene profile",
                name_or_path,
                BUILT_IN.iter().map(|(n, _)| *n),
            ));
        }
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::io(format!("scene file `{}`", path.display()), e))?;
        Scene::parse(&text, &format!("scene file `{}`", path.display()))
    }
}

/// A requirement of the scene on the generator, judged from what is known without sampling.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Requirement {
    /// What is required.
    pub name: String,
    /// Whether it holds (`None`: decided by a check at run time).
    pub holds: Option<bool>,
    /// The numbers behind it.
    pub detail: String,
}

/// A planned check, as `id:key=value,…`.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct PlannedCheck {
    /// The check spec.
    pub check: String,
    /// Why the scene needs it.
    pub why: String,
}

/// A check left out, with the reason.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SkippedCheck {
    /// The check id (or id and sampler).
    pub check: String,
    /// Why it is not needed.
    pub reason: String,
}

/// What a scene needs checked.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Plan {
    /// The scene.
    pub scene: Scene,
    /// Paths per frame (pixels × samples per pixel).
    pub paths: u128,
    /// Random numbers per path at most (camera + bounces × per bounce).
    pub dims_per_path: u64,
    /// Random numbers per frame at most (Russian roulette draws fewer).
    pub draws: u128,
    /// log2 of the period the √period rule asks for: period ≥ draws².
    pub required_period_log2: f64,
    /// log2 of the generator's period (exact for an LCG from the default seed).
    pub period_log2: Option<f64>,
    /// The lattice dimensions checked (2..=this), if the generator is an LCG.
    pub lattice_dims: Option<usize>,
    /// The stride of the lattice the renderer sees.
    pub stride: u64,
    /// Requirements and whether they hold.
    pub requirements: Vec<Requirement>,
    /// The checks to run.
    pub checks: Vec<PlannedCheck>,
    /// The checks left out, each with its reason.
    pub skipped: Vec<SkippedCheck>,
}

impl Plan {
    /// Plan the checks for `scene`.
    pub fn from_scene(scene: &Scene) -> Result<Self> {
        let spec = GeneratorSpec::parse(&scene.generator)?;
        let [w, h] = scene.resolution;
        let paths = w as u128 * h as u128 * scene.samples_per_pixel as u128;
        let d = scene.dims_camera + scene.max_bounces * scene.dims_per_bounce;
        let draws = paths * d as u128;
        let required_log2 = 2.0 * (draws as f64).log2();
        let stride = match scene.streams {
            Streams::Stride { stride } => stride,
            _ => 1,
        };
        let mut requirements = Vec::new();
        let mut checks = Vec::new();
        let mut skipped = Vec::new();
        // Period.
        let period_log2 = match spec.lcg_params() {
            Some(p) => {
                let seed = p.reduce_seed(crate::profile::DEFAULT_SEED);
                let t = crate::theory::analyze_lcg(p.m, p.a as u128, p.c as u128, seed as u128)?;
                Some((t.orbit.period as f64).log2())
            }
            None => spec.documented_period().map(|d| d.log2),
        };
        match period_log2 {
            Some(pl) => requirements.push(Requirement {
                name: "period ≥ draws² (use at most √period numbers)".into(),
                holds: Some(pl >= required_log2),
                detail: format!(
                    "the frame draws n = {draws} ≈ 2^{:.1} numbers ({paths} paths × {d}); \
                     the rule needs a period of 2^{required_log2:.1}, {} has 2^{pl:.1}",
                    (draws as f64).log2(),
                    spec.canonical()
                ),
            }),
            None => requirements.push(Requirement {
                name: "period ≥ draws²".into(),
                holds: None,
                detail: "the generator's period is not known: the cycle check searches for one"
                    .into(),
            }),
        }
        checks.push(PlannedCheck {
            check: format!("period:samples={}", draws.min(u64::MAX as u128)),
            why: "the frame's draws against the exact period".into(),
        });
        // Equidistribution of MT.
        let equi = spec.built_in().and_then(|b| b.generator().equidistribution);
        if let Some(k) = equi {
            requirements.push(Requirement {
                name: format!("dimensions per path ≤ {k} (equidistribution)"),
                holds: Some(d <= k),
                detail: format!(
                    "a path draws d = {d} numbers ({} camera + {} bounces × {}); {} is \
                     {k}-dimensionally equidistributed{}",
                    scene.dims_camera,
                    scene.max_bounces,
                    scene.dims_per_bounce,
                    spec.canonical(),
                    if d > k {
                        ": the scene's paths are beyond it"
                    } else {
                        ""
                    }
                ),
            });
        }
        // Lattice.
        let lattice_dims = spec.lcg_params().map(|_| (d as usize).clamp(2, 24));
        match lattice_dims {
            Some(t) => {
                checks.push(PlannedCheck {
                    check: format!("lattice:dims={t},stride={stride}"),
                    why: format!(
                        "a path uses {d} successive numbers{}: the lattice of those tuples",
                        if stride > 1 {
                            format!(" {stride} apart")
                        } else {
                            String::new()
                        }
                    ),
                });
                requirements.push(Requirement {
                    name: format!("lattice figures of merit μ_t ≥ 0.1 for t = 2..{t}"),
                    holds: None,
                    detail: if d > 24 {
                        format!(
                            "checked by the spectral test up to t = 24 of the path's {d} dimensions"
                        )
                    } else {
                        "checked by the spectral test at run time".into()
                    },
                });
            }
            None => skipped.push(SkippedCheck {
                check: "lattice".into(),
                reason: "the generator has no LCG structure".into(),
            }),
        }
        // Statistical checks every path relies on, sized to what the frame draws (a test far
        // beyond the scene's own sample size answers a question the scene does not ask) and
        // capped so the plan runs in seconds.
        let log2 = |x: u128| 127 - x.max(1).leading_zeros();
        let pts = (draws / 2).clamp(1 << 10, 1 << 21) as u64;
        // Birthday spacings with λ = n³/(4k) ≈ 2: k ≈ n³/8 cells in 2-D.
        let bs = ((3 * log2(pts as u128) - 3).div_ceil(2)).min(30);
        if pts >= 1 << 20 {
            checks.push(PlannedCheck {
                check: format!("birthday-spacings:n={pts},d=2^{bs},t=2"),
                why: "pairs of successive numbers (every bounce's direction) on a lattice".into(),
            });
        } else {
            skipped.push(SkippedCheck {
                check: "birthday-spacings".into(),
                reason: format!(
                    "the frame draws only {draws} numbers: birthday spacings needs ~n³ cells, a \
                     resolution of 2^-{bs} per coordinate, far finer than the scene's {pts} \
                     points resolve (collisions at the scene's own density are planned instead)"
                ),
            });
        }
        // Collisions at load 1/256: k = 256·n cells, about n/512 collisions expected.
        let cpts = pts.min(1 << 20);
        let cs = ((log2(cpts as u128) + 8).div_ceil(2)).min(16);
        checks.push(PlannedCheck {
            check: format!("collision:n={cpts},d=2^{cs},t=2"),
            why: "pairs of successive numbers crowding cells".into(),
        });
        checks.push(PlannedCheck {
            check: format!("ks-uniform:n={}", draws.clamp(1 << 10, 1 << 17)),
            why: "every sample is a uniform".into(),
        });
        let n = draws.clamp(1 << 15, 1 << 24) as u64;
        let t = d.clamp(2, 4);
        checks.push(PlannedCheck {
            check: format!("serial-overlapping:n={n},s=3,t={t}"),
            why: format!(
                "dependence between the {t} successive numbers of a path's first dimensions"
            ),
        });
        // Streams side by side: a hash raster, a family, or a built-in seeded per pixel.
        let pixels = w as u128 * h as u128;
        match (&spec, &scene.streams) {
            (GeneratorSpec::Hash { layout, .. }, _) => match layout {
                crate::generator::hash::source::Layout::Raster { frames, .. } => {
                    let tiles = frames.unwrap_or(1).min(64);
                    checks.push(PlannedCheck {
                        check: format!("interstream:tiles={tiles}"),
                        why: format!(
                            "neighbouring pixels of the hash's raster, {tiles} frame(s): the \
                             scene's noise must not correlate"
                        ),
                    });
                }
                crate::generator::hash::source::Layout::Counter => skipped.push(SkippedCheck {
                    check: "interstream".into(),
                    reason: "the hash runs on a counter, not a raster: give it \
                             @raster=WxH for the neighbouring-pixel check"
                        .into(),
                }),
            },
            (GeneratorSpec::Family { .. }, _) => checks.push(PlannedCheck {
                check: "interstream".into(),
                why: "the family's neighbouring streams at equal positions".into(),
            }),
            (GeneratorSpec::BuiltIn(_), Streams::Named(n)) if n == "per-pixel" => {
                let streams = pixels.min(1 << 16) as u64;
                let depth = (d as u128 * scene.samples_per_pixel as u128)
                    .min(crate::generator::family::MAX_TILE as u128 / streams as u128)
                    .clamp(1, 64) as u64;
                checks.push(PlannedCheck {
                    check: format!("interstream:streams={streams},depth={depth}"),
                    why: format!(
                        "pixel k seeded with k + 1: the first {depth} numbers of {streams} \
                         neighbouring pixels"
                    ),
                });
            }
            _ => skipped.push(SkippedCheck {
                check: "interstream".into(),
                reason: "one stream for the frame: no streams side by side (per-pixel seeding \
                         or a hash raster plans it)"
                    .into(),
            }),
        }
        let catalog = check::catalog();
        let sampler_checks: Vec<&CheckInfo> = catalog
            .iter()
            .filter(|c| matches!(c.scene, SceneRole::PerSampler { .. }))
            .collect();
        let per_sampler = (paths * scene.max_bounces.max(1) as u128).clamp(1 << 12, 1 << 19);
        for name in &scene.samplers {
            for c in &sampler_checks {
                checks.push(PlannedCheck {
                    check: format!(
                        "{}:sampler={},n={per_sampler}",
                        c.id,
                        name.replace(',', ";")
                    ),
                    why: format!("the scene's materials sample `{name}`"),
                });
            }
        }
        // Every check the planner neither planned nor skipped above, as its registry row says:
        // the checks never planned for a scene by rank, then the per-sampler checks once for
        // each sampler the scene does not use.
        let accounted = |id: &str| {
            checks.iter().any(|c| c.check.split(':').next() == Some(id))
                || skipped.iter().any(|c| c.check == id)
        };
        let mut never = Vec::new();
        for c in &catalog {
            if let SceneRole::Skipped { rank, reason } = c.scene
                && !accounted(c.id)
            {
                never.push((rank, reason, c.id));
            }
        }
        never.sort_by_key(|&(rank, _, _)| rank);
        for (_, reason, id) in never {
            let reason = match reason {
                SkipReason::Always(text) => text,
                SkipReason::ByPeriod {
                    lcg,
                    documented,
                    unknown,
                } => match (period_log2, spec.lcg_params()) {
                    (_, Some(_)) => lcg,
                    (Some(_), None) => documented,
                    (None, None) => unknown,
                },
            };
            skipped.push(SkippedCheck {
                check: id.into(),
                reason: reason.into(),
            });
        }
        // Per-sampler checks skipped together when they share a reason (in catalog order).
        let mut groups: Vec<(&str, Vec<&str>)> = Vec::new();
        for c in &sampler_checks {
            if let SceneRole::PerSampler { unused } = c.scene {
                match groups.iter_mut().find(|(r, _)| *r == unused) {
                    Some((_, ids)) => ids.push(c.id),
                    None => groups.push((unused, vec![c.id])),
                }
            }
        }
        for info in crate::sampler::SAMPLERS {
            if !scene
                .samplers
                .iter()
                .any(|s| s.split(':').next() == Some(info.name))
            {
                for (reason, ids) in &groups {
                    skipped.push(SkippedCheck {
                        check: format!("{} for {}", ids.join(", "), info.name),
                        reason: (*reason).into(),
                    });
                }
            }
        }
        Ok(Plan {
            scene: scene.clone(),
            paths,
            dims_per_path: d,
            draws,
            required_period_log2: required_log2,
            period_log2,
            lattice_dims,
            stride,
            requirements,
            checks,
            skipped,
        })
    }

    /// Whether every requirement known before running holds.
    pub fn adequate(&self) -> bool {
        self.requirements.iter().all(|r| r.holds != Some(false))
    }

    /// Build the planned checks.
    pub fn build_checks(&self) -> Result<Vec<Box<dyn Check>>> {
        self.checks
            .iter()
            .map(|c| {
                let (id, params) = CheckParams::parse(&c.check)?;
                check::build(&id, &params)
            })
            .collect()
    }

    /// The plan for humans.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let sc = &self.scene;
        let _ = writeln!(s, "scene `{}`: {}", sc.name, sc.description);
        let _ = writeln!(
            s,
            "  {}×{} pixels × {} spp = {} paths; {} bounces, {} + {}×{} = {} numbers per path{}",
            sc.resolution[0],
            sc.resolution[1],
            sc.samples_per_pixel,
            self.paths,
            sc.max_bounces,
            sc.dims_camera,
            sc.max_bounces,
            sc.dims_per_bounce,
            self.dims_per_path,
            if sc.russian_roulette.enabled {
                format!(
                    " (at most: Russian roulette from depth {})",
                    sc.russian_roulette.start_depth
                )
            } else {
                String::new()
            }
        );
        let _ = writeln!(
            s,
            "  draws per frame n = {} ≈ 2^{:.1}; required period ≥ n² = 2^{:.1}; generator {}",
            self.draws,
            (self.draws as f64).log2(),
            self.required_period_log2,
            sc.generator
        );
        let _ = writeln!(s, "requirements:");
        for r in &self.requirements {
            let mark = match r.holds {
                Some(true) => "ok  ",
                Some(false) => "FAIL",
                None => "run ",
            };
            let _ = writeln!(s, "  [{mark}] {}: {}", r.name, r.detail);
        }
        let _ = writeln!(s, "checks to run:");
        for c in &self.checks {
            let _ = writeln!(s, "  {:<52} {}", c.check, c.why);
        }
        let _ = writeln!(s, "skipped:");
        for c in &self.skipped {
            let _ = writeln!(s, "  {:<52} {}", c.check, c.reason);
        }
        let _ = writeln!(
            s,
            "verdict: {}",
            if self.adequate() {
                "adequate so far (the planned checks decide the rest)"
            } else {
                "NOT adequate for this scene"
            }
        );
        s
    }
}
