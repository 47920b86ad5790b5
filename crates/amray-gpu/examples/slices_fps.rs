//! GPU slice frames per second (docs/design.md §7.1) next to the GPU ray caster's, in one
//! run on one device: the bench view (`amray::render::bench_view`) of each preset at
//! 760×700 with its colormap transfer function, f16 and u8 frame buffers. Each number is
//! the median of `--frames` frames (after one warm-up frame) of the whole `render` call:
//! host set-up, the GPU's work, and the read-back.
//!
//! `cargo run --release -p amray-gpu --example slices_fps -- [--frames N] [data1 data2 data3]`

use amray::render::{RenderOptions, SlicePrecision, bench_view};
use amray::synth::{Preset, SynthOptions};
use amray_gpu::{GpuRenderer, SliceRenderer};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut frames = 3usize;
    if let Some(i) = args.iter().position(|a| a == "--frames") {
        frames = args.get(i + 1).ok_or("--frames needs a number")?.parse()?;
        args.drain(i..i + 2);
    }
    let presets: Vec<Preset> = if args.is_empty() {
        vec![Preset::Data1, Preset::Data2, Preset::Data3]
    } else {
        args.iter()
            .map(|a| a.parse::<Preset>())
            .collect::<Result<_, _>>()?
    };
    let (w, h) = (760, 700);
    for preset in presets {
        let hier = preset.generate(&SynthOptions::default())?;
        let gpu = GpuRenderer::new(&hier, "density")?;
        if preset == Preset::Data1 || frames == 0 {
            eprintln!("adapter: {}", gpu.context().report.name);
        }
        let mut s = SliceRenderer::new(gpu)?;
        let camera = bench_view::camera(hier.geometry());
        let optics = s.cpu().optics(&bench_view::colormap_tf())?;
        let opts = RenderOptions::default();
        let time = |f: &mut dyn FnMut() -> Result<f64, amray_gpu::Error>| {
            f()?;
            let v = (0..frames.max(1))
                .map(|_| f())
                .collect::<Result<Vec<f64>, _>>()?;
            Ok::<f64, amray_gpu::Error>(median(v))
        };
        let rays = time(&mut || Ok(s.gpu_mut().render(&camera, w, h, &optics, &opts)?.1.seconds))?;
        let mut line = format!(
            "{:<6} {:>5} blocks | rays {:>7.3} fps",
            preset.name(),
            s.cpu().partition().blocks().len(),
            1.0 / rays
        );
        for p in [SlicePrecision::F16, SlicePrecision::U8] {
            let o = RenderOptions {
                slice_precision: p,
                ..opts
            };
            let t = time(&mut || Ok(s.render(&camera, w, h, &optics, &o, 1.0)?.1.seconds))?;
            line += &format!(
                " | slices {} {:>7.3} fps ({} slices, rays/slices {:.2})",
                p.name(),
                1.0 / t,
                s.slices(),
                t / rays
            );
        }
        println!("{line}");
    }
    Ok(())
}
