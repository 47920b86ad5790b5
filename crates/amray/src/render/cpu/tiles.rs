//! The image as tiles of 16×16 pixels rendered in parallel with rayon, each tile as ray
//! packets of 4×2 pixels where the CPU has AVX2 and the default loop is chosen, else ray
//! by ray; then the tiles copied into the image.

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::Volume;
use super::ray::cast_from;
#[cfg(target_arch = "x86_64")]
use super::ray_packets;
use crate::Image;
use crate::camera::Frame;
use crate::integrator::RayState;
use crate::render::regions::PixelRect;
use crate::render::{RenderOptions, RenderStats};

/// Tile side in pixels.
pub(in crate::render) const TILE: u32 = 16;

/// What the default loop ([`Kernel::Rays`](crate::render::Kernel::Rays)) runs on this CPU:
/// `"avx2 ray packets"` (eight rays at a time) or `"scalar"`.
pub fn packet_kernel_name() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        return "avx2 ray packets";
    }
    "scalar"
}

/// Render `volume` through `frame`.
pub fn render(volume: &Volume, frame: &Frame, opts: &RenderOptions) -> (Image, RenderStats) {
    render_with_progress(volume, frame, opts, &|_, _| {})
}

/// Render `volume` through `frame`, calling `progress(done, total)` (in tiles) as tiles
/// finish, from whichever thread finished them.
pub fn render_with_progress(
    volume: &Volume,
    frame: &Frame,
    opts: &RenderOptions,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> (Image, RenderStats) {
    render_tiles(frame, progress, |x0, y0| {
        render_tile(volume, frame, opts, x0, y0)
    })
}

/// The image of `frame` as tiles of [`TILE`]² pixels in parallel: `tile(x0, y0)` gives
/// the states of the tile at `(x0, y0)` row by row (clipped to the image) with its
/// (samples, skipped) counts; `progress(done, total)` is called as tiles finish. Shared
/// by the ray caster and the slice baseline.
pub(in crate::render) fn render_tiles(
    frame: &Frame,
    progress: &(dyn Fn(u64, u64) + Sync),
    tile: impl Fn(u32, u32) -> (Vec<RayState>, u64, u64) + Sync,
) -> (Image, RenderStats) {
    let start = std::time::Instant::now();
    let (w, h) = (frame.width(), frame.height());
    let tiles_x = w.div_ceil(TILE);
    let tiles_y = h.div_ceil(TILE);
    let total = (tiles_x * tiles_y) as u64;
    let done = AtomicU64::new(0);
    let tiles: Vec<(Vec<RayState>, u64, u64)> = (0..tiles_x * tiles_y)
        .into_par_iter()
        .map(|t| {
            let tile = tile((t % tiles_x) * TILE, (t / tiles_x) * TILE);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            tile
        })
        .collect();
    // Tiles cover every pixel, so both images start as zeros (pages the allocator
    // hands out zeroed) and are filled a row of tiles per task: a serial copy and its
    // page faults had cost 8% of a two-thread data1 frame.
    let n = w as usize * h as usize;
    let mut radiance = vec![[0.0; 3]; n];
    let mut transmittance = vec![[0.0; 3]; n];
    let band = (TILE * w) as usize;
    radiance
        .par_chunks_mut(band)
        .zip(transmittance.par_chunks_mut(band))
        .enumerate()
        .for_each(|(ty, (radiance, transmittance))| {
            let row = &tiles[ty * tiles_x as usize..][..tiles_x as usize];
            for (tx, (states, ..)) in row.iter().enumerate() {
                let x0 = tx as u32 * TILE;
                let tw = TILE.min(w - x0);
                for (i, s) in states.iter().enumerate() {
                    let (x, y) = (x0 + i as u32 % tw, i as u32 / tw);
                    let p = y as usize * w as usize + x as usize;
                    radiance[p] = s.radiance;
                    transmittance[p] = s.transmittance;
                }
            }
        });
    let mut stats = RenderStats::default();
    for (_, samples, skipped) in &tiles {
        stats.samples += samples;
        stats.skipped += skipped;
    }
    stats.seconds = start.elapsed().as_secs_f64();
    (Image::from_parts(w, h, radiance, transmittance), stats)
}

/// One pass of a frame drawn region by region: continue the rays of `states` (one per
/// pixel of `frame`, row by row) through the kD nodes `skip` does not mark, for the tiles
/// that meet `rect`. Passes over regions in the view's order give the image of one
/// whole-tree render bit for bit: each ray meets the same blocks with the same
/// intervals, in the same order, and stops where it would have stopped.
pub fn render_pass(
    volume: &Volume,
    frame: &Frame,
    opts: &RenderOptions,
    skip: &[bool],
    rect: PixelRect,
    states: &mut [RayState],
) -> RenderStats {
    let start = std::time::Instant::now();
    let w = frame.width();
    debug_assert_eq!(states.len(), w as usize * frame.height() as usize);
    let (tx0, ty0) = (rect.x0 / TILE, rect.y0 / TILE);
    let (tx1, ty1) = (rect.x1.div_ceil(TILE), rect.y1.div_ceil(TILE));
    let tiles_x = tx1 - tx0;
    let shared: &[RayState] = states;
    let tiles: Vec<(u32, u32, Vec<RayState>, u64, u64)> = (0..tiles_x * (ty1 - ty0))
        .into_par_iter()
        .map(|t| {
            let (x0, y0) = ((tx0 + t % tiles_x) * TILE, (ty0 + t / tiles_x) * TILE);
            let at = |x: u32, y: u32| shared[y as usize * w as usize + x as usize];
            let (out, samples, skipped) = tile_rays(volume, frame, opts, skip, x0, y0, at);
            (x0, y0, out, samples, skipped)
        })
        .collect();
    let mut stats = RenderStats::default();
    for (x0, y0, out, samples, skipped) in tiles {
        let tw = TILE.min(w - x0) as usize;
        for (i, s) in out.into_iter().enumerate() {
            let (x, y) = (x0 as usize + i % tw, y0 as usize + i / tw);
            states[y * w as usize + x] = s;
        }
        stats.samples += samples;
        stats.skipped += skipped;
    }
    stats.seconds = start.elapsed().as_secs_f64();
    stats
}

/// The rays of the tile at `(x0, y0)`, each continued from `at(x, y)` through the kD
/// nodes `skip` does not mark, as ray packets where the CPU has AVX2 and the default
/// loop is chosen, else ray by ray; with (samples, skipped) counts.
fn tile_rays(
    volume: &Volume,
    frame: &Frame,
    opts: &RenderOptions,
    skip: &[bool],
    x0: u32,
    y0: u32,
    at: impl Fn(u32, u32) -> RayState,
) -> (Vec<RayState>, u64, u64) {
    let x1 = (x0 + TILE).min(frame.width());
    let y1 = (y0 + TILE).min(frame.height());
    let (tw, th) = (x1 - x0, y1 - y0);
    let mut out = Vec::with_capacity((tw * th) as usize);
    let mut counters = (0u64, 0u64);
    #[cfg(target_arch = "x86_64")]
    if opts.kernel == crate::render::Kernel::Rays && std::is_x86_feature_detected!("avx2") {
        let (pw, ph) = ray_packets::PACKET_SIZE;
        out.resize((tw * th) as usize, RayState::default());
        let mut pixels = Vec::with_capacity((pw * ph) as usize);
        let mut scratch = ray_packets::PacketScratch::new(volume);
        for py in (y0..y1).step_by(ph as usize) {
            for px in (x0..x1).step_by(pw as usize) {
                pixels.clear();
                for y in py..(py + ph).min(y1) {
                    pixels.extend((px..(px + pw).min(x1)).map(|x| (x, y)));
                }
                let mut from = [RayState::default(); crate::partition::PACKET];
                for (f, &(x, y)) in from.iter_mut().zip(&pixels) {
                    *f = at(x, y);
                }
                let states = ray_packets::cast_packet_from(
                    volume,
                    frame,
                    opts,
                    &pixels,
                    (skip, &from),
                    &mut scratch,
                    &mut counters,
                );
                for (&(x, y), s) in pixels.iter().zip(states) {
                    out[((y - y0) * tw + (x - x0)) as usize] = s;
                }
            }
        }
        return (out, counters.0, counters.1);
    }
    for y in y0..y1 {
        for x in x0..x1 {
            let ray = frame.ray(x as f64 + 0.5, y as f64 + 0.5);
            out.push(cast_from(
                volume,
                frame,
                opts,
                ray,
                skip,
                at(x, y),
                &mut counters,
            ));
        }
    }
    (out, counters.0, counters.1)
}

fn render_tile(
    volume: &Volume,
    frame: &Frame,
    opts: &RenderOptions,
    x0: u32,
    y0: u32,
) -> (Vec<RayState>, u64, u64) {
    let pruned = volume.pruned(opts);
    tile_rays(volume, frame, opts, pruned, x0, y0, |_, _| {
        RayState::default()
    })
}
