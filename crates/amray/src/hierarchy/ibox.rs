//! Integer index boxes: the half-open cell ranges `[lo, hi)` that describe patches,
//! levels and partition blocks in one level's index space.

use serde::{Deserialize, Serialize};

/// A half-open box of cells `[lo, hi)` in one level's integer index space.
///
/// Boxes are plain values; an empty box (any `hi <= lo`) is allowed and has no cells.
/// Cell counts are computed with checked arithmetic because box corners come from files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct IBox {
    /// Lowest cell index on each axis (inclusive).
    pub lo: [i64; 3],
    /// One past the highest cell index on each axis (exclusive).
    pub hi: [i64; 3],
}

impl IBox {
    /// A box from its inclusive low corner and exclusive high corner.
    pub const fn new(lo: [i64; 3], hi: [i64; 3]) -> IBox {
        IBox { lo, hi }
    }

    /// A box from inclusive corners, as AMReX and Enzo write them.
    pub fn from_inclusive(lo: [i64; 3], hi_inclusive: [i64; 3]) -> IBox {
        IBox {
            lo,
            hi: [
                hi_inclusive[0].saturating_add(1),
                hi_inclusive[1].saturating_add(1),
                hi_inclusive[2].saturating_add(1),
            ],
        }
    }

    /// The inclusive high corner (`hi - 1`), as AMReX writes it.
    pub fn hi_inclusive(&self) -> [i64; 3] {
        [self.hi[0] - 1, self.hi[1] - 1, self.hi[2] - 1]
    }

    /// Cells along each axis (zero for an empty axis).
    pub fn size(&self) -> [i64; 3] {
        [0, 1, 2].map(|a| self.hi[a].saturating_sub(self.lo[a]).max(0))
    }

    /// True when the box holds no cell.
    pub fn is_empty(&self) -> bool {
        (0..3).any(|a| self.hi[a] <= self.lo[a])
    }

    /// Number of cells, or `None` when it does not fit in a `u64`.
    pub fn num_cells(&self) -> Option<u64> {
        let [nx, ny, nz] = self.size();
        (nx as u64).checked_mul(ny as u64)?.checked_mul(nz as u64)
    }

    /// Number of vertices (`(n+1)` per axis), or `None` on overflow.
    pub fn num_vertices(&self) -> Option<u64> {
        if self.is_empty() {
            return Some(0);
        }
        let [nx, ny, nz] = self.size();
        (nx as u64 + 1)
            .checked_mul(ny as u64 + 1)?
            .checked_mul(nz as u64 + 1)
    }

    /// The common part of two boxes (possibly empty).
    pub fn intersect(&self, other: &IBox) -> IBox {
        IBox {
            lo: [0, 1, 2].map(|a| self.lo[a].max(other.lo[a])),
            hi: [0, 1, 2].map(|a| self.hi[a].min(other.hi[a])),
        }
    }

    /// True when the two boxes share at least one cell.
    pub fn intersects(&self, other: &IBox) -> bool {
        !self.intersect(other).is_empty()
    }

    /// True when every cell of `other` is inside `self`.
    pub fn contains_box(&self, other: &IBox) -> bool {
        other.is_empty() || (0..3).all(|a| self.lo[a] <= other.lo[a] && other.hi[a] <= self.hi[a])
    }

    /// True when cell `p` is inside the box.
    pub fn contains(&self, p: [i64; 3]) -> bool {
        (0..3).all(|a| self.lo[a] <= p[a] && p[a] < self.hi[a])
    }

    /// The box in the next finer index space (each cell becomes `ratio` cells per axis).
    pub fn refine(&self, ratio: [i64; 3]) -> IBox {
        IBox {
            lo: [0, 1, 2].map(|a| self.lo[a] * ratio[a]),
            hi: [0, 1, 2].map(|a| self.hi[a] * ratio[a]),
        }
    }

    /// The smallest box in the coarser index space that covers this one.
    pub fn coarsen(&self, ratio: [i64; 3]) -> IBox {
        IBox {
            lo: [0, 1, 2].map(|a| self.lo[a].div_euclid(ratio[a])),
            hi: [0, 1, 2].map(|a| (self.hi[a] + ratio[a] - 1).div_euclid(ratio[a])),
        }
    }

