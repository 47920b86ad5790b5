//! The GPU renderer under a device budget (`GpuOptions::device_budget`): a frame drawn
//! region by region through a brick pool of a quarter of the bricks (several regions,
//! evictions) gives the unbudgeted GPU image bit for bit, for projection, a log
//! colormap and the physical model, perspective and orthographic, the eye inside the
//! domain too, with and without skipping; it agrees with the CPU within the bound of
//! `tests/gpu_matches_cpu.rs`; the brick memory it holds never exceeds the budget; a
//! host renderer out of core works under a device budget (its pool over several
//! bindings) and is refused without one;
//! and a budget smaller than a brick is a typed error naming it.
//!
//! Runs on whatever adapter exists (Mesa lavapipe in CI). Without one the tests print a
//! note and pass, unless `AMRAY_REQUIRE_GPU=1`, where a missing adapter fails them.

use amray::camera::{Axis, Camera};
use amray::partition::Partition;
use amray::render::{CpuRenderer, MemoryBudget, RenderOptions, Residency, block_costs};
use amray::synth::{Preset, SynthOptions};
use amray::{Hierarchy, Image};
use amray_gpu::{Error, GpuContext, GpuOptions, GpuRenderer};

mod common;
use common::{context, errors, tfs};

const SIZE: u32 = 72;
/// The CPU–GPU bound of `tests/gpu_matches_cpu.rs` (f32 bricks).
const TOLERANCE: f32 = 1e-3;

fn data1() -> Hierarchy {
    Preset::Data1.generate(&SynthOptions::default()).unwrap()
}

/// Bytes of the field's f32 bricks (one field).
fn brick_bytes(h: &Hierarchy) -> u64 {
    let part = Partition::build(h);
    block_costs(h, &part).iter().sum::<u64>() * 4
}

/// A renderer under a device budget of `bytes`, its bindings at most `binding` bytes.
fn budgeted(
    ctx: GpuContext,
    cpu: CpuRenderer,
    bytes: u64,
    binding: Option<u64>,
) -> amray_gpu::Result<GpuRenderer> {
    let options = GpuOptions {
        device_budget: Some(bytes),
        max_binding_bytes: binding,
        ..GpuOptions::default()
    };
    GpuRenderer::with_options(ctx, cpu, options)
}

fn cameras(h: &Hierarchy) -> Vec<(&'static str, Camera, u32)> {
    let g = h.geometry();
    // The eye in the domain, a third of the way along its diagonal, looking at its
    // far corner: regions behind the eye are drawn by no pass.
    let along = |f: f64| [0, 1, 2].map(|a| g.prob_lo[a] + f * (g.prob_hi[a] - g.prob_lo[a]));
    let mut inside = Camera::overview(g, 70.0);
    inside.position = along(0.3);
    inside.look_at = along(1.0);
    vec![
        (
            "ortho-y",
            Camera::axis_view(Axis::Y, g),
            Camera::axis_view_height(Axis::Y, g, SIZE),
        ),
        ("perspective", Camera::overview(g, 40.0), SIZE),
        ("inside", inside, SIZE),
    ]
}

fn option_sets() -> [RenderOptions; 2] {
    [
        RenderOptions::default(),
        RenderOptions {
            skip_empty: false,
            termination: 0.9,
            ..RenderOptions::default()
        },
    ]
}

/// Equal, bit for bit.
fn assert_same(a: &Image, b: &Image, what: &str) {
    let planes = |i: &Image| (i.radiance().to_vec(), i.transmittance().to_vec());
    assert!(planes(a) == planes(b), "{what}: the images differ");
}

