//! The keyboard shortcuts: one table that both the key handling and the help panel
//! read, so that the help never lists a key that does nothing.

use amray::camera::Axis;
use eframe::egui::Key;

/// What a shortcut does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Show or hide the help panel.
    Help,
    /// Back to the starting camera.
    Reset,
    /// Look along an axis at the whole domain.
    AxisView(Axis),
    /// Switch perspective and orthographic.
    ToggleLens,
    /// Write a PNG of the full-quality frame.
    Screenshot,
    /// Write the scene as TOML that `amray render --scene` reproduces.
    SaveScene,
    /// Switch between auto and fixed exposure.
    ToggleAutoExposure,
    /// Show or hide the patch boxes coloured by level.
    ToggleBoxes,
    /// Play or pause a time series.
    TogglePlay,
    /// Show the next output of a time series.
    NextOutput,
    /// Show the previous output of a time series.
    PreviousOutput,
}

/// A key, with Ctrl or not.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Chord {
    /// The key.
    pub key: Key,
    /// Whether Ctrl (Cmd on macOS) is held.
    pub command: bool,
}

const fn plain(key: Key) -> Chord {
    Chord {
        key,
        command: false,
    }
}

/// Every shortcut: the chord, its label in the help panel, and what it does.
pub const SHORTCUTS: [(Chord, &str, Action); 14] = [
    (plain(Key::F1), "F1 or ?", Action::Help),
    (plain(Key::R), "R", Action::Reset),
    (plain(Key::X), "X", Action::AxisView(Axis::X)),
    (plain(Key::Y), "Y", Action::AxisView(Axis::Y)),
    (plain(Key::Z), "Z", Action::AxisView(Axis::Z)),
    (plain(Key::O), "O", Action::ToggleLens),
    (plain(Key::E), "E", Action::ToggleAutoExposure),
    (plain(Key::B), "B", Action::ToggleBoxes),
    (plain(Key::Space), "Space", Action::TogglePlay),
    (plain(Key::ArrowRight), "→", Action::NextOutput),
    (plain(Key::ArrowLeft), "←", Action::PreviousOutput),
    (plain(Key::S), "S", Action::Screenshot),
    (
        Chord {
            key: Key::S,
            command: true,
        },
        "Ctrl+S",
        Action::SaveScene,
    ),
    (plain(Key::Questionmark), "?", Action::Help),
];

/// The mouse, for the help panel (not keys, so not in [`SHORTCUTS`]).
pub const MOUSE: [(&str, &str); 3] = [
    ("drag", "orbit about the look-at point"),
    ("Shift+drag or right-drag", "pan"),
    ("wheel", "zoom"),
];

impl Action {
    /// What the help panel says it does.
    pub fn describe(self) -> &'static str {
        match self {
            Action::Help => "show or hide this help",
            Action::Reset => "reset the camera",
            Action::AxisView(Axis::X) => "look along x",
            Action::AxisView(Axis::Y) => "look along y",
            Action::AxisView(Axis::Z) => "look along z",
            Action::ToggleLens => "orthographic / perspective",
            Action::Screenshot => "screenshot (PNG of the full-quality frame)",
            Action::SaveScene => "save the scene (TOML for amray render --scene)",
            Action::ToggleAutoExposure => "auto / fixed exposure",
            Action::ToggleBoxes => "patch boxes coloured by level, on / off",
            Action::TogglePlay => "play / pause a time series",
            Action::NextOutput => "next output of a time series",
            Action::PreviousOutput => "previous output of a time series",
        }
    }
}

/// The action of `key` pressed with `command` held or not, if any.
pub fn action(key: Key, command: bool) -> Option<Action> {
    SHORTCUTS
        .iter()
        .find(|(c, _, _)| c.key == key && c.command == command)
        .map(|&(_, _, a)| a)
}

/// The help panel's lines: (keys, what they do), each action once.
pub fn help_lines() -> Vec<(&'static str, &'static str)> {
    let mut lines: Vec<(&str, &str)> = Vec::new();
    let mut seen = Vec::new();
    for (_, label, a) in SHORTCUTS {
        if !seen.contains(&a) {
            seen.push(a);
            lines.push((label, a.describe()));
        }
    }
    lines.extend(MOUSE);
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ctrl_s_saves_the_scene_and_s_takes_a_screenshot() {
        assert_eq!(action(Key::S, false), Some(Action::Screenshot));
        assert_eq!(action(Key::S, true), Some(Action::SaveScene));
        assert_eq!(action(Key::Questionmark, false), Some(Action::Help));
        assert_eq!(action(Key::Q, false), None);
        assert_eq!(action(Key::Space, false), Some(Action::TogglePlay));
    }

    #[test]
    fn the_help_lists_every_action_once() {
        let lines = help_lines();
        for (_, _, a) in SHORTCUTS {
            let n = lines.iter().filter(|(_, d)| *d == a.describe()).count();
            assert_eq!(n, 1, "{a:?}");
        }
        assert!(lines.iter().any(|(k, _)| k.contains("F1")));
    }
}
