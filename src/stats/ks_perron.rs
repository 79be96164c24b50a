//! Lower tail of the two-sided Kolmogorov–Smirnov distribution, P(D_n ≤ d), from the
//! leading eigenpairs of the Durbin matrix instead of its n-th power: O(m·K) work per call
//! (m = 2⌈n·d⌉ − 1, K ≈ 30) where [`crate::stats::ks::method::durbin_matrix`] needs
//! ~2m³·log₂n.
//!
//! # Method
//! With n·d = k − h (k integer, 0 < h ≤ 1) and m = 2k − 1, P(D_n ≤ d) = n!/n^n·(H^n)_{kk},
//! H the m×m lower-Hessenberg Durbin matrix in the Marsaglia–Tsang–Wang form (entries
//! 1/e!, the first column and last row reduced by h^e, the factors e^(−1) left out). H is
//! non-negative and irreducible (oscillatory: its eigenvalues are real, positive and
//! simple), so
//!
//! (H^n)_{kk} = Σ_j μ_j^n·c_j, c_j = r_{j,k}·l_{j,k}/(l_jᵀr_j),
//!
//! with right/left eigenvectors r_j, l_j. The ratios (μ_j/μ_1)^n are close to their
//! Brownian-bridge values exp(−(j² − 1)π²/(8x²)), x = √n·d (measured within a few per cent),
//! and the couplings to the centre are measured as c_j/c_1 ≈ +1 for odd j and ≈ −0.27/a²
//! (j = 2), −1.1/a² (j = 4) for even j, a = n·d (the chain is not symmetric, so the even
//! modes do touch the centre, weakly); modes are added until the first dropped one is
//! estimated below 1e-17 of the result (with the even couplings taken as 2/a²): one mode
//! up to x ≈ 0.31, two up to 0.50, three up to 0.69 … and all m modes when m is that small
//! (the sum is then complete). One mode alone would be within 1e-13 up to x ≈ 0.43 at
//! n = 10^5 (the second mode's term is ~1.5e-13 at x = 0.45). So
//!
//! ln P = n·ln(μ_1/e) + ln c_1 + ln(1 + Σ_{j≥2} (μ_j/μ_1)^n·c_j/c_1) − ln P(Poisson(n) = n).
//!
//! The error of n·ln(μ_1/e) is n times the relative error of μ_1, so μ_1 is needed to
//! ~1e-19 at n = 10^5: H is built in double-double (h = k − n·d exactly from the two-part
//! n·d), each eigenpair is found in double by two-sided Rayleigh-quotient iteration on the
//! band (adjacent-row pivoted LU of the upper-Hessenberg Hᵀ − σI, O(m·K)), started from
//! the continuum eigenfunction sin(jπ(i + 1)/(m + 1)) with the found modes deflated, and
//! checked to have j − 1 sign changes; then μ_1 = σ + lᵀ(H − σ)r/lᵀr with the residual
//! evaluated in double-double (error second order in the vector errors, ~1e-28), and r, l
//! are corrected once against their double-double residuals (which takes the ~u/gap error
//! of the double iteration out of c_1: it was up to 7e-14 in ln P at n = 10^6 without).
//! ln(μ_1/e) = log1p(μ_1/e − 1) with the difference formed in double-double. The other
//! modes need only double precision (their terms are ≤ 4e-5 of the result).
//!
//! # Accuracy (measured; ignored tests `sweep` and `points` below)
//! |Δ ln P| is the relative error of P (for P < 1e-300 the relative error of ln P is
//! quoted instead).
//! * Against an independent 50-digit decimal computation of the leading term (full
//!   matrix, no band truncation; the other modes are < 1e-17 there) at n = 10^4 … 10^6,
//!   x = 0.05 … 0.3: ≤ 1 ulp of ln P (5.7e-14 at ln P ≈ −480, ≤ 3.6e-15 for |ln P| < 30).
//!   Without the double-double correction of the vectors it was up to 7.8e-14 off.
//!   With modes 2 … 4 added in the same precision (deflated iteration): n = 10^5,
//!   x = 0.5 and 0.7, n = 10^4, x = 0.79: ≤ 9e-16.
//! * Against `durbin_matrix` for x = 0.03 … 0.8 (8 points per 0.1 of x, n·d's fractional
//!   part varied): n = 3 … 64 on a fine grid ≤ 2e-14; n ≤ 2000 ≤ 1.4e-14 for x ≥ 0.1 and
//!   ≤ 1 ulp below; n = 5000, 10^4 ≤ 6.3e-14 for x ≥ 0.1 (≤ 1.3e-13 = 3 ulp at x < 0.1,
//!   ln P ≈ −460). At n = 2·10^4, 5·10^4, 10^5 the difference is ≤ 1.3e-13, 3.2e-13,
//!   6.6e-13, flat in x: the reference's own error (its documented 6.4e-13 at n = 10^5),
//!   since this module matches the 50-digit values there. This checks the truncation of
//!   the mode sum over the whole range: e.g. the second mode is 4e-12 of P at n = 10^5,
//!   x = 0.5, and the third 1.8e-9 at x = 0.7.
//!
//! # Cost (release, one call; `timing` below)
//! | n | x = 0.05 | 0.1 | 0.2 | 0.3 | 0.4 | 0.5 | 0.6 | 0.7 | 0.79 |
//! | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |
//! | 10^4 | 7 µs | 12 µs | 24 µs | 36 µs | 70 µs | 89 µs | 0.14 ms | 0.14 ms | 0.24 ms |
//! | 10^5 | 18 µs | 37 µs | 76 µs | 99 µs | 0.20 ms | 0.29 ms | 0.40 ms | 0.47 ms | 0.54 ms |
//! | 10^6 | 61 µs | 0.12 ms | 0.27 ms | 0.36 ms | 0.76 ms | 0.93 ms | 1.4 ms | 1.6 ms | 1.8 ms |
//!
//! Linear in m and in the number of modes (1 up to x ≈ 0.31, 2 up to 0.50, then 3; 4 only
//! where a = n·d is small enough for the even-mode coupling to matter).
//!
//! # Range
//! [`ln_cdf`] returns `None` unless n·d ≥ 1, d < ½, x = √n·d ≤ [`X_MAX`] and m ≤
//! [`M_MAX`], or if an iteration fails its checks (not seen in the sweeps).

