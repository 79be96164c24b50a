//! The exact spectral test of a linear congruential generator.
//!
//! # What it measures
//! The overlapping t-tuples (x_n, …, x_{n+t−1})/m of an LCG x_{n+1} = a·x_n + c (mod m) lie
//! on a shifted copy of the lattice L_t = {X ∈ Z^t : X_i ≡ a^(i−1) X_1 (mod m)}/m (the
//! increment c only shifts it). Its dual, scaled by m, is
//!
//! L*_t = {h ∈ Z^t : h_1 + a·h_2 + … + a^(t−1)·h_t ≡ 0 (mod m)},
//!
//! a lattice of determinant m. Every h ∈ L*_t slices the points into parallel hyperplanes
//! h·u ∈ const + Z that are 1/|h| apart; the shortest nonzero h, of length ν_t, gives the
//! widest gaps. Knuth (TAOCP vol. 2, 3rd ed., §3.3.4) calls finding ν_t *the spectral test*.
//!
//! # Method
//! For t = 2, 3, …, T (the basis of L*_{t+1} is the reduced basis of L*_t padded with a zero
//! plus (0, …, 0, −a, 1)):
//! 1. **LLL reduction in floating point** (Schnorr–Euchner style, δ = 0.99, η = 0.51): the
//!    basis is kept in exact integers (`i128`, checked), every inner product is computed
//!    exactly and only then rounded to `f64`, and a row is recomputed from exact inner products
//!    after every size reduction until its coefficients are ≤ η. Rounding can only make the
//!    basis less reduced, never wrong: every step is an integer unimodular transformation.
//! 2. **Exact verification**: every basis vector satisfies the congruence (checked in `u128`
//!    modular arithmetic), and the exact Gram determinant equals m² (fraction-free Bareiss
//!    elimination of the exact Gram matrix), so the vectors generate exactly L*_t.
//! 3. **Exhaustive Fincke–Pohst enumeration with Schnorr–Euchner zig-zag order, in exact
//!    integers**: with d_k the Gram determinant of b_1..b_k and
//!    G_k(i, j) = d_{k−1}·⟨π_k b_i, π_k b_j⟩ (π_k the projection orthogonal to b_1..b_{k−1}),
//!    both integers produced by the same Bareiss elimination, a coefficient x_k is admissible
//!    given x_{k+1..t} iff the exact integer quadratic A x² + 2B x + C ≤ R²·d_{k−1}. Floating
//!    point only picks the starting point (the integer nearest the centre −B/A, whose error is
//!    below 2^-10, or an exact division when |B/A| ≥ 2^40); the walk outwards from it stops at
//!    the first inadmissible value on each side, which is exact because the quadratic is
//!    convex and both walks start on the correct side of its minimum. At the leaves the
//!    quadratic *is* |h|² (d_0 = 1), so ν_t² comes out as an exact integer. Ties are broken
//!    canonically (sign with the first nonzero entry positive, then lexicographically least).
//!
//! # Why nothing overflows (and what happens if it would)
//! Basis entries start at |·| ≤ m ≤ 2^64 and size reduction keeps them near the basis norms,
//! so they stay far below 2^127; all basis arithmetic is nevertheless checked `i128`.
//! Products of entries (up to 2^128 and more) and everything in steps 2–3 use a 512-bit
//! checked integer. For a basis reduced with δ = 0.99, η = 0.51 the squared Gram–Schmidt
//! norms fall by at most a factor 1/(δ − η²) < 1.37 per step, |b_1*|² ≥ 1 (an integer
//! vector) and d_t = m², so d_k = d_t / Π_{j>k} |b_j*|² ≤ m²·1.37^(t(t−1)/2) ≤ 2^158 for
//! t ≤ 12 (≤ 2^253 for t ≤ 24); entries G_k(i, j) ≤ d_{k−1}·|b_i|·|b_j| and the Bareiss
//! products d_k·G_k(i, j) stay below 2^400 for t ≤ 12. Since the reduction is floating
//! point, that argument is not taken on trust: every operation is checked, and a value that
//! would not fit becomes an [`Error`], never a wrapped number (none occurred in any test,
//! t ≤ 24). The answer itself is small: ν_t² ≤ γ_t·m^(2/t) ≤ (4/3)·2^64 < 2^65.
//!
//! # Accuracy and speed
//! ν_t² and the shortest vector are exact; the hyperplane count is exact for
//! m ≤ [`EXACT_PLANES_MAX_M`] and an upper bound above (see [`hyperplane_count`]). The derived figures of merit
//! are `f64` (relative error ~1e-15, computed through logarithms so that ν^t cannot
//! overflow). Measured (`cargo bench --bench spectral`, release, one core of the build
//! machine): T = 8 for m = 2^64 (a = 6364136223846793005) 0.26 ms and for m = 2^64 − 59
//! 0.29 ms; T = 12 for MINSTD (m = 2^31 − 1) 0.64 ms; T = 12 for m = 2^64 1.1 ms; T = 24
//! for m = 2^64 27 ms. The exact enumeration costs about as much again as the reduction.
//!
//! # References
//! - D. E. Knuth, *The Art of Computer Programming*, vol. 2, 3rd ed. (1997), §3.3.4: ν_t,
//!   μ_t, Table 1 (the MINSTD row used in the tests), RANDU's planes and the thresholds.
//! - G. Marsaglia, "Random numbers fall mainly in the planes", PNAS 61 (1968) 25–28: at most
//!   (t!·m)^(1/t) hyperplanes are needed.
//! - J. H. Conway, N. J. A. Sloane, *Sphere Packings, Lattices and Groups*, 3rd ed. (1999),
//!   Table 1.2: the densest known lattice packings behind γ_t for t > 8; P. L'Ecuyer,
//!   "Tables of linear congruential generators of different sizes and good lattice
//!   structure", Math. Comp. 68 (1999) 249–260, normalises S_t the same way.
//! - A. K. Lenstra, H. W. Lenstra, L. Lovász (1982); C. P. Schnorr, M. Euchner (1994);
//!   U. Fincke, M. Pohst (1985): reduction and enumeration.

