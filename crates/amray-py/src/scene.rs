//! `amray.Scene`: the scene TOML (docs/design.md §8) as a Python object. Each table of
//! the file is a property holding a dict (`camera`, `transfer_function`, `sampling` for
//! `[render]`, `tone_map`, `data`); setting one goes through the scene file's own parser,
//! so a key it does not know or a value of the wrong kind is refused with its message,
//! and `render` checks every value as `amray render --scene` does.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use pyo3::exceptions::{PyAttributeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use amray::io::Dataset;
use amray::{Axis, Image, Provenance, RenderStats, Scene};

use crate::errors::{detached, from_amray};
use crate::hierarchy::PyHierarchy;
use crate::render::{self, Kept};

/// What a scene is rendered from, how it was made, and the renderer kept for it.
#[pyclass(name = "Scene", module = "amray")]
pub struct PyScene {
    scene: Scene,
    /// The data: given, or opened from the scene's `[data]` on first render.
    dataset: Option<Arc<Dataset>>,
    /// Made from a scene file (its exposure is kept, as `amray render --scene` keeps it).
    from_file: bool,
    kept: Option<Kept>,
    /// What the last frame did.
    stats: Option<RenderStats>,
}

/// The scene's tables that are dicts in Python, by property name and TOML key.
const TABLES: [(&str, &str); 5] = [
    ("camera", "camera"),
    ("transfer_function", "transfer_function"),
    ("sampling", "render"),
    ("tone_map", "tone_map"),
    ("data", "data"),
];

impl PyScene {
    fn table_key(property: &str) -> &'static str {
        TABLES
            .iter()
            .find(|(p, _)| *p == property)
            .map(|(_, k)| *k)
            .unwrap_or("?")
    }

    /// A table as a Python dict (through JSON, whose types Python has).
    fn get_table<'py>(&self, py: Python<'py>, property: &str) -> PyResult<Bound<'py, PyAny>> {
        let value =
            serde_json::to_value(&self.scene).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let table = value
            .get(Self::table_key(property))
            .cloned()
            .unwrap_or(serde_json::Value::Null);
        py.import("json")?
            .call_method1("loads", (table.to_string(),))
    }

    /// Replace a table by `value` (a dict), parsed as the scene file would be.
    fn set_table(
        &mut self,
        py: Python<'_>,
        property: &str,
        value: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let key = Self::table_key(property);
        let origin = format!("amray.Scene.{property}");
        let text: String = py
            .import("json")?
            .call_method1("dumps", (value,))?
            .extract()?;
        let mut json: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| PyValueError::new_err(format!("{origin}: {e}")))?;
        drop_nulls(&mut json);
        let new: toml::Value = toml::Value::try_from(json).map_err(|e| {
            PyValueError::new_err(format!(
                "{origin}: not a scene table (TOML has no null): {e}"
            ))
        })?;
        let mut table =
            toml::Table::try_from(&self.scene).map_err(|e| PyValueError::new_err(e.to_string()))?;
        table.insert(key.to_string(), new);
        let text = toml::to_string(&table).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let scene = Scene::from_toml(&text, Path::new(&origin)).map_err(from_amray)?;
        if scene.data != self.scene.data {
            self.dataset = None;
        }
        self.scene = scene;
        Ok(())
    }

    /// The dataset, opened from `[data]` when none was given.
    fn dataset(&mut self, py: Python<'_>) -> PyResult<Arc<Dataset>> {
        if let Some(d) = &self.dataset {
            return Ok(d.clone());
        }
        let data = self.scene.data.clone();
        let ds = Arc::new(detached(py, || data.open().map_err(from_amray))?);
        self.dataset = Some(ds.clone());
        Ok(ds)
    }

    fn image(
        &mut self,
        py: Python<'_>,
        backend: &str,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Image> {
        let dataset = self.dataset(py)?;
        let (image, stats) = render::render(
            py,
            &mut self.kept,
            &dataset,
            &self.scene,
            backend,
            self.from_file,
            progress,
        )?;
        self.stats = Some(stats);
        Ok(image)
    }
}

