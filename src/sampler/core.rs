//! The [`Sampler`] trait: a warp together with what it claims (its pdf, domain and marginal
//! CDFs), and the small types its methods speak in. Kept apart from the built-ins and their
//! registry so that the warps and the registry both depend on it, and it on neither.

use super::domain::{Domain, Point};
use serde::Serialize;

/// One marginal a sampler knows the exact CDF of.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MarginalInfo {
    /// The variable, e.g. `cos θ`.
    pub name: String,
    /// Its CDF, e.g. `F(cos θ) = cos²θ`.
    pub cdf: String,
}

impl MarginalInfo {
    /// A marginal named `name` with CDF `cdf` (both for reports).
    pub fn new(name: impl Into<String>, cdf: impl Into<String>) -> Self {
        MarginalInfo {
            name: name.into(),
            cdf: cdf.into(),
        }
    }
}

/// Whether a built-in is a correct warp or a deliberately wrong control.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A correct warp: its samples follow its pdf.
    Warp,
    /// A known-bad control: its samples do not follow the pdf it claims.
    Control,
}

/// A Monte Carlo warp: uniforms in, points out, with the pdf and marginal CDFs it claims.
///
/// The batch methods have default implementations that call the per-point ones; since a
/// default method is compiled for each implementing type, one dynamic call per batch is all
/// a `Box<dyn Sampler>` costs.
pub trait Sampler: Send + Sync {
    /// The canonical spec (`phong:exponent=20`).
    fn name(&self) -> String;

    /// Warp or control.
    fn kind(&self) -> Kind {
        Kind::Warp
    }

    /// Uniforms consumed per point.
    fn dimension(&self) -> usize {
        2
    }

    /// The domain and its measure.
    fn domain(&self) -> Domain;

    /// The point for `u` (length [`Sampler::dimension`], values in [0, 1)).
    fn sample(&self, u: &[f64]) -> Point;

    /// Whether the sampler returns a weight with each point, as a renderer's BSDF sampling
    /// does (w = f·|cos θ|/pdf; checked by [`super::weight`] against [`Sampler::f_value`]).
    fn weighted(&self) -> bool {
        false
    }

    /// The point for `u` and the weight returned with it ([`Sampler::weighted`] samplers;
    /// the default's weight is NaN and is never judged).
    fn sample_weighted(&self, u: &[f64]) -> (Point, f64) {
        (self.sample(u), f64::NAN)
    }

    /// The f (a BSDF's value for the sampler's fixed outgoing direction) whose
    /// f·|cos θ|/pdf the weight at `p` must be, when the sampler knows it.
    fn f_value(&self, _p: &Point) -> Option<f64> {
        None
    }

    /// What [`Sampler::f_value`] is, for reports.
    fn describe_f(&self) -> String {
        String::new()
    }

    /// The claimed pdf at `p` with respect to the domain's measure (0 outside its support).
    fn pdf(&self, p: &Point) -> f64;

    /// J·∫∫ pdf over the chart rectangle [a0, a1] × [b0, b1], when the law knows it exactly
    /// (a tabulated pdf, whose discontinuities adaptive quadrature would resolve poorly);
    /// `None`: the chi-square integrates the pdf numerically.
    fn chart_probability(&self, _a: (f64, f64), _b: (f64, f64)) -> Option<f64> {
        None
    }

    /// The pdf's integral over the domain and a bound on its error, when known without
    /// quadrature (with [`Sampler::chart_probability`]).
    fn exact_normalization(&self) -> Option<(f64, f64)> {
        None
    }

    /// The marginals whose exact CDFs are known, in the order [`Sampler::pit`] writes them.
    fn marginals(&self) -> Vec<MarginalInfo>;

    /// The probability integral transform of each marginal at `p`: F_i(x_i(p)) in [0, 1],
    /// written to `out` (length = number of marginals).
    fn pit(&self, p: &Point, out: &mut [f64]);

    /// [`Sampler::pit`] given the point's azimuth fraction φ/2π = `az`, already computed
    /// (by the chi-square's chart, on spheres and the disk): a warp whose second marginal is
    /// that very azimuth overrides this to skip its own atan2 (same values bit for bit);
    /// the default ignores `az`.
    fn pit_given_azimuth(&self, p: &Point, _az: f64, out: &mut [f64]) {
        self.pit(p, out)
    }

    /// The quantile of marginal `i` (its variable's value where F_i = q), for plots; `None`
    /// when unknown (plots are then drawn against F_i itself).
    fn marginal_quantile(&self, _i: usize, _q: f64) -> Option<f64> {
        None
    }

    /// The uniforms that give `p`, where the warp has an inverse.
    fn inverse(&self, _p: &Point) -> Option<Vec<f64>> {
        None
    }

    /// Warp a batch: `u` holds `out.len()` consecutive groups of [`Sampler::dimension`]
    /// uniforms.
    fn sample_batch(&self, u: &[f64], out: &mut [Point]) {
        crate::cpu::vectorized(SampleLoop { s: self, u, out });
    }