// Index loops mirror the subscripts of the formulas (μ_kj, G_k(i, j)); iterators would hide them.
#![allow(clippy::needless_range_loop)]

mod wide;

use serde::Serialize;
use wide::Wide;

use crate::{Error, Result};

/// Default largest dimension T of [`spectral_test`] callers should use.
pub const DEFAULT_MAX_DIM: usize = 8;

/// Largest dimension supported (the table of normalising constants γ_t ends at 24).
pub const MAX_DIM: usize = 24;

/// Largest modulus supported, 2^64.
pub const MAX_MODULUS: u128 = 1 << 64;

/// Largest modulus for which [`SpectralDim::hyperplanes`] is counted over all m points
/// (cost m·t per dimension). Above it the count of planes meeting the cube is reported.
pub const EXACT_PLANES_MAX_M: u128 = 1 << 16;

/// Knuth's guidance for the figure of merit: μ_t ≥ 0.1 for 2 ≤ t ≤ 6 passes, μ_t ≥ 1 is
/// "exceptionally good" (TAOCP vol. 2, 3rd ed., §3.3.4, after Table 1).
pub const KNUTH_MU_PASS: f64 = 0.1;

/// The spectral test in one dimension t. Fields in alphabetical order: the order of the
/// `lattice` document, which has always listed them so.
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SpectralDim {
    /// Number of hyperplanes of the family h·u ∈ Z that carry the points of the lattice
    /// L_t ∩ [0, 1)^t (the t-tuples of the LCG with c = 0, over all seeds). Exact (counted
    /// over all m points) when `hyperplanes_exact`, i.e. m ≤ [`EXACT_PLANES_MAX_M`];
    /// otherwise the number of planes of the family that meet the cube
    /// ([`hyperplane_count`]), which covers every point and is an upper bound.
    pub hyperplanes: u128,
    /// Whether `hyperplanes` was counted point by point (m ≤ [`EXACT_PLANES_MAX_M`]).
    pub hyperplanes_exact: bool,
    /// Knuth's threshold ν_t ≥ 2^(30/t) for 2 ≤ t ≤ 6 ([`knuth_nu_ok`]); `None` outside.
    pub knuth_ok: Option<bool>,
    /// Marsaglia's upper bound (t!·m)^(1/t) on the number of hyperplanes needed.
    pub marsaglia_bound: f64,
    /// Knuth's figure of merit μ_t = π^(t/2)·ν_t^t / (Γ(t/2 + 1)·m).
    pub mu: f64,
    /// ν_t = √(ν_t²).
    pub nu: f64,
    /// ν_t², the exact squared length of the shortest nonzero vector of L*_t.
    pub nu2: u128,
    /// The normalised merit S_t = ν_t / (γ_t^(1/2)·m^(1/t)) ∈ (0, 1] (see [`hermite_gamma`]).
    pub s: f64,
    /// A shortest vector h (canonical: first nonzero entry positive; the lexicographically
    /// least among shortest vectors of equal length).
    pub shortest: Vec<i128>,
    /// 1/ν_t: the distance between adjacent hyperplanes h·u ∈ const + Z, in units of the
    /// unit cube.
    pub spacing: f64,
    /// The dimension t.
    pub t: usize,
}

/// The spectral test of an LCG for t = 2..=T. Fields in alphabetical order, as
/// [`SpectralDim`]'s.
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SpectralReport {
    /// The multiplier a.
    pub a: u128,
    /// One entry per dimension, t = 2, 3, …, T.
    pub dims: Vec<SpectralDim>,
    /// The modulus m.
    pub m: u128,
    /// M_T = min over t of S_t.
    pub min_s: f64,
    /// The multiplier of the strided sequence, a^L mod m, whose lattice is tested.
    pub multiplier: u128,
    /// The stride L: the tuples are of every L-th output.
    pub stride: u64,
}

