//! A block: a leaf of the partition, a box of unrefined cells of one level inside one patch.

use crate::IBox;

/// A leaf of the partition. Its cells are all in patch `patch` of level `level` and none
/// of them is covered by a finer level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Block {
    /// The level.
    pub level: u32,
    /// The patch index within the level.
    pub patch: u32,
    /// The block's cells, in the level's index space.
    pub bx: IBox,
}
