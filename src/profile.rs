//! Profiles: named lists of checks with their parameters, in TOML. The built-ins are embedded
//! from `src/profiles/`; `--profile-file` reads a user's own in the same format:
//!
//! ```toml
//! name = "mine"
//! description = "what it is for"
//! seed = 12345                       # default run seed
//! generators = ["minstd", "mt19937"] # used when no generator is named
//! include = ["standard"]            # every check of these built-ins first
//! [[checks]]
//! id = "cycle"
//! params = { budget = "2^30" }       # numbers or strings (2^k±d, 0x…)
//! ```
//!
//! `include` is how the longer profiles nest (`brief` includes `standard`, `default` includes
//! `brief` and `deep`, `full` includes `default`): a stronger profile holds every check of the
//! ones it includes by construction, and adds its own, larger ones after them. A check that
//! two included profiles share (the same id and parameters) is run once.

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
    /// Built-in profiles whose checks come first, in order (resolved by [`Profile::parse`],
    /// which leaves the list as written for the record).
    #[serde(default)]
    pub include: Vec<String>,
    /// The checks, in order (after [`Profile::parse`], the included ones first).
    #[serde(default)]
    pub checks: Vec<ProfileCheck>,
}

/// One check of a profile.
#[derive(Debug, Clone, PartialEq, Deserialize)]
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
    ("brief", include_str!("profiles/brief.toml")),
    ("default", include_str!("profiles/default.toml")),
    ("full", include_str!("profiles/full.toml")),
    ("birthday64", include_str!("profiles/birthday64.toml")),
];

/// The profile used when none is named.
pub const DEFAULT_PROFILE: &str = "smoke";

impl Profile {
    /// Parse TOML; `origin` names the source in errors. Included profiles are resolved:
    /// their checks come first, each check once.
    pub fn parse(text: &str, origin: &str) -> Result<Self> {
        Profile::parse_nested(text, origin, 0)
    }

