//! How brick samples are stored on the GPU: [`BrickFormat`] (f32, or f16 quantised per
//! brick), the packing into the 32-bit words of the brick storage buffers, and the
//! host-side copy of the shader's decoding (so that the f16 error bound can be checked
//! on every sample without a GPU).
//!
//! # f16 bricks and their error bound
//!
//! Field values in physical units do not fit f16 (largest 65504, smallest normal 6.1e-5):
//! a density of 1e-24 g/cm³ underflows to zero and a temperature of 1e8 K overflows.
//! So f16 bricks do not store the value but its position in the brick's own range, in
//! the value space the transfer function samples (linear, or log10 for log-scaled
//! colormaps and for the physical model's temperature — the bricks the CPU renderer
//! samples, [`amray::render::CpuRenderer::bricks`]):
//!
//! ```text
//! lo = min_b,  S = max_b − lo  (finite samples of brick b),  scale = f32(S)  (1 if S = 0)
//! stored:   h = f16(q),  q = (v − lo) / scale ∈ [0, 1]   (rounded to nearest, from f64)
//! decoded:  v̂ = lo + h · scale                            (f32, in the shader)
//! ```
//!
//! Per brick the words are `lo`, `scale` (f32 bits), then the halves packed two per
//! `u32` (sample `2k` in the low half), read with WGSL's core `unpack2x16float`, so no
//! `shader-f16` feature is needed. The shader interpolates the halves and decodes once:
//! the decoding is affine and trilinear weights sum to one.
//!
//! **The bound.** f16 has 11 significant bits: on `[0, 1]` rounding moves `q` by at most
//! half an ulp of `[0.5, 1)`, `2^-12` (less below 0.5, and 0 at the brick's minimum and
//! maximum, which are exact). Decoding adds f32 roundings of `h · scale` and of the sum.
//! Every decoded sample therefore satisfies
//!
//! ```text
//! |v̂ − v| ≤ 2^-12 · (1 + 2^-10) · S  +  2^-23 · max(|lo|, |lo + S|)        (F16_BOUND)
//! ```
//!
//! that is, 2.44e-4 of the brick's range, plus f32 rounding of the values themselves.
//! Constant bricks are exact, so constant fields keep no seams. A reconstructed sample
//! (nearest, or trilinear: a convex combination of eight) obeys the same bound plus the
//! f32 rounding of the interpolation. NaN samples stay NaN, infinities stay infinite.
//! The test `f16_decoding_stays_within_its_bound` checks it on every sample of data1
//! and data2 in every value space the renderer uploads, and that it is tight (the worst
//! sample uses more than half of it).
//!
//! In images the value error becomes an emission/extinction error through the transfer
//! function: `2^-12` of a brick's range, times the transfer function's slope over the
//! table (a steep opacity ramp maps a small value change to a larger one), summed
//! along the ray, relative to what the ray collects. On data1 and data2 the images'
//! worst per-pixel error is 2.4e-4 of their maximum (about `2^-12`: those factors are
//! near one); images are held to 2e-3, twice the f32 tolerance
//! (`F16_TOLERANCE` in `tests/gpu_matches_cpu.rs`, which gives the reasoning).

/// Storage of brick samples on the GPU.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BrickFormat {
    /// 32-bit floats, the CPU renderer's samples bit for bit (images agree to 1e-3 of
    /// their maximum).
    #[default]
    F32,
    /// 16-bit floats of each sample's position in its brick's range: half the memory,
    /// each sample within [`BrickFormat::sample_bound`] of its f32 value.
    F16,
}

impl BrickFormat {
    /// The name used on the command line and in reports: "f32" or "f16".
    pub fn name(self) -> &'static str {
        match self {
            BrickFormat::F32 => "f32",
            BrickFormat::F16 => "f16",
        }
    }

    /// Parse "f32" or "f16".
    pub fn from_name(name: &str) -> Option<BrickFormat> {
        match name {
            "f32" => Some(BrickFormat::F32),
            "f16" => Some(BrickFormat::F16),
            _ => None,
        }
    }

    /// Words (u32) one brick of `samples` samples occupies.
    pub fn words(self, samples: u64) -> u64 {
        match self {
            BrickFormat::F32 => samples,
            BrickFormat::F16 => HEADER_WORDS + samples.div_ceil(2),
        }
    }

    /// What the shader reads for `values`, one brick's samples: the values themselves for
    /// f32, the decoded halves for f16 (computed as the shader computes them).
    pub fn round_trip(self, values: &[f32]) -> Vec<f32> {
        match self {
            BrickFormat::F32 => values.to_vec(),
            BrickFormat::F16 => {
                let q = Quantiser::new(values);
                values
                    .iter()
                    .map(|&v| q.decode(half::f16::from_bits(q.encode(v)).to_f32()))
                    .collect()
            }
        }
    }

    /// The largest `|decoded − stored|` allowed for a sample of a brick whose finite
    /// samples span `[lo, hi]` ([`BrickFormat::F16`]'s bound; 0 for f32).
    pub fn sample_bound(self, lo: f32, hi: f32) -> f64 {
        match self {
            BrickFormat::F32 => 0.0,
            BrickFormat::F16 => {
                let span = hi as f64 - lo as f64;
                let m = (lo as f64).abs().max((hi as f64).abs());
                2f64.powi(-12) * (1.0 + 2f64.powi(-10)) * span + 2f64.powi(-23) * m
            }
        }
    }

    /// Append the words of one brick of `values` to `out`.
    pub(crate) fn encode(self, values: &[f32], out: &mut Vec<u32>) {
        match self {
            BrickFormat::F32 => out.extend(values.iter().map(|v| v.to_bits())),
            BrickFormat::F16 => {
                let q = Quantiser::new(values);
                out.extend([q.lo.to_bits(), q.scale.to_bits()]);
                for pair in values.chunks(2) {
                    let low = q.encode(pair[0]) as u32;
                    let high = pair.get(1).map_or(0, |&v| q.encode(v)) as u32;
                    out.push(low | high << 16);
                }
            }
        }
    }
}

