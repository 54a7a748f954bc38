//! `minimize` and `Optimizer`: BB-CMOPSO or NSGA-II on a built-in or pymoo-shaped problem.

use pyo3::prelude::*;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::bbcmopso::{BbCmopso, BbCmopsoParams, Kernels};
use skyfront_moo::{
    AlgorithmKind, MooError, Nsga2, Nsga2Params, Problem, Run, RunResult, RunStatus, StopReason,
    Termination,
};

use crate::interrupt::{Stop, interruptible};
use crate::problem::{self, Shape, Source};
use crate::{convert, error};

/// The generator of every run, as `skyfront optimize` seeds it.
type Rng = Xoshiro256PlusPlus;

/// The optimiser called `name` (`"bb-cmopso"` or `"nsga2"`).
pub(crate) fn algorithm_kind(name: &str) -> PyResult<AlgorithmKind> {
    AlgorithmKind::ALL
        .into_iter()
        .find(|a| a.name() == name)
        .ok_or_else(|| {
            error::value(format!(
                "algorithm: unknown optimiser {name:?}, expected \"bb-cmopso\" or \"nsga2\""
            ))
        })
}

/// The options shared by `minimize` and `Optimizer`, checked once.
#[derive(Debug, Clone)]
struct Settings {
    algorithm: AlgorithmKind,
    population: usize,
    reserve: Option<usize>,
    termination: Termination,
    seed: u64,
    kernels: Kernels,
}

/// The budget of `evaluations` or `generations` (not both; default 250 generations), checked.
fn termination(evaluations: Option<usize>, generations: Option<usize>) -> PyResult<Termination> {
    let termination = match (evaluations, generations) {
        (Some(_), Some(_)) => {
            return Err(error::value(
                "evaluations, generations: give one budget, not both",
            ));
        }
        (Some(e), None) => Termination::Evaluations(e),
        (None, g) => Termination::Generations(g.unwrap_or(250)),
    };
    termination.validate().map_err(error::moo)?;
    Ok(termination)
}

impl Settings {
    /// A fresh run, built as `skyfront optimize` builds it.
    fn run(&self) -> Result<AnyRun, MooError> {
        let rng = Rng::seed_from_u64(self.seed);
        let termination = self.termination.clone();
        Ok(match self.algorithm {
            AlgorithmKind::Nsga2 => AnyRun::Nsga2(Run::new(
                Nsga2::new(Nsga2Params {
                    population_size: self.population,
                    ..Nsga2Params::default()
                })?,
                rng,
                termination,
            )?),
            AlgorithmKind::BbCmopso => {
                let paper = BbCmopsoParams::paper_table1();
                let reserve = self.reserve.unwrap_or(paper.feasible_capacity);
                AnyRun::BbCmopso(Run::new(
                    BbCmopso::new(BbCmopsoParams {
                        swarm_size: self.population,
                        feasible_capacity: reserve,
                        infeasible_capacity: reserve,
                        kernels: self.kernels,
                        ..paper
                    })?,
                    rng,
                    termination,
                )?)
            }
        })
    }
}

/// A run of either optimiser (one per Python object, so the size difference does not matter).
#[derive(Debug)]
#[allow(clippy::large_enum_variant)]
enum AnyRun {
    Nsga2(Run<Nsga2, Rng>),
    BbCmopso(Run<BbCmopso, Rng>),
}

impl AnyRun {
    /// The next batch, copied (row-major, with its number of rows), or `None` once finished.
    fn ask<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
    ) -> Result<Option<(Vec<f64>, usize)>, MooError> {
        let batch = match self {
            AnyRun::Nsga2(run) => run.ask(problem)?,
            AnyRun::BbCmopso(run) => run.ask(problem)?,
        };
        Ok(batch.map(|b| (b.as_flat().to_vec(), b.len())))
    }

    /// Tells the pending batch's values.
    fn tell<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
        f: &[f64],
        g: &[f64],
    ) -> Result<(), MooError> {
        match self {
            AnyRun::Nsga2(run) => run.tell(problem, f, g).map(drop),
            AnyRun::BbCmopso(run) => run.tell(problem, f, g).map(drop),
        }
    }

    /// Runs to the end with the optimiser's own evaluation, or until `stop` is requested.
    fn solve<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
        mut stop: Stop<'_>,
    ) -> Result<RunResult, MooError> {
        match self {
            AnyRun::Nsga2(run) => run.solve(problem, &mut stop),
            AnyRun::BbCmopso(run) => run.solve(problem, &mut stop),
        }
    }

    /// The result so far.
    fn result<P: Problem + ?Sized>(&self, problem: &P) -> Result<RunResult, MooError> {
        match self {
            AnyRun::Nsga2(run) => run.result(problem),
            AnyRun::BbCmopso(run) => run.result(problem),
        }
    }

    /// Whether nothing is left to ask ([`skyfront_moo::Run::finished`]).
    fn finished(&self) -> bool {
        match self {
            AnyRun::Nsga2(run) => run.finished(),
            AnyRun::BbCmopso(run) => run.finished(),
        }
    }
}

