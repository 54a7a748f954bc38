//! `minimize` and `Optimizer`: BB-CMOPSO or NSGA-II on a built-in or Python problem.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyList};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde_json::Value;
use skyfront_moo::bbcmopso::{BbCmopso, BbCmopsoParams};
use skyfront_moo::{
    AlgorithmKind, CheckpointEvery, CheckpointHeader, MooError, Nsga2, Nsga2Params, Observer,
    Problem, Run, RunResult, RunStatus, StopReason, Termination,
};

use crate::interrupt::interruptible;
use crate::observe::{PyObserver, Stopping, population};
use crate::options::{self, Arg, Budgets};
use crate::problem::{self, CallableArgs, PythonProblem, Shape, Source};
use crate::{convert, error};

/// The generator of every run, as `skyfront optimize` seeds it.
pub(crate) type Rng = Xoshiro256PlusPlus;

/// The optimiser called `name` (`"bb-cmopso"` or `"nsga2"`, case and punctuation ignored).
pub(crate) fn algorithm_kind(name: &str) -> PyResult<AlgorithmKind> {
    Python::attach(|py| options::algorithm_kind(&pyo3::types::PyString::new(py, name).into_any()))
}

/// The settings of a run, checked once: what builds its optimiser (and what an `Optimizer`
/// pickles besides its state).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct Settings {
    algorithm: AlgorithmKind,
    /// The parameter struct's serde form (`Nsga2Params` or `BbCmopsoParams`).
    params: Value,
    /// The initial population's first rows (`X0`).
    initial: Vec<Vec<f64>>,
    termination: Termination,
    seed: u64,
}