use crate::stats::consts::E_LO;
use crate::stats::kernels::{ln_dpois, ln_one_minus_exp, nd_exact};
use std::f64::consts::PI;

/// Largest x = √n·d accepted: up to here four modes leave the fifth below 1e-20, and the
/// cdf is ≤ 0.46, so the sf 1 − cdf loses nothing.
pub const X_MAX: f64 = 0.8;

/// Largest matrix order m = 2⌈n·d⌉ − 1 accepted (memory and time are linear in m: ~5 ms
/// at m ≈ 3000); e.g. n ≤ 4·10^6 at x = 0.8.
pub const M_MAX: usize = 4001;

/// ln P(D_n ≤ d) for the two-sided statistic where the eigen-expansion is valid (see the
/// module doc for the method, accuracy and cost), `None` elsewhere (including invalid
/// input: n = 0, NaN, d outside (0, ½)).
pub fn ln_cdf(n: u64, d: f64) -> Option<f64> {
    expansion(n, d, true).map(|e| e.ln_cdf)
}

/// (ln P(D_n ≤ d), ln P(D_n ≥ d)): the sf as ln(1 − cdf), which is accurate here since
/// cdf ≤ 0.45. `None` where [`ln_cdf`] is.
pub fn ln_tails(n: u64, d: f64) -> Option<(f64, f64)> {
    let c = ln_cdf(n, d)?;
    Some((c, ln_one_minus_exp(c)))
}

// ---------------------------------------------------------------------------------------
// Double-double arithmetic (hi + lo, |lo| ≤ ½ ulp(hi)): ~106-bit matrix entries.

#[derive(Clone, Copy, Debug, PartialEq)]
struct Dd {
    hi: f64,
    lo: f64,
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

fn quick_two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    Dd {
        hi: s,
        lo: b - (s - a),
    }
}

fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// Veltkamp's split: a = hi + lo with hi holding the upper 26 bits (|a| < 2^996).
fn split(a: f64) -> (f64, f64) {
    let c = 134_217_729.0 * a; // 2^27 + 1
    let hi = c - (c - a);
    (hi, a - hi)
}

/// Dekker's exact product a·b = p + e from pre-split factors. Used in the residuals
/// (~10^4 products per call) instead of `mul_add`, which is a library call on targets
/// built without FMA.
#[inline]
fn two_prod_split(a: f64, (ah, al): (f64, f64), b: f64, (bh, bl): (f64, f64)) -> (f64, f64) {
    let p = a * b;
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

impl Dd {
    const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };
    const ONE: Dd = Dd { hi: 1.0, lo: 0.0 };

    fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let r = quick_two_sum(s, e + t);
        quick_two_sum(r.hi, r.lo + f)
    }

    fn add_f(self, b: f64) -> Dd {
        let (s, e) = two_sum(self.hi, b);
        quick_two_sum(s, e + self.lo)
    }

    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }

    fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }

    fn mul(self, o: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, o.hi);
        quick_two_sum(p, e + (self.hi * o.lo + self.lo * o.hi))
    }

    fn mul_f(self, b: f64) -> Dd {
        let (p, e) = two_prod(self.hi, b);
        quick_two_sum(p, e + self.lo * b)
    }

    fn div(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self.sub(o.mul_f(q1));
        let q2 = r.hi / o.hi;
        let r = r.sub(o.mul_f(q2));
        let q3 = r.hi / o.hi;
        quick_two_sum(q1, q2).add_f(q3)
    }

    fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
}

/// e = exp(1) as a double-double: hi is the rounded f64, lo = e − hi correctly rounded.
const E_DD: Dd = Dd {
    hi: std::f64::consts::E,
    lo: E_LO,
};

/// One Dot2 step: s + c += x·v exactly enough (x in double-double, v in double).
#[inline]
fn acc(s: &mut f64, c: &mut f64, x: Dd, xs: (f64, f64), v: f64, vs: (f64, f64)) {
    let (p, q) = two_prod_split(x.hi, xs, v, vs);
    let (s1, t) = two_sum(*s, p);
    *s = s1;
    *c += q + t + x.lo * v;
}

// ---------------------------------------------------------------------------------------
// The matrix.

/// Entries (i, j) with e = i − j + 1 ≥ BAND are dropped: each is ≤ 1/30! ≈ 4e-33, far
/// below the double-double precision of the diagonal (~1e-32).
const BAND: usize = 30;

/// The double copy used by the iterations keeps e < BAND_D only: the dropped entries are
/// ≤ 1/21! ≈ 2e-20 of the diagonal, so they move the double eigenpair by ~1e-17 relative,
/// and μ_1, r_1, l_1 are then corrected against the full double-double band.
const BAND_D: usize = 21;

/// Products with entries e ≥ DD_TERMS (≤ 1/19! ≈ 8e-18) go into the residuals in plain
/// double: their rounding is ≤ 1e-33 of the diagonal.
const DD_TERMS: usize = 19;

