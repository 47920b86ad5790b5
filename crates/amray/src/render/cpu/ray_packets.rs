//! [`Kernel::Rays`](crate::render::Kernel::Rays): ray packets, eight neighbouring camera
//! rays (4×2 pixels) traversed together ([`Partition::traverse_packet`]) and marched
//! through each block together on AVX2, one ray per lane. A packet pays for one walk down the
//! tree and one block set-up where one ray at a time paid for seven (the mean number of
//! its rays crossing a block on data3), and compositing is per lane, in parallel.
//!
//! Each lane runs its own ray's samples with the scalar loop's operations in its order
//! (the lane code of `lane_block`), so images are bit-identical to the scalar loop's. A lane without a sample at some step composites nothing (its lanes
//! are blended out), and samples whose macrocell is invisible composite as the identity
//! (zero emission, `e^0 = 1`) unless every lane's is, when the packet jumps the run.
//!
//! A block the lanes cannot take (a brick one sample across x, one too large for i32
//! lane indices, a path of 2^24 samples or more, physical optics without temperature
//! bricks) is marched ray by ray by the scalar loop. No block of the bench presets
//! is one (0 such visits on data1..data3), so a faster fallback changed nothing:
//! bench/cpu.md has the measurement that retired the eight-samples-per-ray loop.

use std::arch::x86_64::*;

use super::Volume;
use super::block::{BlockMarch, march_path};
use super::lane_block::{
    At, BrickLanes, LaneBlock, LaneShading, Segments, fetch, locate, look_up, shade_values,
};
use super::lanes::{emitted, exp_neg, gather, gather_edges, gather_rows, lerp, truncate};
use super::lanes::{lanes, lanes_i32, load, splat};
use super::ray::ray_origin;
use crate::camera::Frame;
use crate::integrator::RayState;
use crate::partition::{LaneMask, PACKET, PacketStack, RayPacket, Spans, lanes_of};
use crate::render::RenderOptions;

/// Pixels per packet across and down.
pub(super) const PACKET_SIZE: (u32, u32) = (4, 2);

/// The rays of a packet as they integrate: per channel, one lane per ray.
#[derive(Clone, Copy)]
struct LaneRays {
    radiance: [[f32; PACKET]; 3],
    transmittance: [[f32; PACKET]; 3],
}

impl LaneRays {
    fn new() -> LaneRays {
        LaneRays {
            radiance: [[0.0; PACKET]; 3],
            transmittance: [[1.0; PACKET]; 3],
        }
    }

    fn get(&self, k: usize) -> RayState {
        RayState {
            radiance: [0, 1, 2].map(|c| self.radiance[c][k]),
            transmittance: [0, 1, 2].map(|c| self.transmittance[c][k]),
        }
    }

    fn set(&mut self, k: usize, ray: &RayState) {
        for c in 0..3 {
            self.radiance[c][k] = ray.radiance[c];
            self.transmittance[c][k] = ray.transmittance[c];
        }
    }
}

/// Memory a tile's packets reuse: the traversal stack, the lanes' coordinates per level
/// and the current block's paths.
pub(super) struct PacketScratch {
    stack: PacketStack,
    /// Per level, the packet's rays in cell units, once some block of it is visited.
    levels: Vec<Option<LevelRays>>,
    path: PathLanes,
}

impl PacketScratch {
    pub(super) fn new(volume: &Volume) -> PacketScratch {
        PacketScratch {
            stack: PacketStack::default(),
            levels: vec![None; volume.partition.level_dx().len()],
            path: PathLanes::default(),
        }
    }
}

