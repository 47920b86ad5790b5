//! Front-to-back traversal of a packet of up to eight rays at once (coherent rays, as in
//! packet ray tracing): one walk down the tree serves every ray of the packet, and each
//! leaf is visited once with every ray that crosses it. Each ray sees exactly the blocks
//! and intervals that [`Partition::traverse_pruned`] gives it alone, in the same order,
//! bit for bit: the split decisions and plane crossings are the single-ray ones, per lane.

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

    /// The rays with origins `o` and directions `d`, per axis and lane (as [`set`](Self::set)
    /// gives them lane by lane; inlined, so that a caller compiled for a vector ISA takes
    /// the reciprocals several at a time).
    #[inline(always)]
    pub fn from_lanes(o: [[f64; PACKET]; 3], d: [[f64; PACKET]; 3]) -> RayPacket {
        let mut inv = [[0.0; PACKET]; 3];
        for a in 0..3 {
            for k in 0..PACKET {
                inv[a][k] = 1.0 / d[a][k];
            }
        }
        RayPacket { o, d, inv }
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

/// Each lane's interval at a node (meaningful for the lanes present there; the others
/// hold stale values). 128 bytes, so that copies stay a few vector moves.
#[derive(Clone, Copy, Debug)]
pub struct Spans {
    /// Per lane, where the ray enters.
    pub t0: [f64; PACKET],
    /// Per lane, where the ray leaves.
    pub t1: [f64; PACKET],
}

/// The far children a packet traversal still has to visit; kept by the caller so that
/// consecutive packets reuse its memory.
#[derive(Debug, Default)]
pub struct PacketStack {
    /// Nodes with their lanes.
    pending: Vec<(u32, LaneMask)>,
    /// Their lanes' intervals.
    spans: Vec<Spans>,
}

/// The lanes of `mask`, lowest first.
pub fn lanes_of(mask: LaneMask) -> impl Iterator<Item = usize> {
    (0..PACKET).filter(move |k| mask & (1 << k) != 0)
}

impl Partition {
    /// Visit the blocks the rays of `lanes` in `rays` cross for `t` in `[t_min, t_max]`,
    /// front to back per ray, skipping every node `n` with `pruned[n]` (an empty slice
    /// prunes nothing). `visit(block, lanes, spans)` gets the lanes crossing the block and
    /// their intervals and returns those of them that go on (e.g. not yet opaque); a lane
    /// that stops is never visited again.
    ///
    /// When lanes would need the two children of a split in opposite orders (rays on
    /// both sides of a plane, which the rays of one camera rarely are), the packet walks
    /// that subtree one lane at a time.
    pub fn traverse_packet(
        &self,
        rays: &RayPacket,
        lanes: LaneMask,
        range: (f64, f64),
        pruned: &[bool],
        stack: &mut PacketStack,
        visit: impl FnMut(u32, LaneMask, &Spans) -> LaneMask,
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 is present (checked above).
            return unsafe { self.traverse_packet_avx2(rays, lanes, range, pruned, stack, visit) };
        }
        self.traverse_packet_with::<false>(rays, lanes, range, pruned, stack, visit)
    }

    /// [`Partition::traverse_packet`] compiled for AVX2, so that the AVX2 split inlines
    /// into the walk (called, it made the walk about 40% slower: perf on data3).
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn traverse_packet_avx2(
        &self,
        rays: &RayPacket,
        lanes: LaneMask,
        range: (f64, f64),
        pruned: &[bool],
        stack: &mut PacketStack,
        visit: impl FnMut(u32, LaneMask, &Spans) -> LaneMask,
    ) {
        self.traverse_packet_with::<true>(rays, lanes, range, pruned, stack, visit)
    }

    /// The walk of [`Partition::traverse_packet`], splitting with [`split_avx2`] if
    /// `AVX2` (which the caller must have checked), else with [`split`].
    #[inline(always)]
    fn traverse_packet_with<const AVX2: bool>(
        &self,
        rays: &RayPacket,
        lanes: LaneMask,
        range: (f64, f64),
        pruned: &[bool],
        stack: &mut PacketStack,
        mut visit: impl FnMut(u32, LaneMask, &Spans) -> LaneMask,
    ) {
        let mut span = Spans {
            t0: [0.0; PACKET],
            t1: [0.0; PACKET],
        };
        let mut mask: LaneMask = 0;
        for k in lanes_of(lanes) {
            let (o, d) = rays.ray(k);
            if let Some((ta, tb)) = self.clip(o, d, range) {
                mask |= 1 << k;
                (span.t0[k], span.t1[k]) = (ta, tb);
            }
        }
        let mut alive = mask;
        let PacketStack {
            pending,
            spans: pending_spans,
        } = stack;
        pending.clear();
        pending_spans.clear();
        let mut node = self.root;
        let (mut lo, mut hi) = (span, span);
        loop {
            mask &= alive;
            let skip = mask == 0 || pruned.get(node as usize).copied().unwrap_or(false);
            if !skip {
                match self.nodes[node as usize] {
                    Node::Split {
                        axis,
                        plane,
                        low,
                        high,
                        ..
                    } => match order(
                        mask,
                        split_lanes::<AVX2>(rays, &span, (axis as usize, plane), &mut lo, &mut hi),
                    ) {
                        Some((low_mask, high_mask, high_first)) => {
                            let (first, second) = if high_first {
                                ((high, high_mask, &hi), (low, low_mask, &lo))
                            } else {
                                ((low, low_mask, &lo), (high, high_mask, &hi))
                            };
                            if second.1 != 0 {
                                pending.push((second.0, second.1));
                                pending_spans.push(*second.2);
                            }
                            if first.1 != 0 {
                                (node, mask, span) = (first.0, first.1, *first.2);
                                continue;
                            }
                        }
                        None => {
                            for k in lanes_of(mask) {
                                let (o, d) = rays.ray(k);
                                let mut one = |b: u32, t0: f64, t1: f64| {
                                    let mut s = span;
                                    (s.t0[k], s.t1[k]) = (t0, t1);
                                    visit(b, 1 << k, &s) != 0
                                };
                                let range = (span.t0[k], span.t1[k]);
                                if !self.walk(node, o, d, range, pruned, &mut one) {
                                    alive &= !(1 << k);
                                }
                            }
                        }
                    },
                    Node::Leaf { block } => {
                        let on = visit(block, mask, &span) & mask;
                        alive &= !mask | on;
                    }
                }
            }
            match (pending.pop(), pending_spans.pop()) {
                (Some((n, m)), Some(s)) => (node, mask, span) = (n, m, s),
                _ => return,
            }
        }
    }
}

