//! Views: a transform of any source's words into another stream of words, so that every
//! check can look at any bits of a generator — the low bits of 64-bit words above all, where
//! linear engines (xorshift128+, xoroshiro128+) are weak while their top bits pass.
//!
//! A view reads the source's words as integers of its declared width w (for a modulus that
//! is not a power of two, e.g. MINSTD's 2^31 − 1, the top bit is slightly biased and the
//! view shows that too) and emits:
//!
//! | view | words | width |
//! | --- | --- | --- |
//! | `low=K` | the low K bits of each word | K |
//! | `high=K` | the top K bits of the declared width | K |
//! | `rev` | each word bit-reversed within its width | w |
//! | `byte=I` | byte lane I (0 = the lowest 8 bits); needs 8(I + 1) ≤ w | 8 |
//! | `halves` | a 64-bit word's low 32 bits, then its high 32 bits | 32 |
//! | `fold=K` | the low K bits of 32/K consecutive words packed into one 32-bit word, the first word's bits at the top (PractRand's Low1/Low4/Low8/Low16 streams); K ∈ {1, 2, 4, 8, 16}, K < w | 32 |
//!
//! The emitted words are integers of the view's width, read as uniforms by their top bits.
//! A view has no LCG structure and no small state, so the exact period checks skip it (with
//! that reason); every stream check runs on it.

use super::core::{BATCH, Generator};
use super::uniform::UniformMap;
use crate::{Error, Result};
use std::fmt;

/// One view (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// The low K bits.
    Low(u32),
    /// The high K bits of the declared width.
    High(u32),
    /// Bit-reversed words.
    Reverse,
    /// Byte lane I.
    Byte(u32),
    /// The two 32-bit halves of 64-bit words, low first.
    Halves,
    /// The low K bits of consecutive words packed into full words.
    Fold(u32),
}

/// The views, for `list`: (form, meaning).
pub const VIEWS: &[(&str, &str)] = &[
    ("low=K@SPEC", "the low K bits of each word (K-bit words)"),
    (
        "high=K@SPEC",
        "the top K bits of each word's declared width (K-bit words)",
    ),
    ("rev@SPEC", "each word bit-reversed within its width"),
    (
        "byte=I@SPEC",
        "byte lane I of each word, 0 = the lowest (8-bit words)",
    ),
    (
        "halves@SPEC",
        "64-bit words as their low then high 32-bit halves",
    ),
    (
        "fold=K@SPEC",
        "the low K bits (1, 2, 4, 8, 16) of consecutive words packed into 32-bit words",
    ),
];

impl View {
    /// Parse the part before `@` (`low=1`, `rev`, …); `None` when it is not a view at all,
    /// an error when it is one with a bad value.
    pub fn parse(head: &str) -> Option<Result<View>> {
        let (key, value) = match head.split_once('=') {
            Some((k, v)) => (k.trim(), Some(v.trim())),
            None => (head.trim(), None),
        };
        let what = || format!("view `{head}`");
        let number = |v: Option<&str>| -> Result<u32> {
            let v = v.ok_or_else(|| Error::invalid(what(), "needs a value, e.g. low=1"))?;
            v.parse::<u32>()
                .map_err(|_| Error::invalid(what(), format!("`{v}` is not a whole number")))
        };
        let no_value = |v: View| -> Result<View> {
            match value {
                Some(_) => Err(Error::invalid(what(), "takes no value")),
                None => Ok(v),
            }
        };
        Some(match key {
            "low" => number(value).and_then(|k| bits_in(k, 1, 63, what).map(View::Low)),
            "high" => number(value).and_then(|k| bits_in(k, 1, 63, what).map(View::High)),
            "byte" => number(value).and_then(|i| bits_in(i, 0, 7, what).map(View::Byte)),
            "fold" => number(value).and_then(|k| {
                if [1, 2, 4, 8, 16].contains(&k) {
                    Ok(View::Fold(k))
                } else {
                    Err(Error::invalid(
                        what(),
                        format!("fold takes 1, 2, 4, 8 or 16 bits, got {k}"),
                    ))
                }
            }),
            "rev" => no_value(View::Reverse),
            "halves" => no_value(View::Halves),
            _ => return None,
        })
    }

    /// The width of the words it emits from words of width `w`, or why it does not apply.
    pub fn width(self, w: u32) -> std::result::Result<u32, String> {
        match self {
            View::Low(k) | View::High(k) if k >= w => Err(format!(
                "{self} needs fewer than the source's {w} bits (K < {w})"
            )),
            View::Low(k) | View::High(k) => Ok(k),
            View::Reverse => Ok(w),
            View::Byte(i) if 8 * (i + 1) > w => Err(format!(
                "{self} needs a source of at least {} bits, this one has {w}",
                8 * (i + 1)
            )),
            View::Byte(_) => Ok(8),
            View::Halves if w != 64 => Err(format!("halves needs 64-bit words, these have {w}")),
            View::Halves => Ok(32),
            View::Fold(k) if k >= w => Err(format!(
                "{self} needs a source wider than {k} bits, this one has {w}"
            )),
            View::Fold(_) => Ok(32),
        }
    }
}

