//! Berger–Rigoutsos clustering (Berger & Rigoutsos 1991): cover the flagged cells of a
//! box with a few disjoint boxes that are mostly flagged.
//!
//! A box is accepted when enough of it is flagged (the efficiency threshold) and it is
//! no larger than the maximum size; otherwise it is cut, preferring (1) a hole in a
//! signature (a plane with no flags), then (2) the strongest inflection of a
//! signature's Laplacian (where a cluster edge is), then (3) the middle of the longest
//! axis. Both parts are then shrunk to their flags' bounding box but kept at least the
//! minimum size, growing only inside the part they came from, which keeps the output
//! disjoint.

use crate::IBox;

/// Cell flags over one box, x fastest.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Flags {
    bx: IBox,
    bits: Vec<bool>,
}

impl Flags {
    /// No flags over `bx`.
    pub fn new(bx: IBox) -> Flags {
        let n = bx.num_cells().expect("flag box too large") as usize;
        Flags {
            bx,
            bits: vec![false; n],
        }
    }

    /// The box the flags cover.
    pub fn bx(&self) -> IBox {
        self.bx
    }

    /// Whether cell `p` (inside the box) is flagged.
    pub fn get(&self, p: [i64; 3]) -> bool {
        self.bits[self.bx.linear_index(p)]
    }

    /// Flag or unflag cell `p` (inside the box).
    pub fn set(&mut self, p: [i64; 3], on: bool) {
        let i = self.bx.linear_index(p);
        self.bits[i] = on;
    }

    /// Unflag every cell of `region` that lies inside the box.
    pub fn clear(&mut self, region: &IBox) {
        let r = region.intersect(&self.bx);
        for_each_row(&self.bx, &r, |start, len| {
            self.bits[start..start + len].fill(false)
        });
    }

    /// Number of flagged cells.
    pub fn count(&self) -> u64 {
        self.bits.iter().filter(|&&b| b).count() as u64
    }

    /// Number of flagged cells inside `region`.
    pub fn count_in(&self, region: &IBox) -> u64 {
        let r = region.intersect(&self.bx);
        let mut n = 0;
        for_each_row(&self.bx, &r, |start, len| {
            n += self.bits[start..start + len].iter().filter(|&&b| b).count() as u64
        });
        n
    }

    /// Also flag every cell within `n` cells (per axis, so a cube) of a flagged one:
    /// Enzo's buffer zones, which keep a moving feature inside its refined region and
    /// merge nearby flags into clusters that box efficiently.
    pub fn dilate(&mut self, n: i64) {
        let dims = self.bx.size();
        let stride = [1, dims[0], dims[0] * dims[1]];
        for a in 0..3 {
            // One pass per axis: a 1D dilation along `a`, so the total is a cube.
            let src = self.bits.clone();
            for (i, b) in self.bits.iter_mut().enumerate() {
                if *b {
                    continue;
                }
                let pos = (i as i64 / stride[a]) % dims[a];
                let lo = (pos - n).max(0);
                let hi = (pos + n).min(dims[a] - 1);
                *b = (lo..=hi).any(|q| src[(i as i64 + (q - pos) * stride[a]) as usize]);
            }
        }
    }

    /// Flag storage in x-fastest order, for bulk setting.
    pub fn bits_mut(&mut self) -> &mut [bool] {
        &mut self.bits
    }
}

/// Visit the x-rows of `r` (inside `bx`) as (start index, length) in `bx`'s storage.
fn for_each_row(bx: &IBox, r: &IBox, mut f: impl FnMut(usize, usize)) {
    if r.is_empty() {
        return;
    }
    let len = r.size()[0] as usize;
    for k in r.lo[2]..r.hi[2] {
        for j in r.lo[1]..r.hi[1] {
            f(bx.linear_index([r.lo[0], j, k]), len);
        }
    }
}

/// Clustering limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClusterParams {
    /// Smallest acceptable fraction of flagged cells in a box (e.g. 0.7).
    pub efficiency: f64,
    /// Smallest box edge, in cells (boxes are smaller only where the input box is).
    pub min_size: i64,
    /// Largest box edge, in cells; raised to `2 * min_size` if smaller.
    pub max_size: i64,
}

/// Disjoint boxes inside `flags.bx()` covering every flagged cell, in a deterministic
/// order. Each box either has at least `efficiency` of its cells flagged and no edge
/// above `max_size`, or cannot be cut (every edge is below `2 * min_size`).
pub fn cluster(flags: &Flags, params: &ClusterParams) -> Vec<IBox> {
    let min = params.min_size.max(1);
    let p = ClusterParams {
        efficiency: params.efficiency.clamp(0.0, 1.0),
        min_size: min,
        max_size: params.max_size.max(2 * min),
    };
    let mut out = Vec::new();
    // Each entry is a region that may hold flags; it is shrunk when popped.
    let mut stack = vec![flags.bx];
    while let Some(region) = stack.pop() {
        let sig = signatures(flags, &region);
        let Some(tight) = tight_box(&region, &sig, p.min_size) else {
            continue;
        };
        let sig = restrict(&region, &tight, sig);
        let n: u64 = sig[0].iter().sum();
        let vol = tight.num_cells().unwrap_or(u64::MAX);
        let efficient = n as f64 >= p.efficiency * vol as f64;
        let oversize = tight.size().iter().any(|&s| s > p.max_size);
        if efficient && !oversize {
            out.push(tight);
            continue;
        }
        let cut = if efficient {
            bisect(&tight, p.min_size, |s| s > p.max_size)
        } else {
            best_cut(&tight, &sig, p.min_size)
        };
        match cut {
            None => out.push(tight),
            Some((axis, at)) => {
                let (lo, hi) = split(&tight, axis, at);
                // Pushed high first so the low part is finished first: the output order
                // follows the cuts, not anything hashed.
                stack.push(hi);
                stack.push(lo);
            }
        }
    }
    out
}