#[pymethods]
impl PyScene {
    /// The scene every front end starts from for `hierarchy`: its default field, a 512²
    /// image, the perspective overview camera, a colormap transfer function, default
    /// sampling and tone map.
    #[new]
    fn new(hierarchy: &PyHierarchy) -> PyScene {
        PyScene {
            scene: Scene::for_dataset(hierarchy.hierarchy(), hierarchy.source.clone()),
            dataset: Some(hierarchy.dataset.clone()),
            from_file: false,
            kept: None,
            stats: None,
        }
    }

    /// A scene from scene-file TOML text; its `[data]` is opened on first render unless
    /// `hierarchy` is given.
    #[staticmethod]
    #[pyo3(signature = (text, hierarchy = None))]
    fn from_toml(text: &str, hierarchy: Option<&PyHierarchy>) -> PyResult<PyScene> {
        let scene = Scene::from_toml(text, Path::new("<toml text>")).map_err(from_amray)?;
        Ok(PyScene {
            scene,
            dataset: hierarchy.map(|h| h.dataset.clone()),
            from_file: true,
            kept: None,
            stats: None,
        })
    }

    /// A scene read from a scene file (as `amray render --scene` reads it).
    #[staticmethod]
    #[pyo3(signature = (path, hierarchy = None))]
    fn load(path: PathBuf, hierarchy: Option<&PyHierarchy>) -> PyResult<PyScene> {
        let scene = Scene::load(&path).map_err(from_amray)?;
        Ok(PyScene {
            scene,
            dataset: hierarchy.map(|h| h.dataset.clone()),
            from_file: true,
            kept: None,
            stats: None,
        })
    }

    /// The scene as scene-file TOML text.
    fn to_toml(&self) -> String {
        self.scene.to_toml()
    }

    /// Raise `ValueError` naming the first invalid value, as `render` would.
    fn check(&mut self, py: Python<'_>) -> PyResult<()> {
        self.scene
            .check(&Provenance::defaults())
            .map_err(from_amray)?;
        let ds = self.dataset(py)?;
        self.scene
            .check_fields(&ds.hierarchy, &Provenance::defaults())
            .map_err(from_amray)
    }

    /// The rendered field.
    #[getter]
    fn field(&self) -> String {
        self.scene.field.clone()
    }

