//! The view `amray bench` measures (issue 3's speed targets): the overview camera and
//! its two transfer functions, shared by the CLI and the profiling example so that both
//! measure the same frames.

use crate::Geometry;
use crate::camera::Camera;
use crate::optics::physical::PhysicalTf;
use crate::optics::{ColormapTf, Opacity, Scale, TransferFunction};

/// A perspective view of the whole domain (40° vertical field of view).
pub fn camera(geometry: &Geometry) -> Camera {
    Camera::overview(geometry, 40.0)
}

/// Log density through inferno, with a partial opacity everywhere (thin gas faint, dense
/// gas opaque), so that every ray samples the whole domain unless it is absorbed: this
/// measures the sampling loop, not skipping.
pub fn colormap_tf() -> TransferFunction {
    TransferFunction::Colormap(ColormapTf {
        colormap: "inferno".into(),
        scale: Scale::Log,
        range: None,
        opacity: Opacity::Linear {
            points: vec![[0.0, 0.02], [0.5, 0.1], [1.0, 1.0]],
        },
        opacity_scale: 4.0,
    })
}

/// The physical model for the speed comparison: the default filters and table, with
/// absorption strong enough that dense gas is opaque, as in the demo.
pub fn physical_tf() -> TransferFunction {
    TransferFunction::Physical(PhysicalTf {
        emission_scale: 1.0,
        absorption_scale: 2.0e4,
        ..PhysicalTf::default()
    })
}
