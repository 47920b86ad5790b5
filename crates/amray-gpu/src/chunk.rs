//! One brick binding's memory on the GPU ([`Chunk`]): a storage buffer of words, or a
//! linear texture of `R32Uint` texels holding the same words at the same indices
//! (`storage.rs`), so that the layout, the uploads and the shader's indices do not
//! depend on which.

use crate::Result;
use crate::context::checked;
use crate::storage::{LinearTexture, Storage, TextureShape};

/// A brick binding's words.
pub(crate) enum Chunk {
    Buffer(wgpu::Buffer),
    Texture(LinearTexture),
}

impl Chunk {
    /// Room for `words` words (at least one), in `storage` (textures of `shape`).
    pub fn new(
        device: &wgpu::Device,
        storage: Storage,
        shape: TextureShape,
        label: &str,
        words: u64,
    ) -> Result<Chunk> {
        let words = words.max(1);
        Ok(match storage {
            Storage::Buffer => Chunk::Buffer(checked(device, "brick allocation", || {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: (words * 4).next_multiple_of(16),
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            })?),
            Storage::Texture => Chunk::Texture(LinearTexture::new(
                device,
                shape,
                label,
                wgpu::TextureFormat::R32Uint,
                4,
                words,
            )?),
        })
    }

    /// Write `words` from word `first` on.
    pub fn write(&self, queue: &wgpu::Queue, first: u64, words: &[u32]) {
        let bytes: &[u8] = bytemuck::cast_slice(words);
        match self {
            Chunk::Buffer(b) => queue.write_buffer(b, first * 4, bytes),
            Chunk::Texture(t) => t.write(queue, first, bytes),
        }
    }

    /// The resource to bind.
    pub fn binding(&self) -> wgpu::BindingResource<'_> {
        match self {
            Chunk::Buffer(b) => b.as_entire_binding(),
            Chunk::Texture(t) => wgpu::BindingResource::TextureView(&t.view),
        }
    }

    /// Bytes of GPU memory it takes.
    pub fn bytes(&self) -> u64 {
        match self {
            Chunk::Buffer(b) => b.size(),
            Chunk::Texture(t) => t.bytes(),
        }
    }
}
