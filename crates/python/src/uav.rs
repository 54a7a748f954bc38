//! The UAV model from Python: [`PyScenario`] (a scenario loaded as `skyfront-trajectory` reads
//! it, and one trajectory evaluated as `skyfront eval` reports it), [`plan`]
//! (`skyfront_mission::plan`) and its [`PyPlanResult`] (the front as NumPy arrays, the choices,
//! and the output folder of `skyfront plan`). Every computation is a library call; this module
//! converts arguments and arrays.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use skyfront_geometry::Point3;
use skyfront_mission::{PlanResult, PlanView, Planner};
use skyfront_moo::Problem;
use skyfront_moo::Termination;
use skyfront_trajectory::decision::ChoiceRule;
use skyfront_trajectory::{ConstraintFamily, Objective, Scenario, TrajectoryProblem};

use crate::interrupt::interruptible;
use crate::problem::{self, Native, NativeProblem};
use crate::{convert, error};

/// `value` as a Python object, through JSON (`json.loads`), so that a dict built here equals
/// `json.loads` of the same value printed by the CLI.
fn json_to_python<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| error::value(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Points `(x, y, h)` as a row-major `n x 3` array.
fn points_matrix<'py>(py: Python<'py>, points: &[Point3<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let values = points.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    convert::matrix(py, values, points.len(), 3)
}

/// A trajectory scenario: the planning space, terrain, UAV limits, threats and uncertain
/// parameters of the paper's model (``docs/scenario.md``), with its problem built (terrain
/// loaded, scenario validated). Shaped like a pymoo ``Problem`` (``n_var`` = ``3 N``, the
/// nodes' ``x, y, h`` in the planning frame; ``n_obj``, the objective set; ``n_ieq_constr``,
/// one aggregated value per constraint family; ``xl``, ``xu``, ``_evaluate(X, out)``), so that
/// ``skyfront.minimize`` runs on it in Rust with the GIL released.
#[pyclass(name = "Scenario", module = "skyfront", extends = NativeProblem, frozen)]
pub(crate) struct PyScenario {
    scenario: Scenario,
    problem: Arc<TrajectoryProblem>,
}

impl std::fmt::Debug for PyScenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Scenario({:?})", self.scenario.name)
    }
}

impl PyScenario {
    /// The scenario's terrain file and its `.prj`, which no checkpoint may replace.
    pub(crate) fn protected_files(&self) -> Vec<std::path::PathBuf> {
        match &self.scenario.terrain {
            skyfront_trajectory::scenario::TerrainSource::File { path, .. } => {
                let dem = self.scenario.resolve_path(path);
                vec![dem.with_extension("prj"), dem]
            }
            _ => Vec::new(),
        }
    }

    /// Builds the problem of `scenario` (validation, terrain) with the GIL released.
    fn build(py: Python<'_>, scenario: Scenario) -> PyResult<Py<Self>> {
        let problem = py
            .detach(|| TrajectoryProblem::new(scenario.clone()))
            .map_err(error::trajectory)?;
        let problem = Arc::new(problem);
        let native: Native = Arc::clone(&problem) as Native;
        Py::new(
            py,
            PyClassInitializer::from(NativeProblem::new(native))
                .add_subclass(Self { scenario, problem }),
        )
    }

    /// The pickled state of `scenario`: its JSON and the folder its relative terrain paths
    /// start from (made absolute, so that a worker started elsewhere finds the same files).
    fn state_of(scenario: &Scenario) -> PyResult<(String, Option<PathBuf>)> {
        let json = scenario.to_json_string().map_err(error::trajectory)?;
        let base = match &scenario.base_dir {
            Some(base) => Some(std::path::absolute(base).map_err(|e| {
                error::value(format!(
                    "cannot pickle the scenario's folder {}: {e}",
                    base.display()
                ))
            })?),
            None => std::env::current_dir().ok(),
        };
        Ok((json, base))
    }

    /// The scenario of a pickled state ([`PyScenario::state_of`]).
    fn scenario_of(state: &Bound<'_, PyAny>) -> PyResult<Scenario> {
        let (json, base): (String, Option<PathBuf>) = state.extract()?;
        let mut scenario = Scenario::from_json_str(&json).map_err(error::trajectory)?;
        scenario.base_dir = base;
        Ok(scenario)
    }

