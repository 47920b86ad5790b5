//! The emission–absorption integrator (docs/design.md §5, paper §4.2 made exact): six floats per
//! ray, three radiance and three transmittance channels, advanced segment by segment
//! with the exact solution for constant ε and κ over the segment.

use crate::fast_exp::{exp_neg, exp_neg4};
use crate::optics::Sample;

/// `(1 − e^{−τ})/κ` given `e = e^{−τ}`, `τ = κ Δ`: the weight of the emission over the
/// segment. Below τ = 0.01 the series `Δ (1 − τ/2 + τ²/6)` avoids the cancellation in
/// `1 − e` (its error there is below τ³/24 ≈ 4e-8 relative), and gives `Δ` at κ = 0.
/// `1/κ` is a factor rather than a divisor so that the division need not wait for the
/// exponential: the lane loops are latency bound, and this was their longest wait.
#[inline(always)]
fn emitted(e: f32, k: f32, tau: f32, dt: f32) -> f32 {
    if tau > 0.01 {
        (1.0 - e) * (1.0 / k)
    } else {
        dt * (1.0 - tau * (0.5 - tau * (1.0 / 6.0)))
    }
}

/// What one segment does to any ray, independent of the ray's state: it adds
/// `T · radiance` and multiplies `T` by `transmittance`. Renderers prepare several
/// segments at once (independent work the CPU overlaps) and apply them in order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Radiance the segment emits towards its front, per channel.
    pub radiance: [f32; 3],
    /// The segment's transmittance, per channel.
    pub transmittance: [f32; 3],
}

impl Segment {
    /// A segment that changes nothing.
    pub const NONE: Segment = Segment {
        radiance: [0.0; 3],
        transmittance: [1.0; 3],
    };

    /// Constant emission and extinction per channel over length `dt`.
    #[inline(always)]
    pub fn exact(s: &Sample, dt: f32) -> Segment {
        let k = [s.extinction[0], s.extinction[1], s.extinction[2], 0.0];
        let tau = [k[0] * dt, k[1] * dt, k[2] * dt, 0.0];
        let e = exp_neg4(tau);
        // Both branches of `emitted` for every lane, then a select: no per-channel
        // branch, and the lanes stay in one register. The unused quotient may be NaN
        // (κ = 0); it is never selected.
        let mut w = [0.0; 4];
        for l in 0..4 {
            let series = dt * (1.0 - tau[l] * (0.5 - tau[l] * (1.0 / 6.0)));
            let exact = (1.0 - e[l]) * (1.0 / k[l]);
            w[l] = if tau[l] > 0.01 { exact } else { series };
        }
        Segment {
            radiance: [
                s.emission[0] * w[0],
                s.emission[1] * w[1],
                s.emission[2] * w[2],
            ],
            transmittance: [e[0], e[1], e[2]],
        }
    }

    /// The same extinction `k` in every channel: one exponential.
    #[inline(always)]
    pub fn grey(emission: [f32; 3], k: f32, dt: f32) -> Segment {
        let tau = k * dt;
        let e = exp_neg(tau);
        let w = emitted(e, k, tau, dt);
        Segment {
            radiance: [emission[0] * w, emission[1] * w, emission[2] * w],
            transmittance: [e; 3],
        }
    }

    /// Emission only, no extinction: `ε Δ` in every channel.
    #[inline(always)]
    pub fn emission_only(v: f32, dt: f32) -> Segment {
        Segment {
            radiance: [v * dt; 3],
            transmittance: [1.0; 3],
        }
    }
}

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
    /// This state in front of `back` (sort-last compositing of partial images, each
    /// integrated from the identity over its own stretch of the ray):
    /// `L = L_f + T_f L_b`, `T = T_f T_b` per channel.
    #[inline]
    pub fn over(&self, back: &RayState) -> RayState {
        RayState {
            radiance: [0, 1, 2]
                .map(|c| self.radiance[c] + self.transmittance[c] * back.radiance[c]),
            transmittance: [0, 1, 2].map(|c| self.transmittance[c] * back.transmittance[c]),
        }
    }

    /// Cross a segment of length `dt` with constant emission and extinction:
    /// `L += T ε (1 − e^{−κ Δ}) / κ` (→ `T ε Δ` as κ → 0) and `T *= e^{−κ Δ}`.
    #[inline(always)]
    pub fn segment(&mut self, s: &Sample, dt: f32) {
        self.apply(&Segment::exact(s, dt));
    }

    /// [`segment`](Self::segment) for an extinction that is the same in every channel
    /// (colormap transfer functions): one exponential instead of three.
    #[inline(always)]
    pub fn segment_grey(&mut self, emission: [f32; 3], k: f32, dt: f32) {
        self.apply(&Segment::grey(emission, k, dt));
    }

    /// Composite a prepared segment behind what the ray has gathered.
    #[inline(always)]
    pub fn apply(&mut self, s: &Segment) {
        for c in 0..3 {
            self.radiance[c] += self.transmittance[c] * s.radiance[c];
            self.transmittance[c] *= s.transmittance[c];
        }
    }

    /// The largest transmittance over the channels (early termination tests it).
    #[inline]
    pub fn max_transmittance(&self) -> f32 {
        // Comparisons rather than `f32::max`: one instruction each (T is never NaN).
        let [a, b, c] = self.transmittance;
        let m = if a > b { a } else { b };
        if m > c { m } else { c }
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