/// Runs the exact spectral test of the LCG with modulus `m` and multiplier `a` (the increment
/// does not change the lattice) on the tuples of every `stride`-th output, for t = 2..=`max_t`.
///
/// Errors: m = 0 or m > 2^64, a ≥ m, stride 0, max_t < 2 or max_t > [`MAX_DIM`]. Degenerate
/// multipliers (a = 0, a = 1, a^L ≡ 0) are valid and give tiny ν_t.
///
/// ```
/// use rngharness::theory::spectral::spectral_test;
/// // RANDU: all triples lie on 15 planes, normal ±(9, −6, 1).
/// let r = spectral_test(1 << 31, 65539, 1, 3).unwrap();
/// assert_eq!(r.dims[1].nu2, 118);
/// assert_eq!(r.dims[1].shortest, vec![9, -6, 1]);
/// assert_eq!(r.dims[1].hyperplanes, 15);
/// ```
pub fn spectral_test(m: u128, a: u128, stride: u64, max_t: usize) -> Result<SpectralReport> {
    if !(2..=MAX_DIM).contains(&max_t) {
        return Err(Error::invalid(
            "spectral: max_t",
            format!("the largest dimension must be in 2..={MAX_DIM}, got {max_t}"),
        ));
    }
    let multiplier = stride_multiplier(m, a, stride)?;
    let vectors = shortest_dual_vectors(m, multiplier, max_t)?;
    let dims: Vec<SpectralDim> = vectors
        .into_iter()
        .enumerate()
        .map(|(i, (nu2, shortest))| dim_figures(i + 2, m, multiplier, nu2, shortest))
        .collect();
    let min_s = dims.iter().map(|d| d.s).fold(f64::INFINITY, f64::min);
    Ok(SpectralReport {
        m,
        a,
        stride,
        multiplier,
        dims,
        min_s,
    })
}

/// a^L mod m, the multiplier of the sequence of every L-th output, after checking the
/// parameters (m in 1..=2^64, a < m, L ≥ 1).
pub fn stride_multiplier(m: u128, a: u128, stride: u64) -> Result<u128> {
    check_modulus(m, a)?;
    if stride == 0 {
        return Err(Error::invalid(
            "spectral: stride",
            "must be at least 1 (1 = consecutive outputs), got 0",
        ));
    }
    Ok(pow_mod(a, stride as u128, m))
}

/// For t = 2..=`max_t`: ν_t² and a canonical shortest vector of the dual lattice L*_t of the
/// multiplier `a` modulo `m` (the exact core of [`spectral_test`], without the derived
/// figures). Same errors as [`spectral_test`] except the stride.
pub fn shortest_dual_vectors(m: u128, a: u128, max_t: usize) -> Result<Vec<(u128, Vec<i128>)>> {
    check_modulus(m, a)?;
    if !(2..=MAX_DIM).contains(&max_t) {
        return Err(Error::invalid(
            "spectral: max_t",
            format!("the largest dimension must be in 2..={MAX_DIM}, got {max_t}"),
        ));
    }
    let mut out = Vec::with_capacity(max_t - 1);
    let mut basis: Vec<Vec<i128>> = Vec::new();
    for t in 2..=max_t {
        extend_basis(&mut basis, m, a, t);
        lll(&mut basis, if t == 2 { 1 } else { t - 1 })?;
        let gs = ExactGs::new(&basis, m, a)?;
        out.push(shortest_vector(&basis, &gs)?);
    }
    Ok(out)
}

/// An LLL-reduced basis (rows) of the dual lattice L*_t of `a` modulo `m`, verified exactly
/// to generate L*_t. Useful to draw several families of hyperplanes.
pub fn reduced_dual_basis(m: u128, a: u128, t: usize) -> Result<Vec<Vec<i128>>> {
    check_modulus(m, a)?;
    if !(2..=MAX_DIM).contains(&t) {
        return Err(Error::invalid(
            "spectral: t",
            format!("the dimension must be in 2..={MAX_DIM}, got {t}"),
        ));
    }
    let mut basis = Vec::new();
    for d in 2..=t {
        extend_basis(&mut basis, m, a, d);
        lll(&mut basis, if d == 2 { 1 } else { d - 1 })?;
    }
    ExactGs::new(&basis, m, a)?;
    Ok(basis)
}

