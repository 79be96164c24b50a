//! The streaming form of the 64-bit birthday test (`birthday64` of a progressive run, `run
//! --until SIZE --accumulators +birthday64`): equal pairs among every kept word read so far,
//! judged at each checkpoint.
//!
//! **Defect, statistic and null law**: those of [`super::birthday64`] — of the words read,
//! those with their low e bits zero are kept; Y is the number of equal pairs among the m kept
//! words; given m, Y is approximately Poisson(λ = C(m, 2)/K), K = 2^(w − e) the values a kept
//! w-bit word can take, both tails judged; *not run* when m/K > 2^−11 (the Poisson regime:
//! total variation ≤ 2e-3).
//!
//! **Why it needs the disk**: the pairs counted are among *all* words kept so far, which is
//! what makes λ grow with the square of the length (λ = n²/2^(65+e) for n 64-bit words). The
//! kept words go to [`BUCKETS`] files by their top bits in a scratch directory under the
//! system's temporary directory (`TMPDIR`); at each checkpoint every bucket is read back,
//! sorted and its runs of equal values counted. With doubling checkpoints the sorting costs at
//! most twice that of the last checkpoint.
//!
//! **Bounded disk, adaptive decimation**: it starts keeping every word (e = 0); whenever more
//! than [`STREAM_KEEP`] words are kept, or λ would pass 4096, e goes up by one and the words
//! whose bit e − 1 is set are dropped from every bucket (about half). So the disk holds at most
//! 8·[`STREAM_KEEP`] bytes = 8 GiB. The choice of e depends on how many words were kept, that
//! is on their low bits only; under the null those are independent of the higher bits that
//! decide which kept words are equal, so the law given m stays Poisson(C(m, 2)/K) at the final
//! e. **Power**: at the full budget, m ≈ 2^29 … 2^30, λ = m·n/2^65, so a bijection (Y = 0, p =
//! e^(−λ)) fails the default band (λ ≥ 23.1) from about n = 2^39.5 64-bit words (2^42.5 bytes,
//! 6 TB); the fixed-size `birthday64` profile reaches its verdict in 2^42 bytes with e = 8.
//! On 32-bit words, where K is small, it fails a 32-bit bijection (xorshift32) within 2^21
//! words and is *not run* beyond 2^21 (the Poisson regime), as the fixed check.
//!
//! **Checkpoints, resume and shards**: its state names the scratch directory and, per bucket,
//! the words written and their sum mod 2^64. A completed run removes the directory; a run ended
//! by SIGINT or SIGTERM leaves it for `run --resume`, which checks each bucket against the
//! state (the words beyond it, written after the checkpoint, are cut off) and goes on. Shards
//! cannot be merged exactly — their pairs span words that stay on each shard's disk — so
//! `merge` refuses it by name.
//!
//! Calibration: `tests/birthday64.rs` (P(p ≤ α) ≤ α over 200 seeds at λ ≈ ½ on 32-bit words,
//! and with the decimation raised).

use super::birthday64::{equal_pairs, kept_values};
use super::stream::api::{Accumulator, count_from, counts_from, counts_json};
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::Bands;
use crate::stats::discrete::poisson_pvalue;
use crate::{Error, Result};
use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Bucket files, by the top 4 bits of the word.
pub const BUCKETS: usize = 16;

/// The most words kept before the decimation goes up (8 GiB on disk).
pub const STREAM_KEEP: u64 = 1 << 30;

/// The largest λ the decimation lets through (the fixed check's bound).
const MAX_LAMBDA: f64 = 4096.0;

/// Words staged in memory per bucket before they are appended to its file.
const STAGE: usize = 8192;

/// The name every scratch directory of this form starts with.
const PREFIX: &str = "rngharness-birthday64-stream-";

/// The scratch directories of the streaming forms alive now: an interrupted run names them
/// (they stay for `--resume`).
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The scratch directories that an interrupted run leaves for `run --resume`.
pub fn live_scratch() -> Vec<PathBuf> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

/// The kept words on disk, by bucket.
struct Store {
    dir: PathBuf,
    stage: Vec<Vec<u64>>,
    /// Words in each bucket (on disk and staged).
    counts: Vec<u64>,
    /// Their sum mod 2^64, which a resumed run checks the files against.
    sums: Vec<u64>,
    e: u32,
}

