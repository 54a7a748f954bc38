//! Rust errors as Python exceptions: the Rust message, a `ValueError` for bad input.

use pyo3::PyErr;
use pyo3::exceptions::{
    PyFileNotFoundError, PyOSError, PyPermissionError, PyRuntimeError, PyValueError,
};
use skyfront_mission::MissionError;
use skyfront_moo::MooError;
use skyfront_trajectory::TrajectoryError;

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

/// The Python exception of a `skyfront-trajectory` error: `OSError` for a file that cannot be
/// read, the optimiser's mapping for its errors, `ValueError` for the rest (a bad scenario or
/// trajectory, named by its field).
pub(crate) fn trajectory(error: TrajectoryError) -> PyErr {
    match error {
        TrajectoryError::Moo(inner) => moo(inner),
        TrajectoryError::Io { .. }
        | TrajectoryError::Geometry(skyfront_geometry::Error::Io { .. }) => {
            PyOSError::new_err(error.to_string())
        }
        _ => PyValueError::new_err(error.to_string()),
    }
}

/// The Python exception of a `skyfront-mission` error: `OSError` for the output folder and
/// files, `RuntimeError` for a run that found no feasible trajectory or could not start its
/// threads, the lower crates' mappings, `ValueError` for the rest (bad settings).
pub(crate) fn mission(error: MissionError) -> PyErr {
    match error {
        MissionError::Trajectory(inner) => trajectory(inner),
        MissionError::Moo(inner) => moo(inner),
        MissionError::OutputDirectory { .. }
        | MissionError::File { .. }
        | MissionError::Write(_)
        | MissionError::Geometry(skyfront_geometry::Error::Io { .. }) => {
            PyOSError::new_err(error.to_string())
        }
        MissionError::NoFeasibleTrajectory { .. }
        | MissionError::InfeasibleMember { .. }
        | MissionError::ThreadPool { .. } => PyRuntimeError::new_err(error.to_string()),
        _ => PyValueError::new_err(error.to_string()),
    }
}

/// A `ValueError` with `message`.
pub(crate) fn value(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// The `OSError` of a file `path` that argument `name` gives and that could not be read or
/// written: `FileNotFoundError` for a missing one, `PermissionError` for a refused one.
pub(crate) fn io(name: &str, path: &std::path::Path, error: &std::io::Error) -> PyErr {
    let message = format!("{name}: {}: {error}", path.display());
    match error.kind() {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}
