//! The level cap (docs/design.md §7.2): the error measure against values computed by
//! hand, and pruned hierarchies that stay valid, keep what they must, and render as a
//! hierarchy built without the removed patches does.

use std::sync::Arc;

use amray::camera::{Camera, Lens};
use amray::hierarchy::{Geometry, HierarchyDesc};
use amray::optics::{ColormapTf, Opacity, Scale, TransferFunction};
use amray::render::level_cap::{self, Cap, Mapping, PatchErrors};
use amray::render::{CpuRenderer, RenderOptions};
use amray::testing::{AnalyticFn, analytic_hierarchy, random_desc};
use amray::{Centering, Hierarchy, IBox, Image, ValueSpace};

/// Two levels over the unit cube: level 0 of `n`³ cells, ratio 2, level 1 `patches`
/// (in level-1 cells).
fn two_levels(n: i64, patches: Vec<IBox>) -> HierarchyDesc {
    HierarchyDesc {
        origin: "test".into(),
        geometry: Geometry {
            prob_lo: [0.0; 3],
            prob_hi: [1.0; 3],
            domain: IBox::new([0; 3], [n; 3]),
        },
        ratios: vec![[2; 3]],
        patches: vec![vec![IBox::new([0; 3], [n; 3])], patches],
        fields: vec!["f".into()],
        centering: Centering::Cell,
        time: 0.0,
    }
}

fn colormap() -> TransferFunction {
    TransferFunction::Colormap(ColormapTf {
        colormap: "viridis".into(),
        scale: Scale::Linear,
        range: None,
        opacity: Opacity::Linear {
            points: vec![[0.0, 0.1], [1.0, 1.0]],
        },
        opacity_scale: 4.0,
    })
}

fn render(h: &Hierarchy) -> Image {
    let r = CpuRenderer::new(h, "f").unwrap();
    let optics = r.optics(&colormap()).unwrap();
    let camera = Camera {
        position: [2.1, -1.3, 1.7],
        look_at: h.geometry().prob_lo.map(|v| v + 0.5),
        up: [0.0, 0.0, 1.0],
        lens: Lens::Perspective { fov_y: 40.0 },
    };
    r.render(&camera, 48, 40, &optics, &RenderOptions::default())
        .unwrap()
        .0
}

fn random(seed: u64) -> Hierarchy {
    let mut d = random_desc(seed, 4, Centering::Cell);
    d.fields = vec!["f".into()];
    let f: AnalyticFn = Arc::new(|x, _| 1.5 + (3.0 * x[0]).sin() * (2.0 * x[1] + x[2]).cos());
    analytic_hierarchy(d, vec![f]).unwrap()
}

fn errors(h: &Hierarchy) -> PatchErrors {
    let s = h.field_stats(0).unwrap();
    PatchErrors::measure(h, 0, &Mapping::new(ValueSpace::Linear, [s.min, s.max])).unwrap()
}

#[test]
fn the_error_of_a_quadratic_is_the_linear_interpolation_error() {
    // f = x²: between coarse centres h = 1/4 apart, every fine centre sits at a quarter
    // or three quarters of the way, where linear interpolation is off by
    // φ(1 − φ) h² = 3/16 · 1/16 (a fine patch away from the boundary, so the stencil is
    // never clamped). With t = f on [0, 1] that is e.
    let d = two_levels(4, vec![IBox::new([2; 3], [6; 3])]);
    let h = analytic_hierarchy(d, vec![Arc::new(|x, _| x[0] * x[0])]).unwrap();
    let e = PatchErrors::measure(&h, 0, &Mapping::new(ValueSpace::Linear, [0.0, 1.0])).unwrap();
    assert_eq!(e.errors[0], vec![0.0]);
    let expected = 3.0 / 16.0 / 16.0;
    assert!((e.errors[1][0] - expected).abs() < 1e-6, "{:?}", e.errors);
    // Halving the range doubles t, so the error; values past the range clamp.
    let half = PatchErrors::measure(&h, 0, &Mapping::new(ValueSpace::Linear, [0.0, 0.5])).unwrap();
    assert!(
        (half.errors[1][0] - 2.0 * expected).abs() < 2e-6,
        "{:?}",
        half.errors
    );
}

