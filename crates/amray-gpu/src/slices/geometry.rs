//! The slices' polygons, built on the host each frame (docs/design.md §7.1): blocks back
//! to front (`Partition::view_order` reversed), each block's planes `z = (k + ½) h_l` of
//! its level that meet its box in descending k, each plane clipped to the box and to the
//! screen, as triangles in normalised device coordinates carrying the slice's block and
//! k.
//!
//! On the host rather than in a vertex shader: the clipping is a few lines of f64 here,
//! testable without an adapter, and reading the boxes in the vertex stage would need
//! vertex-stage storage, which downlevel adapters lack.
//!
//! Each box is dilated by [`DILATE`] cells before clipping, so a rasteriser's edge ties
//! never drop a pixel whose ray meets the plane inside the box: the fragment shader
//! decides coverage itself, by the half-open box.

use amray::camera::Frame;
use amray::partition::{Partition, Viewpoint};

/// How far each box is grown before clipping, in cells of its level.
pub(crate) const DILATE: f64 = 0.125;

/// Polygons are clipped to this square in NDC (a little beyond the screen's [-1, 1]), so
/// that slices just in front of a perspective eye give no huge coordinates.
const SCREEN: f64 = 1.0 + 1.0 / 64.0;

/// One vertex: its position in NDC and its slice (block, k as `i32` bits).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Vertex {
    pub ndc: [f32; 2],
    pub slice: [u32; 2],
}

