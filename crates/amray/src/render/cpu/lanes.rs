//! Eight f32 lanes on AVX2: the scalar sample path's helpers (`limit`, `floor_limited`,
//! lerps, [`exp_neg`](crate::fast_exp::exp_neg), gathers) with the same operations in the
//! same order, so that every lane rounds exactly as the scalar code does. No fused
//! multiply-adds: baseline x86-64 has none, and fusing would change the last bit.

use std::arch::x86_64::*;

/// Every lane `v`.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn splat(v: f32) -> __m256 {
    _mm256_set1_ps(v)
}

/// `a + f (b − a)` per lane, as the scalar lerps compute it.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn lerp(a: __m256, b: __m256, f: __m256) -> __m256 {
    _mm256_add_ps(a, _mm256_mul_ps(f, _mm256_sub_ps(b, a)))
}

/// The scalar `limit`: `[0, hi]`, NaN to 0. `maxps`/`minps` return their second operand
/// when the comparison fails, exactly as the scalar `if`s do.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn limit(v: __m256, hi: __m256) -> __m256 {
    _mm256_min_ps(_mm256_max_ps(v, _mm256_setzero_ps()), hi)
}

/// Truncation toward zero of values already limited to `[0, 2^31)`, as `floor_limited`.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn truncate(v: __m256) -> __m256i {
    _mm256_cvttps_epi32(v)
}

/// `i + sy·j + sz·k` per lane.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn linear_index(q: [__m256i; 3], sy: i32, sz: i32) -> __m256i {
    let y = _mm256_mullo_epi32(q[1], _mm256_set1_epi32(sy));
    let z = _mm256_mullo_epi32(q[2], _mm256_set1_epi32(sz));
    _mm256_add_epi32(q[0], _mm256_add_epi32(y, z))
}

/// `values[index + offset]` per lane, for `index` as [`lanes_i32`] gives it.
///
/// # Safety
/// Every lane's `index + offset` must be in `0..values.len()`.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn gather(values: &[f32], index: &[i32; 8], offset: i32) -> __m256 {
    debug_assert!(index.iter().all(|&i| {
        let i = i + offset;
        i >= 0 && (i as usize) < values.len()
    }));
    // Eight scalar loads rather than `vgatherdps`: on the machine this was measured on
    // (Xeon @ 2.0 GHz VM) the hardware gather made the data1 bench frame 20–25% slower
    // (0.62 s against 0.49 s, same run); gathers are microcoded and slow on many CPUs.
    // SAFETY: the caller guarantees every lane indexes inside `values`.
    let load = |k: usize| unsafe { *values.get_unchecked((index[k] + offset) as u32 as usize) };
    _mm256_setr_ps(
        load(0),
        load(1),
        load(2),
        load(3),
        load(4),
        load(5),
        load(6),
        load(7),
    )
}

/// The four x-edges of trilinear cells: for each offset `e` of `offsets`,
/// `values[index + e]` and `values[index + e + 1]` per lane, as two vectors. Each lane's
/// four edges load from one base pointer with one 64-bit load apiece, where [`gather`]
/// took eight loads and index sums per lane.
///
/// # Safety
/// Every lane's `index + e` and `index + e + 1`, for every `e`, must be inside `values`,
/// and every `index` and `e` must be non-negative.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn gather_edges(
    values: &[f32],
    index: &[i32; 8],
    offsets: [i32; 4],
) -> [(__m256, __m256); 4] {
    debug_assert!(index.iter().all(|&i| {
        offsets
            .iter()
            .all(|&e| i >= 0 && e >= 0 && ((i + e) as usize + 1) < values.len())
    }));
    // Written out, with a macro where closures were: the closures of `array::map` were
    // left out of line once the loops moved to modules of their own (measured: 15% of
    // a data2 frame in the closure's calls).
    let mut base = [values.as_ptr(); 8];
    for (b, &i) in base.iter_mut().zip(index) {
        // Zero-extended (non-negative): no sign extension per address.
        *b = values.as_ptr().wrapping_add(i as u32 as usize);
    }
    // Lanes `k` and `m`'s pairs at offset `o`, in the low and high halves: one load and
    // one load into the high half (`movhps`), where a load apiece and a shuffle were.
    macro_rules! two {
        ($k:expr, $m:expr, $o:expr) => {
            _mm_castpd_ps(_mm_loadh_pd(
                _mm_load_sd(base[$k].add($o).cast()),
                base[$m].add($o).cast(),
            ))
        };
    }
    let mut edges = [(_mm256_setzero_ps(), _mm256_setzero_ps()); 4];
    for (edge, &e) in edges.iter_mut().zip(&offsets) {
        let o = e as u32 as usize;
        // Lanes (0, 1, 4, 5) in `a` and (2, 3, 6, 7) in `b`, pairs in 64-bit halves, so
        // that one in-lane shuffle of `a` and `b` puts the lanes back in order.
        // SAFETY: the caller guarantees both floats of every edge of every lane are
        // inside `values`; the 8-byte loads are unaligned.
        let (a, b) = unsafe {
            (
                _mm256_set_m128(two!(4, 5, o), two!(0, 1, o)),
                _mm256_set_m128(two!(6, 7, o), two!(2, 3, o)),
            )
        };
        *edge = (
            _mm256_shuffle_ps::<0b10_00_10_00>(a, b),
            _mm256_shuffle_ps::<0b11_01_11_01>(a, b),
        );
    }
    edges
}

