//! The GPU backend in the CLI: choosing cpu, gpu or auto for `render`, the adapter
//! report of `info --gpu`, and `bench --backend gpu` (GPU next to CPU in one process).

use anyhow::{Context, Result};
use clap::ValueEnum;
use serde::Serialize;

use amray::camera::Camera;
use amray::optics::Optics;
use amray::render::{CpuRenderer, RenderOptions, RenderStats};
use amray::synth::{Preset, SynthOptions};
use amray::{Hierarchy, Image};
use amray_gpu::GpuRenderer;

/// Which renderer draws the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum Backend {
    /// The CPU ray caster (the reference).
    #[default]
    Cpu,
    /// The wgpu compute ray caster; fails when no adapter exists.
    Gpu,
    /// The GPU when an adapter exists, else the CPU.
    Auto,
}

/// A renderer of either kind.
pub enum AnyRenderer {
    /// CPU.
    Cpu(Box<CpuRenderer>),
    /// GPU (it keeps a CPU renderer's partition and bricks too).
    Gpu(Box<GpuRenderer>),
}

impl AnyRenderer {
    /// Build the renderer `backend` asks for, saying which one `auto` chose.
    pub fn new(backend: Backend, h: &Hierarchy, field: &str) -> Result<AnyRenderer> {
        let gpu = || -> Result<AnyRenderer> {
            let r = GpuRenderer::new(h, field).context("starting the GPU renderer")?;
            Ok(AnyRenderer::Gpu(Box::new(r)))
        };
        let r = match backend {
            Backend::Cpu => AnyRenderer::Cpu(Box::new(CpuRenderer::new(h, field)?)),
            Backend::Gpu => gpu()?,
            Backend::Auto => match gpu() {
                Ok(r) => r,
                Err(e) => {
                    println!("backend auto: no usable GPU ({e:#}); using the CPU");
                    AnyRenderer::Cpu(Box::new(CpuRenderer::new(h, field)?))
                }
            },
        };
        if let AnyRenderer::Gpu(g) = &r {
            let rep = &g.context().report;
            println!(
                "backend gpu: {} ({}, {})",
                rep.name, rep.backend, rep.driver
            );
        } else if backend == Backend::Auto {
            println!("backend auto: using the CPU");
        }
        Ok(r)
    }

    /// The CPU-side state (partition, bricks, build timings).
    pub fn cpu(&self) -> &CpuRenderer {
        match self {
            AnyRenderer::Cpu(c) => c,
            AnyRenderer::Gpu(g) => g.cpu(),
        }
    }

    /// Render; the GPU reports no intermediate progress (one dispatch per frame).
    pub fn render_with_progress(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
        progress: &(dyn Fn(u64, u64) + Sync),
    ) -> Result<(Image, RenderStats)> {
        Ok(match self {
            AnyRenderer::Cpu(c) => {
                c.render_with_progress(camera, width, height, optics, opts, progress)?
            }
            AnyRenderer::Gpu(g) => g.render(camera, width, height, optics, opts)?,
        })
    }
}

/// `amray info --gpu`: the adapter, backend, driver and limits.
pub fn info() -> Result<()> {
    let report = amray_gpu::adapter_info().context("looking for a GPU adapter")?;
    print!("{report}");
    Ok(())
}

#[derive(Serialize)]
struct BenchRow {
    preset: &'static str,
    width: u32,
    height: u32,
    gpu_fps: f64,
    gpu_msamples_per_s: f64,
    cpu_fps: f64,
    gpu_over_cpu: f64,
    upload_s: f64,
    uploaded_bytes: u64,
    gpu_bytes: u64,
    max_error_of_max: f32,
}

#[derive(Serialize)]
struct BenchReport {
    backend: &'static str,
    adapter: String,
    adapter_backend: String,
    driver: String,
    shader_f64: bool,
    cpu_threads: usize,
    frames: u32,
    rows: Vec<BenchRow>,
}

