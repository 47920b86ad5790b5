//! Levels and patches: the boxes of the hierarchy, without their data.
//! A patch is what AMReX calls a box or FAB and Enzo calls a grid.

use super::IBox;

/// One patch (grid, box): a box of cells at one level. Its field data stay with the
/// hierarchy's [`FieldSource`](super::FieldSource) until asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Patch {
    /// The cells this patch covers, in its level's index space.
    pub bx: IBox,
}

/// One refinement level: its index-space domain, spacing and patches.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    pub(super) domain: IBox,
    pub(super) dx: [f64; 3],
    pub(super) ratio_to_next: Option<[i64; 3]>,
    pub(super) patches: Vec<Patch>,
}

impl Level {
    /// The whole domain in this level's index space.
    pub fn domain(&self) -> IBox {
        self.domain
    }

    /// Cell spacing `dx_l` on each axis (physical units).
    pub fn dx(&self) -> [f64; 3] {
        self.dx
    }

    /// Refinement ratio from this level to the next finer one, per axis.
    pub fn ratio_to_next(&self) -> Option<[i64; 3]> {
        self.ratio_to_next
    }

    /// The patches of this level, pairwise disjoint.
    pub fn patches(&self) -> &[Patch] {
        &self.patches
    }

    /// Total cells in this level's patches.
    pub fn num_cells(&self) -> u64 {
        self.patches
            .iter()
            .map(|p| p.bx.num_cells().unwrap_or(0))
            .sum()
    }
}
