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
        mut visit: impl FnMut(u32, f64, f64) -> bool,
    ) {
        let Some((a, b)) = clip_ray_to_box(o, d, self.prob_lo, self.prob_hi) else {
            return;
        };
        let (mut ta, mut tb) = (a.max(t_min), b.min(t_max));
        if ta >= tb {
            return;
        }
        let mut stack: Vec<(u32, f64, f64)> = Vec::with_capacity(64);
        let mut node = self.root;
        loop {
            match self.nodes[node as usize] {
                Node::Leaf { block } => {
                    if ta < tb && !visit(block, ta, tb) {
                        return;
                    }
                    match stack.pop() {
                        Some((n, a, b)) => (node, ta, tb) = (n, a, b),
                        None => return,
                    }
                }
                Node::Split {
                    axis,
                    plane,
                    low,
                    high,
                    ..
                } => {
                    let (oa, da) = (o[axis as usize], d[axis as usize]);
                    let low_is_near = oa < plane || (oa == plane && da < 0.0);
                    let (near, far) = if low_is_near {
                        (low, high)
                    } else {
                        (high, low)
                    };
                    if da == 0.0 {
                        node = near;
                        continue;
                    }
                    let ts = (plane - oa) / da;
                    if ts >= tb || ts < 0.0 {
                        node = near;
                    } else if ts <= ta {
                        node = far;
                    } else {
                        stack.push((far, ts, tb));
                        node = near;
                        tb = ts;
                    }
                }
            }
        }
    }

    /// Every block in an order where no block is behind a later one, as seen from `view`.
    pub fn view_order(&self, view: Viewpoint) -> Vec<u32> {
        let mut out = Vec::with_capacity(self.blocks.len());
        let mut stack = vec![self.root];
        while let Some(node) = stack.pop() {
            match self.nodes[node as usize] {
                Node::Leaf { block } => out.push(block),
                Node::Split {
                    axis,
                    plane,
                    low,
                    high,
                    ..
                } => {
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
        out
    }
}
