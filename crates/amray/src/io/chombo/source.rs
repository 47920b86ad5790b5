//! The Chombo reader's lazy [`FieldSource`]: a box's component is the run of
//! `data:datatype=0` from the box's offset plus the component times its stored cells,
//! read when asked for, its ghost layer cut away. The one HDF5 file stays open.
//! Every error names the level and box.

use std::path::PathBuf;
use std::sync::Arc;

use hdf5_reader::Hdf5File;

use super::layout::DATA;
use super::temperature::Recipe;
use crate::io::hdf5::{self, Slab};
use crate::{Error, FieldArray, FieldSource, IBox, Result};

/// What one of the hierarchy's fields is.
#[derive(Clone, Debug)]
pub(super) enum Field {
    /// Component `n` of the file.
    Stored(usize),
    /// Computed from two components.
    Temperature(Recipe),
}

/// Where a level's boxes are in its `data:datatype=0`.
#[derive(Clone, Debug)]
pub(super) struct LevelData {
    /// The group, `level_N`.
    pub name: String,
    /// Per box, its valid cells.
    pub valid: Vec<IBox>,
    /// Per box, the cells stored: valid cells and ghost layer.
    pub stored: Vec<IBox>,
    /// Per box, where its first component starts.
    pub starts: Vec<u64>,
}

/// Field data of a Chombo file, read on demand.
pub(super) struct ChomboSource {
    /// The file.
    pub path: PathBuf,
    /// The file, open.
    pub file: Arc<Hdf5File>,
    /// Per level.
    pub levels: Vec<LevelData>,
    /// Per field of the hierarchy.
    pub fields: Vec<Field>,
}

impl std::fmt::Debug for ChomboSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // An open HDF5 handle has no useful Debug form.
        f.debug_struct("ChomboSource")
            .field("path", &self.path)
            .field("levels", &self.levels)
            .field("fields", &self.fields)
            .finish_non_exhaustive()
    }
}

impl ChomboSource {
    fn component(&self, lev: &LevelData, b: usize, c: usize) -> Result<FieldArray> {
        let path = &self.path;
        let group = hdf5::group(&self.file, path, &lev.name)?;
        let ds = hdf5::dataset(&group, path, &lev.name, DATA)?;
        let stored = &lev.stored[b];
        let cells = stored.num_cells().unwrap_or(0);
        let start = lev.starts[b] + c as u64 * cells;
        let object = format!("/{}/{DATA}", lev.name);
        hdf5::read_slab(
            &ds,
            path,
            &object,
            &[Slab::Range(start, start + cells)],
            stored,
            &lev.valid[b],
        )
    }
}

impl FieldSource for ChomboSource {
    fn read(&self, level: usize, patch: usize, field: usize) -> Result<FieldArray> {
        let (Some(lev), Some(kind)) = (self.levels.get(level), self.fields.get(field)) else {
            return Err(Error::format(
                &self.path,
                format!("no field {field} on level {level}"),
            ));
        };
        if patch >= lev.valid.len() {
            return Err(Error::format(
                &self.path,
                format!("no box {patch} on level {level}"),
            ));
        }
        let result = match kind {
            Field::Stored(c) => self.component(lev, patch, *c),
            Field::Temperature(r) => self.component(lev, patch, r.density).and_then(|d| {
                let p = self.component(lev, patch, r.pressure)?;
                Ok(r.apply(&d, &p))
            }),
        };
        result.map_err(|e| Error::InPatch {
            origin: self.path.display().to_string(),
            level,
            patch,
            name: format!("Chombo box {patch} of /{}", lev.name),
            cause: Box::new(e),
        })
    }
}
