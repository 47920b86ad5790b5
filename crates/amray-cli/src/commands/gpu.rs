//! The GPU backend in the CLI: `--backend cpu|gpu|auto` (chosen by `amray_gpu::Renderer`,
//! reported here), the GPU's options (`--gpu-bricks f32|f16`, `--gpu-storage
//! texture|buffer`) and the adapter report of `info --gpu`. `bench` measures the GPU in
//! `commands/bench/`.

use anyhow::{Context, Result};
use clap::ValueEnum;

use amray::Hierarchy;
use amray::render::{CpuRenderer, MemoryBudget};
use amray_gpu::{
    Backend, BackendChoice, BrickFormat, GpuContext, GpuOptions, GpuRenderer, Storage,
};

/// The parser of `--backend`: the library's names (cpu, gpu, auto), listed in `--help`.
pub fn backend_parser() -> impl clap::builder::TypedValueParser<Value = Backend> {
    use clap::builder::TypedValueParser;
    let names = Backend::ALL.map(Backend::name);
    clap::builder::PossibleValuesParser::new(names).try_map(|s| s.parse::<Backend>())
}

/// Print which backend a renderer took, unless it is the CPU the user asked for.
pub fn report_choice(asked: Backend, choice: &BackendChoice) {
    if asked != Backend::Cpu {
        println!("{choice}");
    }
}

/// How the GPU stores brick samples (`--gpu-bricks`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum GpuBricks {
    /// 32-bit floats: the CPU's samples exactly (images within 1e-3 of their maximum).
    #[default]
    F32,
    /// 16-bit floats quantised per brick: half the brick memory, each sample within
    /// 2^-12 of its brick's value range (images within 2e-3 of their maximum).
    F16,
}

impl GpuBricks {
    /// The renderer's format.
    pub fn format(self) -> BrickFormat {
        match self {
            GpuBricks::F32 => BrickFormat::F32,
            GpuBricks::F16 => BrickFormat::F16,
        }
    }
}

/// Where the GPU shader reads bricks, kD-tree and optics tables from (`--gpu-storage`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum GpuStorage {
    /// Textures read with exact loads (no filtering).
    #[default]
    Texture,
    /// Storage buffers.
    Buffer,
}

impl GpuStorage {
    /// The renderer's storage.
    pub fn storage(self) -> Storage {
        match self {
            GpuStorage::Texture => Storage::Texture,
            GpuStorage::Buffer => Storage::Buffer,
        }
    }
}

/// The GPU renderer's options on the command line.
#[derive(clap::Args, Clone, Copy, Debug, PartialEq, Eq)]
pub struct GpuArgs {
    /// GPU brick storage: f32 (exact), or f16 (half the GPU memory; each sample within
    /// 2^-12 of its brick's value range, images within 2e-3 of their maximum).
    #[arg(long, value_enum, default_value_t = GpuBricks::F32)]
    pub gpu_bricks: GpuBricks,
    /// Where the GPU reads bricks, kD-tree and optics tables from: textures or storage
    /// buffers. The image is the same; which is faster depends on the GPU.
    #[arg(long, value_enum, default_value_t = GpuStorage::Texture)]
    pub gpu_storage: GpuStorage,
    /// Keep at most this much brick storage on the GPU (e.g. 512MiB), drawing each frame
    /// region by region; the image does not change. Defaults to --memory-budget when
    /// that is given.
    #[arg(long, value_parser = parse_device_budget, allow_hyphen_values = true)]
    pub device_budget: Option<MemoryBudget>,
}

fn parse_device_budget(s: &str) -> Result<MemoryBudget, String> {
    s.parse()
}

impl GpuArgs {
    /// The renderer's options.
    pub fn options(self) -> GpuOptions {
        GpuOptions {
            bricks: self.gpu_bricks.format(),
            storage: self.gpu_storage.storage(),
            device_budget: self.device_budget.map(MemoryBudget::get),
            ..GpuOptions::default()
        }
    }

    /// The renderer's options for a render under `memory_budget` (the scene's): the
    /// device budget defaults to it, so that an out-of-core host can feed the GPU.
    pub fn options_under(self, memory_budget: Option<MemoryBudget>) -> GpuOptions {
        let mut o = self.options();
        if o.device_budget.is_none() {
            o.device_budget = memory_budget.map(MemoryBudget::get);
        }
        o
    }
}

/// A GPU renderer of field `field` of `h` with the options of `gpu`.
pub(crate) fn gpu_renderer(h: &Hierarchy, field: &str, gpu: GpuArgs) -> Result<GpuRenderer> {
    let ctx = GpuContext::new()?;
    Ok(GpuRenderer::with_options(
        ctx,
        CpuRenderer::new(h, field)?,
        gpu.options(),
    )?)
}

/// `amray info --gpu`: the adapter, backend, driver and limits.
pub fn info() -> Result<()> {
    let report = amray_gpu::adapter_info().context("looking for a GPU adapter")?;
    print!("{report}");
    Ok(())
}
