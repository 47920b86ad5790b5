//! Building the kD-tree: recursive splitting at patch boundaries, descending into the
//! next level's index space wherever a region is fully refined.
//!
//! A node's boxes (its level's patches and the next level's patches coarsened, both
//! clipped to the node) live on two stacks shared by the whole build: children push their
//! clipped boxes above the parent's and pop them when done, so no node allocates. Where a
//! region descends a level, the finer patches come from the refined boxes it already holds
//! and the next refined boxes from a table of each patch's children, not from a spatial
//! query.

use std::ops::Range;

use super::{Block, Node, Partition};
use crate::hierarchy::BoxIndex;
use crate::{Hierarchy, IBox};

/// A box clipped to a region, with the index of the patch it comes from.
type Piece = (u32, IBox);

/// For the patches of one level, the patches of the next finer level whose coarsened
/// boxes meet them, as one flat list with per-patch ranges.
struct Children {
    start: Vec<u32>,
    ids: Vec<u32>,
    /// Per finer patch: true when it meets more than one coarser patch, so that the
    /// union over several parents must skip repeats.
    shared: Vec<bool>,
}

impl Children {
    fn new(parents: &[IBox], coarsened: &[IBox]) -> Children {
        // Each child is small next to the parents' bins, so querying the parents' index
        // once per child touches few bins; the pairs are then grouped by parent, each
        // parent's children in increasing order.
        let index = BoxIndex::new(parents);
        let mut pairs = Vec::with_capacity(coarsened.len());
        let mut shared = vec![false; coarsened.len()];
        let mut found = Vec::new();
        for (k, c) in coarsened.iter().enumerate() {
            index.candidates_into(c, &mut found);
            let before = pairs.len();
            pairs.extend(
                found
                    .iter()
                    .filter(|&&p| parents[p].intersects(c))
                    .map(|&p| (p as u32, k as u32)),
            );
            shared[k] = pairs.len() - before > 1;
        }
        let mut start = vec![0u32; parents.len() + 1];
        for &(p, _) in &pairs {
            start[p as usize + 1] += 1;
        }
        for i in 0..parents.len() {
            start[i + 1] += start[i];
        }
        let mut next = start.clone();
        let mut ids = vec![0u32; pairs.len()];
        for &(p, k) in &pairs {
            ids[next[p as usize] as usize] = k;
            next[p as usize] += 1;
        }
        Children { start, ids, shared }
    }

    fn of(&self, patch: u32) -> &[u32] {
        &self.ids[self.start[patch as usize] as usize..self.start[patch as usize + 1] as usize]
    }
}

struct Builder<'a> {
    h: &'a Hierarchy,
    /// Per level `l`: the boxes of level `l+1` coarsened to level `l`.
    coarsened: Vec<Vec<IBox>>,
    /// Per level `l`: the children of level `l`'s patches among level `l+1`'s.
    children: Vec<Children>,
    /// Level-`l` patches clipped to the regions on the current path.
    patches: Vec<Piece>,
    /// Coarsened level-`l+1` patches clipped to the regions on the current path.
    refined: Vec<Piece>,
    /// Per axis, the low and high faces of one node's boxes, for the split search.
    lo: [Vec<i64>; 3],
    hi: [Vec<i64>; 3],
    nodes: Vec<Node>,
    blocks: Vec<Block>,
}

