//! Cost of the battery per consumed word against the raw cost of generating that word (words
//! through the trait in batches, summed), measured in the same run: for each profile, the checks run on MT19937 (and the other
//! good generators), and we report wall time, summed check time (CPU), words consumed, and
//! the ratios (check time per word) / (generation time per word).
//!
//! Run: `cargo bench --bench battery` (all profiles) or `cargo bench --bench battery -- smoke`.

use rngharness::check::{Battery, BatteryOptions};
use rngharness::generator::{BATCH, Seed};
use rngharness::profile::Profile;
use rngharness::spec::GeneratorSpec;
use std::hint::black_box;
use std::time::Instant;

fn raw_ns_per_word(spec: &GeneratorSpec) -> f64 {
    let mut g = spec.build(Seed::Exact(12345)).unwrap();
    let mut buf = vec![0u64; BATCH];
    let n = 1u64 << 26;
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        let mut acc = 0u64;
        let mut left = n;
        while left > 0 {
            let k = left.min(BATCH as u64) as usize;
            g.fill_words(&mut buf[..k]);
            acc = buf[..k].iter().fold(acc, |a, &w| a.wrapping_add(w));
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
    for (name, _) in rngharness::profile::BUILT_IN {
        if !filter.is_empty() && !filter.iter().any(|f| f == name) {
            continue;
        }
        let profile = Profile::built_in(name).unwrap();
        println!("profile `{name}`");
        println!(
            "{:<14} {:>10} {:>10} {:>12} {:>11} {:>11} {:>9} {:>9}",
            "generator",
            "wall s",
            "check s",
            "words",
            "ns/word",
            "raw ns/w",
            "cpu ratio",
            "wall ratio"
        );
        for name_g in ["mt19937", "pcg32", "xoshiro256++", "splitmix64"] {
            let spec = GeneratorSpec::parse(name_g).unwrap();
            let raw = raw_ns_per_word(&spec);
            let battery = Battery {
                checks: profile.build_checks().unwrap(),
            };
            let shared = spec.build(Seed::Exact(12345)).unwrap();
            let t = Instant::now();
            let r = battery
                .run(&spec, 12345, shared, &BatteryOptions::default(), |_| {})
                .unwrap();
            let wall = t.elapsed().as_secs_f64();
            let cpu: f64 = r.checks.iter().map(|c| c.seconds).sum();
            let words: u64 = r.checks.iter().map(|c| c.outcome.samples).sum();
            if words == 0 {
                println!(
                    "{name_g:<14} {wall:>10.3} {cpu:>10.3} {:>12} (no words drawn)",
                    0
                );
                continue;
            }
            let per = cpu * 1e9 / words as f64;
            let per_wall = wall * 1e9 / words as f64;
            println!(
                "{name_g:<14} {wall:>10.3} {cpu:>10.3} {words:>12} {per:>11.2} {raw:>11.2} {:>9.2} {:>9.2}",
                per / raw,
                per_wall / raw
            );
        }
        println!();
    }
}
