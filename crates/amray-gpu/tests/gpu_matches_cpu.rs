//! The GPU renderer against the CPU reference on the synthetic presets: every
//! combination of transfer function, reconstruction and lens agrees to a max per-pixel
//! error of 1e-3 of the image's maximum. Also: lazy uploads (bricks go up once and stay
//! across camera and transfer-function changes), bricks split over several bindings,
//! and the typed error for a dataset that cannot fit.
//!
//! Runs on whatever adapter exists (Mesa lavapipe in CI). Without one the tests print a
//! note and pass, unless `AMRAY_REQUIRE_GPU=1`, where a missing adapter fails them.
//! Images are small (96 pixels wide) because lavapipe on two cores is slow.

use amray::camera::{Axis, Camera};
use amray::optics::physical::PhysicalTf;
use amray::optics::{ColormapTf, Opacity, Scale, TransferFunction};
use amray::render::{CpuRenderer, Interpolation, RenderOptions};
use amray::synth::{Preset, SynthOptions};
use amray::{Centering, Hierarchy, Image};
use amray_gpu::{Error, GpuContext, GpuOptions, GpuRenderer};

const SIZE: u32 = 96;
const TOLERANCE: f32 = 1e-3;

/// A device, or `None` (with a note) when there is no adapter and none is required.
fn context() -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(c) => {
            eprintln!(
                "adapter: {} ({}), f64 {}",
                c.report.name, c.report.backend, c.report.shader_f64
            );
            Some(c)
        }
        Err(e) => {
            if std::env::var("AMRAY_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("AMRAY_REQUIRE_GPU=1 but no GPU is usable: {e}");
            }
            eprintln!("note: skipping GPU test, no adapter: {e}");
            None
        }
    }
}

fn hierarchy(preset: Preset, centering: Centering) -> Hierarchy {
    preset
        .generate(&SynthOptions {
            centering,
            ..SynthOptions::default()
        })
        .unwrap()
}

fn renderer(h: &Hierarchy) -> Option<GpuRenderer> {
    let ctx = context()?;
    Some(GpuRenderer::with_context(ctx, CpuRenderer::new(h, "density").unwrap()).unwrap())
}

/// The transfer functions compared: projection, a log-scaled colormap with an
/// invisible low range (skipping matters), a linear one, and the physical model
/// (density and temperature, per-channel extinction strong enough to matter).
fn tfs() -> Vec<(&'static str, TransferFunction)> {
    vec![
        ("projection", TransferFunction::Projection),
        (
            "colormap-log",
            TransferFunction::Colormap(ColormapTf {
                colormap: "inferno".into(),
                scale: Scale::Log,
                range: None,
                opacity: Opacity::Linear {
                    points: vec![[0.0, 0.0], [0.35, 0.0], [0.6, 0.3], [1.0, 1.0]],
                },
                opacity_scale: 4.0,
            }),
        ),
        (
            "colormap-linear",
            TransferFunction::Colormap(ColormapTf {
                opacity_scale: 20.0,
                ..ColormapTf::default()
            }),
        ),
        ("physical", physical()),
    ]
}

fn physical() -> TransferFunction {
    TransferFunction::Physical(PhysicalTf {
        emission_scale: 500.0,
        absorption_scale: 500.0,
        temperature_range: [1e2, 1e6],
        table_size: 256,
        ..PhysicalTf::default()
    })
}

/// `max |gpu − cpu|` over pixels and channels relative to the CPU image's maximum
/// radiance, and the largest absolute transmittance difference.
fn errors(gpu: &Image, cpu: &Image) -> (f32, f32) {
    let max = cpu
        .radiance()
        .iter()
        .flat_map(|p| p.iter().copied())
        .fold(0.0f32, f32::max);
    let mut rad = 0.0f32;
    for (a, b) in gpu.radiance().iter().zip(cpu.radiance()) {
        for c in 0..3 {
            rad = rad.max((a[c] - b[c]).abs());
        }
    }
    let mut tr = 0.0f32;
    for (a, b) in gpu.transmittance().iter().zip(cpu.transmittance()) {
        for c in 0..3 {
            tr = tr.max((a[c] - b[c]).abs());
        }
    }
    (if max > 0.0 { rad / max } else { rad }, tr)
}

