//! Named colormaps, from the `colorous` crate (matplotlib's perceptual maps and more),
//! converted to linear RGB because images are tone mapped to sRGB only when written.

use crate::{Error, Result};

/// The colormap names amray accepts.
pub const COLORMAP_NAMES: &[&str] = &[
    "viridis",
    "inferno",
    "magma",
    "plasma",
    "cividis",
    "turbo",
    "cubehelix",
    "greys",
    "blues",
    "reds",
    "spectral",
    "rdbu",
];

/// A named colormap.
#[derive(Clone, Copy)]
pub struct Colormap {
    gradient: colorous::Gradient,
    /// Reverse the map (like matplotlib's `_r` suffix).
    reversed: bool,
}

impl std::fmt::Debug for Colormap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Colormap")
            .field("reversed", &self.reversed)
            .finish()
    }
}

fn srgb_to_linear(c: u8) -> f32 {
    let v = c as f32 / 255.0;
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

impl Colormap {
    /// Look up a colormap by name (case-insensitive; `_r` reverses it).
    pub fn by_name(name: &str) -> Result<Colormap> {
        let lower = name.to_ascii_lowercase();
        let (base, reversed) = match lower.strip_suffix("_r") {
            Some(b) => (b, true),
            None => (lower.as_str(), false),
        };
        let gradient = match base {
            "viridis" => colorous::VIRIDIS,
            "inferno" => colorous::INFERNO,
            "magma" => colorous::MAGMA,
            "plasma" => colorous::PLASMA,
            "cividis" => colorous::CIVIDIS,
            "turbo" => colorous::TURBO,
            "cubehelix" => colorous::CUBEHELIX,
            "greys" | "gray" | "grey" => colorous::GREYS,
            "blues" => colorous::BLUES,
            "reds" => colorous::REDS,
            "spectral" => colorous::SPECTRAL,
            "rdbu" => colorous::RED_BLUE,
            _ => {
                return Err(Error::UnknownName {
                    kind: "colormap",
                    name: name.to_string(),
                    choices: COLORMAP_NAMES.iter().map(|s| s.to_string()).collect(),
                });
            }
        };
        Ok(Colormap { gradient, reversed })
    }

    /// Linear RGB at `t` in `[0, 1]`.
    pub fn eval(&self, t: f64) -> [f32; 3] {
        let t = t.clamp(0.0, 1.0);
        let t = if self.reversed { 1.0 - t } else { t };
        let c = self.gradient.eval_continuous(t);
        [
            srgb_to_linear(c.r),
            srgb_to_linear(c.g),
            srgb_to_linear(c.b),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_name_resolves_and_unknown_lists_choices() {
        for n in COLORMAP_NAMES {
            Colormap::by_name(n).unwrap();
        }
        let e = Colormap::by_name("nope").unwrap_err().to_string();
        assert!(e.contains("viridis"), "{e}");
    }

    #[test]
    fn viridis_runs_dark_purple_to_yellow_and_reverses() {
        let v = Colormap::by_name("viridis").unwrap();
        let lo = v.eval(0.0);
        let hi = v.eval(1.0);
        assert!(lo[2] > lo[1] && hi[0] > hi[2], "{lo:?} {hi:?}");
        assert_eq!(Colormap::by_name("viridis_r").unwrap().eval(0.0), hi);
    }
}
