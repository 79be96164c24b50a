//! Which bits of a word a check uses: [`Bits`], the one bit selection of every check that
//! looks at bits (frequency, serial, the classical tests, KS, collision, birthday spacings,
//! matrix rank, linear complexity), and [`KeyStream`], words delivered through it.
//!
//! **Keys.** A selection drops the `r` leading bits of a word's *declared width* and reads the
//! rest as a fixed-point number, the *key*: key / 2^key_bits = u_r = frac(2^r·u) for the
//! word's uniform u (TestU01's convention for r). How the word is read depends on the
//! generator's [`UniformMap`]:
//!
//! * *Integer bits* — the top-bits map (w-bit words, u = x/2^w) or a power-of-two LCG modulus
//!   m = 2^w ≤ 2^64: key = (x << r) mod 2^w, key_bits = w. Exact, the word's own bits, also for
//!   w > 53 where the uniform keeps only 53.
//! * *Bits of the quotient* — any other modulus (MINSTD, m = 2^31 − 1): key =
//!   ⌊frac(2^r·u)·2^53⌋, key_bits = 53, with u the generator's uniform in double precision (the
//!   correctly rounded x/m for m ≤ 2^53; ⌊x·2^53/m⌋·2^−53 above). Scaling by powers of two and
//!   taking the fraction are exact in double precision, so the key is exactly u's bits after
//!   the first r.
//!
//! **Values.** s bits after r are the top s bits of the key, ⌊u_r·2^s⌋ = ⌊u·2^(r+s)⌋ mod 2^s
//! ([`Bits::pick`]) — for integer bits simply bits w−r−1 … w−r−s of the word. A value in
//! {0, …, d − 1} for any d is ⌊key·d / 2^key_bits⌋ ([`Bits::digit`]: exact for d a power of
//! two, otherwise a relative bias ≤ d/2^(w−r) per value), a uniform the key scaled
//! ([`Bits::uniform`], exact up to 53 bits).
//!
//! **Which selections are allowed.** Only the declared width is used: MINSTD has 31 bits, and
//! testing a 32nd would be a harness bug, not a finding (low bits of power-of-two LCGs are
//! poor — bit k has period 2^(k+1) — and r close to w tests exactly those). Two constructors
//! keep the two limits the checks have always had; they differ only for moduli that are not
//! powers of two, and keeping both keeps every result unchanged:
//!
//! * [`Bits::fraction`] — frequency, serial, gap, poker, coupon, max-of-t, permutation and KS,
//!   for a test needing d distinct values. The width w is the power of two's exponent, else the
//!   declared width (at most 64). Not applicable (a reason to skip) when r ≥ w, when
//!   d > 2^(w−r), or, for the bits of the quotient, when w − r > 53 (more bits than a double
//!   holds: a 61-bit modulus needs r ≥ 8).
//! * [`Bits::field`] — collision, birthday spacings, matrix rank, linear complexity: s bits
//!   (1 ≤ s ≤ 64) after r, within [`Bits::field_width`]: the power of two's exponent; for
//!   another modulus m ≤ 2^53 the declared width (⌈log2 m⌉ for an LCG, at most 53); for a
//!   modulus above 2^53 that is not a power of two, the 53 bits of u whatever r is — r + s ≤ 53
//!   there. An error when r + s exceeds it.
//!
//! The report line saying which bits were used ([`Bits::describe`], [`Bits::describe_field`])
//! keeps each convention's wording.
//!
//! Reference: L'Ecuyer & Simard, TestU01 (2007), the (r, s) conventions of `sknuth`,
//! `smultin` and `smarsa`.

use crate::generator::{BATCH, Generator, UniformMap};
use crate::outcome::Outcome;
use crate::{Error, Result};

