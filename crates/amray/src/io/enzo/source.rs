//! The Enzo reader's lazy [`FieldSource`]: it knows each grid's file, group and boxes,
//! and reads one dataset of one grid when it is asked for — or the few it needs to
//! derive a field. Opened HDF5 files are kept (a bounded number of them), since a
//! `.cpuNNNN` file holds many grids. Every error names the grid.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use hdf5_reader::Hdf5File;

use super::grid_data::GridData;
use super::temperature::Recipe;
use crate::io::hdf5;
use crate::{Error, FieldArray, FieldSource, Result};

/// Open files kept at once: well under the usual limit of 1024 descriptors.
const MAX_OPEN_FILES: usize = 64;

/// What one of the hierarchy's fields is.
#[derive(Clone, Debug)]
pub(super) enum FieldKind {
    /// A dataset of that name in every grid's group.
    Stored(String),
    /// Computed from stored fields (whose indices the recipe holds).
    Temperature(Recipe),
}

/// One grid: where its data are, and Enzo's number for it.
#[derive(Clone, Debug)]
pub(super) struct GridLoc {
    /// Enzo's grid number.
    pub id: u64,
    /// File, group and boxes.
    pub data: GridData,
}

/// Field data of an Enzo output, read on demand.
pub(super) struct EnzoSource {
    /// The parameter file, for messages.
    pub origin: String,
    /// Per level, per patch.
    pub grids: Vec<Vec<GridLoc>>,
    /// Per field of the hierarchy.
    pub fields: Vec<FieldKind>,
    /// Open `.cpuNNNN` files.
    pub files: Mutex<HashMap<PathBuf, Arc<Hdf5File>>>,
}

impl std::fmt::Debug for EnzoSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Open HDF5 handles have no useful Debug form; the grids say what matters.
        f.debug_struct("EnzoSource")
            .field("origin", &self.origin)
            .field("grids", &self.grids)
            .field("fields", &self.fields)
            .finish_non_exhaustive()
    }
}

impl EnzoSource {
    fn file(&self, g: &GridData) -> Result<Arc<Hdf5File>> {
        // A poisoned lock only means another read panicked; the map itself is fine.
        let mut files = self.files.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(f) = files.get(&g.file) {
            return Ok(f.clone());
        }
        let f = Arc::new(hdf5::open(&g.file)?);
        if files.len() >= MAX_OPEN_FILES {
            files.clear();
        }
        files.insert(g.file.clone(), f.clone());
        Ok(f)
    }

    fn stored(&self, g: &GridData, field: usize) -> Result<FieldArray> {
        match &self.fields[field] {
            FieldKind::Stored(name) => g.read(&*self.file(g)?, name),
            FieldKind::Temperature(_) => Err(Error::format(
                &g.file,
                "a derived field cannot be the input of another",
            )),
        }
    }
}

impl FieldSource for EnzoSource {
    fn read(&self, level: usize, patch: usize, field: usize) -> Result<FieldArray> {
        let (Some(loc), Some(kind)) = (
            self.grids.get(level).and_then(|l| l.get(patch)),
            self.fields.get(field),
        ) else {
            return Err(Error::format(
                &self.origin,
                format!("no field {field} of patch {patch} on level {level}"),
            ));
        };
        let g = &loc.data;
        let result = match kind {
            FieldKind::Stored(_) => self.stored(g, field),
            FieldKind::Temperature(recipe) => recipe
                .inputs()
                .into_iter()
                .map(|f| self.stored(g, f))
                .collect::<Result<Vec<_>>>()
                .map(|inputs| recipe.apply(&inputs)),
        };
        result.map_err(|e| Error::InPatch {
            origin: self.origin.clone(),
            level,
            patch,
            name: format!("Enzo grid {}", loc.id),
            cause: Box::new(e),
        })
    }
}
