//! Turning the scene into the picture in the window: the GPU renderer drawing into a
//! texture registered with egui, on the window's own device (no copy through the CPU),
//! or the CPU renderer's image uploaded into an egui texture where no adapter works or
//! the CPU was asked for. It keeps the renderer of the scene's field (rebuilt when the
//! field changes), the transfer function compiled for it, and the exposure the last
//! full-quality frame was shown with.

use amray::image::{Exposure, ToneMap, to_rgb8};
use amray::optics::{Optics, TransferFunction, ValueSpace};
use amray::render::CpuRenderer;
use amray::{Hierarchy, Image, Scene};
use amray_gpu::{Backend, BackendChoice, GpuContext, GpuOptions, GpuRenderer, Renderer, Target};
use eframe::egui;
use eframe::egui_wgpu::RenderState;
use eframe::wgpu;

use crate::coarse::{self, Capped, Coarse};
use crate::progressive::Quality;
use crate::texture::display_texture;

/// A measured exposure that differs from the one a GPU frame was shown with by more
/// than this fraction has the frame drawn again with it.
const EXPOSURE_TOLERANCE: f32 = 0.01;

/// The picture on screen and how it was made.
pub struct Shown {
    /// The texture egui draws.
    pub texture: egui::TextureId,
    /// The frame's size in pixels (a reduced frame is stretched over the view).
    pub size: [u32; 2],
    /// Its quality.
    pub quality: Quality,
    /// How the level cap left patches out of it, if it did.
    pub capped: Option<Capped>,
}

/// A texture on the window's device that the GPU renderer writes.
struct GpuTexture {
    texture: wgpu::Texture,
    id: egui::TextureId,
    size: [u32; 2],
}

/// Where frames go: the GPU path keeps the window's render state for its textures.
enum Output {
    Gpu {
        state: RenderState,
        textures: Vec<GpuTexture>,
    },
    Cpu {
        texture: Option<egui::TextureHandle>,
    },
}

/// The viewer's renderer.
pub struct Frames {
    renderer: Renderer,
    choice: BackendChoice,
    output: Output,
    optics: Option<(TransferFunction, Optics)>,
    /// The exposure the last full-quality frame was shown with.
    pub exposure: f32,
    /// The level-capped data of reduced frames.
    coarse: Coarse,
}

/// The renderer `backend` asks for over `cpu`, on the window's device when the GPU is
/// used; with `Auto`, any failure falls back to the CPU and says why.
fn make_renderer(
    backend: Backend,
    state: Option<&RenderState>,
    cpu: CpuRenderer,
) -> anyhow::Result<(Renderer, BackendChoice, Option<RenderState>)> {
    let cpu_choice = |reason: String| BackendChoice {
        backend: Backend::Cpu,
        reason,
    };
    if backend == Backend::Cpu {
        let choice = cpu_choice("asked for".into());
        return Ok((Renderer::Cpu(Box::new(cpu)), choice, None));
    }
    let Some(state) = state else {
        let why = "the window has no wgpu device";
        anyhow::ensure!(backend == Backend::Auto, "--backend gpu: {why}");
        let choice = cpu_choice(format!("auto: {why}; using the CPU"));
        return Ok((Renderer::Cpu(Box::new(cpu)), choice, None));
    };
    let info = state.adapter.get_info();
    let (h, field) = (cpu.hierarchy().clone(), cpu.field_name().to_string());
    let gpu = GpuContext::from_device(state.device.clone(), state.queue.clone(), info)
        .and_then(|ctx| GpuRenderer::with_options(ctx, cpu, GpuOptions::default()));
    match gpu {
        Ok(g) => {
            let rep = &g.context().report;
            let choice = BackendChoice {
                backend: Backend::Gpu,
                reason: format!(
                    "{} ({}, {}), the window's device",
                    rep.name, rep.backend, rep.driver
                ),
            };
            Ok((Renderer::Gpu(Box::new(g)), choice, Some(state.clone())))
        }
        Err(e) if backend == Backend::Auto => {
            let choice = cpu_choice(format!("auto: no usable GPU ({e}); using the CPU"));
            let cpu = CpuRenderer::new(&h, &field)?;
            Ok((Renderer::Cpu(Box::new(cpu)), choice, None))
        }
        Err(e) => Err(anyhow::anyhow!("--backend gpu: {e}")),
    }
}

