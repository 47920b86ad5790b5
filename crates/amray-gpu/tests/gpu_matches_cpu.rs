//! The GPU renderer against the CPU reference on the synthetic presets: every
//! combination of transfer function, reconstruction and lens agrees to a max per-pixel
//! error of 1e-3 of the image's maximum with f32 bricks, and of [`F16_TOLERANCE`] with
//! f16 bricks (whose per-sample bound is checked on every brick sample, without a GPU).
//! Also: lazy uploads (bricks go up once and stay across camera and transfer-function
//! changes), f16 halving the brick memory, bricks split over several bindings, and the
//! typed error for a dataset that cannot fit.
//!
//! Runs on whatever adapter exists (Mesa lavapipe in CI). Without one the tests print a
//! note and pass, unless `AMRAY_REQUIRE_GPU=1`, where a missing adapter fails them.
//! Images are small (96 pixels wide) because lavapipe on two cores is slow.

use amray::camera::{Axis, Camera};
use amray::optics::physical::PhysicalTf;
use amray::optics::{Opacity, TransferFunction};
use amray::render::{CpuRenderer, Interpolation, RenderOptions};
use amray::synth::{Preset, SynthOptions};
use amray::{Centering, Hierarchy, Image};
use amray_gpu::{BrickFormat, Error, GpuOptions, GpuRenderer, Storage};

mod common;
use common::{context, errors, physical, tfs};

const SIZE: u32 = 96;
/// f32 bricks: the GPU reads the CPU's samples exactly.
const TOLERANCE: f32 = 1e-3;
/// f16 bricks: max per-pixel error (radiance relative to the image's maximum, and
/// absolute transmittance), 2e-3, twice the f32 tolerance.
///
/// Why: each decoded sample is within `2^-12 (1 + 2^-10)` (2.44e-4) of its brick's value
/// range, plus f32 rounding (`BrickFormat::sample_bound`, checked on every sample in
/// `f16_decoding_stays_within_its_bound`). A pixel sums emission and absorption of the
/// samples along its ray, so its error is that fraction of the ranges of the bricks it
/// crosses, mapped through the transfer function's slope, relative to what the ray
/// collects: about `2^-12 · slope · (range / value along the ray)`. Measured on data1
/// and data2 at 96 pixels over every combination below, the worst is 2.39e-4 (data1,
/// log colormap, nearest, perspective), i.e. those factors together are about 1. The
/// tolerance leaves a factor 8 for steeper transfer functions and other views (the
/// log colormap's opacity ramp already rises 1.2 over a quarter of the range). That the
/// check is not vacuous: f16 errs more than ten times f32 in the same combinations
/// (`data1_f16_gpu_matches_cpu_within_bound`), and a quantisation one bit coarser breaks
/// the per-sample bound (`f16_decoding_stays_within_its_bound`).
const F16_TOLERANCE: f32 = 2e-3;

fn hierarchy(preset: Preset, centering: Centering) -> Hierarchy {
    preset
        .generate(&SynthOptions {
            centering,
            ..SynthOptions::default()
        })
        .unwrap()
}

fn renderer(h: &Hierarchy) -> Option<GpuRenderer> {
    renderer_with(h, BrickFormat::F32)
}

fn renderer_with(h: &Hierarchy, bricks: BrickFormat) -> Option<GpuRenderer> {
    let ctx = context()?;
    let options = GpuOptions {
        bricks,
        ..GpuOptions::default()
    };
    let cpu = CpuRenderer::new(h, "density").unwrap();
    let gpu = GpuRenderer::with_options(ctx, cpu, options).unwrap();
    assert_eq!(gpu.brick_format(), bricks);
    Some(gpu)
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

/// Render every combination on both backends and check `tolerance`; the errors
/// (radiance, transmittance) per combination, in order.
fn compare_all(
    gpu: &mut GpuRenderer,
    h: &Hierarchy,
    label: &str,
    tolerance: f32,
) -> Vec<(f32, f32)> {
    let mut worst = 0.0f32;
    let mut all = Vec::new();
    let label = format!("{label} {}", gpu.brick_format().name());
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
                    rad <= tolerance && tr <= tolerance,
                    "{label} {tf_name} {interpolation:?} {cam_name}: radiance {rad}, transmittance {tr}"
                );
                worst = worst.max(rad).max(tr);
                all.push((rad, tr));
            }
        }
    }
    eprintln!("{label}: worst error {worst:.2e}");
    all
}

