//! The converged reference (docs/design.md §5 at a fine step, issue 15 §2): the CPU ray
//! caster's definition — per-level steps with an exact last interval, the same kD-tree
//! traversal, reconstruction and optics tables — marched at step 0.05 of each level's
//! cell size with radiance and transmittance accumulated in f64 and every exponential
//! taken in f64. It is what image quality is measured against, so it is written for
//! clarity, one ray and one sample at a time (`march`), not for speed.
//!
//! What it shares with the ray caster and what it redoes: the traversal
//! (`Partition::traverse_pruned`, pruning only subtrees the optics make invisible, which
//! changes nothing) and the camera rays are the same code. Reconstruction
//! (`render/cpu/reconstruct.rs`) and shading (`render/cpu/shading.rs`) are f32-only
//! there, so `march` has small f64 versions of both: trilinear or nearest look-ups of
//! the same bricks, and the same tables (colormap entries, the physical model's colour
//! table and coefficients) interpolated in f64. Early termination is at `1 − 1e-6`.

mod march;

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::cpu::ray_origin;
use super::{CpuRenderer, RenderOptions, RenderStats};
use crate::camera::Camera;
use crate::optics::Optics;
use crate::{Image, Result};

/// The reference's step, in units of each level's smallest cell size.
pub const REFERENCE_STEP: f64 = 0.05;

/// The reference's early-termination opacity: a ray stops once every channel's
/// transmittance is below 1e-6, where what is behind changes the radiance by less.
pub const REFERENCE_TERMINATION: f64 = 1.0 - 1e-6;

/// The options the reference renders with: `opts`' reconstruction and skipping, at
/// [`REFERENCE_STEP`] and [`REFERENCE_TERMINATION`].
pub fn reference_options(opts: &RenderOptions) -> RenderOptions {
    RenderOptions {
        step: REFERENCE_STEP,
        termination: REFERENCE_TERMINATION,
        ..*opts
    }
}

impl CpuRenderer {
    /// Render the converged reference of `optics` (see [`reference_options`]): `opts`
    /// gives the reconstruction; its step and termination are replaced. The image is
    /// accumulated in f64 and converted to f32 at the end.
    pub fn render_reference(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
    ) -> Result<(Image, RenderStats)> {
        self.render_reference_with_progress(camera, width, height, optics, opts, &|_, _| {})
    }

    /// [`render_reference`](Self::render_reference), reporting `progress(done, total)`
    /// in rows of pixels.
    pub fn render_reference_with_progress(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
        progress: &(dyn Fn(u64, u64) + Sync),
    ) -> Result<(Image, RenderStats)> {
        let opts = reference_options(opts);
        opts.check()?;
        let start = std::time::Instant::now();
        let frame = camera.frame(width, height)?;
        // The ray caster's volume, with its kept classification: the subtrees it prunes
        // are those whose every block is invisible, the only skipping the reference does.
        let volume = self.volume_in_memory(optics, "the converged reference")?;
        let pruned = volume.pruned(&opts);
        let done = AtomicU64::new(0);
        let rows: Vec<(Vec<march::Pixel>, u64)> = (0..height)
            .into_par_iter()
            .map(|y| {
                let mut samples = 0;
                let row = (0..width)
                    .map(|x| {
                        let (o, d) = frame.ray(x as f64 + 0.5, y as f64 + 0.5);
                        let o = ray_origin(volume.partition, &frame, o, d);
                        let p = march::cast(&volume, &opts, pruned, o, d);
                        samples += p.samples;
                        p
                    })
                    .collect();
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, height as u64);
                (row, samples)
            })
            .collect();
        let mut stats = RenderStats::default();
        let n = width as usize * height as usize;
        let (mut radiance, mut transmittance) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for (row, samples) in rows {
            stats.samples += samples;
            for p in row {
                radiance.push(p.radiance.map(|v| v as f32));
                transmittance.push(p.transmittance.map(|v| v as f32));
            }
        }
        stats.seconds = start.elapsed().as_secs_f64();
        Ok((
            Image::from_parts(width, height, radiance, transmittance),
            stats,
        ))
    }
}
