//! The GPU slice renderer (`SliceRenderer`, docs/design.md §7.1) against the CPU: (a) at a
//! small step its f32 and f16 images approach the CPU ray caster's at that step (slices
//! and rays then sample the same integral finely); (b) for f32, f16 and u8 frame buffers
//! they equal `CpuRenderer::render_slices`' images to the bounds below, colormap and
//! physical transfer functions.
//!
//! Errors are measured on the radiance, as the maximum and the RMSE over pixels of
//! `|gpu − cpu|` in units of the CPU image's maximum radiance (for u8, in units of 1/255
//! of the frame buffer, i.e. times `scale · 255`), and on the transmittance, absolute.
//! Runs on whatever adapter exists (Mesa lavapipe in CI); without one the tests print a
//! note and pass, unless `AMRAY_REQUIRE_GPU=1`. Images are small: lavapipe is slow.

use amray::camera::Camera;
use amray::optics::TransferFunction;
use amray::render::{CpuRenderer, RenderOptions, SlicePrecision, bench_view};
use amray::synth::{Preset, SynthOptions};
use amray::{Hierarchy, Image};
use amray_gpu::{GpuContext, GpuRenderer, SliceRenderer};

const SIZE: u32 = 64;

fn slices(h: &Hierarchy) -> Option<SliceRenderer> {
    let ctx = match GpuContext::new() {
        Ok(c) => c,
        Err(e) => {
            if std::env::var("AMRAY_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("AMRAY_REQUIRE_GPU=1 but no GPU is usable: {e}");
            }
            eprintln!("note: skipping GPU test, no adapter: {e}");
            return None;
        }
    };
    let gpu = GpuRenderer::with_context(ctx, CpuRenderer::new(h, "density").unwrap()).unwrap();
    Some(SliceRenderer::new(gpu).unwrap())
}

fn data1() -> Hierarchy {
    Preset::Data1.generate(&SynthOptions::default()).unwrap()
}

fn tfs() -> [(&'static str, TransferFunction); 2] {
    [
        ("colormap", bench_view::colormap_tf()),
        ("physical", bench_view::physical_tf()),
    ]
}

/// Largest radiance channel of `img`.
fn max_radiance(img: &Image) -> f32 {
    img.radiance()
        .iter()
        .flatten()
        .fold(0.0f32, |m, &v| m.max(v))
}

/// Radiance error (max, RMSE) over pixels and channels in units of `unit`, and the
/// largest transmittance error.
fn errors(gpu: &Image, cpu: &Image, unit: f32) -> (f32, f32, f32) {
    let (mut max, mut sq, mut n) = (0.0f32, 0.0f64, 0usize);
    for (a, b) in gpu.radiance().iter().zip(cpu.radiance()) {
        for c in 0..3 {
            let d = (a[c] - b[c]).abs() / unit;
            max = max.max(if d.is_nan() { f32::INFINITY } else { d });
            sq += (d as f64).powi(2);
            n += 1;
        }
    }
    let t = gpu
        .transmittance()
        .iter()
        .zip(cpu.transmittance())
        .flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).abs()))
        .fold(0.0f32, f32::max);
    (max, (sq / n as f64).sqrt() as f32, t)
}

fn camera(h: &Hierarchy) -> Camera {
    bench_view::camera(h.geometry())
}

/// (a) GPU slices approach the CPU ray caster (without early termination) at the same
/// small step: f32 slices at step 0.1 within 2% (max) and 0.5% (RMSE) of the image
/// maximum, transmittance within 0.02. The two differ by the slices' quadrature (one
/// sample per slab at its plane, not the ray's own intervals) and, at level boundaries,
/// by where each switches spacing; both vanish as the step shrinks, so the bound is
/// loose: a sanity check that the slices are the volume's, in the ray caster's units,
/// that works before the CPU slices exist. f16 is checked at the default step 0.5, to
/// 10% and 2%, transmittance 0.1: at step 0.1 a half-float buffer loses most of the
/// thin slices' opacity (`1 − α` rounds to 1 below α = 2^-12: measured 24% off in
/// transmittance), the paper's precision artifact, which finer steps make worse.
#[test]
fn gpu_slices_approach_the_ray_caster_at_a_small_step() {
    let h = data1();
    let Some(mut s) = slices(&h) else { return };
    let cam = camera(&h);
    for (name, tf) in tfs() {
        let optics = s.cpu().optics(&tf).unwrap();
        for (precision, step, max_b, rmse_b, t_b) in [
            (SlicePrecision::F32, 0.1, 0.02, 0.005, 0.02),
            (SlicePrecision::F16, 0.5, 0.1, 0.02, 0.1),
        ] {
            let opts = RenderOptions {
                step,
                termination: 1.0,
                slice_precision: precision,
                ..RenderOptions::default()
            };
            let (rays, _) = s.cpu().render(&cam, SIZE, SIZE, &optics, &opts).unwrap();
            let top = max_radiance(&rays);
            assert!(top > 0.0, "{name}: the view shows something");
            let (img, _) = s
                .render(&cam, SIZE, SIZE, &optics, &opts, 1.0 / top)
                .unwrap();
            let (max, rmse, t) = errors(&img, &rays, top);
            eprintln!(
                "{name} {} step {step}: max {max:.2e} rmse {rmse:.2e} of max, T {t:.2e}, {} slices",
                precision.name(),
                s.slices()
            );
            assert!(
                max < max_b && rmse < rmse_b && t < t_b,
                "{name} {}",
                precision.name()
            );
        }
    }
}

