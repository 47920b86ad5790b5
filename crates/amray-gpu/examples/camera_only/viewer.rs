//! The window's path: each frame prepared and encoded into the caller's own encoder,
//! writing the caller's texture (tone-mapped) or storage buffer, submitted, and waited
//! for (a window would not wait; the wait makes the frame's time measurable). No
//! read-back. Its "host ms" is prepare, encode and submit, measured.

use std::time::Instant;

use amray::camera::Camera;
use amray::image::ToneMap;
use amray::optics::Optics;
use amray::render::RenderOptions;
use amray_gpu::{GpuRenderer, Target};

use super::{orbit, report};

pub fn run(
    gpu: &mut GpuRenderer,
    base: &Camera,
    [width, height]: [u32; 2],
    frames: usize,
    optics: &Optics,
    opts: &RenderOptions,
) -> Result<(), Box<dyn std::error::Error>> {
    let device = gpu.context().device.clone();
    let queue = gpu.context().queue.clone();
    let texture = amray_gpu::frame_texture(
        &device,
        "window",
        (width, height),
        wgpu::TextureFormat::Rgba8Unorm,
        wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING,
    );
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("caller's radiance"),
        size: width as u64 * height as u64 * 24,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let tone = ToneMap::default();
    for (path, target) in [
        (
            "prepare+encode texture",
            Target::Texture {
                texture: &texture,
                tone,
            },
        ),
        ("prepare+encode buffer", Target::Buffer(&buffer)),
    ] {
        let (mut wall, mut host) = (Vec::new(), Vec::new());
        // Frame 0 warms up the target's bind group and the display pipeline.
        for i in 0..=frames {
            let camera = orbit(base, (i + 1) as f64);
            let start = Instant::now();
            let frame = gpu.prepare(&camera, width, height, optics, opts)?;
            let mut enc = device.create_command_encoder(&Default::default());
            gpu.encode(&frame, &mut enc, target)?;
            queue.submit([enc.finish()]);
            let submitted = start.elapsed().as_secs_f64();
            device.poll(wgpu::PollType::wait_indefinitely())?;
            if i > 0 {
                wall.push(start.elapsed().as_secs_f64());
                host.push(submitted);
            }
        }
        report(path, &wall, &[], &host);
    }
    Ok(())
}
