//! Checks: one test each. [`Check::run`] returns an [`Outcome`]; a statistical failure is an
//! outcome with [`Verdict::Fail`], never an `Err` — `Err` means the check could not run.
//!
//! Layout: the interface every check implements is in [`api`], the list of all checks in
//! [`registry`] (built from each check module's `CATALOG`), running a list of them in
//! [`battery`]; the check modules depend on [`api`] and on each other's helpers only, never on
//! the registry. Streams and seeds: see [`crate::generator::draw`] — every check of a seedable
//! generator gets a fresh generator seeded from (run seed, check id), and a finite stream is
//! read in plan order, a check that finds too few words left saying so
//! ([`Verdict::NotRun`]), never passing.

pub mod api;
pub mod autocorrelation;
pub mod battery;
pub mod birthday64;
pub mod birthday64_stream;
pub mod bits;
pub mod chi_square;
pub mod classic;
pub mod close_pairs;
pub mod collision;
pub mod cycle;
pub mod dft;
pub mod fpf;
pub mod gap16;
pub mod hwd;
pub mod interstream;
pub mod ks;
pub mod lattice;
pub mod linear;
pub mod params;
pub mod period;
pub mod random_walk;
pub mod registry;
pub mod runs;
pub mod sampler;
pub mod second_level;
pub mod serial;
pub mod stream;
pub mod streamed;
pub mod sum_collector;
pub mod viewed;
pub mod weight_distribution;

pub use api::{
    Build, Check, CheckInfo, CheckInput, Counted, NoProgress, Progress, SceneRole, SkipReason,
    Split, boxed,
};
pub use battery::{Battery, BatteryOptions};
pub use params::CheckParams;
pub use registry::{build, catalog, info};