    /// The scenario of a pickled state, built again (its terrain read where it was).
    pub(crate) fn restore(py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<Py<Self>> {
        Self::build(py, Self::scenario_of(state)?)
    }

    /// Points in the scenario's own coordinates mapped into the planning frame (unchanged for a
    /// planar scenario), as `skyfront eval` maps its trajectory file.
    fn to_planning(&self, mut points: Vec<Point3<f64>>) -> PyResult<Vec<Point3<f64>>> {
        if let Some(georeference) = self.problem.georeference() {
            for (k, point) in points.iter_mut().enumerate() {
                *point = georeference.to_local(point).map_err(|e| {
                    error::value(format!(
                        "waypoints: point {k} ({}, {}) is not a valid {} coordinate ({e})",
                        point.x,
                        point.y,
                        georeference.crs()
                    ))
                })?;
            }
        }
        Ok(points)
    }

    /// Planning-frame points in the scenario's own coordinates.
    fn to_scenario(&self, mut points: Vec<Point3<f64>>) -> PyResult<Vec<Point3<f64>>> {
        if let Some(georeference) = self.problem.georeference() {
            for point in &mut points {
                *point = georeference.to_scenario(point).map_err(error::trajectory)?;
            }
        }
        Ok(points)
    }

    /// `waypoints` (anything `numpy.asarray` takes, `(n, 3)`) as points.
    fn points_of(waypoints: &Bound<'_, PyAny>) -> PyResult<Vec<Point3<f64>>> {
        let rows = problem::batch_rows(waypoints, 3, "waypoints")?;
        let values = convert::to_matrix(waypoints, rows, 3, "waypoints")?;
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(error::value(format!(
                "waypoints: point {} has the non-finite coordinate {}",
                k / 3,
                values[k]
            )));
        }
        Ok(values
            .chunks_exact(3)
            .map(|p| Point3::new(p[0], p[1], p[2]))
            .collect())
    }

    /// A decision vector (exactly `n_var` finite numbers).
    fn decision_vector(&self, decision: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let x = convert::to_matrix(decision, 1, self.problem.num_variables(), "decision")?;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(error::value(format!(
                "decision: value {i} is {} (give finite numbers)",
                x[i]
            )));
        }
        Ok(x)
    }
}

#[pymethods]
impl PyScenario {
    /// The paper's scenario (Tables 2 and 3, Section 6, with the project's readings), as
    /// ``skyfront scenario paper`` prints it and ``skyfront plan`` solves it by default.
    #[staticmethod]
    fn paper(py: Python<'_>) -> PyResult<Py<Self>> {
        Self::build(py, Scenario::paper())
    }

    /// Reads a scenario file, TOML (``.toml``) or JSON (``.json``) by its extension; relative
    /// terrain paths are relative to the file's folder. ``OSError`` when it cannot be read,
    /// ``ValueError`` naming the field for a bad scenario.
    #[staticmethod]
    fn load(py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<Py<Self>> {
        let path = crate::options::path(path, "path")?;
        let scenario = Scenario::from_path(&path).map_err(error::trajectory)?;
        Self::build(py, scenario)
    }

    /// A scenario from TOML text (relative terrain paths are relative to the working folder).
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Py<Self>> {
        Self::build(
            py,
            Scenario::from_toml_str(text).map_err(error::trajectory)?,
        )
    }

    /// A scenario from JSON text.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Py<Self>> {
        Self::build(
            py,
            Scenario::from_json_str(text).map_err(error::trajectory)?,
        )
    }

