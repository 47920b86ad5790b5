//! A read-only array the shader indexes ([`GpuArray`]): brick words, the kD-tree's words,
//! the optics table. Held in a storage buffer, or in a linear texture with the same
//! elements at the same indices (`storage.rs`), so that layouts, uploads and the
//! shader's indices do not depend on which.

use crate::Result;
use crate::context::checked;
use crate::storage::{LinearTexture, Storage, TextureShape};

/// What one element is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Element {
    /// A `u32` (brick words).
    U32,
    /// A `vec4<u32>` (nodes, block records).
    U32x4,
    /// A `vec4<f32>` (table entries).
    F32x4,
}

impl Element {
    fn bytes(self) -> u64 {
        match self {
            Element::U32 => 4,
            Element::U32x4 | Element::F32x4 => 16,
        }
    }

    fn format(self) -> wgpu::TextureFormat {
        match self {
            Element::U32 => wgpu::TextureFormat::R32Uint,
            Element::U32x4 => wgpu::TextureFormat::Rgba32Uint,
            Element::F32x4 => wgpu::TextureFormat::Rgba32Float,
        }
    }

    /// What a texture of these elements gives `textureLoad` (exact reads, no filter).
    pub fn sample_type(self) -> wgpu::TextureSampleType {
        match self {
            Element::U32 | Element::U32x4 => wgpu::TextureSampleType::Uint,
            Element::F32x4 => wgpu::TextureSampleType::Float { filterable: false },
        }
    }

    /// The WGSL type of an element, of a texture of them, and the shader's function that
    /// reads element `i` of such a texture.
    pub fn wgsl(self) -> [&'static str; 3] {
        match self {
            Element::U32 => ["u32", "texture_2d_array<u32>", "tex_word"],
            Element::U32x4 => ["vec4<u32>", "texture_2d_array<u32>", "tex_word4"],
            Element::F32x4 => ["vec4<f32>", "texture_2d_array<f32>", "tex_entry"],
        }
    }
}

/// An array of elements on the GPU.
pub(crate) struct GpuArray {
    memory: Memory,
    element: Element,
    len: u64,
}

enum Memory {
    Buffer(wgpu::Buffer),
    Texture(LinearTexture),
}

impl GpuArray {
    /// Room for `len` elements (at least one), in `storage` (textures of `shape`).
    pub fn new(
        device: &wgpu::Device,
        storage: Storage,
        shape: TextureShape,
        label: &str,
        element: Element,
        len: u64,
    ) -> Result<GpuArray> {
        let len = len.max(1);
        let memory = match storage {
            Storage::Buffer => Memory::Buffer(checked(device, "buffer allocation", || {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: (len * element.bytes()).next_multiple_of(16),
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            })?),
            Storage::Texture => Memory::Texture(LinearTexture::new(
                device,
                shape,
                label,
                element.format(),
                element.bytes(),
                len,
            )?),
        };
        Ok(GpuArray {
            memory,
            element,
            len,
        })
    }

    /// Elements it has room for.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Write `bytes` (whole elements) from element `first` on.
    pub fn write(&self, queue: &wgpu::Queue, first: u64, bytes: &[u8]) {
        match &self.memory {
            Memory::Buffer(b) => queue.write_buffer(b, first * self.element.bytes(), bytes),
            Memory::Texture(t) => t.write(queue, first, bytes),
        }
    }

    /// The resource to bind.
    pub fn binding(&self) -> wgpu::BindingResource<'_> {
        match &self.memory {
            Memory::Buffer(b) => b.as_entire_binding(),
            Memory::Texture(t) => wgpu::BindingResource::TextureView(&t.view),
        }
    }

    /// Bytes of GPU memory it takes.
    pub fn bytes(&self) -> u64 {
        match &self.memory {
            Memory::Buffer(b) => b.size(),
            Memory::Texture(t) => t.bytes(),
        }
    }
}