#[test]
fn data1_gpu_matches_cpu() {
    let h = hierarchy(Preset::Data1, Centering::Cell);
    let Some(mut gpu) = renderer(&h) else { return };
    compare_all(&mut gpu, &h, "data1", TOLERANCE);
}

#[test]
fn data2_gpu_matches_cpu() {
    let h = hierarchy(Preset::Data2, Centering::Cell);
    let Some(mut gpu) = renderer(&h) else { return };
    compare_all(&mut gpu, &h, "data2", TOLERANCE);
}

/// f16 bricks on data1 within [`F16_TOLERANCE`]; and the f16 path is really taken and
/// the tolerance is not vacuous: f16 errs more than f32 in every combination where f32
/// is bit-exact (projection and the physical model), and clearly above f32's worst.
#[test]
fn data1_f16_gpu_matches_cpu_within_bound() {
    let h = hierarchy(Preset::Data1, Centering::Cell);
    let Some(mut f16) = renderer_with(&h, BrickFormat::F16) else {
        return;
    };
    let e16 = compare_all(&mut f16, &h, "data1", F16_TOLERANCE);
    drop(f16);
    let Some(mut f32) = renderer(&h) else { return };
    let e32 = compare_all(&mut f32, &h, "data1", TOLERANCE);
    let worst = |e: &[(f32, f32)]| e.iter().fold(0.0f32, |m, &(r, t)| m.max(r).max(t));
    let (w16, w32) = (worst(&e16), worst(&e32));
    eprintln!("data1 worst: f16 {w16:.2e}, f32 {w32:.2e}");
    assert!(w16 > 10.0 * w32 && w16 > 1e-5, "f16 {w16} vs f32 {w32}");
    for (i, (a, b)) in e16.iter().zip(&e32).enumerate() {
        if b.0 == 0.0 {
            assert!(a.0 > 0.0, "combination {i}: f16 image equals the CPU's");
        }
    }
}

#[test]
fn data2_f16_gpu_matches_cpu_within_bound() {
    let h = hierarchy(Preset::Data2, Centering::Cell);
    let Some(mut gpu) = renderer_with(&h, BrickFormat::F16) else {
        return;
    };
    let e = compare_all(&mut gpu, &h, "data2", F16_TOLERANCE);
    assert!(
        e.iter().any(|&(r, _)| r > 1e-5),
        "f16 indistinguishable from f32"
    );
}

/// The per-sample f16 bound (`BrickFormat::sample_bound`) on every sample of every brick
/// data1 and data2 upload: linear density (projection, the physical model), log10
/// density (log colormaps) and log10 temperature (the physical model). It is tight (the
/// worst sample uses more than half of its range term), and a quantisation one bit
/// coarser (a uniform 2^-10 grid, f16's spacing on [0.5, 1) is 2^-11) breaks it, so this
/// test can fail. No GPU needed.
#[test]
fn f16_decoding_stays_within_its_bound() {
    for preset in [Preset::Data1, Preset::Data2] {
        let h = hierarchy(preset, Centering::Cell);
        let cpu = CpuRenderer::new(&h, "density").unwrap();
        let log = cpu.optics(&tfs()[1].1).unwrap();
        let phys = cpu.optics(&physical()).unwrap();
        let proj = cpu.optics(&TransferFunction::Projection).unwrap();
        let sets = [
            ("linear density", cpu.bricks(&proj)),
            ("log10 density", cpu.bricks(&log)),
            ("log10 temperature", cpu.secondary_bricks(&phys).unwrap()),
        ];
        for (name, bricks) in sets {
            let (mut used, mut coarse_used) = (0.0f64, 0.0f64);
            for b in bricks.all() {
                let bound = BrickFormat::F16.sample_bound(b.min, b.max);
                let range_term = 2f64.powi(-12) * (b.max as f64 - b.min as f64);
                let decoded = BrickFormat::F16.round_trip(&b.values);
                for (&v, &d) in b.values.iter().zip(&decoded) {
                    let err = (d as f64 - v as f64).abs();
                    assert!(
                        err <= bound,
                        "{preset:?} {name}: {v} decoded as {d}, error {err:e} > {bound:e}"
                    );
                    if range_term > 0.0 {
                        used = used.max(err / range_term);
                        // One bit fewer than f16 on [0.5, 1): q rounded to 2^-10.
                        let span = b.max as f64 - b.min as f64;
                        let q = (v as f64 - b.min as f64) / span;
                        let coarse = b.min as f64 + (q * 1024.0).round() / 1024.0 * span;
                        coarse_used = coarse_used.max((coarse - v as f64).abs() / bound);
                    }
                }
            }
            eprintln!(
                "{preset:?} {name}: worst f16 error {used:.3} of 2^-12 range; a 2^-10 grid {coarse_used:.2} of the bound"
            );
            assert!(used > 0.5, "{preset:?} {name}: bound not tight ({used})");
            assert!(
                coarse_used > 1.0,
                "{preset:?} {name}: coarse fits ({coarse_used})"
            );
        }
    }
}