    /// [`Profile::parse`] at `depth` includes down (a cycle of includes is refused).
    fn parse_nested(text: &str, origin: &str, depth: usize) -> Result<Self> {
        let mut p: Profile =
            toml::from_str(text).map_err(|e| Error::invalid(origin.to_string(), e.to_string()))?;
        if p.include.is_empty() {
            if p.checks.is_empty() {
                return Err(Error::invalid(
                    origin.to_string(),
                    "a profile needs checks (`[[checks]]`) or profiles to include (`include`)",
                ));
            }
            return Ok(p);
        }
        if depth >= 8 {
            return Err(Error::invalid(
                origin.to_string(),
                "profiles include each other in a cycle (or more than 8 deep)",
            ));
        }
        let mut checks: Vec<ProfileCheck> = Vec::new();
        for name in &p.include {
            let Some((n, inner)) = BUILT_IN.iter().find(|(n, _)| n == name) else {
                return Err(Error::invalid(
                    format!("{origin}: include"),
                    format!(
                        "no built-in profile `{name}` (known: {})",
                        BUILT_IN
                            .iter()
                            .map(|(n, _)| *n)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            };
            let included =
                Profile::parse_nested(inner, &format!("built-in profile `{n}`"), depth + 1)?;
            for c in included.checks {
                if !checks.contains(&c) {
                    checks.push(c);
                }
            }
        }
        for c in std::mem::take(&mut p.checks) {
            if !checks.contains(&c) {
                checks.push(c);
            }
        }
        p.checks = checks;
        Ok(p)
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

    /// Build its checks. In a profile that includes others, a check *covered* by another
    /// of the list ([`covers`]: the same test at least as large) is left out — `default`
    /// holds brief's 2^35-byte stream inside its own 2^37-byte one and standard's checks
    /// inside deep's larger ones, so it does not run them twice.
    pub fn build_checks(&self) -> Result<Vec<Box<dyn Check>>> {
        let checks = self.build_all()?;
        if self.include.is_empty() {
            return Ok(checks);
        }
        let keep: Vec<bool> = (0..checks.len())
            .map(|i| {
                !checks.iter().enumerate().any(|(j, c)| {
                    j != i
                        && covers(c.as_ref(), checks[i].as_ref())
                        && !covers(checks[i].as_ref(), c.as_ref())
                })
            })
            .collect();
        Ok(checks
            .into_iter()
            .zip(keep)
            .filter_map(|(c, k)| k.then_some(c))
            .collect())
    }

    /// Every check as listed.
    fn build_all(&self) -> Result<Vec<Box<dyn Check>>> {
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

/// The parameters of a check that set its sample size: a stronger profile may raise them.
/// Every other parameter (bits s, r, d, t, k, l, bit, the sampler, the view) names *which*
/// test it is.
pub const SIZE_PARAMS: &[&str] = &["n", "N", "bits", "budget", "dims", "bytes"];

/// A size parameter of recorded parameters as a number (absent: 1, as `N` defaults to one
/// replication; a value that is not a number: `None`).
fn size_of(params: &BTreeMap<String, serde_json::Value>, key: &str) -> Option<u128> {
    match params.get(key) {
        None => Some(1),
        Some(serde_json::Value::Number(n)) => n.as_u64().map(u128::from),
        Some(serde_json::Value::String(s)) => crate::spec::parse_number(s, key).ok(),
        Some(_) => None,
    }
}

/// Whether `strong` is the check `weak` at least at its sample size: the same id, the same
/// recorded parameters apart from the sizes ([`SIZE_PARAMS`]), and every size at least as
/// large — so whatever `weak` finds, `strong` looks for with at least as many words.
pub fn covers(strong: &dyn Check, weak: &dyn Check) -> bool {
    if strong.id() != weak.id() {
        return false;
    }
    let (s, w) = (strong.params(), weak.params());
    let shape = |p: &BTreeMap<String, serde_json::Value>| {
        p.iter()
            .filter(|(k, _)| !SIZE_PARAMS.contains(&k.as_str()))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect::<Vec<_>>()
    };
    shape(&s) == shape(&w)
        && SIZE_PARAMS
            .iter()
            .all(|k| match (size_of(&s, k), size_of(&w, k)) {
                (Some(a), Some(b)) => a >= b,
                _ => false,
            })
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

    #[test]
    fn includes_come_first_each_check_once() {
        let p = Profile::parse(
            "name = \"x\"\ninclude = [\"smoke\", \"smoke\"]\n[[checks]]\nid = \"period\"\n\
             [[checks]]\nid = \"linear-complexity\"\nparams = { bits = \"2^17\" }\n",
            "x.toml",
        )
        .unwrap();
        let smoke = Profile::built_in("smoke").unwrap().checks;
        // smoke's checks once, in its order; `period` (also in smoke) not again; the new one last.
        assert_eq!(p.checks.len(), smoke.len() + 1);
        assert_eq!(p.checks[..smoke.len()], smoke[..]);
        assert_eq!(p.checks.last().unwrap().id, "linear-complexity");
        assert_eq!(p.include, ["smoke", "smoke"]);
    }

    #[test]
    fn a_bad_include_or_an_empty_profile_is_refused_by_name() {
        let e = Profile::parse("name = \"x\"\ninclude = [\"nope\"]\n", "x.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("x.toml") && e.contains("`nope`") && e.contains("smoke"),
            "{e}"
        );
        let e = Profile::parse("name = \"x\"\n", "x.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.toml") && e.contains("needs checks"), "{e}");
    }

    #[test]
    fn the_long_profiles_nest_by_include() {
        for (name, inner) in [
            ("brief", "standard"),
            ("default", "deep"),
            ("full", "default"),
        ] {
            let (outer, inner) = (
                Profile::built_in(name).unwrap().checks,
                Profile::built_in(inner).unwrap().checks,
            );
            assert!(inner.iter().all(|c| outer.contains(c)), "{name}");
            assert!(outer.len() > inner.len(), "{name}");
        }
    }

    #[test]
    fn an_included_check_covered_by_a_larger_one_runs_once() {
        let built = Profile::built_in("default")
            .unwrap()
            .build_checks()
            .unwrap();
        let sizes = |id: &str| -> Vec<String> {
            built
                .iter()
                .filter(|c| c.id() == id)
                .map(|c| {
                    let p = c.params();
                    p.get("bytes").or(p.get("n")).unwrap().to_string()
                })
                .collect()
        };
        assert_eq!(sizes("stream-battery"), [(1u64 << 37).to_string()]);
        assert_eq!(sizes("hwd"), [(1u64 << 30).to_string()]);
        // A profile without includes keeps every check as listed.
        let deep = Profile::built_in("deep").unwrap();
        assert_eq!(deep.build_checks().unwrap().len(), deep.checks.len());
    }
}
