//! Where each value of a scene came from — a scene file, a front end's setting (a
//! command-line flag, a widget, a Python argument), or the defaults — so that an invalid
//! value is reported under the name the user gave it: `--step`, or `my.toml, key
//! render.step`.

use std::path::{Path, PathBuf};

/// The origins of a scene's values, keyed by their dotted scene-file key
/// (`render.step`, `transfer_function.range`, `image.width`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Provenance {
    file: Option<PathBuf>,
    /// (key, the front end's name for the setting), in the order they were set.
    settings: Vec<(String, String)>,
}

impl Provenance {
    /// Every value is a default (none is from a file or a setting yet).
    pub fn defaults() -> Provenance {
        Provenance::default()
    }

    /// Values not set otherwise come from the scene file at `path`.
    pub fn file(path: &Path) -> Provenance {
        Provenance {
            file: Some(path.to_path_buf()),
            settings: Vec::new(),
        }
    }

    /// The scene file the values not set otherwise come from, if any.
    pub fn scene_file(&self) -> Option<&Path> {
        self.file.as_deref()
    }

    /// Record that the front end setting `name` (e.g. `--step`) set the value at `key`
    /// (e.g. `render.step`), and everything under it.
    pub fn set(&mut self, key: &str, name: impl Into<String>) {
        self.settings.push((key.to_string(), name.into()));
    }

    /// How to name the value at `key` to the user: the setting that set it (the latest,
    /// and the most specific key when several cover it), else the scene file and key,
    /// else the key itself.
    pub fn describe(&self, key: &str) -> String {
        let covers = |k: &str| key == k || key.strip_prefix(k).is_some_and(|r| r.starts_with('.'));
        let best = self
            .settings
            .iter()
            .enumerate()
            .filter(|(_, (k, _))| covers(k))
            .max_by_key(|(i, (k, _))| (k.len(), *i));
        match (best, &self.file) {
            (Some((_, (_, name))), _) => name.clone(),
            (None, Some(file)) => format!("{}, key {key}", file.display()),
            (None, None) => format!("scene key {key}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_setting_names_its_key_and_keys_below_it() {
        let mut p = Provenance::file(Path::new("a.toml"));
        p.set("transfer_function", "--tf");
        p.set("transfer_function.range", "--range");
        assert_eq!(p.describe("transfer_function.range"), "--range");
        assert_eq!(p.describe("transfer_function.opacity_scale"), "--tf");
        assert_eq!(
            p.describe("transfer_functions"),
            "a.toml, key transfer_functions"
        );
        assert_eq!(p.describe("render.step"), "a.toml, key render.step");
        assert_eq!(
            Provenance::defaults().describe("render.step"),
            "scene key render.step"
        );
    }
}
