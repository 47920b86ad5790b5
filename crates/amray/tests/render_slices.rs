//! The CPU slice baseline (docs/design.md §7.1) on random hierarchies with mixed
//! refinement ratios: it converges to the ray caster as the spacing shrinks, transmits
//! exp(−κL) through constant absorption, loses more to a u8 frame buffer than to an f16
//! one, changes nothing by skipping, does not depend on the tile schedule, and refuses
//! bad settings with typed errors.

use std::sync::Arc;

use amray::camera::{Axis, Camera};
use amray::image::Exposure;
use amray::optics::physical::PhysicalTf;
use amray::optics::{ColormapTf, Opacity, Scale, TransferFunction};
use amray::partition::clip_ray_to_box;
use amray::render::{CpuRenderer, Interpolation, RenderOptions, SlicePrecision};
use amray::testing::{AnalyticFn, analytic_hierarchy, random_desc};
use amray::{Centering, Error, Hierarchy, Image};

/// A random hierarchy of up to three levels with a density and a temperature field.
fn hierarchy(seed: u64, density: AnalyticFn) -> Hierarchy {
    let mut d = random_desc(seed, 3, Centering::Cell);
    d.fields = vec!["density".into(), "temperature".into()];
    analytic_hierarchy(
        d,
        vec![
            density,
            Arc::new(|x, _| 10f64.powf(2.0 + 4.0 * x[0].fract().abs())),
        ],
    )
    .unwrap()
}

fn wavy() -> AnalyticFn {
    Arc::new(|x, _| 1.5 + (3.0 * x[0]).sin() * (2.0 * x[1]).cos() + 0.3 * x[2])
}

fn colormap(opacity_scale: f64) -> TransferFunction {
    TransferFunction::Colormap(ColormapTf {
        colormap: "viridis".into(),
        scale: Scale::Linear,
        range: None,
        opacity: Opacity::Linear {
            points: vec![[0.0, 0.05], [0.5, 0.3], [1.0, 1.0]],
        },
        opacity_scale,
    })
}

fn opts(step: f64, precision: SlicePrecision) -> RenderOptions {
    RenderOptions {
        step,
        // Slices have no early termination; neither has the ray caster they are
        // compared with.
        termination: 1.0,
        slice_precision: precision,
        ..RenderOptions::default()
    }
}

/// Root-mean-square radiance difference over pixels and channels.
fn rmse(a: &Image, b: &Image) -> f64 {
    let sum: f64 = a
        .radiance()
        .iter()
        .flatten()
        .zip(b.radiance().iter().flatten())
        .map(|(x, y)| (f64::from(*x) - f64::from(*y)).powi(2))
        .sum();
    (sum / (3 * a.radiance().len()) as f64).sqrt()
}

#[test]
fn f32_slices_converge_to_the_ray_caster() {
    let physical = TransferFunction::Physical(PhysicalTf {
        emission_scale: 2.0,
        absorption_scale: 3.0,
        ..PhysicalTf::default()
    });
    for seed in 0..3u64 {
        let h = hierarchy(seed, wavy());
        let r = CpuRenderer::new(&h, "density").unwrap();
        let camera = Camera::overview(h.geometry(), 40.0);
        for tf in [colormap(6.0), physical.clone()] {
            let optics = r.optics(&tf).unwrap();
            let err = |step: f64| {
                let o = opts(step, SlicePrecision::F32);
                let (rays, _) = r.render(&camera, 24, 20, &optics, &o).unwrap();
                let (slices, stats) = r.render_slices(&camera, 24, 20, &optics, &o, 1.0).unwrap();
                assert!(stats.samples > 0);
                (rmse(&slices, &rays), stats.samples)
            };
            let (coarse, coarse_samples) = err(1.0);
            let (fine, fine_samples) = err(0.1);
            assert!(
                fine < 0.2 * coarse,
                "seed {seed} {tf:?}: rmse {fine} at step 0.1 against {coarse} at step 1"
            );
            // A tenth of the spacing, about ten times the slices.
            let ratio = fine_samples as f64 / coarse_samples as f64;
            assert!((8.0..12.0).contains(&ratio), "seed {seed}: {ratio}");
        }
    }
}

