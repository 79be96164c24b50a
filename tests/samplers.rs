//! Sampler tests: every built-in warp passes, every control fails, inverses round-trip, pdfs
//! integrate to 1, external samples from another program, the user API, the PIT stream, the
//! battery checks, and bad input.
//!
//! Statistical tests use MT19937 seeded with 5489 (its reference seed) unless stated. Under
//! the null a check lands outside the pass band [1e-3, 1 − 1e-3] with probability 2e-3, so a
//! correct warp's two checks false-alarm with probability ≤ 4e-3 per seed; with the seed fixed
//! each test either always passes or always fails. (Correct inverse-transform warps driven by
//! one seed give nearly the same p-values: their exact CDFs map the points back to the same
//! uniforms.) Controls are required to fail with p < 1e-6 on the smaller tail.
//!
//! Heavy acceptance runs are `#[ignore]`d:
//! `cargo test --release --test tests -- --ignored samplers::` (about 10 s).

use rngharness::check::{self, CheckInput, CheckParams, NoProgress};
use rngharness::generator::draw::derive_seed;
use rngharness::generator::{Generator, Seed};
use rngharness::outcome::{Outcome, Verdict};
use rngharness::sampler::file::{self, Columns};
use rngharness::sampler::run::{
    CHUNK_POINTS, Collector, SamplerOptions, SamplerRun, collect_points, run_sampler, stream_points,
};
use rngharness::sampler::{self, Domain, PitGenerator, SAMPLERS, chi2, ks};
use rngharness::spec::GeneratorSpec;
use rngharness::stats::{Bands, PValue};
use rngharness::warp_test::WarpTest;
use std::f64::consts::PI;
use std::process::Command;

/// The controls must fail beyond this (smaller tail of the p-value).
const CONTROL_P: f64 = 1e-6;

/// Round trips: |u − inverse(sample(u))| (circular for the azimuth coordinate). The warps
/// lose at most a few ulps of the uniforms except where a square root is conditioned badly
/// (u₁ → 0 in √u₁ and back via r²): 1e-9 leaves a millionfold margin over 1e-15 measured.
const ROUND_TRIP_TOL: f64 = 1e-9;

/// Round trips in point space, |p − sample(inverse(p))|: a square root at 0 turns an ulp of
/// u (2.2e-16) into √ulp = 1.5e-8 in the point (z = √(1 − u₁) at u₁ → 1), so 1e-7.
const POINT_TRIP_TOL: f64 = 1e-7;

/// Tolerance of the numerically integrated pdf's total: the cell rule is good to ~1e-12 per
/// cell on ~500 cells (chi2::CELL_TOLERANCE), so 1e-9 flags only real errors.
const INTEGRAL_TOL: f64 = 1e-9;

fn mt(seed: u64) -> Box<dyn rngharness::Generator> {
    GeneratorSpec::parse("mt19937")
        .unwrap()
        .build(Seed::Exact(seed))
        .unwrap()
}

fn run(name: &str, n: u64, seed: u64) -> SamplerRun {
    let s = sampler::build(name).unwrap();
    let opts = SamplerOptions {
        n,
        ..Default::default()
    };
    run_sampler(s.as_ref(), mt(seed).as_mut(), Some(seed), &opts).unwrap()
}

fn warps() -> Vec<&'static str> {
    SAMPLERS
        .iter()
        .filter(|s| s.kind == sampler::Kind::Warp)
        .map(|s| s.name)
        .collect()
}

fn controls() -> Vec<&'static str> {
    SAMPLERS
        .iter()
        .filter(|s| s.kind == sampler::Kind::Control)
        .map(|s| s.name)
        .collect()
}

fn in_pass_band(p: &PValue) -> bool {
    p.p() >= 1e-3 && p.one_minus_p() >= 1e-3
}

fn assert_passes(r: &SamplerRun) {
    for (test, p) in r.p_values() {
        assert!(
            in_pass_band(&p),
            "{} {test}: p = {:e}, 1 − p = {:e}\n{}",
            r.sampler,
            p.p(),
            p.one_minus_p(),
            r.summary()
        );
    }
    assert_eq!(r.verdict(), Verdict::Pass, "{}", r.summary());
    let c = r.chi2.as_ref().unwrap();
    assert!(
        (c.pdf_integral - 1.0).abs() < INTEGRAL_TOL,
        "{}",
        r.summary()
    );
}

fn smaller_tail(p: &PValue) -> f64 {
    p.p().min(p.one_minus_p())
}

/// Each warp's own seed, derived from 5489 and its name: correct inverse-transform warps
/// driven by one seed map back to the same uniforms and give nearly the same p-values, so
/// "every warp passes" on one seed would be one test, not ten.
fn warp_seed(name: &str) -> u64 {
    derive_seed(5489, name) & 0xffff_ffff
}

/// Independent seeds: on one shared seed every warp with φ = 2πu₂ has the very same φ
/// marginal (the same p-value to the last bit), so "every warp passes" was one test of φ;
/// with each warp's own seed no two φ p-values coincide.
#[test]
fn warps_draw_independent_uniforms() {
    let phi_p = |n: &str, seed: u64| run(n, 1 << 12, seed).ks.unwrap().marginals[1].p_value.p();
    assert_eq!(
        phi_p("cosine-hemisphere", 5489),
        phi_p("uniform-hemisphere", 5489)
    );
    let names = warps();
    let seeds: std::collections::BTreeSet<u64> = names.iter().map(|n| warp_seed(n)).collect();
    assert_eq!(seeds.len(), names.len());
    let ps: Vec<f64> = names.iter().map(|n| phi_p(n, warp_seed(n))).collect();
    for i in 0..ps.len() {
        for j in 0..i {
            assert!(ps[i] != ps[j], "{} and {}: {ps:?}", names[i], names[j]);
        }
    }
}

/// 2^17 points: above the exact-recursion range of `stats::ks` (n > 10^5 uses Pelz–Good,
/// microseconds), so the default suite stays fast.
const CHEAP_N: u64 = 1 << 17;

#[test]
fn every_warp_passes_both_checks_cheap() {
    let names = warps();
    assert_eq!(names.len(), 11);
    for name in names {
        let r = run(name, CHEAP_N, warp_seed(name));
        assert_passes(&r);
        assert_eq!(r.words, 2 * CHEAP_N);
    }
    // Parameterised variants.
    for name in [
        "phong:exponent=0",
        "phong:exponent=200",
        "ggx:alpha=0.05",
        "ggx:alpha=1.5",
    ] {
        assert_passes(&run(name, CHEAP_N, 5489));
    }
    assert_passes(&run("spherical-cap:cos_max=-0.5", CHEAP_N, 5489));
    assert_passes(&run("spherical-cap:cos_max=0.99", CHEAP_N, 5489));
    // Any triangle: a large tilted one, and slivers 1000 and 10^4 times longer than wide
    // (their barycentric coordinates come from cross products: the Gram form lost 4e-9 of
    // ∫pdf at 1000:1).
    for tri in [
        "uniform-triangle:a=1/2/3,b=4/0/-1,c=0/5/2",
        "uniform-triangle:a=0/0/0;b=10/0/0;c=5/0.01/0",
        "uniform-triangle:a=0/0/0;b=10/0/0;c=5/0.001/0",
    ] {
        assert_passes(&run(tri, CHEAP_N, 5489));
    }
}

/// A triangle's vertices are checked: three coordinates each, finite, not on one line; its
/// name is the spec that rebuilds it.
#[test]
fn triangle_vertices_are_validated() {
    let spec = "uniform-triangle:a=1/2/3,b=4/0/-1,c=0/5/2.5";
    assert_eq!(sampler::build(spec).unwrap().name(), spec);
    assert_eq!(
        sampler::build("uniform-triangle").unwrap().name(),
        "uniform-triangle"
    );
    for (spec, says) in [
        ("uniform-triangle:a=0/0/0,b=1/1/1,c=2/2/2", "degenerate"),
        ("uniform-triangle:a=0/0", "not a point"),
        ("uniform-triangle:b=1/x/0", "not a point"),
        ("uniform-triangle:c=inf/0/0", "finite"),
        ("uniform-triangle:d=0/0/0", "unknown parameter"),
    ] {
        let Err(e) = sampler::build(spec) else {
            panic!("{spec} was accepted")
        };
        let e = e.to_string();
        assert!(e.contains(says), "{spec}: {e}");
    }
}

#[test]
fn gross_controls_fail_cheap() {
    // reused u₁: exact marginals (KS passes by construction), degenerate pair (chi-square).
    let r = run("control-reused-u", CHEAP_N, 5489);
    assert!(in_pass_band(&r.ks.as_ref().unwrap().p_value));
    assert!(r.chi2.as_ref().unwrap().p_value.p() < CONTROL_P);
    assert_eq!(r.verdict(), Verdict::Fail);
    // uniform samples claiming the cosine lobe: both fail.
    let r = run("control-uniform-as-cosine", CHEAP_N, 5489);
    assert!(r.ks.as_ref().unwrap().p_value.p() < CONTROL_P);
    assert!(r.chi2.as_ref().unwrap().p_value.p() < CONTROL_P);
    // D_n of uniform z against F = z²: max (z − z²) = ¼ (exact), within sampling error.
    let d = r.ks.as_ref().unwrap().marginals[0].d;
    assert!((d - 0.25).abs() < 0.01, "D_n = {d}");
    // Far below 1e-308 the p-values keep their logarithm (never a bare 0): the marginal's
    // ln P(D_n ≥ ¼) ≈ −2n/16 and the Šidák-combined one is ln 2 above it.
    let k = r.ks.as_ref().unwrap();
    let (lm, lc) = (k.marginals[0].p_value.ln_p(), k.p_value.ln_p());
    assert!(lm.is_finite() && lm < -10_000.0, "{lm}");
    assert!(
        (lc - lm - std::f64::consts::LN_2).abs() < 1e-9,
        "{lc} vs {lm}"
    );
    assert!(r.chi2.as_ref().unwrap().p_value.ln_p().is_finite());
}

