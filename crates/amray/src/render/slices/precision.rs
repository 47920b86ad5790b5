//! The precision of the slice renderer's frame buffer: what every blend is rounded to
//! (docs/design.md §7.1).

use std::str::FromStr;

use half::slice::HalfFloatSliceExt;
use serde::{Deserialize, Serialize};

/// The frame buffer's channel format. Every blend's result is rounded to it, as a GPU's
/// blend unit writes it back.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SlicePrecision {
    /// 32-bit float (`Rgba32Float`): no rounding beyond f32's.
    F32,
    /// IEEE half (`Rgba16Float`), round to nearest even: the backend's default.
    #[default]
    F16,
    /// 8-bit unsigned normalised (`Rgba8Unorm`), the 2006 default: values clamped to
    /// [0, 1] and rounded to the nearest 1/255.
    U8,
}

/// How the blend unit rounds (docs/design.md §7.1). The definition, and what a
/// GPU following IEEE rounding does, is [`BlendRounding::NearestEven`]; Mesa's llvmpipe
/// (lavapipe, the software Vulkan the tests run on) was measured to blend otherwise, and
/// [`BlendRounding::Llvmpipe`] models it so that the CPU can reproduce that device's
/// images to a tight bound. Not part of a scene: it names a device, not a look.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BlendRounding {
    /// Source and destination at full precision; the result rounded to nearest, ties to
    /// even.
    #[default]
    NearestEven,
    /// llvmpipe's: an `f16` result rounded toward zero; for `u8` the source colour and
    /// opacity are first converted to 8 bits (nearest), then blended and rounded to
    /// nearest (fixed-point targets may blend at the target's precision, Vulkan §27.1).
    Llvmpipe,
}

impl SlicePrecision {
    /// Every precision, finest first.
    pub const ALL: [SlicePrecision; 3] =
        [SlicePrecision::F32, SlicePrecision::F16, SlicePrecision::U8];

    /// The name front ends and scene files use (`f32`, `f16`, `u8`).
    pub fn name(self) -> &'static str {
        match self {
            SlicePrecision::F32 => "f32",
            SlicePrecision::F16 => "f16",
            SlicePrecision::U8 => "u8",
        }
    }

    /// Whether this is the default (scene files leave it out then).
    pub fn is_default(&self) -> bool {
        *self == SlicePrecision::default()
    }

    /// `v` as this format stores it, back in f32: unchanged for `f32`; the nearest IEEE
    /// half, ties to even (overflowing to infinity, as a half target does), for `f16`;
    /// clamped to [0, 1] (NaN to 0) and rounded to the nearest multiple of 1/255, ties
    /// to even, for `u8`.
    #[inline(always)]
    pub fn round(self, v: f32) -> f32 {
        match self {
            SlicePrecision::F32 => v,
            SlicePrecision::F16 => half::f16::from_f32(v).to_f32(),
            SlicePrecision::U8 => {
                let v = if v > 0.0 { v.min(1.0) } else { 0.0 };
                // Adding and taking away 2^23 rounds a value in [0, 2^23) to an integer,
                // to nearest even (f32's own rounding): `round_ties_even` is a libm call
                // on baseline x86-64, which has no rounding instruction.
                const SHIFT: f32 = 8_388_608.0;
                ((v * 255.0 + SHIFT) - SHIFT) / 255.0
            }
        }
    }

    /// [`round`](Self::round) of eight values at once: for `f16`, one conversion there
    /// and back for all of them (a blend rounds six), rather than a call each way per
    /// value (a frame's f16 rounding took 30% of its time one value at a time).
    #[inline(always)]
    pub fn round8(self, v: &mut [f32; 8], rounding: BlendRounding) {
        match self {
            SlicePrecision::F16 if rounding == BlendRounding::Llvmpipe => {
                *v = v.map(f16_toward_zero);
            }
            SlicePrecision::F16 => {
                let mut h = [half::f16::ZERO; 8];
                h.convert_from_f32_slice(v);
                h.convert_to_f32_slice(v);
            }
            _ => *v = v.map(|x| self.round(x)),
        }
    }
}

/// `v` as the IEEE half nearest it toward zero, back in f32 (a finite value beyond the
/// largest half gives the largest half, as truncation does; NaN stays NaN).
#[inline(always)]
fn f16_toward_zero(v: f32) -> f32 {
    let h = half::f16::from_f32(v);
    if h.to_f32().abs() > v.abs() {
        // Rounded away from zero (or to infinity): one step back toward zero; halves are
        // sign and magnitude, so the magnitude's bits go down by one.
        half::f16::from_bits(h.to_bits() - 1).to_f32()
    } else {
        h.to_f32()
    }
}

impl FromStr for SlicePrecision {
    type Err = crate::Error;

