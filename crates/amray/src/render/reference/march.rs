//! One reference ray, in f64: the kD-tree walk of the ray caster, and in each block the
//! same sample positions as `render/cpu/path.rs` (`n − 1` full steps at their midpoints,
//! then the exact last interval) with f64 look-ups, f64 optics and the exact segment
//! update in f64.

use crate::Centering;
use crate::optics::Optics;
use crate::render::cpu::Volume;
use crate::render::{Interpolation, RenderOptions};

/// What one ray gathered, in f64.
#[derive(Clone, Copy, Debug)]
pub(super) struct Pixel {
    pub(super) radiance: [f64; 3],
    pub(super) transmittance: [f64; 3],
    pub(super) samples: u64,
}

impl Pixel {
    fn max_transmittance(&self) -> f64 {
        self.transmittance.iter().copied().fold(0.0, f64::max)
    }

    /// The exact update for constant emission `em` and extinction `k` over `dt`:
    /// `L += T ε (1 − e^{−κΔ})/κ` (`T ε Δ` at κ = 0), `T *= e^{−κΔ}`. `exp_m1` keeps
    /// `1 − e^{−τ}` accurate at small τ, where the f32 loop switches to a series.
    fn apply(&mut self, em: [f64; 3], k: [f64; 3], dt: f64) {
        for c in 0..3 {
            let tau = k[c] * dt;
            let weight = if tau > 0.0 {
                -(-tau).exp_m1() / k[c]
            } else {
                dt
            };
            self.radiance[c] += self.transmittance[c] * em[c] * weight;
            self.transmittance[c] *= (-tau).exp();
        }
    }
}

/// Integrate the ray `o + t d` (unit `d`, `t ≥ 0`) through `volume`, skipping the kD
/// nodes `pruned` marks (every block below them invisible: skipping changes nothing).
pub(super) fn cast(
    volume: &Volume,
    opts: &RenderOptions,
    pruned: &[bool],
    o: [f64; 3],
    d: [f64; 3],
) -> Pixel {
    let mut px = Pixel {
        radiance: [0.0; 3],
        transmittance: [1.0; 3],
        samples: 0,
    };
    let stop_below = 1.0 - opts.termination;
    volume
        .partition
        .traverse_pruned(o, d, 0.0, f64::INFINITY, pruned, |b, t0, t1| {
            march_block(
                volume,
                opts,
                b as usize,
                (o, d),
                (t0, t1),
                stop_below,
                &mut px,
            );
            px.max_transmittance() >= stop_below
        });
    px
}

/// March block `b` over `t0..t1` at the level's step.
fn march_block(
    volume: &Volume,
    opts: &RenderOptions,
    b: usize,
    (o, d): ([f64; 3], [f64; 3]),
    (t0, t1): (f64, f64),
    stop_below: f64,
    px: &mut Pixel,
) {
    let part = volume.partition;
    let brick = volume.bricks.get(b);
    let dx = part.level_dx()[part.blocks()[b].level as usize];
    let prob_lo = part.domain_bounds().0;
    let centred = volume.bricks.centering() == Centering::Cell;
    let shift = if centred { 0.5 } else { 0.0 };
    let look = Lookup {
        dims: brick.dims(),
        nearest: opts.interpolation == Interpolation::Nearest && centred,
    };
    let secondary = volume.secondary.map(|s| &s.get(b).values[..]);
    let h = opts.step * dx[0].min(dx[1]).min(dx[2]);
    let n = ((t1 - t0) / h).ceil().max(1.0) as u64;
    for i in 0..n {
        let (t, dt) = if i + 1 < n {
            (t0 + (i as f64 + 0.5) * h, h)
        } else {
            let a = t0 + (n - 1) as f64 * h;
            (0.5 * (a + t1), t1 - a)
        };
        let c = [0, 1, 2]
            .map(|a| (o[a] + t * d[a] - prob_lo[a]) / dx[a] - brick.samples.lo[a] as f64 - shift);
        let at = look.locate(c);
        let v = look.fetch(&brick.values, &at);
        let w = secondary.map_or(f64::NAN, |s| look.fetch(s, &at));
        let (em, k) = optics_f64(volume.optics, v, w);
        px.apply(em, k, dt);
        px.samples += 1;
        if px.max_transmittance() < stop_below {
            return;
        }
    }
}

