//! Where the KS columns of a sampler test live while the points stream by: 8 bytes per
//! marginal per point, 160 MB for the two marginals of 10^7 points, written once in the
//! parallel pass and read once by the KS.
//!
//! Why a store of its own: at that size the cost is the kernel's, not ours. On the 2-core
//! reference machine, two threads writing 160 MB of fresh memory in 4 KiB pages (40 000
//! faults, each zeroing a page, charging it and putting it on a list) took ≈ 95 ms of wall
//! time, and unmapping it ≈ 18 ms more; in 2 MiB transparent huge pages the same writes took
//! 21–48 ms (now and then ≈ 150 ms, when the kernel first compacts memory to find free huge
//! pages) and the unmapping ≈ 1 ms. In `sampler cosine-hemisphere --n 1e7` the system time
//! fell from 0.11–0.15 s to 0.03–0.05 s and the wall time by ≈ 40 ms. So a large column is one anonymous mapping advised for huge
//! pages ([`memmap2`], a well-kept crate with a safe API: this crate has no unsafe code),
//! sized for the points the run expects, and the parallel pass's tasks write their pieces
//! straight into their disjoint ranges of it. A small column, or where mapping fails, is a
//! plain vector; points beyond the expected count go to pieces after it. Either way the
//! values and their order are the same: only where the bytes live changes.

/// Columns below this many bytes are plain vectors (a mapping and its advice cost more than
/// they save below a few huge pages).
const MAPPED_BYTES: usize = 8 << 20;

/// The storage of a column's first part: zero-filled, written by the tasks.
enum Slab {
    /// An anonymous mapping (zero pages until written) advised for huge pages.
    Mapped(memmap2::MmapMut),
    /// A vector (small columns, or where mapping failed).
    Plain(Vec<f64>),
}

impl Slab {
    /// Room for `cap` values: a small column is a vector; a large one a mapping, or, where
    /// the system refuses the mapping, no room at all (every batch then goes to pieces, so a
    /// refused reservation never becomes an allocation that aborts).
    fn new(cap: usize) -> Slab {
        let bytes = cap.saturating_mul(8);
        if bytes < MAPPED_BYTES {
            return Slab::Plain(vec![0.0; cap]);
        }
        match memmap2::MmapMut::map_anon(bytes) {
            Ok(map) if bytemuck::try_cast_slice::<u8, f64>(&map[..]).is_ok() => {
                // The advice is a hint: a kernel without transparent huge pages refuses it
                // and the mapping works in small pages.
                #[cfg(target_os = "linux")]
                let _ = map.advise(memmap2::Advice::HugePage);
                Slab::Mapped(map)
            }
            _ => Slab::Plain(Vec::new()),
        }
    }

    fn values(&self) -> &[f64] {
        match self {
            // A mapping is page-aligned and its length a multiple of 8 (checked in `new`).
            Slab::Mapped(m) => bytemuck::cast_slice(&m[..]),
            Slab::Plain(v) => v,
        }
    }

    fn values_mut(&mut self) -> &mut [f64] {
        match self {
            Slab::Mapped(m) => bytemuck::cast_slice_mut(&mut m[..]),
            Slab::Plain(v) => v,
        }
    }
}

/// One KS column: a first part sized for the expected points, then pieces for any beyond.
pub struct Column {
    slab: Slab,
    /// Values written into the slab.
    filled: usize,
    /// Pieces after the slab's values (once there is one, every later batch goes here too,
    /// so the values stay in point order).
    rest: Vec<Vec<f64>>,
}

impl Column {
    /// A column expecting about `cap` values.
    pub fn with_capacity(cap: usize) -> Column {
        Column {
            slab: Slab::new(cap),
            filled: 0,
            rest: Vec::new(),
        }
    }

    /// Room for the next `count` values, in order, split into pieces of `piece` values (the
    /// last may be shorter) for the tasks to write in parallel; [`Column::commit`] then
    /// records them as written. The room is in the slab when the batch fits, else in new
    /// pieces after it.
    pub fn reserve(&mut self, count: usize, piece: usize) -> Vec<&mut [f64]> {
        let piece = piece.max(1);
        let free = self.slab.values().len() - self.filled;
        if self.rest.is_empty() && count <= free {
            let start = self.filled;
            self.slab.values_mut()[start..start + count]
                .chunks_mut(piece)
                .collect()
        } else {
            let first = self.rest.len();
            let mut left = count;
            while left > 0 {
                let k = left.min(piece);
                self.rest.push(vec![0.0; k]);
                left -= k;
            }
            self.rest[first..].iter_mut().map(|p| &mut p[..]).collect()
        }
    }

    /// Record the `count` values of the last [`Column::reserve`] as written.
    pub fn commit(&mut self, count: usize) {
        if self.rest.is_empty() {
            self.filled += count;
        }
    }

    /// The values written, as consecutive pieces in point order.
    pub fn pieces(&self) -> Vec<&[f64]> {
        let mut out = Vec::with_capacity(1 + self.rest.len());
        if self.filled > 0 {
            out.push(&self.slab.values()[..self.filled]);
        }
        out.extend(self.rest.iter().map(|p| &p[..]));
        out
    }

    /// Values written.
    pub fn len(&self) -> usize {
        self.filled + self.rest.iter().map(Vec::len).sum::<usize>()
    }

    /// Whether nothing was written.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Writes `count` values numbered from `from` through reserve/commit.
    fn write(c: &mut Column, from: usize, count: usize, piece: usize) {
        let mut next = from;
        for p in c.reserve(count, piece) {
            assert!(p.len() <= piece);
            for v in p.iter_mut() {
                *v = next as f64;
                next += 1;
            }
        }
        assert_eq!(next, from + count);
        c.commit(count);
    }

    fn flat(c: &Column) -> Vec<f64> {
        c.pieces().concat()
    }

    /// Values stay in order whether they land in the slab, past it, or both; a batch that
    /// would fit after an overflow still goes after the overflow.
    #[test]
    fn values_keep_their_order_in_and_past_the_slab() {
        for cap in [0usize, 5, 10, 1 << 21] {
            let mut c = Column::with_capacity(cap);
            write(&mut c, 0, 4, 3);
            write(&mut c, 4, 7, 2);
            write(&mut c, 11, 1, 8);
            write(&mut c, 12, 0, 8);
            let want: Vec<f64> = (0..12).map(|i| i as f64).collect();
            assert_eq!(flat(&c), want, "cap {cap}");
            assert_eq!(c.len(), 12);
        }
    }

    /// A large column is a mapping (where the system gives one), zero until written, and
    /// reads back what was written.
    #[test]
    fn a_large_column_is_mapped_and_reads_back() {
        let cap = MAPPED_BYTES / 8 + 3;
        let mut c = Column::with_capacity(cap);
        if cfg!(unix) {
            assert!(matches!(c.slab, Slab::Mapped(_)));
        }
        assert!(c.is_empty());
        write(&mut c, 0, cap, 1 << 13);
        let v = flat(&c);
        assert_eq!(v.len(), cap);
        assert!(v.iter().enumerate().all(|(i, &x)| x == i as f64));
    }
}
