//! The slice-based baseline the paper compares its ray caster against (Kähler & Hege
//! 2002 style for AMR, docs/design.md §7.1): blocks back to front in kD order, inside each
//! block view-aligned slices at that block's level spacing, blended into a frame buffer
//! of limited precision. This module owns the frame-buffer precision and the CPU
//! implementation; `amray-gpu` rasterises the same slices with hardware blending.

mod precision;

pub use precision::SlicePrecision;

use crate::camera::Camera;
use crate::optics::Optics;
use crate::render::{CpuRenderer, RenderOptions, RenderStats};
use crate::{Error, Image, Result};

impl CpuRenderer {
    /// Render `optics` with the slice-based baseline on the CPU, at
    /// `opts.slice_precision`, the frame buffer holding radiance × `scale` (so that a
    /// `u8` buffer's [0, 1] covers the image's radiances); the returned image is in the
    /// ray caster's linear units (divided by `scale` again).
    pub fn render_slices(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
        scale: f32,
    ) -> Result<(Image, RenderStats)> {
        let _ = (camera, width, height, optics, opts, scale);
        Err(Error::InvalidSetting {
            setting: "backend".into(),
            what: "the CPU slice renderer is not built yet".into(),
        })
    }
}
