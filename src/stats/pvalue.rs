//! p-values that keep their dynamic range, and the verdict bands.
//!
//! A p-value is stored as the pair (ln p, ln(1 − p)), so both tails stay exact far beyond
//! what an `f64` p can show: p = 1e-5000 has ln p ≈ −11513 and p = 1 − 1e-20 has
//! ln(1 − p) ≈ −46. Both tails matter for a generator test: p near 1 means the sample was
//! *too* regular, which is as damning as p near 0 (TestU01 reports both).
//!
//! For a discrete statistic the two stored tails are the two one-sided p-values
//! P(K ≥ k) and P(K ≤ k), which add up to 1 + P(K = k) (see `stats::discrete`); everything
//! here judges and adjusts the smaller of the two stored tails, so it is right for both kinds.
//! Such a value is built by [`PValue::from_discrete_tails`] and remembers it: serialized,
//! a continuous p-value is `{p, log10_p, log10_one_minus_p}` and a discrete one
//! `{p, log10_p, log10_p_lower}` (p = P(K ≥ k), `log10_p_lower` = log10 P(K ≤ k)), so
//! every field means what its name says — the lower tail of a count is not 1 − p.
//! An adjusted value ([`sidak`], [`holm`]) is a plain pair (t, 1 − t) again.
//!
//! # Family-wise control over a run
//! A run makes m checks; with per-check bands, some check fails by chance far more often than
//! 1e-10. [`sidak`] and [`holm`] adjust p-values for m comparisons. Both act on the *smaller
//! tail* t = min(p, 1 − p) of each p-value (the one the verdict is judged on) and keep its
//! side: a too-small p stays on the p side, a too-regular one (1 − p small) on the other; the
//! opposite tail becomes the complement of the adjusted one. So a two-sided p-value is
//! adjusted as min(p, 1−p) with its side kept; [`PValue::two_sided`] gives 2·min(p, 1−p)
//! for display.
//!
//! Accuracy: the constructors lose nothing beyond the rounding of their inputs; converting
//! between the two logs uses `ln_1p`/`exp_m1`, accurate to a few ulp everywhere.

use crate::error::{Error, Result};
use crate::stats::kernels::ln_one_minus_exp;
use serde::{Deserialize, Serialize, Serializer};

/// A p-value with full dynamic range in both tails.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PValue {
    ln_p: f64,
    ln_q: f64,
    /// `ln_q` is ln P(K ≤ k) of a discrete statistic (with its atom), not ln(1 − p).
    discrete: bool,
}

impl PValue {
    /// From a plain probability `p` in [0, 1] (values outside are clamped).
    pub fn from_p(p: f64) -> Self {
        let p = if p.is_nan() { 0.5 } else { p.clamp(0.0, 1.0) };
        PValue {
            ln_p: p.ln(),
            ln_q: (-p).ln_1p(),
            discrete: false,
        }
    }

    /// From both tails when each was computed directly: `ln_p` = ln P(upper tail),
    /// `ln_q` = ln P(lower tail). Keeps whichever is more accurate for each side.
    pub fn from_ln_tails(ln_p: f64, ln_q: f64) -> Self {
        PValue {
            ln_p: ln_p.min(0.0),
            ln_q: ln_q.min(0.0),
            discrete: false,
        }
    }

    /// The two one-sided p-values of a discrete statistic (or any whose two tails both
    /// include an atom): `ln_upper` = ln P(K ≥ k) is the p, `ln_lower` = ln P(K ≤ k). They
    /// add up to more than 1; the value is judged on the smaller and serialized with
    /// `log10_p_lower` instead of `log10_one_minus_p` (module docs).
    pub fn from_discrete_tails(ln_upper: f64, ln_lower: f64) -> Self {
        PValue {
            discrete: true,
            ..PValue::from_ln_tails(ln_upper, ln_lower)
        }
    }

    /// True when built from the two overlapping tails of a discrete statistic, so that
    /// [`Self::ln_one_minus_p`] is ln P(K ≤ k) rather than ln(1 − p).
    pub fn is_discrete(&self) -> bool {
        self.discrete
    }

