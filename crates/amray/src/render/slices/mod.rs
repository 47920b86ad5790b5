//! The slice-based baseline the paper compares its ray caster against (Kähler & Hege
//! 2002 style for AMR, docs/design.md §7.1): blocks back to front in kD order, inside each
//! block view-aligned slices at that block's level spacing, blended into a frame buffer
//! of limited precision. This module owns the frame-buffer precision and the CPU
//! implementation; `amray-gpu` rasterises the same slices with hardware blending.
//!
//! Files: `precision` (the buffer's formats and their rounding), `blend` (one slice
//! blended into a pixel), `pixel` (one pixel's slices in order); this file the
//! renderer's entry points and the tiles.

mod blend;
mod pixel;
mod precision;

pub use precision::{BlendRounding, SlicePrecision};

use self::pixel::{Blending, slice_pixel};
use crate::camera::Camera;
use crate::image::Exposure;
use crate::optics::Optics;
use crate::render::cpu::tiles::{TILE, render_tiles};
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
        self.render_slices_with_progress(camera, width, height, optics, opts, scale, &|_, _| {})
    }

    /// [`render_slices`](Self::render_slices), reporting `progress(done, total)` in tiles.
    #[allow(clippy::too_many_arguments)]
    pub fn render_slices_with_progress(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
        scale: f32,
        progress: &(dyn Fn(u64, u64) + Sync),
    ) -> Result<(Image, RenderStats)> {
        opts.check()?;
        if !(scale.is_finite() && scale > 0.0) {
            return Err(Error::InvalidSetting {
                setting: "slice scale".into(),
                what: format!(
                    "the frame buffer's radiance scale must be a positive finite number, got \
                     {scale}"
                ),
            });
        }
        let frame = camera.frame(width, height)?;
        let volume = self.volume_in_memory(optics, "the slice-based baseline")?;
        let blending = Blending {
            precision: opts.slice_precision,
            rounding: opts.slice_rounding,
            scale,
        };
        let (image, stats) = render_tiles(&frame, progress, |x0, y0| {
            let mut crossings = Vec::new();
            let mut counters = (0, 0);
            let (x1, y1) = ((x0 + TILE).min(width), (y0 + TILE).min(height));
            let mut out = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
            for y in y0..y1 {
                for x in x0..x1 {
                    let mut px = slice_pixel(
                        &volume,
                        &frame,
                        opts,
                        blending,
                        (x, y),
                        &mut crossings,
                        &mut counters,
                    );
                    // The buffer holds radiance × scale; the image is in the ray
                    // caster's units.
                    px.radiance = px.radiance.map(|c| c / scale);
                    out.push(px);
                }
            }
            (out, counters.0, counters.1)
        });
        Ok((image, stats))
    }

    /// The radiance scale of a slice render of this view (docs/design.md §7.1): a fixed
    /// exposure is its own scale; `auto` is the auto exposure of an f32 slice render at
    /// a quarter of the size (at least 1×1), so that the exposure that maps the image
    /// to the display also fills a `u8` buffer's [0, 1].
    pub fn slice_scale(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
        exposure: Exposure,
    ) -> Result<f32> {
        if let Exposure::Fixed(e) = exposure {
            return Ok(e);
        }
        // The size asked for is checked, not only the quarter one rendered.
        camera.frame(width, height)?;
        let f32_opts = RenderOptions {
            slice_precision: SlicePrecision::F32,
            ..*opts
        };
        let (w, h) = ((width / 4).max(1), (height / 4).max(1));
        let (image, _) = self.render_slices(camera, w, h, optics, &f32_opts, 1.0)?;
        Ok(exposure.resolve(&image))
    }
}
