//! Frames per second of the CPU slice baseline (docs/design.md §7.1) against the CPU ray
//! caster on the bench view (`render::bench_view`, colormap transfer function) at
//! 760×700, for the presets given (default data1 data2 data3): the ray caster's default
//! loop and its scalar loop, then slices in f32, f16 and u8, each the median of N frames
//! after one warm-up, measured in the same run so that the ratios hold on a noisy
//! machine. The slices' scale is the auto exposure (`CpuRenderer::slice_scale`).
//!
//! `cargo run --release -p amray --example slices_speed [N] [data1 data2 ...]`

use amray::image::Exposure;
use amray::render::{CpuRenderer, Kernel, RenderOptions, RenderStats, SlicePrecision, bench_view};
use amray::synth::{Preset, SynthOptions};

const SIZE: (u32, u32) = (760, 700);

fn main() -> amray::Result<()> {
    let mut args = std::env::args().skip(1).peekable();
    let frames: usize = match args.peek().and_then(|a| a.parse().ok()) {
        Some(n) => {
            args.next();
            n
        }
        None => 3,
    };
    let mut presets: Vec<String> = args.collect();
    if presets.is_empty() {
        presets = ["data1", "data2", "data3"].map(String::from).to_vec();
    }
    println!(
        "{frames} frames each, {}x{}, {} threads; fps (median), Msamples",
        SIZE.0,
        SIZE.1,
        rayon::current_num_threads()
    );
    println!(
        "preset  blocks  rays (Msamples)  scalar  slices-f32  slices-f16 (Msamples)  slices-u8  \
         f16/rays  f16/scalar"
    );
    for name in presets {
        let h = Preset::from_name(&name)?.generate(&SynthOptions::default())?;
        let r = CpuRenderer::new(&h, "density")?;
        let camera = bench_view::camera(h.geometry());
        let optics = r.optics(&bench_view::colormap_tf())?;
        let (w, ht) = SIZE;
        let opts = |kernel, precision| RenderOptions {
            kernel,
            slice_precision: precision,
            ..RenderOptions::default()
        };
        let scale = r.slice_scale(
            &camera,
            w,
            ht,
            &optics,
            &RenderOptions::default(),
            Exposure::Auto,
        )?;
        let rays = |kernel| {
            let o = opts(kernel, SlicePrecision::F16);
            median_fps(frames, || Ok(r.render(&camera, w, ht, &optics, &o)?.1))
        };
        let slices = |precision| {
            let o = opts(Kernel::Rays, precision);
            median_fps(frames, || {
                Ok(r.render_slices(&camera, w, ht, &optics, &o, scale)?.1)
            })
        };
        let (fast, ms) = rays(Kernel::Rays)?;
        let (scalar, _) = rays(Kernel::Scalar)?;
        let (f32, _) = slices(SlicePrecision::F32)?;
        let (f16, s16) = slices(SlicePrecision::F16)?;
        let (u8, _) = slices(SlicePrecision::U8)?;
        println!(
            "{name}  {}  {fast:.2} ({:.1})  {scalar:.2}  {f32:.2}  {f16:.2} ({:.1})  {u8:.2}  {:.2}  \
             {:.2}",
            r.partition().blocks().len(),
            ms as f64 / 1e6,
            s16 as f64 / 1e6,
            f16 / fast,
            f16 / scalar,
        );
    }
    Ok(())
}

/// Frames per second of `render` (the median of `frames` after one warm-up) and its
/// sample count.
fn median_fps(
    frames: usize,
    render: impl Fn() -> amray::Result<RenderStats>,
) -> amray::Result<(f64, u64)> {
    let samples = render()?.samples;
    let mut seconds = Vec::with_capacity(frames);
    for _ in 0..frames.max(1) {
        let start = std::time::Instant::now();
        render()?;
        seconds.push(start.elapsed().as_secs_f64());
    }
    seconds.sort_by(f64::total_cmp);
    Ok((1.0 / seconds[seconds.len() / 2], samples))
}
