//! The texture the GPU renderer draws a frame into and egui shows.

use eframe::wgpu;

/// A `width` x `height` texture the renderer's display pass can write
/// (`amray_gpu::Target::Texture`) and egui can sample: `Rgba8Unorm`, which egui reads as
/// sRGB-encoded ("gamma") colour, the bytes the display pass writes with `tone.srgb`.
pub fn display_texture(device: &wgpu::Device, width: u32, height: u32) -> wgpu::Texture {
    amray_gpu::frame_texture(
        device,
        "amray view",
        (width, height),
        wgpu::TextureFormat::Rgba8Unorm,
        wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING,
    )
}
