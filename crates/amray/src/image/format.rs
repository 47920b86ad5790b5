//! Choosing an output format from a file name, and writing an image in it.

use std::path::Path;

use super::{FitsHeader, Image, ToneMap, write_exr, write_fits, write_npy, write_png};
use crate::{Error, Result};

/// The image file formats that can be written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ImageFormat {
    /// 8-bit sRGB (or linear) RGB, tone-mapped: [`write_png`].
    Png,
    /// Float radiance and transmittance: [`write_exr`].
    Exr,
    /// Float radiance as a NumPy array: [`write_npy`].
    Npy,
    /// Float radiance as a FITS primary HDU with a header and WCS: [`write_fits`].
    Fits,
}

impl ImageFormat {
    /// Every format, in the order they are listed to users.
    pub const ALL: [ImageFormat; 4] = [
        ImageFormat::Png,
        ImageFormat::Exr,
        ImageFormat::Npy,
        ImageFormat::Fits,
    ];

    /// The file extension, lower case and without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            ImageFormat::Png => "png",
            ImageFormat::Exr => "exr",
            ImageFormat::Npy => "npy",
            ImageFormat::Fits => "fits",
        }
    }

    /// The format named by `path`'s extension (case-insensitive). Callers can check an
    /// output path with this before a long render rather than fail after it.
    pub fn from_path(path: &Path) -> Result<ImageFormat> {
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_default();
        ImageFormat::ALL
            .into_iter()
            .find(|f| extension.eq_ignore_ascii_case(f.extension()))
            .ok_or_else(|| Error::UnknownImageFormat {
                path: path.to_path_buf(),
                extension,
                choices: ImageFormat::ALL
                    .iter()
                    .map(|f| f.extension().to_string())
                    .collect(),
            })
    }
}

/// Write `image` to `path` in the format its extension names (`.png`, `.exr`, `.npy`,
/// `.fits`, any case), atomically. Only PNG uses `tone`; the float formats store the
/// image as rendered. A FITS file gets a header of three planes and nothing else: what
/// the image shows is [`write_image_with`]'s to say.
pub fn write_image(path: &Path, image: &Image, tone: &ToneMap) -> Result<()> {
    write_image_with(path, image, tone, &FitsHeader::default())
}

/// As [`write_image`], with what a FITS file's header says about the image (field,
/// transfer function, view, units, WCS: [`FitsHeader::for_view`]); the other formats
/// have no place for it.
pub fn write_image_with(
    path: &Path,
    image: &Image,
    tone: &ToneMap,
    fits: &FitsHeader,
) -> Result<()> {
    match ImageFormat::from_path(path)? {
        ImageFormat::Png => write_png(path, image, tone),
        ImageFormat::Exr => write_exr(path, image),
        ImageFormat::Npy => write_npy(path, image),
        ImageFormat::Fits => write_fits(path, image, fits),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extensions_are_case_insensitive() {
        assert_eq!(
            ImageFormat::from_path(Path::new("a/b.PNG")).unwrap(),
            ImageFormat::Png
        );
        assert_eq!(
            ImageFormat::from_path(Path::new("x.Exr")).unwrap(),
            ImageFormat::Exr
        );
        assert_eq!(
            ImageFormat::from_path(Path::new("x.npy")).unwrap(),
            ImageFormat::Npy
        );
        assert_eq!(
            ImageFormat::from_path(Path::new("x.FITS")).unwrap(),
            ImageFormat::Fits
        );
    }

    #[test]
    fn unknown_or_missing_extension_names_the_path() {
        for (name, ext) in [("out.jpg", "jpg"), ("out", ""), ("png", "")] {
            let err = ImageFormat::from_path(Path::new(name)).unwrap_err();
            match &err {
                Error::UnknownImageFormat {
                    path, extension, ..
                } => {
                    assert_eq!(path, Path::new(name));
                    assert_eq!(extension, ext);
                }
                other => panic!("unexpected error {other:?}"),
            }
            let msg = err.to_string();
            assert!(
                msg.starts_with(name) && msg.contains("png, exr, npy, fits"),
                "{msg}"
            );
        }
    }
}
