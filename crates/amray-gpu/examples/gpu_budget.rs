//! Frames under a device budget against frames without one (bench/gpu_budget.md): the
//! bench view (`amray::render::bench_view`, log colormap) of a preset, rendered end to
//! end (`GpuRenderer::render`, read-back included) by two renderers on one device's
//! adapter, one unbudgeted (every brick resident after the first frame) and one with a
//! budget of `fraction` of the field's bricks, frames alternating between them so that
//! the machine's noise falls on both alike.
//!
//! `cargo run --release -p amray-gpu --example gpu_budget -- data2 760 700 5 0.25 [rows]`
//! (`rows`: the budgeted renderer's texture layer rows, `GpuOptions::max_texture_rows`).
//!
//! Prints per renderer the median wall ms per frame (after one warm-up frame each), the
//! ratio, and for the budgeted one per frame: regions, passes, brick bytes uploaded
//! against the least a frame with nothing resident uploads (the visible bricks' bytes),
//! evictions, and the most brick bytes it held on the device; and whether the two
//! images are equal bit for bit.

use std::time::Instant;

use amray::partition::Partition;
use amray::render::{CpuRenderer, RenderOptions, bench_view, block_costs};
use amray::synth::{Preset, SynthOptions};
use amray_gpu::{GpuContext, GpuOptions, GpuRenderer};

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, default: &str| args.get(i).cloned().unwrap_or(default.into());
    let preset: Preset = arg(0, "data2").parse()?;
    let (width, height): (u32, u32) = (arg(1, "760").parse()?, arg(2, "700").parse()?);
    let frames: usize = arg(3, "5").parse()?;
    let fraction: f64 = arg(4, "0.25").parse()?;
    // Texture layers' rows for the budgeted renderer (default: the pool's choice).
    let rows: Option<u32> = args.get(5).map(|r| r.parse()).transpose()?;

    let h = preset.generate(&SynthOptions::default())?;
    let part = Partition::build(&h);
    let all_bytes = block_costs(&h, &part).iter().sum::<u64>() * 4;
    let budget = (all_bytes as f64 * fraction) as u64;
    let mut full = GpuRenderer::with_context(GpuContext::new()?, CpuRenderer::new(&h, "density")?)?;
    let options = GpuOptions {
        device_budget: Some(budget),
        max_texture_rows: rows,
        ..GpuOptions::default()
    };
    let cpu = CpuRenderer::new(&h, "density")?;
    let mut pooled = GpuRenderer::with_options(GpuContext::new()?, cpu, options)?;
    println!(
        "{preset:?} {width}x{height}, adapter {}: bricks {all_bytes} bytes, budget {budget} ({fraction})",
        full.context().report.name
    );
    let camera = bench_view::camera(h.geometry());
    let optics = full.optics(&bench_view::colormap_tf())?;
    let opts = RenderOptions::default();
    let mut times = [Vec::new(), Vec::new()];
    let mut images = [None, None];
    for frame in 0..=frames {
        let upload_before = pooled.uploads().seconds;
        for (i, gpu) in [&mut full, &mut pooled].into_iter().enumerate() {
            let start = Instant::now();
            let (image, _) = gpu.render(&camera, width, height, &optics, &opts)?;
            let seconds = start.elapsed().as_secs_f64();
            if frame > 0 {
                times[i].push(seconds);
            }
            images[i] = Some(image);
        }
        if let Some(f) = pooled.budget_frame() {
            println!(
                "frame {frame}: regions {}, passes {}, uploaded {} bytes, visible bricks {} bytes \
                 ({:.2}x), evictions {}, host upload {:.1} ms",
                f.regions,
                f.passes,
                f.uploaded_bytes,
                f.needed_bytes,
                f.uploaded_bytes as f64 / f.needed_bytes.max(1) as f64,
                f.evictions,
                (pooled.uploads().seconds - upload_before) * 1e3
            );
        }
    }
    let [a, b] = times.each_mut().map(|t| median(t) * 1e3);
    println!(
        "unbudgeted {a:.1} ms, budgeted {b:.1} ms per frame (median of {frames}): ratio {:.2}",
        b / a
    );
    println!(
        "brick bytes held at most: unbudgeted {}, budgeted {} (budget {budget})",
        full.uploads().peak_brick_gpu_bytes,
        pooled.uploads().peak_brick_gpu_bytes
    );
    let same = match &images {
        [Some(x), Some(y)] => {
            x.radiance() == y.radiance() && x.transmittance() == y.transmittance()
        }
        _ => false,
    };
    println!("images equal bit for bit: {same}");
    Ok(())
}