/// Distinct values a check needs when it treats n words as continuous uniforms (KS against
/// the continuous law, a warp's chart): a grid of spacing h = 1/values moves a KS statistic
/// by at most h; at values = 64·√n that is 1/(64√n), 3 % of D's null spread (~0.5/√n), and
/// it moves ln p by at most 4n·D·h ≈ 0.15 at the 1e-10 band (a factor 1.16 in p), so the
/// continuous null law still holds. With fewer values the grid and its ties fail a good
/// generator's few-bit views (`low=8@xoroshiro128+`: ks-uniform p = 1e-9 before this bound).
pub fn continuous_values(n: u64) -> u64 {
    ((n as f64).sqrt().ceil() as u64)
        .saturating_mul(64)
        .max(1 << 8)
}

/// A bit selection: r leading bits of the declared width dropped, the rest a key of
/// `key_bits` bits, values of `s` bits taken from its top (see the module docs for the rules).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bits {
    kind: Kind,
    /// Bits of a key: w for integer bits, 53 for the bits of the quotient.
    pub key_bits: u32,
    /// The width the selection is made in: for [`Bits::fraction`] the generator's declared
    /// width w (the power of two's exponent), for [`Bits::field`] [`Bits::field_width`].
    pub width: u32,
    /// Leading bits dropped.
    pub r: u32,
    /// Bits of a value from [`Bits::pick`]: s for [`Bits::field`], the whole key
    /// (`key_bits`) for [`Bits::fraction`].
    pub s: u32,
    /// 2^−min(key_bits, 53): the weight of a key's last kept bit.
    unit: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// key = (x << r) mod 2^w: integer bits.
    Shift { mask: u64 },
    /// key = ⌊frac(2^r·map(x))·2^53⌋: bits of the quotient.
    Float { map: UniformMap, scale: f64 },
}

/// The exponent w of a power-of-two map (top bits of a w-bit word, or m = 2^w ≤ 2^64).
fn power_of_two_width(map: UniformMap) -> Option<u32> {
    match map {
        UniformMap::TopBits { bits } => Some(bits),
        UniformMap::Modulus { m } if m.is_power_of_two() && m <= 1u128 << 64 => {
            Some(m.trailing_zeros())
        }
        UniformMap::Modulus { .. } => None,
    }
}

/// The key (x << r) mod 2^w of integer bits (`mask` = 2^w − 1).
#[inline(always)]
fn integer_key(mask: u64, r: u32, x: u64) -> u64 {
    (x << r) & mask
}

/// The key ⌊frac(2^r·u)·2^53⌋ of the bits of the quotient u = map(x) (`scale` = 2^r): every
/// operation is exact in double precision.
#[inline(always)]
fn quotient_key(map: UniformMap, scale: f64, x: u64) -> u64 {
    const TWO53: f64 = (1u64 << 53) as f64;
    let v = map.map(x) * scale;
    ((v - v.floor()) * TWO53) as u64
}

impl Bits {
    /// Integer bits of a w-bit word.
    fn integer(w: u32, width: u32, r: u32, s: Option<u32>) -> Bits {
        Bits {
            kind: Kind::Shift {
                mask: if w >= 64 { u64::MAX } else { (1u64 << w) - 1 },
            },
            key_bits: w,
            width,
            r,
            s: s.unwrap_or(w),
            unit: 2f64.powi(-(w.min(53) as i32)),
        }
    }

    /// Bits of the quotient u = map(x).
    fn quotient(map: UniformMap, width: u32, r: u32, s: Option<u32>) -> Bits {
        Bits {
            kind: Kind::Float {
                map,
                scale: 2f64.powi(r as i32),
            },
            key_bits: 53,
            width,
            r,
            s: s.unwrap_or(53),
            unit: 2f64.powi(-53),
        }
    }

