//! The window's side of a frame: the texture on screen. A CPU frame's bytes are
//! uploaded into one egui texture; a GPU frame arrives as its own texture, and the one it
//! replaces goes back to the render thread's pool, so the texture shown is never the
//! one being drawn into. The last frame stays on screen until a newer one arrives
//! (stale or not: no flicker to black while the next renders).

use std::sync::PoisonError;

use eframe::egui;

use crate::coarse::Capped;
use crate::frames::{Drawn, GpuTexture, Picture, TexturePool};
use crate::progressive::Quality;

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

/// The textures the window shows frames with.
pub struct Display {
    cpu: Option<egui::TextureHandle>,
    gpu: Option<GpuTexture>,
    pool: TexturePool,
    /// What is on screen, if anything.
    pub shown: Option<Shown>,
}

impl Display {
    /// Nothing shown yet; GPU textures go back to `pool`.
    pub fn new(pool: TexturePool) -> Display {
        Display {
            cpu: None,
            gpu: None,
            pool,
            shown: None,
        }
    }

    /// Show `drawn` from now on.
    pub fn show(&mut self, ctx: &egui::Context, drawn: Drawn) {
        let texture = match drawn.picture {
            Picture::Cpu(pixels) => {
                let options = egui::TextureOptions::LINEAR;
                match &mut self.cpu {
                    Some(t) => t.set(pixels, options),
                    None => self.cpu = Some(ctx.load_texture("amray view", pixels, options)),
                }
                self.cpu.as_ref().map(|t| t.id()).expect("set above")
            }
            Picture::Gpu(t) => {
                let id = t.id;
                if let Some(old) = self.gpu.replace(t) {
                    self.pool
                        .lock()
                        .unwrap_or_else(PoisonError::into_inner)
                        .push(old);
                }
                id
            }
        };
        self.shown = Some(Shown {
            texture,
            size: drawn.size,
            quality: drawn.quality,
            capped: drawn.capped,
        });
    }
}
