//! The choice of renderer a front end offers — the CPU, the GPU, or `auto` (the GPU when
//! an adapter works, else the CPU), and the slice-based baseline (docs/design.md §7.1) on
//! the GPU, the CPU, or either (`slices`, like `auto`) — and one renderer type over all. The choice is made
//! here, beside the GPU renderer, because the `amray` library has no GPU dependency; the
//! result says which backend was taken and why, and nothing here prints.

use std::fmt;
use std::str::FromStr;

use amray::camera::Camera;
use amray::optics::{Optics, TransferFunction};
use amray::render::{CpuRenderer, RenderOptions, RenderStats, Residency};
use amray::{Hierarchy, Image};

use amray::image::Exposure;

use crate::{GpuContext, GpuOptions, GpuRenderer, Result, SliceRenderer};

/// The exposure a slice renderer scales its frame buffer by until
/// [`Renderer::set_exposure`] says otherwise.
const DEFAULT_EXPOSURE: Exposure = Exposure::Fixed(1.0);

/// Which renderer to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Backend {
    /// The CPU ray caster (the reference).
    #[default]
    Cpu,
    /// The wgpu compute ray caster; an error when no adapter works.
    Gpu,
    /// The GPU when an adapter works, else the CPU.
    Auto,
    /// The slice-based baseline: on the GPU when an adapter works, else on the CPU.
    Slices,
    /// The slice-based baseline's raster pipeline on the GPU ([`SliceRenderer`]).
    SlicesGpu,
    /// The slice-based baseline on the CPU (`CpuRenderer::render_slices`).
    SlicesCpu,
}

impl Backend {
    /// Every backend, in the order front ends list them.
    pub const ALL: [Backend; 6] = [
        Backend::Cpu,
        Backend::Gpu,
        Backend::Auto,
        Backend::Slices,
        Backend::SlicesGpu,
        Backend::SlicesCpu,
    ];

    /// The name front ends use (`cpu`, `gpu`, `auto`, `slices`, `slices-gpu`,
    /// `slices-cpu`).
    pub fn name(self) -> &'static str {
        match self {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
            Backend::Auto => "auto",
            Backend::Slices => "slices",
            Backend::SlicesGpu => "slices-gpu",
            Backend::SlicesCpu => "slices-cpu",
        }
    }

    /// True for the slice-based baseline's backends.
    pub fn is_slices(self) -> bool {
        matches!(
            self,
            Backend::Slices | Backend::SlicesGpu | Backend::SlicesCpu
        )
    }
}

impl FromStr for Backend {
    type Err = amray::Error;

    fn from_str(s: &str) -> std::result::Result<Backend, amray::Error> {
        Backend::ALL
            .into_iter()
            .find(|b| b.name() == s)
            .ok_or_else(|| amray::Error::UnknownName {
                kind: "backend",
                name: s.to_string(),
                choices: Backend::ALL.iter().map(|b| b.name().to_string()).collect(),
            })
    }
}

/// Which backend a renderer runs on, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BackendChoice {
    /// [`Backend::Cpu`], [`Backend::Gpu`], [`Backend::SlicesGpu`] or
    /// [`Backend::SlicesCpu`]: never `Auto` or `Slices`.
    pub backend: Backend,
    /// Why: "asked for", the adapter chosen, or why the GPU could not be used.
    pub reason: String,
}

impl fmt::Display for BackendChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "backend {}: {}", self.backend.name(), self.reason)
    }
}

/// A renderer of any kind.
pub enum Renderer {
    /// CPU.
    Cpu(Box<CpuRenderer>),
    /// GPU (it keeps a CPU renderer's partition and bricks too).
    Gpu(Box<GpuRenderer>),
    /// The slice-based baseline on the GPU, and the exposure its scale comes from.
    SlicesGpu(Box<SliceRenderer>, Exposure),
    /// The slice-based baseline on the CPU, and the exposure its scale comes from.
    SlicesCpu(Box<CpuRenderer>, Exposure),
}

impl Renderer {
    /// Build the partition and bricks of `field` of `h`, then the renderer `backend`
    /// asks for with the GPU `options`.
    pub fn new(
        backend: Backend,
        options: GpuOptions,
        h: &Hierarchy,
        field: &str,
    ) -> Result<(Renderer, BackendChoice)> {
        Renderer::with_residency(backend, options, h, field, Residency::default())
    }

