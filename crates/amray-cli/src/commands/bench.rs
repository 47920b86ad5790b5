//! `amray bench`: frames per second, samples per second and kD-tree build time on the
//! synthetic presets at the paper's 760×700 viewport, for the speed targets.
//! Everything is measured in one process so ratios between presets are meaningful.

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use serde::Serialize;

use amray::partition::Partition;
use amray::render::{CpuRenderer, Kernel, RenderOptions, bench_view};
use amray::synth::{Preset, SynthOptions};

use super::gpu::GpuArgs;

/// Arguments of `amray bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Renderer to measure.
    #[arg(long, value_enum, default_value_t = Backend::Cpu)]
    backend: Backend,
    /// Run only this preset (data1, data2, data3).
    #[arg(long)]
    preset: Option<String>,
    /// Print the results as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Frames rendered per preset after one warm-up frame.
    #[arg(long, default_value_t = 3)]
    frames: u32,
    /// Image width.
    #[arg(long, default_value_t = 760)]
    width: u32,
    /// Image height.
    #[arg(long, default_value_t = 700)]
    height: u32,
    /// The GPU renderer's options (with `--backend gpu`).
    #[command(flatten)]
    gpu: GpuArgs,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Backend {
    Cpu,
    /// The GPU renderer, measured next to the CPU in the same run.
    Gpu,
}

#[derive(Serialize)]
struct Report {
    backend: &'static str,
    width: u32,
    height: u32,
    threads: usize,
    step: f64,
    results: Vec<PresetResult>,
}

#[derive(Serialize)]
struct PresetResult {
    preset: &'static str,
    patches: usize,
    cells: u64,
    leaves: usize,
    generate_s: f64,
    kd_build_ms: f64,
    bricks_s: f64,
    frames: u32,
    fps: f64,
    msamples_per_s: f64,
    samples_per_frame: u64,
    /// The physical transfer function on the same view, same frames.
    physical_fps: f64,
    physical_msamples_per_s: f64,
    /// Time per sample of the physical model over that of the colormap (issue 4 asks
    /// for at most 1.5).
    physical_cost_ratio: f64,
    /// The colormap frames again with the one-sample-at-a-time loop (`Kernel::Scalar`),
    /// the baseline of the packet loop (same images, bit for bit).
    scalar_fps: f64,
    /// `fps / scalar_fps`: what the packet loop gains over it in this run.
    packets_speedup: f64,
    /// The CPU sample loop `fps` was measured with.
    kernel: &'static str,
}

/// Run `amray bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    if args.frames == 0 {
        bail!("--frames must be at least 1");
    }
    let presets = match &args.preset {
        Some(name) => vec![Preset::from_name(name)?],
        None => Preset::ALL.to_vec(),
    };
    if args.backend == Backend::Gpu {
        return super::gpu::bench(
            &presets,
            args.frames,
            (args.width, args.height),
            args.gpu,
            args.json,
        );
    }
    let opts = RenderOptions::default();
    let mut results = Vec::new();
    for preset in presets {
        let r = bench_preset(preset, args, &opts)?;
        if !args.json {
            println!(
                "{:<6} {:>5} patches {:>6} leaves {:>10} cells | kD-tree {:>7.2} ms | {:>6.2} fps {:>7.1} Msamples/s ({:.1} M/frame)",
                r.preset,
                r.patches,
                r.leaves,
                r.cells,
                r.kd_build_ms,
                r.fps,
                r.msamples_per_s,
                r.samples_per_frame as f64 / 1e6
            );
            println!(
                "{:<6} physical TF: {:>6.2} fps {:>7.1} Msamples/s, {:.2}x the colormap's time per sample",
                "", r.physical_fps, r.physical_msamples_per_s, r.physical_cost_ratio
            );
            println!(
                "{:<6} {} {:.2}x the scalar loop ({:.2} fps)",
                "", r.kernel, r.packets_speedup, r.scalar_fps
            );
        }
        results.push(r);
    }
    let report = Report {
        backend: "cpu",
        width: args.width,
        height: args.height,
        threads: rayon::current_num_threads(),
        step: opts.step,
        results,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        let total: f64 = report
            .results
            .iter()
            .map(|r| r.msamples_per_s * r.frames as f64 / r.fps)
            .sum();
        let time: f64 = report.results.iter().map(|r| r.frames as f64 / r.fps).sum();
        println!(
            "overall {:.1} Msamples/s on {} threads at {}x{}",
            total / time,
            report.threads,
            args.width,
            args.height
        );
    }
    Ok(())
}