/// [`split_avx2`] if `AVX2` (the caller has checked that the CPU has it), else
/// [`split`].
#[inline(always)]
fn split_lanes<const AVX2: bool>(
    rays: &RayPacket,
    span: &Spans,
    (axis, plane): (usize, f64),
    low: &mut Spans,
    high: &mut Spans,
) -> SplitLanes {
    #[cfg(target_arch = "x86_64")]
    if AVX2 {
        // SAFETY: `AVX2` is set only where the CPU has AVX2 (see `traverse_packet`).
        return unsafe { split_avx2(rays, span, axis, plane, low, high) };
    }
    split(rays, span, axis, plane, low, high)
}

/// Lanes of a split as `split` finds them: in the low child, in the high child, crossing
/// both low first, crossing both high first (every lane, present or not).
type SplitLanes = [LaneMask; 4];

/// The lanes of `mask` in each child and whether the packet goes high first, or `None`
/// when lanes crossing both children need them in opposite orders.
fn order(
    mask: LaneMask,
    [low, high, low_first, high_first]: SplitLanes,
) -> Option<(LaneMask, LaneMask, bool)> {
    let (low_first, high_first) = (low_first & mask, high_first & mask);
    (low_first == 0 || high_first == 0).then_some((low & mask, high & mask, high_first != 0))
}

