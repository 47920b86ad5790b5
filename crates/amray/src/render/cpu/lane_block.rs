//! A block visit in lane form ([`LaneBlock`]: the brick's shape for lane arithmetic and
//! the shading) and the lane code both AVX2 loops share: [`locate`] eight samples, then
//! the `fetch!`, `look_up!` and `shade_values!` macros, each lane with the scalar
//! path's operations in the scalar order (see `lanes`), so that every lane's segment is
//! bit for bit the scalar one.

use std::arch::x86_64::*;

use super::Volume;
use super::block::BlockMarch;
// The macros' bodies name the rest of `lanes` where they expand (`ray_packets`).
use super::lanes::{limit, linear_index, splat, truncate};
use super::reconstruct::Trilinear;
use crate::optics::Optics;
use crate::optics::physical::PhysicalOptics;

/// A block visit in lane form: its brick's shape and its shading, the same for every
/// ray crossing it (the ray-packet loop starts from this).
pub(super) struct LaneBlock<'v> {
    pub brick: BrickLanes<'v>,
    pub shade: LaneShading<'v>,
}

impl<'v> LaneBlock<'v> {
    /// The lane form of `blk`, or `None` when the block needs the scalar march (no AVX2,
    /// a brick too large for 32-bit lane indices, or physical optics without temperature
    /// bricks).
    pub(super) fn prepare(volume: &'v Volume, blk: &BlockMarch<'v>) -> Option<LaneBlock<'v>> {
        // Lane indices are i32.
        if !std::is_x86_feature_detected!("avx2") || blk.values.len() >= (i32::MAX as usize) / 2 {
            return None;
        }
        let shade = LaneShading::new(volume.optics, blk.secondary(volume), blk.values.len())?;
        // The bound every lane index relies on (see `BrickLanes`).
        assert_eq!(blk.values.len(), blk.dims[0] * blk.dims[1] * blk.dims[2]);
        let brick = BrickLanes::new(&Trilinear::new(blk.values, blk.dims));
        Some(LaneBlock { brick, shade })
    }
}

/// How eight samples in lanes shade (the lane form of the scalar `SampleShader`s),
/// with the data each way needs.
pub(super) enum LaneShading<'a> {
    Emit,
    Grey {
        entries: &'a [f32],
        lo: f32,
        inv_span: f32,
    },
    Physical {
        optics: &'a PhysicalOptics,
        temperature: &'a [f32],
    },
}

impl<'a> LaneShading<'a> {
    /// The shading of `optics` for a brick of `len` values, with the physical model's
    /// temperature bricks `secondary`; `None` if they are missing or do not match.
    pub(super) fn new(
        optics: &'a Optics,
        secondary: Option<&'a [f32]>,
        len: usize,
    ) -> Option<LaneShading<'a>> {
        Some(match optics {
            Optics::Projection => LaneShading::Emit,
            Optics::Table(t) => {
                let (lo, inv_span) = t.mapping();
                LaneShading::Grey {
                    entries: t.entries().as_flattened(),
                    lo,
                    inv_span,
                }
            }
            Optics::Physical(p) => {
                let temperature = secondary?;
                if temperature.len() != len {
                    return None;
                }
                LaneShading::Physical {
                    optics: p,
                    temperature,
                }
            }
        })
    }
}

/// A brick's shape for lane arithmetic: strides, the clamp bounds of coordinates and of
/// lower corners, and the neighbour offsets of a trilinear look-up. Every coordinate is
/// limited to `[0, dims − 1]` and every lower corner to `dims − 2` (0 on one-sample
/// axes, where the neighbour offset is 0), so every index read is below
/// `dims[0]·dims[1]·dims[2] = values.len()`. The fields are read by the `fetch!` and
/// `look_up!` macros; only [`BrickLanes::new`] makes one.
pub(super) struct BrickLanes<'a> {
    pub values: &'a [f32],
    pub sy: i32,
    pub sz: i32,
    pub max_c: [f32; 3],
    pub corner: [i32; 3],
    pub offsets: [i32; 8],
}

