//! Check parameters: `id:key=value,…` on the command line, or a table in a profile.

use crate::spec::parse_number;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// Parameters given to a check, by name; every key must be used (unknown keys are errors).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CheckParams {
    check: String,
    values: BTreeMap<String, String>,
    used: std::cell::RefCell<Vec<String>>,
}

impl CheckParams {
    /// Parse `id[:key=value,…]` into the id and its parameters.
    pub fn parse(text: &str) -> Result<(String, CheckParams)> {
        let (id, rest) = match text.split_once(':') {
            Some((i, r)) => (i.trim(), r),
            None => (text.trim(), ""),
        };
        let mut p = CheckParams {
            check: id.to_string(),
            ..Default::default()
        };
        for item in rest.split(',').filter(|s| !s.trim().is_empty()) {
            let Some((k, v)) = item.split_once('=') else {
                return Err(Error::invalid(
                    format!("check `{text}`"),
                    format!("`{item}` is not key=value"),
                ));
            };
            p.values.insert(k.trim().to_string(), v.trim().to_string());
        }
        Ok((id.to_string(), p))
    }

    /// From a table of a profile (values written as numbers or strings).
    pub fn from_map(check: &str, values: BTreeMap<String, String>) -> Self {
        CheckParams {
            check: check.to_string(),
            values,
            used: Default::default(),
        }
    }

    /// An integer parameter (decimal, 0x…, 2^k±d), or `default`.
    pub fn u64_or(&self, key: &str, default: u64) -> Result<u64> {
        self.used.borrow_mut().push(key.to_string());
        match self.values.get(key) {
            None => Ok(default),
            Some(v) => {
                let what = format!("check {}: {key}", self.check);
                let n = parse_number(v, &what)?;
                u64::try_from(n).map_err(|_| Error::invalid(what, format!("`{v}` is too large")))
            }
        }
    }

    /// An integer parameter up to 2^64 inclusive (a number of cells per coordinate may be
    /// 2^64: every bit of a 64-bit word), or `default`.
    pub fn u128_or(&self, key: &str, default: u128) -> Result<u128> {
        self.used.borrow_mut().push(key.to_string());
        match self.values.get(key) {
            None => Ok(default),
            Some(v) => {
                let what = format!("check {}: {key}", self.check);
                let n = parse_number(v, &what)?;
                if n > 1u128 << 64 {
                    return Err(Error::invalid(what, format!("`{v}` is above 2^64")));
                }
                Ok(n)
            }
        }
    }

    /// An optional integer parameter.
    pub fn u64_opt(&self, key: &str) -> Result<Option<u64>> {
        if self.values.contains_key(key) {
            self.u64_or(key, 0).map(Some)
        } else {
            self.used.borrow_mut().push(key.to_string());
            Ok(None)
        }
    }

    /// A text parameter (e.g. a sampler spec), or `default`.
    pub fn str_or(&self, key: &str, default: &str) -> String {
        self.used.borrow_mut().push(key.to_string());
        self.values
            .get(key)
            .cloned()
            .unwrap_or_else(|| default.to_string())
    }

    /// The `view` every check accepts ([`crate::check::viewed`]), if given.
    pub fn view(&self) -> Result<Option<crate::generator::view::View>> {
        self.used.borrow_mut().push("view".to_string());
        let Some(v) = self.values.get("view") else {
            return Ok(None);
        };
        match crate::generator::view::View::parse(v) {
            Some(r) => r.map(Some),
            None => Err(Error::invalid(
                format!("check {}: view", self.check),
                format!("`{v}` is not a view (low=K, high=K, rev, byte=I, halves, fold=K)"),
            )),
        }
    }

    /// Fail on any parameter the check did not ask for, naming the accepted ones.
    pub fn finish(&self) -> Result<()> {
        let used = self.used.borrow();
        for k in self.values.keys() {
            if !used.contains(k) {
                let hint = crate::error::closest(k, used.iter().map(|s| s.as_str()))
                    .map(|s| format!(" (did you mean `{s}`?)"))
                    .unwrap_or_default();
                return Err(Error::invalid(
                    format!("check {}: `{k}`", self.check),
                    format!("unknown parameter{hint}; it takes {}", used.join(", ")),
                ));
            }
        }
        Ok(())
    }
}
