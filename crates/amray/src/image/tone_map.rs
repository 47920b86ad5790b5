//! Tone mapping: turning linear, unclamped radiance plus transmittance into 8-bit display
//! colour (docs/design.md §5). This is the only place where exposure, background colour and the
//! sRGB transfer curve are applied; float outputs (EXR, NPY) never see them.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::Image;

/// How linear radiance becomes 8-bit colour.
///
/// Per channel: `c = exposure * radiance + background * transmittance`, clamped to
/// `[0, 1]`, encoded with the sRGB curve (or left linear), scaled to 255 and rounded.
/// The background is composited through the transmittance and is *not* scaled by the
/// exposure: it is the colour the viewer sees where the volume is empty.
///
/// Lives in scene files (`#[serde(default)]`: every field may be left out), e.g.
/// `exposure = 2.0`, `background = [0.0, 0.0, 0.1]`, `srgb = true`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ToneMap {
    /// Linear multiplier on radiance (not stops: 2 is one stop brighter). Default 1.
    pub exposure: f32,
    /// Linear RGB colour behind the volume, seen through its transmittance. Default black.
    pub background: [f32; 3],
    /// Encode with the sRGB transfer curve (true, the default) or write linear values
    /// (false, gamma 1).
    pub srgb: bool,
}

impl Default for ToneMap {
    fn default() -> ToneMap {
        ToneMap {
            exposure: 1.0,
            background: [0.0; 3],
            srgb: true,
        }
    }
}

impl ToneMap {
    /// The 8-bit colour of one pixel.
    pub fn apply(&self, radiance: [f32; 3], transmittance: [f32; 3]) -> [u8; 3] {
        std::array::from_fn(|c| {
            let linear = self.exposure * radiance[c] + self.background[c] * transmittance[c];
            let encoded = if self.srgb {
                srgb_oetf(clamp01(linear))
            } else {
                clamp01(linear)
            };
            // `encoded` is in [0, 1], so the cast cannot saturate.
            (encoded * 255.0).round() as u8
        })
    }

    /// An exposure that maps the `percentile`-th percentile (0..=100, clamped) of the
    /// luminance of `image`'s lit pixels to 1, e.g. `auto_exposure(&img, 99.5)`.
    ///
    /// Luminance is Rec. 709 (`0.2126 R + 0.7152 G + 0.0722 B`) of the radiance alone
    /// (background excluded). Only pixels with positive, finite luminance count, so a
    /// small object on an empty background is exposed for the object, not for the
    /// emptiness around it. Useful where the radiance scale is arbitrary (projections,
    /// demos). Returns 1 when no pixel is lit.
    pub fn auto_exposure(image: &Image, percentile: f32) -> f32 {
        let mut lit: Vec<f32> = image
            .radiance()
            .iter()
            .map(|&[r, g, b]| 0.2126 * r + 0.7152 * g + 0.0722 * b)
            .filter(|y| y.is_finite() && *y > 0.0)
            .collect();
        if lit.is_empty() {
            return 1.0;
        }
        let p = if percentile.is_nan() {
            100.0
        } else {
            percentile.clamp(0.0, 100.0)
        };
        // Nearest-rank percentile: the smallest value with at least p% of values <= it.
        // Multiply before dividing (in f64) so that whole-number ranks stay exact.
        let rank = (f64::from(p) * lit.len() as f64 / 100.0).ceil() as usize;
        let k = rank.clamp(1, lit.len()) - 1;
        let (_, &mut level, _) = lit.select_nth_unstable_by(k, f32::total_cmp);
        let exposure = 1.0 / level;
        // A tiny positive level can overflow 1/level; fall back to no scaling then.
        if exposure.is_finite() { exposure } else { 1.0 }
    }
}

/// Clamp to `[0, 1]`, sending NaN to 0 (a NaN pixel shows as black rather than
/// poisoning the encode).
fn clamp01(v: f32) -> f32 {
    if v > 0.0 { v.min(1.0) } else { 0.0 }
}

