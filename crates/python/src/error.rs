//! Rust errors as Python exceptions: the Rust message, a `ValueError` for bad input.

use pyo3::PyErr;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use skyfront_moo::MooError;

/// The Python exception of a `skyfront-moo` error: `OSError` for I/O, `RuntimeError` for a
/// failed evaluation inside Rust, `ValueError` for everything the caller passed in.
pub(crate) fn moo(error: MooError) -> PyErr {
    let message = error.to_string();
    match error {
        MooError::Io { .. } => PyOSError::new_err(message),
        MooError::Evaluation { .. } | MooError::BudgetExceeded { .. } => {
            PyRuntimeError::new_err(message)
        }
        _ => PyValueError::new_err(message),
    }
}

/// A `ValueError` with `message`.
pub(crate) fn value(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}
