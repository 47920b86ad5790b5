//! One block visit: what marching a block needs for every ray crossing it
//! ([`BlockMarch`]), and the scalar march of one ray's path through it, instantiated
//! once per reconstruction × shading pair so that its inner loop branches on neither.

use super::Volume;
use super::path::Path;
use super::reconstruct::{Nearest, Trilinear};
use super::shading::{EmitOnly, Grey, Physical};
use super::skip::Skip;
use crate::Centering;
use crate::integrator::RayState;
use crate::optics::Optics;
use crate::render::{Interpolation, RenderOptions};

/// What marching one block needs besides the ray: the same for every ray crossing it.
pub(super) struct BlockMarch<'v> {
    pub(super) block: usize,
    /// The block's level.
    pub(super) level: usize,
    pub(super) values: &'v [f32],
    pub(super) dims: [usize; 3],
    /// Per-level step `h = s · min dx`.
    pub(super) h: f64,
    pub(super) dx: [f64; 3],
    pub(super) prob_lo: [f64; 3],
    /// The brick's first sample index.
    pub(super) lo: [i64; 3],
    /// 0.5 for cell centres, 0 for vertices.
    pub(super) shift: f64,
    pub(super) nearest: bool,
    pub(super) skip: Skip<'v>,
    pub(super) stop_below: f32,
}

impl<'v> BlockMarch<'v> {
    pub(super) fn new(volume: &'v Volume, opts: &RenderOptions, block: usize) -> BlockMarch<'v> {
        let part = volume.partition;
        let brick = volume.bricks.get(block);
        let level = part.blocks()[block].level as usize;
        let dx = part.level_dx()[level];
        let centred = volume.bricks.centering() == Centering::Cell;
        BlockMarch {
            block,
            level,
            values: &brick.values,
            dims: brick.dims(),
            h: opts.step * dx[0].min(dx[1]).min(dx[2]),
            dx,
            prob_lo: part.domain_bounds().0,
            lo: brick.samples.lo,
            shift: if centred { 0.5 } else { 0.0 },
            nearest: opts.interpolation == Interpolation::Nearest && centred,
            skip: Skip {
                // Bricks with no invisible macrocell test none.
                invisible: if opts.skip_empty && volume.classes.any_invisible[block] {
                    &volume.classes.invisible[block]
                } else {
                    &[]
                },
                dims: brick.macros.dims,
            },
            stop_below: (1.0 - opts.termination) as f32,
        }
    }

    /// The samples of the ray `o + t d` over `t0..t1` in this block.
    #[inline(always)]
    pub(super) fn path(&self, o: [f64; 3], d: [f64; 3], t: (f64, f64)) -> Path {
        Path::new(o, d, self.prob_lo, self.dx, self.lo, self.shift, t, self.h)
    }

    /// The temperature bricks' values for this block, if the volume has them.
    pub(super) fn secondary(&self, volume: &'v Volume) -> Option<&'v [f32]> {
        volume.secondary.map(|s| &s.get(self.block).values[..])
    }
}

/// March one ray's `path` through the block `blk`, one sample at a time; returns the
/// samples taken and the sample positions skipped as invisible.
pub(super) fn march_path(
    volume: &Volume,
    blk: &BlockMarch,
    path: &Path,
    ray: &mut RayState,
) -> (u64, u64) {
    let (values, dims, nearest, stop_below) = (blk.values, blk.dims, blk.nearest, blk.stop_below);
    let skip = &blk.skip;
    // One loop per (reconstruction, optics) pair, so the inner loop has no branches on
    // either and the grey colormap case needs one exponential per sample.
    match (volume.optics, nearest) {
        (Optics::Projection, true) => path.run(
            ray,
            stop_below,
            skip,
            &Nearest::new(values, dims),
            &EmitOnly,
        ),
        (Optics::Projection, false) => path.run(
            ray,
            stop_below,
            skip,
            &Trilinear::new(values, dims),
            &EmitOnly,
        ),
        (Optics::Table(t), true) => {
            path.run(ray, stop_below, skip, &Nearest::new(values, dims), &Grey(t))
        }
        (Optics::Table(t), false) => path.run(
            ray,
            stop_below,
            skip,
            &Trilinear::new(values, dims),
            &Grey(t),
        ),
        (Optics::Physical(p), nearest) => {
            // Without temperature bricks every sample is as cold as the table goes
            // (made only then: this runs once per block a ray crosses).
            let cold;
            let temperature = match blk.secondary(volume) {
                Some(t) => t,
                None => {
                    cold = vec![f32::NAN; values.len()];
                    &cold[..]
                }
            };
            let shade = Physical {
                optics: p,
                temperature,
            };
            if nearest {
                path.run(ray, stop_below, skip, &Nearest::new(values, dims), &shade)
            } else {
                path.run(ray, stop_below, skip, &Trilinear::new(values, dims), &shade)
            }
        }
    }
}