#[test]
fn a_budgeted_frame_is_the_unbudgeted_image_bit_for_bit() {
    let h = data1();
    let (Some(a), Some(b)) = (context(), context()) else {
        return;
    };
    let budget = brick_bytes(&h) / 4;
    let mut full = GpuRenderer::with_context(a, CpuRenderer::new(&h, "density").unwrap()).unwrap();
    let mut pooled = budgeted(b, CpuRenderer::new(&h, "density").unwrap(), budget, None).unwrap();
    assert_eq!(pooled.device_budget(), Some(budget));
    assert!(full.budget_frame().is_none());
    let (mut evictions, mut most_regions) = (0, 0);
    for (tf_name, tf) in tfs() {
        let optics = full.optics(&tf).unwrap();
        for (cam_name, camera, height) in cameras(&h) {
            for opts in option_sets() {
                let what = format!("{tf_name} {cam_name} skip {}", opts.skip_empty);
                let (x, xs) = full.render(&camera, SIZE, height, &optics, &opts).unwrap();
                let (y, ys) = pooled
                    .render(&camera, SIZE, height, &optics, &opts)
                    .unwrap();
                let frame = pooled.budget_frame().unwrap();
                eprintln!("{what}: {frame:?}");
                assert!(x.radiance().iter().any(|p| p[0] > 0.0), "{what}: black");
                assert_same(&x, &y, &what);
                assert_eq!(xs.samples, ys.samples, "{what}: samples");
                assert!(frame.uploaded_bytes <= frame.needed_bytes, "{what}");
                evictions += frame.evictions;
                most_regions = most_regions.max(frame.regions);
                // The CPU's image within the CPU-GPU bound.
                let (c, _) = full
                    .cpu()
                    .render(&camera, SIZE, height, &optics, &opts)
                    .unwrap();
                let (rad, tr) = errors(&y, &c);
                assert!(rad <= TOLERANCE && tr <= TOLERANCE, "{what}: {rad} {tr}");
                let held = pooled.uploads().peak_brick_gpu_bytes;
                assert!(held > 0 && held <= budget, "{what}: {held} of {budget}");
            }
        }
    }
    assert!(most_regions > 2, "one or two regions only ({most_regions})");
    assert!(evictions > 0, "the pool never evicted");
}

#[test]
fn an_out_of_core_host_needs_a_device_budget_and_works_under_one() {
    let h = data1();
    let (Some(a), Some(b), Some(c)) = (context(), context(), context()) else {
        return;
    };
    let bytes = brick_bytes(&h);
    let out_of_core = || {
        let residency = Residency {
            memory_budget: Some(MemoryBudget::unchecked(bytes / 3)),
            share: None,
        };
        CpuRenderer::with_residency(&h, "density", residency).unwrap()
    };
    match GpuRenderer::with_context(a, out_of_core()) {
        Err(e @ Error::NeedsDeviceBudget { memory_budget }) => {
            assert_eq!(memory_budget, bytes / 3);
            assert!(e.to_string().contains("device budget"), "{e}");
        }
        other => panic!("expected NeedsDeviceBudget, got {other:?}"),
    }
    let mut full = GpuRenderer::with_context(b, CpuRenderer::new(&h, "density").unwrap()).unwrap();
    // The pool over three bindings, as a budget beyond one binding's size is.
    let mut pooled = budgeted(c, out_of_core(), bytes / 4, Some(bytes / 10)).unwrap();
    assert_eq!(pooled.binding_count(), 3);
    for (tf_name, tf) in tfs() {
        let optics = full.optics(&tf).unwrap();
        assert_eq!(
            optics,
            pooled.optics(&tf).unwrap(),
            "{tf_name}: the same optics"
        );
        for (cam_name, camera, height) in cameras(&h) {
            let opts = RenderOptions::default();
            let (x, _) = full.render(&camera, SIZE, height, &optics, &opts).unwrap();
            let (y, _) = pooled
                .render(&camera, SIZE, height, &optics, &opts)
                .unwrap();
            assert_same(&x, &y, &format!("out of core, {tf_name} {cam_name}"));
        }
    }
    let held = pooled.uploads().peak_brick_gpu_bytes;
    assert!(held <= bytes / 4, "{held} of {}", bytes / 4);
}

#[test]
fn a_budget_below_one_brick_is_a_typed_error_naming_it() {
    let h = data1();
    let Some(ctx) = context() else { return };
    match budgeted(ctx, CpuRenderer::new(&h, "density").unwrap(), 4096, None) {
        Err(e @ Error::DeviceBudget { budget, need, .. }) => {
            assert_eq!(budget, 4096);
            assert!(need > budget, "{need}");
            assert!(e.to_string().contains("4096 bytes"), "{e}");
        }
        other => panic!("expected DeviceBudget, got {other:?}"),
    }
}
