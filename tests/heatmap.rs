//! The chi-square's heat map of (O − E)/√E on the chart: a local defect (2 % of cosine
//! samples moved into one small patch) fails, and the heat map's largest residual is the
//! patch's cell, outlined and named in the SVG; a correct sampler's largest |residual| stays
//! below 4.5 (probability ≈ 1.4e-3 of exceeding it on 200 cells under the null; fixed seed).
//! The command line writes the map of a failing run.

use rngharness::sampler::{self, chi2, plots};

/// Cosine-hemisphere points from SplitMix64 (seed `seed`); with `patch`, every 50th point
/// is moved into z ∈ [0.80, 0.82], φ/2π ∈ [0.30, 0.32].
fn points(n: usize, seed: u64, patch: bool) -> Vec<[f64; 3]> {
    let mut state = seed;
    let mut u = move || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|k| {
            let (u1, u2) = (u(), u());
            let (z, b) = if patch && k % 50 == 0 {
                (0.80 + 0.02 * u1, 0.30 + 0.02 * u2)
            } else {
                ((1.0 - u1).sqrt(), u2)
            };
            let r = (1.0 - z * z).sqrt();
            let ph = 2.0 * std::f64::consts::PI * b;
            [r * ph.cos(), r * ph.sin(), z]
        })
        .collect()
}

fn test(pts: &[[f64; 3]]) -> (chi2::Chi2Result, chi2::Grid) {
    let s = sampler::build("cosine-hemisphere").unwrap();
    let pdf = |p: &[f64; 3]| s.pdf(p);
    let grid = chi2::Grid::new(&pdf, s.domain(), 14, 14).unwrap();
    let mut h = chi2::Histogram::new(grid.clone());
    for p in pts {
        h.add(p);
    }
    (chi2::chi2_test(&h, &pdf).unwrap(), grid)
}

#[test]
fn heat_map_points_at_a_local_defect() {
    let (good, _) = test(&points(100_000, 41, false));
    let (_, r) = good.worst_residual().unwrap();
    assert!(good.p_value.p() > 1e-3, "{:e}", good.p_value.p());
    assert!(r.abs() < 4.5, "a correct sampler's max |r| = {r}");
    let (bad, grid) = test(&points(100_000, 41, true));
    assert!(bad.p_value.p() < 1e-10, "{:e}", bad.p_value.p());
    let (cell, r) = bad.worst_residual().unwrap();
    // The patch's centre lies in the worst cell, and its excess is large and positive.
    let centre = {
        let (z, b) = (0.81f64, 0.31f64);
        let rr = (1.0 - z * z).sqrt();
        let ph = 2.0 * std::f64::consts::PI * b;
        [rr * ph.cos(), rr * ph.sin(), z]
    };
    assert_eq!(Some(cell), grid.cell(&centre), "worst cell {cell}, r = {r}");
    assert!(r > 20.0, "r = {r}");
    let residuals = bad.residuals();
    assert_eq!(residuals.len(), 14 * 14);
    let svg = plots::chi2_svg(&bad, "patch", plots::chart_axes(&grid.domain)).unwrap();
    let (i, j) = (cell / 14, cell % 14);
    assert!(
        svg.contains(&format!("max |r| {:.1} at ({i}, {j}), outlined", r.abs())),
        "the SVG names the worst cell"
    );
    let good_svg = plots::chi2_svg(&good, "good", plots::chart_axes(&grid.domain)).unwrap();
    assert_ne!(svg, good_svg);
}

/// A failing run of the command line writes the chi-square SVG with the residual map.
#[test]
fn a_failing_run_writes_the_heat_map() {
    let dir = tempfile::tempdir().unwrap();
    let o = crate::common::bin()
        .args(["sampler", "control-reused-u", "--n", "1e4", "-q", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let svg = std::fs::read_to_string(dir.path().join("sampler-control-reused-u-mt19937-chi2.svg"))
        .unwrap();
    assert!(
        svg.contains("(O − E)/√E") && svg.contains("outlined"),
        "{}",
        &svg[..200]
    );
}
