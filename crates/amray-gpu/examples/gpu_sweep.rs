//! The GPU renderer's tuning knobs on one preset and size, for a first look at a new GPU:
//! workgroup shape, f64 or f32 ray set-up, f32 or f16 bricks, and the read-only arrays
//! (bricks, kD-tree, optics table) in textures or in storage buffers. Prints one line per
//! combination (kernel time from GPU timestamps, best and mean, and the end-to-end frame
//! rate) and checks each image against the first combination's.
//!
//! `cargo run --release -p amray-gpu --example gpu_sweep -- data3 760 700 10`

use std::time::Instant;

use amray::render::{CpuRenderer, RenderOptions, bench_view};
use amray::synth::{Preset, SynthOptions};
use amray_gpu::{BrickFormat, GpuContext, GpuOptions, GpuRenderer, Storage};

const WORKGROUPS: [[u32; 2]; 6] = [[8, 8], [16, 8], [8, 4], [16, 16], [32, 4], [32, 2]];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, default: &str| args.get(i).cloned().unwrap_or(default.into());
    let preset = Preset::from_name(&arg(1, "data3"))?;
    let (width, height): (u32, u32) = (arg(2, "760").parse()?, arg(3, "700").parse()?);
    let frames: u32 = arg(4, "10").parse()?;
    let t = Instant::now();
    let h = preset.generate(&SynthOptions::default())?;
    println!(
        "{} generated in {:.1} s",
        preset.name(),
        t.elapsed().as_secs_f64()
    );
    let camera = bench_view::camera(h.geometry());
    let opts = RenderOptions::default();
    println!("workgroup setup bricks storage | kernel best ms  mean ms | render fps | max diff");
    // Storage comes early, so that a sweep cut short still compares it.
    let (tex, buf) = (Storage::Texture, Storage::Buffer);
    let mut configs = Vec::new();
    for (bricks, f32_setup, storage) in [
        (BrickFormat::F32, false, tex),
        (BrickFormat::F32, false, buf),
        (BrickFormat::F16, false, tex),
        (BrickFormat::F16, false, buf),
        (BrickFormat::F32, true, tex),
        (BrickFormat::F16, true, tex),
    ] {
        for workgroup in WORKGROUPS {
            configs.push((bricks, f32_setup, workgroup, storage));
        }
    }
    let mut reference: Option<amray::Image> = None;
    for (bricks, f32_setup, workgroup, storage) in configs {
        let options = GpuOptions {
            bricks,
            f32_setup,
            workgroup: Some(workgroup),
            storage,
            ..GpuOptions::default()
        };
        let cpu = CpuRenderer::new(&h, "density")?;
        let mut gpu = GpuRenderer::with_options(GpuContext::new()?, cpu, options)?;
        let optics = gpu.optics(&bench_view::colormap_tf())?;
        gpu.render(&camera, 16, 16, &optics, &opts)?;
        gpu.reserve_output(width, height)?;
        let (mut best, mut sum, mut wall) = (f64::INFINITY, 0.0, 0.0);
        let mut image = None;
        for _ in 0..frames {
            let (img, stats) = gpu.render(&camera, width, height, &optics, &opts)?;
            let k = gpu.kernel_seconds().unwrap_or(f64::NAN);
            best = best.min(k);
            sum += k;
            wall += stats.seconds;
            image = Some(img);
        }
        let image = image.ok_or("no frame rendered")?;
        let error = image.radiance_error(reference.get_or_insert_with(|| image.clone()));
        println!(
            "{:>5}x{:<3} {:>5} {:>6} {:>7} | {:>14.3} {:>8.3} | {:>10.1} | {:.1e}",
            workgroup[0],
            workgroup[1],
            if gpu.uses_f64() { "f64" } else { "f32" },
            bricks.name(),
            storage.name(),
            best * 1e3,
            sum * 1e3 / frames as f64,
            frames as f64 / wall,
            error
        );
    }
    Ok(())
}