/// A frame's slices: the triangles, in drawing order, and how many slices they make.
#[derive(Debug, Default)]
pub(crate) struct SliceGeometry {
    pub vertices: Vec<Vertex>,
    pub slices: u64,
    /// True when the view needed more than the vertices allowed: `vertices` then holds
    /// only a prefix, which must not be drawn.
    pub over_budget: bool,
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl SliceGeometry {
    /// The slices of the blocks `draw` accepts, seen through `frame`, at `step` cells of
    /// each level.
    pub fn build(
        part: &Partition,
        frame: &Frame,
        step: f64,
        max_vertices: usize,
        draw: impl Fn(u32) -> bool,
    ) -> Self {
        let e = frame.position();
        let (f, right, up) = (frame.forward(), frame.right(), frame.up());
        let (hw, hh) = frame.half_extent();
        let perspective = frame.is_perspective();
        let view = if perspective {
            Viewpoint::Eye(e)
        } else {
            Viewpoint::Direction(f)
        };
        let mut out = SliceGeometry::default();
        let mut points: Vec<[f64; 2]> = Vec::with_capacity(16);
        for b in part.view_order(view).into_iter().rev() {
            if !draw(b) {
                continue;
            }
            let block = &part.blocks()[b as usize];
            let dx = part.level_dx()[block.level as usize];
            let h = step * dx[0].min(dx[1]).min(dx[2]);
            let (lo, hi) = part.block_bounds(block);
            let lo: [f64; 3] = std::array::from_fn(|a| lo[a] - DILATE * dx[a] - e[a]);
            let hi: [f64; 3] = std::array::from_fn(|a| hi[a] + DILATE * dx[a] - e[a]);
            let corner = |i: usize| -> [f64; 3] {
                std::array::from_fn(|a| if i >> a & 1 == 1 { hi[a] } else { lo[a] })
            };
            let z: [f64; 8] = std::array::from_fn(|i| dot(corner(i), f));
            let (z_lo, z_hi) = z
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            let mut k_lo = (z_lo / h - 0.5).ceil();
            let k_hi = (z_hi / h - 0.5).floor();
            if perspective {
                // Planes behind the eye are met by no ray (t < 0).
                k_lo = k_lo.max(0.0);
            }
            // NaN bounds (a degenerate frame) compare false: no slices.
            let in_range = k_lo <= k_hi && k_lo >= i32::MIN as f64 && k_hi <= i32::MAX as f64;
            if !in_range {
                continue;
            }
            let mut k = k_hi;
            while k >= k_lo {
                let zk = (k + 0.5) * h;
                points.clear();
                // The plane meets the box's 12 edges (corner pairs differing in one bit).
                for i in 0..8 {
                    for a in 0..3 {
                        let j = i | 1 << a;
                        if j == i || (z[i] - zk) * (z[j] - zk) > 0.0 || z[i] == z[j] {
                            continue;
                        }
                        let s = (zk - z[i]) / (z[j] - z[i]);
                        let (p, q) = (corner(i), corner(j));
                        let x: [f64; 3] = std::array::from_fn(|c| p[c] + s * (q[c] - p[c]));
                        let (sx, sy) = if perspective {
                            (dot(x, right) / zk, dot(x, up) / zk)
                        } else {
                            (dot(x, right), dot(x, up))
                        };
                        points.push([sx / hw, sy / hh]);
                    }
                }
                convex_order(&mut points);
                clip_to_square(&mut points, SCREEN);
                if points.len() >= 3 {
                    // A fine step over a large dataset can ask for more vertices than
                    // memory holds: stop at the budget rather than grow without bound.
                    if out.vertices.len() + 3 * (points.len() - 2) > max_vertices {
                        out.over_budget = true;
                        return out;
                    }
                    let slice = [b, (k as i32) as u32];
                    let v = |p: [f64; 2]| Vertex {
                        ndc: [p[0] as f32, p[1] as f32],
                        slice,
                    };
                    for w in 1..points.len() - 1 {
                        out.vertices
                            .extend([v(points[0]), v(points[w]), v(points[w + 1])]);
                    }
                    out.slices += 1;
                }
                k -= 1.0;
            }
        }
        out
    }
}

/// Order the points of a convex polygon by angle around their centroid.
fn convex_order(points: &mut [[f64; 2]]) {
    if points.is_empty() {
        return;
    }
    let n = points.len() as f64;
    let cx = points.iter().map(|p| p[0]).sum::<f64>() / n;
    let cy = points.iter().map(|p| p[1]).sum::<f64>() / n;
    points.sort_by(|a, b| {
        let ta = (a[1] - cy).atan2(a[0] - cx);
        let tb = (b[1] - cy).atan2(b[0] - cx);
        ta.total_cmp(&tb)
    });
}

/// Sutherland–Hodgman: the convex polygon `points` clipped to `[-s, s]²`.
fn clip_to_square(points: &mut Vec<[f64; 2]>, s: f64) {
    for (axis, sign) in [(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)] {
        if points.is_empty() {
            return;
        }
        let inside = |p: &[f64; 2]| sign * p[axis] <= s;
        let input = std::mem::take(points);
        for (i, p) in input.iter().enumerate() {
            let q = &input[(i + 1) % input.len()];
            if inside(p) {
                points.push(*p);
            }
            if inside(p) != inside(q) {
                let t = (sign * s - p[axis]) / (q[axis] - p[axis]);
                points.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use amray::camera::Camera;

    fn area(tri: &[Vertex]) -> f64 {
        tri.chunks_exact(3)
            .map(|t| {
                let [a, b, c] = [t[0].ndc, t[1].ndc, t[2].ndc].map(|p| p.map(f64::from));
                0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])).abs()
            })
            .sum()
    }

    /// A square clipped to a smaller one is the smaller one.
    #[test]
    fn clipping_keeps_the_inside() {
        let mut p = vec![[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]];
        clip_to_square(&mut p, 1.0);
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for q in &p {
            for a in 0..2 {
                lo[a] = lo[a].min(q[a]);
                hi[a] = hi[a].max(q[a]);
            }
        }
        assert_eq!((lo, hi), ([-1.0; 2], [1.0; 2]), "{p:?}");
    }

    /// An axis view of a one-level domain: every block's slices cover its projected
    /// (dilated) face, one plane per step, drawn back to front (k descending within a
    /// block, blocks in reversed view order).
    #[test]
    fn an_axis_view_slices_every_block_at_its_step() {
        let h = amray::synth::Preset::Data1
            .generate(&amray::synth::SynthOptions::default())
            .unwrap();
        let part = Partition::build(&h);
        let camera = Camera::axis_view(amray::camera::Axis::Z, h.geometry());
        let frame = camera.frame(64, 64).unwrap();
        let g = SliceGeometry::build(&part, &frame, 0.5, usize::MAX, |b| b == 0);
        let block = &part.blocks()[0];
        let dx = part.level_dx()[block.level as usize];
        let (lo, hi) = part.block_bounds(block);
        // Two planes per cell along the view axis, none outside the box.
        let cells = (block.bx.hi[2] - block.bx.lo[2]) as u64;
        assert!(
            g.slices >= 2 * cells && g.slices <= 2 * cells + 1,
            "{}",
            g.slices
        );
        let (hw, hh) = frame.half_extent();
        let face = ((hi[0] - lo[0] + 2.0 * DILATE * dx[0]) / hw)
            * ((hi[1] - lo[1] + 2.0 * DILATE * dx[1]) / hh);
        let per_slice = area(&g.vertices) / g.slices as f64;
        assert!(
            (per_slice - face.min(4.0 * SCREEN * SCREEN)).abs() < 1e-4 * face,
            "{per_slice} {face}"
        );
        let ks: Vec<i32> = g.vertices.iter().map(|v| v.slice[1] as i32).collect();
        assert!(ks.windows(2).all(|w| w[0] >= w[1]), "k descends");
        let all = SliceGeometry::build(&part, &frame, 0.5, usize::MAX, |_| true);
        assert!(!all.over_budget);
        // A budget below what the view needs stops the build, never exceeding it.
        let cut = SliceGeometry::build(&part, &frame, 0.5, all.vertices.len() - 1, |_| true);
        assert!(cut.over_budget && cut.vertices.len() < all.vertices.len());
        let order: Vec<u32> = part
            .view_order(Viewpoint::Direction(frame.forward()))
            .into_iter()
            .rev()
            .collect();
        let mut seen: Vec<u32> = all.vertices.iter().map(|v| v.slice[0]).collect();
        seen.dedup();
        assert_eq!(seen, order);
    }
}
