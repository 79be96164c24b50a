//! Throughput of a progressive run (`run SPEC --until SIZE`) against raw generation, measured
//! in the same run: for each generator, (1) raw generation through the trait in blocks (one
//! thread), (2) each streaming check fed on one thread (ns per word), (3) the whole run
//! through the library to 2^31 bytes on all cores (reader thread + checks on the pool): wall
//! time, CPU time (user + system, from /proc/self/stat), GB/s, CPU per word / raw generation
//! per word, and the ratio to PractRand 0.95's single-threaded 12.5 s per GB measured on this
//! machine (a figure, not rerun here: set `PRACTRAND_S_PER_GB` to use your own).
//!
//! Run: `cargo bench --bench progressive` (or `-- xoshiro256++` for one generator).

use rngharness::check::stream;
use rngharness::generator::Seed;
use rngharness::run::progressive::{Options, SavedRun, Until};
use rngharness::run::{Overrides, Quiet, RunPlan, Session};
use rngharness::spec::GeneratorSpec;
use std::hint::black_box;
use std::time::Instant;

const BLOCK: usize = 1 << 16;

/// User + system CPU seconds of this process so far (Linux; clock ticks of 1/100 s).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command's closing parenthesis: utime is the 12th, stime the 13th.
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<f64> = rest
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(0.0))
        .collect();
    if f.len() < 13 {
        return f64::NAN;
    }
    (f[11] + f[12]) / 100.0
}

fn raw_ns_per_word(spec: &GeneratorSpec, n: u64) -> f64 {
    let mut g = spec.build(Seed::Exact(12345)).unwrap();
    let mut buf = vec![0u64; BLOCK];
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        let mut acc = 0u64;
        let mut left = n;
        while left > 0 {
            let k = left.min(BLOCK as u64) as usize;
            g.fill_words(&mut buf[..k]);
            acc = acc.wrapping_add(buf[k - 1]);
            left -= k as u64;
        }
        black_box(acc);
        best = best.min(t.elapsed().as_secs_f64() * 1e9 / n as f64);
    }
    best
}

fn main() {
    let filter: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let practrand: f64 = std::env::var("PRACTRAND_S_PER_GB")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(12.5);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "progressive battery, {cores} cores; PractRand baseline {practrand} s/GB (one thread)"
    );
    for name in ["xoshiro256++", "splitmix64", "pcg32", "mt19937-64"] {
        if !filter.is_empty() && !filter.iter().any(|f| f == name) {
            continue;
        }
        let spec = GeneratorSpec::parse(name).unwrap();
        let g = spec.build(Seed::Exact(1)).unwrap();
        let bits = g.bits();
        let wb = (bits / 8) as u64;
        let n_feed = 1u64 << 24;
        let raw = raw_ns_per_word(&spec, n_feed);
        // Each check alone, one thread.
        let mut words = vec![0u64; BLOCK];
        let mut src = spec.build(Seed::Exact(2)).unwrap();
        let mut per_check = Vec::new();
        let mut accs = stream::battery(bits);
        let mut spent = vec![0f64; accs.len()];
        let mut fed = 0u64;
        while fed < n_feed {
            src.fill_words(&mut words);
            for (a, t) in accs.iter_mut().zip(spent.iter_mut()) {
                let t0 = Instant::now();
                a.feed(&words);
                *t += t0.elapsed().as_secs_f64();
            }
            fed += BLOCK as u64;
        }
        for (a, t) in accs.iter().zip(&spent) {
            per_check.push((stream::label(a.as_ref()), t * 1e9 / fed as f64));
        }
        let checks_ns: f64 = per_check.iter().map(|(_, t)| t).sum();
        // The whole run, all cores.
        let until = 1u64 << 31;
        let overrides = Overrides {
            specs: vec![name.to_string()],
            ..Overrides::default()
        };
        let plan = RunPlan::progressive(&overrides).unwrap();
        let opts = Options {
            until: Until::Bytes(until),
            keep_going: true,
            parallel: true,
            accumulators: None,
        };
        let (c0, t0) = (cpu_seconds(), Instant::now());
        let saved = SavedRun::new(&plan, &overrides, &opts);
        let report = Session::open(&plan)
            .unwrap()
            .run_progressive(&opts, &saved, None, &Quiet)
            .unwrap();
        let (wall, cpu) = (t0.elapsed().as_secs_f64(), cpu_seconds() - c0);
        black_box(&report);
        let gb = until as f64 / (1u64 << 30) as f64;
        let words_run = (until / wb) as f64;
        println!("\n{name} ({bits}-bit words): raw generation {raw:.2} ns/word");
        for (l, t) in &per_check {
            println!("  {l:<40} {t:>7.2} ns/word  ({:.2}× raw)", t / raw);
        }
        println!(
            "  all checks, one thread: {checks_ns:.2} ns/word = {:.2}× raw generation",
            checks_ns / raw
        );
        println!(
            "  run to 2^31 bytes: {wall:.2} s wall, {cpu:.2} s CPU → {:.2} GB/s wall; CPU per word \
             {:.2} ns = {:.2}× raw generation; {:.1}× PractRand's wall time per GB",
            gb / wall,
            cpu * 1e9 / words_run,
            cpu * 1e9 / words_run / raw,
            practrand / (wall / gb)
        );
    }
}