    /// Pickling (``pickle``, Dask): the scenario's JSON and the folder its relative terrain
    /// paths start from; unpickling builds the problem again (the terrain file must be at
    /// the same path where it is unpickled).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::Reduced<'py>> {
        let state = Self::state_of(&self.scenario)?
            .into_pyobject(py)?
            .into_any();
        crate::reduce(py, "Scenario", state)
    }

    /// The scenario as TOML (``Scenario.from_toml`` reads it back).
    fn to_toml(&self) -> PyResult<String> {
        self.scenario.to_toml_string().map_err(error::trajectory)
    }

    /// The scenario as pretty-printed JSON.
    fn to_json(&self) -> PyResult<String> {
        self.scenario.to_json_string().map_err(error::trajectory)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.scenario.name
    }

    /// The length unit of every coordinate and length (``"kilometre"``, ``"metre"``, ``"foot"``).
    #[getter]
    fn unit(&self) -> PyResult<String> {
        let value =
            serde_json::to_value(self.scenario.unit).map_err(|e| error::value(e.to_string()))?;
        Ok(value.as_str().unwrap_or_default().to_owned())
    }

    /// The coordinate reference system of the horizontal coordinates (``"EPSG:4326"``, a UTM
    /// code), ``None`` for a planar scenario.
    #[getter]
    fn crs(&self) -> Option<String> {
        self.scenario.crs.map(|crs| crs.to_string())
    }

    /// The number ``N`` of intermediate nodes (a trajectory has ``N + 2`` waypoints).
    #[getter]
    fn nodes(&self) -> usize {
        self.scenario.nodes
    }

    /// Start point ``(x, y, h)`` in the scenario's coordinates.
    #[getter]
    fn start(&self) -> (f64, f64, f64) {
        let p = self.scenario.start;
        (p.x, p.y, p.z)
    }

    /// Target point ``(x, y, h)`` in the scenario's coordinates.
    #[getter]
    fn target(&self) -> (f64, f64, f64) {
        let p = self.scenario.target;
        (p.x, p.y, p.z)
    }

    /// The keys of the objective set's objectives (``E_f1``, ``sigma_f1``, ...), in the order of
    /// the columns of ``F`` in ``_evaluate``.
    #[getter]
    fn objective_keys(&self) -> Vec<&'static str> {
        self.problem.objectives().iter().map(|o| o.key()).collect()
    }

    /// The constraint families (``max_length``, ...), in the order of the columns of ``G``.
    #[getter]
    fn constraint_names(&self) -> Vec<&'static str> {
        ConstraintFamily::ALL[..self.problem.num_inequality_constraints()]
            .iter()
            .map(|f| f.name())
            .collect()
    }

    /// Evaluates one trajectory, given by its ``decision`` vector (``n_var`` numbers, the
    /// planning frame) or by its ``waypoints`` (``(n, 3)``, start to target inclusive, in the
    /// scenario's coordinates, as ``skyfront eval`` reads them); one of the two. Returns the
    /// dict of ``skyfront eval``'s JSON: ``objectives`` (the six E-sigma values by key),
    /// ``constraints`` (one entry per constraint and segment), ``feasible``, ``length``.
    /// ``ValueError`` for a bad trajectory (wrong ends, outside the terrain, not finite).
    #[pyo3(signature = (decision = None, *, waypoints = None))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        decision: Option<&Bound<'py, PyAny>>,
        waypoints: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let path = match (decision, waypoints) {
            (Some(x), None) => {
                let x = self.decision_vector(x)?;
                self.problem.path_of(&x).map_err(error::trajectory)?
            }
            (None, Some(points)) => self.to_planning(Self::points_of(points)?)?,
            _ => {
                return Err(error::value(
                    "decision, waypoints: give one trajectory, as a decision vector or as waypoints",
                ));
            }
        };
        let evaluation = py
            .detach(|| self.problem.evaluate_path(&path))
            .map_err(error::trajectory)?;
        // A non-finite objective is an overflow, never a verdict (as `skyfront eval`).
        if let Some(o) = Objective::E_SIGMA
            .iter()
            .find(|o| !o.value(&evaluation.moments).is_finite())
        {
            return Err(error::value(format!(
                "objective {} is not finite (an overflow: check the scenario's distributions, \
                 threats' k and the terrain heights)",
                o.key()
            )));
        }
        let objectives: serde_json::Map<String, serde_json::Value> = Objective::E_SIGMA
            .iter()
            .map(|o| (o.key().to_owned(), o.value(&evaluation.moments).into()))
            .collect();
        let report = serde_json::json!({
            "objectives": objectives,
            "constraints": evaluation.constraints,
            "feasible": evaluation.feasible,
            "length": evaluation.length,
        });
        json_to_python(py, &report)
    }

    /// The waypoints ``(N + 2, 3)`` of a decision vector, start to target, in the scenario's
    /// coordinates.
    fn waypoints_of<'py>(
        &self,
        py: Python<'py>,
        decision: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let x = self.decision_vector(decision)?;
        let path = self.problem.path_of(&x).map_err(error::trajectory)?;
        points_matrix(py, &self.to_scenario(path)?)
    }

    /// The decision vector (``n_var``) of ``N + 2`` waypoints in the scenario's coordinates.
    fn decision_of<'py>(
        &self,
        py: Python<'py>,
        waypoints: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let path = self.to_planning(Self::points_of(waypoints)?)?;
        let x = self
            .problem
            .decision_of(&path)
            .map_err(|e| error::value(format!("waypoints: {e}")))?;
        Ok(convert::vector(py, x))
    }

    fn __repr__(&self) -> String {
        format!(
            "skyfront.Scenario(name={:?}, nodes={}, n_obj={})",
            self.scenario.name,
            self.scenario.nodes,
            self.problem.num_objectives()
        )
    }
}

// `skyfront plan`'s defaults, written as literals so that Python's signature shows them.
const _: () = assert!(
    skyfront_mission::DEFAULT_POPULATION == 500 && skyfront_mission::DEFAULT_GENERATIONS == 501
);

