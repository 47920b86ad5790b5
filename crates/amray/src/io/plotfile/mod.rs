//! AMReX/BoxLib plotfiles (`HyperCLaw-V1.1`): reader and writer. (Being written.)

use std::path::Path;

use crate::{Error, Hierarchy, Result};

/// Read the plotfile directory at `dir`. Field data stay on disk until asked for.
pub fn read(dir: &Path) -> Result<Hierarchy> {
    Err(Error::format(dir, "plotfile reader not written yet"))
}
