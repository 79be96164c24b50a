//! A full-raster check of one hash: `interstream` over pcg3d's 1920×1080 raster × 64 frames
//! (3 words per pixel, 4.0·10^8 words), against plain generation of the same words, measured
//! in the same run. Target: ≤ 10 s.

use rngharness::check::api::{CheckInput, NoProgress};
use rngharness::check::{self, CheckParams};
use rngharness::generator::Seed;
use rngharness::spec::GeneratorSpec;
use rngharness::stats::Bands;
use std::time::Instant;

fn main() {
    let text = "hash:pcg3d@raster=1920x1080,frames=64";
    let spec = GeneratorSpec::parse(text).unwrap();
    let words: u64 = 1920 * 1080 * 64 * 3;
    // Baseline: generating the words.
    let mut g = spec.build(Seed::Exact(0)).unwrap();
    let mut buf = vec![0u64; 4096];
    let t0 = Instant::now();
    let mut left = words;
    let mut x = 0u64;
    while left > 0 {
        let n = left.min(buf.len() as u64) as usize;
        g.fill_words(&mut buf[..n]);
        x ^= buf[n - 1];
        left -= n as u64;
    }
    let raw = t0.elapsed().as_secs_f64();
    std::hint::black_box(x);
    // The check over the full raster.
    let (id, params) = CheckParams::parse("interstream").unwrap();
    let c = check::build(&id, &params).unwrap();
    let mut g = spec.build(Seed::Exact(0)).unwrap();
    let t0 = Instant::now();
    let mut input = CheckInput {
        spec: &spec,
        generator: g.as_mut(),
        seed: Some(0),
        run_samples: words,
        bands: Bands::default(),
        progress: &NoProgress,
    };
    let o = c.run(&mut input).unwrap();
    let check_s = t0.elapsed().as_secs_f64();
    assert_eq!(o.samples, words);
    println!("{text}: {words} words");
    println!(
        "  generate only   {raw:7.2} s  {:5.2} ns/word",
        raw * 1e9 / words as f64
    );
    println!(
        "  interstream     {check_s:7.2} s  {:5.2} ns/word  ratio {:.2}  (target ≤ 10 s: {})",
        check_s * 1e9 / words as f64,
        check_s / raw,
        if check_s <= 10.0 { "met" } else { "MISSED" }
    );
    println!(
        "  verdict {:?}, p = {:?}",
        o.verdict,
        o.p_value.map(|p| p.p())
    );
}
