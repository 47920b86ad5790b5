//! The analytic "first star" scene: a point-evaluable density and temperature in the
//! unit cube, fixed entirely by a seed.
//!
//! The scene is the one of the paper's star-formation renders: a clumpy cosmological
//! gas (log-normal of fractal noise) with a dense minihalo at a node of a few filaments;
//! at the halo centre the first star has blown a hot (2·10⁴ K) ionised bubble into the
//! cold (200 K) gas, bounded by a dense, warm shock shell. All transitions are smooth
//! (tanh and Gaussian profiles), so gradients are finite at every resolution.
//!
//! Units: positions in the unit cube `[0, 1]³` (code units, as in Enzo), density in units
//! of the cosmic mean (an overdensity, dimensionless), temperature in kelvin.

use super::cube_map::CubeMap;
use super::noise::Fbm;

/// Temperature of the neutral gas far from the star, in K.
pub const T_COLD: f64 = 200.0;
/// Temperature of the ionised bubble around the star, in K.
pub const T_HOT: f64 = 2.0e4;
/// Extra temperature at the peak of the shock shell, in K (added on top of the cold gas).
pub const T_SHELL: f64 = 6.0e3;

/// `exp(σ²/4)`, for σ = 1.5 (checked by a test).
const SQRT_LOGNORMAL_MEAN: f64 = 1.755_054_656_960_298_5;
/// Clump noise: first-octave frequency (per unit length) and octave count. Each
/// octave costs about 30 ns per point; three resolve clumps from 1/5 to 1/20 of the box.
const CLUMP_FREQUENCY: f64 = 5.0;
const CLUMP_OCTAVES: u32 = 3;
/// Frequency of the front's ripple over the unit sphere of directions (one octave),
/// and the cube-map resolution it is tabulated at (texels per face edge).
const FRONT_FREQUENCY: f64 = 3.0;
const FRONT_TEXELS: usize = 64;
/// Width of the log-normal: the clumps span about `exp(±3σ)` around the mean.
const SIGMA: f64 = 1.5;
/// The halo sits in an overdense region: the clumps' mean density is raised by up to
/// `1 + ENV_AMP`, falling off as `(1 + r²/ENV_RADIUS²)^-2` (cheaper than a Gaussian,
/// and evaluated everywhere), so that refinement gathers around the halo as in a
/// zoom-in simulation rather than spreading evenly.
const ENV_AMP: f64 = 3.0;
const ENV_RADIUS: f64 = 0.2;
/// Halo profile: `A / ((x + x_c) (1 + x)²)` with `x = r / r_s`, a cored NFW profile
/// whose centre is about `A / x_c` times the mean density.
const HALO_RS: f64 = 0.025;
const HALO_CORE: f64 = 0.002;
const HALO_AMP: f64 = 2.0e3;
/// Filaments: half-lines from the halo centre with a Gaussian cross-section.
const FILAMENTS: usize = 3;
const FILAMENT_WIDTH: f64 = 0.012;
const FILAMENT_AMP: f64 = 25.0;
/// Ionisation front: mean radius, tanh width, relative ripple from noise, and how much
/// the filaments' shadows hold it back.
const BUBBLE_RADIUS: f64 = 0.11;
const BUBBLE_WIDTH: f64 = 0.006;
const FRONT_RIPPLE: f64 = 0.12;
const FRONT_SHADOW: f64 = 0.35;
/// `1 - cos θ` at which a filament's shadow has fallen to 1/e.
const SHADOW_ANGLE: f64 = 0.006;
/// Photo-heated gas inside the bubble has expanded: its density is reduced by this
/// fraction, except in the star's own dense core (Gaussian radius `CORE_KEPT`), which
/// keeps the halo's cusp for the deepest levels to resolve.
const BUBBLE_DEPLETION: f64 = 0.8;
const CORE_KEPT: f64 = 0.004;
/// The swept-up shell sits just outside the front; its density is raised by up to
/// `1 + SHELL_BOOST`.
const SHELL_OFFSET: f64 = 0.012;
const SHELL_WIDTH: f64 = 0.008;
const SHELL_BOOST: f64 = 6.0;

/// The two physical quantities of the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Gas density in units of the cosmic mean.
    Density,
    /// Gas temperature in K.
    Temperature,
}

/// Both quantities at one point, for callers that need both (flagging does).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Sample {
    /// Gas density in units of the cosmic mean.
    pub density: f64,
    /// Gas temperature in K.
    pub temperature: f64,
}

/// The analytic scene for one seed. Cheap to evaluate (well under a microsecond per
/// point) and deterministic: the same seed gives bit-identical values everywhere.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    seed: u64,
    centre: [f64; 3],
    clumps: Fbm,
    /// Radius of the ionisation front by direction from the centre.
    front: CubeMap,
    filaments: [[f64; 3]; FILAMENTS],
}

/// Where a point sits relative to the bubble: ionised fraction and shell weight.
struct Front {
    ionised: f64,
    shell: f64,
}

