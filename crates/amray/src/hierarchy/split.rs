//! Patches split into boxes of at most a given size per side, as AMReX's
//! `max_grid_size` chops a level: the same cells and values in smaller patches, so that
//! a renderer under a memory budget never needs one huge patch at once. The split
//! hierarchy reads through the original source, one parent patch per field kept at a
//! time per caller, so that writing its sub-boxes in order reads each parent once.

use std::sync::{Arc, Mutex};

use super::{Centering, FieldArray, FieldSource, Hierarchy, HierarchyDesc, IBox};
use crate::{Error, Result};

/// Parents kept for their sub-boxes' reads (one per thread of a typical machine, and
/// some).
const KEPT_PARENTS: usize = 8;

impl Hierarchy {
    /// The same hierarchy with every patch split into boxes of at most `max` cells per
    /// side, cut at multiples of `max` in each level's index space (so that, with `max`
    /// a multiple of every refinement ratio, finer patches stay aligned). A hierarchy
    /// whose patches are all small enough is returned as it is.
    pub fn split_patches(&self, max: i64) -> Result<Hierarchy> {
        if max < 1 {
            return Err(Error::InvalidSetting {
                setting: "max grid size".into(),
                what: format!("{max} must be at least 1"),
            });
        }
        if let Some(r) = self
            .levels
            .iter()
            .filter_map(|l| l.ratio_to_next)
            .flatten()
            .find(|&r| max % r != 0)
        {
            return Err(Error::InvalidSetting {
                setting: "max grid size".into(),
                what: format!(
                    "{max} must be a multiple of every refinement ratio (here {r}), so that \
                     the cut patches stay aligned to the coarser levels"
                ),
            });
        }
        let mut parents = Vec::with_capacity(self.levels.len());
        let mut patches = Vec::with_capacity(self.levels.len());
        for level in &self.levels {
            let mut own = Vec::new();
            let mut boxes = Vec::new();
            for (p, patch) in level.patches.iter().enumerate() {
                for bx in chop(patch.bx, max) {
                    own.push((p, bx));
                    boxes.push(bx);
                }
            }
            parents.push(own);
            patches.push(boxes);
        }
        if parents
            .iter()
            .zip(&self.levels)
            .all(|(o, l)| o.len() == l.patches.len())
        {
            return Ok(self.clone());
        }
        let desc = HierarchyDesc {
            origin: self.origin.clone(),
            geometry: self.geometry,
            ratios: self.levels.iter().filter_map(|l| l.ratio_to_next).collect(),
            patches,
            fields: self.fields.clone(),
            centering: self.centering,
            time: self.time,
        };
        let source = SplitSource {
            original: self.clone(),
            parents,
            kept: Mutex::new(Vec::new()),
        };
        Hierarchy::new(desc, Arc::new(source))
    }
}

/// `bx` cut at the multiples of `max` on every axis.
fn chop(bx: IBox, max: i64) -> Vec<IBox> {
    let cuts = |a: usize| {
        let mut at = vec![bx.lo[a]];
        let mut next = (bx.lo[a].div_euclid(max) + 1) * max;
        while next < bx.hi[a] {
            at.push(next);
            next += max;
        }
        at.push(bx.hi[a]);
        at
    };
    let (x, y, z) = (cuts(0), cuts(1), cuts(2));
    let mut out = Vec::new();
    for k in z.windows(2) {
        for j in y.windows(2) {
            for i in x.windows(2) {
                out.push(IBox::new([i[0], j[0], k[0]], [i[1], j[1], k[1]]));
            }
        }
    }
    out
}

/// Which field of which parent patch an array is.
type ParentKey = (usize, usize, usize);

/// Reads a sub-box from its parent patch in the original hierarchy.
#[derive(Debug)]
struct SplitSource {
    original: Hierarchy,
    /// Per level, per split patch: its parent's index and its own box.
    parents: Vec<Vec<(usize, IBox)>>,
    /// Parents read lately, newest last.
    kept: Mutex<Vec<(ParentKey, Arc<FieldArray>)>>,
}

