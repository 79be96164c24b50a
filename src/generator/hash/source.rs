//! A hash evaluated as a renderer calls it, as a stream of words ([`HashGenerator`]): on a
//! counter k = s, s + 1, …, or over a raster (x fastest, then y, then the frame), every
//! output word of one evaluation in order before the next pixel's.
//!
//! The seed s is where the renderer's input starts: the counter's first value, or the
//! raster's first frame index (both modulo 2^32), so each check of a run reads its own
//! frames. A raster with `frames=F` holds exactly F frames and then repeats them from frame
//! s (a renderer that runs F frames draws no more than these numbers); without it the frame
//! index keeps counting.

use super::Hash;
use crate::generator::core::Generator;
use crate::generator::uniform::UniformMap;

/// The input layout of a hash source.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Inputs k = s, s + 1, … (modulo 2^32).
    Counter,
    /// Pixels (x, y) of a `width` × `height` raster, frame by frame.
    Raster {
        /// Pixels per row.
        width: u32,
        /// Rows.
        height: u32,
        /// Frames before the raster repeats, if bounded.
        frames: Option<u32>,
    },
}

impl Layout {
    /// The text after `@` in the spec (`counter`, `raster=1920x1080,frames=64`).
    pub fn canonical(&self) -> String {
        match *self {
            Layout::Counter => "counter".into(),
            Layout::Raster {
                width,
                height,
                frames,
            } => match frames {
                Some(f) => format!("raster={width}x{height},frames={f}"),
                None => format!("raster={width}x{height}"),
            },
        }
    }
}

/// A hash source.
#[derive(Debug, Clone)]
pub struct HashGenerator {
    hash: Hash,
    layout: Layout,
    start: u32,
    /// The next input's index (pixel or counter step) from the start.
    index: u64,
    out: [u32; 4],
    /// The next output word of `out` to emit (`outputs` when none is left).
    pos: usize,
    /// The next pixel (x, y, frame from the start), for a raster.
    pixel: [u32; 3],
    /// h(y + h(f)) of the current row, for a 1-word hash on a raster.
    row_offset: Option<u32>,
    name: String,
}

impl HashGenerator {
    /// `hash` on `layout`, starting at counter value or frame `start`.
    pub fn new(hash: Hash, layout: Layout, start: u32) -> Self {
        HashGenerator {
            hash,
            layout,
            start,
            index: 0,
            out: [0; 4],
            pos: hash.info().outputs as usize,
            pixel: [0; 3],
            row_offset: None,
            name: format!("hash:{}@{}", hash.name(), layout.canonical()),
        }
    }

    /// Evaluate the next input into `out`.
    #[inline]
    fn advance(&mut self) {
        let i = self.index;
        self.out = match self.layout {
            Layout::Counter => self.hash.at_counter(self.start.wrapping_add(i as u32)),
            Layout::Raster {
                width,
                height,
                frames,
            } => {
                // (x, y, frame) kept incrementally: no division per pixel.
                let [x, y, frame] = self.pixel;
                let f = self.start.wrapping_add(frame);
                let out = if self.hash.info().inputs == 1 {
                    // h(x + h(y + h(f))): the row's offset once per row.
                    if x == 0 || self.row_offset.is_none() {
                        self.row_offset = Some(self.hash.row_offset(y, f));
                    }
                    let off = self.row_offset.unwrap_or(0);
                    self.hash.eval([x.wrapping_add(off), 0, 0, 0])
                } else {
                    self.hash.at_pixel(x, y, f, height)
                };
                let mut next = [x + 1, y, frame];
                if next[0] == width {
                    next = [0, y + 1, frame];
                    if next[1] == height {
                        next = [0, 0, frame.wrapping_add(1)];
                        if frames == Some(next[2]) {
                            next[2] = 0;
                        }
                    }
                }
                self.pixel = next;
                out
            }
        };
        self.index += 1;
        self.pos = 0;
    }

    #[inline]
    fn step(&mut self) -> u64 {
        if self.pos == self.hash.info().outputs as usize {
            self.advance();
        }
        let w = self.out[self.pos];
        self.pos += 1;
        w as u64
    }
}

impl Generator for HashGenerator {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn bits(&self) -> u32 {
        self.hash.info().bits
    }
    fn range(&self) -> (u64, u64) {
        (0, (1u64 << self.bits()) - 1)
    }
    fn uniform_map(&self) -> UniformMap {
        UniformMap::TopBits { bits: self.bits() }
    }
    #[inline]
    fn next_word(&mut self) -> Option<u64> {
        Some(self.step())
    }
    fn fill_words(&mut self, out: &mut [u64]) -> usize {
        let outputs = self.hash.info().outputs as usize;
        let mut done = 0;
        // The rest of the last evaluation, then whole evaluations straight into `out`.
        while done < out.len() && self.pos < outputs {
            out[done] = self.step();
            done += 1;
        }
        let whole = (out.len() - done) / outputs;
        for chunk in out[done..done + whole * outputs].chunks_exact_mut(outputs) {
            self.advance();
            for (slot, &w) in chunk.iter_mut().zip(&self.out) {
                *slot = w as u64;
            }
        }
        self.pos = outputs;
        done += whole * outputs;
        while done < out.len() {
            out[done] = self.step();
            done += 1;
        }
        out.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_raster_walks_x_then_y_then_frames_and_repeats_after_its_frames() {
        let h = Hash::parse("pcg3d").unwrap();
        let layout = Layout::Raster {
            width: 3,
            height: 2,
            frames: Some(2),
        };
        let mut g = HashGenerator::new(h, layout, 7);
        let mut words = vec![0u64; 3 * 3 * 2 * 2 * 2];
        g.fill_words(&mut words);
        // Pixel (2, 1) of frame 8 is input 5 + 6: words 33..36.
        let want = h.at_pixel(2, 1, 8, 2);
        assert_eq!(
            &words[33..36],
            &want[..3].iter().map(|&w| w as u64).collect::<Vec<_>>()[..]
        );
        // Frame 9 does not exist: after two frames the raster starts again at frame 7.
        assert_eq!(words[..36], words[36..]);
        assert_eq!(g.name(), "hash:pcg3d@raster=3x2,frames=2");
    }

    #[test]
    fn a_counter_starts_at_the_seed() {
        let h = Hash::parse("pcg").unwrap();
        let mut g = HashGenerator::new(h, Layout::Counter, u32::MAX);
        assert_eq!(
            g.next_word(),
            Some(super::super::pcg::pcg_hash(u32::MAX) as u64)
        );
        assert_eq!(g.next_word(), Some(super::super::pcg::pcg_hash(0) as u64));
    }
}