/// The sRGB opto-electronic transfer function (IEC 61966-2-1) on `[0, 1]`.
fn srgb_oetf(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// The whole image as 8-bit RGB bytes, row-major, row 0 at the top (`3 * width * height`).
pub fn to_rgb8(image: &Image, tone: &ToneMap) -> Vec<u8> {
    image
        .radiance()
        .par_iter()
        .zip(image.transmittance().par_iter())
        .flat_map_iter(|(&l, &t)| tone.apply(l, t))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const OPAQUE: [f32; 3] = [0.0; 3];
    const CLEAR: [f32; 3] = [1.0; 3];

    #[test]
    fn zero_radiance_shows_the_background() {
        let tone = ToneMap {
            background: [1.0, 0.0, 0.5],
            ..ToneMap::default()
        };
        assert_eq!(tone.apply([0.0; 3], CLEAR), [255, 0, 188]);
        assert_eq!(ToneMap::default().apply([0.0; 3], CLEAR), [0, 0, 0]);
    }

    #[test]
    fn srgb_of_a_half_is_188_and_linear_is_128() {
        assert_eq!(ToneMap::default().apply([0.5; 3], OPAQUE), [188; 3]);
        let linear = ToneMap {
            srgb: false,
            ..ToneMap::default()
        };
        assert_eq!(linear.apply([0.5; 3], OPAQUE), [128; 3]);
        assert_eq!(ToneMap::default().apply([1.0; 3], OPAQUE), [255; 3]);
        // The linear toe of the sRGB curve.
        assert_eq!(ToneMap::default().apply([0.001; 3], OPAQUE), [3; 3]);
    }

    #[test]
    fn exposure_scales_radiance_but_not_the_background() {
        let tone = ToneMap {
            exposure: 4.0,
            background: [0.25; 3],
            srgb: false,
        };
        // 4 * 0.125 + 0.25 * 0 = 0.5
        assert_eq!(tone.apply([0.125; 3], OPAQUE), [128; 3]);
        // 4 * 0 + 0.25 * 1 = 0.25
        assert_eq!(tone.apply([0.0; 3], CLEAR), [64; 3]);
    }

    #[test]
    fn out_of_range_and_nan_clamp() {
        let tone = ToneMap::default();
        assert_eq!(tone.apply([7.0, -3.0, f32::NAN], OPAQUE), [255, 0, 0]);
        assert_eq!(tone.apply([f32::INFINITY; 3], OPAQUE), [255; 3]);
    }

    #[test]
    fn background_is_composited_per_channel_through_transmittance() {
        let tone = ToneMap {
            background: [1.0; 3],
            srgb: false,
            ..ToneMap::default()
        };
        // Emission 0.25 in red; the volume lets half of the red background through,
        // none of the green and all of the blue.
        assert_eq!(tone.apply([0.25, 0.0, 0.0], [0.5, 0.0, 1.0]), [191, 0, 255]);
    }

    #[test]
    fn to_rgb8_is_row_major_top_first() {
        let img = Image::from_parts(
            2,
            1,
            vec![[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
            vec![OPAQUE, OPAQUE],
        );
        assert_eq!(to_rgb8(&img, &ToneMap::default()), [255, 0, 0, 0, 0, 255]);
    }

    #[test]
    fn auto_exposure_maps_the_percentile_of_lit_pixels_to_one() {
        // 100 lit pixels with luminance 1..=100 plus many empty ones, which must not count.
        let mut radiance: Vec<[f32; 3]> = (1..=100).map(|i| [i as f32; 3]).collect();
        radiance.extend(std::iter::repeat_n([0.0; 3], 900));
        let img = Image::from_parts(100, 10, radiance, vec![CLEAR; 1000]);
        let close = |a: f32, b: f32| (a - b).abs() <= 1e-5 * b;
        assert!(close(ToneMap::auto_exposure(&img, 99.0), 1.0 / 99.0));
        assert!(close(ToneMap::auto_exposure(&img, 100.0), 1.0 / 100.0));
        assert!(close(ToneMap::auto_exposure(&img, 250.0), 1.0 / 100.0));
        assert!(close(ToneMap::auto_exposure(&img, 0.0), 1.0));
        assert_eq!(ToneMap::auto_exposure(&Image::new(4, 4), 99.5), 1.0);
    }

    #[test]
    fn serde_fills_missing_fields_and_rejects_unknown_ones() {
        let t: ToneMap = serde_json::from_str(r#"{"exposure": 2.5}"#).unwrap();
        assert_eq!(
            t,
            ToneMap {
                exposure: 2.5,
                ..ToneMap::default()
            }
        );
        assert_eq!(
            serde_json::from_str::<ToneMap>("{}").unwrap(),
            ToneMap::default()
        );
        assert!(serde_json::from_str::<ToneMap>(r#"{"exposur": 2}"#).is_err());
        let back: ToneMap = serde_json::from_str(&serde_json::to_string(&t).unwrap()).unwrap();
        assert_eq!(back, t);
    }
}
