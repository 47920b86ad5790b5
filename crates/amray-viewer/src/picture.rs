//! The picture's area of the window: the mouse over it (drag orbits, Shift- or
//! right-drag pans, the wheel zooms) and the patch boxes drawn over it.

use eframe::egui;

use crate::camera_control;
use crate::outlines;
use crate::state::ViewerState;

/// Move the camera of `state` as the mouse over the picture asks; `view` is the
/// picture's size in pixels.
pub fn mouse(state: &mut ViewerState, ui: &egui::Ui, response: &egui::Response, view: [f64; 2]) {
    let ppp = f64::from(ui.ctx().pixels_per_point());
    if response.dragged() {
        let d = response.drag_delta();
        let (dx, dy) = (f64::from(d.x) * ppp, f64::from(d.y) * ppp);
        let shift = ui.input(|i| i.modifiers.shift);
        if shift || response.dragged_by(egui::PointerButton::Secondary) {
            state.move_camera(|c| camera_control::pan(c, dx, dy, view[0], view[1]));
        } else if dx != 0.0 || dy != 0.0 {
            state.move_camera(|c| camera_control::orbit(c, dx, dy));
        }
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            state.move_camera(|c| camera_control::zoom(c, f64::from(scroll)));
        }
    }
}

/// Draw the patch boxes of the data in `state` over the picture `rect` of `size`
/// pixels, in the painter's points; a note for the status bar when some were left out
/// or they could not be drawn.
pub fn draw_boxes(
    state: &ViewerState,
    ui: &egui::Ui,
    rect: egui::Rect,
    size: [u32; 2],
) -> Option<String> {
    let camera = state.scene().camera;
    let (segments, left_out) = match outlines::patch_outlines(state.hierarchy(), &camera, size) {
        Ok(o) => o,
        Err(e) => return Some(format!("boxes: {e}")),
    };
    let ppp = ui.ctx().pixels_per_point();
    let at = |p: [f64; 2]| rect.min + egui::vec2(p[0] as f32 / ppp, p[1] as f32 / ppp);
    let painter = ui.painter_at(rect);
    for (a, b, [r, g, bl]) in segments {
        let stroke = egui::Stroke::new(1.0, egui::Color32::from_rgb(r, g, bl));
        painter.line_segment([at(a), at(b)], stroke);
    }
    (left_out > 0).then(|| {
        format!(
            "boxes: the first {} patches shown, {left_out} more left out",
            outlines::MAX_PATCHES
        )
    })
}