impl Settings {
    /// A fresh run, built as `skyfront optimize` builds it.
    fn run(&self) -> PyResult<AnyRun> {
        let rng = Rng::seed_from_u64(self.seed);
        let termination = self.termination.clone();
        let bad = |e: serde_json::Error| error::value(format!("options: {e}"));
        Ok(match self.algorithm {
            AlgorithmKind::Nsga2 => {
                let params: Nsga2Params =
                    serde_json::from_value(self.params.clone()).map_err(bad)?;
                let mut optimizer = Nsga2::new(params).map_err(error::moo)?;
                optimizer.initial_positions = self.initial.clone();
                AnyRun::Nsga2(Run::new(optimizer, rng, termination).map_err(error::moo)?)
            }
            AlgorithmKind::BbCmopso => {
                let params: BbCmopsoParams =
                    serde_json::from_value(self.params.clone()).map_err(bad)?;
                let mut optimizer = BbCmopso::new(params).map_err(error::moo)?;
                optimizer.initial_positions = self.initial.clone();
                AnyRun::BbCmopso(Run::new(optimizer, rng, termination).map_err(error::moo)?)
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
    /// The algorithm's name in checkpoint headers.
    fn algorithm_name(&self) -> &'static str {
        use skyfront_moo::Checkpointable;
        match self {
            AnyRun::Nsga2(_) => <Nsga2 as Checkpointable>::ALGORITHM,
            AnyRun::BbCmopso(_) => <BbCmopso as Checkpointable>::ALGORITHM,
        }
    }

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

    /// Runs to the end with the optimiser's own evaluation, `observer` called after every
    /// generation.
    fn solve<P, B>(&mut self, problem: &P, observer: &mut B) -> Result<RunResult, MooError>
    where
        P: Problem + ?Sized,
        B: Observer<Nsga2, Rng> + Observer<BbCmopso, Rng>,
    {
        match self {
            AnyRun::Nsga2(run) => run.solve(problem, observer),
            AnyRun::BbCmopso(run) => run.solve(problem, observer),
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

    /// The run's state as checkpoint bytes (`None` before the first ask).
    fn checkpoint(&self) -> Option<Vec<u8>> {
        match self {
            AnyRun::Nsga2(run) => run.checkpoint().ok(),
            AnyRun::BbCmopso(run) => run.checkpoint().ok(),
        }
    }

    /// The run of `algorithm` the checkpoint `bytes` holds, on `problem`.
    fn resume<P: Problem + ?Sized>(
        algorithm: AlgorithmKind,
        bytes: &[u8],
        problem: &P,
    ) -> Result<Self, MooError> {
        Ok(match algorithm {
            AlgorithmKind::Nsga2 => AnyRun::Nsga2(Run::resume(bytes, problem)?),
            AlgorithmKind::BbCmopso => AnyRun::BbCmopso(Run::resume(bytes, problem)?),
        })
    }
}

/// The name of a stop reason, as the result files write it.
fn stop_name(reason: StopReason) -> &'static str {
    match reason {
        StopReason::Generations => "generations",
        StopReason::Evaluations => "evaluations",
        StopReason::WallTime => "wall_time",
        StopReason::Tolerance => "tolerance",
        StopReason::Observer => "observer",
        StopReason::Optimizer => "optimizer",
        _ => "caller",
    }
}

/// A sentence saying why a run stopped (`OptimizeResult.message`).
fn stop_message(reason: StopReason, feasible: bool) -> String {
    let why = match reason {
        StopReason::Generations => "the generation limit was reached",
        StopReason::Evaluations => "the evaluation budget was used",
        StopReason::WallTime => "the time limit passed",
        StopReason::Tolerance => "the front stopped moving (tolerance)",
        StopReason::Observer => "the callback or an interrupt stopped the run",
        StopReason::Optimizer => "the optimiser could go no further",
        _ => "the result was asked before the run finished",
    };
    if feasible {
        format!("Stopped: {why}.")
    } else {
        format!(
            "Stopped: {why}; no feasible solution found (the front holds the least-violating ones)."
        )
    }
}

/// The outcome of a run: the front and the final population as NumPy arrays, the run's
/// counters, pymoo's field names where they mean the same.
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
    /// Equality constraint values of the front, ``(n, n_eq_constr)``.
    #[pyo3(name = "H")]
    h: Py<PyAny>,
    /// Total constraint violation of each member of the front, ``(n,)``.
    #[pyo3(name = "CV")]
    cv: Py<PyAny>,
    /// The front as a ``skyfront.Population`` (pymoo's ``res.opt``).
    opt: Py<PyAny>,
    /// The final population (``skyfront.Population``; pymoo's ``res.pop``).
    pop: Py<PyAny>,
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
    /// A sentence saying why the run stopped.
    message: String,
    /// The seed (drawn when ``seed=None``); ``None`` for a run resumed from a checkpoint.
    seed: Option<u64>,
    /// One ``skyfront.State`` per generation with ``save_history=True``, else ``None``.
    history: Option<Py<PyAny>>,
}

impl OptimizeResult {
    /// The result of a run of a problem with `inequalities` inequality constraints (its
    /// constraint columns are the inequalities, then the equalities).
    fn new(
        py: Python<'_>,
        result: &RunResult,
        inequalities: usize,
        seed: Option<u64>,
        history: Option<Py<PyList>>,
    ) -> PyResult<Self> {
        let front = &result.front;
        let opt = population(py, front, inequalities)?;
        let pop = population(py, &result.population, inequalities)?;
        let field = |name: &str| -> PyResult<Py<PyAny>> { Ok(opt.getattr(name)?.unbind()) };
        let feasible = result.status == RunStatus::Feasible;
        Ok(Self {
            x: field("X")?,
            f: field("F")?,
            g: field("G")?,
            h: field("H")?,
            cv: field("CV")?,
            opt: opt.unbind(),
            pop: pop.unbind(),
            feasible,
            algorithm: result.algorithm.clone(),
            evaluations: result.evaluations,
            generations: result.generations,
            stop_reason: stop_name(result.stop_reason).to_owned(),
            elapsed: result.elapsed.as_secs_f64(),
            message: stop_message(result.stop_reason, feasible),
            seed,
            history: history.map(|h| h.into_any()),
        })
    }

    /// The result of a pickled state (the fields in their declared order).
    pub(crate) fn restore(state: &Bound<'_, PyAny>) -> PyResult<Self> {
        #[allow(clippy::type_complexity)]
        let (arrays, opt, pop, feasible, algorithm, counters, stop_reason, message, seed, history): (
            (Py<PyAny>, Py<PyAny>, Py<PyAny>, Py<PyAny>, Py<PyAny>),
            Py<PyAny>,
            Py<PyAny>,
            bool,
            String,
            (usize, usize, f64),
            String,
            String,
            Option<u64>,
            Option<Py<PyAny>>,
        ) = state.extract()?;
        let (x, f, g, h, cv) = arrays;
        let (evaluations, generations, elapsed) = counters;
        Ok(Self {
            x,
            f,
            g,
            h,
            cv,
            opt,
            pop,
            feasible,
            algorithm,
            evaluations,
            generations,
            stop_reason,
            elapsed,
            message,
            seed,
            history,
        })
    }
}

#[pymethods]
impl OptimizeResult {
    /// The final population's decision vectors (``pop.X``).
    #[getter]
    #[allow(non_snake_case)]
    fn pop_X<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.pop.bind(py).getattr("X")
    }

    /// The final population's objectives (``pop.F``).
    #[getter]
    #[allow(non_snake_case)]
    fn pop_F<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.pop.bind(py).getattr("F")
    }

    /// The final population's inequality constraint values (``pop.G``).
    #[getter]
    #[allow(non_snake_case)]
    fn pop_G<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.pop.bind(py).getattr("G")
    }

