//! The 64-bit birthday test (`birthday64`): repeats among full-width words.
//!
//! **Defect detected**: a generator whose output is a bijection of a state of the output's
//! size — SplitMix64 read as 64-bit words, a 64-bit LCG (prime modulus 2^64 − 59, or mod
//! 2^64 with every bit output), xorshift64, PCG's 64/64 variants — never repeats a word within
//! its period, while n uniform w-bit words repeat about n²/2^(w+1) times. No test of short
//! fields sees this (every field of such a generator is uniform); only the whole word does.
//! M. E. O'Neill, "A birthday test: quickly failing some popular PRNGs" (pcg-random.org,
//! 2017), and SmokeRand's 64-bit birthday-paradox battery (A. L. Voskov, 2024) use it.
//!
//! **Statistic**: of the n words drawn, keep those whose low e bits are all zero (the
//! decimation that makes the test fit: the kept words are fewer by 2^e but still distinct for
//! a bijection); among the m kept words, Y = Σ_v C(c_v, 2), the number of equal pairs (c_v is
//! how often the value v was kept).
//!
//! **Null law**: given m, the kept words of a uniform generator are independent and uniform
//! on the K values of its range [min, max] that are multiples of 2^e (K = 2^(64−e) for a
//! full-range 64-bit generator; counted exactly for any range), so E Y = C(m, 2)/K = λ
//! exactly and Y is approximately Poisson(λ): the Chen–Stein bound for the birthday problem
//! (Arratia, Goldstein & Gordon, "Poisson approximation and the Chen–Stein method", Stat. Sci.
//! 5(4), 1990, §4) puts the total-variation distance below about 4m/K. The lower tail at
//! Y = 0, the one a bijection reaches, is exact up to a relative m·λ/(3K): P(no pair) =
//! Π_{i<m} (1 − i/K) = exp(−λ − m³/(6K²) − …), so e^(−λ) is slightly the larger
//! (conservative). **Validity**, checked when the words' range is known: m/K ≤ 2^−11 (total
//! variation ≤ 2e-3) and λ ≤ 2^12; otherwise the check is *not run* with the numbers.
//! **p-value**: Poisson, both tails (`crate::stats::discrete`): too few pairs is the
//! bijection's signature, too many a short cycle or a coarse generator. The calibration
//! (P(p ≤ α) ≤ α over 200 seeds) is tested at λ = 1/2 on 32-bit words (`tests/birthday64.rs`).
//!
//! **Size**: a bijection gives Y = 0, p = e^(−λ): it fails the default band (1e-10) from
//! λ ≥ 23.1. λ = n²/2^(65+e) for a 64-bit generator: with no decimation that needs n ≈ 2^34.8
//! words (240 GB kept), so the `birthday64` profile keeps 1 word in 2^8 of n = 2^39
//! (m ≈ 2^31 kept words, 16 GB on disk, λ ≈ 32, a bijection's p ≈ 1.3e-14).
//!
//! **Memory and disk**: the kept words do not fit in memory, so they are written to 2^b
//! bucket files by the top b bits of their width, in a temporary directory under the system's (`TMPDIR`),
//! removed when the check ends (also on an error, and when SIGINT or SIGTERM ends the run);
//! each bucket is then read back, sorted and
//! its runs of equal values counted. b is the smallest number of top bits for which a bucket
//! of its expected size plus 10 standard deviations fits in `mem` bytes; memory is about
//! `mem` plus 64 KiB of write buffer per bucket. A run that keeps far more words than its
//! expectation (more than 10 standard deviations over, in all or in one bucket: probability
//! below 1e-20 under the null) stops and fails, naming the count: the low or the top bits are
//! far from uniform, and the disk is not filled. Words narrower than 64 bits are tested at
//! their own width (K counts their range), which is how the default test suite exercises it
//! on 32-bit generators.
//!
//! **Streaming form**: [`super::birthday64_stream`] (`run --until SIZE --accumulators
//! +birthday64`), the same law over every word read so far, its decimation raised as its disk
//! budget fills.