/// The stopping rule of Python's ``plan``: ``generations`` (or the deprecated ``iterations``),
/// ``evaluations`` and ``time`` (seconds, or a string such as ``"00:01:30"``), the first that
/// holds stopping the run; none given: 501 generations.
fn stop_rule(
    py: Python<'_>,
    generations: Option<usize>,
    iterations: Option<usize>,
    evaluations: Option<usize>,
    time: Option<&Bound<'_, PyAny>>,
) -> PyResult<Termination> {
    let mut rules = Vec::new();
    match (generations, iterations) {
        (Some(_), Some(_)) => {
            return Err(error::value(
                "give generations or iterations, not both (iterations=T is generations=T + 1)",
            ));
        }
        (Some(g), None) => rules.push(Termination::Generations(g)),
        (None, Some(t)) => {
            PyErr::warn(
                py,
                &py.get_type::<pyo3::exceptions::PyDeprecationWarning>(),
                c"plan(iterations=T) is deprecated: use generations=T + 1 (the initial population is generation 1)",
                2,
            )?;
            let generations = t
                .checked_add(1)
                .ok_or_else(|| error::value("iterations: too large"))?;
            rules.push(Termination::Generations(generations));
        }
        (None, None) => {}
    }
    if let Some(e) = evaluations {
        rules.push(Termination::Evaluations(e));
    }
    if let Some(time) = time {
        let duration = if let Ok(text) = time.extract::<String>() {
            skyfront_mission::parse_time(&text).map_err(error::mission)?
        } else if time.is_instance_of::<pyo3::types::PyBool>() {
            return Err(crate::options::type_error(
                "time",
                "seconds or \"hh:mm:ss\"",
                time,
            ));
        } else {
            let seconds: f64 = time
                .extract()
                .map_err(|_| crate::options::type_error("time", "seconds or \"hh:mm:ss\"", time))?;
            if !(seconds.is_finite() && seconds > 0.0) {
                return Err(error::value(format!(
                    "time: must be a positive number of seconds, got {seconds}"
                )));
            }
            std::time::Duration::try_from_secs_f64(seconds)
                .map_err(|_| error::value(format!("time: {seconds:e} seconds is too long")))?
        };
        rules.push(Termination::WallTime(duration));
    }
    Ok(match rules.len() {
        0 => Termination::Generations(skyfront_mission::DEFAULT_GENERATIONS),
        1 => rules.remove(0),
        _ => Termination::AnyOf(rules),
    })
}

