//! The hashes that are known to be weak, kept as controls: the LCG used as a hash
//! (p·1664525 + 1013904223, nested on a raster as lcg(x + lcg(y + lcg(f)))), the Tiny
//! Encryption Algorithm cut to k rounds (Zafar, Olano & Curtis, HPG 2010; Jarzynski and
//! Olano's `teaK`, whose published code uses an all-zero key: strong at 16+ rounds, weak at 2),
//! and the float32 trig hash fract(sin(dot(p, (12.9898, 78.233))) · 43758.5453).

/// One LCG step as a hash.
#[inline]
pub fn lcg(p: u32) -> u32 {
    p.wrapping_mul(1_664_525).wrapping_add(1_013_904_223)
}

/// TEA's Feistel rounds on (v0, v1) with the all-zero key of Jarzynski and Olano's code.
#[inline]
pub fn tea(rounds: u32, v: [u32; 2]) -> [u32; 2] {
    let [mut x, mut y] = v;
    let mut s: u32 = 0;
    for _ in 0..rounds {
        s = s.wrapping_add(0x9e37_79b9);
        x = x.wrapping_add((y << 4) ^ y.wrapping_add(s) ^ (y >> 5));
        y = y.wrapping_add((x << 4) ^ x.wrapping_add(s) ^ (x >> 5));
    }
    [x, y]
}

/// Bits of the trig hash's word: its fraction is formed from a float32 near 4·10^4, whose
/// spacing is 2^−8, so at most 24 bits are kept and the low ones are mostly zero — which is
/// the defect, and what a renderer sees.
pub const TRIG_BITS: u32 = 24;

/// The trig hash of the point (x, y), in float32 as a shader evaluates it: the dot product
/// rounded to float32 at each step, sin correctly rounded to float32 (computed in f64 and
/// rounded once; a GPU's sin is less accurate, which only makes it worse), the product by
/// 43758.5453 in float32, the fraction x − ⌊x⌋ in float32. The word is ⌊fract · 2^24⌋.
#[inline]
pub fn trig(x: f32, y: f32) -> u32 {
    let d = x * 12.9898f32 + y * 78.233f32;
    let s = (d as f64).sin() as f32;
    let v = s * 43_758.547f32;
    let f = v - v.floor();
    ((f as f64) * (1u64 << TRIG_BITS) as f64) as u32 & ((1 << TRIG_BITS) - 1)
}