impl Frames {
    /// The renderer of `field` of `h` that `backend` asks for, on the window's device
    /// (`state`) when it runs on the GPU.
    pub fn new(
        backend: Backend,
        state: Option<&RenderState>,
        h: &Hierarchy,
        field: &str,
    ) -> anyhow::Result<Frames> {
        let cpu = CpuRenderer::new(h, field)?;
        let (renderer, choice, gpu) = make_renderer(backend, state, cpu)?;
        let output = match gpu {
            Some(state) => Output::Gpu {
                state,
                textures: Vec::new(),
            },
            None => Output::Cpu { texture: None },
        };
        Ok(Frames {
            renderer,
            choice,
            output,
            optics: None,
            exposure: 1.0,
            coarse: Coarse::new(),
        })
    }

    /// The data shown.
    pub fn hierarchy(&self) -> &Hierarchy {
        self.renderer.cpu().hierarchy()
    }

    /// Which backend runs, and why.
    pub fn choice(&self) -> &BackendChoice {
        &self.choice
    }

    /// The field the renderer was built for.
    pub fn field(&self) -> &str {
        self.renderer.cpu().field_name()
    }

    /// Build the renderer for `field` again, on the same backend.
    pub fn set_field(&mut self, h: &Hierarchy, field: &str) -> anyhow::Result<()> {
        let cpu = CpuRenderer::new(h, field)?;
        self.renderer = match &self.output {
            Output::Gpu { state, .. } => {
                let ctx = GpuContext::from_device(
                    state.device.clone(),
                    state.queue.clone(),
                    state.adapter.get_info(),
                )?;
                let g = GpuRenderer::with_options(ctx, cpu, GpuOptions::default())?;
                Renderer::Gpu(Box::new(g))
            }
            Output::Cpu { .. } => Renderer::Cpu(Box::new(cpu)),
        };
        self.optics = None;
        self.coarse = Coarse::new();
        Ok(())
    }

    /// The minimum and maximum of the scene's field (bricks already built), where the
    /// renderer has them.
    pub fn data_range(&self, scene: &Scene) -> Option<[f64; 2]> {
        let cpu = self.renderer.cpu();
        let field = cpu.hierarchy().field_index(&scene.field).ok()?;
        let bricks = cpu.field_bricks(field, ValueSpace::Linear).ok()?;
        Some(bricks.data_range())
    }

    /// The transfer function compiled for the renderer's data, kept while it is the same.
    fn optics(&mut self, tf: &TransferFunction) -> anyhow::Result<Optics> {
        if let Some((t, o)) = &self.optics
            && t == tf
        {
            return Ok(o.clone());
        }
        let o = self.renderer.optics(tf)?;
        self.optics = Some((tf.clone(), o.clone()));
        Ok(o)
    }

