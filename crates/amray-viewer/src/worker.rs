//! A thread that runs jobs for the window, so that the UI never waits on a frame (issue
//! 16: a full frame takes ~0.2 s on the CPU and seconds on lavapipe). Jobs arrive in two
//! lanes: the *latest* lane holds one job, and a newer one replaces it before it starts
//! (a frame superseded while another renders is never drawn); the *queued* lane keeps
//! every job in order and runs them first (new data, screenshots: nothing to drop). Each
//! result is sent back and `notify` called (the window asks for a repaint); the UI
//! collects results without blocking. Dropping the worker closes both lanes and joins
//! the thread after the job it is running.

use std::collections::VecDeque;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;

/// The jobs waiting.
struct Lanes<J> {
    latest: Option<J>,
    queued: VecDeque<J>,
    closed: bool,
}

struct Shared<J> {
    lanes: Mutex<Lanes<J>>,
    wake: Condvar,
}

impl<J> Shared<J> {
    /// The lanes; a job that panicked while holding them left them consistent (each
    /// change is one assignment), so a poisoned lock is taken as it is.
    fn lock(&self) -> MutexGuard<'_, Lanes<J>> {
        self.lanes.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The next job, waiting for one; `None` once closed.
    fn next(&self) -> Option<J> {
        let mut lanes = self.lock();
        loop {
            if lanes.closed {
                return None;
            }
            if let Some(j) = lanes.queued.pop_front().or_else(|| lanes.latest.take()) {
                return Some(j);
            }
            lanes = self
                .wake
                .wait(lanes)
                .unwrap_or_else(PoisonError::into_inner);
        }
    }
}

/// A job thread with its two lanes and its results.
pub struct Worker<J, R> {
    shared: Arc<Shared<J>>,
    results: Receiver<R>,
    thread: Option<JoinHandle<()>>,
}

impl<J: Send + 'static, R: Send + 'static> Worker<J, R> {
    /// Start the thread `name`: it runs `job` on each job taken from the lanes, sends
    /// what it returns (nothing for `None`) and then calls `notify`.
    pub fn spawn(
        name: &str,
        mut job: impl FnMut(J) -> Option<R> + Send + 'static,
        notify: impl Fn() + Send + 'static,
    ) -> std::io::Result<Worker<J, R>> {
        let shared = Arc::new(Shared {
            lanes: Mutex::new(Lanes {
                latest: None,
                queued: VecDeque::new(),
                closed: false,
            }),
            wake: Condvar::new(),
        });
        let (tx, results): (Sender<R>, _) = channel();
        let theirs = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name(name.to_string())
            .spawn(move || {
                while let Some(j) = theirs.next() {
                    if let Some(r) = job(j) {
                        if tx.send(r).is_err() {
                            return;
                        }
                        notify();
                    }
                }
            })?;
        Ok(Worker {
            shared,
            results,
            thread: Some(thread),
        })
    }

    /// Run `job` next unless a newer one replaces it before it starts.
    pub fn latest(&self, job: J) {
        self.shared.lock().latest = Some(job);
        self.shared.wake.notify_one();
    }

    /// Run `job` after the queued jobs before it, before any latest-lane job.
    pub fn queue(&self, job: J) {
        self.shared.lock().queued.push_back(job);
        self.shared.wake.notify_one();
    }

    /// The results that arrived, oldest first, without waiting.
    pub fn results(&self) -> Vec<R> {
        self.results.try_iter().collect()
    }

    /// Whether the thread ended (a job panicked).
    pub fn ended(&self) -> bool {
        self.thread.as_ref().is_none_or(JoinHandle::is_finished)
    }
}

impl<J, R> Worker<J, R> {
    /// Start no more jobs: the thread ends after the one it is running.
    fn close(&self) {
        self.shared.lock().closed = true;
        self.shared.wake.notify_all();
    }
}

impl<J, R> Drop for Worker<J, R> {
    fn drop(&mut self) {
        self.close();
        if let Some(t) = self.thread.take() {
            // A job that panicked has said so on stderr already.
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    const LIMIT: Duration = Duration::from_secs(10);

    /// A fake renderer: reports each job it starts, then waits for a go before
    /// answering with it; job 1 started and waiting.
    fn gated() -> (Worker<u32, u32>, Receiver<u32>, Sender<()>) {
        let (started_tx, started) = channel();
        let (go, go_rx) = channel::<()>();
        let w = Worker::spawn(
            "test",
            move |j| {
                started_tx.send(j).unwrap();
                go_rx.recv_timeout(LIMIT).ok()?;
                Some(j)
            },
            || {},
        )
        .unwrap();
        w.latest(1);
        assert_eq!(started.recv_timeout(LIMIT), Ok(1));
        (w, started, go)
    }

    fn results_within(w: &Worker<u32, u32>, n: usize) -> Vec<u32> {
        let end = std::time::Instant::now() + LIMIT;
        let mut got = Vec::new();
        while got.len() < n && std::time::Instant::now() < end {
            got.extend(w.results());
            std::thread::sleep(Duration::from_millis(5));
        }
        got
    }

    #[test]
    fn superseded_jobs_are_dropped_and_the_newest_is_run() {
        let (w, started, go) = gated();
        // While 1 runs, 2 and 3 arrive: 2 never starts.
        w.latest(2);
        w.latest(3);
        go.send(()).unwrap();
        assert_eq!(started.recv_timeout(LIMIT), Ok(3));
        go.send(()).unwrap();
        assert_eq!(results_within(&w, 2), vec![1, 3]);
        assert!(started.try_recv().is_err(), "2 was never started");
    }

    #[test]
    fn queued_jobs_all_run_in_order_before_the_latest() {
        let (w, started, go) = gated();
        w.latest(2);
        w.queue(10);
        w.queue(11);
        w.latest(3);
        for _ in 0..4 {
            go.send(()).unwrap();
        }
        assert_eq!(results_within(&w, 4), vec![1, 10, 11, 3]);
        let rest: Vec<u32> = started.try_iter().collect();
        assert_eq!(rest, [10, 11, 3], "2 was superseded by 3 before it started");
    }

    #[test]
    fn dropping_the_worker_ends_its_thread() {
        let (w, started, go) = gated();
        w.latest(2);
        // Closed while 1 runs (as dropping does first): 1 finishes, 2 never starts, and
        // the drop returns, joining the thread, instead of deadlocking.
        w.close();
        go.send(()).unwrap();
        let (done_tx, done) = channel();
        std::thread::spawn(move || {
            drop(w);
            done_tx.send(()).unwrap();
        });
        assert_eq!(done.recv_timeout(LIMIT), Ok(()), "the drop returned");
        assert!(started.try_recv().is_err(), "2 was dropped, not run");
        // The thread is gone: its end of the channel hung up.
        assert!(go.send(()).is_err());
    }
}
