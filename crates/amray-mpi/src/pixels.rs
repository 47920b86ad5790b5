//! Partial images as compositing holds them: per pixel three radiance and three
//! transmittance channels, in two arrays as `amray::Image` keeps them, so that an
//! image's arrays go to MPI as they are (`as_flattened`, no copy); and their
//! front-to-back "over", pixel by pixel (`RayState::over`).

use amray::integrator::RayState;

/// Bytes a pixel on the wire: three radiance and three transmittance `f32`.
pub const BYTES_PER_PIXEL: usize = 6 * std::mem::size_of::<f32>();

/// The ray states of a run of pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct States {
    /// Radiance per pixel.
    pub radiance: Vec<[f32; 3]>,
    /// Transmittance per pixel.
    pub transmittance: Vec<[f32; 3]>,
}

impl States {
    /// `n` pixels of the identity of "over" (radiance 0, transmittance 1): what a ray
    /// that crossed nothing holds.
    pub fn identity(n: usize) -> States {
        States {
            radiance: vec![[0.0; 3]; n],
            transmittance: vec![[1.0; 3]; n],
        }
    }

    /// `self` over the pixels `(radiance, transmittance)` behind it, into `self`: what a
    /// ray gathers crossing the front and then the back. Both cover the same pixels.
    pub fn over(&mut self, radiance: &[[f32; 3]], transmittance: &[[f32; 3]]) {
        debug_assert_eq!(self.radiance.len(), radiance.len());
        let front = self.radiance.iter_mut().zip(self.transmittance.iter_mut());
        for ((l, t), (bl, bt)) in front.zip(radiance.iter().zip(transmittance)) {
            let s = RayState {
                radiance: *l,
                transmittance: *t,
            }
            .over(&RayState {
                radiance: *bl,
                transmittance: *bt,
            });
            (*l, *t) = (s.radiance, s.transmittance);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn states(seed: usize, n: usize) -> States {
        let f = |i: usize, c: usize| ((i * 7 + c * 3 + seed) % 11) as f32 / 11.0;
        States {
            radiance: (0..n).map(|i| [f(i, 0), f(i, 1), f(i, 2)]).collect(),
            transmittance: (0..n).map(|i| [f(i, 3), f(i, 4), f(i, 5)]).collect(),
        }
    }

    #[test]
    fn the_identity_composites_to_the_other_pixels_bit_for_bit() {
        let a = states(2, 15);
        let mut acc = States::identity(15);
        acc.over(&a.radiance, &a.transmittance);
        assert_eq!(acc, a);
        let mut b = a.clone();
        let id = States::identity(15);
        b.over(&id.radiance, &id.transmittance);
        assert_eq!(b, a);
    }

    #[test]
    fn over_attenuates_the_back_by_the_front() {
        let mut front = States {
            radiance: vec![[0.5, 0.0, 1.0]],
            transmittance: vec![[0.5, 0.25, 0.0]],
        };
        front.over(&[[1.0, 2.0, 3.0]], &[[0.5; 3]]);
        assert_eq!(front.radiance, vec![[1.0, 0.5, 1.0]]);
        assert_eq!(front.transmittance, vec![[0.25, 0.125, 0.0]]);
    }
}
