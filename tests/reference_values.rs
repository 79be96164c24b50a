//! Reading the decimal reference values of `fixtures/reference/` and measuring an error
//! against them: shared by the reference tests and the accuracy benches (which include this
//! file with `#[path]`), so both judge a result the same way.

#![allow(dead_code)] // each includer uses a part

/// ln(1e-300): where comparisons switch from values to logarithms.
pub const LN_1E_300: f64 = -690.775_527_898_213_7;

/// ln of a printed decimal, exact for values far below the double range ("3.2e-5356");
/// −∞ for zero.
pub fn ln_dec(s: &str) -> f64 {
    let s = s.trim();
    let (mant, exp) = match s.find(['e', 'E']) {
        Some(i) => (&s[..i], s[i + 1..].parse::<i64>().unwrap()),
        None => (s, 0),
    };
    let m: f64 = mant.parse().unwrap();
    if m == 0.0 {
        return f64::NEG_INFINITY;
    }
    m.ln() + exp as f64 * std::f64::consts::LN_10
}

/// The error of a log-valued result `ours` against the log `r` of a reference: the relative
/// error of the value when the reference is ≥ 1e-300, the relative error of the log below,
/// and the value itself when the reference is exactly 0. NaN is an infinite error.
pub fn rel_err(ours: f64, r: f64) -> f64 {
    if ours.is_nan() {
        return f64::INFINITY;
    }
    if r == f64::NEG_INFINITY {
        return if ours == f64::NEG_INFINITY {
            0.0
        } else {
            ours.exp()
        };
    }
    if r >= LN_1E_300 {
        (ours - r).exp_m1().abs()
    } else {
        ((ours - r) / r).abs()
    }
}
