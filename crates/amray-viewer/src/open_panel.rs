//! The side panel's Data section: a path (or a pattern for a time series) to open
//! instead, the field to open it with, chosen from the fields of the data shown, and
//! the Open button. Opening itself is [`crate::open`]'s.

use eframe::egui;

/// What the Data section edits.
#[derive(Clone, Debug, Default)]
pub struct OpenPanel {
    /// The path or pattern typed.
    pub path: String,
    /// The field chosen (empty: the dataset's default).
    pub field: String,
}

impl OpenPanel {
    /// Draw the section, `fields` being those of the data shown; true when Open was
    /// clicked (or Enter pressed in the path field).
    pub fn show(&mut self, ui: &mut egui::Ui, fields: &[String]) -> bool {
        ui.label("path, or a pattern for a time series");
        let edit = ui.add(
            egui::TextEdit::singleline(&mut self.path)
                .hint_text("out/plt* or DD0010/DD0010")
                .desired_width(f32::INFINITY),
        );
        let entered = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        let mut clicked = false;
        ui.horizontal(|ui| {
            let shown = if self.field.is_empty() {
                "default"
            } else {
                self.field.as_str()
            };
            egui::ComboBox::new("open-field", "field")
                .selected_text(shown)
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut self.field, String::new(), "default");
                    for f in fields {
                        ui.selectable_value(&mut self.field, f.clone(), f.as_str());
                    }
                });
            clicked = ui.button("Open").clicked();
        });
        (clicked || entered) && !self.path.trim().is_empty()
    }
}
