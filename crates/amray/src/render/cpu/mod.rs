//! The CPU ray caster (docs/design.md §5, §7): rayon over tiles of pixels, per-ray kD-tree
//! traversal, per-level steps with an exact last interval, early termination and
//! block-level empty-space skipping. Output is deterministic: every pixel is computed
//! independently of how tiles are scheduled.
//!
//! Three loops, chosen by [`RenderOptions::kernel`], give bit-identical images
//! (tests/render_kernels.rs): `Path::run` (one ray, one sample at a time: the
//! reference) and, on x86-64 CPUs with AVX2, `avx2` (one ray, eight samples per packet)
//! and `ray_packets` (eight rays traversed and marched together, one per lane; the
//! default).

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod lanes;
#[cfg(target_arch = "x86_64")]
mod ray_packets;

use super::{Interpolation, RenderOptions, RenderStats};
use crate::brick::{Bricks, MACRO_SHIFT};
use crate::camera::Frame;
use crate::integrator::{RayState, Segment};
use crate::optics::physical::PhysicalOptics;
use crate::optics::{Optics, Table};
use crate::partition::Partition;
use crate::{Centering, Error, Image, Result};

const TILE: u32 = 16;
/// Samples prepared together along a ray (see `Path::run`).
const BATCH: usize = 4;

/// What a render draws: the partition, one field's bricks and the optics (yt's render
/// source), plus which macrocells of each brick the optics make invisible.
pub struct Volume<'a> {
    /// The kD-tree of blocks.
    pub partition: &'a Partition,
    /// Bricks of the rendered field, one per block, in the optics' value space.
    pub bricks: &'a Bricks,
    /// The compiled transfer function.
    pub optics: &'a Optics,
    /// Bricks of the second field optics of two fields sample (the physical model's
    /// `log10` temperature), laid out exactly as `bricks`.
    pub secondary: Option<&'a Bricks>,
    /// Per brick, per macrocell: true when every value it holds is invisible.
    invisible: Vec<Vec<bool>>,
    /// Per brick: true when some macrocell of it is invisible.
    any_invisible: Vec<bool>,
    /// Per kD-tree node: true when every block below it is invisible.
    pruned: Vec<bool>,
}

impl<'a> Volume<'a> {
    /// Pair bricks with optics of one field, classifying every macrocell. Optics of two
    /// fields need [`Volume::with_secondary`]; without it they see the coldest
    /// temperature everywhere.
    pub fn new(partition: &'a Partition, bricks: &'a Bricks, optics: &'a Optics) -> Volume<'a> {
        Volume::build(partition, bricks, None, optics)
    }

    /// Pair bricks with optics, with the bricks of the second field the optics sample
    /// (if they take two): an error if those are missing or not laid out as `bricks`.
    pub fn with_secondary(
        partition: &'a Partition,
        bricks: &'a Bricks,
        secondary: Option<&'a Bricks>,
        optics: &'a Optics,
    ) -> Result<Volume<'a>> {
        let needs = optics.secondary_space().is_some();
        match secondary {
            None if needs => Err(Error::InvalidScene {
                what: "the transfer function samples two fields but only one was given".into(),
            }),
            Some(s) if needs && !s.same_layout(bricks) => Err(Error::InvalidScene {
                what: "the two fields' bricks are not laid out alike".into(),
            }),
            _ => Ok(Volume::build(
                partition,
                bricks,
                secondary.filter(|_| needs),
                optics,
            )),
        }
    }

    fn build(
        partition: &'a Partition,
        bricks: &'a Bricks,
        secondary: Option<&'a Bricks>,
        optics: &'a Optics,
    ) -> Volume<'a> {
        let invisible: Vec<Vec<bool>> = bricks
            .all()
            .par_iter()
            .map(|b| {
                b.macros
                    .ranges
                    .iter()
                    .map(|r| optics.is_invisible(r[0], r[1]))
                    .collect()
            })
            .collect();
        let any_invisible = invisible.iter().map(|m| m.contains(&true)).collect();
        let pruned = partition.subtree_all(|b| {
            let brick = bricks.get(b as usize);
            optics.is_invisible(brick.min, brick.max)
        });
        Volume {
            partition,
            bricks,
            optics,
            secondary,
            invisible,
            any_invisible,
            pruned,
        }
    }
}

