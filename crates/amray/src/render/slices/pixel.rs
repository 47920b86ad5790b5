//! One pixel of the slice baseline (docs/design.md §7.1): the pixel's ray walks the
//! kD-tree front to back, as the ray caster's does, to find the blocks it crosses; then
//! they are drawn back to front, each block's planes in descending depth, every slice's
//! sample reconstructed and shaded as the ray caster's and blended with rounding.

use super::blend::blend;
use super::{BlendRounding, SlicePrecision};
use crate::camera::Frame;
use crate::integrator::RayState;
use crate::render::RenderOptions;
use crate::render::cpu::Volume;
use crate::render::cpu::block::{BlockMarch, BlockSampler, with_sampler};
use crate::render::cpu::ray::ray_origin;
use crate::render::cpu::reconstruct::Reconstruct;
use crate::render::cpu::shading::SampleShader;

/// How a render blends: the buffer's precision and the radiance scale it holds.
#[derive(Clone, Copy)]
pub(super) struct Blending {
    pub(super) precision: SlicePrecision,
    pub(super) rounding: BlendRounding,
    pub(super) scale: f32,
}

/// A block the pixel's ray crosses over `[t0, t1)`.
#[derive(Clone, Copy)]
pub(super) struct Crossing {
    block: u32,
    t0: f64,
    t1: f64,
}

/// The frame buffer's value at pixel `(x, y)` (radiance × scale and transmittance);
/// `crossings` is scratch space kept across pixels, `counters` gathers (samples,
/// skipped sample positions).
pub(super) fn slice_pixel(
    volume: &Volume,
    frame: &Frame,
    opts: &RenderOptions,
    blending: Blending,
    (x, y): (u32, u32),
    crossings: &mut Vec<Crossing>,
    counters: &mut (u64, u64),
) -> RayState {
    let (o, d) = frame.ray(x as f64 + 0.5, y as f64 + 0.5);
    let o = ray_origin(volume.partition, frame, o, d);
    let pruned = volume.pruned(opts);
    crossings.clear();
    volume
        .partition
        .traverse_pruned(o, d, 0.0, f64::INFINITY, pruned, |block, t0, t1| {
            crossings.push(Crossing { block, t0, t1 });
            true
        });
    let (e, f) = (frame.position(), frame.forward());
    let ray = Depths {
        o,
        d,
        z0: (0..3).map(|a| (o[a] - e[a]) * f[a]).sum(),
        dz: (0..3).map(|a| d[a] * f[a]).sum(),
    };
    let mut px = RayState::default();
    // A camera ray looks forward (a perspective lens is narrower than 180°); one that
    // did not would cross no slab.
    if ray.dz <= 0.0 {
        return px;
    }
    for c in crossings.iter().rev() {
        let blk = BlockMarch::new(volume, opts, c.block as usize);
        let slices = Slices {
            ray: &ray,
            blk: &blk,
            t: (c.t0, c.t1),
            px: &mut px,
            blending,
        };
        let (taken, skipped) = with_sampler(volume, &blk, slices);
        counters.0 += taken;
        counters.1 += skipped;
    }
    px
}

/// The ray `o + t d` with its depth `z(t) = z0 + t · dz` along the camera's forward axis.
struct Depths {
    o: [f64; 3],
    d: [f64; 3],
    z0: f64,
    dz: f64,
}

/// The slices of one block that a ray meets over `t`, blended into `px`.
struct Slices<'a> {
    ray: &'a Depths,
    blk: &'a BlockMarch<'a>,
    t: (f64, f64),
    px: &'a mut RayState,
    blending: Blending,
}

impl BlockSampler for Slices<'_> {
    type Out = (u64, u64);

    #[inline(always)]
    fn run<R: Reconstruct>(self, rec: &R, shade: &impl SampleShader) -> (u64, u64) {
        let Slices {
            ray,
            blk,
            t: (t0, t1),
            px,
            blending,
        } = self;
        let h = blk.h;
        // Planes z = (k + ½) h with z(t0) ≤ z < z(t1): consecutive blocks' intervals
        // meet exactly, so each plane of a level is drawn once per ray.
        let first = (ray.z0 + t0 * ray.dz) / h - 0.5;
        let end = (ray.z0 + t1 * ray.dz) / h - 0.5;
        let (first, end) = (first.ceil() as i64, end.ceil() as i64);
        // The slab a slice stands for, measured along this ray.
        let dt = (h / ray.dz) as f32;
        // Brick coordinates c(t) = c0 + t·cd, as the ray caster's `Path` has them, at
        // plane k's t = ((k + ½) h − z0) / dz: c = base + k · per_plane.
        let mut base = [0.0; 3];
        let mut per_plane = [0.0; 3];
        for a in 0..3 {
            let c0 = (ray.o[a] - blk.prob_lo[a]) / blk.dx[a] - blk.lo[a] as f64 - blk.shift;
            let cd = ray.d[a] / blk.dx[a];
            base[a] = c0 + (0.5 * h - ray.z0) / ray.dz * cd;
            per_plane[a] = h / ray.dz * cd;
        }
        let (mut taken, mut skipped) = (0, 0);
        for k in (first..end).rev() {
            let k = k as f64;
            // Written out: `array::map` is not reliably inlined in a sample loop.
            let c = [
                (base[0] + k * per_plane[0]) as f32,
                (base[1] + k * per_plane[1]) as f32,
                (base[2] + k * per_plane[2]) as f32,
            ];
            let at = rec.locate(c);
            // An invisible sample blends as the identity.
            if blk.skip.invisible_cell(R::corner(&at)).is_some() {
                skipped += 1;
                continue;
            }
            blend(
                px,
                &shade.segment(rec, &at, dt),
                blending.scale,
                blending.precision,
                blending.rounding,
            );
            taken += 1;
        }
        (taken, skipped)
    }
}
