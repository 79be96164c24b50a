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
//! hemisphere that claims the cosine pdf). [`WarpTest`](crate::warp_test::WarpTest) runs both checks on a user's own warp
//! from `cargo test`; [`file`](mod@file) reads samples written by another program.

pub mod bsdf;
pub mod chi2;
pub mod controls;
pub mod core;
pub mod domain;
pub mod expr;
pub mod file;
pub mod ks;
pub mod pit;
pub mod plots;
pub mod registry;
pub mod run;
pub mod samples;
pub mod store;
pub mod table;
pub mod trig;
pub mod warps;
pub mod weight;

pub use self::core::{Kind, MarginalInfo, Sampler};
pub use domain::{
    Domain, MANIFOLD_TOLERANCE, Point, SUPPORT_TOLERANCE, azimuth_fraction, azimuth_fractions,
};
pub use pit::PitGenerator;
pub use registry::{SAMPLERS, SamplerInfo, SamplerSpec, build, list_text};
pub use run::{SamplerOptions, SamplerRun, run_sampler};
