//! The viewer's frame times without a window: `data2` (or another preset) orbited a few
//! pixels per frame, as a drag does, at reduced and at full resolution of a view of the
//! default window's size, on the CPU (render, tone map, the RGB bytes egui uploads) and
//! on the GPU (`prepare`, `encode` into an `Rgba8Unorm` texture, submit, wait), the
//! window's two paths; and the CPU frames again through the viewer's render thread
//! (`amray_viewer::worker`), whose hop the window adds. Then the level cap of reduced frames (docs/design.md §7.2): per
//! tolerance (and per `max_level`), the one-off cost (errors, pruning, renderer), the
//! patches left, the reduced frame's time on both paths, and its error (PSNR) against
//! the uncapped reduced frame and against the full frame (the reduced one stretched by
//! pixel replication), at the drag's first view.
//!
//! `cargo run --release -p amray-viewer --example frame_times -- [PRESET] [WIDTH HEIGHT] [FRAMES]`

use std::sync::Arc;
use std::sync::mpsc::channel;
use std::time::Instant;

use amray::image::{ToneMap, to_rgb8};
use amray::quality::Reference;
use amray::render::CpuRenderer;
use amray::render::level_cap::{self, Cap, Mapping, PatchErrors};
use amray::scene::DataSource;
use amray::{Camera, Hierarchy, Image, Optics, Scene, ValueSpace};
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
    println!("{preset}, view {width}x{height}, {frames} frames each, medians:");

    let cpu_times = |cpu: &CpuRenderer, quality: Quality| {
        drag(cpu, &scene, &optics, quality.size(width, height), frames)
    };
    let caps = level_caps(&h, &cpu, &optics, &scene, (width, height), frames)?;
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
    let tone = ToneMap::default();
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
    drop(ctx);
    gpu_caps(&caps, &scene, &optics, width, height, frames.min(5))?;
    let ctx = GpuContext::new()?;
    let mut g = GpuRenderer::with_context(ctx, cpu)?;
    let optics = g.optics(&scene.transfer_function)?;
    let mut gpu_times =
        |quality: Quality| gpu_drag(&mut g, &scene, &optics, quality.size(width, height), frames);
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

