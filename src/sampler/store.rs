//! Where the sampler test's large per-point arrays live: the KS columns while the points
//! stream by (8 bytes per marginal per point, 160 MB for the two marginals of 10^7 points,
//! written once in the parallel pass and read once by the KS), and the points read from a
//! sample file (24 bytes a point, 240 MB for 10^7).
//!
//! Why a store of its own: at that size the cost is the kernel's, not ours. On the 2-core
//! reference machine, two threads writing 160 MB of fresh memory in 4 KiB pages (40 000
//! faults, each zeroing a page, charging it and putting it on a list) took ≈ 95 ms of wall
//! time, and unmapping it ≈ 18 ms more; in 2 MiB transparent huge pages the same writes took
//! 21–48 ms (now and then ≈ 150 ms, when the kernel first compacts memory to find free huge
//! pages) and the unmapping ≈ 1 ms. In `sampler cosine-hemisphere --n 1e7` the system time
//! fell from 0.11–0.15 s to 0.03–0.05 s and the wall time by ≈ 40 ms. So a large array is one
//! anonymous mapping advised for huge pages ([`memmap2`], a well-kept crate with a safe API:
//! this crate has no unsafe code), seen as its element type through `bytemuck`'s checked
//! cast. A small array, or where mapping fails, is a plain vector. Either way the values and
//! their order are the same: only where the bytes live changes.

/// Columns below this many bytes are plain vectors (a mapping and its advice cost more than
/// they save below a few huge pages).
const MAPPED_BYTES: usize = 8 << 20;

/// Zero-filled room for `T`s: a mapping when large, else a vector.
enum Slab<T> {
    /// An anonymous mapping (zero pages until written) advised for huge pages.
    Mapped(memmap2::MmapMut),
    /// A vector (small arrays, or where mapping failed).
    Plain(Vec<T>),
}

impl<T: bytemuck::Pod> Slab<T> {
    /// Room for `cap` values: a small array is a vector; a large one a mapping, or, where
    /// the system refuses the mapping, no room at all (the caller then grows as it goes, so
    /// a refused reservation never becomes an allocation that aborts).
    fn new(cap: usize) -> Slab<T> {
        let bytes = cap.saturating_mul(std::mem::size_of::<T>());
        if bytes < MAPPED_BYTES {
            return Slab::Plain(vec![T::zeroed(); cap]);
        }
        match memmap2::MmapMut::map_anon(bytes) {
            Ok(map) if bytemuck::try_cast_slice::<u8, T>(&map[..]).is_ok() => {
                // The advice is a hint: a kernel without transparent huge pages refuses it
                // and the mapping works in small pages.
                #[cfg(target_os = "linux")]
                let _ = map.advise(memmap2::Advice::HugePage);
                Slab::Mapped(map)
            }
            _ => Slab::Plain(Vec::new()),
        }
    }

    fn values(&self) -> &[T] {
        match self {
            // A mapping is page-aligned and its length a multiple of T's (checked in `new`).
            Slab::Mapped(m) => bytemuck::cast_slice(&m[..]),
            Slab::Plain(v) => v,
        }
    }

    fn values_mut(&mut self) -> &mut [T] {
        match self {
            Slab::Mapped(m) => bytemuck::cast_slice_mut(&mut m[..]),
            Slab::Plain(v) => v,
        }
    }
}

/// One KS column: a first part sized for the expected points, then pieces for any beyond.
pub struct Column {
    slab: Slab<f64>,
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

/// A point of a sample file (the sampler's `Point`; this module holds no other module's
/// types, so it names the array itself).
type Point = [f64; 3];

/// A growable array of points in a [`Slab`]: a sample file's points, appended in order as
/// its blocks are parsed. Reads as a slice (`Deref`); grows by doubling (copying) when an
/// append finds it full, as a vector does.
pub struct Points {
    slab: Slab<Point>,
    len: usize,
}

impl Points {
    /// No points, no room.
    pub fn new() -> Points {
        Points {
            slab: Slab::Plain(Vec::new()),
            len: 0,
        }
    }

