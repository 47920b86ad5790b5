//! What the viewer shows, apart from how egui draws it: the scene being rendered (always
//! one that [`Scene::check`] accepts), the draft the panels edit, the message of the last
//! refused edit, and the exposure mode. Every edit of the draft goes through
//! [`ViewerState::commit`], so an invalid value in a panel shows its message and the
//! last valid scene keeps rendering (docs/design.md §10: the rules are the library's).

use amray::camera::{Axis, Camera, Lens};
use amray::optics::physical::PhysicalTf;
use amray::optics::{ColormapTf, TransferFunction};
use amray::scene::{DataSource, ImageSize, Provenance};
use amray::{Hierarchy, Scene};

use crate::camera_control;

/// The transfer function kinds the panel offers, in its order.
pub const TF_KINDS: [&str; 3] = ["colormap", "projection", "physical"];

/// The viewer's scene and UI state.
#[derive(Clone, Debug)]
pub struct ViewerState {
    hierarchy: Hierarchy,
    /// The scene rendered: valid by construction.
    scene: Scene,
    /// What the panels edit; equal to `scene` unless the last edit was refused.
    pub draft: Scene,
    /// Why the draft was refused, as the library words it.
    refused: Option<String>,
    /// The last failure that is not a scene rule's (a renderer's error, a failed save),
    /// shown until the scene next changes.
    failure: Option<String>,
    /// Measure the exposure from each full-quality frame (else `tone_map.exposure`).
    pub auto_exposure: bool,
    /// The field of view a switch back to perspective takes.
    pub fov_y: f64,
    /// The names of the panels' widgets by scene key, for the library's messages.
    provenance: Provenance,
    /// Counts the scene's changes, so a front end knows when to render again.
    revision: u64,
}

/// The widgets by the scene keys they set, so that a refused value is named as the
/// user sees it ("the step field", not "render.step").
fn widget_provenance() -> Provenance {
    let mut p = Provenance::defaults();
    for (key, name) in [
        ("field", "the field menu"),
        ("image", "the view's size"),
        ("camera", "the camera"),
        ("camera.lens.fov_y", "the field of view slider"),
        ("transfer_function", "the transfer function panel"),
        ("transfer_function.range", "the range fields"),
        ("transfer_function.colormap", "the colormap menu"),
        ("transfer_function.opacity_scale", "the opacity scale field"),
        (
            "transfer_function.emission_scale",
            "the emission scale field",
        ),
        (
            "transfer_function.absorption_scale",
            "the absorption scale field",
        ),
        ("render.step", "the step field"),
        ("render.termination", "the termination field"),
        ("tone_map.exposure", "the exposure field"),
    ] {
        p.set(key, name);
    }
    p
}

impl ViewerState {
    /// The state of a freshly opened dataset: [`Scene::for_dataset`], the view's size
    /// `width` x `height`, auto exposure where the library's policy says so.
    pub fn new(hierarchy: Hierarchy, data: DataSource, width: u32, height: u32) -> ViewerState {
        let mut scene = Scene::for_dataset(&hierarchy, data);
        scene.image = ImageSize {
            width: width.max(1),
            height: height.max(1),
        };
        let auto_exposure = scene.auto_exposure_by_default(false);
        ViewerState {
            hierarchy,
            draft: scene.clone(),
            scene,
            refused: None,
            failure: None,
            auto_exposure,
            fov_y: Scene::OVERVIEW_FOV,
            provenance: widget_provenance(),
            revision: 0,
        }
    }

    /// The scene rendered.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The data.
    pub fn hierarchy(&self) -> &Hierarchy {
        &self.hierarchy
    }

    /// The message to show: why the draft was refused, else the last failure.
    pub fn error(&self) -> Option<&str> {
        self.refused.as_deref().or(self.failure.as_deref())
    }

    /// Show a message that is not a scene rule's (a renderer's error, a failed save)
    /// until the scene next changes.
    pub fn set_error(&mut self, message: impl Into<String>) {
        self.failure = Some(message.into());
    }