/// Flags summed over planes normal to each axis, indexed from the region's low corner.
fn signatures(flags: &Flags, r: &IBox) -> [Vec<u64>; 3] {
    let n = r.size();
    let mut sig = [0, 1, 2].map(|a| vec![0u64; n[a] as usize]);
    let len = n[0] as usize;
    for k in r.lo[2]..r.hi[2] {
        for j in r.lo[1]..r.hi[1] {
            let start = flags.bx.linear_index([r.lo[0], j, k]);
            let row = &flags.bits[start..start + len];
            let mut in_row = 0;
            for (i, &b) in row.iter().enumerate() {
                if b {
                    sig[0][i] += 1;
                    in_row += 1;
                }
            }
            sig[1][(j - r.lo[1]) as usize] += in_row;
            sig[2][(k - r.lo[2]) as usize] += in_row;
        }
    }
    sig
}

/// The flags' bounding box inside `region`, grown back to `min` cells per axis (inside
/// `region`) where it is thinner; `None` without flags.
fn tight_box(region: &IBox, sig: &[Vec<u64>; 3], min: i64) -> Option<IBox> {
    let mut t = *region;
    for (a, s) in sig.iter().enumerate() {
        let first = s.iter().position(|&s| s > 0)? as i64;
        let last = s.iter().rposition(|&s| s > 0)? as i64;
        let (mut lo, mut hi) = (region.lo[a] + first, region.lo[a] + last + 1);
        let want = min.min(region.size()[a]);
        if hi - lo < want {
            lo -= (want - (hi - lo)) / 2;
            lo = lo.clamp(region.lo[a], region.hi[a] - want);
            hi = lo + want;
        }
        t.lo[a] = lo;
        t.hi[a] = hi;
    }
    Some(t)
}

/// The signatures of `inner` (inside `outer`), which hold all of `outer`'s flags.
fn restrict(outer: &IBox, inner: &IBox, sig: [Vec<u64>; 3]) -> [Vec<u64>; 3] {
    let mut a = 0;
    sig.map(|s| {
        let from = (inner.lo[a] - outer.lo[a]) as usize;
        let to = (inner.hi[a] - outer.lo[a]) as usize;
        a += 1;
        s[from..to].to_vec()
    })
}

/// Cut positions along an axis of `n` cells that leave both parts at least `min`.
fn valid(n: i64, min: i64) -> std::ops::Range<i64> {
    min..(n - min + 1).max(min)
}

/// Where to cut an inefficient box: hole, else inflection, else bisection. Returns the
/// axis and the cut position relative to the box's low corner.
fn best_cut(b: &IBox, sig: &[Vec<u64>; 3], min: i64) -> Option<(usize, i64)> {
    let n = b.size();
    // Among equals, prefer the cut nearest the middle, then the lower axis.
    let off_centre = |a: usize, k: i64| (2 * k - n[a]).abs();
    let mut hole: Option<(i64, usize, i64)> = None;
    for a in 0..3 {
        for k in valid(n[a], min) {
            // A hole at cell k (or k-1) lets the cut at k separate flags cleanly.
            if sig[a][k as usize] == 0 || sig[a][k as usize - 1] == 0 {
                let key = (off_centre(a, k), a, k);
                if hole.is_none_or(|h| key < h) {
                    hole = Some(key);
                }
            }
        }
    }
    if let Some((_, a, k)) = hole {
        return Some((a, k));
    }
    let mut best: Option<(i64, i64, usize, i64)> = None;
    for a in 0..3 {
        let s = &sig[a];
        let lap = |i: usize| s[i - 1] as i64 - 2 * s[i] as i64 + s[i + 1] as i64;
        for k in valid(n[a], min) {
            // A sign change of the Laplacian between cells k-1 and k.
            let (i, j) = (k as usize - 1, k as usize);
            if i < 1 || j + 1 >= s.len() {
                continue;
            }
            let (l0, l1) = (lap(i), lap(j));
            if l0.signum() * l1.signum() < 0 {
                let key = (-(l1 - l0).abs(), off_centre(a, k), a, k);
                if best.is_none_or(|b| key < b) {
                    best = Some(key);
                }
            }
        }
    }
    if let Some((_, _, a, k)) = best {
        return Some((a, k));
    }
    bisect(b, min, |s| s >= 2 * min)
}