/// What the default loop ([`Kernel::Rays`](super::Kernel::Rays)) runs on this CPU:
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
    let start = std::time::Instant::now();
    let (w, h) = (frame.width(), frame.height());
    let tiles_x = w.div_ceil(TILE);
    let tiles_y = h.div_ceil(TILE);
    let total = (tiles_x * tiles_y) as u64;
    let done = AtomicU64::new(0);
    let tiles: Vec<(Vec<RayState>, u64, u64)> = (0..tiles_x * tiles_y)
        .into_par_iter()
        .map(|t| {
            let tile = render_tile(
                volume,
                frame,
                opts,
                (t % tiles_x) * TILE,
                (t / tiles_x) * TILE,
            );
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

fn render_tile(
    volume: &Volume,
    frame: &Frame,
    opts: &RenderOptions,
    x0: u32,
    y0: u32,
) -> (Vec<RayState>, u64, u64) {
    let x1 = (x0 + TILE).min(frame.width());
    let y1 = (y0 + TILE).min(frame.height());
    let (tw, th) = (x1 - x0, y1 - y0);
    let mut out = Vec::with_capacity((tw * th) as usize);
    let mut counters = (0u64, 0u64);
    #[cfg(target_arch = "x86_64")]
    if opts.kernel == super::Kernel::Rays && std::is_x86_feature_detected!("avx2") {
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
                let states = ray_packets::cast_packet(
                    volume,
                    frame,
                    opts,
                    &pixels,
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
            let (o, d) = frame.ray(x as f64 + 0.5, y as f64 + 0.5);
            out.push(cast(volume, frame, opts, o, d, &mut counters));
        }
    }
    (out, counters.0, counters.1)
}

/// Integrate one camera ray through the volume; `counters` gathers (samples, skipped
/// blocks). Orthographic rays are moved back so they see the whole domain along the view.
pub fn cast(
    volume: &Volume,
    frame: &Frame,
    opts: &RenderOptions,
    o: [f64; 3],
    d: [f64; 3],
    counters: &mut (u64, u64),
) -> RayState {
    let o = ray_origin(volume, frame, o, d);
    integrate_ray(volume, opts, o, d, 0.0, f64::INFINITY, counters)
}

/// Where a camera ray starts: at the eye for perspective, and moved back along `d` for
/// orthographic rays, so that they see the whole domain along the view.
fn ray_origin(volume: &Volume, frame: &Frame, o: [f64; 3], d: [f64; 3]) -> [f64; 3] {
    if frame.is_perspective() {
        return o;
    }
    let (lo, hi) = volume.partition.domain_bounds();
    let centre = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
    let diag = (0..3).map(|a| (hi[a] - lo[a]).powi(2)).sum::<f64>().sqrt();
    let to_centre = (0..3)
        .map(|a| (centre[a] - o[a]).powi(2))
        .sum::<f64>()
        .sqrt();
    let back = diag + to_centre;
    [0, 1, 2].map(|a| o[a] - back * d[a])
}

/// Integrate the ray `o + t d` (unit `d`) over `t` in `[t_min, t_max]` inside the domain.
pub fn integrate_ray(
    volume: &Volume,
    opts: &RenderOptions,
    o: [f64; 3],
    d: [f64; 3],
    t_min: f64,
    t_max: f64,
    counters: &mut (u64, u64),
) -> RayState {
    let part = volume.partition;
    let mut ray = RayState::default();
    let pruned: &[bool] = if opts.skip_empty { &volume.pruned } else { &[] };
    part.traverse_pruned(o, d, t_min, t_max, pruned, |b, t0, t1| {
        let visit = Visit {
            block: b as usize,
            t0,
            t1,
        };
        let (taken, skipped) = march(volume, opts, &visit, o, d, &mut ray);
        counters.0 += taken;
        counters.1 += skipped;
        ray.max_transmittance() >= (1.0 - opts.termination) as f32
    });
    ray
}

/// One block crossed by a ray over `[t0, t1]`.
struct Visit {
    block: usize,
    t0: f64,
    t1: f64,
}

/// What marching one block needs besides the ray: the same for every ray crossing it.
struct BlockMarch<'v> {
    block: usize,
    /// The block's level.
    level: usize,
    values: &'v [f32],
    dims: [usize; 3],
    /// Per-level step `h = s · min dx`.
    h: f64,
    dx: [f64; 3],
    prob_lo: [f64; 3],
    /// The brick's first sample index.
    lo: [i64; 3],
    /// 0.5 for cell centres, 0 for vertices.
    shift: f64,
    nearest: bool,
    skip: Skip<'v>,
    stop_below: f32,
}

impl<'v> BlockMarch<'v> {
    fn new(volume: &'v Volume, opts: &RenderOptions, block: usize) -> BlockMarch<'v> {
        let part = volume.partition;
        let brick = volume.bricks.get(block);
        let level = part.blocks()[block].level as usize;
        let dx = part.level_dx()[level];
        let centred = volume.bricks.centering() == Centering::Cell;
        BlockMarch {
            block,
            level,
            values: &brick.values,
            dims: brick.dims(),
            h: opts.step * dx[0].min(dx[1]).min(dx[2]),
            dx,
            prob_lo: part.domain_bounds().0,
            lo: brick.samples.lo,
            shift: if centred { 0.5 } else { 0.0 },
            nearest: opts.interpolation == Interpolation::Nearest && centred,
            skip: Skip {
                // Bricks with no invisible macrocell test none.
                invisible: if opts.skip_empty && volume.any_invisible[block] {
                    &volume.invisible[block]
                } else {
                    &[]
                },
                dims: brick.macros.dims,
            },
            stop_below: (1.0 - opts.termination) as f32,
        }
    }

    /// The samples of the ray `o + t d` over `t0..t1` in this block.
    #[inline(always)]
    fn path(&self, o: [f64; 3], d: [f64; 3], t: (f64, f64)) -> Path {
        Path::new(o, d, self.prob_lo, self.dx, self.lo, self.shift, t, self.h)
    }

    /// The temperature bricks' values for this block, if the volume has them.
    fn secondary(&self, volume: &'v Volume) -> Option<&'v [f32]> {
        volume.secondary.map(|s| &s.get(self.block).values[..])
    }
}

/// March through one block with the level's step; returns the samples taken and the
/// sample positions skipped as invisible.
fn march(
    volume: &Volume,
    opts: &RenderOptions,
    v: &Visit,
    o: [f64; 3],
    d: [f64; 3],
    ray: &mut RayState,
) -> (u64, u64) {
    let blk = BlockMarch::new(volume, opts, v.block);
    march_path(volume, opts, &blk, &blk.path(o, d, (v.t0, v.t1)), ray)
}

/// March one ray's `path` through the block `blk`.
fn march_path(
    volume: &Volume,
    opts: &RenderOptions,
    blk: &BlockMarch,
    path: &Path,
    ray: &mut RayState,
) -> (u64, u64) {
    #[cfg(target_arch = "x86_64")]
    if opts.kernel != super::Kernel::Scalar
        && let Some(counts) = avx2::march(volume, blk, path, ray)
    {
        return counts;
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = opts;
    let (values, dims, nearest, stop_below) = (blk.values, blk.dims, blk.nearest, blk.stop_below);
    let skip = &blk.skip;
    // One loop per (reconstruction, optics) pair, so the inner loop has no branches on
    // either and the grey colormap case needs one exponential per sample.
    match (volume.optics, nearest) {
        (Optics::Projection, true) => path.run(
            ray,
            stop_below,
            skip,
            &Nearest::new(values, dims),
            &EmitOnly,
        ),
        (Optics::Projection, false) => path.run(
            ray,
            stop_below,
            skip,
            &Trilinear::new(values, dims),
            &EmitOnly,
        ),
        (Optics::Table(t), true) => {
            path.run(ray, stop_below, skip, &Nearest::new(values, dims), &Grey(t))
        }
        (Optics::Table(t), false) => path.run(
            ray,
            stop_below,
            skip,
            &Trilinear::new(values, dims),
            &Grey(t),
        ),
        (Optics::Physical(p), nearest) => {
            // Without temperature bricks every sample is as cold as the table goes
            // (made only then: this runs once per block a ray crosses).
            let cold;
            let temperature = match blk.secondary(volume) {
                Some(t) => t,
                None => {
                    cold = vec![f32::NAN; values.len()];
                    &cold[..]
                }
            };
            let shade = Physical {
                optics: p,
                temperature,
            };
            if nearest {
                path.run(ray, stop_below, skip, &Nearest::new(values, dims), &shade)
            } else {
                path.run(ray, stop_below, skip, &Trilinear::new(values, dims), &shade)
            }
        }
    }
}

/// `max(1, ceil(x))` for `x ≥ 0`, without a libm call (baseline x86-64 has no rounding
/// instruction, and this runs once per block a ray crosses).
#[inline]
fn ceil_count(x: f64) -> u64 {
    let n = x as u64;
    (n + u64::from((n as f64) < x)).max(1)
}

/// What a sample does to a ray over length `dt`, given where it was located.
trait Shade {
    fn segment<R: Reconstruct>(&self, rec: &R, at: &R::At, dt: f32) -> Segment;
}

/// Projection: emission equals the value, no absorption.
struct EmitOnly;

impl Shade for EmitOnly {
    #[inline(always)]
    fn segment<R: Reconstruct>(&self, rec: &R, at: &R::At, dt: f32) -> Segment {
        Segment::emission_only(rec.fetch(rec.values(), at), dt)
    }
}

/// A colormap table with grey extinction.
struct Grey<'a>(&'a Table);

impl Shade for Grey<'_> {
    #[inline(always)]
    fn segment<R: Reconstruct>(&self, rec: &R, at: &R::At, dt: f32) -> Segment {
        let e = self.0.lookup(rec.fetch(rec.values(), at));
        Segment::grey([e[0], e[1], e[2]], e[3], dt)
    }
}

/// The physical model: density from the reconstructed bricks, `log10 T` from the
/// temperature bricks at the same position, per-channel extinction.
struct Physical<'a> {
    optics: &'a PhysicalOptics,
    temperature: &'a [f32],
}

impl Shade for Physical<'_> {
    #[inline(always)]
    fn segment<R: Reconstruct>(&self, rec: &R, at: &R::At, dt: f32) -> Segment {
        let rho = rec.fetch(rec.values(), at);
        let log_t = rec.fetch(self.temperature, at);
        Segment::exact(&self.optics.eval(log_t, rho), dt)
    }
}

