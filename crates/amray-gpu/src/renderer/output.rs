//! The renderer's per-size buffers ([`Output`]): the ray caster's own output (radiance
//! and transmittance planes, read back or tone-mapped), the workgroups' statistics, the
//! mappable copies of both, and the output bind groups over them (its own, and the
//! last caller buffer's), all replaced when the frame size changes.

use super::GpuRenderer;
use crate::context::{ErrorScopes, checked};
use crate::shader::{PIXELS_BINDING, STATS_BINDING};
use crate::{Error, Result};

/// Bytes per pixel in the shader's output: radiance and transmittance, three f32 each.
pub(crate) const PIXEL_BYTES: u64 = 24;

/// Per-size output buffers and bind groups.
pub(super) struct Output {
    pub width: u32,
    pub height: u32,
    pub pixels: wgpu::Buffer,
    pub stats: wgpu::Buffer,
    pub read_pixels: wgpu::Buffer,
    pub read_stats: wgpu::Buffer,
    /// The output group over `pixels` and `stats`.
    pub own: wgpu::BindGroup,
    /// The last caller buffer bound in place of `pixels`, and its group.
    pub caller: Option<(wgpu::Buffer, wgpu::BindGroup)>,
}

impl Output {
    /// Bytes of GPU memory its buffers take.
    fn bytes(&self) -> u64 {
        self.pixels.size() + self.stats.size() + self.read_pixels.size() + self.read_stats.size()
    }
}

/// Bytes of a `width` x `height` frame's pixels.
pub(super) fn pixel_bytes(width: u32, height: u32) -> u64 {
    width as u64 * height as u64 * PIXEL_BYTES
}

impl GpuRenderer {
    /// Allocate the output buffers of a `width` x `height` frame now rather than in the
    /// first frame of that size (so that a benchmark times frames, not allocations).
    pub fn reserve_output(&mut self, width: u32, height: u32) -> Result<()> {
        self.ensure_output(width, height)
    }

    pub(super) fn ensure_output(&mut self, width: u32, height: u32) -> Result<()> {
        if let Some(o) = &self.output {
            if o.width == width && o.height == height {
                return Ok(());
            }
            self.uploads.gpu_bytes -= o.bytes();
        }
        let device = &self.ctx.device;
        let scopes = ErrorScopes::push(device, "allocating the image");
        let px = pixel_bytes(width, height).next_multiple_of(16);
        let groups = (width.div_ceil(self.wg[0]) as u64 * height.div_ceil(self.wg[1]) as u64 * 8)
            .next_multiple_of(16);
        let mk = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let src = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        let dst = wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST;
        let pixels = mk("pixels", px, src);
        let stats = mk("workgroup stats", groups, src);
        let own = self.output_group(&pixels, &stats);
        let o = Output {
            width,
            height,
            pixels,
            stats,
            read_pixels: mk("read pixels", px, dst),
            read_stats: mk("read stats", groups, dst),
            own,
            caller: None,
        };
        scopes.pop()?;
        self.uploads.gpu_bytes += o.bytes();
        self.output = Some(o);
        Ok(())
    }

    /// The output group over `pixels` (whole frames of the current size) and `stats`.
    fn output_group(&self, pixels: &wgpu::Buffer, stats: &wgpu::Buffer) -> wgpu::BindGroup {
        self.ctx
            .device
            .create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("amray output"),
                layout: &self.pipelines.output_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: PIXELS_BINDING,
                        resource: pixels.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: STATS_BINDING,
                        resource: stats.as_entire_binding(),
                    },
                ],
            })
    }

    /// Make the output group over the caller's `buffer` (checked to hold a frame of
    /// the current size as storage) the current caller group.
    pub(super) fn bind_caller_buffer(&mut self, buffer: &wgpu::Buffer) -> Result<()> {
        let Some(o) = &self.output else {
            return Err(not_prepared());
        };
        if o.caller.as_ref().is_some_and(|(b, _)| b == buffer) {
            return Ok(());
        }
        let need = pixel_bytes(o.width, o.height);
        let broken = |rule: String| Error::Target {
            what: format!("the target buffer ({} bytes)", buffer.size()),
            rule,
        };
        if !buffer.usage().contains(wgpu::BufferUsages::STORAGE) {
            return Err(broken("needs the STORAGE usage".into()));
        }
        if buffer.size() < need {
            return Err(broken(format!(
                "a {}x{} frame needs {need} bytes ({PIXEL_BYTES} a pixel)",
                o.width, o.height
            )));
        }
        let limit = self.ctx.device.limits().max_storage_buffer_binding_size;
        if need > limit {
            return Err(broken(format!(
                "the frame's {need} bytes exceed the device's storage binding limit {limit}"
            )));
        }
        let stats = o.stats.clone();
        let device = &self.ctx.device;
        let group = checked(device, "binding the target buffer", || {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("amray output (caller's buffer)"),
                layout: &self.pipelines.output_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: PIXELS_BINDING,
                        resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                            buffer,
                            offset: 0,
                            size: std::num::NonZeroU64::new(need),
                        }),
                    },
                    wgpu::BindGroupEntry {
                        binding: STATS_BINDING,
                        resource: stats.as_entire_binding(),
                    },
                ],
            })
        })?;
        if let Some(o) = &mut self.output {
            o.caller = Some((buffer.clone(), group));
        }
        Ok(())
    }
}

/// The error of a frame step called before [`GpuRenderer::prepare`].
pub(super) fn not_prepared() -> Error {
    Error::Target {
        what: "the frame".into(),
        rule: "encode and read back only a frame `prepare` returned, the last one".into(),
    }
}
