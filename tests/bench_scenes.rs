//! The estimators with known answers and the run-time-against-error bench.
//!
//! Statistical assertions use fixed seeds, so each either always passes or always fails; the
//! false-alarm rates below are the probabilities, over seeds, that a correct estimator fails.
//! Heavier runs are `#[ignore]`d: `cargo test --release -- --ignored bench_scenes`.

use rngharness::bench::{self, BenchConfig, BenchReport, Estimator, NoBenchProgress, Strategy};
use rngharness::generator::Seed;
use rngharness::spec::GeneratorSpec;

/// Allowed distance of the fitted slope from −1/2. With 64 seeds one RMSE has a relative
/// error near 1/√128 ≈ 9 % (more for the heavy-tailed roulette estimators), so over the 9
/// doublings 16 … 4096 the slope's standard error is ≈ 0.017–0.025 (the `slope_se` the
/// bench reports for these runs is 0.01–0.03): 0.05 is 2–3 standard errors, a false alarm
/// of roughly 0.3–4 % per assertion.
const SLOPE_TOL: f64 = 0.05;
/// Bias within this many standard errors: the mean of 64 estimates of ≥ 16 paths is near
/// normal (t with 63 degrees of freedom): false alarm ≈ 0.08 % per assertion.
const BIAS_Z: f64 = 3.5;
/// Generators that should show no defect on the furnace and the sky.
const GOOD: &[&str] = &["mt19937", "pcg32", "minstd"];

fn small(scene: Estimator, gens: &[&str]) -> BenchConfig {
    BenchConfig {
        generators: gens.iter().map(|s| s.to_string()).collect(),
        seeds: 64,
        min_samples: 16,
        max_samples: 4096,
        seed: 20261213,
        ..BenchConfig::new(scene)
    }
}

fn run(cfg: &BenchConfig) -> BenchReport {
    bench::run(cfg, &NoBenchProgress).expect("the bench runs")
}

#[test]
fn closed_forms_match_quadrature() {
    // Furnace: the truncated Neumann series summed term by term.
    let rho = bench::estimators::FURNACE_ALBEDO;
    let sum: f64 = (0..=bench::estimators::FURNACE_DEPTH)
        .map(|k| rho.powi(k as i32))
        .sum();
    assert!((Estimator::Furnace.exact(Strategy::Uniform) - sum).abs() < 1e-15);
    assert!((Estimator::Furnace.exact(Strategy::UniformRr) - 1.0 / (1.0 - rho)).abs() < 1e-15);
    // Sky: E = 2π ∫₀^{π/2} (1 + cos θ) cos θ sin θ dθ by the composite midpoint rule with
    // 100 000 intervals (error ~ h²/24 · max|f''| < 1e-9), against π + 2π/3.
    let m = 100_000;
    let h = std::f64::consts::FRAC_PI_2 / m as f64;
    let e: f64 = (0..m)
        .map(|i| {
            let t = (i as f64 + 0.5) * h;
            (1.0 + t.cos()) * t.cos() * t.sin() * h
        })
        .sum::<f64>()
        * 2.0
        * std::f64::consts::PI;
    let pi = std::f64::consts::PI;
    assert!((e - (pi + 2.0 * pi / 3.0)).abs() < 1e-8, "E = {e}");
    let rho_s = bench::estimators::SKY_ALBEDO;
    assert!((Estimator::Sky.exact(Strategy::Cosine) - rho_s * e / pi).abs() < 1e-8);
    // Lattice trap: a 48³ product midpoint rule. It is exact here: linear in u₁, and the
    // cosine term sums to 0 over the 48 equally spaced u₃ (roots of unity).
    let k = 48;
    let mut q = 0.0;
    for i in 0..k {
        for j in 0..k {
            for l in 0..k {
                let (u1, u2, u3) = (
                    (i as f64 + 0.5) / k as f64,
                    (j as f64 + 0.5) / k as f64,
                    (l as f64 + 0.5) / k as f64,
                );
                let t: f64 = 9.0 * u1 - 6.0 * u2 + u3;
                q += 2.0 * u1 * (1.0 + (2.0 * pi * (t - t.floor())).cos());
            }
        }
    }
    q /= (k * k * k) as f64;
    assert!(
        (q - Estimator::LatticeTrap.exact(Strategy::Plain)).abs() < 1e-12,
        "{q}"
    );
}

