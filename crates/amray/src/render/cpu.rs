//! The CPU ray caster (DESIGN §5, §7): rayon over tiles of pixels, per-ray kD-tree
//! traversal, per-level steps with an exact last interval, early termination and
//! block-level empty-space skipping. Output is deterministic: every pixel is computed
//! independently of how tiles are scheduled.

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::{Interpolation, RenderOptions, RenderStats};
use crate::brick::{Brick, Bricks};
use crate::camera::Frame;
use crate::integrator::RayState;
use crate::optics::Optics;
use crate::partition::Partition;
use crate::{Centering, Image};

const TILE: u32 = 16;

/// What a render draws: the partition, one field's bricks and the optics (yt's render source).
#[derive(Clone, Copy)]
pub struct Volume<'a> {
    /// The kD-tree of blocks.
    pub partition: &'a Partition,
    /// Bricks of the rendered field, one per block.
    pub bricks: &'a Bricks,
    /// The compiled transfer function.
    pub optics: &'a Optics,
}

/// Render `volume` through `frame`.
pub fn render(volume: &Volume, frame: &Frame, opts: &RenderOptions) -> (Image, RenderStats) {
    render_with_progress(volume, frame, opts, &|_, _| {})
}

/// Render `volume` through `frame`, calling `progress(done, total)` (in tiles) as tiles
/// finish, from whichever thread finished them.
pub fn render_with_progress(
    volume: &Volume,
    frame: &Frame,
    opts: &RenderOptions,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> (Image, RenderStats) {
    let start = std::time::Instant::now();
    let (w, h) = (frame.width(), frame.height());
    let tiles_x = w.div_ceil(TILE);
    let tiles_y = h.div_ceil(TILE);
    let total = (tiles_x * tiles_y) as u64;
    let done = AtomicU64::new(0);
    let tiles: Vec<(Vec<RayState>, u64, u64)> = (0..tiles_x * tiles_y)
        .into_par_iter()
        .map(|t| {
            let tile = render_tile(
                volume,
                frame,
                opts,
                (t % tiles_x) * TILE,
                (t / tiles_x) * TILE,
            );
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            tile
        })
        .collect();
    let n = w as usize * h as usize;
    let mut radiance = vec![[0.0; 3]; n];
    let mut transmittance = vec![[1.0; 3]; n];
    let mut stats = RenderStats::default();
    for (t, (states, samples, skipped)) in tiles.into_iter().enumerate() {
        let (x0, y0) = ((t as u32 % tiles_x) * TILE, (t as u32 / tiles_x) * TILE);
        let tw = TILE.min(w - x0);
        for (i, s) in states.into_iter().enumerate() {
            let (x, y) = (x0 + i as u32 % tw, y0 + i as u32 / tw);
            let p = y as usize * w as usize + x as usize;
            radiance[p] = s.radiance;
            transmittance[p] = s.transmittance;
        }
        stats.samples += samples;
        stats.skipped += skipped;
    }
    stats.seconds = start.elapsed().as_secs_f64();
    (Image::from_parts(w, h, radiance, transmittance), stats)
}

fn render_tile(
    volume: &Volume,
    frame: &Frame,
    opts: &RenderOptions,
    x0: u32,
    y0: u32,
) -> (Vec<RayState>, u64, u64) {
    let x1 = (x0 + TILE).min(frame.width());
    let y1 = (y0 + TILE).min(frame.height());
    let mut out = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
    let mut counters = (0u64, 0u64);
    for y in y0..y1 {
        for x in x0..x1 {
            let (o, d) = frame.ray(x as f64 + 0.5, y as f64 + 0.5);
            out.push(cast(volume, frame, opts, o, d, &mut counters));
        }
    }
    (out, counters.0, counters.1)
}

/// Integrate one camera ray through the volume; `counters` gathers (samples, skipped
/// blocks). Orthographic rays are moved back so they see the whole domain along the view.
pub fn cast(
    volume: &Volume,
    frame: &Frame,
    opts: &RenderOptions,
    o: [f64; 3],
    d: [f64; 3],
    counters: &mut (u64, u64),
) -> RayState {
    let o = if frame.is_perspective() {
        o
    } else {
        let (lo, hi) = volume.partition.domain_bounds();
        let centre = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
        let diag = (0..3).map(|a| (hi[a] - lo[a]).powi(2)).sum::<f64>().sqrt();
        let to_centre = (0..3)
            .map(|a| (centre[a] - o[a]).powi(2))
            .sum::<f64>()
            .sqrt();
        let back = diag + to_centre;
        [0, 1, 2].map(|a| o[a] - back * d[a])
    };
    integrate_ray(volume, opts, o, d, 0.0, f64::INFINITY, counters)
}

/// Integrate the ray `o + t d` (unit `d`) over `t` in `[t_min, t_max]` inside the domain.
pub fn integrate_ray(
    volume: &Volume,
    opts: &RenderOptions,
    o: [f64; 3],
    d: [f64; 3],
    t_min: f64,
    t_max: f64,
    counters: &mut (u64, u64),
) -> RayState {
    let part = volume.partition;
    let mut ray = RayState::default();
    let stop_below = (1.0 - opts.termination) as f32;
    part.traverse(o, d, t_min, t_max, |b, t0, t1| {
        let brick = volume.bricks.get(b as usize);
        if opts.skip_empty && volume.optics.is_invisible(brick.min, brick.max) {
            counters.1 += 1;
            return true;
        }
        let block = &part.blocks()[b as usize];
        let dx = part.level_dx()[block.level as usize];
        let step = opts.step * dx[0].min(dx[1]).min(dx[2]);
        counters.0 += march(
            volume,
            brick,
            part,
            block.level as usize,
            o,
            d,
            t0,
            t1,
            step,
            opts.interpolation,
            &mut ray,
            stop_below,
        );
        ray.max_transmittance() >= stop_below
    });
    ray
}

/// March through one block from `t0` to `t1` with step `h`; returns the samples taken.
#[allow(clippy::too_many_arguments)]
fn march(
    volume: &Volume,
    brick: &Brick,
    part: &Partition,
    level: usize,
    o: [f64; 3],
    d: [f64; 3],
    t0: f64,
    t1: f64,
    h: f64,
    interp: Interpolation,
    ray: &mut RayState,
    stop_below: f32,
) -> u64 {
    let dx = part.level_dx()[level];
    let (prob_lo, _) = part.domain_bounds();
    let centred = volume.bricks.centering() == Centering::Cell;
    let shift = if centred { 0.5 } else { 0.0 };
    // Brick coordinates c(t) = c0 + t·cd, with c = 0 at the first sample.
    let c0 = [0, 1, 2].map(|a| (o[a] - prob_lo[a]) / dx[a] - brick.samples.lo[a] as f64 - shift);
    let cd = [0, 1, 2].map(|a| d[a] / dx[a]);
    let dims = brick.dims();
    let n = ((t1 - t0) / h).ceil().max(1.0) as u64;
    let sampler = Sampler {
        values: &brick.values,
        dims,
        nearest: interp == Interpolation::Nearest && centred,
    };
    for i in 0..n {
        let ta = t0 + i as f64 * h;
        let tb = (ta + h).min(t1);
        let tm = 0.5 * (ta + tb);
        let c = [0, 1, 2].map(|a| (c0[a] + tm * cd[a]) as f32);
        let v = sampler.sample(c);
        let s = volume.optics.eval(v);
        ray.segment(&s, (tb - ta) as f32);
        if ray.max_transmittance() < stop_below {
            return i + 1;
        }
    }
    n
}

struct Sampler<'a> {
    values: &'a [f32],
    dims: [usize; 3],
    nearest: bool,
}

