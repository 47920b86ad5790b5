//! Image quality: the metrics on hand-made images, the converged reference (the ray
//! caster converges to it as the step shrinks), the level-boundary mask and the box
//! overlay.

use amray::camera::{Camera, Lens};
use amray::image::overlay::{Canvas, LEVEL_COLOURS, blocks_over, level_colour};
use amray::quality::{Mask, Reference, level_boundary_mask, psnr};
use amray::render::{CpuRenderer, RenderOptions, bench_view};
use amray::synth::{Preset, SynthOptions};
use amray::{Image, ToneMap};

fn flat(w: u32, h: u32, v: [f32; 3]) -> Image {
    let n = (w * h) as usize;
    Image::from_parts(w, h, vec![v; n], vec![[0.0; 3]; n])
}

/// Linear 8-bit output: radiance k/255 tone-maps to k exactly.
fn linear_tone() -> ToneMap {
    ToneMap {
        exposure: 1.0,
        background: [0.0; 3],
        srgb: false,
    }
}

#[test]
fn equal_images_have_infinite_psnr_and_zero_rmse() {
    let a = flat(4, 3, [0.2, 0.5, 0.1]);
    let m = Reference::new(&a, linear_tone()).compare(&a, None).unwrap();
    assert_eq!(m.linear.rmse, 0.0);
    assert_eq!(m.rgb8.rmse, 0.0);
    assert!(m.linear.psnr.is_infinite() && m.linear.psnr > 0.0);
    assert!(m.rgb8.psnr.is_infinite());
    assert_eq!(m.pixels, 12);
}

#[test]
fn a_constant_offset_has_that_rmse() {
    let reference = flat(5, 2, [10.0 / 255.0, 20.0 / 255.0, 40.0 / 255.0]);
    let shifted = flat(5, 2, [13.0 / 255.0, 23.0 / 255.0, 43.0 / 255.0]);
    let r = Reference::new(&reference, linear_tone());
    assert!((r.peak() - 40.0 / 255.0).abs() < 1e-7);
    let m = r.compare(&shifted, None).unwrap();
    assert!((m.linear.rmse - 3.0 / 255.0).abs() < 1e-7, "{m:?}");
    assert!((m.rgb8.rmse - 3.0).abs() < 1e-12, "{m:?}");
    // 20 log10(peak / rmse) with the reference's peak 40/255 and 255 for 8-bit.
    assert!((m.linear.psnr - 20.0 * (40.0f64 / 3.0).log10()).abs() < 1e-4);
    assert!((m.rgb8.psnr - 20.0 * 85.0f64.log10()).abs() < 1e-9);
    assert!((psnr(1.0, 0.1) - 20.0).abs() < 1e-12);
}

#[test]
fn a_mask_restricts_the_pixels_compared() {
    let reference = flat(4, 1, [0.0; 3]);
    let mut radiance = vec![[0.0; 3]; 4];
    radiance[1] = [0.5; 3];
    let other = Image::from_parts(4, 1, radiance, vec![[1.0; 3]; 4]);
    let r = Reference::new(&reference, linear_tone());
    let mask = |bits: [bool; 4]| Mask::from_pixels(4, 1, bits.to_vec()).unwrap();
    let whole = r.compare(&other, None).unwrap();
    let hit = r
        .compare(&other, Some(&mask([false, true, false, false])))
        .unwrap();
    let miss = r
        .compare(&other, Some(&mask([true, false, true, true])))
        .unwrap();
    let none = r.compare(&other, Some(&mask([false; 4]))).unwrap();
    assert!((whole.linear.rmse - 0.25).abs() < 1e-12, "{whole:?}");
    assert!((hit.linear.rmse - 0.5).abs() < 1e-12);
    assert_eq!((hit.pixels, miss.pixels, none.pixels), (1, 3, 0));
    assert_eq!(miss.linear.rmse, 0.0);
    assert!(none.linear.rmse.is_nan() && none.linear.psnr.is_nan());
    // Mismatched sizes are errors, not panics.
    assert!(r.compare(&flat(2, 2, [0.0; 3]), None).is_err());
    let wrong = Mask::from_pixels(2, 2, vec![true; 4]).unwrap();
    assert!(r.compare(&other, Some(&wrong)).is_err());
    assert!(Mask::from_pixels(2, 2, vec![true; 3]).is_none());
}

fn data1() -> (CpuRenderer, Camera) {
    let h = Preset::from_name("data1")
        .unwrap()
        .generate(&SynthOptions::default())
        .unwrap();
    let camera = bench_view::camera(h.geometry());
    (CpuRenderer::new(&h, "density").unwrap(), camera)
}

const W: u32 = 64;
const H: u32 = 48;