/// The name of a stop reason, as the result files write it.
fn stop_name(reason: StopReason) -> &'static str {
    match reason {
        StopReason::Generations => "generations",
        StopReason::Evaluations => "evaluations",
        StopReason::WallTime => "wall_time",
        StopReason::Observer => "observer",
        StopReason::Optimizer => "optimizer",
        _ => "caller",
    }
}

/// The outcome of a run: the front as NumPy arrays and the run's counters.
#[pyclass(module = "skyfront", frozen, get_all)]
#[derive(Debug)]
pub(crate) struct OptimizeResult {
    /// Decision vectors of the front, ``(n, n_var)``.
    #[pyo3(name = "X")]
    x: Py<PyAny>,
    /// Objectives of the front, ``(n, n_obj)``.
    #[pyo3(name = "F")]
    f: Py<PyAny>,
    /// Inequality constraint values of the front, ``(n, n_ieq_constr)`` (``g <= 0`` holds).
    #[pyo3(name = "G")]
    g: Py<PyAny>,
    /// Equality constraint values of the front, ``(n, n_eq_constr)`` (``|h| <= tolerance``
    /// holds).
    #[pyo3(name = "H")]
    h: Py<PyAny>,
    /// Total constraint violation of each member of the front, ``(n,)``.
    #[pyo3(name = "CV")]
    cv: Py<PyAny>,
    /// Whether the front is feasible (otherwise it holds the least-violating solutions).
    feasible: bool,
    /// The optimiser's name.
    algorithm: String,
    /// Evaluations used, the initial population included.
    evaluations: usize,
    /// Generations completed, the initial population being the first.
    generations: usize,
    /// Why the run stopped.
    stop_reason: String,
    /// Wall time of the run in seconds.
    elapsed: f64,
}

impl OptimizeResult {
    /// The result of a run of a problem with `inequalities` inequality constraints (its
    /// constraint columns are the inequalities, then the equalities).
    fn new(py: Python<'_>, result: &RunResult, inequalities: usize) -> PyResult<Self> {
        let front = &result.front;
        let (n, constraints) = (front.len(), front.num_constraints());
        let (g, h) = convert::split_columns(front.all_constraints(), constraints, inequalities);
        Ok(Self {
            x: convert::matrix(py, front.all_variables().to_vec(), n, front.num_variables())?
                .unbind(),
            f: convert::matrix(
                py,
                front.all_objectives().to_vec(),
                n,
                front.num_objectives(),
            )?
            .unbind(),
            g: convert::matrix(py, g, n, inequalities)?.unbind(),
            h: convert::matrix(py, h, n, constraints - inequalities)?.unbind(),
            cv: convert::vector(py, front.violations().to_vec()).unbind(),
            feasible: result.status == RunStatus::Feasible,
            algorithm: result.algorithm.clone(),
            evaluations: result.evaluations,
            generations: result.generations,
            stop_reason: stop_name(result.stop_reason).to_owned(),
            elapsed: result.elapsed.as_secs_f64(),
        })
    }
}

impl OptimizeResult {
    /// The result of a pickled state (the fields in their declared order).
    pub(crate) fn restore(state: &Bound<'_, PyAny>) -> PyResult<Self> {
        #[allow(clippy::type_complexity)]
        let (x, f, g, h, cv, feasible, algorithm, evaluations, generations, stop_reason, elapsed): (
            Py<PyAny>,
            Py<PyAny>,
            Py<PyAny>,
            Py<PyAny>,
            Py<PyAny>,
            bool,
            String,
            usize,
            usize,
            String,
            f64,
        ) = state.extract()?;
        Ok(Self {
            x,
            f,
            g,
            h,
            cv,
            feasible,
            algorithm,
            evaluations,
            generations,
            stop_reason,
            elapsed,
        })
    }
}

