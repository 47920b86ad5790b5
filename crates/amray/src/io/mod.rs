//! Readers and writers of simulation output formats, format detection from a path, and
//! the atomic-write helper that every output goes through.

mod atomic;
pub mod enzo;
pub mod plotfile;

use std::path::Path;

pub use atomic::{write_atomic, write_dir_atomic};

use crate::{Error, Hierarchy, Result};

/// The on-disk formats amray reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Format {
    /// An AMReX/BoxLib plotfile directory (`Header`, `Level_N/Cell_H`, FAB files).
    Plotfile,
    /// An Enzo output: parameter file, `.hierarchy`, packed HDF5 `.cpuNNNN` files.
    Enzo,
    /// Generated in memory by [`crate::synth`].
    Synthetic,
}

impl Format {
    /// A short human-readable name.
    pub fn name(self) -> &'static str {
        match self {
            Format::Plotfile => "AMReX plotfile",
            Format::Enzo => "Enzo (packed HDF5)",
            Format::Synthetic => "synthetic",
        }
    }
}

/// A dataset as opened: its hierarchy, the format it was found in, and notes for the
/// user (fields the reader derived, and how; what else it found, such as a run's
/// cosmology).
#[derive(Clone, Debug)]
pub struct Dataset {
    /// The hierarchy, with lazily read fields.
    pub hierarchy: Hierarchy,
    /// The format detected.
    pub format: Format,
    /// One line each: what the reader computed rather than read, and what else it found.
    pub notes: Vec<String>,
    /// The redshift of a cosmological run's output, where the format says.
    pub redshift: Option<f64>,
}

/// Which format the dataset at `path` is in, judged from what the path holds.
pub fn detect(path: &Path) -> Result<Format> {
    if path.is_dir() && path.join("Header").is_file() {
        return Ok(Format::Plotfile);
    }
    if enzo::parameter_file_for(path).is_some() {
        return Ok(Format::Enzo);
    }
    if !path.exists() {
        return Err(Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, "no such file or directory"),
        ));
    }
    Err(Error::format(
        path,
        "not a dataset amray can read: expected an AMReX plotfile directory with a Header \
         file, or an Enzo parameter file with its .hierarchy beside it (or their directory)",
    ))
}

/// Open the dataset at `path` in whatever format it is.
pub fn open(path: &Path) -> Result<Hierarchy> {
    Ok(open_dataset(path)?.hierarchy)
}

/// Open the dataset at `path` in whatever format it is, and say which and what was derived.
pub fn open_dataset(path: &Path) -> Result<Dataset> {
    let format = detect(path)?;
    let (hierarchy, notes, redshift) = match format {
        Format::Plotfile => (plotfile::read(path)?, Vec::new(), None),
        Format::Synthetic => {
            return Err(Error::format(
                path,
                "synthetic data are generated, not read",
            ));
        }
        Format::Enzo => {
            let out = enzo::read_with(path, &enzo::EnzoOptions::default())?;
            let mut notes: Vec<String> = out.derived.iter().map(|d| d.how.clone()).collect();
            notes.extend(out.notes);
            (out.hierarchy, notes, out.redshift)
        }
    };
    Ok(Dataset {
        hierarchy,
        format,
        notes,
        redshift,
    })
}
