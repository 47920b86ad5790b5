//! Front-to-back traversal of a packet of up to eight rays at once (coherent rays, as in
//! packet ray tracing): one walk down the tree serves every ray of the packet, and each
//! leaf is visited once with every ray that crosses it. Each ray sees exactly the blocks
//! and intervals that [`Partition::traverse_pruned`] gives it alone, in the same order,
//! bit for bit: the split decisions and plane crossings are the single-ray ones, per lane.

use super::traverse::clip_ray_to_box;
use super::{Node, Partition};

/// Rays per packet.
pub const PACKET: usize = 8;

/// A set of lanes of a packet, one bit per lane.
pub type LaneMask = u8;

/// The rays of a packet, one lane each: origins and directions per axis (set with
/// [`RayPacket::set`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct RayPacket {
    o: [[f64; PACKET]; 3],
    d: [[f64; PACKET]; 3],
    /// `1 / d[axis][lane]`: planes are crossed at `(plane − o) · (1/d)`, in packets as
    /// for single rays.
    inv: [[f64; PACKET]; 3],
}

impl RayPacket {
    /// Lane `k`'s origin and direction.
    pub fn ray(&self, k: usize) -> ([f64; 3], [f64; 3]) {
        (
            [self.o[0][k], self.o[1][k], self.o[2][k]],
            [self.d[0][k], self.d[1][k], self.d[2][k]],
        )
    }

    /// Origins per axis, one lane per ray.
    pub fn origins(&self) -> &[[f64; PACKET]; 3] {
        &self.o
    }

    /// Directions per axis, one lane per ray.
    pub fn directions(&self) -> &[[f64; PACKET]; 3] {
        &self.d
    }

    /// Set lane `k`'s ray.
    pub fn set(&mut self, k: usize, o: [f64; 3], d: [f64; 3]) {
        for a in 0..3 {
            self.o[a][k] = o[a];
            self.d[a][k] = d[a];
            self.inv[a][k] = 1.0 / d[a];
        }
    }
}

/// The lanes present at a node, with each one's interval; lanes outside `mask` hold
/// stale values.
#[derive(Clone, Copy, Debug)]
pub struct Spans {
    /// The lanes present.
    pub mask: LaneMask,
    /// Per lane, where the ray enters.
    pub t0: [f64; PACKET],
    /// Per lane, where the ray leaves.
    pub t1: [f64; PACKET],
}

/// The lanes of `mask`, lowest first.
pub fn lanes_of(mask: LaneMask) -> impl Iterator<Item = usize> {
    (0..PACKET).filter(move |k| mask & (1 << k) != 0)
}

