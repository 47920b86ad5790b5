//! The precision of the slice renderer's frame buffer: what every blend is rounded to.

use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// The frame buffer's channel format. Every blend's result is rounded to it, as a GPU's
/// blend unit writes it back.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SlicePrecision {
    /// 32-bit float (`Rgba32Float`): no rounding beyond f32's.
    F32,
    /// IEEE half (`Rgba16Float`), round to nearest even: the backend's default.
    #[default]
    F16,
    /// 8-bit unsigned normalised (`Rgba8Unorm`), the 2006 default: values clamped to
    /// [0, 1] and rounded to the nearest 1/255.
    U8,
}

impl SlicePrecision {
    /// Every precision, finest first.
    pub const ALL: [SlicePrecision; 3] =
        [SlicePrecision::F32, SlicePrecision::F16, SlicePrecision::U8];

    /// The name front ends and scene files use (`f32`, `f16`, `u8`).
    pub fn name(self) -> &'static str {
        match self {
            SlicePrecision::F32 => "f32",
            SlicePrecision::F16 => "f16",
            SlicePrecision::U8 => "u8",
        }
    }

    /// Whether this is the default (scene files leave it out then).
    pub fn is_default(&self) -> bool {
        *self == SlicePrecision::default()
    }
}

impl FromStr for SlicePrecision {
    type Err = crate::Error;

    fn from_str(s: &str) -> crate::Result<SlicePrecision> {
        SlicePrecision::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| crate::Error::UnknownName {
                kind: "slice precision",
                name: s.to_string(),
                choices: SlicePrecision::ALL
                    .iter()
                    .map(|p| p.name().to_string())
                    .collect(),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_unknown_ones_list_the_choices() {
        for p in SlicePrecision::ALL {
            assert_eq!(p.name().parse::<SlicePrecision>().unwrap(), p);
        }
        let e = "f64".parse::<SlicePrecision>().unwrap_err().to_string();
        assert!(e.contains("f32, f16, u8"), "{e}");
    }
}