/// How a value is reconstructed at a brick coordinate (0 = the first sample): first
/// located (indices and weights, computed once per sample), then fetched from one or
/// more arrays laid out as the brick.
trait Reconstruct {
    /// A located sample.
    type At: Copy;
    /// `corner` is `floor(c + BIAS)` per axis inside the brick (clamped outside).
    const BIAS: f32;
    fn locate(&self, c: [f32; 3]) -> Self::At;
    /// The lowest sample index per axis the look-up reads (for macrocell tests).
    fn corner(at: &Self::At) -> [usize; 3];
    /// The reconstructed value of `values` (laid out as this brick) at `at`.
    fn fetch(&self, values: &[f32], at: &Self::At) -> f32;
    /// The brick's own values.
    fn values(&self) -> &[f32];
}

/// Per-axis limits of a brick, precomputed once per block visit.
struct Extent {
    sy: usize,
    sz: usize,
    max_c: [f32; 3],
    max_i: [i32; 3],
}

impl Extent {
    fn new(dims: [usize; 3]) -> Extent {
        Extent {
            sy: dims[0],
            sz: dims[0] * dims[1],
            max_c: [0, 1, 2].map(|a| (dims[a] - 1) as f32),
            max_i: [0, 1, 2].map(|a| dims[a] as i32 - 1),
        }
    }
}