#[test]
fn long_mt_runs_agree_with_the_exact_values() {
    // 2^18 paths of MT19937 per (scene, strategy); each estimate must lie within 4 standard
    // errors; false alarm 6e-5 per assertion. Per-path standard deviations, exact: furnace
    // uniform fixed depth √0.49255 (the recursion E[S_k²] = 1 + 2ρE[S_{k−1}] + (4ρ²/3)E[S_{k−1}²]
    // solved in exact rationals for K = 8), roulette √5 (uniform) and √2 (cosine), sky
    // √(61ρ²/45) and √(ρ²/18), trap 1 (see the scene docs).
    let n: u64 = 1 << 18;
    let cases = [
        (Estimator::Furnace, Strategy::Uniform, 0.49255f64.sqrt()),
        (Estimator::Furnace, Strategy::UniformRr, 5f64.sqrt()),
        (Estimator::Furnace, Strategy::CosineRr, 2f64.sqrt()),
        (
            Estimator::Sky,
            Strategy::Uniform,
            (61.0f64 / 45.0).sqrt() * 0.75,
        ),
        (Estimator::Sky, Strategy::Cosine, 0.75 / 18f64.sqrt()),
        (Estimator::LatticeTrap, Strategy::Plain, 1.0),
    ];
    for (scene, st, sd) in cases {
        let mut g = GeneratorSpec::parse("mt19937")
            .unwrap()
            .build(Seed::Exact(5489))
            .unwrap();
        let e = bench::estimators::estimate(scene, st, g.as_mut(), n).unwrap();
        let z = (e - scene.exact(st)) / (sd / (n as f64).sqrt());
        assert!(z.abs() < 4.0, "{scene:?} {st:?}: {e} (z = {z:.2})");
    }
    // Cosine sampling at fixed depth: the path weight is ρ exactly, so every estimate is the
    // exact value (ρ = 1/2 makes every partial sum exact in binary).
    let mut g = GeneratorSpec::parse("mt19937")
        .unwrap()
        .build(Seed::Exact(1))
        .unwrap();
    let e = bench::estimators::estimate(Estimator::Furnace, Strategy::Cosine, g.as_mut(), 1000)
        .unwrap();
    assert!((e - Estimator::Furnace.exact(Strategy::Cosine)).abs() < 1e-14);
}

#[test]
fn randu_triples_lie_on_the_trap_planes() {
    // RANDU: x_{n+2} = 6x_{n+1} − 9x_n (mod 2^31), so 9u₁ − 6u₂ + u₃ is an integer.
    let mut g = GeneratorSpec::parse("randu")
        .unwrap()
        .build(Seed::Exact(1))
        .unwrap();
    let mut u = vec![0.0; 3 * 10_000];
    g.fill_uniforms(&mut u);
    for t in u.chunks_exact(3) {
        let s = 9.0 * t[0] - 6.0 * t[1] + t[2];
        assert_eq!(s, s.round());
    }
    let r = rngharness::theory::spectral::spectral_test(1 << 31, 65539, 1, 3).unwrap();
    assert_eq!(r.dims[1].shortest, vec![9, -6, 1]);
}