/// Words before an f16 brick's samples: `lo` and `scale`.
const HEADER_WORDS: u64 = 2;

/// One brick's f16 mapping.
struct Quantiser {
    lo: f32,
    scale: f32,
}

impl Quantiser {
    fn new(values: &[f32]) -> Quantiser {
        let (lo, hi) = values
            .iter()
            .filter(|v| v.is_finite())
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        if lo > hi {
            // No finite sample: every half is NaN or ±inf, and decodes to it with lo 0.
            return Quantiser {
                lo: 0.0,
                scale: 1.0,
            };
        }
        // The span of two finite f32 is exact in f64; its f32 rounding may overflow for
        // spans beyond f32::MAX, where the largest finite scale keeps q within [0, 2]
        // (f16 still holds it, with the same relative rounding).
        let span = hi as f64 - lo as f64;
        let scale = if span == 0.0 {
            // Every finite sample encodes as 0 and decodes to lo exactly; a scale of 1
            // keeps infinities infinite (0 · inf would be NaN).
            1.0
        } else {
            (span as f32).min(f32::MAX)
        };
        Quantiser { lo, scale }
    }

    /// The f16 bits of `v`, rounded to nearest from the exact f64 quotient (one rounding,
    /// not two through f32).
    fn encode(&self, v: f32) -> u16 {
        let q = (v as f64 - self.lo as f64) / self.scale as f64;
        half::f16::from_f64(q).to_bits()
    }

    /// The shader's decoding: `lo + h · scale` in f32.
    fn decode(&self, h: f32) -> f32 {
        self.lo + h * self.scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f16_packs_two_halves_per_word_low_first() {
        let values = [0.0f32, 1.0, 0.5];
        let mut out = Vec::new();
        BrickFormat::F16.encode(&values, &mut out);
        assert_eq!(out.len() as u64, BrickFormat::F16.words(3));
        assert_eq!(f32::from_bits(out[0]), 0.0);
        assert_eq!(f32::from_bits(out[1]), 1.0);
        assert_eq!(out[2] & 0xffff, half::f16::from_f32(0.0).to_bits() as u32);
        assert_eq!(out[2] >> 16, half::f16::from_f32(1.0).to_bits() as u32);
        assert_eq!(out[3], half::f16::from_f32(0.5).to_bits() as u32);
    }

    #[test]
    fn f16_keeps_physical_magnitudes_and_special_values() {
        // Density in g/cm³ and temperature in K: f16 alone would flush or overflow these.
        let density = [1e-27f32, 3e-25, 1e-24, 2e-22];
        let temperature = [10.0f32, 1e4, 1e8];
        for values in [&density[..], &temperature[..]] {
            let lo = values.iter().copied().fold(f32::INFINITY, f32::min);
            let hi = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            let bound = BrickFormat::F16.sample_bound(lo, hi);
            for (v, d) in values.iter().zip(BrickFormat::F16.round_trip(values)) {
                assert!(
                    ((d - v) as f64).abs() <= bound,
                    "{v} -> {d} (bound {bound})"
                );
            }
        }
        let constant = BrickFormat::F16.round_trip(&[1e-24; 5]);
        assert!(constant.iter().all(|&v| v == 1e-24), "{constant:?}");
        let special = BrickFormat::F16.round_trip(&[f32::NAN, 2.0, f32::INFINITY, 3.0]);
        assert!(special[0].is_nan());
        assert_eq!(special[1], 2.0);
        assert_eq!(special[2], f32::INFINITY);
        assert_eq!(special[3], 3.0);
        let all_nan = BrickFormat::F16.round_trip(&[f32::NAN; 2]);
        assert!(all_nan.iter().all(|v| v.is_nan()));
    }

    #[test]
    fn f32_is_exact_and_names_round_trip() {
        let v = [1e-24f32, -3.5, 7e30];
        assert_eq!(BrickFormat::F32.round_trip(&v), v);
        assert_eq!(BrickFormat::F32.words(7), 7);
        assert_eq!(BrickFormat::F16.words(7), 2 + 4);
        for f in [BrickFormat::F32, BrickFormat::F16] {
            assert_eq!(BrickFormat::from_name(f.name()), Some(f));
        }
        assert_eq!(BrickFormat::from_name("f64"), None);
    }
}