    /// The selection of TestU01's uniformity tests for generator `g`: `r` leading bits
    /// dropped, for a test that needs `values` distinct values (d); [`Bits::pick`] gives the
    /// whole key. `Err(reason)`: not applicable (too few bits left), for
    /// [`Outcome::skipped`].
    pub fn fraction(g: &dyn Generator, r: u64, values: u64) -> std::result::Result<Bits, String> {
        let map = g.uniform_map();
        let pow2 = power_of_two_width(map);
        let width = pow2.unwrap_or(g.bits()).min(64);
        if r >= width as u64 {
            return Err(format!(
                "r = {r} drops every bit of the generator's {width}-bit words"
            ));
        }
        let r = r as u32;
        let left = width - r;
        if left < 64 && values > 1u64 << left {
            return Err(format!(
                "needs {values} distinct values but only {left} bits are left after dropping \
                 r = {r} of the generator's {width} bits"
            ));
        }
        match pow2 {
            Some(w) => Ok(Bits::integer(w, w, r, None)),
            None if left > 53 => Err(format!(
                "a {width}-bit non-power-of-two modulus with r = {r} leaves more bits than a \
                 double holds"
            )),
            None => Ok(Bits::quotient(map, width, r, None)),
        }
    }

    /// The width [`Bits::field`] selects in: the power of two's exponent; the declared width
    /// (at most 53) for another modulus m ≤ 2^53; 53 for a larger modulus that is not a power
    /// of two.
    pub fn field_width(g: &dyn Generator) -> u32 {
        let map = g.uniform_map();
        match (power_of_two_width(map), map) {
            (Some(w), _) => w,
            (None, UniformMap::Modulus { m }) if m <= 1 << 53 => g.bits().min(53),
            (None, _) => 53,
        }
    }

    /// `s` bits after the `r` leading ones of each word of `g` (TestU01's (r, s)); errors
    /// when s is 0 or above 64, or r + s exceeds [`Bits::field_width`]. `what` names the
    /// check in the error.
    pub fn field(g: &dyn Generator, r: u32, s: u32, what: &str) -> Result<Bits> {
        if s == 0 || s > 64 {
            return Err(Error::invalid(
                format!("{what}: bits per word"),
                format!("must be 1..=64, got {s}"),
            ));
        }
        let map = g.uniform_map();
        let width = Bits::field_width(g);
        if r + s > width {
            return Err(Error::invalid(
                format!("{what}: r + bits"),
                format!(
                    "r = {r} plus {s} bits exceeds the {width} usable bits of `{}`",
                    g.name()
                ),
            ));
        }
        Ok(match power_of_two_width(map) {
            Some(w) => Bits::integer(w, width, r, Some(s)),
            None => Bits::quotient(map, width, r, Some(s)),
        })
    }

    /// True when keys are the word's integer bits (a power-of-two map), false for the bits
    /// of the quotient u = x/m: the key of integer bits keeps its r low bits zero, so its
    /// value is `key >> r`, of w − r bits.
    pub fn integer_bits(&self) -> bool {
        matches!(self.kind, Kind::Shift { .. })
    }

    /// The s-bit value of one word: the top s bits of its key.
    #[inline]
    pub fn pick(&self, x: u64) -> u64 {
        let shift = self.key_bits - self.s;
        match self.kind {
            Kind::Shift { mask } => integer_key(mask, self.r, x) >> shift,
            Kind::Float { map, scale } => quotient_key(map, scale, x) >> shift,
        }
    }

    /// [`Bits::pick`] over a batch (`out` at least as long as `words`; the kind of map is
    /// matched once per batch).
    pub fn pick_into(&self, words: &[u64], out: &mut [u64]) {
        let (r, shift) = (self.r, self.key_bits - self.s);
        let out = &mut out[..words.len()];
        match self.kind {
            Kind::Shift { mask } => {
                for (o, &x) in out.iter_mut().zip(words) {
                    *o = integer_key(mask, r, x) >> shift;
                }
            }
            Kind::Float { map, scale } => {
                for (o, &x) in out.iter_mut().zip(words) {
                    *o = quotient_key(map, scale, x) >> shift;
                }
            }
        }
    }

    /// The value ⌊u_r·d⌋ ∈ {0, …, d − 1} of a key.
    #[inline(always)]
    pub fn digit(&self, key: u64, d: u64) -> u64 {
        ((key as u128 * d as u128) >> self.key_bits) as u64
    }

