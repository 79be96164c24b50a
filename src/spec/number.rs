//! Numbers in specs and parameters: decimal, `0x` hex, `2^k` and `2^k±d`, up to 2^64 (an
//! LCG modulus may be 2^64 itself), with errors that quote the text and name the input.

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