/// f16 halves the brick buffers (two samples per word, plus lo and scale per brick).
#[test]
fn f16_bricks_halve_brick_memory() {
    let h = hierarchy(Preset::Data1, Centering::Cell);
    let mut bytes = Vec::new();
    for format in [BrickFormat::F32, BrickFormat::F16] {
        let Some(mut gpu) = renderer_with(&h, format) else {
            return;
        };
        let optics = gpu.optics(&TransferFunction::Projection).unwrap();
        let cam = Camera::overview(h.geometry(), 40.0);
        gpu.render(&cam, 8, 8, &optics, &RenderOptions::default())
            .unwrap();
        let up = gpu.uploads();
        eprintln!("{}: {up:?}", format.name());
        assert!(up.brick_gpu_bytes > 0 && up.brick_gpu_bytes < up.gpu_bytes);
        bytes.push((up.brick_gpu_bytes, up.bytes));
    }
    let ratio = bytes[1].0 as f64 / bytes[0].0 as f64;
    let uploaded = bytes[1].1 as f64 / bytes[0].1 as f64;
    eprintln!("f16/f32 brick memory {ratio:.4}, uploaded {uploaded:.4}");
    assert!(ratio > 0.5 && ratio < 0.52, "{ratio}");
    assert!(uploaded > 0.5 && uploaded < 0.52, "{uploaded}");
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

/// The per-transfer-function words are reused while the optics stay equal and rebuilt
/// when they change, however little: two colormaps over the same (log) bricks that
/// differ only in their opacity, rendered A, B, A on one renderer, each match the CPU.
#[test]
fn transfer_function_words_follow_the_optics() {
    let h = hierarchy(Preset::Data1, Centering::Cell);
    let Some(mut gpu) = renderer(&h) else { return };
    let a_tf = tfs()[1].1.clone();
    let mut b_tf = a_tf.clone();
    if let TransferFunction::Colormap(c) = &mut b_tf {
        c.opacity_scale *= 3.0;
    }
    let (a, b) = (gpu.optics(&a_tf).unwrap(), gpu.optics(&b_tf).unwrap());
    let cam = Camera::overview(h.geometry(), 40.0);
    let opts = RenderOptions::default();
    let mut images = Vec::new();
    for optics in [&a, &b, &a, &a] {
        let (g, _) = gpu.render(&cam, 32, 32, optics, &opts).unwrap();
        let (c, _) = gpu.cpu().render(&cam, 32, 32, optics, &opts).unwrap();
        let (rad, tr) = errors(&g, &c);
        assert!(rad <= TOLERANCE && tr <= TOLERANCE, "{rad} {tr}");
        images.push(g);
    }
    // Not vacuous: B's image is not A's.
    let (rad, _) = errors(&images[1], &images[0]);
    assert!(rad > 10.0 * TOLERANCE, "A and B render alike ({rad})");
}

/// Where the adapter writes timestamps, every frame reports the GPU time of its compute
/// pass: positive, and within the frame's wall time (the pass runs inside it). No
/// comparison of two timings: on a fast GPU a small and a large frame can both take the
/// launch time. That the large frame does more work is checked on its sample count.
#[test]
fn frames_report_their_kernel_time() {
    let h = hierarchy(Preset::Data1, Centering::Cell);
    let Some(mut gpu) = renderer(&h) else { return };
    let optics = gpu.optics(&TransferFunction::Projection).unwrap();
    let cam = Camera::overview(h.geometry(), 40.0);
    let opts = RenderOptions::default();
    assert_eq!(gpu.kernel_seconds(), None, "no frame yet");
    let timestamps = gpu.context().report.timestamp_query;
    let mut samples = Vec::new();
    for size in [8, 128] {
        let (_, stats) = gpu.render(&cam, size, size, &optics, &opts).unwrap();
        samples.push(stats.samples);
        let kernel = gpu.kernel_seconds();
        if !timestamps {
            assert_eq!(kernel, None);
            continue;
        }
        let kernel = kernel.unwrap();
        assert!(
            kernel > 0.0 && kernel <= stats.seconds,
            "{size}: {kernel} of {}",
            stats.seconds
        );
    }
    if !timestamps {
        eprintln!("note: the adapter has no timestamp queries");
    }
    // 256 times the pixels; a quarter of that leaves room for the pixels that miss.
    assert!(samples[1] > 64 * samples[0], "{samples:?}");
}

/// A frame's radiance, transmittance and samples, to compare renderers bit for bit.
type Frame = (Vec<[f32; 3]>, Vec<[f32; 3]>, u64);

/// A 37 × 29 overview of `h`'s density through `tf` with `options` (`None`: no adapter).
fn frame_with(h: &Hierarchy, tf: &TransferFunction, options: GpuOptions) -> Option<Frame> {
    let ctx = context()?;
    let cam = Camera::overview(h.geometry(), 40.0);
    let cpu = CpuRenderer::new(h, "density").unwrap();
    let mut gpu = GpuRenderer::with_options(ctx, cpu, options).unwrap();
    let optics = gpu.optics(tf).unwrap();
    let (img, stats) = gpu
        .render(&cam, 37, 29, &optics, &RenderOptions::default())
        .unwrap();
    assert!(img.radiance().iter().flatten().any(|&v| v > 0.0));
    Some((
        img.radiance().to_vec(),
        img.transmittance().to_vec(),
        stats.samples,
    ))
}

/// The workgroup shape changes nothing in the image (pixels are cast alone) nor in the
/// sample counts; a shape beyond the adapter's limits is a typed error.
#[test]
fn workgroup_shape_does_not_change_the_image() {
    let h = hierarchy(Preset::Data1, Centering::Cell);
    let tf = tfs()[1].1.clone();
    let frames: Option<Vec<Frame>> = [None, Some([16, 4]), Some([5, 3])]
        .into_iter()
        .map(|workgroup| {
            let options = GpuOptions {
                workgroup,
                ..GpuOptions::default()
            };
            frame_with(&h, &tf, options)
        })
        .collect();
    let Some(frames) = frames else { return };
    assert!(frames[0].2 > 0);
    assert!(
        frames.iter().all(|f| f == &frames[0]),
        "images differ by workgroup"
    );
    let Some(ctx) = context() else { return };
    let too_wide = ctx.device.limits().max_compute_workgroup_size_x + 1;
    let cpu = CpuRenderer::new(&h, "density").unwrap();
    let options = GpuOptions {
        workgroup: Some([too_wide, 1]),
        ..GpuOptions::default()
    };
    let err = GpuRenderer::with_options(ctx, cpu, options).unwrap_err();
    assert!(matches!(err, Error::Unsupported { .. }), "{err}");
}

/// Bricks, kD-tree and optics table read from textures give the image read from
/// buffers, bit for bit, with either brick format: a colormap (1024 entries, one texture
/// row) and the physical model (the second field's bricks too) with a colour table of
/// 6000 entries (three rows, so that look-ups cross rows: 2048 entries reach 2300 K);
/// also with texture layers of one and two rows, so that bricks span dozens of layers
/// and the table two or three.
#[test]
fn storage_does_not_change_the_image() {
    let h = hierarchy(Preset::Data1, Centering::Cell);
    let long_table = TransferFunction::Physical(PhysicalTf {
        emission_scale: 500.0,
        absorption_scale: 500.0,
        temperature_range: [1e2, 1e6],
        table_size: 6000,
        ..PhysicalTf::default()
    });
    for tf in [tfs()[1].1.clone(), long_table] {
        for bricks in [BrickFormat::F32, BrickFormat::F16] {
            let mut frames = Vec::new();
            for (storage, max_texture_rows) in [
                (Storage::Buffer, None),
                (Storage::Texture, None),
                (Storage::Texture, Some(2)),
                (Storage::Texture, Some(1)),
            ] {
                let options = GpuOptions {
                    bricks,
                    storage,
                    max_texture_rows,
                    ..GpuOptions::default()
                };
                let Some(frame) = frame_with(&h, &tf, options) else {
                    return;
                };
                frames.push(frame);
            }
            assert!(
                frames.iter().all(|f| f == &frames[0]),
                "images differ by storage ({bricks:?})"
            );
        }
    }
}

/// A field split over several bindings renders as one, with either brick format, in
/// textures or in buffers.
#[test]
fn bricks_split_over_bindings_render_the_same() {
    let h = hierarchy(Preset::Data1, Centering::Cell);
    let formats = [BrickFormat::F32, BrickFormat::F16];
    let each = formats.map(|f| [(f, Storage::Texture), (f, Storage::Buffer)]);
    for (format, storage) in each.into_iter().flatten() {
        let Some(ctx) = context() else { return };
        let cpu = CpuRenderer::new(&h, "density").unwrap();
        let total: u64 = cpu
            .bricks(&gpu_optics(&cpu))
            .all()
            .iter()
            .map(|b| format.words(b.values.len() as u64) * 4)
            .sum();
        // Three bindings' worth: the field must be split, and render as one (exactly the
        // CPU's image with f32, and the same f16 image as unsplit).
        let limit = total / 3 + total / 20;
        let options = limits(limit, format, storage);
        let mut split = GpuRenderer::with_options(ctx, cpu, options).unwrap();
        assert!(split.binding_count() >= 3, "{}", split.binding_count());
        let optics = split.optics(&TransferFunction::Projection).unwrap();
        let cam = Camera::overview(h.geometry(), 40.0);
        let opts = RenderOptions::default();
        let (g, _) = split.render(&cam, 48, 48, &optics, &opts).unwrap();
        let (c, _) = split.cpu().render(&cam, 48, 48, &optics, &opts).unwrap();
        let (rad, tr) = errors(&g, &c);
        let tolerance = match format {
            BrickFormat::F32 => TOLERANCE,
            _ => F16_TOLERANCE,
        };
        assert!(rad <= tolerance && tr <= tolerance, "{rad} {tr}");
        if format == BrickFormat::F16 {
            let Some(mut whole) = renderer_with(&h, format) else {
                return;
            };
            assert_eq!(whole.binding_count(), 1);
            let (w, _) = whole.render(&cam, 48, 48, &optics, &opts).unwrap();
            assert_eq!(w.radiance(), g.radiance());
        }

        // A tenth of the field per binding cannot fit four bindings: a typed error with
        // the sizes.
        let Some(ctx) = context() else { return };
        let cpu = CpuRenderer::new(&h, "density").unwrap();
        match GpuRenderer::with_options(ctx, cpu, limits(total / 10, format, storage)) {
            Err(e @ Error::TooLarge { .. }) => {
                let msg = e.to_string();
                eprintln!("{msg}");
                assert!(msg.contains(&(total / 10).to_string()), "{msg}");
            }
            other => panic!("expected TooLarge, got {other:?}"),
        }
    }
}

fn limits(bytes: u64, bricks: BrickFormat, storage: Storage) -> GpuOptions {
    GpuOptions {
        max_binding_bytes: Some(bytes),
        bricks,
        storage,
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