#[test]
fn the_ray_caster_converges_to_the_reference() {
    let (r, camera) = data1();
    for tf in [bench_view::colormap_tf(), bench_view::physical_tf()] {
        let optics = r.optics(&tf).unwrap();
        let base = RenderOptions::default();
        let (reference, stats) = r.render_reference(&camera, W, H, &optics, &base).unwrap();
        assert!(stats.samples > 0);
        let scorer = Reference::new(&reference, ToneMap::default());
        let rmse = |step: f64| {
            let opts = RenderOptions {
                step,
                termination: 1.0,
                ..base
            };
            let (image, _) = r.render(&camera, W, H, &optics, &opts).unwrap();
            (
                scorer.compare(&image, None).unwrap().linear.rmse,
                image.radiance_error(&reference),
            )
        };
        // At the reference's own step, only f32 accumulation and reconstruction differ.
        let (fine, fine_max) = rmse(0.05);
        eprintln!(
            "{}: step 0.05 rmse {fine:e} max rel {fine_max:e} peak {:e}",
            tf.name(),
            scorer.peak()
        );
        assert!(fine_max < 1e-4, "{}: {fine_max}", tf.name());
        // The midpoint rule's error falls about fourfold per halving; at least twofold.
        let errors: Vec<f64> = [0.25, 0.5, 1.0, 2.0].map(|s| rmse(s).0).to_vec();
        eprintln!("{}: {errors:?}", tf.name());
        assert!(
            fine < errors[0] / 4.0,
            "{}: {fine} vs {errors:?}",
            tf.name()
        );
        for pair in errors.windows(2) {
            assert!(pair[1] > 2.0 * pair[0], "{}: {errors:?}", tf.name());
        }
    }
}

#[test]
fn the_level_boundary_mask_is_some_pixels_not_all() {
    let (r, camera) = data1();
    let optics = r.optics(&bench_view::colormap_tf()).unwrap();
    let mask = level_boundary_mask(&r, &camera, W, H, &optics).unwrap();
    let n = mask.count();
    eprintln!("mask {n} of {}", W * H);
    assert!(n > 0 && n < u64::from(W * H), "{n}");
    // Pixels that miss the domain cannot cross a boundary: the corners of the bench
    // view see past the domain (transmittance 1 there).
    let (image, _) = r
        .render(&camera, W, H, &optics, &RenderOptions::default())
        .unwrap();
    for (m, t) in mask.pixels().iter().zip(image.transmittance()) {
        assert!(
            !(*m && t[0] == 1.0),
            "a pixel that saw nothing is in the mask"
        );
    }
    // Optics that show nothing leave no boundary visible.
    let invisible = amray::TransferFunction::Colormap(amray::ColormapTf {
        opacity: amray::Opacity::Linear {
            points: vec![[0.0, 0.0], [1.0, 0.0]],
        },
        ..amray::ColormapTf::default()
    });
    let none = r.optics(&invisible).unwrap();
    assert_eq!(
        level_boundary_mask(&r, &camera, W, H, &none)
            .unwrap()
            .count(),
        0
    );
}

#[test]
fn box_edges_land_where_the_camera_projects_them() {
    let camera = Camera {
        position: [0.5, 0.5, 5.0],
        look_at: [0.5, 0.5, 0.5],
        up: [0.0, 1.0, 0.0],
        lens: Lens::Orthographic { width: 1.0 },
    };
    let frame = camera.frame(100, 100).unwrap();
    let mut rgb = vec![0u8; 3 * 100 * 100];
    let colour = level_colour(2);
    Canvas::new(&mut rgb, 100, 100).unwrap().draw_box(
        &frame,
        [0.25, 0.25, 0.25],
        [0.75, 0.75, 0.75],
        colour,
    );
    let at = |x: usize, y: usize| {
        [
            rgb[3 * (y * 100 + x)],
            rgb[3 * (y * 100 + x) + 1],
            rgb[3 * (y * 100 + x) + 2],
        ]
    };
    // x = 0.25 is pixel column 25; y = 0.75 (up) is row 25.
    assert_eq!(at(25, 50), colour);
    assert_eq!(at(75, 50), colour);
    assert_eq!(at(50, 25), colour);
    assert_eq!(at(50, 75), colour);
    assert_eq!(at(50, 50), [0; 3]);
    assert_eq!(at(10, 10), [0; 3]);
    let lit = rgb.chunks(3).filter(|p| p != &[0, 0, 0]).count();
    assert!((190..=210).contains(&lit), "{lit}");
    // A box around a perspective eye: edges behind it are cut, nothing panics, and
    // the parts in front are drawn.
    let eye = Camera {
        lens: Lens::Perspective { fov_y: 60.0 },
        ..camera
    };
    let frame = eye.frame(100, 100).unwrap();
    let mut rgb = vec![0u8; 3 * 100 * 100];
    Canvas::new(&mut rgb, 100, 100)
        .unwrap()
        .draw_box(&frame, [-1.0; 3], [2.0, 2.0, 6.0], colour);
    assert!(rgb.chunks(3).any(|p| p == colour));
}

#[test]
fn block_outlines_are_coloured_by_level() {
    let (r, camera) = data1();
    let optics = r.optics(&bench_view::colormap_tf()).unwrap();
    let (image, _) = r
        .render(&camera, W, H, &optics, &RenderOptions::default())
        .unwrap();
    let rgb = blocks_over(&image, &ToneMap::default(), &camera, r.partition()).unwrap();
    assert_eq!(rgb.len(), 3 * (W * H) as usize);
    let levels = r
        .partition()
        .blocks()
        .iter()
        .map(|b| b.level)
        .max()
        .unwrap() as usize
        + 1;
    let seen = LEVEL_COLOURS[..levels]
        .iter()
        .filter(|c| rgb.chunks(3).any(|p| p == &c[..]))
        .count();
    assert!(seen >= 2, "{seen} of {levels} levels' colours drawn");
}