#[test]
fn furnace_and_sky_converge_at_the_monte_carlo_rate() {
    for scene in [Estimator::Furnace, Estimator::Sky] {
        let r = run(&small(scene, GOOD));
        for c in &r.configs {
            let what = format!("{} {} {}", r.scene, c.generator, c.strategy);
            if c.zero_variance {
                // Only the furnace with cosine sampling at fixed depth has a constant weight.
                assert_eq!(
                    (scene, c.strategy.as_str()),
                    (Estimator::Furnace, "cosine"),
                    "{what}"
                );
                assert!(c.points.iter().all(|p| p.rmse < 1e-12), "{what}");
                continue;
            }
            let slope = c.slope.expect("a slope");
            assert!((slope + 0.5).abs() <= SLOPE_TOL, "{what}: slope {slope}");
            let z = c.bias_z.expect("a standard error");
            assert!(z.abs() <= BIAS_Z, "{what}: bias z = {z}");
        }
        // Cosine importance sampling has the smaller error at equal samples for every
        // generator (sky: variance ratio 24.4; furnace with roulette: 5 against 2; at fixed
        // depth cosine has zero variance). Compared at equal n through the RMSE, which the
        // fixed seeds make deterministic — the time-weighted efficiency is a benchmark
        // figure, and a loaded machine's timing noise once reversed it here.
        let last_rmse = |c: &rngharness::bench::ConfigResult| c.points.last().unwrap().rmse;
        for g in &r.configs {
            let find = |st: &str| {
                r.configs
                    .iter()
                    .find(|c| c.generator == g.generator && c.strategy == st)
                    .unwrap()
            };
            for (uniform, cosine) in [("uniform", "cosine"), ("uniform-rr", "cosine-rr")] {
                if g.strategy == uniform {
                    let cos = find(cosine);
                    assert!(
                        cos.zero_variance || last_rmse(cos) < last_rmse(g),
                        "{}: {cosine} RMSE {} vs {uniform} {}",
                        g.generator,
                        last_rmse(cos),
                        last_rmse(g)
                    );
                }
            }
        }
    }
}

#[test]
fn the_lattice_trap_catches_randu_only() {
    let r = run(&small(Estimator::LatticeTrap, &["mt19937", "randu"]));
    let mt = &r.configs[0];
    let randu = &r.configs[1];
    assert_eq!(randu.generator, "randu");
    // RANDU converges to ∫ 4u₁ = 2: bias +1 (its per-path variance is 4/3).
    assert!((randu.bias - 1.0).abs() < 0.05, "{}", randu.bias);
    assert!(randu.bias_z.unwrap() > 100.0, "{:?}", randu.bias_z);
    assert!(randu.slope.unwrap().abs() < 0.1, "{:?}", randu.slope);
    assert!(mt.bias_z.unwrap().abs() <= BIAS_Z, "{:?}", mt.bias_z);
    assert!((mt.slope.unwrap() + 0.5).abs() <= SLOPE_TOL);
}

#[test]
fn deterministic_given_the_seed() {
    let cfg = BenchConfig {
        seeds: 4,
        max_samples: 256,
        ..small(Estimator::Furnace, &["pcg32", "minstd"])
    };
    let strip = |r: &BenchReport| -> Vec<Vec<(f64, f64, f64, f64)>> {
        r.configs
            .iter()
            .map(|c| {
                c.points
                    .iter()
                    .map(|p| (p.mean, p.bias_se, p.variance, p.rmse))
                    .collect()
            })
            .collect()
    };
    let a = run(&cfg);
    let b = run(&cfg);
    assert_eq!(strip(&a), strip(&b));
    let slopes = |r: &BenchReport| r.configs.iter().map(|c| c.slope).collect::<Vec<_>>();
    assert_eq!(slopes(&a), slopes(&b));
    let c = run(&BenchConfig { seed: 7, ..cfg });
    assert_ne!(strip(&a), strip(&c));
}

fn bin(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    crate::common::bin()
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the binary runs")
}

