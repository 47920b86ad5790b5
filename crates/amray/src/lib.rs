//! amray: volume rendering of block-structured AMR simulation output, after Kähler,
//! Wise, Abel & Hege, *GPU-Assisted Raycasting for Cosmological Adaptive Mesh Refinement
//! Simulations* (2006). This crate is the library every front end (the `amray` CLI, the
//! GPU renderer in `amray-gpu`, the viewer and Python module to come) calls; it has no
//! GPU or GUI dependency.
//!
//! The pipeline (docs/design.md §2), with the types a front end meets:
//! - a [`DataSource`] (a path, or a synthetic preset) opens into an [`io::Dataset`]: a
//!   [`Hierarchy`] of levels and patches whose field data are read lazily, plus what the
//!   reader found (format, notes, redshift, cosmology);
//! - a [`Scene`] says what to draw: field, image size, [`Camera`] and [`Lens`],
//!   [`TransferFunction`], [`RenderOptions`] and [`ToneMap`]; [`Scene::for_dataset`]
//!   gives the defaults, [`Scene::check`] refuses invalid values and names them through a
//!   [`Provenance`] (the flag, or the scene file and key);
//! - a [`CpuRenderer`] (kD-tree of disjoint blocks and per-field bricks, kept across
//!   frames) compiles the transfer function into [`Optics`] and renders an [`Image`] of
//!   linear radiance and transmittance, written as PNG, EXR or NPY by
//!   [`image::write_image`];
//! - [`series`] renders several outputs alike (time order, one fixed range), and
//!   [`CameraPath`] moves the camera over a movie's frames.
//!
//! From a synthetic preset to a PNG:
//!
//! ```
//! use amray::{CpuRenderer, DataSource, Provenance, Scene};
//!
//! let data = DataSource::synth("data1", None);
//! let h = data.open()?.hierarchy;
//! let mut scene = Scene::for_dataset(&h, data);
//! scene.image.width = 64;
//! scene.image.height = 48;
//! scene.check(&Provenance::defaults())?;
//!
//! let renderer = CpuRenderer::new(&h, &scene.field)?;
//! let optics = renderer.optics(&scene.transfer_function)?;
//! let (image, stats) = renderer.render(
//!     &scene.camera,
//!     scene.image.width,
//!     scene.image.height,
//!     &optics,
//!     &scene.render,
//! )?;
//! assert!(stats.samples > 0 && image.width() == 64);
//!
//! let dir = tempfile::tempdir().unwrap();
//! amray::image::write_image(&dir.path().join("data1.png"), &image, &scene.tone_map)?;
//! # Ok::<(), amray::Error>(())
//! ```
//!
//! Opening an AMReX plotfile (here one written from a preset) and rendering a yt-like
//! projection along z:
//!
//! ```
//! use amray::camera::Axis;
//! use amray::io::plotfile::{self, Precision};
//! use amray::{CpuRenderer, DataSource, Provenance, Scene, TransferFunction};
//!
//! let dir = tempfile::tempdir().unwrap();
//! let path = dir.path().join("plt00000");
//! let generated = DataSource::synth("data1", None).open()?.hierarchy;
//! plotfile::write(&generated, &path, Precision::F32)?;
//!
//! let data = DataSource::path(&path);
//! let ds = data.open()?;
//! assert_eq!(ds.format_name(), "AMReX plotfile");
//! let mut scene = Scene::for_dataset(&ds.hierarchy, data);
//! scene.transfer_function = TransferFunction::Projection;
//! scene.set_axis_view(Axis::Z, ds.hierarchy.geometry(), 32, None);
//! scene.check(&Provenance::defaults())?;
//! let renderer = CpuRenderer::new(&ds.hierarchy, &scene.field)?;
//! let optics = renderer.optics(&scene.transfer_function)?;
//! let (image, _) = renderer.render(&scene.camera, 32, scene.image.height, &optics, &scene.render)?;
//! assert!(image.radiance().iter().all(|p| p[0] > 0.0));
//! # Ok::<(), amray::Error>(())
//! ```
#![deny(missing_docs)]

// Internals other crates of the workspace (the GPU renderer, benches, tests) build on;
// public, but not part of the documented API.
#[doc(hidden)]
pub mod brick;
#[doc(hidden)]
pub mod fast_exp;
#[doc(hidden)]
pub mod integrator;
#[doc(hidden)]
pub mod partition;
#[doc(hidden)]
pub mod testing;

pub mod camera;
mod error;
pub mod hierarchy;
pub mod image;
pub mod info;
pub mod io;
pub mod optics;
pub mod quality;
pub mod render;
pub mod scene;
pub mod series;
pub mod synth;

pub use camera::{Axis, Camera, CameraPath, Lens};
pub use error::{Error, Result};
pub use hierarchy::{
    Centering, FieldArray, FieldSource, Geometry, Hierarchy, HierarchyDesc, IBox, Level, Patch,
};
pub use image::{Exposure, Image, ImageFormat, ToneMap};
pub use optics::physical::PhysicalTf;
pub use optics::{ColormapTf, Opacity, Optics, Scale, TransferFunction, ValueSpace};
pub use render::{CpuRenderer, Interpolation, RenderOptions, RenderStats};
pub use scene::{DataSource, ImageSize, Invalid, Provenance, Scene};
pub use series::Series;
