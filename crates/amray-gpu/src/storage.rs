//! Where the shader reads its read-only arrays from (bricks, the kD-tree's words, the
//! optics table, the transfer function's flags): [`Storage`] (textures, or storage
//! buffers), and [`LinearTexture`], a 2D array texture used as one long array of texels.
//!
//! Either way the shader reads each word of a brick, node and block record, and each
//! `vec4<f32>` entry of a table, exactly (`textureLoad`, no sampler), and does its own
//! nearest, trilinear and table interpolation as the CPU renderer does; so both give
//! the same image bit for bit, and nothing needs `FLOAT32_FILTERABLE`. They differ only
//! in the memory path, and which is faster depends on the GPU: on lavapipe textures
//! were faster (numbers in `bench/gpu-lavapipe.md`); `examples/gpu_sweep.rs` times both
//! on a new GPU.
//!
//! A linear texture is not a 3D atlas: texel `i` lies at column `i mod W`, row
//! `(i / W) mod R`, layer `i / (W R)`, with `W` = [`ROW`] and `R` = [`LAYER_ROWS`] (or
//! the largest power of two below the adapter's texture height), so that the shader
//! splits an index with shifts and masks, and bricks keep the layout they have in
//! buffers (no packing problem, see `layout.rs`). An array of one layer takes the rows it
//! needs; one of several takes whole layers, so `R` bounds what the last layer wastes.

use crate::context::checked;
use crate::{Error, Result};

/// Where the shader reads a kind of data from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Storage {
    /// 2D array textures read with `textureLoad` (the default: on lavapipe the faster).
    #[default]
    Texture,
    /// Storage buffers.
    Buffer,
}

impl Storage {
    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Storage::Texture => "texture",
            Storage::Buffer => "buffer",
        }
    }
}

/// Texels per row: a power of two, and the 2048 that every adapter allows.
pub(crate) const ROW: u32 = 2048;

/// Rows per layer: a power of two, so that a layer holds 512 Ki texels (2 MiB of brick
/// words), the most a multi-layer array's last layer leaves unused. 2048 layers (an
/// H100's, lavapipe's) hold 1 Gi texels, the 256 every adapter allows 128 Mi. Taller
/// layers were no faster on lavapipe (data3's bricks in 18 layers of 256 rows or in one
/// of 4490 rows: within the noise of alternating runs).
pub(crate) const LAYER_ROWS: u32 = 256;

/// How texel indices map to texture coordinates on one adapter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct TextureShape {
    /// log2 of [`ROW`].
    pub row_shift: u32,
    /// log2 of texels per layer (`ROW` × rows per layer).
    pub layer_shift: u32,
    /// Layers the adapter allows in one texture.
    pub max_layers: u32,
}

impl TextureShape {
    /// The shape for `limits`: layers of [`LAYER_ROWS`] rows, or fewer where the adapter
    /// (or `max_rows`) allows fewer, in a power of two.
    pub fn new(limits: &wgpu::Limits, max_rows: Option<u32>) -> TextureShape {
        let height = LAYER_ROWS
            .min(limits.max_texture_dimension_2d)
            .min(max_rows.unwrap_or(u32::MAX))
            .max(1);
        TextureShape {
            row_shift: ROW.trailing_zeros(),
            layer_shift: ROW.trailing_zeros() + (31 - height.leading_zeros()),
            max_layers: limits.max_texture_array_layers.max(1),
        }
    }

    fn rows_per_layer(self) -> u64 {
        1 << (self.layer_shift - self.row_shift)
    }

    /// Texels one texture of this shape can hold.
    pub fn capacity(self) -> u64 {
        (self.max_layers as u64) << self.layer_shift
    }

    /// The texture extent that holds `len` texels: the rows it needs in one layer, else
    /// full layers.
    fn extent(self, len: u64) -> wgpu::Extent3d {
        let rows = len.div_ceil(ROW as u64).max(1);
        let per_layer = self.rows_per_layer();
        wgpu::Extent3d {
            width: ROW,
            height: rows.min(per_layer) as u32,
            depth_or_array_layers: rows.div_ceil(per_layer) as u32,
        }
    }

    /// The rectangles that texels `first .. first + len` cover, in order: (column, row,
    /// layer, width, height). Each is one write of consecutive source texels.
    fn copies(self, first: u64, len: u64) -> Vec<[u64; 5]> {
        let row = ROW as u64;
        let per_layer = self.rows_per_layer();
        let mut out = Vec::new();
        let (mut at, end) = (first, first + len);
        while at < end {
            let (x, y, z) = (at % row, (at / row) % per_layer, at / (row * per_layer));
            let rect = if x != 0 || end - at < row {
                [x, y, z, (row - x).min(end - at), 1]
            } else {
                let rows = ((end - at) / row).min(per_layer - y);
                [0, y, z, row, rows]
            };
            at += rect[3] * rect[4];
            out.push(rect);
        }
        out
    }
}

