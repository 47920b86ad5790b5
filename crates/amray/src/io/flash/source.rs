//! The FLASH reader's lazy [`FieldSource`]: a block's variable is one hyperslab
//! `[block, .., .., ..]` of the variable's dataset, read when asked for. The one HDF5
//! file stays open. Every error names the level and the FLASH block.

use std::path::PathBuf;
use std::sync::Arc;

use hdf5_reader::Hdf5File;

use crate::io::hdf5::{self, Slab};
use crate::{Error, FieldArray, FieldSource, IBox, Result};

/// Field data of a FLASH file, read on demand.
pub(super) struct FlashSource {
    /// The file.
    pub path: PathBuf,
    /// The file, open.
    pub file: Arc<Hdf5File>,
    /// Per level, per patch: the block's index in the file (0-based).
    pub blocks: Vec<Vec<usize>>,
    /// Per field of the hierarchy: its dataset.
    pub datasets: Vec<String>,
    /// Cells of a block, `(nxb, nyb, nzb)`.
    pub block: [i64; 3],
}

impl std::fmt::Debug for FlashSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // An open HDF5 handle has no useful Debug form.
        f.debug_struct("FlashSource")
            .field("path", &self.path)
            .field("blocks", &self.blocks)
            .field("datasets", &self.datasets)
            .field("block", &self.block)
            .finish_non_exhaustive()
    }
}

impl FlashSource {
    fn block(&self, b: usize, name: &str) -> Result<FieldArray> {
        let path = &self.path;
        let root = self
            .file
            .root_group()
            .map_err(|e| hdf5::decode_error(path, "/", e))?;
        let ds = hdf5::dataset(&root, path, "", name)?;
        let [nx, ny, nz] = self.block.map(|n| n as u64);
        let cells = IBox::new([0; 3], self.block);
        let slab = [
            Slab::At(b as u64),
            Slab::Range(0, nz),
            Slab::Range(0, ny),
            Slab::Range(0, nx),
        ];
        hdf5::read_slab(&ds, path, &format!("/{name}"), &slab, &cells, &cells)
    }
}

impl FieldSource for FlashSource {
    fn read(&self, level: usize, patch: usize, field: usize) -> Result<FieldArray> {
        let (Some(&b), Some(name)) = (
            self.blocks.get(level).and_then(|l| l.get(patch)),
            self.datasets.get(field),
        ) else {
            return Err(Error::format(
                &self.path,
                format!("no field {field} of patch {patch} on level {level}"),
            ));
        };
        self.block(b, name).map_err(|e| Error::InPatch {
            origin: self.path.display().to_string(),
            level,
            patch,
            name: format!("FLASH block {}", b + 1),
            cause: Box::new(e),
        })
    }
}
