//! A random hierarchy with density and temperature fields, and the transfer functions
//! (projection, a log colormap with an invisible lower half, the physical model) that
//! the renderer tests compare loops and residencies on.

use std::sync::Arc;

use amray::camera::{Axis, Camera, Lens};
use amray::optics::physical::PhysicalTf;
use amray::optics::{ColormapTf, Opacity, Scale, TransferFunction};
use amray::testing::{analytic_hierarchy, random_desc};
use amray::{Centering, Hierarchy};

/// A random hierarchy of `centering` from `seed`, with `density` and `temperature`.
pub fn hierarchy(seed: u64, centering: Centering) -> Hierarchy {
    let mut d = random_desc(seed, 3, centering);
    d.fields = vec!["density".into(), "temperature".into()];
    analytic_hierarchy(
        d,
        vec![
            Arc::new(|x, _| 1.0 + 40.0 * (x[0] * x[0] + 0.3 * x[1]).sin().powi(4) + x[2]),
            Arc::new(|x, _| 10f64.powf(2.0 + 4.0 * x[0].fract().abs())),
        ],
    )
    .unwrap()
}

/// Projection, a log colormap whose lower half is invisible, and the physical model.
pub fn transfer_functions() -> Vec<TransferFunction> {
    vec![
        TransferFunction::Projection,
        // Zero opacity (hence zero emission) over the lower half: skipping has work.
        TransferFunction::Colormap(ColormapTf {
            colormap: "inferno".into(),
            scale: Scale::Log,
            range: None,
            opacity: Opacity::Linear {
                points: vec![[0.0, 0.0], [0.45, 0.0], [0.7, 0.4], [1.0, 1.0]],
            },
            opacity_scale: 30.0,
        }),
        TransferFunction::Physical(PhysicalTf {
            emission_scale: 2.0,
            absorption_scale: 3.0,
            ..PhysicalTf::default()
        }),
    ]
}

/// Perspective from outside, orthographic along an axis (rays parallel to two axes'
/// planes), and perspective from inside the domain (rays start in a block).
pub fn cameras(h: &Hierarchy) -> Vec<Camera> {
    let g = h.geometry();
    let inside = Camera {
        position: [0, 1, 2].map(|a| g.prob_lo[a] + 0.3 * (g.prob_hi[a] - g.prob_lo[a])),
        look_at: g.prob_hi,
        up: [0.0, 0.0, 1.0],
        lens: Lens::Perspective { fov_y: 70.0 },
    };
    vec![
        Camera::overview(g, 40.0),
        Camera::axis_view(Axis::Y, g),
        inside,
    ]
}