#[pymethods]
impl OptimizeResult {
    /// Pickling (``pickle``, Dask): the arrays and counters.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::Reduced<'py>> {
        let state = (
            self.x.clone_ref(py),
            self.f.clone_ref(py),
            self.g.clone_ref(py),
            self.h.clone_ref(py),
            self.cv.clone_ref(py),
            self.feasible,
            self.algorithm.clone(),
            self.evaluations,
            self.generations,
            self.stop_reason.clone(),
            self.elapsed,
        )
            .into_pyobject(py)?
            .into_any();
        crate::reduce(py, "OptimizeResult", state)
    }

    fn __repr__(&self) -> String {
        format!(
            "OptimizeResult(algorithm={:?}, feasible={}, evaluations={}, generations={}, stop_reason={:?})",
            self.algorithm,
            if self.feasible { "True" } else { "False" },
            self.evaluations,
            self.generations,
            self.stop_reason
        )
    }
}

/// Runs BB-CMOPSO (the paper's Table 1 parameters) or NSGA-II on ``problem`` and returns
/// the front as NumPy arrays (an ``OptimizeResult``).
///
/// ``problem``: a built-in name (``skyfront.problem_names()``) or ``skyfront.Problem``,
/// evaluated in Rust with the GIL released; or any object shaped like a pymoo ``Problem``
/// (``n_var``, ``n_obj``, ``n_ieq_constr``, ``xl``, ``xu``, ``_evaluate(X, out)`` filling
/// ``out["F"]`` and ``out["G"]``), called once per generation with the whole batch.
/// ``algorithm``: ``"bb-cmopso"`` or ``"nsga2"``. ``population``: population or swarm size.
/// ``reserve``: BB-CMOPSO's reserve set capacity (default 500). One budget: ``evaluations``
/// or ``generations`` (default 250 generations, the initial population being the first).
/// ``seed``: the Xoshiro256++ seed; the same seed gives the same front as the Rust API and
/// ``skyfront optimize``. ``kernels``: BB-CMOPSO's leader choice and reserve updates,
/// ``"fast"`` (default) or ``"reference"`` (the paper's rules as written, slower, the same
/// front bit for bit).
///
/// Raises ``ValueError`` for bad arguments or values (with the Rust message) and whatever
/// the problem's ``_evaluate`` raises.
#[pyfunction]
#[pyo3(signature = (problem, algorithm = "bb-cmopso", *, population = 100, reserve = None,
                    evaluations = None, generations = None, seed = 1, kernels = "fast"))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn minimize(
    py: Python<'_>,
    problem: &Bound<'_, PyAny>,
    algorithm: &str,
    population: usize,
    reserve: Option<usize>,
    evaluations: Option<usize>,
    generations: Option<usize>,
    seed: u64,
    kernels: &str,
) -> PyResult<OptimizeResult> {
    let mut optimizer = Optimizer::new(
        algorithm,
        problem,
        population,
        reserve,
        evaluations,
        generations,
        seed,
        kernels,
    )?;
    let result = match &optimizer.source {
        Source::Native(native) => {
            interruptible(py, |stop| optimizer.run.solve(&**native, stop))?.map_err(error::moo)?
        }
        Source::Python { shape, object } => {
            while let Some((x, rows)) = optimizer.run.ask(shape).map_err(error::moo)? {
                let (f, g) = problem::evaluate_python(py, object, shape, x, rows)?;
                optimizer.run.tell(shape, &f, &g).map_err(error::moo)?;
            }
            optimizer.run.result(shape).map_err(error::moo)?
        }
    };
    OptimizeResult::new(py, &result, optimizer.shape.num_inequality_constraints())
}

/// The run of ``minimize`` driven by ask and tell: ``ask()`` returns the next batch
/// (``(n, n_var)``), the caller evaluates it anywhere (a Dask cluster, a simulator) and
/// ``tell(F, G)`` hands the values back in the order asked. Every random draw happens in
/// ``ask``, so the same seed gives the front of ``minimize``, however the batches are
/// evaluated. Arguments as ``minimize``; ``problem`` gives only the dimensions and bounds.
#[pyclass(module = "skyfront")]
#[derive(Debug)]
pub(crate) struct Optimizer {
    settings: Settings,
    source: Source,
    shape: Shape,
    run: AnyRun,
    /// Rows of the pending batch.
    pending: Option<usize>,
}