/// A located sample: the lower corner's index and the weights (all 0 for nearest).
struct At {
    base: usize,
    f: [f64; 3],
}

/// Nearest or trilinear look-ups in a brick of `dims` samples, in f64, as
/// `render/cpu/reconstruct.rs` does them in f32 (coordinates clamped to the brick,
/// NaN to 0; an axis of one sample has no neighbour).
struct Lookup {
    dims: [usize; 3],
    nearest: bool,
}

impl Lookup {
    fn locate(&self, c: [f64; 3]) -> At {
        let [nx, ny, _] = self.dims;
        let mut q = [0usize; 3];
        let mut f = [0.0; 3];
        for a in 0..3 {
            let hi = (self.dims[a] - 1) as f64;
            let limit = |v: f64| if v > 0.0 { v.min(hi) } else { 0.0 };
            if self.nearest {
                q[a] = limit(c[a] + 0.5).floor() as usize;
            } else {
                let v = limit(c[a]);
                q[a] = (v.floor() as usize).min(self.dims[a].saturating_sub(2));
                f[a] = v - q[a] as f64;
            }
        }
        At {
            base: q[0] + nx * (q[1] + ny * q[2]),
            f,
        }
    }

    fn fetch(&self, values: &[f32], at: &At) -> f64 {
        let [nx, ny, nz] = self.dims;
        let v = |offset: usize| f64::from(values[at.base + offset]);
        if self.nearest {
            return v(0);
        }
        let step = [
            usize::from(nx > 1),
            if ny > 1 { nx } else { 0 },
            if nz > 1 { nx * ny } else { 0 },
        ];
        let [fx, fy, fz] = at.f;
        let lerp = |a: f64, b: f64, f: f64| a + f * (b - a);
        let x = |o: usize| lerp(v(o), v(o + step[0]), fx);
        let y = |o: usize| lerp(x(o), x(o + step[1]), fy);
        lerp(y(0), y(step[2]), fz)
    }
}

/// Emission and extinction per channel of a sample of value `v` (in the optics' value
/// space) and second value `w` (the physical model's `log10 T`), from the compiled
/// tables interpolated in f64: `Optics::eval_pair` without its f32 rounding.
fn optics_f64(optics: &Optics, v: f64, w: f64) -> ([f64; 3], [f64; 3]) {
    // Table positions clamped as the f32 look-ups clamp them, NaN to the start.
    let position = |x: f64, last: f64| if x > 0.0 { x.min(last) } else { 0.0 };
    let lerp = |a: f32, b: f32, f: f64| f64::from(a) + f * (f64::from(b) - f64::from(a));
    match optics {
        Optics::Projection => ([v; 3], [0.0; 3]),
        Optics::Table(t) => {
            let entries = t.entries();
            let (lo, inv_span) = t.mapping();
            let last = (entries.len() - 1) as f64;
            let x = position((v - f64::from(lo)) * f64::from(inv_span), 1.0) * last;
            let i = (x as usize).min(entries.len() - 2);
            let f = x - i as f64;
            let (a, b) = (entries[i], entries[i + 1]);
            let e: [f64; 4] = std::array::from_fn(|c| lerp(a[c], b[c], f));
            ([e[0], e[1], e[2]], [e[3]; 3])
        }
        Optics::Physical(p) => {
            let rho = if v > 0.0 {
                v.min(f64::from(p.density_limit()))
            } else {
                0.0
            };
            let table = p.colours();
            let entries = table.entries();
            let (lo, inv_step, last) = table.mapping();
            let x = position((w - f64::from(lo)) * f64::from(inv_step), f64::from(last));
            let i = (x as usize).min(entries.len() - 2);
            let f = x - i as f64;
            let (a, b) = (entries[i], entries[i + 1]);
            let e = rho * f64::from(p.emission_per_density());
            let k = p.extinction_per_density().map(|k| f64::from(k) * rho);
            (std::array::from_fn(|c| lerp(a[c], b[c], f) * e), k)
        }
    }
}