    /// No points, room for about `cap`.
    pub fn with_capacity(cap: usize) -> Points {
        Points {
            slab: Slab::new(cap),
            len: 0,
        }
    }

    /// `n` points at the origin (to be overwritten in place).
    pub fn zeroed(n: usize) -> Points {
        let mut p = Points::with_capacity(n);
        p.reserve(n);
        p.len = n;
        p
    }

    /// Points that fit without growing.
    pub fn capacity(&self) -> usize {
        self.slab.values().len()
    }

    /// Room for `additional` more points: a store of twice the room (or what is needed, if
    /// more) with the points copied, when they do not fit.
    pub fn reserve(&mut self, additional: usize) {
        let need = self.len.saturating_add(additional);
        if need <= self.capacity() {
            return;
        }
        let cap = need.max(self.capacity().saturating_mul(2));
        let mut slab = Slab::new(cap);
        if slab.values().len() < need {
            // A refused mapping: a vector, as the points' store was before.
            slab = Slab::Plain(vec![[0.0; 3]; cap]);
        }
        slab.values_mut()[..self.len].copy_from_slice(&self.slab.values()[..self.len]);
        self.slab = slab;
    }

    /// Append a point.
    #[inline]
    pub fn push(&mut self, p: Point) {
        if self.len == self.capacity() {
            self.reserve(1);
        }
        let at = self.len;
        self.slab.values_mut()[at] = p;
        self.len += 1;
    }

    /// Append points, in order.
    pub fn extend_from_slice(&mut self, ps: &[Point]) {
        self.reserve(ps.len());
        let at = self.len;
        self.slab.values_mut()[at..at + ps.len()].copy_from_slice(ps);
        self.len += ps.len();
    }

    /// Drop every point, keeping the room.
    pub fn clear(&mut self) {
        self.len = 0;
    }
}

impl Default for Points {
    fn default() -> Self {
        Points::new()
    }
}

impl std::ops::Deref for Points {
    type Target = [Point];
    fn deref(&self) -> &[Point] {
        &self.slab.values()[..self.len]
    }
}

impl std::ops::DerefMut for Points {
    fn deref_mut(&mut self) -> &mut [Point] {
        let len = self.len;
        &mut self.slab.values_mut()[..len]
    }
}

impl Clone for Points {
    fn clone(&self) -> Self {
        let mut p = Points::with_capacity(self.len);
        p.extend_from_slice(self);
        p
    }
}

impl std::fmt::Debug for Points {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

impl PartialEq for Points {
    fn eq(&self, other: &Self) -> bool {
        self[..] == other[..]
    }
}

impl From<Vec<Point>> for Points {
    fn from(v: Vec<Point>) -> Self {
        let mut p = Points::with_capacity(v.len());
        p.extend_from_slice(&v);
        p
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

    /// Points appended one by one and in slices read back in order, across growth from no
    /// room, from a small vector into a mapping, and from a zeroed store.
    #[test]
    fn points_grow_and_keep_their_order() {
        let pt = |i: usize| [i as f64, -(i as f64), 0.5];
        let big = MAPPED_BYTES / 24 + 5;
        for start in [0usize, 3, big] {
            let mut p = Points::with_capacity(start);
            let mut want = Vec::new();
            for i in 0..10 {
                p.push(pt(i));
                want.push(pt(i));
            }
            let more: Vec<Point> = (10..big + 20).map(pt).collect();
            p.extend_from_slice(&more);
            want.extend_from_slice(&more);
            assert_eq!(&p[..], &want[..], "start {start}");
            assert!(p.capacity() >= p.len());
            let q = p.clone();
            assert_eq!(q, p);
            p.clear();
            assert!(p.is_empty());
        }
        let mut z = Points::zeroed(big);
        assert_eq!(z.len(), big);
        assert!(z.iter().all(|q| *q == [0.0; 3]));
        z[7] = pt(7);
        assert_eq!(z[7], pt(7));
        assert_eq!(Points::from(vec![pt(1), pt(2)])[..], [pt(1), pt(2)]);
    }
}
