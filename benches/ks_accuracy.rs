//! Run time against error for every Kolmogorov–Smirnov method, in every regime, against
//! `fixtures/reference/ks_two_sided.csv`; writes `reports/ks_error_vs_time.svg`.
//!
//! Run: `cargo bench --bench ks_accuracy` (about a minute: the exact recursion at
//! n = 10^5 is timed too).

use plotters::prelude::*;
use rngharness::stats::ks::{self, method};
use rngharness::stats::{ecdf, kolmogorov, ks_perron, ks_table};
use std::collections::BTreeMap;
use std::hint::black_box;
use std::time::{Duration, Instant};

#[path = "../tests/reference_values.rs"]
mod reference_values;
use reference_values::{ln_dec, rel_err as err};

/// Mean time of `f` over enough repetitions to fill ~20 ms (at least one call).
fn time<F: FnMut() -> (f64, f64)>(mut f: F) -> Duration {
    let start = Instant::now();
    let mut reps = 0u32;
    while reps == 0 || (start.elapsed() < Duration::from_millis(20) && reps < 100_000) {
        black_box(f());
        reps += 1;
    }
    start.elapsed() / reps
}

fn regime(n: u64, d: f64) -> Option<&'static str> {
    let nf = n as f64;
    let nd = nf * d;
    if nd <= 1.0 || d >= 1.0 - 1.0 / nf {
        None // exact closed forms; every method but those is meaningless there
    } else if d >= 0.5 || nd * d >= ks::UPPER_ND2 {
        Some("upper (nd²≥5)")
    } else if nd * d <= ks::MATRIX_MAX_ND2 {
        Some("lower (nd²≤0.5)")
    } else {
        Some("centre")
    }
}