/// The CPU image's largest radiance and smallest transmittance over pixels and channels.
fn extremes(img: &Image) -> (f32, f32) {
    let max = img
        .radiance()
        .iter()
        .flat_map(|p| p.iter().copied())
        .fold(0.0f32, f32::max);
    let min = img
        .transmittance()
        .iter()
        .flat_map(|p| p.iter().copied())
        .fold(1.0f32, f32::min);
    (max, min)
}

/// Largest over smallest R/B ratio among pixels brighter than 1% of `max`.
fn colour_spread(img: &Image, max: f32) -> f32 {
    let (mut lo, mut hi) = (f32::INFINITY, 0.0f32);
    for p in img.radiance() {
        if p[0].max(p[2]) > 0.01 * max && p[2] > 0.0 {
            let r = p[0] / p[2];
            lo = lo.min(r);
            hi = hi.max(r);
        }
    }
    hi / lo
}

fn cameras(h: &Hierarchy) -> Vec<(&'static str, Camera, u32)> {
    let g = h.geometry();
    vec![
        (
            "ortho-z",
            Camera::axis_view(Axis::Z, g),
            Camera::axis_view_height(Axis::Z, g, SIZE),
        ),
        ("perspective", Camera::overview(g, 40.0), SIZE),
    ]
}

/// Render every combination on both backends and check the tolerance.
fn compare_all(gpu: &mut GpuRenderer, h: &Hierarchy, label: &str) {
    let mut worst = 0.0f32;
    for (tf_name, tf) in tfs() {
        let optics = gpu.optics(&tf).unwrap();
        for interpolation in [Interpolation::Nearest, Interpolation::Trilinear] {
            for (cam_name, cam, height) in cameras(h) {
                let opts = RenderOptions {
                    interpolation,
                    ..RenderOptions::default()
                };
                let (g, gs) = gpu.render(&cam, SIZE, height, &optics, &opts).unwrap();
                let (c, cs) = gpu
                    .cpu()
                    .render(&cam, SIZE, height, &optics, &opts)
                    .unwrap();
                let (rad, tr) = errors(&g, &c);
                let (max, min_t) = extremes(&c);
                eprintln!(
                    "{label} {tf_name} {interpolation:?} {cam_name}: max radiance error {rad:.2e} \
                     of max {max:.3e}, transmittance {tr:.2e} (min {min_t:.3}); samples gpu {} \
                     cpu {}",
                    gs.samples, cs.samples
                );
                // The comparison means something: light arrives, and is absorbed where
                // the optics absorb.
                assert!(max > 0.0, "{label} {tf_name}: black image");
                if tf_name == "physical" {
                    assert!(min_t < 0.99, "{label} {tf_name}: nothing absorbs ({min_t})");
                    // The temperature matters: the colour (R/B) varies over the image.
                    let spread = colour_spread(&c, max);
                    assert!(spread > 1.2, "{label} {tf_name}: one colour ({spread})");
                }
                assert!(
                    rad <= TOLERANCE && tr <= TOLERANCE,
                    "{label} {tf_name} {interpolation:?} {cam_name}: radiance {rad}, transmittance {tr}"
                );
                worst = worst.max(rad).max(tr);
            }
        }
    }
    eprintln!("{label}: worst error {worst:.2e}");
}

#[test]
fn data1_gpu_matches_cpu() {
    let h = hierarchy(Preset::Data1, Centering::Cell);
    let Some(mut gpu) = renderer(&h) else { return };
    compare_all(&mut gpu, &h, "data1");
}

#[test]
fn data2_gpu_matches_cpu() {
    let h = hierarchy(Preset::Data2, Centering::Cell);
    let Some(mut gpu) = renderer(&h) else { return };
    compare_all(&mut gpu, &h, "data2");
}

