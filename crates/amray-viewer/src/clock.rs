//! The status bar's speed readout: the last frame time of each quality and the frames
//! rendered per second over the last second.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use crate::progressive::Quality;

/// The window the frame rate is counted over.
const WINDOW: Duration = Duration::from_secs(1);

/// Frame times and rate.
#[derive(Clone, Debug, Default)]
pub struct FrameClock {
    /// Seconds of the last reduced frame.
    pub reduced: Option<f64>,
    /// Seconds of the last full-quality frame.
    pub full: Option<f64>,
    /// When each frame of the last second finished.
    recent: VecDeque<Instant>,
}

impl FrameClock {
    /// A frame of `quality` took `seconds` and finished at `now`.
    pub fn record(&mut self, quality: Quality, seconds: f64, now: Instant) {
        match quality {
            Quality::Reduced => self.reduced = Some(seconds),
            Quality::Full => self.full = Some(seconds),
        }
        self.recent.push_back(now);
        self.forget(now);
    }

    fn forget(&mut self, now: Instant) {
        while self
            .recent
            .front()
            .is_some_and(|&t| now.saturating_duration_since(t) > WINDOW)
        {
            self.recent.pop_front();
        }
    }

    /// Frames finished in the second before `now`.
    pub fn fps(&mut self, now: Instant) -> usize {
        self.forget(now);
        self.recent.len()
    }

    /// The readout, e.g. `12 fps · reduced 61.0 ms · full 240.3 ms`.
    pub fn describe(&mut self, now: Instant) -> String {
        let ms = |s: Option<f64>| s.map_or("–".to_string(), |s| format!("{:.1} ms", s * 1e3));
        format!(
            "{} fps · reduced {} · full {}",
            self.fps(now),
            ms(self.reduced),
            ms(self.full)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_the_frames_of_the_last_second() {
        let t0 = Instant::now();
        let mut c = FrameClock::default();
        for i in 0..5 {
            c.record(Quality::Reduced, 0.05, t0 + Duration::from_millis(100 * i));
        }
        c.record(Quality::Full, 0.25, t0 + Duration::from_millis(600));
        assert_eq!(c.fps(t0 + Duration::from_millis(700)), 6);
        assert_eq!(c.fps(t0 + Duration::from_millis(1350)), 2);
        assert_eq!(c.fps(t0 + Duration::from_millis(1450)), 1);
        assert_eq!((c.reduced, c.full), (Some(0.05), Some(0.25)));
        let text = c.describe(t0 + Duration::from_millis(1450));
        assert!(
            text.starts_with("1 fps") && text.contains("full 250.0 ms"),
            "{text}"
        );
    }
}
