//! The one grammar for naming a generator, and the registry of built-ins.
//!
//! ```text
//! SPEC    := NAME [":" PARAM ("," PARAM)*]          built-in, e.g. minstd, lcg:m=2^31-1,a=16807,c=0
//!          | "file:" PATH ["," FORMAT]              words from a file
//!          | "stdin" [":" FORMAT]                    words from standard input
//!          | "cmd:" COMMAND ["," FORMAT]            words from a shell command's stdout
//!          | "pit:" SAMPLER ["@" SPEC]              a sampler's PIT values (default SPEC mt19937)
//! PARAM   := KEY "=" NUMBER
//! NUMBER  := decimal | 0x hex | 2^k | 2^k-d | 2^k+d
//! FORMAT  := u8 | u16le | u16be | u32le | u32be | u64le | u64be
//!          | text-u8 | text-u16 | text-u32 | text-u64 | text-f64      (default u32le)
//! ```
//!
//! For `file:` and `cmd:` the format follows the *last* comma, so paths and commands may
//! contain commas as long as a format is given. Every built-in accepts `seed=N`; `pcg32` also
//! accepts `stream=N`. `pit:` splits at the first `@`: the sampler spec (`ggx:alpha=0.1`)
//! before it, any generator spec after it, whose seed seeds the stream.

mod number;

pub use number::parse_number;

use crate::generator::core::Generator;
use crate::generator::lcg::{LcgParams, pretty_modulus};
use crate::generator::seed::Seed;
use crate::generator::stream::{Endian, Format, Source, StreamGenerator};
use crate::generator::{modern, mt};
use crate::{Error, Result};
use number::parse_u64;
use std::fmt;
use std::path::PathBuf;

/// A built-in generator's registry entry.
#[derive(Debug, Clone, Copy)]
pub struct BuiltIn {
    /// The name used in specs.
    pub name: &'static str,
    /// One line for `rngharness list`.
    pub description: &'static str,
}

/// Every generator name the grammar accepts, with a one-line description.
pub const BUILT_INS: &[BuiltIn] = &[
    BuiltIn {
        name: "minstd",
        description: "Park–Miller Minimal Standard LCG[2^31-1, 16807, 0]; period 2^31-2",
    },
    BuiltIn {
        name: "minstd2",
        description: "Park–Miller–Stockmeyer LCG[2^31-1, 48271, 0]; period 2^31-2",
    },
    BuiltIn {
        name: "randu",
        description: "IBM RANDU LCG[2^31, 65539, 0]; period 2^29, triples on 15 planes (known bad)",
    },
    BuiltIn {
        name: "ansic",
        description: "ANSI C example LCG[2^31, 1103515245, 12345]; full period 2^31",
    },
    BuiltIn {
        name: "lcg",
        description: "any LCG: lcg:m=M,a=A,c=C (m up to 2^64, exact 128-bit arithmetic)",
    },
    BuiltIn {
        name: "mt19937",
        description: "Mersenne Twister MT19937, 32-bit words (rand_mt)",
    },
    BuiltIn {
        name: "mt19937-64",
        description: "Mersenne Twister MT19937-64, 64-bit words (rand_mt)",
    },
    BuiltIn {
        name: "pcg32",
        description: "PCG32 XSH-RR 64/32 (rand_pcg); params seed, stream",
    },
    BuiltIn {
        name: "xoshiro256++",
        description: "xoshiro256++, 64-bit words (rand_xoshiro)",
    },
    BuiltIn {
        name: "splitmix64",
        description: "SplitMix64, 64-bit words (rand_xoshiro)",
    },
    BuiltIn {
        name: "file",
        description: "words from a file: file:PATH[,FORMAT] (default u32le)",
    },
    BuiltIn {
        name: "stdin",
        description: "words from standard input: stdin[:FORMAT] (default u32le)",
    },
    BuiltIn {
        name: "cmd",
        description: "words from a shell command's stdout: cmd:COMMAND[,FORMAT]",
    },
    BuiltIn {
        name: "pit",
        description: "a sampler's PIT values as 53-bit words: pit:SAMPLER[@GENERATOR] (default \
                      mt19937), so the whole battery tests a warp",
    },
];

