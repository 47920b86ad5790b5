//! The GPU backend in the CLI: `--backend cpu|gpu|auto` (chosen by `amray_gpu::Renderer`,
//! reported here), the GPU's options (`--gpu-bricks f32|f16`, `--gpu-storage
//! texture|buffer`), the adapter report of `info --gpu`, and `bench --backend gpu` (GPU
//! next to CPU in one process).

use anyhow::{Context, Result};
use clap::ValueEnum;
use serde::Serialize;

use amray::render::{CpuRenderer, RenderOptions, RenderStats};
use amray::synth::{Preset, SynthOptions};
use amray::{Hierarchy, Image};
use amray_gpu::{
    Backend, BackendChoice, BrickFormat, GpuContext, GpuOptions, GpuRenderer, Storage,
};

/// The parser of `--backend`: the library's names (cpu, gpu, auto), listed in `--help`.
pub fn backend_parser() -> impl clap::builder::TypedValueParser<Value = Backend> {
    use clap::builder::TypedValueParser;
    let names = Backend::ALL.map(Backend::name);
    clap::builder::PossibleValuesParser::new(names).try_map(|s| s.parse::<Backend>())
}

/// Print which backend a renderer took, unless it is the CPU the user asked for.
pub fn report_choice(asked: Backend, choice: &BackendChoice) {
    if asked != Backend::Cpu {
        println!("{choice}");
    }
}

/// How the GPU stores brick samples (`--gpu-bricks`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum GpuBricks {
    /// 32-bit floats: the CPU's samples exactly (images within 1e-3 of their maximum).
    #[default]
    F32,
    /// 16-bit floats quantised per brick: half the brick memory, each sample within
    /// 2^-12 of its brick's value range (images within 2e-3 of their maximum).
    F16,
}

impl GpuBricks {
    /// The renderer's format.
    pub fn format(self) -> BrickFormat {
        match self {
            GpuBricks::F32 => BrickFormat::F32,
            GpuBricks::F16 => BrickFormat::F16,
        }
    }
}

/// Where the GPU shader reads bricks, kD-tree and optics tables from (`--gpu-storage`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum GpuStorage {
    /// Textures read with exact loads (no filtering).
    #[default]
    Texture,
    /// Storage buffers.
    Buffer,
}

impl GpuStorage {
    /// The renderer's storage.
    pub fn storage(self) -> Storage {
        match self {
            GpuStorage::Texture => Storage::Texture,
            GpuStorage::Buffer => Storage::Buffer,
        }
    }
}

/// The GPU renderer's options on the command line.
#[derive(clap::Args, Clone, Copy, Debug, PartialEq, Eq)]
pub struct GpuArgs {
    /// GPU brick storage: f32 (exact), or f16 (half the GPU memory; each sample within
    /// 2^-12 of its brick's value range, images within 2e-3 of their maximum).
    #[arg(long, value_enum, default_value_t = GpuBricks::F32)]
    pub gpu_bricks: GpuBricks,
    /// Where the GPU reads bricks, kD-tree and optics tables from: textures or storage
    /// buffers. The image is the same; which is faster depends on the GPU.
    #[arg(long, value_enum, default_value_t = GpuStorage::Texture)]
    pub gpu_storage: GpuStorage,
}

impl GpuArgs {
    /// The renderer's options.
    pub fn options(self) -> GpuOptions {
        GpuOptions {
            bricks: self.gpu_bricks.format(),
            storage: self.gpu_storage.storage(),
            ..GpuOptions::default()
        }
    }
}

/// A GPU renderer of field `field` of `h` with the options of `gpu`.
fn gpu_renderer(h: &Hierarchy, field: &str, gpu: GpuArgs) -> Result<GpuRenderer> {
    let ctx = GpuContext::new()?;
    Ok(GpuRenderer::with_options(
        ctx,
        CpuRenderer::new(h, field)?,
        gpu.options(),
    )?)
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
    /// Frames per second of `render`: host set-up, the compute pass, and reading the
    /// image back into host memory.
    gpu_fps: f64,
    gpu_msamples_per_s: f64,
    /// GPU time of the compute pass alone (timestamp queries), mean over the frames;
    /// absent where the adapter has no timestamps.
    gpu_kernel_ms: Option<f64>,
    /// `1000 / gpu_kernel_ms`: the frame rate of a viewer that keeps the image on the GPU.
    gpu_kernel_fps: Option<f64>,
    /// The fastest frame's compute pass (clocks ramping up slow the first frames).
    gpu_kernel_ms_best: Option<f64>,
    cpu_fps: f64,
    gpu_over_cpu: f64,
    upload_s: f64,
    uploaded_bytes: u64,
    gpu_bytes: u64,
    brick_gpu_bytes: u64,
    max_error_of_max: f32,
}

#[derive(Serialize)]
struct BenchReport {
    backend: &'static str,
    bricks: &'static str,
    /// Where the shader reads its arrays from: texture or buffer.
    storage: &'static str,
    adapter: String,
    adapter_backend: String,
    driver: String,
    shader_f64: bool,
    cpu_threads: usize,
    frames: u32,
    rows: Vec<BenchRow>,
}

/// `x` with three significant digits: fps range from 200 on a GPU to 0.002 on a software
/// adapter, and a fixed number of decimals would print the slow ones as 0.00.
fn sig3(x: f64) -> String {
    let digits = if x > 0.0 && x.is_finite() {
        (2 - x.abs().log10().floor() as i32).max(0) as usize
    } else {
        0
    };
    format!("{x:.digits$}")
}