#[test]
fn a_linear_patch_is_pruned_and_a_bump_is_kept() {
    let d = two_levels(
        16,
        vec![IBox::new([4; 3], [12; 3]), IBox::new([18; 3], [26; 3])],
    );
    // Linear everywhere (trilinear reconstruction is exact) but for a bump inside the
    // second patch, whose coarse cells lie wholly inside that patch.
    let bump = |x: [f64; 3]| {
        let r2: f64 = x.iter().map(|v| (v - 0.6875).powi(2)).sum();
        (1.0 - r2 / 0.0025).max(0.0)
    };
    let f: AnalyticFn = Arc::new(move |x, _| 1.0 + x[0] + 2.0 * x[1] + 3.0 * x[2] + bump(x));
    let h = analytic_hierarchy(d, vec![f]).unwrap();
    let e = errors(&h);
    assert!(e.errors[1][0] < 1e-6, "{:?}", e.errors);
    assert!(e.errors[1][1] > 1e-2, "{:?}", e.errors);
    let tolerance = Some((&e, 1e-6));
    let pruned = level_cap::prune(
        &h,
        Cap {
            max_level: None,
            tolerance,
        },
    )
    .unwrap();
    assert_eq!(pruned.levels().len(), 2);
    assert_eq!(
        pruned.levels()[1].patches()[0].bx,
        IBox::new([18; 3], [26; 3])
    );
    // The kept patch reads the original's second patch through the index map.
    assert_eq!(
        pruned.read_field(1, 0, "f").unwrap(),
        h.read_field(1, 1, "f").unwrap()
    );
}

#[test]
fn tolerance_zero_keeps_everything_and_renders_the_same_image() {
    for seed in 0..6 {
        let h = random(seed);
        let e = errors(&h);
        let cap = Cap {
            max_level: None,
            tolerance: Some((&e, 0.0)),
        };
        let same = level_cap::prune(&h, cap).unwrap();
        assert_eq!(same.num_patches(), h.num_patches());
        assert!(render(&same) == render(&h), "seed {seed}");
        let none = level_cap::for_max_level(&h, None).unwrap();
        assert!(render(&none) == render(&h), "seed {seed}");
    }
}

#[test]
fn a_huge_tolerance_leaves_level_zero() {
    for seed in 0..6 {
        let h = random(seed);
        let e = errors(&h);
        let cap = Cap {
            max_level: None,
            tolerance: Some((&e, 2.0)),
        };
        let coarse = level_cap::prune(&h, cap).unwrap();
        assert_eq!(coarse.levels().len(), 1);
        assert_eq!(coarse.levels()[0].patches(), h.levels()[0].patches());
    }
}

#[test]
fn pruned_hierarchies_keep_exactly_the_patches_above_the_tolerance_with_their_parents() {
    let mut pruned_some = false;
    for seed in 0..40 {
        let h = random(seed);
        let e = errors(&h);
        for tol in [1e-3, 1e-2, 5e-2, 0.2] {
            let cap = Cap {
                max_level: None,
                tolerance: Some((&e, tol)),
            };
            // Made by `Hierarchy::new`: it is valid, or this fails.
            let p = level_cap::prune(&h, cap).unwrap();
            pruned_some |= p.num_patches() < h.num_patches();
            for (l, lev) in h.levels().iter().enumerate().skip(1) {
                for (i, patch) in lev.patches().iter().enumerate() {
                    let kept = p
                        .levels()
                        .get(l)
                        .is_some_and(|pl| pl.patches().contains(patch));
                    let parent_kept = p.levels().get(l - 1).is_some_and(|pl| {
                        let r = h.levels()[l - 1].ratio_to_next().unwrap();
                        let under = patch.bx.coarsen(r);
                        pl.patches().iter().any(|q| q.bx.contains_box(&under))
                    });
                    assert_eq!(kept, e.errors[l][i] >= tol && parent_kept, "seed {seed}");
                }
            }
        }
    }
    assert!(pruned_some, "no case removed anything");
}

#[test]
fn a_max_level_render_equals_a_render_of_the_hierarchy_truncated_by_hand() {
    let (mut compared, mut differs) = (0, 0);
    for seed in 0..30 {
        let mut d = random_desc(seed, 4, Centering::Cell);
        if d.patches.len() < 3 {
            continue;
        }
        d.fields = vec!["f".into()];
        let f: AnalyticFn = Arc::new(|x, l| 1.0 + x[0] * x[1] + 0.1 * l as f64);
        let h = analytic_hierarchy(d.clone(), vec![f.clone()]).unwrap();
        d.patches.truncate(2);
        d.ratios.truncate(1);
        let by_hand = analytic_hierarchy(d, vec![f]).unwrap();
        let capped = level_cap::for_max_level(&h, Some(1)).unwrap();
        assert_eq!(capped.levels().len(), 2);
        assert!(render(&capped) == render(&by_hand), "seed {seed}");
        differs += usize::from(render(&capped) != render(&h));
        compared += 1;
    }
    assert!(
        compared > 3,
        "{compared} hierarchies of three or more levels"
    );
    assert!(
        differs > 0,
        "the cap changed no image: the test sees nothing"
    );
}

#[test]
fn max_level_is_a_render_key_left_out_of_scenes_by_default() {
    let h = random(3);
    let mut scene = amray::Scene::for_dataset(&h, amray::DataSource::synth("data1", None));
    assert_eq!(scene.render.max_level, None);
    assert!(!scene.to_toml().contains("max_level"));
    scene.render.max_level = Some(1);
    let text = scene.to_toml();
    assert!(text.contains("max_level = 1"), "{text}");
    let back = amray::Scene::from_toml(&text, std::path::Path::new("s.toml")).unwrap();
    assert_eq!(back, scene);
}