#[test]
fn cli_writes_json_csv_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin(
        dir.path(),
        &[
            "bench",
            "--scene",
            "sky",
            "--gen",
            "pcg32",
            "--seeds",
            "4",
            "--max-samples",
            "128",
            "--out",
            "r",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("r/bench-sky.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(json["configs"].as_array().unwrap().len(), 2);
    assert!(json["configs"][0]["slope"].is_number());
    let csv = std::fs::read_to_string(dir.path().join("r/bench-sky.csv")).unwrap();
    // Header + 2 strategies × 4 sample counts (16, 32, 64, 128).
    assert_eq!(csv.lines().count(), 1 + 2 * 4);
    for f in ["r/bench-sky-samples.svg", "r/bench-sky-time.svg"] {
        assert!(
            std::fs::read_to_string(dir.path().join(f))
                .unwrap()
                .contains("<svg")
        );
    }
    // --json - puts the JSON on stdout.
    let out = bin(
        dir.path(),
        &[
            "bench",
            "--scene",
            "lattice-trap",
            "--gen",
            "mt19937",
            "--seeds",
            "2",
            "--max-samples",
            "32",
            "--json",
            "-",
            "-q",
        ],
    );
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["scene"], "lattice-trap");
}

#[test]
fn bad_input_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["--scene", "furnaec"],
            "unknown estimator scene `furnaec` (did you mean `furnace`?)",
        ),
        (&["--scene", "sky", "--max-samples", "0"], "--max-samples"),
        (&["--scene", "sky", "--min-samples", "0"], "--min-samples"),
        (&["--scene", "sky", "--seeds", "1"], "--seeds"),
        (
            &["--scene", "sky", "--strategy", "cosine-rr"],
            "does not apply to scene `sky`",
        ),
        (&["--scene", "sky", "--gen", "nope"], "unknown generator"),
        (
            &[
                "--scene",
                "sky",
                "--min-samples",
                "64",
                "--max-samples",
                "32",
            ],
            "--max-samples",
        ),
    ];
    for (args, msg) in cases {
        let mut a = vec!["bench"];
        a.extend_from_slice(args);
        let out = bin(dir.path(), &a);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(msg), "{args:?}: {err}");
    }
}

/// The default bench on every scene with 32 seeds up to 2^16 paths.
/// `cargo test --release -- --ignored default_bench_on_every_scene`
#[test]
#[ignore]
fn default_bench_on_every_scene() {
    for scene in [Estimator::Furnace, Estimator::Sky, Estimator::LatticeTrap] {
        let r = run(&BenchConfig {
            max_samples: 1 << 16,
            ..BenchConfig::new(scene)
        });
        for c in &r.configs {
            if c.zero_variance || (scene == Estimator::LatticeTrap && c.generator == "randu") {
                continue;
            }
            assert!(
                (c.slope.unwrap() + 0.5).abs() <= SLOPE_TOL,
                "{scene:?} {}",
                c.generator
            );
            assert!(
                c.bias_z.unwrap().abs() <= BIAS_Z,
                "{scene:?} {}",
                c.generator
            );
        }
    }
}

/// `bench` on one generator, JSON on stdout: the exit status and the report.
fn gated(scene: &str, generator: &str, extra: &[&str]) -> (Option<i32>, serde_json::Value) {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec![
        "bench",
        "--scene",
        scene,
        "--gen",
        generator,
        "--seeds",
        "16",
        "--max-samples",
        "512",
        "--seed",
        "1",
        "--json",
        "-",
        "-q",
    ];
    args.extend_from_slice(extra);
    let out = bin(dir.path(), &args);
    let v = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!("{e}: {}", String::from_utf8_lossy(&out.stderr));
    });
    (out.status.code(), v)
}

#[test]
fn bench_fails_a_biased_configuration_and_passes_an_unbiased_one() {
    // Before, `bench` exited 0 whatever it measured. RANDU on the lattice trap converges to
    // 2 instead of 1 (its triples lie on the planes the integrand peaks on): fail, exit 1.
    let (code, v) = gated("lattice-trap", "randu", &[]);
    assert_eq!(code, Some(1), "{v}");
    let c = &v["configs"][0];
    assert!(c["bias_z"].as_f64().unwrap() > 5.0, "{c}");
    assert_eq!(c["verdict"]["kind"], "fail", "{c}");
    assert!(v["gate"].as_str().unwrap().contains("5 standard errors"));
    // MT19937 converges to 1: pass, exit 0 (with 16 seeds the false-alarm rate is 1.6e-4;
    // the seed is fixed, so the test is deterministic).
    let (code, v) = gated("lattice-trap", "mt19937", &[]);
    assert_eq!(code, Some(0), "{v}");
    for c in v["configs"].as_array().unwrap() {
        assert_eq!(c["verdict"]["kind"], "pass", "{c}");
    }
    // Zero variance (the furnace at fixed depth with cosine sampling) is judged on its bias,
    // not on a z made of rounding noise: it passes.
    let (code, v) = gated("furnace", "mt19937", &[]);
    assert_eq!(code, Some(0), "{v}");
    assert!(
        v["configs"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["zero_variance"] == true && c["verdict"]["kind"] == "pass"),
        "{v}"
    );
}