/// Deepest nesting of `pit:` drivers accepted (a warp driven by another warp's PIT stream
/// is a meaningful test; a thousand of them is a typo, and would recurse as deep).
const MAX_PIT_DEPTH: usize = 8;

/// A parsed generator spec.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GeneratorSpec {
    /// A linear congruential generator (a preset or `lcg:`).
    Lcg {
        /// The preset name, if one was used.
        preset: Option<&'static str>,
        /// m, a, c.
        params: LcgParams,
        /// A seed given in the spec.
        seed: Option<u64>,
    },
    /// MT19937.
    Mt19937 {
        /// A seed given in the spec.
        seed: Option<u64>,
    },
    /// MT19937-64.
    Mt19937_64 {
        /// A seed given in the spec.
        seed: Option<u64>,
    },
    /// PCG32.
    Pcg32 {
        /// A seed given in the spec.
        seed: Option<u64>,
        /// The stream selector.
        stream: Option<u64>,
    },
    /// xoshiro256++.
    Xoshiro256pp {
        /// A seed given in the spec.
        seed: Option<u64>,
    },
    /// SplitMix64.
    SplitMix64 {
        /// A seed given in the spec.
        seed: Option<u64>,
    },
    /// A finite stream of words.
    Stream {
        /// Where the bytes come from.
        source: Source,
        /// How they become words.
        format: Format,
    },
    /// The PIT values of a sampler's marginals, drawn from another generator
    /// ([`crate::sampler::PitGenerator`]).
    Pit {
        /// The sampler spec (validated when parsed).
        sampler: String,
        /// The generator that drives it.
        inner: Box<GeneratorSpec>,
    },
}

fn preset(name: &str) -> Option<(u128, u128, u128)> {
    Some(match name {
        "minstd" => ((1 << 31) - 1, 16807, 0),
        "minstd2" => ((1 << 31) - 1, 48271, 0),
        "randu" => (1 << 31, 65539, 0),
        "ansic" => (1 << 31, 1103515245, 12345),
        _ => return None,
    })
}

const PRESETS: &[&str] = &["minstd", "minstd2", "randu", "ansic"];

/// Parse `key=value,…` into pairs, rejecting keys not in `allowed`.
fn parse_params<'a>(
    name: &str,
    text: &'a str,
    allowed: &[&str],
) -> Result<Vec<(&'a str, &'a str)>> {
    let mut out: Vec<(&str, &str)> = Vec::new();
    for item in text.split(',') {
        let Some((k, v)) = item.split_once('=') else {
            return Err(Error::invalid(
                format!("{name}: `{item}`"),
                format!("expected key=value (keys: {})", allowed.join(", ")),
            ));
        };
        let k = k.trim();
        if !allowed.contains(&k) {
            let hint = crate::error::closest(k, allowed.iter().copied())
                .map(|s| format!(" (did you mean `{s}`?)"))
                .unwrap_or_default();
            return Err(Error::invalid(
                format!("{name}: `{k}`"),
                format!(
                    "unknown parameter{hint}; {name} takes {}",
                    allowed.join(", ")
                ),
            ));
        }
        if out.iter().any(|(q, _)| *q == k) {
            return Err(Error::invalid(format!("{name}: {k}"), "given twice"));
        }
        out.push((k, v.trim()));
    }
    Ok(out)
}

fn get<'a>(params: &[(&str, &'a str)], key: &str) -> Option<&'a str> {
    params.iter().find(|(k, _)| *k == key).map(|(_, v)| *v)
}

fn split_format(body: &str, what: &str) -> Result<(String, Format)> {
    match body.rsplit_once(',') {
        Some((head, fmt)) => Ok((head.to_string(), Format::parse(fmt.trim(), what)?)),
        None => Ok((
            body.to_string(),
            Format::Binary {
                width: 32,
                endian: Endian::Little,
            },
        )),
    }
}

