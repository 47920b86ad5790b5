//! How a value is reconstructed at a point of a brick: [`Nearest`] or [`Trilinear`],
//! each first locating the sample (indices and weights, once per sample) and then
//! fetching from one or more arrays laid out as the brick, so that the physical model
//! reads density and temperature at one location.

/// How a value is reconstructed at a brick coordinate (0 = the first sample): first
/// located (indices and weights, computed once per sample), then fetched from one or
/// more arrays laid out as the brick.
pub(in crate::render) trait Reconstruct {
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
pub(in crate::render) struct Extent {
    pub(in crate::render) sy: usize,
    pub(in crate::render) sz: usize,
    pub(in crate::render) max_c: [f32; 3],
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
pub(in crate::render) struct Nearest<'a> {
    values: &'a [f32],
    e: Extent,
}

impl<'a> Nearest<'a> {
    pub(in crate::render) fn new(values: &'a [f32], dims: [usize; 3]) -> Nearest<'a> {
        Nearest {
            values,
            e: Extent::new(dims),
        }
    }
}

/// A nearest look-up: the sample's index and its corner.
#[derive(Clone, Copy)]
pub(in crate::render) struct NearestAt {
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
pub(in crate::render) struct Trilinear<'a> {
    pub(in crate::render) values: &'a [f32],
    pub(in crate::render) e: Extent,
    /// Offsets to the +x, +y, +z neighbours (0 on an axis with one sample).
    pub(in crate::render) step: [usize; 3],
    /// Largest valid lower corner per axis.
    pub(in crate::render) corner: [i32; 3],
}

impl<'a> Trilinear<'a> {
    pub(in crate::render) fn new(values: &'a [f32], dims: [usize; 3]) -> Trilinear<'a> {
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
pub(in crate::render) struct TrilinearAt {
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
