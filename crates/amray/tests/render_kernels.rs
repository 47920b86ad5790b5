//! The CPU renderer's loops (ray packets: eight rays at a time, and one ray and one
//! sample at a time) give bit-identical images, and a renderer that keeps the
//! classification of its bricks across frames gives a fresh renderer's images whatever
//! it rendered before (so no frame sees another transfer function's invisible
//! macrocells). The loops are compared on every transfer function,
//! reconstruction, centering, camera (the eye outside or inside the domain), with and
//! without empty-space skipping and early termination.

#[path = "common/two_fields.rs"]
mod two_fields;
use two_fields::{cameras, hierarchy, transfer_functions};

use amray::camera::{Axis, Camera};
use amray::optics::{ColormapTf, Opacity, Scale, TransferFunction};
use amray::render::{CpuRenderer, Interpolation, Kernel, RenderOptions};
use amray::{Centering, Image};

#[test]
fn packet_and_scalar_loops_give_identical_images() {
    if !cfg!(target_arch = "x86_64") || !is_avx2() {
        eprintln!("no AVX2 on this CPU: both kernels are the scalar loop");
    }
    let mut compared = 0;
    for (seed, centering) in [
        (3, Centering::Cell),
        (4, Centering::Vertex),
        (5, Centering::Cell),
    ] {
        let h = hierarchy(seed, centering);
        let r = CpuRenderer::new(&h, "density").unwrap();
        let cameras = cameras(&h);
        for tf in transfer_functions() {
            let optics = r.optics(&tf).unwrap();
            for cam in &cameras {
                for interpolation in [Interpolation::Nearest, Interpolation::Trilinear] {
                    for (skip_empty, termination) in [(true, 0.99), (false, 1.0), (true, 0.5)] {
                        let opts = RenderOptions {
                            interpolation,
                            skip_empty,
                            termination,
                            step: 0.37,
                            ..RenderOptions::default()
                        };
                        let render = |kernel| {
                            let o = RenderOptions { kernel, ..opts };
                            r.render(cam, 29, 23, &optics, &o).unwrap()
                        };
                        let (scalar, stats) = render(Kernel::Scalar);
                        assert!(stats.samples > 0, "{stats:?}");
                        assert!(
                            scalar.radiance().iter().any(|p| p[0] > 0.0),
                            "an empty image compares nothing"
                        );
                        let bits = |v: &[[f32; 3]]| -> Vec<u32> {
                            v.iter().flatten().map(|x| x.to_bits()).collect()
                        };
                        let (packets, _) = render(Kernel::Rays);
                        let what = format!(
                            "seed {seed} {tf:?} {interpolation:?} \
                             skip {skip_empty} termination {termination}"
                        );
                        let (got, want) = (packets.radiance(), scalar.radiance());
                        assert_eq!(bits(got), bits(want), "{what}");
                        let (got, want) = (packets.transmittance(), scalar.transmittance());
                        assert_eq!(bits(got), bits(want), "{what}");
                        compared += 1;
                    }
                }
            }
        }
    }
    assert_eq!(compared, 3 * 3 * 3 * 2 * 3);
}

fn is_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    return false;
}

/// A colormap visible only over `[from, to]` of the range: two of them with disjoint
/// visible ranges each skip what the other draws.
fn visible_between(from: f64, to: f64) -> TransferFunction {
    TransferFunction::Colormap(ColormapTf {
        colormap: "viridis".into(),
        scale: Scale::Linear,
        range: None,
        opacity: Opacity::Linear {
            points: vec![
                [0.0, 0.0],
                [from, 0.0],
                [from + 0.01, 0.5],
                [to - 0.01, 0.5],
                [to, 0.0],
                [1.0, 0.0],
            ],
        },
        opacity_scale: 5.0,
    })
}

fn bits(img: &Image) -> Vec<u32> {
    let (r, t) = (img.radiance(), img.transmittance());
    r.iter().chain(t).flatten().map(|x| x.to_bits()).collect()
}

#[test]
fn alternating_transfer_functions_render_as_a_fresh_renderer_does() {
    let h = hierarchy(7, Centering::Cell);
    let kept = CpuRenderer::new(&h, "density").unwrap();
    let low = visible_between(0.0, 0.15);
    let high = visible_between(0.8, 1.0);
    let physical = transfer_functions()
        .pop()
        .expect("the physical model is last");
    let g = h.geometry();
    let cameras = [Camera::overview(g, 40.0), Camera::axis_view(Axis::Z, g)];
    let opts = RenderOptions::default();
    let mut images = Vec::new();
    for (tf, camera) in [
        (&low, &cameras[0]),
        (&high, &cameras[0]),
        (&low, &cameras[0]),
        (&low, &cameras[1]),
        (&physical, &cameras[1]),
        (&high, &cameras[1]),
        (&low, &cameras[0]),
    ] {
        let (img, stats) = kept
            .render(camera, 31, 27, &kept.optics(tf).unwrap(), &opts)
            .unwrap();
        let fresh = CpuRenderer::new(&h, "density").unwrap();
        let (want, want_stats) = fresh
            .render(camera, 31, 27, &fresh.optics(tf).unwrap(), &opts)
            .unwrap();
        assert_eq!(bits(&img), bits(&want), "{tf:?} {camera:?}");
        assert_eq!(
            (stats.samples, stats.skipped),
            (want_stats.samples, want_stats.skipped)
        );
        // What the same frame costs without skipping: more, where the classification
        // makes something invisible.
        let all = RenderOptions {
            skip_empty: false,
            ..opts
        };
        let (_, unskipped) = fresh
            .render(camera, 31, 27, &fresh.optics(tf).unwrap(), &all)
            .unwrap();
        images.push((bits(&img), stats.samples, unskipped.samples));
    }
    // The two colormaps draw different, non-empty images and each one's classification
    // makes something invisible (skipping takes fewer samples): invisible under one
    // what the other draws, so a stale classification would have changed the image.
    assert_ne!(images[0].0, images[1].0);
    for (image, skipping, all) in &images[..2] {
        assert!(
            0 < *skipping && skipping < all,
            "{skipping} samples of {all}"
        );
        assert!(image.iter().any(|&b| b != 0 && f32::from_bits(b) != 1.0));
    }
}