/// Rows of eight consecutive floats, `values[index + c]` for `c` in `0..8`, one row per
/// lane, transposed: element `c` of every lane's row in vector `c`. Eight 32-byte loads
/// and a 24-shuffle transpose in place of eight [`gather`]s (64 loads, 56 inserts).
///
/// # Safety
/// Every lane's `index..index + 8` must be inside `values`.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn gather_rows(values: &[f32], index: &[i32; 8]) -> [__m256; 8] {
    debug_assert!(
        index
            .iter()
            .all(|&i| i >= 0 && (i as usize + 8) <= values.len())
    );
    // SAFETY: the caller guarantees every lane's row is inside `values`; unaligned.
    // Zero-extended (indices are non-negative): no sign extension per address.
    let row = |k: usize| unsafe { _mm256_loadu_ps(values.as_ptr().add(index[k] as u32 as usize)) };
    let r: [__m256; 8] = std::array::from_fn(row);
    let t = [
        _mm256_unpacklo_ps(r[0], r[1]),
        _mm256_unpackhi_ps(r[0], r[1]),
        _mm256_unpacklo_ps(r[2], r[3]),
        _mm256_unpackhi_ps(r[2], r[3]),
        _mm256_unpacklo_ps(r[4], r[5]),
        _mm256_unpackhi_ps(r[4], r[5]),
        _mm256_unpacklo_ps(r[6], r[7]),
        _mm256_unpackhi_ps(r[6], r[7]),
    ];
    // Elements (c, c + 4) of rows 0..4 in `s[c]`, of rows 4..8 in `s[c + 4]`.
    let s = [
        _mm256_shuffle_ps::<0b01_00_01_00>(t[0], t[2]),
        _mm256_shuffle_ps::<0b11_10_11_10>(t[0], t[2]),
        _mm256_shuffle_ps::<0b01_00_01_00>(t[1], t[3]),
        _mm256_shuffle_ps::<0b11_10_11_10>(t[1], t[3]),
        _mm256_shuffle_ps::<0b01_00_01_00>(t[4], t[6]),
        _mm256_shuffle_ps::<0b11_10_11_10>(t[4], t[6]),
        _mm256_shuffle_ps::<0b01_00_01_00>(t[5], t[7]),
        _mm256_shuffle_ps::<0b11_10_11_10>(t[5], t[7]),
    ];
    [
        _mm256_permute2f128_ps::<0x20>(s[0], s[4]),
        _mm256_permute2f128_ps::<0x20>(s[1], s[5]),
        _mm256_permute2f128_ps::<0x20>(s[2], s[6]),
        _mm256_permute2f128_ps::<0x20>(s[3], s[7]),
        _mm256_permute2f128_ps::<0x31>(s[0], s[4]),
        _mm256_permute2f128_ps::<0x31>(s[1], s[5]),
        _mm256_permute2f128_ps::<0x31>(s[2], s[6]),
        _mm256_permute2f128_ps::<0x31>(s[3], s[7]),
    ]
}

/// The eight lanes as an array.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn lanes(v: __m256) -> [f32; 8] {
    let mut out = [0.0f32; 8];
    // SAFETY: `out` holds exactly eight f32; the store is unaligned.
    unsafe { _mm256_storeu_ps(out.as_mut_ptr(), v) };
    out
}

/// Eight floats as a vector (the inverse of [`lanes`]).
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn load(v: &[f32; 8]) -> __m256 {
    // SAFETY: `v` holds exactly eight f32; the load is unaligned.
    unsafe { _mm256_loadu_ps(v.as_ptr()) }
}

/// The eight integer lanes as an array.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn lanes_i32(v: __m256i) -> [i32; 8] {
    let mut out = [0i32; 8];
    // SAFETY: `out` holds exactly eight i32 (32 bytes); the store is unaligned.
    unsafe { _mm256_storeu_si256(out.as_mut_ptr().cast(), v) };
    out
}

