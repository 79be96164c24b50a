//! [`RunObserver`]: what a run ([`super::Session`], a progressive run) tells its caller
//! while it goes on — progress, partial reports, checkpoints.

use crate::check::{NoProgress, Progress};
use crate::report::Report;

/// What a run tells its caller while it goes on. Every method has a silent default.
pub trait RunObserver: Sync {
    /// Progress of long single checks (Brent's walk, big ranks).
    fn checks(&self) -> &dyn Progress {
        &NoProgress
    }
    /// The run starts `total` checks (sources × checks).
    fn begin(&self, _total: u64) {}
    /// A source starts.
    fn source(&self, _spec: &str) {}
    /// `done` checks of the run have finished.
    fn finished(&self, _done: u64) {}
    /// The report so far (`partial: true`), after every finished check.
    fn partial(&self, _report: &Report) {}
    /// The last check has finished.
    fn end(&self) {}
    /// A progressive run reached a checkpoint on source `spec`.
    fn checkpoint(&self, _spec: &str, _checkpoint: &crate::report::progression::Checkpoint) {}
    /// A progressive run's state at its latest checkpoint (for `run --resume`).
    fn saved(&self, _state: &super::checkpoint::Saved) {}
}

/// An observer that hears nothing.
pub struct Quiet;
impl RunObserver for Quiet {}
