//! Progress on stderr when it is a terminal: a bar per running check (checks run in
//! parallel, each on one worker thread, so bars are kept per thread), the run's own bar of
//! checks finished, and the bench's bar of paths traced.

use rngharness::bench::BenchProgress;
use rngharness::check::Progress;
use std::sync::Mutex;

/// Progress bars on stderr when it is a terminal: one per running check (checks run in
/// parallel, each on one worker thread, so bars are kept per thread).
pub struct Bar {
    /// Every bar of the run, drawn together.
    pub multi: indicatif::MultiProgress,
    bars: Mutex<std::collections::HashMap<std::thread::ThreadId, indicatif::ProgressBar>>,
}

impl Bar {
    /// No bars yet.
    pub fn new() -> Self {
        Bar {
            multi: indicatif::MultiProgress::new(),
            bars: Mutex::new(Default::default()),
        }
    }
}

impl Progress for Bar {
    fn start(&self, message: &str, total: u64) {
        let bar = self.multi.add(indicatif::ProgressBar::new(total));
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg:32} [{bar:30}] {percent:>3}% {elapsed_precise} (eta {eta})",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(message.to_string());
        let old = self
            .bars
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(std::thread::current().id(), bar);
        if let Some(b) = old {
            b.finish_and_clear();
        }
    }
    fn set(&self, done: u64) {
        if let Some(b) = self
            .bars
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(&std::thread::current().id())
        {
            b.set_position(done);
        }
    }
    fn finish(&self) {
        if let Some(b) = self
            .bars
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .remove(&std::thread::current().id())
        {
            b.finish_and_clear();
        }
    }
}

/// The bench's bar: paths traced out of all planned.
pub struct PathsBar(pub indicatif::ProgressBar);

impl BenchProgress for PathsBar {
    fn start(&self, total: u64) {
        self.0.set_length(total);
    }
    fn advance(&self, paths: u64) {
        self.0.inc(paths);
    }
}
