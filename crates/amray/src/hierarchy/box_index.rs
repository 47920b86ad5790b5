//! A uniform-bin spatial index over disjoint or overlapping boxes of one index space,
//! so that overlap and nesting checks cost O(n) instead of O(n²) on large hierarchies.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use super::IBox;

/// Boxes binned on a uniform grid of cubic bins; a query returns every box that
/// touches the query's bins (a superset of the boxes that intersect it).
#[derive(Debug)]
pub struct BoxIndex {
    bin: i64,
    bins: HashMap<[i64; 3], Vec<usize>, BuildHasherDefault<BinHasher>>,
    /// Boxes spanning more than [`MAX_BINS_PER_BOX`] bins: returned by every query, so
    /// that one long thin box cannot make the index huge.
    oversize: Vec<usize>,
}

const MAX_BINS_PER_BOX: u64 = 4096;

impl BoxIndex {
    /// Index `boxes`. The bin edge is chosen near the typical box size.
    pub fn new(boxes: &[IBox]) -> BoxIndex {
        let mut edges: Vec<i64> = boxes
            .iter()
            .filter(|b| !b.is_empty())
            .map(|b| b.size().into_iter().max().unwrap_or(1))
            .collect();
        edges.sort_unstable();
        let bin = edges.get(edges.len() / 2).copied().unwrap_or(1).max(1);
        let mut bins: HashMap<[i64; 3], Vec<usize>, BuildHasherDefault<BinHasher>> =
            HashMap::default();
        let mut oversize = Vec::new();
        for (i, b) in boxes.iter().enumerate() {
            if b.is_empty() {
                continue;
            }
            let r = Self::bin_range(bin, b);
            if r.num_cells().is_none_or(|n| n > MAX_BINS_PER_BOX) {
                oversize.push(i);
                continue;
            }
            for z in r.lo[2]..r.hi[2] {
                for y in r.lo[1]..r.hi[1] {
                    for x in r.lo[0]..r.hi[0] {
                        bins.entry([x, y, z]).or_default().push(i);
                    }
                }
            }
        }
        BoxIndex {
            bin,
            bins,
            oversize,
        }
    }

    fn bin_range(bin: i64, b: &IBox) -> IBox {
        IBox::new(
            b.lo.map(|v| v.div_euclid(bin)),
            b.hi.map(|v| (v - 1).div_euclid(bin) + 1),
        )
    }

    /// Indices of boxes that may contain cell `p` (without allocating): the boxes of its
    /// bin and the oversize ones.
    pub fn near_point(&self, p: [i64; 3]) -> impl Iterator<Item = usize> + '_ {
        let key = p.map(|v| v.div_euclid(self.bin));
        self.bins
            .get(&key)
            .map(|v| v.as_slice())
            .unwrap_or(&[])
            .iter()
            .chain(&self.oversize)
            .copied()
    }

    /// Indices of boxes that may intersect `q`, sorted and without repeats.
    pub fn candidates(&self, q: &IBox) -> Vec<usize> {
        let mut out = Vec::new();
        self.candidates_into(q, &mut out);
        out
    }

    /// [`candidates`](Self::candidates) into `out` (cleared first), so that a loop of
    /// queries can reuse one buffer.
    pub fn candidates_into(&self, q: &IBox, out: &mut Vec<usize>) {
        out.clear();
        if q.is_empty() {
            return;
        }
        out.extend_from_slice(&self.oversize);
        let r = Self::bin_range(self.bin, q);
        let nbins = r.num_cells().unwrap_or(u64::MAX);
        if nbins > self.bins.len() as u64 {
            for list in self.bins.values() {
                out.extend_from_slice(list);
            }
        } else {
            for z in r.lo[2]..r.hi[2] {
                for y in r.lo[1]..r.hi[1] {
                    for x in r.lo[0]..r.hi[0] {
                        if let Some(list) = self.bins.get(&[x, y, z]) {
                            out.extend_from_slice(list);
                        }
                    }
                }
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}

/// The multiply-add hash of `rustc-hash` 2 (rustc's own), with its final rotation so
/// that the low bits the table indexes by depend on every input bit. SipHash made the
/// lookups the largest cost of a query, and its defence against chosen colliding keys
/// buys little here: the keys are bins of the hierarchy's own boxes.
#[derive(Default)]
struct BinHasher(u64);

impl BinHasher {
    fn add(&mut self, v: u64) {
        self.0 = self.0.wrapping_add(v).wrapping_mul(0xf135_7aea_2e62_a9c5);
    }
}

impl Hasher for BinHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut w = [0u8; 8];
            w[..chunk.len()].copy_from_slice(chunk);
            self.add(u64::from_le_bytes(w));
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.add(v);
    }

    fn write_i64(&mut self, v: i64) {
        self.add(v as u64);
    }

    fn write_usize(&mut self, v: usize) {
        self.add(v as u64);
    }

    fn finish(&self) -> u64 {
        self.0.rotate_left(26)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_every_intersecting_box() {
        let boxes: Vec<IBox> = (0..50)
            .map(|i| {
                let x = (i * 7) % 40;
                let y = (i * 13) % 40;
                IBox::new([x, y, 0], [x + 1 + i % 5, y + 2, 3])
            })
            .collect();
        let index = BoxIndex::new(&boxes);
        let q = IBox::new([10, 10, 1], [25, 30, 2]);
        let found = index.candidates(&q);
        for (i, b) in boxes.iter().enumerate() {
            if b.intersects(&q) {
                assert!(found.contains(&i), "missed box {i}");
            }
            if b.contains([12, 11, 1]) {
                assert!(
                    index.near_point([12, 11, 1]).any(|j| j == i),
                    "missed box {i} at a point"
                );
            }
        }
    }
}