    /// pymoo's name of ``elapsed``: the run's wall time in seconds.
    #[getter]
    fn exec_time(&self) -> f64 {
        self.elapsed
    }

    /// Whether the run found a feasible solution (``feasible``).
    #[getter]
    fn success(&self) -> bool {
        self.feasible
    }

    /// Pickling (``pickle``, Dask): the arrays and counters.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::Reduced<'py>> {
        let state = (
            (
                self.x.clone_ref(py),
                self.f.clone_ref(py),
                self.g.clone_ref(py),
                self.h.clone_ref(py),
                self.cv.clone_ref(py),
            ),
            self.opt.clone_ref(py),
            self.pop.clone_ref(py),
            self.feasible,
            self.algorithm.clone(),
            (self.evaluations, self.generations, self.elapsed),
            self.stop_reason.clone(),
            self.message.clone(),
            self.seed,
            self.history.as_ref().map(|h| h.clone_ref(py)),
        )
            .into_pyobject(py)?
            .into_any();
        crate::reduce(py, "OptimizeResult", state)
    }

    fn __repr__(&self) -> String {
        format!(
            "OptimizeResult(algorithm={:?}, feasible={}, evaluations={}, generations={}, stop_reason={:?}, seed={})",
            self.algorithm,
            if self.feasible { "True" } else { "False" },
            self.evaluations,
            self.generations,
            self.stop_reason,
            self.seed
                .map_or_else(|| "None".to_owned(), |s| s.to_string())
        )
    }
}

/// The arguments shared by `minimize` and `Optimizer`.
struct Arguments<'a, 'py> {
    algorithm: Option<&'a Bound<'py, PyAny>>,
    population: Option<&'a Bound<'py, PyAny>>,
    reserve: Option<&'a Bound<'py, PyAny>>,
    budgets: Budgets<'a, 'py>,
    seed: &'a Arg,
    kernels: &'a Arg,
    options: Option<&'a Bound<'py, PyAny>>,
    x0: Option<&'a Bound<'py, PyAny>>,
    callable: CallableArgs<'a, 'py>,
}

