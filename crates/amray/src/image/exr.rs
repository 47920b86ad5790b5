//! OpenEXR output: the untouched float image, radiance and transmittance, for
//! compositing or analysis outside amray. No tone mapping is applied.
//!
//! One single-part, scan-line file, ZIP-compressed (lossless), 32-bit float channels:
//! `R`, `G`, `B` (linear radiance) and `T.R`, `T.G`, `T.B` (per-channel transmittance,
//! the fraction of background light let through). The `T.` prefix is OpenEXR's layer
//! naming, so viewers show the transmittance as a layer "T". Transmittance is written
//! as it is rather than as alpha `1 - T`, which would lose precision where `T` is tiny.

use std::io::Cursor;
use std::path::Path;

use ::exr::prelude::{self as x, WritableImage};

use super::Image;
use crate::io::write_atomic;
use crate::{Error, Result};

/// Channel names in the files written by [`write_exr`]: radiance, then transmittance.
pub const EXR_CHANNELS: [&str; 6] = ["R", "G", "B", "T.R", "T.G", "T.B"];

/// Write `image` to `path` as OpenEXR with the channels of [`EXR_CHANNELS`], atomically.
pub fn write_exr(path: &Path, image: &Image) -> Result<()> {
    let encode_error = |e: x::Error| Error::Encode {
        path: path.to_path_buf(),
        format: "OpenEXR",
        cause: Box::new(e),
    };
    let plane =
        |pixels: &[[f32; 3]], c: usize| -> Vec<f32> { pixels.iter().map(|p| p[c]).collect() };
    let planes = (0..3)
        .map(|c| plane(image.radiance(), c))
        .chain((0..3).map(|c| plane(image.transmittance(), c)));
    let channels = EXR_CHANNELS
        .iter()
        .zip(planes)
        .map(|(name, samples)| x::AnyChannel::new(*name, x::FlatSamples::F32(samples)))
        .collect();

    let attributes = x::LayerAttributes {
        software_name: Some(x::Text::from("amray")),
        comments: Some(x::Text::from(
            "R,G,B: linear radiance; T.R,T.G,T.B: transmittance (fraction of background let through)",
        )),
        ..x::LayerAttributes::default()
    };
    let layer = x::Layer::new(
        (image.width() as usize, image.height() as usize),
        attributes,
        // Scan lines top to bottom (EXR's y grows downwards, like ours), lossless ZIP.
        x::Encoding::SMALL_LOSSLESS,
        x::AnyChannels::sort(channels),
    );

    let mut bytes = Cursor::new(Vec::new());
    x::Image::from_layer(layer)
        .write()
        .to_buffered(&mut bytes)
        .map_err(encode_error)?;
    write_atomic(path, bytes.get_ref())
}
