//! Hierarchies for tests, in this crate and in others: random valid hierarchies with
//! mixed refinement ratios, carrying analytic fields, so that a test can compute the
//! exact answer without going through the code under test.

use std::sync::Arc;

use crate::hierarchy::{Centering, FieldArray, FieldSource, Geometry, HierarchyDesc, IBox};
use crate::{Hierarchy, Result};

/// A scalar field given as a function of physical position and level.
pub type AnalyticFn = Arc<dyn Fn([f64; 3], usize) -> f64 + Send + Sync>;

/// A field source that evaluates functions at sample positions (cell centres or
/// vertices) of each patch, in f32.
pub struct AnalyticSource {
    desc: HierarchyDesc,
    functions: Vec<AnalyticFn>,
}

impl std::fmt::Debug for AnalyticSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AnalyticSource")
            .field("fields", &self.desc.fields)
            .finish()
    }
}

impl AnalyticSource {
    /// Physical position of sample `p` (an index in level `level`'s index space).
    pub fn sample_position(
        geometry: &Geometry,
        ratios: &[[i64; 3]],
        centering: Centering,
        level: usize,
        p: [i64; 3],
    ) -> [f64; 3] {
        let dx = level_dx(geometry, ratios, level);
        let shift = match centering {
            Centering::Cell => 0.5,
            Centering::Vertex => 0.0,
        };
        [0, 1, 2].map(|a| geometry.prob_lo[a] + (p[a] as f64 + shift) * dx[a])
    }
}

/// Cell spacing of `level` given the root geometry and the ratios.
pub fn level_dx(geometry: &Geometry, ratios: &[[i64; 3]], level: usize) -> [f64; 3] {
    let mut dx = geometry.dx0();
    for r in &ratios[..level] {
        dx = [0, 1, 2].map(|a| dx[a] / r[a] as f64);
    }
    dx
}

impl FieldSource for AnalyticSource {
    fn read(&self, level: usize, patch: usize, field: usize) -> Result<FieldArray> {
        let bx = self.desc.patches[level][patch];
        let n = self.desc.centering.sample_dims(&bx);
        let f = &self.functions[field];
        let mut out = Vec::with_capacity((n[0] * n[1] * n[2]) as usize);
        for k in 0..n[2] {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let idx = [bx.lo[0] + i, bx.lo[1] + j, bx.lo[2] + k];
                    let x = AnalyticSource::sample_position(
                        &self.desc.geometry,
                        &self.desc.ratios,
                        self.desc.centering,
                        level,
                        idx,
                    );
                    out.push(f(x, level) as f32);
                }
            }
        }
        Ok(FieldArray::F32(out))
    }
}

/// Make a hierarchy from boxes and named analytic fields.
pub fn analytic_hierarchy(desc: HierarchyDesc, functions: Vec<AnalyticFn>) -> Result<Hierarchy> {
    assert_eq!(desc.fields.len(), functions.len(), "one function per field");
    let source = Arc::new(AnalyticSource {
        desc: desc.clone(),
        functions,
    });
    Hierarchy::new(desc, source)
}

/// A small deterministic generator (SplitMix64), so tests need no RNG dependency.
#[derive(Clone, Debug)]
pub struct SplitMix(u64);

impl SplitMix {
    /// A generator from a seed.
    pub fn new(seed: u64) -> SplitMix {
        SplitMix(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform integer in `[lo, hi)`.
    pub fn range(&mut self, lo: i64, hi: i64) -> i64 {
        lo + (self.next_u64() % (hi - lo) as u64) as i64
    }

    /// A uniform float in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Boxes of a random valid hierarchy: a root split into several patches, then up to
/// `max_levels - 1` finer levels with ratios drawn from {2, 4}, each patch inside one
/// coarser patch, aligned and disjoint.
pub fn random_desc(seed: u64, max_levels: usize, centering: Centering) -> HierarchyDesc {
    let mut rng = SplitMix::new(seed);
    let n = [rng.range(4, 13), rng.range(4, 13), rng.range(4, 13)];
    let domain = IBox::new([0; 3], n);
    let prob_lo = [rng.unit() - 0.5, rng.unit() - 0.5, rng.unit() - 0.5];
    let cell = 0.5 + rng.unit();
    let prob_hi = [0, 1, 2].map(|a| prob_lo[a] + cell * n[a] as f64);
    let mut patches = vec![split_randomly(domain, &mut rng, 3)];
    let mut ratios = Vec::new();
    let levels = rng.range(1, max_levels as i64 + 1) as usize;
    for _ in 1..levels {
        let r = if rng.unit() < 0.5 { 2 } else { 4 };
        let coarse = patches.last().unwrap().clone();
        let mut fine: Vec<IBox> = Vec::new();
        for _ in 0..rng.range(1, 6) {
            let parent = coarse[rng.range(0, coarse.len() as i64) as usize];
            let s = parent.size();
            let lo = [0, 1, 2].map(|a| parent.lo[a] + rng.range(0, s[a]));
            let hi = [0, 1, 2].map(|a| lo[a] + rng.range(1, parent.hi[a] - lo[a] + 1));
            let candidate = IBox::new(lo, hi).refine([r; 3]);
            if fine.iter().all(|f| !f.intersects(&candidate)) {
                fine.push(candidate);
            }
        }
        ratios.push([r; 3]);
        patches.push(fine);
    }
    HierarchyDesc {
        origin: format!("random:{seed}"),
        geometry: Geometry {
            prob_lo,
            prob_hi,
            domain,
        },
        ratios,
        patches,
        fields: Vec::new(),
        centering,
        time: 0.0,
    }
}

fn split_randomly(b: IBox, rng: &mut SplitMix, depth: u32) -> Vec<IBox> {
    let s = b.size();
    let axis = (0..3).max_by_key(|&a| s[a]).unwrap();
    if depth == 0 || s[axis] < 2 || rng.unit() < 0.3 {
        return vec![b];
    }
    let c = b.lo[axis] + rng.range(1, s[axis]);
    let (mut lo, mut hi) = (b, b);
    lo.hi[axis] = c;
    hi.lo[axis] = c;
    let mut out = split_randomly(lo, rng, depth - 1);
    out.extend(split_randomly(hi, rng, depth - 1));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_hierarchies_are_valid() {
        for seed in 0..200 {
            let mut d = random_desc(seed, 4, Centering::Cell);
            d.fields = vec!["level".into()];
            let h = analytic_hierarchy(d, vec![Arc::new(|_, l| l as f64)]).unwrap();
            let stats = h.field_stats(0).unwrap();
            assert_eq!(stats.max as usize, h.levels().len() - 1);
        }
    }
}