#[test]
#[ignore = "acceptance at n = 10^6 (about 3 s in release): cargo test --release --test tests -- --ignored samplers::"]
fn every_warp_passes_both_checks_at_a_million() {
    for name in warps() {
        let r = run(name, 1_000_000, warp_seed(name));
        eprint!("{}", r.summary());
        assert_passes(&r);
    }
}

#[test]
#[ignore = "acceptance at n = 10^6 and 4·10^6 (about 3 s in release): cargo test --release --test tests -- --ignored samplers::"]
fn every_control_fails_at_acceptance_sizes() {
    for name in controls() {
        let n = if name == "control-cosine-exp1.02" {
            4_000_000
        } else {
            1_000_000
        };
        let r = run(name, n, 5489);
        eprint!("{}", r.summary());
        if r.weights.is_some() {
            // A weight control: its directions are right, its weights are not.
            assert_eq!(r.weights_verdict, Some(Verdict::Fail), "{}", r.summary());
            continue;
        }
        let worst = r
            .p_values()
            .iter()
            .map(|(_, p)| smaller_tail(p))
            .fold(1.0, f64::min);
        assert!(worst < CONTROL_P, "{name} not caught:\n{}", r.summary());
        assert_eq!(r.verdict(), Verdict::Fail);
    }
    // The exponent-1.02 control at 4·10^6: √n·D_n ≈ 0.01/e·√n = 7.4 expected (see
    // sampler::controls), far in H's tail.
    let r = run("control-cosine-exp1.02", 4_000_000, 5489);
    let m = &r.ks.as_ref().unwrap().marginals[0];
    assert!(m.sqrt_n_d > 5.0, "√n·D_n = {}", m.sqrt_n_d);
}

fn circular(a: f64, b: f64) -> f64 {
    let d = (a - b).abs();
    d.min(1.0 - d)
}

fn round_trip(name: &str, u: [f64; 2]) {
    let s = sampler::build(name).unwrap();
    let p = s.sample(&u);
    let back = s
        .inverse(&p)
        .unwrap_or_else(|| panic!("{name} has an inverse"));
    // In point space, always.
    let q = s.sample(&back);
    let dist = (0..3).map(|i| (p[i] - q[i]).abs()).fold(0.0, f64::max);
    assert!(
        dist <= POINT_TRIP_TOL,
        "{name} {u:?}: {p:?} → {back:?} → {q:?}"
    );
    assert!(
        (back[0] - u[0]).abs() <= ROUND_TRIP_TOL,
        "{name} {u:?} → {back:?}"
    );
    // In u space, except at the singular points of the map (a pole, the disk's centre, a
    // triangle's vertex A), where u₂ is lost.
    let singular = match s.domain() {
        Domain::Triangle { .. } => u[0] < 1e-12,
        _ => p[0] * p[0] + p[1] * p[1] < 1e-12,
    };
    if singular {
        return;
    }
    let azimuthal = !matches!(
        name,
        "concentric-disk" | "cosine-hemisphere-malley" | "uniform-triangle"
    );
    let d1 = if azimuthal {
        circular(back[1], u[1])
    } else {
        (back[1] - u[1]).abs()
    };
    assert!(d1 <= ROUND_TRIP_TOL, "{name} {u:?} → {back:?}");
}

#[test]
fn inverses_round_trip_on_a_grid() {
    let names: Vec<&str> = warps()
        .into_iter()
        .chain([
            "phong:exponent=3.5",
            "ggx:alpha=0.01",
            "spherical-cap:cos_max=-0.9",
        ])
        .collect();
    for name in &names {
        for i in 0..=40 {
            for j in 0..40 {
                // Include the edges u = 0 and u just below 1.
                let u1 = (i as f64 / 40.0).min(1.0 - f64::EPSILON);
                let u2 = j as f64 / 40.0 + 0.0123;
                round_trip(name, [u1, u2.min(1.0 - f64::EPSILON)]);
            }
        }
    }
    // Controls that have no inverse say so.
    assert!(
        sampler::build("control-reused-u")
            .unwrap()
            .inverse(&[0.0, 0.0, 1.0])
            .is_none()
    );
}

mod prop {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        // A fixed seed and no persistence file: every run tries the same cases, so a failure
    // is reproducible (proptest prints the shrunk input).
    #![proptest_config(ProptestConfig {
        cases: 512,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5a3b_0512),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]
        #[test]
        fn inverses_round_trip(u1 in 0.0f64..1.0, u2 in 0.0f64..1.0, which in 0usize..11) {
            let name = warps()[which];
            round_trip(name, [u1, u2]);
            // The point is on the domain and has positive pdf.
            let s = sampler::build(name).unwrap();
            let p = s.sample(&[u1, u2]);
            prop_assert!(s.domain().manifold_distance(&p) < 1e-12);
            prop_assert!(s.pdf(&p) > 0.0 || p[2] == 0.0 && s.domain() == Domain::hemisphere());
        }
    }
}

/// Every built-in pdf passes the normalization rule (|∫pdf − 1| ≤ 1e-10 + 4 × the
/// quadrature's error estimate) on small and large grids, with an error estimate below
/// 3e-11; the same pdf scaled by 1 + 1e-8 fails it (so the rule sees 1e-8, far below what
/// any chi-square sees).
#[test]
fn every_built_in_pdf_is_normalized_to_1e_10() {
    for name in warps()
        .into_iter()
        .chain(["phong:exponent=500", "ggx:alpha=0.01", "ggx:alpha=5"])
    {
        let s = sampler::build(name).unwrap();
        for (na, nb) in [(4, 4), (36, 36)] {
            let pdf = |p: &[f64; 3]| s.pdf(p);
            let grid = chi2::Grid::new(&pdf, s.domain(), na, nb).unwrap();
            let mut h = chi2::Histogram::new(grid);
            for k in 0..1000u64 {
                h.add(&s.sample(&[
                    (k as f64 + 0.5) / 1000.0,
                    ((k * 7919) % 1000) as f64 / 1000.0,
                ]));
            }
            let r = chi2::chi2_test(&h, &pdf).unwrap();
            assert!(
                !r.not_normalized && r.normalization_error < 3e-11,
                "{name} {na}×{nb}: ∫pdf − 1 = {:e} ± {:e}",
                r.normalization_integral - 1.0,
                r.normalization_error
            );
            assert!((r.pdf_integral - r.normalization_integral).abs() < 1e-10);
            let scaled = |p: &[f64; 3]| s.pdf(p) * (1.0 + 1e-8);
            let r = chi2::chi2_test(&h, &scaled).unwrap();
            assert!(r.not_normalized, "{name}: 1 + 1e-8 passed");
            assert!(
                r.notes.iter().any(|n| n.contains("1.0000000100")),
                "{:?}",
                r.notes
            );
        }
    }
}

#[test]
fn pdf_integrates_to_one_and_cells_match_closed_forms() {
    for name in warps()
        .into_iter()
        .chain(["phong:exponent=500", "ggx:alpha=0.01", "ggx:alpha=5"])
    {
        let s = sampler::build(name).unwrap();
        let pdf = |p: &[f64; 3]| s.pdf(p);
        let grid = chi2::Grid::new(&pdf, s.domain(), 22, 22).unwrap();
        let (probs, zero) = grid.probabilities(&pdf);
        let total: f64 = probs.iter().sum();
        assert!((total - 1.0).abs() < INTEGRAL_TOL, "{name}: ∫pdf = {total}");
        assert!(
            zero.iter().all(|z| !z),
            "{name}: a zero cell inside the support"
        );
        // Equal-probability a edges: each row holds 1/22 of the mass (bisection to 2^-32 of
        // a strip; 1e-4 relative is loose for it).
        for i in 0..22 {
            let row: f64 = probs[i * 22..(i + 1) * 22].iter().sum();
            assert!((row * 22.0 - 1.0).abs() < 1e-4, "{name} row {i}: {row}");
        }
    }
    // Closed forms of single cells (from the marginal CDFs, the pdfs being φ-independent):
    // cosine P(z0 ≤ z ≤ z1, b0 ≤ φ/2π ≤ b1) = (z1² − z0²)(b1 − b0); Phong k:
    // (z1^(k+1) − z0^(k+1))(b1 − b0); GGX: (F(s(z0)) − F(s(z1)))(b1 − b0) with
    // F(s(z)) = (1 − z²)/(α²z² + 1 − z²).
    type Cdf = Box<dyn Fn(f64) -> f64>;
    let cases: Vec<(&str, Cdf)> = vec![
        ("cosine-hemisphere", Box::new(|z: f64| z * z)),
        ("phong:exponent=20", Box::new(|z: f64| z.powi(21))),
        (
            "ggx:alpha=0.3",
            Box::new(|z: f64| 1.0 - (1.0 - z * z) / (0.09 * z * z + 1.0 - z * z)),
        ),
    ];
    for (name, cdf) in cases {
        let s = sampler::build(name).unwrap();
        let pdf = |p: &[f64; 3]| s.pdf(p);
        for (z0, z1, b0, b1) in [
            (0.0, 0.1, 0.0, 0.25),
            (0.5, 0.55, 0.3, 0.31),
            (0.97, 1.0, 0.9, 1.0),
        ] {
            let (got, _) = chi2::cell_probability(&pdf, &s.domain(), (z0, z1), (b0, b1));
            let want = (cdf(z1) - cdf(z0)) * (b1 - b0);
            assert!(
                (got - want).abs() < 1e-13,
                "{name} cell z∈[{z0},{z1}]: {got} vs {want}"
            );
        }
    }
}