impl Sampler<'_> {
    #[inline(always)]
    fn sample(&self, c: [f32; 3]) -> f32 {
        let [nx, ny, nz] = self.dims;
        if self.nearest {
            let i = ((c[0] + 0.5).floor().max(0.0) as usize).min(nx - 1);
            let j = ((c[1] + 0.5).floor().max(0.0) as usize).min(ny - 1);
            let k = ((c[2] + 0.5).floor().max(0.0) as usize).min(nz - 1);
            return self.values[i + nx * (j + ny * k)];
        }
        let cl = |v: f32, n: usize| -> (usize, f32) {
            let v = v.clamp(0.0, (n - 1) as f32);
            let i = (v as usize).min(n.saturating_sub(2));
            (i, v - i as f32)
        };
        let (i, fx) = cl(c[0], nx);
        let (j, fy) = cl(c[1], ny);
        let (k, fz) = cl(c[2], nz);
        let sx = usize::from(nx > 1);
        let sy = if ny > 1 { nx } else { 0 };
        let sz = if nz > 1 { nx * ny } else { 0 };
        let base = i + nx * (j + ny * k);
        let v = self.values;
        let lerp = |a: f32, b: f32, f: f32| a + f * (b - a);
        let x00 = lerp(v[base], v[base + sx], fx);
        let x10 = lerp(v[base + sy], v[base + sy + sx], fx);
        let x01 = lerp(v[base + sz], v[base + sz + sx], fx);
        let x11 = lerp(v[base + sz + sy], v[base + sz + sy + sx], fx);
        lerp(lerp(x00, x10, fy), lerp(x01, x11, fy), fz)
    }
}
