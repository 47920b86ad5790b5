//! Regions (docs/design.md §10): a cut of the kD-tree into disjoint subtrees, each a box
//! of blocks that a ray enters at most once. Rendering region by region in the view's
//! order is how a frame is drawn under a memory budget (one region's bricks resident at
//! a time, rays carried from one region to the next), and how MPI ranks split the work
//! (one region per rank, partial images composited in that order).
//!
//! Any cut of a kD-tree is ordered for every ray: two regions are separated by the split
//! plane of their lowest common ancestor, and a ray crosses that plane at most once.

mod cut;
mod screen;

pub use screen::PixelRect;

use std::collections::HashMap;

use crate::camera::Frame;
use crate::partition::{Node, Partition, Viewpoint};
use crate::{Centering, Hierarchy, Result};

/// Disjoint kD subtrees covering the domain.
#[derive(Clone, Debug)]
pub struct Regions {
    roots: Vec<u32>,
    blocks: Vec<Vec<u32>>,
    cost: Vec<u64>,
    bounds: Vec<([f64; 3], [f64; 3])>,
    /// Per node, its parent (the root's is itself).
    parents: Vec<u32>,
    region_of_root: HashMap<u32, usize>,
}

/// Samples of each block's brick (its cells and one ghost layer, or its vertices): the
/// memory a block's bricks take per field, and the cost regions are balanced by.
pub fn block_costs(h: &Hierarchy, part: &Partition) -> Vec<u64> {
    part.blocks()
        .iter()
        .map(|b| {
            let samples = match h.centering() {
                Centering::Cell => b.bx.grow(1),
                Centering::Vertex => crate::IBox::new(b.bx.lo, b.bx.hi.map(|v| v + 1)),
            };
            samples.num_cells().unwrap_or(u64::MAX)
        })
        .collect()
}

/// An estimate of each block's share of a frame's ray-casting work: its cells times the
/// square of its level's cell size (over the finest level's). A block of side `s` meets
/// rays over an area ∝ s², each taking ∝ s / dx steps, so coarse blocks cost more than
/// their few brick samples say. The cost that [`Regions::assign`] balances.
pub fn ray_costs(part: &Partition) -> Vec<u64> {
    let finest = part.level_dx().last().map_or(1.0, |d| d[0]);
    part.blocks()
        .iter()
        .map(|b| {
            let scale = (part.level_dx()[b.level as usize][0] / finest).powi(2);
            (b.bx.num_cells().unwrap_or(0) as f64 * scale).min(u64::MAX as f64 / 4.0) as u64
        })
        .collect()
}

impl Regions {
    /// A cut into `ranks × per_rank` regions of balanced cost ([`Regions::balanced`]),
    /// dealt out to `ranks` processes largest first, each to the least loaded so far:
    /// the regions, and per process the regions it owns (in region order). More regions
    /// per process balance better (a kD-tree's splits are where the data put them) and
    /// cost a partial image each to composite.
    pub fn assign(
        part: &Partition,
        cost: &[u64],
        ranks: usize,
        per_rank: usize,
    ) -> Result<(Regions, Vec<Vec<usize>>)> {
        let n = ranks
            .saturating_mul(per_rank.max(1))
            .min(part.blocks().len())
            .max(1);
        if ranks == 0 || ranks > part.blocks().len() {
            return Err(crate::Error::InvalidScene {
                what: format!(
                    "cannot share {} blocks among {ranks} processes (1 to {})",
                    part.blocks().len(),
                    part.blocks().len()
                ),
            });
        }
        let regions = Regions::balanced(part, cost, n.max(ranks))?;
        let mut by_cost: Vec<usize> = (0..regions.len()).collect();
        by_cost.sort_by_key(|&r| std::cmp::Reverse(regions.cost(r)));
        let mut owned = vec![Vec::new(); ranks];
        let mut load = vec![0u64; ranks];
        for r in by_cost {
            // Every process gets a region first, then the least loaded takes the next.
            let k = match owned.iter().position(|o| o.is_empty()) {
                Some(k) => k,
                None => (0..ranks).min_by_key(|&k| load[k]).unwrap_or(0),
            };
            owned[k].push(r);
            load[k] = load[k].saturating_add(regions.cost(r));
        }
        for o in &mut owned {
            o.sort_unstable();
        }
        Ok((regions, owned))
    }

    /// `n` regions of balanced cost (`cost` per block): the tree is descended from the
    /// root, each split giving its children the number of regions that best balances
    /// cost per region. Any `n` from 1 to the number of blocks.
    pub fn balanced(part: &Partition, cost: &[u64], n: usize) -> Result<Regions> {
        let roots = cut::balanced(part, cost, n)?;
        Ok(Regions::from_roots(part, cost, roots))
    }

