//! End-to-end tests of the `amray` binary: one test binary, a module per subcommand,
//! a temp dir per test.

mod util;

mod bench;
mod convert;
mod hostile;
mod info;
mod info_hdf5;
mod memory_budget;
mod movie;
mod optics;
mod quality;
mod render;