    /// True when both corners are multiples of `ratio`, so coarsening loses nothing.
    pub fn is_coarsenable(&self, ratio: [i64; 3]) -> bool {
        (0..3).all(|a| self.lo[a].rem_euclid(ratio[a]) == 0 && self.hi[a].rem_euclid(ratio[a]) == 0)
    }

    /// The box grown by `n` cells on every side (shrunk for negative `n`).
    pub fn grow(&self, n: i64) -> IBox {
        IBox {
            lo: self.lo.map(|v| v - n),
            hi: self.hi.map(|v| v + n),
        }
    }

    /// Linear index of cell `p` inside this box with x fastest (Fortran order).
    ///
    /// The caller guarantees `self.contains(p)`.
    pub fn linear_index(&self, p: [i64; 3]) -> usize {
        let [nx, ny, _] = self.size();
        let i = p[0] - self.lo[0];
        let j = p[1] - self.lo[1];
        let k = p[2] - self.lo[2];
        (i + nx * (j + ny * k)) as usize
    }

    /// Subtract `other`, returning up to six disjoint boxes that cover `self \ other`.
    pub fn subtract(&self, other: &IBox) -> Vec<IBox> {
        let cut = self.intersect(other);
        if cut.is_empty() {
            return if self.is_empty() { vec![] } else { vec![*self] };
        }
        let mut out = Vec::new();
        let mut rest = *self;
        for a in 0..3 {
            if rest.lo[a] < cut.lo[a] {
                let mut piece = rest;
                piece.hi[a] = cut.lo[a];
                out.push(piece);
                rest.lo[a] = cut.lo[a];
            }
            if cut.hi[a] < rest.hi[a] {
                let mut piece = rest;
                piece.lo[a] = cut.hi[a];
                out.push(piece);
                rest.hi[a] = cut.hi[a];
            }
        }
        out
    }
}

impl std::fmt::Display for IBox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "[{},{},{}]..[{},{},{})",
            self.lo[0], self.lo[1], self.lo[2], self.hi[0], self.hi[1], self.hi[2]
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_overflow() {
        let b = IBox::new([0, 0, 0], [2, 3, 4]);
        assert_eq!(b.num_cells(), Some(24));
        assert_eq!(b.num_vertices(), Some(60));
        let huge = IBox::new([0, 0, 0], [1 << 40, 1 << 40, 1 << 40]);
        assert_eq!(huge.num_cells(), None);
        assert!(IBox::new([0, 0, 0], [0, 3, 4]).is_empty());
    }

    #[test]
    fn refine_coarsen_round_trip() {
        let b = IBox::new([1, -2, 3], [4, 5, 6]);
        let r = [2, 4, 2];
        assert_eq!(b.refine(r).coarsen(r), b);
        assert!(b.refine(r).is_coarsenable(r));
        assert_eq!(
            IBox::new([-3, 0, 0], [3, 1, 1]).coarsen([2, 2, 2]).lo[0],
            -2
        );
    }

    #[test]
    fn subtract_covers_difference_disjointly() {
        let a = IBox::new([0, 0, 0], [6, 6, 6]);
        let b = IBox::new([2, 2, 2], [4, 8, 4]);
        let parts = a.subtract(&b);
        let total: u64 = parts.iter().map(|p| p.num_cells().unwrap()).sum();
        assert_eq!(total, 216 - 2 * 2 * 4);
        for (i, p) in parts.iter().enumerate() {
            assert!(!p.intersects(&b));
            for q in &parts[i + 1..] {
                assert!(!p.intersects(q));
            }
        }
    }

    #[test]
    fn linear_index_is_x_fastest() {
        let b = IBox::new([1, 1, 1], [3, 4, 5]);
        assert_eq!(b.linear_index([1, 1, 1]), 0);
        assert_eq!(b.linear_index([2, 1, 1]), 1);
        assert_eq!(b.linear_index([1, 2, 1]), 2);
        assert_eq!(b.linear_index([1, 1, 2]), 6);
    }
}
