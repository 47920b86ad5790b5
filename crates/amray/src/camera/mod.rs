//! Cameras (docs/design.md §8, yt's Camera/Lens split): where the viewer is, and the lens that
//! turns a pixel into a ray. Axis-aligned presets are oriented like yt's projections.

mod path;

use serde::{Deserialize, Serialize};

pub use path::{CameraPath, rotate};

use crate::{Error, Geometry, Result};

/// How rays are made from pixels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Lens {
    /// Rays from the eye through the image plane.
    Perspective {
        /// Vertical field of view in degrees.
        fov_y: f64,
    },
    /// Parallel rays along the view direction ("plane-parallel" in yt).
    Orthographic {
        /// Width of the view in physical units; the height follows from square pixels.
        width: f64,
    },
}

/// Where the viewer is and what it looks at.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    /// Eye position (perspective) or a point on the image plane (orthographic).
    pub position: [f64; 3],
    /// The point at the centre of the image.
    pub look_at: [f64; 3],
    /// The direction that appears up in the image.
    pub up: [f64; 3],
    /// How rays are made.
    pub lens: Lens,
}

/// An axis to look along for the axis-aligned presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Look along x: the image's horizontal axis is +y, vertical +z.
    X,
    /// Look along y: horizontal +z, vertical +x.
    Y,
    /// Look along z: horizontal +x, vertical +y.
    Z,
}

impl Axis {
    /// (view axis, image horizontal axis, image vertical axis), as yt's projections.
    pub fn axes(self) -> (usize, usize, usize) {
        match self {
            Axis::X => (0, 1, 2),
            Axis::Y => (1, 2, 0),
            Axis::Z => (2, 0, 1),
        }
    }
}

/// A camera made ready for an image size: an orthonormal basis and pixel mapping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    position: [f64; 3],
    right: [f64; 3],
    up: [f64; 3],
    forward: [f64; 3],
    half_width: f64,
    half_height: f64,
    width: u32,
    height: u32,
    perspective: bool,
    /// Set when the camera's up was parallel to the view direction and another was chosen.
    pub up_replaced: Option<[f64; 3]>,
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn normalize(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    a.map(|v| v / n)
}

impl Camera {
    /// An orthographic camera looking along `axis` that frames the whole domain: the view
    /// comes from the +axis side, so the image axes are right-handed with the view.
    pub fn axis_view(axis: Axis, geometry: &Geometry) -> Camera {
        let (v, h, u) = axis.axes();
        let ext = geometry.extent();
        let centre = [0, 1, 2].map(|a| 0.5 * (geometry.prob_lo[a] + geometry.prob_hi[a]));
        let mut position = centre;
        position[v] = geometry.prob_hi[v] + ext[v];
        let mut up = [0.0; 3];
        up[u] = 1.0;
        Camera {
            position,
            look_at: centre,
            up,
            lens: Lens::Orthographic { width: ext[h] },
        }
    }

    /// An orthographic camera looking along `axis` that shows the whole domain in a
    /// `width` x `height` image with square pixels, centred: the domain spans the image's
    /// width or its height, whichever is tighter, and the rest is empty margin
    /// (letterboxed, as yt's projection plots are).
    pub fn axis_view_fitting(axis: Axis, geometry: &Geometry, width: u32, height: u32) -> Camera {
        let (_, h, u) = axis.axes();
        let ext = geometry.extent();
        let aspect = f64::from(width.max(1)) / f64::from(height.max(1));
        Camera {
            lens: Lens::Orthographic {
                width: ext[h].max(ext[u] * aspect),
            },
            ..Camera::axis_view(axis, geometry)
        }
    }

    /// Image height in pixels that gives square pixels over the domain for `axis_view`.
    pub fn axis_view_height(axis: Axis, geometry: &Geometry, width: u32) -> u32 {
        let (_, h, u) = axis.axes();
        let ext = geometry.extent();
        ((width as f64 * ext[u] / ext[h]).round() as u32).max(1)
    }

    /// A perspective camera that sees the whole domain from a three-quarter view.
    pub fn overview(geometry: &Geometry, fov_y: f64) -> Camera {
        let ext = geometry.extent();
        let centre = [0, 1, 2].map(|a| 0.5 * (geometry.prob_lo[a] + geometry.prob_hi[a]));
        let radius = 0.5 * norm(ext);
        let distance = radius / (0.5 * fov_y.to_radians()).sin();
        let dir = normalize([1.0, 0.8, 0.6]);
        Camera {
            position: [0, 1, 2].map(|a| centre[a] + distance * dir[a]),
            look_at: centre,
            up: [0.0, 0.0, 1.0],
            lens: Lens::Perspective { fov_y },
        }
    }

