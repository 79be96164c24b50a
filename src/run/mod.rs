//! Carrying out a run: [`RunPlan`] (what will run, validated), [`Session`] (running it) and
//! [`policy`] (how outcomes become verdicts and the exit status).
//!
//! ```
//! use rngharness::profile::Profile;
//! use rngharness::run::{Overrides, Quiet, RunPlan, Session};
//!
//! let overrides = Overrides {
//!     specs: vec!["randu".into()],
//!     checks: vec!["lattice:dims=3".into()],
//!     ..Overrides::default()
//! };
//! let plan = RunPlan::from_profile(Profile::built_in("smoke")?, &overrides)?;
//! let report = Session::open(&plan)?.run(&Quiet)?;
//! assert_eq!(report.summary.exit_code, 1); // RANDU's triples lie on 15 planes
//! # Ok::<(), rngharness::Error>(())
//! ```

pub mod checkpoint;
pub mod merge;
pub mod observer;
pub mod plan;
pub mod policy;
pub mod progressive;
pub mod session;

pub use observer::{Quiet, RunObserver};
pub use plan::{Expect, FamilyWise, Gate, Overrides, PlannedSource, RunPlan};
pub use session::Session;
