//! Cost of testing a warp: sampling plus the KS check and the chi-square for 10^7
//! cosine-hemisphere directions (targets on the 2-core reference machine: KS + chi-square
//! ≤ 0.3 s wall, chi-square alone ≤ 0.15 s), broken into phases, with the ratio to plain
//! generation of the 2·10^7 uniforms it consumes, measured in the same run; plus the PIT
//! stream's cost per word. Wall times depend on the machine's load: quote them with it.
//!
//! Run: `cargo bench --bench samplers`. Each figure is the best of 3 runs, in wall time and
//! in the process's user + system CPU time over the same run (from `/proc/self/stat`, 10 ms
//! ticks): on a machine shared with other work the CPU time is the figure that does not
//! depend on the load, and the wall time on an idle 2-core machine is about CPU / 2 for the
//! parallel phases. Also: reading 10^7 rows of `x,y,z` text (`--file`) and a `.f32` file.

use rngharness::generator::draw::stream_uniforms;
use rngharness::generator::{Generator, Seed};
use rngharness::sampler::file::{self, Columns};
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

/// User + system CPU seconds of this process so far (Linux; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the command's closing parenthesis: utime and stime are the 12th and
    // 13th, in clock ticks (100 a second on Linux).
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<f64> = rest
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|v| v.parse().ok())
        .collect();
    f.iter().sum::<f64>() / 100.0
}

/// The best wall time of `REPS` runs, and the CPU time of that run.
fn best_cpu(mut f: impl FnMut() -> f64) -> (f64, f64) {
    let mut b = (f64::INFINITY, 0.0);
    for _ in 0..REPS {
        let c = cpu_seconds();
        let t = Instant::now();
        black_box(f());
        let w = t.elapsed().as_secs_f64();
        if w < b.0 {
            b = (w, cpu_seconds() - c);
        }
    }
    b
}

fn best(f: impl FnMut() -> f64) -> f64 {
    best_cpu(f).0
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
        best_cpu(|| {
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
    let gen_cpu = best_cpu(|| {
        let mut g = mt();
        let mut acc = 0.0;
        stream_uniforms(g.as_mut(), words, |b| acc += b[0]).unwrap();
        acc
    });
    let (t_ks, c_ks) = run_with(true, false);
    let (t_both, c_both) = run_with(true, true);
    let (t_chi2, c_chi2) = run_with(false, true);
    // Sample files of 10^7 directions: text (x,y,z, 17 significant digits) and raw f32.
    let dir = std::env::temp_dir().join(format!("rngharness-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (text_path, f32_path) = (dir.join("dirs.csv"), dir.join("dirs.f32"));
    {
        use std::io::Write as _;
        let mut g = mt();
        let mut text = std::io::BufWriter::new(std::fs::File::create(&text_path).unwrap());
        let mut raw = std::io::BufWriter::new(std::fs::File::create(&f32_path).unwrap());
        stream_points(s.as_ref(), g.as_mut(), N, |p: &[Point]| {
            for q in p {
                writeln!(text, "{:e},{:e},{:e}", q[0], q[1], q[2]).unwrap();
                for v in q {
                    raw.write_all(&(*v as f32).to_le_bytes()).unwrap();
                }
            }
        })
        .unwrap();
    }
    let domain = s.domain();
    let (t_text, c_text) = best_cpu(|| {
        let p = file::read_samples(&text_path, &domain, Columns::Auto).unwrap();
        p.len() as f64
    });
    let (t_f32, c_f32) = best_cpu(|| {
        let p = file::read_samples(&f32_path, &domain, Columns::Auto).unwrap();
        p.len() as f64
    });
    let text_mb = std::fs::metadata(&text_path).map_or(0, |m| m.len()) as f64 / 1e6;
    let _ = std::fs::remove_dir_all(&dir);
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
        "  plain generation (CPU, user + sys)    {:>8.3} s wall, {:.2} s CPU",
        gen_cpu.0, gen_cpu.1
    );
    println!(
        "  sampling + KS check (run_sampler)     {:>8.3} s wall, {:.2} s CPU  = {:.1}× plain generation",
        t_ks,
        c_ks,
        t_ks / t_gen
    );
    println!(
        "  sampling + KS + chi-square            {:>8.3} s wall, {:.2} s CPU  = {:.1}× plain generation  [target ≤ 0.3 s wall]",
        t_both,
        c_both,
        t_both / t_gen
    );
    println!(
        "  sampling + chi-square only            {:>8.3} s wall, {:.2} s CPU  = {:.1}× plain generation  [target ≤ 0.15 s wall]",
        t_chi2,
        c_chi2,
        t_chi2 / t_gen
    );
    println!(
        "  reading 10^7 rows of x,y,z text ({text_mb:.0} MB) {:>8.3} s wall, {:.2} s CPU  [target ≤ 1 s]",
        t_text, c_text
    );
    println!(
        "  reading 10^7 rows of raw f32           {:>8.3} s wall, {:.2} s CPU",
        t_f32, c_f32
    );
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "  load average while measuring: {} (cores: {})",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" "),
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    println!(
        "  PIT stream: {:.2} ns per word ({:.1}× plain generation per uniform)",
        t_pitgen * 1e9 / words as f64,
        t_pitgen / t_gen
    );
}
