//! [`Planner`]: the whole `skyfront plan` pipeline configured step by step (optimiser, stopping
//! rule, observers, checkpoints, threads, seed), validated once and run once, or resumed from
//! a checkpoint with every setting the checkpoint recorded; [`plan`] is its one-call form.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::bbcmopso::{BbCmopso, Kernels};
use skyfront_moo::{
    Checkpointable, MooError, Nsga2, Observer, Optimizer, Population, Progress, Run, RunResult,
    RunStatus, RunView, SourceError, Termination, write_bytes_atomically,
};
use skyfront_trajectory::decision::ChoiceRule;
use skyfront_trajectory::init::{InitialiserParams, initial_population};
use skyfront_trajectory::{Scenario, TrajectoryProblem};

use crate::build::{self, RecordedFront};
use crate::checkpoint::{
    Checkpointing, Difference, History, Recorded, check_target, decode, encode, normalised,
    read_checkpoint,
};
use crate::config::{
    Algorithm, DEFAULT_CHECKPOINT_EVERY, DEFAULT_GENERATIONS, PlanConfig, check_choices,
    check_generations, check_memory, check_population, check_threads, resolved_threads,
};
use crate::error::{MissionError, Result};
use crate::inputs;
use crate::result::{PlanResult, ReserveCapacity, RunSettings};

type Rng = Xoshiro256PlusPlus;

/// At most this many fronts of the history get their (exact) hypervolume computed.
pub const HYPERVOLUME_CHECKPOINTS: usize = 200;

/// What a [`PlanObserver`] sees after each generation: the runner's counters and the
/// optimiser, borrowed.
#[derive(Debug)]
pub struct PlanView<'r> {
    progress: &'r Progress,
    optimizer: OptimizerRef<'r>,
    last: bool,
}

#[derive(Debug, Clone, Copy)]
enum OptimizerRef<'r> {
    BbCmopso(&'r BbCmopso),
    Nsga2(&'r Nsga2),
}

impl<'r> PlanView<'r> {
    /// The counters after the generation (generation 1 is the initial population).
    #[must_use]
    pub fn progress(&self) -> &'r Progress {
        self.progress
    }

    /// Whether the stopping rule holds: the run ends after this call.
    #[must_use]
    pub fn is_last(&self) -> bool {
        self.last
    }

    /// The optimiser's current population (decision vectors in the problem's encoding).
    #[must_use]
    pub fn population(&self) -> &'r Population {
        match self.optimizer {
            OptimizerRef::BbCmopso(o) => Optimizer::<TrajectoryProblem, Rng>::population(o),
            OptimizerRef::Nsga2(o) => Optimizer::<TrajectoryProblem, Rng>::population(o),
        }
    }

    /// The front so far (the feasible non-dominated set), copied: its objectives are the
    /// scenario's minimised objectives.
    #[must_use]
    pub fn front(&self) -> Population {
        match self.optimizer {
            OptimizerRef::BbCmopso(o) => Optimizer::<TrajectoryProblem, Rng>::feasible_front(o),
            OptimizerRef::Nsga2(o) => Optimizer::<TrajectoryProblem, Rng>::feasible_front(o),
        }
    }

    /// The BB-CMOPSO optimiser (its reserve sets and schedules), if the plan runs it.
    #[must_use]
    pub fn bb_cmopso(&self) -> Option<&'r BbCmopso> {
        match self.optimizer {
            OptimizerRef::BbCmopso(o) => Some(o),
            OptimizerRef::Nsga2(_) => None,
        }
    }

    /// The NSGA-II optimiser, if the plan runs it.
    #[must_use]
    pub fn nsga2(&self) -> Option<&'r Nsga2> {
        match self.optimizer {
            OptimizerRef::Nsga2(o) => Some(o),
            OptimizerRef::BbCmopso(_) => None,
        }
    }
}

/// Watches a plan: called after the initial population and after every generation (inside the
/// plan's thread pool). Returning `ControlFlow::Break(())` stops the run after this generation
/// (the plan then goes on with what was found so far, and a checkpointed plan writes its
/// checkpoint there, so that it can be resumed). A thin plan-level form of skyfront-moo's
/// [`Observer`], for either optimiser; closures `FnMut(&PlanView<'_>) -> ControlFlow<()>`
/// are observers.
pub trait PlanObserver {
    /// Called after each generation.
    fn observe(&mut self, view: &PlanView<'_>) -> ControlFlow<()>;
}

impl<F: FnMut(&PlanView<'_>) -> ControlFlow<()>> PlanObserver for F {
    fn observe(&mut self, view: &PlanView<'_>) -> ControlFlow<()> {
        self(view)
    }
}

/// The settings a resumed plan was read with, and from where.
#[derive(Debug)]
struct Resumed {
    path: PathBuf,
    bytes: Vec<u8>,
    recorded: Recorded,
}

/// The settings given one by one ([`Planner`]'s setters), applied over the defaults or the
/// checkpoint's.
#[derive(Debug, Clone, Default)]
struct Given {
    scenario: Option<Scenario>,
    algorithm: Option<Algorithm>,
    kind: Option<skyfront_moo::AlgorithmKind>,
    population: Option<usize>,
    reserve: Option<usize>,
    kernels: Option<Kernels>,
    stop: Option<Termination>,
    seed: Option<u64>,
    choices: Option<Vec<ChoiceRule>>,
    checkpoint: Option<PathBuf>,
    checkpoint_every: Option<usize>,
    no_checkpoint: bool,
    overwrite_checkpoint: Option<bool>,
}

/// A plan, configured step by step and run once (argmin's `Executor` for the plan):
///
/// ```
/// use std::ops::ControlFlow;
/// use std::time::Duration;
/// use skyfront_mission::{Algorithm, Planner, PlanView};
/// use skyfront_moo::Termination;
/// use skyfront_trajectory::Scenario;
///
/// let mut scenario = Scenario::paper();
/// scenario.nodes = 4;
/// let mut algorithm = Algorithm::bb_cmopso(30);
/// if let Algorithm::BbCmopso(params) = &mut algorithm {
///     params.feasible_capacity = 20; // reserve sets smaller than the swarm
///     params.infeasible_capacity = 20;
/// }
/// let result = Planner::new(scenario)
///     .algorithm(algorithm)
///     .stop(Termination::AnyOf(vec![
///         Termination::Evaluations(300),
///         Termination::WallTime(Duration::from_secs(600)),
///     ]))
///     .seed(7)
///     .threads(1)
///     .observer(|view: &PlanView<'_>| {
///         // stop once the front holds 15 trajectories
///         if view.progress().front_len >= 15 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
///     })
///     .run()?;
/// assert!(result.settings.evaluations <= 300);
/// # Ok::<(), skyfront_mission::MissionError>(())
/// ```
///
/// Defaults are `skyfront plan` with no options: BB-CMOPSO with M = 500 and reserve sets of
/// 500 ([`Algorithm::default`]), [`DEFAULT_GENERATIONS`] generations, seed 1, all cores, the
/// scenario's choices (else the paper's six), no checkpoint, no observer.
///
/// The whole configuration is checked once, by [`Planner::run`] (or [`Planner::validate`]
/// before it), with typed errors naming the setting ([`MissionError::InvalidConfig`],
/// [`MissionError::ResumeConflict`]). The same settings and seed give the same result, bit for
/// bit, at any thread count, and whether or not the run was checkpointed and resumed in
/// between (a wall-time stopping rule is the exception: where it stops depends on the
/// machine).
pub struct Planner<'a> {
    scenario: Option<Scenario>,
    given: Given,
    threads: Option<usize>,
    observers: Vec<Box<dyn PlanObserver + Send + 'a>>,
    resumed: Option<Resumed>,
}

