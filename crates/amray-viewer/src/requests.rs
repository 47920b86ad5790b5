//! Which frame the window asks the render thread for, and what an arriving frame
//! counts as. Every change of what the picture should show gets a new key; the frame
//! [`Progressive`] says is due is asked for once per key and quality (the newest request
//! replaces one not yet started, in `worker`); a frame that arrives with an older key is
//! still shown (no flicker to black while the newest renders) but does not count as
//! drawn, so the current one is still awaited.

use std::time::{Duration, Instant};

use crate::progressive::{Progressive, Quality};

/// The window's side of the frame requests.
#[derive(Clone, Debug, Default)]
pub struct Requests {
    key: u64,
    asked: Option<(u64, Quality)>,
    progressive: Progressive,
}

impl Requests {
    /// Nothing asked for; the first frame is due.
    pub fn new() -> Requests {
        Requests::default()
    }

    /// What the picture should show changed at `now`.
    pub fn stale(&mut self, now: Instant) {
        self.key += 1;
        self.progressive.changed(now);
    }

    /// The frame to ask for at `now` (its key and quality), if one is due and was not
    /// asked for yet.
    pub fn due(&mut self, now: Instant) -> Option<(u64, Quality)> {
        let q = self.progressive.next(now)?;
        let job = (self.key, q);
        if self.asked == Some(job) {
            return None;
        }
        self.asked = Some(job);
        Some(job)
    }

    /// A frame of `key` and `quality` arrived; `again` when it should be drawn again
    /// (its exposure moved). True when it is current (counted as drawn).
    pub fn arrived(&mut self, key: u64, quality: Quality, again: bool) -> bool {
        if key != self.key {
            return false;
        }
        self.progressive
            .drawn(if again { Quality::Reduced } else { quality });
        if self.asked == Some((key, quality)) {
            self.asked = None;
        }
        true
    }

    /// The frame of `key` failed: true when current, and then not asked for again
    /// until something changes.
    pub fn failed(&mut self, key: u64) -> bool {
        if key != self.key {
            return false;
        }
        self.progressive.drawn(Quality::Full);
        self.asked = None;
        true
    }

    /// When to wake the window for a frame becoming due; `None` while none will be, or
    /// while the due one was asked for (its arrival wakes the window).
    pub fn wake_in(&self, now: Instant) -> Option<Duration> {
        let waiting = self
            .progressive
            .next(now)
            .is_some_and(|q| self.asked == Some((self.key, q)));
        if waiting {
            return None;
        }
        self.progressive.wake_in(now)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::worker::Worker;
    use std::sync::mpsc::channel;

    #[test]
    fn a_due_frame_is_asked_for_once_and_stale_frames_do_not_count() {
        let t0 = Instant::now();
        let mut r = Requests::new();
        let first = r.due(t0).unwrap();
        assert_eq!(first.1, Quality::Full, "the first frame is full");
        assert_eq!(r.due(t0), None, "asked already");
        assert_eq!(r.wake_in(t0), None, "its arrival wakes the window");
        // A drag: the first frame is stale before it arrives.
        r.stale(t0);
        let moving = r.due(t0).unwrap();
        assert_eq!(moving.1, Quality::Reduced);
        assert!(
            !r.arrived(first.0, first.1, false),
            "stale: shown, not counted"
        );
        assert_eq!(r.due(t0), None, "the current one is still awaited");
        assert!(r.arrived(moving.0, moving.1, false));
        assert_eq!(r.due(t0), None, "moving, and its reduced frame is drawn");
        let settled = t0 + crate::progressive::SETTLE;
        assert!(
            r.wake_in(t0)
                .is_some_and(|w| w <= crate::progressive::SETTLE)
        );
        let full = r.due(settled).unwrap();
        assert_eq!(full, (moving.0, Quality::Full));
        // The exposure moved: the full frame is drawn again.
        assert!(r.arrived(full.0, full.1, true));
        assert_eq!(r.due(settled), Some(full));
        assert!(r.arrived(full.0, full.1, false));
        assert_eq!(r.due(settled), None);
        assert_eq!(r.wake_in(settled), None);
        assert!(!r.failed(first.0));
        r.stale(settled);
        let k = r.due(settled).unwrap();
        assert!(r.failed(k.0));
        assert_eq!(
            r.due(settled + crate::progressive::SETTLE),
            None,
            "not again"
        );
    }

    #[test]
    fn through_a_worker_the_newest_frame_is_the_one_counted() {
        // A fake renderer that takes each frame's key and quality back, blocked until
        // the test lets it go.
        let (go, gate) = channel::<()>();
        let (started_tx, started) = channel();
        let worker: Worker<(u64, Quality), (u64, Quality)> = Worker::spawn(
            "fake",
            move |job| {
                started_tx.send(job).ok()?;
                gate.recv().ok()?;
                Some(job)
            },
            || {},
        )
        .unwrap();
        let t0 = Instant::now();
        let mut r = Requests::new();
        // The first frame, then three changes while it renders: only the last of
        // their frames is rendered after it.
        let first = r.due(t0).unwrap();
        worker.latest(first);
        let limit = Duration::from_secs(10);
        assert_eq!(started.recv_timeout(limit), Ok(first));
        let mut last = None;
        for _ in 0..3 {
            r.stale(t0);
            last = r.due(t0);
            worker.latest(last.unwrap());
        }
        go.send(()).unwrap();
        go.send(()).unwrap();
        let mut got = Vec::new();
        let end = Instant::now() + limit;
        while got.len() < 2 && Instant::now() < end {
            got.extend(worker.results());
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(got.len(), 2, "the first frame and the newest");
        let counted: Vec<bool> = got.iter().map(|&(k, q)| r.arrived(k, q, false)).collect();
        assert_eq!(counted, [false, true], "only the newest counts as drawn");
        assert_eq!(got[1], last.unwrap());
        // Dropping the worker ends its thread (it waits for no more frames).
        drop(go);
        drop(worker);
    }
}
