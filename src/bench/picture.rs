//! Pictures that make generator and sampling choices visible: a diffuse floor (albedo 3/4)
//! under the sky L(θ) = 1 + cos θ with a sphere (radius ½, centre 0.6 above the floor)
//! casting a soft shadow, seen from straight above, each pixel one Monte Carlo estimate of the
//! reflected radiance (ρ/π)∫ L(ω) V(ω) cos θ dω.
//!
//! Four images: the same sample count with MINSTD and with MT19937, each pixel seeded with its
//! index (a common renderer layout — and MINSTD's first outputs from consecutive seeds are
//! nearly equal, so neighbouring pixels draw nearly the same directions and the noise turns into
//! structure); and, at equal time, uniform against cosine hemisphere sampling with MT19937.
//! Each image's RMSE against a 1024-sample MT19937 reference is printed and stored.

use crate::generator::Seed;
use crate::sampler;
use crate::spec::GeneratorSpec;
use crate::{Error, Result};
use serde::Serialize;
use std::time::Instant;

const RHO: f64 = 0.75;
const CENTRE: [f64; 3] = [0.0, 0.0, 0.6];
const RADIUS: f64 = 0.5;

/// Whether the ray from the floor point (x, y, 0) along d (d_z > 0) hits the sphere.
fn occluded(x: f64, y: f64, d: &[f64; 3]) -> bool {
    let o = [x - CENTRE[0], y - CENTRE[1], -CENTRE[2]];
    let b = o[0] * d[0] + o[1] * d[1] + o[2] * d[2];
    let c = o[0] * o[0] + o[1] * o[1] + o[2] * o[2] - RADIUS * RADIUS;
    let disc = b * b - c;
    disc > 0.0 && -b - disc.sqrt() > 0.0
}

/// How each pixel's stream is seeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Streams {
    /// Pixel k uses a generator seeded with k + 1.
    PerPixelIndex,
    /// One stream for the whole image, pixels in scan order.
    Global,
}

/// One rendered image. Fields in alphabetical order: the order of the `render` document,
/// which has always listed them so.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct Image {
    /// What it shows.
    pub label: String,
    /// Pixel values, row-major.
    #[serde(skip)]
    pub pixels: Vec<f64>,
    /// RMSE against the reference image (filled in by [`render_all`]).
    pub rmse: Option<f64>,
    /// Seconds spent.
    pub seconds: f64,
    /// Side in pixels.
    pub size: usize,
    /// Samples per pixel.
    pub spp: u64,
}

/// Render one image.
pub fn render(
    label: &str,
    generator: &str,
    sampler_name: &str,
    streams: Streams,
    size: usize,
    spp: u64,
    seed: u64,
) -> Result<Image> {
    let spec = GeneratorSpec::parse(generator)?;
    let s = sampler::build(sampler_name)?;
    let t0 = Instant::now();
    let mut pixels = vec![0.0; size * size];
    let mut global = match streams {
        Streams::Global => Some(spec.build(Seed::Exact(seed))?),
        Streams::PerPixelIndex => None,
    };
    let mut u = vec![0.0; 2 * spp as usize];
    for (k, px) in pixels.iter_mut().enumerate() {
        let (i, j) = (k % size, k / size);
        let x = 2.0 * (i as f64 + 0.5) / size as f64 - 1.0;
        let y = 1.0 - 2.0 * (j as f64 + 0.5) / size as f64;
        let got = match global.as_mut() {
            Some(g) => g.fill_uniforms(&mut u),
            None => spec.build(Seed::Exact(k as u64 + 1))?.fill_uniforms(&mut u),
        };
        if got < u.len() {
            return Err(Error::Other(format!("{generator}: the stream ended")));
        }
        let mut sum = 0.0;
        for pair in u.chunks_exact(2) {
            let d = s.sample(pair);
            let pdf = s.pdf(&d);
            if pdf > 0.0 && d[2] > 0.0 && !occluded(x, y, &d) {
                sum += RHO / std::f64::consts::PI * (1.0 + d[2]) * d[2] / pdf;
            }
        }
        *px = sum / spp as f64;
    }
    Ok(Image {
        label: label.to_string(),
        size,
        spp,
        seconds: t0.elapsed().as_secs_f64(),
        rmse: None,
        pixels,
    })
}

/// Encode as an 8-bit greyscale PNG (value/2 with gamma 1/2.2).
pub fn to_png(img: &Image) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, img.size as u32, img.size as u32);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc
            .write_header()
            .map_err(|e| Error::Other(format!("png: {e}")))?;
        let bytes: Vec<u8> = img
            .pixels
            .iter()
            .map(|&v| ((v / 2.0).clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0).round() as u8)
            .collect();
        w.write_image_data(&bytes)
            .map_err(|e| Error::Other(format!("png: {e}")))?;
    }
    Ok(out)
}

/// The four comparison images and the reference, RMSE filled in.
pub fn render_all(size: usize, spp: u64, seed: u64) -> Result<Vec<Image>> {
    let reference = render(
        "reference (MT19937, cosine, 1024 spp)",
        "mt19937",
        "cosine-hemisphere",
        Streams::Global,
        size,
        1024,
        seed ^ 0x5eed,
    )?;
    // The generators side by side, each pixel's stream seeded with its index.
    let mut images = [("MINSTD", "minstd"), ("MT19937", "mt19937")]
        .into_iter()
        .map(|(label, spec)| {
            render(
                &format!("{label}, pixel k seeded k+1, cosine, {spp} spp"),
                spec,
                "cosine-hemisphere",
                Streams::PerPixelIndex,
                size,
                spp,
                seed,
            )
        })
        .collect::<Result<Vec<_>>>()?;
    let cosine = render(
        &format!("MT19937, cosine sampling, {spp} spp"),
        "mt19937",
        "cosine-hemisphere",
        Streams::Global,
        size,
        spp,
        seed,
    )?;
    // Equal time: give uniform sampling the sample count that fits cosine's time, the cost per
    // sample of each measured on probes 8× longer than the images (best of three).
    let cost = |name: &str| -> Result<f64> {
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let p = render(
                "probe",
                "mt19937",
                name,
                Streams::Global,
                size,
                8 * spp,
                seed,
            )?;
            best = best.min(p.seconds);
        }
        Ok(best)
    };
    let (tc, tu) = (cost("cosine-hemisphere")?, cost("uniform-hemisphere")?);
    let uspp = ((spp as f64 * tc / tu.max(1e-12)).round() as u64).max(1);
    let uniform = render(
        &format!("MT19937, uniform sampling, {uspp} spp (same time as cosine)"),
        "mt19937",
        "uniform-hemisphere",
        Streams::Global,
        size,
        uspp,
        seed,
    )?;
    images.push(uniform);
    images.push(cosine);
    for img in &mut images {
        let mse = img
            .pixels
            .iter()
            .zip(&reference.pixels)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            / img.pixels.len() as f64;
        img.rmse = Some(mse.sqrt());
    }
    images.push(reference);
    Ok(images)
}