    /// From ln p alone (for example a far upper tail computed in log space).
    pub fn from_ln_p(ln_p: f64) -> Self {
        let ln_p = ln_p.min(0.0);
        PValue {
            ln_p,
            ln_q: ln_one_minus_exp(ln_p),
            discrete: false,
        }
    }

    /// From ln(1 − p) alone (a p-value that is the complement of a tiny lower tail).
    pub fn from_ln_q(ln_q: f64) -> Self {
        let q = PValue::from_ln_p(ln_q);
        PValue {
            ln_p: q.ln_q,
            ln_q: q.ln_p,
            discrete: false,
        }
    }

    /// The p-value as an `f64` (underflows to 0 below about 1e-308; use [`Self::log10_p`]).
    pub fn p(&self) -> f64 {
        self.ln_p.exp()
    }

    /// 1 − p as an `f64`, accurate when p is close to 1 (for a discrete value, the lower
    /// tail P(K ≤ k); see [`Self::is_discrete`]).
    pub fn one_minus_p(&self) -> f64 {
        self.ln_q.exp()
    }

    /// ln p.
    pub fn ln_p(&self) -> f64 {
        self.ln_p
    }

    /// ln(1 − p) (for a discrete value, ln P(K ≤ k); see [`Self::is_discrete`]).
    pub fn ln_one_minus_p(&self) -> f64 {
        self.ln_q
    }

    /// log10 p (finite for every p > 0, however small).
    pub fn log10_p(&self) -> f64 {
        self.ln_p / std::f64::consts::LN_10
    }

    /// log10(1 − p) (for a discrete value, log10 P(K ≤ k); see [`Self::is_discrete`]).
    pub fn log10_one_minus_p(&self) -> f64 {
        self.ln_q / std::f64::consts::LN_10
    }

    /// The smaller of the two tails, min(p, 1 − p), as ln: how extreme the value is on
    /// either side.
    pub fn ln_min_tail(&self) -> f64 {
        self.ln_p.min(self.ln_q)
    }

    /// The two-sided p-value 2·min(p, 1 − p), capped at 1 (as an `f64`; see
    /// [`Self::ln_two_sided`] for its logarithm).
    pub fn two_sided(&self) -> f64 {
        self.ln_two_sided().exp()
    }

    /// ln of the two-sided p-value 2·min(p, 1 − p), capped at 0.
    pub fn ln_two_sided(&self) -> f64 {
        (self.ln_min_tail() + std::f64::consts::LN_2).min(0.0)
    }

    /// True when the smaller tail is the upper one (p ≤ 1 − p): the statistic is too large.
    pub fn low_p_side(&self) -> bool {
        self.ln_p <= self.ln_q
    }

    /// The same side as `self`, with the smaller tail replaced by `ln_t` (capped at ln ½ so
    /// it stays the smaller one) and the other tail its complement.
    fn with_min_tail(&self, ln_t: f64) -> PValue {
        let ln_t = ln_t.min(-std::f64::consts::LN_2);
        let other = ln_one_minus_exp(ln_t);
        if self.low_p_side() {
            PValue {
                ln_p: ln_t,
                ln_q: other,
                discrete: false,
            }
        } else {
            PValue {
                ln_p: other,
                ln_q: ln_t,
                discrete: false,
            }
        }
    }
}

/// Šidák's adjustment of one p-value for m independent comparisons: the smaller tail t
/// becomes 1 − (1 − t)^m, computed as `ln(1 − exp(m·ln_1p(−t)))` so that t = 1e-300 or
/// m = 10^9 lose nothing (see the module docs for the sides). m ≤ 1 leaves it unchanged.
/// Adjusted tails are capped at ½ (a p-value that is not extreme on either side after
/// adjustment is simply unremarkable).
pub fn sidak(p: &PValue, m: usize) -> PValue {
    if m <= 1 {
        return *p;
    }
    let t = p.ln_min_tail();
    if t < -700.0 {
        // e^t is (nearly) subnormal: 1 − (1 − t)^m = m·t·(1 + O(m·t)) with m·t < 1e-285, so
        // ln m + ln t is exact to rounding, and stays finite however small t is.
        return p.with_min_tail((m as f64).ln() + t);
    }
    let ln_1mt = (-t.exp()).ln_1p();
    p.with_min_tail(ln_one_minus_exp(m as f64 * ln_1mt))
}

