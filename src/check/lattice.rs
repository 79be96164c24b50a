//! The lattice check: the spectral test of a linear congruential generator.
//!
//! **Defect detected**: the t-tuples (u_n, …, u_{n+t−1}) of an LCG lie on a lattice; when
//! its dual has a short vector h, every tuple lies on a few parallel hyperplanes h·u ∈ Z,
//! 1/‖h‖ apart, and regions between them are never visited (RANDU's triples lie on 15
//! planes). With a stride L (tuples of every L-th output, as a sampler that reuses one stream
//! across dimensions sees), the lattice is that of a^L mod m.
//!
//! **Statistic**: ν_t = ‖h‖ of the shortest nonzero dual vector, computed exactly (LLL, then
//! exhaustive enumeration with exact integer norms; `theory::spectral`), for each t in
//! 2..=dims, with Knuth's figure of merit μ_t = π^(t/2)ν_t^t / (Γ(t/2+1)·m) and the normalised
//! merit S_t = ν_t / (γ_t^(1/2) m^(1/t)).
//!
//! **Verdict** (no p-value: the figures are exact): FAIL when some μ_t < 0.01, SUSPECT when
//! some μ_t < 0.1, PASS otherwise. The thresholds are Knuth's (TAOCP vol. 2, 3rd ed., §3.3.4:
//! "μ_t ≥ 0.1 passes … μ_t ≥ 1 is exceptionally good"), with FAIL a decade below his pass line.
//! Knuth's other classic rule, ν_t ≥ 2^(30/t) for 2 ≤ t ≤ 6 (meant for m ≈ 2^30), is
//! reported as a figure.
//!
//! **Not applicable** to generators without LCG structure (skipped with that reason).

use super::api::{Check, CheckInfo, CheckInput, SceneRole, boxed};
use super::params::CheckParams;
use crate::generator::draw::StreamNeed;
use crate::outcome::{Outcome, Statistic, Verdict};
use crate::theory::spectral;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// μ_t below this fails.
pub const MU_FAIL: f64 = 0.01;
/// μ_t below this is suspect (Knuth's pass line).
pub const MU_SUSPECT: f64 = spectral::KNUTH_MU_PASS;

/// The checks of this module.
pub const CATALOG: &[CheckInfo] = &[CheckInfo {
    id: "lattice",
    description: "spectral test of an LCG: exact shortest dual vectors ν_t, hyperplane spacing, \
                  Knuth's μ_t and S_t for t = 2..dims (skipped for non-LCGs)",
    params: "dims=T (2..24, default 8), stride=L (tuples of every L-th output, default 1)",
    build: |p| boxed(LatticeCheck::from_params(p)),
    scene: SceneRole::Planned,
}];

/// The spectral-test check.
#[derive(Debug, Clone)]
pub struct LatticeCheck {
    /// Largest dimension.
    pub dims: usize,
    /// Stride between the outputs of a tuple.
    pub stride: u64,
}

impl LatticeCheck {
    /// From `dims=T,stride=L`.
    pub fn from_params(p: &CheckParams) -> Result<Self> {
        let dims = p.u64_or("dims", spectral::DEFAULT_MAX_DIM as u64)?;
        let stride = p.u64_or("stride", 1)?;
        p.finish()?;
        if !(2..=spectral::MAX_DIM as u64).contains(&dims) {
            return Err(Error::invalid(
                "check lattice: dims",
                format!("must be in 2..={}, got {dims}", spectral::MAX_DIM),
            ));
        }
        if stride == 0 {
            return Err(Error::invalid(
                "check lattice: stride",
                "must be at least 1 (1 = consecutive outputs)",
            ));
        }
        Ok(LatticeCheck {
            dims: dims as usize,
            stride,
        })
    }
}

/// The verdict rule of the lattice check, from a spectral report.
pub fn judge(r: &spectral::SpectralReport) -> (Verdict, Vec<String>) {
    let mut verdict = Verdict::Pass;
    let mut notes = Vec::new();
    for d in &r.dims {
        if d.mu < MU_FAIL {
            verdict = Verdict::Fail;
        } else if d.mu < MU_SUSPECT && verdict == Verdict::Pass {
            verdict = Verdict::Suspect;
        }
        if d.mu < MU_SUSPECT {
            notes.push(format!(
                "t = {}: μ = {:.3e} < {MU_SUSPECT}; the tuples lie on {} hyperplanes {:.3e} apart (normal {:?})",
                d.t, d.mu, d.hyperplanes, d.spacing, d.shortest
            ));
        }
    }
    (verdict, notes)
}

impl Check for LatticeCheck {
    fn id(&self) -> &'static str {
        "lattice"
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut m = BTreeMap::new();
        m.insert("dims".into(), serde_json::json!(self.dims));
        m.insert("stride".into(), serde_json::json!(self.stride));
        m
    }

    fn stream(&self) -> StreamNeed {
        StreamNeed::RunSeed
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let Some(p) = input.generator.lcg_params() else {
            return Ok(Outcome::skipped(
                "not applicable: the spectral test needs LCG structure (m, a, c)",
            ));
        };
        let r = spectral::spectral_test(p.m, p.a as u128, self.stride, self.dims)?;
        let (verdict, notes) = judge(&r);
        let mut o = Outcome::new(verdict);
        o.notes = notes;
        o.statistic = Some(Statistic {
            name: "M_T".into(),
            value: r.min_s,
        });
        let worst = r
            .dims
            .iter()
            .min_by(|a, b| a.mu.total_cmp(&b.mu))
            .map(|d| (d.t, d.mu));
        Ok(o.figure("spectral", &r)
            .figure("min_mu", worst.map(|w| w.1))
            .figure("worst_t", worst.map(|w| w.0)))
    }
}
