//! Problems from Python: a built-in test problem by name, or any object shaped like a pymoo
//! `Problem` (`n_var`, `n_obj`, `n_ieq_constr`, `xl`, `xu`, a vectorised `_evaluate(X, out)`).

use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use skyfront_moo::problems;
use skyfront_moo::{Bounds, MooError, Problem};

use crate::{convert, error};

/// A problem evaluated in Rust: a built-in test problem or a scenario's trajectory problem.
pub(crate) type Native = Arc<dyn Problem + Send + Sync>;

/// The default tolerance `delta` of an equality constraint `|h(x)| <= delta`: skyfront-moo's.
const DEFAULT_EQUALITY_TOLERANCE: f64 = 1e-4;

/// The dimensions and box of a problem evaluated in Python: what the optimisers need for ask
/// and tell. Its own `evaluate` is never called (the caller evaluates) and fails if it is.
#[derive(Debug, Clone)]
pub(crate) struct Shape {
    bounds: Bounds,
    objectives: usize,
    inequalities: usize,
    equalities: usize,
    equality_tolerance: f64,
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
    fn num_equality_constraints(&self) -> usize {
        self.equalities
    }
    fn equality_tolerance(&self) -> f64 {
        self.equality_tolerance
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
    /// The shape of a pymoo-shaped problem object. Its optional `equality_tolerance`
    /// attribute sets `delta` (default 1e-4); it is checked by the optimisers.
    pub(crate) fn of_object(object: &Bound<'_, PyAny>) -> PyResult<Self> {
        let variables = count(object, "n_var", None)?;
        let objectives = count(object, "n_obj", None)?;
        // pymoo before 0.6 called the inequalities `n_constr`.
        let legacy = count(object, "n_constr", Some(0))?;
        let inequalities = count(object, "n_ieq_constr", Some(legacy))?;
        let equalities = count(object, "n_eq_constr", Some(0))?;
        let equality_tolerance = match object.getattr("equality_tolerance") {
            Ok(value) if !value.is_none() => value.extract().map_err(|e| {
                error::value(format!(
                    "problem.equality_tolerance: expected a number ({e})"
                ))
            })?,
            _ => DEFAULT_EQUALITY_TOLERANCE,
        };
        if !object.hasattr("_evaluate")? {
            return Err(error::value("problem._evaluate: missing"));
        }
        let lower = convert::to_vector(&object.getattr("xl")?, variables, "problem.xl")?;
        let upper = convert::to_vector(&object.getattr("xu")?, variables, "problem.xu")?;
        let shape = Self {
            bounds: Bounds::new(lower, upper).map_err(error::moo)?,
            objectives,
            inequalities,
            equalities,
            equality_tolerance,
        };
        skyfront_moo::validate_problem(&shape).map_err(error::moo)?;
        Ok(shape)
    }

    /// The shape of a callable: the box from `xl` and `xu`, the numbers of objectives and
    /// constraints from one call at the centre of the box.
    pub(crate) fn of_callable(
        object: &Bound<'_, PyAny>,
        args: &CallableArgs<'_, '_>,
        kind: Kind,
    ) -> PyResult<Self> {
        let (Some(xl), Some(xu)) = (args.xl, args.xu) else {
            return Err(error::value(
                "xl, xu: required with a plain callable problem (its box)",
            ));
        };
        let numpy = object.py().import("numpy")?;
        let length = |b: &Bound<'_, PyAny>| -> PyResult<Option<usize>> {
            let ndim: usize = numpy.call_method1("ndim", (b,))?.extract()?;
            Ok(if ndim == 0 {
                None
            } else {
                Some(numpy.call_method1("size", (b,))?.extract()?)
            })
        };
        let variables = match (args.n_var, length(xl)?, length(xu)?) {
            (Some(n), _, _) => n,
            (None, Some(n), _) | (None, None, Some(n)) => n,
            (None, None, None) => {
                return Err(error::value(
                    "n_var: required when xl and xu are both scalars",
                ));
            }
        };
        let lower = convert::to_vector(xl, variables, "xl")?;
        let upper = convert::to_vector(xu, variables, "xu")?;
        let bounds = Bounds::new(lower, upper).map_err(error::moo)?;
        let centre: Vec<f64> = bounds
            .lower()
            .iter()
            .zip(bounds.upper())
            .map(|(l, u)| 0.5 * (l + u))
            .collect();
        let py = object.py();
        let x = if kind == Kind::VectorisedFunction {
            convert::matrix(py, centre, 1, variables)?
        } else {
            convert::vector(py, centre)
        };
        let parts = call_function(object, &x)?;
        let columns = |v: Option<&Bound<'_, PyAny>>| -> PyResult<usize> {
            match v.filter(|v| !v.is_none()) {
                None => Ok(0),
                Some(v) => {
                    let size: usize = numpy.call_method1("size", (v,))?.extract()?;
                    Ok(size)
                }
            }
        };
        let shape = Self {
            bounds,
            objectives: columns(Some(&parts[0]))?,
            inequalities: columns(parts.get(1))?,
            equalities: columns(parts.get(2))?,
            equality_tolerance: DEFAULT_EQUALITY_TOLERANCE,
        };
        skyfront_moo::validate_problem(&shape).map_err(error::moo)?;
        Ok(shape)
    }

    /// The number of inequality constraints.
    pub(crate) fn num_inequalities(&self) -> usize {
        self.inequalities
    }

    /// The shape of a problem evaluated in Rust.
    pub(crate) fn of_native(problem: &dyn Problem) -> Self {
        Self {
            bounds: problem.bounds().clone(),
            objectives: problem.num_objectives(),
            inequalities: problem.num_inequality_constraints(),
            equalities: problem.num_equality_constraints(),
            equality_tolerance: problem.equality_tolerance(),
        }
    }
}

