//! The correlation between neighbouring streams: what a renderer that seeds each pixel's
//! generator with its index (or hashes its coordinates) sees as structure in the noise.
//!
//! **Defect detected**: streams that are individually fine but related to their neighbours —
//! MINSTD seeded with k and k + 1 gives first outputs 16807·k and 16807·(k + 1) mod m, nearly
//! equal, so neighbouring pixels draw nearly the same directions (`render` draws the streaks);
//! an LCG used as a hash gives neighbouring pixels values a fixed step apart. A test of one
//! stream never sees it: the dependence is across streams, at equal positions.
//!
//! **Layout**: the words are read as tiles of N streams side by side. Each *row* is one
//! position j of N streams (output j of streams 0 … N − 1); for a source with P words per
//! evaluation (a hash's outputs, a serial family's depth) the P components are rows of their
//! own, interleaved. Where the N streams come from:
//! a `family:` source — its streams (read across: rows are positions; read serially: each
//! position j is compared between consecutive streams, P = depth); a `hash:` raster — the W
//! pixels of a scanline are the streams, each (scanline, output component) a row, a tile is a
//! frame (all F frames of a `frames=F` raster by default: the full raster); a built-in
//! generator — the check builds its per-pixel family itself, stream k seeded with B + k
//! (`base=B`, default 1: pixel k seeded with k + 1, as `render` does), N = `streams`, D =
//! `depth` rows; any other source — its words in rows of N.
//!
//! **Statistic**: with c = (w − lo + ½)/n − ½ for words uniform on lo..=hi (n values: mean 0,
//! variance σ² = (1 − n⁻²)/12 exactly), each row gives
//! z = Σ_{k=1}^{N−1} c_{k−1}·c_k / (σ²·√(N − 1)), and X = Σ z² over the rows.
//!
//! **Null distribution**: under independent uniform words the products c_{k−1}c_k have mean 0
//! and are uncorrelated with variance σ⁴, so every z has mean 0 and variance exactly 1, and
//! is asymptotically normal (a 1-dependent central limit theorem); rows share no word, so X is
//! asymptotically χ² with one degree of freedom per row, both tails reported. Validity: the
//! approximation is good for N ≥ 64 (refused below): the excess kurtosis of z is
//! (E c⁴/σ⁴)² − 3 = 0.24 over N − 1, so Var X = 2·rows·(1 + O(0.12/N)). Calibration: the p-values of
//! good sources are uniform (KS over 300 seeds in `tests/interstream.rs`), so the false-alarm
//! rate is the bands' 2·10⁻³ for SUSPECT and 2·10⁻¹⁰ for FAIL.
//!
//! **Figures**: ρ = the mean of c_{k−1}·c_k/σ² — the correlation of neighbours when a row's
//! mean is ½, larger than 1 when a whole row sits off centre (MINSTD's first outputs from
//! seeds 1 … 4096 are all below 0.04) — over the first row (`rho_first_row`; for a family
//! read across, the first outputs of consecutive seeds) and over every row (`rho_mean`), the
//! largest |z| and the layout.
//!
//! Reference: the lag-1 serial correlation test (Knuth, TAOCP vol. 2, §3.3.2 K) applied across
//! streams; per-pixel seeding and hashes as in Jarzynski & Olano, JCGT 9(3), 2020.

use super::api::{Check, CheckInfo, CheckInput, SceneRole, boxed};
use super::params::CheckParams;
use crate::generator::family::{Family, Order, Seeding};
use crate::generator::hash::source::Layout;
use crate::generator::{BATCH, Generator, Seed};
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::spec::GeneratorSpec;
use crate::stats::chi2;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "interstream",
    description: "correlation of neighbouring streams at equal positions (per-pixel seeds, \
                  hashed pixels): z per row, X = Σz² against χ²(rows)",
    params: "streams=N (default 4096; a family's or a raster's own layout otherwise), depth=D \
             (rows, default 16), tiles=T (default 1; a raster's frames), base=B (a built-in's \
             per-pixel seeds B + k, default 1)",
    build: |p| boxed(Interstream::from_params(p)),
    scene: SceneRole::Planned,
}];

/// Fewest streams per row (the normal approximation of z).
pub const MIN_STREAMS: u64 = 64;

/// Most words the check reads (2^33: the full 1920×1080×64 raster of pcg4d is 2^29).
pub const MAX_WORDS: u64 = 1 << 33;