/// Render `frames` timed frames; the first one's image, seconds and samples in all.
fn timed(
    frames: u32,
    mut render: impl FnMut() -> Result<(Image, RenderStats)>,
) -> Result<(Image, f64, u64)> {
    let (first, s) = render()?;
    let (mut seconds, mut samples) = (s.seconds, s.samples);
    for _ in 1..frames {
        let (_, s) = render()?;
        seconds += s.seconds;
        samples += s.samples;
    }
    Ok((first, seconds, samples))
}

/// `amray bench --backend gpu`: per preset and image size, GPU fps next to CPU fps in
/// this process, the one-time brick upload, GPU memory (all of it, and the bricks'), and
/// the images' agreement.
pub fn bench(
    presets: &[Preset],
    frames: u32,
    size: (u32, u32),
    gpu_args: GpuArgs,
    json: bool,
) -> Result<()> {
    let bricks = gpu_args.gpu_bricks;
    let opts = RenderOptions::default();
    let mut sizes = vec![size];
    if size != (1920, 1080) {
        sizes.push((1920, 1080));
    }
    let mut rows = Vec::new();
    let mut adapter = None;
    for &preset in presets {
        let h = preset.generate(&SynthOptions::default())?;
        let mut gpu = gpu_renderer(&h, "density", gpu_args).context("starting the GPU renderer")?;
        if adapter.is_none() {
            let r = gpu.context().report.clone();
            if !json {
                print!("{r}");
                println!("bricks:       {}", bricks.format().name());
                println!("storage:      {}", gpu.storage().name());
            }
            adapter = Some(r);
        }
        let optics = gpu.optics(&amray::render::bench_view::colormap_tf())?;
        let camera = amray::render::bench_view::camera(h.geometry());
        // Warm-up: a tiny frame uploads every brick the transfer function can show (which
        // bricks does not depend on the camera or size), builds the CPU side's bricks in
        // its value space and compiles the pipeline, without costing a full frame (a
        // data3 frame on a software adapter takes minutes).
        gpu.render(&camera, 16, 16, &optics, &opts)?;
        for &(w, hgt) in &sizes {
            gpu.reserve_output(w, hgt)?;
            let (mut kernel, mut best) = (Some(0.0), Some(f64::INFINITY));
            let (g_img, g_s, g_samples) = timed(frames, || {
                let frame = gpu.render(&camera, w, hgt, &optics, &opts)?;
                let k = gpu.kernel_seconds();
                kernel = kernel.zip(k).map(|(a, b)| a + b);
                best = best.zip(k).map(|(a, b)| a.min(b));
                Ok(frame)
            })?;
            let kernel_ms = kernel.map(|k| k * 1e3 / frames as f64);
            let (c_img, c_s, _) = timed(frames, || {
                Ok(gpu.cpu().render(&camera, w, hgt, &optics, &opts)?)
            })?;
            let up = gpu.uploads();
            let row = BenchRow {
                preset: preset.name(),
                width: w,
                height: hgt,
                gpu_fps: frames as f64 / g_s,
                gpu_msamples_per_s: g_samples as f64 / g_s / 1e6,
                gpu_kernel_ms: kernel_ms,
                gpu_kernel_fps: kernel_ms.map(|k| 1e3 / k),
                gpu_kernel_ms_best: best.map(|b| b * 1e3),
                cpu_fps: frames as f64 / c_s,
                gpu_over_cpu: c_s / g_s,
                upload_s: up.seconds,
                uploaded_bytes: up.bytes,
                gpu_bytes: up.gpu_bytes,
                brick_gpu_bytes: up.brick_gpu_bytes,
                max_error_of_max: g_img.radiance_error(&c_img),
            };
            if !json {
                println!(
                    "{:<6} {:>4}x{:<4} | gpu {:>8} fps {:>8.2} Msamples/s, kernel {} | cpu {:>8} fps | gpu/cpu {:>5.2} | \
                     upload {:.3} s ({:.1} MB) | GPU memory {:.1} MB (bricks {} {:.1} MB) | max error {:.1e}",
                    row.preset,
                    w,
                    hgt,
                    sig3(row.gpu_fps),
                    row.gpu_msamples_per_s,
                    row.gpu_kernel_ms.map_or("n/a".into(), |k| format!(
                        "{} ms ({} fps)",
                        sig3(k),
                        sig3(1e3 / k)
                    )),
                    sig3(row.cpu_fps),
                    row.gpu_over_cpu,
                    row.upload_s,
                    row.uploaded_bytes as f64 / 1e6,
                    row.gpu_bytes as f64 / 1e6,
                    bricks.format().name(),
                    row.brick_gpu_bytes as f64 / 1e6,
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
            bricks: bricks.format().name(),
            storage: gpu_args.gpu_storage.storage().name(),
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

#[cfg(test)]
mod tests {
    use super::sig3;

    #[test]
    fn fps_keep_three_significant_digits() {
        assert_eq!(sig3(212.44), "212");
        assert_eq!(sig3(1.5), "1.50");
        assert_eq!(sig3(0.0031234), "0.00312");
        assert_eq!(sig3(0.0), "0");
        assert_eq!(sig3(f64::INFINITY), "inf");
    }
}