    /// The uniform u_r ∈ [0, 1) of a key (exact for keys of ≤ 53 bits; wider keys keep their
    /// top 53).
    #[inline(always)]
    pub fn uniform(&self, key: u64) -> f64 {
        if self.key_bits <= 53 {
            key as f64 * self.unit
        } else {
            (key >> (self.key_bits - 53)) as f64 * self.unit
        }
    }

    /// Which bits give `d` values, for the report (the wording of [`Bits::fraction`]'s
    /// checks).
    pub fn describe(&self, d: u64) -> String {
        let what = match self.kind {
            Kind::Shift { .. } => "integer bits",
            Kind::Float { .. } => "bits of u = x/m",
        };
        if d.is_power_of_two() && d > 1 {
            let s = d.trailing_zeros();
            format!(
                "{what} {}..{} (0 = least significant) of the {}-bit word",
                self.width.saturating_sub(self.r + s),
                self.width - self.r - 1,
                self.width
            )
        } else {
            format!(
                "⌊frac(2^{}·u)·{d}⌋ from the {}-bit word ({what})",
                self.r, self.width
            )
        }
    }

    /// Which bits [`Bits::pick`] takes, for the report (the wording of [`Bits::field`]'s
    /// checks).
    pub fn describe_field(&self) -> String {
        match self.kind {
            Kind::Shift { .. } => {
                let shift = self.width - self.r - self.s;
                format!(
                    "word bits {}..={} (counted from bit 0), after dropping {} leading bits",
                    shift,
                    shift + self.s - 1,
                    self.r
                )
            }
            Kind::Float { .. } => format!(
                "⌊u·2^{}⌋ mod 2^{} of the uniform u = x/m",
                self.r + self.s,
                self.s
            ),
        }
    }
}

/// [`Bits::field`], or the *skipped* outcome of a check that asks for bits the generator
/// does not have (e.g. a profile's `r = 20, d = 2^16` on 32-bit words).
pub fn field_or_skip(
    g: &dyn Generator,
    r: u32,
    s: u32,
    what: &str,
) -> std::result::Result<Bits, Box<Outcome>> {
    Bits::field(g, r, s, what)
        .map_err(|e| Box::new(Outcome::skipped(format!("not applicable: {e}"))))
}

/// Words of a generator delivered as values of a selection ([`Bits::pick`]; keys, for
/// [`Bits::fraction`]), batch by batch, counting what was drawn.
pub struct KeyStream<'a> {
    g: &'a mut dyn Generator,
    keys: Bits,
    words: Vec<u64>,
    out: Vec<u64>,
    drawn: u64,
}

impl<'a> KeyStream<'a> {
    /// A stream of keys from `g`.
    pub fn new(g: &'a mut dyn Generator, keys: Bits) -> Self {
        KeyStream {
            g,
            keys,
            words: vec![0; BATCH],
            out: vec![0; BATCH],
            drawn: 0,
        }
    }

    /// Up to `want` keys (at most [`BATCH`]); fewer only when a finite stream ended. A stream
    /// error is returned as `Err`.
    pub fn next(&mut self, want: u64) -> Result<&[u64]> {
        let want = want.min(BATCH as u64) as usize;
        let got = self.g.fill_words(&mut self.words[..want]);
        self.drawn += got as u64;
        if got < want
            && let Some(e) = self.g.take_error()
        {
            return Err(e);
        }
        self.keys
            .pick_into(&self.words[..got], &mut self.out[..got]);
        Ok(&self.out[..got])
    }

    /// Words drawn so far.
    pub fn drawn(&self) -> u64 {
        self.drawn
    }

