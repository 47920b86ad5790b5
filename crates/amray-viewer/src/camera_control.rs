//! The camera maths behind the mouse and keys (orbit, pan, zoom, axis views, lens
//! switches), in plain Rust on [`amray::camera::Camera`] so that it is tested without a
//! window. Every function returns a camera that [`Camera::frame`] accepts when its input
//! did: the eye never reaches the look-at point and an orthographic width stays
//! positive.

use amray::Geometry;
use amray::camera::{Axis, Camera, Lens, rotate};

/// Radians of orbit per pixel dragged.
pub const ORBIT_PER_PIXEL: f64 = 0.01;
/// Zoom factor per wheel "point" (egui reports about 50 points a notch): `exp(-k Δ)`.
pub const ZOOM_PER_POINT: f64 = 0.002;
/// The closest the eye comes to the look-at point, as a fraction of the distance it
/// had: one zoom step shrinks the distance by at most this factor.
const MIN_ZOOM_FACTOR: f64 = 1e-3;
/// The smallest distance to the look-at point (or orthographic width) a zoom reaches,
/// relative to the look-at point's distance from the origin: closer, the eye's position
/// can no longer be told from the look-at point in f64.
const MIN_RELATIVE_DISTANCE: f64 = 1e-9;
/// The same floor where the look-at point is the origin.
const MIN_DISTANCE: f64 = 1e-150;

/// How close (radians) an orbit may bring the view direction to the up vector; the
/// pitch stops there rather than flipping the image over the pole.
const POLE_MARGIN: f64 = 0.02;

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    a.map(|v| v * s)
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn length(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let n = length(a);
    (n > 0.0 && n.is_finite()).then(|| scale(a, 1.0 / n))
}

/// The distance from the eye to the look-at point.
pub fn distance(c: &Camera) -> f64 {
    length(sub(c.position, c.look_at))
}

/// Turn the eye about the look-at point: `dx` pixels about the camera's up vector (a
/// turntable), `dy` pixels about its right vector, stopping short of the pole. The
/// distance to the look-at point is kept.
pub fn orbit(c: &Camera, dx: f64, dy: f64) -> Camera {
    let Some(up) = unit(c.up) else { return *c };
    let offset = sub(c.position, c.look_at);
    let Some(dir) = unit(offset) else { return *c };
    // Dragging right moves the scene right, i.e. the eye left.
    let yawed = rotate(offset, up, -dx * ORBIT_PER_PIXEL);
    let out = match unit(cross(up, yawed)) {
        Some(right) => {
            // Dragging down tilts the scene towards the viewer: the eye rises.
            let pitch = dy * ORBIT_PER_PIXEL;
            let now = dot(dir, up).clamp(-1.0, 1.0).acos();
            let target = (now - pitch).clamp(POLE_MARGIN, std::f64::consts::PI - POLE_MARGIN);
            rotate(yawed, right, now - target)
        }
        // Looking along the up vector: yaw only.
        None => yawed,
    };
    Camera {
        position: add(c.look_at, out),
        ..*c
    }
}

/// World units per pixel at the look-at point of a view `height_px` pixels high.
fn units_per_pixel(c: &Camera, width_px: f64, height_px: f64) -> f64 {
    match c.lens {
        Lens::Perspective { fov_y } => {
            2.0 * distance(c) * (0.5 * fov_y.to_radians()).tan() / height_px.max(1.0)
        }
        Lens::Orthographic { width } => width / width_px.max(1.0),
    }
}

/// Slide the eye and the look-at point together so that the scene follows the mouse:
/// `dx`, `dy` pixels in a `width_px` x `height_px` view.
pub fn pan(c: &Camera, dx: f64, dy: f64, width_px: f64, height_px: f64) -> Camera {
    let Ok(frame) = c.frame(1, 1) else { return *c };
    let s = units_per_pixel(c, width_px, height_px);
    // The scene moves with the mouse, so the camera moves against it (y grows down).
    let shift = add(scale(frame.right(), -dx * s), scale(frame.up(), dy * s));
    Camera {
        position: add(c.position, shift),
        look_at: add(c.look_at, shift),
        ..*c
    }
}

