//! The inter-stream correlation check, both ways: per-pixel MINSTD (seed = k + 1, read
//! across pixels, the layout `render` draws its streaks with), the LCG hash and the trig hash
//! fail; pcg3d and xxhash32 on a raster and MT19937 seeded per pixel pass; and under the null
//! its p-values are uniform, so its false-alarm rate is the bands'.

use rayon::prelude::*;
use rngharness::generator::Seed;
use rngharness::outcome::{Outcome, Verdict};
use rngharness::stats::{ecdf, ks};

fn run(spec: &str, check: &str, seed: u64) -> Outcome {
    crate::common::run_check(spec, Seed::Derived(seed), check)
}

#[test]
fn per_pixel_minstd_and_the_weak_hashes_fail() {
    for (spec, check) in [
        ("minstd", "interstream:streams=4096,depth=16"),
        ("family:minstd@seq=1,streams=4096,depth=16", "interstream"),
        ("hash:lcg@raster=256x256", "interstream"),
        // The trig hash's neighbours correlate only where sin's argument is small (its 512²
        // picture's first rows); its 24-bit words with mostly zero low bits fail elsewhere.
        ("hash:trig@raster=256x256", "frequency:n=2^16,s=4,r=20"),
    ] {
        let o = run(spec, check, 1);
        assert_eq!(o.verdict, Verdict::Fail, "{spec}: {o:?}");
    }
}

#[test]
fn good_per_pixel_streams_and_hashes_pass() {
    for (spec, check) in [
        ("mt19937", "interstream:streams=1024,depth=8"),
        ("family:mt19937@seq=1,streams=1024,depth=8", "interstream"),
        (
            "family:minstd@hash=pcg,streams=4096,depth=16",
            "interstream",
        ),
        (
            "family:pcg32@stream,streams=1024,depth=8,order=serial",
            "interstream",
        ),
        ("hash:pcg3d@raster=256x256", "interstream"),
        ("hash:xxhash32@raster=256x256", "interstream"),
    ] {
        let o = run(spec, check, 1);
        assert_eq!(o.verdict, Verdict::Pass, "{spec}: {o:?}");
    }
}

#[test]
fn the_check_is_uniform_under_the_null() {
    // 300 seeds each of a hashed raster (each seed a different first frame) and a PCG32
    // stream family; KS of the p-values, and no alarm beyond the bands' rate.
    for spec in [
        "hash:pcg3d@raster=64x64",
        "family:pcg32@stream,streams=256,depth=8",
    ] {
        let mut ps: Vec<f64> = (0..300u64)
            .into_par_iter()
            .map(|s| run(spec, "interstream", s * 7919 + 11).p_value.unwrap().p())
            .collect();
        let st = ecdf::ks_statistics(&mut ps).unwrap();
        let p = ks::pvalue(ps.len() as u64, st.d).unwrap().p();
        assert!(p > 1e-3, "{spec}: KS of the p-values D = {}, p = {p}", st.d);
        let alarms = ps
            .iter()
            .filter(|&&p| !(0.001..=0.999).contains(&p))
            .count();
        assert!(alarms <= 3, "{spec}: {alarms} suspects in 300");
    }
}

#[test]
fn sources_without_enough_streams_are_skipped() {
    let o = run("hash:pcg@raster=32x32", "interstream", 1);
    assert!(matches!(o.verdict, Verdict::Skipped { .. }), "{o:?}");
    let o = run("hash:pcg@raster=64x64", "interstream:streams=64", 1);
    assert!(matches!(o.verdict, Verdict::Skipped { .. }), "{o:?}");
}
