//! Printed tables: the classic table of the Kolmogorov distribution H(x) with its critical
//! values, and exact finite-n critical values of the two-sided D_n.
//!
//! Each table is plain data (Serialize, so JSON comes from serde) with `to_text` (the
//! printed layout) and `to_csv`; the numbers come from [`crate::stats::kolmogorov`] and
//! [`crate::stats::ks`] and carry their accuracy (~1e-15 and ~1e-12 relative).

use crate::stats::{kolmogorov, ks};
use crate::{Error, Result};
use serde::Serialize;
use std::fmt::Write;

/// The significance levels of the classic table.
pub const CLASSIC_ALPHAS: [f64; 4] = [0.10, 0.05, 0.01, 0.001];

/// One row of the table of H(x).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct KolmogorovRow {
    /// x = √n·D_n.
    pub x: f64,
    /// H(x) = P(√n·D_n ≤ x) in the limit.
    pub cdf: f64,
    /// 1 − H(x).
    pub sf: f64,
}

/// A critical value: the x with 1 − H(x) = alpha.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct CriticalValue {
    /// Significance level.
    pub alpha: f64,
    /// Critical value of √n·D_n.
    pub x: f64,
}

/// What `rngharness table --format json` writes after the envelope: one of the tables, as
/// it is (the variant is told by its fields).
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum Table {
    /// `table kolmogorov`.
    Kolmogorov(KolmogorovTable),
    /// `table ks-critical`.
    KsCritical(KsCriticalTable),
}

/// H(x) for x = 0.20, 0.21, …, 3.00 and the critical values at [`CLASSIC_ALPHAS`].
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct KolmogorovTable {
    /// 281 rows, x from 0.20 to 3.00 in steps of 0.01 (x = i/100 exactly rounded).
    pub rows: Vec<KolmogorovRow>,
    /// 1.2238 (α = 0.10), 1.3581 (0.05), 1.6276 (0.01), 1.9495 (0.001).
    pub critical: Vec<CriticalValue>,
}

/// The classic table of the Kolmogorov distribution.
pub fn kolmogorov_table() -> KolmogorovTable {
    let rows = (20..=300)
        .map(|i| {
            let x = i as f64 / 100.0;
            KolmogorovRow {
                x,
                cdf: kolmogorov::cdf(x),
                sf: kolmogorov::sf(x),
            }
        })
        .collect();
    let critical = CLASSIC_ALPHAS
        .iter()
        .map(|&alpha| CriticalValue {
            alpha,
            x: kolmogorov::quantile_sf(alpha).expect("alpha in (0, 1)"),
        })
        .collect();
    KolmogorovTable { rows, critical }
}

impl KolmogorovTable {
    /// The printed table: rows x = 0.2 … 3.0 by tenths, columns the hundredths, entries
    /// H(x) to 6 decimals; then the critical values to 4 decimals.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "Kolmogorov distribution H(x) = lim P(sqrt(n) D_n <= x)");
        let _ = write!(s, "  x  ");
        for c in 0..10 {
            let _ = write!(s, "    0.0{c}");
        }
        s.push('\n');
        for (i, chunk) in self.rows.chunks(10).enumerate() {
            let _ = write!(s, "{:.1}  ", 0.2 + 0.1 * i as f64);
            for r in chunk {
                let _ = write!(s, " {:.6}", r.cdf);
            }
            s.push('\n');
        }
        let _ = writeln!(s, "\nCritical values x_alpha with 1 - H(x_alpha) = alpha:");
        for c in &self.critical {
            let _ = writeln!(s, "  alpha = {:<6} x = {:.4}", c.alpha, c.x);
        }
        s
    }

    /// CSV with a header: `x,cdf,sf` for every row, then `alpha,critical_x` rows.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("x,cdf,sf\n");
        for r in &self.rows {
            let _ = writeln!(s, "{:.2},{:e},{:e}", r.x, r.cdf, r.sf);
        }
        s.push_str("\nalpha,critical_x\n");
        for c in &self.critical {
            let _ = writeln!(s, "{},{}", c.alpha, c.x);
        }
        s
    }
}

