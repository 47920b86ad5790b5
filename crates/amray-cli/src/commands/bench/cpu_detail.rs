//! The CPU ray caster's detail numbers: the physical transfer function's frame rate and
//! its cost per sample against the colormap's (issue 4), and the scalar loop's frame
//! rate, the baseline of the ray-packet loop (same images, bit for bit).

use anyhow::Result;

use amray::camera::Camera;
use amray::optics::Optics;
use amray::render::{CpuRenderer, Kernel, RenderOptions, bench_view};

use super::report::CpuDetail;
use super::stats::Spread;
use super::suite::Repeats;

/// One frame's (seconds, samples).
fn frame(
    cpu: &CpuRenderer,
    camera: &Camera,
    size: (u32, u32),
    optics: &Optics,
    opts: &RenderOptions,
) -> Result<(f64, u64)> {
    let (_, stats) = cpu.render(camera, size.0, size.1, optics, opts)?;
    Ok((stats.seconds, stats.samples))
}

/// The detail numbers, each measurement repeated as `repeats` says (the colormap
/// frames, `colormap_fps`, are the suite's); its tick is called once per step of
/// [`frames_measured`].
pub fn measure(
    cpu: &CpuRenderer,
    camera: &Camera,
    size: (u32, u32),
    colormap: &Optics,
    colormap_fps: &Spread,
    repeats: &Repeats,
) -> Result<CpuDetail> {
    let (frames, tick) = (repeats.repeat, repeats.tick);
    let opts = RenderOptions::default();
    let physical = cpu.optics(&bench_view::physical_tf())?;
    // The physical model's bricks (density and log10 T) are built by its first frame.
    frame(cpu, camera, size, &physical, &opts)?;
    tick();
    let mut p_fps = Vec::new();
    repeats.run(|| {
        let seconds = frame(cpu, camera, size, &physical, &opts)?.0;
        p_fps.push(1.0 / seconds);
        Ok(seconds)
    })?;
    // The cost per sample is compared without early termination, so that both transfer
    // functions take exactly the same samples (the same blocks, runs and remainders).
    // Frames alternate between the two and the fastest of each counts: load on a shared
    // machine drifts, and the fastest frame is the least disturbed one.
    let all = RenderOptions {
        termination: 1.0,
        ..opts
    };
    let (mut c_best, mut p_best) = ((f64::INFINITY, 1), (f64::INFINITY, 1));
    for _ in 0..frames.max(2) {
        let c = frame(cpu, camera, size, colormap, &all)?;
        let p = frame(cpu, camera, size, &physical, &all)?;
        c_best = if c.0 < c_best.0 { c } else { c_best };
        p_best = if p.0 < p_best.0 { p } else { p_best };
        tick();
        tick();
    }
    let cost_ratio = (p_best.0 / p_best.1.max(1) as f64) / (c_best.0 / c_best.1.max(1) as f64);
    let scalar = RenderOptions {
        kernel: Kernel::Scalar,
        ..opts
    };
    let mut s_fps = Vec::new();
    repeats.run(|| {
        let seconds = frame(cpu, camera, size, colormap, &scalar)?.0;
        s_fps.push(1.0 / seconds);
        Ok(seconds)
    })?;
    let physical_fps = Spread::of(&p_fps).ok_or_else(|| anyhow::anyhow!("no physical frames"))?;
    let scalar_fps = Spread::of(&s_fps).ok_or_else(|| anyhow::anyhow!("no scalar frames"))?;
    Ok(CpuDetail {
        kernel: amray::render::cpu::packet_kernel_name().into(),
        physical_fps,
        physical_cost_ratio: cost_ratio,
        packets_speedup: colormap_fps.median / scalar_fps.median,
        scalar_fps,
    })
}

/// Frames [`measure`] renders for `frames`, for the progress bar.
pub fn frames_measured(frames: u32) -> u64 {
    1 + 2 * frames as u64 + 2 * frames.max(2) as u64
}
