//! The one grammar for naming a generator.
//!
//! ```text
//! SPEC    := NAME [":" PARAM ("," PARAM)*]          built-in, e.g. minstd, lcg:m=2^31-1,a=16807,c=0
//!          | "file:" PATH ["," FORMAT]              words from a file
//!          | "stdin" [":" FORMAT]                    words from standard input
//!          | "cmd:" COMMAND ["," FORMAT]            words from a shell command's stdout
//!          | "pit:" SAMPLER ["@" SPEC]              a sampler's PIT values (default SPEC mt19937)
//!          | VIEW "@" SPEC                          SPEC's words through a view, e.g. low=1@xoroshiro128+
//! VIEW    := "low=" K | "high=" K | "rev" | "byte=" I | "halves" | "fold=" K
//!          | "hash:" HASH ["@" LAYOUT]              a renderer's hash on a counter or a raster
//!          | "family:" SPEC "@" SEEDING [",…"]      many streams of a built-in, side by side
//! PARAM   := KEY "=" NUMBER
//! NUMBER  := decimal | 0x hex | 2^k | 2^k-d | 2^k+d
//! FORMAT  := u8 | u16le | u16be | u32le | u32be | u64le | u64be
//!          | text-u8 | text-u16 | text-u32 | text-u64 | text-f64      (default u32le)
//! ```
//!
//! For `file:` and `cmd:` the format follows the *last* comma, so paths and commands may
//! contain commas as long as a format is given. A built-in NAME is a row of
//! [`GENERATORS`](crate::generator::registry::GENERATORS), which lists the keys it takes:
//! every built-in accepts `seed=N`; `pcg32` also accepts `stream=N`, `lcg` needs `m`, `a`
//! and `c`. `pit:` splits at the first `@`: the sampler spec (`ggx:alpha=0.1`) before it,
//! any generator spec after it, whose seed seeds the stream.
//!
//! A view ([`View`]) applies to any spec, nested ones included (`fold=1@halves@…`), at most
//! eight deep.
//!
//! The renderer's forms `hash:` and `family:` have their own grammar ([`renderer`]):
//! `hash:pcg3d@raster=1920x1080,frames=64`, `family:minstd@seq=1,streams=2^18,depth=32`.
//!
//! The grammar sits above both [`generator`](crate::generator) and
//! [`sampler`](crate::sampler): `pit:` builds a sampler from the sampler registry, and the
//! other forms build generators; neither of those modules refers to specs.

mod listing;
mod number;
mod params;
mod renderer;

pub use crate::generator::builtin::{BuiltInSpec, DocumentedPeriod};
pub use listing::{BUILT_INS, FORMS, Listed};
pub use number::{parse_count, parse_number};

use crate::generator::core::Generator;
use crate::generator::family::Family;
use crate::generator::hash::Hash;
use crate::generator::hash::source::{HashGenerator, Layout};
use crate::generator::lcg::LcgParams;
use crate::generator::registry;
use crate::generator::seed::Seed;
use crate::generator::stream::{Endian, Format, Source, StreamGenerator};
use crate::generator::view::ViewGenerator;
pub use crate::generator::view::{VIEWS, View};
use crate::sampler::pit::PitGenerator;
use crate::{Error, Result};
use std::fmt;
use std::path::PathBuf;

/// Deepest nesting of `pit:` drivers accepted (a warp driven by another warp's PIT stream
/// is a meaningful test; a thousand of them is a typo, and would recurse as deep).
const MAX_PIT_DEPTH: usize = 8;

/// Deepest nesting of views accepted (`fold=1@halves@…` is two).
const MAX_VIEW_DEPTH: usize = 8;

/// A parsed generator spec.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GeneratorSpec {
    /// A built-in generator: its row and the parameters the spec gave.
    BuiltIn(BuiltInSpec),
    /// A finite stream of words.
    Stream {
        /// Where the bytes come from.
        source: Source,
        /// How they become words.
        format: Format,
    },
    /// Another spec's words through a [`View`] ([`ViewGenerator`]).
    View {
        /// The transform.
        view: View,
        /// The source it transforms.
        inner: Box<GeneratorSpec>,
    },
    /// The PIT values of a sampler's marginals, drawn from another generator
    /// ([`PitGenerator`]).
    Pit {
        /// The sampler spec (validated when parsed).
        sampler: String,
        /// The generator that drives it.
        inner: Box<GeneratorSpec>,
    },
    /// A hash evaluated on a counter or a raster ([`HashGenerator`]).
    Hash {
        /// The hash.
        hash: Hash,
        /// How its inputs are laid out.
        layout: Layout,
        /// The seed the spec gives (`seed=S`): the first counter value or frame.
        seed: Option<u64>,
    },
    /// Many streams of one built-in ([`Family`]).
    Family {
        /// The family.
        family: Family,
        /// The seed the spec gives (`seed=S`).
        seed: Option<u64>,
    },
}

