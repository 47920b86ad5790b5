//! Rendered images: linear, unclamped float radiance plus per-channel transmittance per
//! pixel (docs/design.md §5), row 0 at the top. Tone mapping happens only when writing 8-bit files.
//!
//! Output: [`write_image`] picks the format from the extension; [`write_png`] (tone-mapped
//! 8-bit, see [`ToneMap`]), [`write_exr`] (float radiance and transmittance),
//! [`write_npy`] (float radiance) and [`write_fits`] (float radiance with a header naming
//! the view, and a WCS; [`write_image_with`] passes it) write one format each. Every writer encodes in memory
//! and then writes atomically, so a failed or interrupted write leaves no partial file.

mod exposure;
mod exr;
mod fits;
mod format;
mod npy;
pub mod overlay;
mod png;
mod tone_map;

pub use exposure::Exposure;
pub use exr::{EXR_CHANNELS, write_exr};
pub use fits::{FitsHeader, WcsAxis, write_fits};
pub use format::{ImageFormat, write_image, write_image_with};
pub use npy::write_npy;
pub use png::write_png;
pub use tone_map::{ToneMap, to_rgb8};

/// A rendered image: `width * height` pixels, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    width: u32,
    height: u32,
    radiance: Vec<[f32; 3]>,
    transmittance: Vec<[f32; 3]>,
}

impl Image {
    /// A black, fully transparent image (radiance 0, transmittance 1).
    pub fn new(width: u32, height: u32) -> Image {
        let n = width as usize * height as usize;
        Image {
            width,
            height,
            radiance: vec![[0.0; 3]; n],
            transmittance: vec![[1.0; 3]; n],
        }
    }

    /// An image from its pixel arrays (each `width * height` long).
    pub fn from_parts(
        width: u32,
        height: u32,
        radiance: Vec<[f32; 3]>,
        transmittance: Vec<[f32; 3]>,
    ) -> Image {
        let n = width as usize * height as usize;
        assert!(
            radiance.len() == n && transmittance.len() == n,
            "pixel arrays match the size"
        );
        Image {
            width,
            height,
            radiance,
            transmittance,
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Linear radiance per pixel (R, G, B), row 0 at the top.
    pub fn radiance(&self) -> &[[f32; 3]] {
        &self.radiance
    }

    /// Transmittance per pixel and channel: the fraction of background light let through.
    pub fn transmittance(&self) -> &[[f32; 3]] {
        &self.transmittance
    }

    /// Radiance of pixel `(x, y)`, `y = 0` at the top.
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 3] {
        self.radiance[y as usize * self.width as usize + x as usize]
    }

    /// Transmittance of pixel `(x, y)`.
    pub fn pixel_transmittance(&self, x: u32, y: u32) -> [f32; 3] {
        self.transmittance[y as usize * self.width as usize + x as usize]
    }

    /// The largest radiance difference from `reference` over pixels and channels,
    /// relative to `reference`'s largest radiance (absolute where that is 0): how two
    /// renderers' images of one view are compared.
    pub fn radiance_error(&self, reference: &Image) -> f32 {
        let max = reference
            .radiance
            .iter()
            .flatten()
            .fold(0.0f32, |m, &v| m.max(v));
        let diff = self
            .radiance
            .iter()
            .flatten()
            .zip(reference.radiance.iter().flatten())
            .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
        if max > 0.0 { diff / max } else { diff }
    }
}

#[cfg(test)]
mod tests {
    use super::Image;

    #[test]
    fn radiance_error_is_relative_to_the_reference_maximum() {
        let reference = Image::from_parts(
            2,
            1,
            vec![[4.0, 0.0, 1.0], [2.0, 2.0, 2.0]],
            vec![[1.0; 3]; 2],
        );
        let other = Image::from_parts(
            2,
            1,
            vec![[4.0, 0.0, 1.0], [2.0, 3.0, 2.0]],
            vec![[0.0; 3]; 2],
        );
        assert_eq!(other.radiance_error(&reference), 0.25);
        assert_eq!(reference.radiance_error(&reference), 0.0);
        let black = Image::new(2, 1);
        assert_eq!(other.radiance_error(&black), 4.0);
    }
}
