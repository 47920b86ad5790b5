//! The optional last step of a frame ([`GpuRenderer::read_back`]): the renderer's own
//! output and workgroup statistics copied to mappable buffers, mapped, and turned into
//! an [`Image`] and [`RenderStats`]; the kernel time read with them.

use amray::Image;
use amray::render::RenderStats;

use super::output::{not_prepared, pixel_bytes};
use super::{GpuRenderer, PreparedFrame};
use crate::timer::KernelTimer;
use crate::{Error, Result};

fn read_err(e: impl ToString) -> Error {
    Error::Gpu {
        during: "read back",
        reason: e.to_string(),
    }
}

impl GpuRenderer {
    /// The image and statistics of `frame`, encoded (into the renderer's own buffer:
    /// [`Target::ReadBack`](super::Target::ReadBack) or a texture) and submitted by
    /// the caller: copies them out, waits for the GPU, and reads them.
    pub fn read_back(&mut self, frame: &PreparedFrame) -> Result<(Image, RenderStats)> {
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("amray read back"),
            });
        self.encode_copies(frame, &mut enc)?;
        self.ctx.queue.submit([enc.finish()]);
        self.map_frame(frame)
    }

    /// Record the copies of `frame`'s pixels and statistics to the mappable buffers.
    pub(super) fn encode_copies(
        &self,
        frame: &PreparedFrame,
        enc: &mut wgpu::CommandEncoder,
    ) -> Result<()> {
        let Some(out) = self
            .output
            .as_ref()
            .filter(|_| self.encoded == Some(frame.serial))
        else {
            return Err(not_prepared());
        };
        enc.copy_buffer_to_buffer(&out.pixels, 0, &out.read_pixels, 0, out.pixels.size());
        enc.copy_buffer_to_buffer(&out.stats, 0, &out.read_stats, 0, out.stats.size());
        Ok(())
    }

    /// Wait for the copies [`encode_copies`](Self::encode_copies) recorded and read
    /// them, and the kernel time.
    pub(super) fn map_frame(&mut self, frame: &PreparedFrame) -> Result<(Image, RenderStats)> {
        let Some(out) = &self.output else {
            return Err(not_prepared());
        };
        let (tx, rx) = std::sync::mpsc::channel();
        let mut reads = vec![&out.read_pixels, &out.read_stats];
        // A frame drawn region by region is not timed (its passes are many).
        let timed = self.timer.as_ref().filter(|_| !frame.drawn);
        reads.extend(timed.map(KernelTimer::read_buffer));
        for b in &reads {
            let tx = tx.clone();
            b.map_async(wgpu::MapMode::Read, .., move |r| {
                let _ = tx.send(r);
            });
        }
        self.wait("render")?;
        for _ in 0..reads.len() {
            rx.recv().map_err(read_err)?.map_err(read_err)?;
        }
        let (width, height) = (frame.width, frame.height);
        let n = width as usize * height as usize;
        let (radiance, transmittance) = {
            let view = out.read_pixels.get_mapped_range(..).map_err(read_err)?;
            let bytes = pixel_bytes(width, height) as usize;
            let px: &[[f32; 3]] = bytemuck::try_cast_slice(&view[..bytes]).map_err(read_err)?;
            (px[..n].to_vec(), px[n..].to_vec())
        };
        let mut stats = RenderStats::default();
        {
            let view = out.read_stats.get_mapped_range(..).map_err(read_err)?;
            let s: &[u32] = bytemuck::cast_slice(&view);
            let groups = frame.groups[0] as usize * frame.groups[1] as usize;
            for g in s[..2 * groups].chunks_exact(2) {
                stats.samples += g[0] as u64;
                stats.skipped += g[1] as u64;
            }
        }
        out.read_pixels.unmap();
        out.read_stats.unmap();
        self.kernel_seconds = match timed {
            Some(t) => t.seconds().map_err(read_err)?,
            None => None,
        };
        stats.seconds = frame.start.elapsed().as_secs_f64();
        Ok((
            Image::from_parts(width, height, radiance, transmittance),
            stats,
        ))
    }
}
