//! Profiles: named lists of checks with their parameters, in TOML. The built-ins are embedded
//! from `src/profiles/`; `--profile-file` reads a user's own in the same format:
//!
//! ```toml
//! name = "mine"
//! description = "what it is for"
//! seed = 12345                       # default run seed
//! generators = ["minstd", "mt19937"] # used when no generator is named
//! [[checks]]
//! id = "cycle"
//! params = { budget = "2^30" }       # numbers or strings (2^k±d, 0x…)
//! ```

use crate::check::{self, Check, CheckParams};
use crate::{Error, Result};
use serde::Deserialize;
use std::collections::BTreeMap;

/// A profile.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Its name.
    pub name: String,
    /// What it is for.
    #[serde(default)]
    pub description: String,
    /// The default run seed.
    #[serde(default)]
    pub seed: Option<u64>,
    /// Generators used when none is named: the embedded default set.
    #[serde(default)]
    pub generators: Vec<String>,
    /// What the default set is expected to do (`pass` or `fail`), by spec. When the run uses
    /// the default set, it is a self-test of the harness: it exits 0 when every generator
    /// did as expected (the known-bad ones failed, the good ones passed).
    #[serde(default)]
    pub expect: BTreeMap<String, String>,
    /// The checks, in order.
    pub checks: Vec<ProfileCheck>,
}

/// One check of a profile.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProfileCheck {
    /// The check id.
    pub id: String,
    /// Its parameters.
    #[serde(default)]
    pub params: BTreeMap<String, toml::Value>,
}

/// The built-in profiles, one row each: (name, embedded TOML). The TOML holds everything
/// else (description, seed, default generators, checks), so `rngharness list` reads the
/// description from it rather than from a copy here; adding a profile is a TOML file and
/// a row.
pub const BUILT_IN: &[(&str, &str)] = &[
    ("smoke", include_str!("profiles/smoke.toml")),
    ("standard", include_str!("profiles/standard.toml")),
    ("deep", include_str!("profiles/deep.toml")),
    ("birthday64", include_str!("profiles/birthday64.toml")),
];

/// The profile used when none is named.
pub const DEFAULT_PROFILE: &str = "smoke";

impl Profile {
    /// Parse TOML; `origin` names the source in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| Error::invalid(origin.to_string(), e.to_string()))
    }

    /// A built-in profile by name.
    pub fn built_in(name: &str) -> Result<Self> {
        match BUILT_IN.iter().find(|(n, _)| *n == name) {
            Some((n, text)) => Profile::parse(text, &format!("built-in profile `{n}`")),
            None => Err(Error::unknown(
                "profile",
                name,
                BUILT_IN.iter().map(|(n, _)| *n),
            )),
        }
    }

    /// Read a profile file.
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::io(format!("profile file `{}`", path.display()), e))?;
        Profile::parse(&text, &format!("profile file `{}`", path.display()))
    }

    /// The expectation for `spec`, validated: `Some(true)` must fail, `Some(false)` must pass.
    pub fn expects_failure(&self, spec: &str) -> Result<Option<bool>> {
        match self.expect.get(spec).map(|s| s.as_str()) {
            None => Ok(None),
            Some("fail") => Ok(Some(true)),
            Some("pass") => Ok(Some(false)),
            Some(other) => Err(Error::invalid(
                format!("profile `{}`: expect.{spec}", self.name),
                format!("must be \"pass\" or \"fail\", got \"{other}\""),
            )),
        }
    }

    /// Build its checks.
    pub fn build_checks(&self) -> Result<Vec<Box<dyn Check>>> {
        self.checks
            .iter()
            .map(|c| {
                let values = c
                    .params
                    .iter()
                    .map(|(k, v)| {
                        let s = match v {
                            toml::Value::String(s) => s.clone(),
                            other => other.to_string(),
                        };
                        (k.clone(), s)
                    })
                    .collect();
                check::build(&c.id, &CheckParams::from_map(&c.id, values))
                    .map_err(|e| Error::invalid(format!("profile `{}`", self.name), e.to_string()))
            })
            .collect()
    }
}

/// The run seed when neither the command line nor the profile gives one (TestU01's
/// customary seed, also the seed of the SmallCrush reference runs the tests compare with).
pub const DEFAULT_SEED: u64 = 12345;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_row_names_its_own_toml() {
        for (name, _) in BUILT_IN {
            let p = Profile::built_in(name).unwrap();
            assert_eq!(p.name, *name, "the row and its TOML disagree on the name");
            assert!(
                !p.description.is_empty(),
                "{name} has no description for listings"
            );
        }
        assert!(BUILT_IN.iter().any(|(n, _)| *n == DEFAULT_PROFILE));
    }
}