impl From<BuiltInSpec> for GeneratorSpec {
    fn from(b: BuiltInSpec) -> Self {
        GeneratorSpec::BuiltIn(b)
    }
}

/// Split `PATH_OR_COMMAND[,FORMAT]` at the last comma (default format u32le).
fn split_format(body: &str, what: &str) -> Result<(String, Format)> {
    match body.rsplit_once(',') {
        Some((head, fmt)) => Ok((head.to_string(), Format::parse(fmt.trim(), what)?)),
        None => Ok((body.to_string(), DEFAULT_FORMAT)),
    }
}

/// The format of a stream that names none.
const DEFAULT_FORMAT: Format = Format::Binary {
    width: 32,
    endian: Endian::Little,
};

impl GeneratorSpec {
    /// Parse a spec (see the module docs for the grammar).
    pub fn parse(spec: &str) -> Result<Self> {
        Self::parse_at(spec, 0)
    }

    fn parse_at(spec: &str, views: usize) -> Result<Self> {
        let spec = spec.trim();
        if let Some((head, inner)) = spec.split_once('@')
            && let Some(view) = View::parse(head)
        {
            let view = view?;
            if views + 1 > MAX_VIEW_DEPTH {
                return Err(Error::invalid(
                    format!("generator `{spec}`"),
                    format!("views nested more than {MAX_VIEW_DEPTH} deep"),
                ));
            }
            return Ok(GeneratorSpec::View {
                view,
                inner: Box::new(GeneratorSpec::parse_at(inner, views + 1)?),
            });
        }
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
                    None => DEFAULT_FORMAT,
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
            "hash" => {
                let (hash, layout, seed) = renderer::parse_hash(rest.unwrap_or(""), &what)?;
                if let Some(s) = seed
                    && s > u32::MAX as u64
                {
                    return Err(Error::invalid(
                        format!("{what}: seed"),
                        format!("a hash's first input is a 32-bit word, got {s}"),
                    ));
                }
                return Ok(GeneratorSpec::Hash { hash, layout, seed });
            }
            "family" => {
                let (family, seed) = renderer::parse_family(rest.unwrap_or(""), &what, |s| {
                    GeneratorSpec::parse(s).map(|g| g.built_in().cloned())
                })?;
                return Ok(GeneratorSpec::Family { family, seed });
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
                crate::sampler::registry::build(sampler)?;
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
        let Some(generator) = registry::find(name) else {
            return Err(Error::unknown(
                "generator",
                name,
                BUILT_INS.iter().map(|b| b.name),
            ));
        };
        Ok(params::parse(generator, params, &what)?.into())
    }

    /// The built-in generator it names, if it is one.
    pub fn built_in(&self) -> Option<&BuiltInSpec> {
        match self {
            GeneratorSpec::BuiltIn(b) => Some(b),
            GeneratorSpec::Stream { .. }
            | GeneratorSpec::Pit { .. }
            | GeneratorSpec::View { .. }
            | GeneratorSpec::Hash { .. }
            | GeneratorSpec::Family { .. } => None,
        }
    }

    /// The seed written in the spec, if any.
    pub fn spec_seed(&self) -> Option<u64> {
        match self {
            GeneratorSpec::Stream { .. } => None,
            GeneratorSpec::Pit { inner, .. } | GeneratorSpec::View { inner, .. } => {
                inner.spec_seed()
            }
            GeneratorSpec::Hash { seed, .. } | GeneratorSpec::Family { seed, .. } => *seed,
            _ => self.built_in().and_then(BuiltInSpec::seed),
        }
    }

    /// Whether the generator can be seeded (built-ins) or is a fixed finite stream.
    pub fn is_seedable(&self) -> bool {
        match self {
            GeneratorSpec::Stream { .. } => false,
            GeneratorSpec::Pit { inner, .. } | GeneratorSpec::View { inner, .. } => {
                inner.is_seedable()
            }
            GeneratorSpec::Hash { .. } | GeneratorSpec::Family { .. } => true,
            _ => self.built_in().is_some_and(|b| b.generator().seedable()),
        }
    }

    /// Whether building it reads standard input (which can be read only once).
    pub fn reads_stdin(&self) -> bool {
        match self {
            GeneratorSpec::Stream { source, .. } => matches!(source, Source::Stdin),
            GeneratorSpec::Pit { inner, .. } | GeneratorSpec::View { inner, .. } => {
                inner.reads_stdin()
            }
            _ => false,
        }
    }

    /// The spec whose seed seeds this one: itself, or what a `pit:` source or a view is
    /// drawn from (innermost first).
    pub fn driver(&self) -> &GeneratorSpec {
        match self {
            GeneratorSpec::Pit { inner, .. } | GeneratorSpec::View { inner, .. } => inner.driver(),
            other => other,
        }
    }

    /// The LCG structure, for exact checks that need no stream.
    pub fn lcg_params(&self) -> Option<LcgParams> {
        self.built_in().and_then(BuiltInSpec::lcg_params)
    }

    /// The period of a generator without LCG structure, as its authors establish it.
    pub fn documented_period(&self) -> Option<DocumentedPeriod> {
        self.built_in().and_then(|b| b.generator().period.clone())
    }

    /// The spec without its seed, in canonical form (`minstd`, `lcg:m=2^32,a=69069,c=1`).
    pub fn canonical(&self) -> String {
        match self {
            GeneratorSpec::Stream { source, format } => match source {
                Source::File(p) => format!("file:{},{}", p.display(), format.name()),
                Source::Stdin => format!("stdin:{}", format.name()),
                Source::Command(c) => format!("cmd:{c},{}", format.name()),
            },
            GeneratorSpec::Pit { sampler, inner } => format!("pit:{sampler}@{}", inner.canonical()),
            GeneratorSpec::View { view, inner } => format!("{view}@{}", inner.canonical()),
            GeneratorSpec::Hash { hash, layout, .. } => {
                format!("hash:{}@{}", hash.name(), layout.canonical())
            }
            GeneratorSpec::Family { family, .. } => family.canonical(),
            GeneratorSpec::BuiltIn(b) => b.canonical(),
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
        self.build_part(seed, None)
    }

    /// Whether the source is a shell command's output (under a view or `pit:` too).
    pub fn is_command(&self) -> bool {
        self.stream_source()
            .is_some_and(|s| matches!(s, Source::Command(_)))
    }

    /// Whether the source is a file's words (under a view or `pit:` too).
    pub fn is_file(&self) -> bool {
        self.stream_source()
            .is_some_and(|s| matches!(s, Source::File(_)))
    }

    /// Where a stream source's bytes come from (under a view or `pit:` too).
    fn stream_source(&self) -> Option<&Source> {
        match self {
            GeneratorSpec::Stream { source, .. } => Some(source),
            GeneratorSpec::Pit { inner, .. } | GeneratorSpec::View { inner, .. } => {
                inner.stream_source()
            }
            _ => None,
        }
    }

    /// Build part of a stream source: a shard's share of a file's words
    /// ([`StreamGenerator::open_shard`]) or its format only, no words
    /// ([`StreamGenerator::format_only`]); under a view or `pit:` the inner stream is the
    /// one split. A seedable source is built whole (its checks
    /// share their streams by units, see `check::battery`); `None` builds the source whole.
    pub fn build_part(&self, seed: Seed, part: Option<StreamPart>) -> Result<Box<dyn Generator>> {
        match self {
            GeneratorSpec::Stream { source, format } => Ok(Box::new(match part {
                None => StreamGenerator::open(source, *format, self.canonical())?,
                Some(StreamPart::Shard(i, n)) => {
                    StreamGenerator::open_shard(source, *format, self.canonical(), i, n)?
                }
                Some(StreamPart::FormatOnly) => {
                    StreamGenerator::format_only(*format, self.canonical())
                }
            })),
            GeneratorSpec::Pit { sampler, inner } => Ok(Box::new(PitGenerator::new(
                crate::sampler::registry::build(sampler)?,
                inner.build_part(seed, part)?,
            ))),
            GeneratorSpec::View { view, inner } => Ok(Box::new(ViewGenerator::new(
                *view,
                inner.build_part(seed, part)?,
            )?)),
            GeneratorSpec::Hash { hash, layout, .. } => {
                let start = seed.within(32, &self.canonical())? as u32;
                Ok(Box::new(HashGenerator::new(*hash, *layout, start)))
            }
            GeneratorSpec::Family { family, .. } => Ok(Box::new(family.build(seed)?)),
            GeneratorSpec::BuiltIn(b) => b.build(seed),
        }
    }
}

/// Which part of a stream source [`GeneratorSpec::build_part`] opens.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StreamPart {
    /// Share `.0` (from 0) of `.1` of a file's words, for `run --shard`.
    Shard(u32, u32),
    /// The word format alone: no file is opened and no word can be read.
    FormatOnly,
}

impl fmt::Display for GeneratorSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.canonical())
    }
}
