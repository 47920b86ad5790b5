//! `amray._amray`, the native half of the `amray` Python package (the Python half, in
//! `python/amray/`, adds `from_yt`, the yt side of `projection` and the progress bar).
//! Every call into the library runs inside `errors::detached`: the GIL is released, a
//! library error is a `ValueError`/`OSError` with the library's message, and no panic
//! reaches Python.

mod errors;
mod hierarchy;
mod numpy_source;
mod projection;
mod render;
mod scene;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _amray(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<hierarchy::PyHierarchy>()?;
    m.add_class::<scene::PyScene>()?;
    m.add_function(wrap_pyfunction!(hierarchy::load, m)?)?;
    m.add_function(wrap_pyfunction!(hierarchy::synth, m)?)?;
    m.add_function(wrap_pyfunction!(numpy_source::from_grids, m)?)?;
    m.add_function(wrap_pyfunction!(projection::projection, m)?)?;
    m.add(
        "BACKENDS",
        amray_gpu::Backend::ALL.map(|b| b.name()).to_vec(),
    )?;
    Ok(())
}
