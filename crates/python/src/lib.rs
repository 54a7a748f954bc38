//! The native module of the `skyfront` Python package (`skyfront._skyfront`): a thin shell
//! over `skyfront-moo`, `skyfront-uncertain`, `skyfront-trajectory` and `skyfront-mission`
//! that converts arguments and NumPy arrays and maps errors to Python exceptions. The Python
//! package (`python/skyfront`) re-exports it with typed stubs; its tests are in
//! `python/tests` (pytest, run by `.ci/run`). See `docs/python.md`.

mod convert;
mod error;
mod interrupt;
mod optimize;
mod problem;
mod uav;
mod uncertain;

use pyo3::prelude::*;

/// The module `skyfront._skyfront`.
#[pymodule]
fn _skyfront(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(optimize::minimize, m)?)?;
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
