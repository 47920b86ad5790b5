//! `amray render` and `amray movie` across MPI ranks (feature `mpi`; docs/design.md §10):
//! under a launcher with more than one rank, each rank renders its kD region's partial
//! image, the partials are composited by direct send (`amray_mpi`), and rank 0 alone
//! prints and writes. One rank, or no launcher, runs the ordinary commands.
//!
//! Any error or panic on any rank aborts the whole job with that rank's message
//! (`amray_mpi::abort`, `Finalize::finish`): a rank that returned early would leave the
//! others waiting.

mod movie;
mod ranked;
mod render;

use std::sync::OnceLock;

use amray_mpi::World;

pub use movie::movie;
pub use render::render;

/// The world, once MPI is started.
static WORLD: OnceLock<World> = OnceLock::new();

/// Ends MPI at the end of `main`.
pub struct Finalize;

impl Finalize {
    /// End MPI with a command's `result`: an error on one of several ranks aborts the
    /// whole job with its message (the others may be waiting for this rank in a
    /// collective, and `MPI_Finalize` would wait for them); otherwise MPI is finalised
    /// and the result returned.
    pub fn finish(self, result: anyhow::Result<()>) -> anyhow::Result<()> {
        if let Some(w) = world() {
            w.or_abort(result.as_ref().map_err(|e| format!("error: {e:#}")));
        }
        if let Some(w) = WORLD.get() {
            w.finalize();
        }
        result
    }
}

/// Start MPI if a launcher started this process; with several ranks a panic on any of
/// them then aborts the job.
pub fn start() -> Finalize {
    if let Some(w) = World::init() {
        if w.size() > 1 {
            w.install_panic_hook();
        }
        // The only call: `main` starts MPI once.
        let _ = WORLD.set(w);
    }
    Finalize
}

/// The world, when this process is one of several ranks.
pub fn world() -> Option<&'static World> {
    WORLD.get().filter(|w| w.size() > 1)
}