    /// [`Renderer::new`] with the CPU renderer's bricks resident as `residency` says
    /// (in memory, or made on demand under a memory budget).
    pub fn with_residency(
        backend: Backend,
        options: GpuOptions,
        h: &Hierarchy,
        field: &str,
        residency: Residency,
    ) -> Result<(Renderer, BackendChoice)> {
        Renderer::from_cpu(
            backend,
            options,
            CpuRenderer::with_residency(h, field, residency)?,
        )
    }

    /// The renderer `backend` asks for over an existing CPU renderer's state. With
    /// `Auto`, any failure to start the GPU (no adapter, too small a device, a dataset
    /// too large for it) falls back to the CPU, and the choice's reason says what failed.
    pub fn from_cpu(
        backend: Backend,
        options: GpuOptions,
        cpu: CpuRenderer,
    ) -> Result<(Renderer, BackendChoice)> {
        let gpu_choice = |g: &GpuRenderer| {
            let rep = &g.context().report;
            BackendChoice {
                backend: Backend::Gpu,
                reason: format!(
                    "{} ({}, {}), {} bricks in {}s",
                    rep.name,
                    rep.backend,
                    rep.driver,
                    g.brick_format().name(),
                    g.storage().name()
                ),
            }
        };
        let fallback = |cpu: CpuRenderer, e: crate::Error, slices: bool| {
            let reason = format!(
                "{}: no usable GPU ({e}); using the CPU",
                if slices { "slices" } else { "auto" }
            );
            let (r, backend) = if slices {
                let r = Renderer::SlicesCpu(Box::new(cpu), DEFAULT_EXPOSURE);
                (r, Backend::SlicesCpu)
            } else {
                (Renderer::Cpu(Box::new(cpu)), Backend::Cpu)
            };
            (r, BackendChoice { backend, reason })
        };
        let asked = |backend| BackendChoice {
            backend,
            reason: "asked for".into(),
        };
        let slices = |g: GpuRenderer| -> Result<(Renderer, BackendChoice)> {
            let mut choice = gpu_choice(&g);
            choice.backend = Backend::SlicesGpu;
            let s = SliceRenderer::new(g)?;
            Ok((Renderer::SlicesGpu(Box::new(s), DEFAULT_EXPOSURE), choice))
        };
        match backend {
            Backend::Cpu => Ok((Renderer::Cpu(Box::new(cpu)), asked(Backend::Cpu))),
            Backend::SlicesCpu => Ok((
                Renderer::SlicesCpu(Box::new(cpu), DEFAULT_EXPOSURE),
                asked(Backend::SlicesCpu),
            )),
            Backend::Gpu => {
                let g = GpuRenderer::with_options(GpuContext::new()?, cpu, options)?;
                let choice = gpu_choice(&g);
                Ok((Renderer::Gpu(Box::new(g)), choice))
            }
            Backend::SlicesGpu => {
                slices(GpuRenderer::with_options(GpuContext::new()?, cpu, options)?)
            }
            Backend::Auto | Backend::Slices => {
                let is_slices = backend == Backend::Slices;
                if let Some(stats) = cpu.residency_stats()
                    && (options.device_budget.is_none() || is_slices)
                {
                    let e = crate::Error::NeedsDeviceBudget {
                        memory_budget: stats.budget,
                    };
                    return Ok(fallback(cpu, e, is_slices));
                }
                let ctx = match GpuContext::new() {
                    Ok(ctx) => ctx,
                    Err(e) => return Ok(fallback(cpu, e, is_slices)),
                };
                let (h, field) = (cpu.hierarchy().clone(), cpu.field_name().to_string());
                // The CPU state went into a failed attempt (a device too small for the
                // data, say): build it again, under the same memory budget.
                let residency = Residency {
                    memory_budget: cpu
                        .residency_stats()
                        .map(|s| amray::render::MemoryBudget::unchecked(s.budget)),
                    share: None,
                };
                let rebuild = |e| {
                    let cpu = CpuRenderer::with_residency(&h, &field, residency.clone())?;
                    Ok(fallback(cpu, e, is_slices))
                };
                match GpuRenderer::with_options(ctx, cpu, options) {
                    Ok(g) if is_slices => match slices(g) {
                        Ok(r) => Ok(r),
                        Err(e) => rebuild(e),
                    },
                    Ok(g) => {
                        let choice = gpu_choice(&g);
                        Ok((Renderer::Gpu(Box::new(g)), choice))
                    }
                    Err(e) => rebuild(e),
                }
            }
        }
    }

