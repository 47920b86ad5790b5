//! The rules every value of a scene obeys, checked in one place so that every front end
//! (CLI flags, scene files, the viewer, Python) refuses the same values with the same
//! message. Each part of a scene checks itself and names the broken value by its
//! scene-file key; [`Scene::check`] names it as the user gave it through a
//! [`Provenance`].

use super::{DataSource, ImageSize, Provenance, Scene};
use crate::camera::{Camera, Lens};
use crate::image::ToneMap;
use crate::optics::physical::{ColourTable, PhysicalTf};
use crate::optics::{Colormap, ColormapTf, Opacity, Scale, TransferFunction};
use crate::render::RenderOptions;
use crate::{Error, Hierarchy, Result};

/// One broken rule: the value's scene-file key and what is wrong with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Invalid {
    /// The dotted scene-file key (`render.step`).
    pub key: &'static str,
    /// The rule and the value given.
    pub what: String,
}

impl Invalid {
    fn new(key: &'static str, what: impl Into<String>) -> Invalid {
        Invalid {
            key,
            what: what.into(),
        }
    }

    /// The error, naming the value as `provenance` says it was given.
    pub fn into_error(self, provenance: &Provenance) -> Error {
        Error::InvalidSetting {
            setting: provenance.describe(self.key),
            what: self.what,
        }
    }
}

impl From<Invalid> for Error {
    fn from(e: Invalid) -> Error {
        e.into_error(&Provenance::defaults())
    }
}

type Checked = std::result::Result<(), Invalid>;

/// `v` as a user would write it: `1e-300`, not three hundred zeros.
fn number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// `v` is finite and `> 0`.
fn positive(key: &'static str, v: f64, what: &str) -> Checked {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Invalid::new(
            key,
            format!("{what} must be a positive number, got {v}"),
        ))
    }
}

/// `v` is finite and `>= 0`.
fn non_negative(key: &'static str, v: f64, what: &str) -> Checked {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Invalid::new(
            key,
            format!("{what} must be a number >= 0, got {v}"),
        ))
    }
}

fn finite3(key: &'static str, v: [f64; 3], what: &str) -> Checked {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Invalid::new(
            key,
            format!("{what} must be three finite numbers, got {v:?}"),
        ))
    }
}

impl ImageSize {
    /// The largest width or height accepted, in pixels.
    pub const MAX_SIDE: u32 = 16_384;
    /// The most pixels an image may have: 8192², whose float image (six f32 channels)
    /// takes 1.5 GiB.
    pub const MAX_PIXELS: u64 = 1 << 26;

    /// Both sides in `1..=MAX_SIDE` and at most `MAX_PIXELS` pixels.
    pub fn check(&self) -> std::result::Result<(), Invalid> {
        for (key, side) in [("image.width", self.width), ("image.height", self.height)] {
            if !(1..=Self::MAX_SIDE).contains(&side) {
                return Err(Invalid::new(
                    key,
                    format!("must be 1 to {} pixels, got {side}", Self::MAX_SIDE),
                ));
            }
        }
        let pixels = u64::from(self.width) * u64::from(self.height);
        if pixels > Self::MAX_PIXELS {
            return Err(Invalid::new(
                "image",
                format!(
                    "{}x{} is {pixels} pixels; at most {} (8192x8192) are rendered",
                    self.width,
                    self.height,
                    Self::MAX_PIXELS
                ),
            ));
        }
        Ok(())
    }
}

impl RenderOptions {
    /// The smallest step accepted, in units of each level's cell size (a thousand
    /// samples per cell).
    pub const MIN_STEP: f64 = 1e-3;
    /// The largest step accepted.
    pub const MAX_STEP: f64 = 1e3;

    /// The step in `[MIN_STEP, MAX_STEP]` and the termination opacity in `(0, 1]`.
    ///
    /// The step is bounded relative to the cell size rather than by a sample budget, so
    /// that a frame's cost scales with what the user asked for: a step of 1e-9 would
    /// take a billion samples per cell, and below about 1e-16 the ray parameter stops
    /// advancing in f64 at all.
    pub fn check(&self) -> std::result::Result<(), Invalid> {
        let s = self.step;
        if !(Self::MIN_STEP..=Self::MAX_STEP).contains(&s) {
            return Err(Invalid::new(
                "render.step",
                format!(
                    "the step (in units of each level's cell size) must be in [{}, {}], got {}",
                    Self::MIN_STEP,
                    Self::MAX_STEP,
                    number(s)
                ),
            ));
        }
        let t = self.termination;
        if !(t > 0.0 && t <= 1.0) {
            return Err(Invalid::new(
                "render.termination",
                format!("the early-termination opacity must be in (0, 1] (1 disables it), got {t}"),
            ));
        }
        Ok(())
    }
}

