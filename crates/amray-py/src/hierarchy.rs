//! `amray.Hierarchy`: a checked AMR hierarchy as Python sees it — levels, patches, fields,
//! `info()` — and the two ways to get one from the library, `load(path)` and
//! `synth(preset, seed)`. (`from_yt`, the third, is in `numpy_source`.)

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use amray::io::Dataset;
use amray::{DataSource, FieldArray};

use crate::errors::{detached, from_amray};

/// A checked AMR hierarchy: levels of disjoint patches and named fields, read lazily.
#[pyclass(name = "Hierarchy", module = "amray", frozen)]
pub struct PyHierarchy {
    /// The hierarchy and what its reader found.
    pub dataset: Arc<Dataset>,
    /// Where a scene says it came from (empty for data handed over from Python).
    pub source: DataSource,
}

impl PyHierarchy {
    /// The hierarchy itself.
    pub fn hierarchy(&self) -> &amray::Hierarchy {
        &self.dataset.hierarchy
    }

    fn level(&self, level: usize) -> PyResult<&amray::Level> {
        let levels = self.hierarchy().levels();
        levels.get(level).ok_or_else(|| {
            pyo3::exceptions::PyIndexError::new_err(format!(
                "level {level} does not exist: {} has levels 0..{}",
                self.hierarchy().origin(),
                levels.len()
            ))
        })
    }
}

/// Open a dataset on disk (an AMReX plotfile, an Enzo parameter file or its directory,
/// anything the library reads). Field data stay on disk until used.
#[pyfunction]
pub fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyHierarchy> {
    let source = DataSource::path(path);
    let ds = detached(py, || source.open().map_err(from_amray))?;
    Ok(PyHierarchy {
        dataset: Arc::new(ds),
        source,
    })
}

/// Generate a synthetic preset (`data1` .. `data4`) with `seed` (the preset's default
/// when `None`).
#[pyfunction]
#[pyo3(signature = (preset, seed = None))]
pub fn synth(py: Python<'_>, preset: String, seed: Option<u64>) -> PyResult<PyHierarchy> {
    let source = DataSource::synth(&preset, seed);
    let ds = detached(py, || source.open().map_err(from_amray))?;
    Ok(PyHierarchy {
        dataset: Arc::new(ds),
        source,
    })
}

#[pymethods]
impl PyHierarchy {
    /// The dataset's name for messages (its path, `synth:<preset>`, or `yt:<name>`).
    #[getter]
    fn origin(&self) -> String {
        self.hierarchy().origin().to_string()
    }

    /// The format's name (`AMReX plotfile`, `Enzo`, `synthetic`, ...).
    #[getter]
    fn format(&self) -> String {
        self.dataset.format_name().to_string()
    }

    /// The field names.
    #[getter]
    fn fields(&self) -> Vec<String> {
        self.hierarchy().fields().to_vec()
    }

    /// The simulation time.
    #[getter]
    fn time(&self) -> f64 {
        self.hierarchy().time()
    }

    /// The domain's low and high corners, `([x, y, z], [x, y, z])`.
    #[getter]
    fn domain(&self) -> ([f64; 3], [f64; 3]) {
        let g = self.hierarchy().geometry();
        (g.prob_lo, g.prob_hi)
    }

    /// One dict per level, coarsest first: `level`, `dx`, `ratio_to_next` (per axis,
    /// `None` on the finest), `domain` (its index box as `(lo, hi)`, hi exclusive),
    /// `patches` (their count).
    #[getter]
    fn levels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for (l, lev) in self.hierarchy().levels().iter().enumerate() {
            let d = PyDict::new(py);
            d.set_item("level", l)?;
            d.set_item("dx", lev.dx())?;
            d.set_item("ratio_to_next", lev.ratio_to_next())?;
            d.set_item("domain", (lev.domain().lo, lev.domain().hi))?;
            d.set_item("patches", lev.patches().len())?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The patches of `level`, one dict each: `lo`, `hi` (the index box in the level's
    /// cells, hi exclusive), `left_edge`, `right_edge` (physical).
    fn patches<'py>(&self, py: Python<'py>, level: usize) -> PyResult<Bound<'py, PyList>> {
        let lev = self.level(level)?;
        let g = self.hierarchy().geometry();
        let dx = lev.dx();
        let list = PyList::empty(py);
        for p in lev.patches() {
            let d = PyDict::new(py);
            d.set_item("lo", p.bx.lo)?;
            d.set_item("hi", p.bx.hi)?;
            let edge = |i: [i64; 3]| [0, 1, 2].map(|a| g.prob_lo[a] + i[a] as f64 * dx[a]);
            d.set_item("left_edge", edge(p.bx.lo))?;
            d.set_item("right_edge", edge(p.bx.hi))?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// Patches on all levels.
    #[getter]
    fn num_patches(&self) -> usize {
        self.hierarchy().num_patches()
    }

    /// Field `field` of patch `patch` on `level`, as a numpy array of shape
    /// `(nx, ny, nz)` (yt's order: `a[i, j, k]` is cell (i, j, k)) in the precision it was
    /// stored.
    fn read_field<'py>(
        &self,
        py: Python<'py>,
        level: usize,
        patch: usize,
        field: String,
    ) -> PyResult<Bound<'py, PyAny>> {
        let lev = self.level(level)?;
        let bx = lev.patches().get(patch).map(|p| p.bx).ok_or_else(|| {
            pyo3::exceptions::PyIndexError::new_err(format!(
                "patch {patch} does not exist: level {level} has {} patches",
                lev.patches().len()
            ))
        })?;
        let h = self.hierarchy();
        let values = detached(py, || {
            let index = h.field_index(&field).map_err(from_amray)?;
            h.read_field_native(level, patch, index).map_err(from_amray)
        })?;
        let [nx, ny, nz] = h.centering().sample_dims(&bx).map(|n| n as usize);
        // The library's arrays are x fastest: numpy's Fortran order over (x, y, z).
        let shape = [nz, ny, nx];
        let array = match values {
            FieldArray::F32(v) => PyArray1::from_vec(py, v).reshape(shape)?.into_any(),
            FieldArray::F64(v) => PyArray1::from_vec(py, v).reshape(shape)?.into_any(),
        };
        array.getattr("T")
    }

    /// What `amray info --json` prints for this dataset, as a dict (reads every field
    /// once for its range).
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let start = std::time::Instant::now();
        let ds = &self.dataset;
        let text = detached(py, || {
            let info = amray::info::DatasetInfo::collect(ds, start).map_err(from_amray)?;
            serde_json::to_string(&info)
                .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
        })?;
        py.import("json")?.call_method1("loads", (text,))
    }

    fn __repr__(&self) -> String {
        let h = self.hierarchy();
        format!(
            "<amray.Hierarchy {}: {} levels, {} patches, fields {}>",
            h.origin(),
            h.levels().len(),
            h.num_patches(),
            h.fields().join(", ")
        )
    }
}
