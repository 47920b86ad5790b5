//! The side panel's widgets: camera, transfer function, physical model, sampling and
//! exposure. They edit the state's draft only; the app commits it through the library's
//! checks after drawing them. Buttons that act (reset, axis views, screenshot, ...) are
//! returned as the shortcuts' [`Action`]s, so a button and its key do one thing.
//! The colormap's opacity curve editor is `opacity_editor` (its maths `opacity_curve`,
//! its histogram `histogram_cache`).

mod histogram_cache;
mod opacity_curve;
mod opacity_editor;

use amray::brick::Histogram;
use amray::camera::{Axis, Lens};
use amray::optics::{COLORMAP_NAMES, Scale, TransferFunction};
use amray::render::Interpolation;
use eframe::egui;

use crate::shortcuts::Action;
use crate::state::{TF_KINDS, ViewerState};

/// What the panels need besides the state: the range of the field the transfer
/// function samples (a manual range starts there) and the exposure on screen.
pub struct PanelInfo {
    /// The field's minimum and maximum, when known.
    pub data_range: Option<[f64; 2]>,
    /// The exposure the last full-quality frame was shown with.
    pub exposure: f32,
}

/// Draw the side panel's widgets; the actions its buttons asked for.
pub fn controls(ui: &mut egui::Ui, state: &mut ViewerState, info: &PanelInfo) -> Vec<Action> {
    let mut actions = Vec::new();
    egui::CollapsingHeader::new("Camera")
        .default_open(true)
        .show(ui, |ui| camera(ui, state, &mut actions));
    egui::CollapsingHeader::new("Transfer function")
        .default_open(true)
        .show(ui, |ui| transfer_function(ui, state, info));
    egui::CollapsingHeader::new("Sampling")
        .default_open(true)
        .show(ui, |ui| sampling(ui, state));
    egui::CollapsingHeader::new("Exposure")
        .default_open(true)
        .show(ui, |ui| exposure(ui, state, info));
    ui.separator();
    ui.horizontal(|ui| {
        for (label, action) in [
            ("Screenshot", Action::Screenshot),
            ("Save scene", Action::SaveScene),
            ("Help", Action::Help),
        ] {
            if ui.button(label).clicked() {
                actions.push(action);
            }
        }
    });
    actions
}

fn camera(ui: &mut egui::Ui, state: &mut ViewerState, actions: &mut Vec<Action>) {
    ui.horizontal(|ui| {
        for (label, action) in [
            ("Reset", Action::Reset),
            ("X", Action::AxisView(Axis::X)),
            ("Y", Action::AxisView(Axis::Y)),
            ("Z", Action::AxisView(Axis::Z)),
        ] {
            if ui.button(label).clicked() {
                actions.push(action);
            }
        }
    });
    let perspective = matches!(state.draft.camera.lens, Lens::Perspective { .. });
    let other = if perspective {
        "Orthographic"
    } else {
        "Perspective"
    };
    if ui.button(format!("Switch to {other}")).clicked() {
        actions.push(Action::ToggleLens);
    }
    if let Lens::Perspective { fov_y } = &mut state.draft.camera.lens {
        ui.add(egui::Slider::new(fov_y, 1.0..=150.0).text("field of view (°)"));
        state.fov_y = *fov_y;
    }
}

fn field_menu(ui: &mut egui::Ui, id: &str, label: &str, fields: &[String], value: &mut String) {
    egui::ComboBox::new(id, label)
        .selected_text(value.as_str())
        .show_ui(ui, |ui| {
            for f in fields {
                ui.selectable_value(value, f.clone(), f.as_str());
            }
        });
}

