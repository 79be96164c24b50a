//! What the harness knows of a built-in generator, as one row ([`BuiltIn`]) of the registry
//! ([`GENERATORS`](super::registry::GENERATORS)), and a built-in as a spec names it
//! ([`BuiltInSpec`]: the row with the parameter values given).
//!
//! Everything that used to be a `match` on the generator's name reads the row instead: the
//! keys the parser accepts, the canonical spec, seedability, the LCG structure the exact
//! checks use, the documented period, and the constructor. Adding a built-in is adding a row.

use super::core::Generator;
use super::lcg::{LcgParams, pretty_modulus};
use super::seed::{Seed, SeedSpace};
use crate::Result;
use std::fmt;

/// A built-in generator: one row of [`GENERATORS`](super::registry::GENERATORS).
#[derive(Debug)]
pub struct BuiltIn {
    /// The name used in specs.
    pub name: &'static str,
    /// One line for `rngharness list`.
    pub description: &'static str,
    /// The parameters a spec may give, in the order error messages list them. A row that
    /// lists a [`ParamKind::Seed`] parameter is seedable.
    pub params: &'static [Param],
    /// The output width in bits, where it is fixed (an `lcg:`'s follows its modulus).
    pub bits: Option<u32>,
    /// The width of an exact seed (`seed=N`, `--seed N`): 32 for MT19937, 64 for the other
    /// modern generators; an LCG row's seeds are bounded by its modulus instead (see
    /// [`BuiltInSpec::seed_space`]).
    pub seed_bits: u32,
    /// The period as its authors establish it, for generators without LCG structure (an
    /// LCG's period is computed exactly from [`BuiltIn::lcg`] instead).
    pub period: Option<DocumentedPeriod>,
    /// Where an LCG takes (m, a, c) from; `None` for generators that are not LCGs.
    pub lcg: Option<LcgDef>,
    /// The largest k for which successive k-tuples of full-width words are equidistributed
    /// over the whole period, where the authors establish one (MT19937: 623 at 32 bits;
    /// MT19937-64: 311 at 64 bits). A scene that draws more dimensions per path fails.
    pub equidistribution: Option<u64>,
    /// The constructor: the spec's values and a seed in, the generator out. LCG rows use
    /// the parameters [`BuiltInSpec::lcg_params`] validated when the spec was parsed.
    pub build: fn(&BuiltInSpec, Seed) -> Result<Box<dyn Generator>>,
}

impl BuiltIn {
    /// Whether specs may seed it (it takes a [`ParamKind::Seed`] parameter).
    pub fn seedable(&self) -> bool {
        self.params.iter().any(|p| p.kind == ParamKind::Seed)
    }
}

/// One parameter a built-in accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Param {
    /// The key in `name:key=value`.
    pub key: &'static str,
    /// What it sets, for readers of the registry.
    pub meaning: &'static str,
    /// How its value is read and written back.
    pub kind: ParamKind,
    /// Whether a spec must give it.
    pub required: bool,
}

/// How a parameter's value is read and written in the canonical spec.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamKind {
    /// The starting state, below 2^64. Parsed before the other parameters, and left out of
    /// the canonical spec: a run reports its seed on its own.
    Seed,
    /// An integer below 2^64 (PCG32's stream).
    Word,
    /// An integer up to 2^64, range-checked by the generator's own validation (an LCG's a
    /// and c: `a=2^64` gets the LCG's message, not a parse error); written back in its
    /// shortest exact form like a modulus (`a=2^63`, `a=69069`).
    Number,
    /// A modulus up to 2^64, written back in its shortest exact form: `2^k`, `2^k-d` or
    /// `2^k+d` where that is shorter than the decimal (`2^31-1`, but `1000`).
    Modulus,
}

/// A period known by construction (for generators without LCG structure).
#[derive(Debug, Clone, PartialEq)]
pub struct DocumentedPeriod {
    /// The period, written out (`2^19937 - 1`).
    pub text: &'static str,
    /// log2 of the period.
    pub log2: f64,
    /// Where it is established.
    pub source: &'static str,
}

/// Where an LCG row takes its (m, a, c) from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LcgDef {
    /// Fixed parameters: a preset such as MINSTD.
    Fixed {
        /// The modulus.
        m: u128,
        /// The multiplier.
        a: u128,
        /// The increment.
        c: u128,
    },
    /// The spec's own `m`, `a` and `c` parameters (`lcg:`).
    Given,
}

