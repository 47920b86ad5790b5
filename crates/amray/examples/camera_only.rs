//! Frames in which only the camera changes: the bench view's camera turned a little about
//! its target every frame, with one transfer function throughout, as an interactive
//! viewer renders while the user drags. Prints each preset's mean and best frame time,
//! and the time of one classification of the bricks for the transfer function
//! (`Volume::with_secondary`, which decides which macrocells, bricks and kD subtrees are
//! invisible) measured on its own, so that its share of a frame can be read off. Only
//! public API, so that the same file builds on older commits for A/B runs.
//!
//! `cargo run --release -p amray --example camera_only [data1|data2|data3|all]
//!  [N] [colormap|physical]`

use std::time::Instant;

use amray::camera::Camera;
use amray::render::cpu::Volume;
use amray::render::{CpuRenderer, RenderOptions, bench_view};
use amray::synth::{Preset, SynthOptions};

fn main() -> amray::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let presets = match args.first().map(String::as_str) {
        None | Some("all") => vec![Preset::from_name("data2")?, Preset::from_name("data3")?],
        Some(name) => vec![Preset::from_name(name)?],
    };
    let frames: u32 = args
        .get(1)
        .map_or(10, |n| n.parse().expect("N must be an integer"));
    let tf = match args.get(2).map(String::as_str) {
        None | Some("colormap") => bench_view::colormap_tf(),
        Some("physical") => bench_view::physical_tf(),
        Some(other) => panic!("unknown transfer function {other}: colormap or physical"),
    };
    let opts = RenderOptions::default();
    for preset in presets {
        let h = preset.generate(&SynthOptions::default())?;
        let renderer = CpuRenderer::new(&h, "density")?;
        let optics = renderer.optics(&tf)?;
        let start = bench_view::camera(h.geometry());
        // A first frame, untimed, so that every timed one finds the same warm caches.
        renderer.render(&start, 760, 700, &optics, &opts)?;
        let (mut total, mut best) = (0.0, f64::INFINITY);
        for i in 1..=frames {
            let camera = turned(&start, 0.002 * i as f64);
            let t = Instant::now();
            renderer.render(&camera, 760, 700, &optics, &opts)?;
            let s = t.elapsed().as_secs_f64();
            total += s;
            best = best.min(s);
        }
        let mean = total / frames as f64;
        let (mut class_total, mut class_best) = (0.0, f64::INFINITY);
        for _ in 0..frames {
            let t = Instant::now();
            let v = Volume::with_secondary(
                renderer.partition(),
                renderer.bricks(&optics),
                renderer.secondary_bricks(&optics),
                &optics,
            )?;
            std::hint::black_box(&v);
            let s = t.elapsed().as_secs_f64();
            class_total += s;
            class_best = class_best.min(s);
        }
        let class_mean = class_total / frames as f64;
        println!(
            "{}: {frames} camera-only frames at 760x700: mean {:.2} ms, best {:.2} ms; \
             one classification: mean {:.3} ms, best {:.3} ms ({:.1}% of the mean frame)",
            preset.name(),
            mean * 1e3,
            best * 1e3,
            class_mean * 1e3,
            class_best * 1e3,
            100.0 * class_mean / mean
        );
    }
    Ok(())
}

/// `camera` with its eye turned by `angle` radians about the vertical through its target.
fn turned(camera: &Camera, angle: f64) -> Camera {
    let [x, y, z] = [0, 1, 2].map(|a| camera.position[a] - camera.look_at[a]);
    let (s, c) = angle.sin_cos();
    Camera {
        position: [
            camera.look_at[0] + c * x - s * y,
            camera.look_at[1] + s * x + c * y,
            camera.look_at[2] + z,
        ],
        ..*camera
    }
}
