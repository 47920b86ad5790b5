//! The MPI world of this process: MPI is started at most once, and only when a
//! launcher (`mpirun`, `mpiexec`, `srun` through PMI/PMIx) started the process, so that
//! a plain `amray` run never touches MPI (OpenMPI's singleton start would spawn a daemon).

use std::sync::Mutex;

use mpi::Threading;
use mpi::environment::Universe;
use mpi::topology::SimpleCommunicator;
use mpi::traits::Communicator;

/// Environment variables a launcher sets in each process it starts: OpenMPI's own,
/// PMIx's (OpenMPI 5, Slurm) and PMI's (MPICH's Hydra, Slurm).
const LAUNCHER_VARIABLES: [&str; 4] = ["OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"];

/// Whether a launcher started this process.
pub fn under_launcher() -> bool {
    LAUNCHER_VARIABLES
        .iter()
        .any(|v| std::env::var_os(v).is_some())
}

/// MPI, started, until [`finalize`](Self::finalize). It holds no communicator handle
/// (those are not `Sync`), so that a front end may keep it in a static.
pub struct World {
    rank: usize,
    size: usize,
    universe: Mutex<Option<Universe>>,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "World {{ rank: {}, size: {} }}", self.rank, self.size)
    }
}

impl World {
    /// Start MPI when a launcher started this process, else `None` (and also `None`
    /// when MPI was started already: there is one world per process).
    ///
    /// Threads: rayon's workers never call MPI, but a panic there runs the abort hook
    /// on that thread, which `MPI_THREAD_MULTIPLE` allows.
    pub fn init() -> Option<World> {
        if !under_launcher() {
            return None;
        }
        let (universe, _) = mpi::initialize_with_threading(Threading::Multiple)?;
        let comm = universe.world();
        // MPI's rank and size are non-negative `int`s.
        let rank = usize::try_from(comm.rank()).unwrap_or(0);
        let size = usize::try_from(comm.size()).unwrap_or(1);
        Some(World {
            rank,
            size,
            universe: Mutex::new(Some(universe)),
        })
    }

    /// This process's rank, `0..size`.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// The number of ranks.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Whether this is rank 0, the one that writes results.
    pub fn is_root(&self) -> bool {
        self.rank == 0
    }

    /// The world communicator.
    pub fn comm(&self) -> SimpleCommunicator {
        SimpleCommunicator::world()
    }

    /// Wait until every rank is here.
    pub fn barrier(&self) {
        use mpi::traits::CommunicatorCollectives;
        self.comm().barrier();
    }

    /// End MPI (`MPI_Finalize`); later calls do nothing. Every rank must call it, after
    /// its last collective.
    pub fn finalize(&self) {
        let universe = self.universe.lock().map(|mut u| u.take());
        drop(universe);
    }
}
