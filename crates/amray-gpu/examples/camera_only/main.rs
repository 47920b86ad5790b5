//! Camera-only frames: same field, transfer function and size, only the camera moves (an
//! orbit of one degree a frame about the bench view's look-at point), as in a viewer
//! that is dragged. Times `GpuRenderer::render` end to end (host set-up, the compute
//! pass, read-back into an `Image`) and, in `viewer.rs`, the window's path: prepare and
//! encode into the caller's encoder and texture, no read-back.
//!
//! `cargo run --release -p amray-gpu --example camera_only -- data1 256 256 20`
//!
//! Prints one line per path: frames, median and mean wall ms per frame, the median
//! kernel ms (GPU timestamps, where the adapter has them) and the median of wall minus
//! kernel (host set-up, submission, read-back: what a camera-only frame adds to the
//! ray casting); and a checksum of the read-back
//! images' bits, to compare builds (equal checksums: bit-identical images).

mod viewer;

use std::time::Instant;

use amray::camera::Camera;
use amray::render::{CpuRenderer, RenderOptions, bench_view};
use amray::synth::{Preset, SynthOptions};
use amray_gpu::{GpuContext, GpuRenderer};

/// The bench view turned by `degrees` about the vertical through its look-at point.
fn orbit(base: &Camera, degrees: f64) -> Camera {
    let (s, c) = degrees.to_radians().sin_cos();
    let d = [0, 1, 2].map(|a| base.position[a] - base.look_at[a]);
    let mut camera = *base;
    camera.position = [
        base.look_at[0] + c * d[0] - s * d[1],
        base.look_at[1] + s * d[0] + c * d[1],
        base.position[2],
    ];
    camera
}

/// Median and mean of `v` (not empty), in ms.
fn summary(v: &[f64]) -> (f64, f64) {
    let mut sorted = v.to_vec();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    (median * 1e3, v.iter().sum::<f64>() * 1e3 / v.len() as f64)
}

/// One line: `wall` seconds per frame, and `kernel` seconds where measured (or `host`
/// seconds, measured instead of wall minus kernel).
fn report(path: &str, wall: &[f64], kernel: &[f64], host: &[f64]) {
    let (median, mean) = summary(wall);
    let ms = |v: &[f64]| {
        if v.is_empty() {
            "-".to_string()
        } else {
            format!("{:.3}", summary(v).0)
        }
    };
    let rest: Vec<f64> = if kernel.len() == wall.len() {
        wall.iter().zip(kernel).map(|(w, k)| w - k).collect()
    } else {
        host.to_vec()
    };
    println!(
        "{path:<22} {:>6} {median:>10.2} {mean:>10.2} {:>10} {:>10}",
        wall.len(),
        ms(kernel),
        ms(&rest)
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, default: &str| args.get(i).cloned().unwrap_or(default.into());
    let preset = Preset::from_name(&arg(1, "data1"))?;
    let (width, height): (u32, u32) = (arg(2, "256").parse()?, arg(3, "256").parse()?);
    let frames: usize = arg(4, "20").parse()?;
    let h = preset.generate(&SynthOptions::default())?;
    let base = bench_view::camera(h.geometry());
    let opts = RenderOptions::default();
    let cpu = CpuRenderer::new(&h, "density")?;
    let mut gpu = GpuRenderer::with_options(GpuContext::new()?, cpu, Default::default())?;
    let optics = gpu.optics(&bench_view::colormap_tf())?;
    println!(
        "{} {width}x{height}, {} on {}",
        preset.name(),
        if gpu.uses_f64() { "f64" } else { "f32" },
        gpu.context().report.name
    );
    println!(
        "{:<22} {:>6} {:>10} {:>10} {:>10} {:>10}",
        "path", "frames", "median ms", "mean ms", "kernel ms", "host ms"
    );
    // Warm-up: pipeline compiled, bricks resident, output allocated.
    gpu.render(&base, width, height, &optics, &opts)?;
    let (mut wall, mut kernel) = (Vec::new(), Vec::new());
    // FNV-1a over the bits of every frame's radiance and transmittance.
    let mut checksum = 0xcbf2_9ce4_8422_2325u64;
    for i in 0..frames {
        let camera = orbit(&base, (i + 1) as f64);
        let start = Instant::now();
        let (image, _) = gpu.render(&camera, width, height, &optics, &opts)?;
        wall.push(start.elapsed().as_secs_f64());
        kernel.extend(gpu.kernel_seconds());
        for v in image
            .radiance()
            .iter()
            .chain(image.transmittance())
            .flatten()
        {
            checksum = (checksum ^ v.to_bits() as u64).wrapping_mul(0x100_0000_01b3);
        }
    }
    report("render (read-back)", &wall, &kernel, &[]);
    println!("checksum {checksum:016x}");
    viewer::run(&mut gpu, &base, [width, height], frames, &optics, &opts)?;
    Ok(())
}
