//! Partial images on the wire: six `f32` a pixel (radiance R, G, B, then transmittance
//! R, G, B), row-major from the top row, so that a run of rows is a contiguous slice; and
//! their front-to-back "over", pixel by pixel.

use amray::Image;
use amray::integrator::RayState;

use crate::MpiError;

/// Floats a pixel: three radiance and three transmittance channels.
pub const FLOATS_PER_PIXEL: usize = 6;
/// Bytes a pixel on the wire.
pub const BYTES_PER_PIXEL: usize = FLOATS_PER_PIXEL * std::mem::size_of::<f32>();

/// `image` as one flat buffer.
pub fn flatten(image: &Image) -> Vec<f32> {
    let mut out = Vec::with_capacity(image.radiance().len() * FLOATS_PER_PIXEL);
    for (l, t) in image.radiance().iter().zip(image.transmittance()) {
        out.extend_from_slice(l);
        out.extend_from_slice(t);
    }
    out
}

/// The image of a flat buffer of `width * height` pixels.
pub fn unflatten(width: u32, height: u32, data: &[f32]) -> Result<Image, MpiError> {
    let n = width as usize * height as usize;
    if data.len() != n * FLOATS_PER_PIXEL {
        return Err(MpiError::ImageSize {
            expected: n,
            got: data.len() / FLOATS_PER_PIXEL,
            what: "composited image",
        });
    }
    let (mut radiance, mut transmittance) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for p in data.chunks_exact(FLOATS_PER_PIXEL) {
        radiance.push([p[0], p[1], p[2]]);
        transmittance.push([p[3], p[4], p[5]]);
    }
    Ok(Image::from_parts(width, height, radiance, transmittance))
}

/// The ray state of one pixel of a flat buffer.
fn state(p: &[f32]) -> RayState {
    RayState {
        radiance: [p[0], p[1], p[2]],
        transmittance: [p[3], p[4], p[5]],
    }
}

/// `front` over `back`, pixel by pixel, into `front`: what a ray gathers crossing the
/// front region and then the back one. Both cover the same pixels.
pub fn over_in_place(front: &mut [f32], back: &[f32]) {
    debug_assert_eq!(front.len(), back.len());
    for (f, b) in front
        .chunks_exact_mut(FLOATS_PER_PIXEL)
        .zip(back.chunks_exact(FLOATS_PER_PIXEL))
    {
        let s = state(f).over(&state(b));
        f[..3].copy_from_slice(&s.radiance);
        f[3..].copy_from_slice(&s.transmittance);
    }
}

/// `n` pixels of the identity of "over" (radiance 0, transmittance 1): what a ray that
/// crossed nothing holds.
pub fn identity(n: usize) -> Vec<f32> {
    let mut out = Vec::with_capacity(n * FLOATS_PER_PIXEL);
    for _ in 0..n {
        out.extend_from_slice(&[0.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(seed: u32) -> Image {
        let (w, h) = (5, 3);
        let n = (w * h) as usize;
        let f = |i: usize, c: usize| ((i * 7 + c * 3 + seed as usize) % 11) as f32 / 11.0;
        let l = (0..n).map(|i| [f(i, 0), f(i, 1), f(i, 2)]).collect();
        let t = (0..n).map(|i| [f(i, 3), f(i, 4), f(i, 5)]).collect();
        Image::from_parts(w, h, l, t)
    }

    #[test]
    fn flatten_round_trips() {
        let a = image(1);
        assert_eq!(unflatten(5, 3, &flatten(&a)).unwrap(), a);
        assert!(unflatten(5, 4, &flatten(&a)).is_err());
    }

    #[test]
    fn identity_composites_to_the_other_image_bit_for_bit() {
        let a = flatten(&image(2));
        let mut acc = identity(15);
        over_in_place(&mut acc, &a);
        assert_eq!(acc, a);
        let mut b = a.clone();
        over_in_place(&mut b, &identity(15));
        assert_eq!(b, a);
    }

    #[test]
    fn over_attenuates_the_back_by_the_front() {
        let mut front = vec![0.5, 0.0, 1.0, 0.5, 0.25, 0.0];
        let back = [1.0, 2.0, 3.0, 0.5, 0.5, 0.5];
        over_in_place(&mut front, &back);
        assert_eq!(front, vec![1.0, 0.5, 1.0, 0.25, 0.125, 0.0]);
    }
}
