//! Athena++ outputs in its HDF5 format (`.athdf`, what `output` blocks with
//! `file_type = hdf5` write and yt's `athena_pp` frontend reads).
//!
//! One file holds the whole mesh: root attributes (`RootGridSize`, `MeshBlockSize`,
//! `RootGridX1..3`, `NumMeshBlocks`, `MaxLevel`, `Time`, `DatasetNames`, `NumVariables`,
//! `VariableNames`), per-block `Levels`, `LogicalLocations` and face coordinates
//! `x1f`/`x2f`/`x3f`, and one dataset per entry of `DatasetNames` (`prim`, `cons`, `B`...)
//! shaped `(nvar, nblocks, nx3, nx2, nx1)`, x fastest as amray stores fields.
//!
//! Supported: uniform Cartesian meshes (others are refused, naming `Coordinates` or the
//! `RootGridX*` ratio), 3-D, 2-D and 1-D (an axis of one cell is not refined), float32 or
//! float64 data, any number of levels. Detected by the `.athdf` extension alone.
//!
//! **Coarse levels are averaged down.** The file holds the leaves of Athena++'s block tree
//! only: no level covers the region its finer levels refine. Rather than teach the
//! hierarchy, the kD-tree partition and every renderer about levels with holes (where the
//! finer level is authoritative), the reader rebuilds each refined block as a patch of its
//! level whose values are the volume average of its children, computed lazily when read
//! (`source`). The result keeps every invariant amray's hierarchy has (each level covers
//! its finer levels, proper nesting, level 0 covers the domain), so the partition, bricks
//! and all renderers are unchanged; the averaged cells are always refined, so they never
//! become blocks of the partition and an image is made of the stored cells only. They
//! only serve as the coarse neighbours that trilinear ghost cells interpolate from (as an
//! AMReX plotfile's coarse data would), and averaging conserves the integral, so a
//! projection equals one of the leaves. The cost is one patch per refined block (at most
//! 1/7 more patches than leaves in 3-D) and reading the leaves under a coarse block again
//! when it is read.
//!
//! Derived: `temperature = mu m_H press / (rho k_B)` with mu = 0.6 and the constants of the
//! Enzo reader ([`crate::io::enzo::temperature`]), in K when the code units are CGS
//! (yt's default for Athena++, which stores no units); `density` names `rho`.
//!
//! Every problem is a typed [`Error`](crate::Error) naming the file: `Truncated` for a
//! short file, `Format` for a missing attribute or dataset (listing what is there), a
//! dataset of the wrong shape, block counts that disagree, a block outside its level or
//! where another is, or a non-uniform mesh — wrapped in `InPatch` naming the meshblock
//! when a read of one fails.

mod header;
mod reader;
mod source;
mod tree;
mod values;

use std::path::{Path, PathBuf};

use crate::Result;
use crate::io::{Dataset, Reader, file};

pub use reader::read;

/// The Athena++ [`Reader`]: one `.athdf` file.
pub struct AthenaReader;

impl Reader for AthenaReader {
    fn name(&self) -> &'static str {
        "Athena++ (.athdf)"
    }

    fn expects(&self) -> &'static str {
        "an HDF5 file named *.athdf"
    }

    fn detect(&self, path: &Path) -> Option<PathBuf> {
        let athdf = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("athdf"));
        (athdf && file::is_entry(path)).then(|| path.to_path_buf())
    }

    fn open(&self, path: &Path) -> Result<Dataset> {
        read(path)
    }
}
