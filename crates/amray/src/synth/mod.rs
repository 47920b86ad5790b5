//! The synthetic "first star" generator. (Being written.)

use crate::{Error, Hierarchy, Result};

/// Built-in datasets named after the paper's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    /// 32³ root.
    Data1,
    /// 64³ root.
    Data2,
    /// 128³ root.
    Data3,
}

/// Generation options.
#[derive(Clone, Debug, Default)]
pub struct SynthOptions {
    /// Random seed.
    pub seed: u64,
}

impl Preset {
    /// Build the hierarchy.
    pub fn generate(&self, _opts: &SynthOptions) -> Result<Hierarchy> {
        Err(Error::UnknownName {
            kind: "preset",
            name: format!("{self:?}"),
            choices: vec![],
        })
    }
}