use super::api::{Check, CheckInfo, CheckInput, SceneRole, SkipReason, boxed};
use super::params::CheckParams;
use crate::generator::BATCH;
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::stats::discrete::poisson_pvalue;
use crate::{Error, Result};
use std::collections::BTreeMap;
use std::io::{BufWriter, Read, Write};
use std::path::PathBuf;
use std::sync::Mutex;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "birthday64",
    description: "64-bit birthday test: equal pairs among full-width words (the words with \
                  e low zero bits kept), Poisson; fails generators whose output is a \
                  bijection of a state of its size (SplitMix64, 64-bit LCGs); sorts on disk",
    params: "n=N (words drawn; default 2^24), e=E (low bits that must be zero for a word to \
             be kept; default 0), mem=BYTES (memory for sorting one bucket; default 2^30)",
    build: |p| boxed(Birthday64Check::from_params(p)),
    scene: SceneRole::Skipped {
        rank: 1,
        reason: SkipReason::Always(
            "full-width repeats need far more words than a frame draws (run `--profile \
             birthday64` for it)",
        ),
    },
}];

/// The most bucket files (top bits) the check writes: 2^10 files of 64 KiB write buffers.
pub const MAX_BUCKET_BITS: u32 = 10;

/// Write buffer per bucket file, in bytes.
const WRITE_BUFFER: usize = 1 << 16;

/// Kept values staged per bucket before a write.
const STAGE: usize = 4096;

/// The smallest `mem` accepted, in bytes.
pub const MIN_MEM: u64 = 1 << 16;

/// Standard deviations above its expectation at which a count of kept words stops the run.
const OVERFLOW_SIGMAS: f64 = 10.0;

/// The 64-bit birthday test (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Birthday64Check {
    /// Words drawn.
    pub n: u64,
    /// Low bits that must be zero for a word to be kept.
    pub e: u32,
    /// Bytes of memory for one bucket's sort.
    pub mem: u64,
}

/// Count + `OVERFLOW_SIGMAS` standard deviations of a Poisson-like count with mean `mean`,
/// plus a margin for small means: the most values the check accepts before it stops.
fn cap(mean: f64) -> u64 {
    (mean + OVERFLOW_SIGMAS * mean.sqrt() + 64.0).ceil() as u64
}

impl Birthday64Check {
    /// From `n=…,e=…,mem=…`; refuses sizes whose buckets cannot fit in `mem`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let n = p.u64_or("n", 1 << 24)?;
        let e = p.u64_or("e", 0)?;
        let mem = p.u64_or("mem", 1 << 30)?;
        p.finish()?;
        if n < 2 {
            return Err(Error::invalid(
                "birthday64: n",
                format!("must be at least 2 words, got {n}"),
            ));
        }
        if e >= 63 {
            return Err(Error::invalid(
                "birthday64: e",
                format!("must be below 63 (low bits that must be zero), got {e}"),
            ));
        }
        if mem < MIN_MEM {
            return Err(Error::invalid(
                "birthday64: mem",
                format!("must be at least 2^16 bytes, got {mem}"),
            ));
        }
        let check = Birthday64Check {
            n,
            e: e as u32,
            mem,
        };
        if check.bucket_bits().is_none() {
            return Err(Error::invalid(
                "birthday64: mem",
                format!(
                    "{mem} bytes cannot sort one of 2^{MAX_BUCKET_BITS} buckets of the about \
                     {:.3e} kept words (n/2^e); give more memory or a larger e",
                    check.expected_kept()
                ),
            ));
        }
        Ok(check)
    }

    /// The expected number of kept words for a full-range generator, n/2^e.
    pub fn expected_kept(&self) -> f64 {
        self.n as f64 / 2f64.powi(self.e as i32)
    }

    /// The most values one bucket may hold for its sort to fit in `mem` bytes.
    fn bucket_capacity(&self) -> u64 {
        self.mem / 8
    }

    /// The number of top bits the kept words are bucketed by: the smallest b for which a
    /// bucket's cap fits in `mem` (`None` when even 2^10 buckets do not).
    pub fn bucket_bits(&self) -> Option<u32> {
        let m = self.expected_kept();
        (0..=MAX_BUCKET_BITS).find(|&b| cap(m / 2f64.powi(b as i32)) <= self.bucket_capacity())
    }
}