/// The Durbin matrix H (without the factors e^(−1)): a Toeplitz band 1/e! except the first
/// column and the last row, kept as those three vectors in double-double, and as a
/// double band (row i holds H(i, i + 1 − e), e < wd) with its transpose for the
/// iterations.
struct Band {
    m: usize,
    /// double-double band width: e = 0 .. w − 1
    w: usize,
    wd: usize,
    /// 1/e!, e < w, and its split high parts
    toe: Vec<Dd>,
    toe_split: Vec<(f64, f64)>,
    /// H(i, 0) = (1 − h^(i+1))/(i + 1)! for i < min(w − 1, m − 1)
    col0: Vec<Dd>,
    /// H(m − 1, m − e) for e < w: (1 − h^e)/e!, and at e = m (if m < w) the corner
    /// (1 − 2h^m + max(0, 2h − 1)^m)/m!
    last: Vec<Dd>,
    f: Vec<f64>,
    /// bt[i·wd + t] = H(i − 1 + t, i): row i of Hᵀ from column i − 1
    bt: Vec<f64>,
}

impl Band {
    fn new(k: usize, h: Dd) -> Band {
        let m = 2 * k - 1;
        let w = BAND.min(m + 1);
        let wd = w.min(BAND_D);
        let mut toe = vec![Dd::ONE; w];
        let mut fact = Dd::ONE;
        for (e, t) in toe.iter_mut().enumerate().skip(1) {
            fact = fact.mul_f(e as f64);
            *t = Dd::ONE.div(fact);
        }
        let mut hp = vec![Dd::ONE; w];
        for e in 1..w {
            hp[e] = hp[e - 1].mul(h);
        }
        let reduced = |e: usize| Dd::ONE.sub(hp[e]).mul(toe[e]);
        let col0: Vec<Dd> = (0..(w - 1).min(m - 1)).map(|i| reduced(i + 1)).collect();
        let mut last: Vec<Dd> = (0..w)
            .map(|e| if e == 0 { Dd::ZERO } else { reduced(e) })
            .collect();
        if m < w {
            let two_h_minus_1 = h.mul_f(2.0).add_f(-1.0);
            let mut t = Dd::ONE.sub(hp[m].mul_f(2.0));
            if two_h_minus_1.hi > 0.0 {
                let mut p = Dd::ONE;
                for _ in 0..m {
                    p = p.mul(two_h_minus_1);
                }
                t = t.add(p);
            }
            last[m] = t.mul(toe[m]);
        }
        let toe_split = toe.iter().map(|x| split(x.hi)).collect();
        let mut band = Band {
            m,
            w,
            wd,
            toe,
            toe_split,
            col0,
            last,
            f: Vec::new(),
            bt: Vec::new(),
        };
        let mut f = vec![0.0; m * wd];
        for i in 0..m {
            let (lo, hi) = band.erange(i, wd);
            for e in lo..=hi {
                f[i * wd + e] = band.entry(i, e).to_f64();
            }
        }
        let mut bt = vec![0.0; m * wd];
        for i in 0..m {
            for t in usize::from(i == 0)..wd.min(m + 1 - i) {
                bt[i * wd + t] = f[(i + t - 1) * wd + t];
            }
        }
        band.f = f;
        band.bt = bt;
        band
    }

    /// H(i, i + 1 − e) in double-double (e within [`Band::erange`]).
    fn entry(&self, i: usize, e: usize) -> Dd {
        if i == self.m - 1 {
            self.last[e]
        } else if e == i + 1 {
            self.col0[i]
        } else {
            self.toe[e]
        }
    }

    /// Entry range of row i within width w: e from e_lo to e_hi (inclusive), column
    /// j = i + 1 − e.
    fn erange(&self, i: usize, w: usize) -> (usize, usize) {
        let e_lo = (i + 2).saturating_sub(self.m); // j ≤ m − 1
        let e_hi = (i + 1).min(w - 1); // j ≥ 0
        (e_lo, e_hi)
    }

    /// y = H v (column by column, from the transposed band: independent updates).
    fn mul(&self, v: &[f64], y: &mut [f64]) {
        let (m, wd) = (self.m, self.wd);
        y.iter_mut().for_each(|x| *x = 0.0);
        for (j, &vj) in v.iter().enumerate() {
            let t0 = usize::from(j == 0);
            let t1 = wd.min(m + 1 - j);
            let col = &self.bt[j * wd + t0..j * wd + t1];
            let dst = &mut y[j + t0 - 1..j + t1 - 1];
            for (yd, &c) in dst.iter_mut().zip(col) {
                *yd += c * vj;
            }
        }
    }

