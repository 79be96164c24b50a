//! The individual methods, public so that the accuracy benchmark can compare them in every
//! regime (including where they are not chosen). They do not validate their arguments:
//! n ≥ 1 and 1/n < d < 1 are assumed.

use crate::stats::consts::{LN_2_HI, LN_2_LO, PI_SQ};
use crate::stats::kernels::{ln_dpois, ln_one_minus_exp, nd_exact};
use crate::stats::{kolmogorov, smirnov};

/// Poisson terms kept per unit step of the recursion: 1/23! = 4e-23, far below rounding.
pub(super) const KTRUNC: usize = 22;

/// (k, h, 1 − h) with n·d = k − h, k integer, 0 < h ≤ 1 (from the exact n·d).
pub fn split(n: u64, d: f64) -> (usize, f64, f64) {
    let (a, a_lo) = nd_exact(n, d);
    let mut fl = a.floor();
    if a == fl && a_lo < 0.0 {
        fl -= 1.0;
    }
    let k = fl + 1.0;
    let g = (a - fl) + a_lo; // fractional part of n·d, in [0, 1)
    (k as usize, (k - a) - a_lo, g)
}

/// Unit-step transition coefficients of the killed Poisson process, without the
/// factor e^(−1) (as in Marsaglia–Tsang–Wang): then f[0] = f[1] = 1 and f[2] = ½ are
/// exact, and the n factors e^(−1) are applied once, exactly, in the exponent.
struct Coeffs {
    /// f[e] = 1/e!
    f: Vec<f64>,
    /// col0[i]: 0 → i (i ≤ m − 2), e = i + 1 jumps, first jump before 1 − h.
    col0: Vec<f64>,
    /// row[e]: j → m − 1 with e = m − j jumps (j ≥ 1), not all before h.
    row: Vec<f64>,
    corner: f64,
    /// Crossing parts: col0x[i] = h^(i+1)/(i+1)!, rowx[e] = h^e/e!.
    col0x: Vec<f64>,
    rowx: Vec<f64>,
    cornerx: f64,
}

fn coeffs(m: usize, h: f64, g: f64, kmax: usize) -> Coeffs {
    let ln_h = (-g).ln_1p();
    let mut f = vec![0.0; kmax + 1];
    let mut fact = 1.0f64; // 1/e!
    for (e, fe) in f.iter_mut().enumerate() {
        if e > 0 {
            fact /= e as f64;
        }
        *fe = fact;
    }
    let mut col0 = vec![0.0; kmax + 1];
    let mut row = vec![0.0; kmax + 1];
    let mut col0x = vec![0.0; kmax + 1];
    let mut rowx = vec![0.0; kmax + 1];
    for e in 1..=kmax {
        let he = (e as f64 * ln_h).exp();
        let one_minus = -(e as f64 * ln_h).exp_m1();
        row[e] = f[e] * one_minus;
        rowx[e] = f[e] * he;
        if e >= 1 {
            col0[e - 1] = row[e];
            col0x[e - 1] = rowx[e];
        }
    }
    let (mut corner, mut cornerx) = (0.0, 0.0);
    if m <= kmax {
        let mf = m as f64;
        let hm = (mf * ln_h).exp();
        let tm = if 2.0 * h > 1.0 {
            (mf * (-2.0 * g).ln_1p()).exp()
        } else {
            0.0
        };
        // 1 − 2h^m + (2h − 1)^m, by its binomial series in g when m·g is small.
        let inside = if 2.0 * h > 1.0 && mf * g < 0.5 {
            let mut s = 0.0;
            let mut c = mf * (mf - 1.0) / 2.0; // C(m, j)
            let mut gp = g * g;
            let mut p2 = 4.0;
            let mut j = 2.0;
            while j <= mf {
                let t = c * gp * (p2 - 2.0);
                s += if (j as u64).is_multiple_of(2) { t } else { -t };
                c *= (mf - j) / (j + 1.0);
                gp *= g;
                p2 *= 2.0;
                j += 1.0;
                if t < 1e-20 * s.abs() {
                    break;
                }
            }
            s
        } else {
            1.0 - 2.0 * hm + tm
        };
        corner = f[m] * inside.max(0.0);
        cornerx = f[m] * (2.0 * hm - tm);
    }
    Coeffs {
        f,
        col0,
        row,
        corner,
        col0x,
        rowx,
        cornerx,
    }
}

