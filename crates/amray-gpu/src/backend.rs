//! The choice of renderer a front end offers — the CPU, the GPU, or `auto` (the GPU when
//! an adapter works, else the CPU) — and one renderer type over both. The choice is made
//! here, beside the GPU renderer, because the `amray` library has no GPU dependency; the
//! result says which backend was taken and why, and nothing here prints.

use std::fmt;
use std::str::FromStr;

use amray::camera::Camera;
use amray::optics::{Optics, TransferFunction};
use amray::render::{CpuRenderer, RenderOptions, RenderStats};
use amray::{Hierarchy, Image};

use crate::{GpuContext, GpuOptions, GpuRenderer, Result};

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
}

impl Backend {
    /// Every backend, in the order front ends list them.
    pub const ALL: [Backend; 3] = [Backend::Cpu, Backend::Gpu, Backend::Auto];

    /// The name front ends use (`cpu`, `gpu`, `auto`).
    pub fn name(self) -> &'static str {
        match self {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
            Backend::Auto => "auto",
        }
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
    /// [`Backend::Cpu`] or [`Backend::Gpu`], never `Auto`.
    pub backend: Backend,
    /// Why: "asked for", the adapter chosen, or why the GPU could not be used.
    pub reason: String,
}

impl fmt::Display for BackendChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "backend {}: {}", self.backend.name(), self.reason)
    }
}

/// A renderer of either kind.
pub enum Renderer {
    /// CPU.
    Cpu(Box<CpuRenderer>),
    /// GPU (it keeps a CPU renderer's partition and bricks too).
    Gpu(Box<GpuRenderer>),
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
        Renderer::from_cpu(backend, options, CpuRenderer::new(h, field)?)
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
        let fallback = |cpu: CpuRenderer, e: crate::Error| {
            (
                Renderer::Cpu(Box::new(cpu)),
                BackendChoice {
                    backend: Backend::Cpu,
                    reason: format!("auto: no usable GPU ({e}); using the CPU"),
                },
            )
        };
        match backend {
            Backend::Cpu => Ok((
                Renderer::Cpu(Box::new(cpu)),
                BackendChoice {
                    backend: Backend::Cpu,
                    reason: "asked for".into(),
                },
            )),
            Backend::Gpu => {
                let g = GpuRenderer::with_options(GpuContext::new()?, cpu, options)?;
                let choice = gpu_choice(&g);
                Ok((Renderer::Gpu(Box::new(g)), choice))
            }
            Backend::Auto => {
                let ctx = match GpuContext::new() {
                    Ok(ctx) => ctx,
                    Err(e) => return Ok(fallback(cpu, e)),
                };
                let (h, field) = (cpu.hierarchy().clone(), cpu.field_name().to_string());
                match GpuRenderer::with_options(ctx, cpu, options) {
                    Ok(g) => {
                        let choice = gpu_choice(&g);
                        Ok((Renderer::Gpu(Box::new(g)), choice))
                    }
                    // The CPU state went into the failed attempt (a device too small
                    // for the data, say): build it again.
                    Err(e) => Ok(fallback(CpuRenderer::new(&h, &field)?, e)),
                }
            }
        }
    }

    /// The CPU-side state (partition, bricks, build timings).
    pub fn cpu(&self) -> &CpuRenderer {
        match self {
            Renderer::Cpu(c) => c,
            Renderer::Gpu(g) => g.cpu(),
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
        assert!(e.contains("vulkan") && e.contains("cpu, gpu, auto"), "{e}");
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
}
