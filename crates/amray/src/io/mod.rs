//! Readers and writers of simulation output formats, format detection from a path, and
//! the atomic-write helper that every output goes through.

mod atomic;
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
}

impl Format {
    /// A short human-readable name.
    pub fn name(self) -> &'static str {
        match self {
            Format::Plotfile => "AMReX plotfile",
        }
    }
}

/// Which format the dataset at `path` is in, judged from what the path holds.
pub fn detect(path: &Path) -> Result<Format> {
    if path.is_dir() && path.join("Header").is_file() {
        return Ok(Format::Plotfile);
    }
    if !path.exists() {
        return Err(Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, "no such file or directory"),
        ));
    }
    Err(Error::format(
        path,
        "not a dataset amray can read: expected an AMReX plotfile directory with a Header file",
    ))
}

/// Open the dataset at `path` in whatever format it is.
pub fn open(path: &Path) -> Result<Hierarchy> {
    match detect(path)? {
        Format::Plotfile => plotfile::read(path),
    }
}
