//! Which output of a time series is shown, and playing through them (issue 16): a
//! slider and the arrow keys pick an output, play (Space) advances one output at a
//! time, never before the current output's full-quality frame is on screen and never
//! faster than [`PLAY_PERIOD`]; past the last output it starts again at the first. The
//! outputs themselves are the library's `amray::Series`; this is the policy alone, so
//! that it is tested without a window.

use std::time::{Duration, Instant};

/// The shortest time an output stays on screen while playing.
pub const PLAY_PERIOD: Duration = Duration::from_millis(500);

/// The output shown and whether the series plays.
#[derive(Clone, Debug)]
pub struct Playback {
    len: usize,
    index: usize,
    playing: bool,
    /// When the output shown became the current one.
    since: Option<Instant>,
    /// Whether the current output's full-quality frame has been drawn.
    drawn: bool,
}

impl Playback {
    /// The first of `len` outputs (at least one), paused.
    pub fn new(len: usize) -> Playback {
        Playback {
            len: len.max(1),
            index: 0,
            playing: false,
            since: None,
            drawn: false,
        }
    }

    /// The number of outputs (never zero).
    pub fn outputs(&self) -> usize {
        self.len
    }

    /// The output shown.
    pub fn index(&self) -> usize {
        self.index
    }

    /// Whether it plays.
    pub fn playing(&self) -> bool {
        self.playing
    }

    /// Play or pause at `now`; a series of one output never plays.
    pub fn toggle_play(&mut self, now: Instant) {
        self.playing = !self.playing && self.len > 1;
        self.since.get_or_insert(now);
    }

    /// Show output `index` (clamped to the last) from `now`; true when that is another
    /// output than the one shown.
    pub fn go_to(&mut self, index: usize, now: Instant) -> bool {
        let index = index.min(self.len - 1);
        if index == self.index {
            return false;
        }
        self.index = index;
        self.since = Some(now);
        self.drawn = false;
        true
    }

    /// Show the output `delta` after the current one (before it for a negative
    /// `delta`), wrapping around at either end; true when it changed.
    pub fn step(&mut self, delta: isize, now: Instant) -> bool {
        let n = self.len as isize;
        let next = (self.index as isize + delta).rem_euclid(n) as usize;
        self.go_to(next, now)
    }

    /// The current output's full-quality frame is on screen.
    pub fn drawn_full(&mut self) {
        self.drawn = true;
    }

    /// While playing: the output to show at `now`, when it is time for the next one.
    pub fn tick(&mut self, now: Instant) -> Option<usize> {
        if !self.due(now) {
            return None;
        }
        self.step(1, now);
        Some(self.index)
    }

    fn due(&self, now: Instant) -> bool {
        self.playing
            && self.drawn
            && self
                .since
                .is_none_or(|t| now.saturating_duration_since(t) >= PLAY_PERIOD)
    }

    /// While playing with the current frame drawn: how long after `now` the next output
    /// is due (the window asks to be woken then).
    pub fn wake_in(&self, now: Instant) -> Option<Duration> {
        (self.playing && self.drawn).then(|| {
            self.since
                .map(|t| PLAY_PERIOD.saturating_sub(now.saturating_duration_since(t)))
                .unwrap_or_default()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stepping_wraps_at_both_ends() {
        let t = Instant::now();
        let mut p = Playback::new(3);
        assert!(p.step(1, t));
        assert!(p.step(1, t));
        assert_eq!(p.index(), 2);
        assert!(p.step(1, t), "past the last is the first");
        assert_eq!(p.index(), 0);
        assert!(p.step(-1, t));
        assert_eq!(p.index(), 2, "before the first is the last");
        assert!(!p.go_to(7, t), "clamped to the last, which is shown");
        assert!(p.go_to(0, t));
        let mut one = Playback::new(1);
        assert!(!one.step(1, t));
        one.toggle_play(t);
        assert!(!one.playing(), "one output never plays");
    }

    #[test]
    fn play_waits_for_the_full_frame_and_the_period() {
        let t0 = Instant::now();
        let mut p = Playback::new(3);
        assert_eq!(p.tick(t0 + PLAY_PERIOD * 4), None, "paused");
        p.toggle_play(t0);
        assert!(p.playing());
        p.drawn_full();
        assert_eq!(p.tick(t0 + PLAY_PERIOD / 2), None, "too soon");
        assert!(p.wake_in(t0 + PLAY_PERIOD / 2).unwrap() <= PLAY_PERIOD / 2);
        let t1 = t0 + PLAY_PERIOD;
        assert_eq!(p.tick(t1), Some(1));
        // The next output's frame is not drawn yet: no skipping ahead, however late.
        assert_eq!(p.tick(t1 + PLAY_PERIOD * 10), None);
        assert_eq!(p.wake_in(t1 + PLAY_PERIOD * 10), None);
        p.drawn_full();
        let t2 = t1 + PLAY_PERIOD * 10;
        assert_eq!(p.tick(t2), Some(2));
        p.drawn_full();
        assert_eq!(
            p.tick(t2 + PLAY_PERIOD),
            Some(0),
            "it plays on from the first"
        );
        p.toggle_play(t2);
        p.drawn_full();
        assert!(!p.playing());
        assert_eq!(p.tick(t2 + PLAY_PERIOD * 3), None, "paused again");
    }
}