/// s·ln 2 − t, without losing the digits of the (small) difference when both are large
/// (fdlibm's split of ln 2: s·LN_2_HI is exact for |s| < 2^21).
fn ln2_times_minus(s: i64, t: u64) -> f64 {
    let s1 = (s >> 20) << 20;
    let s0 = s - s1;
    ((s1 as f64 * LN_2_HI - t as f64) + s0 as f64 * LN_2_HI) + s as f64 * LN_2_LO
}

/// Per-step log bias of the rounded coefficients 1/e!: Σ_e P(e) ln(fl(1/e!)·e!), with
/// P(e) = e^(−1)/e! the share of unit steps with e jumps. Removing n times this from
/// the result leaves ~√n·ulp instead of n·ulp (without it: 5e-13 at n = 10^5).
fn coefficient_bias(f: &[f64]) -> f64 {
    let mut fact = 1.0f64; // e! (exact up to 18!)
    let mut b = 0.0;
    for (e, &fe) in f.iter().enumerate().take(19) {
        if e > 0 {
            fact *= e as f64;
        }
        let delta = fe.mul_add(fact, -1.0);
        b += (-1.0f64).exp() / fact * delta;
    }
    b
}

/// Keep the largest entry near 1 by an exact power of two, recorded in `s`.
fn rescale(x: &mut [f64], s: &mut i64) {
    let mx = x.iter().fold(0.0f64, |a, &b| a.max(b));
    if mx > 0.0 && !(f64::powi(2.0, -100)..=f64::powi(2.0, 100)).contains(&mx) {
        let e = mx.log2().floor() as i32;
        let f = f64::powi(2.0, -e);
        x.iter_mut().for_each(|v| *v *= f);
        *s += e as i64;
    }
}

