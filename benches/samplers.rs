//! Cost of testing a warp: sampling plus the KS check and the chi-square for 10^7
//! cosine-hemisphere directions (targets on the 2-core reference machine: KS + chi-square
//! ≤ 0.3 s wall, chi-square alone ≤ 0.15 s), broken into phases, with the ratio to plain
//! generation of the 2·10^7 uniforms it consumes, measured in the same run; plus the PIT
//! stream's cost per word. Wall times depend on the machine's load: quote them with it.
//!
//! Run: `cargo bench --bench samplers`. Each figure is the best of 3 runs.

use rngharness::generator::draw::stream_uniforms;
use rngharness::generator::{Generator, Seed};
use rngharness::sampler::run::{SamplerOptions, run_sampler, stream_points};
use rngharness::sampler::{self, PitGenerator, Point};
use rngharness::spec::GeneratorSpec;
use rngharness::stats::ecdf;
use std::hint::black_box;
use std::time::Instant;

const N: u64 = 10_000_000;
const REPS: usize = 3;

fn mt() -> Box<dyn Generator> {
    GeneratorSpec::parse("mt19937")
        .unwrap()
        .build(Seed::Exact(5489))
        .unwrap()
}

fn best(mut f: impl FnMut() -> f64) -> f64 {
    let mut b = f64::INFINITY;
    for _ in 0..REPS {
        let t = Instant::now();
        black_box(f());
        b = b.min(t.elapsed().as_secs_f64());
    }
    b
}

fn main() {
    let s = sampler::build("cosine-hemisphere").unwrap();
    let words = N * s.dimension() as u64;

    let t_gen = best(|| {
        let mut g = mt();
        let mut acc = 0.0;
        stream_uniforms(g.as_mut(), words, |b| acc += b[0]).unwrap();
        acc
    });
    let t_warp = best(|| {
        let mut g = mt();
        let mut acc = 0.0;
        stream_points(s.as_ref(), g.as_mut(), N, |p: &[Point]| acc += p[0][2]).unwrap();
        acc
    });
    let t_pit = best(|| {
        let mut g = mt();
        let mut cols = vec![
            Vec::with_capacity(N as usize),
            Vec::with_capacity(N as usize),
        ];
        stream_points(s.as_ref(), g.as_mut(), N, |p: &[Point]| {
            s.pit_batch(p, &mut cols)
        })
        .unwrap();
        cols[0][0]
    });
    let t_sort = best(|| {
        let mut g = mt();
        let mut u = vec![0.0; N as usize];
        g.fill_uniforms(&mut u);
        ecdf::ks_statistics(&mut u).unwrap().d
    });
    let t_sort_unit = best(|| {
        let mut g = mt();
        let mut u = vec![0.0; N as usize];
        g.fill_uniforms(&mut u);
        sampler::ks::sort_unit(&mut u);
        ecdf::ks_statistics_sorted(&u).unwrap().d
    });
    let run_with = |ks: bool, chi2: bool| {
        best(|| {
            let mut g = mt();
            let opts = SamplerOptions {
                n: N,
                ks,
                chi2,
                ..Default::default()
            };
            let r = run_sampler(s.as_ref(), g.as_mut(), Some(5489), &opts).unwrap();
            r.n as f64
        })
    };
    let t_ks = run_with(true, false);
    let t_both = run_with(true, true);
    let t_chi2 = run_with(false, true);
    let t_pitgen = best(|| {
        let mut p = PitGenerator::new(sampler::build("cosine-hemisphere").unwrap(), mt());
        let mut buf = vec![0u64; 4096];
        let mut acc = 0u64;
        for _ in 0..(words as usize / 4096) {
            p.fill_words(&mut buf);
            acc = acc.wrapping_add(buf[0]);
        }
        acc as f64
    });

    println!(
        "cosine-hemisphere, n = {N} directions ({words} uniforms from MT19937), best of {REPS}:"
    );
    println!("  plain generation of the uniforms      {:>8.3} s", t_gen);
    println!("  + warp to directions                  {:>8.3} s", t_warp);
    println!("  + PIT of both marginals (columns)     {:>8.3} s", t_pit);
    println!(
        "  10^7 uniforms + stats::ecdf::ks_statistics (n buckets)   {:>8.3} s",
        t_sort
    );
    println!(
        "  10^7 uniforms + sampler::ks::sort_unit + ks_statistics_sorted {:>8.3} s",
        t_sort_unit
    );
    println!(
        "  sampling + KS check (run_sampler)     {:>8.3} s  = {:.1}× plain generation  [acceptance: < 2 s]",
        t_ks,
        t_ks / t_gen
    );
    println!(
        "  sampling + KS + chi-square             {:>8.3} s  = {:.1}× plain generation  [target ≤ 0.3 s]",
        t_both,
        t_both / t_gen
    );
    println!(
        "  sampling + chi-square only             {:>8.3} s  = {:.1}× plain generation  [target ≤ 0.15 s]",
        t_chi2,
        t_chi2 / t_gen
    );
    println!(
        "  PIT stream: {:.2} ns per word ({:.1}× plain generation per uniform)",
        t_pitgen * 1e9 / words as f64,
        t_pitgen / t_gen
    );
}