    /// (H − σ) v with H in double-double, rounded to double; `transpose` for (Hᵀ − σ) v.
    /// A compensated dot product per row (Ogita, Rump & Oishi's Dot2, with the low parts
    /// of the entries added to the compensation): as accurate as double-double evaluation.
    fn residual(&self, sigma: Dd, v: &[f64], transpose: bool) -> Vec<f64> {
        let m = self.m;
        let vs: Vec<(f64, f64)> = v.iter().map(|&x| split(x)).collect();
        let ss = split(-sigma.hi);
        (0..m)
            .map(|i| {
                let (mut s, mut c) = two_prod_split(-sigma.hi, ss, v[i], vs[i]);
                c -= sigma.lo * v[i];
                if !transpose {
                    // row i: H(i, i + 1 − e)
                    let (lo, hi) = self.erange(i, self.w);
                    for e in lo..=hi {
                        let p = i + 1 - e;
                        if i == m - 1 || e == i + 1 {
                            let x = self.entry(i, e);
                            acc(&mut s, &mut c, x, split(x.hi), v[p], vs[p]);
                        } else if e < DD_TERMS {
                            acc(&mut s, &mut c, self.toe[e], self.toe_split[e], v[p], vs[p]);
                        } else {
                            c += self.toe[e].hi * v[p];
                        }
                    }
                } else {
                    // column j = i: H(j − 1 + e, j)
                    let j = i;
                    for e in usize::from(j == 0)..self.w.min(m + 1 - j) {
                        let p = j + e - 1;
                        if p == m - 1 || j == 0 {
                            let x = self.entry(p, e);
                            acc(&mut s, &mut c, x, split(x.hi), v[p], vs[p]);
                        } else if e < DD_TERMS {
                            acc(&mut s, &mut c, self.toe[e], self.toe_split[e], v[p], vs[p]);
                        } else {
                            c += self.toe[e].hi * v[p];
                        }
                    }
                }
                s + c
            })
            .collect()
    }
}

/// LU factorisation of B = Hᵀ − σI (upper Hessenberg, upper bandwidth w − 2) by Gaussian
/// elimination with adjacent-row partial pivoting: M B = U with M = M_{m−2}⋯M_0,
/// M_k = E_k P_k (P_k swaps rows k, k + 1 or not; E_k subtracts mult[k]·row k from row k + 1).
struct Lu {
    m: usize,
    w: usize,
    /// U(i, i + t) = u[i·w + t], t < w
    u: Vec<f64>,
    mult: Vec<f64>,
    swap: Vec<bool>,
}

impl Lu {
    fn new(h: &Band, sigma: f64) -> Lu {
        let (m, w) = (h.m, h.wd);
        let mut u = vec![0.0; m * w];
        let mut mult = vec![0.0; m];
        let mut swap = vec![false; m];
        let scale = 1.0 + sigma.abs(); // the largest entries of H are 1
        let tiny = scale * f64::EPSILON * 1e-3;
        let mut cur = vec![0.0; w];
        let mut nxt = vec![0.0; w];
        // B(i, j) = H(j, i): row i of B from column i − 1 is h.bt[i·w ..].
        cur[..w - 1].copy_from_slice(&h.bt[1..w]);
        cur[0] -= sigma;
        for k in 0..m {
            if k == m - 1 {
                if cur[0] == 0.0 {
                    cur[0] = tiny;
                }
                u[k * w..(k + 1) * w].copy_from_slice(&cur);
                break;
            }
            nxt.copy_from_slice(&h.bt[(k + 1) * w..(k + 2) * w]);
            nxt[1] -= sigma;
            if nxt[0].abs() > cur[0].abs() {
                std::mem::swap(&mut cur, &mut nxt);
                swap[k] = true;
            }
            if cur[0] == 0.0 {
                cur[0] = tiny;
            }
            let l = nxt[0] / cur[0];
            mult[k] = l;
            for t in 1..w {
                nxt[t] -= l * cur[t];
            }
            u[k * w..(k + 1) * w].copy_from_slice(&cur);
            // next pivot row: nxt shifted to start at column k + 1
            cur[..w - 1].copy_from_slice(&nxt[1..]);
            cur[w - 1] = 0.0;
        }
        Lu {
            m,
            w,
            u,
            mult,
            swap,
        }
    }

    /// Solve B x = c in place (B = Hᵀ − σI: the left-eigenvector iteration).
    fn solve_b(&self, c: &mut [f64]) {
        let (m, w) = (self.m, self.w);
        for k in 0..m - 1 {
            if self.swap[k] {
                c.swap(k, k + 1);
            }
            c[k + 1] -= self.mult[k] * c[k];
        }
        for i in (0..m).rev() {
            let lim = w.min(m - i);
            let row = &self.u[i * w..i * w + lim];
            let s = c[i] - dot(&row[1..], &c[i + 1..i + lim]);
            c[i] = s / row[0];
        }
    }

    /// Solve Bᵀ y = b in place (Bᵀ = H − σI: the right-eigenvector iteration).
    fn solve_bt(&self, b: &mut [f64]) {
        let (m, w) = (self.m, self.w);
        // Uᵀ z = b, column by column
        for j in 0..m {
            let lim = w.min(m - j);
            let row = &self.u[j * w..j * w + lim];
            let z = b[j] / row[0];
            b[j] = z;
            for (bt, &u) in b[j + 1..j + lim].iter_mut().zip(&row[1..]) {
                *bt -= u * z;
            }
        }
        // y = Mᵀ z
        for k in (0..m - 1).rev() {
            b[k] -= self.mult[k] * b[k + 1];
            if self.swap[k] {
                b.swap(k, k + 1);
            }
        }
    }
}

/// One eigenpair: the eigenvalue, right and left eigenvectors (double).
struct Mode {
    mu: f64,
    r: Vec<f64>,
    l: Vec<f64>,
}

/// Dot product with four partial sums (independent chains).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut s = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for q in 0..4 {
            s[q] += x[q] * y[q];
        }
    }
    let mut t = (s[0] + s[1]) + (s[2] + s[3]);
    for (x, y) in ra.iter().zip(rb) {
        t += x * y;
    }
    t
}

fn normalise(v: &mut [f64]) {
    let mx = v.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    if mx > 0.0 && mx.is_finite() {
        v.iter_mut().for_each(|x| *x /= mx);
    }
}