    /// Counts the scene's changes.
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Take the draft as the scene when the library accepts it (its values and the
    /// fields it names); else keep the scene and remember why. True when the scene
    /// changed.
    pub fn commit(&mut self) -> bool {
        if self.draft == self.scene {
            self.refused = None;
            return false;
        }
        let checked = self
            .draft
            .check(&self.provenance)
            .and_then(|()| self.draft.check_fields(&self.hierarchy, &self.provenance));
        match checked {
            Ok(()) => {
                self.scene = self.draft.clone();
                self.refused = None;
                self.failure = None;
                self.revision += 1;
                true
            }
            Err(e) => {
                self.refused = Some(e.to_string());
                false
            }
        }
    }

    /// Edit the draft with `f`, then [`commit`](Self::commit).
    pub fn edit(&mut self, f: impl FnOnce(&mut Scene)) -> bool {
        f(&mut self.draft);
        self.commit()
    }

    /// Change the scene and the draft alike with `f` when the library accepts the
    /// changed scene: what the mouse, the keys and the window's size change, so that
    /// they keep working while a panel holds a refused value. True when it changed.
    pub fn apply(&mut self, f: impl Fn(&mut Scene)) -> bool {
        let mut next = self.scene.clone();
        f(&mut next);
        if next == self.scene {
            return false;
        }
        match next.check(&self.provenance) {
            Ok(()) => {
                f(&mut self.draft);
                self.scene = next;
                self.failure = None;
                self.revision += 1;
                true
            }
            Err(e) => {
                self.failure = Some(e.to_string());
                false
            }
        }
    }

    /// Show the scene over other data (another output of a time series): the camera,
    /// the transfer function and every other value kept, the scene's data `data`.
    pub fn set_data(&mut self, hierarchy: Hierarchy, data: DataSource) {
        self.hierarchy = hierarchy;
        self.scene.data = data.clone();
        self.draft.data = data;
        self.revision += 1;
    }

    /// Set the camera (a drag, a key) from the scene's, through the checks.
    pub fn move_camera(&mut self, f: impl FnOnce(&Camera) -> Camera) -> bool {
        let camera = f(&self.scene.camera);
        self.apply(|s| s.camera = camera)
    }

    /// The view is `width` x `height` pixels (the full-quality frame's size, and the
    /// image size a saved scene renders).
    pub fn resize(&mut self, width: u32, height: u32) -> bool {
        let image = ImageSize {
            width: width.max(1),
            height: height.max(1),
        };
        self.apply(|s| s.image = image)
    }

    /// Back to the dataset's starting camera.
    pub fn reset_camera(&mut self) -> bool {
        let camera = Scene::for_dataset(&self.hierarchy, self.scene.data.clone()).camera;
        self.fov_y = Scene::OVERVIEW_FOV;
        self.apply(|s| s.camera = camera)
    }

    /// Look along `axis` at the whole domain, fitted to the view.
    pub fn axis_view(&mut self, axis: Axis) -> bool {
        let ImageSize { width, height } = self.scene.image;
        let camera = camera_control::axis_view(axis, self.hierarchy.geometry(), width, height);
        self.apply(|s| s.camera = camera)
    }

    /// Switch between the perspective and orthographic lenses, keeping what the
    /// look-at plane shows.
    pub fn toggle_lens(&mut self) -> bool {
        let (w, h) = (
            f64::from(self.scene.image.width),
            f64::from(self.scene.image.height),
        );
        let c = self.scene.camera;
        let camera = if matches!(c.lens, Lens::Perspective { .. }) {
            camera_control::to_orthographic(&c, w, h)
        } else {
            camera_control::to_perspective(&c, self.fov_y, w, h)
        };
        self.apply(|s| s.camera = camera)
    }

    /// Switch the transfer function to the kind `name` ([`TF_KINDS`]), with its
    /// defaults (the physical model's fields as the dataset names them).
    pub fn set_tf_kind(&mut self, name: &str) -> bool {
        if self.draft.transfer_function.name() == name {
            return false;
        }
        let tf = match name {
            "projection" => TransferFunction::Projection,
            "physical" => TransferFunction::Physical(PhysicalTf::default()),
            _ => TransferFunction::Colormap(ColormapTf::default()),
        };
        self.auto_exposure = matches!(tf, TransferFunction::Projection) || self.auto_exposure;
        self.edit(|s| s.transfer_function = tf)
    }

    /// The scene a saved file holds: the one rendered, with the exposure `exposure`
    /// the last full-quality frame was shown with (auto exposure resolved), so that
    /// `amray render --scene` reproduces the screen.
    pub fn scene_to_save(&self, exposure: f32) -> Scene {
        let mut s = self.scene.clone();
        s.tone_map.exposure = exposure;
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use amray::optics::Scale;
    use std::path::Path;

    fn state() -> ViewerState {
        let h = amray::synth::Preset::Data1
            .generate(&amray::synth::SynthOptions::default())
            .unwrap();
        ViewerState::new(h, DataSource::synth("data1", None), 320, 200)
    }

    #[test]
    fn starts_from_the_library_s_scene_at_the_view_s_size() {
        let s = state();
        let mut expected = Scene::for_dataset(s.hierarchy(), DataSource::synth("data1", None));
        expected.image = ImageSize {
            width: 320,
            height: 200,
        };
        assert_eq!(s.scene(), &expected);
        assert_eq!(s.draft, expected);
        assert!(s.error().is_none());
    }

    #[test]
    fn a_valid_edit_becomes_the_scene() {
        let mut s = state();
        assert!(s.edit(|d| d.render.step = 0.25));
        assert_eq!(s.scene().render.step, 0.25);
        assert_eq!(s.revision(), 1);
        assert!(!s.edit(|_| {}), "no change, no new revision");
        assert_eq!(s.revision(), 1);
    }

    #[test]
    fn an_invalid_edit_is_refused_with_the_widget_s_name() {
        let mut s = state();
        let before = s.scene().clone();
        assert!(!s.edit(|d| d.render.step = 0.0));
        assert_eq!(s.scene(), &before, "the last valid scene keeps rendering");
        let e = s.error().unwrap();
        assert!(e.contains("the step field") && e.contains("step"), "{e}");
        // Fixing the value clears the message.
        assert!(s.edit(|d| d.render.step = 0.4));
        assert!(s.error().is_none());
    }

    #[test]
    fn a_missing_field_and_a_bad_range_are_messages() {
        let mut s = state();
        assert!(!s.edit(|d| d.field = "no_such_field".into()));
        let e = s.error().unwrap().to_string();
        assert!(e.contains("no_such_field"), "{e}");
        s.draft.field = s.scene().field.clone();
        assert!(!s.edit(|d| {
            if let TransferFunction::Colormap(c) = &mut d.transfer_function {
                c.scale = Scale::Log;
                c.range = Some([-1.0, 10.0]);
            }
        }));
        let e = s.error().unwrap();
        assert!(e.contains("the range fields"), "{e}");
    }

    #[test]
    fn camera_keys_go_through_the_checks() {
        let mut s = state();
        assert!(s.toggle_lens());
        assert!(matches!(s.scene().camera.lens, Lens::Orthographic { .. }));
        assert!(s.toggle_lens());
        assert_eq!(
            s.scene().camera.lens,
            Lens::Perspective {
                fov_y: Scene::OVERVIEW_FOV
            }
        );
        assert!(s.axis_view(Axis::Z));
        assert_eq!(
            s.scene().camera,
            Camera::axis_view_fitting(Axis::Z, s.hierarchy().geometry(), 320, 200)
        );
        assert!(s.reset_camera());
        assert_eq!(
            s.scene().camera,
            Scene::for_dataset(s.hierarchy(), DataSource::synth("data1", None)).camera
        );
        assert!(!s.edit(|d| d.camera.lens = Lens::Perspective { fov_y: 180.0 }));
        assert!(s.error().unwrap().contains("field of view"));
    }

    #[test]
    fn the_mouse_keeps_working_while_a_panel_holds_a_refused_value() {
        let mut s = state();
        assert!(!s.edit(|d| d.render.termination = 2.0));
        assert!(s.orbit_for_test());
        assert_eq!(s.draft.camera, s.scene().camera, "the draft follows");
        assert_eq!(s.draft.render.termination, 2.0, "the typed value stays");
        assert_ne!(s.scene().render.termination, 2.0);
    }

    #[test]
    fn a_failure_shows_until_the_scene_changes() {
        let mut s = state();
        s.set_error("the GPU fell over");
        assert!(!s.commit());
        assert_eq!(s.error(), Some("the GPU fell over"));
        assert!(s.edit(|d| d.render.skip_empty = !d.render.skip_empty));
        assert!(s.error().is_none());
    }

    #[test]
    fn the_saved_scene_round_trips_with_its_exposure() {
        let mut s = state();
        assert!(s.set_tf_kind("physical"), "{:?}", s.error());
        assert!(s.edit(|d| d.render.step = 0.3));
        assert!(s.orbit_for_test());
        let saved = s.scene_to_save(2.5);
        assert_eq!(saved.tone_map.exposure, 2.5);
        let back = Scene::from_toml(&saved.to_toml(), Path::new("view.toml")).unwrap();
        assert_eq!(back, saved);
        assert!(back.check(&Provenance::defaults()).is_ok());
    }

    impl ViewerState {
        fn orbit_for_test(&mut self) -> bool {
            self.move_camera(|c| camera_control::orbit(c, 33.0, -12.0))
        }
    }
}