/// Exact (ln cdf, ln sf) by Kolmogorov's Poisson-process recursion in unit time steps
/// (Durbin's matrix applied as a banded recursion), accumulating the sf directly as
/// the sum over first-crossing steps of (probability of crossing in that step and
/// landing in state s) × (Poisson probability of reaching N(n) = n from s): only
/// non-negative terms, so neither tail is a difference. Rescaled by powers of two so
/// nothing underflows. Cost n·(m·K + K²/2), m = 2⌈nd⌉ − 1, K = 22.
///
/// Regime: n·d² < [`super::UPPER_ND2`] (where it is used). The sf accumulator is a plain sum
/// of per-step terms, not log-scaled, so in the far upper tail (sf below ~1e-300, e.g.
/// n·d² ≳ 350) it underflows to ln 0 = −∞ while the cdf stays exact; use
/// [`two_smirnov`] there.
pub fn poisson_recursion(n: u64, d: f64) -> (f64, f64) {
    let (k, h, g) = split(n, d);
    let m = 2 * k - 1;
    let kk = KTRUNC;
    let c = coeffs(m, h, g, kk);
    let ln_p0 = ln_dpois(n, n as f64);
    let mut p = vec![0.0; m];
    let mut q = vec![0.0; m];
    p[k - 1] = 1.0;
    let mut sc: i64 = 0; // p holds (unnormalised) values × 2^(−sc)
    let bias = coefficient_bias(&c.f);
    let mut sf_acc = 0.0f64; // Neumaier-compensated sum over 10^5 steps
    let mut sf_comp = 0.0f64;
    let low_top = (m - 1).min(kk); // lower-edge exit targets i ∈ [−1, low_top)
    let mut wl = vec![0.0; low_top + 1]; // w(i) for i = −1 .. low_top−1 at index i+1
    let mut wu = vec![0.0; kk + 2]; // w(m − 1 + s) for s = 0 ..= kk
    for t in 0..n {
        let lam = n - t - 1;
        // Weights w(i) = P(Poisson(lam) = lam + k − 1 − i) / P(Poisson(n) = n).
        let r_of = |i: i64| lam as i64 + k as i64 - 1 - i;
        fill_weights(&mut wl, r_of(-1), lam, ln_p0);
        fill_weights(&mut wu, r_of(m as i64 - 1), lam, ln_p0);
        // Crossing mass of this step, weighted.
        let p0 = p[0];
        let mut x = p0 * c.f[0] * wl[0];
        for i in 0..low_top.min(m - 1) {
            x += p0 * c.col0x[i] * wl[i + 1];
        }
        let mut top = p0 * c.cornerx;
        for e in 1..=kk.min(m - 1) {
            top += p[m - e] * c.rowx[e];
        }
        x += top * wu[0];
        for s in 0..kk {
            // to state m + s from j, e = m + s − j + 1 ≤ kk
            let i = m + s;
            let jlo = (i + 1).saturating_sub(kk);
            if jlo >= m {
                break;
            }
            let mut acc = 0.0;
            for (j, &pj) in p.iter().enumerate().skip(jlo) {
                acc += pj * c.f[i + 1 - j];
            }
            x += acc * wu[s + 1];
        }
        let t1 = t + 1;
        let term = x * (ln2_times_minus(sc, t1) - t1 as f64 * bias).exp();
        let tot = sf_acc + term;
        sf_comp += if sf_acc >= term {
            (sf_acc - tot) + term
        } else {
            (term - tot) + sf_acc
        };
        sf_acc = tot;
        // Propagate inside the band.
        q.iter_mut().for_each(|v| *v = 0.0);
        if m >= 2 {
            // Smallest terms first: summing from e = 0 upwards leaves a systematic
            // rounding bias of ~0.1 ulp per step (9e-13 after 10^5 steps, measured
            // against the matrix power); this order cuts it to ~0.02 ulp.
            for e in (0..=kk.min(m - 1)).rev() {
                // q[i] += f[e]·p[i + 1 − e] for i ∈ [e, m − 2] (j = i + 1 − e ≥ 1)
                if e > m - 2 {
                    continue;
                }
                let fe = c.f[e];
                let (dst, src) = (&mut q[e..m - 1], &p[1..m - e]);
                for (qd, ps) in dst.iter_mut().zip(src) {
                    *qd += fe * ps;
                }
            }
            for (qi, c0) in q.iter_mut().zip(&c.col0).take((m - 1).min(kk)) {
                *qi += p0 * c0;
            }
        }
        let mut last = p0 * c.corner;
        for e in 1..=kk.min(m - 1) {
            last += p[m - e] * c.row[e];
        }
        q[m - 1] = last;
        std::mem::swap(&mut p, &mut q);
        let mx = p.iter().fold(0.0f64, |a, &b| a.max(b));
        if mx == 0.0 {
            return (f64::NEG_INFINITY, (sf_acc + sf_comp).ln());
        }
        let _ = mx;
        rescale(&mut p, &mut sc);
    }
    let ln_cdf = p[k - 1].ln() + ln2_times_minus(sc, n) - n as f64 * bias - ln_p0;
    let ln_sf = (sf_acc + sf_comp).ln();
    // Both tails are computed directly, each to a small relative error; the log of the one
    // near 1 comes from the other's complement (ln_1p), not from its rounded value, whose
    // absolute error ~1e-15 would be 1.5e-11 of ln cdf = −1e-4 at n = 45, d = 0.3247.
    if ln_sf < ln_cdf {
        (ln_one_minus_exp(ln_sf), ln_sf)
    } else {
        (ln_cdf, ln_one_minus_exp(ln_cdf))
    }
}

