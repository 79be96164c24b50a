//! ns per output of every built-in generator through the `Generator` trait (a boxed trait
//! object, words fetched in batches with `fill_words`), next to the same generator called
//! directly (for LCGs their concrete batch path, statically dispatched; for the others their
//! own `next_u32`/`next_u64` written into the same batch buffer), as a ratio; plus the LCG reduction paths side by
//! side (MINSTD's Mersenne fold against a plain 128-bit remainder, and against MT19937).
//!
//! Run: `cargo bench --bench generators`. Each figure is the best of 7 runs of 2^25 words.

use rngharness::generator::lcg::{General, Lcg, LcgParams, Mersenne32, Pow2, Wrap64};
use rngharness::generator::{Generator, Seed, adapt, modern, mt};
use rngharness::spec::GeneratorSpec;
use std::hint::black_box;
use std::time::Instant;

const WORDS: u64 = 1 << 25;
const REPS: usize = 7;

fn best_ns(mut f: impl FnMut() -> u64) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..REPS {
        let t = Instant::now();
        black_box(f());
        best = best.min(t.elapsed().as_secs_f64() * 1e9 / WORDS as f64);
    }
    best
}

/// ns per word of `fill` writing batches of [`BATCH`](rngharness::generator::BATCH) words,
/// each batch summed: the loop every buffered measurement shares.
fn buffered_ns(mut fill: impl FnMut(&mut [u64])) -> f64 {
    let mut buf = vec![0u64; rngharness::generator::BATCH];
    best_ns(|| {
        let mut acc = 0u64;
        let mut left = WORDS;
        while left > 0 {
            let n = left.min(buf.len() as u64) as usize;
            fill(&mut buf[..n]);
            for &w in &buf[..n] {
                acc = acc.wrapping_add(w);
            }
            left -= n as u64;
        }
        acc
    })
}

/// The generator's own word function written into a batch buffer and summed: the same
/// memory traffic as the trait path, without the trait object.
#[inline(never)]
fn direct_buffered(mut step: impl FnMut() -> u64) -> f64 {
    buffered_ns(|buf| {
        for slot in buf {
            *slot = step();
        }
    })
}

fn direct(mut step: impl FnMut() -> u64) -> f64 {
    best_ns(|| {
        let mut acc = 0u64;
        for _ in 0..WORDS {
            acc = acc.wrapping_add(step());
        }
        acc
    })
}

fn through_trait(spec: &str, seed: u64) -> f64 {
    let mut g: Box<dyn Generator> = GeneratorSpec::parse(spec)
        .unwrap()
        .build(Seed::Exact(seed))
        .unwrap();
    buffered_ns(|buf| {
        g.fill_words(buf);
    })
}

fn lcg<R: rngharness::generator::lcg::Reduce>(m: u128, a: u128, c: u128, r: R) -> Lcg<R> {
    Lcg::new(
        LcgParams::new(m, a, c, "bench").unwrap(),
        12345,
        "bench".into(),
        r,
    )
}