/// Each lane's intervals in the low and high children of a split at `plane` on `axis`,
/// decided as the single-ray traversal decides them, into `low` and `high`, and which
/// lanes are in which child. Every lane is computed (absent ones are masked off by the
/// caller): branches on each lane's case mispredicted more than the arithmetic costs.
fn split(
    rays: &RayPacket,
    span: &Spans,
    axis: usize,
    plane: f64,
    low: &mut Spans,
    high: &mut Spans,
) -> SplitLanes {
    let (o, d, inv) = (&rays.o[axis], &rays.d[axis], &rays.inv[axis]);
    let mut lanes = [[false; PACKET]; 4];
    for k in 0..PACKET {
        let (oa, da, ta, tb) = (o[k], d[k], span.t0[k], span.t1[k]);
        let ts = (plane - oa) * inv[k];
        let low_is_near = (oa < plane) | ((oa == plane) & (da < 0.0));
        let near_only = (da == 0.0) | (oa == plane) | (ts >= tb) | (ts < 0.0);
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
    lanes.map(|l| (0..PACKET).fold(0u8, |m, k| m | (u8::from(l[k]) << k)))
}

/// [`split`] four lanes per AVX vector, with the same comparisons (ordered, so NaN
/// compares false as in the scalar code) and the same products: bit-identical.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
fn split_avx2(
    rays: &RayPacket,
    span: &Spans,
    axis: usize,
    plane: f64,
    low: &mut Spans,
    high: &mut Spans,
) -> SplitLanes {
    use std::arch::x86_64::*;
    // SAFETY (all loads and stores): every array has eight f64, read or written four
    // at a time at offsets 0 and 4, unaligned.
    let load = |v: &[f64; PACKET], at: usize| unsafe { _mm256_loadu_pd(v.as_ptr().add(at)) };
    let store = |v: __m256d, out: &mut [f64; PACKET], at: usize| unsafe {
        _mm256_storeu_pd(out.as_mut_ptr().add(at), v)
    };
    let (p, zero) = (_mm256_set1_pd(plane), _mm256_setzero_pd());
    let ones = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    let mut lanes = [0u8; 4];
    for at in [0, 4] {
        let (oa, da) = (load(&rays.o[axis], at), load(&rays.d[axis], at));
        let (ta, tb) = (load(&span.t0, at), load(&span.t1, at));
        let ts = _mm256_mul_pd(_mm256_sub_pd(p, oa), load(&rays.inv[axis], at));
        let low_is_near = _mm256_or_pd(
            _mm256_cmp_pd::<_CMP_LT_OQ>(oa, p),
            _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_EQ_OQ>(oa, p),
                _mm256_cmp_pd::<_CMP_LT_OQ>(da, zero),
            ),
        );
        let near_only = _mm256_or_pd(
            _mm256_or_pd(
                _mm256_or_pd(
                    _mm256_cmp_pd::<_CMP_EQ_OQ>(da, zero),
                    _mm256_cmp_pd::<_CMP_EQ_OQ>(oa, p),
                ),
                _mm256_cmp_pd::<_CMP_GE_OQ>(ts, tb),
            ),
            _mm256_cmp_pd::<_CMP_LT_OQ>(ts, zero),
        );
        let far_only = _mm256_andnot_pd(near_only, _mm256_cmp_pd::<_CMP_LE_OQ>(ts, ta));
        let both = _mm256_xor_pd(_mm256_or_pd(near_only, far_only), ones);
        let near_t1 = _mm256_blendv_pd(tb, ts, both);
        let far_t0 = _mm256_blendv_pd(ta, ts, both);
        store(_mm256_blendv_pd(far_t0, ta, low_is_near), &mut low.t0, at);
        store(_mm256_blendv_pd(tb, near_t1, low_is_near), &mut low.t1, at);
        store(_mm256_blendv_pd(ta, far_t0, low_is_near), &mut high.t0, at);
        store(_mm256_blendv_pd(near_t1, tb, low_is_near), &mut high.t1, at);
        let (near_in, far_in) = (
            _mm256_xor_pd(far_only, ones),
            _mm256_xor_pd(near_only, ones),
        );
        let bits = |v: __m256d| (_mm256_movemask_pd(v) as u8) << at;
        lanes[0] |= bits(_mm256_blendv_pd(far_in, near_in, low_is_near));
        lanes[1] |= bits(_mm256_blendv_pd(near_in, far_in, low_is_near));
        lanes[2] |= bits(_mm256_and_pd(both, low_is_near));
        lanes[3] |= bits(_mm256_andnot_pd(low_is_near, both));
    }
    lanes
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::testing::SplitMix;

    /// The AVX2 split and the lane-by-lane split agree bit for bit, including rays
    /// parallel to the plane, rays starting on it and crossings at interval ends.
    #[test]
    fn avx2_split_equals_the_lane_by_lane_split() {
        if !std::is_x86_feature_detected!("avx2") {
            return;
        }
        let mut rng = SplitMix::new(5);
        // One of `choices`, or (for the last) a fresh random number in [0, 1).
        let pick = |rng: &mut SplitMix, choices: &[f64]| {
            let i = rng.range(0, choices.len() as i64 + 1) as usize;
            choices.get(i).copied().unwrap_or_else(|| rng.unit())
        };
        for _ in 0..20_000 {
            let plane = pick(&mut rng, &[0.0, 0.5, 1.0]);
            let mut rays = RayPacket::default();
            let mut span = Spans {
                t0: [0.0; PACKET],
                t1: [0.0; PACKET],
            };
            for k in 0..PACKET {
                let o = [0; 3].map(|_| pick(&mut rng, &[plane, -1.0, 2.0]));
                let d = [0; 3].map(|_| pick(&mut rng, &[0.0, -0.0, 1.0, -1.0, -0.3]));
                rays.set(k, o, d);
                let a = pick(&mut rng, &[0.0, 0.5]);
                span.t0[k] = a;
                span.t1[k] = a + pick(&mut rng, &[0.5, 1.0]);
            }
            let axis = rng.range(0, 3) as usize;
            let (mut lo, mut hi, mut lo2, mut hi2) = (span, span, span, span);
            let scalar = split(&rays, &span, axis, plane, &mut lo, &mut hi);
            // SAFETY: AVX2 is present (checked above).
            let vector = unsafe { split_avx2(&rays, &span, axis, plane, &mut lo2, &mut hi2) };
            assert_eq!(scalar, vector);
            let bits = |s: &Spans| {
                s.t0.iter()
                    .chain(&s.t1)
                    .map(|v| v.to_bits())
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(&lo), bits(&lo2));
            assert_eq!(bits(&hi), bits(&hi2));
        }
    }
}
