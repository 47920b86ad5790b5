//! Berger–Rigoutsos clustering on random flag patterns: every flagged cell is covered,
//! boxes are disjoint and inside the flagged region, and each box is efficient or
//! cannot be cut any more.

use amray::IBox;
use amray::synth::{ClusterParams, Flags, cluster};
use proptest::prelude::*;

/// Flags made of a few random solid blobs plus scattered single cells.
fn pattern(bx: IBox, blobs: &[([i64; 3], [i64; 3])], sprinkle: u32, seed: u64) -> Flags {
    let mut f = Flags::new(bx);
    let n = bx.size();
    for (lo, size) in blobs {
        let lo = [0, 1, 2].map(|a| bx.lo[a] + lo[a] % n[a]);
        let hi = [0, 1, 2].map(|a| (lo[a] + size[a]).min(bx.hi[a]));
        for k in lo[2]..hi[2] {
            for j in lo[1]..hi[1] {
                for i in lo[0]..hi[0] {
                    f.set([i, j, k], true);
                }
            }
        }
    }
    let mut h = seed | 1;
    for k in bx.lo[2]..bx.hi[2] {
        for j in bx.lo[1]..bx.hi[1] {
            for i in bx.lo[0]..bx.hi[0] {
                h ^= h << 13;
                h ^= h >> 7;
                h ^= h << 17;
                if (h % 1000) < sprinkle as u64 {
                    f.set([i, j, k], true);
                }
            }
        }
    }
    f
}

fn check(flags: &Flags, p: &ClusterParams) {
    let boxes = cluster(flags, p);
    let min = p.min_size.max(1);
    for (i, a) in boxes.iter().enumerate() {
        assert!(!a.is_empty() && flags.bx().contains_box(a), "{a}");
        for b in &boxes[i + 1..] {
            assert!(!a.intersects(b), "{a} and {b} overlap");
        }
        let eff = flags.count_in(a) as f64 / a.num_cells().unwrap() as f64;
        let uncuttable = a.size().iter().all(|&s| s < 2 * min);
        assert!(eff >= p.efficiency || uncuttable, "{a}: efficiency {eff}");
        assert!(
            a.size().iter().all(|&s| s <= p.max_size.max(2 * min)),
            "{a}"
        );
        assert!(flags.count_in(a) > 0, "{a} holds no flag");
    }
    let covered: u64 = boxes.iter().map(|b| flags.count_in(b)).sum();
    assert_eq!(covered, flags.count(), "a flagged cell is not covered");
    assert_eq!(boxes, cluster(flags, p), "clustering is deterministic");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn clusters_cover_every_flag_disjointly(
        lo in prop::array::uniform3(-20i64..20),
        size in prop::array::uniform3(1i64..20),
        blobs in prop::collection::vec(
            (prop::array::uniform3(0i64..40), prop::array::uniform3(1i64..9)), 0..5),
        sprinkle in 0u32..80,
        seed in any::<u64>(),
        efficiency in 0.3f64..1.0,
        min_size in 1i64..4,
        max_size in 1i64..24,
    ) {
        let bx = IBox::new(lo, [0, 1, 2].map(|a| lo[a] + size[a]));
        let flags = pattern(bx, &blobs, sprinkle, seed);
        check(&flags, &ClusterParams { efficiency, min_size, max_size });
    }
}

#[test]
fn a_full_box_is_cut_only_for_size() {
    let bx = IBox::new([0; 3], [12, 12, 12]);
    let mut f = Flags::new(bx);
    f.bits_mut().fill(true);
    let p = ClusterParams {
        efficiency: 0.7,
        min_size: 2,
        max_size: 12,
    };
    assert_eq!(cluster(&f, &p), vec![bx]);
    let p = ClusterParams { max_size: 6, ..p };
    assert_eq!(cluster(&f, &p).len(), 8);
}