fn main() {
    println!("ns per output, best of {REPS} × 2^25 words");
    println!(
        "{:<44} {:>8} {:>8} {:>7}",
        "generator", "direct", "trait", "ratio"
    );
    // Warm up (frequency scaling, page faults) before the first measured row.
    let mut warm = lcg((1 << 31) - 1, 16807, 0, Mersenne32::new(31));
    black_box((batched(&mut warm), through_trait("minstd", 1)));
    let mut rows: Vec<(&str, f64, f64)> = Vec::new();
    let mut m = lcg((1 << 31) - 1, 16807, 0, Mersenne32::new(31));
    rows.push(("minstd", batched(&mut m), through_trait("minstd", 12345)));
    let mut m = lcg((1 << 31) - 1, 48271, 0, Mersenne32::new(31));
    rows.push(("minstd2", batched(&mut m), through_trait("minstd2", 12345)));
    let mut m = lcg(1 << 31, 65539, 0, Pow2::new(31));
    rows.push(("randu", batched(&mut m), through_trait("randu", 12345)));
    let mut m = lcg(1 << 31, 1103515245, 12345, Pow2::new(31));
    rows.push(("ansic", batched(&mut m), through_trait("ansic", 12345)));
    let mut m = lcg(1 << 64, 6364136223846793005, 1442695040888963407, Wrap64);
    rows.push((
        "lcg:m=2^64 (wrapping)",
        batched(&mut m),
        through_trait(
            "lcg:m=2^64,a=6364136223846793005,c=1442695040888963407",
            12345,
        ),
    ));
    let mut m = lcg(1_000_000_007, 48271, 11, General::new(1_000_000_007));
    rows.push((
        "lcg:m=1000000007 (128-bit remainder)",
        batched(&mut m),
        through_trait("lcg:m=1000000007,a=48271,c=11", 12345),
    ));
    let mut m = mt::Mt19937::new(12345);
    rows.push((
        "mt19937",
        direct_buffered(|| m.step()),
        through_trait("mt19937", 12345),
    ));
    let mut m = mt::Mt19937_64::new(12345);
    rows.push((
        "mt19937-64",
        direct_buffered(|| m.step()),
        through_trait("mt19937-64", 12345),
    ));
    let mut m = modern::pcg32(12345, modern::PCG32_DEFAULT_STREAM);
    rows.push((
        "pcg32",
        direct_buffered(|| adapt::next_u32(m.inner_mut()) as u64),
        through_trait("pcg32", 12345),
    ));
    let mut m = modern::xoshiro256pp(12345);
    rows.push((
        "xoshiro256++",
        direct_buffered(|| adapt::next_u64(m.inner_mut())),
        through_trait("xoshiro256++", 12345),
    ));
    let mut m = modern::splitmix64(12345);
    rows.push((
        "splitmix64",
        direct_buffered(|| adapt::next_u64(m.inner_mut())),
        through_trait("splitmix64", 12345),
    ));
    let mut worst: f64 = 0.0;
    for (name, d, t) in &rows {
        println!("{name:<44} {d:>8.3} {t:>8.3} {:>7.3}", t / d);
        worst = worst.max(t / d);
    }
    println!("largest trait/direct ratio: {worst:.3} (target < 1.10)");

    // The Mersenne fold against the general remainder, on MINSTD itself, one step at a time
    // (latency-bound) and batched (8 independent lanes by jump-ahead), against MT19937.
    let mut fold = lcg((1 << 31) - 1, 16807, 0, Mersenne32::new(31));
    let mut rem = lcg((1 << 31) - 1, 16807, 0, General::new((1 << 31) - 1));
    let mut mtw = mt::Mt19937::new(12345);
    let (f, r, t) = (
        direct(|| fold.step()),
        direct(|| rem.step()),
        direct(|| mtw.step()),
    );
    let mut fold = lcg((1 << 31) - 1, 16807, 0, Mersenne32::new(31));
    let mut rem = lcg((1 << 31) - 1, 16807, 0, General::new((1 << 31) - 1));
    let (fb, rb) = (batched(&mut fold), batched(&mut rem));
    println!(
        "\nMINSTD, one step at a time: Mersenne fold {f:.3} ns, 128-bit remainder {r:.3} ns ({:.2}x)",
        r / f
    );
    println!(
        "MINSTD, batched: Mersenne fold {fb:.3} ns, 128-bit remainder {rb:.3} ns ({:.2}x)",
        rb / fb
    );
    println!(
        "MINSTD batched / MT19937 output: {:.2} (target about 1, not 2.5)",
        fb / t
    );
}

/// A concrete LCG's own batch path, statically dispatched: the baseline for the trait object.
#[inline(never)]
fn batched<R: rngharness::generator::lcg::Reduce>(g: &mut Lcg<R>) -> f64 {
    buffered_ns(|buf| {
        Generator::fill_words(g, buf);
    })
}