/// Where the chart's a is a square (r² on the disk, s² on a triangle), a pdf smooth on the
/// domain has a √a cusp at a = 0 in the chart; the cells are integrated in √a, so the cone
/// 3(1 − r)/π on the disk (radial CDF 3r² − 2r³) and 6x on the unit triangle (x-marginal
/// Beta(2, 2), CDF 3x² − 2x³) come out to 1e-13 in every cell, also those at a = 0.
#[test]
fn cusped_chart_integrands_are_integrated_exactly() {
    let disk = |p: &[f64; 3]| 3.0 * (1.0 - p[0].hypot(p[1])) / PI;
    let radial = |r: f64| 3.0 * r * r - 2.0 * r.powi(3);
    for (a0, a1, b0, b1) in [
        (0.0, 0.01, 0.0, 0.25),
        (0.0, 1.0, 0.0, 1.0),
        (0.3, 0.31, 0.5, 0.6),
    ] {
        let (got, _) = chi2::cell_probability(&disk, &Domain::Disk, (a0, a1), (b0, b1));
        let want = (radial(a1.sqrt()) - radial(a0.sqrt())) * (b1 - b0);
        assert!(
            (got - want).abs() < 1e-13,
            "disk [{a0},{a1}]×[{b0},{b1}]: {got} vs {want}"
        );
    }
    let tri = Domain::Triangle {
        a: [0.0, 0.0, 0.0],
        b: [1.0, 0.0, 0.0],
        c: [0.0, 1.0, 0.0],
    };
    let six_x = |p: &[f64; 3]| 6.0 * p[0];
    // The whole of w for s ∈ [s0, s1]: the triangle's band between the lines x + y = s0, s1,
    // of probability ∫ 6x over it = G(s1) − G(s0) with G(s) = s³ (the x + y marginal of 6x
    // is 3s²).
    for (a0, a1) in [(0.0, 0.01), (0.0, 1.0), (0.25, 0.36)] {
        let (got, _) = chi2::cell_probability(&six_x, &tri, (a0, a1), (0.0, 1.0));
        let want = a1.sqrt().powi(3) - a0.sqrt().powi(3);
        assert!(
            (got - want).abs() < 1e-13,
            "triangle [{a0},{a1}]: {got} vs {want}"
        );
    }
}

#[test]
fn pit_sort_matches_a_comparison_sort() {
    let mut g = mt(99);
    let mut v = vec![0.0; 50_000];
    g.fill_uniforms(&mut v);
    v.extend([0.0, -0.0, 1.0, 1.0, 0.5, 0.5]);
    // A pile in one bucket (a wrong warp): still sorted.
    v.extend((0..5000).map(|i| 0.25 + i as f64 * 1e-12));
    let mut want = v.clone();
    want.sort_by(|a, b| a.total_cmp(b));
    for w in want.iter_mut() {
        *w += 0.0;
    }
    ks::sort_unit(&mut v);
    assert_eq!(
        v.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        want.iter().map(|x| (x + 0.0).to_bits()).collect::<Vec<_>>()
    );
}

/// A `.npy` file as NumPy writes it (format 1.0, C order), rows of `k` numbers.
fn npy_bytes(descr: &str, fortran: bool, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut h = format!(
        "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}",
        if fortran { "True" } else { "False" }
    );
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend((h.len() as u16).to_le_bytes());
    b.extend(h.as_bytes());
    b.extend(data);
    b
}

/// Binary samples (`.npy` f8/f4, raw `.f64`/`.f32`) give the text path's points: the same
/// statistics for f64, a pass for f32; malformed files are errors naming the problem.
#[test]
fn binary_sample_files() {
    let dir = tempfile::tempdir().unwrap();
    let s = sampler::build("cosine-hemisphere").unwrap();
    let mut g = mt(21);
    let mut u = vec![0.0; 2 * 5000];
    g.fill_uniforms(&mut u);
    let pts: Vec<[f64; 3]> = u.chunks(2).map(|c| s.sample(c)).collect();
    let text: String = pts
        .iter()
        .map(|p| format!("{:?},{:?},{:?}\n", p[0], p[1], p[2]))
        .collect();
    let f64s: Vec<u8> = pts.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
    let f32s: Vec<u8> = pts
        .iter()
        .flatten()
        .flat_map(|v| (*v as f32).to_le_bytes())
        .collect();
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    };
    let test = |p: &std::path::Path| {
        sampler::samples::test_file(p, "cosine-hemisphere", Columns::Auto, &Bands::default())
    };
    let want = test(&write("a.csv", text.as_bytes())).unwrap();
    let d = |r: &SamplerRun| r.ks.as_ref().unwrap().marginals[0].d;
    for (name, bytes) in [
        ("a.f64", f64s.clone()),
        ("a.npy", npy_bytes("<f8", false, "(5000, 3)", &f64s)),
    ] {
        let r = test(&write(name, &bytes)).unwrap();
        assert_eq!(r.n, 5000);
        assert_eq!(d(&r), d(&want), "{name}");
        assert_eq!(
            r.chi2.as_ref().unwrap().statistic,
            want.chi2.as_ref().unwrap().statistic
        );
    }
    for (name, bytes) in [
        ("b.f32", f32s.clone()),
        ("b.npy", npy_bytes("<f4", false, "(5000, 3)", &f32s)),
    ] {
        let r = test(&write(name, &bytes)).unwrap();
        assert_eq!(r.verdict(), Verdict::Pass, "{name}: {}", r.summary());
    }
    for (bytes, says) in [
        (npy_bytes("<i8", false, "(5000, 3)", &f64s), "dtype"),
        (npy_bytes("<f8", true, "(5000, 3)", &f64s), "Fortran"),
        (npy_bytes("<f8", false, "(5000, 2)", &f64s), "data bytes"),
        (
            npy_bytes("<f8", false, "(2500, 6)", &f64s),
            "6 numbers a row",
        ),
        (npy_bytes("<f8", false, "(5000, 3, 1)", &f64s), "shape"),
    ] {
        let e = test(&write("bad.npy", &bytes)).unwrap_err().to_string();
        assert!(e.contains(says), "{e}");
    }
    let e = test(&write("c.f64", &f64s[..f64s.len() - 8]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("whole number"), "{e}");
    let mut off = f64s.clone();
    off[..8].copy_from_slice(&2.0f64.to_le_bytes());
    let e = test(&write("d.f64", &off)).unwrap_err().to_string();
    assert!(e.contains("row 1") && e.contains("not on the"), "{e}");
    let e = test(&write("e.csv", &f64s)).unwrap_err().to_string();
    assert!(e.contains("UTF-8") || e.contains("not a number"), "{e}");
}

/// A binary file of several conversion blocks (the rows are converted in parallel, blocks
/// of 2^14): the same points as its text, and of two bad rows in different blocks the first
/// is the one named, as a serial reader would.
#[test]
fn binary_files_of_many_blocks_read_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let s = sampler::build("cosine-hemisphere").unwrap();
    let mut g = mt(22);
    let rows = 40_000;
    let mut u = vec![0.0; 2 * rows];
    g.fill_uniforms(&mut u);
    let pts: Vec<[f64; 3]> = u.chunks(2).map(|c| s.sample(c)).collect();
    let f64s: Vec<u8> = pts.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
    let text: String = pts
        .iter()
        .map(|p| format!("{:?},{:?},{:?}\n", p[0], p[1], p[2]))
        .collect();
    let domain = s.domain();
    let read = |name: &str, bytes: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        sampler::file::read_samples(&p, &domain, Columns::Auto)
    };
    let from_binary = read("a.f64", &f64s).unwrap();
    let from_text = read("a.csv", text.as_bytes()).unwrap();
    assert_eq!(from_binary.len(), rows);
    assert_eq!(from_binary, from_text);
    // Row 30001 (third block) off the sphere, row 20001 (second block) not finite.
    let mut bad = f64s.clone();
    let at = |r: usize| (r - 1) * 24;
    bad[at(30_001)..at(30_001) + 8].copy_from_slice(&2.0f64.to_le_bytes());
    bad[at(20_001) + 8..at(20_001) + 16].copy_from_slice(&f64::NAN.to_le_bytes());
    let e = read("b.f64", &bad).unwrap_err().to_string();
    assert!(
        e.contains("row 20001, column 2") && e.contains("not finite"),
        "{e}"
    );
    bad[at(20_001) + 8..at(20_001) + 16].copy_from_slice(&f64s[at(20_001) + 8..at(20_001) + 16]);
    let e = read("c.f64", &bad).unwrap_err().to_string();
    assert!(e.contains("row 30001") && e.contains("not on the"), "{e}");
}

/// The grid's table-started cell search gives the binary search's cell for every value:
/// random ones, every edge exactly and one ulp either side, 0 and 1.
#[test]
fn grid_cells_match_a_binary_search() {
    let s = sampler::build("ggx:alpha=0.1").unwrap();
    let pdf = |p: &[f64; 3]| s.pdf(p);
    let grid = chi2::Grid::new(&pdf, s.domain(), 37, 5).unwrap();
    let e = &grid.a_edges;
    let want = |a: f64| e.partition_point(|&x| x <= a).clamp(1, grid.na()) - 1;
    let mut vals: Vec<f64> = vec![0.0, 1.0, 0.5];
    for &x in e.iter() {
        vals.extend([
            x,
            f64::from_bits(x.to_bits() + 1),
            f64::from_bits(x.to_bits().max(1) - 1),
        ]);
    }
    let mut g = mt(5);
    let mut u = vec![0.0; 10_000];
    g.fill_uniforms(&mut u);
    vals.extend(u);
    for a in vals.into_iter().filter(|a| (0.0..=1.0).contains(a)) {
        for b in [0.0, 0.3, 0.999] {
            assert_eq!(
                grid.cell_of_chart((a, b)),
                want(a) * 5 + (b * 5.0) as usize,
                "a = {a:e}"
            );
        }
    }
}

