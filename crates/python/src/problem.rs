//! Problems from Python: a built-in test problem by name, or any object shaped like a pymoo
//! `Problem` (`n_var`, `n_obj`, `n_ieq_constr`, `xl`, `xu`, a vectorised `_evaluate(X, out)`).

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use skyfront_moo::problems::{self, TestProblem};
use skyfront_moo::{Bounds, MooError, Problem};

use crate::{convert, error};

/// A built-in test problem.
pub(crate) type Builtin = Box<dyn TestProblem + Send + Sync>;

/// The dimensions and box of a problem evaluated in Python: what the optimisers need for ask
/// and tell. Its own `evaluate` is never called (the caller evaluates) and fails if it is.
#[derive(Debug, Clone)]
pub(crate) struct Shape {
    bounds: Bounds,
    objectives: usize,
    inequalities: usize,
}

impl Problem for Shape {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    fn num_objectives(&self) -> usize {
        self.objectives
    }
    fn num_inequality_constraints(&self) -> usize {
        self.inequalities
    }
    fn name(&self) -> &str {
        "python problem"
    }
    fn evaluate(&self, _: &[f64], _: &mut [f64], _: &mut [f64]) -> skyfront_moo::Result<()> {
        Err(MooError::evaluation_message(
            "a python problem is evaluated in python, not by the optimiser",
        ))
    }
}

/// An integer attribute of a pymoo-shaped problem (`default` when it is absent).
fn count(object: &Bound<'_, PyAny>, name: &str, default: Option<usize>) -> PyResult<usize> {
    match object.getattr(name) {
        Ok(value) if !value.is_none() => value.extract().map_err(|e| {
            error::value(format!(
                "problem.{name}: expected a non-negative integer ({e})"
            ))
        }),
        _ => default.ok_or_else(|| {
            error::value(format!(
                "problem.{name}: missing (a problem is a built-in name or an object with \
                 n_var, n_obj, n_ieq_constr, xl, xu and _evaluate(X, out))"
            ))
        }),
    }
}

impl Shape {
    /// The shape of a pymoo-shaped problem object.
    pub(crate) fn of_object(object: &Bound<'_, PyAny>) -> PyResult<Self> {
        let variables = count(object, "n_var", None)?;
        let objectives = count(object, "n_obj", None)?;
        // pymoo before 0.6 called the inequalities `n_constr`.
        let legacy = count(object, "n_constr", Some(0))?;
        let inequalities = count(object, "n_ieq_constr", Some(legacy))?;
        let equalities = count(object, "n_eq_constr", Some(0))?;
        if equalities > 0 {
            return Err(error::value(format!(
                "problem.n_eq_constr: equality constraints are not supported from python \
                 (got {equalities}); write h(x) = 0 as |h(x)| - tolerance <= 0"
            )));
        }
        if !object.hasattr("_evaluate")? {
            return Err(error::value("problem._evaluate: missing"));
        }
        let lower = convert::to_vector(&object.getattr("xl")?, variables, "problem.xl")?;
        let upper = convert::to_vector(&object.getattr("xu")?, variables, "problem.xu")?;
        let bounds = Bounds::new(lower, upper).map_err(error::moo)?;
        if objectives == 0 {
            return Err(error::moo(MooError::NoObjectives));
        }
        Ok(Self {
            bounds,
            objectives,
            inequalities,
        })
    }

    /// The shape of a built-in problem.
    pub(crate) fn of_builtin(problem: &Builtin) -> Self {
        Self {
            bounds: problem.bounds().clone(),
            objectives: problem.num_objectives(),
            inequalities: problem.num_constraints(),
        }
    }
}

/// What `minimize` and `Optimizer` take as `problem`.
pub(crate) enum Source {
    /// A built-in test problem (evaluated in Rust, the GIL released).
    Builtin(Builtin),
    /// A pymoo-shaped Python object.
    Python {
        /// Its dimensions and box.
        shape: Shape,
        /// The object.
        object: Py<PyAny>,
    },
}

impl std::fmt::Debug for Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Source::Builtin(p) => write!(f, "Builtin({})", p.name()),
            Source::Python { shape, .. } => write!(f, "Python({shape:?})"),
        }
    }
}

impl Source {
    /// A built-in name (`str`), a `skyfront.Problem`, or a pymoo-shaped object.
    pub(crate) fn from_object(object: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(name) = object.extract::<String>() {
            return Ok(Source::Builtin(
                problems::by_name(&name).map_err(error::moo)?,
            ));
        }
        if let Ok(builtin) = object.cast::<BuiltinProblem>() {
            let name = builtin.borrow().name.clone();
            return Ok(Source::Builtin(
                problems::by_name(&name).map_err(error::moo)?,
            ));
        }
        Ok(Source::Python {
            shape: Shape::of_object(object)?,
            object: object.clone().unbind(),
        })
    }

    /// The dimensions and box.
    pub(crate) fn shape(&self) -> Shape {
        match self {
            Source::Builtin(p) => Shape::of_builtin(p),
            Source::Python { shape, .. } => shape.clone(),
        }
    }
}