impl std::fmt::Debug for Planner<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Planner")
            .field("given", &self.given)
            .field("threads", &self.threads)
            .field("observers", &self.observers.len())
            .field("resumed", &self.resumed.as_ref().map(|r| &r.path))
            .finish_non_exhaustive()
    }
}

/// A plan's settings resolved and checked ([`Planner::validate`]).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PlanSettings {
    /// The scenario planned.
    pub scenario: Scenario,
    /// The optimiser with all its parameters.
    pub algorithm: Algorithm,
    /// The stopping rule.
    pub stop: Termination,
    /// The seed.
    pub seed: u64,
    /// The worker threads.
    pub threads: usize,
    /// The decision rules given (`None`: the scenario's, else the paper's six).
    pub choices: Option<Vec<ChoiceRule>>,
    /// Where and how often the checkpoint is written, if it is.
    pub checkpoint: Option<Checkpointing>,
}

impl PlanSettings {
    /// The decision rules applied: the given ones, else the scenario's, else the paper's.
    #[must_use]
    pub fn rules(&self) -> Vec<ChoiceRule> {
        PlanConfig {
            choices: self.choices.clone(),
            ..PlanConfig::default()
        }
        .rules_for(&self.scenario)
    }

    /// The generation limit of the stopping rule, if it has one (for a progress bar).
    #[must_use]
    pub fn max_generations(&self) -> Option<usize> {
        self.stop.max_generations()
    }
}

impl<'a> Planner<'a> {
    /// A plan of `scenario` at the defaults.
    #[must_use]
    pub fn new(scenario: Scenario) -> Self {
        Self {
            scenario: Some(scenario),
            given: Given::default(),
            threads: None,
            observers: Vec::new(),
            resumed: None,
        }
    }

    /// A plan of `scenario` with the short form's settings: the plan's algorithm settings of
    /// `config.algorithm` for `config.population` (BB-CMOPSO's reserve sets as large, its
    /// `config.kernels`), `config.generations` generations, its seed, threads and choices.
    #[must_use]
    pub fn from_config(scenario: Scenario, config: &PlanConfig) -> Self {
        let mut planner = Self::new(scenario)
            .algorithm(Algorithm::of_kind(config.algorithm, config.population))
            .stop(Termination::Generations(config.generations))
            .seed(config.seed);
        // NSGA-II has no kernels: `Fast`, the default, is no choice; `Reference` is refused.
        if config.algorithm == skyfront_moo::AlgorithmKind::BbCmopso
            || config.kernels != Kernels::Fast
        {
            planner = planner.kernels(config.kernels);
        }
        planner.given.choices = config.choices.clone();
        planner.threads = config.threads;
        planner
    }

    /// The plan checkpointed in the file `path`, to be continued: every setting comes from the
    /// checkpoint (scenario, optimiser and parameters, stopping rule, seed, decision rules,
    /// checkpoint interval), and checkpoints go on to `path`. Settings given afterwards must
    /// agree with the checkpoint's ([`MissionError::ResumeConflict`] names the one that does
    /// not), except the threads, the observers, the decision rules, the checkpoint's path and
    /// interval, and the scenario's `[plan]` table, which may differ. Its result, and every
    /// file written from it, is bit for bit that of the uninterrupted run.
    ///
    /// A format-1 checkpoint recorded the scenario without its `[plan]` table and no decision
    /// rules: give the scenario again ([`Planner::scenario`]) for its choices and origin.
    ///
    /// The files the scenario reads (its DEM, the DEM's `.prj`, its zone file) must be those
    /// the checkpointed run read: the checkpoint records their digests, and
    /// [`Planner::run`] refuses any that changed ([`MissionError::InputChanged`]). A checkpoint
    /// of format 1 or 2 records none: it resumes only a scenario that reads no file.
    ///
    /// # Errors
    /// [`MissionError::File`] when it cannot be read; [`MissionError::Checkpoint`] for a file
    /// that is not a plan checkpoint, is truncated or corrupted, or of an unknown format
    /// version, or whose scenario does not read.
    pub fn resume(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let bytes = read_checkpoint(path)?;
        let refused = |reason: String| MissionError::Checkpoint {
            path: path.to_owned(),
            reason,
        };
        let (body, _) = decode(&bytes).map_err(refused)?;
        let recorded = body.settings;
        let mut scenario: Scenario = serde_json::from_value(recorded.scenario.clone())
            .map_err(|e| refused(format!("its scenario does not read: {e}")))?;
        scenario.base_dir.clone_from(&recorded.base_dir);
        let mut planner = Self::new(scenario);
        planner.resumed = Some(Resumed {
            path: path.to_owned(),
            bytes,
            recorded,
        });
        Ok(planner)
    }

