//! amray: volume rendering of block-structured AMR simulation output, after Kähler,
//! Wise, Abel & Hege, *GPU-Assisted Raycasting for Cosmological Adaptive Mesh Refinement
//! Simulations* (2006).
//!
//! The pipeline (DESIGN §2): a reader ([`io::plotfile`], [`synth`]) produces a
//! [`Hierarchy`] of levels and patches whose field data are read lazily through a
//! [`FieldSource`].
//!
//! ```
//! let h = amray::synth::Preset::Data1.generate(&amray::synth::SynthOptions::default()).unwrap();
//! assert!(h.levels().len() > 1);
//! let density = h.field_index("density").unwrap();
//! let stats = h.field_stats(density).unwrap();
//! assert!(stats.min > 0.0 && stats.non_finite == 0);
//! ```
#![deny(missing_docs)]

pub mod brick;
pub mod camera;
mod error;
pub mod fast_exp;
pub mod hierarchy;
pub mod image;
pub mod integrator;
pub mod io;
pub mod optics;
pub mod partition;
pub mod render;
pub mod scene;
pub mod series;
pub mod synth;
pub mod testing;

pub use error::{Error, Result};
pub use hierarchy::{
    Centering, FieldArray, FieldSource, Geometry, Hierarchy, HierarchyDesc, IBox, Level, Patch,
};
pub use image::Image;