    /// Image width in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.scene.image.width
    }

    /// Image height in pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.scene.image.height
    }

    /// The scene file's tables as dicts: `camera` (`position`, `look_at`, `up`, `lens`:
    /// `{"kind": "perspective", "fov_y": ...}` or `{"kind": "orthographic", "width":
    /// ...}`), `transfer_function` (`{"kind": "projection"}`, a colormap or the physical
    /// model), `sampling` (`[render]`: `step`, `interpolation`, `termination`,
    /// `skip_empty`), `tone_map` (`exposure`, `background`, `srgb`), `data` (`path`, or
    /// `synth` and `seed`; empty for data handed over from Python).
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        if TABLES.iter().any(|(p, _)| *p == name) {
            self.get_table(py, name)
        } else {
            Err(PyAttributeError::new_err(format!(
                "'Scene' object has no attribute {name:?}"
            )))
        }
    }

    /// `field`, `width`, `height`, or a table (see `__getattr__`), set as the scene file
    /// would set it.
    fn __setattr__(
        &mut self,
        py: Python<'_>,
        name: &str,
        value: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        match name {
            "field" => self.scene.field = value.extract()?,
            "width" => self.scene.image.width = value.extract()?,
            "height" => self.scene.image.height = value.extract()?,
            table if TABLES.iter().any(|(p, _)| *p == table) => self.set_table(py, table, value)?,
            other => {
                return Err(PyAttributeError::new_err(format!(
                    "'Scene' object has no attribute {other:?}: it has field, width, \
                     height, {}",
                    TABLES.map(|(p, _)| p).join(", ")
                )));
            }
        }
        Ok(())
    }

    fn __dir__(slf: &Bound<'_, Self>) -> PyResult<Vec<String>> {
        let mut names: Vec<String> = slf
            .get_type()
            .dir()?
            .iter()
            .map(|n| n.to_string())
            .collect();
        names.extend(TABLES.map(|(p, _)| p.to_string()));
        Ok(names)
    }

    /// Look along `axis` ("x", "y" or "z") at the whole domain, oriented like yt's
    /// projections, in a `width`-pixel-wide image: `height` given, letterboxed with
    /// square pixels; else the height that gives square pixels over the domain.
    #[pyo3(signature = (axis, width, height = None))]
    fn view_axis(
        &mut self,
        py: Python<'_>,
        axis: &str,
        width: u32,
        height: Option<u32>,
    ) -> PyResult<()> {
        let axis = parse_axis(axis)?;
        let ds = self.dataset(py)?;
        self.scene
            .set_axis_view(axis, ds.hierarchy.geometry(), width, height);
        Ok(())
    }

    /// Render: `(radiance, transmittance)`, float32 arrays of shape `(height, width, 3)`,
    /// row 0 at the top; radiance is linear (a projection's is the field's line
    /// integral). `backend`: "cpu", "gpu", "auto" (the GPU when an adapter works), or a
    /// slice backend. `progress`: `True` for a progress bar (tqdm), or a callable
    /// `f(done, total)`. The GIL is released while rendering.
    #[pyo3(signature = (backend = "cpu", progress = None))]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        backend: &str,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let image = self.image(py, backend, progress)?;
        Ok((
            render::triples(py, &image, image.radiance())?,
            render::triples(py, &image, image.transmittance())?,
        ))
    }

    /// Render and write the image to `path`: `.png` tone-mapped, `.exr` or `.npy` as
    /// rendered (as `amray render` writes them), atomically.
    #[pyo3(signature = (path, backend = "cpu", progress = None))]
    fn save(
        &mut self,
        py: Python<'_>,
        path: PathBuf,
        backend: &str,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<()> {
        amray::ImageFormat::from_path(&path).map_err(from_amray)?;
        let image = self.image(py, backend, progress)?;
        let tone = render::tone_map(&self.scene, &image, self.from_file);
        detached(py, || {
            amray::image::write_image(&path, &image, &tone).map_err(from_amray)
        })
    }

    /// The image as PNG bytes, tone-mapped as `save` does (Jupyter shows a scene so).
    fn _repr_png_<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyBytes>> {
        let image = self.image(py, "cpu", None)?;
        let tone = render::tone_map(&self.scene, &image, self.from_file);
        let png = detached(py, || encode_png(&image, &tone))?;
        Ok(pyo3::types::PyBytes::new(py, &png))
    }

    /// What the last frame did: `seconds` (the frame alone, as `amray render` prints
    /// it), `samples`, `skipped`; `None` before the first.
    #[getter]
    fn last_stats<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(s) = self.stats else { return Ok(None) };
        let d = PyDict::new(py);
        d.set_item("seconds", s.seconds)?;
        d.set_item("samples", s.samples)?;
        d.set_item("skipped", s.skipped)?;
        Ok(Some(d))
    }

    fn __repr__(&self) -> String {
        format!(
            "<amray.Scene {} of {}, {}x{}>",
            self.scene.transfer_function.name(),
            self.scene.field,
            self.scene.image.width,
            self.scene.image.height
        )
    }
}

/// `None` in a dict (a key the getter shows as absent, like a colormap's `range`) is
/// the key left out, as in a scene file; TOML has no null.
fn drop_nulls(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(map) => {
            map.retain(|_, x| !x.is_null());
            map.values_mut().for_each(drop_nulls);
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(drop_nulls),
        _ => {}
    }
}

/// An axis name as Python gives it.
pub fn parse_axis(axis: &str) -> PyResult<Axis> {
    match axis {
        "x" | "X" | "0" => Ok(Axis::X),
        "y" | "Y" | "1" => Ok(Axis::Y),
        "z" | "Z" | "2" => Ok(Axis::Z),
        other => Err(PyValueError::new_err(format!(
            "axis: expected \"x\", \"y\" or \"z\", got {other:?}"
        ))),
    }
}

fn encode_png(img: &Image, tone: &amray::ToneMap) -> PyResult<Vec<u8>> {
    use image::ImageEncoder;
    let rgb = amray::image::to_rgb8(img, tone);
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(
            &rgb,
            img.width(),
            img.height(),
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| PyValueError::new_err(format!("encoding the PNG: {e}")))?;
    Ok(png)
}