/// Zoom by `points` of mouse wheel (positive: closer). A perspective eye moves along
/// the view direction, never reaching the look-at point; an orthographic view narrows.
pub fn zoom(c: &Camera, points: f64) -> Camera {
    let factor = (-points * ZOOM_PER_POINT).exp().max(MIN_ZOOM_FACTOR);
    if !factor.is_finite() {
        return *c;
    }
    let floor = (MIN_RELATIVE_DISTANCE * length(c.look_at)).max(MIN_DISTANCE);
    match c.lens {
        Lens::Perspective { .. } => {
            let offset = scale(sub(c.position, c.look_at), factor);
            if length(offset) >= floor {
                Camera {
                    position: add(c.look_at, offset),
                    ..*c
                }
            } else {
                *c
            }
        }
        Lens::Orthographic { width } if width * factor >= floor => Camera {
            lens: Lens::Orthographic {
                width: width * factor,
            },
            ..*c
        },
        Lens::Orthographic { .. } => *c,
    }
}

/// Look along `axis` at the whole domain in a `width` x `height` view
/// ([`Camera::axis_view_fitting`]).
pub fn axis_view(axis: Axis, geometry: &Geometry, width: u32, height: u32) -> Camera {
    Camera::axis_view_fitting(axis, geometry, width, height)
}

/// The same view through an orthographic lens: the width shows at the look-at point
/// what the perspective view shows there, for a `width_px` x `height_px` view.
pub fn to_orthographic(c: &Camera, width_px: f64, height_px: f64) -> Camera {
    match c.lens {
        Lens::Orthographic { .. } => *c,
        Lens::Perspective { .. } => Camera {
            lens: Lens::Orthographic {
                width: units_per_pixel(c, width_px, height_px) * width_px.max(1.0),
            },
            ..*c
        },
    }
}