/// `v` limited to `[0, hi]`, NaN to 0. Written with comparisons, which compile to
/// one `maxss`/`minss` each; `f32::clamp` asserts its bounds and `f32::max` fixes up
/// NaN operands, several instructions per axis per sample.
#[inline(always)]
fn limit(v: f32, hi: f32) -> f32 {
    let v = if v > 0.0 { v } else { 0.0 };
    if v < hi { v } else { hi }
}

/// `floor(v)` of a value [`limit`]ed to `[0, hi]` with `hi < 2^31`.
#[inline(always)]
fn floor_limited(v: f32) -> i32 {
    debug_assert!((0.0..2_147_483_520.0).contains(&v), "{v}");
    // SAFETY: `v` comes from `limit`, so it is finite, ≥ 0 and at most the brick's
    // largest coordinate (< 2^31): in range for i32, as `to_int_unchecked` requires.
    // The checked `as i32` adds a NaN and two range tests per axis per sample
    // (measured: about 15 of the loop's instructions per sample).
    unsafe { v.to_int_unchecked::<i32>() }
}

/// The value of the nearest sample (exact for cell-centred piecewise-constant data).
struct Nearest<'a> {
    values: &'a [f32],
    e: Extent,
}

impl<'a> Nearest<'a> {
    fn new(values: &'a [f32], dims: [usize; 3]) -> Nearest<'a> {
        Nearest {
            values,
            e: Extent::new(dims),
        }
    }
}

/// A nearest look-up: the sample's index and its corner.
#[derive(Clone, Copy)]
struct NearestAt {
    index: usize,
    q: [usize; 3],
}

impl Reconstruct for Nearest<'_> {
    type At = NearestAt;
    const BIAS: f32 = 0.5;

