//! rngharness: a statistical test harness for random number generators and for the Monte
//! Carlo samplers that path tracers draw with.
//!
//! The pipeline: a [`Generator`] (a built-in LCG, MT19937, a `rand_core` generator through
//! [`generator::adapt`], or a raw stream of words from a file, stdin or a command) feeds a
//! [`check::Battery`] of [`Check`]s chosen by a [`profile::Profile`]; each check returns an
//! [`Outcome`] with a [`Verdict`] and, where it has one, a [`PValue`] that keeps both tails
//! in log space; the outcomes become one [`Report`], whose serde form is the JSON schema,
//! written atomically beside a CSV table and an SVG of the p-values; the exit status gates CI.
//! Exact integer mathematics (periods, Carmichael λ, the spectral test) lives in [`theory`],
//! distributions in [`stats`], warps and their tests in [`sampler`].
//!
//! ```
//! use rngharness::check::{self, Battery, BatteryOptions, CheckParams};
//! use rngharness::Verdict;
//! use rngharness::{GeneratorSpec, generator::Seed};
//!
//! // RANDU's triples lie on 15 planes; birthday spacings see its lattice too.
//! let spec = GeneratorSpec::parse("randu")?;
//! let checks = ["lattice:dims=3", "birthday-spacings:n=2^18,d=2^30,t=2"]
//!     .iter()
//!     .map(|c| {
//!         let (id, params) = CheckParams::parse(c)?;
//!         check::build(&id, &params)
//!     })
//!     .collect::<rngharness::Result<Vec<_>>>()?;
//! let battery = Battery { checks };
//! let shared = spec.build(Seed::Exact(12345))?;
//! let report = battery.run(&spec, 12345, shared, &BatteryOptions::default(), |_| {})?;
//! assert!(report.checks.iter().all(|c| c.outcome.verdict == Verdict::Fail));
//! # Ok::<(), rngharness::Error>(())
//! ```

pub mod bench;
pub mod check;
pub mod cpu;
pub mod error;
pub mod generator;
pub mod lattice;
pub mod outcome;
pub mod profile;
pub mod report;
pub mod run;
pub mod sampler;
pub mod scene;
pub mod spec;
pub mod stats;
pub mod tally;
pub mod theory;
pub mod warp_test;

pub use check::Check;
pub use error::{Error, Result};
pub use generator::Generator;
pub use outcome::{Outcome, Verdict};
pub use report::Report;
pub use sampler::Sampler;
pub use spec::GeneratorSpec;
pub use stats::PValue;
