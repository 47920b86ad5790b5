//! PNG output: the tone-mapped image as 8-bit RGB (no alpha: the background is already
//! composited through the transmittance), written atomically.

use std::path::Path;

use ::image::codecs::png::PngEncoder;
use ::image::{ExtendedColorType, ImageEncoder};

use super::{Image, ToneMap, to_rgb8};
use crate::io::write_atomic;
use crate::{Error, Result};

/// Write `image` to `path` as an 8-bit RGB PNG, tone-mapped with `tone`.
///
/// The file is encoded in memory and then written atomically, so a failure leaves
/// any existing file at `path` untouched. With `tone.srgb == false` the values are
/// linear but the file carries no gamma tag (viewers will assume sRGB).
pub fn write_png(path: &Path, image: &Image, tone: &ToneMap) -> Result<()> {
    let rgb = to_rgb8(image, tone);
    let mut bytes = Vec::new();
    PngEncoder::new(&mut bytes)
        .write_image(&rgb, image.width(), image.height(), ExtendedColorType::Rgb8)
        .map_err(|e| Error::Encode {
            path: path.to_path_buf(),
            format: "PNG",
            cause: Box::new(e),
        })?;
    write_atomic(path, &bytes)
}
