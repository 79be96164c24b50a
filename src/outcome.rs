//! Low-level outcome types, used by checks, warps and reports alike.

pub use crate::check::{Outcome, Statistic, Verdict};