/// Plans ``scenario`` as ``skyfront plan`` does (``skyfront_mission::Planner``): the optimiser
/// from the feasible start, the feasible Pareto front sorted, the decision makers' choices,
/// the altitude profiles and the convergence history; Rust runs with the GIL released.
///
/// ``algorithm``: ``"bb-cmopso"`` (the paper's) or ``"nsga2"``. ``population``: M.
/// ``reserve``: the capacity of each of BB-CMOPSO's reserve sets (default: the population).
/// Stopping rules, the first that holds stopping the run: ``generations`` (the initial
/// population is generation 1; default 501 when no rule is given), ``evaluations``, ``time``
/// (seconds, or ``"hh:mm:ss"``); ``iterations=T`` (T after the initial population) is the
/// deprecated spelling of ``generations=T + 1``. ``seed``: the Xoshiro256++ seed (default 1;
/// ``None`` draws one, as ``minimize`` does); the same
/// seed gives the files of ``skyfront plan --seed``, whatever ``threads`` (default: all
/// cores). ``choices``: decision rules as the scenario's ``[[plan.choices]]`` tables (dicts
/// such as ``{"rule": "knee", "label": "knee"}``); default: the scenario's, else the paper's
/// six.
///
/// ``checkpoint``: a file the whole run is written to every ``checkpoint_every`` generations
/// (default 50), after the last, and when Ctrl-C stops it (then ``KeyboardInterrupt`` is
/// raised); an existing file is replaced only when it is a checkpoint of this plan, or with
/// ``overwrite_checkpoint=True``. ``resume``: a checkpoint (of ``plan`` or ``skyfront plan
/// --checkpoint``) to continue, with the settings it records: give the same ``scenario`` and
/// no other setting, or only ones that agree (``threads``, ``choices``, ``checkpoint`` and
/// ``checkpoint_every`` may differ); checkpoints go on to ``resume`` unless ``checkpoint`` is
/// given. The result of a resumed run is that of the uninterrupted one, bit for bit.
///
/// ``ValueError`` for bad settings, ``RuntimeError`` when no feasible trajectory is found,
/// ``FileNotFoundError`` for a ``resume`` file that does not exist.
#[pyfunction]
#[pyo3(signature = (scenario, algorithm = None, *, population = None, generations = None,
                    evaluations = None, time = None, seed = crate::options::Arg::Absent,
                    threads = None, choices = None, reserve = None, iterations = None,
                    checkpoint = None, checkpoint_every = None,
                    overwrite_checkpoint = crate::options::Arg::Absent, resume = None),
       text_signature = "(scenario, algorithm='bb-cmopso', *, population=500, generations=None, \
                          evaluations=None, time=None, seed=1, threads=None, choices=None, \
                          reserve=None, iterations=None, checkpoint=None, \
                          checkpoint_every=None, overwrite_checkpoint=False, resume=None)")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan(
    py: Python<'_>,
    scenario: &PyScenario,
    algorithm: Option<&str>,
    population: Option<&Bound<'_, PyAny>>,
    generations: Option<&Bound<'_, PyAny>>,
    evaluations: Option<&Bound<'_, PyAny>>,
    time: Option<&Bound<'_, PyAny>>,
    seed: crate::options::Arg,
    threads: Option<&Bound<'_, PyAny>>,
    choices: Option<&Bound<'_, PyAny>>,
    reserve: Option<&Bound<'_, PyAny>>,
    iterations: Option<&Bound<'_, PyAny>>,
    checkpoint: Option<&Bound<'_, PyAny>>,
    checkpoint_every: Option<&Bound<'_, PyAny>>,
    overwrite_checkpoint: crate::options::Arg,
    resume: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyPlanResult> {
    let checkpoint = crate::options::optional_path(checkpoint, "checkpoint")?;
    let resume = crate::options::optional_path(resume, "resume")?;
    use crate::options::{MAX_EVALUATIONS, MAX_GENERATIONS, MAX_POPULATION, size};
    let population = size(population, "population", 1, MAX_POPULATION)?;
    let generations = size(generations, "generations", 1, MAX_GENERATIONS)?;
    let iterations = size(iterations, "iterations", 1, MAX_GENERATIONS - 1)?;
    let evaluations = size(evaluations, "evaluations", 1, MAX_EVALUATIONS)?;
    let threads = size(threads, "threads", 1, skyfront_mission::max_threads())?;
    let reserve = size(reserve, "reserve", 1, MAX_POPULATION)?;
    // A resumed plan takes the seed of its checkpoint unless one is given.
    let seed = match (&seed, &resume) {
        (crate::options::Arg::Absent, Some(_)) => None,
        _ => Some(crate::options::seed(py, &seed)?),
    };
    let checkpoint_every = size(checkpoint_every, "checkpoint_every", 1, usize::MAX)?;
    if checkpoint_every.is_some() && checkpoint.is_none() && resume.is_none() {
        return Err(error::value(
            "checkpoint_every: needs checkpoint= (or resume=, whose file checkpoints go on to)",
        ));
    }
    let overwrite_checkpoint =
        crate::options::flag(py, &overwrite_checkpoint, "overwrite_checkpoint", false)?;
    let time = time.filter(|t| !t.is_none());
    let choices = choices.filter(|c| !c.is_none());
    let choices = match choices {
        None => None,
        // Converted value by value (not through a JSON text), so that a NaN or a bad value is
        // named where it is (`choices[0]["weights"][1]: nan is not finite`).
        Some(rules) => Some(
            serde_json::from_value::<Vec<ChoiceRule>>(crate::options::to_json(rules, "choices")?)
                .map_err(|e| error::value(format!("choices: {e}")))?,
        ),
    };
    let any_rule =
        generations.is_some() || iterations.is_some() || evaluations.is_some() || time.is_some();
    let stop = stop_rule(py, generations, iterations, evaluations, time)?;
    // A resumed plan keeps its checkpoint's settings: only those given are set (and must
    // agree with it); a new plan gets the defaults.
    let mut planner = match &resume {
        None => Planner::new(scenario.scenario.clone())
            .algorithm_kind(crate::optimize::algorithm_kind(
                algorithm.unwrap_or("bb-cmopso"),
            )?)
            .population(population.unwrap_or(skyfront_mission::DEFAULT_POPULATION))
            .stop(stop),
        Some(path) => {
            // Read here for the Python error of a missing or unreadable file.
            if let Err(e) = std::fs::metadata(path) {
                return Err(error::io("resume", path, &e));
            }
            let mut planner = Planner::resume(path)
                .map_err(error::mission)?
                .scenario(scenario.scenario.clone());
            if let Some(algorithm) = algorithm {
                planner = planner.algorithm_kind(crate::optimize::algorithm_kind(algorithm)?);
            }
            if let Some(population) = population {
                planner = planner.population(population);
            }
            if any_rule {
                planner = planner.stop(stop);
            }
            planner
        }
    };
    if let Some(seed) = seed {
        planner = planner.seed(seed);
    }
    if let Some(path) = &checkpoint {
        planner = planner.checkpoint_to(path);
        if resume.is_none() {
            planner = planner.checkpoint_every(skyfront_mission::DEFAULT_CHECKPOINT_EVERY);
        }
    }
    if let Some(every) = checkpoint_every {
        planner = planner.checkpoint_every(every);
    }
    planner = planner.overwrite_checkpoint(overwrite_checkpoint);
    if let Some(reserve) = reserve {
        planner = planner.reserve(reserve);
    }
    if let Some(threads) = threads {
        planner = planner.threads(threads);
    }
    if let Some(choices) = choices {
        planner = planner.choices(choices);
    }
    planner.validate().map_err(error::mission)?;
    let problem = &*scenario.problem;
    // Ctrl-C stops the run after the current generation and raises KeyboardInterrupt.
    let (result, x, g) = interruptible(py, |stop| {
        let observer = |_: &PlanView<'_>| {
            if stop.requested() {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        let result = planner.observer(observer).run()?;
        let (x, g) = decisions_and_constraints(problem, &result)?;
        Ok::<_, skyfront_mission::MissionError>((result, x, g))
    })?
    .map_err(error::mission)?;
    PyPlanResult::new(py, scenario, result, x, g)
}

/// The decision vectors and aggregated constraint values of the front, row-major.
fn decisions_and_constraints(
    problem: &TrajectoryProblem,
    result: &PlanResult,
) -> skyfront_mission::Result<(Vec<f64>, Vec<f64>)> {
    let (n, m, c) = (
        problem.num_variables(),
        problem.num_objectives(),
        problem.num_inequality_constraints(),
    );
    let mut x = vec![0.0; result.front.len() * n];
    let mut g = vec![0.0; result.front.len() * c];
    let mut objectives = vec![0.0; m];
    for (k, trajectory) in result.front.iter().enumerate() {
        let path: Vec<Point3<f64>> = trajectory
            .waypoints
            .iter()
            .map(|&[x, y, h]| Point3::new(x, y, h))
            .collect();
        let row = &mut x[k * n..(k + 1) * n];
        row.copy_from_slice(&problem.decision_of(&path)?);
        skyfront_moo::evaluate_checked(problem, row, &mut objectives, &mut g[k * c..(k + 1) * c])?;
    }
    Ok((x, g))
}

/// What ``skyfront.plan`` produced: the feasible Pareto front as NumPy arrays, the choices, the
/// run's settings and counters; ``write(dir)`` writes the output folder of ``skyfront plan``.
#[pyclass(name = "PlanResult", module = "skyfront", frozen)]
pub(crate) struct PyPlanResult {
    result: PlanResult,
    /// The planned scenario (its `[plan]` table included), for pickling.
    scenario: Scenario,
    x: Py<PyAny>,
    f: Py<PyAny>,
    g: Py<PyAny>,
    waypoints: Py<PyAny>,
    constraint_names: Vec<&'static str>,
    choices: Py<PyAny>,
    convergence: Py<PyAny>,
}

impl std::fmt::Debug for PyPlanResult {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "PlanResult({:?}, {} trajectories)",
            self.result.scenario_name,
            self.result.front.len()
        )
    }
}