    /// Prepare the camera for a `width` x `height` image. Fails only when the position
    /// equals the look-at point; an up vector parallel to the view is replaced.
    pub fn frame(&self, width: u32, height: u32) -> Result<Frame> {
        let bad = |what: String| Err(Error::InvalidScene { what });
        let view = sub(self.look_at, self.position);
        let dist = norm(view);
        if !(dist > 0.0 && dist.is_finite()) {
            return bad(format!(
                "camera position {:?} and look-at {:?} must be finite and differ",
                self.position, self.look_at
            ));
        }
        // Every renderer sizes its image from the frame: refuse sizes that cannot be
        // allocated here, whichever front end asked.
        crate::scene::ImageSize { width, height }.check()?;
        self.lens.check()?;
        let forward = view.map(|v| v / dist);
        let mut up = self.up;
        let mut up_replaced = None;
        let c = cross(forward, up);
        if norm(c) < 1e-9 * norm(up).max(1e-300) || norm(up) == 0.0 {
            // Pick the world axis least aligned with the view direction.
            let a = (0..3)
                .min_by(|&i, &j| forward[i].abs().total_cmp(&forward[j].abs()))
                .unwrap_or(2);
            up = [0.0; 3];
            up[a] = 1.0;
            up_replaced = Some(up);
        }
        let right = normalize(cross(forward, up));
        let up = cross(right, forward);
        let aspect = height as f64 / width as f64;
        let (half_width, perspective) = match self.lens {
            Lens::Perspective { fov_y } => {
                let half_h = (0.5 * fov_y.to_radians()).tan();
                (half_h / aspect, true)
            }
            Lens::Orthographic { width: w } => (0.5 * w, false),
        };
        Ok(Frame {
            position: self.position,
            right,
            up,
            forward,
            half_width,
            half_height: half_width * aspect,
            width,
            height,
            perspective,
            up_replaced,
        })
    }
}

impl Frame {
    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// True for a perspective lens.
    pub fn is_perspective(&self) -> bool {
        self.perspective
    }

    /// The eye position.
    pub fn position(&self) -> [f64; 3] {
        self.position
    }

    /// Unit view direction.
    pub fn forward(&self) -> [f64; 3] {
        self.forward
    }

    /// Unit vector to the image's right.
    pub fn right(&self) -> [f64; 3] {
        self.right
    }

    /// Unit vector up in the image.
    pub fn up(&self) -> [f64; 3] {
        self.up
    }

    /// Half the image plane's width and height, as [`ray`](Self::ray) scales them: world
    /// units for an orthographic lens, tangents of the half angles for a perspective one.
    /// Renderers that generate rays elsewhere (the GPU) need these to match `ray` exactly.
    pub fn half_extent(&self) -> (f64, f64) {
        (self.half_width, self.half_height)
    }

    /// The ray through image point `(x, y)` in pixel units (`(0.5, 0.5)` is the centre
    /// of the top-left pixel): origin and unit direction. Orthographic origins lie on the
    /// image plane through the camera position.
    pub fn ray(&self, x: f64, y: f64) -> ([f64; 3], [f64; 3]) {
        let sx = (2.0 * x / self.width as f64 - 1.0) * self.half_width;
        let sy = (1.0 - 2.0 * y / self.height as f64) * self.half_height;
        if self.perspective {
            let d = [0, 1, 2].map(|a| self.forward[a] + sx * self.right[a] + sy * self.up[a]);
            (self.position, normalize(d))
        } else {
            let o = [0, 1, 2].map(|a| self.position[a] + sx * self.right[a] + sy * self.up[a]);
            (o, self.forward)
        }
    }

