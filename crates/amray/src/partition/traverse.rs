//! Front-to-back traversal: per ray with t-intervals (as in kD-tree ray tracing), and
//! of the whole tree for a viewpoint (for renderers that draw blocks in order).

use super::{Node, Partition};

/// Where the viewer is, for ordering the whole tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Viewpoint {
    /// A perspective eye at a position: the child on the eye's side is near.
    Eye([f64; 3]),
    /// An orthographic view along a direction: the child the rays enter first is near.
    Direction([f64; 3]),
}

/// The parametric interval `[t0, t1]` where the ray `o + t d` is inside the box, if any.
pub fn clip_ray_to_box(o: [f64; 3], d: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> Option<(f64, f64)> {
    let mut t0 = f64::NEG_INFINITY;
    let mut t1 = f64::INFINITY;
    for a in 0..3 {
        if d[a] == 0.0 {
            if o[a] < lo[a] || o[a] > hi[a] {
                return None;
            }
            continue;
        }
        let inv = 1.0 / d[a];
        let (mut ta, mut tb) = ((lo[a] - o[a]) * inv, (hi[a] - o[a]) * inv);
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
        }
        t0 = t0.max(ta);
        t1 = t1.min(tb);
    }
    (t0 < t1).then_some((t0, t1))
}

impl Partition {
    /// Visit the blocks the ray `o + t d` crosses for `t` in `[t_min, t_max]`, front to
    /// back, with the ray's interval inside each. `visit` returns `false` to stop early
    /// (e.g. when the ray is opaque). Intervals of consecutive blocks meet exactly.
    pub fn traverse(
        &self,
        o: [f64; 3],
        d: [f64; 3],
        t_min: f64,
        t_max: f64,
        visit: impl FnMut(u32, f64, f64) -> bool,
    ) {
        self.traverse_pruned(o, d, t_min, t_max, &[], visit);
    }

    /// [`traverse`](Self::traverse), but skipping every node `n` with `pruned[n]` (an
    /// empty slice prunes nothing), e.g. subtrees a transfer function makes invisible
    /// (see [`Partition::subtree_all`]).
    pub fn traverse_pruned(
        &self,
        o: [f64; 3],
        d: [f64; 3],
        t_min: f64,
        t_max: f64,
        pruned: &[bool],
        mut visit: impl FnMut(u32, f64, f64) -> bool,
    ) {
        if let Some(span) = self.clip(o, d, (t_min, t_max)) {
            self.walk(self.root, o, d, span, pruned, &mut visit);
        }
    }

    /// The part of `[t_min, t_max]` where the ray `o + t d` is inside the domain, if any
    /// (the interval every traversal starts from, single ray or packet lane).
    pub(super) fn clip(
        &self,
        o: [f64; 3],
        d: [f64; 3],
        (t_min, t_max): (f64, f64),
    ) -> Option<(f64, f64)> {
        let (a, b) = clip_ray_to_box(o, d, self.prob_lo, self.prob_hi)?;
        let (ta, tb) = (a.max(t_min), b.min(t_max));
        (ta < tb).then_some((ta, tb))
    }

    /// Traverse the subtree at `start` for the ray over `[ta, tb]` (inside the subtree's
    /// box); returns false when `visit` stopped the ray.
    pub(super) fn walk(
        &self,
        start: u32,
        o: [f64; 3],
        d: [f64; 3],
        (mut ta, mut tb): (f64, f64),
        pruned: &[bool],
        visit: &mut impl FnMut(u32, f64, f64) -> bool,
    ) -> bool {
        // A far child is pushed at most once per level of the tree: `depth` entries
        // suffice, and typical trees fit the array without touching the heap.
        let mut inline = [(0u32, 0.0f64, 0.0f64); 48];
        let mut heap = Vec::new();
        let stack: &mut [(u32, f64, f64)] = if self.depth <= inline.len() {
            &mut inline
        } else {
            heap.resize(self.depth, (0, 0.0, 0.0));
            &mut heap
        };
        // Planes are crossed at `(plane − o) · (1/d)`, as packets cross them.
        let inv = d.map(|v| 1.0 / v);
        let mut top = 0;
        let mut node = start;
        loop {
            let skip = pruned.get(node as usize).copied().unwrap_or(false);
            match self.nodes[node as usize] {
                Node::Split {
                    axis,
                    plane,
                    low,
                    high,
                    ..
                } if !skip => {
                    let (oa, da) = (o[axis as usize], d[axis as usize]);
                    let low_is_near = oa < plane || (oa == plane && da < 0.0);
                    let (near, far) = if low_is_near {
                        (low, high)
                    } else {
                        (high, low)
                    };
                    // Parallel to the plane, or starting on it (an eye on a split):
                    // the whole interval is on the near side, which the direction
                    // chose. Crossing "at t = 0" would send it to the far side.
                    if da == 0.0 || oa == plane {
                        node = near;
                        continue;
                    }
                    let ts = (plane - oa) * inv[axis as usize];
                    if ts >= tb || ts < 0.0 {
                        node = near;
                    } else if ts <= ta {
                        node = far;
                    } else {
                        stack[top] = (far, ts, tb);
                        top += 1;
                        node = near;
                        tb = ts;
                    }
                    continue;
                }
                Node::Leaf { block } if !skip && ta < tb && !visit(block, ta, tb) => return false,
                _ => {}
            }
            if top == 0 {
                return true;
            }
            top -= 1;
            (node, ta, tb) = stack[top];
        }
    }

    /// Every block in an order where no block is behind a later one, as seen from `view`.
    pub fn view_order(&self, view: Viewpoint) -> Vec<u32> {
        let mut out = Vec::with_capacity(self.blocks.len());
        self.walk_view_order(view, |node| match self.nodes[node as usize] {
            Node::Leaf { block } => {
                out.push(block);
                true
            }
            Node::Split { .. } => false,
        });
        out
    }

    /// Visit nodes front to back as seen from `view`, from the root: `stop(node)` is
    /// called on each node reached, and a node for which it returns true is not descended
    /// into (leaves never are).
    pub fn walk_view_order(&self, view: Viewpoint, mut stop: impl FnMut(u32) -> bool) {
        let mut stack = vec![self.root];
        while let Some(node) = stack.pop() {
            if stop(node) {
                continue;
            }
            if let Node::Split {
                axis,
                plane,
                low,
                high,
                ..
            } = self.nodes[node as usize]
            {
                let a = axis as usize;
                let low_is_near = match view {
                    Viewpoint::Eye(e) => e[a] < plane,
                    Viewpoint::Direction(d) => d[a] > 0.0,
                };
                let (near, far) = if low_is_near {
                    (low, high)
                } else {
                    (high, low)
                };
                stack.push(far);
                stack.push(near);
            }
        }
    }
}
