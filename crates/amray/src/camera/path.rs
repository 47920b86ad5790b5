//! Camera paths of movies and animations: an orbit about the look-at point, or a linear
//! move between two cameras (as between two scene files).

use super::{Camera, Lens};

/// How the camera moves over the frames of a movie.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraPath {
    /// Turn the position `degrees` about the look-at point, around the up vector.
    Orbit {
        /// The camera of the first frame.
        base: Camera,
        /// The whole turn, in degrees (negative: clockwise seen from up).
        degrees: f64,
    },
    /// Move position, look-at, up and lens linearly from `a` (first frame) to `b` (last).
    Between {
        /// The first frame's camera.
        a: Camera,
        /// The last frame's camera.
        b: Camera,
    },
}

impl CameraPath {
    /// The camera of frame `i` of `n`. An orbit of a whole number of turns ends one
    /// step short of its start, so that a looping movie does not show the first frame
    /// twice; other paths reach their end on the last frame. Lenses of different kinds
    /// switch halfway.
    pub fn camera(&self, i: u32, n: u32) -> Camera {
        match self {
            CameraPath::Orbit { base, degrees } => {
                let full = (degrees / 360.0).fract() == 0.0;
                let denom = if full || n < 2 { n } else { n - 1 };
                let angle = degrees.to_radians() * f64::from(i) / f64::from(denom.max(1));
                let norm = base.up.iter().map(|u| u * u).sum::<f64>().sqrt();
                let k = base.up.map(|u| u / norm);
                let rel = [0, 1, 2].map(|j| base.position[j] - base.look_at[j]);
                let r = rotate(rel, k, angle);
                Camera {
                    position: [0, 1, 2].map(|j| base.look_at[j] + r[j]),
                    ..*base
                }
            }
            CameraPath::Between { a, b } => {
                let t = if n < 2 {
                    0.0
                } else {
                    f64::from(i) / f64::from(n - 1)
                };
                let lens = match (a.lens, b.lens) {
                    (Lens::Perspective { fov_y: fa }, Lens::Perspective { fov_y: fb }) => {
                        Lens::Perspective {
                            fov_y: fa + (fb - fa) * t,
                        }
                    }
                    (Lens::Orthographic { width: wa }, Lens::Orthographic { width: wb }) => {
                        Lens::Orthographic {
                            width: wa + (wb - wa) * t,
                        }
                    }
                    (la, lb) => {
                        if t < 0.5 {
                            la
                        } else {
                            lb
                        }
                    }
                };
                Camera {
                    position: lerp3(a.position, b.position, t),
                    look_at: lerp3(a.look_at, b.look_at, t),
                    up: lerp3(a.up, b.up, t),
                    lens,
                }
            }
        }
    }
}

fn lerp3(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [0, 1, 2].map(|k| a[k] + (b[k] - a[k]) * t)
}

/// `v` rotated by `angle` radians about the unit axis `k` (Rodrigues' formula).
pub fn rotate(v: [f64; 3], k: [f64; 3], angle: f64) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    let cross = [
        k[1] * v[2] - k[2] * v[1],
        k[2] * v[0] - k[0] * v[2],
        k[0] * v[1] - k[1] * v[0],
    ];
    let dot = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    [0, 1, 2].map(|i| v[i] * c + cross[i] * s + k[i] * dot * (1.0 - c))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quarter_orbit_about_z_turns_x_into_y() {
        let base = Camera {
            position: [1.0, 0.0, 0.0],
            look_at: [0.0, 0.0, 0.0],
            up: [0.0, 0.0, 2.0],
            lens: Lens::Perspective { fov_y: 30.0 },
        };
        let path = CameraPath::Orbit {
            base,
            degrees: 90.0,
        };
        let p = path.camera(1, 2).position;
        assert!((p[0]).abs() < 1e-12 && (p[1] - 1.0).abs() < 1e-12 && p[2].abs() < 1e-12);
        // A full turn ends one step short of the start.
        let full = CameraPath::Orbit {
            base: path.camera(0, 2),
            degrees: 360.0,
        };
        let p = full.camera(2, 4).position;
        assert!((p[0] + 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_move_between_cameras_ends_on_the_second() {
        let a = Camera {
            position: [1.0, 0.0, 0.0],
            look_at: [0.0; 3],
            up: [0.0, 0.0, 1.0],
            lens: Lens::Perspective { fov_y: 30.0 },
        };
        let b = Camera {
            position: [3.0, 2.0, 0.0],
            lens: Lens::Perspective { fov_y: 50.0 },
            ..a
        };
        let path = CameraPath::Between { a, b };
        assert_eq!(path.camera(0, 3), a);
        assert_eq!(path.camera(2, 3), b);
        let mid = path.camera(1, 3);
        assert_eq!(mid.position, [2.0, 1.0, 0.0]);
        assert_eq!(mid.lens, Lens::Perspective { fov_y: 40.0 });
    }
}
