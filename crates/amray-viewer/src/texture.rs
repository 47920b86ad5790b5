//! The texture the GPU renderer draws a frame into and egui shows.

use eframe::wgpu;

/// A `width` x `height` texture the renderer's display pass can write
/// (`amray_gpu::Target::Texture`) and egui can sample: `Rgba8Unorm`, which egui reads as
/// sRGB-encoded ("gamma") colour, the bytes the display pass writes with `tone.srgb`.
pub fn display_texture(device: &wgpu::Device, width: u32, height: u32) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("amray view"),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8Unorm,
        usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    })
}