/// Holm's step-down adjustment of a family of p-values (controls the family-wise error rate
/// under any dependence). With the smaller tails sorted t₍₁₎ ≤ … ≤ t₍ₘ₎, the adjusted tail of
/// the i-th is `max_{j ≤ i} min(½, (m − j + 1)·t₍ⱼ₎)` — monotone in the order of the raw tails.
/// Computed in logs; returned in the input order, each on its own side (module docs).
pub fn holm(ps: &[PValue]) -> Vec<PValue> {
    let m = ps.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| ps[a].ln_min_tail().total_cmp(&ps[b].ln_min_tail()));
    let mut out = ps.to_vec();
    let mut running = f64::NEG_INFINITY;
    for (j, &i) in order.iter().enumerate() {
        let adj = ((m - j) as f64).ln() + ps[i].ln_min_tail();
        running = running.max(adj).min(-std::f64::consts::LN_2);
        out[i] = ps[i].with_min_tail(running);
    }
    out
}

/// A p-value as JSON: the upper tail p as a number (0 when it underflows) and both tails'
/// base-10 logs, which keep their full range.
#[derive(Serialize, Deserialize, schemars::JsonSchema)]
#[schemars(rename = "PValue")]
struct PValueJson {
    /// The upper tail P(T ≥ t) (0 when it is below the smallest double).
    p: f64,
    /// log10 p (absent or null when p = 0 exactly).
    log10_p: Option<f64>,
    /// log10(1 − p) of a continuous statistic.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    log10_one_minus_p: Option<f64>,
    /// log10 P(K ≤ k) of a discrete statistic (its lower tail, atom included).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    log10_p_lower: Option<f64>,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl Serialize for PValue {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let other = finite(self.log10_one_minus_p());
        PValueJson {
            p: self.p(),
            log10_p: finite(self.log10_p()),
            log10_one_minus_p: if self.discrete { None } else { other },
            log10_p_lower: if self.discrete { other } else { None },
        }
        .serialize(s)
    }
}

/// The JSON Schema of a p-value is that of its serialized form.
impl schemars::JsonSchema for PValue {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "PValue".into()
    }
    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        PValueJson::json_schema(generator)
    }
}

/// The natural log whose serialized form was `log10` (and, when given, whose `exp` was
/// `value`): `log10 · ln 10` is within a few ulps of it, so the neighbours up to 4 ulps away
/// are tried for the one the serializer maps to exactly these numbers. A value read back
/// from a report therefore writes the same digits again (`merge` copies rows through it);
/// with none matching, the nearest product is taken (an error of at most a few ulps).
fn ln_of_log10(log10: f64, value: Option<f64>) -> f64 {
    let base = log10 * std::f64::consts::LN_10;
    let step = |x: f64, k: i64| -> f64 {
        if !x.is_finite() || x == 0.0 {
            return x;
        }
        // Adjacent doubles of one sign are adjacent integers of their bit patterns.
        f64::from_bits(x.to_bits().wrapping_add_signed(k))
    };
    let writes_back = |c: f64| c / std::f64::consts::LN_10 == log10;
    let candidates = [0, -1, 1, -2, 2, -3, 3, -4, 4].map(|k| step(base, k));
    candidates
        .iter()
        .copied()
        .find(|&c| writes_back(c) && value.is_none_or(|v| c.exp() == v))
        .or_else(|| candidates.iter().copied().find(|&c| writes_back(c)))
        .unwrap_or(base)
}

impl<'de> Deserialize<'de> for PValue {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let j = PValueJson::deserialize(d)?;
        let ln_p = j
            .log10_p
            .map(|l| ln_of_log10(l, Some(j.p)))
            .unwrap_or(j.p.ln());
        if let Some(lower) = j.log10_p_lower {
            return Ok(PValue::from_discrete_tails(ln_p, ln_of_log10(lower, None)));
        }
        let ln_q = j
            .log10_one_minus_p
            .map(|l| ln_of_log10(l, None))
            .unwrap_or((-j.p).ln_1p());
        Ok(PValue::from_ln_tails(ln_p, ln_q))
    }
}