#[test]
fn vertex_centred_data1_gpu_matches_cpu() {
    let h = Preset::Data1
        .generate(&SynthOptions {
            centering: Centering::Vertex,
            max_levels: Some(2),
            ..SynthOptions::default()
        })
        .unwrap();
    let Some(mut gpu) = renderer(&h) else { return };
    let tf = TransferFunction::Projection;
    let optics = gpu.optics(&tf).unwrap();
    let cam = Camera::overview(h.geometry(), 40.0);
    let opts = RenderOptions::default();
    let (g, _) = gpu.render(&cam, 64, 64, &optics, &opts).unwrap();
    let (c, _) = gpu.cpu().render(&cam, 64, 64, &optics, &opts).unwrap();
    let (rad, tr) = errors(&g, &c);
    eprintln!("vertex-centred data1: radiance {rad:.2e}, transmittance {tr:.2e}");
    assert!(rad <= TOLERANCE && tr <= TOLERANCE);
}

#[test]
fn bricks_upload_once_and_stay_across_frames() {
    let h = hierarchy(Preset::Data1, Centering::Cell);
    let Some(mut gpu) = renderer(&h) else { return };
    assert_eq!(gpu.uploads().bricks, 0, "nothing before the first frame");
    let blocks = gpu.cpu().partition().blocks().len() as u64;
    let tfs = tfs();
    let log_tf = gpu.optics(&tfs[1].1).unwrap();
    let opts = RenderOptions::default();
    let g = h.geometry();
    let (a, b) = (Camera::overview(g, 40.0), Camera::axis_view(Axis::X, g));
    gpu.render(&a, 32, 32, &log_tf, &opts).unwrap();
    let first = gpu.uploads();
    // Lazy: the log colormap makes the thin gas invisible, so not every brick goes up.
    assert!(
        first.bricks > 0 && first.bricks < blocks,
        "{first:?} of {blocks}"
    );
    // Another camera, another size, the same transfer function: nothing new.
    gpu.render(&b, 40, 24, &log_tf, &opts).unwrap();
    assert_eq!(gpu.uploads().bricks, first.bricks);
    // A transfer function over the same (log) bricks that shows everything: the rest
    // goes up once, then never again.
    let mut everything = tfs[1].1.clone();
    if let TransferFunction::Colormap(c) = &mut everything {
        c.opacity = Opacity::default();
    }
    let all = gpu.optics(&everything).unwrap();
    gpu.render(&a, 32, 32, &all, &opts).unwrap();
    assert_eq!(gpu.uploads().bricks, blocks);
    gpu.render(&b, 32, 32, &log_tf, &opts).unwrap();
    gpu.render(&a, 32, 32, &all, &opts).unwrap();
    assert_eq!(gpu.uploads().bricks, blocks);
    // Projection samples the linear bricks: one more set, uploaded once.
    let proj = gpu.optics(&TransferFunction::Projection).unwrap();
    gpu.render(&a, 32, 32, &proj, &opts).unwrap();
    gpu.render(&b, 32, 32, &proj, &opts).unwrap();
    assert_eq!(gpu.uploads().bricks, 2 * blocks);
    // The physical model samples the same linear density (resident already) and the
    // log10 temperature: only temperature bricks go up, once, and only where the
    // density is visible.
    let phys = gpu.optics(&physical()).unwrap();
    gpu.render(&a, 32, 32, &phys, &opts).unwrap();
    let with_t = gpu.uploads().bricks;
    assert!(with_t > 2 * blocks && with_t <= 3 * blocks, "{with_t}");
    gpu.render(&b, 40, 24, &phys, &opts).unwrap();
    gpu.render(&a, 32, 32, &proj, &opts).unwrap();
    assert_eq!(gpu.uploads().bricks, with_t);
    assert!(gpu.uploads().gpu_bytes > gpu.uploads().bytes);
}

