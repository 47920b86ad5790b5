//! Partition invariants (docs/design.md §4) on random hierarchies with mixed ratios: blocks are
//! disjoint, cover the domain, each is unrefined cells of one level inside one patch, and
//! per-ray traversal visits blocks in increasing t with intervals that meet exactly.

use amray::partition::{Partition, Viewpoint};
use amray::testing::{SplitMix, analytic_hierarchy, random_desc};
use amray::{Centering, Hierarchy, IBox};
use proptest::prelude::*;

fn hierarchy(seed: u64) -> Hierarchy {
    let mut d = random_desc(seed, 4, Centering::Cell);
    d.fields = vec!["one".into()];
    analytic_hierarchy(d, vec![std::sync::Arc::new(|_, _| 1.0)]).unwrap()
}

/// A block's box in the finest level's index space.
fn in_finest(h: &Hierarchy, level: usize, bx: IBox) -> IBox {
    let mut b = bx;
    for l in level..h.levels().len() - 1 {
        b = b.refine(h.levels()[l].ratio_to_next().unwrap());
    }
    b
}

fn check_blocks(h: &Hierarchy, part: &Partition) {
    let finest = in_finest(h, 0, h.geometry().domain);
    let boxes: Vec<IBox> = part
        .blocks()
        .iter()
        .map(|b| in_finest(h, b.level as usize, b.bx))
        .collect();
    let total: u64 = boxes.iter().map(|b| b.num_cells().unwrap()).sum();
    assert_eq!(
        total,
        finest.num_cells().unwrap(),
        "blocks cover the domain exactly"
    );
    for (i, a) in boxes.iter().enumerate() {
        for b in &boxes[i + 1..] {
            assert!(!a.intersects(b), "blocks {a} and {b} overlap");
        }
    }
    for b in part.blocks() {
        let lev = &h.levels()[b.level as usize];
        assert!(
            lev.patches()[b.patch as usize].bx.contains_box(&b.bx),
            "block inside its patch"
        );
        if let (Some(r), Some(next)) = (lev.ratio_to_next(), h.levels().get(b.level as usize + 1)) {
            for p in next.patches() {
                assert!(
                    !p.bx.coarsen(r).intersects(&b.bx),
                    "block {b:?} has refined cells"
                );
            }
        }
    }
}

fn random_ray(rng: &mut SplitMix, part: &Partition) -> ([f64; 3], [f64; 3]) {
    let (lo, hi) = part.domain_bounds();
    let inside = rng.unit() < 0.3;
    let o = [0, 1, 2].map(|a| {
        let w = hi[a] - lo[a];
        if inside {
            lo[a] + rng.unit() * w
        } else {
            lo[a] - w + rng.unit() * 3.0 * w
        }
    });
    let target = [0, 1, 2].map(|a| lo[a] + rng.unit() * (hi[a] - lo[a]));
    let mut d = [0, 1, 2].map(|a| target[a] - o[a]);
    if rng.unit() < 0.2 {
        // Axis-aligned rays exercise the d == 0 paths.
        let keep = rng.range(0, 3) as usize;
        for (a, v) in d.iter_mut().enumerate() {
            if a != keep {
                *v = 0.0;
            }
        }
        if d[keep] == 0.0 {
            d[keep] = 1.0;
        }
    }
    (o, d)
}

fn check_rays(seed: u64, part: &Partition) {
    let mut rng = SplitMix::new(seed ^ 0xABCD);
    for _ in 0..50 {
        let (o, d) = random_ray(&mut rng, part);
        let mut visits: Vec<(u32, f64, f64)> = Vec::new();
        part.traverse(o, d, 0.0, f64::INFINITY, |b, t0, t1| {
            visits.push((b, t0, t1));
            true
        });
        for w in visits.windows(2) {
            assert!(w[0].1 < w[0].2, "non-empty interval");
            assert_eq!(w[0].2, w[1].1, "consecutive intervals meet: {w:?}");
        }
        for &(b, t0, t1) in &visits {
            let tm = 0.5 * (t0 + t1);
            let p = [0, 1, 2].map(|a| o[a] + tm * d[a]);
            let (lo, hi) = part.block_bounds(&part.blocks()[b as usize]);
            for a in 0..3 {
                let eps = 1e-9 * (hi[a] - lo[a]).max(1.0);
                assert!(
                    lo[a] - eps <= p[a] && p[a] <= hi[a] + eps,
                    "midpoint of visit inside block {b}"
                );
            }
        }
        let (lo, hi) = part.domain_bounds();
        if let Some((a, b)) = amray::partition::clip_ray_to_box(o, d, lo, hi) {
            let (a, b) = (a.max(0.0), b);
            if a < b {
                let covered: f64 = visits.iter().map(|v| v.2 - v.1).sum();
                assert!(
                    (covered - (b - a)).abs() <= 1e-9 * (b - a).max(1.0),
                    "the ray is covered"
                );
            }
        }
    }
}

fn check_view_order(h: &Hierarchy, part: &Partition, seed: u64) {
    let mut rng = SplitMix::new(seed ^ 0x1234);
    let (lo, hi) = part.domain_bounds();
    let eye = [0, 1, 2].map(|a| lo[a] - 1.0 + rng.unit() * (hi[a] - lo[a] + 2.0));
    let order = part.view_order(Viewpoint::Eye(eye));
    assert_eq!(order.len(), part.blocks().len());
    // Along every ray from the eye, per-ray traversal meets blocks in whole-tree order.
    let rank: std::collections::HashMap<u32, usize> =
        order.iter().enumerate().map(|(i, &b)| (b, i)).collect();
    for _ in 0..20 {
        let target = [0, 1, 2].map(|a| lo[a] + rng.unit() * (hi[a] - lo[a]));
        let d = [0, 1, 2].map(|a| target[a] - eye[a]);
        let mut last = None;
        part.traverse(eye, d, 0.0, f64::INFINITY, |b, _, _| {
            let r = rank[&b];
            assert!(last.is_none_or(|l| l < r), "view order agrees with the ray");
            last = Some(r);
            true
        });
    }
    let _ = h;
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]
    #[test]
    fn partition_invariants_hold(seed in any::<u64>()) {
        let h = hierarchy(seed);
        let part = Partition::build(&h);
        check_blocks(&h, &part);
        check_rays(seed, &part);
        check_view_order(&h, &part, seed);
    }
}

#[test]
fn single_patch_is_one_block() {
    let mut d = random_desc(7, 1, Centering::Cell);
    d.patches = vec![vec![d.geometry.domain]];
    d.fields = vec!["one".into()];
    let h = analytic_hierarchy(d, vec![std::sync::Arc::new(|_, _| 1.0)]).unwrap();
    let part = Partition::build(&h);
    assert_eq!(part.blocks().len(), 1);
}
