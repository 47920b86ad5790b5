//! The slice renderer's frame buffers: one or three colour targets of a precision's
//! format and size (kept while they fit the frame), their copies to a mappable buffer,
//! and the read-back into an [`Image`] (C / scale, T).

use amray::Image;
use amray::render::SlicePrecision;

use super::pipeline::format;
use crate::{Error, Result};

/// Bytes per texel of a precision's format.
fn texel_bytes(p: SlicePrecision) -> u32 {
    match p {
        SlicePrecision::F32 => 16,
        SlicePrecision::F16 => 8,
        SlicePrecision::U8 => 4,
    }
}

/// A frame's targets and the buffer they are read back through.
pub(crate) struct Targets {
    pub width: u32,
    pub height: u32,
    pub precision: SlicePrecision,
    pub views: Vec<wgpu::TextureView>,
    textures: Vec<wgpu::Texture>,
    /// Row pitch in the read-back buffer (rows padded to wgpu's copy alignment).
    row_bytes: u32,
    read: wgpu::Buffer,
}

impl Targets {
    /// `count` targets of `width` x `height` in `precision`'s format.
    pub fn new(
        device: &wgpu::Device,
        adapter: &str,
        width: u32,
        height: u32,
        precision: SlicePrecision,
        count: usize,
    ) -> Result<Targets> {
        let limits = device.limits();
        let max = limits.max_texture_dimension_2d;
        for (what, v) in [
            ("image width in pixels", width),
            ("image height in pixels", height),
        ] {
            if v > max {
                return Err(Error::Unsupported {
                    what,
                    have: v as u64,
                    max: max as u64,
                });
            }
        }
        let bytes_per_sample = texel_bytes(precision) as u64 * count as u64;
        if bytes_per_sample > limits.max_color_attachment_bytes_per_sample as u64
            || count as u64 > limits.max_color_attachments as u64
        {
            return Err(Error::Limit {
                adapter: adapter.to_string(),
                what: "max_color_attachment_bytes_per_sample",
                have: limits.max_color_attachment_bytes_per_sample as u64,
                need: bytes_per_sample,
            });
        }
        let row_bytes =
            (width * texel_bytes(precision)).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let size = row_bytes as u64 * height as u64 * count as u64;
        if size > limits.max_buffer_size {
            return Err(Error::TooLarge {
                adapter: adapter.to_string(),
                what: format!("a {width}x{height} slice frame buffer"),
                need_bytes: size,
                binding_bytes: limits.max_buffer_size,
                bindings: 1,
                available_bytes: limits.max_buffer_size,
            });
        }
        let textures: Vec<wgpu::Texture> = (0..count)
            .map(|_| {
                crate::frame_texture(
                    device,
                    "amray slices target",
                    (width, height),
                    format(precision),
                    wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                )
            })
            .collect();
        let views = textures
            .iter()
            .map(|t| t.create_view(&Default::default()))
            .collect();
        let read = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("amray slices read back"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Ok(Targets {
            width,
            height,
            precision,
            views,
            textures,
            row_bytes,
            read,
        })
    }

    /// Record the copies of every target into the read-back buffer.
    pub fn encode_copies(&self, enc: &mut wgpu::CommandEncoder) {
        let plane = self.row_bytes as u64 * self.height as u64;
        for (i, t) in self.textures.iter().enumerate() {
            enc.copy_texture_to_buffer(
                t.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer: &self.read,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: plane * i as u64,
                        bytes_per_row: Some(self.row_bytes),
                        rows_per_image: Some(self.height),
                    },
                },
                t.size(),
            );
        }
    }

    /// Map the read-back buffer (after the copies were submitted) and decode it: the
    /// targets' colour divided by `scale`, and their alpha as transmittance.
    pub fn read(&self, device: &wgpu::Device, scale: f32) -> Result<Image> {
        let err = |e: String| Error::Gpu {
            during: "slice read back",
            reason: e,
        };
        let (tx, rx) = std::sync::mpsc::channel();
        self.read.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| err(e.to_string()))?;
        rx.recv()
            .map_err(|e| err(e.to_string()))?
            .map_err(|e| err(e.to_string()))?;
        let (w, h) = (self.width as usize, self.height as usize);
        let mut radiance = vec![[0.0f32; 3]; w * h];
        let mut transmittance = vec![[1.0f32; 3]; w * h];
        {
            let view = self
                .read
                .get_mapped_range(..)
                .map_err(|e| err(e.to_string()))?;
            let plane = self.row_bytes as usize * h;
            let tb = texel_bytes(self.precision) as usize;
            let count = self.textures.len();
            for (t, bytes) in view.chunks_exact(plane).take(count).enumerate() {
                for y in 0..h {
                    let row = &bytes[y * self.row_bytes as usize..][..w * tb];
                    for (x, texel) in row.chunks_exact(tb).enumerate() {
                        let v = decode(self.precision, texel);
                        let p = y * w + x;
                        if count == 1 {
                            radiance[p] = [v[0] / scale, v[1] / scale, v[2] / scale];
                            transmittance[p] = [v[3]; 3];
                        } else {
                            radiance[p][t] = v[0] / scale;
                            transmittance[p][t] = v[3];
                        }
                    }
                }
            }
        }
        self.read.unmap();
        Ok(Image::from_parts(
            self.width,
            self.height,
            radiance,
            transmittance,
        ))
    }
}

/// One texel's four channels as f32.
fn decode(p: SlicePrecision, texel: &[u8]) -> [f32; 4] {
    std::array::from_fn(|c| match p {
        SlicePrecision::F32 => f32::from_le_bytes([
            texel[4 * c],
            texel[4 * c + 1],
            texel[4 * c + 2],
            texel[4 * c + 3],
        ]),
        SlicePrecision::F16 => {
            half::f16::from_bits(u16::from_le_bytes([texel[2 * c], texel[2 * c + 1]])).to_f32()
        }
        SlicePrecision::U8 => texel[c] as f32 / 255.0,
    })
}