fn bench_preset(preset: Preset, args: &BenchArgs, opts: &RenderOptions) -> Result<PresetResult> {
    let start = std::time::Instant::now();
    let h = preset.generate(&SynthOptions::default())?;
    let generate_s = start.elapsed().as_secs_f64();
    // The tree is rebuilt a few times and the fastest build kept: one build is only
    // milliseconds, below this machine's noise.
    let mut kd = f64::INFINITY;
    for _ in 0..5 {
        let t = std::time::Instant::now();
        std::hint::black_box(Partition::build(&h));
        kd = kd.min(t.elapsed().as_secs_f64());
    }
    let renderer = CpuRenderer::new(&h, "density")?;
    let optics = renderer.optics(&bench_view::colormap_tf())?;
    let camera = bench_view::camera(h.geometry());
    // One frame: (seconds, samples).
    let frame = |optics: &amray::optics::Optics, opts: &RenderOptions| -> Result<(f64, u64)> {
        let (_, stats) = renderer.render(&camera, args.width, args.height, optics, opts)?;
        Ok((stats.seconds, stats.samples))
    };
    // A warm-up frame, then the total over `frames`.
    let time_frames =
        |optics: &amray::optics::Optics, opts: &RenderOptions, frames: u32| -> Result<(f64, u64)> {
            frame(optics, opts)?;
            let (mut seconds, mut samples) = (0.0, 0);
            for _ in 0..frames {
                let (s, n) = frame(optics, opts)?;
                seconds += s;
                samples += n;
            }
            Ok((seconds, samples))
        };
    let (seconds, samples) = time_frames(&optics, opts, args.frames)?;
    let physical = renderer.optics(&bench_view::physical_tf())?;
    let (p_seconds, p_samples) = time_frames(&physical, opts, args.frames)?;
    // The cost per sample is compared without early termination, so that both transfer
    // functions take exactly the same samples (the same blocks, runs and remainders).
    let all = RenderOptions {
        termination: 1.0,
        ..*opts
    };
    // Frames alternate between the two and the fastest of each counts: load on a shared
    // machine drifts, and the fastest frame is the least disturbed one.
    let (mut c_all, mut p_all) = (f64::INFINITY, f64::INFINITY);
    let (mut n_all, mut pn_all) = (0, 0);
    for _ in 0..args.frames.max(2) {
        let (c, n) = frame(&optics, &all)?;
        let (p, pn) = frame(&physical, &all)?;
        (c_all, n_all) = (c_all.min(c), n);
        (p_all, pn_all) = (p_all.min(p), pn);
    }
    debug_assert_eq!(n_all, pn_all);
    let cost_ratio = (p_all / pn_all.max(1) as f64) / (c_all / n_all.max(1) as f64);
    let scalar = RenderOptions {
        kernel: Kernel::Scalar,
        ..*opts
    };
    let (s_seconds, _) = time_frames(&optics, &scalar, args.frames)?;
    Ok(PresetResult {
        physical_fps: args.frames as f64 / p_seconds,
        physical_msamples_per_s: p_samples as f64 / p_seconds / 1e6,
        physical_cost_ratio: cost_ratio,
        scalar_fps: args.frames as f64 / s_seconds,
        packets_speedup: s_seconds / seconds,
        kernel: amray::render::cpu::packet_kernel_name(),
        preset: preset.name(),
        patches: h.num_patches(),
        cells: h.levels().iter().map(|l| l.num_cells()).sum(),
        leaves: renderer.partition().blocks().len(),
        generate_s,
        kd_build_ms: kd * 1e3,
        bricks_s: renderer.brick_seconds,
        frames: args.frames,
        fps: args.frames as f64 / seconds,
        msamples_per_s: samples as f64 / seconds / 1e6,
        samples_per_frame: samples / args.frames as u64,
    })
}