impl<'a> BrickLanes<'a> {
    /// The lane form of the scalar trilinear look-up's shape (which nearest look-ups
    /// share), so that both loops clamp alike.
    pub(super) fn new(t: &Trilinear<'a>) -> BrickLanes<'a> {
        // i32 throughout: `march` admits only bricks below i32::MAX / 2 samples.
        let [x, y, z] = t.step.map(|s| s as i32);
        BrickLanes {
            values: t.values,
            sy: t.e.sy as i32,
            sz: t.e.sz as i32,
            max_c: t.e.max_c,
            corner: t.corner,
            offsets: [0, x, y, y + x, z, z + x, z + y, z + y + x],
        }
    }
}

/// Eight located samples: corners (for macrocell tests), the base index and weights.
pub(super) struct At {
    pub q: [__m256i; 3],
    pub base: __m256i,
    pub f: [__m256; 3],
}

#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn locate<const NEAREST: bool>(c: [__m256; 3], b: &BrickLanes) -> At {
    let mut q = [_mm256_setzero_si256(); 3];
    let mut f = [_mm256_setzero_ps(); 3];
    for a in 0..3 {
        if NEAREST {
            q[a] = truncate(limit(_mm256_add_ps(c[a], splat(0.5)), splat(b.max_c[a])));
        } else {
            let v = limit(c[a], splat(b.max_c[a]));
            q[a] = _mm256_min_epi32(truncate(v), _mm256_set1_epi32(b.corner[a]));
            f[a] = _mm256_sub_ps(v, _mm256_cvtepi32_ps(q[a]));
        }
    }
    At {
        base: linear_index(q, b.sy, b.sz),
        q,
        f,
    }
}

/// The reconstructed value of `values` (laid out as the brick `b`) at eight samples `at`
/// located on it, for `NEAREST` or trilinear reconstruction; `pairs` when the brick has
/// more than one sample across x (then its x-neighbours are adjacent and load as pairs).
/// A macro, not a function: called four times in a step, a target-feature function
/// was left out of line, and the call (vectors passed through memory) cost more than
/// the look-up.
///
/// Safety: `values.len()` must equal the brick's, `at` must come from [`locate`] on it
/// (see `BrickLanes`: every index `base + offset` is then inside the brick), and `pairs`
/// must hold only if `b.offsets[1] == 1`.
macro_rules! fetch {
    ($nearest:expr, $pairs:expr, $values:expr, $b:expr, $at:expr) => {{
        let (values, b, at): (&[f32], &BrickLanes, &At) = ($values, $b, $at);
        debug_assert_eq!(values.len(), b.values.len());
        let base = &lanes_i32(at.base);
        if $nearest {
            gather(values, base, 0)
        } else {
            let o = &b.offsets;
            let [fx, fy, fz] = at.f;
            // The four x-edges of the cell: adjacent pairs when the brick has more than
            // one sample across x (the +x neighbour is then the next value).
            let edges = if $pairs {
                gather_edges(values, base, [o[0], o[2], o[4], o[6]])
            } else {
                [0, 2, 4, 6].map(|e| (gather(values, base, o[e]), gather(values, base, o[e + 1])))
            };
            let [x00, x10, x01, x11] = edges.map(|(a, b)| lerp(a, b, fx));
            lerp(lerp(x00, x10, fy), lerp(x01, x11, fy), fz)
        }
    }};
}
pub(super) use fetch;

/// Eight segments: radiance and transmittance per channel, one vector per channel.
pub(super) struct Segments {
    pub radiance: [__m256; 3],
    pub transmittance: [__m256; 3],
}

/// The values eight located samples `at` shade from: the field's, and for the physical
/// model the temperature's (else zero): `look_up!(NEAREST, pairs, shade, brick, at)`
/// (`pairs` as for `fetch!`). Apart from [`shade_values!`] so that a loop can issue
/// several steps' look-ups before their shading.
///
/// Safety: as `fetch!`, for the brick's values and the temperature bricks.
macro_rules! look_up {
    ($nearest:expr, $pairs:expr, $s:expr, $b:expr, $at:expr) => {{
        let (s, b, at): (&LaneShading, &BrickLanes, &At) = ($s, $b, $at);
        // SAFETY: forwarded from the caller.
        let v = unsafe { fetch!($nearest, $pairs, b.values, b, at) };
        let secondary = match s {
            // SAFETY: forwarded from the caller (same layout as the brick).
            LaneShading::Physical { temperature, .. } => unsafe {
                fetch!($nearest, $pairs, temperature, b, at)
            },
            _ => _mm256_setzero_ps(),
        };
        [v, secondary]
    }};
}
pub(super) use look_up;