    /// The scenario (for a resumed plan: the same as the checkpoint's, its `[plan]` table
    /// aside, whose choices and origin then apply).
    #[must_use]
    pub fn scenario(mut self, scenario: Scenario) -> Self {
        self.given.scenario = Some(scenario);
        self
    }

    /// The optimiser with all its parameters (population, reserve sets, schedules, kernels).
    #[must_use]
    pub fn algorithm(mut self, algorithm: Algorithm) -> Self {
        self.given.algorithm = Some(algorithm);
        self
    }

    /// The optimiser by kind, at the plan's settings ([`Algorithm::of_kind`]) for the
    /// population given or the default one.
    #[must_use]
    pub fn algorithm_kind(mut self, kind: skyfront_moo::AlgorithmKind) -> Self {
        self.given.kind = Some(kind);
        self
    }

    /// The population (swarm) size; BB-CMOPSO's reserve sets follow it unless
    /// [`Planner::reserve`] is given (the paper's M_a = M).
    #[must_use]
    pub fn population(mut self, population: usize) -> Self {
        self.given.population = Some(population);
        self
    }

    /// The capacity of each of BB-CMOPSO's reserve sets (feasible and infeasible), whatever
    /// the population (NSGA-II has none: refused); in `1..=`[`crate::MAX_POPULATION`], checked
    /// by [`Planner::validate`].
    #[must_use]
    pub fn reserve(mut self, capacity: usize) -> Self {
        self.given.reserve = Some(capacity);
        self
    }

    /// BB-CMOPSO's kernels (the same results either way; NSGA-II has none: `Reference` is
    /// refused).
    #[must_use]
    pub fn kernels(mut self, kernels: Kernels) -> Self {
        self.given.kernels = Some(kernels);
        self
    }

    /// The stopping rule: generations (the initial population is generation 1), iterations
    /// after it, evaluations, wall time, or any of several. An observer may stop the run
    /// earlier.
    #[must_use]
    pub fn stop(mut self, stop: Termination) -> Self {
        self.given.stop = Some(stop);
        self
    }

    /// The seed of the Xoshiro256++ generator.
    #[must_use]
    pub fn seed(mut self, seed: u64) -> Self {
        self.given.seed = Some(seed);
        self
    }

    /// Worker threads for evaluation (default: all cores; results do not depend on it).
    #[must_use]
    pub fn threads(mut self, threads: usize) -> Self {
        self.threads = Some(threads);
        self
    }

    /// The decision rules (default: the scenario's `[plan]` choices, else the paper's six).
    #[must_use]
    pub fn choices(mut self, rules: Vec<ChoiceRule>) -> Self {
        self.given.choices = Some(rules);
        self
    }

    /// Adds an observer (called in the order added; the run stops if any breaks).
    #[must_use]
    pub fn observer(mut self, observer: impl PlanObserver + Send + 'a) -> Self {
        self.observers.push(Box::new(observer));
        self
    }

    /// Writes a checkpoint to `path` every `every` generations after the initial one, after
    /// the last, and when an observer stops the run ([`Checkpointing`]).
    #[must_use]
    pub fn checkpoint(mut self, path: impl Into<PathBuf>, every: usize) -> Self {
        self.given.checkpoint = Some(path.into());
        self.given.checkpoint_every = Some(every);
        self.given.no_checkpoint = false;
        self
    }

    /// Writes the checkpoint to `path`, every [`crate::DEFAULT_CHECKPOINT_EVERY`] generations
    /// (a resumed plan: as often as its checkpoint says) unless
    /// [`Planner::checkpoint_every`] says otherwise.
    #[must_use]
    pub fn checkpoint_to(mut self, path: impl Into<PathBuf>) -> Self {
        self.given.checkpoint = Some(path.into());
        self.given.no_checkpoint = false;
        self
    }

    /// Generations between two checkpoints (there must be a checkpoint to write: given, or
    /// the resumed one).
    #[must_use]
    pub fn checkpoint_every(mut self, every: usize) -> Self {
        self.given.checkpoint_every = Some(every);
        self
    }

    /// Writes no checkpoint (a resumed plan otherwise goes on writing to its file).
    #[must_use]
    pub fn without_checkpoint(mut self) -> Self {
        self.given.checkpoint = None;
        self.given.no_checkpoint = true;
        self
    }

    /// Replaces an existing regular file at the checkpoint's path even when it is not a
    /// checkpoint of this plan ([`Checkpointing::overwrite`]); never a file the scenario reads
    /// (the scenario's DEM, its `.prj`, its zone file).
    #[must_use]
    pub fn overwrite_checkpoint(mut self, overwrite: bool) -> Self {
        self.given.overwrite_checkpoint = Some(overwrite);
        self
    }

    /// The checkpoint file this plan resumes, if it does.
    #[must_use]
    pub fn resumed_from(&self) -> Option<&Path> {
        self.resumed.as_ref().map(|r| r.path.as_path())
    }

