//! Failing the whole job from one rank: a panic or an error on any rank prints
//! `rank r: <message>` and calls `MPI_Abort`, which ends every rank. A rank that merely
//! returned would leave the others waiting in a collective for ever.

use std::fmt::Display;

use mpi::topology::SimpleCommunicator;
use mpi::traits::Communicator;

use crate::World;

/// The exit code of a job ended by an error on some rank.
pub const ERROR_CODE: i32 = 1;
/// The exit code of a job ended by a panic on some rank (Rust's own panic exit code).
pub const PANIC_CODE: i32 = 101;

/// Print `rank r: message` and abort every rank of the job.
pub fn abort_job(rank: usize, message: &dyn Display, code: i32) -> ! {
    // `#`: an error with context (anyhow) shows its whole chain. One write of the whole
    // line: unbuffered stderr would write each formatted piece apart, and mpirun's own
    // abort banner, forwarded from another process, could land between them.
    let line = format!("rank {rank}: {message:#}\n");
    {
        use std::io::Write;
        let mut err = std::io::stderr().lock();
        let _ = err.write_all(line.as_bytes());
        let _ = err.flush();
    }
    if mpi::is_initialized() && !mpi::is_finalized() {
        SimpleCommunicator::world().abort(code)
    }
    // MPI is gone (a panic after finalisation): nothing waits for this rank.
    std::process::exit(code)
}

/// The text of a panic's payload.
fn panic_message(info: &std::panic::PanicHookInfo<'_>) -> String {
    let payload = info.payload();
    let text = payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic".to_owned());
    match info.location() {
        Some(l) => format!("panicked at {}:{}: {text}", l.file(), l.line()),
        None => format!("panicked: {text}"),
    }
}

impl World {
    /// Make a panic on any thread of this rank abort the job with its message.
    pub fn install_panic_hook(&self) {
        let rank = self.rank();
        std::panic::set_hook(Box::new(move |info| {
            abort_job(rank, &panic_message(info), PANIC_CODE)
        }));
    }

    /// The value of `result`, or, on an error, the whole job aborted with it.
    pub fn or_abort<T, E: Display>(&self, result: Result<T, E>) -> T {
        match result {
            Ok(v) => v,
            Err(e) => abort_job(self.rank(), &e, ERROR_CODE),
        }
    }
}