pub(super) fn build(h: &Hierarchy) -> Partition {
    let levels = h.levels();
    let boxes: Vec<Vec<IBox>> = levels
        .iter()
        .map(|l| l.patches().iter().map(|p| p.bx).collect())
        .collect();
    let coarsened: Vec<Vec<IBox>> = (0..levels.len())
        .map(|l| match (levels[l].ratio_to_next(), boxes.get(l + 1)) {
            (Some(r), Some(fine)) => fine.iter().map(|b| b.coarsen(r)).collect(),
            _ => Vec::new(),
        })
        .collect();
    let children = (0..levels.len())
        .map(|l| Children::new(&boxes[l], &coarsened[l]))
        .collect();
    let domain = h.geometry().domain;
    let clipped = |v: &[IBox]| -> Vec<Piece> {
        v.iter()
            .enumerate()
            .map(|(i, b)| (i as u32, b.intersect(&domain)))
            .filter(|(_, c)| !c.is_empty())
            .collect()
    };
    // A kD-tree over n leaves has 2n - 1 nodes, and leaves are about twice the patches.
    let leaves = 2 * h.num_patches();
    let mut b = Builder {
        h,
        patches: clipped(&boxes[0]),
        refined: clipped(&coarsened[0]),
        coarsened,
        children,
        lo: Default::default(),
        hi: Default::default(),
        nodes: Vec::with_capacity(2 * leaves),
        blocks: Vec::with_capacity(leaves),
    };
    let root = b.region(0, domain, 0..b.patches.len(), 0..b.refined.len());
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
    fn push(&mut self, n: Node) -> u32 {
        self.nodes.push(n);
        (self.nodes.len() - 1) as u32
    }

    /// Build the subtree of `region` (in level `l`'s index space, covered by level-`l`
    /// patches) whose boxes are `self.patches[p]` and `self.refined[q]`, and return its
    /// node index. Leaves the two stacks as it found them.
    fn region(&mut self, l: usize, region: IBox, p: Range<usize>, q: Range<usize>) -> u32 {
        let cells = region.num_cells().unwrap_or(u64::MAX);
        let refined_cells: u64 = self.refined[q.clone()]
            .iter()
            .map(|(_, b)| b.num_cells().unwrap_or(0))
            .sum();
        let (mark_p, mark_q) = (self.patches.len(), self.refined.len());
        if refined_cells == cells {
            // Fully refined: the finer level's own boundaries structure the region.
            let r = self.h.levels()[l]
                .ratio_to_next()
                .expect("refined boxes imply a finer level");
            let fine = region.refine(r);
            let (p, q) = self.descend(l, &fine, q);
            let node = self.region(l + 1, fine, p, q);
            self.patches.truncate(mark_p);
            self.refined.truncate(mark_q);
            return node;
        }
        if p.len() == 1 && q.is_empty() {
            let (patch, bx) = self.patches[p.start];
            self.blocks.push(Block {
                level: l as u32,
                patch,
                bx,
            });
            let block = (self.blocks.len() - 1) as u32;
            return self.push(Node::Leaf { block });
        }
        let (axis, coord) = self.choose_split(&region, p.clone(), q.clone());
        let node = self.push(Node::Leaf { block: u32::MAX });
        let sides = [false, true].map(|high| {
            let mut r = region;
            if high {
                r.lo[axis] = coord;
            } else {
                r.hi[axis] = coord;
            }
            (r, Side { axis, coord, high })
        });
        let mut child = |(r, side): (IBox, Side)| {
            let pr = clip(&mut self.patches, p.clone(), side);
            let qr = clip(&mut self.refined, q.clone(), side);
            let n = self.region(l, r, pr, qr);
            self.patches.truncate(mark_p);
            self.refined.truncate(mark_q);
            n
        };
        let (low, high) = (child(sides[0]), child(sides[1]));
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

    /// Push the boxes of the fully refined level-`l` region refined to `fine`: the
    /// level-`l+1` patches behind the refined boxes `self.refined[q]`, and their children
    /// coarsened to level `l+1`.
    fn descend(&mut self, l: usize, fine: &IBox, q: Range<usize>) -> (Range<usize>, Range<usize>) {
        let fine_patches = self.h.levels()[l + 1].patches();
        let p0 = self.patches.len();
        let q0 = self.refined.len();
        for i in q {
            let id = self.refined[i].0;
            let c = fine_patches[id as usize].bx.intersect(fine);
            if !c.is_empty() {
                self.patches.push((id, c));
            }
            let kids = &self.children[l + 1];
            for &k in kids.of(id) {
                if kids.shared[k as usize] && self.refined[q0..].iter().any(|&(j, _)| j == k) {
                    continue;
                }
                let c = self.coarsened[l + 1][k as usize].intersect(fine);
                if !c.is_empty() {
                    self.refined.push((k, c));
                }
            }
        }
        (p0..self.patches.len(), q0..self.refined.len())
    }

    /// Pick the plane that cuts the fewest boxes, breaking ties by how evenly it divides
    /// them (the first such plane by axis, then coordinate). Candidates are box faces
    /// strictly inside the region.
    fn choose_split(&mut self, region: &IBox, p: Range<usize>, q: Range<usize>) -> (usize, i64) {
        let (lo, hi) = (&mut self.lo, &mut self.hi);
        for v in lo.iter_mut().chain(hi.iter_mut()) {
            v.clear();
        }
        for (_, b) in self.patches[p].iter().chain(&self.refined[q]) {
            for a in 0..3 {
                lo[a].push(b.lo[a]);
                hi[a].push(b.hi[a]);
            }
        }
        let mut best: Option<((u64, u64), usize, i64)> = None;
        for axis in 0..3 {
            let (lo, hi) = (&mut lo[axis], &mut hi[axis]);
            lo.sort_unstable();
            hi.sort_unstable();
            // One sweep over the distinct faces in increasing order, with `i` boxes
            // starting below the candidate `c` and `j` ending at or below it. The lowest
            // face is a low face, so `lo[i] < c` never needs catching up.
            let n = lo.len();
            let (mut i, mut j) = (0, 0);
            loop {
                let c = match (lo.get(i), hi.get(j)) {
                    (Some(&a), Some(&b)) => a.min(b),
                    (None, Some(&b)) => b,
                    _ => break,
                };
                if c >= region.hi[axis] {
                    break;
                }
                while j < n && hi[j] <= c {
                    j += 1;
                }
                if region.lo[axis] < c {
                    let straddling = (i - j) as u64;
                    let imbalance = (j as u64).abs_diff((n - i) as u64);
                    let cost = (straddling, imbalance);
                    if best.is_none_or(|(b, _, _)| cost < b) {
                        best = Some((cost, axis, c));
                    }
                }
                while i < n && lo[i] <= c {
                    i += 1;
                }
            }
        }
        let (_, axis, coord) =
            best.expect("a region that is neither a leaf nor refined has a patch face inside it");
        (axis, coord)
    }
}

/// One side of a split plane. A node's pieces lie inside the node, so cutting them to a
/// child's region only ever changes the split axis.
#[derive(Clone, Copy)]
struct Side {
    axis: usize,
    coord: i64,
    high: bool,
}

impl Side {
    /// The part of `b` on this side, if any.
    fn cut(self, mut b: IBox) -> Option<IBox> {
        let a = self.axis;
        if self.high {
            b.lo[a] = b.lo[a].max(self.coord);
            (b.hi[a] > self.coord).then_some(b)
        } else {
            b.hi[a] = b.hi[a].min(self.coord);
            (b.lo[a] < self.coord).then_some(b)
        }
    }
}

/// Push the parts of the pieces `v[range]` on `side` and return where they are.
fn clip(v: &mut Vec<Piece>, range: Range<usize>, side: Side) -> Range<usize> {
    let start = v.len();
    for i in range {
        let (id, b) = v[i];
        if let Some(c) = side.cut(b) {
            v.push((id, c));
        }
    }
    start..v.len()
}
