//! The CPU ray caster (docs/design.md §5, §7): rayon over tiles of pixels, per-ray kD-tree
//! traversal, per-level steps with an exact last interval, early termination and
//! block-level empty-space skipping. Output is deterministic: every pixel is computed
//! independently of how tiles are scheduled.
//!
//! Loops, chosen by [`RenderOptions::kernel`](super::RenderOptions::kernel), give
//! bit-identical images (tests/render_kernels.rs): `Path::run` (one ray, one sample at a
//! time: the reference) and, on x86-64 CPUs with AVX2, `ray_packets` (ray packets: eight
//! rays traversed and marched together, one per lane; the default).
//!
//! Files by concern: `volume` (what is drawn, and its classification under the transfer
//! function), `tiles` (the image as tiles of pixels), `ray` (one camera ray through the
//! kD-tree), `block` (one block visit, marched ray by ray), `path` (the scalar march
//! of one ray through one block), `reconstruct` and `shading` (a sample's value and what
//! it does to the ray), `skip` (invisible macrocells), and on x86-64 the lane code:
//! `lanes`, `lane_block` and `ray_packets`.

pub(in crate::render) mod block;
#[cfg(target_arch = "x86_64")]
mod lane_block;
#[cfg(target_arch = "x86_64")]
mod lanes;
mod path;
pub(in crate::render) mod ray;
#[cfg(target_arch = "x86_64")]
mod ray_packets;
pub(in crate::render) mod reconstruct;
pub(in crate::render) mod shading;
pub(in crate::render) mod skip;
pub(in crate::render) mod tiles;
mod volume;

pub(crate) use ray::ray_origin;
pub use ray::{cast, integrate_ray};
pub use tiles::{packet_kernel_name, render, render_pass, render_with_progress};
pub(in crate::render) use volume::Classification;
pub use volume::Volume;