impl Partition {
    /// Visit the blocks the rays of `lanes` in `rays` cross for `t` in `[t_min, t_max]`,
    /// front to back per ray, skipping every node `n` with `pruned[n]` (an empty slice
    /// prunes nothing). `visit(block, spans)` gets the lanes crossing the block with their
    /// intervals and returns those of them that go on (e.g. not yet opaque); a lane that
    /// stops is never visited again.
    ///
    /// When lanes would need the two children of a split in opposite orders (rays on
    /// both sides of a plane, which the rays of one camera rarely are), the packet walks
    /// that subtree one lane at a time.
    pub fn traverse_packet(
        &self,
        rays: &RayPacket,
        lanes: LaneMask,
        (t_min, t_max): (f64, f64),
        pruned: &[bool],
        mut visit: impl FnMut(u32, &Spans) -> LaneMask,
    ) {
        let mut span = Spans {
            mask: 0,
            t0: [0.0; PACKET],
            t1: [0.0; PACKET],
        };
        for k in lanes_of(lanes) {
            let (o, d) = rays.ray(k);
            if let Some((a, b)) = clip_ray_to_box(o, d, self.prob_lo, self.prob_hi) {
                let (ta, tb) = (a.max(t_min), b.min(t_max));
                if ta < tb {
                    span.mask |= 1 << k;
                    (span.t0[k], span.t1[k]) = (ta, tb);
                }
            }
        }
        let mut alive = span.mask;
        let mut stack: Vec<(u32, Spans)> = Vec::with_capacity(self.depth);
        let mut node = self.root;
        let (mut lo, mut hi) = (span, span);
        loop {
            span.mask &= alive;
            let skip = span.mask == 0 || pruned.get(node as usize).copied().unwrap_or(false);
            if !skip {
                match self.nodes[node as usize] {
                    Node::Split {
                        axis,
                        plane,
                        low,
                        high,
                        ..
                    } => match split(rays, &span, axis as usize, plane, &mut lo, &mut hi) {
                        Some(high_first) => {
                            let (first, second) = if high_first {
                                ((high, hi), (low, lo))
                            } else {
                                ((low, lo), (high, hi))
                            };
                            if second.1.mask != 0 {
                                stack.push(second);
                            }
                            if first.1.mask != 0 {
                                (node, span) = first;
                                continue;
                            }
                        }
                        None => {
                            for k in lanes_of(span.mask) {
                                let (o, d) = rays.ray(k);
                                let mut one = |b: u32, t0: f64, t1: f64| {
                                    let mut s = span;
                                    s.mask = 1 << k;
                                    (s.t0[k], s.t1[k]) = (t0, t1);
                                    visit(b, &s) != 0
                                };
                                let range = (span.t0[k], span.t1[k]);
                                if !self.walk(node, o, d, range, pruned, &mut one) {
                                    alive &= !(1 << k);
                                }
                            }
                        }
                    },
                    Node::Leaf { block } => {
                        let on = visit(block, &span) & span.mask;
                        alive &= !span.mask | on;
                    }
                }
            }
            match stack.pop() {
                Some(next) => (node, span) = next,
                None => return,
            }
        }
    }
}

/// Each lane's intervals in the low and high children of a split at `plane` on `axis`,
/// decided as the single-ray traversal decides them, into `low` and `high`; whether
/// the packet goes high first, or `None` when lanes crossing both children need them
/// in opposite orders. Every lane is computed and the absent ones masked off after:
/// branches on each lane's case mispredicted more than the arithmetic costs.
fn split(
    rays: &RayPacket,
    span: &Spans,
    axis: usize,
    plane: f64,
    low: &mut Spans,
    high: &mut Spans,
) -> Option<bool> {
    let (o, d, inv) = (&rays.o[axis], &rays.d[axis], &rays.inv[axis]);
    let mut lanes = [[false; PACKET]; 4];
    for k in 0..PACKET {
        let (oa, da, ta, tb) = (o[k], d[k], span.t0[k], span.t1[k]);
        let ts = (plane - oa) * inv[k];
        let low_is_near = (oa < plane) | ((oa == plane) & (da < 0.0));
        let near_only = (da == 0.0) | (ts >= tb) | (ts < 0.0);
        let far_only = !near_only & (ts <= ta);
        let both = !near_only & !far_only;
        let near_t1 = if both { ts } else { tb };
        let far_t0 = if both { ts } else { ta };
        (low.t0[k], low.t1[k]) = if low_is_near {
            (ta, near_t1)
        } else {
            (far_t0, tb)
        };
        (high.t0[k], high.t1[k]) = if low_is_near {
            (far_t0, tb)
        } else {
            (ta, near_t1)
        };
        let (near_in, far_in) = (!far_only, !near_only);
        lanes[0][k] = if low_is_near { near_in } else { far_in };
        lanes[1][k] = if low_is_near { far_in } else { near_in };
        lanes[2][k] = both & low_is_near;
        lanes[3][k] = both & !low_is_near;
    }
    let [low_in, high_in, low_first, high_first] =
        lanes.map(|l| (0..PACKET).fold(0u8, |m, k| m | (u8::from(l[k]) << k)));
    low.mask = low_in & span.mask;
    high.mask = high_in & span.mask;
    let (low_first, high_first) = (low_first & span.mask, high_first & span.mask);
    (low_first == 0 || high_first == 0).then_some(high_first != 0)
}