impl GeneratorSpec {
    /// Parse a spec (see the module docs for the grammar).
    pub fn parse(spec: &str) -> Result<Self> {
        let spec = spec.trim();
        let (name, rest) = match spec.split_once(':') {
            Some((n, r)) => (n, Some(r)),
            None => (spec, None),
        };
        let what = format!("generator `{spec}`");
        match name {
            "file" => {
                let body = rest.unwrap_or("");
                let (path, format) = split_format(body, &what)?;
                if path.is_empty() {
                    return Err(Error::invalid(what, "no path: use file:PATH[,FORMAT]"));
                }
                return Ok(GeneratorSpec::Stream {
                    source: Source::File(PathBuf::from(path)),
                    format,
                });
            }
            "stdin" => {
                let format = match rest {
                    Some(f) => Format::parse(f.trim(), &what)?,
                    None => Format::Binary {
                        width: 32,
                        endian: Endian::Little,
                    },
                };
                return Ok(GeneratorSpec::Stream {
                    source: Source::Stdin,
                    format,
                });
            }
            "cmd" => {
                let (cmd, format) = split_format(rest.unwrap_or(""), &what)?;
                if cmd.trim().is_empty() {
                    return Err(Error::invalid(what, "no command: use cmd:COMMAND[,FORMAT]"));
                }
                return Ok(GeneratorSpec::Stream {
                    source: Source::Command(cmd),
                    format,
                });
            }
            "pit" => {
                let body = rest.unwrap_or("").trim();
                let (sampler, inner) = body.split_once('@').unwrap_or((body, "mt19937"));
                let sampler = sampler.trim();
                if sampler.is_empty() {
                    return Err(Error::invalid(
                        what,
                        "no sampler: use pit:SAMPLER[@GENERATOR] (see `rngharness list`)",
                    ));
                }
                crate::sampler::build(sampler)?;
                if inner.matches("pit:").count() >= MAX_PIT_DEPTH {
                    return Err(Error::invalid(
                        what,
                        format!("pit: nested more than {MAX_PIT_DEPTH} deep"),
                    ));
                }
                return Ok(GeneratorSpec::Pit {
                    sampler: sampler.to_string(),
                    inner: Box::new(GeneratorSpec::parse(inner)?),
                });
            }
            _ => {}
        }
        let params = match rest {
            Some(r) if !r.trim().is_empty() => r,
            Some(_) => {
                return Err(Error::invalid(
                    what,
                    "nothing after `:`: give key=value parameters",
                ));
            }
            None => "",
        };
        let allowed: &[&str] = match name {
            "lcg" => &["m", "a", "c", "seed"],
            "pcg32" => &["seed", "stream"],
            n if preset(n).is_some() => &["seed"],
            "mt19937" | "mt19937-64" | "xoshiro256++" | "splitmix64" => &["seed"],
            _ => {
                return Err(Error::unknown(
                    "generator",
                    name,
                    BUILT_INS.iter().map(|b| b.name),
                ));
            }
        };
        let kv = if params.is_empty() {
            Vec::new()
        } else {
            parse_params(name, params, allowed)?
        };
        let seed = get(&kv, "seed")
            .map(|s| parse_u64(s, &format!("{name}: seed")))
            .transpose()?;
        Ok(match name {
            "lcg" => {
                let need = |k: &str| -> Result<u128> {
                    let v = get(&kv, k).ok_or_else(|| {
                        Error::invalid(
                            what.clone(),
                            format!("missing `{k}=`: lcg needs m, a and c"),
                        )
                    })?;
                    parse_number(v, &format!("lcg: {k}"))
                };
                let params = LcgParams::new(need("m")?, need("a")?, need("c")?, "lcg")?;
                if let Some(s) = seed {
                    params.check_seed(s, "lcg")?;
                }
                GeneratorSpec::Lcg {
                    preset: None,
                    params,
                    seed,
                }
            }
            "mt19937" => GeneratorSpec::Mt19937 { seed },
            "mt19937-64" => GeneratorSpec::Mt19937_64 { seed },
            "pcg32" => GeneratorSpec::Pcg32 {
                seed,
                stream: get(&kv, "stream")
                    .map(|s| parse_u64(s, "pcg32: stream"))
                    .transpose()?,
            },
            "xoshiro256++" => GeneratorSpec::Xoshiro256pp { seed },
            "splitmix64" => GeneratorSpec::SplitMix64 { seed },
            n => {
                let (m, a, c) = preset(n).expect("checked above");
                let params = LcgParams::new(m, a, c, n)?;
                if let Some(s) = seed {
                    params.check_seed(s, n)?;
                }
                GeneratorSpec::Lcg {
                    preset: PRESETS.iter().copied().find(|p| *p == n),
                    params,
                    seed,
                }
            }
        })
    }