/// The exact two-sided critical value of D_n at level `alpha`: the d with
/// P(D_n ≥ d) = alpha, by regula falsi (Illinois) on ln P(D_n ≥ d) bracketed in
/// (1/(2n), 1], converged to a few ulp of d. Errors for n = 0 or alpha outside (0, 1).
pub fn ks_critical_value(n: u64, alpha: f64) -> Result<f64> {
    if n == 0 {
        return Err(Error::invalid(
            "ks critical value: n",
            "must be at least 1, got 0",
        ));
    }
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(Error::invalid(
            "ks critical value: alpha",
            format!("must be in (0, 1), got {alpha}"),
        ));
    }
    let target = alpha.ln();
    let f = |d: f64| -> Result<f64> { Ok(ks::ln_sf(n, d)? - target) };
    // f decreases from 0 − ln α > 0 at d = 1/(2n) to −∞ at d = 1.
    let mut lo = 0.5 / n as f64;
    let mut hi = 1.0f64;
    let mut flo = f(lo)?;
    // Keep hi where ln sf is finite so the secant is usable.
    let mut fhi = f(hi)?;
    while !fhi.is_finite() {
        hi = 0.5 * (lo + hi) + 0.5 * (hi - lo) * 0.999;
        fhi = f(hi)?;
        if hi - lo < 1e-15 {
            break;
        }
    }
    let mut side = 0i32;
    for _ in 0..200 {
        let mut x = (lo * fhi - hi * flo) / (fhi - flo);
        if !(x > lo && x < hi) {
            x = 0.5 * (lo + hi);
        }
        let fx = f(x)?;
        if fx == 0.0 || (hi - lo) <= 4.0 * f64::EPSILON * hi {
            return Ok(x);
        }
        if fx > 0.0 {
            lo = x;
            flo = fx;
            if side == 1 {
                fhi *= 0.5;
            }
            side = 1;
        } else {
            hi = x;
            fhi = fx;
            if side == -1 {
                flo *= 0.5;
            }
            side = -1;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Exact two-sided critical values of D_n, one row per n, one column per alpha.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct KsCriticalTable {
    /// The significance levels (columns).
    pub alphas: Vec<f64>,
    /// The sample sizes (rows).
    pub ns: Vec<u64>,
    /// `values[i][j]` = critical value for `ns[i]`, `alphas[j]`.
    pub values: Vec<Vec<f64>>,
}

/// The table of [`ks_critical_value`] for every n in `ns` and alpha in `alphas`.
pub fn ks_critical_table(ns: &[u64], alphas: &[f64]) -> Result<KsCriticalTable> {
    let values = ns
        .iter()
        .map(|&n| alphas.iter().map(|&a| ks_critical_value(n, a)).collect())
        .collect::<Result<Vec<Vec<f64>>>>()?;
    Ok(KsCriticalTable {
        alphas: alphas.to_vec(),
        ns: ns.to_vec(),
        values,
    })
}

impl KsCriticalTable {
    /// The printed table, values to 6 decimals.
    pub fn to_text(&self) -> String {
        let mut s = String::from("Exact critical values of D_n: P(D_n >= d) = alpha\n    n");
        for a in &self.alphas {
            let _ = write!(s, " {:>10}", format!("a={a}"));
        }
        s.push('\n');
        for (n, row) in self.ns.iter().zip(&self.values) {
            let _ = write!(s, "{n:>5}");
            for v in row {
                let _ = write!(s, " {v:>10.6}");
            }
            s.push('\n');
        }
        s
    }

    /// CSV: `n,d_alpha…` with full precision.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("n");
        for a in &self.alphas {
            let _ = write!(s, ",d_alpha{a}");
        }
        s.push('\n');
        for (n, row) in self.ns.iter().zip(&self.values) {
            let _ = write!(s, "{n}");
            for v in row {
                let _ = write!(s, ",{v}");
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classic_critical_values() {
        // The classic 4-decimal values (issue 3; kolmogorov_asymptotic_quantiles.csv).
        let t = kolmogorov_table();
        let want = [1.2238, 1.3581, 1.6276, 1.9495];
        for (c, w) in t.critical.iter().zip(want) {
            assert!((c.x - w).abs() < 5e-5, "{} vs {w}", c.x);
        }
        assert_eq!(t.rows.len(), 281);
        assert!(t.to_text().contains("1.3581"));
        assert!(t.to_csv().starts_with("x,cdf,sf\n0.20,"));
    }

    #[test]
    fn n_one_critical_value() {
        // n = 1: P(D_1 ≥ d) = 2(1 − d) = alpha → d = 1 − alpha/2.
        let d = ks_critical_value(1, 0.05).unwrap();
        assert!((d - 0.975).abs() < 1e-15);
        assert!(ks_critical_value(0, 0.05).is_err());
        assert!(ks_critical_value(5, 1.0).is_err());
    }
}