/// Hermite's constant γ_t as used to normalise S_t, for 1 ≤ t ≤ 24 (`None` outside).
///
/// γ_t^t = 4^t·δ_t², with δ_t the center density of the densest *known* lattice packing
/// (Conway & Sloane, SPLAG, 3rd ed., Table 1.2). For t ≤ 8 and t = 24 this is Hermite's
/// constant itself (proved optimal): γ_2² = 4/3, γ_3³ = 2, γ_4⁴ = 4, γ_5⁵ = 8,
/// γ_6⁶ = 64/3, γ_7⁷ = γ_8⁸/4 = 64, γ_24 = 4. For 9 ≤ t ≤ 23 it is the value of the best
/// known lattice (Λ9: γ_9⁹ = 512; Λ10: 4096/3; K11: 4^11/972; K12: 4^12/729; …), the
/// normalisation of L'Ecuyer (1999) and of LatticeTester's "best lattice" normaliser; the
/// true constant could be larger, so S_t > 1 would mean a lattice denser than any known.
pub fn hermite_gamma(t: usize) -> Option<f64> {
    // 1/δ_t² for t = 1..=24 (Conway & Sloane Table 1.2: Z, A2, A3, D4, D5, E6, E7, E8, Λ9,
    // Λ10, K11, K12, K13, Λ14, Λ15, Λ16, Λ17, Λ18, Λ19, Λ20, Λ21, Λ22, Λ23, Λ24).
    const INV_DELTA2: [f64; 24] = [
        4.0, 12.0, 32.0, 64.0, 128.0, 192.0, 256.0, 256.0, 512.0, 768.0, 972.0, 729.0, 972.0,
        768.0, 512.0, 256.0, 256.0, 192.0, 128.0, 64.0, 32.0, 12.0, 4.0, 1.0,
    ];
    if !(1..=24).contains(&t) {
        return None;
    }
    Some(4.0 * (1.0 / INV_DELTA2[t - 1]).powf(1.0 / t as f64))
}

/// Knuth's classic acceptance threshold ν_t ≥ 2^(30/t), for 2 ≤ t ≤ 6 (`None` outside):
/// TAOCP vol. 2, 3rd ed., §3.3.4. Compared exactly as ν_t² ≥ 2^(60/t) (60/t is an integer
/// for t = 2..6: 2^30, 2^20, 2^15, 2^12, 2^10).
pub fn knuth_nu_ok(t: usize, nu2: u128) -> Option<bool> {
    if (2..=6).contains(&t) {
        Some(nu2 >= 1u128 << (60 / t))
    } else {
        None
    }
}

/// Marsaglia's bound (t!·m)^(1/t) on the number of parallel hyperplanes that cover the
/// points (Marsaglia 1968), computed through logarithms.
pub fn marsaglia_bound(t: usize, m: u128) -> f64 {
    let ln_fact: f64 = (2..=t).map(|k| (k as f64).ln()).sum();
    ((ln_fact + (m as f64).ln()) / t as f64).exp()
}

/// Knuth's figure of merit μ_t = π^(t/2)·ν_t^t / (Γ(t/2 + 1)·m) (TAOCP vol. 2, §3.3.4):
/// the volume of the t-ball of radius ν_t over m. Computed through logarithms.
pub fn knuth_mu(t: usize, nu2: u128, m: u128) -> f64 {
    let tf = t as f64;
    let ln_nu = 0.5 * (nu2 as f64).ln();
    (0.5 * tf * std::f64::consts::PI.ln() + tf * ln_nu - ln_gamma_half_int(t + 2) - (m as f64).ln())
        .exp()
}

/// The number of hyperplanes h·u = j (j ∈ Z) that meet the half-open cube [0, 1)^t: the
/// integers in the image of the cube under u ↦ h·u, namely ‖h‖₁ − 1 when h has entries of
/// both signs and ‖h‖₁ otherwise. For h ∈ L*_t these planes carry every point of the lattice
/// L_t ∩ [0, 1)^t (the tuples of the LCG with c = 0 over all seeds), so this is an upper
/// bound on the number of planes occupied; an increment c ≠ 0 shifts the family by a
/// constant and can change the count by one.
///
/// Measured against a count over all points for every (a, m) with m < 1200: equal for all
/// t = 2 and t = 3; 57 of 719 399 generators differ at t = 4, 56 and 359 of 79 799 (m < 400)
/// at t = 5 and 6, always where m is small and a corner slice of the cube holds no point (e.g.
/// m = 41, a = 10, t = 5: h = (1, 1, 1, 1, 1), 5 planes meet the cube, 3 carry points).
/// The corner slices shrink like 1/(t−1)!, so at high t even a large m can leave the two
/// outermost planes empty.
pub fn hyperplane_count(h: &[i128]) -> u128 {
    let pos: u128 = h.iter().filter(|&&v| v > 0).map(|&v| v as u128).sum();
    let neg: u128 = h
        .iter()
        .filter(|&&v| v < 0)
        .map(|&v| v.unsigned_abs())
        .sum();
    if pos > 0 && neg > 0 {
        pos + neg - 1
    } else {
        pos + neg
    }
}

