//! Out of core (docs/design.md §10.1): a renderer under a memory budget, drawing region
//! by region with bricks made on demand, gives the in-core image bit for bit, on every
//! transfer function, centering, camera (the eye outside or inside the domain) and
//! loop, with and without skipping and early termination; its cache stays under the
//! budget; and a share draws one region's partial image, which composited in the view's
//! order is the whole image up to compositing's rounding.

#[path = "common/two_fields.rs"]
mod two_fields;
use two_fields::{cameras, hierarchy, transfer_functions};

use std::sync::Arc;

use amray::camera::{Camera, Lens};
use amray::integrator::RayState;
use amray::partition::Partition;
use amray::render::{
    CpuRenderer, Interpolation, Kernel, MemoryBudget, Regions, RenderOptions, Residency, Share,
    block_costs, ray_costs,
};
use amray::{Centering, Hierarchy, Image};

/// A budget of a third of the field's bricks: many regions, and an LRU that
/// must evict.
fn small_budget(h: &Hierarchy) -> MemoryBudget {
    let part = Partition::build(h);
    let bytes: u64 = block_costs(h, &part).iter().sum::<u64>() * 4;
    MemoryBudget::unchecked(bytes / 3)
}

fn assert_same(a: &Image, b: &Image, what: &str) {
    assert_eq!(a.radiance(), b.radiance(), "{what}: radiance");
    assert_eq!(
        a.transmittance(),
        b.transmittance(),
        "{what}: transmittance"
    );
}

#[test]
fn a_budgeted_renderer_gives_the_in_core_image_bit_for_bit() {
    let mut compared = 0;
    for (seed, centering) in [
        (3, Centering::Cell),
        (4, Centering::Vertex),
        (7, Centering::Cell),
    ] {
        let h = hierarchy(seed, centering);
        let in_core = CpuRenderer::new(&h, "density").unwrap();
        let budget = small_budget(&h);
        let out = CpuRenderer::with_residency(
            &h,
            "density",
            Residency {
                memory_budget: Some(budget),
                share: None,
            },
        )
        .unwrap();
        assert!(out.is_out_of_core());
        let part = in_core.partition();
        let regions = Regions::at_most(
            part,
            &block_costs(&h, part)
                .iter()
                .map(|c| c * 4)
                .collect::<Vec<_>>(),
            budget.get() / 4,
        );
        assert!(
            regions.len() > 1,
            "seed {seed}: one region only ({} bytes)",
            budget.get()
        );
        for tf in transfer_functions() {
            let a = in_core.optics(&tf).unwrap();
            let b = out.optics(&tf).unwrap();
            assert_eq!(a, b, "seed {seed}: the same optics (the same data range)");
            for camera in cameras(&h) {
                for (kernel, interpolation, skip_empty, termination) in [
                    (Kernel::Rays, Interpolation::Trilinear, true, 0.99),
                    (Kernel::Scalar, Interpolation::Trilinear, false, 1.0),
                    (Kernel::Rays, Interpolation::Nearest, true, 0.6),
                ] {
                    let opts = RenderOptions {
                        kernel,
                        interpolation,
                        skip_empty,
                        termination,
                        step: 0.7,
                        ..RenderOptions::default()
                    };
                    let (x, _) = in_core.render(&camera, 37, 29, &a, &opts).unwrap();
                    let (y, _) = out.render(&camera, 37, 29, &b, &opts).unwrap();
                    assert_same(
                        &x,
                        &y,
                        &format!("seed {seed}, {tf:?}, {camera:?}, {opts:?}"),
                    );
                    compared += 1;
                }
            }
        }
        let stats = out.residency_stats().unwrap();
        let worst = working_sets(&h, part, &regions).into_iter().max().unwrap();
        assert!(
            stats.peak_resident <= budget.get().max(worst),
            "{stats:?}, {worst}"
        );
        assert!(stats.bytes_read > 0);
    }
    assert_eq!(compared, 3 * 3 * 3 * 3);
}