    /// The selection.
    pub fn keys(&self) -> Bits {
        self.keys
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generator::Seed;
    use crate::spec::GeneratorSpec;

    fn generator(spec: &str) -> Box<dyn Generator> {
        GeneratorSpec::parse(spec)
            .unwrap()
            .build(Seed::Exact(12345))
            .unwrap()
    }

    /// Words of `g` and a few at the ends of its range.
    fn words(g: &mut dyn Generator) -> Vec<u64> {
        let (lo, hi) = g.range();
        let mut w = vec![0; 2000];
        g.fill_words(&mut w);
        w.extend([lo, lo + 1, hi / 2, hi - 1, hi]);
        w
    }

    #[test]
    fn field_values_are_the_bits_after_r() {
        // The s bits after r, computed directly from the word or its uniform (the definition),
        // for every (r, s) a field allows: integer bits, the quotient of a modulus ≤ 2^53, and
        // one above 2^53.
        for spec in [
            "minstd",
            "randu",
            "mt19937",
            "mt19937-64",
            "lcg:m=2^61-1,a=437799614237992725,c=0",
            "lcg:m=2^64,a=6364136223846793005,c=1442695040888963407",
        ] {
            let mut g = generator(spec);
            let words = words(g.as_mut());
            let map = g.uniform_map();
            let width = Bits::field_width(g.as_ref());
            for r in 0..width {
                for s in 1..=(width - r) {
                    let b = Bits::field(g.as_ref(), r, s, "t").unwrap();
                    let mask = if s == 64 { u64::MAX } else { (1u64 << s) - 1 };
                    let scale = 2f64.powi((r + s) as i32);
                    let mut batch = vec![0; words.len()];
                    b.pick_into(&words, &mut batch);
                    for (&x, &v) in words.iter().zip(&batch) {
                        let want = match power_of_two_width(map) {
                            Some(w) => (x >> (w - r - s)) & mask,
                            None => (map.map(x) * scale) as u64 & mask,
                        };
                        assert_eq!(v, want, "{spec} r={r} s={s} x={x}");
                        assert_eq!(b.pick(x), want);
                    }
                }
                assert!(Bits::field(g.as_ref(), r, width - r + 1, "t").is_err());
            }
        }
    }

    #[test]
    fn fraction_keys_are_u_r() {
        // A key is u_r = frac(2^r·u) in key_bits bits — the word's bits after r (integer
        // bits) or the uniform's — its digits are ⌊u_r·d⌋, its uniform u_r to 53 bits
        // (truncated).
        for spec in [
            "minstd",
            "mt19937-64",
            "lcg:m=2^61-1,a=437799614237992725,c=0",
        ] {
            let mut g = generator(spec);
            let words = words(g.as_mut());
            let map = g.uniform_map();
            for r in [0u64, 1, 5, 8, 17, 23] {
                let Ok(b) = Bits::fraction(g.as_ref(), r, 1 << 8) else {
                    // Only the 61-bit modulus below r = 8 (more bits than a double holds).
                    assert!(spec.starts_with("lcg") && r < 8, "{spec} r={r}");
                    continue;
                };
                let mut keys = vec![0; words.len()];
                b.pick_into(&words, &mut keys);
                for (&x, &k) in words.iter().zip(&keys) {
                    let (digit, kept) = match power_of_two_width(map) {
                        // The word's bits after r: the top 8 are the digit, the top 53 the
                        // uniform.
                        Some(w) => {
                            let key = (x << r) & (u64::MAX >> (64 - w));
                            let top = |b: u32| (key >> (w - b)) as f64 * 2f64.powi(-(b as i32));
                            (key >> (w - 8), top(w.min(53)))
                        }
                        // The uniform's bits after r: u_r to 53 bits, truncated.
                        None => {
                            let v = map.map(x) * 2f64.powi(r as i32);
                            let u_r = v - v.floor();
                            let kept = (u_r * 2f64.powi(53)) as u64 as f64 * 2f64.powi(-53);
                            ((u_r * 256.0) as u64, kept)
                        }
                    };
                    assert_eq!(b.digit(k, 256), digit, "{spec} r={r} x={x}");
                    assert_eq!(b.uniform(k), kept, "{spec} r={r} x={x}");
                }
            }
        }
        let g = generator("minstd");
        assert!(Bits::fraction(g.as_ref(), 31, 2).is_err());
        assert!(Bits::fraction(g.as_ref(), 24, 1 << 8).is_err());
        assert!(Bits::fraction(g.as_ref(), 23, 1 << 8).is_ok());
    }
}
