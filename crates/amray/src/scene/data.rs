//! Opening a scene's `[data]`: a dataset on disk in any format the readers know, or a
//! synthetic preset.

use std::path::PathBuf;

use super::DataSource;
use crate::io::{self, Dataset};
use crate::synth::{Preset, SynthOptions};
use crate::{Error, Result};

impl DataSource {
    /// A dataset on disk.
    pub fn path(path: impl Into<PathBuf>) -> DataSource {
        DataSource {
            path: Some(path.into()),
            synth: None,
            seed: None,
        }
    }

    /// A synthetic preset (`data1`, `data2`, `data3`), with its default seed unless given.
    pub fn synth(preset: &str, seed: Option<u64>) -> DataSource {
        DataSource {
            path: None,
            synth: Some(preset.to_string()),
            seed,
        }
    }

    /// Open the dataset: read a path's metadata (field data stay on disk until used), or
    /// generate the preset. Fails when the source names both or neither.
    pub fn open(&self) -> Result<Dataset> {
        self.check()?;
        match (&self.path, &self.synth) {
            (Some(path), _) => io::open_dataset(path),
            (None, Some(name)) => {
                let opts = SynthOptions {
                    seed: self.seed.unwrap_or(SynthOptions::default().seed),
                    ..SynthOptions::default()
                };
                Ok(Dataset::generated(
                    Preset::from_name(name)?.generate(&opts)?,
                ))
            }
            (None, None) => Err(Error::InvalidSetting {
                setting: "data".into(),
                what: "no dataset named: give a path or a synthetic preset".into(),
            }),
        }
    }
}