/// The inter-stream correlation check.
#[derive(Debug, Clone)]
pub struct Interstream {
    /// Streams per row, when the source has no layout of its own.
    pub streams: Option<u64>,
    /// Rows per tile, when the source has no layout of its own.
    pub depth: Option<u64>,
    /// Tiles.
    pub tiles: Option<u64>,
    /// The first seed of a built-in's per-pixel family.
    pub base: Option<u64>,
}

/// How the words are laid out: tiles of `rows` rows of `streams` streams, `interleave`
/// components per stream position.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Grid {
    /// P: words of one stream position (a hash's outputs), each a row of its own.
    pub interleave: u64,
    /// N: streams compared.
    pub streams: u64,
    /// R: rows of P components per tile.
    pub rows: u64,
    /// T: tiles.
    pub tiles: u64,
}

impl Grid {
    /// Words read.
    pub fn words(&self) -> u64 {
        self.interleave * self.streams * self.rows * self.tiles
    }
}

impl Interstream {
    /// From `streams`, `depth`, `tiles`, `base`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let c = Interstream {
            streams: p.u64_opt("streams")?,
            depth: p.u64_opt("depth")?,
            tiles: p.u64_opt("tiles")?,
            base: p.u64_opt("base")?,
        };
        p.finish()?;
        if let Some(n) = c.streams
            && n < MIN_STREAMS
        {
            return Err(Error::invalid(
                "interstream: streams",
                format!("need at least {MIN_STREAMS} streams per row, got {n}"),
            ));
        }
        if c.depth == Some(0) || c.tiles == Some(0) {
            return Err(Error::invalid(
                "interstream: depth, tiles",
                "must be at least 1",
            ));
        }
        if let (Some(n), Some(d)) = (c.streams, c.depth)
            && n.saturating_mul(d) > crate::generator::family::MAX_TILE
        {
            return Err(Error::invalid(
                "interstream: streams × depth",
                format!("{n} × {d} words is more than a tile of 2^22"),
            ));
        }
        Ok(c)
    }

    /// The grid for `spec`, or why the check does not apply.
    pub fn grid(&self, spec: &GeneratorSpec) -> std::result::Result<Grid, String> {
        let own = |what: &str| {
            if self.streams.is_some() || self.depth.is_some() || self.base.is_some() {
                Err(format!(
                    "{what} has its own layout: streams=, depth= and base= apply to other sources"
                ))
            } else {
                Ok(())
            }
        };
        let grid = match spec {
            GeneratorSpec::Family { family, .. } => {
                own("a family")?;
                match family.order {
                    Order::Across => Grid {
                        interleave: 1,
                        streams: family.streams,
                        rows: family.depth,
                        tiles: self.tiles.unwrap_or(1),
                    },
                    Order::Serial => Grid {
                        interleave: family.depth,
                        streams: family.streams,
                        rows: 1,
                        tiles: self.tiles.unwrap_or(1),
                    },
                }
            }
            GeneratorSpec::Hash {
                hash,
                layout:
                    Layout::Raster {
                        width,
                        height,
                        frames,
                    },
                ..
            } => {
                own("a hash raster")?;
                Grid {
                    interleave: hash.info().outputs as u64,
                    streams: *width as u64,
                    rows: *height as u64,
                    tiles: self.tiles.unwrap_or(frames.unwrap_or(1) as u64),
                }
            }
            _ => {
                if self.base.is_some() && spec.built_in().is_none() {
                    return Err("base= seeds a built-in's per-pixel family".into());
                }
                Grid {
                    interleave: 1,
                    streams: self.streams.unwrap_or(4096),
                    rows: self.depth.unwrap_or(16),
                    tiles: self.tiles.unwrap_or(1),
                }
            }
        };
        if grid.streams < MIN_STREAMS {
            return Err(format!(
                "{} streams side by side: the check needs at least {MIN_STREAMS}",
                grid.streams
            ));
        }
        if grid.words() > MAX_WORDS {
            return Err(format!(
                "{} words is more than the check reads (2^33): fewer tiles",
                grid.words()
            ));
        }
        Ok(grid)
    }
}

/// The sums of one run of the check.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sums {
    /// Σ z².
    pub x: f64,
    /// Σ z.
    pub sum_z: f64,
    /// The largest |z|.
    pub max_abs_z: f64,
    /// z of each component of the first row.
    pub first_row: Vec<f64>,
    /// Rows finished.
    pub rows: u64,
    /// Words read.
    pub words: u64,
}