#[test]
fn bricks_split_over_bindings_render_the_same() {
    let h = hierarchy(Preset::Data1, Centering::Cell);
    let Some(ctx) = context() else { return };
    let cpu = CpuRenderer::new(&h, "density").unwrap();
    let total: u64 = cpu
        .bricks(&gpu_optics(&cpu))
        .all()
        .iter()
        .map(|b| b.values.len() as u64 * 4)
        .sum();
    // Three bindings' worth: the field must be split, and render exactly as one.
    let limit = total / 3 + total / 20;
    let mut split = GpuRenderer::with_options(ctx, cpu, binding_limit(limit)).unwrap();
    assert!(split.binding_count() >= 3, "{}", split.binding_count());
    let optics = split.optics(&TransferFunction::Projection).unwrap();
    let cam = Camera::overview(h.geometry(), 40.0);
    let opts = RenderOptions::default();
    let (g, _) = split.render(&cam, 48, 48, &optics, &opts).unwrap();
    let (c, _) = split.cpu().render(&cam, 48, 48, &optics, &opts).unwrap();
    let (rad, tr) = errors(&g, &c);
    assert!(rad <= TOLERANCE && tr <= TOLERANCE, "{rad} {tr}");

    // A tenth of the field per binding cannot fit four bindings: a typed error with
    // the sizes.
    let Some(ctx) = context() else { return };
    let cpu = CpuRenderer::new(&h, "density").unwrap();
    match GpuRenderer::with_options(ctx, cpu, binding_limit(total / 10)) {
        Err(e @ Error::TooLarge { .. }) => {
            let msg = e.to_string();
            eprintln!("{msg}");
            assert!(msg.contains(&(total / 10).to_string()), "{msg}");
        }
        other => panic!("expected TooLarge, got {other:?}"),
    }
}

fn binding_limit(bytes: u64) -> GpuOptions {
    GpuOptions {
        max_binding_bytes: Some(bytes),
        ..GpuOptions::default()
    }
}

/// Adapters without SHADER_F64 set up rays and traverse in f32. Brick coordinates then
/// carry errors of about 1e-7 of the domain, so a sample within that of a cell face may
/// take the neighbouring cell, and a ray lying exactly in a face may take the other side
/// of it. Trilinear reconstruction is continuous and is held to the same 1e-3 here;
/// nearest sampling is only reported (measured ≤ 1e-4 of the maximum on data1 at 96
/// pixels, but a face tie can flip a whole pixel). This runs the f32 path on any adapter.
#[test]
fn f32_ray_setup_stays_close() {
    let h = hierarchy(Preset::Data1, Centering::Cell);
    let Some(ctx) = context() else { return };
    let cpu = CpuRenderer::new(&h, "density").unwrap();
    let options = GpuOptions {
        f32_setup: true,
        ..GpuOptions::default()
    };
    let mut gpu = GpuRenderer::with_options(ctx, cpu, options).unwrap();
    assert!(!gpu.uses_f64());
    for (tf_name, tf) in tfs() {
        let optics = gpu.optics(&tf).unwrap();
        for interpolation in [Interpolation::Nearest, Interpolation::Trilinear] {
            for (cam_name, cam, height) in cameras(&h) {
                let opts = RenderOptions {
                    interpolation,
                    ..RenderOptions::default()
                };
                let (g, _) = gpu.render(&cam, SIZE, height, &optics, &opts).unwrap();
                let (c, _) = gpu
                    .cpu()
                    .render(&cam, SIZE, height, &optics, &opts)
                    .unwrap();
                let (rad, tr) = errors(&g, &c);
                eprintln!(
                    "f32 setup {tf_name} {interpolation:?} {cam_name}: radiance {rad:.2e}, transmittance {tr:.2e}"
                );
                if interpolation == Interpolation::Trilinear {
                    assert!(
                        rad <= TOLERANCE && tr <= TOLERANCE,
                        "{tf_name} {cam_name}: {rad} {tr}"
                    );
                }
            }
        }
    }
}

fn gpu_optics(cpu: &CpuRenderer) -> amray::optics::Optics {
    cpu.optics(&TransferFunction::Projection).unwrap()
}

#[test]
fn adapter_info_names_the_adapter() {
    match amray_gpu::adapter_info() {
        Ok(info) => {
            eprintln!("{info}");
            assert!(!info.name.is_empty());
            assert!(info.max_storage_buffer_binding_size > 0);
        }
        Err(e) => {
            if std::env::var("AMRAY_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("AMRAY_REQUIRE_GPU=1 but no adapter: {e}");
            }
            eprintln!("note: no adapter: {e}");
        }
    }
}
