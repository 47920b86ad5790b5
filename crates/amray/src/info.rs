//! What a dataset holds — levels, patches, cells, coverage, fields with their ranges,
//! bytes of field data — as one serialisable record: the schema of `amray info --json`,
//! made here so that every front end (the CLI, the Python module's `Hierarchy.info()`)
//! reports the same thing.

use serde::Serialize;

use crate::io::Dataset;
use crate::{Centering, Result};

/// A dataset's summary, as `amray info --json` prints it.
#[derive(Clone, Debug, Serialize)]
pub struct DatasetInfo {
    /// The dataset's name (path or `synth:<preset>`).
    pub origin: String,
    /// The format's name.
    pub format: String,
    /// What the reader computed or found besides the hierarchy.
    pub notes: Vec<String>,
    /// Level 0's cells per axis.
    pub domain: [i64; 3],
    /// The domain's low corner.
    pub prob_lo: [f64; 3],
    /// The domain's high corner.
    pub prob_hi: [f64; 3],
    /// Simulation time.
    pub time: f64,
    /// Where samples sit.
    pub centering: Centering,
    /// One entry per level, coarsest first.
    pub levels: Vec<LevelInfo>,
    /// One entry per field, in the hierarchy's order.
    pub fields: Vec<FieldInfo>,
    /// Patches on all levels.
    pub patches: usize,
    /// Bytes of all field data as f32.
    pub field_bytes: u64,
    /// Seconds from the caller's start (opening included) to the end of the summary.
    pub seconds: f64,
}

/// One level of a [`DatasetInfo`].
#[derive(Clone, Debug, Serialize)]
pub struct LevelInfo {
    /// The level's number, 0 the coarsest.
    pub level: usize,
    /// The refinement ratio to the next level (x's, as yt and AMReX report it).
    pub ratio_to_next: Option<i64>,
    /// Its patches.
    pub patches: usize,
    /// Cells in its patches.
    pub cells: u64,
    /// The fraction of the level's cells a finer level covers.
    pub covered_fraction: f64,
    /// Cell spacing.
    pub dx: [f64; 3],
}

/// One field of a [`DatasetInfo`].
#[derive(Clone, Debug, Serialize)]
pub struct FieldInfo {
    /// The field's name.
    pub name: String,
    /// Smallest finite value.
    pub min: f64,
    /// Largest finite value.
    pub max: f64,
    /// Count of NaN and infinite values.
    pub non_finite: u64,
}

impl DatasetInfo {
    /// Summarise `ds`, reading every field once for its range; `start` is when the
    /// caller began (before opening), for [`DatasetInfo::seconds`].
    pub fn collect(ds: &Dataset, start: std::time::Instant) -> Result<DatasetInfo> {
        let h = &ds.hierarchy;
        let levels = h
            .levels()
            .iter()
            .enumerate()
            .map(|(l, lev)| LevelInfo {
                level: l,
                // Ratios are reported as one number, like yt and AMReX do, when isotropic.
                ratio_to_next: lev.ratio_to_next().map(|r| r[0]),
                patches: lev.patches().len(),
                cells: lev.num_cells(),
                covered_fraction: h.covered_fraction(l),
                dx: lev.dx(),
            })
            .collect();
        let mut fields = Vec::new();
        for (i, name) in h.fields().iter().enumerate() {
            let s = h.field_stats(i)?;
            fields.push(FieldInfo {
                name: name.clone(),
                min: s.min,
                max: s.max,
                non_finite: s.non_finite,
            });
        }
        let g = h.geometry();
        Ok(DatasetInfo {
            origin: h.origin().to_string(),
            format: ds.format_name().to_string(),
            notes: ds.notes.clone(),
            domain: g.domain.size(),
            prob_lo: g.prob_lo,
            prob_hi: g.prob_hi,
            time: h.time(),
            centering: h.centering(),
            levels,
            fields,
            patches: h.num_patches(),
            field_bytes: h.field_bytes(4),
            seconds: start.elapsed().as_secs_f64(),
        })
    }
}