    /// The settings resolved and checked, once, as [`Planner::run`] checks them: the
    /// population in `1..=`[`crate::MAX_POPULATION`], the algorithm's parameters
    /// (skyfront-moo's checks), the stopping rule (positive counts, at most
    /// [`crate::MAX_GENERATIONS`] generations, and for BB-CMOPSO a generation or evaluation
    /// limit to derive `T_max` from unless its horizon is fixed), threads, decision rules, the scenario ([`Scenario::validate`]) and the
    /// run's memory for it (within [`skyfront_trajectory::MEMORY_CEILING`]), the checkpoint
    /// interval, and for a resumed plan each given setting against the checkpoint's.
    ///
    /// # Errors
    /// [`MissionError::InvalidConfig`] naming the setting; [`MissionError::ResumeConflict`];
    /// [`MissionError::Moo`] for a bad algorithm parameter; [`MissionError::Trajectory`] for a
    /// bad decision rule or scenario.
    pub fn validate(&self) -> Result<PlanSettings> {
        let invalid = |field, reason: String| MissionError::InvalidConfig { field, reason };
        let given = &self.given;
        let recorded = self.resumed.as_ref().map(|r| &r.recorded);
        let base_scenario = self.scenario.clone().unwrap_or_else(Scenario::paper);
        let scenario = given.scenario.clone().unwrap_or(base_scenario);
        let mut algorithm = match (&given.algorithm, recorded) {
            (Some(a), _) => a.clone(),
            (None, Some(r)) => r.algorithm.clone(),
            (None, None) => Algorithm::default(),
        };
        if let Some(kind) = given.kind
            && kind != algorithm.kind()
        {
            algorithm = Algorithm::of_kind(kind, algorithm.population());
        }
        if let Some(population) = given.population {
            let tied =
                given.reserve.is_none() && algorithm.reserve() == Some([algorithm.population(); 2]);
            algorithm.set_population(population);
            if tied && let Algorithm::BbCmopso(p) = &mut algorithm {
                p.feasible_capacity = population;
                p.infeasible_capacity = population;
            }
        }
        if let Some(capacity) = given.reserve {
            if capacity == 0 {
                return Err(invalid("reserve", "must be at least 1".into()));
            }
            if capacity > crate::MAX_POPULATION {
                return Err(invalid(
                    "reserve",
                    format!(
                        "{capacity} exceeds the limit of {} (docs/limits.md)",
                        crate::MAX_POPULATION
                    ),
                ));
            }
            match &mut algorithm {
                Algorithm::BbCmopso(p) => {
                    p.feasible_capacity = capacity;
                    p.infeasible_capacity = capacity;
                }
                _ => {
                    return Err(invalid(
                        "reserve",
                        "only BB-CMOPSO has reserve sets (NSGA-II keeps its population)".into(),
                    ));
                }
            }
        }
        if let Some(kernels) = given.kernels {
            match &mut algorithm {
                Algorithm::BbCmopso(p) => p.kernels = kernels,
                _ if kernels == Kernels::Fast => {}
                _ => {
                    return Err(invalid(
                        "kernels",
                        "only BB-CMOPSO has kernels (NSGA-II has one implementation)".into(),
                    ));
                }
            }
        }
        // Iterations counted as generations: one spelling in the files.
        let stop = match (&given.stop, recorded) {
            (Some(s), _) => normalised(s),
            (None, Some(r)) => r.stop.clone(),
            (None, None) => Termination::Generations(DEFAULT_GENERATIONS),
        };
        let seed = given.seed.or(recorded.map(|r| r.seed)).unwrap_or(1);
        let choices = given
            .choices
            .clone()
            .or_else(|| recorded.and_then(|r| r.choices.clone()));
        let path = match (&given.checkpoint, &self.resumed) {
            (Some(path), _) => Some(path.clone()),
            (None, Some(r)) if !given.no_checkpoint => Some(r.path.clone()),
            _ => None,
        };
        if path.is_none() && given.checkpoint_every.is_some() {
            return Err(invalid(
                "checkpoint_every",
                "there is no checkpoint to write (give its path)".into(),
            ));
        }
        let mut checkpoint = path.map(|path| Checkpointing {
            path,
            every: given
                .checkpoint_every
                .or(recorded.map(|r| r.checkpoint_every))
                .unwrap_or(DEFAULT_CHECKPOINT_EVERY),
            overwrite: false,
        });
        if let (Some(c), Some(overwrite)) = (&mut checkpoint, given.overwrite_checkpoint) {
            c.overwrite = overwrite;
        }

        let settings = PlanSettings {
            scenario,
            algorithm,
            stop,
            seed,
            threads: resolved_threads(self.threads),
            choices,
            checkpoint,
        };
        // A resumed plan's given settings against its checkpoint's first: a setting that
        // disagrees is named as such, not refused for what it lacks alone (`--resume FILE
        // --time 5` is another stopping rule than the checkpoint's, not a rule without T_max).
        if let Some(resumed) = &self.resumed {
            let here = recorded_of(&settings)?;
            if let Some(Difference {
                setting,
                there,
                here,
            }) = resumed.recorded.difference(&here)
            {
                return Err(MissionError::ResumeConflict {
                    path: resumed.path.clone(),
                    setting,
                    checkpoint: there,
                    given: here,
                });
            }
        }
        // The checks, in the order of the settings.
        check_population(settings.algorithm.population())?;
        check_algorithm(&settings.algorithm)?;
        check_stop(&settings.stop, &settings.algorithm)?;
        check_threads(self.threads)?;
        // The scenario's own checks (its `[plan]` choices named as `plan.choices`), then the
        // decision rules the run applies (given ones named as `choices`), then the run's
        // memory for it.
        settings.scenario.validate()?;
        check_choices(&settings.rules())?;
        check_memory(&settings.scenario, settings.algorithm.population())?;
        if let Some(c) = &settings.checkpoint
            && c.every == 0
        {
            return Err(invalid("checkpoint_every", "must be at least 1".into()));
        }
        Ok(settings)
    }

