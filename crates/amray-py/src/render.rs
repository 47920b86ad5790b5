//! Rendering from Python: the renderer a scene keeps between frames, the frame rendered
//! with the GIL released, the progress callback (called from the library's worker
//! threads, taking the GIL for each call), and the image handed back as numpy arrays.

use std::sync::{Arc, Mutex};

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

use amray::io::Dataset;
use amray::render::{MemoryBudget, Residency};
use amray::{Image, Provenance, RenderStats, Scene};
use amray_gpu::{Backend, GpuOptions, Renderer};

use crate::errors::{detached, from_amray, from_gpu};

/// A renderer built for one dataset, field and backend, kept across frames so that a
/// scene rendered again (another camera, another transfer function) reuses its kD-tree
/// and bricks.
pub struct Kept {
    dataset: Arc<Dataset>,
    field: String,
    backend: Backend,
    /// The memory budget it was built under (`render.memory_budget`).
    budget: Option<MemoryBudget>,
    renderer: Renderer,
}

/// Where progress goes: a Python callable `f(done, total)`, and the first exception it
/// raised (reported once the frame is done: a frame cannot be stopped half way).
struct Progress {
    callback: Py<PyAny>,
    failed: Mutex<Option<PyErr>>,
}

impl Progress {
    fn report(&self, done: u64, total: u64) {
        Python::attach(|py| {
            let mut failed = self.failed.lock().unwrap_or_else(|e| e.into_inner());
            if failed.is_none()
                && let Err(e) = self.callback.call1(py, (done, total))
            {
                *failed = Some(e);
            }
        });
    }
}

/// The callable behind `progress`: `None` for none, `True` for a tqdm bar
/// (`amray._progress.bar`), else the callable itself.
fn progress_callback(py: Python<'_>, progress: Option<Py<PyAny>>) -> PyResult<Option<Progress>> {
    let Some(p) = progress else { return Ok(None) };
    let b = p.bind(py);
    let callback = if b.is_none() || b.extract::<bool>().is_ok_and(|v| !v) {
        return Ok(None);
    } else if b.extract::<bool>().is_ok_and(|v| v) {
        py.import("amray._progress")?.call_method0("bar")?.unbind()
    } else if b.is_callable() {
        p
    } else {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "progress: expected None, True (a progress bar) or a callable f(done, total), got {}",
            b.get_type().name()?
        )));
    };
    Ok(Some(Progress {
        callback,
        failed: Mutex::new(None),
    }))
}

/// Render `scene` of `dataset` on `backend` (reusing `kept` where it fits), reporting
/// to `progress`; `from_file` says whether the scene came from a scene file (the
/// exposure policy of the slice backends depends on it, as in the CLI).
pub fn render(
    py: Python<'_>,
    kept: &mut Option<Kept>,
    dataset: &Arc<Dataset>,
    scene: &Scene,
    backend: &str,
    from_file: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<(Image, RenderStats)> {
    let backend: Backend = backend.parse().map_err(from_amray)?;
    let provenance = Provenance::defaults();
    scene.check(&provenance).map_err(from_amray)?;
    scene
        .check_fields(&dataset.hierarchy, &provenance)
        .map_err(from_amray)?;
    let progress = progress_callback(py, progress)?;
    let fits = |k: &Kept| {
        Arc::ptr_eq(&k.dataset, dataset)
            && k.field == scene.field
            && k.backend == backend
            && k.budget == scene.render.memory_budget
    };
    if !kept.as_ref().is_some_and(fits) {
        *kept = None;
        let (renderer, _) = detached(py, || {
            Renderer::with_residency(
                backend,
                GpuOptions::default(),
                &dataset.hierarchy,
                &scene.field,
                Residency::for_render(&scene.render),
            )
            .map_err(from_gpu)
        })?;
        *kept = Some(Kept {
            dataset: dataset.clone(),
            field: scene.field.clone(),
            backend,
            budget: scene.render.memory_budget,
            renderer,
        });
    }
    let Some(k) = kept.as_mut() else {
        unreachable!("kept was just filled")
    };
    let exposure = if scene.auto_exposure_by_default(from_file) {
        amray::Exposure::Auto
    } else {
        amray::Exposure::Fixed(scene.tone_map.exposure)
    };
    k.renderer.set_exposure(exposure);
    let renderer = &mut k.renderer;
    let report = progress.as_ref();
    let frame = detached(py, || {
        let optics = renderer
            .optics(&scene.transfer_function)
            .map_err(from_gpu)?;
        renderer
            .render_with_progress(
                &scene.camera,
                scene.image.width,
                scene.image.height,
                &optics,
                &scene.render,
                &|done, total| {
                    if let Some(p) = report {
                        p.report(done, total)
                    }
                },
            )
            .map_err(from_gpu)
    })?;
    if let Some(p) = progress
        && let Some(e) = p.failed.into_inner().unwrap_or_else(|e| e.into_inner())
    {
        return Err(e);
    }
    Ok(frame)
}

/// The exposure a saved or displayed image is tone-mapped with: measured from the image
/// where the scene's policy says so (a projection made from defaults), as the CLI does.
pub fn tone_map(scene: &Scene, image: &Image, from_file: bool) -> amray::ToneMap {
    let mut tone = scene.tone_map;
    if scene.auto_exposure_by_default(from_file) {
        tone.exposure = amray::Exposure::Auto.resolve(image);
    }
    tone
}

/// `(h, w, 3)` float32 arrays of an image's per-pixel triples, row 0 at the top.
pub fn triples<'py>(
    py: Python<'py>,
    image: &Image,
    values: &[[f32; 3]],
) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f32> = values.iter().flatten().copied().collect();
    let shape = [image.height() as usize, image.width() as usize, 3];
    Ok(PyArray1::from_vec(py, flat).reshape(shape)?.into_any())
}
