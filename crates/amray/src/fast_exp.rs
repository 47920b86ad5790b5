//! `e^{-x}` in f32 without a libm call: the renderers take one to three per sample, and
//! glibc's `expf` (a call, with its range checks) was the largest single cost of the
//! inner loop. Accurate to a few f32 ulps (relative error < 5e-7, tested), exactly 1 at
//! 0, and exactly 0 beyond the point where the true value underflows f32's normal range.

/// `e^{-x}` for `x ≥ 0`, `+∞` included. Callers pass optical depths, which are never
/// negative or NaN.
#[inline(always)]
pub fn exp_neg(x: f32) -> f32 {
    // e^{-x} = 2^{-n} e^{-r} with n = round(x / ln 2) and r = x - n ln 2 in
    // [-ln2/2, ln2/2]; ln 2 in two parts (Cody–Waite) keeps r exact enough in f32.
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    let x = if x < 87.0 { x } else { 87.0 };
    let n = (x * std::f32::consts::LOG2_E + 0.5) as i32;
    let r = (x - n as f32 * LN2_HI) - n as f32 * LN2_LO;
    let t = -r;
    // e^t by its Taylor series (degree 6: error below 3e-8 on [-ln2/2, ln2/2]), in
    // Estrin's scheme: three independent pairs joined by powers of t, so the chain of
    // dependent operations is half Horner's (the renderers' loops are latency bound).
    let t2 = t * t;
    let t4 = t2 * t2;
    let low = (1.0 + t) + t2 * (0.5 + t * (1.0 / 6.0));
    let high = (1.0 / 24.0 + t * (1.0 / 120.0)) + t2 * (1.0 / 720.0);
    let p = low + t4 * high;
    let scale = f32::from_bits(((127 - n) as u32) << 23);
    // Beyond 87 the true value is below f32's normal range: flush it to zero so long
    // opaque paths end at exactly zero transmittance.
    if x < 87.0 { p * scale } else { 0.0 }
}

/// [`exp_neg`] of four values at once (the per-channel extinction of the physical model
/// needs three per sample; the fourth lane pads to a SIMD width).
#[inline(always)]
pub fn exp_neg4(x: [f32; 4]) -> [f32; 4] {
    // Written out: `array::map` is not reliably inlined in the renderers' hot loop.
    [exp_neg(x[0]), exp_neg(x[1]), exp_neg(x[2]), exp_neg(x[3])]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_lanes_equal_one_at_a_time() {
        for i in 0..100_000 {
            let x = [0, 1, 2, 3].map(|l| (i * 4 + l) as f32 * 2.3e-4);
            assert_eq!(exp_neg4(x), x.map(exp_neg));
        }
        assert_eq!(
            exp_neg4([0.0, 90.0, f32::INFINITY, 1.0])[..3],
            [1.0, 0.0, 0.0]
        );
    }

    #[test]
    fn matches_libm_to_a_few_ulps() {
        assert_eq!(exp_neg(0.0), 1.0);
        assert_eq!(exp_neg(100.0), 0.0);
        assert_eq!(exp_neg(f32::INFINITY), 0.0);
        let mut worst = 0.0f64;
        for i in 0..2_000_000 {
            let x = i as f32 * 4.3e-5;
            let want = (-(x as f64)).exp();
            let got = exp_neg(x) as f64;
            worst = worst.max((got - want).abs() / want);
        }
        assert!(worst < 5e-7, "worst relative error {worst:e}");
        for x in [1e-8f32, 1e-4, 0.5, 1.0, 10.0, 50.0, 86.9] {
            let want = (-(x as f64)).exp();
            assert!(((exp_neg(x) as f64) - want).abs() / want < 5e-7, "{x}");
        }
    }
}
