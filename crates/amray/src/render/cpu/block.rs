//! One block visit: what marching a block needs for every ray crossing it
//! ([`BlockMarch`]), the choice of its reconstruction × shading pair ([`with_sampler`],
//! which instantiates a body once per pair so that its inner loop branches on neither;
//! the slice baseline's body is another), and the scalar march of one ray's path
//! through it.

use super::Volume;
use super::path::Path;
use super::reconstruct::{Nearest, Reconstruct, Trilinear};
use super::shading::{EmitOnly, Grey, Physical, SampleShader};
use super::skip::Skip;
use crate::Centering;
use crate::integrator::RayState;
use crate::optics::Optics;
use crate::render::{Interpolation, RenderOptions};

/// What marching one block needs besides the ray: the same for every ray crossing it.
pub(in crate::render) struct BlockMarch<'v> {
    pub(in crate::render) block: usize,
    /// The block's level.
    pub(in crate::render) level: usize,
    pub(in crate::render) values: &'v [f32],
    pub(in crate::render) dims: [usize; 3],
    /// Per-level step `h = s · min dx`.
    pub(in crate::render) h: f64,
    pub(in crate::render) dx: [f64; 3],
    pub(in crate::render) prob_lo: [f64; 3],
    /// The brick's first sample index.
    pub(in crate::render) lo: [i64; 3],
    /// 0.5 for cell centres, 0 for vertices.
    pub(in crate::render) shift: f64,
    pub(in crate::render) nearest: bool,
    pub(in crate::render) skip: Skip<'v>,
    pub(in crate::render) stop_below: f32,
}

impl<'v> BlockMarch<'v> {
    pub(in crate::render) fn new(
        volume: &'v Volume,
        opts: &RenderOptions,
        block: usize,
    ) -> BlockMarch<'v> {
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

/// What to do with a block's reconstruction and shading once chosen: the generic body
/// [`with_sampler`] instantiates once per reconstruction × shading pair.
pub(in crate::render) trait BlockSampler {
    /// What the body returns.
    type Out;
    /// Run the body with the block's reconstruction `rec` and shading `shade`.
    fn run<R: Reconstruct>(self, rec: &R, shade: &impl SampleShader) -> Self::Out;
}

/// March one ray's `path` through the block `blk`, one sample at a time; returns the
/// samples taken and the sample positions skipped as invisible.
pub(super) fn march_path(
    volume: &Volume,
    blk: &BlockMarch,
    path: &Path,
    ray: &mut RayState,
) -> (u64, u64) {
    struct March<'a> {
        path: &'a Path,
        ray: &'a mut RayState,
        stop_below: f32,
        skip: &'a Skip<'a>,
    }
    impl BlockSampler for March<'_> {
        type Out = (u64, u64);
        #[inline(always)]
        fn run<R: Reconstruct>(self, rec: &R, shade: &impl SampleShader) -> (u64, u64) {
            self.path
                .run(self.ray, self.stop_below, self.skip, rec, shade)
        }
    }
    let march = March {
        path,
        ray,
        stop_below: blk.stop_below,
        skip: &blk.skip,
    };
    with_sampler(volume, blk, march)
}

/// Run `body` with the reconstruction and shading of block `blk` under the volume's
/// optics: one instantiation per (reconstruction, optics) pair, so the body's inner
/// loop has no branches on either and the grey colormap case needs one exponential per
/// sample.
#[inline(always)]
pub(in crate::render) fn with_sampler<B: BlockSampler>(
    volume: &Volume,
    blk: &BlockMarch,
    body: B,
) -> B::Out {
    let (values, dims, nearest) = (blk.values, blk.dims, blk.nearest);
    match (volume.optics, nearest) {
        (Optics::Projection, true) => body.run(&Nearest::new(values, dims), &EmitOnly),
        (Optics::Projection, false) => body.run(&Trilinear::new(values, dims), &EmitOnly),
        (Optics::Table(t), true) => body.run(&Nearest::new(values, dims), &Grey(t)),
        (Optics::Table(t), false) => body.run(&Trilinear::new(values, dims), &Grey(t)),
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
                body.run(&Nearest::new(values, dims), &shade)
            } else {
                body.run(&Trilinear::new(values, dims), &shade)
            }
        }
    }
}
