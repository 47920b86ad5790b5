//! Bricks (docs/design.md §2, §5): per-block sample arrays with a ghost layer, so that sampling
//! inside a block never looks outside its own array and no seam appears at patch or
//! level boundaries.
//!
//! Cell-centred bricks hold the block's cells grown by `ghost` cells; ghosts come from
//! same-level patches where they exist, else from the coarser level interpolated
//! trilinearly, and are clamped (edge values repeated) outside the domain.
//! Vertex-centred bricks hold the block's vertices; vertices on a coarse–fine interface
//! (dangling nodes) take the coarser level's interpolated values.

mod histogram;
mod level_data;
mod macrocell;

pub use histogram::{Histogram, MAX_BINS};
pub use level_data::LevelData;
pub use macrocell::{MACRO_SHIFT, MacroGrid};

use std::sync::Arc;

use rayon::prelude::*;

use crate::optics::ValueSpace;
use crate::partition::{Block, Partition};
use crate::{Centering, Hierarchy, IBox, Result};

/// The samples of one block.
#[derive(Clone, Debug, PartialEq)]
pub struct Brick {
    /// Index box of the samples (cells grown by the ghost layer, or vertices) in the
    /// block's level.
    pub samples: IBox,
    /// Sample values, x fastest.
    pub values: Vec<f32>,
    /// Smallest sample value (NaN-free data assumed; NaNs are ignored).
    pub min: f32,
    /// Largest sample value.
    pub max: f32,
    /// Value ranges of 8³ groups of samples, for skipping inside the block.
    pub macros: MacroGrid,
}

impl Brick {
    /// Samples along each axis.
    pub fn dims(&self) -> [usize; 3] {
        self.samples.size().map(|v| v as usize)
    }
}

/// Bricks of every block of a partition, for one field. Bricks are shared, so that an
/// out-of-core renderer can assemble a region's set from its cache without copying
/// samples; a brick a set does not hold has its summary only (no values).
#[derive(Clone, Debug)]
pub struct Bricks {
    bricks: Vec<Arc<Brick>>,
    ghost: i64,
    centering: Centering,
    data_range: [f64; 2],
}

impl Bricks {
    /// True when `other` has bricks of the same sample boxes, so that one brick
    /// coordinate addresses the same point in both.
    pub fn same_layout(&self, other: &Bricks) -> bool {
        self.centering == other.centering
            && self.bricks.len() == other.bricks.len()
            && self
                .bricks
                .iter()
                .zip(&other.bricks)
                .all(|(a, b)| a.samples == b.samples)
    }

    /// Build the bricks of field `field` with `ghost` ghost cells (cell-centred data; 1 is
    /// enough for trilinear sampling, 0 for nearest).
    pub fn build(h: &Hierarchy, part: &Partition, field: usize, ghost: i64) -> Result<Bricks> {
        let data = LevelData::load(h, field)?;
        let bricks = part
            .blocks()
            .par_iter()
            .map(|b| Arc::new(block_brick(&data, b, ghost)))
            .collect();
        let data_range = data
            .values
            .par_iter()
            .flat_map(|level| level.par_iter())
            .map(|v| {
                v.iter()
                    .filter(|x| x.is_finite())
                    .fold([f64::INFINITY, f64::NEG_INFINITY], |r, &x| {
                        [r[0].min(x as f64), r[1].max(x as f64)]
                    })
            })
            .reduce(
                || [f64::INFINITY, f64::NEG_INFINITY],
                |a, b| [a[0].min(b[0]), a[1].max(b[1])],
            );
        Ok(Bricks {
            bricks,
            ghost,
            centering: h.centering(),
            data_range,
        })
    }

    /// The same bricks with every value mapped into `space` (ranges recomputed).
    pub fn mapped(&self, space: ValueSpace) -> Bricks {
        let bricks = self
            .bricks
            .par_iter()
            .map(|b| Arc::new(b.mapped(space)))
            .collect();
        Bricks {
            bricks,
            ..self.clone_empty()
        }
    }

    fn clone_empty(&self) -> Bricks {
        Bricks {
            bricks: Vec::new(),
            ghost: self.ghost,
            centering: self.centering,
            data_range: self.data_range,
        }
    }

    /// Smallest and largest finite value of the field's stored data (ghosts excluded):
    /// the default transfer-function range.
    pub fn data_range(&self) -> [f64; 2] {
        self.data_range
    }

    /// The brick of block `i`.
    pub fn get(&self, i: usize) -> &Brick {
        &self.bricks[i]
    }

    /// All bricks, in block order.
    pub fn all(&self) -> &[Arc<Brick>] {
        &self.bricks
    }

    /// These bricks with some replaced by `(block, brick)` (a region's loaded bricks over
    /// the summaries of the rest).
    pub(crate) fn with_replaced(&self, bricks: Vec<(u32, Arc<Brick>)>) -> Bricks {
        let mut out = self.clone();
        for (b, brick) in bricks {
            out.bricks[b as usize] = brick;
        }
        out
    }