#[test]
fn constant_absorption_transmits_exp_minus_kappa_length() {
    let tf = TransferFunction::Colormap(ColormapTf {
        opacity: Opacity::Linear {
            points: vec![[0.0, 1.0]],
        },
        opacity_scale: 3.0,
        ..ColormapTf::default()
    });
    for seed in 0..6u64 {
        let h = hierarchy(seed, Arc::new(|_, _| 5.0));
        let g = h.geometry();
        let len = g.extent().into_iter().fold(0.0, f64::max);
        let kappa = 3.0 / len;
        let r = CpuRenderer::new(&h, "density").unwrap();
        let optics = r.optics(&tf).unwrap();
        for axis in [Axis::X, Axis::Y, Axis::Z] {
            // The camera sits a whole number of root cells from the domain, so every
            // block face lies a whole number of spacings deep and each block of
            // level l draws exactly its length / h_l slices: their slabs sum to L.
            let camera = Camera::axis_view(axis, g);
            let frame = camera.frame(12, 10).unwrap();
            for step in [0.25, 0.5, 1.0] {
                let o = opts(step, SlicePrecision::F32);
                let (img, _) = r.render_slices(&camera, 12, 10, &optics, &o, 1.0).unwrap();
                let mut crossed = 0;
                for y in 0..10 {
                    for x in 0..12 {
                        let (o, d) = frame.ray(x as f64 + 0.5, y as f64 + 0.5);
                        let length = clip_ray_to_box(o, d, g.prob_lo, g.prob_hi)
                            .map_or(0.0, |(t0, t1)| t1 - t0);
                        crossed += usize::from(length > 0.0);
                        let want = (-kappa * length).exp();
                        for c in img.pixel_transmittance(x, y) {
                            assert!(
                                (f64::from(c) - want).abs() <= 1e-5,
                                "seed {seed} {axis:?} step {step} ({x}, {y}): {c} vs {want}"
                            );
                        }
                    }
                }
                assert!(crossed > 30, "{crossed} rays cross the domain");
            }
        }
    }
}

#[test]
fn u8_frame_buffers_lose_more_than_f16_ones_on_a_transparent_view() {
    for seed in 0..3u64 {
        let h = hierarchy(seed, wavy());
        let r = CpuRenderer::new(&h, "density").unwrap();
        let camera = Camera::overview(h.geometry(), 40.0);
        // Nearly transparent: many faint slices blend into each pixel.
        let optics = r.optics(&colormap(0.3)).unwrap();
        let base = opts(0.25, SlicePrecision::F32);
        let scale = r
            .slice_scale(&camera, 24, 20, &optics, &base, Exposure::Auto)
            .unwrap();
        let render = |precision| {
            let o = RenderOptions {
                slice_precision: precision,
                ..base
            };
            r.render_slices(&camera, 24, 20, &optics, &o, scale)
                .unwrap()
                .0
        };
        let exact = render(SlicePrecision::F32);
        let f16 = rmse(&render(SlicePrecision::F16), &exact);
        let u8 = rmse(&render(SlicePrecision::U8), &exact);
        assert!(
            u8 > f16 && f16 > 0.0,
            "seed {seed}: rmse u8 {u8}, f16 {f16}"
        );
    }
}

