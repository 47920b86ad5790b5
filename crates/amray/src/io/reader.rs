//! The trait every format's reader implements. The readers are registered in one list
//! in [`crate::io`], from which [`Format`](super::Format) and
//! [`READERS`](super::READERS) are made, and [`detect`](super::detect) and
//! [`open`](super::open) go through that list: adding a format is its module and one
//! line there.

use std::path::{Path, PathBuf};

use super::Dataset;
use crate::Result;

/// A reader of one on-disk format.
pub trait Reader: Sync {
    /// A short human-readable name of the format ("AMReX plotfile").
    fn name(&self) -> &'static str;

    /// What a path must hold to be detected as this format, for the message that
    /// lists the formats when a path is none of them.
    fn expects(&self) -> &'static str;

    /// The canonical path of the dataset at `path` if it is one of this format (Enzo's
    /// parameter file for its `.hierarchy` or its directory), else `None`. It looks at
    /// names and file types only and opens nothing, so that a broken dataset is still
    /// detected and [`Reader::open`] can say what is wrong with it.
    fn detect(&self, path: &Path) -> Option<PathBuf>;

    /// Open the dataset at `path`, a path that [`Reader::detect`] accepted.
    fn open(&self, path: &Path) -> Result<Dataset>;
}
