//! Turning the scene into a frame, on the render thread (`jobs`): the GPU renderer
//! drawing into a texture registered with egui, on the window's own device (no copy
//! through the CPU), or the CPU renderer's image tone mapped into RGB bytes for the
//! window to upload, where no adapter works or the CPU was asked for. It keeps the
//! renderer of the scene's field (rebuilt when the field or the data change), the
//! transfer function compiled for it, and the exposure the last full-quality frame was
//! shown with. GPU textures pass between the threads by value (`TexturePool`), so a
//! frame is never drawn into the texture on screen.

use std::sync::{Arc, Mutex, PoisonError};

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

/// A texture on the window's device that the GPU renderer writes. It belongs to one
/// thread at a time: the worker's pool, the worker drawing into it, or the window
/// showing it, so that the window never shows a texture a frame is being drawn into.
pub struct GpuTexture {
    texture: wgpu::Texture,
    /// The id egui draws it by.
    pub id: egui::TextureId,
    size: [u32; 2],
}

/// The textures no one shows or draws into: the window gives a texture back when it
/// shows a newer one.
pub type TexturePool = Arc<Mutex<Vec<GpuTexture>>>;

/// A frame's pixels: RGB bytes for egui to upload (CPU), or the texture the GPU drew.
pub enum Picture {
    /// Tone mapped on the worker; the window uploads it.
    Cpu(egui::ColorImage),
    /// On the window's device, ready to show.
    Gpu(GpuTexture),
}

/// A frame drawn.
pub struct Drawn {
    /// Its pixels.
    pub picture: Picture,
    /// Its size in pixels (a reduced frame is stretched over the view).
    pub size: [u32; 2],
    /// Its quality.
    pub quality: Quality,
    /// The exposure moved enough since the frame was drawn (on the GPU, where it is
    /// measured after the frame) that it should be drawn again.
    pub again: bool,
    /// How the level cap left patches out of it, if it did.
    pub capped: Option<Capped>,
}

/// Where frames go: the GPU path keeps the window's render state for its textures.
enum Output {
    Gpu {
        state: RenderState,
        pool: TexturePool,
    },
    Cpu,
}

/// The viewer's renderer, used on the render thread.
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
    /// The renderer over `cpu` that `backend` asks for, on the window's device
    /// (`state`, its textures taken from `pool`) when it runs on the GPU.
    pub fn new(
        backend: Backend,
        state: Option<&RenderState>,
        pool: TexturePool,
        cpu: CpuRenderer,
    ) -> anyhow::Result<Frames> {
        let (renderer, choice, gpu) = make_renderer(backend, state, cpu)?;
        let output = match gpu {
            Some(state) => Output::Gpu { state, pool },
            None => Output::Cpu,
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
        self.set_renderer(CpuRenderer::new(h, field)?)
    }

    /// Render with `cpu` (other data, or another field) from now on, on the same
    /// backend (on the GPU, its bricks uploaded again).
    pub fn set_renderer(&mut self, cpu: CpuRenderer) -> anyhow::Result<()> {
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
            Output::Cpu => Renderer::Cpu(Box::new(cpu)),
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
        scene: &Scene,
        quality: Quality,
        auto_exposure: bool,
    ) -> anyhow::Result<Drawn> {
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
            Output::Cpu => None,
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
            (Renderer::Gpu(g), Output::Gpu { state, pool }) => {
                let frame = g.prepare(&scene.camera, w, h, &optics, &scene.render)?;
                let slot = take_texture(state, pool, size);
                let device = &state.device;
                let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("amray view frame"),
                });
                let target = Target::Texture {
                    texture: &slot.texture,
                    tone,
                };
                if let Err(e) = g.encode(&frame, &mut enc, target) {
                    give_back(pool, slot);
                    return Err(e.into());
                }
                state.queue.submit([enc.finish()]);
                let again = if measure {
                    // Reading the frame back waits for it too.
                    let (image, _) = match g.read_back(&frame) {
                        Ok(r) => r,
                        Err(e) => {
                            give_back(pool, slot);
                            return Err(e.into());
                        }
                    };
                    let e = Exposure::Auto.resolve(&image);
                    let again = (e / self.exposure - 1.0).abs() > EXPOSURE_TOLERANCE;
                    self.exposure = e;
                    again
                } else {
                    // Wait for the frame, so that the frame time is the GPU's.
                    let _ = device.poll(wgpu::PollType::wait_indefinitely());
                    false
                };
                Ok(Drawn {
                    picture: Picture::Gpu(slot),
                    size,
                    quality,
                    again,
                    capped,
                })
            }
            (renderer, Output::Cpu) => {
                let (image, _) = renderer.render(&scene.camera, w, h, &optics, &scene.render)?;
                if measure {
                    self.exposure = Exposure::Auto.resolve(&image);
                }
                let tone = ToneMap {
                    exposure: self.exposure,
                    ..tone
                };
                let pixels = egui::ColorImage::from_rgb(
                    [image.width() as usize, image.height() as usize],
                    &to_rgb8(&image, &tone),
                );
                Ok(Drawn {
                    picture: Picture::Cpu(pixels),
                    size,
                    quality,
                    again: false,
                    capped,
                })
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

/// A texture of `size` for the next frame: a free one of that size, else a free one
/// made again at that size, else a new one registered with egui. At most a few exist:
/// the one shown, the one being drawn, and those of frames on their way.
fn take_texture(state: &RenderState, pool: &TexturePool, size: [u32; 2]) -> GpuTexture {
    let mut free = pool.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some(i) = free.iter().position(|t| t.size == size) {
        return free.swap_remove(i);
    }
    let reuse = free.pop().map(|t| t.id);
    drop(free);
    new_texture(state, size, reuse)
}

/// Return `t` to the free textures.
fn give_back(pool: &TexturePool, t: GpuTexture) {
    pool.lock().unwrap_or_else(PoisonError::into_inner).push(t);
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
