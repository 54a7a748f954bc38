//! [`TestProblem`] and the helpers the test problems share (a module of its own, so that
//! the problems use it and `problems` only re-exports them).

use crate::error::{MooError, Result};
use crate::problem::Problem;

/// A problem whose true Pareto front is known analytically.
pub trait TestProblem: Problem {
    /// `n` points of the true Pareto front (objective vectors), evenly spread.
    ///
    /// Two-objective problems return exactly `n` points spaced evenly by arc length along the
    /// front: the points are split over the connected parts of a disconnected front in
    /// proportion to their lengths, and each part keeps its end points (when it gets two or
    /// more points). The order is along the front. Problems with
    /// three or more objectives return the Das-Dennis simplex lattice with the most divisions
    /// that gives at most `n` points (e.g. 990 points for `n = 1000` and three objectives).
    ///
    /// # Errors
    /// [`MooError::InvalidParameter`] when `n` is 0 (or smaller than the number of objectives
    /// for lattice fronts).
    fn reference_front(&self, n: usize) -> Result<Vec<Vec<f64>>>;

    /// Decision vectors of the Pareto set whose objective vectors are
    /// [`TestProblem::reference_front`]`(n)`, in the same order (up to rounding for lattice
    /// fronts). Every returned vector is feasible and inside the box.
    ///
    /// # Errors
    /// As [`TestProblem::reference_front`].
    fn pareto_set(&self, n: usize) -> Result<Vec<Vec<f64>>>;
}

/// Checks the buffer lengths given to `evaluate`, so that a wrong call is an error, not a panic.
pub(crate) fn check_buffers<P: Problem + ?Sized>(
    problem: &P,
    x: &[f64],
    objectives: &[f64],
    constraints: &[f64],
) -> Result<()> {
    let checks = [
        ("decision vector", problem.num_variables(), x.len()),
        (
            "objective buffer",
            problem.num_objectives(),
            objectives.len(),
        ),
        (
            "constraint buffer",
            problem.num_constraints(),
            constraints.len(),
        ),
    ];
    for (what, expected, actual) in checks {
        if expected != actual {
            return Err(MooError::DimensionMismatch {
                what,
                expected,
                actual,
            });
        }
    }
    Ok(())
}

/// Objective vectors of `xs`.
pub(crate) fn evaluate_all<P: Problem + ?Sized>(
    problem: &P,
    xs: &[Vec<f64>],
) -> Result<Vec<Vec<f64>>> {
    let mut g = vec![0.0; problem.num_constraints()];
    xs.iter()
        .map(|x| {
            let mut f = vec![0.0; problem.num_objectives()];
            problem.evaluate(x, &mut f, &mut g)?;
            Ok(f)
        })
        .collect()
}
