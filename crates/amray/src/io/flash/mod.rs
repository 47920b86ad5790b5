//! FLASH (PARAMESH) HDF5 plotfiles and checkpoints, `*_hdf5_plt_cnt_NNNN` and
//! `*_hdf5_chk_NNNN`, in the layout of FLASH 3 and 4 (file format version 8 or 9) as
//! yt's FLASH frontend reads them.
//!
//! One HDF5 file: one dataset per variable shaped `(nblocks, nzb, nyb, nxb)`, the names
//! in `unknown names`; per block `bounding box`, `refine level` (1-based) and `node
//! type`; the tables `integer scalars` (`nxb`, `nyb`, `nzb`, `globalnumblocks`) and
//! `real scalars` (`time`). PARAMESH stores the whole tree: every block, parents
//! included, has data, each level's blocks are the same size, and the ratio between
//! levels is 2. amray takes level `refine level - 1` and places each block from its
//! bounding box; where a parent is not refined further its own data are used, where
//! it is, its children's (a renderer's ordinary choice of the finest data).
//!
//! [`read`] reads the per-block tables; a block's variable is read (one hyperslab) when
//! asked for. Supported: 3-D Cartesian files, float32 (plotfiles) or float64
//! (checkpoints) data. FLASH's `dens` and `temp` are named `density` and `temperature`
//! (the names the optical model looks for; a note says so); other variables keep their
//! names. Not supported: 1-D/2-D and curvilinear files, particles, FLASH 2 files,
//! uniform-grid files whose blocks are not PARAMESH's.

mod layout;
mod source;

use std::path::{Path, PathBuf};

use crate::Result;
use crate::io::{Dataset, Format, Reader, file};

pub use layout::{FlashOutput, read};

/// The FLASH [`Reader`]: one `*_hdf5_plt_cnt_NNNN` or `*_hdf5_chk_NNNN` file.
pub struct FlashReader;

/// Whether `path`'s name is one that FLASH gives its output.
fn is_flash_name(path: &Path) -> bool {
    path.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.contains("_hdf5_plt_cnt_") || n.contains("_hdf5_chk_"))
}

impl Reader for FlashReader {
    fn name(&self) -> &'static str {
        "FLASH (PARAMESH HDF5)"
    }

    fn expects(&self) -> &'static str {
        "a file named *_hdf5_plt_cnt_NNNN or *_hdf5_chk_NNNN"
    }

    fn detect(&self, path: &Path) -> Option<PathBuf> {
        (file::is_entry(path) && !path.is_dir() && is_flash_name(path)).then(|| path.to_path_buf())
    }

    fn open(&self, path: &Path) -> Result<Dataset> {
        let out = read(path)?;
        Ok(Dataset {
            notes: out.notes,
            ..Dataset::new(Format::Flash, out.hierarchy)
        })
    }
}