/// The problem and the settings the arguments give, checked (each error names its argument).
fn build(
    py: Python<'_>,
    problem: &Bound<'_, PyAny>,
    a: &Arguments<'_, '_>,
) -> PyResult<(Settings, Source, Shape)> {
    let algorithm = match a.algorithm.filter(|n| !n.is_none()) {
        Some(name) => options::algorithm_kind(name)?,
        None => AlgorithmKind::BbCmopso,
    };
    let population =
        options::size(a.population, "population", 2, options::MAX_POPULATION)?.unwrap_or(100);
    let reserve = options::size(a.reserve, "reserve", 1, options::MAX_POPULATION)?;
    // Case ignored, as in algorithm names.
    let kernels = options::kernels(py, a.kernels)?;
    let termination = options::termination(&a.budgets)?;
    let seed = options::seed(py, a.seed)?;
    let params = options::params(algorithm, population, reserve, kernels, a.options)?;
    let source = Source::from_object(problem, &a.callable)?;
    let shape = Shape::of_native(source.problem());
    if matches!(source, Source::Python { .. })
        && params.get("evaluation").and_then(Value::as_str) == Some("parallel")
    {
        return Err(error::value(
            "options[\"evaluation\"]: \"parallel\" is for problems evaluated in Rust (a Python \
             problem is called once per batch, the GIL held)",
        ));
    }
    if algorithm == AlgorithmKind::BbCmopso
        && params.get("horizon").and_then(Value::as_str) == Some("from_termination")
        && termination.max_generations().is_none()
        && termination.max_evaluations().is_none()
    {
        return Err(error::value(
            "options[\"horizon\"]: BB-CMOPSO's schedules need T_max, which a time or \
             tolerance termination alone does not give: add generations= or evaluations=, or \
             give options={\"horizon\": {\"iterations\": N}}",
        ));
    }
    let initial = match a.x0.filter(|x| !x.is_none()) {
        None => Vec::new(),
        Some(x0) => initial_population(x0, &shape, population)?,
    };
    let settings = Settings {
        algorithm,
        params,
        initial,
        termination,
        seed,
    };
    // Builds the optimiser once, so that every parameter error is raised here.
    settings.run()?;
    Ok((settings, source, shape))
}

/// The rows of `X0`: at most `population` rows of `n_var` values, finite and in the box.
fn initial_population(
    x0: &Bound<'_, PyAny>,
    shape: &Shape,
    population: usize,
) -> PyResult<Vec<Vec<f64>>> {
    let n = shape.num_variables();
    let rows = problem::batch_rows(x0, n, "X0")?;
    if rows > population {
        return Err(error::value(format!(
            "X0: {rows} rows for a population of {population}"
        )));
    }
    let values = convert::to_matrix(x0, rows, n, "X0")?;
    let rows: Vec<Vec<f64>> = values.chunks_exact(n.max(1)).map(<[f64]>::to_vec).collect();
    if let Some(i) = rows.iter().position(|x| !shape.bounds().contains(x)) {
        return Err(error::value(format!(
            "X0: row {i} is not finite or lies outside the box [xl, xu]"
        )));
    }
    Ok(rows)
}

