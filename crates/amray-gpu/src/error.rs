//! The GPU renderer's typed error: what failed and, for sizes, the numbers involved.

/// What can go wrong setting up or running the GPU renderer.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// No adapter (GPU or software rasteriser) was found.
    #[error(
        "no GPU adapter found (tried backends {backends}); install a Vulkan driver such as Mesa lavapipe"
    )]
    NoAdapter {
        /// The backends that were asked for.
        backends: String,
    },
    /// The adapter refused to create a device.
    #[error("adapter {adapter}: could not create a device: {reason}")]
    Device {
        /// Adapter name.
        adapter: String,
        /// wgpu's message.
        reason: String,
    },
    /// The adapter's limits cannot hold the renderer's fixed set of bindings.
    #[error("adapter {adapter}: {what} is {have}, the renderer needs {need}")]
    Limit {
        /// Adapter name.
        adapter: String,
        /// Which limit.
        what: &'static str,
        /// The adapter's value.
        have: u64,
        /// What the renderer needs.
        need: u64,
    },
    /// The bricks of a dataset do not fit the adapter's storage bindings.
    #[error(
        "dataset does not fit adapter {adapter}: {what} needs {need_bytes} bytes, but the renderer has \
         {bindings} brick bindings of at most {binding_bytes} bytes each ({available_bytes} bytes in all)"
    )]
    TooLarge {
        /// Adapter name.
        adapter: String,
        /// What did not fit (the whole field, or one brick).
        what: String,
        /// Bytes it needs.
        need_bytes: u64,
        /// Largest storage binding of the adapter, in bytes.
        binding_bytes: u64,
        /// Brick bindings the shader has.
        bindings: u32,
        /// Bytes that all bindings together can hold for this dataset's bricks.
        available_bytes: u64,
    },
    /// The kD-tree or hierarchy exceeds what the shader is built for.
    #[error("{what} is {have}, the GPU renderer supports at most {max}")]
    Unsupported {
        /// What is too large.
        what: &'static str,
        /// Its value.
        have: u64,
        /// The largest supported value.
        max: u64,
    },
    /// Optics the shader does not evaluate (none of today's: projection, colormap
    /// tables and the physical model all render; kept for optics added later).
    #[error("the GPU renderer does not support these optics yet: {what}")]
    UnsupportedOptics {
        /// The optics, abbreviated.
        what: String,
    },
    /// The device lacks a feature that what was asked for needs.
    #[error("adapter {adapter} lacks the feature {feature}, which {needed_for} need")]
    MissingFeature {
        /// Adapter name.
        adapter: String,
        /// The wgpu feature.
        feature: &'static str,
        /// What needs it.
        needed_for: &'static str,
    },
    /// A frame's target does not fit the frame or the renderer (the caller's buffer or
    /// texture: its usage, size or format), or a frame was encoded or read back out of
    /// order (`GpuRenderer::encode`, `GpuRenderer::read_back`).
    #[error("{what}: {rule}")]
    Target {
        /// The target, or the call.
        what: String,
        /// The rule it breaks.
        rule: String,
    },
    /// A GPU operation failed (validation, out of memory, lost device, mapping).
    #[error("GPU error during {during}: {reason}")]
    Gpu {
        /// What the renderer was doing.
        during: &'static str,
        /// wgpu's message.
        reason: String,
    },
    /// A device budget ([`GpuOptions::device_budget`](crate::GpuOptions::device_budget))
    /// too small for what must be resident at once.
    #[error(
        "device budget of {budget} bytes is too small: {what} needs {need} bytes of brick storage on the device"
    )]
    DeviceBudget {
        /// The budget, in bytes.
        budget: u64,
        /// What did not fit (one block's brick, or a region's bricks).
        what: String,
        /// Bytes of brick storage it needs.
        need: u64,
    },
    /// The CPU renderer makes its bricks on demand (a memory budget), so it cannot hand
    /// the GPU every brick at once.
    #[error(
        "the CPU renderer keeps its bricks out of core (memory budget of {memory_budget} bytes), so the \
         GPU renderer cannot upload them all: give it a device budget too (GpuOptions::device_budget)"
    )]
    NeedsDeviceBudget {
        /// The CPU renderer's memory budget, in bytes.
        memory_budget: u64,
    },
    /// A library error (unknown field, bad camera, reading data, ...).
    #[error(transparent)]
    Amray(#[from] amray::Error),
}

/// The GPU renderer's result type.
pub type Result<T> = std::result::Result<T, Error>;
