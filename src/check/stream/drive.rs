//! Feeding one generator's words through a set of accumulators: a reader thread fills blocks
//! of [`BLOCK`] words ahead (four in flight) while the accumulators consume the block before
//! on the worker pool, so generation and testing overlap on two cores. Both users of the
//! streaming battery drive it this way — a progressive run ([`crate::run::progressive`]) and
//! the fixed-size `stream-battery` check ([`crate::check::streamed`]) — and decide between
//! blocks, in [`drive`]'s callback, whether a checkpoint is due and whether to go on.
//!
//! Memory: four blocks (2 MiB) beside the accumulators' counts, whatever the length read.

use super::api::Accumulator;
use crate::generator::Generator;
use crate::{Error, Result};
use rayon::prelude::*;
use std::sync::mpsc;

/// Words per block handed from the reader to the accumulators.
pub const BLOCK: usize = 1 << 16;

/// What the callback of [`drive`] is told after each block.
#[derive(Debug, Clone, Copy)]
pub struct Fed {
    /// Words in the block just fed.
    pub got: usize,
    /// The source gave fewer words than asked for: it has ended (or failed).
    pub short: bool,
}

/// Read up to `limit` more words (`None`: until the source ends) of `g` in blocks, feed each block
/// to every accumulator (in parallel over the accumulators when `parallel`), and call
/// `after` once per block; `after` returns `true` to stop. Returns the source's read error,
/// if it ended with one (a source stopped by `after` is not asked: a closed pipe then is not
/// an error), and whether `after` stopped the run.
pub fn drive(
    g: &mut dyn Generator,
    limit: Option<u64>,
    parallel: bool,
    accs: &mut [Box<dyn Accumulator>],
    mut after: impl FnMut(&[Box<dyn Accumulator>], Fed) -> bool,
) -> (Option<Error>, bool) {
    // The accumulators get two threads of their own: inside a run's worker pool, a nested
    // parallel loop waits behind whatever checks the pool's other workers are running (a
    // profile's stream check ran at half speed beside forty others), so its blocks are fed
    // on a pool that only it uses. No pool (one thread) when asked for serial feeding.
    let pool = if parallel {
        rayon::ThreadPoolBuilder::new().num_threads(2).build().ok()
    } else {
        None
    };
    let (full_tx, full_rx) = mpsc::sync_channel::<(Vec<u64>, usize, bool)>(4);
    let (free_tx, free_rx) = mpsc::channel::<Vec<u64>>();
    for _ in 0..4 {
        let _ = free_tx.send(vec![0u64; BLOCK]);
    }
    std::thread::scope(|scope| {
        let reader = scope.spawn(move || {
            let mut read = 0u64;
            while let Ok(mut buf) = free_rx.recv() {
                let want = limit.map_or(BLOCK as u64, |l| (l - read).min(BLOCK as u64));
                if want == 0 {
                    break;
                }
                let got = g.fill_words(&mut buf[..want as usize]);
                read += got as u64;
                let short = (got as u64) < want;
                if full_tx.send((buf, got, short)).is_err() || short {
                    break;
                }
            }
            drop(full_tx);
            g.take_error().or_else(|| g.close())
        });
        let mut stopped = false;
        while let Ok((buf, got, short)) = full_rx.recv() {
            let block = &buf[..got];
            if let Some(pool) = &pool {
                pool.install(|| accs.par_iter_mut().for_each(|a| a.feed(block)));
            } else {
                accs.iter_mut().for_each(|a| a.feed(block));
            }
            let _ = free_tx.send(buf);
            if after(accs, Fed { got, short }) {
                stopped = true;
                break;
            }
            if short {
                break;
            }
        }
        drop(full_rx);
        drop(free_tx);
        let err = reader.join().unwrap_or_else(|_| {
            Some(Error::Other(
                "streaming battery: the reader stopped unexpectedly".into(),
            ))
        });
        (if stopped { None } else { err }, stopped)
    })
}

/// Drive a fresh battery over exactly `words` words of `g`; an error when the source ends
/// first. For tests and tools that want the accumulators' state after a fixed length.
pub fn feed_exactly(
    g: &mut dyn Generator,
    words: u64,
    accs: &mut [Box<dyn Accumulator>],
) -> Result<()> {
    let mut read = 0u64;
    let (err, _) = drive(g, Some(words), true, accs, |_, fed| {
        read += fed.got as u64;
        false
    });
    if let Some(e) = err {
        return Err(e);
    }
    if read < words {
        return Err(Error::invalid(
            "streaming battery",
            format!("the source ended after {read} of {words} words"),
        ));
    }
    Ok(())
}
