//! Box outlines drawn into 8-bit RGB buffers: every block's (or patch's) box projected
//! through the camera, its twelve edges drawn one pixel wide, coloured by level from a
//! fixed palette and clipped to the image. For figures (the paper's Figure 6, left
//! panel) and for the viewer's overlay.

use super::{Image, ToneMap, to_rgb8};
use crate::Hierarchy;
use crate::Result;
use crate::camera::{Camera, Frame};
use crate::partition::Partition;

/// Outline colours by level (level `l` takes entry `l` modulo the length): distinct,
/// saturated and readable over dark and light images.
pub const LEVEL_COLOURS: [[u8; 3]; 8] = [
    [80, 160, 255],
    [60, 220, 90],
    [255, 210, 40],
    [255, 110, 40],
    [240, 40, 120],
    [180, 90, 255],
    [40, 230, 230],
    [255, 255, 255],
];

/// The outline colour of `level`.
pub fn level_colour(level: u32) -> [u8; 3] {
    LEVEL_COLOURS[level as usize % LEVEL_COLOURS.len()]
}

/// An 8-bit RGB buffer to draw into: `3 * width * height` bytes, row 0 at the top (as
/// [`to_rgb8`] gives them).
pub struct Canvas<'a> {
    rgb: &'a mut [u8],
    width: u32,
    height: u32,
}

impl<'a> Canvas<'a> {
    /// Wrap `rgb`; `None` unless it holds exactly `width * height` pixels.
    pub fn new(rgb: &'a mut [u8], width: u32, height: u32) -> Option<Canvas<'a>> {
        (rgb.len() == 3 * width as usize * height as usize).then_some(Canvas { rgb, width, height })
    }

    fn put(&mut self, x: f64, y: f64, colour: [u8; 3]) {
        if x >= 0.0 && y >= 0.0 && x < self.width as f64 && y < self.height as f64 {
            let i = 3 * (y as usize * self.width as usize + x as usize);
            self.rgb[i..i + 3].copy_from_slice(&colour);
        }
    }

    /// A segment between two points in pixel units, clipped to the image first (so far
    /// off-screen end points cost nothing).
    fn line(&mut self, a: [f64; 2], b: [f64; 2], colour: [u8; 3]) {
        let Some((a, b)) = clip_to_rect(a, b, [self.width as f64, self.height as f64]) else {
            return;
        };
        let steps = (b[0] - a[0]).abs().max((b[1] - a[1]).abs()).ceil().max(1.0);
        // At most the image's diagonal after clipping: bounded by the image size.
        for i in 0..=steps as u64 {
            let f = i as f64 / steps;
            self.put(a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), colour);
        }
    }

    /// The twelve edges of the box `lo..hi` (physical coordinates) seen through `frame`
    /// (made for this canvas's size), in `colour`. Edges behind a perspective eye are
    /// cut at a near plane.
    pub fn draw_box(&mut self, frame: &Frame, lo: [f64; 3], hi: [f64; 3], colour: [u8; 3]) {
        for (p, q) in box_edges(frame, self.width, self.height, lo, hi) {
            self.line(p, q, colour);
        }
    }

    /// Every block of `partition`, coloured by level, coarse levels first so that finer
    /// outlines stay on top.
    pub fn draw_blocks(&mut self, frame: &Frame, partition: &Partition) {
        let mut blocks: Vec<_> = partition.blocks().iter().collect();
        blocks.sort_by_key(|b| b.level);
        for b in blocks {
            let (lo, hi) = partition.block_bounds(b);
            self.draw_box(frame, lo, hi, level_colour(b.level));
        }
    }

    /// Every patch of `h`, coloured by level, coarse levels first.
    pub fn draw_patches(&mut self, frame: &Frame, h: &Hierarchy) {
        let prob_lo = h.geometry().prob_lo;
        for (l, level) in h.levels().iter().enumerate() {
            let dx = level.dx();
            for p in level.patches() {
                let at = |i: [i64; 3]| [0, 1, 2].map(|a| prob_lo[a] + i[a] as f64 * dx[a]);
                self.draw_box(frame, at(p.bx.lo), at(p.bx.hi), level_colour(l as u32));
            }
        }
    }
}

/// The edges of the box `lo..hi` (physical coordinates) as `frame` sees them in an image
/// of `width` x `height` pixels: up to twelve segments in pixel coordinates (x right, y
/// down, the top-left corner at 0, 0), cut at a near plane where they pass behind a
/// perspective eye and not clipped to the image (a window draws them with its own
/// painter, which clips).
pub fn box_edges(
    frame: &Frame,
    width: u32,
    height: u32,
    lo: [f64; 3],
    hi: [f64; 3],
) -> Vec<([f64; 2], [f64; 2])> {
    let corner = |i: usize| [0, 1, 2].map(|a| if i >> a & 1 == 1 { hi[a] } else { lo[a] });
    let view = View::new(frame, width, height);
    let mut edges = Vec::with_capacity(12);
    for i in 0..8 {
        for a in 0..3 {
            if i >> a & 1 == 0 {
                let j = i | 1 << a;
                edges.extend(view.project_segment(corner(i), corner(j)));
            }
        }
    }
    edges
}