fn bits_in(k: u32, lo: u32, hi: u32, what: impl Fn() -> String) -> Result<u32> {
    if (lo..=hi).contains(&k) {
        Ok(k)
    } else {
        Err(Error::invalid(
            what(),
            format!("must be {lo}…{hi}, got {k}"),
        ))
    }
}

impl fmt::Display for View {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            View::Low(k) => write!(f, "low={k}"),
            View::High(k) => write!(f, "high={k}"),
            View::Reverse => f.write_str("rev"),
            View::Byte(i) => write!(f, "byte={i}"),
            View::Halves => f.write_str("halves"),
            View::Fold(k) => write!(f, "fold={k}"),
        }
    }
}

/// A source seen through a [`View`] (owned, or borrowed from a check's input).
pub struct ViewGenerator<G: Generator = Box<dyn Generator>> {
    view: View,
    inner: G,
    /// The source's declared width.
    w: u32,
    /// The emitted width.
    out_bits: u32,
    /// Source words read in batches.
    buf: Vec<u64>,
    /// For `halves`: the high half still to emit.
    pending: Option<u64>,
    /// Source words read so far.
    source_words: u64,
}

impl<G: Generator> ViewGenerator<G> {
    /// `inner` seen through `view`; an error naming both when the view needs other widths.
    pub fn new(view: View, inner: G) -> Result<ViewGenerator<G>> {
        let w = inner.bits();
        let out_bits = view
            .width(w)
            .map_err(|why| Error::invalid(format!("generator `{view}@{}`", inner.name()), why))?;
        Ok(ViewGenerator {
            view,
            inner,
            w,
            out_bits,
            buf: Vec::new(),
            pending: None,
            source_words: 0,
        })
    }

    /// Source words read so far (a fold reads 32/K per word, `halves` one per two).
    pub fn source_words(&self) -> u64 {
        self.source_words
    }

    #[inline(always)]
    fn map(view: View, w: u32, x: u64) -> u64 {
        match view {
            View::Low(k) => x & ((1u64 << k) - 1),
            View::High(k) => x >> (w - k),
            View::Reverse => x.reverse_bits() >> (64 - w),
            View::Byte(i) => (x >> (8 * i)) & 0xff,
            View::Halves | View::Fold(_) => x,
        }
    }

    /// How many source words make one emitted word of `fold=K`.
    /// The source words behind `view_words` words of the view when they are a whole number
    /// of source words with nothing left over (`halves`: an even number), else `None`.
    pub fn source_words_for(&self, view_words: u64) -> Option<u64> {
        match self.view {
            View::Halves => view_words.is_multiple_of(2).then_some(view_words / 2),
            View::Fold(k) => view_words.checked_mul(self.per_fold(k) as u64),
            _ => Some(view_words),
        }
    }

    fn per_fold(&self, k: u32) -> usize {
        (self.out_bits / k) as usize
    }
}

impl<G: Generator> Generator for ViewGenerator<G> {
    fn name(&self) -> String {
        format!("{}@{}", self.view, self.inner.name())
    }
    fn bits(&self) -> u32 {
        self.out_bits
    }
    fn range(&self) -> (u64, u64) {
        let max = if self.out_bits == 64 {
            u64::MAX
        } else {
            (1u64 << self.out_bits) - 1
        };
        (0, max)
    }
    fn uniform_map(&self) -> UniformMap {
        UniformMap::TopBits {
            bits: self.out_bits,
        }
    }

    fn next_word(&mut self) -> Option<u64> {
        let mut one = [0u64; 1];
        (self.fill_words(&mut one) == 1).then_some(one[0])
    }

    fn fill_words(&mut self, out: &mut [u64]) -> usize {
        match self.view {
            View::Halves => {
                let mut done = 0;
                if let Some(h) = self.pending.take()
                    && let Some(slot) = out.first_mut()
                {
                    *slot = h;
                    done = 1;
                }
                while done < out.len() {
                    let want = (out.len() - done).div_ceil(2).min(BATCH);
                    self.buf.resize(want, 0);
                    let got = self.inner.fill_words(&mut self.buf[..want]);
                    self.source_words += got as u64;
                    for &x in &self.buf[..got] {
                        let (lo, hi) = (x & 0xffff_ffff, x >> 32);
                        out[done] = lo;
                        done += 1;
                        if done < out.len() {
                            out[done] = hi;
                            done += 1;
                        } else {
                            self.pending = Some(hi);
                        }
                    }
                    if got < want {
                        break;
                    }
                }
                done
            }
            View::Fold(k) => {
                let per = self.per_fold(k);
                let mask = (1u64 << k) - 1;
                let mut done = 0;
                while done < out.len() {
                    let words = ((out.len() - done) * per).min(BATCH.max(per) / per * per);
                    self.buf.resize(words, 0);
                    let got = self.inner.fill_words(&mut self.buf[..words]);
                    self.source_words += got as u64;
                    for chunk in self.buf[..got].chunks_exact(per) {
                        let mut v = 0u64;
                        for &x in chunk {
                            v = (v << k) | (x & mask);
                        }
                        out[done] = v;
                        done += 1;
                    }
                    if got < words {
                        break;
                    }
                }
                done
            }
            view => {
                let w = self.w;
                let got = self.inner.fill_words(out);
                self.source_words += got as u64;
                for x in &mut out[..got] {
                    *x = Self::map(view, w, *x);
                }
                got
            }
        }
    }

