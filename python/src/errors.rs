//! Library errors as Python exceptions: what the caller gave is wrong ->
//! `ValueError` (the message names the field), files -> `OSError`, MuJoCo
//! and everything else -> `RuntimeError`. Never a panic across the FFI.

use complexity_curriculum::config::ConfigError;
use complexity_curriculum::record::RecordError;
use complexity_curriculum::Error;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::PyErr;

/// The Python exception for `e`.
pub fn to_py(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::Config(ConfigError::Read { .. }) => PyOSError::new_err(msg),
        Error::Arm(_) | Error::Config(_) | Error::Usage(_) | Error::Input(_) => {
            PyValueError::new_err(msg)
        }
        Error::Io { .. } | Error::Record(RecordError::Io { .. }) => PyOSError::new_err(msg),
        _ => PyRuntimeError::new_err(msg),
    }
}

/// [`to_py`] for anything the library converts into its error.
pub fn py_err<E: Into<Error>>(e: E) -> PyErr {
    to_py(e.into())
}

/// An env is used by two Python threads at once: refused rather than
/// waited for (waiting while holding the GIL could deadlock a step that
/// released it).
pub fn busy() -> PyErr {
    PyRuntimeError::new_err("this environment is in use by another thread")
}