    /// Bricks assembled from shared ones (an out-of-core region's set), with the
    /// layout's ghost layer, centering and the field's data range.
    pub(crate) fn from_shared(
        bricks: Vec<Arc<Brick>>,
        ghost: i64,
        centering: Centering,
        data_range: [f64; 2],
    ) -> Bricks {
        Bricks {
            bricks,
            ghost,
            centering,
            data_range,
        }
    }

    /// Ghost cells around each cell-centred brick.
    pub fn ghost(&self) -> i64 {
        self.ghost
    }

    /// Where the samples sit.
    pub fn centering(&self) -> Centering {
        self.centering
    }
}

impl Brick {
    /// The same brick with every value mapped into `space` (ranges recomputed).
    pub fn mapped(&self, space: ValueSpace) -> Brick {
        finish(
            self.samples,
            self.values.iter().map(|&v| space.map(v)).collect(),
        )
    }

    /// The brick without its values: its box, range and macrocell ranges, which is
    /// what classification needs (an out-of-core renderer keeps these for every block).
    pub fn summary(&self) -> Brick {
        Brick {
            samples: self.samples,
            values: Vec::new(),
            min: self.min,
            max: self.max,
            macros: self.macros.clone(),
        }
    }

    /// Bytes of its sample values.
    pub fn value_bytes(&self) -> u64 {
        (self.values.len() * std::mem::size_of::<f32>()) as u64
    }
}

/// The brick of block `b` from `data` (which must hold every patch the block's samples
/// and ghost layer are read from).
pub(crate) fn block_brick(data: &LevelData, b: &Block, ghost: i64) -> Brick {
    match data.h.centering() {
        Centering::Cell => cell_brick(data, b, ghost),
        Centering::Vertex => vertex_brick(data, b),
    }
}

fn finish(samples: IBox, values: Vec<f32>) -> Brick {
    let (min, max) = values
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let macros = MacroGrid::build(&values, samples.size().map(|v| v as usize));
    Brick {
        samples,
        values,
        min,
        max,
        macros,
    }
}

/// Copy what same-level patches hold into `values` over `samples`, marking `filled`.
fn copy_same_level(
    data: &LevelData,
    l: usize,
    samples: &IBox,
    values: &mut [f32],
    filled: &mut [bool],
) {
    let patches = data.h.levels()[l].patches();
    for p in data.candidates(l, samples) {
        let src_box = data.sample_box(&patches[p].bx);
        let cut = src_box.intersect(samples);
        if cut.is_empty() {
            continue;
        }
        let src = &data.values[l][p];
        for k in cut.lo[2]..cut.hi[2] {
            for j in cut.lo[1]..cut.hi[1] {
                let s0 = src_box.linear_index([cut.lo[0], j, k]);
                let d0 = samples.linear_index([cut.lo[0], j, k]);
                let n = (cut.hi[0] - cut.lo[0]) as usize;
                values[d0..d0 + n].copy_from_slice(&src[s0..s0 + n]);
                filled[d0..d0 + n].fill(true);
            }
        }
    }
}

fn cell_brick(data: &LevelData, b: &Block, ghost: i64) -> Brick {
    let l = b.level as usize;
    let samples = b.bx.grow(ghost);
    let n = samples.num_cells().unwrap_or(0) as usize;
    let mut values = vec![0.0f32; n];
    let mut filled = vec![false; n];
    copy_same_level(data, l, &samples, &mut values, &mut filled);
    if filled.iter().any(|f| !f) {
        for_each_index(&samples, |q, i| {
            if !filled[i] {
                values[i] = data.cell_value(l, q);
            }
        });
    }
    finish(samples, values)
}

fn vertex_brick(data: &LevelData, b: &Block) -> Brick {
    let l = b.level as usize;
    let samples = IBox::new(b.bx.lo, b.bx.hi.map(|v| v + 1));
    let n = samples.num_cells().unwrap_or(0) as usize;
    let mut values = vec![0.0f32; n];
    let mut filled = vec![false; n];
    copy_same_level(data, l, &samples, &mut values, &mut filled);
    if l > 0 {
        // Only vertices on the patch's own boundary can sit on a coarse–fine interface.
        let patch = data.h.levels()[l].patches()[b.patch as usize].bx;
        for_each_index(&samples, |v, i| {
            let on_patch_face = (0..3).any(|a| v[a] == patch.lo[a] || v[a] == patch.hi[a]);
            if !filled[i] || (on_patch_face && !data.vertex_interior(l, v)) {
                values[i] = data.vertex_value(l, v);
            }
        });
    }
    finish(samples, values)
}

fn for_each_index(bx: &IBox, mut f: impl FnMut([i64; 3], usize)) {
    let mut i = 0;
    for k in bx.lo[2]..bx.hi[2] {
        for j in bx.lo[1]..bx.hi[1] {
            for x in bx.lo[0]..bx.hi[0] {
                f([x, j, k], i);
                i += 1;
            }
        }
    }
}
