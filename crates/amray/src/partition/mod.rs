//! The partition (docs/design.md §4, paper §4.1 after Kähler & Hege 2002): the domain split into
//! disjoint blocks, each made only of unrefined cells of one level inside one patch,
//! arranged in a kD-tree that yields a front-to-back order for any viewpoint.
//!
//! **Invariant:** the partition stores boxes and indices, never field data.

mod block;
mod build;
mod traverse;
mod traverse_packet;

pub use traverse::clip_ray_to_box;
pub use traverse_packet::{LaneMask, PACKET, PacketStack, RayPacket, Spans, lanes_of};

pub use block::Block;
pub use traverse::Viewpoint;

use crate::Hierarchy;

/// One node of the kD-tree. Splits carry their plane in physical coordinates, so a ray
/// can be traversed without knowing the levels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Node {
    /// A split at an integer cell boundary of one level's index space.
    Split {
        /// The axis the plane is normal to (0 = x).
        axis: u8,
        /// The level whose index space `coord` is in.
        level: u8,
        /// The plane's position as a cell boundary index of `level`.
        coord: i64,
        /// The plane's physical position.
        plane: f64,
        /// The child below the plane (smaller coordinates).
        low: u32,
        /// The child above the plane.
        high: u32,
    },
    /// A leaf: one block.
    Leaf {
        /// Index into [`Partition::blocks`].
        block: u32,
    },
}

/// The kD-tree of disjoint same-level blocks.
#[derive(Clone, Debug)]
pub struct Partition {
    nodes: Vec<Node>,
    blocks: Vec<Block>,
    root: u32,
    prob_lo: [f64; 3],
    prob_hi: [f64; 3],
    dx: Vec<[f64; 3]>,
    /// Nodes on the longest root-to-leaf path, so traversal can size its stack once.
    depth: usize,
}

impl Partition {
    /// Build the partition of `h`'s domain.
    pub fn build(h: &Hierarchy) -> Partition {
        build::build(h)
    }

    /// All nodes; [`Partition::root`] is the entry point.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// Index of the root node.
    pub fn root(&self) -> u32 {
        self.root
    }

    /// The leaves' blocks.
    pub fn blocks(&self) -> &[Block] {
        &self.blocks
    }

    /// Physical bounds `(lo, hi)` of a block.
    pub fn block_bounds(&self, b: &Block) -> ([f64; 3], [f64; 3]) {
        let dx = self.dx[b.level as usize];
        (
            [0, 1, 2].map(|a| self.prob_lo[a] + b.bx.lo[a] as f64 * dx[a]),
            [0, 1, 2].map(|a| self.prob_lo[a] + b.bx.hi[a] as f64 * dx[a]),
        )
    }

    /// Physical bounds of the whole domain.
    pub fn domain_bounds(&self) -> ([f64; 3], [f64; 3]) {
        (self.prob_lo, self.prob_hi)
    }

    /// Cell spacing of each level.
    pub fn level_dx(&self) -> &[[f64; 3]] {
        &self.dx
    }

    /// Nodes on the longest path from the root to a leaf.
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// Per node: true when `leaf(block)` holds for every block below it. Renderers use
    /// this to skip whole invisible subtrees in one test.
    pub fn subtree_all(&self, leaf: impl Fn(u32) -> bool) -> Vec<bool> {
        let mut all = vec![false; self.nodes.len()];
        // Children before parents: a node is finished when it is popped the second time.
        let mut stack = vec![(self.root, false)];
        while let Some((n, children_done)) = stack.pop() {
            match self.nodes[n as usize] {
                Node::Leaf { block } => all[n as usize] = leaf(block),
                Node::Split { low, high, .. } if children_done => {
                    all[n as usize] = all[low as usize] && all[high as usize];
                }
                Node::Split { low, high, .. } => {
                    stack.push((n, true));
                    stack.push((low, false));
                    stack.push((high, false));
                }
            }
        }
        all
    }
}

/// Nodes on the longest root-to-leaf path of the tree at `root`.
fn tree_depth(nodes: &[Node], root: u32) -> usize {
    let mut deepest = 0;
    let mut stack = vec![(root, 1usize)];
    while let Some((n, d)) = stack.pop() {
        deepest = deepest.max(d);
        if let Node::Split { low, high, .. } = nodes[n as usize] {
            stack.push((low, d + 1));
            stack.push((high, d + 1));
        }
    }
    deepest
}