/// How a Python problem is called.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// pymoo's `Problem`: `_evaluate(X, out)` once per batch.
    Vectorised,
    /// pymoo's `ElementwiseProblem` (`elementwise = True`): `_evaluate(x, out)` once per row.
    Elementwise,
    /// A plain callable `f(x) -> F` or `(F, G)` (or `(F, G, H)`), once per row.
    Function,
    /// A plain callable called once per batch, `f(X) -> F` or `(F, G)` (`vectorized=True`).
    VectorisedFunction,
}

/// What `minimize` and `Optimizer` take as `problem`.
pub(crate) enum Source {
    /// A built-in test problem or a `skyfront.Scenario` (evaluated in Rust, the GIL released).
    Native(Native),
    /// A pymoo-shaped Python object or a callable.
    Python {
        /// Its dimensions and box.
        shape: Shape,
        /// The object.
        object: Py<PyAny>,
        /// How it is called.
        kind: Kind,
    },
}

/// The arguments that describe a callable problem: its box and whether it takes batches.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct CallableArgs<'a, 'py> {
    /// Lower bounds (an array, or a scalar repeated `n_var` times).
    pub(crate) xl: Option<&'a Bound<'py, PyAny>>,
    /// Upper bounds.
    pub(crate) xu: Option<&'a Bound<'py, PyAny>>,
    /// Number of variables (needed when both bounds are scalars).
    pub(crate) n_var: Option<usize>,
    /// Whether the callable takes the whole batch.
    pub(crate) vectorized: bool,
}

impl std::fmt::Debug for Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Source::Native(p) => write!(f, "Native({})", p.name()),
            Source::Python { shape, kind, .. } => write!(f, "Python({kind:?}, {shape:?})"),
        }
    }
}

