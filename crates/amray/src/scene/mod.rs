//! Scene files (docs/design.md §8): everything needed to reproduce an image — data, field,
//! camera, image size, transfer function, sampling and tone mapping — as TOML that
//! `amray render --scene` reads and `--save-scene` writes.

mod check;
mod data;
mod defaults;
mod provenance;

use std::io::Read;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub use check::Invalid;
pub use provenance::Provenance;

use crate::camera::Camera;
use crate::image::ToneMap;
use crate::optics::TransferFunction;
use crate::render::RenderOptions;
use crate::{Error, Result};

/// Where a scene's data come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataSource {
    /// A dataset on disk.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<PathBuf>,
    /// A synthetic preset name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub synth: Option<String>,
    /// Seed of the synthetic preset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

/// Image size in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageSize {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// A complete, reproducible description of one rendered image.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The dataset.
    pub data: DataSource,
    /// The rendered field.
    pub field: String,
    /// Image size.
    pub image: ImageSize,
    /// The viewer.
    pub camera: Camera,
    /// Emission and absorption of sampled values.
    pub transfer_function: TransferFunction,
    /// Sampling settings.
    #[serde(default)]
    pub render: RenderOptions,
    /// How radiance becomes 8-bit colour.
    #[serde(default)]
    pub tone_map: ToneMap,
}

impl Scene {
    /// Parse a scene from TOML text; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &Path) -> Result<Scene> {
        let scene: Scene = toml::from_str(text)
            .map_err(|e| Error::format(origin, format!("not a valid scene file: {e}")))?;
        // serde's `deny_unknown_fields` does not reach the fieldless projection variant.
        if scene.transfer_function == TransferFunction::Projection {
            let table: toml::Table = toml::from_str(text)
                .map_err(|e| Error::format(origin, format!("not a valid scene file: {e}")))?;
            let tf = table.get("transfer_function").and_then(|t| t.as_table());
            if let Some(key) = tf.and_then(|t| t.keys().find(|k| *k != "kind")) {
                return Err(Error::format(
                    origin,
                    format!(
                        "not a valid scene file: unknown key `{key}` in [transfer_function]: \
                         a projection has no settings but `kind`"
                    ),
                ));
            }
        }
        Ok(scene)
    }

    /// The scene as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scene always serialises")
    }

    /// The largest scene file read, in bytes (scene files are a few hundred bytes).
    pub const MAX_FILE_BYTES: u64 = 1 << 20;

    /// Read a scene file: a regular file (not a FIFO or a device, which could block or
    /// never end) of at most [`Scene::MAX_FILE_BYTES`]. The values are parsed, not
    /// checked: see [`Scene::check`].
    pub fn load(path: &Path) -> Result<Scene> {
        let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
        if !meta.is_file() {
            return Err(Error::format(
                path,
                "not a regular file: a scene file must be a TOML file on disk",
            ));
        }
        if meta.len() > Self::MAX_FILE_BYTES {
            return Err(Error::format(
                path,
                format!(
                    "{} bytes is too large for a scene file (the limit is {})",
                    meta.len(),
                    Self::MAX_FILE_BYTES
                ),
            ));
        }
        let mut text = String::new();
        std::fs::File::open(path)
            .map_err(|e| Error::io(path, e))?
            // The file may grow between the check and the read.
            .take(Self::MAX_FILE_BYTES + 1)
            .read_to_string(&mut text)
            .map_err(|e| Error::io(path, e))?;
        if text.len() as u64 > Self::MAX_FILE_BYTES {
            return Err(Error::format(
                path,
                "grew past the scene file size limit while read",
            ));
        }
        Scene::from_toml(&text, path)
    }

    /// Read a scene file and check its values, naming an invalid one by the file and key.
    pub fn load_checked(path: &Path) -> Result<Scene> {
        let scene = Scene::load(path)?;
        scene.check(&Provenance::file(path))?;
        Ok(scene)
    }

    /// Write a scene file atomically.
    pub fn save(&self, path: &Path) -> Result<()> {
        crate::io::write_atomic(path, self.to_toml().as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Lens;
    use crate::optics::{ColormapTf, Gaussian, Opacity, Scale};

    fn scene() -> Scene {
        Scene {
            data: DataSource {
                path: None,
                synth: Some("data2".into()),
                seed: Some(3),
            },
            field: "density".into(),
            image: ImageSize {
                width: 64,
                height: 48,
            },
            camera: Camera {
                position: [2.0, 1.0, 0.5],
                look_at: [0.5; 3],
                up: [0.0, 0.0, 1.0],
                lens: Lens::Perspective { fov_y: 35.0 },
            },
            transfer_function: TransferFunction::Colormap(ColormapTf {
                colormap: "inferno".into(),
                scale: Scale::Log,
                range: Some([1e-2, 1e3]),
                opacity: Opacity::Gaussians {
                    gaussians: vec![Gaussian {
                        center: 0.7,
                        width: 0.05,
                        height: 1.0,
                    }],
                },
                opacity_scale: 20.0,
            }),
            render: RenderOptions::default(),
            tone_map: ToneMap::default(),
        }
    }

    #[test]
    fn round_trips_through_toml() {
        let s = scene();
        let text = s.to_toml();
        assert_eq!(Scene::from_toml(&text, Path::new("x.toml")).unwrap(), s);
        let mut p = s.clone();
        p.transfer_function = TransferFunction::Projection;
        p.camera.lens = Lens::Orthographic { width: 1.0 };
        assert_eq!(
            Scene::from_toml(&p.to_toml(), Path::new("x.toml")).unwrap(),
            p
        );
    }

    #[test]
    fn a_projection_takes_no_settings() {
        let mut p = scene();
        p.transfer_function = TransferFunction::Projection;
        let text = p.to_toml().replace(
            "kind = \"projection\"",
            "kind = \"projection\"\nrange = [1, 2]",
        );
        let e = Scene::from_toml(&text, Path::new("p.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("p.toml") && e.contains("`range`"), "{e}");
        assert!(Scene::from_toml(&p.to_toml(), Path::new("p.toml")).is_ok());
    }

    #[test]
    fn unknown_keys_are_errors_naming_the_file() {
        let text = scene().to_toml().replace("field =", "feild =");
        let e = Scene::from_toml(&text, Path::new("my.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("my.toml") && e.contains("feild"), "{e}");
    }
}