/// The scalar emission weight `(1 − e)/κ`, or its series below τ = 0.01, per lane (both
/// computed, then selected: the unused quotient may be NaN at κ = 0).
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn emitted(e: __m256, k: __m256, tau: __m256, dt: __m256) -> __m256 {
    let exact = _mm256_mul_ps(_mm256_sub_ps(splat(1.0), e), _mm256_div_ps(splat(1.0), k));
    let inner = _mm256_sub_ps(splat(0.5), _mm256_mul_ps(tau, splat(1.0 / 6.0)));
    let series = _mm256_mul_ps(dt, _mm256_sub_ps(splat(1.0), _mm256_mul_ps(tau, inner)));
    _mm256_blendv_ps(series, exact, _mm256_cmp_ps::<_CMP_GT_OQ>(tau, splat(0.01)))
}

/// [`exp_neg`](crate::fast_exp::exp_neg) per lane, bit for bit.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn exp_neg(x: __m256) -> __m256 {
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    let x = _mm256_min_ps(x, splat(87.0));
    let n = truncate(_mm256_add_ps(
        _mm256_mul_ps(x, splat(std::f32::consts::LOG2_E)),
        splat(0.5),
    ));
    let nf = _mm256_cvtepi32_ps(n);
    let r = _mm256_sub_ps(
        _mm256_sub_ps(x, _mm256_mul_ps(nf, splat(LN2_HI))),
        _mm256_mul_ps(nf, splat(LN2_LO)),
    );
    let t = _mm256_xor_ps(r, splat(-0.0));
    // Estrin's scheme, grouped as the scalar expression groups it.
    let t2 = _mm256_mul_ps(t, t);
    let t4 = _mm256_mul_ps(t2, t2);
    let low = _mm256_add_ps(
        _mm256_add_ps(splat(1.0), t),
        _mm256_mul_ps(
            t2,
            _mm256_add_ps(splat(0.5), _mm256_mul_ps(t, splat(1.0 / 6.0))),
        ),
    );
    let high = _mm256_add_ps(
        _mm256_add_ps(splat(1.0 / 24.0), _mm256_mul_ps(t, splat(1.0 / 120.0))),
        _mm256_mul_ps(t2, splat(1.0 / 720.0)),
    );
    let p = _mm256_add_ps(low, _mm256_mul_ps(t4, high));
    let scale = _mm256_castsi256_ps(_mm256_slli_epi32::<23>(_mm256_sub_epi32(
        _mm256_set1_epi32(127),
        n,
    )));
    let below = _mm256_cmp_ps::<_CMP_LT_OQ>(x, splat(87.0));
    _mm256_and_ps(_mm256_mul_ps(p, scale), below)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_neg_lanes_equal_the_scalar_bit_for_bit() {
        if !std::is_x86_feature_detected!("avx2") {
            return;
        }
        // SAFETY: AVX2 is present (checked above).
        unsafe { check_exp() }
    }

    #[target_feature(enable = "avx2")]
    fn check_exp() {
        let special = [0.0, 1e-9, 0.01, 86.99, 87.0, 90.0, f32::INFINITY, f32::NAN];
        let got = lanes(exp_neg(load(&special)));
        for (x, g) in special.iter().zip(got) {
            assert_eq!(g.to_bits(), crate::fast_exp::exp_neg(*x).to_bits(), "{x}");
        }
        for i in 0..200_000 {
            let x: [f32; 8] = std::array::from_fn(|l| (i * 8 + l) as f32 * 5.1e-5);
            let got = lanes(exp_neg(load(&x)));
            for l in 0..8 {
                let want = crate::fast_exp::exp_neg(x[l]);
                assert_eq!(got[l].to_bits(), want.to_bits(), "{}", x[l]);
            }
        }
    }

    #[test]
    fn edge_and_row_gathers_equal_lane_by_lane_gathers() {
        if !std::is_x86_feature_detected!("avx2") {
            return;
        }
        // SAFETY: AVX2 is present (checked above).
        unsafe { check_gathers() }
    }

    #[target_feature(enable = "avx2")]
    fn check_gathers() {
        let values: Vec<f32> = (0..300).map(|i| (i * 37 % 101) as f32 - 0.5).collect();
        for trial in 0..200 {
            let index: [i32; 8] = std::array::from_fn(|k| ((trial * 13 + k * 29) % 290) as i32);
            // SAFETY: every index + 9 < 300.
            let edges = unsafe { gather_edges(&values, &index, [1, 3, 0, 5]) };
            let rows = unsafe { gather_rows(&values, &index) };
            for k in 0..8 {
                let i = index[k] as usize;
                for (&(even, odd), e) in edges.iter().zip([1, 3, 0, 5]) {
                    assert_eq!(lanes(even)[k], values[i + e], "{index:?}");
                    assert_eq!(lanes(odd)[k], values[i + e + 1], "{index:?}");
                }
                for (c, row) in rows.iter().enumerate() {
                    assert_eq!(lanes(*row)[k], values[i + c], "lane {k} element {c}");
                }
            }
        }
    }
}
