//! One camera ray through the volume: where it starts, its front-to-back walk through
//! the kD-tree (skipping pruned subtrees), and the march of each block it crosses, until
//! it is opaque.

use super::Volume;
use super::block::{BlockMarch, march_path};
use crate::camera::Frame;
use crate::integrator::RayState;
use crate::partition::Partition;
use crate::render::RenderOptions;

/// Integrate one camera ray through the volume; `counters` gathers (samples, skipped
/// sample positions). Orthographic rays are moved back so they see the whole domain along the view.
pub fn cast(
    volume: &Volume,
    frame: &Frame,
    opts: &RenderOptions,
    o: [f64; 3],
    d: [f64; 3],
    counters: &mut (u64, u64),
) -> RayState {
    let o = ray_origin(volume.partition, frame, o, d);
    integrate_ray(volume, opts, o, d, 0.0, f64::INFINITY, counters)
}

/// [`cast`] continued from `ray` (its state after the blocks met before), visiting only
/// the kD nodes that `skip` does not mark. A ray already opaque is returned unchanged,
/// as the whole-tree traversal would have stopped it.
pub(in crate::render) fn cast_from(
    volume: &Volume,
    frame: &Frame,
    opts: &RenderOptions,
    (o, d): ([f64; 3], [f64; 3]),
    skip: &[bool],
    ray: RayState,
    counters: &mut (u64, u64),
) -> RayState {
    if ray.max_transmittance() < (1.0 - opts.termination) as f32 {
        return ray;
    }
    let o = ray_origin(volume.partition, frame, o, d);
    continue_ray(
        volume,
        opts,
        (o, d),
        (0.0, f64::INFINITY),
        skip,
        ray,
        counters,
    )
}

/// Where a camera ray starts: at the eye for perspective, and moved back along `d` for
/// orthographic rays, so that they see the whole domain along the view.
pub(crate) fn ray_origin(
    partition: &Partition,
    frame: &Frame,
    o: [f64; 3],
    d: [f64; 3],
) -> [f64; 3] {
    if frame.is_perspective() {
        return o;
    }
    let (lo, hi) = partition.domain_bounds();
    let centre = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
    let diag = (0..3).map(|a| (hi[a] - lo[a]).powi(2)).sum::<f64>().sqrt();
    let to_centre = (0..3)
        .map(|a| (centre[a] - o[a]).powi(2))
        .sum::<f64>()
        .sqrt();
    let back = diag + to_centre;
    [0, 1, 2].map(|a| o[a] - back * d[a])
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
    let pruned = volume.pruned(opts);
    let fresh = RayState::default();
    continue_ray(
        volume,
        opts,
        (o, d),
        (t_min, t_max),
        pruned,
        fresh,
        counters,
    )
}

/// Continue `ray` along `o + t d` over `[t_min, t_max]` through the blocks of the kD
/// nodes `skip` does not mark, front to back, until it is opaque.
fn continue_ray(
    volume: &Volume,
    opts: &RenderOptions,
    (o, d): ([f64; 3], [f64; 3]),
    (t_min, t_max): (f64, f64),
    skip: &[bool],
    mut ray: RayState,
    counters: &mut (u64, u64),
) -> RayState {
    let stop_below = (1.0 - opts.termination) as f32;
    volume
        .partition
        .traverse_pruned(o, d, t_min, t_max, skip, |b, t0, t1| {
            let visit = Visit {
                block: b as usize,
                t0,
                t1,
            };
            let (taken, skipped) = march(volume, opts, &visit, o, d, &mut ray);
            counters.0 += taken;
            counters.1 += skipped;
            ray.max_transmittance() >= stop_below
        });
    ray
}

/// One block crossed by a ray over `[t0, t1]`.
struct Visit {
    block: usize,
    t0: f64,
    t1: f64,
}

/// March through one block with the level's step; returns the samples taken and the
/// sample positions skipped as invisible.
fn march(
    volume: &Volume,
    opts: &RenderOptions,
    v: &Visit,
    o: [f64; 3],
    d: [f64; 3],
    ray: &mut RayState,
) -> (u64, u64) {
    let blk = BlockMarch::new(volume, opts, v.block);
    march_path(volume, &blk, &blk.path(o, d, (v.t0, v.t1)), ray)
}
