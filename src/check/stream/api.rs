//! The interface of a streaming check ([`Accumulator`]) and the helpers every accumulator's
//! checkpoint state uses (counts as exact decimal strings).

use crate::Result;
use crate::outcome::Outcome;
use crate::stats::Bands;
use std::collections::BTreeMap;

/// A streaming check: counts updated block by block, evaluated at any point.
pub trait Accumulator: Send {
    /// Its id as reported (`rank`, `weight-tuples`, …).
    fn id(&self) -> &'static str;
    /// Its parameters, as recorded in the report (with the id they name it uniquely).
    fn params(&self) -> BTreeMap<String, serde_json::Value>;
    /// Feed consecutive words of the source (each in the low `bits` bits).
    fn feed(&mut self, words: &[u64]);
    /// Words fed so far.
    fn words(&self) -> u64;
    /// The outcome on every word fed so far (*not run* while the law's regime is not met).
    fn evaluate(&self, bands: &Bands) -> Outcome;
    /// Its whole state (counts and the partial block in progress) as JSON: a checkpoint.
    fn state(&self) -> serde_json::Value;
    /// Take back a state written by [`Accumulator::state`] of an accumulator with the same
    /// parameters; an error names what does not fit.
    fn restore(&mut self, state: &serde_json::Value) -> Result<()>;
    /// Add the completed counts of another accumulator's state (a shard's, at the same
    /// checkpoint of its own substream) to this one's: counts, and the words fed, are summed
    /// exactly; the other's block in progress (a matrix, tuple or bit block not yet complete)
    /// is dropped, as it would be at the end of its stream. `merge` starts from a fresh
    /// accumulator and absorbs every shard's state.
    fn absorb(&mut self, state: &serde_json::Value) -> Result<()>;
}

/// `into[i] += add[i]`, refused (an error naming the counts) on an overflow of 2^64.
pub(crate) fn add_counts(into: &mut [u64], add: &[u64]) -> Result<()> {
    for (a, b) in into.iter_mut().zip(add) {
        *a = a.checked_add(*b).ok_or_else(|| {
            crate::Error::invalid("merge", "a streaming check's counts overflow 2^64")
        })?;
    }
    Ok(())
}

/// The name of an accumulator with its parameters, `id:k=v,…`, as a progress line shows it.
pub fn label(a: &dyn Accumulator) -> String {
    let params = a.params();
    if params.is_empty() {
        return a.id().to_string();
    }
    let kv: Vec<String> = params
        .iter()
        .map(|(k, v)| match v {
            serde_json::Value::String(s) => format!("{k}={s}"),
            v => format!("{k}={v}"),
        })
        .collect();
    format!("{}:{}", a.id(), kv.join(","))
}

/// Serialize counts that may exceed 2^53 as decimal strings (JSON numbers are read as f64
/// by many tools).
pub(crate) fn counts_json(c: &[u64]) -> serde_json::Value {
    serde_json::Value::Array(c.iter().map(|x| x.to_string().into()).collect())
}

/// Read counts written by [`counts_json`], exactly `len` of them.
pub(crate) fn counts_from(v: &serde_json::Value, key: &str, len: usize) -> Result<Vec<u64>> {
    let bad = || crate::Error::invalid("checkpoint state", format!("`{key}` is not {len} counts"));
    let a = v.get(key).and_then(|a| a.as_array()).ok_or_else(bad)?;
    if a.len() != len {
        return Err(bad());
    }
    a.iter()
        .map(|x| match x {
            serde_json::Value::String(s) => s.parse::<u64>().ok(),
            x => x.as_u64(),
        })
        .collect::<Option<Vec<u64>>>()
        .ok_or_else(bad)
}

/// Read one count written by [`counts_json`] or as a number.
pub(crate) fn count_from(v: &serde_json::Value, key: &str) -> Result<u64> {
    Ok(counts_from(
        &serde_json::json!({ key: [v.get(key).cloned().unwrap_or_default()] }),
        key,
        1,
    )?[0])
}

/// The outcome of a Pearson statistic `x` with `df` degrees of freedom over `words` words
/// (the chi-square approximation; its regime is the caller's to check).
pub(crate) fn chi_square_outcome(x: f64, df: f64, bands: &Bands, words: u64) -> Outcome {
    let p = crate::stats::chi2::pvalue(df, x).unwrap_or(crate::stats::PValue::from_p(0.5));
    let mut o = Outcome {
        statistic: Some(crate::outcome::Statistic {
            name: "chi2".into(),
            value: x,
        }),
        ..Outcome::new(crate::outcome::Verdict::Info)
    }
    .with_p(p, bands)
    .figure("df", df);
    o.samples = words;
    o
}

/// Block buffering for an accumulator whose statistic works on whole blocks of `block` words
/// (the spectral test's transforms, the autocorrelation's lag sums): append `words` to the
/// accumulator's `pending` buffer and call `close` each time it holds a whole block (`close`
/// consumes the block and empties the buffer). However the stream is cut into feeds, the
/// blocks closed are the same, so states stay bitwise equal.
pub fn feed_in_blocks<T>(
    acc: &mut T,
    words: &[u64],
    block: usize,
    pending: fn(&mut T) -> &mut Vec<u64>,
    close: fn(&mut T),
) {
    let mut rest = words;
    while !rest.is_empty() {
        let buf = pending(acc);
        let take = (block - buf.len()).min(rest.len());
        buf.extend_from_slice(&rest[..take]);
        rest = &rest[take..];
        if buf.len() == block {
            close(acc);
        }
    }
}
