//! The window: eframe's app over the data shown ([`ViewerState`], the series and its
//! [`Playback`]) and the render thread. Each egui pass collects the render thread's
//! replies (frames, screenshots, renderers ready) without waiting, advances a playing
//! series, reads the keys and the mouse, draws the panels, commits their edits through
//! the library's checks, asks for a frame when [`Requests`] says one is due (the
//! newest request replaces one not yet started), and paints the last frame that
//! arrived. Data that cannot be opened leave the window up with the library's message
//! and the Data section to open others. Nothing here decides a rule or a default:
//! those are the library's.

use std::path::PathBuf;
use std::time::Instant;

use amray::series::Series;
use amray_gpu::{Backend, BackendChoice};
use eframe::egui;

use crate::clock::FrameClock;
use crate::display::Display;
use crate::frames::TexturePool;
use crate::jobs::{self, Job, Reply};
use crate::open::{self, OpenRequest, Opened};
use crate::open_panel::OpenPanel;
use crate::panels::{self, PanelInfo};
use crate::picture;
use crate::progressive::Quality;
use crate::requests::Requests;
use crate::saves;
use crate::series::Playback;
use crate::shortcuts::{self, Action};
use crate::state::ViewerState;
use crate::worker::Worker;

/// The message colour.
const ERROR: egui::Color32 = egui::Color32::from_rgb(255, 96, 96);

/// Data shown: the series (one output for a single dataset), the output on screen, and
/// the scene over it.
struct Loaded {
    series: Series,
    playback: Playback,
    state: ViewerState,
}

/// The window's title for the data `opened`.
pub fn title(opened: Option<&Opened>) -> String {
    match opened {
        Some(o) if o.series.outputs().len() > 1 => format!(
            "amray view: {} (+{} outputs)",
            o.state.hierarchy().origin(),
            o.series.outputs().len() - 1
        ),
        Some(o) => format!("amray view: {}", o.state.hierarchy().origin()),
        None => "amray view".to_string(),
    }
}

/// The viewer's window state.
pub struct ViewerApp {
    ctx: egui::Context,
    data: Option<Loaded>,
    worker: Worker<Job, Reply>,
    display: Display,
    /// Why nothing is shown, when no data are.
    load_error: Option<String>,
    /// What opening the data shown (or others since) said: kept until the next open,
    /// unlike the scene's messages, which the next change of the scene clears.
    open_note: Option<String>,
    open_panel: OpenPanel,
    /// The view's size asked for on the command line, for data opened later.
    size: [u32; 2],
    choice: Option<BackendChoice>,
    /// Counts the data given to the render thread.
    data_id: u64,
    /// The frames asked for, and whether one that arrives is current.
    requests: Requests,
    /// The exposure of the last frame, and the range of its field.
    exposure: f32,
    data_range: Option<[f64; 2]>,
    clock: FrameClock,
    out_dir: PathBuf,
    help: bool,
    /// The last file written, for the status bar.
    note: Option<String>,
    revision: u64,
    auto_exposure: bool,
    /// Whether the patch boxes are drawn over the picture.
    boxes: bool,
    /// Whether the render thread's end was reported.
    worker_ended: bool,
}

impl ViewerApp {
    /// The app showing `opened` (or its error), opened as `request` asked, rendering
    /// with `backend` on the window's device when it has one.
    pub fn new(
        cc: &eframe::CreationContext<'_>,
        request: OpenRequest,
        opened: Result<Opened, String>,
        backend: Backend,
        out_dir: PathBuf,
    ) -> anyhow::Result<ViewerApp> {
        let pool = TexturePool::default();
        let worker = jobs::spawn(
            backend,
            cc.wgpu_render_state.clone(),
            pool.clone(),
            cc.egui_ctx.clone(),
        )?;
        let mut app = ViewerApp {
            ctx: cc.egui_ctx.clone(),
            data: None,
            worker,
            display: Display::new(pool),
            load_error: None,
            open_note: None,
            open_panel: OpenPanel {
                path: request
                    .paths
                    .first()
                    .map(|p| p.display().to_string())
                    .unwrap_or_default(),
                field: request.field.clone().unwrap_or_default(),
            },
            size: request.size,
            choice: None,
            data_id: 0,
            requests: Requests::new(),
            exposure: 1.0,
            data_range: None,
            clock: FrameClock::default(),
            out_dir,
            help: false,
            note: None,
            revision: 0,
            auto_exposure: false,
            boxes: false,
            worker_ended: false,
        };
        app.install(opened);
        Ok(app)
    }

