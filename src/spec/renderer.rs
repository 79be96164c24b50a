//! The renderer's sources: `hash:NAME[@LAYOUT]`, a hash evaluated as a shader calls it, and
//! `family:SPEC@SEEDING[,…]`, many streams of one built-in read side by side.
//!
//! ```text
//! HASH_SPEC   := "hash:" HASH ["@" LAYOUT ("," OPTION)*]
//! LAYOUT      := "counter"                       inputs s, s + 1, …  (the default)
//!              | "raster=" W "x" H               pixels x fastest, then y, then frames
//! OPTION      := "frames=" F                     the raster holds F frames, then repeats
//!              | "seed=" S                       the first counter value or frame (< 2^32)
//! FAMILY_SPEC := "family:" SPEC "@" SEEDING ("," FAMILY_KEY)*
//! SEEDING     := "seq" ["=" BASE]                stream k seeded with BASE + k
//!              | "hash=" HASH                    stream k seeded with HASH(base + k)
//!              | "stream"                        PCG32 stream id k (SPEC = pcg32)
//!              | "jump"                          the k-th jump-ahead substream
//! FAMILY_KEY  := "streams=" N | "depth=" D | "order=" ("across" | "serial") | "seed=" S
//! ```
//!
//! W and H are decimal (1..=65536); the other numbers take the usual syntax (`2^18`). The
//! family's SPEC is a built-in without `@`; the split is at the last `@`. Defaults: N = 4096
//! streams, D = 16 outputs each, read across.

use super::number::{parse_number, parse_u64};
use crate::generator::builtin::BuiltInSpec;
use crate::generator::family::{Family, Order, Seeding};
use crate::generator::hash::Hash;
use crate::generator::hash::source::Layout;
use crate::{Error, Result};

/// Largest raster side.
const MAX_SIDE: u64 = 1 << 16;

/// A parsed `hash:` body: the hash, its layout and a seed if the spec gives one.
pub(crate) fn parse_hash(body: &str, what: &str) -> Result<(Hash, Layout, Option<u64>)> {
    let (name, rest) = match body.split_once('@') {
        Some((n, r)) => (n, Some(r)),
        None => (body, None),
    };
    if name.trim().is_empty() {
        return Err(Error::invalid(
            what.to_string(),
            "no hash: use hash:NAME[@LAYOUT] (see `rngharness list`)",
        ));
    }
    let hash = Hash::parse(name)?;
    let Some(rest) = rest else {
        return Ok((hash, Layout::Counter, None));
    };
    let mut items = rest.split(',').map(str::trim);
    let first = items.next().unwrap_or("");
    let mut layout = match first.split_once('=') {
        None if first == "counter" => Layout::Counter,
        Some(("raster", size)) => {
            let (w, h) = size.split_once('x').ok_or_else(|| {
                Error::invalid(
                    format!("{what}: raster"),
                    format!("expected WxH (e.g. raster=1920x1080), got `{size}`"),
                )
            })?;
            let side = |s: &str, key: &str| -> Result<u32> {
                let v = s.trim().parse::<u64>().map_err(|_| {
                    Error::invalid(
                        format!("{what}: raster {key}"),
                        format!("expected a decimal number, got `{s}`"),
                    )
                })?;
                if !(1..=MAX_SIDE).contains(&v) {
                    return Err(Error::invalid(
                        format!("{what}: raster {key}"),
                        format!("must be in 1..=65536, got {v}"),
                    ));
                }
                Ok(v as u32)
            };
            Layout::Raster {
                width: side(w, "width")?,
                height: side(h, "height")?,
                frames: None,
            }
        }
        _ => {
            return Err(Error::invalid(
                format!("{what}: `{first}`"),
                "the layout is `counter` or `raster=WxH`",
            ));
        }
    };
    let mut seed = None;
    for item in items {
        match item.split_once('=') {
            Some(("frames", v)) => {
                let f = parse_u64(v, &format!("{what}: frames"))?;
                match &mut layout {
                    Layout::Raster { frames, .. } if (1..=u32::MAX as u64).contains(&f) => {
                        *frames = Some(f as u32)
                    }
                    Layout::Raster { .. } => {
                        return Err(Error::invalid(
                            format!("{what}: frames"),
                            format!("must be in 1..2^32, got {f}"),
                        ));
                    }
                    Layout::Counter => {
                        return Err(Error::invalid(
                            format!("{what}: frames"),
                            "a counter has no frames: use raster=WxH,frames=F",
                        ));
                    }
                }
            }
            Some(("seed", v)) => seed = Some(parse_u64(v, &format!("{what}: seed"))?),
            _ => {
                return Err(Error::invalid(
                    format!("{what}: `{item}`"),
                    "unknown option; a hash layout takes frames=F and seed=S",
                ));
            }
        }
    }
    Ok((hash, layout, seed))
}

/// A parsed `family:` body and its seed, if given. `inner` parses the generator's spec into
/// the built-in it names (`None` for any other source).
pub(crate) fn parse_family(
    body: &str,
    what: &str,
    inner: impl Fn(&str) -> Result<Option<BuiltInSpec>>,
) -> Result<(Family, Option<u64>)> {
    let Some((gen_spec, rest)) = body.rsplit_once('@') else {
        return Err(Error::invalid(
            what.to_string(),
            "use family:SPEC@SEEDING (seq, seq=B, hash=NAME, stream, jump)",
        ));
    };
    let Some(b) = inner(gen_spec)? else {
        return Err(Error::invalid(
            what.to_string(),
            format!("a family's streams are a built-in generator, not `{gen_spec}`"),
        ));
    };
    if b.seed().is_some() {
        return Err(Error::invalid(
            what.to_string(),
            "the streams' seeds come from the seeding: give seed=S after `@`",
        ));
    }
    let mut items = rest.split(',').map(str::trim);
    let first = items.next().unwrap_or("");
    let seeding = match first.split_once('=') {
        None if first == "seq" => Seeding::Seq { base: None },
        None if first == "stream" => Seeding::PcgStream,
        None if first == "jump" => Seeding::Jump,
        Some(("seq", v)) => Seeding::Seq {
            base: Some(parse_u64(v, &format!("{what}: seq"))?),
        },
        Some(("hash", h)) => Seeding::Hashed(Hash::parse(h)?),
        _ => {
            return Err(Error::invalid(
                format!("{what}: `{first}`"),
                "the seeding is seq, seq=B, hash=NAME, stream or jump",
            ));
        }
    };
    let (mut streams, mut depth, mut order, mut seed) = (4096, 16, Order::Across, None);
    for item in items {
        let number = |v: &str, key: &str| -> Result<u64> {
            let field = format!("{what}: {key}");
            u64::try_from(parse_number(v, &field)?)
                .map_err(|_| Error::invalid(field, format!("`{v}` is too large")))
        };
        match item.split_once('=') {
            Some(("streams", v)) => streams = number(v, "streams")?,
            Some(("depth", v)) => depth = number(v, "depth")?,
            Some(("seed", v)) => seed = Some(number(v, "seed")?),
            Some(("order", "across")) => order = Order::Across,
            Some(("order", "serial")) => order = Order::Serial,
            _ => {
                return Err(Error::invalid(
                    format!("{what}: `{item}`"),
                    "a family takes streams=N, depth=D, order=across|serial and seed=S",
                ));
            }
        }
    }
    Ok((Family::new(b, seeding, streams, depth, order, what)?, seed))
}
