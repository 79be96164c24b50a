//! The PCG-derived hashes: O'Neill's 32-bit PCG permutation used as a hash (`pcg_hash`,
//! the RXS-M-XS output function applied to one LCG step of the input), and Jarzynski and
//! Olano's multi-dimensional pcg2d, pcg3d and pcg4d (JCGT 9(3), 2020, §4): one LCG step on
//! every component, a round of cross-component multiplies, a xorshift by 16, and the
//! multiplies again. All arithmetic is modulo 2^32, as on a GPU.

/// pcg_hash: state = v·747796405 + 2891336453, then the RXS-M-XS output permutation.
#[inline]
pub fn pcg_hash(v: u32) -> u32 {
    let state = v.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// The LCG step every pcgNd starts with (Numerical Recipes' constants).
#[inline]
fn lcg(v: u32) -> u32 {
    v.wrapping_mul(1_664_525).wrapping_add(1_013_904_223)
}

/// pcg2d: two inputs, two outputs.
#[inline]
pub fn pcg2d(x: u32, y: u32) -> [u32; 2] {
    let (mut x, mut y) = (lcg(x), lcg(y));
    x = x.wrapping_add(y.wrapping_mul(1_664_525));
    y = y.wrapping_add(x.wrapping_mul(1_664_525));
    x ^= x >> 16;
    y ^= y >> 16;
    x = x.wrapping_add(y.wrapping_mul(1_664_525));
    y = y.wrapping_add(x.wrapping_mul(1_664_525));
    x ^= x >> 16;
    y ^= y >> 16;
    [x, y]
}

/// pcg3d: three inputs, three outputs.
#[inline]
pub fn pcg3d(v: [u32; 3]) -> [u32; 3] {
    let [mut x, mut y, mut z] = v.map(lcg);
    let mix = |x: &mut u32, y: &mut u32, z: &mut u32| {
        *x = x.wrapping_add(y.wrapping_mul(*z));
        *y = y.wrapping_add(z.wrapping_mul(*x));
        *z = z.wrapping_add(x.wrapping_mul(*y));
    };
    mix(&mut x, &mut y, &mut z);
    x ^= x >> 16;
    y ^= y >> 16;
    z ^= z >> 16;
    mix(&mut x, &mut y, &mut z);
    [x, y, z]
}

/// pcg4d: four inputs, four outputs.
#[inline]
pub fn pcg4d(v: [u32; 4]) -> [u32; 4] {
    let mut v = v.map(lcg);
    let mix = |v: &mut [u32; 4]| {
        v[0] = v[0].wrapping_add(v[1].wrapping_mul(v[3]));
        v[1] = v[1].wrapping_add(v[2].wrapping_mul(v[0]));
        v[2] = v[2].wrapping_add(v[0].wrapping_mul(v[1]));
        v[3] = v[3].wrapping_add(v[1].wrapping_mul(v[2]));
    };
    mix(&mut v);
    for c in &mut v {
        *c ^= *c >> 16;
    }
    mix(&mut v);
    v
}