    /// Show `opened` from now on, or say why it could not be opened (keeping the data
    /// shown, if any).
    fn install(&mut self, opened: Result<Opened, String>) {
        let o = match opened {
            Ok(o) => o,
            Err(e) => {
                println!("error: {e}");
                match &self.data {
                    Some(_) => self.open_note = Some(e),
                    None => self.load_error = Some(e),
                }
                return;
            }
        };
        self.ctx
            .send_viewport_cmd(egui::ViewportCommand::Title(title(Some(&o))));
        self.give_data(&o.state, o.renderer);
        self.revision = o.state.revision();
        self.auto_exposure = o.state.auto_exposure;
        self.load_error = None;
        self.data = Some(Loaded {
            playback: Playback::new(o.series.outputs().len()),
            series: o.series,
            state: o.state,
        });
        if let Some(e) = &o.field_error {
            println!("error: {e}");
        }
        self.open_note = o.field_error;
        self.stale();
    }

    /// Hand the render thread the data `state` shows.
    fn give_data(&mut self, state: &ViewerState, renderer: Option<amray::render::CpuRenderer>) {
        self.data_id += 1;
        self.data_range = None;
        self.worker.queue(Job::Data {
            id: self.data_id,
            hierarchy: Box::new(state.hierarchy().clone()),
            field: state.scene().field.clone(),
            renderer: renderer.map(Box::new),
        });
    }

    /// Show the message `e` (and print it, for scripts and tests).
    fn fail(&mut self, e: String) {
        println!("error: {e}");
        match &mut self.data {
            Some(d) => d.state.set_error(e),
            None => self.load_error = Some(e),
        }
    }

    /// What the picture shows is out of date.
    fn stale(&mut self) {
        self.requests.stale(Instant::now());
    }

    /// Open what the Data section names, in place of the data shown.
    fn open_from_panel(&mut self) {
        let p = &self.open_panel;
        let size = self.data.as_ref().map_or(self.size, |d| {
            let i = d.state.scene().image;
            [i.width, i.height]
        });
        let request = OpenRequest {
            paths: vec![PathBuf::from(p.path.trim())],
            synth: None,
            field: (!p.field.is_empty()).then(|| p.field.clone()),
            size,
            field_setting: "the Data section's field menu",
        };
        let opened = open::open(&request);
        self.install(opened);
    }

    /// Show another output of the series, as `pick` chooses; the camera and the
    /// transfer function stay.
    fn pick_output(&mut self, pick: impl FnOnce(&mut Playback, Instant) -> bool) {
        let Some(d) = &mut self.data else { return };
        if !pick(&mut d.playback, Instant::now()) {
            return;
        }
        let out = &d.series.outputs()[d.playback.index()];
        // For scripts and tests, as the other lines printed.
        println!(
            "output {} of {}: {}",
            d.playback.index() + 1,
            d.playback.outputs(),
            out.label()
        );
        d.state
            .set_data(out.dataset.hierarchy.clone(), out.source.clone());
        self.revision = d.state.revision();
        let state = self.data.take().expect("matched above");
        self.give_data(&state.state, None);
        self.data = Some(state);
        self.stale();
    }

    fn act(&mut self, action: Action) {
        if action == Action::Help {
            self.help = !self.help;
            return;
        }
        let Some(d) = &mut self.data else { return };
        let s = &mut d.state;
        match action {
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
            Action::TogglePlay => d.playback.toggle_play(Instant::now()),
            Action::NextOutput => self.pick_output(|p, t| p.step(1, t)),
            Action::PreviousOutput => self.pick_output(|p, t| p.step(-1, t)),
            Action::Help => {}
        }
    }

    /// The exposure a saved scene uses: the one on screen.
    fn exposure(&self, state: &ViewerState) -> f32 {
        if state.auto_exposure {
            self.exposure
        } else {
            state.scene().tone_map.exposure
        }
    }

    /// The full-quality frame of the scene, rendered and written on the render thread.
    fn screenshot(&mut self) {
        let Some(d) = &self.data else { return };
        self.worker.queue(Job::Screenshot {
            data: self.data_id,
            scene: Box::new(d.state.scene().clone()),
            auto_exposure: d.state.auto_exposure,
            out_dir: self.out_dir.clone(),
        });
        self.note = Some("screenshot: rendering the full-quality frame".into());
    }

