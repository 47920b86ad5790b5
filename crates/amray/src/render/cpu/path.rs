//! The scalar march of one ray through one block ([`Path`]): `n − 1` full steps, then
//! the exact last interval, jumping runs of samples in invisible macrocells, four
//! visible samples prepared together. It is the reference the lane loops reproduce bit
//! for bit.

use super::reconstruct::Reconstruct;
use super::shading::SampleShader;
use super::skip::Skip;
use crate::integrator::{RayState, Segment};

/// Samples prepared together along a ray (see `Path::run`).
const BATCH: usize = 4;

/// The samples of one block: `n − 1` full steps from `start` by `step`, then the exact
/// last interval.
pub(super) struct Path {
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
    pub(super) fn new(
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
    pub(super) fn run<R: Reconstruct>(
        &self,
        ray: &mut RayState,
        stop_below: f32,
        skip: &Skip,
        rec: &R,
        shade: &impl SampleShader,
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

/// `max(1, ceil(x))` for `x ≥ 0`, without a libm call (baseline x86-64 has no rounding
/// instruction, and this runs once per block a ray crosses).
#[inline]
fn ceil_count(x: f64) -> u64 {
    let n = x as u64;
    (n + u64::from((n as f64) < x)).max(1)
}
