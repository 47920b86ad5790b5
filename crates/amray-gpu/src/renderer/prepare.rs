//! The first step of a frame ([`GpuRenderer::prepare`]): the checks of its size, the
//! uploads and words it needs, its buffers, pipeline and bind groups, and its uniforms
//! written through the queue. Everything here is skipped that the last frame already
//! did: a frame in which only the camera moved writes the frame's reals and nothing
//! else.

use std::time::Instant;

use amray::Centering;
use amray::camera::Camera;
use amray::optics::Optics;
use amray::render::{Interpolation, RenderOptions};

use super::GpuRenderer;
use super::output::pixel_bytes;
use crate::shader::Variant;
use crate::uniform::{FrameUniform, Params};
use crate::{Error, Result};

/// A frame [`GpuRenderer::prepare`] made ready: pass it to
/// [`encode`](GpuRenderer::encode) and, for the image, to
/// [`read_back`](GpuRenderer::read_back). Only the last prepared frame can be encoded
/// (the uniforms hold its camera).
#[derive(Debug)]
pub struct PreparedFrame {
    pub(super) serial: u64,
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) groups: [u32; 2],
    pub(super) pipeline: usize,
    pub(super) start: Instant,
    /// Drawn already (under a device budget, `prepare` casts the rays region by
    /// region): `encode` records no ray casting.
    pub(super) drawn: bool,
}

impl PreparedFrame {
    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }
}

impl GpuRenderer {
    /// Make ready a `width` x `height` frame of the field through `optics` (compiled by
    /// [`optics`](Self::optics)) seen by `camera`, as [`amray::render::CpuRenderer::render`]
    /// would render it: upload the bricks it can read that are not resident, the
    /// transfer function's words if the optics changed, allocate the buffers of a new
    /// size, compile the pipeline of a new variant, and write the frame's uniforms (they
    /// take effect at the next submission to the queue, so submit each frame's
    /// [`encode`](Self::encode) before preparing the next).
    pub fn prepare(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
    ) -> Result<PreparedFrame> {
        let start = Instant::now();
        let groups = self.check_size(width, height)?;
        let (variant, params) = self.prepare_scene(camera, width, height, optics, opts)?;
        self.ensure_output(width, height)?;
        let pipeline = self.pipelines.compile(&self.ctx.device, variant)?;
        let drawn = self.budget.is_some();
        if drawn {
            let frame = camera.frame(width, height)?;
            self.draw_regions(&frame, optics, opts, params, pipeline, groups)?;
        }
        Ok(PreparedFrame {
            serial: self.serial,
            width,
            height,
            groups,
            pipeline,
            start,
            drawn,
        })
    }

    /// What the ray caster and the slice renderer (`crate::slices`) both need for a
    /// frame: the transfer function's words, the bricks it can read resident, the
    /// scene's bind group, and the frame's uniforms written; the variant of the shader
    /// constants the frame runs (`skip` as `opts` says) and the frame's `Params` (over
    /// the whole image). Under a device budget the pool's sets are bound empty: the
    /// region passes place the bricks.
    pub(crate) fn prepare_scene(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
    ) -> Result<(Variant, Params)> {
        let frame = camera.frame(width, height)?;
        self.prepare_tf(optics)?;
        let (primary, second) = if self.budget.is_some() {
            self.pool_sets(optics)?
        } else {
            let primary = self.make_resident(optics, false, opts.skip_empty)?;
            let second = match optics {
                Optics::Physical(_) => Some(self.make_resident(optics, true, opts.skip_empty)?),
                _ => None,
            };
            (primary, second)
        };
        self.scene_group(primary, second)?;

        let centred = self.cpu.bricks(optics).centering() == Centering::Cell;
        let variant = Variant {
            optics: match optics {
                Optics::Projection => 0,
                Optics::Table(_) => 1,
                Optics::Physical(_) => 2,
            },
            nearest: opts.interpolation == Interpolation::Nearest && centred,
            skip: opts.skip_empty,
            region: self.budget.is_some(),
        };

        let part = self.cpu.partition();
        let reals = FrameUniform::new(&frame, width, height, part, opts);
        let Some(tf) = &self.tf else {
            return Err(Error::Gpu {
                during: "render",
                reason: "no transfer function words".into(),
            });
        };
        let phys = match optics {
            Optics::Physical(p) => Some(p),
            _ => None,
        };
        let colour = phys.map_or((0.0, 0.0, 0.0), |p| p.colours().mapping());
        let params = Params {
            width,
            height,
            perspective: frame.is_perspective() as u32,
            root: part.root(),
            block_base: self.layout.block_base,
            table_lo: tf.words.table_lo,
            table_inv_span: tf.words.table_inv_span,
            stop_below: (1.0 - opts.termination) as f32,
            shift: if centred { 0.5 } else { 0.0 },
            macro_base: tf.words.macro_base,
            table_len: tf.words.table_len,
            emission_per_density: phys.map_or(0.0, |p| p.emission_per_density()),
            extinction: phys.map_or([0.0; 3], |p| p.extinction_per_density()),
            density_limit: phys.map_or(0.0, |p| p.density_limit()),
            colour_lo: colour.0,
            colour_inv_step: colour.1,
            colour_last: colour.2,
            origin_x: 0,
            origin_y: 0,
            end_x: width,
            end_y: height,
            resume: 0,
        };
        let q = &self.ctx.queue;
        q.write_buffer(&self.frame, 0, &reals.bytes(self.f64));
        let same = |a: &Params| bytemuck::bytes_of(a) == bytemuck::bytes_of(&params);
        if !self.last_params.as_ref().is_some_and(same) {
            q.write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
            self.last_params = Some(params);
        }
        // The uniforms are this frame's now: a frame prepared before can no longer be
        // encoded.
        self.serial += 1;
        Ok((variant, params))
    }

    /// The workgroups of a `width` x `height` frame, checked against the device's
    /// dispatch and storage binding limits.
    fn check_size(&self, width: u32, height: u32) -> Result<[u32; 2]> {
        let limits = self.ctx.device.limits();
        let max_groups = limits.max_compute_workgroups_per_dimension as u64;
        let groups = [width.div_ceil(self.wg[0]), height.div_ceil(self.wg[1])];
        for (edge, (what, pixels)) in [
            ("image width in pixels", width),
            ("image height in pixels", height),
        ]
        .into_iter()
        .enumerate()
        {
            if groups[edge] as u64 > max_groups {
                return Err(Error::Unsupported {
                    what,
                    have: pixels as u64,
                    max: max_groups * self.wg[edge] as u64,
                });
            }
        }
        let px_bytes = pixel_bytes(width, height);
        if px_bytes
            > limits
                .max_storage_buffer_binding_size
                .min(limits.max_buffer_size)
        {
            return Err(Error::TooLarge {
                adapter: self.ctx.report.name.clone(),
                what: format!("a {width}x{height} image"),
                need_bytes: px_bytes,
                binding_bytes: limits.max_storage_buffer_binding_size,
                bindings: 1,
                available_bytes: limits.max_storage_buffer_binding_size,
            });
        }
        Ok(groups)
    }
}