    /// Runs the plan: validates it ([`Planner::validate`]), checks the checkpoint's target
    /// (an existing file is replaced only when it is a checkpoint of this plan, or when asked
    /// to overwrite it) and the mission's home and landing point, runs the optimiser from the
    /// feasible start (the paper's Section 5.2, Step 2: skyfront-trajectory's feasible-biased
    /// initialiser, drawn from the run's generator) or from the checkpoint, sorts the
    /// feasible Pareto front, applies the decision rules, computes the altitude profiles and
    /// the hypervolume history, and verifies every trajectory against the terrain as the user
    /// gave it.
    ///
    /// # Errors
    /// As [`Planner::validate`]; [`MissionError::Checkpoint`] for a checkpoint target that is
    /// not replaced (a file the scenario reads never is), a checkpoint whose optimiser state
    /// does not resume, or one of format 1 or 2 for a scenario that reads files;
    /// [`MissionError::InputChanged`] for a resumed plan whose DEM, `.prj` or zone file is not
    /// the one the checkpointed run read;
    /// [`MissionError::Trajectory`] for an invalid scenario or `[plan]` table;
    /// [`MissionError::NoFeasibleTrajectory`] when the run finds none; the optimiser's
    /// errors, e.g. a checkpoint that cannot be written.
    pub fn run(self) -> Result<PlanResult> {
        let settings = self.validate()?;
        execute(settings, self.resumed, self.observers)
    }
}

/// The algorithm's own checks, a parameter the planner sets named as the planner's setting
/// (`population`, `reserve`), not as the optimiser's field (`population_size`,
/// `feasible_capacity`): the CLI and Python give them as `--population`/`population=` and
/// `--reserve`/`reserve=`.
fn check_algorithm(algorithm: &Algorithm) -> Result<()> {
    use skyfront_moo::MooError::InvalidParameter;
    algorithm.validate().map_err(|error| match error {
        MissionError::Moo(InvalidParameter { name, reason }) => match name {
            "population_size" | "swarm_size" => MissionError::InvalidConfig {
                field: "population",
                reason,
            },
            "feasible_capacity" | "infeasible_capacity" => MissionError::InvalidConfig {
                field: "reserve",
                reason,
            },
            _ => MissionError::Moo(InvalidParameter { name, reason }),
        },
        other => other,
    })
}

/// The stopping rule's checks ([`Planner::validate`]).
fn check_stop(stop: &Termination, algorithm: &Algorithm) -> Result<()> {
    let invalid = |reason: String| MissionError::InvalidConfig {
        field: "stop",
        reason,
    };
    stop.validate().map_err(|e| invalid(e.to_string()))?;
    if let Some(generations) = normalised(stop).max_generations() {
        check_generations(generations)?;
    }
    if let Algorithm::BbCmopso(params) = algorithm {
        let fixed = matches!(
            params.horizon,
            skyfront_moo::bbcmopso::IterationHorizon::Iterations(_)
        );
        if !fixed && stop.max_evaluations().is_none() && stop.max_generations().is_none() {
            // The optimiser's own message names its Rust parameter; a planner's user (the CLI,
            // Python) needs the way out in the plan's own terms.
            return Err(invalid(
                "a wall-time limit alone gives BB-CMOPSO no T_max for its schedules (the paper's \
                 p_sl(t) and p_m(t), derived from a generation or evaluation limit): add a \
                 generation or evaluation limit beside it, or plan with NSGA-II"
                    .to_owned(),
            ));
        }
        params
            .iteration_horizon(stop.max_evaluations(), stop.max_generations())
            .map_err(|e| invalid(e.to_string()))?;
    }
    Ok(())
}

/// The settings as a checkpoint records them.
fn recorded_of(settings: &PlanSettings) -> Result<Recorded> {
    let base_dir = settings
        .scenario
        .base_dir
        .as_ref()
        .map(|dir| std::path::absolute(dir).unwrap_or_else(|_| dir.clone()));
    Ok(Recorded {
        algorithm: settings.algorithm.clone(),
        stop: settings.stop.clone(),
        seed: settings.seed,
        choices: settings.choices.clone(),
        checkpoint_every: settings
            .checkpoint
            .as_ref()
            .map_or(DEFAULT_CHECKPOINT_EVERY, |c| c.every),
        scenario: Recorded::scenario_value(&settings.scenario)?,
        base_dir,
        inputs: None,
    })
}

/// Plans `scenario` with the short form's settings ([`PlanConfig`]): [`Planner::from_config`]
/// with `observer` watching the counters, run.
///
/// `observer` sees the runner's [`Progress`] after the initial population (generation 1) and
/// after every generation; returning `ControlFlow::Break(())` stops the run early (the result
/// then holds what was found so far). Use `|_| ControlFlow::Continue(())` for none. It runs
/// inside the plan's thread pool, hence `Send`.
///
/// The same scenario, settings and seed give the same result, bit for bit, at any thread
/// count (all random draws happen on the calling thread; evaluation is pure).
///
/// # Errors
/// As [`Planner::run`].
pub fn plan<F>(scenario: &Scenario, config: &PlanConfig, mut observer: F) -> Result<PlanResult>
where
    F: FnMut(&Progress) -> ControlFlow<()> + Send,
{
    Planner::from_config(scenario.clone(), config)
        .observer(move |view: &PlanView<'_>| observer(view.progress()))
        .run()
}

/// Which fronts of the history get their hypervolume computed: evenly spread over a known
/// generation limit (ends included), else every `stride`-th, the stride doubling so that at
/// most twice [`HYPERVOLUME_CHECKPOINTS`] are kept.
#[derive(Debug, Clone)]
enum Schedule {
    Spread(Vec<usize>),
    Doubling,
}

impl Schedule {
    fn of(stop: &Termination) -> Self {
        match stop.max_generations() {
            Some(generations) => Self::Spread(build::spread_indices(
                generations,
                HYPERVOLUME_CHECKPOINTS.max(2),
            )),
            None => Self::Doubling,
        }
    }

    /// Whether the front at history position `index` is kept once position `latest` is run.
    fn keeps(&self, index: usize, latest: usize) -> bool {
        match self {
            Self::Spread(indices) => indices.binary_search(&index).is_ok(),
            Self::Doubling => {
                let mut stride = 1usize;
                while latest / stride > 2 * HYPERVOLUME_CHECKPOINTS {
                    stride = stride.saturating_mul(2);
                }
                index.is_multiple_of(stride)
            }
        }
    }
}

/// An optimiser a plan runs.
trait PlanOptimizer: Optimizer<TrajectoryProblem, Rng> + Checkpointable {
    fn view(&self) -> OptimizerRef<'_>;
}

impl PlanOptimizer for BbCmopso {
    fn view(&self) -> OptimizerRef<'_> {
        OptimizerRef::BbCmopso(self)
    }
}

