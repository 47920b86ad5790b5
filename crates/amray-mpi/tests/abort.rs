//! The abort hook under `mpirun`: a panic on rank 1 while rank 0 waits in a barrier ends
//! the whole job with rank 1's message, never a hang. The test runs itself as the MPI
//! job (this test binary, started again by `mpirun` with a marker variable), under
//! `timeout`.

use std::process::Command;

use amray_mpi::World;

const CHILD: &str = "AMRAY_MPI_ABORT_CHILD";
const NAME: &str = "a_panic_on_one_rank_aborts_the_job";

/// One rank of the job: rank 1 panics, rank 0 waits for it for ever.
fn rank() {
    use mpi::traits::CommunicatorCollectives;
    let world = World::init().expect("started by mpirun");
    world.install_panic_hook();
    if world.rank() == 1 {
        panic!("deliberate panic on rank 1");
    }
    world.comm().barrier();
    world.finalize();
}

#[test]
fn a_panic_on_one_rank_aborts_the_job() {
    if std::env::var_os(CHILD).is_some() {
        rank();
        return;
    }
    let exe = std::env::current_exe().unwrap();
    let out = Command::new("timeout")
        .args(["60", "mpirun", "--oversubscribe", "-np", "2"])
        .arg(&exe)
        .args(["--exact", NAME, "--nocapture", "--test-threads=1"])
        .env(CHILD, "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_btl", "self,vader")
        .output()
        .expect("mpirun runs (OpenMPI installed)");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_ne!(out.status.code(), Some(124), "the job hung: {stderr}");
    assert!(!out.status.success(), "the job failed: {stderr}");
    let line = stderr
        .lines()
        .find(|l| l.contains("rank 1: panicked at"))
        .unwrap_or_else(|| panic!("no 'rank 1: panicked' line in: {stderr}"));
    assert!(line.contains("deliberate panic on rank 1"), "{line}");
}
