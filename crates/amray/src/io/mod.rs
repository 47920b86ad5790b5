//! Readers and writers of simulation output formats, the registry that detects a
//! dataset's format from its path and opens it, what every reader shares (regular-file
//! checks, text headers, HDF5, ghost-zone cutting), and the atomic-write helper that
//! every output goes through.
//!
//! A format is a module with a [`Reader`] and one line in the list below.

pub mod athena;
mod atomic;
pub mod chombo;
mod dataset;
pub mod enzo;
mod file;
pub mod flash;
mod ghost;
mod hdf5;
pub mod plotfile;
mod reader;
#[macro_use]
mod registry;
mod text;

pub use atomic::{write_atomic, write_dir_atomic};
pub use dataset::{Cosmology, Dataset};
pub use reader::Reader;
pub use registry::{Detection, detect, detect_dataset, open, open_dataset};

formats! {
    /// An AMReX/BoxLib plotfile directory (`Header`, `Level_N/Cell_H`, FAB files).
    Plotfile => plotfile::PlotfileReader,
    /// An Enzo output: parameter file, `.hierarchy`, packed HDF5 `.cpuNNNN` files.
    Enzo => enzo::EnzoReader,
    /// An Athena++ HDF5 output (`.athdf`), uniform Cartesian meshes.
    Athena => athena::AthenaReader,
    /// A FLASH (PARAMESH) plotfile or checkpoint (`*_hdf5_plt_cnt_NNNN`, `*_hdf5_chk_NNNN`).
    Flash => flash::FlashReader,
    /// A Chombo HDF5 plotfile (`.hdf5` / `.h5` with `Chombo_global`, `level_N` groups).
    Chombo => chombo::ChomboReader,
}
