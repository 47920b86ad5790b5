//! Cheap, seeded, hash-based 3D gradient noise (Perlin's "improved noise" with an
//! integer hash instead of a permutation table) and its fractal sum over octaves.
//!
//! The synthetic model evaluates noise tens of millions of times per dataset, so it
//! must cost tens of nanoseconds per point: a lattice hash and eight dot products per
//! octave, no permutation table, no allocation, no sum over Fourier modes.

/// One octave of gradient noise (Perlin's "improved noise"): smooth, zero at lattice
/// points, values within about ±1 with a standard deviation near `OCTAVE_STD`.
#[inline]
pub fn gradient(p: [f64; 3], seed: u32) -> f64 {
    let (ix, iy, iz) = (floor(p[0]), floor(p[1]), floor(p[2]));
    let (x, y, z) = (p[0] - ix as f64, p[1] - iy as f64, p[2] - iz as f64);
    let (u, v, w) = (fade(x), fade(y), fade(z));
    // Per-axis lattice hashes, combined per corner: six multiplies per octave rather
    // than a full hash for each of the eight corners.
    let hx = axis_hashes(ix, MUL_X).map(|h| h ^ seed);
    let (hy, hz) = (axis_hashes(iy, MUL_Y), axis_hashes(iz, MUL_Z));
    let corners = Corners::new(hx, hy, hz, y, z);
    corners.blend(x, u, v, w)
}

/// The eight corner gradients of one lattice cell, with the y and z parts of their dot
/// products already summed: all that changes along a row of points is x, so a row
/// reuses this while it stays in one lattice cell (see [`Fbm::row`]). The arithmetic
/// is the same for single points and rows, so both give bit-identical values.
struct Corners {
    gx: [f64; 8],
    yz: [f64; 8],
}

impl Corners {
    /// Corner `c` has offsets `(c & 1, c >> 1 & 1, c >> 2)` from the cell's low corner.
    #[inline]
    fn new(hx: [u32; 2], hy: [u32; 2], hz: [u32; 2], y: f64, z: f64) -> Corners {
        let mut gx = [0.0; 8];
        let mut yz = [0.0; 8];
        for c in 0..8 {
            let (dx, dy, dz) = (c & 1, c >> 1 & 1, c >> 2);
            let g = GRADIENTS[gradient_index(hx[dx] ^ hy[dy] ^ hz[dz])];
            gx[c] = g[0];
            yz[c] = g[1] * (y - dy as f64) + g[2] * (z - dz as f64);
        }
        Corners { gx, yz }
    }

    /// The octave's value at fractional x offset `x`, with fade weights `u, v, w`.
    #[inline]
    fn blend(&self, x: f64, u: f64, v: f64, w: f64) -> f64 {
        let c = |k: usize| self.gx[k] * (x - (k & 1) as f64) + self.yz[k];
        let x00 = lerp(u, c(0), c(1));
        let x10 = lerp(u, c(2), c(3));
        let x01 = lerp(u, c(4), c(5));
        let x11 = lerp(u, c(6), c(7));
        lerp(w, lerp(v, x00, x10), lerp(v, x01, x11))
    }
}

fn axis_hashes(i: i32, mul: u32) -> [u32; 2] {
    [i, i.wrapping_add(1)].map(|i| (i as u32).wrapping_mul(mul))
}

const MUL_X: u32 = 0x8da6_b343;
const MUL_Y: u32 = 0xd816_3841;
const MUL_Z: u32 = 0xcb1a_b31f;

/// A fractal (fBm) sum of gradient-noise octaves, scaled to unit standard deviation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fbm {
    frequency: f64,
    octaves: u32,
    gain: f64,
    seed: u32,
    offset: [f64; 3],
    /// First octave's amplitude: makes the sum's standard deviation 1.
    scale: f64,
}

/// Frequency ratio between octaves. Not exactly 2 so that octave lattices do not align.
const LACUNARITY: f64 = 1.987;

/// Measured standard deviation of one octave of [`gradient`] (see the tests).
const OCTAVE_STD: f64 = 0.27;

impl Fbm {
    /// `octaves` octaves from `frequency` (lattice cells per unit length) up, each
    /// `gain` times the amplitude of the one before; octave `o` is seeded `seed + o`.
    /// `offset` is added to every point, so fields with different seeds do not share
    /// the lattice's zero crossings.
    pub fn new(frequency: f64, octaves: u32, gain: f64, seed: u32, offset: [f64; 3]) -> Fbm {
        let power: f64 = (0..octaves).map(|o| gain.powi(2 * o as i32)).sum();
        Fbm {
            frequency,
            octaves,
            gain,
            seed,
            offset,
            scale: 1.0 / (power.sqrt() * OCTAVE_STD).max(f64::MIN_POSITIVE),
        }
    }

    /// The same noise with another seed.
    pub fn with_seed(self, seed: u32) -> Fbm {
        Fbm { seed, ..self }
    }

    /// The noise at `p`, with zero mean and a standard deviation close to 1.
    #[inline]
    pub fn at(&self, p: [f64; 3]) -> f64 {
        let mut f = self.frequency;
        let mut a = self.scale;
        let mut sum = 0.0;
        for o in 0..self.octaves {
            let q = [0, 1, 2].map(|k| (p[k] + self.offset[k]) * f);
            sum += a * gradient(q, self.seed.wrapping_add(o));
            f *= LACUNARITY;
            a *= self.gain;
        }
        sum
    }

