//! The viewer's frame times without a window: `data2` (or another preset) orbited a few
//! pixels per frame, as a drag does, at reduced and at full resolution of a view of the
//! default window's size, on the CPU (render, tone map, the RGB bytes egui uploads) and
//! on the GPU (`prepare`, `encode` into an `Rgba8Unorm` texture, submit, wait), the
//! window's two paths; and the CPU frames again through the viewer's render thread
//! (`amray_viewer::worker`), whose hop the window adds.
//!
//! `cargo run --release -p amray-viewer --example frame_times -- [PRESET] [WIDTH HEIGHT] [FRAMES]`

use std::sync::Arc;
use std::sync::mpsc::channel;
use std::time::Instant;

use amray::Scene;
use amray::camera::Camera;
use amray::image::{ToneMap, to_rgb8};
use amray::render::CpuRenderer;
use amray::scene::DataSource;
use amray_gpu::{GpuContext, GpuRenderer, Target};
use amray_viewer::camera_control;
use amray_viewer::progressive::Quality;
use amray_viewer::texture::display_texture;
use amray_viewer::worker::Worker;
use eframe::wgpu;

/// The median of `v` (sorted in place).
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let preset = args.first().map_or("data2", String::as_str);
    let width: u32 = args.get(1).map_or(Ok(750), |s| s.parse())?;
    let height: u32 = args.get(2).map_or(Ok(660), |s| s.parse())?;
    let frames: usize = args.get(3).map_or(Ok(20), |s| s.parse())?;
    let ds = DataSource::synth(preset, None).open()?;
    let h = ds.hierarchy;
    let scene = Scene::for_dataset(&h, DataSource::synth(preset, None));
    let cpu = CpuRenderer::new(&h, &scene.field)?;
    let optics = cpu.optics(&scene.transfer_function)?;
    let tone = ToneMap::default();
    println!("{preset}, view {width}x{height}, {frames} frames each, medians:");

    let cpu_times = |cpu: &CpuRenderer, quality: Quality| -> anyhow::Result<f64> {
        let (w, hh) = quality.size(width, height);
        let mut camera = scene.camera;
        let mut t = Vec::new();
        for _ in 0..frames {
            camera = camera_control::orbit(&camera, 4.0, 1.0);
            let start = Instant::now();
            let (image, _) = cpu.render(&camera, w, hh, &optics, &scene.render)?;
            std::hint::black_box(to_rgb8(&image, &tone));
            t.push(start.elapsed().as_secs_f64());
        }
        Ok(median(&mut t))
    };
    let cpu_reduced = cpu_times(&cpu, Quality::Reduced)?;
    let cpu_full = cpu_times(&cpu, Quality::Full)?;
    println!(
        "cpu: reduced {:.1} ms ({:.1} fps), full {:.1} ms, full/reduced {:.2}",
        cpu_reduced * 1e3,
        1.0 / cpu_reduced,
        cpu_full * 1e3,
        cpu_full / cpu_reduced
    );

    // The same frames through the viewer's render thread: the request, the render and
    // the reply with its wake-up, as the window gets them.
    let cpu = Arc::new(cpu);
    let (thread_reduced, thread_full) = {
        let (theirs, optics, render) = (Arc::clone(&cpu), optics.clone(), scene.render);
        let (woke, wake) = channel();
        let worker = Worker::spawn(
            "frame_times",
            move |(camera, w, hh): (Camera, u32, u32)| {
                let (image, _) = theirs.render(&camera, w, hh, &optics, &render).ok()?;
                Some(to_rgb8(&image, &tone))
            },
            move || {
                let _ = woke.send(());
            },
        )?;
        let thread_times = |quality: Quality| -> anyhow::Result<f64> {
            let (w, hh) = quality.size(width, height);
            let mut camera = scene.camera;
            let mut t = Vec::new();
            for _ in 0..frames {
                camera = camera_control::orbit(&camera, 4.0, 1.0);
                let start = Instant::now();
                worker.latest((camera, w, hh));
                wake.recv()?;
                anyhow::ensure!(!worker.results().is_empty(), "the frame failed");
                t.push(start.elapsed().as_secs_f64());
            }
            Ok(median(&mut t))
        };
        (
            thread_times(Quality::Reduced)?,
            thread_times(Quality::Full)?,
        )
    };
    println!(
        "cpu through the render thread: reduced {:.1} ms, full {:.1} ms ({:.3} and {:.3} of the direct times)",
        thread_reduced * 1e3,
        thread_full * 1e3,
        thread_reduced / cpu_reduced,
        thread_full / cpu_full
    );
    let cpu = Arc::try_unwrap(cpu)
        .map_err(|_| anyhow::anyhow!("the render thread still holds the renderer"))?;

    let ctx = match GpuContext::new() {
        Ok(ctx) => ctx,
        Err(e) => {
            println!("gpu: skipped, {e}");
            return Ok(());
        }
    };
    let name = ctx.report.name.clone();
    let mut g = GpuRenderer::with_context(ctx, cpu)?;
    let optics = g.optics(&scene.transfer_function)?;
    let mut gpu_times = |quality: Quality| -> anyhow::Result<f64> {
        let (w, hh) = quality.size(width, height);
        let device = g.context().device.clone();
        let queue = g.context().queue.clone();
        let texture = display_texture(&device, w, hh);
        let mut camera = scene.camera;
        let mut t = Vec::new();
        // One frame first: pipelines and uploads are not what a drag costs.
        for i in 0..=frames {
            camera = camera_control::orbit(&camera, 4.0, 1.0);
            let start = Instant::now();
            let frame = g.prepare(&camera, w, hh, &optics, &scene.render)?;
            let mut enc = device.create_command_encoder(&Default::default());
            g.encode(
                &frame,
                &mut enc,
                Target::Texture {
                    texture: &texture,
                    tone,
                },
            )?;
            queue.submit([enc.finish()]);
            let _ = device.poll(wgpu::PollType::wait_indefinitely());
            if i > 0 {
                t.push(start.elapsed().as_secs_f64());
            }
        }
        Ok(median(&mut t))
    };
    let gpu_reduced = gpu_times(Quality::Reduced)?;
    let gpu_full = gpu_times(Quality::Full)?;
    println!(
        "gpu ({name}): reduced {:.1} ms ({:.1} fps), full {:.1} ms, full/reduced {:.2}",
        gpu_reduced * 1e3,
        1.0 / gpu_reduced,
        gpu_full * 1e3,
        gpu_full / gpu_reduced
    );
    Ok(())
}
