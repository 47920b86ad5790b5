//! Render the bench view (`amray bench`'s colormap frames) of one preset N times with
//! one CPU loop, printing each frame's time and the best, for profilers (`perf record`,
//! callgrind) and for A/B runs of two builds. With `--packets`, first print how many
//! block visits packets of neighbouring rays would share and their lane utilisation
//! (samples taken over lanes marched) for several packet shapes.
//!
//! `cargo run --release -p amray --example frame_profile [data1|data2|data3] [N]
//!  [rays|scalar] [--packets]`

use amray::camera::Camera;
use amray::partition::Partition;
use amray::render::{CpuRenderer, Kernel, RenderOptions, bench_view};
use amray::synth::{Preset, SynthOptions};

fn main() -> amray::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let preset = Preset::from_name(args.first().map_or("data3", String::as_str))?;
    let frames: u32 = args
        .get(1)
        .map_or(3, |n| n.parse().expect("N must be an integer"));
    let kernel = match args.get(2).map(String::as_str) {
        None | Some("rays") => Kernel::Rays,
        Some("scalar") => Kernel::Scalar,
        Some(other) => panic!("unknown loop {other}: rays or scalar"),
    };
    let h = preset.generate(&SynthOptions::default())?;
    let renderer = CpuRenderer::new(&h, "density")?;
    let camera = bench_view::camera(h.geometry());
    if args.iter().any(|a| a == "--packets") {
        for shape in [(4, 2), (8, 1), (2, 2), (4, 4)] {
            packet_sharing(renderer.partition(), &camera, shape);
        }
    }
    let optics = renderer.optics(&bench_view::colormap_tf())?;
    let opts = RenderOptions {
        kernel,
        ..RenderOptions::default()
    };
    renderer.render(&camera, 760, 700, &optics, &opts)?;
    let mut best = f64::INFINITY;
    for _ in 0..frames {
        let (_, s) = renderer.render(&camera, 760, 700, &optics, &opts)?;
        best = best.min(s.seconds);
        let rate = s.samples as f64 / s.seconds / 1e6;
        println!("{:.3} s  {} samples  {rate:.1} Ms/s", s.seconds, s.samples);
    }
    println!("best {best:.3} s");
    Ok(())
}

/// For packets of `(w, h)` pixels at 760×700: block visits per packet visit, and the
/// lane utilisation of marching every ray of a packet through a block for as many steps
/// as its longest ray there takes.
fn packet_sharing(part: &Partition, camera: &Camera, (w, h): (u32, u32)) {
    let frame = camera.frame(760, 700).expect("a valid frame");
    let (mut steps, mut samples, mut packet_visits, mut ray_visits) = (0u64, 0u64, 0u64, 0u64);
    let mut blocks: std::collections::HashMap<u32, (u64, u64)> = Default::default();
    for py in (0..700).step_by(h as usize) {
        for px in (0..760).step_by(w as usize) {
            blocks.clear();
            for y in py..(py + h).min(700) {
                for x in px..(px + w).min(760) {
                    let (o, d) = frame.ray(x as f64 + 0.5, y as f64 + 0.5);
                    part.traverse(o, d, 0.0, f64::INFINITY, |b, t0, t1| {
                        let dx = part.level_dx()[part.blocks()[b as usize].level as usize];
                        let step = 0.5 * dx[0].min(dx[1]).min(dx[2]);
                        let n = ((t1 - t0) / step).ceil().max(1.0) as u64;
                        let e = blocks.entry(b).or_default();
                        *e = (e.0.max(n), e.1 + n);
                        ray_visits += 1;
                        true
                    });
                }
            }
            for &(longest, total) in blocks.values() {
                steps += longest;
                samples += total;
                packet_visits += 1;
            }
        }
    }
    println!(
        "{w}x{h} packets: {packet_visits} packet visits for {ray_visits} ray visits \
         ({:.2} rays each), lane utilisation {:.3}",
        ray_visits as f64 / packet_visits as f64,
        samples as f64 / (steps * (w * h) as u64) as f64
    );
}
