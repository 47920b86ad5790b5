//! The overlay of patch boxes coloured by level (the paper's Figure 6, left), as screen
//! segments the window's painter draws over the picture. Computed here, apart from
//! egui, so that it is tested without a window; the projection is the library's
//! (`amray::image::overlay::box_edges`), the one the figures use.

use amray::Hierarchy;
use amray::camera::Camera;
use amray::image::overlay::{box_edges, level_colour};

/// At most this many patches are outlined (coarse levels first): beyond it the lines
/// hide the picture and cost more than the frame.
pub const MAX_PATCHES: usize = 20_000;

/// One outline segment: its ends in pixels of the picture (x right, y down) and its
/// level's colour.
pub type Segment = ([f64; 2], [f64; 2], [u8; 3]);

/// The outlines of `h`'s patches as `camera` sees them in a picture of `size` pixels,
/// coarse levels first, and how many patches were left out by [`MAX_PATCHES`].
pub fn patch_outlines(
    h: &Hierarchy,
    camera: &Camera,
    size: [u32; 2],
) -> amray::Result<(Vec<Segment>, usize)> {
    let frame = camera.frame(size[0], size[1])?;
    let prob_lo = h.geometry().prob_lo;
    let mut segments = Vec::new();
    let (mut drawn, mut total) = (0, 0);
    for (l, level) in h.levels().iter().enumerate() {
        let dx = level.dx();
        let colour = level_colour(l as u32);
        for p in level.patches() {
            total += 1;
            if drawn == MAX_PATCHES {
                continue;
            }
            drawn += 1;
            let at = |i: [i64; 3]| [0, 1, 2].map(|a| prob_lo[a] + i[a] as f64 * dx[a]);
            let edges = box_edges(&frame, size[0], size[1], at(p.bx.lo), at(p.bx.hi));
            segments.extend(edges.into_iter().map(|(a, b)| (a, b, colour)));
        }
    }
    Ok((segments, total - drawn))
}

#[cfg(test)]
mod tests {
    use super::*;
    use amray::camera::Axis;
    use amray::synth::{Preset, SynthOptions};

    #[test]
    fn every_patch_has_its_twelve_edges_on_an_axis_view() {
        let h = Preset::Data1.generate(&SynthOptions::default()).unwrap();
        let camera = Camera::axis_view_fitting(Axis::Z, h.geometry(), 200, 200);
        let (segments, left_out) = patch_outlines(&h, &camera, [200, 200]).unwrap();
        assert_eq!(left_out, 0);
        assert_eq!(segments.len(), 12 * h.num_patches());
        // The root level's box is the domain: along z it fills the square view.
        let root: Vec<_> = segments.iter().filter(|s| s.2 == level_colour(0)).collect();
        assert!(!root.is_empty());
        for (a, b, _) in &segments {
            for p in [a, b] {
                assert!((-1e-6..=200.0 + 1e-6).contains(&p[0]), "{p:?}");
                assert!((-1e-6..=200.0 + 1e-6).contains(&p[1]), "{p:?}");
            }
        }
        let corner = root
            .iter()
            .flat_map(|(a, b, _)| [a, b])
            .any(|p| p[0].abs() < 1e-6 && p[1].abs() < 1e-6);
        assert!(corner, "the domain's corner is the picture's");
    }

    #[test]
    fn a_bad_picture_size_is_an_error() {
        let h = Preset::Data1.generate(&SynthOptions::default()).unwrap();
        let camera = Camera::axis_view_fitting(Axis::Z, h.geometry(), 200, 200);
        assert!(patch_outlines(&h, &camera, [0, 10]).is_err());
    }
}