/// KS without sorting (two passes over bucket counts) gives the sorted computation's D_n,
/// D_n^±, plot points and worst point bit for bit: uniform samples, skewed ones (the max
/// deviation in one place), piles in one bucket, ties, exact 0 and 1, tiny n.
#[test]
fn ks_without_sorting_matches_the_sorted_computation() {
    let mut g = mt(7);
    let mut cases: Vec<Vec<f64>> = Vec::new();
    for n in [1usize, 2, 3, 17, 1000, 100_000] {
        let mut v = vec![0.0; n];
        g.fill_uniforms(&mut v);
        cases.push(v.clone());
        cases.push(v.iter().map(|x| x * x).collect());
        cases.push(v.iter().map(|x| x.powf(0.3)).collect());
    }
    let mut v = vec![0.0; 20_000];
    g.fill_uniforms(&mut v);
    v.extend([0.0, -0.0, 1.0, 1.0, 0.5, 0.5]);
    v.extend((0..5000).map(|i| 0.25 + i as f64 * 1e-12));
    cases.push(v);
    cases.push(vec![0.5; 300]);
    cases.push((0..4096).map(|i| i as f64 / 4096.0).collect());
    for (k, v) in cases.iter().enumerate() {
        let a = ks::ks_unsorted(v, "u", "F").unwrap();
        let b = ks::ks_one(&mut v.clone(), "u", "F").unwrap();
        let bits = |x: f64| x.to_bits();
        assert_eq!(
            (bits(a.d), bits(a.d_plus), bits(a.d_minus)),
            (bits(b.d), bits(b.d_plus), bits(b.d_minus)),
            "case {k}"
        );
        assert_eq!(a.plot.points, b.plot.points, "case {k}");
        assert_eq!(a.plot.worst, b.plot.worst, "case {k}");
    }
    assert!(ks::ks_unsorted(&[0.5, f64::NAN], "u", "F").is_err());
    assert!(ks::ks_unsorted(&[0.5, 1.5], "u", "F").is_err());
}

/// A column given in pieces, counted piece by piece, gives the KS of the whole column, and
/// a value outside [0, 1] is named by its index in the whole column.
#[test]
fn ks_of_a_column_in_pieces_matches_the_whole_column() {
    let mut g = mt(3);
    let mut v = vec![0.0; 50_001];
    g.fill_uniforms(&mut v);
    let v: Vec<f64> = v.iter().map(|x| x.powf(1.1)).collect();
    let whole = ks::ks_unsorted(&v, "u", "F").unwrap();
    let pieces: Vec<&[f64]> = [0, 1, 4096, 20_000, 50_000, 50_001]
        .windows(2)
        .map(|w| &v[w[0]..w[1]])
        .collect();
    let mut count = vec![0u32; ks::KS_BUCKETS];
    let mut outside = false;
    for p in pieces.iter().rev() {
        outside |= ks::count_buckets(p, &mut count);
    }
    let split = ks::ks_counted(&pieces, &count, outside, "u", "F").unwrap();
    assert_eq!(
        (
            whole.d.to_bits(),
            whole.d_plus.to_bits(),
            whole.d_minus.to_bits()
        ),
        (
            split.d.to_bits(),
            split.d_plus.to_bits(),
            split.d_minus.to_bits()
        )
    );
    assert_eq!(
        whole.p_value.ln_p().to_bits(),
        split.p_value.ln_p().to_bits()
    );
    assert_eq!(whole.plot.points, split.plot.points);
    assert_eq!(whole.plot.worst, split.plot.worst);
    let bad: [&[f64]; 2] = [&[0.1, 0.2], &[0.3, 1.5]];
    let mut count = vec![0u32; ks::KS_BUCKETS];
    let outside = bad
        .iter()
        .fold(false, |o, p| o | ks::count_buckets(p, &mut count));
    let e = ks::ks_counted(&bad, &count, outside, "u", "F").unwrap_err();
    assert!(e.to_string().contains("value 1.5 at index 3"), "{e}");
}

/// The parallel pass (the generator drawing the next chunk while the workers process the
/// current one) gives the serial pass's results bit for bit: over several chunks and a
/// partial last one, against the points drawn serially and fed in small batches, and
/// against KS computed from whole, sorted columns.
#[test]
fn parallel_pass_matches_a_serial_pass() {
    let s = sampler::build("cosine-hemisphere").unwrap();
    let n = (3 * CHUNK_POINTS + 4099) as u64;
    let mut fast = Collector::new(s.as_ref(), n, true, true).unwrap();
    let (drawn, words) = collect_points(s.as_ref(), mt(11).as_mut(), n, &mut fast).unwrap();
    assert_eq!(words, 2 * n);
    assert!(drawn.not_run_outcome().is_none());
    let mut slow = Collector::new(s.as_ref(), n, true, true).unwrap();
    let mut cols = vec![Vec::new(), Vec::new()];
    stream_points(s.as_ref(), mt(11).as_mut(), n, |p| {
        slow.push(s.as_ref(), p);
        s.pit_batch(p, &mut cols);
    })
    .unwrap();
    assert_eq!((fast.len(), slow.len()), (n, n));
    let (fk, fc) = fast.finish(s.as_ref()).unwrap();
    let (sk, sc) = slow.finish(s.as_ref()).unwrap();
    let (fk, sk, fc, sc) = (fk.unwrap(), sk.unwrap(), fc.unwrap(), sc.unwrap());
    for ((f, s), c) in fk.marginals.iter().zip(&sk.marginals).zip(&mut cols) {
        let whole = ks::ks_one(c, "u", "F").unwrap();
        for m in [s, &whole] {
            assert_eq!(
                (f.d.to_bits(), f.d_plus.to_bits(), f.d_minus.to_bits()),
                (m.d.to_bits(), m.d_plus.to_bits(), m.d_minus.to_bits())
            );
            assert_eq!(f.plot.points, m.plot.points);
            assert_eq!(f.plot.worst, m.plot.worst);
        }
    }
    assert_eq!(fk.p_value.ln_p().to_bits(), sk.p_value.ln_p().to_bits());
    assert_eq!(
        fc.statistic.map(f64::to_bits),
        sc.statistic.map(f64::to_bits)
    );
    assert_eq!(fc.df, sc.df);
}

/// Cosine-weighted directions from Python's own generator (Mersenne Twister, seeded 2024,
/// its own float conversion), written as x,y,z lines by `python3 -c`.
fn python_cosine_file(dir: &std::path::Path, n: usize) -> Option<std::path::PathBuf> {
    let path = dir.join("cosine.csv");
    let script = format!(
        "import math, random\n\
         random.seed(2024)\n\
         with open({path:?}, 'w') as f:\n\
         \x20   f.write('x,y,z\\n')\n\
         \x20   for _ in range({n}):\n\
         \x20       u1, u2 = random.random(), random.random()\n\
         \x20       r, phi = math.sqrt(u1), 2 * math.pi * u2\n\
         \x20       f.write('%.17g,%.17g,%.17g\\n' % (r * math.cos(phi), r * math.sin(phi), math.sqrt(1 - u1)))\n",
        path = path.display().to_string()
    );
    match Command::new("python3").arg("-c").arg(&script).status() {
        Ok(s) if s.success() => Some(path),
        Ok(s) => panic!("python3 failed: {s}"),
        // Python 3 is part of every machine this project builds on; without it this test
        // cannot do its job, so it fails rather than pass without checking anything.
        Err(e) => panic!("python3 is needed to write the external sample file: {e}"),
    }
}

