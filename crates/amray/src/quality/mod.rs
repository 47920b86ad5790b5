//! Image quality (issue 15 §2): error metrics against a reference ([`Reference`]: RMSE
//! and PSNR, linear and 8-bit, whole image or inside a [`Mask`]), the level-boundary
//! mask ([`level_boundary_mask`]) and the measurement front ends run ([`measure`]),
//! against the converged reference of `render::reference`.

mod mask;
mod measure;
mod metrics;

pub use mask::{Mask, level_boundary_mask};
pub use measure::{
    Measurement, QualityReport, QualitySpec, Row, TfImages, TfQuality, figure6_tf, measure,
};
pub use metrics::{Metrics, Reference, Score, peak, psnr};
