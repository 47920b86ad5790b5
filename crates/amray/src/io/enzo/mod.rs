//! Enzo outputs in the packed HDF5 layout (what Enzo writes by default and yt 4 reads).
//!
//! An output `DD0003/` holds a text parameter file `DD0003` (top grid, domain, time,
//! units, field names), a text `DD0003.hierarchy` (one block per grid: index range,
//! edges, data file, and the pointers that link grids into a tree), and HDF5 files
//! `DD0003.cpuNNNN` with one group `/Grid%08d` per grid and one dataset per field.
//!
//! [`read`] parses only the two text files and the first grid's HDF5 metadata (for
//! the field names); a grid's field is read when it is asked for. Supported:
//! - 3-D, cell-centred outputs; levels rebuilt from `NextGridThisLevel` /
//!   `NextGridNextLevel`, refinement ratios measured from the grid spacings;
//! - float32 and float64 datasets of either byte order, `(nz, ny, nx)`;
//! - active zones only, or ghost zones too (`WriteGhostZones`), which are cut away;
//! - `Temperature` derived when it was not written (see [`temperature`]), which
//!   [`EnzoOutput::derived_fields`] reports.
//!
//! Every problem is a typed [`Error`](crate::Error): `Parse` with the line for text
//! that is not what Enzo writes (a non-number where a number belongs, a key without
//! its value, a grid without `NumberOfBaryonFields` or without one of its two
//! pointers), `Format` for inconsistent geometry or undecodable HDF5, `Io` for a
//! missing data file, `NotRegularFile` for a FIFO or device in a file's place,
//! `Truncated` for a short HDF5 file, `Inconsistent` for a dataset whose shape the
//! hierarchy contradicts — wrapped in `InPatch` naming the Enzo grid whenever one grid
//! is concerned. Every number read is bounded before it sizes anything.

mod grid_data;
mod hierarchy_file;
mod keyvalue;
mod levels;
mod params;
mod reader;
mod source;
pub mod temperature;

use std::path::{Path, PathBuf};

use crate::Result;
use crate::io::{Dataset, Format, Reader, file};

pub use params::{Cosmology, Units};
pub use reader::{DerivedField, EnzoOptions, EnzoOutput, read, read_with};
pub use temperature::DEFAULT_MU;

/// The parameter file of the Enzo output at `path`, if it is one: the parameter file
/// itself, its `.hierarchy` file, or the directory holding them (`DD0003/` holds
/// `DD0003`, or else a single `X` beside an `X.hierarchy`). Only names and file types
/// are looked at: a parameter file that is a FIFO is found here and refused when read.
pub fn parameter_file_for(path: &Path) -> Option<PathBuf> {
    let has_hierarchy = |p: &Path| {
        let mut h = p.as_os_str().to_owned();
        h.push(".hierarchy");
        file::is_entry(p) && file::is_entry(Path::new(&h))
    };
    if file::is_entry(path) {
        if has_hierarchy(path) {
            return Some(path.to_path_buf());
        }
        let stem = path.to_str()?.strip_suffix(".hierarchy")?;
        return has_hierarchy(Path::new(stem)).then(|| PathBuf::from(stem));
    }
    if !path.is_dir() {
        return None;
    }
    if let Some(name) = path.file_name() {
        let named = path.join(name);
        if has_hierarchy(&named) {
            return Some(named);
        }
    }
    let mut found = std::fs::read_dir(path)
        .ok()?
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let p = e.path();
            let stem = p.to_str()?.strip_suffix(".hierarchy")?.to_string();
            has_hierarchy(Path::new(&stem)).then(|| PathBuf::from(stem))
        });
    match (found.next(), found.next()) {
        (Some(p), None) => Some(p),
        _ => None,
    }
}

/// The Enzo [`Reader`]: a parameter file with its `.hierarchy` beside it.
pub struct EnzoReader;

impl Reader for EnzoReader {
    fn name(&self) -> &'static str {
        "Enzo (packed HDF5)"
    }

    fn expects(&self) -> &'static str {
        "a parameter file with its .hierarchy beside it, or their directory"
    }

    fn detect(&self, path: &Path) -> Option<PathBuf> {
        parameter_file_for(path)
    }

    fn open(&self, path: &Path) -> Result<Dataset> {
        let out = read_with(path, &EnzoOptions::default())?;
        let mut notes: Vec<String> = out.derived.iter().map(|d| d.how.clone()).collect();
        notes.extend(out.notes);
        Ok(Dataset {
            notes,
            redshift: out.redshift,
            cosmology: out.cosmology,
            ..Dataset::new(Format::Enzo, out.hierarchy)
        })
    }
}
