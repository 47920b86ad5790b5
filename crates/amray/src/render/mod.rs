//! Renderers (DESIGN §7). The CPU renderer is the reference every other backend is
//! measured against.

pub mod cpu;
mod options;

pub use options::{Interpolation, RenderOptions, RenderStats};
