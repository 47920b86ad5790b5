//! One slice blended into a pixel of the frame buffer (docs/design.md §7.1): the "over"
//! operator on premultiplied colour, per channel, and the result rounded to the buffer's
//! precision, as a GPU's blend unit writes it back.

use super::{BlendRounding, SlicePrecision};
use crate::integrator::{RayState, Segment};

/// Blend the slice `s` (its premultiplied colour `c = s.radiance`, its `1 − α =
/// s.transmittance`) behind nothing and in front of what `px` holds:
/// `C ← round(c · scale + (1 − α) C)`, `T ← round((1 − α) T)`.
#[inline(always)]
pub(super) fn blend(
    px: &mut RayState,
    s: &Segment,
    scale: f32,
    precision: SlicePrecision,
    rounding: BlendRounding,
) {
    let source_in_8_bits = precision == SlicePrecision::U8 && rounding == BlendRounding::Llvmpipe;
    // Radiance and transmittance rounded together (see `SlicePrecision::round8`).
    let mut v = [0.0; 8];
    for c in 0..3 {
        let (mut src, mut keep) = (s.radiance[c] * scale, s.transmittance[c]);
        if source_in_8_bits {
            src = precision.round(src);
            keep = 1.0 - precision.round(1.0 - keep);
        }
        v[c] = src + keep * px.radiance[c];
        v[3 + c] = keep * px.transmittance[c];
    }
    precision.round8(&mut v, rounding);
    px.radiance = [v[0], v[1], v[2]];
    px.transmittance = [v[3], v[4], v[5]];
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slice(c: f32, keep: f32) -> Segment {
        Segment {
            radiance: [c; 3],
            transmittance: [keep; 3],
        }
    }

    #[test]
    fn a_blend_is_over_then_rounding() {
        let mut px = RayState::default();
        blend(
            &mut px,
            &slice(0.25, 0.5),
            2.0,
            SlicePrecision::F32,
            BlendRounding::NearestEven,
        );
        assert_eq!(px.radiance, [0.5; 3]);
        assert_eq!(px.transmittance, [0.5; 3]);
        // The next slice lies in front: it attenuates what is there and adds its own.
        blend(
            &mut px,
            &slice(0.1, 0.8),
            1.0,
            SlicePrecision::F32,
            BlendRounding::NearestEven,
        );
        assert_eq!(px.radiance, [0.1 + 0.8 * 0.5; 3]);
        assert_eq!(px.transmittance, [0.8 * 0.5; 3]);
        // An invisible slice is the identity on every value a buffer can hold.
        for p in SlicePrecision::ALL {
            let before = RayState {
                radiance: px.radiance.map(|v| p.round(v)),
                transmittance: px.transmittance.map(|v| p.round(v)),
            };
            let mut after = before;
            blend(
                &mut after,
                &Segment::NONE,
                3.0,
                p,
                BlendRounding::NearestEven,
            );
            assert_eq!(after, before, "{p:?}");
        }
    }

    #[test]
    fn f16_blends_round_to_nearest_even_and_u8_blends_clamp() {
        let ulp = 2f32.powi(-10);
        // 1 + 0.5 ulp is a tie between 1 (even) and 1 + ulp: it stays at 1, so a run of
        // such faint slices in front of a bright pixel never brightens it.
        let mut px = RayState {
            radiance: [1.0; 3],
            transmittance: [1.0; 3],
        };
        for _ in 0..10 {
            blend(
                &mut px,
                &slice(0.5 * ulp, 1.0),
                1.0,
                SlicePrecision::F16,
                BlendRounding::NearestEven,
            );
        }
        assert_eq!(px.radiance, [1.0; 3]);
        // In f32 the same slices add up.
        let mut exact = RayState {
            radiance: [1.0; 3],
            transmittance: [1.0; 3],
        };
        for _ in 0..10 {
            blend(
                &mut exact,
                &slice(0.5 * ulp, 1.0),
                1.0,
                SlicePrecision::F32,
                BlendRounding::NearestEven,
            );
        }
        assert!(exact.radiance[0] > 1.0 + 4.0 * ulp);
        // u8: a bright slice saturates at 1, and a faint one below half a step is lost.
        let mut px = RayState::default();
        blend(
            &mut px,
            &slice(3.0, 0.5),
            1.0,
            SlicePrecision::U8,
            BlendRounding::NearestEven,
        );
        assert_eq!(px.radiance, [1.0; 3]);
        assert_eq!(px.transmittance, [128.0 / 255.0; 3]);
        let mut dark = RayState::default();
        for _ in 0..100 {
            blend(
                &mut dark,
                &slice(0.4 / 255.0, 1.0),
                1.0,
                SlicePrecision::U8,
                BlendRounding::NearestEven,
            );
        }
        assert_eq!(dark.radiance, [0.0; 3]);
    }
}
