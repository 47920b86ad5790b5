//! Settings shared by every renderer, and what a render reports about itself.

use serde::{Deserialize, Serialize};

use super::{BlendRounding, MemoryBudget, SlicePrecision};

/// How samples are reconstructed from the data.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    /// The value of the cell containing the point (exact for piecewise-constant data).
    Nearest,
    /// Trilinear interpolation between sample points (cell centres or vertices).
    #[default]
    Trilinear,
}

/// Which CPU loop runs. All give bit-identical images; the choice exists to measure one
/// against the other.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Kernel {
    /// Ray packets: eight neighbouring rays (4×2 pixels) traversed and marched
    /// together, one ray per AVX2 lane, where the CPU has AVX2; blocks a packet cannot
    /// take are marched ray by ray as [`Kernel::Scalar`]. Without AVX2, the same as
    /// [`Kernel::Scalar`].
    #[default]
    Rays,
    /// One ray and one sample at a time (the reference loop).
    Scalar,
}

/// Sampling settings of a render.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RenderOptions {
    /// Step `s` in units of the level's smallest cell size: `h_l = s · dx_l`.
    pub step: f64,
    /// Sample reconstruction.
    pub interpolation: Interpolation,
    /// Stop a ray once `1 − max_c T_c` reaches this opacity.
    pub termination: f64,
    /// Skip blocks whose value range is invisible under the transfer function.
    pub skip_empty: bool,
    /// The frame-buffer precision of the slice-based baseline (only that backend
    /// reads it; left out of scene files when it is the default).
    #[serde(skip_serializing_if = "SlicePrecision::is_default")]
    pub slice_precision: SlicePrecision,
    /// Draw no level finer than this: the levels above it are removed from the
    /// hierarchy before a renderer is built over it (`render::level_cap`, applied by
    /// the front ends when they open the data); `None` draws every level.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_level: Option<u32>,
    /// Keep at most this many bytes of field data and bricks resident, drawing frames
    /// region by region with bricks made on demand (the image does not change); `None`
    /// keeps every brick in memory. Applied by the front ends when they build the
    /// renderer (`Residency::for_render`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub memory_budget: Option<MemoryBudget>,
    /// How the slice baseline's CPU blends round (a device model; not part of a scene).
    #[serde(skip)]
    pub slice_rounding: BlendRounding,
    /// The CPU loop (not part of a scene: it does not change the image).
    #[serde(skip)]
    pub kernel: Kernel,
}

impl Default for RenderOptions {
    fn default() -> RenderOptions {
        RenderOptions {
            step: 0.5,
            interpolation: Interpolation::Trilinear,
            termination: 0.99,
            skip_empty: true,
            slice_precision: SlicePrecision::F16,
            max_level: None,
            memory_budget: None,
            slice_rounding: BlendRounding::NearestEven,
            kernel: Kernel::Rays,
        }
    }
}

/// What a render did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderStats {
    /// Samples taken (field look-ups).
    pub samples: u64,
    /// Sample positions inside visited blocks skipped because their macrocell is
    /// invisible (whole invisible blocks and subtrees are pruned before this).
    pub skipped: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
}