impl Model {
    /// The scene for `seed`: it fixes the halo position (near the box centre), the
    /// filament directions and both noise fields.
    pub fn new(seed: u64) -> Model {
        let mut rng = SplitMix64(seed);
        let centre = [0; 3].map(|_| 0.5 + 0.06 * (rng.unit() - 0.5));
        let clumps = Fbm::new(
            CLUMP_FREQUENCY,
            CLUMP_OCTAVES,
            0.55,
            rng.next() as u32,
            offset(&mut rng),
        );
        let ripple = Fbm::new(FRONT_FREQUENCY, 1, 0.5, rng.next() as u32, offset(&mut rng));
        let filaments = filament_directions(&mut rng);
        // The front depends on direction only, so it stays a single surface; it is
        // tabulated because it is needed at every sample of both fields.
        let front = CubeMap::new(FRONT_TEXELS, |dir| {
            let mut shadow: f64 = 0.0;
            for d in &filaments {
                shadow = shadow.max(gauss((1.0 - dot(dir, *d)) / SHADOW_ANGLE));
            }
            BUBBLE_RADIUS * (1.0 + FRONT_RIPPLE * ripple.at(dir)) * (1.0 - FRONT_SHADOW * shadow)
        });
        Model {
            seed,
            centre,
            clumps,
            front,
            filaments,
        }
    }

    /// The seed this model was made from.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Centre of the halo, where the star sits.
    pub fn centre(&self) -> [f64; 3] {
        self.centre
    }

    /// Mean radius of the ionisation front (the local radius ripples by about ±12 %
    /// and is smaller in the filaments' shadows). The shock shell peaks
    /// `0.012` further out.
    pub fn bubble_radius(&self) -> f64 {
        BUBBLE_RADIUS
    }

    /// Unit directions of the filaments leaving the halo.
    pub fn filament_directions(&self) -> &[[f64; 3]] {
        &self.filaments
    }

    /// Gas density at `p` (units of the cosmic mean).
    pub fn density(&self, p: [f64; 3]) -> f64 {
        self.sample(p).density
    }

    /// Gas temperature at `p` (K).
    pub fn temperature(&self, p: [f64; 3]) -> f64 {
        let at = self.locate(p);
        temperature(&self.front(&at))
    }

    /// One quantity at `p`.
    pub fn value(&self, q: Quantity, p: [f64; 3]) -> f64 {
        match q {
            Quantity::Density => self.density(p),
            Quantity::Temperature => self.temperature(p),
        }
    }

    /// Density and temperature at `p`, sharing the work common to both.
    pub fn sample(&self, p: [f64; 3]) -> Sample {
        self.sample_with(p, self.clumps.at(p))
    }

    /// `out[i] = self.sample([xs[i], y, z])`, bit for bit, several times faster than
    /// point by point because the clump noise is evaluated along the row.
    pub fn sample_row(&self, xs: &[f64], y: f64, z: f64, out: &mut [Sample]) {
        let mut g = vec![0.0; xs.len()];
        self.clumps.row(xs, y, z, &mut g);
        for ((x, g), s) in xs.iter().zip(g).zip(out.iter_mut()) {
            *s = self.sample_with([*x, y, z], g);
        }
    }

    /// Both quantities at `p`, given the clump noise `g` there.
    #[inline]
    fn sample_with(&self, p: [f64; 3], g: f64) -> Sample {
        let at = self.locate(p);
        let f = self.front(&at);
        let lognormal = (SIGMA * g - 0.5 * SIGMA * SIGMA).exp();
        // Filaments are clumpy too, with half the log-normal width:
        // exp(σg/2) = sqrt(lognormal) · exp(σ²/4), one exp fewer.
        let clumpiness = lognormal.sqrt() * SQRT_LOGNORMAL_MEAN;
        let e = 1.0 + at.r2 * (1.0 / (ENV_RADIUS * ENV_RADIUS));
        let background = lognormal * (1.0 + ENV_AMP / (e * e));
        let mut filaments = 0.0;
        for d in &self.filaments {
            let t = dot(at.rel, *d);
            let d2 = if t > 0.0 {
                (at.r2 - t * t).max(0.0)
            } else {
                at.r2
            };
            filaments += gauss(d2 * (0.5 / (FILAMENT_WIDTH * FILAMENT_WIDTH)));
        }
        let x = at.r * (1.0 / HALO_RS);
        let halo = HALO_AMP / ((x + HALO_CORE) * (1.0 + x) * (1.0 + x));
        let gas = background + FILAMENT_AMP * filaments * clumpiness + halo;
        let kept = gauss(at.r2 * (1.0 / (CORE_KEPT * CORE_KEPT)));
        let depletion = BUBBLE_DEPLETION * f.ionised * (1.0 - kept);
        let density = gas * (1.0 - depletion) * (1.0 + SHELL_BOOST * f.shell);
        Sample {
            density,
            temperature: temperature(&f),
        }
    }