impl Source {
    /// A built-in name (`str`), a `skyfront.Problem` or `skyfront.Scenario` (a
    /// `NativeProblem`), a pymoo-shaped object (`ElementwiseProblem` included), or a callable
    /// with the box in `callable`.
    pub(crate) fn from_object(
        object: &Bound<'_, PyAny>,
        callable: &CallableArgs<'_, '_>,
    ) -> PyResult<Self> {
        let native = object.is_instance_of::<pyo3::types::PyString>()
            || object.cast::<NativeProblem>().is_ok();
        let pymoo_shaped = object.hasattr("_evaluate")? || object.hasattr("n_var")?;
        let function = !native && !pymoo_shaped && object.is_callable();
        if !native && !pymoo_shaped && !function {
            return Err(crate::options::type_error(
                "problem",
                "a built-in problem name (skyfront.problem_names()), a skyfront.Problem or \
                 Scenario, a callable (with xl and xu) or an object with n_var, n_obj, xl, xu \
                 and _evaluate(X, out)",
                object,
            ));
        }
        if !function && (callable.xl.is_some() || callable.xu.is_some() || callable.n_var.is_some())
        {
            return Err(error::value(
                "xl, xu, n_var: for a plain callable only (a problem object has its own)",
            ));
        }
        if let Ok(name) = object.extract::<String>() {
            return Ok(Source::Native(builtin(&name)?));
        }
        if let Ok(native) = object.cast::<NativeProblem>() {
            return Ok(Source::Native(Arc::clone(&native.get().problem)));
        }
        if function {
            let kind = if callable.vectorized {
                Kind::VectorisedFunction
            } else {
                Kind::Function
            };
            return Ok(Source::Python {
                shape: Shape::of_callable(object, callable, kind)?,
                object: object.clone().unbind(),
                kind,
            });
        }
        let elementwise = match object.getattr("elementwise") {
            Ok(flag) => flag.is_truthy()?,
            Err(_) => false,
        };
        Ok(Source::Python {
            shape: Shape::of_object(object)?,
            object: object.clone().unbind(),
            kind: if elementwise {
                Kind::Elementwise
            } else {
                Kind::Vectorised
            },
        })
    }

    /// The problem the optimiser asks and is told about: the native problem, or the Python
    /// problem's shape.
    pub(crate) fn problem(&self) -> &(dyn Problem + Send + Sync) {
        match self {
            Source::Native(p) => &**p,
            Source::Python { shape, .. } => shape,
        }
    }
}

/// The built-in test problem called `name`.
fn builtin(name: &str) -> PyResult<Native> {
    let problem: Box<dyn Problem + Send + Sync> = problems::by_name(name).map_err(error::moo)?;
    Ok(Arc::from(problem))
}

/// What a callable returned: `F`, or a tuple `(F, G)` or `(F, G, H)`.
fn call_function<'py>(
    object: &Bound<'py, PyAny>,
    x: &Bound<'py, PyAny>,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let value = object.call1((x,))?;
    if let Ok(tuple) = value.cast::<PyTuple>() {
        if tuple.is_empty() || tuple.len() > 3 {
            return Err(error::value(format!(
                "problem: returned a tuple of {} values, expected F, (F, G) or (F, G, H)",
                tuple.len()
            )));
        }
        return Ok(tuple.iter().collect());
    }
    Ok(vec![value])
}