/// A built-in generator as a spec names it: its row and the values the spec gave, with an
/// LCG's parameters validated (and a given seed checked against them) when it is made, so
/// that a bad spec is an error before anything runs.
#[derive(Clone)]
pub struct BuiltInSpec {
    generator: &'static BuiltIn,
    /// The values given, in the row's order.
    values: Vec<(&'static str, u128)>,
    lcg: Option<LcgParams>,
}

impl BuiltInSpec {
    /// The spec for `generator` with `values` (keys from its row, numbers already range-
    /// checked as their [`ParamKind`] says). Validates an LCG's parameters and seed; errors
    /// name the row.
    pub(crate) fn new(
        generator: &'static BuiltIn,
        mut values: Vec<(&'static str, u128)>,
    ) -> Result<Self> {
        values.sort_by_key(|(k, _)| generator.params.iter().position(|p| p.key == *k));
        let mut spec = BuiltInSpec {
            generator,
            values,
            lcg: None,
        };
        if let Some(def) = generator.lcg {
            let (m, a, c) = match def {
                LcgDef::Fixed { m, a, c } => (m, a, c),
                LcgDef::Given => {
                    let v = |k| spec.get(k).unwrap_or(0);
                    (v("m"), v("a"), v("c"))
                }
            };
            let params = LcgParams::new(m, a, c, generator.name)?;
            if let Some(s) = spec.seed() {
                params.check_seed(s, generator.name)?;
            }
            spec.lcg = Some(params);
        }
        Ok(spec)
    }

    /// The row.
    pub fn generator(&self) -> &'static BuiltIn {
        self.generator
    }

    /// The row's name.
    pub fn name(&self) -> &'static str {
        self.generator.name
    }

    /// The value given for `key`, if any.
    pub fn get(&self, key: &str) -> Option<u128> {
        self.values.iter().find(|(k, _)| *k == key).map(|(_, v)| *v)
    }

    /// The seed written in the spec, if any.
    pub fn seed(&self) -> Option<u64> {
        let seed = self
            .generator
            .params
            .iter()
            .find(|p| p.kind == ParamKind::Seed)?;
        self.get(seed.key).map(|v| v as u64)
    }

    /// The LCG structure, for LCG rows.
    pub fn lcg_params(&self) -> Option<LcgParams> {
        self.lcg
    }

    /// The exact seeds it accepts: below m (and nonzero, coprime to m, for c = 0) for an
    /// LCG, below 2^[`BuiltIn::seed_bits`] otherwise. `--seed random` draws from these.
    pub fn seed_space(&self) -> SeedSpace {
        match self.lcg {
            Some(p) => SeedSpace {
                bound: p.m,
                nonzero: p.c == 0,
                coprime_to: (p.c == 0).then_some(p.m),
            },
            None => SeedSpace::bits(self.generator.seed_bits),
        }
    }

    /// The canonical spec without the seed: the name, then every other value given, in the
    /// row's order (`minstd`, `pcg32:stream=5`, `lcg:m=2^32,a=69069,c=1`).
    pub fn canonical(&self) -> String {
        let given: Vec<String> = self
            .generator
            .params
            .iter()
            .filter_map(|p| {
                let v = self.get(p.key)?;
                match p.kind {
                    ParamKind::Seed => None,
                    ParamKind::Modulus | ParamKind::Number => {
                        Some(format!("{}={}", p.key, pretty_modulus(v)))
                    }
                    ParamKind::Word => Some(format!("{}={v}", p.key)),
                }
            })
            .collect();
        if given.is_empty() {
            self.generator.name.to_string()
        } else {
            format!("{}:{}", self.generator.name, given.join(","))
        }
    }

    /// Build the generator by its row's constructor.
    pub fn build(&self, seed: Seed) -> Result<Box<dyn Generator>> {
        (self.generator.build)(self, seed)
    }
}

impl PartialEq for BuiltInSpec {
    fn eq(&self, other: &Self) -> bool {
        self.generator.name == other.generator.name && self.values == other.values
    }
}

impl Eq for BuiltInSpec {}

impl fmt::Debug for BuiltInSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("BuiltInSpec")
            .field("generator", &self.generator.name)
            .field("values", &self.values)
            .field("lcg", &self.lcg)
            .finish()
    }
}