#[pymethods]
impl Optimizer {
    #[new]
    #[pyo3(signature = (algorithm = "bb-cmopso", *, problem, population = 100, reserve = None,
                        evaluations = None, generations = None, seed = 1, kernels = "fast"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        algorithm: &str,
        problem: &Bound<'_, PyAny>,
        population: usize,
        reserve: Option<usize>,
        evaluations: Option<usize>,
        generations: Option<usize>,
        seed: u64,
        kernels: &str,
    ) -> PyResult<Self> {
        // `skyfront optimize`'s rules and defaults.
        let settings = Settings {
            algorithm: algorithm_kind(algorithm)?,
            population,
            reserve,
            termination: termination(evaluations, generations)?,
            seed,
            kernels: kernels.parse().map_err(error::moo)?,
        };
        if reserve.is_some() && settings.algorithm != AlgorithmKind::BbCmopso {
            return Err(error::value(
                "reserve: applies to bb-cmopso only (NSGA-II has no reserve sets)",
            ));
        }
        let source = Source::from_object(problem)?;
        let shape = Shape::of_native(source.problem());
        let run = settings.run().map_err(error::moo)?;
        Ok(Self {
            settings,
            source,
            shape,
            run,
            pending: None,
        })
    }

    /// The next batch to evaluate, ``(n, n_var)``; the same batch again until it is told;
    /// ``None`` once the run has finished.
    fn ask<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let batch = self.run.ask(self.source.problem()).map_err(error::moo)?;
        match batch {
            None => {
                self.pending = None;
                Ok(None)
            }
            Some((x, rows)) => {
                self.pending = Some(rows);
                Ok(Some(convert::matrix(
                    py,
                    x,
                    rows,
                    self.shape.bounds().len(),
                )?))
            }
        }
    }

    /// The values of the batch ``ask`` returned, rows in the order asked: ``F`` is
    /// ``(n, n_obj)``, ``G`` ``(n, n_ieq_constr)`` and ``H`` ``(n, n_eq_constr)`` (each
    /// required when the problem has such constraints).
    #[pyo3(signature = (F, G = None, H = None))]
    #[allow(non_snake_case)]
    fn tell(
        &mut self,
        F: &Bound<'_, PyAny>,
        G: Option<&Bound<'_, PyAny>>,
        H: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let rows = self.pending.ok_or_else(|| {
            error::moo(MooError::NothingAsked {
                algorithm: "optimizer",
            })
        })?;
        let f = convert::to_matrix(F, rows, self.shape.num_objectives(), "F")?;
        let constraints = problem::constraint_values(G, H, &self.shape, rows, ["G", "H"])?;
        self.run
            .tell(self.source.problem(), &f, &constraints)
            .map_err(error::moo)?;
        self.pending = None;
        Ok(())
    }

    /// Whether the run has finished: nothing is left to ask (``ask`` would return ``None``),
    /// true as soon as the last batch of the budget is told.
    fn finished(&self) -> bool {
        self.pending.is_none() && self.run.finished()
    }

    /// The result so far (the final one once ``finished()``).
    fn result(&self, py: Python<'_>) -> PyResult<OptimizeResult> {
        let result = self.run.result(self.source.problem()).map_err(error::moo)?;
        OptimizeResult::new(py, &result, self.shape.num_inequality_constraints())
    }

    /// Number of decision variables.
    #[getter]
    fn n_var(&self) -> usize {
        self.shape.num_variables()
    }

    /// Number of objectives.
    #[getter]
    fn n_obj(&self) -> usize {
        self.shape.num_objectives()
    }

    /// Number of inequality constraints.
    #[getter]
    fn n_ieq_constr(&self) -> usize {
        self.shape.num_inequality_constraints()
    }

    /// Number of equality constraints.
    #[getter]
    fn n_eq_constr(&self) -> usize {
        self.shape.num_equality_constraints()
    }

    fn __repr__(&self) -> String {
        format!(
            "Optimizer({:?}, population={}, seed={})",
            self.settings.algorithm.name(),
            self.settings.population,
            self.settings.seed
        )
    }
}