/// Evaluates the row-major batch `x` (`rows x n_var`) with a Python problem of kind `kind`:
/// returns the objectives and the constraint values of each row (the inequalities, then the
/// equalities), flattened row-major.
pub(crate) fn evaluate_python(
    py: Python<'_>,
    object: &Py<PyAny>,
    shape: &Shape,
    kind: Kind,
    x: Vec<f64>,
    rows: usize,
) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let n = shape.bounds.len();
    match kind {
        Kind::Vectorised => evaluate_vectorised(py, object, shape, x, rows),
        Kind::VectorisedFunction => {
            let x = convert::matrix(py, x, rows, n)?;
            let parts = call_function(object.bind(py), &x)?;
            let f = convert::to_matrix(&parts[0], rows, shape.objectives, "problem's F")?;
            let constraints = constraint_values(
                parts.get(1),
                parts.get(2),
                shape,
                rows,
                ["problem's G", "problem's H"],
            )?;
            Ok((f, constraints))
        }
        Kind::Elementwise | Kind::Function => {
            let (mut f, mut constraints) = (Vec::new(), Vec::new());
            for row in x.chunks_exact(n.max(1)) {
                let x = convert::vector(py, row.to_vec());
                let (fi, gi, hi, names) = if kind == Kind::Elementwise {
                    let out = PyDict::new(py);
                    object.bind(py).call_method1("_evaluate", (x, &out))?;
                    let fi = out
                        .get_item("F")?
                        .ok_or_else(|| error::value("problem._evaluate: out[\"F\"] was not set"))?;
                    (
                        fi,
                        out.get_item("G")?,
                        out.get_item("H")?,
                        ["out[\"F\"]", "out[\"G\"]", "out[\"H\"]"],
                    )
                } else {
                    let mut parts = call_function(object.bind(py), &x)?.into_iter();
                    let fi = parts
                        .next()
                        .ok_or_else(|| error::value("problem: returned nothing"))?;
                    (
                        fi,
                        parts.next(),
                        parts.next(),
                        ["problem's F", "problem's G", "problem's H"],
                    )
                };
                f.extend(convert::to_matrix(&fi, 1, shape.objectives, names[0])?);
                constraints.extend(constraint_values(
                    gi.as_ref(),
                    hi.as_ref(),
                    shape,
                    1,
                    [names[1], names[2]],
                )?);
            }
            Ok((f, constraints))
        }
    }
}

/// [`evaluate_python`] of a pymoo `Problem`: `_evaluate(X, out)` once for the batch.
fn evaluate_vectorised(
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
    let constraints = constraint_values(
        out.get_item("G")?.as_ref(),
        out.get_item("H")?.as_ref(),
        shape,
        rows,
        ["out[\"G\"]", "out[\"H\"]"],
    )?;
    Ok((f, constraints))
}

/// The constraint buffer of `rows` solutions (per row the inequality values `g` then the
/// equality values `h`) from the arrays `g` (`rows x n_ieq_constr`) and `h`
/// (`rows x n_eq_constr`); each is required when its count is not zero. `names` name them in
/// errors.
pub(crate) fn constraint_values(
    g: Option<&Bound<'_, PyAny>>,
    h: Option<&Bound<'_, PyAny>>,
    shape: &Shape,
    rows: usize,
    names: [&str; 2],
) -> PyResult<Vec<f64>> {
    let part =
        |values: Option<&Bound<'_, PyAny>>, columns: usize, name: &str, what: &str| match values
            .filter(|v| !v.is_none())
        {
            Some(values) => convert::to_matrix(values, rows, columns, name),
            None if columns == 0 => Ok(Vec::new()),
            None => Err(error::value(format!(
                "{name}: required, the problem has {columns} {what} constraints"
            ))),
        };
    let g = part(g, shape.inequalities, names[0], "inequality")?;
    let h = part(h, shape.equalities, names[1], "equality")?;
    Ok(convert::join_columns(
        &g,
        shape.inequalities,
        &h,
        shape.equalities,
        rows,
    ))
}

/// Evaluates the row-major batch `x` with a problem evaluated in Rust. Errors name the first
/// failing row.
fn evaluate_rows(problem: &dyn Problem, x: &[f64]) -> skyfront_moo::Result<(Vec<f64>, Vec<f64>)> {
    let (n, m, c) = (
        problem.num_variables(),
        problem.num_objectives(),
        problem.num_constraints(),
    );
    let rows = x.len() / n.max(1);
    let (mut f, mut g) = (vec![0.0; rows * m], vec![0.0; rows * c]);
    for (i, row) in x.chunks_exact(n).enumerate() {
        skyfront_moo::evaluate_checked(
            problem,
            row,
            &mut f[i * m..(i + 1) * m],
            &mut g[i * c..(i + 1) * c],
        )?;
    }
    Ok((f, g))
}

