//! The level cap's error measure (docs/design.md §7.2): per patch `p` at level `l ≥ 1`,
//! `e_p = max |t(v_s) − t(I_{l−1}(x_s))|` over every sample `s` in `p`'s region at
//! level `l` or finer (of `p` and of every finer patch, at the samples inside `p`), with
//! `v_s` the stored value, `I_{l−1}` the trilinear reconstruction from level `l − 1`'s
//! samples (in the value space, as bricks interpolate; where level `l − 1` holds no
//! sample, its value interpolated from coarser levels, as ghost layers are filled) and
//! `t` the transfer function's mapped value ([`Mapping`]). It bounds how far a sample's
//! `t` moves when `p` and its subtree are dropped and level `l − 1` draws their region.

use rayon::prelude::*;

use super::Mapping;
use crate::brick::LevelData;
use crate::hierarchy::BoxIndex;
use crate::{Centering, Hierarchy, IBox, Result};

/// `e_p` of every patch, per level (level 0's are 0: nothing is coarser).
#[derive(Clone, Debug, PartialEq)]
pub struct PatchErrors {
    /// `errors[l][p]`, in units of `t` (so in `[0, 1]`).
    pub errors: Vec<Vec<f64>>,
}

/// Per level, the box index of its patches.
fn indices(h: &Hierarchy) -> Vec<BoxIndex> {
    h.levels()
        .iter()
        .map(|lev| BoxIndex::new(&lev.patches().iter().map(|p| p.bx).collect::<Vec<_>>()))
        .collect()
}

/// The refinement ratio from level `coarse` to level `fine`, per axis.
fn ratio_between(h: &Hierarchy, coarse: usize, fine: usize) -> [i64; 3] {
    let mut r = [1i64; 3];
    for lev in &h.levels()[coarse..fine] {
        let step = lev.ratio_to_next().expect("a finer level follows");
        r = [0, 1, 2].map(|a| r[a] * step[a]);
    }
    r
}

/// The position of sample `s` of a level `r` times finer than level `coarse` in
/// level `coarse`'s continuous sample index, clamped to the domain's samples as bricks
/// clamp their ghost layer.
fn position(h: &Hierarchy, coarse: usize, r: [i64; 3], s: [i64; 3]) -> [f64; 3] {
    let dom = h.levels()[coarse].domain();
    [0, 1, 2].map(|a| {
        let (u, top) = match h.centering() {
            Centering::Cell => ((s[a] as f64 + 0.5) / r[a] as f64 - 0.5, dom.hi[a] - 1),
            Centering::Vertex => (s[a] as f64 / r[a] as f64, dom.hi[a]),
        };
        u.clamp(dom.lo[a] as f64, top as f64)
    })
}

impl PatchErrors {
    /// Measure `e_p` for field `field` of `h` under `mapping` (reads the field once).
    pub fn measure(h: &Hierarchy, field: usize, mapping: &Mapping) -> Result<PatchErrors> {
        let data = LevelData::load(h, field)?;
        let index = indices(h);
        let mut errors: Vec<Vec<f64>> = h
            .levels()
            .iter()
            .map(|l| vec![0.0; l.patches().len()])
            .collect();
        let jobs: Vec<(usize, usize)> = (1..h.levels().len())
            .flat_map(|l| (0..h.levels()[l].patches().len()).map(move |p| (l, p)))
            .collect();
        let found: Vec<Vec<(usize, usize, f64)>> = jobs
            .par_iter()
            .map(|&(l, p)| patch_contributions(h, &data, &index, mapping, l, p))
            .collect();
        for (level, patch, e) in found.into_iter().flatten() {
            let slot = &mut errors[level][patch];
            *slot = slot.max(e);
        }
        Ok(PatchErrors { errors })
    }
}

/// What the samples of patch `p` of level `fine` contribute: for each coarser level `k`,
/// `(k + 1, ancestor, max error against level k)` per level-`k + 1` patch holding them.
fn patch_contributions(
    h: &Hierarchy,
    data: &LevelData,
    index: &[BoxIndex],
    mapping: &Mapping,
    fine: usize,
    p: usize,
) -> Vec<(usize, usize, f64)> {
    let bx = h.levels()[fine].patches()[p].bx;
    let samples = match h.centering() {
        Centering::Cell => bx,
        Centering::Vertex => IBox::new(bx.lo, bx.hi.map(|v| v + 1)),
    };
    let values = data.patch_values(fine, p);
    let space = mapping.space;
    let mut out = Vec::new();
    for k in 0..fine {
        let up = k + 1;
        let r = ratio_between(h, up, fine);
        let r_k = ratio_between(h, k, fine);
        let candidates = if up == fine {
            vec![p]
        } else {
            index[up].candidates(&bx.coarsen(r))
        };
        let boxes: Vec<IBox> = candidates
            .iter()
            .map(|&c| h.levels()[up].patches()[c].bx)
            .collect();
        let mut worst = vec![0.0f64; candidates.len()];
        let mut i = 0;
        for z in samples.lo[2]..samples.hi[2] {
            for y in samples.lo[1]..samples.hi[1] {
                for x in samples.lo[0]..samples.hi[0] {
                    let s = [x, y, z];
                    let v = mapping.t(space.map(values[i]));
                    i += 1;
                    let u = position(h, k, r_k, s);
                    let c = data.trilinear(u, |q| match h.centering() {
                        Centering::Cell => space.map(data.cell_value(k, q)),
                        Centering::Vertex => space.map(data.vertex_value(k, q)),
                    });
                    let e = (v - mapping.t(c)).abs();
                    // The cell the sample belongs to (a vertex on the high face, to
                    // the cell below it), at the ancestor's level.
                    let cell = [0, 1, 2].map(|a| s[a].min(bx.hi[a] - 1).div_euclid(r[a]));
                    if let Some(j) = boxes.iter().position(|b| b.contains(cell)) {
                        worst[j] = worst[j].max(e);
                    }
                }
            }
        }
        out.extend(candidates.into_iter().zip(worst).map(|(c, e)| (up, c, e)));
    }
    out
}
