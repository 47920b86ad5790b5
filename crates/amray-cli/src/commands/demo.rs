//! `amray demo`: the main job on the built-in dataset — the `data2` first-star preset
//! rendered to `demo.png` from a three-quarter view with the paper's physical model (the
//! hot ionised bubble glows blue-white through its blackbody colour, cold dense gas
//! absorbs and reddens what lies behind it) — printing what it did and how long each
//! stage took. It also writes `demo.toml`, the scene that
//! reproduces the image with `amray render --scene demo.toml -o demo.png`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use amray::image::{Exposure, write_image};
use amray::optics::TransferFunction;
use amray::optics::physical::PhysicalTf;
use amray::render::CpuRenderer;
use amray::scene::{DataSource, ImageSize, Provenance, Scene};
use amray::synth::{Preset, SynthOptions};

use crate::progress;

/// Arguments of `amray demo`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Output image.
    #[arg(short, long, default_value = "demo.png")]
    output: PathBuf,
    /// Synthetic preset to render.
    #[arg(long, default_value = "data2")]
    preset: String,
    /// Image width.
    #[arg(long, default_value_t = 760)]
    width: u32,
    /// Image height.
    #[arg(long, default_value_t = 700)]
    height: u32,
}

/// The demo's transfer function: the physical model with the default R, V, B filters.
/// The reference density is the halo's peak, about 10^5 times the mean, so the
/// absorption scale is large: a domain-wide slab of mean-density gas has an optical
/// depth of about 0.1 in B, a filament (10^2 times the mean) is opaque.
pub fn demo_tf() -> TransferFunction {
    TransferFunction::Physical(PhysicalTf {
        emission_scale: 1.0,
        absorption_scale: 2.0e4,
        ..PhysicalTf::default()
    })
}

/// Run `amray demo`.
pub fn run(args: &DemoArgs) -> Result<()> {
    let total = std::time::Instant::now();
    let preset = Preset::from_name(&args.preset)?;
    let opts = SynthOptions::default();
    let t = std::time::Instant::now();
    let h = preset.generate(&opts)?;
    let cells: u64 = h.levels().iter().map(|l| l.num_cells()).sum();
    println!(
        "generated {} (synthetic first star, seed {}): {} levels, {} patches, {} cells in {:.2} s",
        preset.name(),
        opts.seed,
        h.levels().len(),
        h.num_patches(),
        cells,
        t.elapsed().as_secs_f64()
    );
    let mut scene = Scene {
        image: ImageSize {
            width: args.width,
            height: args.height,
        },
        transfer_function: demo_tf(),
        ..Scene::for_dataset(&h, DataSource::synth(preset.name(), Some(opts.seed)))
    };
    scene.check(&Provenance::defaults())?;
    let renderer = CpuRenderer::new(&h, &scene.field)?;
    println!(
        "kD-tree: {} blocks from {} patches in {:.1} ms; bricks filled in {:.2} s",
        renderer.partition().blocks().len(),
        h.num_patches(),
        renderer.partition_seconds * 1e3,
        renderer.brick_seconds
    );
    let optics = renderer.optics(&scene.transfer_function)?;
    let bar = progress::bar("rendering", 0);
    let (image, stats) = renderer.render_with_progress(
        &scene.camera,
        scene.image.width,
        scene.image.height,
        &optics,
        &scene.render,
        &progress::tiles(&bar),
    )?;
    bar.finish_and_clear();
    // The radiance scale follows from the physical units; expose so that the brightest
    // half percent of pixels saturate, and keep the exposure in the scene file.
    scene.tone_map.exposure = Exposure::Auto.resolve(&image);
    println!(
        "rendered {}x{} (physical model: blackbody R,V,B + Rayleigh absorption, step {} dx) in {:.2} s: {:.1} M samples, {:.1} Msamples/s",
        scene.image.width,
        scene.image.height,
        scene.render.step,
        stats.seconds,
        stats.samples as f64 / 1e6,
        stats.samples as f64 / stats.seconds / 1e6
    );
    write_image(&args.output, &image, &scene.tone_map)?;
    let scene_path = args.output.with_extension("toml");
    scene.save(&scene_path)?;
    println!(
        "wrote {} and {} (reproduce with: amray render --scene {} -o {}) in {:.2} s total",
        args.output.display(),
        scene_path.display(),
        scene_path.display(),
        args.output.display(),
        total.elapsed().as_secs_f64()
    );
    Ok(())
}