/// w[s] = P(Poisson(lam) = r0 − s)/P(Poisson(n) = n): one Loader evaluation at the
/// entry nearest the mode, then the exact ratios P(r − 1)/P(r) = r/λ outwards, so the
/// values only decrease away from the anchor (≤ 22 ratio steps: ≤ 22 ulp).
fn fill_weights(w: &mut [f64], r0: i64, lam: u64, ln_p0: f64) {
    if lam == 0 {
        for (s, ws) in w.iter_mut().enumerate() {
            *ws = if r0 - s as i64 == 0 {
                (-ln_p0).exp()
            } else {
                0.0
            };
        }
        return;
    }
    let lf = lam as f64;
    let len = w.len() as i64;
    let star = (r0 - lam as i64).clamp(0, len - 1);
    let r_star = r0 - star;
    if r_star < 0 {
        w.iter_mut().for_each(|v| *v = 0.0);
        return;
    }
    let anchor = (ln_dpois(r_star as u64, lf) - ln_p0).exp();
    let st = star as usize;
    w[st] = anchor;
    // s > star: r decreases.
    let mut cur = anchor;
    let mut r = r_star;
    for ws in w.iter_mut().skip(st + 1) {
        if r <= 0 {
            *ws = 0.0;
            cur = 0.0;
        } else {
            cur *= r as f64 / lf;
            *ws = cur;
        }
        r -= 1;
    }
    // s < star: r increases.
    let mut cur = anchor;
    let mut r = r_star;
    for s in (0..st).rev() {
        r += 1;
        cur *= lf / r as f64;
        w[s] = cur;
    }
}

/// Exact ln P(D_n ≤ d) by the Durbin (1968) matrix in the Marsaglia–Tsang–Wang form:
/// (n!/n^n)·(H^n)_{kk}, H^n by repeated squaring with power-of-two rescaling; all
/// entries are non-negative (each is a probability), so the relative error stays at a
/// few hundred ulp. Cost ~2m³·log₂n; used for small m where the cdf is the small tail.
pub fn durbin_matrix(n: u64, d: f64) -> f64 {
    let (k, h, g) = split(n, d);
    let m = 2 * k - 1;
    let c = coeffs(m, h, g, m);
    // H without the e^(−1) factors (applied in the exponent at the end).
    let mut a = vec![0.0; m * m];
    for i in 0..m {
        for j in 0..m {
            let v = if i == m - 1 {
                if j == 0 { c.corner } else { c.row[m - j] }
            } else if j == 0 {
                c.col0[i]
            } else if i + 1 >= j {
                c.f[i + 1 - j]
            } else {
                0.0
            };
            a[i * m + j] = v;
        }
    }
    let mut v = vec![0.0; m];
    v[k - 1] = 1.0;
    let mut sv: i64 = 0; // v holds the vector × 2^(−sv)
    let mut sa: i64 = 0;
    let bias = coefficient_bias(&c.f);
    let mut e = n;
    let mut tmp = vec![0.0; m * m];
    let mut tv = vec![0.0; m];
    while e > 0 {
        if e & 1 == 1 {
            for i in 0..m {
                let row = &a[i * m..(i + 1) * m];
                tv[i] = row.iter().zip(&v).map(|(x, y)| x * y).sum();
            }
            std::mem::swap(&mut v, &mut tv);
            sv += sa;
            rescale(&mut v, &mut sv);
        }
        e >>= 1;
        if e == 0 {
            break;
        }
        // a ← a·a
        tmp.iter_mut().for_each(|x| *x = 0.0);
        for i in 0..m {
            for l in 0..m {
                let ail = a[i * m + l];
                if ail == 0.0 {
                    continue;
                }
                let (dst, src) = (&mut tmp[i * m..(i + 1) * m], &a[l * m..(l + 1) * m]);
                for (t, s) in dst.iter_mut().zip(src) {
                    *t += ail * s;
                }
            }
        }
        std::mem::swap(&mut a, &mut tmp);
        sa *= 2;
        rescale(&mut a, &mut sa);
    }
    v[k - 1].ln() + ln2_times_minus(sv, n) - n as f64 * bias - ln_dpois(n, n as f64)
}