/// Read `grid` from `g` and sum the rows' z (the statistic's one pass; O(P) memory).
pub fn sums(g: &mut dyn Generator, grid: Grid) -> Result<std::result::Result<Sums, u64>> {
    let (lo, hi) = g.range();
    let n = (hi - lo) as f64 + 1.0;
    let inv_n = 1.0 / n;
    let var = (1.0 - inv_n * inv_n) / 12.0;
    let scale = 1.0 / (var * ((grid.streams - 1) as f64).sqrt());
    let p = grid.interleave as usize;
    let mut prev = vec![0.0f64; p];
    let mut acc = vec![0.0f64; p];
    let mut s = Sums::default();
    let total = grid.words();
    let mut buf = vec![0u64; BATCH];
    let mut comp = 0usize;
    let mut k = 0u64;
    while s.words < total {
        let want = ((total - s.words) as usize).min(BATCH);
        let got = g.fill_words(&mut buf[..want]);
        for &w in &buf[..got] {
            let c = ((w - lo) as f64 + 0.5) * inv_n - 0.5;
            if k > 0 {
                acc[comp] += prev[comp] * c;
            }
            prev[comp] = c;
            if k == grid.streams - 1 {
                let z = acc[comp] * scale;
                acc[comp] = 0.0;
                s.x += z * z;
                s.sum_z += z;
                s.max_abs_z = s.max_abs_z.max(z.abs());
                if s.rows < grid.interleave {
                    s.first_row.push(z);
                }
                s.rows += 1;
            }
            comp += 1;
            if comp == p {
                comp = 0;
                k += 1;
                if k == grid.streams {
                    k = 0;
                }
            }
        }
        s.words += got as u64;
        if got < want {
            if let Some(e) = g.take_error() {
                return Err(e);
            }
            return Ok(Err(s.words));
        }
    }
    Ok(Ok(s))
}

impl Check for Interstream {
    fn id(&self) -> &'static str {
        "interstream"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        for (k, v) in [
            ("streams", self.streams),
            ("depth", self.depth),
            ("tiles", self.tiles),
            ("base", self.base),
        ] {
            if let Some(v) = v {
                m.insert(k.into(), v.into());
            }
        }
        m
    }

    fn words_needed(&self) -> u64 {
        self.streams.unwrap_or(4096) * self.depth.unwrap_or(16) * self.tiles.unwrap_or(1)
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let grid = match self.grid(input.spec) {
            Ok(g) => g,
            Err(reason) => return Ok(Outcome::skipped(reason)),
        };
        // A built-in: its per-pixel family, stream k seeded with base + k.
        let mut own: Option<Box<dyn Generator>> = None;
        let mut layout = match input.spec {
            GeneratorSpec::Family { .. } => format!(
                "{} streams × {} rows, {} component(s) each, {} tile(s) of the family",
                grid.streams, grid.rows, grid.interleave, grid.tiles
            ),
            GeneratorSpec::Hash { .. } => format!(
                "scanlines of {} pixels × {} rows × {} outputs, {} frame(s)",
                grid.streams, grid.rows, grid.interleave, grid.tiles
            ),
            _ => format!(
                "rows of {} consecutive words, {} rows",
                grid.streams,
                grid.rows * grid.tiles
            ),
        };
        if let Some(b) = input.spec.built_in() {
            let base = self.base.unwrap_or(1);
            let family = Family::new(
                b.clone(),
                Seeding::Seq { base: Some(base) },
                grid.streams,
                grid.rows,
                Order::Across,
                "interstream",
            )?;
            layout = format!(
                "{} streams seeded {base} + k, their first {} outputs read across, {} tile(s)",
                grid.streams, grid.rows, grid.tiles
            );
            own = Some(Box::new(family.build(Seed::Exact(base))?));
        }
        let g: &mut dyn Generator = match own.as_mut() {
            Some(g) => g.as_mut(),
            None => input.generator,
        };
        let s = match sums(g, grid)? {
            Ok(s) => s,
            Err(had) => {
                return Ok(Outcome::not_run(
                    format!("needed {} words, the stream had {had}", grid.words()),
                    had,
                ));
            }
        };
        let df = s.rows as f64;
        let root = ((grid.streams - 1) as f64).sqrt();
        let first = s.first_row.iter().sum::<f64>() / s.first_row.len().max(1) as f64 / root;
        let mut o = Outcome::new(Verdict::Info)
            .figure("layout", layout)
            .figure("rows", s.rows)
            .figure("rho_first_row", first)
            .figure("rho_mean", s.sum_z / df / root)
            .figure("max_abs_z", s.max_abs_z);
        o.statistic = Some(Statistic {
            name: "X = sum of z^2".into(),
            value: s.x,
        });
        o = o.with_p(chi2::pvalue(df, s.x)?, &input.bands);
        o.samples = s.words;
        Ok(o)
    }
}