/// (b) GPU slices equal the CPU's (`CpuRenderer::render_slices`, the same planes,
/// samples and blends, rounded after each blend as this device's blend unit rounds:
/// `SliceRenderer::blend_rounding`) to: f32 max 1e-4 and RMSE 1e-5 of the image maximum;
/// f16 max 1e-3 and RMSE 5e-5; u8 max 2 and RMSE 0.05 in units of 1/255 of the frame
/// buffer; transmittance 1e-4, 1e-3, 2/255. Measured on lavapipe (64², data1, bench
/// view; colormap / physical): f32 2.6e-6 / 0; f16 max 4.9e-4, RMSE 7.1e-6 / 4e-6;
/// u8 max 1 step, RMSE 9e-3 steps; T 4e-6, 4.9e-4, 1/255. With IEEE nearest-even on the
/// CPU instead, lavapipe's f16 image differs by 3e-2 of the maximum (RMSE 2.8e-3, as
/// much as f16 differs from f32) and its u8 one by 30 steps: llvmpipe truncates its f16
/// blends and blends u8 in 8 bits, which `BlendRounding::Llvmpipe` models.
#[test]
fn gpu_slices_match_the_cpu_slices() {
    let h = data1();
    let Some(mut s) = slices(&h) else { return };
    let cam = camera(&h);
    for (name, tf) in tfs() {
        let optics = s.cpu().optics(&tf).unwrap();
        let opts = RenderOptions::default();
        let (rays, _) = s.cpu().render(&cam, SIZE, SIZE, &optics, &opts).unwrap();
        let scale = 1.0 / max_radiance(&rays);
        for (precision, max_b, rmse_b, t_b) in [
            (SlicePrecision::F32, 1e-4, 1e-5, 1e-4),
            (SlicePrecision::F16, 1e-3, 5e-5, 1e-3),
            (SlicePrecision::U8, 2.0, 0.05, 2.0 / 255.0),
        ] {
            let o = RenderOptions {
                slice_precision: precision,
                slice_rounding: s.blend_rounding(),
                ..opts
            };
            let (cpu, _) = s
                .cpu()
                .render_slices(&cam, SIZE, SIZE, &optics, &o, scale)
                .expect("the CPU slices (merged from the CPU side)");
            let (gpu, _) = s.render(&cam, SIZE, SIZE, &optics, &o, scale).unwrap();
            let unit = match precision {
                SlicePrecision::U8 => 1.0 / (255.0 * scale),
                _ => max_radiance(&cpu),
            };
            let (max, rmse, t) = errors(&gpu, &cpu, unit);
            eprintln!(
                "{name} {}: max {max:.2e} rmse {rmse:.2e}, T {t:.2e}",
                precision.name()
            );
            assert!(
                max <= max_b && rmse <= rmse_b && t <= t_b,
                "{name} {}: max {max} rmse {rmse} T {t}",
                precision.name()
            );
        }
    }
}

/// f16 and u8 frame buffers lose what f32 keeps: their images differ from the f32
/// slices by more than the f32 slices differ from themselves rendered twice (0: the
/// renderer is deterministic), and u8 by more than f16. Works before the merge.
#[test]
fn lower_precision_costs_accuracy() {
    let h = data1();
    let Some(mut s) = slices(&h) else { return };
    let cam = camera(&h);
    let optics = s.cpu().optics(&bench_view::colormap_tf()).unwrap();
    let (rays, _) = s
        .cpu()
        .render(&cam, SIZE, SIZE, &optics, &RenderOptions::default())
        .unwrap();
    let top = max_radiance(&rays);
    let mut render = |p| {
        let o = RenderOptions {
            slice_precision: p,
            ..RenderOptions::default()
        };
        s.render(&cam, SIZE, SIZE, &optics, &o, 1.0 / top)
            .unwrap()
            .0
    };
    let f32a = render(SlicePrecision::F32);
    let f32b = render(SlicePrecision::F32);
    let f16 = render(SlicePrecision::F16);
    let u8 = render(SlicePrecision::U8);
    assert_eq!(f32a, f32b);
    let e16 = errors(&f16, &f32a, top).1;
    let e8 = errors(&u8, &f32a, top).1;
    eprintln!("rmse vs f32: f16 {e16:.2e}, u8 {e8:.2e}");
    assert!(0.0 < e16 && e16 < e8, "{e16} {e8}");
}