/// A 2D array texture holding an array of texels (see the module's mapping).
pub(crate) struct LinearTexture {
    texture: wgpu::Texture,
    shape: TextureShape,
    texel_bytes: u64,
    pub view: wgpu::TextureView,
}

impl LinearTexture {
    /// A texture of `format` (of `texel_bytes` bytes a texel) for `len` texels;
    /// `len` must be at most the shape's capacity.
    pub fn new(
        device: &wgpu::Device,
        shape: TextureShape,
        label: &str,
        format: wgpu::TextureFormat,
        texel_bytes: u64,
        len: u64,
    ) -> Result<LinearTexture> {
        if len > shape.capacity() {
            return Err(Error::Unsupported {
                what: "texels in one texture",
                have: len,
                max: shape.capacity(),
            });
        }
        let texture = checked(device, "texture allocation", || {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: shape.extent(len),
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
        })?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..wgpu::TextureViewDescriptor::default()
        });
        Ok(LinearTexture {
            texture,
            shape,
            texel_bytes,
            view,
        })
    }

    /// Write `bytes` (whole texels) from texel `first` on.
    pub fn write(&self, queue: &wgpu::Queue, first: u64, bytes: &[u8]) {
        let len = bytes.len() as u64 / self.texel_bytes;
        let mut from = 0u64;
        for [x, y, z, w, h] in self.shape.copies(first, len) {
            let n = (w * h * self.texel_bytes) as usize;
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &self.texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: x as u32,
                        y: y as u32,
                        z: z as u32,
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                &bytes[from as usize..from as usize + n],
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some((w * self.texel_bytes) as u32),
                    rows_per_image: None,
                },
                wgpu::Extent3d {
                    width: w as u32,
                    height: h as u32,
                    depth_or_array_layers: 1,
                },
            );
            from += n as u64;
        }
    }

    /// Bytes of GPU memory the texture takes.
    pub fn bytes(&self) -> u64 {
        let s = self.texture.size();
        s.width as u64 * s.height as u64 * s.depth_or_array_layers as u64 * self.texel_bytes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape(height: u32, layers: u32) -> TextureShape {
        TextureShape::new(
            &wgpu::Limits {
                max_texture_dimension_2d: height,
                max_texture_array_layers: layers,
                ..wgpu::Limits::default()
            },
            None,
        )
    }

    /// The copies write every texel of a range once, in order, where the shader's
    /// index split reads it.
    #[test]
    fn copies_cover_a_range_where_the_shader_reads_it() {
        let s = shape(4, 3);
        assert_eq!(s.capacity(), 3 * 4 * ROW as u64);
        let row = ROW as u64;
        for (first, len) in [
            (0, 1),
            (5, row),
            (0, 4 * row),
            (row - 1, 2 * row + 2),
            (3, 10 * row),
            (0, s.capacity()),
        ] {
            let mut next = first;
            for [x, y, z, w, h] in s.copies(first, len) {
                assert!(w > 0 && h > 0 && x + w <= row && y + h <= 4 && z < 3);
                for r in 0..h {
                    for c in 0..w {
                        let i = next;
                        // The shader: i & (ROW-1), (i >> row_shift) & (rows-1), i >> layer_shift.
                        let at = (
                            i & (row - 1),
                            (i >> s.row_shift) & (s.rows_per_layer() - 1),
                            i >> s.layer_shift,
                        );
                        assert_eq!(at, (x + c, y + r, z), "texel {i}");
                        next += 1;
                    }
                }
            }
            assert_eq!(next, first + len);
        }
    }

    #[test]
    fn extents_hold_every_texel() {
        let capped = TextureShape::new(&wgpu::Limits::default(), Some(5));
        assert_eq!(capped.rows_per_layer(), 4);
        // An adapter's taller textures do not make layers taller: the last layer of a
        // large array wastes less than a layer.
        let tall = shape(16384, 2048);
        assert_eq!(tall.rows_per_layer(), LAYER_ROWS as u64);
        let len = 5 * (ROW as u64 * LAYER_ROWS as u64) + 1;
        let e = tall.extent(len);
        let texels = e.width as u64 * e.height as u64 * e.depth_or_array_layers as u64;
        assert!(texels >= len && texels - len < ROW as u64 * LAYER_ROWS as u64);
        let s = shape(6, 8); // 4 rows a layer: the power of two below 6
        let e = |len| {
            let e = s.extent(len);
            (e.height, e.depth_or_array_layers)
        };
        assert_eq!(e(0), (1, 1));
        assert_eq!(e(ROW as u64), (1, 1));
        assert_eq!(e(ROW as u64 + 1), (2, 1));
        assert_eq!(e(4 * ROW as u64), (4, 1));
        assert_eq!(e(4 * ROW as u64 + 1), (4, 2));
        assert_eq!(s.capacity(), 8 * 4 * ROW as u64);
    }
}
