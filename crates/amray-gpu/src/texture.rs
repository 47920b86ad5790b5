//! The 2D textures a frame is drawn into: the slice renderer's blend targets, and a
//! caller's (a window's) `Target::Texture`. One descriptor, so that every such texture
//! is what the renderer's checks expect: one layer, one sample, no mips.

/// A `width` x `height` single-layer, single-sample 2D texture of `format` with `usage`.
pub fn frame_texture(
    device: &wgpu::Device,
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}
