//! Error metrics of an image against a reference: RMSE and PSNR on the linear radiance
//! (peak: the reference's largest channel value over the whole image) and on the
//! tone-mapped 8-bit image (peak 255), over every pixel or over a [`Mask`].

use serde::{Serialize, Serializer};

use super::Mask;
use crate::image::{ToneMap, to_rgb8};
use crate::{Error, Image, Result};

/// RMSE and PSNR of one comparison. PSNR is `20 log10(peak / RMSE)`: infinite for equal
/// images (serialised as the string `"inf"`, JSON having no infinity), and NaN where no
/// pixel was compared (an empty mask; serialised as `null`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Score {
    /// Root mean square difference over the pixels' channels.
    pub rmse: f64,
    /// Peak signal-to-noise ratio in dB.
    #[serde(serialize_with = "psnr_value")]
    pub psnr: f64,
}

/// Both kinds of error of one image against the reference, over one set of pixels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// On the linear radiance, peak = the reference's largest channel value.
    pub linear: Score,
    /// On the tone-mapped 8-bit image, peak = 255.
    pub rgb8: Score,
    /// Pixels compared.
    pub pixels: u64,
}

fn psnr_value<S: Serializer>(v: &f64, s: S) -> std::result::Result<S::Ok, S::Error> {
    if v.is_infinite() && *v > 0.0 {
        s.serialize_str("inf")
    } else if v.is_finite() {
        s.serialize_f64(*v)
    } else {
        s.serialize_none()
    }
}

/// `20 log10(peak / rmse)`: infinite at `rmse == 0`.
pub fn psnr(peak: f64, rmse: f64) -> f64 {
    if rmse == 0.0 {
        f64::INFINITY
    } else {
        20.0 * (peak / rmse).log10()
    }
}

/// The root mean square of `a − b` over the pixels `keep` selects, three channels
/// each, and the pixel count.
fn rmse<T: Copy + Into<f64>>(
    a: &[[T; 3]],
    b: &[[T; 3]],
    keep: impl Fn(usize) -> bool,
) -> (f64, u64) {
    let (mut sum, mut n) = (0.0, 0u64);
    for (i, (p, q)) in a.iter().zip(b).enumerate() {
        if keep(i) {
            for c in 0..3 {
                let d = p[c].into() - q[c].into();
                sum += d * d;
            }
            n += 1;
        }
    }
    let rmse = if n == 0 {
        f64::NAN
    } else {
        (sum / (3 * n) as f64).sqrt()
    };
    (rmse, n)
}

/// The largest channel value of `image`'s radiance (0 for an empty or black image).
pub fn peak(image: &Image) -> f64 {
    image
        .radiance()
        .iter()
        .flatten()
        .fold(0.0f64, |m, &v| m.max(f64::from(v)))
}

/// A reference image prepared for comparisons: its peak and its 8-bit colours.
pub struct Reference<'a> {
    image: &'a Image,
    tone: ToneMap,
    peak: f64,
    rgb8: Vec<[u8; 3]>,
}

impl<'a> Reference<'a> {
    /// Prepare `image` for comparisons, tone-mapped with `tone` for the 8-bit metrics.
    pub fn new(image: &'a Image, tone: ToneMap) -> Reference<'a> {
        Reference {
            image,
            tone,
            peak: peak(image),
            rgb8: rgb8_pixels(image, &tone),
        }
    }

    /// The linear metrics' peak: the reference's largest channel value.
    pub fn peak(&self) -> f64 {
        self.peak
    }

    /// The tone map of the 8-bit metrics.
    pub fn tone_map(&self) -> &ToneMap {
        &self.tone
    }

    /// The reference's 8-bit pixels.
    pub fn rgb8(&self) -> &[[u8; 3]] {
        &self.rgb8
    }

    /// The error of `image` over every pixel, or over `mask` when given. An error if the
    /// sizes differ.
    pub fn compare(&self, image: &Image, mask: Option<&Mask>) -> Result<Metrics> {
        let (w, h) = (self.image.width(), self.image.height());
        let size_error = |what: String| Error::InvalidSetting {
            setting: "image".into(),
            what,
        };
        if (image.width(), image.height()) != (w, h) {
            return Err(size_error(format!(
                "a {}x{} image cannot be compared with a {w}x{h} reference",
                image.width(),
                image.height()
            )));
        }
        if let Some(m) = mask
            && (m.width(), m.height()) != (w, h)
        {
            return Err(size_error(format!(
                "a {}x{} mask cannot select pixels of a {w}x{h} image",
                m.width(),
                m.height()
            )));
        }
        let keep = |i: usize| mask.is_none_or(|m| m.pixels()[i]);
        let (linear, pixels) = rmse(image.radiance(), self.image.radiance(), keep);
        let (rgb8, _) = rmse(&rgb8_pixels(image, &self.tone), &self.rgb8, keep);
        Ok(Metrics {
            linear: Score {
                rmse: linear,
                psnr: psnr(self.peak, linear),
            },
            rgb8: Score {
                rmse: rgb8,
                psnr: psnr(255.0, rgb8),
            },
            pixels,
        })
    }
}

/// `image` tone-mapped, one `[R, G, B]` per pixel.
fn rgb8_pixels(image: &Image, tone: &ToneMap) -> Vec<[u8; 3]> {
    to_rgb8(image, tone)
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect()
}
