//! The one-word integer hashes renderers call: xxHash32's single-word path (Collet; the
//! form of Jarzynski and Olano's `xxhash32`), MurmurHash3's 32-bit finaliser `fmix32`
//! (Appleby), Thomas Wang's hash (as Bob Jenkins' integer-hash page gives it), Bob Jenkins'
//! one-at-a-time hash over the word's four little-endian bytes, and Inigo Quilez's integer
//! hashes I (`iqint1`, after Hugo Elias) and III (`iqint3`, two inputs). All modulo 2^32.

const PRIME32_2: u32 = 2_246_822_519;
const PRIME32_3: u32 = 3_266_489_917;
const PRIME32_4: u32 = 668_265_263;
const PRIME32_5: u32 = 374_761_393;

/// xxhash32 of one word (seed 0, the GPU form: the word added to PRIME32_5, one round, the
/// avalanche).
#[inline]
pub fn xxhash32(p: u32) -> u32 {
    let mut h = p.wrapping_add(PRIME32_5);
    h = PRIME32_4.wrapping_mul(h.rotate_left(17));
    h = PRIME32_2.wrapping_mul(h ^ (h >> 15));
    h = PRIME32_3.wrapping_mul(h ^ (h >> 13));
    h ^ (h >> 16)
}

/// MurmurHash3's finaliser: two xorshift-multiplies and a last xorshift.
#[inline]
pub fn fmix32(mut h: u32) -> u32 {
    h ^= h >> 16;
    h = h.wrapping_mul(0x85eb_ca6b);
    h ^= h >> 13;
    h = h.wrapping_mul(0xc2b2_ae35);
    h ^ (h >> 16)
}

/// Wang's hash.
#[inline]
pub fn wang(mut v: u32) -> u32 {
    v = (v ^ 61) ^ (v >> 16);
    v = v.wrapping_mul(9);
    v ^= v >> 4;
    v = v.wrapping_mul(0x27d4_eb2d);
    v ^ (v >> 15)
}

/// Jenkins' one-at-a-time hash of the word's bytes, least significant first.
#[inline]
pub fn one_at_a_time(v: u32) -> u32 {
    let mut h: u32 = 0;
    for b in v.to_le_bytes() {
        h = h.wrapping_add(b as u32);
        h = h.wrapping_add(h << 10);
        h ^= h >> 6;
    }
    h = h.wrapping_add(h << 3);
    h ^= h >> 11;
    h.wrapping_add(h << 15)
}

/// Quilez's integer hash I: n ← (n << 13) ^ n, then n·(n²·15731 + 789221) + 1376312589.
#[inline]
pub fn iqint1(n: u32) -> u32 {
    let n = (n << 13) ^ n;
    n.wrapping_mul(n.wrapping_mul(n).wrapping_mul(15_731).wrapping_add(789_221))
        .wrapping_add(1_376_312_589)
}

/// Quilez's integer hash III of two words.
#[inline]
pub fn iqint3(x: u32, y: u32) -> u32 {
    const K: u32 = 1_103_515_245;
    let qx = K.wrapping_mul((x >> 1) ^ y);
    let qy = K.wrapping_mul((y >> 1) ^ x);
    K.wrapping_mul(qx ^ (qy >> 3))
}
