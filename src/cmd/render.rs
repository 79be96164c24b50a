//! `render`: the comparison pictures as PNGs and a JSON summary.

use super::output;
use crate::cmd::args::RenderArgs;
use rngharness::bench::picture;
use rngharness::report::Envelope;
use rngharness::{Error, Result};
use schemars::JsonSchema;
use serde::Serialize;

/// The `render` document's body.
#[derive(Debug, Serialize, JsonSchema)]
pub struct RenderDocument {
    /// The pictures, in the order rendered (the reference last).
    pub images: Vec<RenderedImage>,
}

/// One picture of the `render` document.
#[derive(Debug, Serialize, JsonSchema)]
pub struct RenderedImage {
    /// The PNG written.
    pub file: String,
    /// What it shows, how it was made and its error against the reference.
    pub image: picture::Image,
}

/// `rngharness render`.
pub fn command(args: &RenderArgs) -> Result<u8> {
    if !(8..=2048).contains(&args.size) {
        return Err(Error::invalid(
            "--size",
            format!("must be in 8..=2048, got {}", args.size),
        ));
    }
    if !(1..=4096).contains(&args.spp) {
        return Err(Error::invalid(
            "--spp",
            format!("must be in 1..=4096, got {}", args.spp),
        ));
    }
    let images = picture::render_all(args.size, args.spp, args.seed)?;
    let names = [
        "minstd-per-pixel",
        "mt19937-per-pixel",
        "uniform-equal-time",
        "cosine-equal-time",
        "reference",
    ];
    let mut summary = Vec::new();
    for (img, name) in images.iter().zip(names) {
        let path = args.out.join(format!("render-{name}.png"));
        output::file(&path, &picture::to_png(img)?)?;
        eprintln!(
            "{:<28} {:<62} rmse {}  {:.2}s",
            path.display(),
            img.label,
            img.rmse
                .map(|r| format!("{r:.4}"))
                .unwrap_or_else(|| "-".into()),
            img.seconds
        );
        summary.push(RenderedImage {
            file: path.display().to_string(),
            image: img.clone(),
        });
    }
    let body = RenderDocument { images: summary };
    let j = Envelope::new("render").wrap(&body).to_json();
    output::file(&args.out.join("render.json"), j.as_bytes())?;
    Ok(0)
}