    #[inline(always)]
    fn locate(&self, c: [f32; 3]) -> NearestAt {
        let m = &self.e.max_c;
        let q = [
            floor_limited(limit(c[0] + 0.5, m[0])) as usize,
            floor_limited(limit(c[1] + 0.5, m[1])) as usize,
            floor_limited(limit(c[2] + 0.5, m[2])) as usize,
        ];
        NearestAt {
            index: q[0] + self.e.sy * q[1] + self.e.sz * q[2],
            q,
        }
    }

    #[inline(always)]
    fn corner(at: &NearestAt) -> [usize; 3] {
        at.q
    }

    #[inline(always)]
    fn fetch(&self, values: &[f32], at: &NearestAt) -> f32 {
        values[at.index]
    }

    #[inline(always)]
    fn values(&self) -> &[f32] {
        self.values
    }
}

/// Trilinear interpolation between the eight surrounding samples.
struct Trilinear<'a> {
    values: &'a [f32],
    e: Extent,
    /// Offsets to the +x, +y, +z neighbours (0 on an axis with one sample).
    step: [usize; 3],
    /// Largest valid lower corner per axis.
    corner: [i32; 3],
}

impl<'a> Trilinear<'a> {
    fn new(values: &'a [f32], dims: [usize; 3]) -> Trilinear<'a> {
        let e = Extent::new(dims);
        let step = [
            usize::from(dims[0] > 1),
            if dims[1] > 1 { e.sy } else { 0 },
            if dims[2] > 1 { e.sz } else { 0 },
        ];
        let corner = [0, 1, 2].map(|a| (e.max_i[a] - 1).max(0));
        Trilinear {
            values,
            e,
            step,
            corner,
        }
    }

    #[inline(always)]
    fn axis(&self, c: f32, a: usize) -> (usize, f32) {
        let v = limit(c, self.e.max_c[a]);
        let i = floor_limited(v).min(self.corner[a]);
        (i as usize, v - i as f32)
    }
}

/// A trilinear look-up: the lower corner, its index and the weights.
#[derive(Clone, Copy)]
struct TrilinearAt {
    base: usize,
    f: [f32; 3],
    q: [usize; 3],
}

impl Reconstruct for Trilinear<'_> {
    type At = TrilinearAt;
    const BIAS: f32 = 0.0;

    #[inline(always)]
    fn locate(&self, c: [f32; 3]) -> TrilinearAt {
        let (i, fx) = self.axis(c[0], 0);
        let (j, fy) = self.axis(c[1], 1);
        let (k, fz) = self.axis(c[2], 2);
        TrilinearAt {
            base: i + self.e.sy * j + self.e.sz * k,
            f: [fx, fy, fz],
            q: [i, j, k],
        }
    }

    #[inline(always)]
    fn corner(at: &TrilinearAt) -> [usize; 3] {
        at.q
    }

