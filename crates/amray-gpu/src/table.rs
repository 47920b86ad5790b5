//! Where the optics table (a colormap's `(ε_R, ε_G, ε_B, κ)` entries, or the physical
//! model's colour table) lives on the GPU: [`TableStorage`], and the texture that holds
//! it when it is not read from the transfer-function buffer.
//!
//! Either way the shader reads entry `i` as one exact `vec4<f32>` and interpolates
//! between entries itself, as `Table::lookup` and `ColourTable::lookup` do, so both
//! give the same image bit for bit (no sampler, no filtering, so `FLOAT32_FILTERABLE`
//! does not matter). They differ only in the memory path: a storage-buffer load, or a
//! `textureLoad` through the texture cache. Which is faster depends on the GPU; the
//! numbers measured so far are in `bench/gpu-lavapipe.md`, and `examples/gpu_sweep.rs`
//! times both on a new GPU.

use crate::context::checked;
use crate::{Error, Result};

/// How the shader reads the optics table.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TableStorage {
    /// An `Rgba32Float` 2D texture, 1024 entries a row, read with `textureLoad` (the
    /// default: on lavapipe it made the whole kernel 9–20% faster than the buffer).
    #[default]
    Texture,
    /// Entries at the start of the transfer-function storage buffer, one `vec4` load each
    /// (one more storage binding).
    Buffer,
}

impl TableStorage {
    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            TableStorage::Buffer => "buffer",
            TableStorage::Texture => "texture",
        }
    }
}

/// Entries per texture row: a power of two (the shader splits an index with a mask and
/// a shift), and at most the 2048 texels a row that every adapter allows.
pub(crate) const TEXTURE_ROW: u32 = 1024;

/// The rows a table of `entries` needs (the last one padded).
pub(crate) fn texture_rows(entries: usize) -> u64 {
    (entries as u64).div_ceil(TEXTURE_ROW as u64).max(1)
}

/// A table texture and its view.
pub(crate) struct TableTexture {
    texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

impl TableTexture {
    /// Upload `entries` into a new texture, checked against the adapter's 2D limit.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        entries: &[[f32; 4]],
    ) -> Result<TableTexture> {
        let rows = texture_rows(entries.len());
        let max = device.limits().max_texture_dimension_2d as u64;
        if rows > max {
            return Err(Error::Unsupported {
                what: "optics table rows (of 1024 entries) in one texture",
                have: rows,
                max,
            });
        }
        let size = wgpu::Extent3d {
            width: TEXTURE_ROW,
            height: rows as u32,
            depth_or_array_layers: 1,
        };
        let texture = checked(device, "optics table upload", || {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some("optics table"),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba32Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
        })?;
        let mut texels = entries.to_vec();
        texels.resize(rows as usize * TEXTURE_ROW as usize, [0.0; 4]);
        queue.write_texture(
            texture.as_image_copy(),
            bytemuck::cast_slice(&texels),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(TEXTURE_ROW * 16),
                rows_per_image: None,
            },
            size,
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Ok(TableTexture { texture, view })
    }

    /// Bytes of GPU memory the texture takes.
    pub fn bytes(&self) -> u64 {
        let s = self.texture.size();
        s.width as u64 * s.height as u64 * 16
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_hold_every_entry() {
        assert_eq!(texture_rows(0), 1);
        assert_eq!(texture_rows(2), 1);
        assert_eq!(texture_rows(1024), 1);
        assert_eq!(texture_rows(1025), 2);
        assert!(TEXTURE_ROW.is_power_of_two());
    }
}