    /// The exposure the slice renderers scale their frame buffer by (docs/design.md
    /// §7.1: the tone map's fixed exposure, or `auto`); the other renderers ignore it.
    pub fn set_exposure(&mut self, exposure: Exposure) {
        match self {
            Renderer::SlicesGpu(_, e) | Renderer::SlicesCpu(_, e) => *e = exposure,
            Renderer::Cpu(_) | Renderer::Gpu(_) => {}
        }
    }

    /// The CPU-side state (partition, bricks, build timings).
    pub fn cpu(&self) -> &CpuRenderer {
        match self {
            Renderer::Cpu(c) | Renderer::SlicesCpu(c, _) => c,
            Renderer::Gpu(g) => g.cpu(),
            Renderer::SlicesGpu(s, _) => s.cpu(),
        }
    }

    /// Compile `tf` for this renderer's data (see [`CpuRenderer::optics`]).
    pub fn optics(&self, tf: &TransferFunction) -> Result<Optics> {
        Ok(self.cpu().optics(tf)?)
    }

    /// Render a `width` x `height` image.
    pub fn render(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
    ) -> Result<(Image, RenderStats)> {
        self.render_with_progress(camera, width, height, optics, opts, &|_, _| {})
    }

    /// Render, reporting `progress(done, total)`: in tiles on the CPU, before and after
    /// its one dispatch on the GPU.
    pub fn render_with_progress(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
        progress: &(dyn Fn(u64, u64) + Sync),
    ) -> Result<(Image, RenderStats)> {
        Ok(match self {
            Renderer::Cpu(c) => {
                c.render_with_progress(camera, width, height, optics, opts, progress)?
            }
            Renderer::Gpu(g) => {
                progress(0, 1);
                let frame = g.render(camera, width, height, optics, opts)?;
                progress(1, 1);
                frame
            }
            Renderer::SlicesGpu(s, exposure) => {
                progress(0, 1);
                let scale = s
                    .cpu()
                    .slice_scale(camera, width, height, optics, opts, *exposure)?;
                let frame = s.render(camera, width, height, optics, opts, scale)?;
                progress(1, 1);
                frame
            }
            Renderer::SlicesCpu(c, exposure) => {
                let scale = c.slice_scale(camera, width, height, optics, opts, *exposure)?;
                c.render_slices_with_progress(camera, width, height, optics, opts, scale, progress)?
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backends_parse_from_their_names_only() {
        for b in Backend::ALL {
            assert_eq!(b.name().parse::<Backend>().unwrap(), b);
        }
        let e = "vulkan".parse::<Backend>().unwrap_err().to_string();
        assert!(
            e.contains("vulkan") && e.contains("cpu, gpu, auto, slices, slices-gpu, slices-cpu"),
            "{e}"
        );
    }

    #[test]
    fn the_cpu_backend_says_it_was_asked_for() {
        let h = amray::synth::Preset::Data1
            .generate(&amray::synth::SynthOptions::default())
            .unwrap();
        let (r, choice) =
            Renderer::new(Backend::Cpu, GpuOptions::default(), &h, "density").unwrap();
        assert!(matches!(r, Renderer::Cpu(_)));
        assert_eq!(choice.backend, Backend::Cpu);
    }

    /// The CPU slices are taken when asked for, say so, and take the exposure; only the
    /// slice backends are slices.
    #[test]
    fn the_cpu_slices_are_taken_when_asked_for() {
        let h = amray::synth::Preset::Data1
            .generate(&amray::synth::SynthOptions::default())
            .unwrap();
        let (mut r, choice) =
            Renderer::new(Backend::SlicesCpu, GpuOptions::default(), &h, "density").unwrap();
        assert_eq!(choice.backend, Backend::SlicesCpu);
        r.set_exposure(Exposure::Fixed(3.0));
        assert!(matches!(r, Renderer::SlicesCpu(_, Exposure::Fixed(3.0))));
        let slices: Vec<_> = Backend::ALL.into_iter().filter(|b| b.is_slices()).collect();
        assert_eq!(
            slices,
            [Backend::Slices, Backend::SlicesGpu, Backend::SlicesCpu]
        );
    }
}
