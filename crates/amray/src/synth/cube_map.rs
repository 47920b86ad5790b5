//! A function of direction, tabulated once on the six faces of a cube and read back
//! with bilinear interpolation: the model's ionisation-front radius, which would
//! otherwise cost a noise octave and three filament shadows per sample.

/// Samples of a function on the unit sphere, `(n + 1)²` per cube face.
#[derive(Clone, Debug, PartialEq)]
pub struct CubeMap {
    n: usize,
    /// Face `f` (axis `f / 2`, sign `+` for even `f`), then v, then u.
    texels: Vec<f32>,
}

impl CubeMap {
    /// Tabulate `f` (given unit vectors) on faces of `n × n` texels (`n >= 1`).
    pub fn new(n: usize, f: impl Fn([f64; 3]) -> f64) -> CubeMap {
        let n = n.max(1);
        let mut texels = Vec::with_capacity(6 * (n + 1) * (n + 1));
        for face in 0..6 {
            for j in 0..=n {
                for i in 0..=n {
                    let uv = [i, j].map(|k| 2.0 * k as f64 / n as f64 - 1.0);
                    texels.push(f(unit(face_point(face, uv))) as f32);
                }
            }
        }
        CubeMap { n, texels }
    }

    /// The tabulated function in direction `d` (any length; the zero vector reads
    /// the centre of the +x face).
    #[inline(always)]
    pub fn at(&self, d: [f64; 3]) -> f64 {
        let m = [d[0].abs(), d[1].abs(), d[2].abs()];
        let axis = if m[0] >= m[1] && m[0] >= m[2] {
            0
        } else if m[1] >= m[2] {
            1
        } else {
            2
        };
        let major = m[axis];
        let face = 2 * axis + usize::from(d[axis] < 0.0);
        let inv = if major > 0.0 { 1.0 / major } else { 0.0 };
        let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
        let n = self.n as f64;
        // Texel coordinates in [0, n]; clamping keeps rounding at face edges in range.
        let s = ((d[b] * inv + 1.0) * 0.5 * n).clamp(0.0, n);
        let t = ((d[c] * inv + 1.0) * 0.5 * n).clamp(0.0, n);
        let i = (s as usize).min(self.n - 1);
        let j = (t as usize).min(self.n - 1);
        let (fs, ft) = (s - i as f64, t - j as f64);
        let row = self.n + 1;
        let base = face * row * row + j * row + i;
        let tex = |k: usize| self.texels[k] as f64;
        let lo = tex(base) + fs * (tex(base + 1) - tex(base));
        let hi = tex(base + row) + fs * (tex(base + row + 1) - tex(base + row));
        lo + ft * (hi - lo)
    }
}

/// The point on face `face` at face coordinates `uv` in [-1, 1]², matching the axis
/// order that [`CubeMap::at`] reads.
fn face_point(face: usize, uv: [f64; 2]) -> [f64; 3] {
    let axis = face / 2;
    let mut p = [0.0; 3];
    p[axis] = if face.is_multiple_of(2) { 1.0 } else { -1.0 };
    p[(axis + 1) % 3] = uv[0];
    p[(axis + 2) % 3] = uv[1];
    p
}

fn unit(p: [f64; 3]) -> [f64; 3] {
    let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    p.map(|v| v / r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_texels_and_interpolates_smooth_functions() {
        let f = |d: [f64; 3]| 1.0 + 0.5 * d[0] - 0.25 * d[1] * d[2];
        let map = CubeMap::new(48, f);
        let mut worst: f64 = 0.0;
        for k in 0..2000 {
            let t = k as f64 * 0.7093;
            let d = unit([t.sin() * 1.3, (t * 1.7).cos(), (t * 0.37).sin() - 0.2]);
            worst = worst.max((map.at(d) - f(d)).abs());
            // Scaling the direction does not change the answer.
            assert!((map.at(d.map(|v| v * 3.0)) - map.at(d)).abs() < 1e-12);
        }
        assert!(worst < 1e-3, "{worst}");
        assert!((map.at([0.0, 0.0, -1.0]) - f([0.0, 0.0, -1.0])).abs() < 1e-6);
        assert!(map.at([0.0; 3]).is_finite());
    }

    #[test]
    fn continuous_across_face_edges() {
        let f = |d: [f64; 3]| d[0] + 2.0 * d[1] + 3.0 * d[2];
        let map = CubeMap::new(16, f);
        let e = 1e-9;
        let a = map.at(unit([1.0, 1.0 + e, 0.3]));
        let b = map.at(unit([1.0 + e, 1.0, 0.3]));
        assert!((a - b).abs() < 1e-6, "{a} {b}");
    }
}
