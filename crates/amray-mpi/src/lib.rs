//! Sort-last rendering across MPI ranks (docs/design.md §10): each rank renders the
//! partial image (three radiance, three transmittance channels) of one kD region of
//! balanced cost, and the partial images are composited front to back in the view's
//! kD order.
//!
//! Without feature `mpi` (the workspace's default build, which needs no MPI) only the
//! arithmetic is here:
//! - [`pixels`]: runs of pixels' ray states (radiance, transmittance) and their
//!   front-to-back "over".
//! - [`strips`]: the rows of the image each rank composites.
//! - [`composite`]: one strip composited from every rank's piece, in the view's order.
//! - [`traffic`]: the bytes each rank sends and receives.
//! - [`memory`]: this process's peak resident memory.
//!
//! With feature `mpi` (rsmpi on the system's MPI):
//! - `world`: MPI started once, only under a launcher (`mpirun`); rank and size.
//! - `abort`: a panic or an error on any rank ends the whole job with that rank's
//!   message, never a hang.
//! - `direct_send`: direct-send compositing and the final gather on rank 0.
//! - `reduce`: reductions and gathers of per-rank values (the transfer function's
//!   global range, the per-rank report).
#![deny(missing_docs)]

pub mod composite;
mod error;
pub mod memory;
pub mod pixels;
pub mod strips;
pub mod traffic;

#[cfg(feature = "mpi")]
pub mod abort;
#[cfg(feature = "mpi")]
pub mod direct_send;
#[cfg(feature = "mpi")]
pub mod reduce;
#[cfg(feature = "mpi")]
pub mod world;

pub use error::MpiError;
#[cfg(feature = "mpi")]
pub use world::World;