/// Largest radiance difference relative to the CPU image's maximum.
fn max_error(gpu: &Image, cpu: &Image) -> f32 {
    let max = cpu
        .radiance()
        .iter()
        .flatten()
        .fold(0.0f32, |m, &v| m.max(v));
    let diff = gpu
        .radiance()
        .iter()
        .flatten()
        .zip(cpu.radiance().iter().flatten())
        .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
    if max > 0.0 { diff / max } else { diff }
}

/// `amray bench --backend gpu`: per preset and image size, GPU fps next to CPU fps in
/// this process, the one-time brick upload, GPU memory, and the images' agreement.
pub fn bench(presets: &[Preset], frames: u32, size: (u32, u32), json: bool) -> Result<()> {
    let opts = RenderOptions::default();
    let mut sizes = vec![size];
    if size != (1920, 1080) {
        sizes.push((1920, 1080));
    }
    let mut rows = Vec::new();
    let mut adapter = None;
    for &preset in presets {
        let h = preset.generate(&SynthOptions::default())?;
        let mut gpu = GpuRenderer::new(&h, "density").context("starting the GPU renderer")?;
        if adapter.is_none() {
            let r = gpu.context().report.clone();
            if !json {
                print!("{r}");
            }
            adapter = Some(r);
        }
        let optics = gpu.optics(&super::bench::bench_tf())?;
        let camera = Camera::overview(h.geometry(), 40.0);
        for &(w, hgt) in &sizes {
            // The first frame uploads the bricks it needs; it is not timed as a frame.
            let (g_img, _) = gpu.render(&camera, w, hgt, &optics, &opts)?;
            let (c_img, _) = gpu.cpu().render(&camera, w, hgt, &optics, &opts)?;
            let (mut g_s, mut g_samples, mut c_s) = (0.0, 0u64, 0.0);
            for _ in 0..frames {
                let (_, s) = gpu.render(&camera, w, hgt, &optics, &opts)?;
                g_s += s.seconds;
                g_samples += s.samples;
                let (_, s) = gpu.cpu().render(&camera, w, hgt, &optics, &opts)?;
                c_s += s.seconds;
            }
            let up = gpu.uploads();
            let row = BenchRow {
                preset: preset.name(),
                width: w,
                height: hgt,
                gpu_fps: frames as f64 / g_s,
                gpu_msamples_per_s: g_samples as f64 / g_s / 1e6,
                cpu_fps: frames as f64 / c_s,
                gpu_over_cpu: c_s / g_s,
                upload_s: up.seconds,
                uploaded_bytes: up.bytes,
                gpu_bytes: up.gpu_bytes,
                max_error_of_max: max_error(&g_img, &c_img),
            };
            if !json {
                println!(
                    "{:<6} {:>4}x{:<4} | gpu {:>8.2} fps {:>8.1} Msamples/s | cpu {:>7.2} fps | gpu/cpu {:>5.2} | \
                     upload {:.3} s ({:.1} MB) | GPU memory {:.1} MB | max error {:.1e}",
                    row.preset,
                    w,
                    hgt,
                    row.gpu_fps,
                    row.gpu_msamples_per_s,
                    row.cpu_fps,
                    row.gpu_over_cpu,
                    row.upload_s,
                    row.uploaded_bytes as f64 / 1e6,
                    row.gpu_bytes as f64 / 1e6,
                    row.max_error_of_max
                );
            }
            rows.push(row);
        }
    }
    if json {
        let a = adapter.context("no preset was benchmarked")?;
        let report = BenchReport {
            backend: "gpu",
            adapter: a.name,
            adapter_backend: a.backend,
            driver: format!("{} ({})", a.driver, a.driver_info),
            shader_f64: a.shader_f64,
            cpu_threads: rayon::current_num_threads(),
            frames,
            rows,
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
    }
    Ok(())
}