/// Evaluates the row-major batch `x` (`rows x n_var`) with a pymoo-shaped problem's
/// `_evaluate(X, out)`: returns `out["F"]` and `out["G"]` flattened row-major.
pub(crate) fn evaluate_python(
    py: Python<'_>,
    object: &Py<PyAny>,
    shape: &Shape,
    x: Vec<f64>,
    rows: usize,
) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let x = convert::matrix(py, x, rows, shape.bounds.len())?;
    let out = PyDict::new(py);
    object.bind(py).call_method1("_evaluate", (x, &out))?;
    let f = out
        .get_item("F")?
        .ok_or_else(|| error::value("problem._evaluate: out[\"F\"] was not set"))?;
    let f = convert::to_matrix(&f, rows, shape.objectives, "out[\"F\"]")?;
    let g = if shape.inequalities == 0 {
        Vec::new()
    } else {
        let g = out.get_item("G")?.ok_or_else(|| {
            error::value(format!(
                "problem._evaluate: out[\"G\"] was not set (n_ieq_constr = {})",
                shape.inequalities
            ))
        })?;
        convert::to_matrix(&g, rows, shape.inequalities, "out[\"G\"]")?
    };
    Ok((f, g))
}

/// Evaluates the row-major batch `x` with a built-in problem, in parallel on rayon's pool when
/// asked. Errors name the first failing row.
pub(crate) fn evaluate_builtin(
    problem: &Builtin,
    x: &[f64],
) -> skyfront_moo::Result<(Vec<f64>, Vec<f64>)> {
    let (n, m, c) = (
        problem.num_variables(),
        problem.num_objectives(),
        problem.num_constraints(),
    );
    let rows = x.len() / n.max(1);
    let (mut f, mut g) = (vec![0.0; rows * m], vec![0.0; rows * c]);
    for (i, row) in x.chunks_exact(n).enumerate() {
        skyfront_moo::evaluate_checked(
            &**problem,
            row,
            &mut f[i * m..(i + 1) * m],
            &mut g[i * c..(i + 1) * c],
        )?;
    }
    Ok((f, g))
}

/// The names of the built-in test problems.
#[pyfunction]
pub(crate) fn problem_names() -> Vec<&'static str> {
    problems::NAMES.to_vec()
}

/// A built-in test problem, shaped like a pymoo ``Problem`` (``n_var``, ``n_obj``,
/// ``n_ieq_constr``, ``xl``, ``xu``, ``_evaluate(X, out)``) and picklable, so that its
/// batches can be evaluated anywhere (a Dask worker, another process). Evaluation runs in Rust
/// with the GIL released.
#[pyclass(name = "Problem", module = "skyfront", frozen)]
pub(crate) struct BuiltinProblem {
    name: String,
    problem: Builtin,
}

impl std::fmt::Debug for BuiltinProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Problem({:?})", self.name)
    }
}

#[pymethods]
impl BuiltinProblem {
    /// The built-in problem called ``name`` (see ``skyfront.problem_names()``).
    #[new]
    fn new(name: &str) -> PyResult<Self> {
        Ok(Self {
            name: name.to_owned(),
            problem: problems::by_name(name).map_err(error::moo)?,
        })
    }

    /// The problem's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Number of decision variables.
    #[getter]
    fn n_var(&self) -> usize {
        self.problem.num_variables()
    }

    /// Number of objectives.
    #[getter]
    fn n_obj(&self) -> usize {
        self.problem.num_objectives()
    }

    /// Number of inequality constraints ``g(x) <= 0``.
    #[getter]
    fn n_ieq_constr(&self) -> usize {
        self.problem.num_constraints()
    }

    /// Number of equality constraints (always 0 for the built-in problems exposed here).
    #[getter]
    fn n_eq_constr(&self) -> usize {
        0
    }

    /// Lower bounds.
    #[getter]
    fn xl<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        convert::vector(py, self.problem.bounds().lower().to_vec())
    }

    /// Upper bounds.
    #[getter]
    fn xu<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        convert::vector(py, self.problem.bounds().upper().to_vec())
    }

    /// Evaluates the rows of ``X`` (``n x n_var``): returns ``(F, G)``.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let n = self.problem.num_variables();
        let rows = batch_rows(x, n)?;
        let x = convert::to_matrix(x, rows, n, "X")?;
        let (f, g) = py
            .detach(|| evaluate_builtin(&self.problem, &x))
            .map_err(error::moo)?;
        Ok((
            convert::matrix(py, f, rows, self.problem.num_objectives())?,
            convert::matrix(py, g, rows, self.problem.num_constraints())?,
        ))
    }

    /// pymoo's vectorised evaluation: fills ``out["F"]`` and ``out["G"]``.
    #[pyo3(signature = (x, out, *_args, **_kwargs))]
    fn _evaluate<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        out: &Bound<'py, PyDict>,
        _args: &Bound<'py, PyTuple>,
        _kwargs: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<()> {
        let (f, g) = self.evaluate(py, x)?;
        out.set_item("F", f)?;
        out.set_item("G", g)?;
        Ok(())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        Ok((slf.get_type().into_any(), (slf.borrow().name.clone(),)))
    }

    fn __repr__(&self) -> String {
        format!("skyfront.Problem({:?})", self.name)
    }
}

/// The number of rows of a batch `X` with `n` columns (a 1-D `X` is one row).
fn batch_rows(x: &Bound<'_, PyAny>, n: usize) -> PyResult<usize> {
    let shape: Vec<usize> = x
        .py()
        .import("numpy")?
        .call_method1("shape", (x,))?
        .extract()?;
    match shape.as_slice() {
        [rows, _] => Ok(*rows),
        [_] => Ok(1),
        _ => Err(error::value(format!(
            "X: expected shape (rows, {n}), got {shape:?}"
        ))),
    }
}
