//! Which pixels a box can cover in a frame: the rectangle around the projection of its
//! corners, so that a region's pass visits only the tiles its rays can meet.

use crate::camera::Frame;

/// A half-open rectangle of pixels `[x0, x1) × [y0, y1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelRect {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl PixelRect {
    /// The whole image of `frame`.
    pub fn all(frame: &Frame) -> PixelRect {
        PixelRect {
            x0: 0,
            y0: 0,
            x1: frame.width(),
            y1: frame.height(),
        }
    }

    /// True when `(x, y)` is inside.
    pub fn contains(&self, x: u32, y: u32) -> bool {
        (self.x0..self.x1).contains(&x) && (self.y0..self.y1).contains(&y)
    }

    /// Pixels whose rays may meet the box `[lo, hi]`, padded by two pixels against
    /// rounding; the whole image when a perspective eye is not in front of every corner.
    pub fn of_box(frame: &Frame, lo: [f64; 3], hi: [f64; 3]) -> Option<PixelRect> {
        let (w, h) = (frame.width() as f64, frame.height() as f64);
        let (hw, hh) = frame.half_extent();
        let (pos, axes) = (
            frame.position(),
            [frame.right(), frame.up(), frame.forward()],
        );
        let (mut min, mut max) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for corner in 0..8 {
            let p = [0, 1, 2].map(|a| if corner >> a & 1 == 0 { lo[a] } else { hi[a] });
            let v = [0, 1, 2].map(|a| p[a] - pos[a]);
            let c = axes.map(|ax| ax[0] * v[0] + ax[1] * v[1] + ax[2] * v[2]);
            let (sx, sy) = if frame.is_perspective() {
                // A corner near or behind the eye projects without bound.
                let ahead = c[2] > 1e-9 * (c[0].abs() + c[1].abs() + 1e-300);
                if !ahead {
                    return Some(PixelRect::all(frame));
                }
                (c[0] / c[2], c[1] / c[2])
            } else {
                (c[0], c[1])
            };
            // Inverse of `Frame::ray`'s image-plane coordinates.
            let x = 0.5 * w * (sx / hw + 1.0);
            let y = 0.5 * h * (1.0 - sy / hh);
            if !(x.is_finite() && y.is_finite()) {
                return Some(PixelRect::all(frame));
            }
            min = [min[0].min(x), min[1].min(y)];
            max = [max[0].max(x), max[1].max(y)];
        }
        let clamp = |v: f64, n: f64| v.clamp(0.0, n) as u32;
        let rect = PixelRect {
            x0: clamp(min[0].floor() - 2.0, w),
            y0: clamp(min[1].floor() - 2.0, h),
            x1: clamp(max[0].ceil() + 2.0, w),
            y1: clamp(max[1].ceil() + 2.0, h),
        };
        (rect.x0 < rect.x1 && rect.y0 < rect.y1).then_some(rect)
    }
}