    fn words_read(&self) -> Option<u64> {
        self.inner.words_read()
    }
    fn is_finite(&self) -> bool {
        self.inner.is_finite()
    }
    fn take_error(&mut self) -> Option<Error> {
        self.inner.take_error()
    }
    fn close(&mut self) -> Option<Error> {
        self.inner.close()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A counter source of a given width: words 1, 2, 3, … (mod 2^w).
    struct Count {
        next: u64,
        w: u32,
    }
    impl Generator for Count {
        fn name(&self) -> String {
            "count".into()
        }
        fn bits(&self) -> u32 {
            self.w
        }
        fn range(&self) -> (u64, u64) {
            (0, u64::MAX >> (64 - self.w))
        }
        fn uniform_map(&self) -> UniformMap {
            UniformMap::TopBits { bits: self.w }
        }
        fn next_word(&mut self) -> Option<u64> {
            let x = self.next;
            self.next = self.next.wrapping_add(0x0123_4567_89ab_cdef) & (u64::MAX >> (64 - self.w));
            Some(x)
        }
    }

    fn words(view: &str, w: u32, n: usize) -> Vec<u64> {
        let v = View::parse(view).unwrap().unwrap();
        let mut g = ViewGenerator::new(v, Box::new(Count { next: 1, w })).unwrap();
        let mut out = vec![0; n];
        assert_eq!(g.fill_words(&mut out), n);
        out
    }

    fn source(w: u32, n: usize) -> Vec<u64> {
        let mut c = Count { next: 1, w };
        (0..n).map(|_| c.next_word().unwrap()).collect()
    }

    #[test]
    fn each_view_is_its_definition() {
        let src = source(64, 200);
        assert_eq!(
            words("low=1", 64, 5),
            src[..5].iter().map(|x| x & 1).collect::<Vec<_>>()
        );
        assert_eq!(
            words("high=8", 64, 5),
            src[..5].iter().map(|x| x >> 56).collect::<Vec<_>>()
        );
        assert_eq!(
            words("rev", 64, 3),
            src[..3]
                .iter()
                .map(|x| x.reverse_bits())
                .collect::<Vec<_>>()
        );
        assert_eq!(
            words("byte=2", 64, 3),
            src[..3]
                .iter()
                .map(|x| (x >> 16) & 0xff)
                .collect::<Vec<_>>()
        );
        let h = words("halves", 64, 5);
        assert_eq!(
            h,
            [
                src[0] & 0xffff_ffff,
                src[0] >> 32,
                src[1] & 0xffff_ffff,
                src[1] >> 32,
                src[2] & 0xffff_ffff
            ]
        );
        // fold=1 of 64-bit words: 32 low bits per 32-bit word, the first at the top.
        let f = words("fold=1", 64, 2);
        let want: u64 = src[..32].iter().fold(0, |v, x| (v << 1) | (x & 1));
        assert_eq!(f[0], want);
        let want: u64 = src[32..64].iter().fold(0, |v, x| (v << 1) | (x & 1));
        assert_eq!(f[1], want);
        // fold=8 of 32-bit words: four low bytes per 32-bit word.
        let s32 = source(32, 8);
        let f = words("fold=8", 32, 2);
        assert_eq!(f[0], s32[..4].iter().fold(0, |v, x| (v << 8) | (x & 0xff)));
        // rev within 31 bits.
        let s31 = source(31, 2);
        assert_eq!(words("rev", 31, 1)[0], s31[0].reverse_bits() >> 33);
    }

    #[test]
    fn halves_split_across_batches_keep_order() {
        let v = View::Halves;
        let mut g = ViewGenerator::new(v, Box::new(Count { next: 1, w: 64 })).unwrap();
        let mut a = vec![0; 3];
        let mut b = vec![0; 3];
        g.fill_words(&mut a);
        g.fill_words(&mut b);
        let whole = words("halves", 64, 6);
        assert_eq!([a, b].concat(), whole);
    }

    #[test]
    fn bad_views_are_refused_with_reasons() {
        assert!(View::parse("lowish=3").is_none());
        assert!(View::parse("mt19937").is_none());
        for bad in [
            "low", "low=0", "low=x", "fold=3", "fold=32", "rev=2", "byte=8",
        ] {
            assert!(View::parse(bad).unwrap().is_err(), "{bad}");
        }
        let e = |view: View, w: u32| {
            ViewGenerator::new(view, Box::new(Count { next: 1, w }))
                .err()
                .unwrap()
                .to_string()
        };
        assert!(e(View::Halves, 32).contains("64-bit"));
        assert!(e(View::Low(32), 32).contains("fewer"));
        assert!(e(View::Byte(3), 31).contains("at least 32"));
    }
}