/// Remove the components along the found modes (oblique projection with their left
/// vectors) from a right iterate v and a left iterate w.
fn deflate(found: &[Mode], v: &mut [f64], w: &mut [f64]) {
    for md in found {
        let lr = dot(&md.l, &md.r);
        let cv = dot(&md.l, v) / lr;
        let cw = dot(&md.r, w) / lr;
        for ((vi, wi), (ri, li)) in v.iter_mut().zip(w.iter_mut()).zip(md.r.iter().zip(&md.l)) {
            *vi -= cv * ri;
            *wi -= cw * li;
        }
    }
}

/// Sign changes of v, ignoring entries below 1e-9 of the largest (the tails near the band
/// edges, where rounding may flip the sign of a negligible entry).
fn sign_changes(v: &[f64]) -> usize {
    let mx = v.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    let mut last = 0.0f64;
    let mut count = 0;
    for &x in v {
        if x.abs() <= 1e-9 * mx {
            continue;
        }
        if last != 0.0 && (x > 0.0) != (last > 0.0) {
            count += 1;
        }
        last = x;
    }
    count
}

/// Rayleigh-quotient steps allowed per mode (2–4 are used).
const MAX_ITER: usize = 30;

/// Convergence tolerance (relative change of the quotient) of the leading eigenvalue in
/// double (it is then corrected in double-double).
const TOL_LEADING: f64 = 4.0 * f64::EPSILON;

/// Tolerance for the other modes, relative to μ_1: their terms are ≤ 4e-5 of P, and the
/// accepted quotient is far better than the last change (cubic convergence, down to the
/// ~1e-16·μ_1 rounding noise), so n·(error)·(term) stays negligible.
const TOL_OTHER: f64 = 1e-12;

/// A mode with |μ_j| below this fraction of μ_1 contributes (μ_j/μ_1)^n ≤ 1e-18 (n ≥ 3
/// wherever n·d > 1 and d < ½) and ends the sum; its quotient converges only absolutely.
const NEGLIGIBLE_MU: f64 = 1e-6;

/// Two-sided Rayleigh-quotient iteration for mode `j` (1-based), started from the
/// continuum eigenfunction sin(jπ(i + 1)/(m + 1)) with the found modes deflated; stops when
/// the quotient moves by at most `tol` (relative). The mode is rejected unless both vectors
/// have j − 1 sign changes (as the eigenvectors of an oscillatory matrix do) and μ_j is
/// below μ_{j−1}. Returns the last factorisation too.
fn find_mode(
    h: &Band,
    j: usize,
    found: &[Mode],
    tol: f64,
    count: &mut usize,
) -> Option<(Mode, Lu)> {
    let m = h.m;
    let mut v: Vec<f64> = (0..m)
        .map(|i| (j as f64 * PI * (i + 1) as f64 / (m + 1) as f64).sin())
        .collect();
    let mut w = v.clone();
    deflate(found, &mut v, &mut w);
    let mut hv = vec![0.0; m];
    let rq = |v: &[f64], w: &[f64], hv: &mut [f64]| {
        h.mul(v, hv);
        dot(w, hv) / dot(w, v)
    };
    let mut sigma = rq(&v, &w, &mut hv);
    let floor = found.first().map_or(0.0, |m1| NEGLIGIBLE_MU * m1.mu);
    let mut converged = None;
    for _ in 0..MAX_ITER {
        let lu = Lu::new(h, sigma);
        *count += 1;
        lu.solve_bt(&mut v);
        lu.solve_b(&mut w);
        deflate(found, &mut v, &mut w);
        normalise(&mut v);
        normalise(&mut w);
        let s = rq(&v, &w, &mut hv);
        if !s.is_finite() {
            return None;
        }
        // relative to μ_1 for the other modes: their rounding noise is ~1e-16·μ_1
        let scale = found.first().map_or(s.abs(), |m1| m1.mu);
        let done = (s - sigma).abs() <= tol * scale || (s.abs() < floor && sigma.abs() < floor);
        sigma = s;
        if done {
            converged = Some(lu);
            break;
        }
    }
    let lu = converged?;
    if sigma.abs() < floor {
        // negligible mode (μ_j ≈ 0 happens for m = 3): its vectors are not checked
        return Some((
            Mode {
                mu: sigma,
                r: v,
                l: w,
            },
            lu,
        ));
    }
    if sign_changes(&v) != j - 1 || sign_changes(&w) != j - 1 {
        return None;
    }
    if found.last().is_some_and(|prev| sigma >= prev.mu) {
        return None;
    }
    Some((
        Mode {
            mu: sigma,
            r: v,
            l: w,
        },
        lu,
    ))
}

/// Relative size of mode j's term at the centre: the Brownian-bridge ratio
/// exp(−(j² − 1)π²/(8x²)) (the measured discrete ratios agree within a few per cent) times
/// the coupling to the centre state, measured as ≈ 1 for odd j and ≤ 1.1/a² for even j
/// (a = n·d; e.g. c_2/c_1 ≈ −0.27/a², c_4/c_1 ≈ −1.1/a²), taken as 1 and 2/a².
fn mode_term_estimate(j: usize, x: f64, a: f64) -> f64 {
    let jf = j as f64;
    let coupling = if j % 2 == 1 { 1.0 } else { 2.0 / (a * a) };
    (-(jf * jf - 1.0) * PI * PI / (8.0 * x * x)).exp() * coupling
}

/// Modes are added until the first dropped one is estimated below this (relative to P).
const NEGLECT: f64 = 1e-17;

/// At most this many modes (four reach x = 0.87 at [`NEGLECT`]; [`X_MAX`] is lower).
const MAX_MODES: usize = 4;

