//! Packet traversal gives every lane exactly the visits single-ray traversal gives it:
//! the same blocks in the same order with bit-identical intervals, with pruning and with
//! lanes stopping part way, for camera-like packets (one eye, parallel rays) and for
//! packets of unrelated rays, where lanes disagree on the order of children.

use amray::partition::{PACKET, PacketStack, Partition, RayPacket, lanes_of};
use amray::testing::{SplitMix, analytic_hierarchy, random_desc};
use amray::{Centering, Hierarchy};

fn hierarchy(seed: u64) -> Hierarchy {
    let mut d = random_desc(seed, 4, Centering::Cell);
    d.fields = vec!["one".into()];
    analytic_hierarchy(d, vec![std::sync::Arc::new(|_, _| 1.0)]).unwrap()
}

/// Packets of three kinds: rays from one eye to nearby targets, parallel rays from a
/// grid of origins (axis-aligned half the time), and unrelated rays.
fn packet(rng: &mut SplitMix, part: &Partition, kind: u64) -> RayPacket {
    let (lo, hi) = part.domain_bounds();
    let w = [0, 1, 2].map(|a| hi[a] - lo[a]);
    let point = |rng: &mut SplitMix, spread: f64| {
        [0, 1, 2].map(|a| lo[a] - spread * w[a] + rng.unit() * (1.0 + 2.0 * spread) * w[a])
    };
    let mut rays = RayPacket::default();
    let eye = point(rng, 1.0);
    let target = point(rng, 0.0);
    let mut dir = [0, 1, 2].map(|a| target[a] - eye[a]);
    if kind == 1 && rng.unit() < 0.5 {
        let keep = rng.range(0, 3) as usize;
        for (a, v) in dir.iter_mut().enumerate() {
            *v = if a == keep { 1.0 } else { 0.0 };
        }
    }
    for k in 0..PACKET {
        let (o, d) = match kind {
            0 => {
                let t = [0, 1, 2].map(|a| target[a] + 0.05 * w[a] * (rng.unit() - 0.5));
                (eye, [0, 1, 2].map(|a| t[a] - eye[a]))
            }
            1 => {
                let o = [0, 1, 2].map(|a| eye[a] + 0.1 * w[a] * (k as f64 / 8.0 - 0.5));
                (o, dir)
            }
            _ => {
                let o = point(rng, 0.5);
                let t = point(rng, 0.0);
                (o, [0, 1, 2].map(|a| t[a] - o[a]))
            }
        };
        rays.set(k, o, d);
    }
    rays
}

/// Whether lane `k` stops after its `n`-th visit (a fixed, irregular pattern).
fn stops(k: usize, n: usize, seed: u64) -> bool {
    (k as u64 * 7 + n as u64 * 13 + seed).is_multiple_of(23)
}

#[test]
fn packets_visit_what_single_rays_visit() {
    let (mut visits, mut shared) = (0usize, 0usize);
    let mut stack = PacketStack::default();
    for seed in 0..24u64 {
        let h = hierarchy(seed);
        let part = Partition::build(&h);
        let mut rng = SplitMix::new(seed ^ 0x5EED);
        let pruned: Vec<bool> = if seed % 3 == 0 {
            (0..part.nodes().len()).map(|_| rng.unit() < 0.1).collect()
        } else {
            Vec::new()
        };
        for trial in 0..30 {
            let kind = trial % 3;
            let rays = packet(&mut rng, &part, kind);
            let lanes = if trial % 5 == 4 { 0b1011_0110 } else { 0xFF };
            let t_range = (0.0, if trial % 4 == 3 { 1.5 } else { f64::INFINITY });
            let mut expected: Vec<Vec<(u32, u64, u64)>> = vec![Vec::new(); PACKET];
            for k in lanes_of(lanes) {
                let (o, d) = rays.ray(k);
                part.traverse_pruned(o, d, t_range.0, t_range.1, &pruned, |b, t0, t1| {
                    expected[k].push((b, t0.to_bits(), t1.to_bits()));
                    !stops(k, expected[k].len(), seed)
                });
            }
            let mut got: Vec<Vec<(u32, u64, u64)>> = vec![Vec::new(); PACKET];
            part.traverse_packet(
                &rays,
                lanes,
                t_range,
                &pruned,
                &mut stack,
                |b, mask, spans| {
                    assert_eq!(mask & !lanes, 0, "only lanes asked for");
                    // One visit serving several lanes: the point of packets.
                    shared += usize::from(mask.count_ones() > 1);
                    let mut go_on = 0;
                    for k in lanes_of(mask) {
                        got[k].push((b, spans.t0[k].to_bits(), spans.t1[k].to_bits()));
                        if !stops(k, got[k].len(), seed) {
                            go_on |= 1 << k;
                        }
                    }
                    go_on
                },
            );
            for k in 0..PACKET {
                assert_eq!(got[k], expected[k], "seed {seed} trial {trial} lane {k}");
                visits += got[k].len();
            }
        }
    }
    assert!(visits > 5_000, "{visits} visits compared");
    assert!(shared > 1_000, "{shared} shared visits");
}
