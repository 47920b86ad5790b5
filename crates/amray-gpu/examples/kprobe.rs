use amray::render::{RenderOptions, bench_view};
use amray::synth::{Preset, SynthOptions};
use amray_gpu::{BrickFormat, GpuContext, GpuOptions, GpuRenderer};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let name = a.get(1).cloned().unwrap_or("data1".into());
    let size: u32 = a.get(2).map(|s| s.parse().unwrap()).unwrap_or(200);
    let n: usize = a.get(3).map(|s| s.parse().unwrap()).unwrap_or(5);
    let f16 = a.get(4).is_some_and(|s| s == "f16");
    let h = Preset::from_name(&name)
        .unwrap()
        .generate(&SynthOptions::default())
        .unwrap();
    let cpu = amray::render::CpuRenderer::new(&h, "density").unwrap();
    let opts_g = GpuOptions {
        bricks: if f16 {
            BrickFormat::F16
        } else {
            BrickFormat::F32
        },
        ..Default::default()
    };
    let mut g = GpuRenderer::with_options(GpuContext::new().unwrap(), cpu, opts_g).unwrap();
    let optics = g.optics(&bench_view::colormap_tf()).unwrap();
    let cam = bench_view::camera(h.geometry());
    let opts = RenderOptions::default();
    g.render(&cam, 16, 16, &optics, &opts).unwrap();
    let mut best = f64::INFINITY;
    for _ in 0..n {
        g.render(&cam, size, size, &optics, &opts).unwrap();
        best = best.min(g.kernel_seconds().unwrap());
    }
    println!("best kernel {:.2} ms", best * 1e3);
}