    /// The seed written in the spec, if any.
    pub fn spec_seed(&self) -> Option<u64> {
        match *self {
            GeneratorSpec::Lcg { seed, .. }
            | GeneratorSpec::Mt19937 { seed }
            | GeneratorSpec::Mt19937_64 { seed }
            | GeneratorSpec::Pcg32 { seed, .. }
            | GeneratorSpec::Xoshiro256pp { seed }
            | GeneratorSpec::SplitMix64 { seed } => seed,
            GeneratorSpec::Stream { .. } => None,
            GeneratorSpec::Pit { ref inner, .. } => inner.spec_seed(),
        }
    }

    /// Whether the generator can be seeded (built-ins) or is a fixed finite stream.
    pub fn is_seedable(&self) -> bool {
        match self {
            GeneratorSpec::Stream { .. } => false,
            GeneratorSpec::Pit { inner, .. } => inner.is_seedable(),
            _ => true,
        }
    }

    /// Whether building it reads standard input (which can be read only once).
    pub fn reads_stdin(&self) -> bool {
        match self {
            GeneratorSpec::Stream { source, .. } => matches!(source, Source::Stdin),
            GeneratorSpec::Pit { inner, .. } => inner.reads_stdin(),
            _ => false,
        }
    }

    /// The LCG structure, for exact checks that need no stream.
    pub fn lcg_params(&self) -> Option<LcgParams> {
        match self {
            GeneratorSpec::Lcg { params, .. } => Some(*params),
            _ => None,
        }
    }

    /// The spec without its seed, in canonical form (`minstd`, `lcg:m=2^32,a=69069,c=1`).
    pub fn canonical(&self) -> String {
        match self {
            GeneratorSpec::Lcg {
                preset: Some(p), ..
            } => p.to_string(),
            GeneratorSpec::Lcg { params, .. } => params.spec(),
            GeneratorSpec::Mt19937 { .. } => "mt19937".into(),
            GeneratorSpec::Mt19937_64 { .. } => "mt19937-64".into(),
            GeneratorSpec::Pcg32 {
                stream: Some(s), ..
            } => format!("pcg32:stream={s}"),
            GeneratorSpec::Pcg32 { .. } => "pcg32".into(),
            GeneratorSpec::Xoshiro256pp { .. } => "xoshiro256++".into(),
            GeneratorSpec::SplitMix64 { .. } => "splitmix64".into(),
            GeneratorSpec::Stream { source, format } => match source {
                Source::File(p) => format!("file:{},{}", p.display(), format.name()),
                Source::Stdin => format!("stdin:{}", format.name()),
                Source::Command(c) => format!("cmd:{c},{}", format.name()),
            },
            GeneratorSpec::Pit { sampler, inner } => format!("pit:{sampler}@{}", inner.canonical()),
        }
    }

    /// Resolve the seed to use: the spec's own seed, the command line's, or `default`.
    /// A spec seed and a different command-line seed are a conflict.
    pub fn resolve_seed(&self, cli: Option<u64>, default: u64) -> Result<u64> {
        match (self.spec_seed(), cli) {
            (Some(s), Some(c)) if s != c => Err(Error::invalid(
                format!("generator `{}`", self.canonical()),
                format!("seed {s} in the spec conflicts with --seed {c}: give one"),
            )),
            (Some(s), _) => Ok(s),
            (None, Some(c)) => Ok(c),
            (None, None) => Ok(default),
        }
    }

