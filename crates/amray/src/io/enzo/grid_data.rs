//! One grid's datasets in the `.cpuNNNN` files: HDF5, one group `/Grid%08d` per grid,
//! one dataset per field, shaped `(nz, ny, nx)` in C order — which is amray's
//! x-fastest order already, so no transposition is needed. Read through the shared
//! [`crate::io::hdf5`] helpers.
//!
//! The shape must be the grid's active cells, or its whole `GridDimension` when ghost
//! zones were written, which are then cut away; anything else is `Inconsistent` with
//! the hierarchy. The buffer read into is of a size the hierarchy gave, bounded when
//! the hierarchy was read.

use std::path::PathBuf;

use hdf5_reader::Hdf5File;

use crate::io::hdf5;
use crate::{Error, FieldArray, IBox, Result};

/// Where one grid's datasets are and what they must look like.
#[derive(Clone, Debug)]
pub(super) struct GridData {
    /// The `.cpuNNNN` file.
    pub file: PathBuf,
    /// The group, `Grid%08d`.
    pub group: String,
    /// `GridDimension`: the stored box when ghost zones were written.
    pub dimension: [i64; 3],
    /// Active cells, within `dimension` (0-based `GridStartIndex ..= GridEndIndex`).
    pub active: IBox,
    /// The hierarchy file, for messages about disagreements.
    pub hierarchy: PathBuf,
}

impl GridData {
    /// Read dataset `name` of this grid from `file` (the opened [`GridData::file`]):
    /// active cells only, x fastest, in the stored precision.
    pub fn read(&self, file: &Hdf5File, name: &str) -> Result<FieldArray> {
        let object = format!("/{}/{name}", self.group);
        let path = &self.file;
        let group = hdf5::group(file, path, &self.group)?;
        let ds = hdf5::dataset(&group, path, &self.group, name)?;
        let shape = ds.shape().to_vec();
        let zyx = |n: [i64; 3]| vec![n[2] as u64, n[1] as u64, n[0] as u64];
        let active = self.active.size();
        // Stored boxes are in the grid's own 0-based index space, that of GridStartIndex.
        let stored = if shape == zyx(active) {
            self.active
        } else if shape == zyx(self.dimension) {
            IBox::new([0; 3], self.dimension)
        } else {
            return Err(Error::Inconsistent {
                path: path.clone(),
                other: self.hierarchy.clone(),
                what: format!(
                    "dataset {object} has shape {shape:?}, but the hierarchy gives the grid \
                     {} x {} x {} active cells (shape {:?} as (z, y, x)), or {:?} with ghost zones",
                    active[0],
                    active[1],
                    active[2],
                    zyx(active),
                    zyx(self.dimension)
                ),
            });
        };
        hdf5::read_box(&ds, path, &object, &stored, &self.active)
    }
}
