//! Numbers in specs and parameters: decimal, `0x` hex, `2^k` and `2^k±d`, up to 2^64 (an
//! LCG modulus may be 2^64 itself), with errors that quote the text and name the input.
//!
//! Counts given on the command line (`--n`, `--count`, `--seeds`, `--min-samples`, …) take
//! the same forms and also an exact decimal exponent (`1e6`, `2.5e3`): [`parse_count`] is the
//! one parser every count option uses. The exponent form is evaluated in integers, so
//! `1.0000000000000001e16` is 10000000000000001 exactly (a float parse would round it), and
//! a value that is not a whole number (`1.5e0`) is refused rather than truncated.

use crate::{Error, Result};

/// Parse a number: decimal, `0x` hex, `2^k`, `2^k-d`, `2^k+d` (values up to 2^64).
pub fn parse_number(s: &str, what: &str) -> Result<u128> {
    let bad = |why: &str| Error::invalid(what.to_string(), format!("`{s}` {why}"));
    let s = s.trim();
    let plain = |t: &str| -> Result<u128> {
        let v = if let Some(h) = t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
            u128::from_str_radix(h, 16)
        } else {
            t.parse::<u128>()
        };
        v.map_err(|e| match e.kind() {
            std::num::IntErrorKind::PosOverflow => bad("is too large"),
            std::num::IntErrorKind::Empty => bad("is empty"),
            _ => bad("is not a non-negative integer (decimal, 0x…, or 2^k±d)"),
        })
    };
    let v = if let Some(rest) = s.strip_prefix("2^") {
        let (k, off, sign) = match rest.find(['-', '+']) {
            Some(i) => (&rest[..i], Some(&rest[i + 1..]), &rest[i..i + 1]),
            None => (rest, None, "+"),
        };
        let k = plain(k)?;
        if k > 64 {
            return Err(bad("is beyond 2^64"));
        }
        let base = 1u128 << k;
        match off {
            None => base,
            Some(d) => {
                let d = plain(d)?;
                if sign == "-" {
                    base.checked_sub(d).ok_or_else(|| bad("is negative"))?
                } else {
                    base + d.min(1 << 65)
                }
            }
        }
    } else {
        plain(s)?
    };
    if v > 1 << 64 {
        return Err(bad("is beyond 2^64"));
    }
    Ok(v)
}

pub(crate) fn parse_u64(s: &str, what: &str) -> Result<u64> {
    let v = parse_number(s, what)?;
    u64::try_from(v)
        .map_err(|_| Error::invalid(what.to_string(), format!("`{s}` is beyond 2^64 - 1")))
}

/// Parse a count: every form of [`parse_number`], or an exact decimal exponent form
/// `M[.F]e[+]E` (`1e6`, `2.5e3`, `4E6`) that is a whole number; at most 2^64 − 1.
pub fn parse_count(s: &str, what: &str) -> Result<u64> {
    let t = s.trim();
    let lower = t.to_ascii_lowercase();
    let special = lower.starts_with("0x") || t.starts_with("2^");
    let v = if !special && lower.contains('e') {
        parse_exponent_form(t, what)?
    } else {
        parse_number(t, what).map_err(|e| {
            if special || t.bytes().all(|b| b.is_ascii_digit()) && !t.is_empty() {
                e
            } else {
                not_a_count(s, what)
            }
        })?
    };
    u64::try_from(v)
        .map_err(|_| Error::invalid(what.to_string(), format!("`{s}` is beyond 2^64 - 1")))
}

fn not_a_count(s: &str, what: &str) -> Error {
    Error::invalid(
        what.to_string(),
        format!("`{s}` is not a count (decimal, 0x…, 2^k±d, or like 1e6)"),
    )
}

/// `M[.F]e[+]E` evaluated exactly: the digits of M and F times 10^(E − len F).
fn parse_exponent_form(t: &str, what: &str) -> Result<u128> {
    let beyond = || Error::invalid(what.to_string(), format!("`{t}` is beyond 2^64"));
    let (mant, exp) = t
        .split_once(['e', 'E'])
        .ok_or_else(|| not_a_count(t, what))?;
    let exp = exp.strip_prefix('+').unwrap_or(exp);
    if exp.is_empty() || !exp.bytes().all(|b| b.is_ascii_digit()) {
        return Err(not_a_count(t, what));
    }
    let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
    if int.is_empty() || !int.bytes().chain(frac.bytes()).all(|b| b.is_ascii_digit()) {
        return Err(not_a_count(t, what));
    }
    let mut digits = format!("{int}{frac}").trim_start_matches('0').to_string();
    if digits.is_empty() {
        return Ok(0);
    }
    let e: i128 = exp.parse().map_err(|_| beyond())?;
    let mut shift = e - frac.len() as i128;
    // Trailing zeros of the digits may pay for fraction digits.
    while shift < 0 && digits.ends_with('0') {
        digits.pop();
        shift += 1;
    }
    if shift < 0 {
        return Err(Error::invalid(
            what.to_string(),
            format!("`{t}` is not a whole number"),
        ));
    }
    if digits.len() as i128 + shift > 21 {
        return Err(beyond());
    }
    let mut v: u128 = digits.parse().map_err(|_| beyond())?;
    for _ in 0..shift {
        v = v.checked_mul(10).ok_or_else(beyond)?;
    }
    if v > 1 << 64 {
        return Err(beyond());
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_take_every_form() {
        assert_eq!(parse_count("1000", "n").unwrap(), 1000);
        assert_eq!(parse_count("0x10", "n").unwrap(), 16);
        assert_eq!(parse_count("2^20", "n").unwrap(), 1 << 20);
        assert_eq!(parse_count("2^20-1", "n").unwrap(), (1 << 20) - 1);
        assert_eq!(parse_count("1e6", "n").unwrap(), 1_000_000);
        assert_eq!(parse_count("2.5E3", "n").unwrap(), 2500);
        assert_eq!(parse_count("1e+2", "n").unwrap(), 100);
        assert_eq!(parse_count("0e5", "n").unwrap(), 0);
        assert_eq!(parse_count("1.50e1", "n").unwrap(), 15);
        // Exact where a float parse would round.
        assert_eq!(
            parse_count("1.0000000000000001e16", "n").unwrap(),
            10_000_000_000_000_001
        );
        assert_eq!(
            parse_count("1.8e19", "n").unwrap(),
            18_000_000_000_000_000_000
        );
    }

    #[test]
    fn counts_refuse_what_is_not_a_whole_count() {
        for bad in [
            "1.5e0",
            "1e",
            "e6",
            "-1",
            "-1e3",
            "1e-3",
            "2e19",
            "1e400",
            "abc",
            "",
            "1.5",
            "0x",
            "1e6x",
            "2^65",
            "2^64",
            "18446744073709551616",
        ] {
            let e = parse_count(bad, "--n").unwrap_err().to_string();
            assert!(e.contains("--n"), "{bad}: {e}");
        }
        assert_eq!(
            parse_count("18446744073709551615", "--n").unwrap(),
            u64::MAX
        );
    }
}