/// The number of multiples of 2^e in [min, max]: the values a kept word can take.
pub fn kept_values(min: u64, max: u64, e: u32) -> u128 {
    let step = 1u128 << e;
    let hi = max as u128 / step;
    let lo = (min as u128).div_ceil(step);
    if hi < lo { 0 } else { hi - lo + 1 }
}

/// Y = Σ C(c, 2) over the runs of equal values of `sorted`.
pub fn equal_pairs(sorted: &[u64]) -> u64 {
    let mut pairs = 0u64;
    let mut run = 1u64;
    for w in sorted.windows(2) {
        if w[0] == w[1] {
            pairs += run;
            run += 1;
        } else {
            run = 1;
        }
    }
    pairs
}

/// The bucket directories of the checks running now, so that an interrupted run can remove
/// them before it exits ([`remove_scratch`]): `std::process::exit` runs no destructor.
static SCRATCH: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Remove the bucket directories of every `birthday64` check still running (the command
/// line calls it when SIGINT or SIGTERM ends a run, just before it exits).
pub fn remove_scratch() {
    let dirs = std::mem::take(&mut *SCRATCH.lock().unwrap_or_else(|e| e.into_inner()));
    for d in dirs {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The kept words of a draw, by bucket, on disk.
struct Buckets {
    dir: tempfile::TempDir,
    files: Vec<BufWriter<std::fs::File>>,
    stage: Vec<Vec<u64>>,
    counts: Vec<u64>,
    shift: u32,
    mask: u64,
}

impl Buckets {
    /// 2^`bits` buckets of the top bits of `width`-bit words.
    fn new(bits: u32, width: u32) -> Result<Self> {
        let base = std::env::temp_dir();
        let dir = tempfile::Builder::new()
            .prefix("rngharness-birthday64-")
            .tempdir_in(&base)
            .map_err(|e| {
                Error::io(
                    format!("birthday64: a temporary directory in `{}`", base.display()),
                    e,
                )
            })?;
        let k = 1usize << bits;
        let mut files = Vec::with_capacity(k);
        for j in 0..k {
            let path = Self::path_in(&dir, j);
            let f = std::fs::File::create(&path).map_err(|e| {
                Error::io(format!("birthday64: bucket file `{}`", path.display()), e)
            })?;
            files.push(BufWriter::with_capacity(WRITE_BUFFER, f));
        }
        SCRATCH
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(dir.path().to_path_buf());
        Ok(Buckets {
            dir,
            files,
            stage: vec![Vec::with_capacity(STAGE); k],
            counts: vec![0; k],
            shift: width.saturating_sub(bits),
            mask: (1u64 << bits) - 1,
        })
    }

    fn path_in(dir: &tempfile::TempDir, j: usize) -> PathBuf {
        dir.path().join(format!("bucket-{j:04}.bin"))
    }

    /// The bucket of a word: its top bits.
    #[inline]
    fn index(&self, w: u64) -> usize {
        (w.checked_shr(self.shift).unwrap_or(0) & self.mask) as usize
    }

    fn write_stage(&mut self, j: usize) -> Result<()> {
        let mut bytes = Vec::with_capacity(self.stage[j].len() * 8);
        for v in self.stage[j].drain(..) {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        let path = Self::path_in(&self.dir, j);
        self.files[j]
            .write_all(&bytes)
            .map_err(|e| Error::io(format!("birthday64: writing `{}`", path.display()), e))
    }

    /// Stage a kept word; the bucket's new count.
    #[inline]
    fn push(&mut self, w: u64) -> Result<u64> {
        let j = self.index(w);
        self.stage[j].push(w);
        self.counts[j] += 1;
        if self.stage[j].len() == STAGE {
            self.write_stage(j)?;
        }
        Ok(self.counts[j])
    }

    /// Flush every bucket to its file.
    fn flush(&mut self) -> Result<()> {
        for j in 0..self.files.len() {
            self.write_stage(j)?;
            let path = Self::path_in(&self.dir, j);
            self.files[j]
                .flush()
                .map_err(|e| Error::io(format!("birthday64: writing `{}`", path.display()), e))?;
        }
        Ok(())
    }

    /// Bucket `j` read back into `out` (its previous contents replaced).
    fn read(&self, j: usize, out: &mut Vec<u64>) -> Result<()> {
        let path = Self::path_in(&self.dir, j);
        let io = |e| Error::io(format!("birthday64: reading `{}`", path.display()), e);
        let mut f = std::fs::File::open(&path).map_err(io)?;
        out.clear();
        let mut buf = vec![0u8; 1 << 20];
        let mut carry = 0usize;
        loop {
            let got = f.read(&mut buf[carry..]).map_err(io)?;
            if got == 0 {
                break;
            }
            let have = carry + got;
            let whole = have / 8 * 8;
            out.extend(
                buf[..whole]
                    .chunks_exact(8)
                    .map(|c| u64::from_le_bytes(c.try_into().expect("8 bytes"))),
            );
            buf.copy_within(whole..have, 0);
            carry = have - whole;
        }
        if out.len() as u64 != self.counts[j] {
            return Err(Error::invalid(
                format!("birthday64: `{}`", path.display()),
                format!("holds {} words, {} were written", out.len(), self.counts[j]),
            ));
        }
        Ok(())
    }
}

impl Drop for Buckets {
    /// The directory is removed by its own destructor; it is no longer scratch to clean up.
    fn drop(&mut self) {
        let mut dirs = SCRATCH.lock().unwrap_or_else(|e| e.into_inner());
        dirs.retain(|d| d != self.dir.path());
    }
}

impl Check for Birthday64Check {
    fn id(&self) -> &'static str {
        "birthday64"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("n".into(), serde_json::json!(self.n));
        m.insert("e".into(), serde_json::json!(self.e));
        m.insert("mem".into(), serde_json::json!(self.mem));
        m
    }

    fn words_needed(&self) -> u64 {
        self.n
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let g = &mut *input.generator;
        let (min, max) = g.range();
        let k = kept_values(min, max, self.e);
        let bits = self
            .bucket_bits()
            .expect("bucket bits validated when the check was built");
        let mask = (1u64 << self.e) - 1;
        let expected = self.expected_kept();
        let kept_cap = cap(expected);
        let bucket_cap = cap(expected / 2f64.powi(bits as i32));
        let mut buckets = Buckets::new(bits, g.bits())?;
        let mut words = vec![0u64; BATCH.min(self.n as usize)];
        let mut done = 0u64;
        let mut kept = 0u64;
        input
            .progress
            .start("birthday64: drawing and bucketing", self.n);
        let overflow = 'draw: loop {
            if done >= self.n {
                break None;
            }
            let want = (self.n - done).min(words.len() as u64) as usize;
            let got = g.fill_words(&mut words[..want]);
            for &w in &words[..got] {
                if w & mask == 0 {
                    kept += 1;
                    let in_bucket = buckets.push(w)?;
                    if kept > kept_cap {
                        break 'draw Some(format!(
                            "{kept} of the first {} words have their {} low bits zero against \
                             about {expected:.4e} expected in all {} words: the low bits are far \
                             from uniform",
                            done + got as u64,
                            self.e,
                            self.n
                        ));
                    }
                    if in_bucket > bucket_cap {
                        break 'draw Some(format!(
                            "bucket {} (top {bits} bits) holds {in_bucket} kept words against \
                             about {:.4e} expected: the top bits are far from uniform",
                            buckets.index(w),
                            expected / 2f64.powi(bits as i32)
                        ));
                    }
                }
            }
            done += got as u64;
            input.progress.set(done);
            if got < want {
                if let Some(e) = g.take_error() {
                    return Err(e);
                }
                input.progress.finish();
                return Ok(Outcome::not_run(
                    format!("needed {} words, the stream had {done} left", self.n),
                    done,
                ));
            }
        };
        input.progress.finish();
        if let Some(why) = overflow {
            let mut o = Outcome::new(Verdict::Fail)
                .figure("kept", kept)
                .figure("expected_kept", expected)
                .figure("bucket_bits", bits)
                .note(format!(
                    "stopped before counting pairs: {why} (more than {OVERFLOW_SIGMAS} standard \
                     deviations over, probability below 1e-20 for a uniform generator)"
                ));
            o.samples = done;
            return Ok(o);
        }
        buckets.flush()?;
        let m = kept;
        let kf = k as f64;
        let lambda = (m as f64) * (m as f64 - 1.0) / 2.0 / kf;
        let load = m as f64 / kf;
        if k == 0 || load > 2f64.powi(-11) || lambda > 4096.0 {
            let mut o = Outcome::not_run(
                format!(
                    "{m} kept words among K = {k} possible values (the multiples of 2^{} in \
                     [{min}, {max}]): the Poisson law needs m/K ≤ 2^-11 (got {load:.3e}) and \
                     λ = C(m,2)/K ≤ 4096 (got {lambda:.4e}); draw fewer words or keep fewer \
                     (a larger e), or test wider words",
                    self.e
                ),
                self.n,
            );
            o = o.figure("kept", m).figure("lambda", lambda);
            return Ok(o);
        }
        input
            .progress
            .start("birthday64: sorting buckets", 1 << bits);
        let mut y = 0u64;
        let mut values = Vec::new();
        for j in 0..1usize << bits {
            buckets.read(j, &mut values)?;
            values.sort_unstable();
            y += equal_pairs(&values);
            input.progress.set(j as u64 + 1);
        }
        input.progress.finish();
        drop(values);
        let p = poisson_pvalue(lambda, y)?;
        let mut o = Outcome::new(Verdict::Pass)
            .figure("equal_pairs", y)
            .figure("lambda", lambda)
            .figure("kept", m)
            .figure("kept_values", k)
            .figure("bucket_bits", bits)
            .figure("disk_bytes", m * 8)
            .with_p(p, &input.bands);
        o.statistic = Some(Statistic {
            name: "Y".into(),
            value: y as f64,
        });
        o.samples = self.n;
        if y == 0 {
            o = o.note(format!(
                "no word repeated among {m} kept words where a uniform generator repeats about \
                 {lambda:.3} times: the output may be a bijection of a state of its width"
            ));
        }
        Ok(o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_pairs_counts_pairs_not_neighbours() {
        // 1 once, 2 twice (1 pair), 3 three times (3 pairs), 5 four times (6 pairs).
        assert_eq!(equal_pairs(&[1, 2, 2, 3, 3, 3, 5, 5, 5, 5]), 10);
        assert_eq!(equal_pairs(&[]), 0);
        assert_eq!(equal_pairs(&[7]), 0);
    }

    #[test]
    fn kept_values_counts_multiples_in_the_range() {
        assert_eq!(kept_values(0, u64::MAX, 0), 1 << 64);
        assert_eq!(kept_values(0, u64::MAX, 8), 1 << 56);
        // 1..=2^31−2 (MINSTD): multiples of 4 are 4, 8, …, 2^31 − 4.
        assert_eq!(kept_values(1, (1 << 31) - 2, 2), (1 << 29) - 1);
        assert_eq!(kept_values(1, u32::MAX as u64, 0), (1 << 32) - 1);
        assert_eq!(kept_values(5, 7, 3), 0);
    }

    #[test]
    fn buckets_follow_memory() {
        let c = |n: u64, e: u32, mem: u64| Birthday64Check { n, e, mem }.bucket_bits();
        assert_eq!(c(1 << 20, 0, 1 << 30), Some(0));
        // 2^31 kept words in 1 GiB: 2^27 values a bucket, so 2^5 buckets of 2^26 (+10σ).
        assert_eq!(c(1 << 39, 8, 1 << 30), Some(5));
        assert_eq!(c(1 << 39, 0, 1 << 16), None);
    }
}
