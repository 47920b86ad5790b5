//! Progressive quality (issue 16): while the view or a parameter changes, frames are
//! rendered at a quarter of the pixels (half of each side) and stretched over the view;
//! once nothing has changed for [`SETTLE`], one full-resolution frame follows and is
//! kept until the next change. The policy lives here, apart from the window, so that
//! it is tested without one.

use std::time::{Duration, Instant};

/// How long nothing must change before the full-resolution frame is drawn.
pub const SETTLE: Duration = Duration::from_millis(150);
/// Each side is divided by this while moving (so a quarter of the pixels).
pub const REDUCTION: u32 = 2;
/// The level cap's tolerance of reduced frames (docs/design.md §7.2): patches whose
/// data move the transfer function's mapped value by less than this when the coarser
/// level draws them are left out while moving. Chosen from the measurements in
/// bench/viewer.md ("Level cap").
pub const REDUCED_TOLERANCE: f64 = 0.01;

/// Which resolution a frame is rendered at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quality {
    /// A quarter of the pixels, while something changes.
    Reduced,
    /// Every pixel of the view.
    Full,
}

impl Quality {
    /// The frame's size in pixels for a view of `width` x `height` pixels.
    pub fn size(self, width: u32, height: u32) -> (u32, u32) {
        match self {
            Quality::Full => (width.max(1), height.max(1)),
            Quality::Reduced => (
                width.div_ceil(REDUCTION).max(1),
                height.div_ceil(REDUCTION).max(1),
            ),
        }
    }

    /// The level cap's tolerance frames of this quality are drawn with, if any
    /// (`crate::coarse`): reduced frames leave out what is close to its coarser level,
    /// full frames draw every patch.
    pub fn tolerance(self) -> Option<f64> {
        match self {
            Quality::Reduced => Some(REDUCED_TOLERANCE),
            Quality::Full => None,
        }
    }

    /// Its name in the status bar.
    pub fn name(self) -> &'static str {
        match self {
            Quality::Reduced => "reduced",
            Quality::Full => "full",
        }
    }
}

/// What the last frames were and when the view last changed.
#[derive(Clone, Debug)]
pub struct Progressive {
    last_change: Option<Instant>,
    /// The quality of the frame on screen, `None` before the first or after a change.
    shown: Option<Quality>,
}

impl Default for Progressive {
    fn default() -> Progressive {
        Progressive::new()
    }
}

impl Progressive {
    /// Nothing drawn yet.
    pub fn new() -> Progressive {
        Progressive {
            last_change: None,
            shown: None,
        }
    }

    /// The view or a parameter changed at `now`: the frame on screen is stale.
    pub fn changed(&mut self, now: Instant) {
        self.last_change = Some(now);
        self.shown = None;
    }

    /// The frame to render at `now`, if one is needed: reduced while changes are
    /// recent, full once settled (and the first frame is full, since nothing moves),
    /// none when the full frame is on screen.
    pub fn next(&self, now: Instant) -> Option<Quality> {
        let moving = self
            .last_change
            .is_some_and(|t| now.saturating_duration_since(t) < SETTLE);
        match (moving, self.shown) {
            (true, Some(Quality::Reduced)) => None,
            (true, _) => Some(Quality::Reduced),
            (false, Some(Quality::Full)) => None,
            (false, _) => Some(Quality::Full),
        }
    }

    /// A frame of `quality` is on screen.
    pub fn drawn(&mut self, quality: Quality) {
        self.shown = Some(quality);
    }

    /// How long after `now` a full frame becomes due, when one will be (the window
    /// asks to be woken then).
    pub fn wake_in(&self, now: Instant) -> Option<Duration> {
        match self.shown {
            Some(Quality::Full) => None,
            _ => Some(
                self.last_change
                    .map(|t| SETTLE.saturating_sub(now.saturating_duration_since(t)))
                    .unwrap_or_default(),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduced_frames_have_a_quarter_of_the_pixels() {
        assert_eq!(Quality::Reduced.size(640, 400), (320, 200));
        assert_eq!(Quality::Reduced.size(641, 1), (321, 1));
        assert_eq!(Quality::Full.size(640, 400), (640, 400));
        assert_eq!(Quality::Full.size(0, 0), (1, 1));
    }

    #[test]
    fn only_reduced_frames_are_capped() {
        let t = Quality::Reduced.tolerance().unwrap();
        assert!(
            t > 0.0 && t < 1.0,
            "a cap that removes some patches, not all: {t}"
        );
        assert_eq!(Quality::Full.tolerance(), None);
    }

    #[test]
    fn moving_gives_reduced_frames_then_one_full_frame() {
        let t0 = Instant::now();
        let mut p = Progressive::new();
        assert_eq!(p.next(t0), Some(Quality::Full), "the first frame is full");
        p.drawn(Quality::Full);
        assert_eq!(p.next(t0), None, "nothing changed");
        p.changed(t0);
        assert_eq!(p.next(t0), Some(Quality::Reduced));
        p.drawn(Quality::Reduced);
        // A reduced frame is on screen and nothing changed since: no new frame.
        assert_eq!(p.next(t0 + SETTLE / 2), None);
        assert!(p.wake_in(t0 + SETTLE / 2).unwrap() <= SETTLE / 2);
        p.changed(t0 + SETTLE / 2);
        assert_eq!(p.next(t0 + SETTLE / 2), Some(Quality::Reduced));
        p.drawn(Quality::Reduced);
        let later = t0 + SETTLE / 2 + SETTLE;
        assert_eq!(p.next(later), Some(Quality::Full), "settled");
        assert_eq!(p.wake_in(later), Some(Duration::ZERO));
        p.drawn(Quality::Full);
        assert_eq!(p.next(later), None);
        assert_eq!(p.wake_in(later), None);
    }
}
