//! The window: eframe's app over [`ViewerState`] and [`Frames`]. Each egui pass reads
//! the keys and the mouse, draws the panels, commits their edits through the library's
//! checks, renders a frame when [`Progressive`] says one is due, and paints it. Nothing
//! here decides a rule or a default: those are the library's.

use std::path::PathBuf;
use std::time::Instant;

use amray::image::{Exposure, ToneMap};
use amray_gpu::Backend;
use eframe::egui;

use crate::camera_control;
use crate::clock::FrameClock;
use crate::frames::{Frames, Shown};
use crate::outlines;
use crate::panels::{self, PanelInfo};
use crate::progressive::{Progressive, Quality};
use crate::saves;
use crate::shortcuts::{self, Action};
use crate::state::ViewerState;

/// The viewer's window state.
pub struct ViewerApp {
    state: ViewerState,
    frames: Frames,
    progressive: Progressive,
    shown: Option<Shown>,
    clock: FrameClock,
    out_dir: PathBuf,
    help: bool,
    /// The last file written, for the status bar.
    note: Option<String>,
    revision: u64,
    auto_exposure: bool,
    /// Whether the patch boxes are drawn over the picture.
    boxes: bool,
}

impl ViewerApp {
    /// The app over `state`, rendering with `backend` on the window's device when it has
    /// one.
    pub fn new(
        cc: &eframe::CreationContext<'_>,
        state: ViewerState,
        backend: Backend,
        out_dir: PathBuf,
    ) -> anyhow::Result<ViewerApp> {
        let frames = Frames::new(
            backend,
            cc.wgpu_render_state.as_ref(),
            state.hierarchy(),
            &state.scene().field,
        )?;
        println!("{}", frames.choice());
        Ok(ViewerApp {
            revision: state.revision(),
            auto_exposure: state.auto_exposure,
            boxes: false,
            state,
            frames,
            progressive: Progressive::new(),
            shown: None,
            clock: FrameClock::default(),
            out_dir,
            help: false,
            note: None,
        })
    }

    fn act(&mut self, action: Action) {
        let s = &mut self.state;
        match action {
            Action::Help => self.help = !self.help,
            Action::Reset => {
                s.reset_camera();
            }
            Action::AxisView(axis) => {
                s.axis_view(axis);
            }
            Action::ToggleLens => {
                s.toggle_lens();
            }
            Action::ToggleAutoExposure => s.auto_exposure = !s.auto_exposure,
            Action::Screenshot => self.screenshot(),
            Action::SaveScene => self.save_scene(),
            Action::ToggleBoxes => self.boxes = !self.boxes,
        }
    }

    /// The exposure a saved scene or screenshot uses: the one on screen.
    fn exposure(&self) -> f32 {
        if self.state.auto_exposure {
            self.frames.exposure
        } else {
            self.state.scene().tone_map.exposure
        }
    }

    fn screenshot(&mut self) {
        let scene = self.state.scene().clone();
        let result = self.frames.full_image(&scene).and_then(|image| {
            let exposure = if self.state.auto_exposure {
                Exposure::Auto.resolve(&image)
            } else {
                scene.tone_map.exposure
            };
            let tone = ToneMap {
                exposure,
                ..scene.tone_map
            };
            saves::screenshot(&self.out_dir, &image, &tone)
        });
        self.report("screenshot", result);
    }

    fn save_scene(&mut self) {
        let scene = self.state.scene_to_save(self.exposure());
        let result = saves::save_scene(&self.out_dir, &scene);
        self.report("scene", result);
    }

    fn report(&mut self, what: &str, result: anyhow::Result<PathBuf>) {
        match result {
            Ok(path) => {
                // The line end-to-end tests wait for.
                println!("{what}: {}", path.display());
                self.note = Some(format!("{what} saved to {}", path.display()));
            }
            Err(e) => self.state.set_error(format!("{what} not saved: {e:#}")),
        }
    }

    fn keys(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let events = ctx.input(|i| i.events.clone());
        for event in events {
            let action = match event {
                egui::Event::Key {
                    key,
                    pressed: true,
                    repeat: false,
                    modifiers,
                    ..
                } => shortcuts::action(key, modifiers.command),
                // `?` arrives as text on most layouts, not as its own key.
                egui::Event::Text(t) if t == "?" => Some(Action::Help),
                _ => None,
            };
            if let Some(a) = action {
                self.act(a);
            }
        }
    }

