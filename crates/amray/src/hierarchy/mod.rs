//! The AMR hierarchy (docs/design.md §3): levels of disjoint patches, per-level refinement
//! ratios, the domain geometry, and named scalar fields behind a lazy [`FieldSource`].
//!
//! A [`Hierarchy`] can only be made by [`Hierarchy::new`], which checks every structural
//! rule (ratios, domain, patch sizes, overlaps, proper nesting), so code that holds one
//! may rely on them. Field values are checked when they are read.

mod box_index;
mod field;
mod geometry;
mod ibox;
mod level;
mod split;
mod validate;

use std::sync::Arc;

use rayon::prelude::*;

pub use box_index::BoxIndex;
pub use field::{FieldArray, FieldSource, FieldStats};
pub use geometry::{Centering, Geometry};
pub use ibox::IBox;
pub use level::{Level, Patch};
pub use validate::MAX_PATCH_SAMPLES;

use crate::{Error, Result};

/// Everything a reader knows about a hierarchy before it is checked.
#[derive(Debug, Clone)]
pub struct HierarchyDesc {
    /// A name for error messages: the dataset's path, or `synth:<preset>`.
    pub origin: String,
    /// Domain geometry; `domain` is level 0's index box.
    pub geometry: Geometry,
    /// Refinement ratio from level `l` to `l + 1`, per axis; one entry fewer than levels.
    pub ratios: Vec<[i64; 3]>,
    /// Patch boxes per level.
    pub patches: Vec<Vec<IBox>>,
    /// Field names, in the order the source numbers them.
    pub fields: Vec<String>,
    /// Where the samples sit.
    pub centering: Centering,
    /// Simulation time of the output.
    pub time: f64,
}

/// A checked AMR hierarchy with lazily read field data.
#[derive(Debug, Clone)]
pub struct Hierarchy {
    origin: String,
    geometry: Geometry,
    levels: Vec<Level>,
    fields: Vec<String>,
    centering: Centering,
    time: f64,
    source: Arc<dyn FieldSource>,
}

impl Hierarchy {
    /// Check `desc` and pair it with the source of its field data.
    pub fn new(desc: HierarchyDesc, source: Arc<dyn FieldSource>) -> Result<Hierarchy> {
        validate::structure(&desc)?;
        let dx0 = desc.geometry.dx0();
        let mut levels = Vec::with_capacity(desc.patches.len());
        let mut domain = desc.geometry.domain;
        let mut dx = dx0;
        for (l, boxes) in desc.patches.iter().enumerate() {
            let ratio_to_next = desc.ratios.get(l).copied();
            levels.push(Level {
                domain,
                dx,
                ratio_to_next,
                patches: boxes.iter().map(|&bx| Patch { bx }).collect(),
            });
            if let Some(r) = ratio_to_next {
                domain = domain.refine(r);
                dx = [0, 1, 2].map(|a| dx[a] / r[a] as f64);
            }
        }
        Ok(Hierarchy {
            origin: desc.origin,
            geometry: desc.geometry,
            levels,
            fields: desc.fields,
            centering: desc.centering,
            time: desc.time,
            source,
        })
    }

    /// The dataset's name for messages (path or `synth:<preset>`).
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// Domain geometry.
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// Levels from coarsest (0) to finest.
    pub fn levels(&self) -> &[Level] {
        &self.levels
    }

    /// Field names.
    pub fn fields(&self) -> &[String] {
        &self.fields
    }

    /// Cell- or vertex-centred samples.
    pub fn centering(&self) -> Centering {
        self.centering
    }

    /// Simulation time of this output.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Total number of patches over all levels.
    pub fn num_patches(&self) -> usize {
        self.levels.iter().map(|l| l.patches.len()).sum()
    }

    /// Index of the field called `name`, or a typed error listing the fields.
    pub fn field_index(&self, name: &str) -> Result<usize> {
        self.fields
            .iter()
            .position(|f| f == name)
            .ok_or_else(|| Error::UnknownField {
                origin: self.origin.clone(),
                name: name.to_string(),
                available: self.fields.clone(),
            })
    }

    /// Read one field of one patch in its stored precision, checking its length.
    pub fn read_field_native(
        &self,
        level: usize,
        patch: usize,
        field: usize,
    ) -> Result<FieldArray> {
        let bx = self.levels[level].patches[patch].bx;
        let expected = self.centering.num_samples(&bx).unwrap_or(u64::MAX);
        let data = self.source.read(level, patch, field)?;
        if data.len() as u64 != expected {
            return Err(Error::SizeMismatch {
                origin: self.origin.clone(),
                level,
                patch,
                field: self.fields[field].clone(),
                expected,
                found: data.len() as u64,
            });
        }
        Ok(data)
    }

    /// Read one field of one patch as f32 (x fastest).
    pub fn read_field(&self, level: usize, patch: usize, name: &str) -> Result<Vec<f32>> {
        let field = self.field_index(name)?;
        Ok(self.read_field_native(level, patch, field)?.into_f32())
    }

    /// Min, max and non-finite count of a field over every patch of every level
    /// (read in parallel, one patch at a time).
    pub fn field_stats(&self, field: usize) -> Result<FieldStats> {
        let jobs: Vec<(usize, usize)> = self
            .levels
            .iter()
            .enumerate()
            .flat_map(|(l, lev)| (0..lev.patches.len()).map(move |p| (l, p)))
            .collect();
        jobs.par_iter()
            .map(|&(l, p)| {
                self.read_field_native(l, p, field)
                    .map(|a| FieldStats::of(&a))
            })
            .try_reduce(|| FieldStats::EMPTY, |a, b| Ok(a.merge(b)))
    }

    /// Read every field of every patch and fail on the first non-finite value found.
    pub fn validate_data(&self) -> Result<()> {
        for field in 0..self.fields.len() {
            for (l, lev) in self.levels.iter().enumerate() {
                for p in 0..lev.patches.len() {
                    let s = FieldStats::of(&self.read_field_native(l, p, field)?);
                    if s.non_finite > 0 {
                        return Err(Error::NonFinite {
                            origin: self.origin.clone(),
                            level: l,
                            patch: p,
                            field: self.fields[field].clone(),
                            count: s.non_finite,
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// Fraction of each level's domain covered by its patches.
    pub fn covered_fraction(&self, level: usize) -> f64 {
        let lev = &self.levels[level];
        lev.num_cells() as f64 / lev.domain.num_cells().unwrap_or(u64::MAX) as f64
    }

    /// Bytes of field data (all fields, all patches) at `bytes_per_value`.
    pub fn field_bytes(&self, bytes_per_value: u64) -> u64 {
        let samples: u64 = self
            .levels
            .iter()
            .flat_map(|l| l.patches.iter())
            .map(|p| self.centering.num_samples(&p.bx).unwrap_or(0))
            .sum();
        samples * self.fields.len() as u64 * bytes_per_value
    }
}