    /// The PIT values of a batch written in place: `cols[i][k]` = marginal i of point k,
    /// given each point's azimuth fraction `az[k]` when known ([`Sampler::pit_given_azimuth`];
    /// `None`: [`Sampler::pit`]). One dynamic call per batch, the per-point methods inlined.
    fn pit_into(&self, pts: &[Point], az: Option<&[f64]>, cols: &mut [&mut [f64]]) {
        crate::cpu::vectorized(PitLoop {
            s: self,
            pts,
            az,
            cols,
        });
    }

    /// The PIT values of a batch: `cols[i][k]` gets marginal i of point k (each column is
    /// extended by `pts.len()` values).
    fn pit_batch(&self, pts: &[Point], cols: &mut [Vec<f64>]) {
        let m = cols.len();
        let mut buf = [0.0f64; 8];
        for p in pts {
            self.pit(p, &mut buf[..m]);
            for (c, &v) in cols.iter_mut().zip(&buf[..m]) {
                c.push(v);
            }
        }
    }
}

/// [`Sampler::sample_batch`]'s loop, compiled for the CPU ([`crate::cpu::vectorized`]).
struct SampleLoop<'a, T: ?Sized> {
    s: &'a T,
    u: &'a [f64],
    out: &'a mut [Point],
}

impl<T: Sampler + ?Sized> pulp::WithSimd for SampleLoop<'_, T> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        sample_loop(self.s, self.u, self.out)
    }
}

/// [`Sampler::sample_batch`]'s loop.
#[inline(always)]
fn sample_loop<T: Sampler + ?Sized>(s: &T, u: &[f64], out: &mut [Point]) {
    let d = s.dimension();
    for (o, chunk) in out.iter_mut().zip(u.chunks_exact(d)) {
        *o = s.sample(chunk);
    }
}

/// [`Sampler::pit_into`]'s loop, compiled for the CPU ([`crate::cpu::vectorized`]).
struct PitLoop<'a, 'b, T: ?Sized> {
    s: &'a T,
    pts: &'a [Point],
    az: Option<&'a [f64]>,
    cols: &'a mut [&'b mut [f64]],
}

impl<T: Sampler + ?Sized> pulp::WithSimd for PitLoop<'_, '_, T> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        pit_loop(self.s, self.pts, self.az, self.cols)
    }
}

/// [`Sampler::pit_into`]'s loop.
#[inline(always)]
fn pit_loop<T: Sampler + ?Sized>(
    s: &T,
    pts: &[Point],
    az: Option<&[f64]>,
    cols: &mut [&mut [f64]],
) {
    let m = cols.len();
    let mut buf = [0.0f64; 8];
    match az {
        Some(az) => {
            for (k, (p, &a)) in pts.iter().zip(az).enumerate() {
                s.pit_given_azimuth(p, a, &mut buf[..m]);
                for (c, &v) in cols.iter_mut().zip(&buf[..m]) {
                    c[k] = v;
                }
            }
        }
        None => {
            for (k, p) in pts.iter().enumerate() {
                s.pit(p, &mut buf[..m]);
                for (c, &v) in cols.iter_mut().zip(&buf[..m]) {
                    c[k] = v;
                }
            }
        }
    }
}

impl std::fmt::Debug for dyn Sampler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Sampler({})", self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniforms in [0, 1) from SplitMix64, with the edges 0 and 1 − 2^−53 first.
    fn uniforms(n: usize) -> Vec<f64> {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut u = vec![0.0, 1.0 - f64::EPSILON / 2.0, 0.5, 0.25];
        while u.len() < n {
            x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            u.push(((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64);
        }
        u
    }

    /// The batch methods run their loops through `crate::cpu::vectorized` (AVX2 and FMA
    /// where the CPU has them); called directly from here the same loops are compiled for
    /// the baseline target. Every built-in's points and PIT values agree bit for bit.
    #[test]
    fn wide_batches_match_the_baseline_bit_for_bit() {
        for info in crate::sampler::registry::SAMPLERS {
            let s = crate::sampler::build(info.name).expect("a built-in builds");
            let d = s.dimension().max(1);
            let n = 3001;
            let u = uniforms(n * d);
            let (mut wide, mut base) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
            s.sample_batch(&u, &mut wide);
            sample_loop(s.as_ref(), &u, &mut base);
            let bits =
                |p: &[Point]| -> Vec<u64> { p.iter().flat_map(|q| q.map(f64::to_bits)).collect() };
            assert_eq!(bits(&wide), bits(&base), "{}: points", info.name);
            let m = s.marginals().len();
            if m == 0 {
                continue;
            }
            let az: Vec<f64> = wide
                .iter()
                .map(super::super::domain::azimuth_fraction)
                .collect();
            for known in [None, Some(&az[..])] {
                let mut a = vec![vec![0.0; n]; m];
                let mut b = vec![vec![0.0; n]; m];
                {
                    let mut sa: Vec<&mut [f64]> = a.iter_mut().map(|c| &mut c[..]).collect();
                    s.pit_into(&wide, known, &mut sa);
                    let mut sb: Vec<&mut [f64]> = b.iter_mut().map(|c| &mut c[..]).collect();
                    pit_loop(s.as_ref(), &wide, known, &mut sb);
                }
                let flat = |c: &[Vec<f64>]| -> Vec<u64> {
                    c.iter().flatten().map(|v| v.to_bits()).collect()
                };
                assert_eq!(flat(&a), flat(&b), "{}: PIT values", info.name);
            }
        }
    }
}
