//! Chombo HDF5 plotfiles (`*.3d.hdf5`, `*.h5`), as Chombo's `WriteAMRHierarchyHDF5`
//! writes them and yt's Chombo frontend reads them (PLUTO's and generic Chombo output).
//!
//! One HDF5 file: root attributes `num_components`, `component_N` (the field names) and
//! `time`; a group `Chombo_global` (`SpaceDim`); per level a group `level_N` with
//! attributes `ref_ratio` (to the next level), `dx` and `prob_domain`, datasets `boxes`
//! (compound `lo_i..hi_k`, inclusive cells), `data:offsets=0` and `data:datatype=0`
//! (each box's stored cells component by component, x fastest), and `data_attributes`
//! with `outputGhost`, the ghost layer stored around each box and cut away here.
//!
//! [`read`] reads only this metadata; a box's component is read (a run of
//! `data:datatype=0`) when asked for. Supported: 3-D, cell-centred, float32 or float64,
//! any per-level ratio, ghost layers; `temperature` derived from density and pressure
//! when not stored ([`temperature`]). Not supported: 1-D/2-D files, particles,
//! Chombo's per-box `Processors` without `boxes`, files without `data:offsets=0`
//! (computed by yt), and PLUTO's `pluto.ini` units (the values are taken as CGS, as
//! yt's Chombo frontend does without them).
//!
//! Detection is by name only (a `.hdf5` or `.h5` file); [`ChomboReader::open`] then
//! requires the group `Chombo_global` and says so when a file lacks it. FLASH files
//! (`*_hdf5_plt_cnt_NNNN`, `*_hdf5_chk_NNNN`) are claimed by the FLASH reader first,
//! and Athena++'s `.athdf` is not a Chombo name.

mod layout;
mod source;
pub mod temperature;

use std::path::{Path, PathBuf};

use crate::Result;
use crate::io::{Dataset, Format, Reader, file};

pub use layout::read;

/// The Chombo [`Reader`]: one `.hdf5` / `.h5` file.
pub struct ChomboReader;

/// Whether `path`'s name is one that Chombo output has.
fn is_chombo_name(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("hdf5") || e.eq_ignore_ascii_case("h5"))
}

impl Reader for ChomboReader {
    fn name(&self) -> &'static str {
        "Chombo HDF5"
    }

    fn expects(&self) -> &'static str {
        "a .hdf5 or .h5 file with a Chombo_global group"
    }

    fn detect(&self, path: &Path) -> Option<PathBuf> {
        (file::is_entry(path) && !path.is_dir() && is_chombo_name(path)).then(|| path.to_path_buf())
    }

    fn open(&self, path: &Path) -> Result<Dataset> {
        let out = read(path)?;
        Ok(Dataset {
            notes: out.notes,
            ..Dataset::new(Format::Chombo, out.hierarchy)
        })
    }
}
