//! Hierarchies whose field data are numpy arrays held from Python (`amray.from_yt`
//! walks a yt index into [`from_grids`]): the arrays are kept as they are, with no copy
//! (any strides, float32 or float64), and a patch's field is copied out, x fastest, only
//! when the library reads it, as every reader's data are.

use std::sync::Arc;

use numpy::{PyArray3, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

use amray::io::Dataset;
use amray::{Centering, DataSource, FieldArray, FieldSource, Geometry, HierarchyDesc, IBox};

use crate::errors::{detached, from_amray};
use crate::hierarchy::PyHierarchy;

/// One field of one patch: a 3-d numpy array indexed `[i, j, k]` (x, y, z).
#[derive(Debug)]
enum Held {
    F32(Py<PyArray3<f32>>),
    F64(Py<PyArray3<f64>>),
}

impl Held {
    fn new(array: &Bound<'_, PyAny>, dims: [usize; 3], what: &str) -> PyResult<Held> {
        let held = if let Ok(a) = array.extract::<Bound<'_, PyArray3<f32>>>() {
            Held::F32(a.unbind())
        } else if let Ok(a) = array.extract::<Bound<'_, PyArray3<f64>>>() {
            Held::F64(a.unbind())
        } else {
            return Err(PyTypeError::new_err(format!(
                "{what}: expected a 3-d numpy array of float32 or float64 in native byte \
                 order, got {}",
                describe(array)
            )));
        };
        let shape = Python::attach(|py| match &held {
            Held::F32(a) => a.bind(py).shape().to_vec(),
            Held::F64(a) => a.bind(py).shape().to_vec(),
        });
        if shape != dims {
            return Err(PyValueError::new_err(format!(
                "{what}: the array's shape is {shape:?}, the patch has {dims:?} cells"
            )));
        }
        Ok(held)
    }

    /// The values, x fastest.
    fn read(&self, what: &str) -> amray::Result<FieldArray> {
        let busy = |e: numpy::BorrowError| amray::Error::InvalidSetting {
            setting: what.to_string(),
            what: format!("the numpy array cannot be read: {e}"),
        };
        Python::attach(|py| match self {
            Held::F32(a) => {
                let a = a.bind(py).try_readonly().map_err(busy)?;
                Ok(FieldArray::F32(a.as_array().t().iter().copied().collect()))
            }
            Held::F64(a) => {
                let a = a.bind(py).try_readonly().map_err(busy)?;
                Ok(FieldArray::F64(a.as_array().t().iter().copied().collect()))
            }
        })
    }
}

fn describe(array: &Bound<'_, PyAny>) -> String {
    let dtype = array
        .getattr("dtype")
        .map(|d| d.to_string())
        .unwrap_or_default();
    let ndim = array
        .getattr("ndim")
        .map(|d| d.to_string())
        .unwrap_or_default();
    if dtype.is_empty() {
        format!(
            "a {}",
            array
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        )
    } else {
        format!("dtype {dtype} with {ndim} dimensions")
    }
}

/// The field data of a hierarchy made from numpy arrays: `arrays[level][patch][field]`.
#[derive(Debug)]
struct NumpySource {
    origin: String,
    fields: Vec<String>,
    arrays: Vec<Vec<Vec<Held>>>,
}

impl FieldSource for NumpySource {
    fn read(&self, level: usize, patch: usize, field: usize) -> amray::Result<FieldArray> {
        let what = || {
            format!(
                "{} level {level} patch {patch} field {}",
                self.origin,
                self.fields.get(field).map_or("?", String::as_str)
            )
        };
        self.arrays
            .get(level)
            .and_then(|l| l.get(patch))
            .and_then(|p| p.get(field))
            .ok_or_else(|| amray::Error::InvalidSetting {
                setting: what(),
                what: "no such patch or field".into(),
            })?
            .read(&what())
    }
}

/// One grid as `from_grids` takes it: its level, its index box in that level's cells
/// (`lo`, `hi` exclusive) and one array per field.
type Grid<'py> = (usize, [i64; 3], [i64; 3], Vec<Bound<'py, PyAny>>);

/// A hierarchy from numpy arrays (the building block of `amray.from_yt`): level 0 has
/// `domain` cells over `[prob_lo, prob_hi]`, `ratios[l]` refines level `l` into `l + 1`,
/// and each grid is `(level, lo, hi, arrays)` with one `(nx, ny, nz)` array per name in
/// `fields`. The hierarchy's rules (nesting, alignment, disjoint patches) are checked.
#[pyfunction]
#[pyo3(signature = (origin, prob_lo, prob_hi, domain, ratios, fields, grids, time = 0.0))]
#[allow(clippy::too_many_arguments)] // the Python signature: each is a keyword there
pub fn from_grids(
    py: Python<'_>,
    origin: String,
    prob_lo: [f64; 3],
    prob_hi: [f64; 3],
    domain: [i64; 3],
    ratios: Vec<[i64; 3]>,
    fields: Vec<String>,
    grids: Vec<Grid<'_>>,
    time: f64,
) -> PyResult<PyHierarchy> {
    let levels = ratios.len() + 1;
    let mut patches: Vec<Vec<IBox>> = vec![Vec::new(); levels];
    let mut arrays: Vec<Vec<Vec<Held>>> = (0..levels).map(|_| Vec::new()).collect();
    for (n, (level, lo, hi, field_arrays)) in grids.iter().enumerate() {
        let what = format!("grid {n} (level {level}, cells {lo:?}..{hi:?})");
        if *level >= levels {
            return Err(PyValueError::new_err(format!(
                "{what}: the level is past the finest ({} ratios give {levels} levels)",
                ratios.len()
            )));
        }
        if field_arrays.len() != fields.len() {
            return Err(PyValueError::new_err(format!(
                "{what}: {} arrays for {} fields",
                field_arrays.len(),
                fields.len()
            )));
        }
        let bx = IBox { lo: *lo, hi: *hi };
        if bx.is_empty() || bx.num_cells().is_none() {
            return Err(PyValueError::new_err(format!("{what}: an empty box")));
        }
        let dims = bx.size().map(|d| d as usize);
        let held = field_arrays
            .iter()
            .zip(&fields)
            .map(|(a, f)| Held::new(a, dims, &format!("{what} field {f}")))
            .collect::<PyResult<Vec<_>>>()?;
        patches[*level].push(bx);
        arrays[*level].push(held);
    }
    let desc = HierarchyDesc {
        origin: origin.clone(),
        geometry: Geometry {
            prob_lo,
            prob_hi,
            domain: IBox {
                lo: [0; 3],
                hi: domain,
            },
        },
        ratios,
        patches,
        fields: fields.clone(),
        centering: Centering::Cell,
        time,
    };
    let source = Arc::new(NumpySource {
        origin,
        fields,
        arrays,
    });
    let h = detached(py, || {
        amray::Hierarchy::new(desc, source).map_err(from_amray)
    })?;
    Ok(PyHierarchy {
        dataset: Arc::new(Dataset::generated(h)),
        source: DataSource {
            path: None,
            synth: None,
            seed: None,
        },
    })
}