    #[inline(always)]
    fn locate(&self, p: [f64; 3]) -> Polar {
        let rel = [0, 1, 2].map(|a| p[a] - self.centre[a]);
        let r2 = dot(rel, rel);
        let r = r2.sqrt();
        Polar { rel, r2, r }
    }

    #[inline(always)]
    fn front(&self, at: &Polar) -> Front {
        let radius = self.front.at(at.rel);
        // Multiplications by reciprocals: a division by a constant stays a division.
        let s = (at.r - radius - SHELL_OFFSET) * (1.0 / SHELL_WIDTH);
        Front {
            ionised: logistic((at.r - radius) * (2.0 / BUBBLE_WIDTH)),
            shell: gauss(s * s),
        }
    }
}

/// A point relative to the halo centre.
struct Polar {
    rel: [f64; 3],
    r2: f64,
    r: f64,
}

/// `exp(-e)` for `e >= 0`, exactly zero beyond `e = 40` (below 5e-18) so that most
/// points skip the exponential.
#[inline]
fn gauss(e: f64) -> f64 {
    if e < 40.0 { (-e).exp() } else { 0.0 }
}

/// `1 / (1 + exp(z))` = `(1 - tanh(z / 2)) / 2`, saturated to exactly 0 or 1 beyond
/// `|z| = 40`.
#[inline]
fn logistic(z: f64) -> f64 {
    if z > 40.0 {
        0.0
    } else if z < -40.0 {
        1.0
    } else {
        1.0 / (1.0 + z.exp())
    }
}

#[inline]
fn temperature(f: &Front) -> f64 {
    T_COLD + (T_HOT - T_COLD) * f.ionised + T_SHELL * f.shell * (1.0 - f.ionised)
}

#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn offset(rng: &mut SplitMix64) -> [f64; 3] {
    [0; 3].map(|_| 100.0 * rng.unit())
}

/// Random unit vectors at least 60° apart, so the filaments never merge into one.
fn filament_directions(rng: &mut SplitMix64) -> [[f64; 3]; FILAMENTS] {
    let mut dirs = [[0.0; 3]; FILAMENTS];
    let mut n = 0;
    // Bounded: with three directions a random draw fails the angle test rarely.
    for _ in 0..1000 {
        if n == FILAMENTS {
            break;
        }
        let d = rng.unit_vector();
        if dirs[..n].iter().all(|e| dot(*e, d) < 0.5) {
            dirs[n] = d;
            n += 1;
        }
    }
    dirs
}

/// SplitMix64: a tiny, well-mixed generator for the model's few random parameters.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn unit_vector(&mut self) -> [f64; 3] {
        let z = 2.0 * self.unit() - 1.0;
        let phi = std::f64::consts::TAU * self.unit();
        let s = (1.0 - z * z).sqrt();
        [s * phi.cos(), s * phi.sin(), z]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bubble_is_hot_and_far_gas_cold() {
        let m = Model::new(5);
        let c = m.centre();
        let t = m.temperature([c[0] + 0.01, c[1], c[2]]);
        assert!((t / T_HOT - 1.0).abs() < 0.02, "{t}");
        let far = m.temperature([0.02, 0.03, 0.97]);
        assert!((far / T_COLD - 1.0).abs() < 0.01, "{far}");
    }

    #[test]
    fn density_spans_orders_of_magnitude() {
        let m = Model::new(1);
        let c = m.centre();
        let centre = m.density(c);
        let mut lo = f64::INFINITY;
        for i in 0..1000 {
            let t = i as f64 / 1000.0;
            lo = lo.min(m.density([t, (t * 7.3).fract(), (t * 3.1).fract()]));
        }
        assert!(centre / lo > 1e5, "{centre} {lo}");
        assert!(lo > 0.0);
    }

    #[test]
    fn sample_agrees_with_single_quantities() {
        let m = Model::new(9);
        let p = [0.41, 0.52, 0.47];
        let s = m.sample(p);
        assert_eq!(s.density, m.value(Quantity::Density, p));
        assert_eq!(s.temperature, m.value(Quantity::Temperature, p));
    }

    #[test]
    fn constants_agree() {
        assert!((SQRT_LOGNORMAL_MEAN - (0.25 * SIGMA * SIGMA).exp()).abs() < 1e-15);
    }

    #[test]
    fn rows_equal_points() {
        let m = Model::new(4);
        let xs: Vec<f64> = (0..200).map(|i| 0.3 + i as f64 * 0.002).collect();
        let mut row = vec![Sample::default(); xs.len()];
        m.sample_row(&xs, 0.49, 0.51, &mut row);
        for (x, s) in xs.iter().zip(&row) {
            assert_eq!(*s, m.sample([*x, 0.49, 0.51]));
        }
    }

    #[test]
    fn filaments_are_apart() {
        let m = Model::new(3);
        let d = m.filament_directions();
        assert_eq!(d.len(), FILAMENTS);
        for (i, a) in d.iter().enumerate() {
            assert!((dot(*a, *a) - 1.0).abs() < 1e-12);
            for b in &d[i + 1..] {
                assert!(dot(*a, *b) < 0.5);
            }
        }
    }
}