/// The median GPU time of a drag's frames of `size` drawn by `g` into a display texture.
fn gpu_drag(
    g: &mut GpuRenderer,
    scene: &Scene,
    optics: &Optics,
    (w, hh): (u32, u32),
    frames: usize,
) -> anyhow::Result<f64> {
    let tone = ToneMap::default();
    let device = g.context().device.clone();
    let queue = g.context().queue.clone();
    let texture = display_texture(&device, w, hh);
    let mut camera = scene.camera;
    let mut t = Vec::new();
    // One frame first: pipelines and uploads are not what a drag costs.
    for i in 0..=frames {
        camera = camera_control::orbit(&camera, 4.0, 1.0);
        let start = Instant::now();
        let frame = g.prepare(&camera, w, hh, optics, &scene.render)?;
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
}

/// A reduced frame stretched over the full view by pixel replication.
fn stretch(image: &Image, width: u32, height: u32) -> Image {
    let (w, h) = (image.width(), image.height());
    let at = |x: u32, y: u32| ((y * h / height) * w + x * w / width) as usize;
    let pick = |v: &[[f32; 3]]| -> Vec<[f32; 3]> {
        (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| v[at(x, y)])
            .collect()
    };
    Image::from_parts(
        width,
        height,
        pick(image.radiance()),
        pick(image.transmittance()),
    )
}

/// One level cap: its name and the hierarchy it leaves.
struct Capped {
    name: String,
    hierarchy: Hierarchy,
}

/// The median CPU time of a drag's frames of `size` drawn by `r` (render, tone map).
fn drag(
    r: &CpuRenderer,
    scene: &Scene,
    optics: &Optics,
    size: (u32, u32),
    frames: usize,
) -> anyhow::Result<f64> {
    let tone = ToneMap::default();
    let mut camera = scene.camera;
    let mut t = Vec::new();
    for _ in 0..frames {
        camera = camera_control::orbit(&camera, 4.0, 1.0);
        let start = Instant::now();
        let (image, _) = r.render(&camera, size.0, size.1, optics, &scene.render)?;
        std::hint::black_box(to_rgb8(&image, &tone));
        t.push(start.elapsed().as_secs_f64());
    }
    Ok(median(&mut t))
}

/// The level caps measured (tolerances, then `max_level`s), with their CPU numbers
/// printed; the renderers are returned for the GPU's turn. The view is the scene's,
/// orbited once as the drag's first frame.
fn level_caps(
    h: &Hierarchy,
    cpu: &CpuRenderer,
    optics: &Optics,
    scene: &Scene,
    view: (u32, u32),
    frames: usize,
) -> anyhow::Result<Vec<Capped>> {
    let (width, height) = view;
    let reduced = Quality::Reduced.size(width, height);
    let camera: Camera = camera_control::orbit(&scene.camera, 4.0, 1.0);
    let field = h.field_index(&scene.field)?;
    let range = cpu.field_bricks(field, ValueSpace::Linear)?.data_range();
    let start = Instant::now();
    let errors = PatchErrors::measure(h, field, &Mapping::of_optics(optics, range))?;
    let error_seconds = start.elapsed().as_secs_f64();
    let (full, _) = cpu.render(&camera, width, height, optics, &scene.render)?;
    let (plain, _) = cpu.render(&camera, reduced.0, reduced.1, optics, &scene.render)?;
    let tone = ToneMap::default();
    let vs_full = Reference::new(&full, tone);
    let vs_plain = Reference::new(&plain, tone);
    let base = drag(cpu, scene, optics, reduced, frames)?;
    println!(
        "level cap of reduced {}x{} frames ({} levels, {} patches; errors measured in {:.2} s):",
        reduced.0,
        reduced.1,
        h.levels().len(),
        h.num_patches(),
        error_seconds
    );
    let full_psnr = vs_full.compare(&stretch(&plain, width, height), None)?;
    println!(
        "  none: cpu {:.1} ms (1.00), PSNR vs full {:.1} dB (8-bit {:.1} dB)",
        base * 1e3,
        full_psnr.linear.psnr,
        full_psnr.rgb8.psnr
    );
    let mut caps: Vec<(String, Cap)> = [0.01, 0.02, 0.05, 0.1, 0.2]
        .into_iter()
        .map(|t| {
            (
                format!("tolerance {t}"),
                Cap {
                    max_level: None,
                    tolerance: Some((&errors, t)),
                },
            )
        })
        .collect();
    for m in (1..h.levels().len().saturating_sub(1)).rev() {
        caps.push((
            format!("max_level {m}"),
            Cap {
                max_level: Some(m),
                tolerance: None,
            },
        ));
    }
    let mut out = vec![Capped {
        name: "none".into(),
        hierarchy: h.clone(),
    }];
    for (name, cap) in caps {
        let start = Instant::now();
        let pruned = level_cap::prune(h, cap)?;
        let r = CpuRenderer::new(&pruned, &scene.field)?;
        r.optics(&scene.transfer_function)?;
        let build = start.elapsed().as_secs_f64();
        let t = drag(&r, scene, optics, reduced, frames)?;
        let (image, _) = r.render(&camera, reduced.0, reduced.1, optics, &scene.render)?;
        let own = vs_plain.compare(&image, None)?;
        let seen = vs_full.compare(&stretch(&image, width, height), None)?;
        println!(
            "  {name}: {} levels, {} patches, build {:.2} s; cpu {:.1} ms ({:.2}); PSNR vs uncapped reduced {:.1} dB (8-bit {:.1}), vs full {:.1} dB (8-bit {:.1})",
            pruned.levels().len(),
            pruned.num_patches(),
            build,
            t * 1e3,
            t / base,
            own.linear.psnr,
            own.rgb8.psnr,
            seen.linear.psnr,
            seen.rgb8.psnr
        );
        out.push(Capped {
            name,
            hierarchy: pruned,
        });
    }
    Ok(out)
}

/// The GPU's reduced frames for each cap, against the uncapped ones, on one device.
fn gpu_caps(
    caps: &[Capped],
    scene: &Scene,
    optics: &Optics,
    width: u32,
    height: u32,
    frames: usize,
) -> anyhow::Result<()> {
    let size = Quality::Reduced.size(width, height);
    for c in caps {
        let ctx = match GpuContext::new() {
            Ok(ctx) => ctx,
            Err(e) => {
                println!("gpu level cap: skipped, {e}");
                return Ok(());
            }
        };
        let cpu = CpuRenderer::new(&c.hierarchy, &scene.field)?;
        let mut g = GpuRenderer::with_context(ctx, cpu)?;
        g.optics(&scene.transfer_function)?;
        let t = gpu_drag(&mut g, scene, optics, size, frames)?;
        println!("  gpu {}: reduced {:.1} ms", c.name, t * 1e3);
    }
    Ok(())
}
