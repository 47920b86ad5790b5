//! The hierarchy reduced frames draw (issue 16; docs/design.md §7.2): the scene's data
//! without the patches whose error under the transfer function's mapping is below the
//! progressive policy's tolerance ([`crate::progressive::Quality::tolerance`]), and a
//! renderer over it. Both are rebuilt only when what the error depends on changes (the
//! field, the value space, the range, the tolerance); a moving camera or a new opacity
//! curve keeps them.

use std::time::Instant;

use amray::optics::{Optics, TransferFunction, ValueSpace};
use amray::render::CpuRenderer;
use amray::render::level_cap::{self, Cap, Mapping, PatchErrors};
use amray_gpu::{GpuContext, GpuOptions, GpuRenderer, Renderer};
use eframe::egui_wgpu::RenderState;

/// What the pruned hierarchy was made for.
#[derive(Clone, Debug, PartialEq)]
struct Key {
    field: String,
    mapping: Mapping,
    tolerance: f64,
}

/// The pruned hierarchy's renderer, or `None` when the cap removed nothing.
struct Built {
    renderer: Option<Renderer>,
    capped: Capped,
}

/// How a reduced frame was capped, for the status bar.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Capped {
    /// The finest level drawn.
    pub finest: usize,
    /// The levels of the full data.
    pub levels: usize,
    /// Patches drawn, of how many.
    pub patches: [usize; 2],
}

impl Capped {
    /// Its words in the status bar: the levels drawn where whole levels went, else
    /// the patches.
    pub fn describe(&self) -> String {
        if self.finest + 1 < self.levels {
            format!("levels ≤ {}", self.finest)
        } else {
            format!("{} of {} patches", self.patches[0], self.patches[1])
        }
    }
}

/// What the last build cost, for measurements.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BuildCost {
    /// Seconds measuring the patches' errors.
    pub errors: f64,
    /// Seconds pruning and building the renderer (partition, bricks).
    pub renderer: f64,
    /// Patches left, of how many.
    pub patches: [usize; 2],
}

/// The pruned hierarchy and its renderer, kept across frames.
#[derive(Default)]
pub struct Coarse {
    key: Option<Key>,
    built: Option<Built>,
    /// What the last rebuild cost.
    pub cost: BuildCost,
}

/// A renderer over `cpu` on the window's device when `gpu` is given, else the CPU.
pub fn on_backend(gpu: Option<&RenderState>, cpu: CpuRenderer) -> anyhow::Result<Renderer> {
    Ok(match gpu {
        Some(state) => {
            let info = state.adapter.get_info();
            let ctx = GpuContext::from_device(state.device.clone(), state.queue.clone(), info)?;
            Renderer::Gpu(Box::new(GpuRenderer::with_options(
                ctx,
                cpu,
                GpuOptions::default(),
            )?))
        }
        None => Renderer::Cpu(Box::new(cpu)),
    })
}

impl Coarse {
    /// Nothing built yet.
    pub fn new() -> Coarse {
        Coarse::default()
    }

    /// The renderer a reduced frame of `tf` (compiled as `optics` by `full`) uses at
    /// `tolerance`, built by `make` over a CPU renderer of the pruned data when what it
    /// depends on changed; `None` when the cap removes nothing (draw with `full`). The
    /// frame must be drawn with `optics`, the full data's: the pruned data's own range
    /// may be narrower.
    pub fn renderer(
        &mut self,
        full: &CpuRenderer,
        tf: &TransferFunction,
        optics: &Optics,
        tolerance: f64,
        make: impl FnOnce(CpuRenderer) -> anyhow::Result<Renderer>,
    ) -> anyhow::Result<Option<(&mut Renderer, Capped)>> {
        let h = full.hierarchy();
        let field = tf.fields(full.field_name())[0].to_string();
        let index = h.field_index(&field)?;
        let range = full.field_bricks(index, ValueSpace::Linear)?.data_range();
        let key = Key {
            mapping: Mapping::of_optics(optics, range),
            field,
            tolerance,
        };
        if self.key.as_ref() != Some(&key) {
            self.built = None;
            let start = Instant::now();
            let errors = PatchErrors::measure(h, index, &key.mapping)?;
            let measured = Instant::now();
            let cap = Cap {
                max_level: None,
                tolerance: Some((&errors, tolerance)),
            };
            let pruned = level_cap::prune(h, cap)?;
            let finest = pruned.levels().len() - 1;
            let renderer = if pruned.num_patches() < h.num_patches() {
                let r = make(CpuRenderer::new(&pruned, full.field_name())?)?;
                // Builds the bricks the transfer function samples.
                r.optics(tf)?;
                Some(r)
            } else {
                None
            };
            self.cost = BuildCost {
                errors: (measured - start).as_secs_f64(),
                renderer: measured.elapsed().as_secs_f64(),
                patches: [pruned.num_patches(), h.num_patches()],
            };
            let capped = Capped {
                finest,
                levels: h.levels().len(),
                patches: self.cost.patches,
            };
            self.built = Some(Built { renderer, capped });
            self.key = Some(key);
        }
        let built = self.built.as_mut().expect("built above");
        let capped = built.capped;
        Ok(built.renderer.as_mut().map(|r| (r, capped)))
    }
}