/// Runs BB-CMOPSO (the default; the paper's Table 1 parameters) or NSGA-II
/// (``algorithm="nsga2"``) on ``problem`` (a built-in name such as ``"bnh"``, a
/// ``skyfront.Problem`` or ``Scenario``, a pymoo-shaped object, or a callable with ``xl``,
/// ``xu``) and returns the front and the final population as NumPy arrays (an
/// ``OptimizeResult``). ``population``: 100 by default, at most 1,000,000. Termination: 250
/// generations unless ``generations``, ``evaluations``, ``time``, ``tolerance`` or
/// ``termination`` say otherwise (the first reached stops). ``seed``: 1 by default, ``None``
/// draws one (``result.seed``). ``checkpoint``: a file written every ``checkpoint_every``
/// generations and, when the run is interrupted, of its last completed generation; an
/// existing file is replaced only when it is a checkpoint of the same algorithm and
/// problem, or with ``overwrite_checkpoint=True`` (never a link, a folder or a device:
/// ``OSError`` before the run). See docs/python.md and the stubs for every argument.
#[pyfunction]
#[pyo3(signature = (problem, algorithm = None, *, population = None, reserve = None,
                    generations = None, evaluations = None, time = None, tolerance = None,
                    termination = None, seed = Arg::Absent, kernels = Arg::Absent,
                    options = None, X0 = None, callback = None, save_history = Arg::Absent,
                    verbose = Arg::Absent, checkpoint = None, checkpoint_every = None,
                    overwrite_checkpoint = Arg::Absent, resume = None, xl = None, xu = None,
                    n_var = None, vectorized = Arg::Absent),
       text_signature = "(problem, algorithm=None, *, population=None, reserve=None, \
                          generations=None, evaluations=None, time=None, tolerance=None, \
                          termination=None, seed=1, kernels='fast', options=None, X0=None, \
                          callback=None, save_history=False, verbose=False, checkpoint=None, \
                          checkpoint_every=None, overwrite_checkpoint=False, resume=None, \
                          xl=None, xu=None, n_var=None, vectorized=False)")]