impl ToneMap {
    /// A positive, finite exposure and a finite, non-negative background.
    pub fn check(&self) -> std::result::Result<(), Invalid> {
        positive(
            "tone_map.exposure",
            f64::from(self.exposure),
            "the exposure",
        )?;
        for c in self.background {
            if !(c.is_finite() && c >= 0.0) {
                return Err(Invalid::new(
                    "tone_map.background",
                    format!(
                        "the background must be three finite numbers >= 0 (linear RGB), got {:?}",
                        self.background
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl Camera {
    /// Finite position, look-at and up; the position away from the look-at point; a
    /// non-zero up vector; a field of view in (0, 180) degrees or a positive
    /// orthographic width. (An up vector parallel to the view is not an error: the
    /// camera's frame replaces it and says so.)
    pub fn check(&self) -> std::result::Result<(), Invalid> {
        finite3("camera.position", self.position, "the camera position")?;
        finite3("camera.look_at", self.look_at, "the look-at point")?;
        finite3("camera.up", self.up, "the up vector")?;
        let distance = (0..3)
            .map(|a| (self.look_at[a] - self.position[a]).powi(2))
            .sum::<f64>()
            .sqrt();
        if !distance.is_finite() {
            return Err(Invalid::new(
                "camera.look_at",
                format!(
                    "the look-at point {:?} is too far from the camera position {:?} (the \
                     distance overflows)",
                    self.look_at, self.position
                ),
            ));
        }
        if self.position == self.look_at {
            return Err(Invalid::new(
                "camera.look_at",
                format!(
                    "the look-at point must differ from the camera position, both are {:?}",
                    self.position
                ),
            ));
        }
        if self.up == [0.0; 3] {
            return Err(Invalid::new(
                "camera.up",
                "the up vector is zero: it must give a direction (e.g. 0,0,1)",
            ));
        }
        self.lens.check()
    }
}

impl Lens {
    /// A field of view in (0, 180) degrees, or a positive orthographic width.
    pub fn check(&self) -> std::result::Result<(), Invalid> {
        match *self {
            Lens::Perspective { fov_y } if !(fov_y > 0.0 && fov_y < 180.0) => Err(Invalid::new(
                "camera.lens.fov_y",
                format!("the field of view must be in (0, 180) degrees, got {fov_y}"),
            )),
            Lens::Orthographic { width } => {
                positive("camera.lens.width", width, "the orthographic view width")
            }
            Lens::Perspective { .. } => Ok(()),
        }
    }
}

impl Opacity {
    /// At least one control point or Gaussian; points with finite `t` in order and
    /// finite opacities `>= 0`; Gaussians with finite centres, positive widths and
    /// heights `>= 0`.
    pub fn check(&self) -> std::result::Result<(), Invalid> {
        match self {
            Opacity::Linear { points } => {
                if points.is_empty() {
                    return Err(Invalid::new(
                        "transfer_function.opacity.points",
                        "needs at least one [t, opacity] point",
                    ));
                }
                for (i, &[t, a]) in points.iter().enumerate() {
                    if !(t.is_finite() && a.is_finite() && a >= 0.0) {
                        return Err(Invalid::new(
                            "transfer_function.opacity.points",
                            format!(
                                "point {i} is [{t}, {a}]: t must be finite and the opacity a \
                                 finite number >= 0"
                            ),
                        ));
                    }
                    if i > 0 && t < points[i - 1][0] {
                        return Err(Invalid::new(
                            "transfer_function.opacity.points",
                            format!(
                                "points must be sorted by t: point {i} (t = {t}) comes after t = {}",
                                points[i - 1][0]
                            ),
                        ));
                    }
                }
                Ok(())
            }
            Opacity::Gaussians { gaussians } => {
                if gaussians.is_empty() {
                    return Err(Invalid::new(
                        "transfer_function.opacity.gaussians",
                        "needs at least one Gaussian",
                    ));
                }
                for (i, g) in gaussians.iter().enumerate() {
                    let ok = g.center.is_finite()
                        && g.width.is_finite()
                        && g.width > 0.0
                        && g.height.is_finite()
                        && g.height >= 0.0;
                    if !ok {
                        return Err(Invalid::new(
                            "transfer_function.opacity.gaussians",
                            format!(
                                "Gaussian {i} {g:?}: needs a finite center, a positive width \
                                 and a height >= 0"
                            ),
                        ));
                    }
                }
                Ok(())
            }
        }
    }
}

impl ColormapTf {
    /// A known colormap, a range of two finite numbers `lo < hi` (with `lo > 0` on a log
    /// scale), a valid opacity curve and a positive opacity scale.
    pub fn check(&self) -> std::result::Result<(), Invalid> {
        Colormap::by_name(&self.colormap)
            .map_err(|e| Invalid::new("transfer_function.colormap", e.to_string()))?;
        if let Some([lo, hi]) = self.range {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(Invalid::new(
                    "transfer_function.range",
                    format!("the range must be two finite numbers, low < high, got [{lo}, {hi}]"),
                ));
            }
            if self.scale == Scale::Log && lo <= 0.0 {
                return Err(Invalid::new(
                    "transfer_function.range",
                    format!(
                        "a log scale needs a positive range, got [{lo}, {hi}] (log10 of {lo} is \
                         not defined)"
                    ),
                ));
            }
        }
        self.opacity.check()?;
        positive(
            "transfer_function.opacity_scale",
            self.opacity_scale,
            "the opacity scale",
        )
    }
}

impl PhysicalTf {
    /// Finite, non-negative emission and absorption scales, a positive reference
    /// density where one is given, a colour table over `1 <= low < high <= 1e12` K with
    /// [`ColourTable::MIN_SIZE`] to [`ColourTable::MAX_SIZE`] entries.
    pub fn check(&self) -> std::result::Result<(), Invalid> {
        let [lo, hi] = self.temperature_range;
        if !ColourTable::spans(self.temperature_range) {
            return Err(Invalid::new(
                "transfer_function.temperature_range",
                format!(
                    "the temperature range must be 1 <= low < high <= 1e12 K, got [{lo}, {hi}]"
                ),
            ));
        }
        if !ColourTable::holds(self.table_size) {
            return Err(Invalid::new(
                "transfer_function.table_size",
                format!(
                    "the colour table needs {} to {} entries, got {}",
                    ColourTable::MIN_SIZE,
                    ColourTable::MAX_SIZE,
                    self.table_size
                ),
            ));
        }
        non_negative(
            "transfer_function.emission_scale",
            self.emission_scale,
            "the emission scale",
        )?;
        non_negative(
            "transfer_function.absorption_scale",
            self.absorption_scale,
            "the absorption scale",
        )?;
        if let Some(r) = self.density_ref {
            positive("transfer_function.density_ref", r, "the reference density")?;
        }
        Ok(())
    }
}

impl TransferFunction {
    /// The checks of the transfer function's kind.
    pub fn check(&self) -> std::result::Result<(), Invalid> {
        match self {
            TransferFunction::Projection => Ok(()),
            TransferFunction::Colormap(c) => c.check(),
            TransferFunction::Physical(p) => p.check(),
        }
    }
}

impl DataSource {
    /// At most one of a path and a synthetic preset.
    pub fn check(&self) -> std::result::Result<(), Invalid> {
        if let (Some(path), Some(synth)) = (&self.path, &self.synth) {
            return Err(Invalid::new(
                "data",
                format!(
                    "names both a path ({}) and a synthetic preset ({synth:?}): give one",
                    path.display()
                ),
            ));
        }
        Ok(())
    }
}

impl Scene {
    /// Check every value, naming the first invalid one as `provenance` says it was
    /// given. Checks that need the data (fields that exist) are in
    /// [`Scene::check_fields`].
    pub fn check(&self, provenance: &Provenance) -> Result<()> {
        self.data
            .check()
            .and_then(|()| self.image.check())
            .and_then(|()| self.camera.check())
            .and_then(|()| self.transfer_function.check())
            .and_then(|()| self.render.check())
            .and_then(|()| self.tone_map.check())
            .map_err(|e| e.into_error(provenance))
    }

    /// Check that the fields the scene samples exist in `h`.
    pub fn check_fields(&self, h: &Hierarchy, provenance: &Provenance) -> Result<()> {
        let field_error = |key: &'static str, name: &str| Error::InvalidSetting {
            setting: provenance.describe(key),
            what: format!(
                "no field {name:?} in {}; its fields are: {}",
                h.origin(),
                h.fields().join(", ")
            ),
        };
        h.field_index(&self.field)
            .map_err(|_| field_error("field", &self.field))?;
        if let TransferFunction::Physical(p) = &self.transfer_function {
            h.field_index(&p.density_field)
                .map_err(|_| field_error("transfer_function.density_field", &p.density_field))?;
            h.field_index(&p.temperature_field).map_err(|_| {
                field_error("transfer_function.temperature_field", &p.temperature_field)
            })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::Gaussian;

    /// A valid scene (as `for_dataset` makes) changed by `edit`: the key it breaks.
    fn broken_key(edit: impl FnOnce(&mut Scene)) -> Option<&'static str> {
        let h = crate::synth::Preset::Data1
            .generate(&crate::synth::SynthOptions::default())
            .unwrap();
        let mut scene = Scene::for_dataset(&h, DataSource::synth("data1", None));
        scene.check(&Provenance::defaults()).unwrap();
        edit(&mut scene);
        let parts: [&dyn Fn() -> std::result::Result<(), Invalid>; 6] = [
            &|| scene.data.check(),
            &|| scene.image.check(),
            &|| scene.camera.check(),
            &|| scene.transfer_function.check(),
            &|| scene.render.check(),
            &|| scene.tone_map.check(),
        ];
        parts.iter().find_map(|c| c().err()).map(|e| e.key)
    }

    fn colormap(s: &mut Scene) -> &mut ColormapTf {
        match &mut s.transfer_function {
            TransferFunction::Colormap(c) => c,
            _ => unreachable!("the default transfer function is a colormap"),
        }
    }

    #[test]
    fn each_broken_rule_names_its_key() {
        type Edit = Box<dyn FnOnce(&mut Scene)>;
        let cases: Vec<(&str, Edit)> = vec![
            ("image.width", Box::new(|s| s.image.width = 1_000_000_000)),
            (
                "image",
                Box::new(|s| (s.image.width, s.image.height) = (16_384, 16_384)),
            ),
            ("render.step", Box::new(|s| s.render.step = 1e-300)),
            ("render.step", Box::new(|s| s.render.step = f64::NAN)),
            (
                "render.termination",
                Box::new(|s| s.render.termination = 2.0),
            ),
            ("tone_map.exposure", Box::new(|s| s.tone_map.exposure = 0.0)),
            (
                "tone_map.background",
                Box::new(|s| s.tone_map.background = [f32::NAN; 3]),
            ),
            ("camera.up", Box::new(|s| s.camera.up = [0.0; 3])),
            (
                "camera.look_at",
                Box::new(|s| s.camera.look_at = s.camera.position),
            ),
            (
                "camera.lens.fov_y",
                Box::new(|s| s.camera.lens = Lens::Perspective { fov_y: 180.0 }),
            ),
            (
                "transfer_function.range",
                Box::new(|s| colormap(s).range = Some([5.0, 1.0])),
            ),
            (
                "transfer_function.range",
                Box::new(|s| {
                    colormap(s).range = Some([-1.0, 1.0]);
                    colormap(s).scale = Scale::Log;
                }),
            ),
            (
                "transfer_function.opacity_scale",
                Box::new(|s| colormap(s).opacity_scale = 0.0),
            ),
            (
                "transfer_function.opacity.points",
                Box::new(|s| colormap(s).opacity = Opacity::Linear { points: vec![] }),
            ),
            (
                "transfer_function.opacity.gaussians",
                Box::new(|s| {
                    colormap(s).opacity = Opacity::Gaussians {
                        gaussians: vec![Gaussian {
                            center: 0.5,
                            width: 0.0,
                            height: 1.0,
                        }],
                    }
                }),
            ),
            (
                "transfer_function.colormap",
                Box::new(|s| colormap(s).colormap = "nope".into()),
            ),
            ("data", Box::new(|s| s.data.path = Some("x".into()))),
        ];
        for (key, edit) in cases {
            assert_eq!(broken_key(edit), Some(key));
        }
    }

    #[test]
    fn messages_name_the_setting_that_gave_the_value() {
        let mut p = Provenance::file(std::path::Path::new("s.toml"));
        let e = Invalid::new("render.step", "bad")
            .into_error(&p)
            .to_string();
        assert_eq!(e, "s.toml, key render.step: bad");
        p.set("render.step", "--step");
        let e = Invalid::new("render.step", "bad")
            .into_error(&p)
            .to_string();
        assert_eq!(e, "--step: bad");
    }

    #[test]
    fn tiny_numbers_are_printed_as_written() {
        assert_eq!(number(1e-300), "1e-300");
        assert_eq!(number(0.5), "0.5");
        assert_eq!(number(0.0), "0");
    }
}