fn transfer_function(ui: &mut egui::Ui, state: &mut ViewerState, info: &PanelInfo) {
    let mut kind = state.draft.transfer_function.name();
    egui::ComboBox::new("tf-kind", "kind")
        .selected_text(kind)
        .show_ui(ui, |ui| {
            for k in TF_KINDS {
                ui.selectable_value(&mut kind, k, k);
            }
        });
    if kind != state.draft.transfer_function.name() {
        state.set_tf_kind(kind);
    }
    let fields = state.hierarchy().fields().to_vec();
    let histogram = match &state.draft.transfer_function {
        TransferFunction::Colormap(_) => Some(editor_histogram(ui, state)),
        _ => None,
    };
    let draft = &mut state.draft;
    match &mut draft.transfer_function {
        TransferFunction::Projection => {
            field_menu(ui, "field", "field", &fields, &mut draft.field);
        }
        TransferFunction::Colormap(c) => {
            field_menu(ui, "field", "field", &fields, &mut draft.field);
            ui.horizontal(|ui| {
                ui.radio_value(&mut c.scale, Scale::Linear, "linear");
                ui.radio_value(&mut c.scale, Scale::Log, "log");
            });
            let mut auto = c.range.is_none();
            ui.checkbox(&mut auto, "range: the field's min and max");
            match (auto, &mut c.range) {
                (true, range) => *range = None,
                (false, None) => c.range = Some(info.data_range.unwrap_or([0.0, 1.0])),
                (false, Some([lo, hi])) => {
                    ui.horizontal(|ui| {
                        ui.label("range");
                        let (slo, shi) = (relative_speed(*lo), relative_speed(*hi));
                        ui.add(egui::DragValue::new(lo).speed(slo));
                        ui.add(egui::DragValue::new(hi).speed(shi));
                    });
                }
            }
            egui::ComboBox::new("colormap", "colormap")
                .selected_text(c.colormap.as_str())
                .show_ui(ui, |ui| {
                    for name in COLORMAP_NAMES {
                        ui.selectable_value(&mut c.colormap, name.to_string(), *name);
                    }
                });
            ui.horizontal(|ui| {
                ui.label("opacity scale");
                ui.add(egui::DragValue::new(&mut c.opacity_scale).speed(0.1));
            });
            let histogram = match &histogram {
                Some(Ok(h)) => Ok(h),
                Some(Err(e)) => Err(e.as_str()),
                None => Err("none"),
            };
            opacity_editor::show(ui, &mut c.opacity, &c.colormap, histogram);
        }
        TransferFunction::Physical(p) => {
            field_menu(ui, "density", "density", &fields, &mut p.density_field);
            field_menu(
                ui,
                "temperature",
                "temperature",
                &fields,
                &mut p.temperature_field,
            );
            ui.horizontal(|ui| {
                ui.label("emission scale");
                ui.add(egui::DragValue::new(&mut p.emission_scale).speed(0.05));
            });
            ui.horizontal(|ui| {
                ui.label("absorption scale");
                ui.add(egui::DragValue::new(&mut p.absorption_scale).speed(0.05));
            });
        }
    }
}

/// The histogram the opacity editor draws, from the cache: of the scene's colormap
/// (what is drawn) where it has one, else of the draft's.
fn editor_histogram(ui: &egui::Ui, state: &ViewerState) -> Result<Histogram, String> {
    let scene = state.scene();
    let (field, tf) = match (&scene.transfer_function, &state.draft.transfer_function) {
        (TransferFunction::Colormap(c), _) => (&scene.field, c),
        (_, TransferFunction::Colormap(c)) => (&state.draft.field, c),
        _ => return Err("no colormap".into()),
    };
    let key = histogram_cache::Key {
        origin: state.hierarchy().origin().to_string(),
        field: field.clone(),
        scale: tf.scale,
        range: tf.range,
    };
    let cache = histogram_cache::shared(ui.ctx());
    let mut cache = cache
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    cache
        .get(state.hierarchy(), &key)
        .cloned()
        .map_err(str::to_string)
}

/// A drag speed of about a hundredth of the value, so that ranges spanning decades
/// can be dragged.
fn relative_speed(v: f64) -> f64 {
    (v.abs() * 0.01).max(1e-6)
}

fn sampling(ui: &mut egui::Ui, state: &mut ViewerState) {
    let r = &mut state.draft.render;
    ui.horizontal(|ui| {
        ui.label("step (cells)");
        ui.add(egui::DragValue::new(&mut r.step).speed(0.01));
    });
    ui.horizontal(|ui| {
        ui.radio_value(&mut r.interpolation, Interpolation::Trilinear, "trilinear");
        ui.radio_value(&mut r.interpolation, Interpolation::Nearest, "nearest");
    });
    ui.horizontal(|ui| {
        ui.label("termination opacity");
        ui.add(egui::DragValue::new(&mut r.termination).speed(0.001));
    });
    ui.checkbox(&mut r.skip_empty, "skip empty space");
}

fn exposure(ui: &mut egui::Ui, state: &mut ViewerState, info: &PanelInfo) {
    ui.checkbox(&mut state.auto_exposure, "auto (99.5th percentile to 1)");
    if state.auto_exposure {
        ui.label(format!("measured: {:.4}", info.exposure));
    } else {
        ui.horizontal(|ui| {
            ui.label("exposure");
            let e = &mut state.draft.tone_map.exposure;
            let speed = relative_speed(f64::from(*e));
            ui.add(egui::DragValue::new(e).speed(speed));
        });
    }
}