impl SplitSource {
    fn parent(&self, level: usize, parent: usize, field: usize) -> Result<Arc<FieldArray>> {
        let key = (level, parent, field);
        let mut kept = self.kept.lock().expect("split source lock");
        if let Some(i) = kept.iter().position(|(k, _)| *k == key) {
            let entry = kept.remove(i);
            let a = entry.1.clone();
            kept.push(entry);
            return Ok(a);
        }
        let a = Arc::new(self.original.read_field_native(level, parent, field)?);
        if kept.len() == KEPT_PARENTS {
            kept.remove(0);
        }
        kept.push((key, a.clone()));
        Ok(a)
    }
}

impl FieldSource for SplitSource {
    fn read(&self, level: usize, patch: usize, field: usize) -> Result<FieldArray> {
        let (parent, bx) = self.parents[level][patch];
        let whole = self.parent(level, parent, field)?;
        let c = self.original.centering;
        let samples = |b: &IBox| match c {
            Centering::Cell => *b,
            Centering::Vertex => IBox::new(b.lo, b.hi.map(|v| v + 1)),
        };
        let (from, to) = (
            samples(&self.original.levels[level].patches[parent].bx),
            samples(&bx),
        );
        Ok(match whole.as_ref() {
            FieldArray::F32(v) => FieldArray::F32(cut(v, &from, &to)),
            FieldArray::F64(v) => FieldArray::F64(cut(v, &from, &to)),
        })
    }
}

/// The samples of box `to` out of `values` over box `from` (x fastest).
fn cut<T: Copy>(values: &[T], from: &IBox, to: &IBox) -> Vec<T> {
    let n = to.num_cells().unwrap_or(0) as usize;
    let mut out = Vec::with_capacity(n);
    let row = (to.hi[0] - to.lo[0]) as usize;
    for k in to.lo[2]..to.hi[2] {
        for j in to.lo[1]..to.hi[1] {
            let s = from.linear_index([to.lo[0], j, k]);
            out.extend_from_slice(&values[s..s + row]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{analytic_hierarchy, random_desc};

    #[test]
    fn split_patches_hold_the_same_values_at_the_same_cells() {
        for centering in [Centering::Cell, Centering::Vertex] {
            let mut d = random_desc(11, 3, centering);
            d.fields = vec!["density".into()];
            let h = analytic_hierarchy(d, vec![Arc::new(|x, _| 1.0 + x[0] + 10.0 * x[1] * x[2])])
                .unwrap();
            let s = h.split_patches(4).unwrap();
            assert!(
                s.num_patches() > h.num_patches(),
                "{centering:?}: nothing split"
            );
            for (l, (a, b)) in h.levels().iter().zip(s.levels()).enumerate() {
                assert_eq!(a.num_cells(), b.num_cells(), "level {l}");
                for (p, patch) in b.patches().iter().enumerate() {
                    assert!((0..3).all(|ax| patch.bx.size()[ax] <= 4));
                    let parent = a
                        .patches()
                        .iter()
                        .position(|q| q.bx.intersect(&patch.bx) == patch.bx)
                        .unwrap();
                    let whole = h.read_field(l, parent, "density").unwrap();
                    let part = s.read_field(l, p, "density").unwrap();
                    let sb = |b: &IBox| match centering {
                        Centering::Cell => *b,
                        Centering::Vertex => IBox::new(b.lo, b.hi.map(|v| v + 1)),
                    };
                    let (from, to) = (sb(&a.patches()[parent].bx), sb(&patch.bx));
                    let mut i = 0;
                    for k in to.lo[2]..to.hi[2] {
                        for j in to.lo[1]..to.hi[1] {
                            for x in to.lo[0]..to.hi[0] {
                                assert_eq!(part[i], whole[from.linear_index([x, j, k])]);
                                i += 1;
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_size_below_one_is_refused() {
        let mut d = random_desc(2, 2, Centering::Cell);
        d.fields = vec!["density".into()];
        let h = analytic_hierarchy(d, vec![Arc::new(|_, _| 1.0)]).unwrap();
        assert!(matches!(
            h.split_patches(0),
            Err(Error::InvalidSetting { .. })
        ));
        if let Some(r) = h.levels()[0].ratio_to_next() {
            let e = h.split_patches(r[0] * 3 + 1).unwrap_err().to_string();
            assert!(e.contains("multiple of every refinement ratio"), "{e}");
        }
    }
}
