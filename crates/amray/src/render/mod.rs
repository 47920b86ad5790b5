//! Renderers (docs/design.md §7). The CPU renderer is the reference every other backend is
//! measured against; [`CpuRenderer`] keeps its per-dataset state across frames.

pub mod bench_view;
mod classes;
pub mod cpu;
pub mod level_cap;
mod options;
pub mod reference;
pub mod regions;
mod renderer;
mod resident;
pub mod slices;

pub use options::{Interpolation, Kernel, RenderOptions, RenderStats};
pub use regions::{Regions, block_costs, ray_costs};
pub use renderer::CpuRenderer;
pub use resident::{MIN_BUDGET, MemoryBudget, Residency, ResidencyStats, Share};
pub use slices::{BlendRounding, SlicePrecision};
