//! The renderer's hashes against known answers computed independently
//! (`fixtures/scripts/hash_known_answers.py`, from the published definitions), and the
//! grammar of `hash:` and `family:` sources.

use rngharness::generator::Seed;
use rngharness::generator::hash::{HASHES, Hash};
use rngharness::spec::GeneratorSpec;

use crate::common;

fn words(text: &str) -> Vec<u32> {
    text.split(';').map(|w| w.parse().unwrap()).collect()
}

#[test]
fn every_hash_matches_its_known_answers() {
    let text = std::fs::read_to_string(
        common::root().join("fixtures/known_answers/hash_known_answers.csv"),
    )
    .unwrap();
    let mut seen = std::collections::BTreeSet::new();
    let mut rows = 0;
    for line in text.lines().skip(1) {
        let mut f = line.split(',');
        let (name, inputs, outputs) = (f.next().unwrap(), f.next().unwrap(), f.next().unwrap());
        let h = Hash::parse(name).unwrap();
        let mut v = [0u32; 4];
        for (slot, w) in v.iter_mut().zip(words(inputs)) {
            *slot = w;
        }
        let want = words(outputs);
        let got = h.eval(v);
        assert_eq!(&got[..want.len()], &want[..], "{name}({inputs})");
        seen.insert(h.info().name);
        rows += 1;
    }
    assert!(rows > 100);
    for h in HASHES {
        assert!(seen.contains(h.name), "{} has no known answer", h.name);
    }
}

#[test]
fn a_raster_source_emits_the_hash_of_each_pixel_in_order() {
    let spec = GeneratorSpec::parse("hash:pcg3d@raster=4x3,frames=2").unwrap();
    assert_eq!(spec.canonical(), "hash:pcg3d@raster=4x3,frames=2");
    let mut g = spec.build(Seed::Exact(10)).unwrap();
    let mut w = vec![0u64; 4 * 3 * 3];
    g.fill_words(&mut w);
    let h = Hash::parse("pcg3d").unwrap();
    // Pixel (1, 2) of frame 10 is input 9.
    let want = h.eval([1, 2, 10, 0]);
    assert_eq!(w[27..30], [want[0] as u64, want[1] as u64, want[2] as u64]);
    // A 1-word hash is nested: h(x + h(y + h(f))).
    let spec = GeneratorSpec::parse("hash:pcg@raster=4x3,seed=7").unwrap();
    let mut g = spec.build(Seed::Exact(7)).unwrap();
    let p = |v: u32| Hash::parse("pcg").unwrap().eval([v, 0, 0, 0])[0];
    let mut w = vec![0u64; 6];
    g.fill_words(&mut w);
    assert_eq!(
        w[5],
        p(1u32.wrapping_add(p(1u32.wrapping_add(p(7))))) as u64
    );
}

#[test]
fn bad_hash_and_family_specs_are_refused_by_name() {
    for (spec, says) in [
        ("hash:pcg5d", "pcg"),
        ("hash:tea1", "2..=64"),
        ("hash:tea", "rounds"),
        ("hash:pcg@raster=0x10", "1..=65536"),
        ("hash:pcg@raster=10", "WxH"),
        ("hash:pcg@counter,frames=3", "no frames"),
        ("hash:pcg@grid", "counter"),
        ("hash:pcg@counter,seed=2^33", "32-bit"),
        ("family:minstd", "SEEDING"),
        ("family:minstd@stream", "PCG32"),
        ("family:mt19937@jump", "jump-ahead"),
        ("family:minstd@seq=0", "seed"),
        ("family:minstd@seq,streams=1", "at least 2"),
        ("family:minstd@seq,streams=2^20,depth=2^10", "2^22"),
        ("family:file:x.bin@seq", "built-in"),
        ("family:minstd:seed=3@seq", "seed=S"),
        ("family:pcg32@stream,order=sideways", "order"),
    ] {
        let e = GeneratorSpec::parse(spec)
            .err()
            .unwrap_or_else(|| panic!("{spec} parsed"));
        assert!(e.to_string().contains(says), "{spec}: {e}");
    }
    for spec in [
        "hash:tea4@raster=16x16",
        "family:pcg32@stream,streams=64,depth=4,order=serial",
        "family:minstd@hash=pcg,streams=2^10",
        "family:xoshiro256++@jump,streams=64,depth=2",
    ] {
        let s = GeneratorSpec::parse(spec).unwrap();
        assert_eq!(GeneratorSpec::parse(&s.canonical()).unwrap(), s, "{spec}");
        let mut g = s.build(Seed::Exact(3)).unwrap();
        assert_eq!(g.fill_words(&mut [0u64; 1000]), 1000, "{spec}");
    }
}

#[test]
fn the_cli_runs_hash_and_family_sources() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::run_in(
        dir.path(),
        &[
            "run",
            "hash:pcg3d@raster=64x64",
            "--check",
            "ks-uniform:n=4096",
            "--json",
            "-",
            "--quiet",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", common::stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["generators"][0]["spec"], "hash:pcg3d@raster=64x64");
    let o = common::run_in(dir.path(), &["run", "hash:nope", "--check", "ks-uniform"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        common::stderr(&o).contains("nope"),
        "{}",
        common::stderr(&o)
    );
}

#[test]
fn noise_writes_the_picture_and_its_spectrum() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::run_in(
        dir.path(),
        &[
            "noise",
            "hash:lcg@raster=64x64",
            "--size",
            "64",
            "--out",
            ".",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", common::stderr(&o));
    let stem = "noise-hash_lcg_raster_64x64";
    for ext in [".png", "-spectrum.png"] {
        let bytes = std::fs::read(dir.path().join(format!("{stem}{ext}"))).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    }
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join(format!("{stem}.json"))).unwrap())
            .unwrap();
    assert_eq!(j["kind"], "noise");
    assert!(j["noise"]["peak_log10_p"].as_f64().unwrap() < -10.0, "{j}");
    let o = common::run_in(dir.path(), &["noise", "hash:pcg3d", "--size", "3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        common::stderr(&o).contains("--size"),
        "{}",
        common::stderr(&o)
    );
}

#[test]
fn the_battery_runs_on_a_family_in_either_order() {
    let dir = tempfile::tempdir().unwrap();
    for order in ["across", "serial"] {
        let spec = format!("family:mt19937@seq,streams=256,depth=16,order={order}");
        let o = common::run_in(
            dir.path(),
            &[
                "run",
                &spec,
                "--check",
                "ks-uniform:n=2^14",
                "--check",
                "serial:t=2,s=4",
                "--json",
                "-",
                "--quiet",
            ],
        );
        assert_eq!(o.status.code(), Some(0), "{order}: {}", common::stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["generators"][0]["spec"], spec.as_str());
        assert_eq!(v["summary"]["pass"], 2, "{order}: {v}");
    }
}