/// Cut the longest axis whose size passes `eligible` in the middle, if it can be cut.
fn bisect(b: &IBox, min: i64, eligible: impl Fn(i64) -> bool) -> Option<(usize, i64)> {
    let n = b.size();
    let a = (0..3)
        .filter(|&a| eligible(n[a]) && n[a] >= 2 * min)
        .max_by_key(|&a| (n[a], std::cmp::Reverse(a)))?;
    Some((a, n[a] / 2))
}

fn split(b: &IBox, axis: usize, at: i64) -> (IBox, IBox) {
    let (mut lo, mut hi) = (*b, *b);
    lo.hi[axis] = b.lo[axis] + at;
    hi.lo[axis] = b.lo[axis] + at;
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(flags: &Flags, p: &ClusterParams) -> Vec<IBox> {
        let boxes = cluster(flags, p);
        for (i, a) in boxes.iter().enumerate() {
            assert!(flags.bx().contains_box(a), "{a} outside");
            for b in &boxes[i + 1..] {
                assert!(!a.intersects(b), "{a} and {b} overlap");
            }
            let eff = flags.count_in(a) as f64 / a.num_cells().unwrap() as f64;
            let minimal = a.size().iter().all(|&s| s < 2 * p.min_size);
            assert!(eff >= p.efficiency || minimal, "{a}: efficiency {eff}");
            assert!(
                a.size()
                    .iter()
                    .all(|&s| s <= p.max_size.max(2 * p.min_size))
            );
        }
        let covered: u64 = boxes.iter().map(|b| flags.count_in(b)).sum();
        assert_eq!(covered, flags.count(), "a flagged cell is not covered");
        boxes
    }

    fn params() -> ClusterParams {
        ClusterParams {
            efficiency: 0.7,
            min_size: 2,
            max_size: 16,
        }
    }

    #[test]
    fn empty_flags_give_no_boxes() {
        let f = Flags::new(IBox::new([0; 3], [8; 3]));
        assert!(cluster(&f, &params()).is_empty());
    }

    #[test]
    fn two_blobs_are_separated_at_the_hole() {
        let mut f = Flags::new(IBox::new([0; 3], [20, 8, 8]));
        for p in [
            IBox::new([1, 1, 1], [5, 5, 5]),
            IBox::new([12, 2, 2], [18, 6, 6]),
        ] {
            for k in p.lo[2]..p.hi[2] {
                for j in p.lo[1]..p.hi[1] {
                    for i in p.lo[0]..p.hi[0] {
                        f.set([i, j, k], true);
                    }
                }
            }
        }
        let boxes = check(&f, &params());
        assert_eq!(
            boxes,
            vec![
                IBox::new([1, 1, 1], [5, 5, 5]),
                IBox::new([12, 2, 2], [18, 6, 6])
            ]
        );
    }

    #[test]
    fn sphere_shell_and_noise_invariants() {
        let bx = IBox::new([-3, 2, 0], [29, 30, 24]);
        let mut shell = Flags::new(bx);
        let mut noise = Flags::new(bx);
        let mut h: u64 = 1;
        for k in bx.lo[2]..bx.hi[2] {
            for j in bx.lo[1]..bx.hi[1] {
                for i in bx.lo[0]..bx.hi[0] {
                    let r = (((i - 12).pow(2) + (j - 15).pow(2) + (k - 12).pow(2)) as f64).sqrt();
                    shell.set([i, j, k], (8.0..10.0).contains(&r));
                    h = h
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    noise.set([i, j, k], (h >> 60) == 0);
                }
            }
        }
        for p in [
            params(),
            ClusterParams {
                efficiency: 0.9,
                min_size: 1,
                max_size: 4,
            },
            ClusterParams {
                efficiency: 0.5,
                min_size: 4,
                max_size: 8,
            },
        ] {
            check(&shell, &p);
            check(&noise, &p);
        }
    }

    #[test]
    fn oversize_boxes_are_cut() {
        let bx = IBox::new([0; 3], [40, 8, 8]);
        let mut f = Flags::new(bx);
        f.bits_mut().fill(true);
        let boxes = check(&f, &params());
        assert_eq!(boxes.len(), 4);
        assert!(boxes.iter().all(|b| b.size()[0] <= 16));
    }

    #[test]
    fn dilation_grows_a_cube_inside_the_box() {
        let bx = IBox::new([0; 3], [6, 5, 4]);
        let mut f = Flags::new(bx);
        f.set([0, 2, 1], true);
        f.dilate(1);
        // x in 0..=1, y in 1..=3, z in 0..=2.
        assert_eq!(f.count(), 2 * 3 * 3);
        assert!(f.get([1, 3, 2]) && !f.get([2, 2, 1]));
    }

    #[test]
    fn clear_and_count_in_regions() {
        let bx = IBox::new([0; 3], [4; 3]);
        let mut f = Flags::new(bx);
        f.bits_mut().fill(true);
        f.clear(&IBox::new([-1, -1, -1], [1, 4, 4]));
        assert_eq!(f.count(), 48);
        assert_eq!(f.count_in(&IBox::new([0; 3], [2, 4, 4])), 16);
    }
}