#[allow(clippy::too_many_arguments, non_snake_case)]
pub(crate) fn minimize(
    py: Python<'_>,
    problem: &Bound<'_, PyAny>,
    algorithm: Option<&Bound<'_, PyAny>>,
    population: Option<&Bound<'_, PyAny>>,
    reserve: Option<&Bound<'_, PyAny>>,
    generations: Option<&Bound<'_, PyAny>>,
    evaluations: Option<&Bound<'_, PyAny>>,
    time: Option<&Bound<'_, PyAny>>,
    tolerance: Option<&Bound<'_, PyAny>>,
    termination: Option<&Bound<'_, PyAny>>,
    seed: Arg,
    kernels: Arg,
    options: Option<&Bound<'_, PyAny>>,
    X0: Option<&Bound<'_, PyAny>>,
    callback: Option<&Bound<'_, PyAny>>,
    save_history: Arg,
    verbose: Arg,
    checkpoint: Option<&Bound<'_, PyAny>>,
    checkpoint_every: Option<&Bound<'_, PyAny>>,
    overwrite_checkpoint: Arg,
    resume: Option<&Bound<'_, PyAny>>,
    xl: Option<&Bound<'_, PyAny>>,
    xu: Option<&Bound<'_, PyAny>>,
    n_var: Option<&Bound<'_, PyAny>>,
    vectorized: Arg,
) -> PyResult<OptimizeResult> {
    let checkpoint = options::optional_path(checkpoint, "checkpoint")?;
    let resume = options::optional_path(resume, "resume")?;
    let save_history = options::flag(py, &save_history, "save_history", false)?;
    let verbose = options::flag(py, &verbose, "verbose", false)?;
    let overwrite_checkpoint =
        options::flag(py, &overwrite_checkpoint, "overwrite_checkpoint", false)?;
    let vectorized = options::flag(py, &vectorized, "vectorized", false)?;
    let callback = callback.filter(|c| !c.is_none());
    if let Some(c) = callback
        && !c.is_callable()
    {
        return Err(pyo3::exceptions::PyTypeError::new_err(
            "callback: expected a callable (a function of the state, or a pymoo Callback)",
        ));
    }
    let every = options::size(checkpoint_every, "checkpoint_every", 1, usize::MAX)?;
    if every.is_some() && checkpoint.is_none() {
        return Err(error::value("checkpoint_every: needs checkpoint="));
    }
    let callable = CallableArgs {
        xl,
        xu,
        n_var: options::size(n_var, "n_var", 1, usize::MAX)?,
        vectorized,
    };
    let (mut run, source, shape, seed) = match &resume {
        None => {
            let arguments = Arguments {
                algorithm,
                population,
                reserve,
                budgets: Budgets {
                    generations,
                    evaluations,
                    time,
                    tolerance,
                    termination,
                },
                seed: &seed,
                kernels: &kernels,
                options,
                x0: X0,
                callable,
            };
            let (settings, source, shape) = build(py, problem, &arguments)?;
            (settings.run()?, source, shape, Some(settings.seed))
        }
        Some(path) => {
            let given = [
                ("population", population.is_some()),
                ("reserve", reserve.is_some()),
                ("generations", generations.is_some()),
                ("evaluations", evaluations.is_some()),
                ("time", time.is_some()),
                ("tolerance", tolerance.is_some()),
                ("termination", termination.is_some()),
                ("seed", !matches!(seed, Arg::Absent)),
                ("kernels", !matches!(kernels, Arg::Absent)),
                ("options", options.is_some()),
                ("X0", X0.is_some()),
            ];
            if let Some((name, _)) = given.iter().find(|(_, g)| *g) {
                return Err(error::value(format!(
                    "{name}: a resumed run keeps the settings, budget and generator state of \
                     its checkpoint; give only the problem (and callback, verbose, \
                     save_history, checkpoint)"
                )));
            }
            let bytes = std::fs::read(path).map_err(|e| error::io("resume", path, &e))?;
            let (header, _) = CheckpointHeader::parse(&bytes)
                .map_err(|e| error::value(format!("resume: {e}")))?;
            let kind = AlgorithmKind::ALL
                .into_iter()
                .find(|k| k.name() == header.algorithm)
                .ok_or_else(|| {
                    error::value(format!("resume: unknown algorithm {:?}", header.algorithm))
                })?;
            if let Some(name) = algorithm.filter(|n| !n.is_none())
                && options::algorithm_kind(name)? != kind
            {
                return Err(error::value(format!(
                    "algorithm: the checkpoint is of {}",
                    kind.name()
                )));
            }
            let source = Source::from_object(problem, &callable)?;
            let shape = Shape::of_native(source.problem());
            let run = AnyRun::resume(kind, &bytes, source.problem())
                .map_err(|e| error::value(format!("resume: {e}")))?;
            (run, source, shape, None)
        }
    };
    let checkpoint = match checkpoint {
        None => None,
        Some(path) => {
            // Checked before the run (docs/limits.md, "Files written"): only a checkpoint of
            // this algorithm and problem is replaced, or any regular file with
            // overwrite_checkpoint=True; never a link, a folder, a FIFO, a device or the
            // scenario's terrain.
            let protected = problem
                .cast::<crate::uav::PyScenario>()
                .map(|s| s.get().protected_files())
                .unwrap_or_default();
            let protected: Vec<&std::path::Path> = protected.iter().map(PathBuf::as_path).collect();
            skyfront_moo::check_checkpoint_target(
                &path,
                run.algorithm_name(),
                source.problem().name(),
                overwrite_checkpoint,
                &protected,
            )
            .map_err(|e| {
                pyo3::exceptions::PyOSError::new_err(format!(
                    "checkpoint: {e}{}",
                    if overwrite_checkpoint {
                        ""
                    } else {
                        " (overwrite_checkpoint=True replaces a regular file)"
                    }
                ))
            })?;
            Some(CheckpointEvery::new(path, every.unwrap_or(1)).map_err(error::moo)?)
        }
    };
    let keep_last = checkpoint.is_some() && matches!(source, Source::Python { .. });
    let mut observer = PyObserver::new(
        py,
        callback.map(|c| c.clone().unbind()),
        save_history,
        verbose,
        checkpoint,
        keep_last,
        shape.num_inequalities(),
    );
    let result = match &source {
        // Ctrl-C stops the run after the current generation, checkpointed (`Stopping`).
        Source::Native(native) => interruptible(py, |stop| {
            let mut stopping = Stopping {
                stop,
                observer: &mut observer,
            };
            run.solve(&**native, &mut stopping)
        })?,
        Source::Python {
            shape,
            object,
            kind,
        } => {
            let python = PythonProblem::new(shape, object, *kind);
            let result = run.solve(&python, &mut observer);
            if let Some(e) = python.take_error() {
                // Interrupted during an evaluation: the last completed generation is
                // checkpointed for resume=.
                if e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py)
                    && let Err(io) = observer.write_last()
                {
                    io.set_cause(py, Some(e));
                    return Err(io);
                }
                return Err(e);
            }
            result
        }
    };
    if let Some(e) = observer.take_error() {
        return Err(e);
    }
    let result = result.map_err(error::moo)?;
    OptimizeResult::new(
        py,
        &result,
        shape.num_inequalities(),
        seed,
        observer.history(py),
    )
}