    fn save_scene(&mut self) {
        let Some(d) = &self.data else { return };
        let scene = d.state.scene_to_save(self.exposure(&d.state));
        let result = saves::save_scene(&self.out_dir, &scene);
        self.report("scene", result.map_err(|e| format!("{e:#}")));
    }

    fn report(&mut self, what: &str, result: Result<PathBuf, String>) {
        match result {
            Ok(path) => {
                // The line end-to-end tests wait for.
                println!("{what}: {}", path.display());
                self.note = Some(format!("{what} saved to {}", path.display()));
            }
            Err(e) => {
                self.note = None;
                self.fail(format!("{what} not saved: {e}"));
            }
        }
    }

    /// Take what the render thread sent, without waiting.
    fn replies(&mut self, ctx: &egui::Context) {
        for reply in self.worker.results() {
            match reply {
                Reply::Data { id, result } if id == self.data_id => match result {
                    Ok(choice) => {
                        if self.choice.as_ref() != Some(&choice) {
                            // The line end-to-end tests wait for first.
                            println!("{choice}");
                            self.choice = Some(choice);
                        }
                    }
                    Err(e) => self.fail(e),
                },
                Reply::Data { .. } => {}
                Reply::Frame { key, result } => self.frame(ctx, key, result),
                Reply::Saved(result) => self.report("screenshot", result),
            }
        }
        if self.worker.ended() && !self.worker_ended {
            self.worker_ended = true;
            self.fail("the render thread ended (its panic is on stderr)".into());
        }
    }

    /// A frame arrived: shown even when stale (the newer one is on its way), counted as
    /// drawn when current.
    fn frame(&mut self, ctx: &egui::Context, key: u64, result: Result<jobs::FrameOut, String>) {
        match result {
            Ok(out) => {
                let (quality, again) = (out.drawn.quality, out.drawn.again);
                self.display.show(ctx, out.drawn);
                self.exposure = out.exposure;
                self.data_range = out.data_range.or(self.data_range);
                self.clock.record(quality, out.seconds, Instant::now());
                let current = self.requests.arrived(key, quality, again);
                if let (true, Quality::Full, false, Some(d)) =
                    (current, quality, again, &mut self.data)
                {
                    d.playback.drawn_full();
                }
            }
            Err(e) => {
                if self.requests.failed(key) {
                    self.fail(e);
                }
            }
        }
    }

    /// Ask for the frame that is due, unless it was asked for already.
    fn request_frame(&mut self) {
        let Some(d) = &self.data else { return };
        let Some((key, quality)) = self.requests.due(Instant::now()) else {
            return;
        };
        self.worker.latest(Job::Frame {
            key,
            data: self.data_id,
            scene: Box::new(d.state.scene().clone()),
            quality,
            auto_exposure: d.state.auto_exposure,
        });
    }