impl Store {
    fn new() -> Result<Self> {
        let base = std::env::temp_dir();
        let dir = tempfile::Builder::new()
            .prefix(PREFIX)
            .tempdir_in(&base)
            .map_err(|e| {
                Error::io(
                    format!("birthday64: a temporary directory in `{}`", base.display()),
                    e,
                )
            })?
            .keep();
        let s = Store {
            dir,
            stage: vec![Vec::new(); BUCKETS],
            counts: vec![0; BUCKETS],
            sums: vec![0; BUCKETS],
            e: 0,
        };
        for j in 0..BUCKETS {
            std::fs::File::create(s.path(j)).map_err(|e| s.io("creating", j, e))?;
        }
        LIVE.lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(s.dir.clone());
        Ok(s)
    }

    fn path(&self, j: usize) -> PathBuf {
        self.dir.join(format!("bucket-{j:02}.bin"))
    }

    fn io(&self, what: &str, j: usize, e: std::io::Error) -> Error {
        Error::io(
            format!("birthday64: {what} `{}`", self.path(j).display()),
            e,
        )
    }

    fn kept(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// Append bucket `j`'s staged words to its file.
    fn write_stage(&mut self, j: usize) -> Result<()> {
        if self.stage[j].is_empty() {
            return Ok(());
        }
        let bytes: Vec<u8> = self.stage[j].iter().flat_map(|v| v.to_le_bytes()).collect();
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(self.path(j))
            .map_err(|e| self.io("opening", j, e))?;
        f.write_all(&bytes).map_err(|e| self.io("writing", j, e))?;
        self.stage[j].clear();
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        (0..BUCKETS).try_for_each(|j| self.write_stage(j))
    }

    /// The first `count` words of bucket `j`'s file.
    fn read(&self, j: usize, count: u64) -> Result<Vec<u64>> {
        let mut f = std::fs::File::open(self.path(j)).map_err(|e| self.io("reading", j, e))?;
        let mut bytes = Vec::new();
        (&mut f)
            .take(count * 8)
            .read_to_end(&mut bytes)
            .map_err(|e| self.io("reading", j, e))?;
        if bytes.len() as u64 != count * 8 {
            return Err(Error::invalid(
                format!("birthday64: `{}`", self.path(j).display()),
                format!("holds {} words, {count} were written", bytes.len() / 8),
            ));
        }
        Ok(bytes
            .chunks_exact(8)
            .map(|c| u64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect())
    }

    /// Keep one word more (its low e bits are zero).
    fn push(&mut self, j: usize, w: u64) -> Result<()> {
        self.stage[j].push(w);
        self.counts[j] += 1;
        self.sums[j] = self.sums[j].wrapping_add(w);
        if self.stage[j].len() == STAGE {
            self.write_stage(j)?;
        }
        Ok(())
    }

    /// Raise the decimation by one: drop the kept words whose bit e is set.
    fn raise(&mut self) -> Result<()> {
        self.flush()?;
        let bit = 1u64 << self.e;
        for j in 0..BUCKETS {
            let kept: Vec<u64> = self
                .read(j, self.counts[j])?
                .into_iter()
                .filter(|w| w & bit == 0)
                .collect();
            let bytes: Vec<u8> = kept.iter().flat_map(|v| v.to_le_bytes()).collect();
            std::fs::write(self.path(j), &bytes).map_err(|e| self.io("rewriting", j, e))?;
            self.counts[j] = kept.len() as u64;
            self.sums[j] = kept.iter().fold(0u64, |a, &w| a.wrapping_add(w));
        }
        self.e += 1;
        Ok(())
    }

    /// Y over every kept word.
    fn pairs(&mut self) -> Result<u64> {
        self.flush()?;
        let mut y = 0u64;
        for j in 0..BUCKETS {
            let mut v = self.read(j, self.counts[j])?;
            v.sort_unstable();
            y += equal_pairs(&v);
        }
        Ok(y)
    }

    /// Remove the directory (a finished run's scratch).
    fn remove(&self) {
        let _ = std::fs::remove_dir_all(&self.dir);
        LIVE.lock()
            .unwrap_or_else(|e| e.into_inner())
            .retain(|d| d != &self.dir);
    }
}

/// The streaming 64-bit birthday test (module docs).
pub struct Birthday64Accumulator {
    bits: u32,
    keep: u64,
    words: u64,
    store: Mutex<Option<Store>>,
    /// The first error of the disk, reported by `evaluate` (feeding cannot return one).
    failure: Option<String>,
}

/// The streaming 64-bit birthday test for words of `bits` bits, [`STREAM_KEEP`] words at most.
pub fn accumulator(bits: u32) -> Box<dyn Accumulator> {
    Box::new(Birthday64Accumulator::new(bits, STREAM_KEEP))
}

impl Birthday64Accumulator {
    /// For words of `bits` bits, raising the decimation past `keep` kept words (tests use a
    /// small one). The scratch directory is made on the first word.
    pub fn new(bits: u32, keep: u64) -> Self {
        Birthday64Accumulator {
            bits,
            keep: keep.max(2),
            words: 0,
            store: Mutex::new(None),
            failure: None,
        }
    }

    /// The scratch directory, once made.
    pub fn dir(&self) -> Option<PathBuf> {
        self.lock().as_ref().map(|s| s.dir.clone())
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Option<Store>> {
        self.store.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// K: the values a kept word can take at decimation `e`.
    fn values(&self, e: u32) -> f64 {
        kept_values(0, u64::MAX >> (64 - self.bits), e) as f64
    }

    fn lambda(&self, m: u64, e: u32) -> f64 {
        let m = m as f64;
        m * (m - 1.0) / 2.0 / self.values(e)
    }

    fn feed_store(&mut self, words: &[u64]) -> Result<()> {
        let (keep, shift, bits) = (self.keep, self.bits - 4, self.bits);
        let values = |e: u32| kept_values(0, u64::MAX >> (64 - bits), e) as f64;
        let mut guard = self.store.lock().unwrap_or_else(|e| e.into_inner());
        if guard.is_none() {
            *guard = Some(Store::new()?);
        }
        let s = guard.as_mut().expect("made above");
        let (mut mask, mut k) = ((1u64 << s.e) - 1, values(s.e));
        let mut kept = s.kept();
        for &w in words {
            if w & mask == 0 {
                s.push(((w >> shift) & 15) as usize, w)?;
                kept += 1;
                let lambda = kept as f64 * (kept as f64 - 1.0) / 2.0 / k;
                if kept > keep || (lambda > MAX_LAMBDA && s.e + 5 < bits) {
                    s.raise()?;
                    (mask, k) = ((1u64 << s.e) - 1, values(s.e));
                    kept = s.kept();
                }
            }
        }
        Ok(())
    }
}

impl Drop for Birthday64Accumulator {
    /// A run that ends normally removes its scratch (an interrupted one exits without this).
    fn drop(&mut self) {
        if let Some(s) = self.lock().as_ref() {
            s.remove();
        }
    }
}

impl Accumulator for Birthday64Accumulator {
    fn id(&self) -> &'static str {
        "birthday64"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        BTreeMap::from([("keep".to_string(), self.keep.into())])
    }

    fn feed(&mut self, words: &[u64]) {
        self.words += words.len() as u64;
        if self.failure.is_none()
            && let Err(e) = self.feed_store(words)
        {
            self.failure = Some(e.to_string());
        }
    }

    fn words(&self) -> u64 {
        self.words
    }

    fn evaluate(&self, bands: &Bands) -> Outcome {
        if let Some(why) = &self.failure {
            return Outcome::not_run(why.clone(), self.words);
        }
        let mut guard = self.lock();
        let Some(s) = guard.as_mut() else {
            return Outcome::not_run("needs two kept words", self.words);
        };
        let (m, e) = (s.kept(), s.e);
        let k = self.values(e);
        let load = m as f64 / k;
        if m < 2 || load > 2f64.powi(-11) {
            return Outcome::not_run(
                format!(
                    "{m} kept words among K = {k} possible values (multiples of 2^{e} below \
                     2^{}): the Poisson law needs two kept words and m/K ≤ 2^-11 (got \
                     {load:.3e}); wider words test longer",
                    self.bits
                ),
                self.words,
            );
        }
        let lambda = self.lambda(m, e);
        let y = match s.pairs() {
            Ok(y) => y,
            Err(err) => return Outcome::not_run(err.to_string(), self.words),
        };
        let p = match poisson_pvalue(lambda, y) {
            Ok(p) => p,
            Err(err) => return Outcome::not_run(err.to_string(), self.words),
        };
        let mut o = Outcome {
            statistic: Some(Statistic {
                name: "Y".into(),
                value: y as f64,
            }),
            ..Outcome::new(Verdict::Info)
        }
        .with_p(p, bands)
        .figure("equal_pairs", y)
        .figure("lambda", lambda)
        .figure("kept", m)
        .figure("e", e)
        .figure("disk_bytes", m * 8);
        if y == 0 && lambda > 1.0 {
            o = o.note(format!(
                "no word repeated among {m} kept words where a uniform generator repeats about \
                 {lambda:.3} times: the output may be a bijection of a state of its width"
            ));
        }
        o.samples = self.words;
        o
    }

    fn state(&self) -> serde_json::Value {
        let mut guard = self.lock();
        let Some(s) = guard.as_mut() else {
            return serde_json::json!({ "words": self.words.to_string() });
        };
        let flushed = s.flush().map_err(|e| e.to_string());
        serde_json::json!({
            "dir": s.dir.display().to_string(),
            "e": s.e,
            "counts": counts_json(&s.counts),
            "sums": counts_json(&s.sums),
            "words": self.words.to_string(),
            "flushed": flushed.err(),
        })
    }

    fn restore(&mut self, st: &serde_json::Value) -> Result<()> {
        let bad = |what: String| Error::invalid("checkpoint state", format!("birthday64: {what}"));
        let words = count_from(st, "words")?;
        let Some(dir) = st.get("dir") else {
            if st.get("counts").is_some() {
                return Err(bad("names no scratch directory".into()));
            }
            self.words = words;
            return Ok(());
        };
        let dir = PathBuf::from(
            dir.as_str()
                .ok_or_else(|| bad("`dir` is not a path".into()))?,
        );
        if let Some(Some(why)) = st.get("flushed").map(|f| f.as_str()) {
            return Err(bad(format!(
                "its words were not all written at the checkpoint: {why}"
            )));
        }
        if !is_scratch(&dir) || !dir.is_dir() {
            return Err(bad(format!(
                "`{}` is not the scratch directory of a streaming birthday64 (gone, or never \
                 one); the kept words are lost, so the run cannot resume with it",
                dir.display()
            )));
        }
        let counts = counts_from(st, "counts", BUCKETS)?;
        let sums = counts_from(st, "sums", BUCKETS)?;
        let e = st
            .get("e")
            .and_then(|e| e.as_u64())
            .filter(|&e| e < self.bits as u64)
            .ok_or_else(|| bad("`e` is not a decimation".into()))? as u32;
        let store = Store {
            dir: dir.clone(),
            stage: vec![Vec::new(); BUCKETS],
            counts,
            sums,
            e,
        };
        for j in 0..BUCKETS {
            let path = store.path(j);
            let meta = std::fs::symlink_metadata(&path).map_err(|e| store.io("reading", j, e))?;
            if !meta.is_file() {
                return Err(bad(format!("`{}` is not a regular file", path.display())));
            }
            let v = store.read(j, store.counts[j])?;
            if v.iter().fold(0u64, |a, &w| a.wrapping_add(w)) != store.sums[j] {
                return Err(bad(format!(
                    "`{}` does not hold the words of the checkpoint",
                    path.display()
                )));
            }
            // The words written after the checkpoint are cut off.
            std::fs::OpenOptions::new()
                .write(true)
                .open(&path)
                .and_then(|f| f.set_len(store.counts[j] * 8))
                .map_err(|e| store.io("cutting", j, e))?;
        }
        let mut guard = self.lock();
        if let Some(old) = guard.take() {
            old.remove();
        }
        LIVE.lock().unwrap_or_else(|e| e.into_inner()).push(dir);
        *guard = Some(store);
        drop(guard);
        self.words = words;
        Ok(())
    }

    fn absorb(&mut self, _: &serde_json::Value) -> Result<()> {
        Err(Error::invalid(
            "merge",
            "the streaming birthday64 counts pairs among all the words read, and each shard's \
             words stay on its own disk: shards of it cannot be merged (run it in one process, \
             or leave it out with --accumulators -birthday64)",
        ))
    }
}

/// Is `p` a scratch directory of this form (by its name)?
pub fn is_scratch(p: &Path) -> bool {
    p.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.starts_with(PREFIX))
}
