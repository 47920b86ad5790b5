//! [`Kernel::Rays`](crate::render::Kernel::Rays): packets of eight neighbouring camera rays
//! (4×2 pixels) traversed together ([`Partition::traverse_packet`]) and marched through
//! each block together on AVX2, one ray per lane. A packet pays for one walk down the
//! tree and one block set-up where one ray at a time paid for seven (the mean number of
//! its rays crossing a block on data3), and compositing is per lane, in parallel.
//!
//! Each lane runs its own ray's samples with the scalar loop's operations in its order
//! (the sample-packet kernel's lane code, `avx2`), so images are bit-identical to the
//! scalar loop's. A lane without a sample at some step composites nothing (its lanes
//! are blended out), and samples whose macrocell is invisible composite as the identity
//! (zero emission, `e^0 = 1`) unless every lane's is, when the packet jumps the run.

use std::arch::x86_64::*;

use super::avx2::{At, BrickLanes, LaneBlock, Segments, Shade, fetch, locate, shade};
use super::lanes::{emitted, exp_neg, gather, gather_edges, gather_rows, lerp, truncate};
use super::lanes::{lanes, lanes_i32, load, splat};
use super::{BlockMarch, Volume, march_path, ray_origin};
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

/// Integrate the camera rays through the centres of `pixels` (at most eight) as one
/// packet (`stack`: scratch memory for the traversal); `counters` gathers (samples,
/// skipped sample positions).
pub(super) fn cast_packet(
    volume: &Volume,
    frame: &Frame,
    opts: &RenderOptions,
    pixels: &[(u32, u32)],
    stack: &mut PacketStack,
    counters: &mut (u64, u64),
) -> [RayState; PACKET] {
    debug_assert!(pixels.len() <= PACKET);
    let mut rays = RayPacket::default();
    let mut lanes: LaneMask = 0;
    for (k, &(x, y)) in pixels.iter().enumerate() {
        let (o, d) = frame.ray(x as f64 + 0.5, y as f64 + 0.5);
        rays.set(k, ray_origin(volume, frame, o, d), d);
        lanes |= 1 << k;
    }
    let mut state = LaneRays::new();
    let pruned: &[bool] = if opts.skip_empty { &volume.pruned } else { &[] };
    let range = (0.0, f64::INFINITY);
    volume
        .partition
        .traverse_packet(&rays, lanes, range, pruned, stack, |block, mask, spans| {
            let blk = BlockMarch::new(volume, opts, block as usize);
            if let Some(on) = march_lanes(volume, &blk, &rays, (mask, spans), &mut state, counters)
            {
                return on;
            }
            // The block is beyond the lanes' reach: one ray at a time.
            let mut on = 0;
            for k in lanes_of(mask) {
                let (o, d) = rays.ray(k);
                let mut ray = state.get(k);
                let path = blk.path(o, d, (spans.t0[k], spans.t1[k]));
                let (taken, skipped) = march_path(volume, opts, &blk, &path, &mut ray);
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

/// The paths of the lanes crossing one block, lane by lane (lanes not crossing it have
/// no samples).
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
    /// compiler to vectorise; `None` if a lane has 2^24 samples or more.
    #[target_feature(enable = "avx2")]
    fn new(blk: &BlockMarch, rays: &RayPacket, mask: LaneMask, spans: &Spans) -> Option<PathLanes> {
        let (h, (t0, t1)) = (blk.h, (&spans.t0, &spans.t1));
        // `ceil_count((t1 − t0) / h)` in floating point: exact below 2^24.
        let count: [f64; PACKET] = std::array::from_fn(|k| {
            let x = (t1[k] - t0[k]) / h;
            let whole = x.trunc();
            (whole + if whole < x { 1.0 } else { 0.0 }).max(1.0)
        });
        if lanes_of(mask).any(|k| count[k] >= (1 << 24) as f64) {
            return None;
        }
        let mut p = PathLanes {
            start: [[0.0; PACKET]; 3],
            step: [[0.0; PACKET]; 3],
            last_mid: [[0.0; PACKET]; 3],
            last_dt: [0.0; PACKET],
            n: [0; PACKET],
            h: h as f32,
        };
        let mut t_first = [0.0; PACKET];
        let mut t_last = [0.0; PACKET];
        for k in 0..PACKET {
            let before_last = t0[k] + (count[k] - 1.0) * h;
            t_first[k] = t0[k] + 0.5 * h;
            t_last[k] = 0.5 * (before_last + t1[k]);
            p.last_dt[k] = (t1[k] - before_last) as f32;
            p.n[k] = if mask & (1 << k) != 0 {
                count[k] as i32
            } else {
                0
            };
        }
        let (o, d) = (rays.origins(), rays.directions());
        for a in 0..3 {
            let (lo, dx) = (blk.prob_lo[a], blk.dx[a]);
            let first = blk.lo[a] as f64;
            for k in 0..PACKET {
                let c0 = (o[a][k] - lo) / dx - first - blk.shift;
                let cd = d[a][k] / dx;
                p.start[a][k] = (c0 + t_first[k] * cd) as f32;
                p.step[a][k] = (h * cd) as f32;
                p.last_mid[a][k] = (c0 + t_last[k] * cd) as f32;
            }
        }
        Some(p)
    }
}

/// March the lanes `spans` of `rays` through `blk` together on AVX2; the lanes that go
/// on, or `None` when the block needs the ray-by-ray march (no AVX2, a brick or path
/// too large for 32-bit lanes, or physical optics without temperature bricks).
fn march_lanes(
    volume: &Volume,
    blk: &BlockMarch,
    rays: &RayPacket,
    (mask, spans): (LaneMask, &Spans),
    state: &mut LaneRays,
    counters: &mut (u64, u64),
) -> Option<LaneMask> {
    // The look-ups load x-neighbours as pairs: bricks need two samples across x.
    if blk.dims[0] < 2 {
        return None;
    }
    let LaneBlock { brick, shade } = LaneBlock::prepare(volume, blk)?;
    // SAFETY: AVX2 is present (checked by `prepare`).
    let p = unsafe { PathLanes::new(blk, rays, mask, spans)? };
    // SAFETY: as above; `brick` indices stay inside the brick's values (and the
    // same-length temperature array), see `BrickLanes`.
    Some(unsafe {
        if blk.nearest {
            run::<true>(&p, blk, &brick, &shade, mask, state, counters)
        } else {
            run::<false>(&p, blk, &brick, &shade, mask, state, counters)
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
    s: &Shade,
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
    // The march with one way of shading, `$shade` of located samples `$at` over `$dt`.
    // Two steps at a time where it can: their look-ups and shading are independent (only
    // compositing is in order), so the CPU overlaps one step's long chain of latencies
    // with the other's.
    macro_rules! march {
        ($at:ident, $dt:ident => $shade:expr) => {{
            let mut j = 0;
            while j < most {
                let live = live_at!(j);
                let live_bits = _mm256_movemask_ps(live) as LaneMask;
                if live_bits == 0 {
                    break;
                }
                let (c, dt0) = place!(j);
                let at0 = locate::<NEAREST>(c, b);
                if skipping {
                    let jump = invisible_run::<NEAREST>(p, blk, &at0.q, &c, live_bits, j);
                    if jump > 0 {
                        skipped += jump as u64 * live_bits.count_ones() as u64;
                        j += jump;
                        continue;
                    }
                }
                if j + 1 < most && !skipping {
                    let (c1, dt1) = place!(j + 1);
                    let at1 = locate::<NEAREST>(c1, b);
                    let seg0 = {
                        let ($at, $dt) = (&at0, dt0);
                        $shade
                    };
                    let seg1 = {
                        let ($at, $dt) = (&at1, dt1);
                        $shade
                    };
                    composite!(&seg0, live);
                    composite!(&seg1, live_at!(j + 1));
                    j += 2;
                } else {
                    let ($at, $dt) = (&at0, dt0);
                    composite!(&$shade, live);
                    j += 1;
                }
            }
        }};
    }
    // One loop per way of shading, each with a constant `Shade`, so that the shading
    // of a step has no branches and the two steps' instructions interleave.
    // `shade!`'s look-ups rely on this function's own safety contract, and on `b`
    // having more than one sample across x (checked by `march_lanes`).
    match s {
        Shade::Emit => march!(at, dt => shade!(NEAREST, true, &Shade::Emit, b, at, dt)),
        &Shade::Grey {
            entries,
            lo,
            inv_span,
        } => {
            let grey = Shade::Grey {
                entries,
                lo,
                inv_span,
            };
            march!(at, dt => shade!(NEAREST, true, &grey, b, at, dt))
        }
        &Shade::Physical {
            optics,
            temperature,
        } => {
            let physical = Shade::Physical {
                optics,
                temperature,
            };
            march!(at, dt => shade!(NEAREST, true, &physical, b, at, dt))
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