/// Pelz & Good (1976) expansion, (ln cdf, ln sf) with cdf ≈ K0 + K1/√n + K2/n + K3/n^(3/2) and
/// z = √n·d. K0 and 1 − K0 come from [`kolmogorov`] (each tail accurate), the
/// corrections from their theta-function series. Error O(1/n²).
pub fn pelz_good(n: u64, d: f64) -> (f64, f64) {
    let nf = n as f64;
    let z = nf.sqrt() * d;
    let (lk0, s0) = (kolmogorov::ln_cdf(z), kolmogorov::sf(z));
    let (z2, z3, z4, z6) = (z * z, z * z * z, z.powi(4), z.powi(6));
    let pi2 = PI_SQ;
    let pi4 = pi2 * pi2;
    let pi6 = pi4 * pi2;
    let (k1a, k1b) = (-z2, pi2 / 4.0);
    let (k2a, k2b, k2c) = (
        6.0 * z6 + 2.0 * z4,
        (2.0 * z4 - 5.0 * z2) * pi2 / 4.0,
        pi4 * (1.0 - 2.0 * z2) / 16.0,
    );
    let (k3a, k3b, k3c, k3d) = (
        -30.0 * z6 - 90.0 * z.powi(8),
        pi2 * (135.0 * z4 - 96.0 * z6) / 4.0,
        pi4 * (212.0 * z4 - 60.0 * z2) / 16.0,
        pi6 * (5.0 - 30.0 * z2) / 64.0,
    );
    let (mut s1, mut s2, mut s3) = (0.0, 0.0, 0.0);
    let ln_c = -pi2 / (8.0 * z2);
    let mut kk = 1.0f64;
    loop {
        let mo = 2.0 * kk - 1.0;
        let m2 = mo * mo;
        // Every series is kept relative to its leading factor q = e^(ln_c), so the
        // lower tail stays representable as a log (H(0.03) ≈ 1e-536).
        let w = (ln_c * (m2 - 1.0)).exp();
        if w == 0.0 || (kk > 3.0 && w < 1e-30) {
            break;
        }
        s1 += w * (k1a + k1b * m2);
        s2 += w * (k2a + k2b * m2 + k2c * m2 * m2);
        s3 += w * (k3a + k3b * m2 + k3c * m2 * m2 + k3d * m2 * m2 * m2);
        kk += 1.0;
    }
    let sq2pi = (2.0 * std::f64::consts::PI).sqrt();
    let mut k1 = s1 * sq2pi / (6.0 * z4);
    let mut k2 = s2 * sq2pi / (72.0 * z.powi(7));
    let mut k3 = s3 * sq2pi / (6480.0 * z.powi(10));
    let (mut e2, mut e3) = (0.0, 0.0);
    let mut kk = 1.0f64;
    loop {
        let w = (ln_c * (4.0 * kk * kk - 1.0)).exp();
        if w == 0.0 || (kk > 3.0 && w < 1e-30) {
            break;
        }
        e2 += kk * kk * w;
        e3 += (3.0 * z2 - pi2 * kk * kk) * kk * kk * w;
        kk += 1.0;
    }
    k2 += e2 * pi2 * sq2pi / (-36.0 * z3);
    k3 += e3 * pi2 * sq2pi / (216.0 * z6);
    if !k1.is_finite() {
        k1 = 0.0;
    }
    if !k2.is_finite() {
        k2 = 0.0;
    }
    if !k3.is_finite() {
        k3 = 0.0;
    }
    // corr = (K1/√n + K2/n + K3/n^1.5) / q
    let corr = k1 / nf.sqrt() + k2 / nf + k3 / (nf * nf.sqrt());
    let b = (lk0 - ln_c).exp() + corr;
    let ln_cdf = if b > 0.0 {
        (ln_c + b.ln()).min(0.0)
    } else {
        f64::NEG_INFINITY
    };
    let ln_sf = if z < kolmogorov::MEDIAN {
        ln_one_minus_exp(ln_cdf)
    } else {
        let sf = s0 - corr * ln_c.exp();
        if sf > 0.0 {
            sf.ln().min(0.0)
        } else {
            f64::NEG_INFINITY
        }
    };
    (ln_cdf, ln_sf)
}

/// 2·P(D_n^+ ≥ d) (Birnbaum–Tingey), as (ln cdf, ln sf); exact for d ≥ ½.
pub fn two_smirnov(n: u64, d: f64) -> (f64, f64) {
    let ls = std::f64::consts::LN_2 + smirnov::ln_sf_bt(n, d);
    (ln_one_minus_exp(ls.min(0.0)), ls.min(0.0))
}

/// The plain limit H(√n·d) used as a finite-n distribution, as (ln cdf, ln sf).
pub fn asymptotic(n: u64, d: f64) -> (f64, f64) {
    let z = (n as f64).sqrt() * d;
    (kolmogorov::ln_cdf(z), kolmogorov::ln_sf(z))
}