/// Integrate the camera rays through the centres of `pixels` (at most eight) as one
/// packet, continued from the states `from` (one per pixel, after the blocks met before;
/// fresh states for a whole frame), visiting only the kD nodes that `pruned` does not
/// mark (`scratch`: the tile's reused memory); `counters` gathers (samples, skipped
/// sample positions). Lanes already opaque are returned unchanged.
pub(super) fn cast_packet_from(
    volume: &Volume,
    frame: &Frame,
    opts: &RenderOptions,
    pixels: &[(u32, u32)],
    (pruned, from): (&[bool], &[RayState; PACKET]),
    scratch: &mut PacketScratch,
    counters: &mut (u64, u64),
) -> [RayState; PACKET] {
    debug_assert!(pixels.len() <= PACKET);
    // SAFETY: ray packets run only where the CPU has AVX2 (see `render_tile`).
    let rays = unsafe { camera_rays(volume, frame, pixels) };
    let stop_below = (1.0 - opts.termination) as f32;
    let mut state = LaneRays::new();
    let mut lanes: LaneMask = 0;
    for (k, ray) in from.iter().enumerate().take(pixels.len()) {
        state.set(k, ray);
        if ray.max_transmittance() >= stop_below {
            lanes |= 1 << k;
        }
    }
    if lanes == 0 {
        return *from;
    }
    let range = (0.0, f64::INFINITY);
    let PacketScratch {
        stack,
        levels,
        path,
    } = scratch;
    levels.fill(None);
    volume
        .partition
        .traverse_packet(&rays, lanes, range, pruned, stack, |block, mask, spans| {
            let blk = BlockMarch::new(volume, opts, block as usize);
            // SAFETY: ray packets run only where the CPU has AVX2 (see `render_tile`).
            let cells =
                levels[blk.level].get_or_insert_with(|| unsafe { LevelRays::new(&blk, &rays) });
            let lanes = (mask, spans);
            if let Some(on) = march_lanes(volume, &blk, cells, lanes, path, &mut state, counters) {
                return on;
            }
            // The block is beyond the lanes' reach: one ray at a time, scalar.
            let mut on = 0;
            for k in lanes_of(mask) {
                let (o, d) = rays.ray(k);
                let mut ray = state.get(k);
                let path = blk.path(o, d, (spans.t0[k], spans.t1[k]));
                let (taken, skipped) = march_path(volume, &blk, &path, &mut ray);
                counters.0 += taken;
                counters.1 += skipped;
                state.set(k, &ray);
                if ray.max_transmittance() >= blk.stop_below {
                    on |= 1 << k;
                }
            }
            on
        });
    std::array::from_fn(|k| state.get(k))
}

/// The camera rays through the centres of `pixels` (at most eight; the other lanes get
/// the top-left pixel's ray), as `cast` starts them one at a time, bit for bit.
///
/// # Safety
/// The CPU must have AVX2.
#[target_feature(enable = "avx2")]
fn camera_rays(volume: &Volume, frame: &Frame, pixels: &[(u32, u32)]) -> RayPacket {
    let (mut x, mut y) = ([0.5; PACKET], [0.5; PACKET]);
    for (k, &(px, py)) in pixels.iter().enumerate() {
        (x[k], y[k]) = (px as f64 + 0.5, py as f64 + 0.5);
    }
    let [mut o, d] = frame.rays(x, y);
    if !frame.is_perspective() {
        for k in 0..pixels.len() {
            let at = ray_origin(
                volume.partition,
                frame,
                [0, 1, 2].map(|a| o[a][k]),
                [0, 1, 2].map(|a| d[a][k]),
            );
            (o[0][k], o[1][k], o[2][k]) = (at[0], at[1], at[2]);
        }
    }
    RayPacket::from_lanes(o, d)
}

/// A packet's rays in the cell units of one level: per axis and lane, the origin's
/// offset from the domain's low corner and the direction, both over the level's cell
/// size (`Path::new`'s first two quotients, the same for every block of the level).
#[derive(Clone, Copy)]
struct LevelRays {
    origin: [[f64; PACKET]; 3],
    direction: [[f64; PACKET]; 3],
}

impl LevelRays {
    /// Compiled for AVX2, for four divisions at a time.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    fn new(blk: &BlockMarch, rays: &RayPacket) -> LevelRays {
        let (o, d) = (rays.origins(), rays.directions());
        let mut cells = LevelRays {
            origin: [[0.0; PACKET]; 3],
            direction: [[0.0; PACKET]; 3],
        };
        for a in 0..3 {
            let (lo, dx) = (blk.prob_lo[a], blk.dx[a]);
            for k in 0..PACKET {
                cells.origin[a][k] = (o[a][k] - lo) / dx;
                cells.direction[a][k] = d[a][k] / dx;
            }
        }
        cells
    }
}