/// Evaluates the rows of `x` (anything `numpy.asarray` takes, `(n, n_var)`, a 1-D array being
/// one row) with a problem evaluated in Rust, the GIL released: `(F, G)` as arrays.
pub(crate) fn evaluate_native<'py>(
    py: Python<'py>,
    problem: &(dyn Problem + Sync),
    x: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let n = problem.num_variables();
    let rows = batch_rows(x, n, "X")?;
    let x = convert::to_matrix(x, rows, n, "X")?;
    let (f, g) = py
        .detach(|| evaluate_rows(problem, &x))
        .map_err(error::moo)?;
    Ok((
        convert::matrix(py, f, rows, problem.num_objectives())?,
        convert::matrix(py, g, rows, problem.num_constraints())?,
    ))
}

/// The names of the built-in test problems.
#[pyfunction]
pub(crate) fn problem_names() -> Vec<&'static str> {
    problems::NAMES.to_vec()
}

/// The base of the problems evaluated in Rust (``skyfront.Problem``, ``skyfront.Scenario``):
/// pymoo ``Problem``'s attributes and vectorised ``_evaluate``, the GIL released while Rust
/// evaluates. ``minimize`` and ``Optimizer`` run such a problem entirely in Rust.
#[pyclass(name = "NativeProblem", module = "skyfront", subclass, frozen)]
pub(crate) struct NativeProblem {
    problem: Native,
}

impl NativeProblem {
    /// The base of a subclass holding `problem`.
    pub(crate) fn new(problem: Native) -> Self {
        Self { problem }
    }
}

impl std::fmt::Debug for NativeProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "NativeProblem({:?})", self.problem.name())
    }
}

#[pymethods]
impl NativeProblem {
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
        self.problem.num_inequality_constraints()
    }

    /// Number of equality constraints (0 for every problem evaluated in Rust here).
    #[getter]
    fn n_eq_constr(&self) -> usize {
        self.problem.num_equality_constraints()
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

    /// pymoo's vectorised evaluation of the rows of ``X`` (``(n, n_var)``): sets ``out["F"]``
    /// and ``out["G"]``.
    #[pyo3(signature = (X, out, *_args, **_kwargs))]
    #[allow(non_snake_case)]
    fn _evaluate<'py>(
        &self,
        py: Python<'py>,
        X: &Bound<'py, PyAny>,
        out: &Bound<'py, PyDict>,
        _args: &Bound<'py, PyTuple>,
        _kwargs: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<()> {
        let (f, g) = evaluate_native(py, &*self.problem, X)?;
        out.set_item("F", f)?;
        out.set_item("G", g)?;
        Ok(())
    }
}

/// A built-in test problem, shaped like a pymoo ``Problem`` (``n_var``, ``n_obj``,
/// ``n_ieq_constr``, ``xl``, ``xu``, ``_evaluate(X, out)``) and picklable, so that its
/// batches can be evaluated anywhere (a Dask worker, another process). Evaluation runs in Rust
/// with the GIL released.
#[pyclass(name = "Problem", module = "skyfront", extends = NativeProblem, frozen)]
pub(crate) struct BuiltinProblem {
    name: String,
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
    fn new(name: &Bound<'_, PyAny>) -> PyResult<PyClassInitializer<Self>> {
        if !name.is_instance_of::<pyo3::types::PyString>() {
            return Err(crate::options::type_error(
                "name",
                "a built-in problem name (a str, see skyfront.problem_names())",
                name,
            ));
        }
        let name: String = name.extract()?;
        let name = name.as_str();
        Ok(
            PyClassInitializer::from(NativeProblem::new(builtin(name)?)).add_subclass(Self {
                name: name.to_owned(),
            }),
        )
    }