impl PyPlanResult {
    fn new(
        py: Python<'_>,
        scenario: &PyScenario,
        result: PlanResult,
        x: Vec<f64>,
        g: Vec<f64>,
    ) -> PyResult<Self> {
        Self::of_problem(py, &scenario.scenario, &scenario.problem, result, x, g)
    }

    /// The result of a pickled state ([`PyPlanResult::__reduce__`]): the scenario's problem
    /// built again, the front's waypoints and objectives as they were (bit for bit), and the
    /// rest of the result (choices, profiles, map) computed from them as the plan did.
    pub(crate) fn restore(py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<Self> {
        #[allow(clippy::type_complexity)]
        let (scenario, front, settings, rules, convergence, threads, time): (
            Bound<'_, PyAny>,
            Vec<(Vec<[f64; 3]>, [f64; 6])>,
            Bound<'_, PyAny>,
            String,
            Vec<(usize, u64, usize, Option<f64>)>,
            usize,
            (u64, u32),
        ) = state.extract()?;
        let scenario = PyScenario::scenario_of(&scenario)?;
        let problem = py
            .detach(|| TrajectoryProblem::new(scenario.clone()))
            .map_err(error::trajectory)?;
        // The settings as JSON; a state pickled before generations (a tuple with T
        // iterations and one archive capacity, records counted from iteration 0) still reads.
        let (settings, first) = match settings.extract::<String>() {
            Ok(json) => (
                serde_json::from_str::<skyfront_mission::RunSettings>(&json)
                    .map_err(|e| error::value(format!("not a pickled PlanResult: {e}")))?,
                0,
            ),
            Err(_) => {
                let (algorithm, population, iterations, seed, capacity, evaluations): (
                    String,
                    usize,
                    usize,
                    u64,
                    usize,
                    u64,
                ) = settings.extract()?;
                let algorithm = crate::optimize::algorithm_kind(&algorithm)?;
                let generations = iterations.saturating_add(1);
                let settings = skyfront_mission::RunSettings {
                    algorithm,
                    population,
                    generations,
                    stop: Termination::Generations(generations),
                    seed,
                    reserve: (algorithm == skyfront_moo::AlgorithmKind::BbCmopso).then_some(
                        skyfront_mission::ReserveCapacity {
                            feasible: capacity,
                            infeasible: capacity,
                        },
                    ),
                    evaluations,
                    parameters: None,
                };
                (settings, 1)
            }
        };
        let front = front
            .into_iter()
            .map(
                |(waypoints, objectives)| skyfront_mission::ParetoTrajectory {
                    waypoints,
                    objectives,
                },
            )
            .collect();
        let rules: Vec<ChoiceRule> = serde_json::from_str(&rules)
            .map_err(|e| error::value(format!("not a pickled PlanResult: {e}")))?;
        let convergence = convergence
            .into_iter()
            .map(|(generation, evaluations, front_size, hypervolume)| {
                skyfront_mission::ConvergenceRecord {
                    generation: generation + first,
                    evaluations,
                    front_size,
                    hypervolume,
                }
            })
            .collect();
        let mut result = py
            .detach(|| {
                let mut result =
                    skyfront_mission::build::result(&problem, settings, front, rules, convergence)?;
                // The plan's last step (terrain verification, homes on the DEM's ground), so
                // that files() gives the plan's bytes.
                skyfront_mission::verify::verify_and_ground(&scenario, &mut result)?;
                Ok::<_, skyfront_mission::MissionError>(result)
            })
            .map_err(error::mission)?;
        result.threads = threads;
        // Duration::new panics when the nanoseconds carry past u64::MAX seconds.
        if time.1 >= 1_000_000_000 {
            return Err(error::value(format!(
                "not a pickled PlanResult: optimisation time has {} nanoseconds (at most \
                 999999999)",
                time.1
            )));
        }
        result.optimisation_time = std::time::Duration::new(time.0, time.1);
        let (x, g) = decisions_and_constraints(&problem, &result).map_err(error::mission)?;
        Self::of_problem(py, &scenario, &problem, result, x, g)
    }

    fn of_problem(
        py: Python<'_>,
        scenario: &Scenario,
        problem: &TrajectoryProblem,
        result: PlanResult,
        x: Vec<f64>,
        g: Vec<f64>,
    ) -> PyResult<Self> {
        let rows = result.front.len();
        let f = result.front.iter().flat_map(|t| t.objectives).collect();
        let points = result.front.first().map_or(0, |t| t.waypoints.len());
        let mut waypoints = Vec::with_capacity(rows * points * 3);
        for trajectory in &result.front {
            let own = skyfront_mission::scenario_waypoints(&result, &trajectory.waypoints)
                .map_err(error::mission)?;
            waypoints.extend(own.iter().flatten());
        }
        let waypoints = convert::vector(py, waypoints)
            .call_method1("reshape", ((rows, points, 3),))?
            .unbind();
        let choices =
            serde_json::to_value(&result.choices).map_err(|e| error::value(e.to_string()))?;
        let convergence =
            serde_json::to_value(&result.convergence).map_err(|e| error::value(e.to_string()))?;
        Ok(Self {
            x: convert::matrix(py, x, rows, problem.num_variables())?.unbind(),
            f: convert::matrix(py, f, rows, 6)?.unbind(),
            g: convert::matrix(py, g, rows, problem.num_inequality_constraints())?.unbind(),
            waypoints,
            constraint_names: ConstraintFamily::ALL[..problem.num_inequality_constraints()]
                .iter()
                .map(|f| f.name())
                .collect(),
            choices: json_to_python(py, &choices)?.unbind(),
            convergence: json_to_python(py, &convergence)?.unbind(),
            result,
            scenario: scenario.clone(),
        })
    }
}

#[pymethods]
impl PyPlanResult {
    /// Decision vectors of the front, ``(n, n_var)`` (planning frame), row ``k`` being the
    /// trajectory ``index = k`` of ``front.csv``.
    #[getter(X)]
    fn x(&self, py: Python<'_>) -> Py<PyAny> {
        self.x.clone_ref(py)
    }

