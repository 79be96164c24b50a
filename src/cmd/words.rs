//! `gen`: a generator's words or uniforms on stdout, to pipe into other tools.

use crate::cmd::args::{GenArgs, GenFormat};
use rngharness::generator::Seed;
use rngharness::profile::DEFAULT_SEED;
use rngharness::run::plan::seed_for;
use rngharness::spec::GeneratorSpec;
use rngharness::spec::parse_count;
use rngharness::{Error, Result};
use std::io::Write;

/// `rngharness gen SPEC`.
pub fn command(args: &GenArgs) -> Result<u8> {
    let spec = GeneratorSpec::parse(&args.spec)?;
    let count = parse_count(&args.count, "--count")?;
    let seed = seed_for(&spec, args.seed, DEFAULT_SEED)?;
    let mut g = spec.build(Seed::Exact(seed))?;
    let bits = g.bits();
    if args.format == GenFormat::U32 && bits > 32 {
        return Err(Error::invalid(
            "--format u32",
            format!(
                "`{}` emits {bits}-bit words: use --format u64, hex or bin",
                spec
            ),
        ));
    }
    let map = g.uniform_map();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
    let mut buf = vec![0u64; rngharness::generator::BATCH];
    let mut left = count;
    let mut line = String::new();
    let result: std::io::Result<()> = (|| {
        while left > 0 {
            let want = left.min(buf.len() as u64) as usize;
            let got = g.fill_words(&mut buf[..want]);
            for &w in &buf[..got] {
                match args.format {
                    GenFormat::U32 | GenFormat::U64 => {
                        line.clear();
                        use std::fmt::Write as _;
                        let _ = writeln!(line, "{w}");
                        out.write_all(line.as_bytes())?;
                    }
                    GenFormat::Hex => writeln!(out, "{w:#x}")?,
                    GenFormat::F64 => writeln!(out, "{:.17e}", map.map(w))?,
                    GenFormat::Bin if bits <= 32 => out.write_all(&(w as u32).to_le_bytes())?,
                    GenFormat::Bin => out.write_all(&w.to_le_bytes())?,
                }
            }
            left -= got as u64;
            if got < want {
                break;
            }
        }
        out.flush()
    })();
    match result {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(0),
        Err(e) => return Err(Error::io("stdout", e)),
        Ok(()) => {}
    }
    if let Some(e) = g.take_error() {
        return Err(e);
    }
    if left > 0 {
        return Err(Error::stream(
            spec.canonical(),
            format!("ended after {} of {count} words", count - left),
        ));
    }
    Ok(0)
}
