//! The emission–absorption integrator (DESIGN §5, paper §4.2 made exact): six floats per
//! ray, three radiance and three transmittance channels, advanced segment by segment
//! with the exact solution for constant ε and κ over the segment.

use crate::optics::Sample;

/// Radiance gathered so far and transmittance left, per channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayState {
    /// Radiance L per channel.
    pub radiance: [f32; 3],
    /// Transmittance T per channel.
    pub transmittance: [f32; 3],
}

impl Default for RayState {
    fn default() -> RayState {
        RayState {
            radiance: [0.0; 3],
            transmittance: [1.0; 3],
        }
    }
}

impl RayState {
    /// Cross a segment of length `dt` with constant emission and extinction:
    /// `L += T ε (1 − e^{−κ Δ}) / κ` (→ `T ε Δ` as κ → 0) and `T *= e^{−κ Δ}`.
    #[inline(always)]
    pub fn segment(&mut self, s: &Sample, dt: f32) {
        for c in 0..3 {
            let k = s.extinction[c];
            let tau = k * dt;
            // exp_m1 keeps (1 − e^{−τ})/κ accurate for tiny τ; κ = 0 is pure emission.
            let w = if k > 0.0 { -(-tau).exp_m1() / k } else { dt };
            self.radiance[c] += self.transmittance[c] * s.emission[c] * w;
            self.transmittance[c] *= (-tau).exp();
        }
    }

    /// [`segment`](Self::segment) for an extinction that is the same in every channel
    /// (colormap transfer functions): one exponential instead of six.
    #[inline(always)]
    pub fn segment_grey(&mut self, emission: [f32; 3], k: f32, dt: f32) {
        let tau = k * dt;
        let e = (-tau).exp();
        // (1 − e^{−τ})/κ; below τ = 0.01 the series avoids cancellation in 1 − e.
        let w = if tau > 0.01 {
            (1.0 - e) / k
        } else {
            dt * (1.0 - tau * (0.5 - tau / 6.0))
        };
        for ((l, t), eps) in self
            .radiance
            .iter_mut()
            .zip(&mut self.transmittance)
            .zip(emission)
        {
            *l += *t * eps * w;
            *t *= e;
        }
    }

    /// The largest transmittance over the channels (early termination tests it).
    #[inline]
    pub fn max_transmittance(&self) -> f32 {
        self.transmittance[0]
            .max(self.transmittance[1])
            .max(self.transmittance[2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitting_a_segment_changes_nothing() {
        let s = Sample {
            emission: [1.0, 2.0, 0.5],
            extinction: [0.3, 0.0, 4.0],
        };
        let mut one = RayState::default();
        one.segment(&s, 1.0);
        let mut many = RayState::default();
        for _ in 0..10 {
            many.segment(&s, 0.1);
        }
        for c in 0..3 {
            assert!((one.radiance[c] - many.radiance[c]).abs() < 1e-5);
            assert!((one.transmittance[c] - many.transmittance[c]).abs() < 1e-6);
        }
        assert!((one.transmittance[0] - (-0.3f32).exp()).abs() < 1e-7);
        for k in [0.0, 1e-4, 0.009, 0.011, 0.3, 40.0] {
            let s = Sample {
                emission: [1.0, 0.5, 2.0],
                extinction: [k; 3],
            };
            let (mut a, mut b) = (RayState::default(), RayState::default());
            a.segment(&s, 0.7);
            b.segment_grey(s.emission, k, 0.7);
            for c in 0..3 {
                assert!(
                    (a.radiance[c] - b.radiance[c]).abs() <= 1e-6 * a.radiance[c].abs().max(1.0),
                    "k {k}"
                );
                assert!(
                    (a.transmittance[c] - b.transmittance[c]).abs() <= 1e-7,
                    "k {k}"
                );
            }
        }
        assert_eq!(one.radiance[1], 2.0);
        // An opaque slab shows ε/κ.
        assert!((one.radiance[2] - 0.5 / 4.0 * (1.0 - (-4.0f32).exp())).abs() < 1e-6);
    }
}