impl PlanOptimizer for Nsga2 {
    fn view(&self) -> OptimizerRef<'_> {
        OptimizerRef::Nsga2(self)
    }
}

/// The plan's skyfront-moo observer: the user's observers, the history, and the checkpoints.
struct Watch<'s, 'a> {
    users: Vec<Box<dyn PlanObserver + Send + 'a>>,
    history: History,
    schedule: Schedule,
    checkpoint: Option<&'s Checkpointing>,
    recorded: &'s Recorded,
}

impl<O: PlanOptimizer> Observer<O, Rng> for Watch<'_, '_> {
    fn observe(&mut self, run: &RunView<'_, O, Rng>) -> skyfront_moo::Result<ControlFlow<()>> {
        let progress = *run.progress();
        let view = PlanView {
            progress: &progress,
            optimizer: run.optimizer().view(),
            last: run.is_last(),
        };
        let mut flow = ControlFlow::Continue(());
        for user in &mut self.users {
            if user.observe(&view).is_break() {
                flow = ControlFlow::Break(());
            }
        }
        let index = progress.generation.saturating_sub(1);
        let last = run.is_last() || flow.is_break();
        if last || self.schedule.keeps(index, index) {
            self.history
                .fronts
                .push(RecordedFront::of(index, &run.optimizer().feasible_front()));
            if matches!(self.schedule, Schedule::Doubling) {
                let schedule = &self.schedule;
                self.history
                    .fronts
                    .retain(|f| f.index == index || schedule.keeps(f.index, index));
            }
        }
        self.history.progress.push(progress);
        if let Some(checkpoint) = self.checkpoint
            && (last || (index > 0 && index.is_multiple_of(checkpoint.every)))
        {
            let bytes = encode(self.recorded, &self.history, &run.checkpoint()?).map_err(|e| {
                MooError::InvalidCheckpoint {
                    reason: format!("cannot serialise the plan's history: {e}"),
                }
            })?;
            write_bytes_atomically(&checkpoint.path, &bytes).map_err(|e| MooError::Io {
                action: "write",
                path: checkpoint.path.clone(),
                source: SourceError::new(e),
            })?;
        }
        Ok(flow)
    }
}

/// The initial population of either optimiser. The paper starts its particles in the feasible
/// region (Section 5.2, Step 2): skyfront-trajectory's feasible-biased initialiser, drawn from
/// the run's generator, so that the same seed gives the same start.
fn feasible_start(
    problem: &TrajectoryProblem,
    count: usize,
    rng: &mut Rng,
) -> Result<Vec<Vec<f64>>> {
    Ok(initial_population(problem, count, &InitialiserParams::default(), rng)?.positions)
}

/// A resumed run's checkpoint error, as one [`MissionError::Checkpoint`].
fn checkpoint_error(path: &Path, error: MooError) -> MissionError {
    match error {
        MooError::InvalidCheckpoint { reason } => MissionError::Checkpoint {
            path: path.to_owned(),
            reason,
        },
        other => MissionError::Moo(other),
    }
}

/// The run of `O` afresh (`optimizer` given its feasible start) or from the checkpoint's bytes.
fn solve<O: PlanOptimizer>(
    fresh: impl FnOnce() -> Result<(O, Rng)>,
    settings: &PlanSettings,
    resumed: Option<(&Path, &[u8])>,
    problem: &TrajectoryProblem,
    watch: &mut Watch<'_, '_>,
) -> Result<RunResult> {
    let mut run = match resumed {
        Some((path, bytes)) => {
            Run::<O, Rng>::resume(bytes, problem).map_err(|e| checkpoint_error(path, e))?
        }
        None => {
            // The generator that drew the feasible start goes on into the run.
            let (optimizer, rng) = fresh()?;
            Run::new(optimizer, rng, settings.stop.clone())?
        }
    };
    Ok(run.solve(problem, watch)?)
}

