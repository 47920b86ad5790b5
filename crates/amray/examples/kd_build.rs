//! Time the kD-tree build (`Partition::build`) on the synthetic presets: best and median
//! of N builds, with leaf and node counts and a checksum of the tree, so that a change to
//! the builder can be checked for speed and for producing the same tree.
//!
//! `cargo run --release -p amray --example kd_build [data1|data2|data3] [N]`

use std::hash::{Hash, Hasher};
use std::time::Instant;

use amray::partition::{Node, Partition};
use amray::synth::{Preset, SynthOptions};

fn main() -> amray::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let presets = match args.first() {
        Some(name) if name != "all" => vec![Preset::from_name(name)?],
        _ => Preset::ALL.to_vec(),
    };
    let runs: usize = args
        .get(1)
        .map_or(20, |n| n.parse().expect("N must be an integer"));
    for p in presets {
        let h = p.generate(&SynthOptions::default())?;
        let mut times = Vec::with_capacity(runs);
        let mut part = Partition::build(&h);
        for _ in 0..runs {
            let t = Instant::now();
            part = std::hint::black_box(Partition::build(&h));
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{p}: {} patches, {} leaves, {} nodes, depth {}, checksum {:016x}, \
             build best {:.2} ms, median {:.2} ms ({runs} runs)",
            h.num_patches(),
            part.blocks().len(),
            part.nodes().len(),
            part.depth(),
            checksum(&part),
            times[0],
            times[runs / 2],
        );
    }
    Ok(())
}

/// A hash of the tree's shape and leaves in traversal order, and of the node and block
/// arrays as stored (so a change of numbering shows too).
fn checksum(part: &Partition) -> u64 {
    let mut s = std::collections::hash_map::DefaultHasher::new();
    format!("{:?}{:?}", part.nodes(), part.blocks()).hash(&mut s);
    let mut stack = vec![part.root()];
    while let Some(n) = stack.pop() {
        match part.nodes()[n as usize] {
            Node::Leaf { block } => {
                let b = part.blocks()[block as usize];
                (0u8, b.level, b.patch, b.bx.lo, b.bx.hi).hash(&mut s);
            }
            Node::Split {
                axis,
                level,
                coord,
                low,
                high,
                ..
            } => {
                (1u8, axis, level, coord).hash(&mut s);
                stack.push(high);
                stack.push(low);
            }
        }
    }
    s.finish()
}