/// The result and what it was made of (the latter for the measurements in the tests).
struct Expansion {
    ln_cdf: f64,
    /// per mode: (μ_j, c_j)
    #[cfg_attr(not(test), allow(dead_code))]
    modes: Vec<(f64, f64)>,
    #[cfg_attr(not(test), allow(dead_code))]
    factorisations: usize,
}

fn expansion(n: u64, d: f64, refine: bool) -> Option<Expansion> {
    if n == 0 || !(d > 0.0 && d < 0.5) {
        return None;
    }
    let nf = n as f64;
    let x = nf.sqrt() * d;
    if x > X_MAX {
        return None;
    }
    let (a, a_lo) = nd_exact(n, d);
    // n·d = k − h, 0 < h ≤ 1 (as `ks::method::split`, but keeping h in double-double)
    let mut fl = a.floor();
    if a == fl && a_lo < 0.0 {
        fl -= 1.0;
    }
    let k = fl + 1.0;
    if k < 2.0 || 2.0 * k - 1.0 > M_MAX as f64 {
        return None;
    }
    // k − a is exact (Sterbenz: a ∈ [k − 1, k), k ≥ 2), then − a_lo.
    let (hh, hl) = two_sum(k - a, -a_lo);
    let ku = k as usize;
    let band = Band::new(ku, Dd { hi: hh, lo: hl });
    let needed = (1..=MAX_MODES + 1)
        .find(|&j| j >= band.m || mode_term_estimate(j + 1, x, a) < NEGLECT)
        .filter(|&j| j <= MAX_MODES)?;
    let mut count = 0;
    let (mut m1, lu) = find_mode(&band, 1, &[], TOL_LEADING, &mut count)?;
    // μ_1 in double-double: σ + lᵀ(H − σ)r/lᵀr, second order in the vector errors.
    let res = band.residual(Dd::from(m1.mu), &m1.r, false);
    let mu = Dd::from(m1.mu).add_f(dot(&m1.l, &res) / dot(&m1.l, &m1.r));
    if refine {
        // One correction of each vector against its double-double residual at the
        // double-double μ_1, solved with the last factorisation: removes the ~u/gap error
        // of the double iteration (a component along the vector itself only rescales it).
        let mut er = band.residual(mu, &m1.r, false);
        lu.solve_bt(&mut er);
        m1.r.iter_mut().zip(&er).for_each(|(x, e)| *x -= e);
        let mut el = band.residual(mu, &m1.l, true);
        lu.solve_b(&mut el);
        m1.l.iter_mut().zip(&el).for_each(|(x, e)| *x -= e);
    }
    let q = mu.div(E_DD).add_f(-1.0);
    let ln_mu1_over_e = q.hi.ln_1p() + q.lo / (1.0 + q.hi);
    let mut found = vec![m1];
    for j in 2..=needed {
        let (md, _) = find_mode(&band, j, &found, TOL_OTHER, &mut count)?;
        if md.mu.abs() < NEGLIGIBLE_MU * found[0].mu {
            break; // this and all lower modes contribute < 1e-18 (n ≥ 3 here)
        }
        found.push(md);
    }
    let centre = ku - 1;
    let modes: Vec<(f64, f64)> = found
        .iter()
        .map(|md| (md.mu, md.r[centre] * md.l[centre] / dot(&md.l, &md.r)))
        .collect();
    let (mu1, c1) = modes[0];
    if c1.is_nan() || c1 <= 0.0 {
        return None;
    }
    let corr: f64 = modes[1..]
        .iter()
        .map(|&(mu_j, c_j)| {
            // (μ_j/μ_1)^n; μ_j may be 0 (or round to a tiny negative) for small m
            let ratio = mu_j / mu1;
            let p = (nf * ratio.abs().ln()).exp();
            let p = if ratio < 0.0 && n % 2 == 1 { -p } else { p };
            p * c_j / c1
        })
        .sum();
    let ln_cdf = nf * ln_mu1_over_e + c1.ln() + corr.ln_1p() - ln_dpois(n, nf);
    if !ln_cdf.is_finite() {
        return None;
    }
    Some(Expansion {
        ln_cdf: ln_cdf.min(0.0),
        modes,
        factorisations: count,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::ks::method::durbin_matrix;

    /// Agreement with `durbin_matrix` (exact; its own error is ≤ 1.2e-13 for n ≤ 10^4
    /// according to `ks.rs`, and it agreed with this module to ≤ 6.2e-14 in the sweep).
    const TOL_DURBIN: f64 = 1e-13;

    /// Agreement with the 50-digit values: a few ulp of ln P plus 1e-14 (the measured
    /// worst is 1 ulp).
    fn tol_hp(ln: f64) -> f64 {
        1e-14 + 4.0 * f64::EPSILON * ln.abs()
    }

    /// (n, d, ln P(D_n ≤ d)) from an independent script (`fixtures/scripts/ks_perron_check.py`,
    /// standard-library Python): the Durbin matrix built exactly in
    /// 50-digit decimal arithmetic (full matrix, no band truncation), its Perron root and
    /// vectors by Rayleigh-quotient iteration in that precision, ln P = n ln μ +
    /// ln(r_k l_k/lᵀr) + ln(n!/n^n). The other modes are below 1e-17 of P at these
    /// x = √n·d ≤ 0.3 (their Brownian-bridge ratio at x = 0.3 is 1.4e-18 for the second
    /// mode, which couples to the centre with a weight ~1/(nd)², and 2e-48 for the third).
    #[allow(clippy::excessive_precision)]
    const HIGH_PRECISION: [(u64, f64, f64); 12] = [
        (10_000, 2e-3, -2.782_471_634_680_810_979e1),
        (10_000, 3e-3, -1.144_131_209_951_892_281e1),
        (
            20_000,
            2.121_320_343_559_642_4e-3,
            -1.148_270_803_805_717_222e1,
        ),
        (
            50_000,
            1.118_033_988_749_895e-3,
            -1.732_060_498_233_767_021e1,
        ),
        (
            100_000,
            1.581_138_830_084_189_7e-4,
            -4.795_913_078_668_315_848e2,
        ),
        (
            100_000,
            3.162_277_660_168_379_4e-4,
            -1.188_799_653_592_438_403e2,
        ),
        (
            100_000,
            6.324_555_320_336_759e-4,
            -2.815_588_033_160_892_678e1,
        ),
        (
            100_000,
            9.486_832_980_505_137e-4,
            -1.153_878_877_483_289_500e1,
        ),
        (
            200_000,
            6.708_203_932_499_369e-4,
            -1.155_221_967_352_417_245e1,
        ),
        (1_000_000, 5e-5, -4.863_219_663_964_426_900e2),
        (1_000_000, 1e-4, -1.197_416_590_334_734_678e2),
        (1_000_000, 2e-4, -2.826_373_375_004_792_621e1),
    ];

    /// (n, d, ln P(D_n ≤ d)) at x = 0.5, 0.7, 0.79 from `fixtures/scripts/ks_perron_modes.py`
    /// (the same arithmetic) with modes 2 … J
    /// added (deflated two-sided Rayleigh-quotient iteration in 50 digits), and the terms
    /// (μ_j/μ_1)^n·c_j/c_1 it found: n = 10^5, x = 0.5 (J = 3): −4.198e-12, 7.8e-18;
    /// x = 0.7 (J = 4): −2.963e-9, 1.842e-9, −9e-22; n = 10^4, x = 0.79 (J = 4): −1.191e-7,
    /// 1.444e-7, −2.6e-17. So these check the mode sum, not just the leading term.
    #[allow(clippy::excessive_precision)]
    const HIGH_PRECISION_MODES: [(u64, f64, f64); 3] = [
        (
            100_000,
            1.581_138_830_084_189_5e-3,
            -3.313_406_328_260_623_646e0,
        ),
        (
            100_000,
            2.213_594_362_117_865_4e-3,
            -1.239_113_101_922_193_705e0,
        ),
        (10_000, 7.9e-3, -8.159_233_080_613_023_104e-1),
    ];

    #[test]
    fn matches_high_precision_values() {
        for &(n, d, want) in HIGH_PRECISION.iter().chain(&HIGH_PRECISION_MODES) {
            let got = ln_cdf(n, d).unwrap();
            assert!(
                (got - want).abs() <= tol_hp(want),
                "n={n} d={d}: {got} vs {want}"
            );
        }
    }

    /// The same points without the double-double correction of the vectors: the error is
    /// then visible at n ≥ 10^5 (up to 7.8e-14 at n = 10^6), so the test can tell.
    #[test]
    fn vector_correction_matters() {
        let worst = HIGH_PRECISION
            .iter()
            .map(|&(n, d, want)| (expansion(n, d, false).unwrap().ln_cdf - want).abs())
            .fold(0.0, f64::max);
        assert!(worst > 3e-14, "{worst}");
    }

    fn check_durbin(n: u64, d: f64) {
        let got = ln_cdf(n, d).unwrap_or_else(|| panic!("n={n} d={d}: None"));
        let want = durbin_matrix(n, d);
        assert!(
            (got - want).abs() <= TOL_DURBIN,
            "n={n} d={d}: {got} vs {want}"
        );
    }

    /// Points across the range and the mode counts (1 to 4 modes, and complete
    /// expansions for small m).
    #[test]
    fn matches_durbin_matrix() {
        for &(n, x) in &[
            (3u64, 0.75),
            (5, 0.7),
            (10, 0.35),
            (50, 0.5),
            (200, 0.08),
            (1000, 0.1),
            (1000, 0.33),
            (1000, 0.52),
            (1000, 0.71),
            (1000, 0.79),
            (5000, 0.45),
            (10_000, 0.2),
            (10_000, 0.62),
        ] {
            check_durbin(n, x / (n as f64).sqrt());
        }
    }

    /// n·d exactly an integer (h = 1: the first column vanishes), just below one (h tiny)
    /// and just above one (h ≈ 1 − 1e-12).
    #[test]
    fn fractional_part_edges() {
        let n = 4096u64;
        for &a in &[20.0, 20.0 - 1e-12, 20.0 + 1e-12, 13.0, 13.0 - 2e-15, 30.5] {
            check_durbin(n, a / n as f64);
        }
    }

    /// n·d = 1 exactly: P(D_n ≤ 1/n) = n!/n^n (Ruben–Gambino with 2n·d − 1 = 1).
    #[test]
    fn nd_equal_one() {
        let n = 1024u64;
        let got = ln_cdf(n, 1.0 / n as f64).unwrap();
        let want = crate::stats::kernels::ln_factorial_over_power(n);
        assert!((got - want).abs() <= TOL_DURBIN, "{got} vs {want}");
    }

    #[test]
    fn none_outside_range() {
        let cases = [
            (0u64, 0.01),
            (100, f64::NAN),
            (100, 0.0),
            (100, -0.01),
            (100, 0.5),
            (100, 1.0),
            (100, f64::INFINITY),
            (1000, 0.0009),                // n·d < 1
            (1000, 0.81 / 1000f64.sqrt()), // x > X_MAX
            (u64::MAX, 1e-9),              // m far above M_MAX
            (100_000_000, 0.3 / 1e4),      // m = 6001 > M_MAX
        ];
        for &(n, d) in &cases {
            assert!(ln_cdf(n, d).is_none(), "n={n} d={d}");
            assert!(ln_tails(n, d).is_none(), "n={n} d={d}");
        }
    }

    /// Over a grid of (n, d) including the support edges: `None` or a finite log ≤ 0, the
    /// two tails summing to 1, and the cdf non-decreasing in d.
    #[test]
    fn finite_and_monotone() {
        for &n in &[2u64, 7, 64, 1000, 30_000] {
            let nf = n as f64;
            let mut prev = f64::NEG_INFINITY;
            for i in 0..=120 {
                let d = (1.0 + i as f64 * 0.4 / 120.0 * nf.sqrt()) / nf;
                let ds = [d, d.next_up(), (d * nf).round() / nf];
                for &dd in &ds {
                    if let Some((c, s)) = ln_tails(n, dd) {
                        assert!(c.is_finite() && c <= 0.0 && s <= 0.0, "n={n} d={dd}");
                        assert!((c.exp() + s.exp() - 1.0).abs() < 1e-15);
                    }
                }
                if let Some(c) = ln_cdf(n, d) {
                    assert!(c >= prev - 1e-13, "n={n} d={d}: {c} < {prev}");
                    prev = c;
                }
            }
        }
    }

    /// Accuracy sweep against `durbin_matrix`, printing the worst |Δ ln cdf| per 0.1 of x
    /// (relative error of the log below 1e-300):
    /// `cargo test --release --lib ks_perron::tests::sweep -- --ignored --nocapture`
    /// (PERRON_NS=comma-separated n to choose the sizes; ~1 min with the defaults).
    #[test]
    #[ignore]
    fn sweep() {
        let ns: Vec<u64> = std::env::var("PERRON_NS")
            .map(|v| v.split(',').map(|x| x.parse().unwrap()).collect())
            .unwrap_or(vec![
                2, 3, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10_000,
            ]);
        let mut worst = std::collections::BTreeMap::new();
        for &n in &ns {
            let sq = (n as f64).sqrt();
            for i in 0..62u32 {
                let x = 0.03 + 0.0125 * i as f64;
                // jitter so that the fractional part h of n·d varies
                let xj = x * (1.0 + 0.003 * (i as f64 * 0.618_033_988_7).fract());
                let d = xj / sq;
                let e = worst
                    .entry((n, (xj * 10.0) as u32))
                    .or_insert((0.0f64, 0u32, 0u32));
                let Some(ours) = ln_cdf(n, d) else {
                    e.2 += 1;
                    continue;
                };
                let exact = durbin_matrix(n, d);
                e.0 =
                    e.0.max((ours - exact).abs() / (exact.abs() / 690.8).max(1.0));
                e.1 += 1;
            }
        }
        for ((n, b), (w, c, none)) in worst {
            println!(
                "n={n:>7} x∈[{:.1},{:.1}) max|Δ|={w:.2e} points={c} none={none}",
                b as f64 / 10.0,
                (b + 1) as f64 / 10.0
            );
        }
    }

    /// Time per call: `cargo test --release --lib ks_perron::tests::timing -- --ignored
    /// --nocapture`.
    #[test]
    #[ignore]
    fn timing() {
        for &n in &[10_000u64, 100_000, 1_000_000, 4_000_000] {
            for &x in &[0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.79] {
                let d = x / (n as f64).sqrt();
                let t = std::time::Instant::now();
                let mut reps = 0;
                while reps < 3 || t.elapsed().as_millis() < 50 {
                    std::hint::black_box(ln_cdf(n, d));
                    reps += 1;
                }
                let el = t.elapsed() / reps;
                let e = expansion(n, d, true).unwrap();
                println!(
                    "n={n} x={x} ln cdf={:.6} t={el:?} m={} modes={} factorisations={}",
                    e.ln_cdf,
                    2 * (n as f64 * d).ceil() as usize - 1,
                    e.modes.len(),
                    e.factorisations
                );
            }
        }
    }

    /// Mode ratios (μ_j/μ_1)^n and couplings c_j/c_1 at a few points:
    /// `cargo test --release --lib ks_perron::tests::modes -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn modes() {
        for &n in &[1000u64, 10_000, 100_000] {
            for &x in &[0.3, 0.5, 0.7] {
                let e = expansion(n, x / (n as f64).sqrt(), true).unwrap();
                let (mu1, c1) = e.modes[0];
                let r: Vec<String> = e.modes[1..]
                    .iter()
                    .map(|&(mu, c)| {
                        format!(
                            "({:.3e}, {:.3e})",
                            (n as f64 * (mu / mu1).ln()).exp(),
                            c / c1
                        )
                    })
                    .collect();
                println!("n={n} x={x}: {}", r.join(" "));
            }
        }
    }

    /// Prints "n d ln_cdf μ_1" for the lines "n d" of the file named by PERRON_POINTS (to feed
    /// an external high-precision check).
    #[test]
    #[ignore]
    fn points() {
        let Ok(path) = std::env::var("PERRON_POINTS") else {
            return;
        };
        for line in std::fs::read_to_string(path).unwrap().lines() {
            let mut it = line.split_whitespace();
            let n: u64 = it.next().unwrap().parse().unwrap();
            let d: f64 = it.next().unwrap().parse().unwrap();
            if let Some(e) = expansion(n, d, true) {
                println!("{n} {d:e} {:.17e} {}", e.ln_cdf, e.modes[0].0);
            }
        }
    }
}
