//! The synthetic hierarchy's [`FieldSource`]: fields are computed from the analytic
//! [`Model`] when a patch is read, never stored.
//!
//! Every value is a *point sample* of the model, rounded to f32, at the sample position
//! given by [`sample_position`] (cell centres, or cell corners for vertex centering), so
//! a test can recompute any stored value exactly.

use super::grid;
use super::model::{Model, Sample};
use crate::{Centering, Error, FieldArray, FieldSource, HierarchyDesc, IBox, Result};

/// The fields of a synthetic hierarchy, in the order the source numbers them: gas
/// density (units of the mean), temperature (K), and the patch's refinement level.
pub const FIELDS: [&str; 3] = ["density", "temperature", "level"];

/// Physical position of sample `index` of a level with spacing `dx`:
/// `prob_lo + (index + 0.5) * dx` for cell centering, `prob_lo + index * dx` for vertex
/// centering (vertex `i` is the low corner of cell `i`), per axis, in f64.
#[inline]
pub fn sample_position(
    prob_lo: [f64; 3],
    dx: [f64; 3],
    centering: Centering,
    index: [i64; 3],
) -> [f64; 3] {
    let shift = match centering {
        Centering::Cell => 0.5,
        Centering::Vertex => 0.0,
    };
    [0, 1, 2].map(|a| prob_lo[a] + (index[a] as f64 + shift) * dx[a])
}

/// The x positions of the `n` samples of the row from index `start`, and the row's
/// y and z, all as [`sample_position`] gives them.
pub(crate) fn row_positions(
    start: [i64; 3],
    n: usize,
    at: impl Fn([i64; 3]) -> [f64; 3],
) -> (Vec<f64>, f64, f64) {
    let p = at(start);
    let xs = (0..n as i64)
        .map(|i| at([start[0] + i, start[1], start[2]])[0])
        .collect();
    (xs, p[1], p[2])
}

/// Evaluates the model on a hierarchy's patches.
#[derive(Debug)]
pub struct SynthSource {
    origin: String,
    model: Model,
    prob_lo: [f64; 3],
    /// Spacing per level.
    dx: Vec<[f64; 3]>,
    /// Patch boxes per level.
    patches: Vec<Vec<IBox>>,
    centering: Centering,
}

impl SynthSource {
    /// A source for the patches of `desc`, with the spacing of each level derived
    /// from its geometry and ratios exactly as [`Hierarchy::new`] derives it.
    ///
    /// [`Hierarchy::new`]: crate::Hierarchy::new
    pub fn new(model: Model, desc: &HierarchyDesc) -> SynthSource {
        let mut dx = vec![desc.geometry.dx0()];
        for r in &desc.ratios {
            let d = dx[dx.len() - 1];
            dx.push([0, 1, 2].map(|a| d[a] / r[a] as f64));
        }
        SynthSource {
            origin: desc.origin.clone(),
            model,
            prob_lo: desc.geometry.prob_lo,
            dx,
            patches: desc.patches.clone(),
            centering: desc.centering,
        }
    }

    /// The model the values come from.
    pub fn model(&self) -> &Model {
        &self.model
    }
}

impl FieldSource for SynthSource {
    fn read(&self, level: usize, patch: usize, field: usize) -> Result<FieldArray> {
        let Some(bx) = self.patches.get(level).and_then(|l| l.get(patch)) else {
            return Err(Error::UnknownName {
                kind: "synthetic patch",
                name: format!("level {level} patch {patch}"),
                choices: self
                    .patches
                    .iter()
                    .enumerate()
                    .map(|(l, p)| format!("level {l}: patches 0..{}", p.len()))
                    .collect(),
            });
        };
        let dims = self.centering.sample_dims(bx);
        let (lo, dx, c) = (self.prob_lo, self.dx[level], self.centering);
        let at = |i: [i64; 3]| sample_position(lo, dx, c, i);
        let values = match field {
            0 => grid::fill_rows(bx.lo, dims, |start, row: &mut [f32]| {
                let (xs, y, z) = row_positions(start, row.len(), at);
                let mut s = vec![Sample::default(); row.len()];
                self.model.sample_row(&xs, y, z, &mut s);
                for (v, s) in row.iter_mut().zip(&s) {
                    *v = s.density as f32;
                }
            }),
            1 => grid::fill(bx.lo, dims, |i| self.model.temperature(at(i)) as f32),
            2 => vec![level as f32; dims.iter().product::<i64>() as usize],
            _ => {
                return Err(Error::UnknownField {
                    origin: self.origin.clone(),
                    name: format!("#{field}"),
                    available: FIELDS.iter().map(|s| s.to_string()).collect(),
                });
            }
        };
        Ok(FieldArray::F32(values))
    }
}
