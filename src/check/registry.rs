//! The check registry: every check's row ([`CheckInfo`]: id, description, parameters,
//! constructor), in catalog order, and building a check by id.
//!
//! The rows live beside their checks (each module's `CATALOG`); this module only puts the
//! families in order. The order is that of `rngharness list` and of unknown-id error messages.

use super::api::{Check, CheckInfo};
use super::params::CheckParams;
use super::{
    autocorrelation, birthday64, chi_square, classic, close_pairs, collision, cycle, dft, fpf,
    gap16, hwd, interstream, ks, lattice, linear, period, random_walk, runs, sampler, serial,
    streamed, sum_collector, weight_distribution,
};
use crate::{Error, Result};

/// Every family's rows, in catalog order.
const FAMILIES: &[&[CheckInfo]] = &[
    period::CATALOG,
    cycle::CATALOG,
    lattice::CATALOG,
    ks::CATALOG,
    chi_square::CATALOG,
    serial::CATALOG,
    classic::CATALOG,
    collision::CATALOG,
    birthday64::CATALOG,
    linear::CATALOG,
    hwd::CATALOG,
    runs::CATALOG,
    autocorrelation::CATALOG,
    weight_distribution::CATALOG,
    random_walk::CATALOG,
    sum_collector::CATALOG,
    gap16::CATALOG,
    fpf::CATALOG,
    dft::CATALOG,
    close_pairs::CATALOG,
    streamed::CATALOG,
    interstream::CATALOG,
    sampler::CATALOG,
];

/// Every check's row, in catalog order.
pub fn catalog() -> Vec<CheckInfo> {
    FAMILIES.iter().flat_map(|f| f.iter().copied()).collect()
}

/// The row of check `id`, if there is one.
pub fn info(id: &str) -> Option<CheckInfo> {
    FAMILIES
        .iter()
        .flat_map(|f| f.iter())
        .find(|c| c.id == id)
        .copied()
}

/// Build a check from its id and parameters; an unknown id is an error listing the known ones.
pub fn build(id: &str, params: &CheckParams) -> Result<Box<dyn Check>> {
    match info(id) {
        Some(row) => {
            let view = params.view()?;
            let check = (row.build)(params)?;
            Ok(match view {
                Some(view) => Box::new(super::viewed::Viewed { view, inner: check }),
                None => check,
            })
        }
        None => Err(Error::unknown("check", id, catalog().iter().map(|c| c.id))),
    }
}
