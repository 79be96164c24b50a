//! The HTML pages, rendered for real: headless Chromium (Debian's `chromium`, installed by
//! `.ci/run` when absent) loads each page, an inline script appended to a copy of it counts
//! the images that decoded (`complete` with `naturalWidth > 0`), and the test reads the
//! rendered DOM. Without Chromium the test says so loudly and passes, unless
//! `RNGHARNESS_REQUIRE_TOOLS=1` (set by `.ci/run` once it has installed it) makes that a
//! failure.

use crate::common::{run_in, stderr};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The Chromium binary, if there is one.
fn chromium() -> Option<PathBuf> {
    let required = std::env::var("RNGHARNESS_REQUIRE_TOOLS").is_ok_and(|v| v == "1");
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        if let Ok(o) = Command::new(name).arg("--version").output()
            && o.status.success()
        {
            return Some(PathBuf::from(name));
        }
    }
    assert!(
        !required,
        "RNGHARNESS_REQUIRE_TOOLS=1 but no chromium on PATH"
    );
    eprintln!(
        "\n*** WARNING: chromium is not installed: the HTML pages were NOT rendered. ***\n\
         *** Install it (`apt-get install chromium`; .ci/run does) to run this test.  ***\n"
    );
    None
}

/// The page's DOM after Chromium loaded it, with `#images` holding `total loaded`.
fn render(browser: &Path, page: &Path, profile: &Path) -> String {
    let html = std::fs::read_to_string(page).unwrap();
    let probe = "<div id=\"images\">pending</div><script>window.addEventListener('load', \
                 function () { var all = Array.from(document.images); \
                 var ok = all.filter(function (i) { return i.complete && i.naturalWidth > 0; }); \
                 document.getElementById('images').textContent = all.length + ' ' + ok.length; \
                 });</script></body>";
    assert!(html.contains("</body>"), "{}", page.display());
    let probed = page.with_extension("probe.html");
    std::fs::write(&probed, html.replace("</body>", probe)).unwrap();
    let o = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--virtual-time-budget=10000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--dump-dom")
        .arg(format!("file://{}", probed.display()))
        .output()
        .expect("chromium starts");
    assert!(o.status.success(), "{}", stderr(&o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `(total, loaded)` images of a rendered DOM.
fn images(dom: &str) -> (usize, usize) {
    let at = dom
        .find("<div id=\"images\">")
        .expect("the probe is in the DOM")
        + 17;
    let text = &dom[at..at + dom[at..].find('<').unwrap()];
    let mut n = text.split_whitespace().map(|w| {
        w.parse::<usize>()
            .unwrap_or_else(|_| panic!("probe: `{text}`"))
    });
    (n.next().unwrap(), n.next().unwrap())
}

#[test]
fn pages_render_in_chromium_with_every_image_loaded() {
    let Some(browser) = chromium() else { return };
    let dir = tempfile::tempdir().unwrap();
    let profile = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A run (the default job's self-test) with --html and the page beside its JSON.
    let o = run_in(d, &["run", "--html", "page.html", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let beside = d.join("reports/smoke-minstd-randu-mt19937.html");
    assert_eq!(
        std::fs::read(&beside).unwrap().len(),
        std::fs::read(d.join("page.html")).unwrap().len()
    );
    let dom = render(&browser, &d.join("page.html"), profile.path());
    for text in [
        "rngharness run: smoke",
        "exit status 0",
        "birthday-spacings",
        "randu",
        "FAIL",
        "p (upper tail)",
        "Skipped checks",
        "Rerun",
    ] {
        assert!(dom.contains(text), "`{text}` not in the rendered page");
    }
    assert_eq!(images(&dom), (1, 1), "the p-value figure decoded");
    // sampler, lattice and bench pages.
    let cases: [(&[&str], &str, &[&str], usize); 3] = [
        (
            &["sampler", "cosine-hemisphere", "--n", "20000", "-q"],
            "reports/sampler-cosine-hemisphere-mt19937.html",
            &["cosine-hemisphere", "marginal"],
            2,
        ),
        (
            &["lattice", "randu", "mt19937", "--dims", "2..4"],
            "reports/lattice-randu-mt19937.html",
            &["randu", "FAIL", "spectral test"],
            6,
        ),
        (
            &[
                "bench",
                "--scene",
                "furnace",
                "--gen",
                "pcg32",
                "--seeds",
                "4",
                "--max-samples",
                "64",
                "-q",
            ],
            "reports/bench-furnace.html",
            &["furnace", "pcg32"],
            2,
        ),
    ];
    for (args, page, texts, figures) in cases {
        let o = run_in(d, args);
        assert!(
            o.status.code().is_some_and(|c| c < 2),
            "{args:?}: {}",
            stderr(&o)
        );
        let dom = render(&browser, &d.join(page), profile.path());
        for t in texts {
            assert!(dom.contains(t), "{page}: `{t}` not in the rendered page");
        }
        assert!(dom.contains("Rerun"), "{page}");
        assert_eq!(images(&dom), (figures, figures), "{page}");
    }
}

/// A page whose figure cannot be decoded is caught: the probe is not fooled by an `<img>`.
#[test]
fn a_broken_figure_is_counted_as_not_loaded() {
    let Some(browser) = chromium() else { return };
    let dir = tempfile::tempdir().unwrap();
    let profile = tempfile::tempdir().unwrap();
    let page = dir.path().join("broken.html");
    std::fs::write(
        &page,
        "<!DOCTYPE html><html><body><img src=\"data:image/svg+xml;base64,PHN2Zz4=\">\
         <img src=\"data:image/svg+xml;base64,PHN2ZyB4bWxucz0iaHR0cDovL3d3dy53My5vcmcvMjAwMC9\
         zdmciIHdpZHRoPSIxMCIgaGVpZ2h0PSIxMCIvPg==\"></body></html>",
    )
    .unwrap();
    assert_eq!(images(&render(&browser, &page, profile.path())), (2, 1));
}