    /// The fewest regions that the subtrees of the tree allow with each region's cost at
    /// most `max` (a block that alone costs more is a region of its own).
    pub fn at_most(part: &Partition, cost: &[u64], max: u64) -> Regions {
        let roots = cut::at_most(part, cost, max);
        Regions::from_roots(part, cost, roots)
    }

    fn from_roots(part: &Partition, cost: &[u64], roots: Vec<u32>) -> Regions {
        let blocks: Vec<Vec<u32>> = roots.iter().map(|&r| leaves(part, r)).collect();
        let cost = blocks
            .iter()
            .map(|b| {
                b.iter()
                    .map(|&i| cost[i as usize])
                    .fold(0, u64::saturating_add)
            })
            .collect();
        let bounds = blocks
            .iter()
            .map(|b| {
                b.iter()
                    .map(|&i| part.block_bounds(&part.blocks()[i as usize]))
                    .fold(
                        ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
                        |(lo, hi), (l, h)| {
                            (
                                [0, 1, 2].map(|a| lo[a].min(l[a])),
                                [0, 1, 2].map(|a| hi[a].max(h[a])),
                            )
                        },
                    )
            })
            .collect();
        let region_of_root = roots.iter().enumerate().map(|(i, &r)| (r, i)).collect();
        Regions {
            roots,
            blocks,
            cost,
            bounds,
            parents: parents(part),
            region_of_root,
        }
    }

    /// Number of regions.
    pub fn len(&self) -> usize {
        self.roots.len()
    }

    /// True when there are no regions (never, for a built partition).
    pub fn is_empty(&self) -> bool {
        self.roots.is_empty()
    }

    /// The kD node at the top of region `r`.
    pub fn root(&self, r: usize) -> u32 {
        self.roots[r]
    }

    /// The blocks of region `r`.
    pub fn blocks(&self, r: usize) -> &[u32] {
        &self.blocks[r]
    }

    /// The summed cost of region `r`'s blocks.
    pub fn cost(&self, r: usize) -> u64 {
        self.cost[r]
    }

    /// Physical bounds of region `r`.
    pub fn bounds(&self, r: usize) -> ([f64; 3], [f64; 3]) {
        self.bounds[r]
    }

    /// The regions front to back as seen through `frame`: the order every camera ray of
    /// the frame meets them in.
    pub fn order(&self, part: &Partition, frame: &Frame) -> Vec<usize> {
        let view = if frame.is_perspective() {
            Viewpoint::Eye(frame.position())
        } else {
            Viewpoint::Direction(frame.forward())
        };
        let mut out = Vec::with_capacity(self.len());
        part.walk_view_order(view, |node| match self.region_of_root.get(&node) {
            Some(&r) => {
                out.push(r);
                true
            }
            None => false,
        });
        out
    }

    /// Per kD node: true when it is neither inside region `r` nor above it, so that a
    /// traversal that skips these nodes visits region `r`'s blocks only, with the same
    /// intervals as a traversal of the whole tree.
    pub fn outside(&self, part: &Partition, r: usize) -> Vec<bool> {
        let mut outside = vec![true; part.nodes().len()];
        let mut n = self.roots[r];
        loop {
            outside[n as usize] = false;
            let p = self.parents[n as usize];
            if p == n {
                break;
            }
            n = p;
        }
        let mut stack = vec![self.roots[r]];
        while let Some(n) = stack.pop() {
            outside[n as usize] = false;
            if let Node::Split { low, high, .. } = part.nodes()[n as usize] {
                stack.push(low);
                stack.push(high);
            }
        }
        outside
    }

    /// The pixels of `frame` whose rays can meet region `r` (a rectangle that holds the
    /// projection of its box), or `None` when none can.
    pub fn pixels(&self, frame: &Frame, r: usize) -> Option<PixelRect> {
        let (lo, hi) = self.bounds[r];
        PixelRect::of_box(frame, lo, hi)
    }
}

/// The blocks below `node`, low side first.
fn leaves(part: &Partition, node: u32) -> Vec<u32> {
    let mut out = Vec::new();
    let mut stack = vec![node];
    while let Some(n) = stack.pop() {
        match part.nodes()[n as usize] {
            Node::Leaf { block } => out.push(block),
            Node::Split { low, high, .. } => {
                stack.push(high);
                stack.push(low);
            }
        }
    }
    out
}

fn parents(part: &Partition) -> Vec<u32> {
    let mut parents: Vec<u32> = (0..part.nodes().len() as u32).collect();
    for (i, node) in part.nodes().iter().enumerate() {
        if let Node::Split { low, high, .. } = *node {
            parents[low as usize] = i as u32;
            parents[high as usize] = i as u32;
        }
    }
    parents
}