    /// Wake up when a frame or the next output becomes due; a frame asked for wakes the
    /// window itself when it arrives.
    fn schedule(&self, ctx: &egui::Context) {
        let Some(d) = &self.data else { return };
        let now = Instant::now();
        for wait in [self.requests.wake_in(now), d.playback.wake_in(now)]
            .into_iter()
            .flatten()
        {
            ctx.request_repaint_after(wait);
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

    fn status(&mut self, ui: &mut egui::Ui) {
        let now = Instant::now();
        // One line, so that a long message never changes the picture's size.
        ui.horizontal(|ui| {
            match &self.choice {
                Some(c) => ui.label(c.to_string()),
                None => ui.label("renderer: starting"),
            };
            ui.separator();
            if let Some(s) = &self.display.shown {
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
        if let Some(e) = &self.open_note {
            ui.colored_label(ERROR, e);
        }
        if let Some(e) = self.data.as_ref().and_then(|d| d.state.error()) {
            ui.colored_label(ERROR, e);
        }
    }

    /// The series bar: play or pause, the output slider and the output's label.
    fn series_bar(&mut self, ui: &mut egui::Ui) {
        let Some(d) = &self.data else { return };
        let (index, len, playing) = (
            d.playback.index(),
            d.playback.outputs(),
            d.playback.playing(),
        );
        let label = d.series.outputs()[index].label();
        let mut actions = Vec::new();
        // Numbered from 1, as the label "of N" counts.
        let mut pick = index + 1;
        ui.horizontal(|ui| {
            let play = ui.button(if playing { "Pause" } else { "Play" });
            if play.clicked() {
                // Else Space would press the focused button as well as play.
                play.surrender_focus();
                actions.push(Action::TogglePlay);
            }
            ui.add(egui::Slider::new(&mut pick, 1..=len).text(format!("of {len}")));
            ui.label(label);
        });
        if pick != index + 1 {
            self.pick_output(|p, t| p.go_to(pick - 1, t));
        }
        for a in actions {
            self.act(a);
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
        let Some(d) = &mut self.data else {
            let e = self.load_error.as_deref().unwrap_or("no data");
            let text = format!("{e}\n\nOpen another dataset in the Data section on the left.");
            ui.painter().text(
                rect.left_top() + egui::vec2(16.0, 16.0),
                egui::Align2::LEFT_TOP,
                text,
                egui::FontId::proportional(16.0),
                ERROR,
            );
            return;
        };
        let ppp = ui.ctx().pixels_per_point();
        let (w, h) = (
            (rect.width() * ppp).round().max(1.0) as u32,
            (rect.height() * ppp).round().max(1.0) as u32,
        );
        d.state.resize(w, h);
        picture::mouse(&mut d.state, ui, &response, [f64::from(w), f64::from(h)]);
        self.commit();
        self.request_frame();
        if let Some(s) = &self.display.shown {
            let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
            ui.painter()
                .image(s.texture, rect, uv, egui::Color32::WHITE);
        }
        let Some(d) = &self.data else { return };
        if d.series.outputs().len() > 1 {
            let label = d.series.outputs()[d.playback.index()].label();
            ui.painter().text(
                rect.left_top() + egui::vec2(8.0, 8.0),
                egui::Align2::LEFT_TOP,
                label,
                egui::FontId::proportional(16.0),
                egui::Color32::WHITE,
            );
        }
        if self.boxes
            && let Some(n) = picture::draw_boxes(&d.state, ui, rect, [w, h])
        {
            self.note = Some(n);
        }
    }

    /// Take the panels' edits, and note any change of the scene or the exposure mode.
    fn commit(&mut self) {
        let Some(d) = &mut self.data else { return };
        d.state.commit();
        let mut stale = false;
        if self.auto_exposure != d.state.auto_exposure {
            if !d.state.auto_exposure {
                // Keep the picture's brightness: the fixed exposure starts at the measured.
                let e = self.exposure;
                d.state.edit(|s| s.tone_map.exposure = e);
            }
            self.auto_exposure = d.state.auto_exposure;
            stale = true;
        }
        if self.revision != d.state.revision() {
            self.revision = d.state.revision();
            stale = true;
        }
        if stale {
            self.stale();
        }
    }

    /// The side panel: the Data section, then the scene's controls when data are shown.
    fn side_panel(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let fields = self
            .data
            .as_ref()
            .map(|d| d.state.hierarchy().fields().to_vec())
            .unwrap_or_default();
        let open = egui::CollapsingHeader::new("Data")
            .default_open(true)
            .show(ui, |ui| self.open_panel.show(ui, &fields))
            .body_returned
            .unwrap_or(false);
        if open {
            self.open_from_panel();
        }
        let info = PanelInfo {
            data_range: self.data_range,
            exposure: self.exposure,
        };
        match &mut self.data {
            Some(d) => panels::controls(ui, &mut d.state, &info),
            None => Vec::new(),
        }
    }
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.replies(&ctx);
        let due = self
            .data
            .as_mut()
            .and_then(|d| d.playback.tick(Instant::now()));
        if let Some(i) = due {
            // `tick` stepped already; the data follow.
            self.pick_output(|p, t| {
                p.go_to(i, t);
                true
            });
        }
        self.keys(&ctx);
        egui::Panel::bottom("status").show(ui, |ui| self.status(ui));
        let actions = egui::Panel::left("controls")
            .default_size(270.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .show(ui, |ui| self.side_panel(ui))
                    .inner
            })
            .inner;
        for a in actions {
            self.act(a);
        }
        if self
            .data
            .as_ref()
            .is_some_and(|d| d.series.outputs().len() > 1)
        {
            egui::Panel::top("series").show(ui, |ui| self.series_bar(ui));
        }
        egui::CentralPanel::default().show(ui, |ui| self.picture(ui));
        self.help_window(&ctx);
        self.schedule(&ctx);
    }
}