/// The paths of the lanes crossing one block, lane by lane (lanes not crossing it have
/// no samples).
#[derive(Default)]
struct PathLanes {
    start: [[f32; PACKET]; 3],
    step: [[f32; PACKET]; 3],
    last_mid: [[f32; PACKET]; 3],
    last_dt: [f32; PACKET],
    n: [i32; PACKET],
    h: f32,
}

impl PathLanes {
    /// `Path::new` for every lane at once, with its operations in its order (so every
    /// lane's samples are bit for bit the scalar path's), written lane-parallel for the
    /// compiler to vectorise, in place (the paths are larger than a return copies
    /// cheaply); false if a lane has 2^24 samples or more.
    #[target_feature(enable = "avx2")]
    fn set(&mut self, blk: &BlockMarch, cells: &LevelRays, mask: LaneMask, spans: &Spans) -> bool {
        let (h, (t0, t1)) = (blk.h, (&spans.t0, &spans.t1));
        // `ceil_count((t1 − t0) / h)` in floating point: exact below 2^24.
        let count: [f64; PACKET] = std::array::from_fn(|k| {
            let x = (t1[k] - t0[k]) / h;
            let whole = x.trunc();
            (whole + if whole < x { 1.0 } else { 0.0 }).max(1.0)
        });
        if lanes_of(mask).any(|k| count[k] >= (1 << 24) as f64) {
            return false;
        }
        self.h = h as f32;
        let mut t_first = [0.0; PACKET];
        let mut t_last = [0.0; PACKET];
        for k in 0..PACKET {
            let before_last = t0[k] + (count[k] - 1.0) * h;
            t_first[k] = t0[k] + 0.5 * h;
            t_last[k] = 0.5 * (before_last + t1[k]);
            self.last_dt[k] = (t1[k] - before_last) as f32;
            self.n[k] = if mask & (1 << k) != 0 {
                count[k] as i32
            } else {
                0
            };
        }
        for a in 0..3 {
            let first = blk.lo[a] as f64;
            for k in 0..PACKET {
                let c0 = cells.origin[a][k] - first - blk.shift;
                let cd = cells.direction[a][k];
                self.start[a][k] = (c0 + t_first[k] * cd) as f32;
                self.step[a][k] = (h * cd) as f32;
                self.last_mid[a][k] = (c0 + t_last[k] * cd) as f32;
            }
        }
        true
    }
}

/// March the lanes `spans` of `rays` through `blk` together on AVX2; the lanes that go
/// on, or `None` when the block needs the ray-by-ray march (no AVX2, a brick or path
/// too large for 32-bit lanes, or physical optics without temperature bricks).
fn march_lanes(
    volume: &Volume,
    blk: &BlockMarch,
    cells: &LevelRays,
    (mask, spans): (LaneMask, &Spans),
    p: &mut PathLanes,
    state: &mut LaneRays,
    counters: &mut (u64, u64),
) -> Option<LaneMask> {
    // The look-ups load x-neighbours as pairs: bricks need two samples across x.
    if blk.dims[0] < 2 {
        return None;
    }
    let LaneBlock { brick, shade } = LaneBlock::prepare(volume, blk)?;
    // SAFETY: AVX2 is present (checked by `prepare`).
    if !unsafe { p.set(blk, cells, mask, spans) } {
        return None;
    }
    // SAFETY: as above; `brick` indices stay inside the brick's values (and the
    // same-length temperature array), see `BrickLanes`.
    Some(unsafe {
        if blk.nearest {
            run::<true>(p, blk, &brick, &shade, mask, state, counters)
        } else {
            run::<false>(p, blk, &brick, &shade, mask, state, counters)
        }
    })
}

/// All lanes set in `mask`, as a lane mask vector.
#[inline]
#[target_feature(enable = "avx2")]
fn mask_lanes(mask: LaneMask) -> __m256 {
    let bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    let set = _mm256_and_si256(_mm256_set1_epi32(mask as i32), bits);
    _mm256_castsi256_ps(_mm256_cmpeq_epi32(set, bits))
}