/// Planes h·X/m = j occupied by the m points X = (x, a x, a² x, …) mod m, x ∈ 0..m.
/// Only for m ≤ [`EXACT_PLANES_MAX_M`].
fn occupied_planes(m: u128, a: u128, h: &[i128]) -> u128 {
    let neg: i128 = h.iter().filter(|&&v| v < 0).sum();
    let pos: i128 = h.iter().filter(|&&v| v > 0).sum();
    let mut seen = vec![false; (pos - neg + 1) as usize];
    let mut count = 0u128;
    // u64/i64 arithmetic: x, a < m ≤ 2^16, |h_i| ≤ 2^17, t ≤ 24, so |v| < 2^38.
    let (m64, a64) = (m as u64, a as u64);
    let h64: Vec<i64> = h.iter().map(|&v| v as i64).collect();
    for x in 0..m64 {
        let mut xi = x;
        let mut v: i64 = 0;
        for &hi in &h64 {
            v += hi * xi as i64;
            xi = xi * a64 % m64;
        }
        let j = v.div_euclid(m64 as i64) as i128;
        let slot = &mut seen[(j - neg) as usize];
        if !*slot {
            *slot = true;
            count += 1;
        }
    }
    count
}

fn dim_figures(t: usize, m: u128, a: u128, nu2: u128, shortest: Vec<i128>) -> SpectralDim {
    let nu = (nu2 as f64).sqrt();
    let gamma = hermite_gamma(t).expect("t ≤ MAX_DIM = 24");
    let tf = t as f64;
    let s = (nu.ln() - 0.5 * gamma.ln() - (m as f64).ln() / tf).exp();
    SpectralDim {
        t,
        nu2,
        nu,
        spacing: 1.0 / nu,
        hyperplanes: if m <= EXACT_PLANES_MAX_M {
            occupied_planes(m, a, &shortest)
        } else {
            hyperplane_count(&shortest)
        },
        hyperplanes_exact: m <= EXACT_PLANES_MAX_M,
        mu: knuth_mu(t, nu2, m),
        s,
        marsaglia_bound: marsaglia_bound(t, m),
        knuth_ok: knuth_nu_ok(t, nu2),
        shortest,
    }
}

/// ln Γ(n/2) for an integer n ≥ 1, exactly as a product of (half-)integers.
fn ln_gamma_half_int(n: usize) -> f64 {
    // Γ(1) = 1, Γ(1/2) = √π, Γ(x + 1) = x Γ(x).
    let mut x = if n.is_multiple_of(2) { 1.0 } else { 0.5 };
    let mut acc = if n.is_multiple_of(2) {
        0.0
    } else {
        0.5 * std::f64::consts::PI.ln()
    };
    while x < n as f64 / 2.0 {
        acc += x.ln();
        x += 1.0;
    }
    acc
}

fn check_modulus(m: u128, a: u128) -> Result<()> {
    if m == 0 || m > MAX_MODULUS {
        return Err(Error::invalid(
            "spectral: m",
            format!("the modulus must be in 1..=2^64, got {m}"),
        ));
    }
    if a >= m {
        return Err(Error::invalid(
            "spectral: a",
            format!("the multiplier must be below the modulus {m}, got {a}"),
        ));
    }
    Ok(())
}

/// x·y mod m for x, y < m ≤ 2^64 (the product is below 2^128).
fn mul_mod(x: u128, y: u128, m: u128) -> u128 {
    (x * y) % m
}

fn pow_mod(mut b: u128, mut e: u128, m: u128) -> u128 {
    let mut r = 1 % m;
    b %= m;
    while e > 0 {
        if e & 1 == 1 {
            r = mul_mod(r, b, m);
        }
        b = mul_mod(b, b, m);
        e >>= 1;
    }
    r
}

/// −a mod m as the representative of least absolute value (|v| ≤ m/2 ≤ 2^63).
fn centered_neg(a: u128, m: u128) -> i128 {
    let v = (m - a % m) % m; // in 0..m
    if v > m / 2 {
        -((m - v) as i128)
    } else {
        v as i128
    }
}

/// Grows a basis of L*_{t−1} (empty for t = 2) into one of L*_t: pad with a zero and append
/// (0, …, 0, −a, 1). For t = 2 the basis is (−a, 1), (m, 0). Both vectors satisfy the
/// congruence, and any h ∈ L*_t minus h_t·(0, …, −a, 1) has last entry 0 and lies in
/// L*_{t−1} × {0}, so these generate L*_t.
fn extend_basis(basis: &mut Vec<Vec<i128>>, m: u128, a: u128, t: usize) {
    let v = centered_neg(a, m);
    if t == 2 {
        basis.clear();
        basis.push(vec![v, 1]);
        basis.push(vec![m as i128, 0]);
        return;
    }
    for b in basis.iter_mut() {
        b.push(0);
    }
    let mut w = vec![0i128; t];
    w[t - 2] = v;
    w[t - 1] = 1;
    basis.push(w);
}

fn overflow(what: &str) -> Error {
    Error::Other(format!(
        "spectral test: an intermediate value in {what} exceeds its exact integer range; \
         this should not happen for m ≤ 2^64 and t ≤ 24, please report the parameters"
    ))
}