    /// Build the generator. Streams are opened (and their first word read) here.
    pub fn build(&self, seed: Seed) -> Result<Box<dyn Generator>> {
        let name = self.canonical();
        let wide = |s: Seed, bits: u32, what: &str| -> Result<u64> {
            match s {
                Seed::Exact(v) if bits < 64 && v >> bits != 0 => Err(Error::invalid(
                    format!("{what}: seed"),
                    format!("must fit in {bits} bits, got {v}"),
                )),
                Seed::Exact(v) => Ok(v),
                Seed::Derived(h) if bits < 64 => Ok(h & ((1 << bits) - 1)),
                Seed::Derived(h) => Ok(h),
            }
        };
        Ok(match self {
            GeneratorSpec::Lcg { params, .. } => {
                let s = match seed {
                    Seed::Exact(s) => params.check_seed(s, &name)?,
                    Seed::Derived(h) => params.reduce_seed(h),
                };
                params.build(s, name)
            }
            GeneratorSpec::Mt19937 { .. } => {
                Box::new(mt::Mt19937::new(wide(seed, 32, "mt19937")? as u32))
            }
            GeneratorSpec::Mt19937_64 { .. } => {
                Box::new(mt::Mt19937_64::new(wide(seed, 64, "mt19937-64")?))
            }
            GeneratorSpec::Pcg32 { stream, .. } => modern::boxed(modern::pcg32(
                wide(seed, 64, "pcg32")?,
                stream.unwrap_or(modern::PCG32_DEFAULT_STREAM),
            )),
            GeneratorSpec::Xoshiro256pp { .. } => {
                modern::boxed(modern::xoshiro256pp(wide(seed, 64, "xoshiro256++")?))
            }
            GeneratorSpec::SplitMix64 { .. } => {
                modern::boxed(modern::splitmix64(wide(seed, 64, "splitmix64")?))
            }
            GeneratorSpec::Stream { source, format } => {
                Box::new(StreamGenerator::open(source, *format, name)?)
            }
            GeneratorSpec::Pit { sampler, inner } => Box::new(crate::sampler::PitGenerator::new(
                crate::sampler::build(sampler)?,
                inner.build(seed)?,
            )),
        })
    }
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

impl GeneratorSpec {
    /// The period of a generator without LCG structure, as its authors establish it.
    pub fn documented_period(&self) -> Option<DocumentedPeriod> {
        let (text, log2, source) = match self {
            GeneratorSpec::Mt19937 { .. } => (
                "2^19937 - 1",
                19937.0,
                "Matsumoto & Nishimura 1998: the characteristic polynomial is primitive",
            ),
            GeneratorSpec::Mt19937_64 { .. } => (
                "2^19937 - 1",
                19937.0,
                "Nishimura 2000: the characteristic polynomial is primitive",
            ),
            GeneratorSpec::Pcg32 { .. } => (
                "2^64",
                64.0,
                "O'Neill 2014: the underlying 64-bit LCG has full period by Hull–Dobell",
            ),
            GeneratorSpec::Xoshiro256pp { .. } => (
                "2^256 - 1",
                256.0,
                "Blackman & Vigna 2018: the linear engine has a primitive characteristic polynomial",
            ),
            GeneratorSpec::SplitMix64 { .. } => (
                "2^64",
                64.0,
                "Steele, Lea & Flood 2014: a Weyl sequence with an odd increment modulo 2^64",
            ),
            _ => return None,
        };
        Some(DocumentedPeriod { text, log2, source })
    }
}

impl fmt::Display for GeneratorSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.canonical())
    }
}

/// Describe an LCG's parameters for humans: `LCG[2^31-1, 16807, 0]`.
pub fn describe_lcg(p: &LcgParams) -> String {
    format!("LCG[{}, {}, {}]", pretty_modulus(p.m), p.a, p.c)
}
