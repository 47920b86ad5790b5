//! Readers and writers of simulation output formats, and the atomic-write helper that
//! every output goes through.

mod atomic;
pub mod plotfile;

pub use atomic::{write_atomic, write_dir_atomic};
