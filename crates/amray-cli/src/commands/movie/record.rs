//! `movie.toml`: what a movie's frames depend on, kept beside them, so that a rerun into
//! the same directory reuses frames only when they belong to the same movie (and not
//! mixes frames of two settings).

use std::path::Path;

use anyhow::{Context, Result, bail};
use serde::Serialize;

use amray::camera::Camera;
use amray::scene::{DataSource, Scene};

/// The record's file name in the frame directory.
pub const FILE: &str = "movie.toml";

/// How the camera moves over the frames.
#[derive(Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PathRecord {
    /// Orbit by this many degrees about the look-at point and the up vector.
    Orbit { degrees: f64 },
    /// Move linearly to this camera.
    To { camera: Camera },
}

/// Everything a frame's pixels depend on: the frame count and camera path (which place
/// each frame's camera), the series in time order, the time label, and the scene of the
/// first frame with the series' fixed range (data, field, size, camera, transfer
/// function, sampling, tone map). The ray caster's backend is not part of it: CPU and GPU
/// frames agree to 1e-3 of the image maximum; but the slice baseline's frames are
/// another renderer's, so `renderer` says "slices" for them (and is absent otherwise,
/// so that records written before it existed still match).
#[derive(Serialize)]
pub struct MovieRecord<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub renderer: Option<&'static str>,
    pub frames: u32,
    pub label_time: bool,
    pub path: PathRecord,
    pub outputs: Vec<&'a DataSource>,
    pub scene: &'a Scene,
}

/// Dotted names of the entries of `a` and `b` that differ (tables compared key by key).
fn differences(a: &toml::Value, b: &toml::Value, at: &str, out: &mut Vec<String>) {
    match (a, b) {
        (toml::Value::Table(ta), toml::Value::Table(tb)) => {
            let mut keys: Vec<&String> = ta.keys().chain(tb.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                let name = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                match (ta.get(k), tb.get(k)) {
                    (Some(x), Some(y)) => differences(x, y, &name, out),
                    _ => out.push(name),
                }
            }
        }
        _ if a != b => out.push(at.to_string()),
        _ => {}
    }
}

impl MovieRecord<'_> {
    /// Check `dir` against this record and write it there: an existing record that
    /// differs is an error naming what differs; frames without a record (written before
    /// records were kept) are reused with a note.
    pub fn claim(&self, dir: &Path, has_frames: bool) -> Result<()> {
        let path = dir.join(FILE);
        let text = toml::to_string(self).context("writing the movie record")?;
        if path.is_file() {
            let old = std::fs::read_to_string(&path)
                .with_context(|| format!("reading {}", path.display()))?;
            let old: toml::Value = toml::from_str(&old)
                .with_context(|| format!("{} is not a movie record", path.display()))?;
            let new: toml::Value = toml::from_str(&text).context("reading the movie record")?;
            let mut diff = Vec::new();
            differences(&old, &new, "", &mut diff);
            if !diff.is_empty() {
                bail!(
                    "{} holds frames of another movie ({} differs: {}); render into another \
                     directory, or delete this one to start again",
                    dir.display(),
                    FILE,
                    diff.join(", ")
                );
            }
            return Ok(());
        }
        if has_frames {
            println!(
                "note: {} has frames but no {FILE}; reusing them as they are",
                dir.display()
            );
        }
        amray::io::write_atomic(&path, text.as_bytes())?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::differences;

    #[test]
    fn differences_name_the_changed_entries() {
        let a: toml::Value = toml::from_str("frames = 4\n[scene]\nfield = 'd'\nw = 1\n").unwrap();
        let b: toml::Value = toml::from_str("frames = 4\n[scene]\nfield = 't'\nh = 1\n").unwrap();
        let mut out = Vec::new();
        differences(&a, &b, "", &mut out);
        assert_eq!(out, ["scene.field", "scene.h", "scene.w"]);
        out.clear();
        differences(&a, &a, "", &mut out);
        assert!(out.is_empty());
    }
}