/// The march of `Path::run` for every lane at once: sample `j` of each lane that has
/// one, shaded together, composited per lane, until every lane is done or opaque.
///
/// # Safety
/// `b` must describe `blk.values`, and a physical `s`'s temperature must have its length.
#[target_feature(enable = "avx2")]
unsafe fn run<const NEAREST: bool>(
    p: &PathLanes,
    blk: &BlockMarch,
    b: &BrickLanes,
    s: &LaneShading,
    mask: LaneMask,
    state: &mut LaneRays,
    counters: &mut (u64, u64),
) -> LaneMask {
    let start = [load(&p.start[0]), load(&p.start[1]), load(&p.start[2])];
    let step = [load(&p.step[0]), load(&p.step[1]), load(&p.step[2])];
    let last_mid = [
        load(&p.last_mid[0]),
        load(&p.last_mid[1]),
        load(&p.last_mid[2]),
    ];
    let (last_dt, h) = (load(&p.last_dt), splat(p.h));
    // SAFETY: `p.n` holds exactly eight i32 (32 bytes); the load is unaligned.
    let n = unsafe { _mm256_loadu_si256(p.n.as_ptr().cast()) };
    let last_index = _mm256_sub_epi32(n, _mm256_set1_epi32(1));
    let most = lanes_of(mask).map(|k| p.n[k]).max().unwrap_or(0);
    let mut l = [
        load(&state.radiance[0]),
        load(&state.radiance[1]),
        load(&state.radiance[2]),
    ];
    let mut t = [
        load(&state.transmittance[0]),
        load(&state.transmittance[1]),
        load(&state.transmittance[2]),
    ];
    let stop = splat(blk.stop_below);
    let mut alive = mask_lanes(mask);
    let (mut taken, mut skipped) = (0u64, 0u64);
    let skipping = !blk.skip.invisible.is_empty();
    // The lanes with a sample `j` (and not yet opaque).
    macro_rules! live_at {
        ($j:expr) => {
            _mm256_and_ps(
                alive,
                _mm256_castsi256_ps(_mm256_cmpgt_epi32(n, _mm256_set1_epi32($j))),
            )
        };
    }
    // Sample `j` of every lane: its position and length.
    macro_rules! place {
        ($j:expr) => {{
            let last = _mm256_castsi256_ps(_mm256_cmpeq_epi32(last_index, _mm256_set1_epi32($j)));
            let f = splat($j as f32);
            let at = |a: usize| _mm256_add_ps(start[a], _mm256_mul_ps(f, step[a]));
            let c = [
                _mm256_blendv_ps(at(0), last_mid[0], last),
                _mm256_blendv_ps(at(1), last_mid[1], last),
                _mm256_blendv_ps(at(2), last_mid[2], last),
            ];
            (c, _mm256_blendv_ps(h, last_dt, last))
        }};
    }
    // `RayState::apply` per live lane, then early termination per lane.
    macro_rules! composite {
        ($seg:expr, $live:expr) => {{
            let (seg, live) = ($seg, $live);
            for ch in 0..3 {
                let lit = _mm256_add_ps(l[ch], _mm256_mul_ps(t[ch], seg.radiance[ch]));
                l[ch] = _mm256_blendv_ps(l[ch], lit, live);
                let dimmed = _mm256_mul_ps(t[ch], seg.transmittance[ch]);
                t[ch] = _mm256_blendv_ps(t[ch], dimmed, live);
            }
            taken += _mm256_movemask_ps(live).count_ones() as u64;
            // `RayState::max_transmittance`: `maxps` picks as its comparisons do.
            let brightest = _mm256_max_ps(_mm256_max_ps(t[0], t[1]), t[2]);
            let opaque = _mm256_and_ps(live, _mm256_cmp_ps::<_CMP_LT_OQ>(brightest, stop));
            alive = _mm256_andnot_ps(opaque, alive);
        }};
    }
    // Steps `j..j + $k` with the shading `$s`: first every step's look-up, then each
    // step's shading and compositing. The steps are independent until compositing, and
    // one step is a long chain of latencies (look-ups, table, exponential, division);
    // issued in this order, the CPU works on several steps' look-ups at once.
    macro_rules! steps {
        ($s:expr, $j:expr, $k:literal) => {{
            let j: i32 = $j;
            let mut looked = [([_mm256_setzero_ps(); 2], _mm256_setzero_ps()); $k];
            for (u, looked) in looked.iter_mut().enumerate() {
                let (c, dt) = place!(j + u as i32);
                let at = locate::<NEAREST>(c, b);
                *looked = (look_up!(NEAREST, true, $s, b, &at), dt);
            }
            for (u, &(values, dt)) in looked.iter().enumerate() {
                let seg = shade_values!($s, values, dt);
                composite!(&seg, live_at!(j + u as i32));
            }
        }};
    }
    // The march with one way of shading, `$s`: four steps at a time while every lane's
    // samples last (then two, then one), one at a time where macrocells may be skipped.
    macro_rules! march {
        ($s:expr) => {{
            let mut j = 0;
            while j < most {
                let live = live_at!(j);
                let live_bits = _mm256_movemask_ps(live) as LaneMask;
                if live_bits == 0 {
                    break;
                }
                if skipping {
                    let (c, dt) = place!(j);
                    let at = locate::<NEAREST>(c, b);
                    let jump = invisible_run::<NEAREST>(p, blk, &at.q, &c, live_bits, j);
                    if jump > 0 {
                        skipped += jump as u64 * live_bits.count_ones() as u64;
                        j += jump;
                        continue;
                    }
                    let seg = shade_values!($s, look_up!(NEAREST, true, $s, b, &at), dt);
                    composite!(&seg, live);
                    j += 1;
                } else if j + 4 <= most {
                    steps!($s, j, 4);
                    j += 4;
                } else if j + 2 <= most {
                    steps!($s, j, 2);
                    j += 2;
                } else {
                    steps!($s, j, 1);
                    j += 1;
                }
            }
        }};
    }
    // One loop per way of shading, each with a constant `LaneShading`, so that the shading
    // of a step has no branches and the steps' instructions interleave.
    // `look_up!` relies on this function's own safety contract, and on `b` having more
    // than one sample across x (checked by `march_lanes`).
    match s {
        LaneShading::Emit => march!(&LaneShading::Emit),
        &LaneShading::Grey {
            entries,
            lo,
            inv_span,
        } => {
            let grey = LaneShading::Grey {
                entries,
                lo,
                inv_span,
            };
            march!(&grey)
        }
        &LaneShading::Physical {
            optics,
            temperature,
        } => {
            let physical = LaneShading::Physical {
                optics,
                temperature,
            };
            march!(&physical)
        }
    }
    for ch in 0..3 {
        state.radiance[ch] = lanes(l[ch]);
        state.transmittance[ch] = lanes(t[ch]);
    }
    counters.0 += taken;
    counters.1 += skipped;
    _mm256_movemask_ps(alive) as LaneMask
}

