//! [`Tally`]: the additive part of a check's result — counts that are sums over the data, so
//! that two tallies of disjoint stretches of one stream add up to the tally of the whole
//! stretch, exactly (integers, no rounding).
//!
//! A sharded run (`run --shard i/N`) writes one per additive check and shard; `merge` adds
//! the shards' tallies and has the check judge the sum once, so the merged p-value is the
//! one a single process reading all the data computes, bit for bit. The record is meant for
//! any partial state of an additive check — a progressive run's checkpoint holds the same
//! record. What the counts mean (the cells' law, the degrees of freedom) is the check's:
//! the check named by the report row's id and parameters rebuilds the p-value from them
//! ([`crate::check::Check::judge`]), so the record holds counts only, never a derived figure.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Counts that are sums over the data.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Tally {
    /// Units counted: tuples, hands, groups, matrices or values, as the check defines them.
    pub units: u64,
    /// Words of the check's stream read to count them.
    pub words: u64,
    /// The cell counts, in the check's cell order (their number is fixed by its parameters).
    pub cells: Vec<u64>,
    /// Other additive counts by name (e.g. `groups_with_ties`).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub extra: BTreeMap<String, u64>,
}

impl Tally {
    /// An empty tally of `cells` cells.
    pub fn new(cells: usize) -> Self {
        Tally {
            cells: vec![0; cells],
            ..Default::default()
        }
    }

    /// Add `other` to this tally. Errors (with both sizes) when the cell counts differ — the
    /// two do not count the same cells — or a sum overflows 64 bits.
    pub fn add(&mut self, other: &Tally) -> Result<(), String> {
        if self.cells.len() != other.cells.len() {
            return Err(format!(
                "{} cells against {}: the tallies do not count the same cells",
                self.cells.len(),
                other.cells.len()
            ));
        }
        if self.extra.keys().ne(other.extra.keys()) {
            return Err("the tallies do not hold the same named counts".to_string());
        }
        let overflow = || "a count overflows 2^64".to_string();
        self.units = self.units.checked_add(other.units).ok_or_else(overflow)?;
        self.words = self.words.checked_add(other.words).ok_or_else(overflow)?;
        for (a, b) in self.cells.iter_mut().zip(&other.cells) {
            *a = a.checked_add(*b).ok_or_else(overflow)?;
        }
        for (k, v) in &other.extra {
            let a = self.extra.get_mut(k).expect("same keys");
            *a = a.checked_add(*v).ok_or_else(overflow)?;
        }
        Ok(())
    }

    /// The sum of `tallies` (at least one), or the first disagreement.
    pub fn sum<'a>(tallies: impl IntoIterator<Item = &'a Tally>) -> Result<Tally, String> {
        let mut it = tallies.into_iter();
        let mut total = it.next().ok_or("no tallies to add")?.clone();
        for t in it {
            total.add(t)?;
        }
        Ok(total)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(units: u64, cells: &[u64]) -> Tally {
        Tally {
            units,
            words: 2 * units,
            cells: cells.to_vec(),
            extra: BTreeMap::from([("ties".to_string(), units / 2)]),
        }
    }

    #[test]
    fn sums_are_exact_and_mismatches_refused() {
        let s = Tally::sum([&t(3, &[1, 2]), &t(5, &[4, 1])]).unwrap();
        assert_eq!(s.units, 8);
        assert_eq!(s.words, 16);
        assert_eq!(s.cells, vec![5, 3]);
        assert_eq!(s.extra["ties"], 3);
        assert!(
            t(1, &[1])
                .add(&t(1, &[1, 0]))
                .unwrap_err()
                .contains("1 cells against 2")
        );
        assert!(t(1, &[u64::MAX]).add(&t(1, &[1])).is_err());
        assert!(Tally::sum([]).is_err());
    }
}