    fn from_str(s: &str) -> crate::Result<SlicePrecision> {
        SlicePrecision::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| crate::Error::UnknownName {
                kind: "slice precision",
                name: s.to_string(),
                choices: SlicePrecision::ALL
                    .iter()
                    .map(|p| p.name().to_string())
                    .collect(),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_unknown_ones_list_the_choices() {
        for p in SlicePrecision::ALL {
            assert_eq!(p.name().parse::<SlicePrecision>().unwrap(), p);
        }
        let e = "f64".parse::<SlicePrecision>().unwrap_err().to_string();
        assert!(e.contains("f32, f16, u8"), "{e}");
    }

    #[test]
    fn f16_rounds_to_nearest_even() {
        let f16 = SlicePrecision::F16;
        // Halves have 10 fraction bits: around 1 they are 2^-10 apart.
        let ulp = 2f32.powi(-10);
        assert_eq!(f16.round(1.0), 1.0);
        // A tie between 1 (even) and 1 + ulp (odd) goes to 1; between 1 + ulp and
        // 1 + 2 ulp (even) it goes up.
        assert_eq!(f16.round(1.0 + 0.5 * ulp), 1.0);
        assert_eq!(f16.round(1.0 + 1.5 * ulp), 1.0 + 2.0 * ulp);
        // Off the tie: the nearest.
        assert_eq!(f16.round(1.0 + 0.51 * ulp), 1.0 + ulp);
        assert_eq!(f16.round(1.0 + 0.49 * ulp), 1.0);
        assert_eq!(f16.round(65504.0), 65504.0);
        assert_eq!(f16.round(1e6), f32::INFINITY);
        // Subnormal halves exist: the smallest is 2^-24.
        assert_eq!(f16.round(2f32.powi(-24)), 2f32.powi(-24));
        assert_eq!(f16.round(0.4 * 2f32.powi(-24)), 0.0);
    }

    #[test]
    fn eight_at_once_round_as_one_at_a_time() {
        let mut rng = crate::testing::SplitMix::new(5);
        for p in SlicePrecision::ALL {
            for _ in 0..2000 {
                let scale = [1e-9, 1e-5, 1.0, 1e3, 1e6][rng.range(0, 5) as usize];
                let mut v = [0.0f32; 8];
                for x in &mut v {
                    *x = ((rng.unit() - 0.2) * scale) as f32;
                }
                v[7] = f32::from_bits(v[6].to_bits() | 0x1000); // near an f16 tie
                let want = v.map(|x| p.round(x));
                p.round8(&mut v, BlendRounding::NearestEven);
                assert_eq!(v.map(f32::to_bits), want.map(f32::to_bits), "{p:?}");
            }
        }
    }

    #[test]
    fn llvmpipe_f16_rounds_toward_zero() {
        let ulp = 2f32.powi(-10);
        let f = |v: f32| {
            let mut x = [v; 8];
            SlicePrecision::F16.round8(&mut x, BlendRounding::Llvmpipe);
            x[0]
        };
        // Toward zero on both sides, where nearest would round up.
        assert_eq!(f(1.0 + 0.9 * ulp), 1.0);
        assert_eq!(f(-(1.0 + 0.9 * ulp)), -1.0);
        assert_eq!(f(1.0 + ulp), 1.0 + ulp);
        // Beyond the largest half: the largest half, not infinity.
        assert_eq!(f(1e6), 65504.0);
        // Subnormals too: 1.9 × the smallest goes to 1 ×.
        assert_eq!(f(1.9 * 2f32.powi(-24)), 2f32.powi(-24));
        assert!(f(f32::NAN).is_nan());
        // Never larger in magnitude than the input, and within one half ulp of it.
        let mut rng = crate::testing::SplitMix::new(9);
        for _ in 0..2000 {
            let v = ((rng.unit() - 0.5) * 100.0) as f32;
            let (t, n) = (f(v), SlicePrecision::F16.round(v));
            assert!(
                t.abs() <= v.abs() && (t - n).abs() <= n.abs() * 2.0 * ulp,
                "{v}: {t} {n}"
            );
        }
    }

    #[test]
    fn u8_clamps_and_rounds_to_the_nearest_step() {
        let u8 = SlicePrecision::U8;
        assert_eq!(u8.round(-0.3), 0.0);
        assert_eq!(u8.round(f32::NAN), 0.0);
        assert_eq!(u8.round(1.7), 1.0);
        assert_eq!(u8.round(f32::INFINITY), 1.0);
        assert_eq!(u8.round(100.4 / 255.0), 100.0 / 255.0);
        assert_eq!(u8.round(100.6 / 255.0), 101.0 / 255.0);
        // The same as `round_ties_even`, ties included.
        for i in 0..=(4 * 255 * 8) {
            let v = i as f32 / (4.0 * 255.0 * 8.0);
            assert_eq!(u8.round(v), (v * 255.0).round_ties_even() / 255.0, "{v}");
        }
        assert_eq!(u8.round(0.5 / 255.0), 0.0);
        assert_eq!(u8.round(1.5 / 255.0), 2.0 / 255.0);
        // Every stored value is a fixed point.
        for q in 0..=255u8 {
            let v = f32::from(q) / 255.0;
            assert_eq!(u8.round(v), v, "{q}");
        }
        assert_eq!(SlicePrecision::F32.round(0.123_456_7), 0.123_456_7);
    }
}