    /// `out[i] = self.at([xs[i], y, z])` for every `i`, bit for bit, but several times
    /// faster along a row: the lattice hashes and the y, z parts of the gradients are
    /// computed once per lattice cell instead of once per point.
    pub fn row(&self, xs: &[f64], y: f64, z: f64, out: &mut [f64]) {
        out.fill(0.0);
        let mut f = self.frequency;
        let mut a = self.scale;
        for o in 0..self.octaves {
            let seed = self.seed.wrapping_add(o);
            let qy = (y + self.offset[1]) * f;
            let qz = (z + self.offset[2]) * f;
            let (iy, iz) = (floor(qy), floor(qz));
            let (fy, fz) = (qy - iy as f64, qz - iz as f64);
            let (v, w) = (fade(fy), fade(fz));
            let (hy, hz) = (axis_hashes(iy, MUL_Y), axis_hashes(iz, MUL_Z));
            let mut cell: Option<(i32, Corners)> = None;
            for (x, o) in xs.iter().zip(out.iter_mut()) {
                let qx = (x + self.offset[0]) * f;
                let ix = floor(qx);
                let corners = match &cell {
                    Some((c, corners)) if *c == ix => corners,
                    _ => {
                        let hx = axis_hashes(ix, MUL_X).map(|h| h ^ seed);
                        &cell.insert((ix, Corners::new(hx, hy, hz, fy, fz))).1
                    }
                };
                let fx = qx - ix as f64;
                *o += a * corners.blend(fx, fade(fx), v, w);
            }
            f *= LACUNARITY;
            a *= self.gain;
        }
    }
}

/// `floor` through an integer conversion: `f64::floor` is a libm call on baseline
/// x86-64 (no SSE4.1), which would cost more than the rest of an octave. Points are
/// within ±2³¹ lattice cells (the model uses a unit box), so i32 suffices.
#[inline]
fn floor(v: f64) -> i32 {
    let t = v as i32;
    t - ((v < t as f64) as i32)
}

/// Gradient index (0..16) of a lattice corner from its combined axis hashes: one
/// xor-shift and one multiply, keeping the product's top bits, which depend on every
/// input bit.
#[inline]
fn fade(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

#[inline]
fn lerp(t: f64, a: f64, b: f64) -> f64 {
    a + t * (b - a)
}

#[inline]
fn gradient_index(h: u32) -> usize {
    ((h ^ (h >> 15)).wrapping_mul(0x2c1b_3c6d) >> 28) as usize
}

/// Perlin's twelve cube-edge gradients, four repeated to make sixteen: a table
/// lookup, because choosing them by conditionals on a hash mispredicts constantly.
const GRADIENTS: [[f64; 3]; 16] = [
    [1.0, 1.0, 0.0],
    [-1.0, 1.0, 0.0],
    [1.0, -1.0, 0.0],
    [-1.0, -1.0, 0.0],
    [1.0, 0.0, 1.0],
    [-1.0, 0.0, 1.0],
    [1.0, 0.0, -1.0],
    [-1.0, 0.0, -1.0],
    [0.0, 1.0, 1.0],
    [0.0, -1.0, 1.0],
    [0.0, 1.0, -1.0],
    [0.0, -1.0, -1.0],
    [1.0, 1.0, 0.0],
    [-1.0, 1.0, 0.0],
    [0.0, -1.0, 1.0],
    [0.0, -1.0, -1.0],
];

#[cfg(test)]
mod tests {
    use super::*;

    fn points(n: usize) -> impl Iterator<Item = [f64; 3]> {
        (0..n).map(|i| {
            let t = i as f64;
            [
                (t * 0.618_034).fract() * 17.0,
                (t * 0.414_214).fract() * 13.0,
                (t * 0.732_051).fract() * 11.0,
            ]
        })
    }

    #[test]
    fn octave_is_zero_on_lattice_and_bounded() {
        assert_eq!(gradient([3.0, -2.0, 5.0], 7), 0.0);
        assert_eq!((floor(-0.5), floor(-2.0), floor(2.7)), (-1, -2, 2));
        for p in points(20_000) {
            let v = gradient(p, 11);
            assert!(v.abs() <= 1.5, "{v} at {p:?}");
        }
    }

    #[test]
    fn octave_std_matches_constant() {
        let n = 50_000;
        let (s, s2) = points(n)
            .map(|p| gradient(p, 3))
            .fold((0.0, 0.0), |(a, b), v| (a + v, b + v * v));
        let mean = s / n as f64;
        let std = (s2 / n as f64 - mean * mean).sqrt();
        assert!((std / OCTAVE_STD - 1.0).abs() < 0.15, "std {std}");
    }

    #[test]
    fn fbm_has_unit_std_and_depends_on_seed() {
        let f = Fbm::new(1.0, 4, 0.5, 1, [0.3, 0.1, 0.7]);
        let g = f.with_seed(2);
        let n = 50_000;
        let vals: Vec<f64> = points(n).map(|p| f.at(p)).collect();
        let mean = vals.iter().sum::<f64>() / n as f64;
        let var = vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            mean.abs() < 0.1 && (var.sqrt() - 1.0).abs() < 0.2,
            "{mean} {var}"
        );
        let differs = points(100).filter(|&p| f.at(p) != g.at(p)).count();
        assert!(differs > 90);
    }

    #[test]
    fn rows_equal_points_bit_for_bit() {
        let f = Fbm::new(5.0, 3, 0.55, 9, [12.5, 3.25, 40.0]);
        let xs: Vec<f64> = (0..300).map(|i| -0.3 + i as f64 * 0.0041).collect();
        let mut out = vec![0.0; xs.len()];
        for (y, z) in [(0.37, 0.81), (-2.0, 0.0), (0.5, 1.5)] {
            f.row(&xs, y, z, &mut out);
            for (x, v) in xs.iter().zip(&out) {
                assert_eq!(v.to_bits(), f.at([*x, y, z]).to_bits(), "at x {x}");
            }
        }
    }
}
