//! amray-gpu: the GPU renderer (docs/design.md §7), a wgpu compute shader in WGSL that casts
//! the same rays as amray's CPU renderer and produces the same images.
//!
//! - [`GpuRenderer`] mirrors [`amray::render::CpuRenderer`]: built once per field
//!   (partition, bricks), then `render(camera, width, height, optics, options)` returns
//!   an [`amray::Image`] and [`amray::render::RenderStats`]. A window drives it a step
//!   at a time on its own device ([`GpuContext::from_device`]): `prepare`, then
//!   `encode` into its command encoder writing a [`Target`] (its texture, tone-mapped
//!   as [`amray::image::ToneMap`], or its storage buffer), with no read-back.
//! - Bricks live in linear textures (exact `textureLoad`s of words; or storage buffers,
//!   [`Storage`], [`GpuOptions::storage`]; see `layout` for why not a filtered 3D
//!   atlas), split over up to four bindings when a field exceeds one; the kD-tree is
//!   flattened into words (a texture too) and planes and traversed per pixel with a
//!   fixed stack; the optics table is a texture, its entries read exactly and
//!   interpolated as on the CPU.
//! - Bricks are f32 by default, or f16 ([`BrickFormat`], [`GpuOptions::bricks`]): half
//!   the brick memory, each sample quantised within its brick's range, so that every
//!   decoded sample is within `2^-12 (1 + 2^-10)` of its brick's range (plus `2^-23` of
//!   its magnitude) of the f32 value; images then agree with the CPU to 2e-3 of their
//!   maximum instead of 1e-3 (measured worst 2.4e-4 on data1 and data2; the derivation
//!   is in the `format` module and at `F16_TOLERANCE` in `tests/gpu_matches_cpu.rs`).
//! - Uploads are lazy: a brick is uploaded the first time a frame can read it, then kept
//!   ([`GpuRenderer::uploads`] counts them); or, under a device budget
//!   ([`GpuOptions::device_budget`]), kept in a fixed pool, the least recently used
//!   evicted, each frame drawn region by region (the same image).
//! - [`SliceRenderer`] is the slice-based baseline of docs/design.md §7.1 on the same
//!   device and resources: slice polygons rasterised back to front with hardware
//!   blending into f32, f16 or u8 targets ([`Backend::Slices`]).
//! - [`adapter_info`] describes the adapter for `amray info --gpu`.
//!
//! Tests compare against the CPU renderer on whatever adapter exists (Mesa lavapipe in
//! CI), and skip with a note when there is none unless `AMRAY_REQUIRE_GPU=1`.

mod array;
mod backend;
mod context;
mod error;
mod format;
mod layout;
mod pool;
mod renderer;
mod shader;
mod slices;
mod storage;
mod texture;
mod timer;
mod tone;
mod uniform;

pub use backend::{Backend, BackendChoice, Renderer};
pub use context::{AdapterReport, GpuContext, adapter_info};
pub use error::{Error, Result};
pub use format::BrickFormat;
pub use renderer::{BudgetFrame, GpuOptions, GpuRenderer, PreparedFrame, Target, UploadStats};
pub use slices::SliceRenderer;
pub use storage::Storage;
pub use texture::frame_texture;
