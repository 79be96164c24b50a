//! Scene plans and `run --scene`: what a scene needs, what is skipped and why.

use std::process::{Command, Output};

fn bin() -> Command {
    crate::common::bin()
}

fn plan(scene: &str) -> (Output, serde_json::Value) {
    let o = bin()
        .args(["plan", "--scene", scene, "--json", "-"])
        .output()
        .unwrap();
    let j = serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null);
    (o, j)
}

fn fixture(name: &str) -> String {
    format!("{}/fixtures/scenes/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn full_hd_at_64_spp_is_beyond_minstds_period() {
    // 1920·1080·64 paths × (6 + 8·7) numbers = 8 228 044 800 ≈ 2^32.9 draws: the √period rule
    // needs 2^65.9, MINSTD has 2^31 − 2.
    let (o, j) = plan(&fixture("fullhd-64spp.toml"));
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(j["draws"], 8_228_044_800u64);
    assert_eq!(j["dims_per_path"], 62);
    assert_eq!(j["requirements"][0]["holds"], false);
    assert!(
        j["checks"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["check"] == "lattice:dims=24,stride=1")
    );
    let skipped = j["skipped"].as_array().unwrap();
    assert!(
        skipped
            .iter()
            .all(|s| !s["reason"].as_str().unwrap().is_empty())
    );
    assert!(
        skipped
            .iter()
            .any(|s| s["check"].as_str().unwrap().contains("phong"))
    );
}

#[test]
fn four_hundred_bounces_exceed_mt19937_equidistribution() {
    // 400 bounces × 2 numbers = 800 dimensions > 623 (Matsumoto & Nishimura 1998).
    let (o, j) = plan(&fixture("deep-bounces.toml"));
    assert_eq!(o.status.code(), Some(1));
    let r = j["requirements"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["name"].as_str().unwrap().contains("623"))
        .expect("an equidistribution requirement");
    assert_eq!(r["holds"], false);
    assert!(String::from_utf8_lossy(&o.stderr).contains("beyond"));
}

#[test]
fn a_tiny_scene_is_fine_with_minstd() {
    // 32·32·4 paths × 6 numbers = 24 576 ≈ 2^14.6 draws; 2^29.2 ≤ 2^31 − 2.
    let (o, j) = plan(&fixture("tiny.toml"));
    assert_eq!(o.status.code(), Some(0), "{j}");
    assert_eq!(j["requirements"][0]["holds"], true);
    let dir = tempfile::tempdir().unwrap();
    let o = bin()
        .args(["run", "--scene", &fixture("tiny.toml"), "--json", "-", "-q"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // Only the planned checks ran, and the report carries the skipped ones with reasons.
    let ran = r["generators"][0]["checks"].as_array().unwrap().len();
    assert_eq!(ran, r["plan"]["checks"].as_array().unwrap().len());
    assert!(!r["plan"]["skipped"].as_array().unwrap().is_empty());
}

#[test]
fn every_check_in_the_catalog_is_planned_or_skipped() {
    // A plan accounts for every check: a check added to the catalog must be planned for a
    // scene or listed as skipped with a reason — for every built-in scene, with generators
    // whose period is known from theory, documented or unknown, with and without samplers.
    use rngharness::check;
    use rngharness::scene::{BUILT_IN, Plan, Scene};
    for (name, _) in BUILT_IN {
        let base = Scene::load(name).unwrap();
        for generator in [
            base.generator.as_str(),
            "randu",
            "mt19937",
            "pcg32",
            "stdin",
        ] {
            for samplers in [base.samplers.clone(), Vec::new()] {
                let mut scene = base.clone();
                scene.generator = generator.to_string();
                scene.samplers = samplers;
                let plan = Plan::from_scene(&scene).unwrap();
                let planned: Vec<&str> = plan
                    .checks
                    .iter()
                    .map(|c| c.check.split(':').next().unwrap())
                    .collect();
                // Skipped lines name a check, or several for one sampler ("a, b for s").
                let skipped: Vec<&str> = plan
                    .skipped
                    .iter()
                    .flat_map(|c| c.check.split(" for ").next().unwrap().split(", "))
                    .collect();
                // Every skipped line gives its check's own documented reason (before: only a
                // non-empty one); the planner's own skips name what rules the check out.
                for sk in &plan.skipped {
                    let first = sk.check.split(" for ").next().unwrap().split(", ").next();
                    let row = check::catalog()
                        .into_iter()
                        .find(|c| Some(c.id) == first)
                        .unwrap_or_else(|| panic!("`{}` is no check", sk.check));
                    let want: Vec<&str> = match row.scene {
                        check::api::SceneRole::PerSampler { unused } => vec![unused],
                        check::api::SceneRole::Skipped {
                            reason: check::api::SkipReason::Always(r),
                            ..
                        } => vec![r],
                        check::api::SceneRole::Skipped {
                            reason:
                                check::api::SkipReason::ByPeriod {
                                    lcg,
                                    documented,
                                    unknown,
                                },
                            ..
                        } => vec![lcg, documented, unknown],
                        check::api::SceneRole::Planned => {
                            assert!(
                                sk.reason.len() > 10 && !sk.reason.contains("TODO"),
                                "{name} / {generator}: {}: `{}`",
                                sk.check,
                                sk.reason
                            );
                            continue;
                        }
                    };
                    assert!(
                        want.contains(&sk.reason.as_str()),
                        "{name} / {generator}: {}: `{}` is not one of {want:?}",
                        sk.check,
                        sk.reason
                    );
                }
                for c in check::catalog() {
                    assert!(
                        planned.contains(&c.id) || skipped.contains(&c.id),
                        "scene `{name}` with {generator}: `{}` is neither planned nor skipped",
                        c.id
                    );
                }
            }
        }
    }
}

#[test]
fn run_scene_runs_fewer_words_than_standard() {
    // "Measurably faster": count the words both draw on MINSTD (timing is for benchmarks).
    let dir = tempfile::tempdir().unwrap();
    let words = |args: &[&str]| -> u64 {
        let o = bin()
            .args(args)
            .args(["--json", "-", "-q"])
            .current_dir(dir.path())
            .output()
            .unwrap();
        let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        r["generators"][0]["checks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["samples"].as_u64().unwrap())
            .sum()
    };
    let scene = words(&["run", "--scene", &fixture("fullhd-64spp.toml")]);
    let standard = words(&["run", "minstd", "--profile", "standard"]);
    assert!(
        scene * 5 < standard,
        "scene {scene} words, standard {standard}"
    );
}

#[test]
fn bad_scene_files_name_the_field_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let base = "name = \"x\"\nresolution = [10, 10]\nsamples_per_pixel = 4\nmax_bounces = 2\ngenerator = \"minstd\"\n";
    let cases = [
        (
            base.replace("samples_per_pixel = 4", "samples_per_pixel = 0"),
            "`samples_per_pixel`, line 3",
        ),
        (
            base.replace("max_bounces = 2", "max_bounces = -2"),
            "line 4",
        ),
        (
            base.replace("max_bounces = 2\n", ""),
            "missing field `max_bounces`",
        ),
        (
            format!("{base}samplers = [\"cosine-hemisfere\"]\n"),
            "did you mean `cosine-hemisphere`",
        ),
        (
            base.replace("\"minstd\"", "\"minstdd\""),
            "`generator`, line 5",
        ),
        (
            format!("{base}streams = \"sideways\"\n"),
            "`streams`, line 6",
        ),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("s{i}.toml"));
        std::fs::write(&path, text).unwrap();
        let o = bin().args(["plan", "--scene"]).arg(&path).output().unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{needle}: {e}");
        assert!(e.contains(needle), "expected `{needle}` in: {e}");
    }
    let o = bin().args(["plan", "--scene", "tinny"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("did you mean `tiny`"));
}

/// The largest |correlation| of residuals (pixel − reference) between pixels (dx, dy) apart,
/// over the small offsets 0 ≤ dy ≤ 3, −3 ≤ dx ≤ 3 (not both 0): structure in the noise.
fn neighbour_correlation(img: &[f64], reference: &[f64], size: usize) -> f64 {
    let r: Vec<f64> = img.iter().zip(reference).map(|(a, b)| a - b).collect();
    let mut best: f64 = 0.0;
    for dy in 0..=3i64 {
        for dx in -3..=3i64 {
            if dy == 0 && dx <= 0 {
                continue;
            }
            let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
            for y in 0..size as i64 - dy {
                for x in 3..size as i64 - 3 {
                    let a = r[(y * size as i64 + x) as usize];
                    let b = r[((y + dy) * size as i64 + x + dx) as usize];
                    sxy += a * b;
                    sxx += a * a;
                    syy += b * b;
                }
            }
            best = best.max((sxy / (sxx * syy).sqrt()).abs());
        }
    }
    best
}

#[test]
fn pictures_show_minstd_per_pixel_seeding_and_cosine_winning_at_equal_time() {
    use rngharness::bench::picture::render_all;
    // 64×64 at 8 spp, seed 1. MINSTD seeded with consecutive pixel indices gives nearby pixels
    // related directions: the largest correlation of their errors over small offsets is 0.25
    // (measured by this test's `neighbour_correlation`, printed with --nocapture), against
    // 0.043 for MT19937 — about the largest of 24 draws of sd ≈ 1/60 noise.
    // Cosine beats uniform at equal time (RMSE ratio ≈ 0.55).
    let imgs = render_all(64, 8, 1).unwrap();
    let reference = &imgs[4].pixels;
    let minstd = neighbour_correlation(&imgs[0].pixels, reference, 64);
    let mt = neighbour_correlation(&imgs[1].pixels, reference, 64);
    println!("neighbour correlation of errors: MINSTD {minstd:.3}, MT19937 {mt:.3}");
    assert!(minstd > 0.15, "MINSTD neighbour correlation {minstd}");
    assert!(mt < 0.1, "MT19937 neighbour correlation {mt}");
    assert!(
        imgs[3].rmse.unwrap() < imgs[2].rmse.unwrap(),
        "cosine vs uniform at equal time"
    );
    let png = rngharness::bench::picture::to_png(&imgs[0]).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn per_pixel_and_hash_scenes_plan_the_interstream_check_and_others_skip_it() {
    use rngharness::scene::{Plan, Scene};
    let plan = |name: &str| Plan::from_scene(&Scene::load(name).unwrap()).unwrap();
    let p = plan("per-pixel-minstd");
    assert!(
        p.checks
            .iter()
            .any(|c| c.check == "interstream:streams=65536,depth=32"),
        "{:?}",
        p.checks
    );
    let p = plan("hash-pcg3d");
    assert!(p.checks.iter().any(|c| c.check == "interstream:tiles=64"));
    let p = plan("fullhd-64spp");
    let s = p.skipped.iter().find(|s| s.check == "interstream").unwrap();
    assert!(s.reason.contains("one stream"), "{}", s.reason);
}