#[test]
fn samples_from_another_program_pass_and_fail_the_wrong_pdf() {
    let dir = tempfile::tempdir().unwrap();
    let Some(path) = python_cosine_file(dir.path(), 20_000) else {
        return;
    };
    let bands = Bands::default();
    let good =
        sampler::samples::test_file(&path, "cosine-hemisphere", Columns::Auto, &bands).unwrap();
    assert_eq!(good.n, 20_000);
    assert_passes(&good);
    let bad =
        sampler::samples::test_file(&path, "uniform-hemisphere", Columns::Auto, &bands).unwrap();
    assert_eq!(bad.verdict(), Verdict::Fail, "{}", bad.summary());
    for (_, p) in bad.p_values() {
        assert!(smaller_tail(&p) < CONTROL_P, "{}", bad.summary());
    }
    // Through the command line: exit 0, then 1; JSON on stdout.
    let out = crate::common::bin()
        .args(["sampler", "--file"])
        .arg(&path)
        .args(["--pdf", "cosine-hemisphere", "--json", "-", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["verdict"]["kind"], "pass");
    assert_eq!(j["run"]["n"], 20_000);
    assert_eq!(j["figures"].as_array().unwrap().len(), 2);
    let out = crate::common::bin()
        .args(["sampler", "-q", "--no-svg", "--file"])
        .arg(&path)
        .args(["--pdf", "uniform-hemisphere", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
}

fn parse(text: &str, domain: Domain) -> rngharness::Result<Vec<[f64; 3]>> {
    file::parse_samples(text, "samples.csv", &domain, Columns::Auto)
}

fn cosine_lines(n: usize) -> String {
    let s = sampler::build("cosine-hemisphere").unwrap();
    let mut g = mt(1);
    let mut u = vec![0.0; 2 * n];
    g.fill_uniforms(&mut u);
    u.chunks(2)
        .map(|c| {
            let p = s.sample(c);
            format!("{:.17e} {:.17e} {:.17e}\n", p[0], p[1], p[2])
        })
        .collect()
}

#[test]
fn bad_sample_files_are_errors_naming_line_and_column() {
    let hemi = Domain::hemisphere();
    let good = cosine_lines(200);
    assert_eq!(parse(&good, hemi).unwrap().len(), 200);
    let msg = |text: &str| parse(text, hemi).unwrap_err().to_string();
    // Malformed field: line 3 (after a comment and a header), column 2.
    let m = msg(&format!("# from a renderer\nx,y,z\n0.1,abc,0.3\n{good}"));
    assert!(
        m.contains("line 3, column 2") && m.contains("`abc` is not a number"),
        "{m}"
    );
    // Non-finite values.
    let m = msg(&format!("{good}0,0,NaN\n"));
    assert!(
        m.contains("line 201, column 3") && m.contains("not finite"),
        "{m}"
    );
    let m = msg(&format!("inf 0 0\n{good}"));
    assert!(
        m.contains("line 1, column 1") && m.contains("not finite"),
        "{m}"
    );
    // Off the unit sphere (tolerance 1e-6): |p| = 1.001.
    let m = msg(&format!("{good}0,0,1.001\n"));
    assert!(m.contains("line 201") && m.contains("not on the"), "{m}");
    // Within the tolerance: accepted (7 printed digits).
    assert!(parse(&format!("{good}0.5773503,0.5773503,0.5773503\n"), hemi).is_ok());
    // Inconsistent and wrong field counts.
    let m = msg(&format!("{good}0.1 0.2\n"));
    assert!(m.contains("line 201") && m.contains("2 fields"), "{m}");
    let m = msg("1 2 3 4\n");
    assert!(m.contains("line 1") && m.contains("4 fields"), "{m}");
    // Too few samples: an error, never a pass.
    let m = msg(&cosine_lines(99));
    assert!(m.contains("too few samples") && m.contains("99"), "{m}");
    assert!(msg("").contains("too few samples"));
    // x,y columns on a directional pdf.
    let m = msg("x,y\n0.1,0.2\n");
    assert!(m.contains("plane z = 0"), "{m}");
    // theta,phi columns are accepted and converted.
    let tp: String = (0..150)
        .map(|i| format!("{} {}\n", 0.01 * i as f64, 0.04 * i as f64))
        .collect();
    let pts = parse(&format!("theta phi\n{tp}"), hemi).unwrap();
    assert!((pts[10][2] - 0.1f64.cos()).abs() < 1e-15);
    // The disk: z must be 0.
    let m = parse("0.1 0.2 0.5\n", Domain::Disk)
        .unwrap_err()
        .to_string();
    assert!(m.contains("not on the unit disk"), "{m}");
}

#[test]
fn samples_outside_the_support_fail_and_never_pass() {
    // Uniform-sphere samples (half of them with z < 0) against the hemisphere pdf: valid unit
    // vectors, impossible under the pdf → the chi-square fails at once with p = 0.
    let s = sampler::build("uniform-sphere").unwrap();
    let mut g = mt(3);
    let mut u = vec![0.0; 2000];
    g.fill_uniforms(&mut u);
    let text: String = u
        .chunks(2)
        .map(|c| {
            let p = s.sample(c);
            format!("{},{},{}\n", p[0], p[1], p[2])
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sphere.csv");
    std::fs::write(&path, text).unwrap();
    let r =
        sampler::samples::test_file(&path, "cosine-hemisphere", Columns::Xyz, &Bands::default())
            .unwrap();
    let c = r.chi2.as_ref().unwrap();
    assert!(c.zero_pdf_samples > 400, "{}", r.summary());
    assert_eq!(c.p_value.p(), 0.0);
    assert_eq!(r.verdict(), Verdict::Fail);
}

fn cli(args: &[&str]) -> std::process::Output {
    crate::common::bin()
        .arg("sampler")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn command_line_exit_codes_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().to_str().unwrap();
    // Pass: exit 0, JSON and both SVGs written.
    let o = cli(&[
        "cosine-hemisphere",
        "--n",
        "2^17",
        "--seed",
        "5489",
        "--out",
        out_dir,
        "-q",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for f in ["", "-ks", "-chi2"] {
        let ext = if f.is_empty() { "json" } else { "svg" };
        let p = dir
            .path()
            .join(format!("sampler-cosine-hemisphere-mt19937{f}.{ext}"));
        assert!(p.exists(), "{} missing", p.display());
    }
    let svg = std::fs::read_to_string(dir.path().join("sampler-cosine-hemisphere-mt19937-ks.svg"))
        .unwrap();
    assert!(svg.contains("H(x)") && svg.contains("D_n"));
    // A control fails: exit 1.
    let o = cli(&[
        "control-reused-u",
        "--n",
        "1e5",
        "--out",
        out_dir,
        "-q",
        "--no-svg",
    ]);
    assert_eq!(o.status.code(), Some(1));
    // Errors: exit 2 with a message.
    let o = cli(&["cosine-hemisphre", "--out", out_dir]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("unknown sampler") && e.contains("cosine-hemisphere"),
        "{e}"
    );
    let o = cli(&[
        "--file",
        "/nonexistent/x.csv",
        "--pdf",
        "cosine-hemisphere",
        "--out",
        out_dir,
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = cli(&[
        "--file",
        "/dev/null",
        "--pdf",
        "no-such-pdf",
        "--out",
        out_dir,
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown sampler"));
    let o = cli(&["ggx:beta=0.2", "--out", out_dir]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("alpha"));
    let o = cli(&["phong:exponent=-1", "--out", out_dir]);
    assert_eq!(o.status.code(), Some(2));
    let o = cli(&["cosine-hemisphere", "--n", "50", "--out", out_dir]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("too few"));
    // The listing names every built-in.
    let o = cli(&["--list"]);
    let text = String::from_utf8_lossy(&o.stdout);
    for s in SAMPLERS {
        assert!(text.contains(s.name));
    }
}

#[test]
fn a_stream_that_runs_out_is_not_run() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("words.bin");
    std::fs::write(&path, vec![7u8; 4 * 1000]).unwrap();
    let spec = GeneratorSpec::parse(&format!("file:{},u32le", path.display())).unwrap();
    let mut g = spec.build(Seed::Exact(0)).unwrap();
    let s = sampler::build("cosine-hemisphere").unwrap();
    let opts = SamplerOptions {
        n: 1000,
        ..Default::default()
    };
    let r = run_sampler(s.as_ref(), g.as_mut(), None, &opts).unwrap();
    assert!(
        matches!(r.verdict(), Verdict::NotRun { .. }),
        "{}",
        r.summary()
    );
    assert!(r.ks.is_none() && r.chi2.is_none());
    assert_eq!(r.words, 1000);
}

#[test]
fn user_warps_from_closures() {
    let good = |u: &[f64]| {
        let (r, phi) = (u[0].sqrt(), 2.0 * PI * u[1]);
        [r * phi.cos(), r * phi.sin(), (1.0 - u[0]).sqrt()]
    };
    let cosine = |p: &[f64; 3]| if p[2] >= 0.0 { p[2] / PI } else { 0.0 };
    let r = WarpTest::new(Domain::hemisphere(), good, cosine)
        .name("my cosine")
        .marginal("cos θ", "F = cos²θ", |p| p[2] * p[2])
        .samples(CHEAP_N)
        .run()
        .unwrap();
    r.assert_ok();
    assert_eq!(r.run.verdict(), Verdict::Pass, "{}", r.summary());
    // A user's Phong-1.02 warp claiming the cosine pdf passes at small n and is caught at
    // large n — here the cheap gross error instead: squaring u₁ in the warp.
    let bad = |u: &[f64]| good(&[u[0] * u[0], u[1]]);
    let r = WarpTest::new(Domain::hemisphere(), bad, cosine)
        .marginal("cos θ", "F = cos²θ", |p| p[2] * p[2])
        .samples(CHEAP_N)
        .generator("pcg32")
        .seed(11)
        .run()
        .unwrap();
    assert!(!r.is_ok());
    let panic = std::panic::catch_unwind(|| r.assert_ok()).unwrap_err();
    let text = panic.downcast_ref::<String>().unwrap();
    assert!(
        text.contains("do not follow its claimed pdf") && text.contains("chi-square"),
        "{text}"
    );
    // Bad arguments are errors.
    assert!(
        WarpTest::new(Domain::hemisphere(), good, cosine)
            .samples(10)
            .run()
            .is_err()
    );
    assert!(
        WarpTest::new(Domain::hemisphere(), good, cosine)
            .generator("nope")
            .run()
            .is_err()
    );
    assert!(
        WarpTest::new(Domain::hemisphere(), good, |_p: &[f64; 3]| 0.0)
            .run()
            .is_err()
    );
}

/// Uniform points of each command-line domain (inverse transforms), and text for a file.
fn domain_samples(domain: &str, n: usize, seed: u64) -> String {
    let mut g = mt(seed);
    let mut u = vec![0.0; 2 * n];
    g.fill_uniforms(&mut u);
    u.chunks(2)
        .map(|c| {
            let (u1, u2) = (c[0], c[1]);
            match domain {
                "sphere" => {
                    let z = 1.0 - 2.0 * u1;
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    let ph = 2.0 * PI * u2;
                    format!("{},{},{}\n", r * ph.cos(), r * ph.sin(), z)
                }
                "hemisphere" => {
                    // cosine-weighted
                    let (r, ph) = (u1.sqrt(), 2.0 * PI * u2);
                    format!("{},{},{}\n", r * ph.cos(), r * ph.sin(), (1.0 - u1).sqrt())
                }
                "disk" => {
                    let (r, ph) = (u1.sqrt(), 2.0 * PI * u2);
                    format!("{},{}\n", r * ph.cos(), r * ph.sin())
                }
                "square" => format!("{u1},{u2}\n"),
                "triangle" => {
                    let s = u1.sqrt();
                    format!("{},{}\n", s * (1.0 - u2), s * u2)
                }
                "interval" => format!("{}\n", u1.sqrt()),
                _ => unreachable!(),
            }
        })
        .collect()
}

/// `--pdf-expr` on every domain: the right pdf passes, the same pdf times 1.01 fails for
/// normalization at n = 10^5 (exit 1, the integral in the message), a wrong shape fails the
/// tests; bad expressions and options are errors naming the option (exit 2).
#[test]
fn pdf_expressions_on_every_domain() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let cases = [
        ("hemisphere", "cos(theta)/pi", "1/(2*pi)"),
        ("sphere", "1/(4*pi)", "(1+z)/(4*pi)"),
        ("disk", "1/pi", "2*(1-r)*3/(2*pi)"),
        ("square", "1", "x+y"),
        ("triangle", "2", "6*x"),
        ("interval", "2*x", "1"),
    ];
    for (i, (domain, good, wrong)) in cases.iter().enumerate() {
        let f = dir.path().join(format!("{domain}.csv"));
        std::fs::write(&f, domain_samples(domain, 100_000, 100 + i as u64)).unwrap();
        let file = f.to_str().unwrap();
        let go = |expr: &str| {
            cli(&[
                "--file",
                file,
                "--pdf-expr",
                expr,
                "--domain",
                domain,
                "--out",
                out,
                "--no-svg",
            ])
        };
        let o = go(good);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{domain} {good}: {e}");
        assert!(e.contains("KS") && e.contains("chi-square"), "{e}");
        let o = go(&format!("1.01*({good})"));
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{domain} 1.01×: {e}");
        assert!(e.contains("integrates to 1.010000000000"), "{e}");
        let o = go(wrong);
        assert_eq!(
            o.status.code(),
            Some(1),
            "{domain} {wrong}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let f = dir.path().join("hemisphere.csv");
    let file = f.to_str().unwrap();
    for (args, says) in [
        (
            vec!["--pdf-expr", "cos(thet)/pi"],
            "unknown variable `thet`",
        ),
        (vec!["--pdf-expr", "cos(theta"], "--pdf-expr"),
        (vec!["--pdf-expr", "z-0.5"], "≥ 0"),
        (
            vec!["--pdf-expr", "1/pi", "--domain", "cube"],
            "unknown domain `cube`",
        ),
        (
            vec!["--pdf-expr", "z/pi", "--resolution", "0"],
            "--resolution",
        ),
        (
            vec!["--pdf-expr", "z/pi", "--resolution", "3000x3000"],
            "--resolution",
        ),
        (
            vec!["--pdf-expr", "z/pi", "--fail-below", "0.2"],
            "--fail-below",
        ),
        (vec!["--pdf-expr", "1", "--domain", "square"], "plane z = 0"),
    ] {
        let mut a = vec!["--file", file, "--out", out, "-q"];
        a.extend(args.iter());
        let o = cli(&a);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(says), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    let o = cli(&["--file", file, "--out", out, "-q"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--pdf-expr"));
}

/// `--resolution` sets the chi-square grid; `--fail-below`/`--suspect-below` set the bands
/// (the defaults are the same as `run` and `WarpTest`).
#[test]
fn resolution_and_bands_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("r.json");
    let j = json.to_str().unwrap();
    let base = [
        "cosine-hemisphere",
        "--n",
        "1e5",
        "--no-svg",
        "-q",
        "--json",
        j,
    ];
    let read = || -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap()
    };
    let mut a = base.to_vec();
    a.extend(["--resolution", "40x20"]);
    assert_eq!(cli(&a).status.code(), Some(0));
    let v = read();
    assert_eq!(v["run"]["chi2"]["cells"], serde_json::json!([40, 20]));
    // Bands so wide that a correct warp fails: the thresholds are used.
    let mut a = base.to_vec();
    a.extend(["--fail-below", "0.45", "--suspect-below", "0.49"]);
    assert_eq!(cli(&a).status.code(), Some(1));
    assert_eq!(
        Bands::default(),
        Bands {
            suspect: 1e-3,
            fail: 1e-10
        }
    );
    // WarpTest judges a non-normalized pdf as the command line does.
    let warp = |u: &[f64]| {
        let (r, phi) = (u[0].sqrt(), 2.0 * PI * u[1]);
        [r * phi.cos(), r * phi.sin(), (1.0 - u[0]).sqrt()]
    };
    let r = WarpTest::new(Domain::hemisphere(), warp, |p: &[f64; 3]| {
        1.01 * p[2].max(0.0) / PI
    })
    .samples(1000)
    .run()
    .unwrap();
    assert!(!r.is_ok(), "{}", r.summary());
    assert!(r.summary().contains("integrates to 1.010000000000"));
}

/// Pearson's chi-square of successive pairs of a uniform stream on a 16 × 16 grid (a
/// serial test written here so that this module does not depend on the battery's).
fn serial_pairs_p(g: &mut dyn rngharness::Generator, pairs: usize) -> PValue {
    let mut u = vec![0.0; 2 * pairs];
    assert_eq!(g.fill_uniforms(&mut u), 2 * pairs);
    let mut counts = vec![0u64; 256];
    for c in u.chunks(2) {
        counts[(c[0] * 16.0) as usize * 16 + (c[1] * 16.0) as usize] += 1;
    }
    let e = vec![pairs as f64 / 256.0; 256];
    let x = rngharness::stats::chi2::statistic(&counts, &e).unwrap();
    rngharness::stats::chi2::pvalue(255.0, x).unwrap()
}

#[test]
fn pit_stream_feeds_the_battery_and_shows_warp_correlations() {
    let pairs = 100_000;
    let mut good = PitGenerator::new(sampler::build("cosine-hemisphere").unwrap(), mt(5489));
    assert_eq!(good.bits(), 53);
    let p = serial_pairs_p(&mut good, pairs);
    assert!(in_pass_band(&p), "p = {:e}", p.p());
    // Its uniforms are uniform (KS of 10^5 + 1 values, Pelz–Good regime).
    let mut u = vec![0.0; 100_001];
    good.fill_uniforms(&mut u);
    let st = rngharness::stats::ecdf::ks_statistics(&mut u).unwrap();
    assert!(in_pass_band(
        &rngharness::stats::ks::pvalue(st.n, st.d).unwrap()
    ));
    // Reusing u₁: the pairs (cos²θ, φ/2π) = (1 − u₁, u₁) lie on a line.
    let mut bad = PitGenerator::new(sampler::build("control-reused-u").unwrap(), mt(5489));
    let p = serial_pairs_p(&mut bad, pairs);
    assert!(p.p() < CONTROL_P);
    // A battery check runs on it like on any generator.
    let (id, params) = CheckParams::parse("sampler-ks:sampler=uniform-sphere,n=2^17").unwrap();
    let c = check::build(&id, &params).unwrap();
    let spec = GeneratorSpec::parse("mt19937").unwrap();
    let mut g: Box<dyn rngharness::Generator> = Box::new(PitGenerator::new(
        sampler::build("cosine-hemisphere").unwrap(),
        mt(7),
    ));
    let mut input = CheckInput {
        spec: &spec,
        generator: g.as_mut(),
        seed: Some(7),
        run_samples: c.words_needed(),
        bands: Bands::default(),
        progress: &NoProgress,
    };
    let o = c.run(&mut input).unwrap();
    assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
    assert_eq!(o.samples, 2 * (1 << 17));
}

fn check_outcome(text: &str, seed: u64) -> Outcome {
    let (id, params) = CheckParams::parse(text).unwrap();
    let c = check::build(&id, &params).unwrap();
    let spec = GeneratorSpec::parse("mt19937").unwrap();
    let mut g = mt(seed);
    let mut input = CheckInput {
        spec: &spec,
        generator: g.as_mut(),
        seed: Some(seed),
        run_samples: c.words_needed(),
        bands: Bands::default(),
        progress: &NoProgress,
    };
    c.run(&mut input).unwrap()
}

#[test]
fn battery_checks() {
    let ids: Vec<&str> = check::catalog().iter().map(|c| c.id).collect();
    assert!(ids.contains(&"sampler-ks") && ids.contains(&"sampler-chi2"));
    let o = check_outcome("sampler-chi2:sampler=ggx:alpha=0.2,n=2^17", 5489);
    assert_eq!(o.verdict, Verdict::Pass, "{o:?}");
    assert_eq!(o.samples, 1 << 18);
    let o = check_outcome("sampler-ks:sampler=control-uniform-as-cosine,n=2^17", 5489);
    assert_eq!(o.verdict, Verdict::Fail);
    let o = check_outcome("sampler-chi2:sampler=control-reused-u,n=2^17", 5489);
    assert_eq!(o.verdict, Verdict::Fail);
    let (id, params) = CheckParams::parse("sampler-ks:sampler=nope").unwrap();
    assert!(check::build(&id, &params).is_err());
    let (id, params) = CheckParams::parse("sampler-ks:n=10").unwrap();
    assert!(check::build(&id, &params).is_err());
    let (id, params) = CheckParams::parse("sampler-ks:samples=10").unwrap();
    assert!(check::build(&id, &params).is_err());
}

#[test]
fn specs_and_catalog() {
    assert_eq!(
        sampler::build("ggx:alpha=0.1").unwrap().name(),
        "ggx:alpha=0.1"
    );
    assert_eq!(sampler::build("phong").unwrap().name(), "phong:exponent=20");
    assert_eq!(
        sampler::build("control-cosine-exp1.02").unwrap().name(),
        "control-cosine-exp1.02"
    );
    let e = sampler::build("ggx:alpha=0").unwrap_err().to_string();
    assert!(e.contains("alpha"), "{e}");
    let e = sampler::build("spherical-cap:cos_max=1")
        .unwrap_err()
        .to_string();
    assert!(e.contains("cos_max"), "{e}");
    let e = sampler::build("uniform-sphere:x=1")
        .unwrap_err()
        .to_string();
    assert!(e.contains("takes none"), "{e}");
    let e = sampler::build("ggx:alpha").unwrap_err().to_string();
    assert!(e.contains("key=value"), "{e}");
    let e = sampler::build("gxx").unwrap_err().to_string();
    assert!(e.contains("did you mean `ggx`"), "{e}");
    // Every entry builds and states its measure and marginals.
    for s in SAMPLERS {
        let b = sampler::build(s.name).unwrap();
        assert_eq!(b.kind(), s.kind);
        assert!(!b.marginals().is_empty());
        assert!(!b.domain().measure().is_empty());
    }
}

#[test]
fn emitted_pit_words_are_the_pit_stream() {
    // `--emit-pit N` writes the top 32 bits of each 53-bit PIT word, little-endian.
    let o = crate::common::bin()
        .args([
            "sampler",
            "cosine-hemisphere",
            "--emit-pit",
            "1000",
            "--seed",
            "5489",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(o.stdout.len(), 4000);
    let mut pit = PitGenerator::new(sampler::build("cosine-hemisphere").unwrap(), mt(5489));
    let mut w = vec![0u64; 1000];
    assert_eq!(pit.fill_words(&mut w), 1000);
    for (k, chunk) in o.stdout.chunks(4).enumerate() {
        let got = u32::from_le_bytes(chunk.try_into().unwrap());
        assert_eq!(got as u64, w[k] >> 21, "word {k}");
    }
}

/// Under the null the p-values are uniform: 200 runs of the cosine warp at n = 1000, seeds
/// derived from (1, run index). KS of the cos θ marginal's p-values (continuous statistic:
/// exactly uniform) must pass at 1e-3 (false-alarm rate 1e-3); the chi-square's p-values
/// (approximately χ², 36 cells of expected ≈ 28) must have P(p ≤ α) within 3 binomial
/// standard deviations of α at α = 0.05, 0.1, 0.25 (false alarm ≈ 0.8 % in all).
#[test]
fn p_values_are_uniform_under_the_null() {
    let s = sampler::build("cosine-hemisphere").unwrap();
    let n = 1000u64;
    let runs = 200;
    let (na, nb) = chi2::cell_counts(n);
    let pdf = |p: &[f64; 3]| s.pdf(p);
    let grid = chi2::Grid::new(&pdf, s.domain(), na, nb).unwrap();
    let (probs, zero) = grid.probabilities(&pdf);
    let mut ks_p = Vec::new();
    let mut chi_p = Vec::new();
    for i in 0..runs {
        let mut g = mt(derive_seed(1, &format!("calibration-{i}")) & 0xffff_ffff);
        let mut u = vec![0.0; 2 * n as usize];
        g.fill_uniforms(&mut u);
        let pts: Vec<[f64; 3]> = u.chunks(2).map(|c| s.sample(c)).collect();
        let mut col: Vec<f64> = pts.iter().map(|p| p[2] * p[2]).collect();
        ks_p.push(ks::ks_one(&mut col, "cos θ", "z²").unwrap().p_value.p());
        let mut h = chi2::Histogram::new(grid.clone());
        for p in &pts {
            h.add(p);
        }
        chi_p.push(chi2::chi2_test_with(&h, &probs, &zero).unwrap().p_value.p());
    }
    let st = rngharness::stats::ecdf::ks_statistics(&mut ks_p).unwrap();
    let p = rngharness::stats::ks::pvalue(st.n, st.d).unwrap();
    assert!(
        p.p() > 1e-3,
        "KS p-values not uniform: D = {}, p = {:e}",
        st.d,
        p.p()
    );
    for alpha in [0.05, 0.1, 0.25] {
        let k = chi_p.iter().filter(|&&p| p <= alpha).count() as f64;
        let sd = (runs as f64 * alpha * (1.0 - alpha)).sqrt();
        assert!(
            (k - runs as f64 * alpha).abs() <= 3.0 * sd,
            "chi-square: {k} of {runs} p-values ≤ {alpha}"
        );
    }
}

/// The reused-u control's run exits 1 (a failure), the correct cosine warp's exits 0.
fn control_fails_warp_passes(serial: impl Fn(&str) -> std::process::Output) {
    assert_eq!(serial("control-reused-u").status.code(), Some(1));
    let good = serial("cosine-hemisphere");
    assert_eq!(
        good.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&good.stderr)
    );
}

/// The PIT stream through the command line into the battery's serial check: the reused-u
/// control's pairs (cos²θ, φ/2π) = (1 − u₁, u₁) sit on one line of the 64 × 64 grid; the
/// correct warp's pairs pass (fixed seed; false alarm 2e-3).
#[test]
fn emitted_pit_stream_into_the_battery() {
    let serial = |name: &str| {
        let mut emit = crate::common::bin()
            .args(["sampler", name, "--emit-pit", "400000", "--seed", "5489"])
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let out = crate::common::bin()
            .args(["run", "stdin:u32le", "--check", "serial:n=100000,t=2,d=64"])
            .args(["--json", "-", "--no-progress", "-q"])
            .stdin(emit.stdout.take().unwrap())
            .output()
            .unwrap();
        emit.wait().unwrap();
        out
    };
    control_fails_warp_passes(serial);
}

/// The same through the `pit:` generator spec, without a pipe: the reused-u control fails
/// the serial check, the correct warp passes (fixed seed).
#[test]
fn pit_spec_into_the_battery() {
    let serial = |name: &str| {
        crate::common::bin()
            .args(["run", &format!("pit:{name}@mt19937:seed=5489")])
            .args(["--check", "serial:n=100000,t=2,d=64"])
            .args(["--json", "-", "--no-progress", "-q"])
            .output()
            .unwrap()
    };
    control_fails_warp_passes(serial);
}

/// The README's sampler figures (between `<!-- sampler-figures:begin/end -->`) are what the
/// binary prints: each row is one `rngharness sampler` run (MT19937, a seed of its own: on
/// one seed the inverse-transform warps map back to the same uniforms and print the same
/// p-values) read from its JSON. Regenerate with `fixtures/scripts/readme_sampler_figures.sh` (this test with
/// `RNGHARNESS_UPDATE_README=1`, which rewrites the block).
#[test]
fn readme_sampler_figures_match_the_binary() {
    let runs: [(&str, &str); 7] = [
        ("cosine-hemisphere", "2^17"),
        ("uniform-sphere", "2^17"),
        ("concentric-disk", "2^17"),
        ("ggx:alpha=0.1", "2^17"),
        ("control-uniform-as-cosine", "2^17"),
        ("control-reused-u", "2^17"),
        ("control-cosine-exp1.02", "1e6"),
    ];
    let p_text = |v: &serde_json::Value| -> String {
        let p = v["p"].as_f64().unwrap();
        let l = v["log10_p"].as_f64().unwrap();
        if p >= 1e-3 {
            format!("{p:.3}")
        } else {
            format!("10^{l:.1}")
        }
    };
    let mut table = String::from(
        "| sampler | n | seed | KS p (Šidák) | chi-square p | verdict |\n| --- | --- | --- | --- | --- | --- |\n",
    );
    for (k, (name, n)) in runs.into_iter().enumerate() {
        let seed = (k + 1).to_string();
        let o = cli(&[
            name, "--n", n, "--seed", &seed, "--json", "-", "--no-svg", "-q",
        ]);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let r = &v["run"];
        table.push_str(&format!(
            "| `{name}` | {n} | {seed} | {} | {} | {} |\n",
            p_text(&r["ks"]["p_value"]),
            p_text(&r["chi2"]["p_value"]),
            v["verdict"]["kind"].as_str().unwrap().to_uppercase()
        ));
    }
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/README.md");
    let text = std::fs::read_to_string(path).unwrap();
    let (begin, end) = (
        "<!-- sampler-figures:begin -->\n",
        "<!-- sampler-figures:end -->",
    );
    let i = text
        .find(begin)
        .expect("the README has the sampler figures block")
        + begin.len();
    let j = text.find(end).unwrap();
    if std::env::var_os("RNGHARNESS_UPDATE_README").is_some() {
        std::fs::write(path, format!("{}{table}{}", &text[..i], &text[j..])).unwrap();
        return;
    }
    assert_eq!(
        &text[i..j],
        table,
        "the README's sampler figures drifted: run fixtures/scripts/readme_sampler_figures.sh"
    );
}

/// A warp reusing u₁ as φ = 2π·frac(7u₁) (exact marginals, a joint law on seven curves)
/// fails the chi-square at n = 10^4 through WarpTest, with the command line's bands.
#[test]
fn frac_7u_azimuth_fails_at_ten_thousand() {
    let warp = |u: &[f64]| {
        let (r, phi) = (u[0].sqrt(), 2.0 * PI * (7.0 * u[0]).fract());
        [r * phi.cos(), r * phi.sin(), (1.0 - u[0]).sqrt()]
    };
    let r = WarpTest::new(Domain::hemisphere(), warp, |p: &[f64; 3]| {
        p[2].max(0.0) / PI
    })
    .samples(10_000)
    .run()
    .unwrap();
    assert!(!r.is_ok(), "{}", r.summary());
    assert!(
        r.run.chi2.as_ref().unwrap().p_value.p() < 1e-10,
        "{}",
        r.summary()
    );
}

/// At n = 10^7 the correct cosine warp passes both tests (under the null each fails with
/// probability 2·10^-10, both together < 4·10^-10, suspect < 4·10^-3) and the cos^1.02
/// control fails KS already at 10^6.
#[test]
#[ignore = "n = 10^7 (a few seconds in release): cargo test --release --test tests -- --ignored samplers::"]
fn cosine_passes_at_ten_million_and_exp102_fails_at_a_million() {
    let r = run(
        "cosine-hemisphere",
        10_000_000,
        warp_seed("cosine-hemisphere"),
    );
    eprint!("{}", r.summary());
    assert_eq!(r.verdict(), Verdict::Pass);
    let r = run("control-cosine-exp1.02", 1_000_000, 5489);
    eprint!("{}", r.summary());
    assert!(r.ks.as_ref().unwrap().p_value.p() < 1e-10);
    assert_eq!(r.verdict(), Verdict::Fail);
}

/// Long text (parsed in parallel chunks) gives the points of a sequential parse and the
/// first error in file order with its true line number.
#[test]
fn long_text_parses_in_parallel_like_a_sequential_parse() {
    let mut text = String::from("# comment\nx,y,z\n");
    text.push_str(&cosine_lines(60_000));
    assert!(text.len() > 2 << 20);
    let pts = parse(&text, Domain::hemisphere()).unwrap();
    assert_eq!(pts.len(), 60_000);
    let seq: Vec<[f64; 3]> = text
        .lines()
        .skip(2)
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|f| f.parse().unwrap()).collect();
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            [v[0] / n, v[1] / n, v[2] / n]
        })
        .collect();
    assert_eq!(pts, seq);
    let mut lines: Vec<&str> = text.lines().collect();
    lines[49_999] = "0.1,zz,0.3";
    lines[55_000] = "1,2";
    let bad = lines.join("\n");
    let e = parse(&bad, Domain::hemisphere()).unwrap_err().to_string();
    assert!(
        e.contains("line 50000, column 2") && e.contains("`zz`"),
        "{e}"
    );
}

/// The README's table beside Mitsuba's test (between `<!-- mitsuba-table:begin/end -->`):
/// the rngharness column's figures are what the binary and the library print now (the
/// exp-1.02 control at 10^6 and 3·10^6, φ = 2π·frac(7u₁) at 10^3, the 1.01 pdf's integral,
/// the GGX weight control); the Mitsuba column is text. Regenerated with
/// `fixtures/scripts/readme_sampler_figures.sh`; fails when they drift.
#[test]
fn readme_mitsuba_table_matches_the_binary() {
    let p_text = |v: &serde_json::Value| -> String {
        let p = v["p"].as_f64().unwrap();
        if p >= 1e-3 {
            format!("{p:.3}")
        } else {
            format!("10^{:.1}", v["log10_p"].as_f64().unwrap())
        }
    };
    let json = |args: &[&str]| -> serde_json::Value {
        let mut a = args.to_vec();
        a.extend(["--json", "-", "--no-svg", "-q"]);
        serde_json::from_slice(&cli(&a).stdout).unwrap()
    };
    let verdict = |v: &serde_json::Value| v["kind"].as_str().unwrap().to_uppercase();
    let e1 = json(&["control-cosine-exp1.02", "--n", "1e6", "--seed", "7"]);
    let e3 = json(&[
        "control-cosine-exp1.02",
        "--n",
        "3e6",
        "--seed",
        "7",
        "--chi2-only",
    ]);
    let frac = WarpTest::new(
        Domain::hemisphere(),
        |u: &[f64]| {
            let (r, phi) = (u[0].sqrt(), 2.0 * PI * (7.0 * u[0]).fract());
            [r * phi.cos(), r * phi.sin(), (1.0 - u[0]).sqrt()]
        },
        |p: &[f64; 3]| p[2].max(0.0) / PI,
    )
    .samples(1000)
    .run()
    .unwrap();
    let frac_p = frac.run.chi2.as_ref().unwrap().p_value;
    let norm = {
        let s = sampler::expr::ExprPdf::new("1.01*cos(theta)/pi", "hemisphere").unwrap();
        let pdf = |p: &[f64; 3]| rngharness::sampler::Sampler::pdf(&s, p);
        chi2::normalization(&pdf, &Domain::hemisphere())
    };
    let g = json(&[
        "control-ggx-reflection-microfacet-pdf",
        "--n",
        "2^17",
        "--seed",
        "8",
    ]);
    let gw = &g["run"]["weights"];
    let table = format!(
        "| | rngharness `sampler` (regenerated from the binary) | Mitsuba 3.9 `ChiSquareTest` (earlier run) |\n\
         | --- | --- | --- |\n\
         | cos^1.02 lobe claiming cos θ/π | n = 10^6, seed 7: KS p = {} ({}), chi-square p = {}; n = 3·10^6: chi-square p = {} ({}) | chi-square needs 3·10^6 |\n\
         | φ = 2π·frac(7u₁) (reused uniform) | n = 10^3: chi-square p = {} ({}) | fails from n = 10^3 |\n\
         | pdf 1.01·cos θ/π | ∫pdf = {:.12} ± {:.0e}: FAIL at any n (normalization to 1e-10) | caught only once the chi-square sees it |\n\
         | GGX reflection, weights over the microfacet pdf | n = 2^17, seed 8: KS p = {}, chi-square p = {} (the law is right); {} of {} weights off → {} | not compared |\n\
         | user pdf and domain | `--pdf-expr`, `--pdf-table`, `--domain` (6 domains), sample files (text, `.npy`, raw) with weights (`--f-expr`), the GGX BSDF adapter | any Python pdf and domain; weighted samples; BSDF, emitter and microfacet adapters |\n\
         | time at n = 10^7 | see the bench figures above (timings are measured in `cargo bench`, never in tests) | 0.11 s wall for the test call, 0.51 s for the whole process (single-precision, JIT) |\n",
        p_text(&e1["run"]["ks"]["p_value"]),
        verdict(&e1["verdict"]),
        p_text(&e1["run"]["chi2"]["p_value"]),
        p_text(&e3["run"]["chi2"]["p_value"]),
        verdict(&e3["verdict"]),
        if frac_p.p() >= 1e-3 {
            format!("{:.3}", frac_p.p())
        } else {
            format!("10^{:.1}", frac_p.log10_p())
        },
        frac.run.verdict().label().to_uppercase(),
        norm.0,
        norm.1.max(1e-16),
        p_text(&g["run"]["ks"]["p_value"]),
        p_text(&g["run"]["chi2"]["p_value"]),
        gw["mismatches"],
        gw["checked"],
        verdict(&g["verdict"]),
    );
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/README.md");
    let text = std::fs::read_to_string(path).unwrap();
    let (begin, end) = (
        "<!-- mitsuba-table:begin -->\n",
        "<!-- mitsuba-table:end -->",
    );
    let i = text.find(begin).expect("the README has the Mitsuba table") + begin.len();
    let j = text.find(end).unwrap();
    if std::env::var_os("RNGHARNESS_UPDATE_README").is_some() {
        std::fs::write(path, format!("{}{table}{}", &text[..i], &text[j..])).unwrap();
        return;
    }
    assert_eq!(
        &text[i..j],
        table,
        "the README's table beside Mitsuba drifted: run fixtures/scripts/readme_sampler_figures.sh"
    );
}

/// The pass's batch forms — every point's azimuth at once (`azimuth_fractions`, branch-free
/// with the special points redone), the cells of a batch (`Grid::count_batch`) and the PIT
/// given those azimuths (`Sampler::pit_into`) — give the per-point results bit for bit, on
/// every domain, with points on the axis, at the poles, below the hemisphere and outside the
/// disk among them.
#[test]
fn batch_binning_and_pit_equal_the_per_point_forms() {
    let mut g = GeneratorSpec::parse("pcg32")
        .unwrap()
        .build(Seed::Exact(19))
        .unwrap();
    for name in warps().into_iter().chain(controls()) {
        let s = sampler::build(name).unwrap();
        let d = s.dimension();
        let mut u = vec![0.0; 5000 * d];
        g.fill_uniforms(&mut u);
        let mut pts: Vec<[f64; 3]> = u.chunks_exact(d).map(|c| s.sample(c)).collect();
        pts.extend([
            [0.0, 0.0, 1.0],
            [-0.0, 0.0, 1.0],
            [0.0, -0.0, -1.0],
            [-1.0, 0.0, 0.0],
            [-1.0, -0.0, 0.0],
            [1e-300, -1e-300, 1.0],
            [0.6, 0.0, -0.8],
            [1.5, 0.5, 0.0],
        ]);
        let pdf = |p: &[f64; 3]| s.pdf(p);
        let grid = chi2::Grid::new(&pdf, s.domain(), 7, 9).unwrap();
        let mut counts = vec![0u32; 63];
        let mut az = Vec::new();
        let (outside, first) = grid.count_batch(&pts, &mut counts, &mut az);
        let mut h = chi2::Histogram::new(grid.clone());
        for p in &pts {
            h.add(p);
        }
        let counts: Vec<u64> = counts.iter().map(|&c| u64::from(c)).collect();
        assert_eq!(counts, h.counts, "{name}");
        assert_eq!(outside, h.outside, "{name}");
        assert_eq!(first, h.first_outside, "{name}");
        let m = s.marginals().len();
        let mut cols = vec![vec![0.0; pts.len()]; m];
        {
            let mut views: Vec<&mut [f64]> = cols.iter_mut().map(|c| &mut c[..]).collect();
            let known = s.domain().azimuthal().then_some(&az[..]);
            s.pit_into(&pts, known, &mut views);
        }
        for (k, p) in pts.iter().enumerate() {
            if s.domain().azimuthal() {
                assert_eq!(
                    az[k].to_bits(),
                    sampler::azimuth_fraction(p).to_bits(),
                    "{name} {p:?}"
                );
            }
            let mut v = vec![0.0; m];
            s.pit(p, &mut v);
            for i in 0..m {
                assert_eq!(
                    cols[i][k].to_bits(),
                    v[i].to_bits(),
                    "{name} {p:?} marginal {i}"
                );
            }
        }
    }
}