#[test]
fn skipping_invisible_blocks_and_macrocells_changes_nothing() {
    // Zero opacity over the lower half of the range: whole blocks and macrocells are
    // invisible.
    let tf = TransferFunction::Colormap(ColormapTf {
        opacity: Opacity::Linear {
            points: vec![[0.0, 0.0], [0.55, 0.0], [0.8, 1.0]],
        },
        opacity_scale: 5.0,
        ..ColormapTf::default()
    });
    let mut skipped = 0;
    for seed in 0..4u64 {
        let h = hierarchy(seed, Arc::new(|x, _| x[0] + 0.3 * x[1]));
        let r = CpuRenderer::new(&h, "density").unwrap();
        let optics = r.optics(&tf).unwrap();
        let camera = Camera::overview(h.geometry(), 40.0);
        for precision in SlicePrecision::ALL {
            let mut o = opts(0.5, precision);
            let (with, stats) = r.render_slices(&camera, 20, 16, &optics, &o, 3.0).unwrap();
            o.skip_empty = false;
            let (without, all) = r.render_slices(&camera, 20, 16, &optics, &o, 3.0).unwrap();
            assert_eq!(with, without, "seed {seed} {precision:?}");
            assert!(stats.samples <= all.samples);
            skipped += stats.skipped + (all.samples - stats.samples);
        }
    }
    assert!(skipped > 0, "something was invisible and skipped");
}

#[test]
fn images_do_not_depend_on_the_tile_schedule() {
    let h = hierarchy(7, wavy());
    let r = CpuRenderer::new(&h, "density").unwrap();
    let camera = Camera::overview(h.geometry(), 40.0);
    let optics = r.optics(&colormap(2.0)).unwrap();
    for precision in SlicePrecision::ALL {
        let o = RenderOptions {
            interpolation: Interpolation::Trilinear,
            ..opts(0.5, precision)
        };
        let render = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| r.render_slices(&camera, 37, 29, &optics, &o, 2.0).unwrap())
        };
        let (one, a) = render(1);
        let (four, b) = render(4);
        assert_eq!(one, four, "{precision:?}");
        assert_eq!(a.samples, b.samples);
    }
}

#[test]
fn bad_scales_and_options_are_typed_errors_and_fixed_exposures_are_the_scale() {
    let h = hierarchy(1, wavy());
    let r = CpuRenderer::new(&h, "density").unwrap();
    let camera = Camera::overview(h.geometry(), 40.0);
    let optics = r.optics(&colormap(2.0)).unwrap();
    let o = opts(0.5, SlicePrecision::F16);
    for scale in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        let e = r
            .render_slices(&camera, 8, 8, &optics, &o, scale)
            .unwrap_err();
        assert!(
            matches!(&e, Error::InvalidSetting { setting, .. } if setting.contains("scale")),
            "{scale}: {e}"
        );
    }
    let bad = RenderOptions { step: 0.0, ..o };
    let e = r
        .render_slices(&camera, 8, 8, &optics, &bad, 1.0)
        .unwrap_err();
    assert!(
        matches!(&e, Error::InvalidSetting { setting, .. } if setting.contains("step")),
        "{e}"
    );
    assert!(r.render_slices(&camera, 0, 8, &optics, &o, 1.0).is_err());
    let fixed = r
        .slice_scale(&camera, 40, 32, &optics, &o, Exposure::Fixed(2.5))
        .unwrap();
    assert_eq!(fixed, 2.5);
    // Auto: the auto exposure of an f32 slice render at a quarter of the size.
    let auto = r
        .slice_scale(&camera, 40, 32, &optics, &o, Exposure::Auto)
        .unwrap();
    let f32_opts = opts(0.5, SlicePrecision::F32);
    let (quarter, _) = r
        .render_slices(&camera, 10, 8, &optics, &f32_opts, 1.0)
        .unwrap();
    assert_eq!(auto, Exposure::Auto.resolve(&quarter));
    assert!(auto.is_finite() && auto > 0.0 && auto != 1.0, "{auto}");
    // A tiny image still gets a 1×1 render.
    let tiny = r
        .slice_scale(&camera, 3, 2, &optics, &o, Exposure::Auto)
        .unwrap();
    assert!(tiny.is_finite() && tiny > 0.0);
}