    /// Render `scene` at `quality` for a view of the scene's image size and show it;
    /// with `auto_exposure`, a full-quality frame measures the exposure it is shown
    /// with (reduced frames keep the last one, so the picture does not flicker while
    /// moving). Returns what is shown and whether the exposure changed enough that
    /// the frame should be drawn again (only on the GPU, where the exposure is
    /// measured after the frame is drawn).
    pub fn render(
        &mut self,
        ctx: &egui::Context,
        scene: &Scene,
        quality: Quality,
        auto_exposure: bool,
    ) -> anyhow::Result<(Shown, bool)> {
        if self.field() != scene.field {
            let h = self.renderer.cpu().hierarchy().clone();
            self.set_field(&h, &scene.field)?;
        }
        let optics = self.optics(&scene.transfer_function)?;
        let (w, h) = quality.size(scene.image.width, scene.image.height);
        let measure = auto_exposure && quality == Quality::Full;
        if !auto_exposure {
            self.exposure = scene.tone_map.exposure;
        }
        let tone = ToneMap {
            exposure: self.exposure,
            ..scene.tone_map
        };
        let size = [w, h];
        // --- The level cap of reduced frames (coarse.rs; issue 16). ---
        let gpu = match &self.output {
            Output::Gpu { state, .. } => Some(state.clone()),
            Output::Cpu { .. } => None,
        };
        let (renderer, capped) = match quality.tolerance() {
            Some(tol) => match self.coarse.renderer(
                self.renderer.cpu(),
                &scene.transfer_function,
                &optics,
                tol,
                |cpu| coarse::on_backend(gpu.as_ref(), cpu),
            )? {
                Some((r, c)) => (r, Some(c)),
                None => (&mut self.renderer, None),
            },
            None => (&mut self.renderer, None),
        };
        // --- end of the level cap. ---
        match (renderer, &mut self.output) {
            (Renderer::Gpu(g), Output::Gpu { state, textures }) => {
                let slot = gpu_texture(state, textures, quality, size);
                let frame = g.prepare(&scene.camera, w, h, &optics, &scene.render)?;
                let device = &state.device;
                let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("amray view frame"),
                });
                let target = Target::Texture {
                    texture: &textures[slot].texture,
                    tone,
                };
                g.encode(&frame, &mut enc, target)?;
                state.queue.submit([enc.finish()]);
                let again = if measure {
                    // Reading the frame back waits for it too.
                    let (image, _) = g.read_back(&frame)?;
                    let e = Exposure::Auto.resolve(&image);
                    let again = (e / self.exposure - 1.0).abs() > EXPOSURE_TOLERANCE;
                    self.exposure = e;
                    again
                } else {
                    // Wait for the frame, so that the frame time is the GPU's.
                    let _ = device.poll(wgpu::PollType::wait_indefinitely());
                    false
                };
                let shown = Shown {
                    texture: textures[slot].id,
                    size,
                    quality,
                    capped,
                };
                Ok((shown, again))
            }
            (renderer, Output::Cpu { texture }) => {
                let (image, _) = renderer.render(&scene.camera, w, h, &optics, &scene.render)?;
                if measure {
                    self.exposure = Exposure::Auto.resolve(&image);
                }
                let tone = ToneMap {
                    exposure: self.exposure,
                    ..tone
                };
                let id = upload(ctx, texture, &image, &tone);
                Ok((
                    Shown {
                        texture: id,
                        size,
                        quality,
                        capped,
                    },
                    false,
                ))
            }
            // The GPU output is made only for the GPU ray caster, and the viewer makes no
            // slice renderer; an error rather than a panic should that change.
            (
                Renderer::Cpu(_) | Renderer::SlicesGpu(..) | Renderer::SlicesCpu(..),
                Output::Gpu { .. },
            ) => {
                anyhow::bail!("the viewer's GPU output needs the GPU ray caster")
            }
        }
    }

    /// The full-quality frame of `scene` as an image (for a screenshot), rendered as
    /// `amray render --scene` renders it on this backend.
    pub fn full_image(&mut self, scene: &Scene) -> anyhow::Result<Image> {
        let optics = self.optics(&scene.transfer_function)?;
        let (image, _) = self.renderer.render(
            &scene.camera,
            scene.image.width,
            scene.image.height,
            &optics,
            &scene.render,
        )?;
        Ok(image)
    }
}

/// The index of the texture for frames of `quality`, (re)made at `size` and registered
/// with egui: one per quality, so that a reduced frame never resizes the full one's.
fn gpu_texture(
    state: &RenderState,
    textures: &mut Vec<GpuTexture>,
    quality: Quality,
    size: [u32; 2],
) -> usize {
    let slot = usize::from(quality == Quality::Full);
    while textures.len() <= slot {
        textures.push(new_texture(state, [1, 1], None));
    }
    if textures[slot].size != size {
        let old = textures[slot].id;
        textures[slot] = new_texture(state, size, Some(old));
    }
    slot
}

fn new_texture(state: &RenderState, size: [u32; 2], reuse: Option<egui::TextureId>) -> GpuTexture {
    let texture = display_texture(&state.device, size[0], size[1]);
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let mut renderer = state.renderer.write();
    let id = match reuse {
        Some(id) => {
            renderer.update_egui_texture_from_wgpu_texture(
                &state.device,
                &view,
                wgpu::FilterMode::Linear,
                id,
            );
            id
        }
        None => renderer.register_native_texture(&state.device, &view, wgpu::FilterMode::Linear),
    };
    GpuTexture { texture, id, size }
}

/// Upload a CPU frame into the egui texture (made on first use).
fn upload(
    ctx: &egui::Context,
    texture: &mut Option<egui::TextureHandle>,
    image: &Image,
    tone: &ToneMap,
) -> egui::TextureId {
    let size = [image.width() as usize, image.height() as usize];
    let pixels = egui::ColorImage::from_rgb(size, &to_rgb8(image, tone));
    let options = egui::TextureOptions::LINEAR;
    match texture {
        Some(t) => t.set(pixels, options),
        None => *texture = Some(ctx.load_texture("amray view", pixels, options)),
    }
    texture.as_ref().map(|t| t.id()).expect("set above")
}