/// The run of ``minimize`` driven by ask and tell: ``ask()`` returns the next batch
/// (``(n, n_var)``), the caller evaluates it anywhere (a Dask cluster, a simulator) and
/// ``tell(F, G)`` hands the values back in the order asked. Every random draw happens in
/// ``ask``, so the same seed gives the front of ``minimize``, however the batches are
/// evaluated. Arguments as ``minimize``; ``problem`` gives only the dimensions and bounds.
/// It pickles at any point (between ``ask`` and ``tell`` too) and the copy goes on to the
/// same bits, in this process or another.
#[pyclass(module = "skyfront")]
#[derive(Debug)]
pub(crate) struct Optimizer {
    settings: Settings,
    /// The `problem` argument, kept for pickling.
    problem: Py<PyAny>,
    /// The box of a callable problem (`xl`, `xu`) and whether it is vectorised.
    callable: Option<(Vec<f64>, Vec<f64>, bool)>,
    source: Source,
    shape: Shape,
    run: AnyRun,
    /// Rows of the pending batch.
    pending: Option<usize>,
}

#[pymethods]
impl Optimizer {
    #[new]
    #[pyo3(signature = (algorithm = None, *, problem, population = None, reserve = None,
                        generations = None, evaluations = None, time = None, tolerance = None,
                        termination = None, seed = Arg::Absent, kernels = Arg::Absent,
                        options = None, X0 = None, xl = None, xu = None, n_var = None,
                        vectorized = Arg::Absent),
           text_signature = "(algorithm=None, *, problem, population=None, reserve=None, \
                              generations=None, evaluations=None, time=None, tolerance=None, \
                              termination=None, seed=1, kernels='fast', options=None, \
                              X0=None, xl=None, xu=None, n_var=None, vectorized=False)")]
    #[allow(clippy::too_many_arguments, non_snake_case)]
    fn new(
        py: Python<'_>,
        algorithm: Option<&Bound<'_, PyAny>>,
        problem: &Bound<'_, PyAny>,
        population: Option<&Bound<'_, PyAny>>,
        reserve: Option<&Bound<'_, PyAny>>,
        generations: Option<&Bound<'_, PyAny>>,
        evaluations: Option<&Bound<'_, PyAny>>,
        time: Option<&Bound<'_, PyAny>>,
        tolerance: Option<&Bound<'_, PyAny>>,
        termination: Option<&Bound<'_, PyAny>>,
        seed: Arg,
        kernels: Arg,
        options: Option<&Bound<'_, PyAny>>,
        X0: Option<&Bound<'_, PyAny>>,
        xl: Option<&Bound<'_, PyAny>>,
        xu: Option<&Bound<'_, PyAny>>,
        n_var: Option<&Bound<'_, PyAny>>,
        vectorized: Arg,
    ) -> PyResult<Self> {
        let vectorized = options::flag(py, &vectorized, "vectorized", false)?;
        let arguments = Arguments {
            algorithm,
            population,
            reserve,
            budgets: Budgets {
                generations,
                evaluations,
                time,
                tolerance,
                termination,
            },
            seed: &seed,
            kernels: &kernels,
            options,
            x0: X0,
            callable: CallableArgs {
                xl,
                xu,
                n_var: options::size(n_var, "n_var", 1, usize::MAX)?,
                vectorized,
            },
        };
        let (settings, source, shape) = build(py, problem, &arguments)?;
        let run = settings.run()?;
        let callable = match &source {
            Source::Python {
                kind: problem::Kind::Function | problem::Kind::VectorisedFunction,
                ..
            } => Some((
                shape.bounds().lower().to_vec(),
                shape.bounds().upper().to_vec(),
                vectorized,
            )),
            _ => None,
        };
        Ok(Self {
            settings,
            problem: problem.clone().unbind(),
            callable,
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
        let result = self
            .run
            .result(self.source.problem())
            .map_err(|e| match e {
                MooError::NotInitialized { .. } => error::value(
                    "result: no generation yet: call ask(), evaluate the batch and tell() its \
                 values first",
                ),
                e => error::moo(e),
            })?;
        OptimizeResult::new(
            py,
            &result,
            self.shape.num_inequality_constraints(),
            Some(self.settings.seed),
            None,
        )
    }

    /// The seed (drawn when ``seed=None``).
    #[getter]
    fn seed(&self) -> u64 {
        self.settings.seed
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

    /// Pickling: the problem argument, the settings (JSON), the run's checkpoint (the
    /// skyfront-moo format) and the pending batch's size. The problem must pickle (a built-in
    /// name, `skyfront.Problem`, `Scenario`, or a Python object pickle can handle).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::Reduced<'py>> {
        let settings = serde_json::to_string(&self.settings)
            .map_err(|e| error::value(format!("cannot pickle the settings: {e}")))?;
        let checkpoint = self.run.checkpoint().map(|b| PyBytes::new(py, &b));
        let state = (
            self.problem.clone_ref(py),
            settings,
            checkpoint,
            self.pending,
            self.callable.clone(),
        )
            .into_pyobject(py)?
            .into_any();
        crate::reduce(py, "Optimizer", state)
    }

    fn __repr__(&self) -> String {
        format!(
            "Optimizer({:?}, seed={})",
            self.settings.algorithm.name(),
            self.settings.seed
        )
    }
}

impl Optimizer {
    /// The optimiser of a pickled state.
    pub(crate) fn restore(py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<Self> {
        #[allow(clippy::type_complexity)]
        let (problem, settings, checkpoint, pending, callable): (
            Py<PyAny>,
            String,
            Option<Vec<u8>>,
            Option<usize>,
            Option<(Vec<f64>, Vec<f64>, bool)>,
        ) = state.extract()?;
        let settings: Settings = serde_json::from_str(&settings)
            .map_err(|e| error::value(format!("cannot unpickle the settings: {e}")))?;
        let bound = problem.bind(py);
        let (xl, xu, vectorized) = match &callable {
            Some((l, u, v)) => (
                Some(convert::vector(py, l.clone())),
                Some(convert::vector(py, u.clone())),
                *v,
            ),
            None => (None, None, false),
        };
        let source = Source::from_object(
            bound,
            &CallableArgs {
                xl: xl.as_ref(),
                xu: xu.as_ref(),
                n_var: None,
                vectorized,
            },
        )?;
        let shape = Shape::of_native(source.problem());
        let run = match &checkpoint {
            Some(bytes) => {
                AnyRun::resume(settings.algorithm, bytes, source.problem()).map_err(error::moo)?
            }
            None => settings.run()?,
        };
        Ok(Self {
            settings,
            problem,
            callable,
            source,
            shape,
            run,
            pending,
        })
    }
}

/// The default parameters of ``algorithm`` (the keys ``options`` takes), as a dict.
#[pyfunction]
pub(crate) fn default_options<'py>(
    py: Python<'py>,
    algorithm: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let kind = options::algorithm_kind(algorithm)?;
    let text = options::default_options(kind)?;
    py.import("json")?.call_method1("loads", (text,))
}
