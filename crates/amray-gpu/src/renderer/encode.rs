//! The second step of a frame ([`GpuRenderer::encode`]): the ray-casting dispatch, with
//! its timestamps where the device has them, recorded into the caller's command encoder
//! and writing a [`Target`]; for a texture, the display pass after it.

use amray::image::ToneMap;

use super::output::{not_prepared, pixel_bytes};
use super::{GpuRenderer, PreparedFrame};
use crate::shader::{OUTPUT_GROUP, SCENE_GROUP};
use crate::timer::KernelTimer;
use crate::tone::check_texture;
use crate::{Error, Result};

/// Where [`GpuRenderer::encode`] writes a frame.
#[derive(Clone, Copy, Debug)]
pub enum Target<'a> {
    /// The renderer's own buffer, which [`GpuRenderer::read_back`] reads.
    ReadBack,
    /// A caller's buffer with the `STORAGE` usage and room for the frame: the radiance
    /// of every pixel (RGB, f32, row-major, row 0 at the top), then the transmittance
    /// of every pixel, 24 bytes a pixel in all (the layout of
    /// [`amray::Image::from_parts`]' two arrays).
    Buffer(&'a wgpu::Buffer),
    /// A caller's 2D texture of the frame's size with the `STORAGE_BINDING` usage, in
    /// `Rgba8Unorm`, `Rgba16Float` or `Rgba32Float`, written as
    /// [`amray::image::to_rgb8`] would colour the image (exposure, background through
    /// the transmittance, sRGB or linear) with alpha 1; an `Rgba8Unorm` texture holds
    /// the same bytes within one unit (the GPU's `pow` and rounding). The rays go to
    /// the renderer's own buffer first, so [`GpuRenderer::read_back`] works after it
    /// too. For an sRGB view (`Rgba8UnormSrgb`), create the texture `Rgba8Unorm` with
    /// that view format and `tone.srgb` set.
    Texture {
        /// The texture.
        texture: &'a wgpu::Texture,
        /// How radiance becomes colour.
        tone: ToneMap,
    },
}

impl GpuRenderer {
    /// Record `frame` (the last one [`prepare`](Self::prepare)d) into `enc`, writing
    /// `target` (checked first: a typed error names what does not fit). Submit `enc`
    /// before the next `prepare`. Nothing is read back; the kernel time, where the
    /// device has timestamps, is resolved in `enc` and read by
    /// [`read_back`](Self::read_back).
    pub fn encode(
        &mut self,
        frame: &PreparedFrame,
        enc: &mut wgpu::CommandEncoder,
        target: Target<'_>,
    ) -> Result<()> {
        if frame.serial != self.serial {
            return Err(not_prepared());
        }
        let (width, height) = (frame.width, frame.height);
        match target {
            Target::Buffer(buffer) => self.bind_caller_buffer(buffer)?,
            Target::Texture { texture, .. } => check_texture(texture, width, height)?,
            Target::ReadBack => {}
        }
        let (Some(out), Some(scene)) = (&self.output, &self.scene) else {
            return Err(not_prepared());
        };
        let output = match (target, &out.caller) {
            (Target::Buffer(_), Some((_, group))) => group,
            _ => &out.own,
        };
        if frame.drawn {
            // Drawn by `prepare`'s region passes into the renderer's own buffer.
            if let Target::Buffer(buffer) = target {
                if !buffer.usage().contains(wgpu::BufferUsages::COPY_DST) {
                    return Err(Error::Target {
                        what: format!("the target buffer ({} bytes)", buffer.size()),
                        rule: "a frame drawn under a device budget is copied into it: it needs \
                               the COPY_DST usage"
                            .into(),
                    });
                }
                enc.copy_buffer_to_buffer(&out.pixels, 0, buffer, 0, pixel_bytes(width, height));
            }
        } else {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("raycast"),
                timestamp_writes: self.timer.as_ref().map(KernelTimer::pass_writes),
            });
            pass.set_pipeline(self.pipelines.at(frame.pipeline));
            pass.set_bind_group(SCENE_GROUP, &scene.group, &[]);
            pass.set_bind_group(OUTPUT_GROUP, output, &[]);
            pass.dispatch_workgroups(frame.groups[0], frame.groups[1], 1);
            drop(pass);
            if let Some(t) = &self.timer {
                t.resolve(enc);
            }
        }
        let own = match target {
            Target::Buffer(_) => false,
            Target::ReadBack => true,
            Target::Texture { texture, tone } => {
                let (device, queue) = (&self.ctx.device, &self.ctx.queue);
                let pixels = &out.pixels;
                self.tone
                    .encode(device, queue, enc, pixels, texture, &tone, [width, height])?;
                true
            }
        };
        self.encoded = own.then_some(frame.serial);
        Ok(())
    }
}