/// ⟨u, v⟩ exactly.
fn dot_wide(u: &[i128], v: &[i128]) -> Result<Wide> {
    let mut fast: Option<i128> = Some(0);
    for (&x, &y) in u.iter().zip(v) {
        fast = fast.and_then(|s| x.checked_mul(y).and_then(|p| s.checked_add(p)));
        if fast.is_none() {
            break;
        }
    }
    if let Some(s) = fast {
        return Ok(Wide::from_i128(s));
    }
    let mut s = Wide::ZERO;
    for (&x, &y) in u.iter().zip(v) {
        s = s
            .add(
                Wide::from_i128(x)
                    .mul(Wide::from_i128(y))
                    .ok_or_else(|| overflow("an inner product"))?,
            )
            .ok_or_else(|| overflow("an inner product"))?;
    }
    Ok(s)
}

/// ⟨u, v⟩ computed exactly, then rounded to the nearest double (relative error ≤ 2^-52).
fn dot_f64(u: &[i128], v: &[i128]) -> Result<f64> {
    Ok(dot_wide(u, v)?.to_f64())
}

const LLL_DELTA: f64 = 0.99;
const LLL_ETA: f64 = 0.51;
/// Size-reduction rounds of one row before giving up on further reduction (the basis stays
/// valid; only its quality would suffer). Each round shrinks the row by the ~40 bits that an
/// f64 coefficient resolves, so 64-bit entries need at most a few.
const LLL_MAX_ROUNDS: usize = 64;

/// Floating-point LLL on an exact integer basis (rows), starting at row `start` (rows before
/// it are assumed reduced already). See the module documentation.
fn lll(b: &mut [Vec<i128>], start: usize) -> Result<()> {
    let n = b.len();
    let mut mu = vec![vec![0.0f64; n]; n];
    let mut r = vec![vec![0.0f64; n]; n];
    let mut bb = vec![0.0f64; n];

    let compute_row = |b: &[Vec<i128>],
                       mu: &mut Vec<Vec<f64>>,
                       r: &mut Vec<Vec<f64>>,
                       bb: &mut Vec<f64>,
                       k: usize|
     -> Result<()> {
        for j in 0..k {
            let mut s = dot_f64(&b[k], &b[j])?;
            for i in 0..j {
                s -= mu[j][i] * r[k][i];
            }
            r[k][j] = s;
            mu[k][j] = s / bb[j];
        }
        let mut s = dot_f64(&b[k], &b[k])?;
        for j in 0..k {
            s -= mu[k][j] * r[k][j];
        }
        bb[k] = s;
        Ok(())
    };

    for k in 0..start.min(n) {
        compute_row(b, &mut mu, &mut r, &mut bb, k)?;
    }
    let mut k = start.max(1);
    // A generous cap on swaps: exact LLL needs O(t² log m) of them.
    let mut budget = 10_000 * n * n;
    while k < n {
        budget = budget.saturating_sub(1);
        if budget == 0 {
            break;
        }
        for _ in 0..LLL_MAX_ROUNDS {
            compute_row(b, &mut mu, &mut r, &mut bb, k)?;
            if (0..k).all(|j| mu[k][j].abs() <= LLL_ETA) {
                break;
            }
            for j in (0..k).rev() {
                let q = mu[k][j].round();
                if q == 0.0 {
                    continue;
                }
                if !q.is_finite() || q.abs() > 2f64.powi(100) {
                    return Err(overflow("lattice reduction"));
                }
                let qi = q as i128;
                let (head, tail) = b.split_at_mut(k);
                for (x, &y) in tail[0].iter_mut().zip(&head[j]) {
                    *x = qi
                        .checked_mul(y)
                        .and_then(|p| x.checked_sub(p))
                        .ok_or_else(|| overflow("lattice reduction"))?;
                }
                for i in 0..j {
                    mu[k][i] -= q * mu[j][i];
                }
                mu[k][j] -= q;
            }
        }
        let m1 = mu[k][k - 1];
        if bb[k] < (LLL_DELTA - m1 * m1) * bb[k - 1] {
            b.swap(k, k - 1);
            if k == 1 {
                compute_row(b, &mut mu, &mut r, &mut bb, 0)?;
            } else {
                k -= 1;
            }
        } else {
            k += 1;
        }
    }
    Ok(())
}

/// Exact Gram–Schmidt data: d[k] = det Gram(b_0..b_{k−1}) (d[0] = 1) and
/// g[k][i][j] = d[k]·⟨π_k b_i, π_k b_j⟩ for i, j ≥ k, by fraction-free (Bareiss) elimination
/// of the exact Gram matrix: g[k+1][i][j] = (g[k][k][k]·g[k][i][j] − g[k][i][k]·g[k][j][k])
/// / d[k], an exact division (Sylvester's identity; a remainder is reported as an error).
struct ExactGs {
    d: Vec<Wide>,
    g: Vec<Vec<Vec<Wide>>>,
}