    #[inline(always)]
    fn fetch(&self, values: &[f32], at: &TrilinearAt) -> f32 {
        let [sx, sy, sz] = self.step;
        let [fx, fy, fz] = at.f;
        let v = &values[at.base..];
        let lerp = |a: f32, b: f32, f: f32| a + f * (b - a);
        let x00 = lerp(v[0], v[sx], fx);
        let x10 = lerp(v[sy], v[sy + sx], fx);
        let x01 = lerp(v[sz], v[sz + sx], fx);
        let x11 = lerp(v[sz + sy], v[sz + sy + sx], fx);
        lerp(lerp(x00, x10, fy), lerp(x01, x11, fy), fz)
    }

    #[inline(always)]
    fn values(&self) -> &[f32] {
        self.values
    }
}

/// The samples of one block: `n − 1` full steps from `start` by `step`, then the exact
/// last interval.
struct Path {
    start: [f32; 3],
    step: [f32; 3],
    n: u64,
    h: f32,
    last_mid: [f32; 3],
    last_dt: f32,
}

impl Path {
    /// The samples of the ray `o + t d` over `t0..t1` in a brick of a level with cell
    /// size `dx` whose first sample has index `lo` (`shift`: 0.5 for cell centres).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn new(
        o: [f64; 3],
        d: [f64; 3],
        prob_lo: [f64; 3],
        dx: [f64; 3],
        lo: [i64; 3],
        shift: f64,
        (t0, t1): (f64, f64),
        h: f64,
    ) -> Path {
        let n = ceil_count((t1 - t0) / h);
        let t_first = t0 + 0.5 * h;
        let t_last = 0.5 * (t0 + (n - 1) as f64 * h + t1);
        let mut p = Path {
            start: [0.0; 3],
            step: [0.0; 3],
            n,
            h: h as f32,
            last_mid: [0.0; 3],
            last_dt: (t1 - (t0 + (n - 1) as f64 * h)) as f32,
        };
        // Brick coordinates c(t) = c0 + t·cd, with c = 0 at the first sample. Loops
        // over axes rather than `array::map`, which stays a call in this per-block path.
        for a in 0..3 {
            let c0 = (o[a] - prob_lo[a]) / dx[a] - lo[a] as f64 - shift;
            let cd = d[a] / dx[a];
            p.start[a] = (c0 + t_first * cd) as f32;
            p.step[a] = (h * cd) as f32;
            p.last_mid[a] = (c0 + t_last * cd) as f32;
        }
        p
    }

    /// Shade every sample of the block, jumping over runs of samples whose macrocell is
    /// invisible; returns the samples reconstructed and the sample positions skipped.
    #[inline(always)]
    fn run<R: Reconstruct>(
        &self,
        ray: &mut RayState,
        stop_below: f32,
        skip: &Skip,
        rec: &R,
        shade: &impl Shade,
    ) -> (u64, u64) {
        let (mut taken, mut skipped) = (0, 0);
        let full = self.n - 1;
        let at = |i: u64| {
            let f = i as f32;
            [
                self.start[0] + f * self.step[0],
                self.start[1] + f * self.step[1],
                self.start[2] + f * self.step[2],
            ]
        };
        let mut i = 0;
        while i < full {
            let c = at(i);
            let here = rec.locate(c);
            if let Some(m) = skip.invisible_cell(R::corner(&here)) {
                let jump = (1 + skip.run_length(c, m, R::BIAS, self.step)).min(full - i);
                skipped += jump;
                i += jump;
                continue;
            }
            // Four visible samples are prepared together: their look-ups, tables and
            // exponentials are independent, so the CPU overlaps them, and only the
            // compositing runs in order. The image is the same as one at a time.
            if i + BATCH as u64 <= full {
                let mut ats = [here; BATCH];
                let mut visible = true;
                for (l, a) in ats.iter_mut().enumerate().skip(1) {
                    *a = rec.locate(at(i + l as u64));
                    visible &= skip.invisible_cell(R::corner(a)).is_none();
                }
                if visible {
                    let mut segs = [Segment::NONE; BATCH];
                    for (s, a) in segs.iter_mut().zip(&ats) {
                        *s = shade.segment(rec, a, self.h);
                    }
                    for s in &segs {
                        ray.apply(s);
                        taken += 1;
                        if ray.max_transmittance() < stop_below {
                            return (taken, skipped);
                        }
                    }
                    i += BATCH as u64;
                    continue;
                }
            }
            ray.apply(&shade.segment(rec, &here, self.h));
            taken += 1;
            if ray.max_transmittance() < stop_below {
                return (taken, skipped);
            }
            i += 1;
        }
        let last = rec.locate(self.last_mid);
        if skip.invisible_cell(R::corner(&last)).is_some() {
            skipped += 1;
        } else {
            ray.apply(&shade.segment(rec, &last, self.last_dt));
            taken += 1;
        }
        (taken, skipped)
    }
}

