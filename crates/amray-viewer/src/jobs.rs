//! What the render thread does for the window: take new data (build the renderer),
//! draw a frame, take a screenshot. Frames go in the worker's latest lane (a frame
//! superseded before it starts is dropped); new data and screenshots are queued. Each
//! job names the data it was made for, and a frame for data since replaced is skipped.

use std::path::PathBuf;
use std::time::Instant;

use amray::image::{Exposure, ToneMap};
use amray::render::CpuRenderer;
use amray::{Hierarchy, Scene};
use amray_gpu::{Backend, BackendChoice};
use eframe::egui;
use eframe::egui_wgpu::RenderState;

use crate::frames::{Drawn, Frames, TexturePool};
use crate::progressive::Quality;
use crate::saves;
use crate::worker::Worker;

/// A job for the render thread.
pub enum Job {
    /// Render data `id` from now on: `renderer` when one was built already (a series'
    /// first output, whose range was fixed with it), else one of `field` of `hierarchy`.
    Data {
        /// Counts the data opened or stepped to.
        id: u64,
        /// The data.
        hierarchy: Box<Hierarchy>,
        /// The scene's field.
        field: String,
        /// A renderer of `field` of `hierarchy`, if one exists.
        renderer: Option<Box<CpuRenderer>>,
    },
    /// Draw `scene` at `quality`.
    Frame {
        /// The window's count of what it shows, returned with the frame.
        key: u64,
        /// The data it is for.
        data: u64,
        /// What to draw.
        scene: Box<Scene>,
        /// At which resolution.
        quality: Quality,
        /// Measure the exposure from a full-quality frame.
        auto_exposure: bool,
    },
    /// Write the full-quality frame of `scene` as a PNG into `out_dir`.
    Screenshot {
        /// The data it is for.
        data: u64,
        /// What to draw.
        scene: Box<Scene>,
        /// Resolve the exposure from the frame itself.
        auto_exposure: bool,
        /// Where it goes.
        out_dir: PathBuf,
    },
}

/// A frame and what the window shows beside it.
pub struct FrameOut {
    /// The frame.
    pub drawn: Drawn,
    /// The render thread's time for it.
    pub seconds: f64,
    /// The exposure it is shown with.
    pub exposure: f32,
    /// The range of the scene's field, for the range fields.
    pub data_range: Option<[f64; 2]>,
}

/// What the render thread sends back; errors are messages for the window.
pub enum Reply {
    /// The renderer of data `id` is ready (which backend, and why), or failed.
    Data {
        /// The data's count.
        id: u64,
        /// The backend, or why there is no renderer.
        result: Result<BackendChoice, String>,
    },
    /// A frame.
    Frame {
        /// The key of its job.
        key: u64,
        /// The frame or why it failed.
        result: Result<FrameOut, String>,
    },
    /// A screenshot written (its path), or why not.
    Saved(Result<PathBuf, String>),
}

/// The render thread's side: its renderer, for the data it was last given.
struct Engine {
    backend: Backend,
    state: Option<RenderState>,
    pool: TexturePool,
    frames: Option<Frames>,
    data: u64,
}

impl Engine {
    fn run(&mut self, job: Job) -> Option<Reply> {
        match job {
            Job::Data {
                id,
                hierarchy,
                field,
                renderer,
            } => {
                self.data = id;
                let result = self.set_data(&hierarchy, &field, renderer).map_err(|e| {
                    // No renderer for these data: frames for them fail, not old ones.
                    self.frames = None;
                    format!("{e:#}")
                });
                Some(Reply::Data { id, result })
            }
            Job::Frame {
                key,
                data,
                scene,
                quality,
                auto_exposure,
            } => {
                let current = self.data;
                let frames = self.frames.as_mut().filter(|_| data == current)?;
                let start = Instant::now();
                let result = frames
                    .render(&scene, quality, auto_exposure)
                    .map(|drawn| FrameOut {
                        drawn,
                        seconds: start.elapsed().as_secs_f64(),
                        exposure: frames.exposure,
                        data_range: frames.data_range(&scene),
                    })
                    .map_err(|e| format!("{e:#}"));
                Some(Reply::Frame { key, result })
            }
            Job::Screenshot {
                data,
                scene,
                auto_exposure,
                out_dir,
            } => {
                let current = self.data;
                let result = match self.frames.as_mut().filter(|_| data == current) {
                    Some(f) => screenshot(f, &scene, auto_exposure, &out_dir),
                    None => Err(anyhow::anyhow!("no renderer for the data shown")),
                };
                Some(Reply::Saved(result.map_err(|e| format!("{e:#}"))))
            }
        }
    }

    fn set_data(
        &mut self,
        h: &Hierarchy,
        field: &str,
        renderer: Option<Box<CpuRenderer>>,
    ) -> anyhow::Result<BackendChoice> {
        let cpu = match renderer {
            Some(r) => *r,
            None => CpuRenderer::new(h, field)?,
        };
        match &mut self.frames {
            Some(f) => f.set_renderer(cpu)?,
            None => {
                let f = Frames::new(self.backend, self.state.as_ref(), self.pool.clone(), cpu)?;
                self.frames = Some(f);
            }
        }
        Ok(self.frames.as_ref().expect("set above").choice().clone())
    }
}

/// The full-quality frame of `scene`, written as `amray render --scene` renders it.
fn screenshot(
    frames: &mut Frames,
    scene: &Scene,
    auto_exposure: bool,
    out_dir: &std::path::Path,
) -> anyhow::Result<PathBuf> {
    let image = frames.full_image(scene)?;
    let exposure = if auto_exposure {
        Exposure::Auto.resolve(&image)
    } else {
        scene.tone_map.exposure
    };
    let tone = ToneMap {
        exposure,
        ..scene.tone_map
    };
    saves::screenshot(out_dir, &image, &tone)
}

/// Start the render thread: it renders with `backend` (on the window's device `state`,
/// its textures in `pool`, on the GPU) and asks `ctx` for a repaint after each reply.
pub fn spawn(
    backend: Backend,
    state: Option<RenderState>,
    pool: TexturePool,
    ctx: egui::Context,
) -> std::io::Result<Worker<Job, Reply>> {
    let mut engine = Engine {
        backend,
        state,
        pool,
        frames: None,
        data: 0,
    };
    Worker::spawn(
        "amray render",
        move |job| engine.run(job),
        move || ctx.request_repaint(),
    )
}