impl ExactGs {
    /// Computes the data and verifies that `b` is a basis of L*_t for (m, a).
    fn new(b: &[Vec<i128>], m: u128, a: u128) -> Result<ExactGs> {
        let n = b.len();
        // Membership: h_1 + a h_2 + … ≡ 0 (mod m).
        for h in b {
            let mut s = 0u128;
            let mut p = 1 % m;
            for &x in h {
                let xr = x.rem_euclid(m as i128) as u128;
                s = (s + mul_mod(xr, p, m)) % m;
                p = mul_mod(p, a % m, m);
            }
            if s != 0 {
                return Err(Error::Other(
                    "spectral test: a reduced basis vector left the dual lattice (internal error)"
                        .into(),
                ));
            }
        }
        let mut g0 = vec![vec![Wide::ZERO; n]; n];
        for i in 0..n {
            for j in i..n {
                let v = dot_wide(&b[i], &b[j])?;
                g0[i][j] = v;
                g0[j][i] = v;
            }
        }
        let mut d = vec![Wide::from_i128(1)];
        let mut g = vec![g0];
        for k in 0..n {
            let dk1 = g[k][k][k];
            if dk1.is_zero() || dk1.is_negative() {
                return Err(Error::Other(
                    "spectral test: the reduced basis is not independent (internal error)".into(),
                ));
            }
            d.push(dk1);
            if k + 1 == n {
                break;
            }
            let mut next = vec![vec![Wide::ZERO; n]; n];
            for i in k + 1..n {
                for j in i..n {
                    let num = dk1
                        .mul(g[k][i][j])
                        .and_then(|x| x.sub(g[k][i][k].mul(g[k][j][k])?))
                        .ok_or_else(|| overflow("Gram–Schmidt"))?;
                    let v = num
                        .div_exact(d[k])
                        .ok_or_else(|| overflow("Gram–Schmidt"))?;
                    next[i][j] = v;
                    next[j][i] = v;
                }
            }
            g.push(next);
        }
        let m2 = Wide::from_u128(m)
            .mul(Wide::from_u128(m))
            .ok_or_else(|| overflow("the determinant"))?;
        if d[n] != m2 {
            return Err(Error::Other(
                "spectral test: the reduced basis does not generate the dual lattice \
                 (determinant ≠ m; internal error)"
                    .into(),
            ));
        }
        Ok(ExactGs { d, g })
    }
}

/// State of the exact enumeration.
struct Enum<'a> {
    b: &'a [Vec<i128>],
    gs: &'a ExactGs,
    n: usize,
    /// Current bound R² (the squared length of the best vector so far).
    r2: Wide,
    /// thresholds[k] = R²·d[k].
    thresholds: Vec<Wide>,
    best: Vec<i128>,
    x: Vec<i64>,
}

/// Canonical sign: the first nonzero entry positive.
fn normalise(h: &mut [i128]) {
    if h.iter().find(|&&v| v != 0).is_some_and(|&v| v < 0) {
        for v in h.iter_mut() {
            *v = -*v;
        }
    }
}