/// How many samples, from `j` on, every live lane can jump: 0 unless sample `j` of every
/// live lane (corners `q`, positions `c`) is in an invisible macrocell, else the shortest
/// of the lanes' runs (as `Path::run` jumps them; a lane's exact last sample alone).
#[cold]
#[inline(never)]
#[target_feature(enable = "avx2")]
fn invisible_run<const NEAREST: bool>(
    p: &PathLanes,
    blk: &BlockMarch,
    q: &[__m256i; 3],
    c: &[__m256; 3],
    live: LaneMask,
    j: i32,
) -> i32 {
    let q = [lanes_i32(q[0]), lanes_i32(q[1]), lanes_i32(q[2])];
    let c = [lanes(c[0]), lanes(c[1]), lanes(c[2])];
    let bias = if NEAREST { 0.5 } else { 0.0 };
    let mut jump = i32::MAX;
    for k in lanes_of(live) {
        let corner = [q[0][k] as usize, q[1][k] as usize, q[2][k] as usize];
        let Some(m) = blk.skip.invisible_cell(corner) else {
            return 0;
        };
        let full = p.n[k] - 1;
        let run = if j < full {
            let ck = [c[0][k], c[1][k], c[2][k]];
            let step = [p.step[0][k], p.step[1][k], p.step[2][k]];
            let more = blk.skip.run_length(ck, m, bias, step);
            (1 + more.min(i32::MAX as u64 - 1) as i32).min(full - j)
        } else {
            1
        };
        jump = jump.min(run);
    }
    jump
}