/// Which macrocells of the current brick are invisible (empty: skip nothing).
struct Skip<'a> {
    invisible: &'a [bool],
    dims: [usize; 3],
}

impl Skip<'_> {
    /// The macrocell holding sample corner `q`, if it is invisible.
    #[inline(always)]
    fn invisible_cell(&self, q: [usize; 3]) -> Option<[usize; 3]> {
        if self.invisible.is_empty() {
            return None;
        }
        // Written out: `array::map` is not reliably inlined in this hot path.
        let m = [
            q[0] >> MACRO_SHIFT,
            q[1] >> MACRO_SHIFT,
            q[2] >> MACRO_SHIFT,
        ];
        self.invisible[m[0] + self.dims[0] * (m[1] + self.dims[1] * m[2])].then_some(m)
    }

    /// How many of the following samples (positions `c + j·step`, `j = 1, 2, ...`) are
    /// certain to have their corner `floor(c + bias)` in macrocell `m` as well. An
    /// underestimate only costs a look-up; the margin keeps f32 rounding of the sample
    /// positions from ever making it an overestimate.
    #[cold]
    fn run_length(&self, c: [f32; 3], m: [usize; 3], bias: f32, step: [f32; 3]) -> u64 {
        const MARGIN: f32 = 0.01;
        let edge = (1usize << MACRO_SHIFT) as f32;
        let mut k = f32::INFINITY;
        for a in 0..3 {
            let p = c[a] + bias;
            let room = if step[a] > 0.0 {
                ((m[a] + 1) as f32 * edge - p - MARGIN) / step[a]
            } else if step[a] < 0.0 {
                (p - m[a] as f32 * edge - MARGIN) / -step[a]
            } else {
                continue;
            };
            k = k.min(room);
        }
        // Saturating: a negative room (a clamped corner) means no run, NaN likewise.
        if k >= 1.0 {
            k.min(u32::MAX as f32) as u64
        } else {
            0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::SplitMix;

    /// Every sample a run claims, computed as `Path::run` computes positions, has its
    /// corner in the same macrocell: a run never skips a sample of another macrocell.
    #[test]
    fn run_lengths_never_leave_the_macrocell() {
        let invisible = vec![true; 64];
        let skip = Skip {
            invisible: &invisible,
            dims: [4, 4, 4],
        };
        let mut rng = SplitMix::new(11);
        let (mut runs, mut claimed) = (0, 0);
        for trial in 0..200_000 {
            let start = [0; 3].map(|_| (rng.unit() * 31.0) as f32);
            let step = [0; 3].map(|_| match rng.range(0, 5) {
                0 => 0.0,
                _ => ((rng.unit() - 0.5) * 3.0) as f32,
            });
            let bias = if trial % 2 == 0 { 0.0 } else { 0.5 };
            let at = |i: u64| [0, 1, 2].map(|a| start[a] + i as f32 * step[a]);
            let cell = |c: [f32; 3]| c.map(|v| ((v + bias).floor() as i64) >> MACRO_SHIFT);
            let inside = |c: [f32; 3]| c.iter().all(|&v| (0.0..31.0).contains(&v));
            let i = rng.range(0, 40) as u64;
            let c = at(i);
            if !inside(c) {
                continue;
            }
            let m = cell(c);
            let k = skip.run_length(c, m.map(|v| v as usize), bias, step);
            runs += u64::from(k > 0);
            claimed += k.min(500);
            for j in 1..=k.min(500) {
                assert_eq!(
                    cell(at(i + j)),
                    m,
                    "start {start:?} step {step:?} bias {bias} i {i} j {j} of {k}"
                );
            }
        }
        // The runs are not trivially empty: most samples of a macrocell are claimed.
        assert!(
            runs > 50_000 && claimed > 200_000,
            "{runs} runs, {claimed} claimed"
        );
    }
}
