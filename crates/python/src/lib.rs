//! The native module of the `skyfront` Python package (`skyfront._skyfront`): a thin shell
//! over `skyfront-moo`, `skyfront-uncertain`, `skyfront-trajectory` and `skyfront-mission`
//! that converts arguments and NumPy arrays and maps errors to Python exceptions. The Python
//! package (`python/skyfront`) re-exports it with typed stubs; its tests are in
//! `python/tests` (pytest, run by `.ci/run`). See `docs/python.md`.

mod convert;
mod error;
mod interrupt;
mod observe;
mod optimize;
mod options;
mod problem;
mod uav;
mod uncertain;

use pyo3::prelude::*;

/// Rebuilds an object pickled by its `__reduce__` (`Scenario`, `Distribution`,
/// `OptimizeResult`, `PlanResult`, `Optimizer`) from its kind and state: what `pickle.loads`, and so a Dask
/// worker, calls. Not meant to be called directly.
#[pyfunction]
fn _restore(py: Python<'_>, kind: &str, state: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
    match kind {
        "Scenario" => Ok(uav::PyScenario::restore(py, state)?.into_any()),
        "PlanResult" => Ok(Py::new(py, uav::PyPlanResult::restore(py, state)?)?.into_any()),
        "Distribution" => Ok(Py::new(py, uncertain::Distribution::restore(state)?)?.into_any()),
        "OptimizeResult" => Ok(Py::new(py, optimize::OptimizeResult::restore(state)?)?.into_any()),
        "Optimizer" => Ok(Py::new(py, optimize::Optimizer::restore(py, state)?)?.into_any()),
        other => Err(error::value(format!("cannot restore a {other:?}"))),
    }
}

/// What `__reduce__` returns: the restoring callable and its arguments.
pub(crate) type Reduced<'py> = (Bound<'py, PyAny>, (&'static str, Bound<'py, PyAny>));

/// The `__reduce__` value of an object of `kind` with `state`: `(skyfront._restore, (kind,
/// state))`.
pub(crate) fn reduce<'py>(
    py: Python<'py>,
    kind: &'static str,
    state: Bound<'py, PyAny>,
) -> PyResult<crate::Reduced<'py>> {
    let restore = py.import("skyfront")?.getattr("_restore")?;
    Ok((restore, (kind, state)))
}

/// The module `skyfront._skyfront`.
#[pymodule]
fn _skyfront(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(optimize::minimize, m)?)?;
    m.add_function(wrap_pyfunction!(_restore, m)?)?;
    m.add_function(wrap_pyfunction!(optimize::default_options, m)?)?;
    m.add_function(wrap_pyfunction!(problem::problem_names, m)?)?;
    m.add_class::<optimize::Optimizer>()?;
    m.add_class::<optimize::OptimizeResult>()?;
    m.add_class::<problem::NativeProblem>()?;
    m.add_class::<problem::BuiltinProblem>()?;
    m.add_class::<uncertain::Distribution>()?;
    m.add_function(wrap_pyfunction!(uav::plan, m)?)?;
    m.add_class::<uav::PyScenario>()?;
    m.add_class::<uav::PyPlanResult>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
