//! Building the kD-tree: recursive splitting at patch boundaries, descending into the
//! next level's index space wherever a region is fully refined.

use super::{Block, Node, Partition};
use crate::hierarchy::BoxIndex;
use crate::{Hierarchy, IBox};

/// Patches of one level intersecting a region, clipped to it, with their patch indices.
type Pieces = Vec<(u32, IBox)>;

struct Builder<'a> {
    h: &'a Hierarchy,
    indices: Vec<BoxIndex>,
    /// Per level, the boxes of the next finer level coarsened to this level.
    coarsened_next: Vec<Vec<IBox>>,
    coarsened_index: Vec<BoxIndex>,
    nodes: Vec<Node>,
    blocks: Vec<Block>,
}

pub(super) fn build(h: &Hierarchy) -> Partition {
    let levels = h.levels();
    let boxes: Vec<Vec<IBox>> = levels
        .iter()
        .map(|l| l.patches().iter().map(|p| p.bx).collect())
        .collect();
    let coarsened_next: Vec<Vec<IBox>> = (0..levels.len())
        .map(|l| match (levels[l].ratio_to_next(), boxes.get(l + 1)) {
            (Some(r), Some(fine)) => fine.iter().map(|b| b.coarsen(r)).collect(),
            _ => Vec::new(),
        })
        .collect();
    let mut b = Builder {
        h,
        indices: boxes.iter().map(|v| BoxIndex::new(v)).collect(),
        coarsened_index: coarsened_next.iter().map(|v| BoxIndex::new(v)).collect(),
        coarsened_next,
        nodes: Vec::new(),
        blocks: Vec::new(),
    };
    let domain = h.geometry().domain;
    let (patches, refined) = b.pieces(0, &domain);
    let root = b.region(0, domain, patches, refined);
    let depth = super::tree_depth(&b.nodes, root);
    Partition {
        depth,
        nodes: b.nodes,
        blocks: b.blocks,
        root,
        prob_lo: h.geometry().prob_lo,
        prob_hi: h.geometry().prob_hi,
        dx: levels.iter().map(|l| l.dx()).collect(),
    }
}

impl Builder<'_> {
    /// Level-`l` patches and refined boxes (coarsened level-`l+1` patches) inside `region`.
    fn pieces(&self, l: usize, region: &IBox) -> (Pieces, Vec<IBox>) {
        let lev = &self.h.levels()[l];
        let patches = self.indices[l]
            .candidates(region)
            .into_iter()
            .filter_map(|p| {
                let c = lev.patches()[p].bx.intersect(region);
                (!c.is_empty()).then_some((p as u32, c))
            })
            .collect();
        let refined = self.coarsened_index[l]
            .candidates(region)
            .into_iter()
            .map(|p| self.coarsened_next[l][p].intersect(region))
            .filter(|c| !c.is_empty())
            .collect();
        (patches, refined)
    }

    fn push(&mut self, n: Node) -> u32 {
        self.nodes.push(n);
        (self.nodes.len() - 1) as u32
    }

    /// Build the subtree of `region` (in level `l`'s index space, covered by level-`l`
    /// patches) and return its node index.
    fn region(&mut self, l: usize, region: IBox, patches: Pieces, refined: Vec<IBox>) -> u32 {
        let cells = region.num_cells().unwrap_or(u64::MAX);
        let refined_cells: u64 = refined.iter().map(|b| b.num_cells().unwrap_or(0)).sum();
        if refined_cells == cells {
            // Fully refined: the finer level's own boundaries structure the region.
            let r = self.h.levels()[l]
                .ratio_to_next()
                .expect("refined boxes imply a finer level");
            let fine = region.refine(r);
            let (p, q) = self.pieces(l + 1, &fine);
            return self.region(l + 1, fine, p, q);
        }
        if patches.len() == 1 && refined.is_empty() {
            let (patch, bx) = patches[0];
            self.blocks.push(Block {
                level: l as u32,
                patch,
                bx,
            });
            let block = (self.blocks.len() - 1) as u32;
            return self.push(Node::Leaf { block });
        }
        let (axis, coord) = choose_split(&region, &patches, &refined);
        let mut low_region = region;
        low_region.hi[axis] = coord;
        let mut high_region = region;
        high_region.lo[axis] = coord;
        let (pl, ph) = split_pieces(&patches, &low_region, &high_region);
        let clip = |r: &IBox| -> Vec<IBox> {
            refined
                .iter()
                .map(|b| b.intersect(r))
                .filter(|c| !c.is_empty())
                .collect()
        };
        let (ql, qh) = (clip(&low_region), clip(&high_region));
        let node = self.push(Node::Leaf { block: u32::MAX });
        let low = self.region(l, low_region, pl, ql);
        let high = self.region(l, high_region, ph, qh);
        let dx = self.h.levels()[l].dx()[axis];
        let plane = self.h.geometry().prob_lo[axis] + coord as f64 * dx;
        self.nodes[node as usize] = Node::Split {
            axis: axis as u8,
            level: l as u8,
            coord,
            plane,
            low,
            high,
        };
        node
    }
}

fn split_pieces(p: &Pieces, low: &IBox, high: &IBox) -> (Pieces, Pieces) {
    let side = |r: &IBox| -> Pieces {
        p.iter()
            .map(|&(id, b)| (id, b.intersect(r)))
            .filter(|(_, c)| !c.is_empty())
            .collect()
    };
    (side(low), side(high))
}

/// Pick the plane that cuts the fewest boxes, breaking ties by how evenly it divides
/// them. Candidates are box faces strictly inside the region.
fn choose_split(region: &IBox, patches: &Pieces, refined: &[IBox]) -> (usize, i64) {
    let all: Vec<IBox> = patches
        .iter()
        .map(|&(_, b)| b)
        .chain(refined.iter().copied())
        .collect();
    let mut best: Option<((u64, u64), usize, i64)> = None;
    for axis in 0..3 {
        let mut lo: Vec<i64> = all.iter().map(|b| b.lo[axis]).collect();
        let mut hi: Vec<i64> = all.iter().map(|b| b.hi[axis]).collect();
        lo.sort_unstable();
        hi.sort_unstable();
        let mut candidates: Vec<i64> = lo
            .iter()
            .chain(hi.iter())
            .copied()
            .filter(|&c| region.lo[axis] < c && c < region.hi[axis])
            .collect();
        candidates.sort_unstable();
        candidates.dedup();
        for c in candidates {
            let starts_below = lo.partition_point(|&v| v < c) as u64;
            let ends_below = hi.partition_point(|&v| v <= c) as u64;
            let starts_above = (lo.len() - lo.partition_point(|&v| v < c)) as u64;
            let straddling = starts_below - ends_below;
            let imbalance = ends_below.abs_diff(starts_above);
            let cost = (straddling, imbalance);
            if best.is_none_or(|(b, _, _)| cost < b) {
                best = Some((cost, axis, c));
            }
        }
    }
    let (_, axis, coord) =
        best.expect("a region that is neither a leaf nor refined has a patch face inside it");
    (axis, coord)
}