#[test]
fn shares_composited_in_view_order_give_the_whole_image() {
    let h = hierarchy(5, Centering::Cell);
    let whole = CpuRenderer::new(&h, "density").unwrap();
    let part = whole.partition();
    let costs = ray_costs(part);
    let range = whole_range(&h);
    let tf = &transfer_functions()[1];
    let optics = whole.optics(tf).unwrap();
    // Early termination off: a share does not know what is in front of it.
    let opts = RenderOptions {
        termination: 1.0,
        ..RenderOptions::default()
    };
    for camera in cameras(&h) {
        let (reference, _) = whole.render(&camera, 41, 33, &optics, &opts).unwrap();
        for (ranks, per_rank) in [(1, 1), (2, 1), (3, 2), (4, 3)] {
            let (regions, owned) = Regions::assign(part, &costs, ranks, per_rank).unwrap();
            let n = regions.len();
            assert_eq!(owned.len(), ranks);
            assert!(owned.iter().all(|o| !o.is_empty()));
            let mut partials: Vec<Option<Image>> = vec![None; n];
            for own in owned {
                let r = CpuRenderer::with_residency(
                    &h,
                    "density",
                    Residency {
                        memory_budget: None,
                        share: Some(Share {
                            regions: regions.clone(),
                            owned: own.clone(),
                            range: Arc::new(move |_| Ok(range)),
                        }),
                    },
                )
                .unwrap();
                let o = r.optics(tf).unwrap();
                assert_eq!(o, optics);
                let (images, _) = r
                    .render_partials(&camera, 41, 33, &o, &opts, &|_, _| {})
                    .unwrap();
                assert_eq!(images.iter().map(|i| i.0).collect::<Vec<_>>(), own);
                for (region, image) in images {
                    partials[region] = Some(image);
                }
            }
            let partials: Vec<Image> = partials.into_iter().map(Option::unwrap).collect();
            let frame = camera.frame(41, 33).unwrap();
            let order = regions.order(part, &frame);
            let max = reference
                .radiance()
                .iter()
                .flatten()
                .fold(0f32, |m, &v| m.max(v));
            for p in 0..reference.radiance().len() {
                let mut acc = RayState::default();
                for &r in &order {
                    let s = RayState {
                        radiance: partials[r].radiance()[p],
                        transmittance: partials[r].transmittance()[p],
                    };
                    acc = acc.over(&s);
                }
                for c in 0..3 {
                    let d = (acc.radiance[c] - reference.radiance()[p][c]).abs();
                    assert!(d <= 1e-6 * max, "{n} regions, pixel {p}: {d} of {max}");
                    let t = (acc.transmittance[c] - reference.transmittance()[p][c]).abs();
                    assert!(t <= 1e-6, "{n} regions, pixel {p}: transmittance {t}");
                }
            }
        }
    }
}

/// Per region: the bytes of its bricks (one field) and of every patch they are made
/// from, which the cache must hold at once however small the budget.
fn working_sets(h: &Hierarchy, part: &Partition, regions: &Regions) -> Vec<u64> {
    let index = amray::brick::LevelData::indexes(h);
    let costs = block_costs(h, part);
    (0..regions.len())
        .map(|r| {
            let mut patches = std::collections::HashSet::new();
            for &b in regions.blocks(r) {
                patches.extend(amray::brick::LevelData::needed(
                    h,
                    &index,
                    &part.blocks()[b as usize],
                    1,
                ));
            }
            let patch_bytes: u64 = patches
                .iter()
                .map(|&(l, p)| {
                    4 * h
                        .centering()
                        .num_samples(&h.levels()[l].patches()[p].bx)
                        .unwrap()
                })
                .sum();
            regions
                .blocks(r)
                .iter()
                .map(|&b| 4 * costs[b as usize])
                .sum::<u64>()
                + patch_bytes
        })
        .collect()
}

/// The data range of `h`'s density over every patch, as an all-reduce would give it.
fn whole_range(h: &Hierarchy) -> [f64; 2] {
    let r = CpuRenderer::new(h, "density").unwrap();
    let b = r
        .field_bricks(0, amray::optics::ValueSpace::Linear)
        .unwrap();
    b.data_range()
}

/// An eye exactly on a split plane (the domain's centre, say): each ray stays on the side
/// its direction takes it to, so the image is continuous in the eye's position, and the
/// region-by-region image is still the whole-tree one bit for bit.
#[test]
fn an_eye_on_a_split_plane_sees_what_an_eye_beside_it_sees() {
    use amray::partition::Node;
    let h = hierarchy(3, Centering::Cell);
    let in_core = CpuRenderer::new(&h, "density").unwrap();
    let part = in_core.partition();
    let Node::Split { axis, plane, .. } = part.nodes()[part.root() as usize] else {
        panic!("one block only");
    };
    let g = h.geometry();
    let mut position = [0, 1, 2].map(|a| 0.5 * (g.prob_lo[a] + g.prob_hi[a]) + 0.013 * a as f64);
    position[axis as usize] = plane;
    let camera = |position: [f64; 3]| Camera {
        position,
        look_at: g.prob_hi,
        up: [0.0, 0.0, 1.0],
        lens: Lens::Perspective { fov_y: 80.0 },
    };
    let mut beside = position;
    beside[axis as usize] += 1e-9 * (g.prob_hi[axis as usize] - g.prob_lo[axis as usize]);
    let out = CpuRenderer::with_residency(
        &h,
        "density",
        Residency {
            memory_budget: Some(small_budget(&h)),
            share: None,
        },
    )
    .unwrap();
    let tf = &transfer_functions()[1];
    let (a, b) = (in_core.optics(tf).unwrap(), out.optics(tf).unwrap());
    for kernel in [Kernel::Rays, Kernel::Scalar] {
        let opts = RenderOptions {
            kernel,
            ..RenderOptions::default()
        };
        let (on, _) = in_core
            .render(&camera(position), 40, 30, &a, &opts)
            .unwrap();
        let (near, _) = in_core.render(&camera(beside), 40, 30, &a, &opts).unwrap();
        let err = on.radiance_error(&near);
        assert!(
            err < 1e-3,
            "{kernel:?}: on the plane and beside it differ by {err}"
        );
        let (budgeted, _) = out.render(&camera(position), 40, 30, &b, &opts).unwrap();
        assert_same(
            &on,
            &budgeted,
            &format!("{kernel:?}, eye on the root's plane"),
        );
    }
}