    /// The mouse over the picture: drag orbits, Shift- or right-drag pans, the wheel
    /// zooms; sizes in pixels.
    fn mouse(&mut self, ui: &egui::Ui, response: &egui::Response, view: [f64; 2]) {
        let ppp = f64::from(ui.ctx().pixels_per_point());
        if response.dragged() {
            let d = response.drag_delta();
            let (dx, dy) = (f64::from(d.x) * ppp, f64::from(d.y) * ppp);
            let shift = ui.input(|i| i.modifiers.shift);
            if shift || response.dragged_by(egui::PointerButton::Secondary) {
                self.state
                    .move_camera(|c| camera_control::pan(c, dx, dy, view[0], view[1]));
            } else if dx != 0.0 || dy != 0.0 {
                self.state.move_camera(|c| camera_control::orbit(c, dx, dy));
            }
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.state
                    .move_camera(|c| camera_control::zoom(c, f64::from(scroll)));
            }
        }
    }

    /// Render a frame if one is due.
    fn render(&mut self, ctx: &egui::Context) {
        let now = Instant::now();
        let Some(quality) = self.progressive.next(now) else {
            return;
        };
        let start = Instant::now();
        let scene = self.state.scene().clone();
        match self
            .frames
            .render(ctx, &scene, quality, self.state.auto_exposure)
        {
            Ok((shown, again)) => {
                self.shown = Some(shown);
                self.clock
                    .record(quality, start.elapsed().as_secs_f64(), Instant::now());
                // A new exposure measured after a GPU frame: draw the full frame again.
                self.progressive
                    .drawn(if again { Quality::Reduced } else { quality });
            }
            Err(e) => {
                self.state.set_error(format!("{e:#}"));
                // Not again until something changes.
                self.progressive.drawn(Quality::Full);
            }
        }
    }

    fn status(&mut self, ui: &mut egui::Ui) {
        let now = Instant::now();
        // One line, so that a long message never changes the picture's size.
        ui.horizontal(|ui| {
            ui.label(self.frames.choice().to_string());
            ui.separator();
            if let Some(s) = &self.shown {
                let cap = s.capped.map(|c| format!(", {}", c.describe()));
                let cap = cap.unwrap_or_default();
                ui.label(format!(
                    "{} {}x{}{cap}",
                    s.quality.name(),
                    s.size[0],
                    s.size[1]
                ));
                ui.separator();
            }
            ui.label(self.clock.describe(now));
            if let Some(n) = &self.note {
                ui.separator();
                ui.label(n);
            }
        });
        if let Some(e) = self.state.error() {
            ui.colored_label(egui::Color32::from_rgb(255, 96, 96), e);
        }
    }

    fn help_window(&mut self, ctx: &egui::Context) {
        let mut open = self.help;
        egui::Window::new("Shortcuts")
            .open(&mut open)
            .show(ctx, |ui| {
                egui::Grid::new("keys").striped(true).show(ui, |ui| {
                    for (keys, what) in shortcuts::help_lines() {
                        ui.strong(keys);
                        ui.label(what);
                        ui.end_row();
                    }
                });
            });
        self.help = open && self.help;
    }

    fn picture(&mut self, ui: &mut egui::Ui) {
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let ppp = ui.ctx().pixels_per_point();
        let (w, h) = (
            (rect.width() * ppp).round().max(1.0) as u32,
            (rect.height() * ppp).round().max(1.0) as u32,
        );
        self.state.resize(w, h);
        self.mouse(ui, &response, [f64::from(w), f64::from(h)]);
        self.commit();
        self.render(ui.ctx());
        if let Some(s) = &self.shown {
            let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
            ui.painter()
                .image(s.texture, rect, uv, egui::Color32::WHITE);
        }
        if self.boxes {
            self.draw_boxes(ui, rect, [w, h]);
        }
    }

    /// The patch boxes over the picture `rect` of `size` pixels, in the painter's
    /// points; a failure is the status bar's message.
    fn draw_boxes(&mut self, ui: &egui::Ui, rect: egui::Rect, size: [u32; 2]) {
        let camera = self.state.scene().camera;
        let (segments, left_out) =
            match outlines::patch_outlines(self.frames.hierarchy(), &camera, size) {
                Ok(o) => o,
                Err(e) => {
                    self.note = Some(format!("boxes: {e}"));
                    return;
                }
            };
        let ppp = ui.ctx().pixels_per_point();
        let at = |p: [f64; 2]| rect.min + egui::vec2(p[0] as f32 / ppp, p[1] as f32 / ppp);
        let painter = ui.painter_at(rect);
        for (a, b, [r, g, bl]) in segments {
            let stroke = egui::Stroke::new(1.0, egui::Color32::from_rgb(r, g, bl));
            painter.line_segment([at(a), at(b)], stroke);
        }
        if left_out > 0 {
            self.note = Some(format!(
                "boxes: the first {} patches shown, {left_out} more left out",
                outlines::MAX_PATCHES
            ));
        }
    }

    /// Take the panels' edits, and note any change of the scene or the exposure mode.
    fn commit(&mut self) {
        self.state.commit();
        if self.auto_exposure != self.state.auto_exposure {
            if !self.state.auto_exposure {
                // Keep the picture's brightness: the fixed exposure starts at the measured.
                let e = self.frames.exposure;
                self.state.edit(|s| s.tone_map.exposure = e);
            }
            self.auto_exposure = self.state.auto_exposure;
            self.progressive.changed(Instant::now());
        }
        if self.revision != self.state.revision() {
            self.revision = self.state.revision();
            self.progressive.changed(Instant::now());
        }
    }
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.keys(&ctx);
        egui::Panel::bottom("status").show(ui, |ui| self.status(ui));
        let info = PanelInfo {
            data_range: self.frames.data_range(self.state.scene()),
            exposure: self.frames.exposure,
        };
        let actions = egui::Panel::left("controls")
            .default_size(270.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .show(ui, |ui| panels::controls(ui, &mut self.state, &info))
                    .inner
            })
            .inner;
        for a in actions {
            self.act(a);
        }
        egui::CentralPanel::default().show(ui, |ui| self.picture(ui));
        self.help_window(&ctx);
        if let Some(wait) = self.progressive.wake_in(Instant::now()) {
            ctx.request_repaint_after(wait);
        }
    }
}