    /// The six E-sigma objectives of the front, ``(n, 6)``, columns ``objective_keys`` (those of
    /// ``front.csv``, whatever the scenario's objective set).
    #[getter(F)]
    fn f(&self, py: Python<'_>) -> Py<PyAny> {
        self.f.clone_ref(py)
    }

    /// Aggregated constraint values of the front, ``(n, n_ieq_constr)`` (all ``<= 0``: the
    /// front is feasible), columns ``constraint_names``.
    #[getter(G)]
    fn g(&self, py: Python<'_>) -> Py<PyAny> {
        self.g.clone_ref(py)
    }

    /// Waypoints of the front, ``(n, N + 2, 3)``, start to target, in the scenario's
    /// coordinates (as ``front.csv``).
    #[getter]
    fn waypoints(&self, py: Python<'_>) -> Py<PyAny> {
        self.waypoints.clone_ref(py)
    }

    /// The keys of the columns of ``F``: ``E_f1, sigma_f1, E_f2, sigma_f2, E_f3, sigma_f3``.
    #[getter]
    fn objective_keys(&self) -> [&'static str; 6] {
        skyfront_mission::objective_keys()
    }

    /// The names of the columns of ``G`` (constraint families).
    #[getter]
    fn constraint_names(&self) -> Vec<&'static str> {
        self.constraint_names.clone()
    }