    /// The problem's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Evaluates the rows of ``X`` (``n x n_var``): returns ``(F, G)``.
    #[allow(non_snake_case)]
    fn evaluate<'py>(
        slf: &Bound<'py, Self>,
        X: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        evaluate_native(slf.py(), &*slf.as_super().get().problem, X)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        Ok((slf.get_type().into_any(), (slf.get().name.clone(),)))
    }

    fn __repr__(&self) -> String {
        format!("skyfront.Problem({:?})", self.name)
    }
}

/// The number of rows of a batch `what` with `n` columns (a 1-D array is one row).
pub(crate) fn batch_rows(x: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<usize> {
    let shape: Vec<usize> = x
        .py()
        .import("numpy")?
        .call_method1("shape", (x,))
        .and_then(|shape| shape.extract())
        .map_err(|e| error::value(format!("{what}: not an array of numbers ({e})")))?;
    match shape.as_slice() {
        [rows, _] => Ok(*rows),
        [_] => Ok(1),
        _ => Err(error::value(format!(
            "{what}: expected shape (rows, {n}), got {shape:?}"
        ))),
    }
}

/// A Python problem as a [`Problem`] the optimisers evaluate themselves (so that `minimize`
/// runs it through `Run::solve` and its observer): each batch is one Python call (a row per
/// call for the elementwise kinds), the GIL attached. The first Python exception is kept
/// (`take_error`) and every later evaluation fails at once, so that the run stops and the
/// exception is raised as it was.
pub(crate) struct PythonProblem<'a> {
    shape: &'a Shape,
    object: &'a Py<PyAny>,
    kind: Kind,
    error: std::sync::Mutex<Option<PyErr>>,
}

impl std::fmt::Debug for PythonProblem<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PythonProblem({:?})", self.kind)
    }
}

impl<'a> PythonProblem<'a> {
    /// The problem `object` of `shape`, called as `kind`.
    pub(crate) fn new(shape: &'a Shape, object: &'a Py<PyAny>, kind: Kind) -> Self {
        Self {
            shape,
            object,
            kind,
            error: std::sync::Mutex::new(None),
        }
    }

    /// The exception an evaluation raised, if any.
    pub(crate) fn take_error(&self) -> Option<PyErr> {
        self.error.lock().ok().and_then(|mut e| e.take())
    }

    fn failed(&self) -> bool {
        self.error.lock().map(|e| e.is_some()).unwrap_or(true)
    }
}

impl Problem for PythonProblem<'_> {
    fn bounds(&self) -> &Bounds {
        &self.shape.bounds
    }
    fn num_objectives(&self) -> usize {
        self.shape.objectives
    }
    fn num_inequality_constraints(&self) -> usize {
        self.shape.inequalities
    }
    fn num_equality_constraints(&self) -> usize {
        self.shape.equalities
    }
    fn equality_tolerance(&self) -> f64 {
        self.shape.equality_tolerance
    }
    fn name(&self) -> &str {
        self.shape.name()
    }
    fn evaluate(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) -> skyfront_moo::Result<()> {
        self.evaluate_batch(x, f, g)
    }
    fn evaluate_batch(
        &self,
        variables: &[f64],
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) -> skyfront_moo::Result<()> {
        let rows = skyfront_moo::check_batch(self, variables, objectives, constraints)?;
        if self.failed() {
            return Err(MooError::evaluation_message("the python problem raised"));
        }
        let values = Python::attach(|py| {
            evaluate_python(
                py,
                self.object,
                self.shape,
                self.kind,
                variables.to_vec(),
                rows,
            )
        });
        match values {
            Ok((f, g)) => {
                objectives.copy_from_slice(&f);
                constraints.copy_from_slice(&g);
                Ok(())
            }
            Err(e) => {
                if let Ok(mut slot) = self.error.lock() {
                    slot.get_or_insert(e);
                }
                Err(MooError::evaluation_message("the python problem raised"))
            }
        }
    }
}