impl Enum<'_> {
    fn set_bound(&mut self, r2: Wide) -> Result<()> {
        self.r2 = r2;
        for k in 0..self.n {
            self.thresholds[k] = r2
                .mul(self.gs.d[k])
                .ok_or_else(|| overflow("the enumeration bound"))?;
        }
        Ok(())
    }

    fn vector(&self) -> Result<Vec<i128>> {
        let mut h = vec![0i128; self.n];
        for (i, &xi) in self.x.iter().enumerate() {
            if xi == 0 {
                continue;
            }
            for (hv, &bv) in h.iter_mut().zip(&self.b[i]) {
                *hv = (xi as i128)
                    .checked_mul(bv)
                    .and_then(|p| hv.checked_add(p))
                    .ok_or_else(|| overflow("a lattice vector"))?;
            }
        }
        normalise(&mut h);
        Ok(h)
    }

    /// Leaf with |h|² = f ≤ R²: keep it if shorter, or as long and canonically smaller.
    fn leaf(&mut self, f: Wide) -> Result<()> {
        if f > self.r2 {
            return Ok(());
        }
        let h = self.vector()?;
        if f < self.r2 {
            self.best = h;
            self.set_bound(f)?;
        } else if h < self.best {
            self.best = h;
        }
        Ok(())
    }

    /// Enumerates x_k given x_{k+1..n}.
    fn level(&mut self, k: usize) -> Result<()> {
        let n = self.n;
        let g = &self.gs.g[k];
        // y_i = Σ_{j>k} g[k][i][j] x_j for i ≥ k; B = y_k; C = Σ_{i>k} x_i y_i.
        let mut c = Wide::ZERO;
        let mut bcoef = Wide::ZERO;
        let ovf = || overflow("the enumeration");
        let above_zero = self.x[k + 1..].iter().all(|&v| v == 0);
        if !above_zero {
            for i in k..n {
                if i > k && self.x[i] == 0 {
                    continue;
                }
                let mut y = Wide::ZERO;
                for j in k + 1..n {
                    if self.x[j] != 0 {
                        y = y
                            .add(g[i][j].mul_i64(self.x[j]).ok_or_else(ovf)?)
                            .ok_or_else(ovf)?;
                    }
                }
                if i == k {
                    bcoef = y;
                } else {
                    c = c
                        .add(y.mul_i64(self.x[i]).ok_or_else(ovf)?)
                        .ok_or_else(ovf)?;
                }
            }
        }
        let acoef = self.gs.d[k + 1];
        let b2 = bcoef.double().ok_or_else(ovf)?;
        let f = |x: i64| -> Option<Wide> {
            let xx = Wide::from_i128(x as i128 * x as i128);
            acoef.mul(xx)?.add(b2.mul_i64(x)?)?.add(c)
        };
        // Start: the integer nearest the centre −B/A.
        let x0 = {
            let cf = -bcoef.to_f64() / acoef.to_f64();
            if cf.abs() < 2f64.powi(40) {
                cf.round() as i64
            } else {
                // round(−B/A) = ⌊(A − 2B) / (2A)⌋, exactly.
                let q = acoef
                    .sub(b2)
                    .and_then(|num| num.div_floor(acoef.double()?))
                    .ok_or_else(ovf)?;
                let q = q.to_i128().ok_or_else(ovf)?;
                i64::try_from(q).map_err(|_| ovf())?
            }
        };
        let x0 = if above_zero { 0 } else { x0 };
        // Zig-zag: x0, x0+1, x0−1, x0+2, … ; each side stops at its first inadmissible value
        // (x0 ± 1 lie on the respective sides of the true centre, see the module docs).
        let mut right = Some(x0.checked_add(1).ok_or_else(ovf)?);
        let mut left = if above_zero {
            None
        } else {
            Some(x0.checked_sub(1).ok_or_else(ovf)?)
        };
        let mut next = Some(x0);
        let mut take_right = true;
        loop {
            let cand = match next.take() {
                Some(v) => Some((v, 0)),
                None => {
                    let pick_right = match (right, left) {
                        (None, None) => break,
                        (Some(_), None) => true,
                        (None, Some(_)) => false,
                        (Some(_), Some(_)) => take_right,
                    };
                    take_right = !pick_right;
                    if pick_right {
                        right.map(|v| (v, 1))
                    } else {
                        left.map(|v| (v, -1))
                    }
                }
            };
            let Some((xv, side)) = cand else { break };
            let fv = f(xv).ok_or_else(ovf)?;
            let admissible = fv <= self.thresholds[k];
            match side {
                1 => {
                    right = if admissible {
                        Some(xv.checked_add(1).ok_or_else(ovf)?)
                    } else {
                        None
                    }
                }
                -1 => {
                    left = if admissible {
                        Some(xv.checked_sub(1).ok_or_else(ovf)?)
                    } else {
                        None
                    }
                }
                _ => {}
            }
            if !admissible {
                continue;
            }
            self.x[k] = xv;
            if k == 0 {
                if !(above_zero && xv == 0) {
                    self.leaf(fv)?;
                }
            } else {
                self.level(k - 1)?;
            }
            self.x[k] = 0;
        }
        Ok(())
    }
}

/// ν_t² and a canonical shortest vector of the lattice with basis `b`, exactly.
fn shortest_vector(b: &[Vec<i128>], gs: &ExactGs) -> Result<(u128, Vec<i128>)> {
    let n = b.len();
    // Start from the shortest basis vector.
    let (i0, r2) = (0..n)
        .map(|i| (i, gs.g[0][i][i]))
        .min_by(|x, y| x.1.cmp(&y.1))
        .expect("n ≥ 2");
    let mut best = b[i0].clone();
    normalise(&mut best);
    let mut e = Enum {
        b,
        gs,
        n,
        r2,
        thresholds: vec![Wide::ZERO; n],
        best,
        x: vec![0; n],
    };
    e.set_bound(r2)?;
    e.level(n - 1)?;
    let nu2 =
        e.r2.to_u128()
            .ok_or_else(|| overflow("the shortest length"))?;
    Ok((nu2, e.best))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centered_negation_and_powers() {
        assert_eq!(centered_neg(3, 10), -3);
        assert_eq!(centered_neg(7, 10), 3);
        assert_eq!(centered_neg(0, 10), 0);
        assert_eq!(centered_neg(5, 10), 5);
        assert_eq!(pow_mod(16807, 0, 7), 1);
        assert_eq!(pow_mod(0, 0, 1), 0);
        // 3^4 = 81 ≡ 1 (mod 16).
        assert_eq!(pow_mod(3, 4, 16), 1);
        let m = 1u128 << 64;
        assert_eq!(
            pow_mod(6364136223846793005, 2, m),
            (6364136223846793005u128 * 6364136223846793005u128) % m
        );
    }

    #[test]
    fn gamma_half_integers() {
        // Γ(3/2) = √π/2, Γ(3) = 2, Γ(5/2) = 3√π/4.
        let sp = std::f64::consts::PI.sqrt();
        assert!((ln_gamma_half_int(3).exp() - sp / 2.0).abs() < 1e-15);
        assert!((ln_gamma_half_int(6).exp() - 2.0).abs() < 1e-15);
        assert!((ln_gamma_half_int(5).exp() - 0.75 * sp).abs() < 1e-15);
    }
}
