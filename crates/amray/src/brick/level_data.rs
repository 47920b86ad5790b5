//! One field's values on every patch, loaded once, with point lookups by level and
//! index that fall back to coarser levels: what ghost layers and dangling nodes are
//! filled from.

use std::sync::Arc;

use rayon::prelude::*;

use crate::hierarchy::BoxIndex;
use crate::{Centering, Hierarchy, IBox, Result};

/// A field's data on the patches of a hierarchy, plus per-level patch indices. Loaded
/// whole, it holds every patch; for an out-of-core region it holds the patches the
/// region's bricks read (see [`LevelData::needed`]) and empty arrays elsewhere.
pub struct LevelData<'h> {
    pub(super) h: &'h Hierarchy,
    pub(super) values: Vec<Vec<Arc<Vec<f32>>>>,
    pub(super) index: Arc<Vec<BoxIndex>>,
}

impl<'h> LevelData<'h> {
    /// Read field `field` of every patch (in parallel).
    pub fn load(h: &'h Hierarchy, field: usize) -> Result<LevelData<'h>> {
        let values = h
            .levels()
            .iter()
            .enumerate()
            .map(|(l, lev)| {
                (0..lev.patches().len())
                    .into_par_iter()
                    .map(|p| {
                        h.read_field_native(l, p, field)
                            .map(|a| Arc::new(a.into_f32()))
                    })
                    .collect::<Result<Vec<_>>>()
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(LevelData {
            h,
            values,
            index: LevelData::indexes(h),
        })
    }

    /// The per-level patch indices of `h`, to share between partial loads.
    pub fn indexes(h: &Hierarchy) -> Arc<Vec<BoxIndex>> {
        Arc::new(
            h.levels()
                .iter()
                .map(|lev| BoxIndex::new(&lev.patches().iter().map(|p| p.bx).collect::<Vec<_>>()))
                .collect(),
        )
    }

    /// A partial load: `values[l][p]` for the patches given, empty arrays elsewhere. The
    /// caller gives at least the patches [`LevelData::needed`] names for the blocks it
    /// builds bricks of.
    pub fn partial(
        h: &'h Hierarchy,
        index: Arc<Vec<BoxIndex>>,
        values: Vec<Vec<Arc<Vec<f32>>>>,
    ) -> LevelData<'h> {
        LevelData { h, values, index }
    }

    /// The patches `(level, patch)` the brick of block `b` (with `ghost` ghost cells)
    /// reads: the block's level around its samples, and, where those are not all stored
    /// there (or for vertex data, whose dangling nodes read coarser levels), every coarser
    /// level around the coarse cells that interpolation reaches. A superset of what
    /// [`LevelData::cell_value`] and [`LevelData::vertex_value`] look up.
    pub fn needed(
        h: &Hierarchy,
        index: &[BoxIndex],
        b: &crate::partition::Block,
        ghost: i64,
    ) -> Vec<(usize, usize)> {
        let l = b.level as usize;
        let samples = match h.centering() {
            Centering::Cell => b.bx.grow(ghost),
            Centering::Vertex => IBox::new(b.bx.lo, b.bx.hi.map(|v| v + 1)),
        };
        let widen = |_: usize, q: IBox| match h.centering() {
            Centering::Cell => q,
            Centering::Vertex => IBox::new(q.lo.map(|v| v - 1), q.hi.map(|v| v + 1)),
        };
        let same = index[l].candidates(&widen(l, samples));
        let mut out: Vec<(usize, usize)> = same.iter().map(|&p| (l, p)).collect();
        let inside = samples.intersect(&h.levels()[l].domain());
        let covered: u64 = same
            .iter()
            .map(|&p| {
                h.levels()[l].patches()[p]
                    .bx
                    .intersect(&inside)
                    .num_cells()
                    .unwrap_or(0)
            })
            .sum();
        let all_stored =
            h.centering() == Centering::Cell && covered == inside.num_cells().unwrap_or(0);
        if l == 0 || all_stored {
            return out;
        }
        let mut bx = inside;
        for coarse in (0..l).rev() {
            let r = h.levels()[coarse].ratio_to_next().unwrap_or([1; 3]);
            let dom = h.levels()[coarse].domain();
            bx = IBox::new(
                [0, 1, 2].map(|a| (bx.lo[a].div_euclid(r[a]) - 1).max(dom.lo[a])),
                [0, 1, 2].map(|a| ((bx.hi[a] - 1).div_euclid(r[a]) + 2).min(dom.hi[a])),
            );
            out.extend(
                index[coarse]
                    .candidates(&widen(coarse, bx))
                    .into_iter()
                    .map(|p| (coarse, p)),
            );
        }
        out
    }

    /// The values of patch `p` of level `l`, x fastest, as read.
    pub(crate) fn patch_values(&self, l: usize, p: usize) -> &[f32] {
        &self.values[l][p]
    }

    /// The box of samples a patch holds (its cells, or its vertices as a box one larger).
    pub(super) fn sample_box(&self, bx: &IBox) -> IBox {
        match self.h.centering() {
            Centering::Cell => *bx,
            Centering::Vertex => IBox::new(bx.lo, bx.hi.map(|v| v + 1)),
        }
    }

    /// Patches of level `l` whose sample boxes may intersect `q`.
    pub(super) fn candidates(&self, l: usize, q: &IBox) -> Vec<usize> {
        // Vertex boxes reach one past the cell box: widen the query to match.
        let q = match self.h.centering() {
            Centering::Cell => *q,
            Centering::Vertex => IBox::new(q.lo.map(|v| v - 1), q.hi),
        };
        self.index[l].candidates(&q)
    }

    /// The stored sample at index `q` of level `l`, if a level-`l` patch holds it.
    pub(super) fn stored(&self, l: usize, q: [i64; 3]) -> Option<f32> {
        let patches = self.h.levels()[l].patches();
        let lookup = |p: usize| {
            let sb = self.sample_box(&patches[p].bx);
            sb.contains(q)
                .then(|| self.values[l][p][sb.linear_index(q)])
        };
        match self.h.centering() {
            Centering::Cell => self.index[l].near_point(q).find_map(lookup),
            // A vertex on a bin face may belong to a box binned only below it.
            Centering::Vertex => {
                let cell = IBox::new(q, q.map(|v| v + 1));
                self.candidates(l, &cell).into_iter().find_map(lookup)
            }
        }
    }

    /// True when every cell around vertex `v` of level `l` inside the domain is covered
    /// by a level-`l` patch, i.e. `v` is not on a coarse–fine interface.
    pub(super) fn vertex_interior(&self, l: usize, v: [i64; 3]) -> bool {
        let around =
            IBox::new(v.map(|x| x - 1), v.map(|x| x + 1)).intersect(&self.h.levels()[l].domain());
        let covered: u64 = self.index[l]
            .candidates(&around)
            .into_iter()
            .map(|p| {
                self.h.levels()[l].patches()[p]
                    .bx
                    .intersect(&around)
                    .num_cells()
                    .unwrap_or(0)
            })
            .sum();
        covered == around.num_cells().unwrap_or(0)
    }

    /// The value at cell `q` of level `l` (cell-centred data), clamped to the domain; a
    /// cell no level-`l` patch holds is interpolated trilinearly from the coarser level
    /// (extrapolated linearly where the coarse stencil would leave the domain).
    pub fn cell_value(&self, l: usize, q: [i64; 3]) -> f32 {
        let dom = self.h.levels()[l].domain();
        let q = [0, 1, 2].map(|a| q[a].clamp(dom.lo[a], dom.hi[a] - 1));
        if let Some(v) = self.stored(l, q) {
            return v;
        }
        // Level 0 covers the domain (validated), so l > 0 here.
        let r = self.h.levels()[l - 1]
            .ratio_to_next()
            .expect("a finer level has a ratio");
        let u = [0, 1, 2].map(|a| (q[a] as f64 + 0.5) / r[a] as f64 - 0.5);
        // Near the domain boundary the coarse stencil would leave the domain; shift it
        // inward and extrapolate linearly instead (at most half a coarse cell), so that
        // linear fields stay exact up to the boundary cells themselves.
        let coarse = self.h.levels()[l - 1].domain();
        let i0 = [0, 1, 2].map(|a| {
            (u[a].floor() as i64).clamp(coarse.lo[a], (coarse.hi[a] - 2).max(coarse.lo[a]))
        });
        let f = [0, 1, 2].map(|a| {
            if coarse.hi[a] - coarse.lo[a] < 2 {
                0.0
            } else {
                u[a] - i0[a] as f64
            }
        });
        self.weighted(i0, f, |c| self.cell_value(l - 1, c))
    }

    /// The value at vertex `v` of level `l` (vertex-centred data). Vertices on a
    /// coarse–fine interface take the coarser level's interpolated value, so that the
    /// fine face matches the coarse cell's face and no crack opens (paper §4.1).
    pub fn vertex_value(&self, l: usize, v: [i64; 3]) -> f32 {
        let dom = self.h.levels()[l].domain();
        let v = [0, 1, 2].map(|a| v[a].clamp(dom.lo[a], dom.hi[a]));
        if (l == 0 || self.vertex_interior(l, v))
            && let Some(x) = self.stored(l, v)
        {
            return x;
        }
        if l == 0 {
            // Unreachable for a validated hierarchy: level 0 holds every domain vertex.
            return 0.0;
        }
        let r = self.h.levels()[l - 1]
            .ratio_to_next()
            .expect("a finer level has a ratio");
        let u = [0, 1, 2].map(|a| v[a] as f64 / r[a] as f64);
        self.trilinear(u, |c| self.vertex_value(l - 1, c))
    }

    /// Trilinear interpolation at continuous sample index `u` of values given by `at`,
    /// skipping neighbours whose weight is zero (so exact sample positions never read
    /// outside the data).
    pub(crate) fn trilinear(&self, u: [f64; 3], at: impl Fn([i64; 3]) -> f32) -> f32 {
        let i0 = u.map(|x| x.floor() as i64);
        let f = [0, 1, 2].map(|a| u[a] - i0[a] as f64);
        self.weighted(i0, f, at)
    }

    /// Trilinear weights from corner `i0` with fractions `f` (outside `[0, 1]`
    /// extrapolates).
    fn weighted(&self, i0: [i64; 3], f: [f64; 3], at: impl Fn([i64; 3]) -> f32) -> f32 {
        let mut acc = 0.0f64;
        for corner in 0..8 {
            let o = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
            let w: f64 = (0..3)
                .map(|a| if o[a] == 1 { f[a] } else { 1.0 - f[a] })
                .product();
            if w != 0.0 {
                acc += w * at([0, 1, 2].map(|a| i0[a] + o[a] as i64)) as f64;
            }
        }
        acc as f32
    }
}
