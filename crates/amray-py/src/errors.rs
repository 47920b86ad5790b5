//! The boundary between the library's errors and Python's exceptions: an
//! `amray::Error` becomes the exception its kind calls for, carrying the library's
//! message, and every call into the library runs inside [`detached`], which releases the
//! GIL and catches any panic so that none crosses into Python (a panic is a bug: it
//! becomes a `RuntimeError` that says so).

use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// The exception for a library error: `OSError` where the operating system refused a
/// file, `ValueError` for every broken rule of the data or the values given.
pub fn from_amray(e: amray::Error) -> PyErr {
    match e {
        amray::Error::Io { .. } | amray::Error::NotRegularFile { .. } => {
            PyOSError::new_err(e.to_string())
        }
        other => PyValueError::new_err(other.to_string()),
    }
}

/// The exception for a GPU renderer error: `OSError` when no device can be had (no
/// adapter, a device refused, too small a device), the library's mapping for its own.
pub fn from_gpu(e: amray_gpu::Error) -> PyErr {
    match e {
        amray_gpu::Error::Amray(inner) => from_amray(inner),
        amray_gpu::Error::NoAdapter { .. }
        | amray_gpu::Error::Device { .. }
        | amray_gpu::Error::Limit { .. }
        | amray_gpu::Error::MissingFeature { .. }
        | amray_gpu::Error::Gpu { .. } => PyOSError::new_err(e.to_string()),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// Run `f` with the GIL released (so that other Python threads run, and so that the
/// library's worker threads may take it to read numpy-backed fields), turning a panic
/// into a `RuntimeError`.
pub fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> PyResult<T> + Send) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(f)))
        .unwrap_or_else(|payload| Err(panic_error(payload)))
}

fn panic_error(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into());
    PyRuntimeError::new_err(format!(
        "amray panicked (a bug in amray, please report it): {what}"
    ))
}