    /// [`ray`](Self::ray) for `N` image points at once, as origins and directions per
    /// axis with one lane per point: the same operations in the same order, bit for bit,
    /// written lane by lane so that a caller compiled for a vector ISA gets its divisions
    /// and square roots several at a time (inlined for that reason).
    #[inline(always)]
    pub fn rays<const N: usize>(&self, x: [f64; N], y: [f64; N]) -> [[[f64; N]; 3]; 2] {
        let (w, h) = (self.width as f64, self.height as f64);
        let mut sx = [0.0; N];
        let mut sy = [0.0; N];
        for k in 0..N {
            sx[k] = (2.0 * x[k] / w - 1.0) * self.half_width;
            sy[k] = (1.0 - 2.0 * y[k] / h) * self.half_height;
        }
        let mut plane = [[0.0; N]; 3];
        for (a, plane) in plane.iter_mut().enumerate() {
            let base = if self.perspective {
                self.forward[a]
            } else {
                self.position[a]
            };
            for k in 0..N {
                plane[k] = base + sx[k] * self.right[a] + sy[k] * self.up[a];
            }
        }
        if !self.perspective {
            return [plane, self.forward.map(|f| [f; N])];
        }
        let mut length = [0.0; N];
        for k in 0..N {
            let [x, y, z] = [plane[0][k], plane[1][k], plane[2][k]];
            length[k] = (x * x + y * y + z * z).sqrt();
        }
        for plane in &mut plane {
            for k in 0..N {
                plane[k] /= length[k];
            }
        }
        [self.position.map(|p| [p; N]), plane]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::IBox;

    fn geometry() -> Geometry {
        Geometry {
            prob_lo: [0.0, -1.0, 2.0],
            prob_hi: [2.0, 3.0, 3.0],
            domain: IBox::new([0; 3], [8, 16, 4]),
        }
    }

    #[test]
    fn z_view_has_x_right_and_y_up_with_row_zero_on_top() {
        let g = geometry();
        let cam = Camera::axis_view(Axis::Z, &g);
        let h = Camera::axis_view_height(Axis::Z, &g, 20);
        assert_eq!(h, 40);
        let f = cam.frame(20, h).unwrap();
        let (o_tl, d) = f.ray(0.5, 0.5);
        let (o_br, _) = f.ray(19.5, 39.5);
        assert_eq!(d, [0.0, 0.0, -1.0]);
        assert!(o_tl[0] < o_br[0], "x grows to the right");
        assert!(o_tl[1] > o_br[1], "y grows upwards, row 0 on top");
        // The pixel centres span the domain exactly with square pixels.
        assert!((o_tl[0] - 0.05).abs() < 1e-12 && (o_tl[1] - 2.95).abs() < 1e-12);
    }

    #[test]
    fn x_and_y_views_follow_yt() {
        let g = geometry();
        for (axis, right, up) in [(Axis::X, 1, 2), (Axis::Y, 2, 0)] {
            let f = Camera::axis_view(axis, &g).frame(10, 10).unwrap();
            let (a, _) = f.ray(0.5, 5.0);
            let (b, _) = f.ray(9.5, 5.0);
            assert!(b[right] > a[right], "{axis:?}: horizontal axis");
            let (c, _) = f.ray(5.0, 0.5);
            let (e, _) = f.ray(5.0, 9.5);
            assert!(c[up] > e[up], "{axis:?}: vertical axis");
        }
    }

    #[test]
    fn up_parallel_to_view_is_replaced() {
        let cam = Camera {
            position: [0.0, 0.0, 5.0],
            look_at: [0.0; 3],
            up: [0.0, 0.0, 1.0],
            lens: Lens::Perspective { fov_y: 40.0 },
        };
        let f = cam.frame(8, 8).unwrap();
        assert!(f.up_replaced.is_some());
        let (_, d) = f.ray(4.0, 4.0);
        assert!((d[2] + 1.0).abs() < 1e-12);
        assert!(d.iter().all(|v| v.is_finite()));
    }

    /// `rays` is `ray` lane by lane, bit for bit, for both lenses and odd image sizes.
    #[test]
    fn rays_equal_ray_lane_by_lane() {
        let lenses = [
            Lens::Perspective { fov_y: 37.0 },
            Lens::Orthographic { width: 3.3 },
        ];
        for lens in lenses {
            let cam = Camera {
                position: [0.3, -2.0, 1.7],
                look_at: [0.1, 0.2, 0.4],
                up: [0.2, 0.0, 1.0],
                lens,
            };
            let f = cam.frame(37, 23).unwrap();
            let x: [f64; 8] = std::array::from_fn(|k| 0.5 + 4.7 * k as f64);
            let y: [f64; 8] = std::array::from_fn(|k| 22.5 - 2.9 * k as f64);
            let [o, d] = f.rays(x, y);
            for k in 0..8 {
                let (want_o, want_d) = f.ray(x[k], y[k]);
                let bits = |v: [f64; 3]| v.map(f64::to_bits);
                assert_eq!(bits([o[0][k], o[1][k], o[2][k]]), bits(want_o), "{lens:?}");
                assert_eq!(bits([d[0][k], d[1][k], d[2][k]]), bits(want_d), "{lens:?}");
            }
        }
    }
}