    /// The decision makers' choices, in order: dicts with ``label``, ``rule`` (in words),
    /// ``index`` (the row of the chosen trajectory, ``None`` when no trajectory fits the rule)
    /// and ``fitness`` (weighted rules).
    #[getter]
    fn choices(&self, py: Python<'_>) -> Py<PyAny> {
        self.choices.clone_ref(py)
    }

    /// One dict per generation (generation 1 is the initial population): ``generation``,
    /// ``evaluations``, ``front_size`` (the feasible non-dominated trajectories found so far),
    /// ``hypervolume`` (``None`` while the front is empty, and at generations whose
    /// hypervolume is not computed).
    #[getter]
    fn convergence(&self, py: Python<'_>) -> Py<PyAny> {
        self.convergence.clone_ref(py)
    }

    /// The scenario's name.
    #[getter]
    fn scenario_name(&self) -> &str {
        &self.result.scenario_name
    }

    /// The optimiser (``"bb-cmopso"`` or ``"nsga2"``).
    #[getter]
    fn algorithm(&self) -> &'static str {
        self.result.settings.algorithm.name()
    }

    /// Population (swarm) size M.
    #[getter]
    fn population(&self) -> usize {
        self.result.settings.population
    }

    /// Generations the run completed (the initial population is generation 1).
    #[getter]
    fn generations(&self) -> usize {
        self.result.settings.generations
    }

    /// Deprecated: iterations after the initial population, ``generations - 1``.
    #[getter]
    fn iterations(&self, py: Python<'_>) -> PyResult<usize> {
        PyErr::warn(
            py,
            &py.get_type::<pyo3::exceptions::PyDeprecationWarning>(),
            c"PlanResult.iterations is deprecated: use generations (iterations + 1)",
            2,
        )?;
        Ok(self.result.settings.generations.saturating_sub(1))
    }

    /// The seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.result.settings.seed
    }

    /// Objective evaluations the run used.
    #[getter]
    fn evaluations(&self) -> u64 {
        self.result.settings.evaluations
    }

    /// Worker threads of the run (results do not depend on it).
    #[getter]
    fn threads(&self) -> usize {
        self.result.threads
    }

    /// Wall time of the optimisation in seconds, initial population included.
    #[getter]
    fn elapsed(&self) -> f64 {
        self.result.optimisation_time.as_secs_f64()
    }

    /// Writes the output folder of ``skyfront plan`` into ``dir`` (created if missing;
    /// atomically: on error ``dir`` is left as it was) and returns the file names written.
    /// A folder holding files skyfront did not write, or one of the scenario's inputs (its
    /// DEM, the DEM's ``.prj``, its zone file), is refused.
    fn write(&self, py: Python<'_>, dir: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
        let dir = crate::options::path(dir, "dir")?;
        py.detach(|| skyfront_mission::write_output_dir(&self.result, &dir))
            .map_err(error::mission)
    }

    /// The files of ``write`` in memory: ``{name: bytes}`` in the order written.
    fn files<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let files = py
            .detach(|| skyfront_mission::output_files(&self.result))
            .map_err(error::mission)?;
        let dict = PyDict::new(py);
        for file in files {
            dict.set_item(file.name, pyo3::types::PyBytes::new(py, &file.bytes))?;
        }
        Ok(dict)
    }

    fn __len__(&self) -> usize {
        self.result.front.len()
    }

    /// Pickling (``pickle``, Dask): the scenario, the front's waypoints and objectives, the
    /// settings, rules and history; unpickling builds the scenario's problem again (its
    /// terrain file must be at the same path) and the choices, profiles and map from them, so
    /// that ``files()`` gives the same bytes.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::Reduced<'py>> {
        let r = &self.result;
        let front: Vec<(Vec<[f64; 3]>, [f64; 6])> = r
            .front
            .iter()
            .map(|t| (t.waypoints.clone(), t.objectives))
            .collect();
        let settings =
            serde_json::to_string(&r.settings).map_err(|e| error::value(e.to_string()))?;
        let rules =
            serde_json::to_string(&r.choice_rules).map_err(|e| error::value(e.to_string()))?;
        let convergence: Vec<(usize, u64, usize, Option<f64>)> = r
            .convergence
            .iter()
            .map(|c| (c.generation, c.evaluations, c.front_size, c.hypervolume))
            .collect();
        let time = (
            r.optimisation_time.as_secs(),
            r.optimisation_time.subsec_nanos(),
        );
        let state = (
            PyScenario::state_of(&self.scenario)?,
            front,
            settings,
            rules,
            convergence,
            r.threads,
            time,
        )
            .into_pyobject(py)?
            .into_any();
        crate::reduce(py, "PlanResult", state)
    }

    fn __repr__(&self) -> String {
        format!(
            "PlanResult(scenario={:?}, algorithm={:?}, trajectories={}, evaluations={})",
            self.result.scenario_name,
            self.result.settings.algorithm.name(),
            self.result.front.len(),
            self.result.settings.evaluations
        )
    }
}
