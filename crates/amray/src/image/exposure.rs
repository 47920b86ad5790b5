//! The exposure a user asks for: a fixed multiplier, or `auto` (measured from the image).
//! Parsed here so that every front end accepts the same spellings and refuses the same
//! values.

use std::str::FromStr;

use super::{Image, ToneMap};

/// An exposure setting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Exposure {
    /// Map the 99.5th percentile of the lit pixels' luminance to 1
    /// ([`ToneMap::auto_exposure`]).
    Auto,
    /// A positive, finite linear multiplier.
    Fixed(f32),
}

impl Exposure {
    /// The percentile `Auto` maps to 1.
    pub const AUTO_PERCENTILE: f32 = 99.5;

    /// The multiplier for `image`.
    pub fn resolve(self, image: &Image) -> f32 {
        match self {
            Exposure::Auto => ToneMap::auto_exposure(image, Self::AUTO_PERCENTILE),
            Exposure::Fixed(e) => e,
        }
    }
}

impl FromStr for Exposure {
    type Err = String;

    /// `auto`, or a positive finite number.
    fn from_str(s: &str) -> Result<Exposure, String> {
        if s.trim().eq_ignore_ascii_case("auto") {
            return Ok(Exposure::Auto);
        }
        match s.trim().parse::<f32>() {
            Ok(e) if e.is_finite() && e > 0.0 => Ok(Exposure::Fixed(e)),
            Ok(e) => Err(format!(
                "the exposure must be a positive number or auto, got {e}"
            )),
            Err(_) => Err(format!(
                "the exposure must be a positive number or auto, got {s:?}"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exposures_are_auto_or_positive_numbers() {
        assert_eq!("auto".parse(), Ok(Exposure::Auto));
        assert_eq!("2.5".parse(), Ok(Exposure::Fixed(2.5)));
        for bad in ["nan", "0", "-1", "inf", "bright"] {
            let e = bad.parse::<Exposure>().unwrap_err();
            assert!(e.contains("positive number or auto"), "{bad}: {e}");
        }
    }
}