/// The same view through a perspective lens of `fov_y` degrees: the eye moves along the
/// view direction to the distance at which the look-at plane shows what the
/// orthographic width did.
pub fn to_perspective(c: &Camera, fov_y: f64, width_px: f64, height_px: f64) -> Camera {
    match c.lens {
        Lens::Perspective { .. } => *c,
        Lens::Orthographic { width } => {
            let half_height = 0.5 * width * height_px.max(1.0) / width_px.max(1.0);
            let d = half_height / (0.5 * fov_y.to_radians()).tan();
            let Some(back) = unit(sub(c.position, c.look_at)) else {
                return *c;
            };
            if !(d.is_finite() && d > 0.0) {
                return *c;
            }
            Camera {
                position: add(c.look_at, scale(back, d)),
                lens: Lens::Perspective { fov_y },
                ..*c
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geometry() -> Geometry {
        *amray::synth::Preset::Data1
            .generate(&amray::synth::SynthOptions::default())
            .unwrap()
            .geometry()
    }

    fn perspective() -> Camera {
        Camera {
            position: [3.0, 2.0, 1.5],
            look_at: [0.5, 0.4, 0.6],
            up: [0.0, 0.0, 1.0],
            lens: Lens::Perspective { fov_y: 40.0 },
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
    }

    #[test]
    fn orbit_keeps_the_distance_and_the_look_at_point() {
        let c = perspective();
        for (dx, dy) in [(40.0, 0.0), (0.0, -25.0), (-300.0, 500.0), (1e4, -1e4)] {
            let o = orbit(&c, dx, dy);
            assert!(close(distance(&o), distance(&c)), "{dx} {dy}");
            assert_eq!(o.look_at, c.look_at);
            assert_ne!(o.position, c.position, "{dx} {dy}");
            assert!(o.frame(8, 8).is_ok());
        }
    }

    #[test]
    fn orbit_stops_short_of_the_pole() {
        let mut c = perspective();
        for _ in 0..100 {
            c = orbit(&c, 0.0, -200.0);
        }
        let dir = unit(sub(c.position, c.look_at)).unwrap();
        let angle = dot(dir, [0.0, 0.0, 1.0]).acos();
        assert!(angle >= POLE_MARGIN - 1e-9, "{angle}");
        assert!(close(distance(&c), distance(&perspective())));
    }

    #[test]
    fn pan_moves_eye_and_look_at_together() {
        for c in [
            perspective(),
            Camera {
                lens: Lens::Orthographic { width: 2.0 },
                ..perspective()
            },
        ] {
            let p = pan(&c, 30.0, -12.0, 640.0, 400.0);
            let moved = sub(p.look_at, c.look_at);
            assert!(length(moved) > 0.0);
            assert!(
                sub(p.position, c.position)
                    .iter()
                    .zip(moved)
                    .all(|(a, b)| close(*a, b))
            );
            // The move lies in the image plane.
            let forward = unit(sub(c.look_at, c.position)).unwrap();
            assert!(dot(moved, forward).abs() < 1e-12);
        }
    }

    #[test]
    fn an_orthographic_pan_follows_the_mouse_exactly() {
        let c = Camera {
            lens: Lens::Orthographic { width: 2.0 },
            ..perspective()
        };
        // Half the view's width in pixels is half its width in world units.
        let p = pan(&c, 320.0, 0.0, 640.0, 400.0);
        assert!(close(length(sub(p.look_at, c.look_at)), 1.0));
    }

    #[test]
    fn zoom_never_crosses_the_look_at_point() {
        let c = perspective();
        let mut z = c;
        for _ in 0..200 {
            z = zoom(&z, 1e6);
            assert!(distance(&z) > 0.0);
            assert!(z.frame(8, 8).is_ok());
            // Still on the same side: the view direction is unchanged.
            let a = unit(sub(z.position, z.look_at)).unwrap();
            let b = unit(sub(c.position, c.look_at)).unwrap();
            assert!(dot(a, b) > 1.0 - 1e-9);
        }
        assert!(distance(&zoom(&c, 100.0)) < distance(&c));
        assert!(distance(&zoom(&c, -100.0)) > distance(&c));
    }

    #[test]
    fn orthographic_zoom_narrows_the_view() {
        let c = Camera {
            lens: Lens::Orthographic { width: 2.0 },
            ..perspective()
        };
        let Lens::Orthographic { width } = zoom(&c, 100.0).lens else {
            panic!("lens changed")
        };
        assert!(width > 0.0 && width < 2.0);
        assert_eq!(zoom(&c, 100.0).position, c.position);
        let mut z = c;
        for _ in 0..200 {
            z = zoom(&z, 1e6);
            assert!(z.frame(8, 8).is_ok(), "{z:?}");
        }
    }

    #[test]
    fn axis_views_equal_the_library_s() {
        let g = geometry();
        for axis in [Axis::X, Axis::Y, Axis::Z] {
            assert_eq!(
                axis_view(axis, &g, 640, 400),
                Camera::axis_view_fitting(axis, &g, 640, 400)
            );
        }
    }

    #[test]
    fn lens_switches_keep_the_look_at_plane_s_extent() {
        let c = perspective();
        let o = to_orthographic(&c, 640.0, 400.0);
        let Lens::Orthographic { width } = o.lens else {
            panic!("not orthographic")
        };
        let expected = 2.0 * distance(&c) * (20f64).to_radians().tan() * 640.0 / 400.0;
        assert!(close(width, expected), "{width} {expected}");
        let back = to_perspective(&o, 40.0, 640.0, 400.0);
        assert_eq!(back.lens, c.lens);
        assert!(close(distance(&back), distance(&c)));
        assert_eq!(back.look_at, c.look_at);
    }
}