/// Where a p-value falls.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Band {
    /// Inside [suspect, 1 − suspect].
    Pass,
    /// Outside the pass band but not beyond the fail threshold on either side.
    Suspect,
    /// Below `fail` or above 1 − `fail`.
    Fail,
}

/// Verdict thresholds, applied symmetrically to both tails (TestU01's anchors by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Bands {
    /// p below this (or above 1 − this) is suspect; default 1e-3.
    pub suspect: f64,
    /// p below this (or above 1 − this) fails; default 1e-10.
    pub fail: f64,
}

impl Default for Bands {
    fn default() -> Self {
        Bands {
            suspect: 1e-3,
            fail: 1e-10,
        }
    }
}

impl Bands {
    /// Bands with the given thresholds, applied to both tails; requires
    /// 0 < fail ≤ suspect < ½.
    pub fn new(suspect: f64, fail: f64) -> Result<Bands> {
        if !(fail > 0.0 && fail <= suspect && suspect < 0.5) {
            return Err(Error::invalid(
                "bands",
                format!("need 0 < fail ≤ suspect < 0.5, got suspect = {suspect}, fail = {fail}"),
            ));
        }
        Ok(Bands { suspect, fail })
    }

    /// The band `p` falls in, judged on both tails in log space.
    pub fn classify(&self, p: &PValue) -> Band {
        let t = p.ln_min_tail();
        if t < self.fail.ln() {
            Band::Fail
        } else if t < self.suspect.ln() {
            Band::Suspect
        } else {
            Band::Pass
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        a == b || ((a - b) / b).abs() <= tol
    }

    #[test]
    fn bands_are_validated_and_settable() {
        assert!(Bands::new(1e-3, 1e-10).is_ok());
        assert!(Bands::new(1e-3, 1e-2).is_err());
        assert!(Bands::new(0.5, 1e-3).is_err());
        assert!(Bands::new(1e-3, 0.0).is_err());
        assert!(Bands::new(f64::NAN, 1e-10).is_err());
        let b = Bands::new(0.01, 0.001).unwrap();
        assert_eq!(b.classify(&PValue::from_p(0.005)), Band::Suspect);
        assert_eq!(b.classify(&PValue::from_p(1.0 - 0.0005)), Band::Fail);
        assert_eq!(b.classify(&PValue::from_p(0.5)), Band::Pass);
    }

    #[test]
    fn discrete_tails_are_named_for_what_they_are() {
        // Poisson(1), k = 1: P(K ≥ 1) = 1 − e⁻¹, P(K ≤ 1) = 2e⁻¹; they add up to 1 + e⁻¹.
        let e = (-1.0f64).exp();
        let pv = PValue::from_discrete_tails((1.0 - e).ln(), (2.0 * e).ln());
        let j = serde_json::to_value(pv).unwrap();
        assert!(j.get("log10_one_minus_p").is_none(), "{j}");
        let lower = j["log10_p_lower"].as_f64().unwrap();
        assert!(close(lower, (2.0 * e).log10(), 1e-15));
        assert!(close(
            j["log10_p"].as_f64().unwrap(),
            (1.0 - e).log10(),
            1e-15
        ));
        let back: PValue = serde_json::from_value(j).unwrap();
        assert!(back.is_discrete() && close(back.one_minus_p(), 2.0 * e, 1e-15));
        // A continuous value keeps its fields; log10_one_minus_p is log10(1 − p).
        let j = serde_json::to_value(PValue::from_p(0.25)).unwrap();
        assert!(j.get("log10_p_lower").is_none());
        assert!(close(
            j["log10_one_minus_p"].as_f64().unwrap(),
            0.75f64.log10(),
            1e-15
        ));
        // Adjusted, a discrete value is a plain pair (t, 1 − t) again.
        let a = sidak(&pv, 3);
        assert!(!a.is_discrete());
        assert!(close(a.p() + a.one_minus_p(), 1.0, 1e-15));
    }

    #[test]
    fn two_sided() {
        assert!(close(PValue::from_p(0.01).two_sided(), 0.02, 1e-15));
        assert!(close(PValue::from_p(0.995).two_sided(), 0.01, 1e-12));
        assert!(close(PValue::from_p(0.7).two_sided(), 0.6, 1e-15));
        assert_eq!(PValue::from_p(0.5).two_sided(), 1.0);
        assert!(close(
            PValue::from_ln_p(-5000.0).ln_two_sided(),
            -5000.0 + std::f64::consts::LN_2,
            1e-15
        ));
    }

    #[test]
    fn sidak_values() {
        // 1 − (1 − 0.01)^10 = 0.0956179249911955… (by hand: 0.99^10 = 0.9043820750088045).
        let a = sidak(&PValue::from_p(0.01), 10);
        assert!(close(a.p(), 0.0956179249911955, 1e-14));
        // Small t: 1 − (1 − t)^m ≈ m·t with no loss at t = 1e-300, m = 10^9.
        let a = sidak(&PValue::from_ln_p(-690.0), 1_000_000_000);
        assert!(close(a.ln_p(), -690.0 + 1e9f64.ln(), 1e-15));
        // The side is kept: a too-regular p (1 − p = 1e-8) stays on the 1 − p side.
        let a = sidak(&PValue::from_ln_q((1e-8f64).ln()), 100);
        let want = -(100.0 * (-1e-8f64).ln_1p()).exp_m1();
        assert!(close(a.one_minus_p(), want, 1e-14));
        assert!(a.p() > 0.99);
        assert_eq!(sidak(&PValue::from_p(0.3), 1), PValue::from_p(0.3));
    }

    #[test]
    fn holm_values() {
        // Raw 0.01, 0.04, 0.03 (m = 3): sorted 0.01, 0.03, 0.04 → 0.03, 0.06, max(0.06, 0.04)
        // = 0.06, capped at ½ only when above it.
        let ps = [
            PValue::from_p(0.01),
            PValue::from_p(0.04),
            PValue::from_p(0.03),
        ];
        let h = holm(&ps);
        assert!(close(h[0].p(), 0.03, 1e-14));
        assert!(close(h[2].p(), 0.06, 1e-14));
        assert!(close(h[1].p(), 0.06, 1e-14));
        // A too-regular one keeps its side; an adjusted tail above ½ caps at ½.
        let ps = [PValue::from_ln_q((1e-12f64).ln()), PValue::from_p(0.4)];
        let h = holm(&ps);
        assert!(close(h[0].one_minus_p(), 2e-12, 1e-12));
        assert!(close(h[1].p(), 0.4, 1e-15));
        let h = holm(&[PValue::from_p(0.3), PValue::from_p(0.3)]);
        assert!(close(h[0].p(), 0.5, 1e-15) && close(h[1].p(), 0.5, 1e-15));
        assert!(holm(&[]).is_empty());
    }

    #[test]
    fn a_value_read_back_writes_the_same_numbers() {
        // Logs spread over the whole range, both kinds: serialize, read, serialize again.
        let mut x = 0x2545_f491_4f6c_dd1du64;
        for i in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let u = (x >> 11) as f64 / (1u64 << 53) as f64;
            let ln_p = -(u * 50.0).exp2() * 1e-3;
            let ln_q = ln_one_minus_exp(ln_p);
            let v = if i % 2 == 0 {
                PValue::from_ln_tails(ln_p, ln_q)
            } else {
                PValue::from_discrete_tails(ln_p, ln_q * 0.5)
            };
            let once = serde_json::to_string(&v).unwrap();
            let back: PValue = serde_json::from_str(&once).unwrap();
            // A zero's sign is not kept (the tails are clamped with `min(0)`).
            let again = serde_json::to_string(&back).unwrap().replace("-0.0", "0.0");
            assert_eq!(again, once.replace("-0.0", "0.0"), "ln p = {ln_p}");
        }
    }
}
