//! Cost per word of `gap16` and `fpf` against raw generation, measured in the same run: for
//! each generator, (1) raw generation through the trait in blocks, (2) each check run whole
//! through the check interface (generation included), (3) each streaming form fed the same
//! words on one thread (the check alone). Best of three, one thread, ns per word and the ratio
//! of (2) to (1).
//!
//! Run: `cargo bench --bench gapfpf`.

use rngharness::check::{self, CheckInput, CheckParams, NoProgress, fpf, gap16};
use rngharness::generator::Seed;
use rngharness::spec::GeneratorSpec;
use rngharness::stats::Bands;
use std::hint::black_box;
use std::time::Instant;

const N: u64 = 1 << 26;
const BLOCK: usize = 1 << 16;

fn best_of_three(mut f: impl FnMut()) -> f64 {
    (0..3)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e9 / N as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    println!(
        "{:<14} {:>8} {:>22} {:>9} {:>7} {:>12}",
        "generator", "raw ns", "check", "ns/word", "ratio", "stream ns"
    );
    for spec_text in ["pcg32", "xoshiro256++"] {
        let spec = GeneratorSpec::parse(spec_text).unwrap();
        let mut g = spec.build(Seed::Exact(1)).unwrap();
        let bits = g.bits();
        let mut words = vec![0u64; N as usize];
        let raw = best_of_three(|| {
            for chunk in words.chunks_mut(BLOCK) {
                g.fill_words(chunk);
            }
            black_box(words[0]);
        });
        for (text, make) in [
            ("gap16:n=2^26", gap16::accumulator as fn(u32) -> _),
            ("fpf:n=2^26", fpf::accumulator),
        ] {
            let (id, params) = CheckParams::parse(text).unwrap();
            let c = check::build(&id, &params).unwrap();
            let whole = best_of_three(|| {
                let mut g = spec.build(Seed::Exact(2)).unwrap();
                let mut input = CheckInput {
                    spec: &spec,
                    generator: g.as_mut(),
                    seed: Some(2),
                    run_samples: N,
                    bands: Bands::default(),
                    progress: &NoProgress,
                };
                black_box(c.run(&mut input).unwrap());
            });
            let streamed = best_of_three(|| {
                let mut a = make(bits);
                for chunk in words.chunks(BLOCK) {
                    a.feed(chunk);
                }
                black_box(a.words());
            });
            println!(
                "{spec_text:<14} {raw:>8.2} {text:>22} {whole:>9.2} {:>7.2} {streamed:>12.2}",
                whole / raw
            );
        }
    }
}