type Method = (&'static str, fn(u64, f64) -> Option<(f64, f64)>);

fn methods() -> Vec<Method> {
    vec![
        ("chosen", |n, d| {
            let p = ks::pvalue(n, d).ok()?;
            Some((p.ln_one_minus_p(), p.ln_p()))
        }),
        ("recursion", |n, d| {
            // exact but O(n^1.5): only where it finishes in reasonable time
            (n as f64 * n as f64 * d <= 3e7).then(|| method::poisson_recursion(n, d))
        }),
        ("matrix", |n, d| {
            let m = 2.0 * (n as f64 * d).ceil();
            (m <= 300.0 && n as f64 * d * d <= ks::MATRIX_MAX_ND2).then(|| {
                let lc = method::durbin_matrix(n, d);
                (lc, (-lc.exp()).ln_1p())
            })
        }),
        ("table", ks_table::ln_tails),
        ("eigenpairs", ks_perron::ln_tails),
        ("pelz_good", |n, d| Some(method::pelz_good(n, d))),
        ("2·smirnov", |n, d| Some(method::two_smirnov(n, d))),
        ("asymptotic", |n, d| Some(method::asymptotic(n, d))),
    ]
}

fn main() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/fixtures/reference/ks_two_sided.csv"
    );
    let text = std::fs::read_to_string(path).expect("reference file");
    let rows: Vec<(u64, f64, f64, f64)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].parse().unwrap(),
                f[1].parse().unwrap(),
                ln_dec(f[2]),
                ln_dec(f[3]),
            )
        })
        .collect();

    // (method, regime, n) → (max error, total time, count)
    let mut acc: BTreeMap<(&str, &str, u64), (f64, Duration, u32)> = BTreeMap::new();
    for (name, f) in methods() {
        for &(n, d, rc, rs) in &rows {
            let Some(reg) = regime(n, d) else { continue };
            let Some((lc, ls)) = f(n, d) else { continue };
            let e = err(lc, rc).max(err(ls, rs));
            let t = time(|| f(n, d).unwrap());
            let a = acc
                .entry((name, reg, n))
                .or_insert((0.0, Duration::ZERO, 0));
            a.0 = a.0.max(e);
            a.1 += t;
            a.2 += 1;
        }
    }
    println!("Two-sided KS: max relative error (both tails) against ks_two_sided.csv, mean time");
    println!(
        "{:<11} {:<16} {:>7} {:>5} {:>12} {:>12}",
        "method", "regime", "n", "rows", "max rel err", "time/eval"
    );
    let mut points: BTreeMap<&str, Vec<(f64, f64, u64)>> = BTreeMap::new();
    for (&(name, reg, n), &(e, t, c)) in &acc {
        let mean = t / c;
        println!(
            "{name:<11} {reg:<16} {n:>7} {c:>5} {e:>12.2e} {:>12?}",
            mean
        );
        points
            .entry(name)
            .or_default()
            .push((mean.as_secs_f64(), e.clamp(1e-17, 10.0), n));
    }

    // The speed targets.
    println!("\nSpeed targets");
    let xs = [0.3, 0.8, 1.0, 1.5, 2.5, 5.0];
    let t = time(|| {
        let mut s = 0.0;
        for &x in &xs {
            s += kolmogorov::sf(black_box(x)) + kolmogorov::cdf(black_box(x));
        }
        (s, 0.0)
    });
    println!(
        "kolmogorov::sf + cdf: {:?} per evaluation (target < 1 µs)",
        t / (2 * xs.len() as u32)
    );
    // One p-value for n ≤ 10^5 in < 1 ms: the slowest d per n over a grid of x = √n·d
    // from the support edge to the far upper tail (44 values, geometric, 0.01 … 40).
    println!("ks::pvalue, slowest over x = √n·d ∈ [0.01, 40] (44 values; target < 1 ms):");
    let grid: Vec<f64> = (0..44)
        .map(|i| 0.01 * (4000.0f64).powf(i as f64 / 43.0))
        .collect();
    for &n in &[
        10u64, 100, 300, 1_000, 2_000, 5_000, 10_000, 20_000, 50_000, 100_000,
    ] {
        let (mut worst, mut at, mut over) = (Duration::ZERO, 0.0, 0);
        for &x in &grid {
            let d = x / (n as f64).sqrt();
            if d >= 1.0 {
                continue;
            }
            let t = time(|| {
                let p = ks::pvalue(n, d).unwrap();
                (p.ln_p(), 0.0)
            });
            if t > Duration::from_millis(1) {
                over += 1;
            }
            if t > worst {
                (worst, at) = (t, x);
            }
        }
        println!("  n = {n:>6}: slowest {worst:>12?} at x = {at:.3}; {over} grid points over 1 ms");
    }
    let mut s: u64 = 1;
    let mut u: Vec<f64> = (0..10_000_000)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect();
    let t0 = Instant::now();
    let fast = ecdf::ks_statistics_unsorted(&u).unwrap();
    let one_pass = t0.elapsed();
    let t0 = Instant::now();
    let st = ecdf::ks_statistics(&mut u).unwrap();
    let sorted = t0.elapsed();
    println!(
        "KS statistic of 10^7 uniforms: one pass over n cells {one_pass:?}, bucket sort then scan \
         {sorted:?} (ratio {:.1}; D = {:.3e} and {:.3e})",
        sorted.as_secs_f64() / one_pass.as_secs_f64(),
        fast.d,
        st.d
    );

    if let Err(e) = plot(&points) {
        eprintln!("plot failed: {e}");
    }
}

fn plot(points: &BTreeMap<&str, Vec<(f64, f64, u64)>>) -> Result<(), Box<dyn std::error::Error>> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/reports");
    std::fs::create_dir_all(dir)?;
    let file = format!("{dir}/ks_error_vs_time.svg");
    let root = SVGBackend::new(&file, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Two-sided KS: max relative error vs time per evaluation",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d((1e-8f64..3.0).log_scale(), (1e-17f64..10.0).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("time per evaluation [s]")
        .y_desc("max relative error (per n and regime; ≥ 10 drawn at 10)")
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()?;
    let colours = [
        RED,
        BLUE,
        GREEN,
        MAGENTA,
        CYAN,
        BLACK,
        RGBColor(230, 140, 0),
        RGBColor(120, 60, 160),
        RGBColor(120, 120, 120),
    ];
    for (i, (name, pts)) in points.iter().enumerate() {
        let c = colours[i % colours.len()];
        chart
            .draw_series(
                pts.iter()
                    .map(|&(t, e, _)| Circle::new((t, e), 4, c.filled())),
            )?
            .label(*name)
            .legend(move |(x, y)| Circle::new((x, y), 4, c.filled()));
    }
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(1e-8, 1e-12), (3.0, 1e-12)],
        BLACK.mix(0.4),
    )))?;
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .draw()?;
    root.present()?;
    println!("wrote {file}");
    Ok(())
}