/// `image` tone-mapped with `tone`, with every block of `partition` outlined by level
/// as `camera` sees it: RGB8 bytes, row 0 at the top.
pub fn blocks_over(
    image: &Image,
    tone: &ToneMap,
    camera: &Camera,
    partition: &Partition,
) -> Result<Vec<u8>> {
    let (w, h) = (image.width(), image.height());
    let frame = camera.frame(w, h)?;
    let mut rgb = to_rgb8(image, tone);
    Canvas::new(&mut rgb, w, h)
        .expect("to_rgb8 gives three bytes per pixel")
        .draw_blocks(&frame, partition);
    Ok(rgb)
}

/// The camera's projection into pixel coordinates.
struct View {
    position: [f64; 3],
    axes: [[f64; 3]; 3],
    /// Pixels per unit of image-plane coordinate, per axis.
    scale: [f64; 2],
    size: [f64; 2],
    perspective: bool,
}

/// Distance of the near plane in front of a perspective eye, relative to the image
/// plane at distance 1: a segment behind it is cut there.
const NEAR: f64 = 1e-6;

impl View {
    fn new(frame: &Frame, width: u32, height: u32) -> View {
        let (hw, hh) = frame.half_extent();
        let size = [width as f64, height as f64];
        View {
            position: frame.position(),
            axes: [frame.right(), frame.up(), frame.forward()],
            scale: [0.5 * size[0] / hw, 0.5 * size[1] / hh],
            size,
            perspective: frame.is_perspective(),
        }
    }

    /// Camera coordinates (right, up, forward) of a world point.
    fn camera(&self, p: [f64; 3]) -> [f64; 3] {
        let v = [0, 1, 2].map(|a| p[a] - self.position[a]);
        self.axes
            .map(|ax| ax[0] * v[0] + ax[1] * v[1] + ax[2] * v[2])
    }

    /// Pixel coordinates of camera coordinates in front of the eye, as `Frame::ray`
    /// inverts them.
    fn pixel(&self, c: [f64; 3]) -> [f64; 2] {
        let (sx, sy) = if self.perspective {
            (c[0] / c[2], c[1] / c[2])
        } else {
            (c[0], c[1])
        };
        [
            0.5 * self.size[0] + sx * self.scale[0],
            0.5 * self.size[1] - sy * self.scale[1],
        ]
    }

    fn project_segment(&self, a: [f64; 3], b: [f64; 3]) -> Option<([f64; 2], [f64; 2])> {
        let (mut p, mut q) = (self.camera(a), self.camera(b));
        if self.perspective {
            if p[2] < NEAR && q[2] < NEAR {
                return None;
            }
            // Cut the part behind the near plane.
            let cut = |from: [f64; 3], to: [f64; 3]| {
                let f = (NEAR - from[2]) / (to[2] - from[2]);
                [0, 1, 2].map(|i| from[i] + f * (to[i] - from[i]))
            };
            if p[2] < NEAR {
                p = cut(p, q);
            } else if q[2] < NEAR {
                q = cut(q, p);
            }
        }
        Some((self.pixel(p), self.pixel(q)))
    }
}

/// Liang–Barsky: the part of segment `a..b` inside `[0, size]`, if any.
fn clip_to_rect(a: [f64; 2], b: [f64; 2], size: [f64; 2]) -> Option<([f64; 2], [f64; 2])> {
    let d = [b[0] - a[0], b[1] - a[1]];
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for axis in 0..2 {
        for (p, q) in [(-d[axis], a[axis]), (d[axis], size[axis] - a[axis])] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let t = q / p;
                if p < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
        }
    }
    // NaN (a point at infinity) draws nothing.
    if t0.partial_cmp(&t1).is_none_or(|o| o.is_gt()) {
        return None;
    }
    let at = |t: f64| [a[0] + t * d[0], a[1] + t * d[1]];
    Some((at(t0), at(t1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_has_twelve_edges_at_its_projected_corners() {
        use crate::camera::{Camera, Lens};
        let camera = Camera {
            position: [0.5, 0.5, 5.0],
            look_at: [0.5, 0.5, 0.5],
            up: [0.0, 1.0, 0.0],
            lens: Lens::Orthographic { width: 1.0 },
        };
        let frame = camera.frame(100, 100).unwrap();
        let edges = box_edges(&frame, 100, 100, [0.25; 3], [0.75; 3]);
        assert_eq!(edges.len(), 12);
        // Seen along z, every end is one of the square's corners at 25 or 75 pixels.
        for (a, b) in edges {
            for p in [a, b] {
                for c in p {
                    assert!((c - 25.0).abs() < 1e-9 || (c - 75.0).abs() < 1e-9, "{p:?}");
                }
            }
        }
    }

    #[test]
    fn segments_are_clipped_to_the_image() {
        let (a, b) = clip_to_rect([-10.0, 5.0], [20.0, 5.0], [10.0, 10.0]).unwrap();
        assert_eq!((a, b), ([0.0, 5.0], [10.0, 5.0]));
        assert!(clip_to_rect([-5.0, -5.0], [-1.0, 20.0], [10.0, 10.0]).is_none());
        let mut rgb = vec![0u8; 3 * 10 * 10];
        let mut c = Canvas::new(&mut rgb, 10, 10).unwrap();
        c.line([-1e12, 2.5], [1e12, 2.5], [255, 0, 0]);
        let row: Vec<u8> = (0..10).map(|x| rgb[3 * (2 * 10 + x)]).collect();
        assert_eq!(row, vec![255; 10]);
        assert_eq!(rgb.iter().filter(|&&v| v == 255).count(), 10);
    }
}