/// Shade eight samples, looked up as [`look_up!`] gives them, over length `dt`, as the
/// scalar `SampleShader` impls do: `shade_values!(shade, values, dt)` gives the
/// [`Segments`].
/// A macro, as `fetch!` is: as a target-feature function it was left out of line once
/// two loops called it, and passing the look-ups and segments through memory made the
/// call a fifth of the shading time.
macro_rules! shade_values {
    ($s:expr, $values:expr, $dt:expr) => {{
        let (s, [v, log_t], dt): (&LaneShading, [__m256; 2], __m256) = ($s, $values, $dt);
        match s {
            LaneShading::Emit => Segments {
                radiance: [_mm256_mul_ps(v, dt); 3],
                transmittance: [splat(1.0); 3],
            },
            LaneShading::Grey {
                entries,
                lo,
                inv_span,
            } => {
                // `Table::position` and `Table::lookup`.
                let t = _mm256_mul_ps(_mm256_sub_ps(v, splat(*lo)), splat(*inv_span));
                let t = _mm256_min_ps(_mm256_max_ps(t, _mm256_setzero_ps()), splat(1.0));
                let last = (entries.len() / 4 - 1) as f32;
                let x = _mm256_mul_ps(t, splat(last));
                let i =
                    _mm256_min_epi32(truncate(x), _mm256_set1_epi32(entries.len() as i32 / 4 - 2));
                let f = _mm256_sub_ps(x, _mm256_cvtepi32_ps(i));
                let i4 = &lanes_i32(_mm256_slli_epi32::<2>(i));
                // Entries `i` and `i + 1` are one row of eight floats.
                // SAFETY: `i ≤ entries − 2`, so `4i + 7` is inside the flattened table.
                let e = unsafe { gather_rows(entries, i4) };
                let [r, g, b, k] = [0, 1, 2, 3].map(|c| lerp(e[c], e[c + 4], f));
                let tau = _mm256_mul_ps(k, dt);
                let tr = exp_neg(tau);
                let w = emitted(tr, k, tau, dt);
                Segments {
                    radiance: [
                        _mm256_mul_ps(r, w),
                        _mm256_mul_ps(g, w),
                        _mm256_mul_ps(b, w),
                    ],
                    transmittance: [tr; 3],
                }
            }
            LaneShading::Physical { optics, .. } => {
                // `PhysicalOptics::eval`, `ColourTable::lookup` and `Segment::exact`.
                let rho = _mm256_max_ps(v, _mm256_setzero_ps());
                let rho = _mm256_min_ps(rho, splat(optics.density_limit()));
                let table = optics.colours();
                let (lo, inv_step, last) = table.mapping();
                let n = table.entries().len() as i32;
                let x = _mm256_mul_ps(_mm256_sub_ps(log_t, splat(lo)), splat(inv_step));
                let x = _mm256_min_ps(_mm256_max_ps(x, _mm256_setzero_ps()), splat(last));
                let i = _mm256_min_epi32(truncate(x), _mm256_set1_epi32(n - 2));
                let f = _mm256_sub_ps(x, _mm256_cvtepi32_ps(i));
                let i3 = &lanes_i32(_mm256_mullo_epi32(i, _mm256_set1_epi32(3)));
                // Entries `i` and `i + 1` (and two more floats) are one row of eight.
                // SAFETY: `i ≤ n − 2`, so `3i + 8 ≤ 3n + 2`, the padded rows' length.
                let rows = unsafe { gather_rows(table.rows(), i3) };
                let e = _mm256_mul_ps(rho, splat(optics.emission_per_density()));
                let k = optics.extinction_per_density();
                let mut out = Segments {
                    radiance: [_mm256_setzero_ps(); 3],
                    transmittance: [_mm256_setzero_ps(); 3],
                };
                for (c, &kc) in k.iter().enumerate() {
                    let colour = lerp(rows[c], rows[c + 3], f);
                    let kc = _mm256_mul_ps(splat(kc), rho);
                    let tau = _mm256_mul_ps(kc, dt);
                    let tr = exp_neg(tau);
                    let w = emitted(tr, kc, tau, dt);
                    out.radiance[c] = _mm256_mul_ps(_mm256_mul_ps(colour, e), w);
                    out.transmittance[c] = tr;
                }
                out
            }
        }
    }};
}
pub(super) use shade_values;