fn execute<'a>(
    settings: PlanSettings,
    resumed: Option<Resumed>,
    users: Vec<Box<dyn PlanObserver + Send + 'a>>,
) -> Result<PlanResult> {
    let scenario = &settings.scenario;
    let mut recorded = recorded_of(&settings)?;
    let (history, from) = match &resumed {
        Some(r) => {
            let (body, run) = decode(&r.bytes).map_err(|reason| MissionError::Checkpoint {
                path: r.path.clone(),
                reason,
            })?;
            (body.history, Some((r.path.as_path(), run)))
        }
        None => (History::default(), None),
    };
    if let Some(c) = &settings.checkpoint {
        check_target(c, scenario, &recorded, from.map(|(path, _)| path))?;
    }
    let rules = settings.rules();
    let threads = settings.threads;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| MissionError::ThreadPool {
            threads,
            message: e.to_string(),
        })?;
    // The files the scenario reads (DEM, .prj, zone file), by digest: recorded in the
    // checkpoints; a resumed plan refuses files other than those its checkpoint's run read.
    let resumed_inputs = match &resumed {
        Some(r) => Some((
            r.path.as_path(),
            inputs::recorded(r.recorded.inputs.as_deref(), scenario, &r.path)?,
        )),
        None => None,
    };
    // Taken before the problem reads the files (a file changed in between is then refused on
    // resume, rather than planned over); the DEM's comes from the build when it computes one.
    let before =
        (settings.checkpoint.is_some() || resumed.is_some()).then(|| inputs::before_load(scenario));
    if let (Some((path, there)), Some(found)) = (resumed_inputs, &before) {
        inputs::check_before_load(there, found, scenario, path)?;
    }
    // Built on the run's pool: the paper terrain's rasterisation shares its threads.
    let problem = match pool.install(|| TrajectoryProblem::new(scenario.clone())) {
        Ok(problem) => problem,
        Err(error) => {
            // A resumed plan's files that no longer read: say that they changed, if they did.
            if let Some((path, there)) = resumed_inputs
                && let Some(changed) = inputs::diagnose(there, scenario, path)
            {
                return Err(changed);
            }
            return Err(error.into());
        }
    };
    if let Some(before) = before {
        let mut found = before.map_err(inputs::Unreadable::into_error)?;
        if let Some(dem) = inputs::from_load(scenario, problem.scenario()) {
            found.insert(0, dem);
        }
        if let Some((path, there)) = resumed_inputs {
            inputs::check(there, &found, path)?;
        }
        recorded.inputs = Some(found);
    }
    if problem.georeference().is_some() || scenario.plan.geographic_origin.is_some() {
        // The mission's home and landing point, before the optimiser's time is spent.
        crate::flight::check_mission(scenario, &problem)?;
    }
    let started = Instant::now();
    let population = settings.algorithm.population();
    let mut watch = Watch {
        users,
        history,
        schedule: Schedule::of(&settings.stop),
        checkpoint: settings.checkpoint.as_ref(),
        recorded: &recorded,
    };
    let result = pool.install(|| -> Result<RunResult> {
        match &settings.algorithm {
            Algorithm::BbCmopso(params) => solve(
                || {
                    let mut optimizer = BbCmopso::new(*params)?;
                    let mut rng = Rng::seed_from_u64(settings.seed);
                    optimizer.initial_positions = feasible_start(&problem, population, &mut rng)?;
                    Ok((optimizer, rng))
                },
                &settings,
                from,
                &problem,
                &mut watch,
            ),
            Algorithm::Nsga2(params) => solve(
                || {
                    let mut optimizer = Nsga2::new(*params)?;
                    let mut rng = Rng::seed_from_u64(settings.seed);
                    optimizer.initial_positions = feasible_start(&problem, population, &mut rng)?;
                    Ok((optimizer, rng))
                },
                &settings,
                from,
                &problem,
                &mut watch,
            ),
        }
    })?;
    let optimisation_time = started.elapsed();
    if result.status != RunStatus::Feasible {
        return Err(MissionError::NoFeasibleTrajectory {
            algorithm: settings.algorithm.kind(),
            generations: result.generations,
        });
    }
    let front = build::pareto_trajectories(&problem, &result.front)?;
    let progress = &watch.history.progress;
    // The planned fronts and the last one (a stopped and resumed run recorded one more at the
    // generation where it stopped: not used, so that its history is the uninterrupted one's).
    let final_index = progress.len().saturating_sub(1);
    let schedule = &watch.schedule;
    let fronts: Vec<RecordedFront> = watch
        .history
        .fronts
        .iter()
        .filter(|f| f.index == final_index || schedule.keeps(f.index, final_index))
        .cloned()
        .collect();
    let hypervolumes =
        pool.install(|| build::recorded_hypervolumes(&fronts, progress.len(), &result.front))?;
    let convergence = build::convergence(progress, &hypervolumes);
    // The parameters, unless they are the plan's for this population (kernels aside, which
    // do not change results): then `front.json` names the algorithm and population only.
    let mut fast = settings.algorithm.clone();
    if let Algorithm::BbCmopso(p) = &mut fast {
        p.kernels = Kernels::Fast;
    }
    let parameters = if fast == Algorithm::of_kind(fast.kind(), population) {
        None
    } else {
        Some(match &settings.algorithm {
            Algorithm::BbCmopso(p) => serde_json::to_value(p)?,
            Algorithm::Nsga2(p) => serde_json::to_value(p)?,
        })
    };
    let run_settings = RunSettings {
        algorithm: settings.algorithm.kind(),
        population,
        generations: result.generations,
        stop: settings.stop.clone(),
        seed: settings.seed,
        reserve: settings
            .algorithm
            .reserve()
            .map(|[feasible, infeasible]| ReserveCapacity {
                feasible,
                infeasible,
            }),
        evaluations: result.evaluations as u64,
        parameters,
    };
    let mut plan = build::result(&problem, run_settings, front, rules, convergence)?;
    // Every trajectory checked against the terrain as the user gave it, before any file.
    pool.install(|| crate::verify::verify_and_ground(scenario, &mut plan))?;
    plan.threads = threads;
    plan.optimisation_time = optimisation_time;
    Ok(plan)
}

/// `run_scenario` of a scenario, for tests.
#[cfg(test)]
fn scenario_key(scenario: &Scenario) -> serde_json::Value {
    crate::checkpoint::run_scenario(&serde_json::to_value(scenario).unwrap_or_default())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::MAX_GENERATIONS;

    #[test]
    fn a_reserve_of_zero_or_past_the_limit_is_refused_by_name() {
        for capacity in [0, crate::MAX_POPULATION + 1, usize::MAX] {
            let error = Planner::new(Scenario::paper())
                .reserve(capacity)
                .validate()
                .unwrap_err();
            assert!(
                matches!(
                    &error,
                    MissionError::InvalidConfig {
                        field: "reserve",
                        ..
                    }
                ),
                "{capacity}: {error}"
            );
        }
        Planner::new(Scenario::paper())
            .reserve(crate::MAX_POPULATION)
            .validate()
            .unwrap();
    }

    #[test]
    fn the_doubling_schedule_keeps_at_most_twice_the_budget_and_both_ends() {
        let schedule = Schedule::Doubling;
        let latest = 10_000;
        let kept: Vec<usize> = (0..=latest)
            .filter(|&k| schedule.keeps(k, latest))
            .collect();
        assert!(
            kept.len() <= 2 * HYPERVOLUME_CHECKPOINTS + 1,
            "{}",
            kept.len()
        );
        assert!(kept.len() > HYPERVOLUME_CHECKPOINTS, "{}", kept.len());
        assert_eq!(kept[0], 0);
        // 10,000 / 400 = 25: the stride is 32 (the first power of two with 10,000 / s <= 400).
        assert_eq!(kept[1], 32);
        // Short runs keep every front.
        assert!((0..=300).all(|k| schedule.keeps(k, 300)));
    }

    #[test]
    fn the_spread_schedule_is_the_old_one_for_a_generation_limit() {
        let schedule = Schedule::of(&Termination::Iterations(500));
        let Schedule::Spread(indices) = &schedule else {
            panic!("a generation limit spreads")
        };
        assert_eq!(
            indices,
            &build::spread_indices(501, HYPERVOLUME_CHECKPOINTS)
        );
        assert!(matches!(
            Schedule::of(&Termination::Evaluations(1000)),
            Schedule::Doubling
        ));
    }

    #[test]
    fn settings_are_checked_by_name_before_anything_runs() {
        let field = |planner: Planner<'_>| match planner.validate() {
            Err(MissionError::InvalidConfig { field, .. }) => field,
            other => panic!("expected a refusal, got {other:?}"),
        };
        let paper = || Planner::new(Scenario::paper());
        assert_eq!(field(paper().population(0)), "population");
        assert_eq!(field(paper().stop(Termination::Generations(0))), "stop");
        assert_eq!(
            field(paper().stop(Termination::Generations(MAX_GENERATIONS + 1))),
            "generations"
        );
        // BB-CMOPSO derives T_max from a generation or evaluation limit, and says so.
        assert_eq!(
            field(paper().stop(Termination::WallTime(std::time::Duration::from_secs(1)))),
            "stop"
        );
        match paper()
            .stop(Termination::WallTime(std::time::Duration::from_secs(1)))
            .validate()
        {
            Err(MissionError::InvalidConfig { reason, .. }) => {
                assert!(
                    reason.contains("add a generation or evaluation limit"),
                    "{reason}"
                );
                assert!(!reason.contains("IterationHorizon"), "{reason}");
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
        assert_eq!(field(paper().threads(0)), "threads");
        // The optimiser's own checks, named as the planner's settings (QA of 2026-12-25).
        assert_eq!(field(paper().reserve(0)), "reserve");
        assert_eq!(
            field(
                paper()
                    .algorithm_kind(skyfront_moo::AlgorithmKind::Nsga2)
                    .population(1)
            ),
            "population"
        );
        assert_eq!(
            field(
                paper()
                    .algorithm_kind(skyfront_moo::AlgorithmKind::Nsga2)
                    .reserve(10)
            ),
            "reserve"
        );
        assert_eq!(
            field(
                paper()
                    .algorithm_kind(skyfront_moo::AlgorithmKind::Nsga2)
                    .kernels(Kernels::Reference)
            ),
            "kernels"
        );
        assert_eq!(field(paper().checkpoint("x.ck", 0)), "checkpoint_every");
        let knee = ChoiceRule::Knee { label: "k".into() };
        assert_eq!(field(paper().choices(vec![knee.clone(), knee])), "choices");
        // Labels that differ in case only would share files on a case-insensitive system.
        let upper = ChoiceRule::Knee { label: "K".into() };
        let lower = ChoiceRule::Knee { label: "k".into() };
        match paper().choices(vec![upper, lower]).validate() {
            Err(MissionError::InvalidConfig { field, reason }) => {
                assert_eq!(field, "choices");
                assert!(reason.contains("differ in more than case"), "{reason}");
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
        // A bad algorithm parameter is skyfront-moo's refusal, naming it.
        let mut algorithm = Algorithm::bb_cmopso(10);
        if let Algorithm::BbCmopso(p) = &mut algorithm {
            p.mutation_chi = f64::NAN;
        }
        let message = paper()
            .algorithm(algorithm)
            .validate()
            .unwrap_err()
            .to_string();
        assert!(message.contains("mutation_chi"), "{message}");
        // NSGA-II with a wall-time limit only is fine (no T_max to derive).
        assert!(
            paper()
                .algorithm(Algorithm::nsga2(10))
                .stop(Termination::WallTime(std::time::Duration::from_secs(1)))
                .validate()
                .is_ok()
        );
    }

    #[test]
    fn the_defaults_are_the_plan_commands() {
        let settings = Planner::new(Scenario::paper()).validate().unwrap();
        assert_eq!(settings.algorithm, Algorithm::bb_cmopso(500));
        assert_eq!(settings.stop, Termination::Generations(DEFAULT_GENERATIONS));
        assert_eq!(settings.seed, 1);
        assert_eq!(settings.checkpoint, None);
        // The population carries the reserve sets along unless they are given.
        let settings = Planner::new(Scenario::paper())
            .population(300)
            .validate()
            .unwrap();
        assert_eq!(settings.algorithm.reserve(), Some([300, 300]));
        let settings = Planner::new(Scenario::paper())
            .population(300)
            .reserve(120)
            .validate()
            .unwrap();
        assert_eq!(
            (
                settings.algorithm.population(),
                settings.algorithm.reserve()
            ),
            (300, Some([120, 120]))
        );
        assert_eq!(
            scenario_key(&settings.scenario),
            scenario_key(&Scenario::paper())
        );
    }
}
