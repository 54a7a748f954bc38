//! The runner: drives an [`Optimizer`] until a [`Termination`] criterion holds, calls an
//! [`Observer`] every generation, and returns a serialisable [`RunResult`].
//!
//! Two ways in: the functions [`run`], [`run_with_observer`] and [`run_observed`] borrow an
//! optimiser and a random number generator for one call; a [`Run`] owns them, so that it can
//! be driven generation by generation ([`Run::step`]), by ask/tell ([`Run::ask`],
//! [`Run::tell`]) or to the end ([`Run::solve`]), and checkpointed and resumed
//! ([`crate::checkpoint`]). Both share one loop, so they give the same bits.
//!
//! Generations are counted as pymoo counts them: the initial population is generation 1, so
//! `Termination::Generations(250)` with a population of 100 is 25,000 evaluations for NSGA-II;
//! `Termination::Iterations(249)` is the same run counted in iterations after the initial
//! population (the paper's `T_max`).

use std::ops::ControlFlow;
use std::time::{Duration, Instant};

use rand::Rng;

use crate::algorithm::{AskTell, Batch, Budget, Optimizer, StepOutcome};
use crate::error::{MooError, Result};
use crate::population::Population;
use crate::problem::{Problem, ProblemShape, validate_problem};
use crate::sorting::NonDominatedSorting;
use crate::tolerance::{Tolerance, ToleranceTracker};

/// When a run stops. Criteria combine with [`Termination::AnyOf`] (the first that holds stops
/// the run).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Termination {
    /// Stop after this many generations (the initial population is generation 1).
    Generations(usize),
    /// Stop after this many iterations after the initial population (`Iterations(k)` is
    /// `Generations(k + 1)`; `Iterations(0)` evaluates the initial population only).
    Iterations(usize),
    /// Stop once this many evaluations are used (never more: the last generation may be
    /// partial).
    Evaluations(usize),
    /// Stop at the end of the first generation that ends after this wall time.
    WallTime(Duration),
    /// Stop once the front has stopped moving: pymoo's objective-space tolerance
    /// ([`crate::tolerance`] states the rule).
    Tolerance(Tolerance),
    /// Stop when any of the criteria holds.
    AnyOf(Vec<Termination>),
}

impl Termination {
    /// Checks the criterion: counts and durations must be positive, `AnyOf` non-empty with
    /// at most one tolerance rule, the tolerance rule valid.
    ///
    /// # Errors
    /// [`MooError::InvalidParameter`] naming the criterion.
    pub fn validate(&self) -> Result<()> {
        let invalid = |name, reason: &str| {
            Err(MooError::InvalidParameter {
                name,
                reason: reason.to_owned(),
            })
        };
        match self {
            Self::Generations(0) => invalid("generations", "must be at least 1"),
            Self::Evaluations(0) => invalid("evaluations", "must be at least 1"),
            Self::WallTime(d) if d.is_zero() => invalid("wall_time", "must be positive"),
            Self::AnyOf(list) if list.is_empty() => {
                invalid("any_of", "needs at least one criterion")
            }
            Self::AnyOf(list)
                if list
                    .iter()
                    .filter(|t| t.tolerance().is_some())
                    .nth(1)
                    .is_some() =>
            {
                invalid("any_of", "at most one tolerance criterion")
            }
            Self::AnyOf(list) => list.iter().try_for_each(Self::validate),
            Self::Tolerance(rule) => rule.validate(),
            _ => Ok(()),
        }
    }

    /// The tolerance rule it holds, if any.
    pub fn tolerance(&self) -> Option<&Tolerance> {
        match self {
            Self::Tolerance(rule) => Some(rule),
            Self::AnyOf(list) => list.iter().find_map(Self::tolerance),
            _ => None,
        }
    }

    /// The evaluation limit it implies, if any (the smallest over `AnyOf`).
    pub fn max_evaluations(&self) -> Option<usize> {
        match self {
            Self::Evaluations(e) => Some(*e),
            Self::AnyOf(list) => list.iter().filter_map(Self::max_evaluations).min(),
            _ => None,
        }
    }

    /// The generation limit it implies, if any (the initial population being generation 1).
    pub fn max_generations(&self) -> Option<usize> {
        match self {
            Self::Generations(g) => Some(*g),
            Self::Iterations(k) => Some(k.saturating_add(1)),
            Self::AnyOf(list) => list.iter().filter_map(Self::max_generations).min(),
            _ => None,
        }
    }

    /// The wall-time limit it implies, if any.
    pub fn max_wall_time(&self) -> Option<Duration> {
        match self {
            Self::WallTime(d) => Some(*d),
            Self::AnyOf(list) => list.iter().filter_map(Self::max_wall_time).min(),
            _ => None,
        }
    }
}

/// The state reported to the observer after every generation.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Progress {
    /// Generations completed (1 after the initial population).
    pub generation: usize,
    /// Evaluations used so far.
    pub evaluations: usize,
    /// Feasible members of the current population.
    pub feasible_count: usize,
    /// Size of the optimiser's front, its feasible non-dominated set
    /// ([`Optimizer::front_len`]). Checkpoints written before the name `front` (issue 25)
    /// call it `archive_len`; they still read.
    #[cfg_attr(feature = "serde", serde(alias = "archive_len"))]
    pub front_len: usize,
    /// Smallest total violation in the current population (`None` if it is empty).
    #[cfg_attr(feature = "serde", serde(with = "crate::floats::option"))]
    pub min_violation: Option<f64>,
    /// Wall time since the run started.
    pub elapsed: Duration,
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum StopReason {
    /// The generation (or iteration) limit was reached.
    Generations,
    /// The evaluation budget was used up.
    Evaluations,
    /// The wall-time limit passed.
    WallTime,
    /// The front stopped moving ([`Termination::Tolerance`]).
    Tolerance,
    /// The observer returned `ControlFlow::Break`.
    Observer,
    /// The optimiser reported [`StepOutcome::Finished`], or a step used no evaluation.
    Optimizer,
    /// The caller asked for the result before any criterion held (a [`Run`] driven by hand).
    Caller,
}

impl std::fmt::Display for StopReason {
    /// Why the run stopped, as a phrase: `the generation limit was reached`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Generations => "the generation limit was reached",
            Self::Evaluations => "the evaluation budget was used up",
            Self::WallTime => "the wall-time limit passed",
            Self::Tolerance => "the front stopped moving",
            Self::Observer => "the observer stopped the run",
            Self::Optimizer => "the optimiser finished",
            Self::Caller => "the caller took the result",
        })
    }
}

/// Whether the run found a feasible solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum RunStatus {
    /// [`RunResult::front`] is the feasible non-dominated set.
    Feasible,
    /// No feasible solution was found: [`RunResult::front`] holds the least-violating
    /// solutions of the final population instead (its first front under constrained
    /// dominance: minimal violation, Pareto-sorted among equals).
    NoFeasibleSolution,
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RunResult {
    /// The optimiser's name.
    pub algorithm: String,
    /// Whether [`RunResult::front`] is feasible.
    pub status: RunStatus,
    /// Why the run stopped.
    pub stop_reason: StopReason,
    /// The final population.
    pub population: Population,
    /// The feasible non-dominated set, or the least-violating solutions (see `status`).
    pub front: Population,
    /// Evaluations used, the initial population included.
    pub evaluations: usize,
    /// Generations completed, the initial population being generation 1.
    pub generations: usize,
    /// Wall time of the run.
    pub elapsed: Duration,
}

/// Runs `optimizer` on `problem` until `termination` holds, with no observer.
///
/// # Errors
/// As [`run_with_observer`].
pub fn run<P, R, O>(
    optimizer: &mut O,
    problem: &P,
    rng: &mut R,
    termination: &Termination,
) -> Result<RunResult>
where
    P: Problem + ?Sized,
    R: Rng + ?Sized,
    O: Optimizer<P, R> + ?Sized,
{
    run_observed(optimizer, problem, rng, termination, &mut ())
}

/// Runs `optimizer` on `problem` until `termination` holds or `observer` breaks; `observer`
/// is called after the initial population and after every generation with the counters only
/// (use [`run_observed`] for an observer that reads the optimiser).
///
/// # Errors
/// An invalid termination or problem, the optimiser's errors, or
/// [`MooError::BudgetExceeded`] if the optimiser used more evaluations than allowed.
pub fn run_with_observer<P, R, O, F>(
    optimizer: &mut O,
    problem: &P,
    rng: &mut R,
    termination: &Termination,
    observer: F,
) -> Result<RunResult>
where
    P: Problem + ?Sized,
    R: Rng + ?Sized,
    O: Optimizer<P, R> + ?Sized,
    F: FnMut(&Progress) -> ControlFlow<()>,
{
    run_observed(
        optimizer,
        problem,
        rng,
        termination,
        &mut ProgressFn(observer),
    )
}

/// Runs `optimizer` on `problem` until `termination` holds or `observer` breaks; `observer`
/// sees the optimiser ([`RunView`]) after the initial population and after every generation.
///
/// # Errors
/// As [`run_with_observer`], and the observer's errors.
pub fn run_observed<P, R, O, B>(
    optimizer: &mut O,
    problem: &P,
    rng: &mut R,
    termination: &Termination,
    observer: &mut B,
) -> Result<RunResult>
where
    P: Problem + ?Sized,
    R: Rng + ?Sized,
    O: Optimizer<P, R> + ?Sized,
    B: Observer<O, R> + ?Sized,
{
    let mut state = RunState::new(termination.clone())?;
    drive(&mut state, optimizer, rng, problem, observer)?;
    state.result(optimizer)
}

/// Watches a run: called after the initial population and after every generation, with read
/// access to the optimiser, its random number generator and the run's counters (argmin's
/// `observe_iter`). Returning `ControlFlow::Break` stops the run
/// ([`StopReason::Observer`]); an error stops it and is returned by the runner.
///
/// `()` observes nothing; a pair `(A, B)` calls both (the run stops if either breaks).
/// [`crate::checkpoint::CheckpointEvery`] writes checkpoints.
pub trait Observer<O: ?Sized, R: ?Sized> {
    /// Called after each generation.
    ///
    /// # Errors
    /// Whatever the observer reports; the run stops with it.
    fn observe(&mut self, run: &RunView<'_, O, R>) -> Result<ControlFlow<()>>;
}

impl<O: ?Sized, R: ?Sized> Observer<O, R> for () {
    fn observe(&mut self, _: &RunView<'_, O, R>) -> Result<ControlFlow<()>> {
        Ok(ControlFlow::Continue(()))
    }
}

impl<O: ?Sized, R: ?Sized, A: Observer<O, R>, B: Observer<O, R>> Observer<O, R> for (A, B) {
    fn observe(&mut self, run: &RunView<'_, O, R>) -> Result<ControlFlow<()>> {
        let first = self.0.observe(run)?;
        let second = self.1.observe(run)?;
        Ok(if first.is_break() || second.is_break() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        })
    }
}

impl<O: ?Sized, R: ?Sized, B: Observer<O, R> + ?Sized> Observer<O, R> for &mut B {
    fn observe(&mut self, run: &RunView<'_, O, R>) -> Result<ControlFlow<()>> {
        (**self).observe(run)
    }
}

/// An observer of the counters only, from a closure (what [`run_with_observer`] takes).
#[derive(Debug, Clone)]
pub struct ProgressFn<F>(pub F);

impl<O: ?Sized, R: ?Sized, F: FnMut(&Progress) -> ControlFlow<()>> Observer<O, R>
    for ProgressFn<F>
{
    fn observe(&mut self, run: &RunView<'_, O, R>) -> Result<ControlFlow<()>> {
        Ok((self.0)(run.progress()))
    }
}

/// What an [`Observer`] sees: the optimiser, the random number generator and the counters of
/// the run, borrowed (nothing is copied).
#[derive(Debug)]
pub struct RunView<'a, O: ?Sized, R: ?Sized> {
    optimizer: &'a O,
    rng: &'a R,
    state: &'a RunState,
    progress: &'a Progress,
}

impl<'a, O: ?Sized, R: ?Sized> RunView<'a, O, R> {
    /// The optimiser (its population, reserve sets and schedules through its own accessors).
    pub fn optimizer(&self) -> &'a O {
        self.optimizer
    }

    /// The random number generator, in its state after the generation.
    pub fn rng(&self) -> &'a R {
        self.rng
    }

    /// The counters after the generation.
    pub fn progress(&self) -> &'a Progress {
        self.progress
    }

    /// The run's termination criterion.
    pub fn termination(&self) -> &'a Termination {
        &self.state.termination
    }

    /// The tolerance rule's state ([`Termination::Tolerance`]; empty without one): the last
    /// movement of the front and the calm generations so far.
    pub fn tolerance(&self) -> &'a ToleranceTracker {
        &self.state.tolerance
    }

    /// Whether a termination criterion holds: the run stops after this observer call.
    pub fn is_last(&self) -> bool {
        self.state.reached().is_some()
    }

    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    pub(crate) fn state(&self) -> &'a RunState {
        self.state
    }
}

/// The counters of a run between generations: everything the runner keeps besides the
/// optimiser and the random number generator. The runner owns it: a checkpoint writes its
/// [`RunCounters`] and its problem's shape, and restores it from them.
#[derive(Debug, Clone)]
pub(crate) struct RunState {
    termination: Termination,
    /// Generations completed (0 before the initial population).
    generation: usize,
    /// The counters after the last generation.
    last: Option<Progress>,
    /// Wall time of the sessions before a resume.
    elapsed_before: Duration,
    session_start: Instant,
    stop_reason: Option<StopReason>,
    /// The problem the run started on.
    shape: Option<ProblemShape>,
    /// Whether this run asked the initial population (so that its first generation tells
    /// that batch instead of calling `init`, which would draw a new one).
    initial_asked: bool,
    /// The tolerance rule's state (unused without one).
    tolerance: ToleranceTracker,
}

/// A run's counters as a checkpoint records them (its `run` section, in this field order):
/// the termination, generations completed, the last [`Progress`], the wall time so far, the
/// stop reason and the tolerance rule's state.
#[cfg(feature = "serde")]
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub(crate) struct RunCounters {
    termination: Termination,
    generation: usize,
    last: Option<Progress>,
    elapsed: Duration,
    stop_reason: Option<StopReason>,
    /// The tolerance rule's state (not written without the rule, so that those checkpoints
    /// stay as they were).
    #[serde(
        default,
        skip_serializing_if = "crate::tolerance::ToleranceTracker::is_unused"
    )]
    tolerance: ToleranceTracker,
}

impl RunState {
    pub(crate) fn new(termination: Termination) -> Result<Self> {
        termination.validate()?;
        Ok(Self {
            termination,
            generation: 0,
            last: None,
            elapsed_before: Duration::ZERO,
            session_start: Instant::now(),
            stop_reason: None,
            shape: None,
            initial_asked: false,
            tolerance: ToleranceTracker::default(),
        })
    }

    /// The problem the run started on (`None` before the first ask or step).
    #[cfg(feature = "serde")]
    pub(crate) fn shape(&self) -> Option<&ProblemShape> {
        self.shape.as_ref()
    }

    /// The counters a checkpoint records now.
    #[cfg(feature = "serde")]
    pub(crate) fn counters(&self) -> RunCounters {
        RunCounters {
            termination: self.termination.clone(),
            generation: self.generation,
            last: self.last,
            elapsed: self.elapsed(),
            stop_reason: self.stop_reason,
            tolerance: self.tolerance.clone(),
        }
    }

    /// The state of a run resumed from a checkpoint's counters on a problem of `shape`; its
    /// wall time goes on from the time recorded.
    ///
    /// # Errors
    /// [`MooError::InvalidParameter`] for an invalid termination.
    #[cfg(feature = "serde")]
    pub(crate) fn restore(counters: RunCounters, shape: ProblemShape) -> Result<Self> {
        counters.termination.validate()?;
        Ok(Self {
            termination: counters.termination,
            generation: counters.generation,
            last: counters.last,
            elapsed_before: counters.elapsed,
            session_start: Instant::now(),
            stop_reason: counters.stop_reason,
            shape: Some(shape),
            // A checkpoint before the first generation holds the asked initial batch.
            initial_asked: counters.generation == 0,
            tolerance: counters.tolerance,
        })
    }

    fn elapsed(&self) -> Duration {
        self.elapsed_before + self.session_start.elapsed()
    }

    /// The run's termination criterion (for a checkpoint's checks).
    #[cfg(feature = "serde")]
    pub(crate) fn termination(&self) -> &Termination {
        &self.termination
    }

    /// Generations completed (for a checkpoint's checks).
    #[cfg(feature = "serde")]
    pub(crate) fn generation(&self) -> usize {
        self.generation
    }

    fn budget(&self, used: usize) -> Budget {
        let max_evaluations = self.termination.max_evaluations();
        Budget {
            max_evaluations: max_evaluations.map_or(usize::MAX, |e| e.saturating_sub(used)),
            run_evaluations: max_evaluations,
            run_generations: self.termination.max_generations(),
        }
    }

    /// The criterion that holds after the last generation, if any.
    pub(crate) fn reached(&self) -> Option<StopReason> {
        let progress = self.last.as_ref()?;
        let t = &self.termination;
        if t.max_generations()
            .is_some_and(|g| progress.generation >= g)
        {
            Some(StopReason::Generations)
        } else if t
            .max_evaluations()
            .is_some_and(|e| progress.evaluations >= e)
        {
            Some(StopReason::Evaluations)
        } else if t.max_wall_time().is_some_and(|w| progress.elapsed >= w) {
            Some(StopReason::WallTime)
        } else if t.tolerance().is_some_and(|r| self.tolerance.reached(r)) {
            Some(StopReason::Tolerance)
        } else {
            None
        }
    }

    /// Before a generation: whether the run goes on (stops it if a criterion holds), after
    /// checking the problem.
    fn begin<P: Problem + ?Sized>(&mut self, problem: &P) -> Result<bool> {
        if self.stop_reason.is_some() {
            return Ok(false);
        }
        match &self.shape {
            None => {
                validate_problem(problem)?;
                self.shape = Some(ProblemShape::of(problem));
            }
            Some(shape) => shape.check(problem)?,
        }
        if let Some(reason) = self.reached() {
            self.stop_reason = Some(reason);
            return Ok(false);
        }
        Ok(true)
    }

    /// After a generation: checks the budget and records the counters.
    fn complete<P, R, O>(&mut self, optimizer: &O) -> Result<Progress>
    where
        P: Problem + ?Sized,
        R: Rng + ?Sized,
        O: Optimizer<P, R> + ?Sized,
    {
        let used = optimizer.evaluations();
        if let Some(allowed) = self.termination.max_evaluations()
            && used > allowed
        {
            return Err(MooError::BudgetExceeded { allowed, used });
        }
        self.generation += 1;
        if let Some(rule) = self.termination.tolerance() {
            let front = optimizer.feasible_front();
            self.tolerance
                .update(rule, front.all_objectives(), front.num_objectives());
        }
        let population = optimizer.population();
        let progress = Progress {
            generation: self.generation,
            evaluations: used,
            feasible_count: population.feasible_count(),
            front_len: optimizer.front_len(),
            min_violation: population.min_violation(),
            elapsed: self.elapsed(),
        };
        self.last = Some(progress);
        Ok(progress)
    }

    fn result<P, R, O>(&self, optimizer: &O) -> Result<RunResult>
    where
        P: Problem + ?Sized,
        R: Rng + ?Sized,
        O: Optimizer<P, R> + ?Sized,
    {
        if self.generation == 0 {
            return Err(MooError::NotInitialized { algorithm: "run" });
        }
        let population = optimizer.population().clone();
        let feasible = optimizer.feasible_front();
        let (status, front) = if feasible.is_empty() {
            (RunStatus::NoFeasibleSolution, least_violating(&population)?)
        } else {
            (RunStatus::Feasible, feasible)
        };
        Ok(RunResult {
            algorithm: optimizer.name().to_owned(),
            status,
            // A run whose criterion holds after its last tell has stopped, though not asked
            // again.
            stop_reason: self
                .stop_reason
                .or_else(|| self.reached())
                .unwrap_or(StopReason::Caller),
            population,
            front,
            evaluations: optimizer.evaluations(),
            generations: self.generation,
            elapsed: self.elapsed(),
        })
    }
}

/// One generation by the optimiser's own evaluation: `init` first (or the told half of a
/// pending initial batch), `step` after. `None` when the run has stopped.
fn advance<P, R, O>(
    state: &mut RunState,
    optimizer: &mut O,
    rng: &mut R,
    problem: &P,
) -> Result<Option<Progress>>
where
    P: Problem + ?Sized,
    R: Rng + ?Sized,
    O: Optimizer<P, R> + ?Sized,
{
    if !state.begin(problem)? {
        return Ok(None);
    }
    let before = if state.generation == 0 {
        0
    } else {
        optimizer.evaluations()
    };
    if state.generation == 0 && !(state.initial_asked && optimizer.pending_batch().is_some()) {
        // A fresh start (`init` restarts an optimiser whatever it held before).
        optimizer.init(problem, rng, &state.budget(0))?;
    } else {
        let outcome = optimizer.step(problem, rng, &state.budget(before))?;
        // A step that evaluates nothing would loop forever under an evaluation budget.
        if outcome == StepOutcome::Finished || optimizer.evaluations() == before {
            state.stop_reason = Some(StopReason::Optimizer);
            return Ok(None);
        }
    }
    state.complete(optimizer).map(Some)
}

/// Generations until the run stops, the observer called after each.
fn drive<P, R, O, B>(
    state: &mut RunState,
    optimizer: &mut O,
    rng: &mut R,
    problem: &P,
    observer: &mut B,
) -> Result<()>
where
    P: Problem + ?Sized,
    R: Rng + ?Sized,
    O: Optimizer<P, R> + ?Sized,
    B: Observer<O, R> + ?Sized,
{
    while let Some(progress) = advance(state, optimizer, rng, problem)? {
        let view = RunView {
            optimizer: &*optimizer,
            rng: &*rng,
            state: &*state,
            progress: &progress,
        };
        if observer.observe(&view)?.is_break() {
            state.stop_reason = Some(StopReason::Observer);
        }
    }
    Ok(())
}

/// A run that owns its optimiser and random number generator: drive it generation by
/// generation ([`Run::step`]), by ask/tell ([`Run::ask`] and [`Run::tell`], the caller
/// evaluating), or to the end ([`Run::solve`]); checkpoint and resume it
/// ([`crate::checkpoint`], feature `serde`). The same seed gives the same bits whichever way
/// it is driven, and whether or not it was stopped and resumed in between.
///
/// ```
/// use rand::SeedableRng;
/// use rand_xoshiro::Xoshiro256PlusPlus;
/// use skyfront_moo::problems::{Bnh, BnhBox};
/// use skyfront_moo::{Nsga2, Nsga2Params, Problem, Run, Termination, evaluate_checked};
///
/// let problem = Bnh::new(BnhBox::Standard)?;
/// let optimizer = Nsga2::new(Nsga2Params { population_size: 20, ..Default::default() })?;
/// let rng = Xoshiro256PlusPlus::seed_from_u64(1);
/// let mut run = Run::new(optimizer, rng, Termination::Iterations(10))?;
/// let (m, nc) = (problem.num_objectives(), problem.num_constraints());
/// while let Some(batch) = run.ask(&problem)? {
///     // Evaluate anywhere (a cluster, another process); here, in place.
///     let (mut f, mut g) = (vec![0.0; batch.len() * m], vec![0.0; batch.len() * nc]);
///     for (i, x) in batch.iter().enumerate() {
///         evaluate_checked(&problem, x, &mut f[i * m..(i + 1) * m], &mut g[i * nc..(i + 1) * nc])?;
///     }
///     run.tell(&problem, &f, &g)?;
/// }
/// let result = run.result(&problem)?;
/// assert_eq!((result.generations, result.evaluations), (11, 220));
/// # Ok::<(), skyfront_moo::MooError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Run<O, R> {
    pub(crate) optimizer: O,
    pub(crate) rng: R,
    pub(crate) state: RunState,
}

impl<O, R: Rng> Run<O, R> {
    /// A run of `optimizer` with `rng` until `termination` holds. Nothing is evaluated yet.
    ///
    /// # Errors
    /// [`MooError::InvalidParameter`] for an invalid termination.
    pub fn new(optimizer: O, rng: R, termination: Termination) -> Result<Self> {
        Ok(Self {
            optimizer,
            rng,
            state: RunState::new(termination)?,
        })
    }

    /// The optimiser.
    pub fn optimizer(&self) -> &O {
        &self.optimizer
    }

    /// The random number generator.
    pub fn rng(&self) -> &R {
        &self.rng
    }

    /// The termination criterion.
    pub fn termination(&self) -> &Termination {
        &self.state.termination
    }

    /// Generations completed (0 before the initial population is evaluated).
    pub fn generation(&self) -> usize {
        self.state.generation
    }

    /// The counters after the last generation (`None` before the first).
    pub fn progress(&self) -> Option<&Progress> {
        self.state.last.as_ref()
    }

    /// Why the run stopped, once it has.
    pub fn stop_reason(&self) -> Option<StopReason> {
        self.state.stop_reason
    }

    /// Whether nothing is left to ask: the run has stopped, or a termination criterion holds
    /// after the last generation told (so that the next [`Run::ask`] returns `None`), as soon
    /// as the last batch of the budget is told. `false` while a batch is pending. (An
    /// optimiser that can go no further before its budget is spent is only known to be so by
    /// the next ask or step.)
    pub fn finished(&self) -> bool {
        self.state.stop_reason.is_some() || self.state.reached().is_some()
    }

    /// The optimiser and the random number generator, giving the run up.
    pub fn into_parts(self) -> (O, R) {
        (self.optimizer, self.rng)
    }

    /// Runs one generation with the optimiser's own evaluation (the initial population first,
    /// or the pending batch of an ask). `Ok(None)` once the run has stopped: a criterion
    /// holds, or the optimiser can go no further.
    ///
    /// # Errors
    /// An invalid problem, or another problem than the run started on
    /// ([`MooError::ProblemMismatch`]); the optimiser's errors.
    pub fn step<P>(&mut self, problem: &P) -> Result<Option<Progress>>
    where
        P: Problem + ?Sized,
        O: Optimizer<P, R>,
    {
        advance(&mut self.state, &mut self.optimizer, &mut self.rng, problem)
    }

    /// Runs generations until the run stops, calling `observer` after each, and returns the
    /// result.
    ///
    /// # Errors
    /// As [`Run::step`], and the observer's errors.
    pub fn solve<P, B>(&mut self, problem: &P, observer: &mut B) -> Result<RunResult>
    where
        P: Problem + ?Sized,
        O: Optimizer<P, R>,
        B: Observer<O, R> + ?Sized,
    {
        drive(
            &mut self.state,
            &mut self.optimizer,
            &mut self.rng,
            problem,
            observer,
        )?;
        self.result(problem)
    }

    /// The next batch of candidates to evaluate: the initial population first, then one
    /// generation's offspring (or swarm) at a time; the same batch again while it is not told.
    /// `Ok(None)` once the run has stopped.
    ///
    /// # Errors
    /// As [`Run::step`].
    pub fn ask<P>(&mut self, problem: &P) -> Result<Option<Batch<'_>>>
    where
        P: Problem + ?Sized,
        O: AskTell<P, R>,
    {
        // A batch this run asked (not one an optimiser handed in already held).
        let started = self.state.generation > 0 || self.state.initial_asked;
        if started && self.optimizer.pending_batch().is_some() {
            return Ok(self.optimizer.pending_batch());
        }
        if !self.state.begin(problem)? {
            return Ok(None);
        }
        let count = if self.state.generation == 0 {
            self.state.initial_asked = true;
            self.optimizer
                .ask_initial(problem, &mut self.rng, &self.state.budget(0))?
        } else {
            let used = self.optimizer.evaluations();
            self.optimizer
                .ask(problem, &mut self.rng, &self.state.budget(used))?
        };
        if count == 0 {
            self.state.stop_reason = Some(StopReason::Optimizer);
            return Ok(None);
        }
        Ok(self.optimizer.pending_batch())
    }

    /// Takes the values of the batch [`Run::ask`] returned (see [`AskTell::tell`] for the
    /// layout) and completes the generation.
    ///
    /// # Errors
    /// As [`AskTell::tell`] (the run is then unchanged and the batch still pending), or
    /// [`MooError::BudgetExceeded`].
    pub fn tell<P>(
        &mut self,
        problem: &P,
        objectives: &[f64],
        constraints: &[f64],
    ) -> Result<Progress>
    where
        P: Problem + ?Sized,
        O: AskTell<P, R>,
    {
        if self.state.generation == 0 && !self.state.initial_asked {
            return Err(MooError::NothingAsked { algorithm: "run" });
        }
        self.optimizer.tell(problem, objectives, constraints)?;
        self.state.complete(&self.optimizer)
    }

    /// The result so far: the final one once the run has [finished](Run::finished), else with
    /// [`StopReason::Caller`]. `problem` (the run's) only fixes the optimiser's problem type.
    ///
    /// # Errors
    /// [`MooError::NotInitialized`] before the initial population is evaluated;
    /// [`MooError::NonFinite`] for a NaN objective.
    pub fn result<P>(&self, problem: &P) -> Result<RunResult>
    where
        P: Problem + ?Sized,
        O: Optimizer<P, R>,
    {
        let _ = problem;
        self.state.result(&self.optimizer)
    }
}

/// The first front of `population` under Deb's constrained dominance: its feasible
/// non-dominated members if it has any, otherwise the members of smallest violation that are
/// non-dominated among themselves.
///
/// # Errors
/// [`MooError::NonFinite`] for a NaN objective or violation.
pub fn least_violating(population: &Population) -> Result<Population> {
    if population.is_empty() {
        return Ok(population.clone());
    }
    let mut sorting = NonDominatedSorting::new();
    sorting.sort_constrained(
        population.all_objectives(),
        population.num_objectives(),
        population.violations(),
    )?;
    Ok(population.select(sorting.front(0)))
}

/// The feasible non-dominated members of `population` (empty when none is feasible).
///
/// # Errors
/// [`MooError::NonFinite`] for a NaN objective.
pub fn feasible_non_dominated(population: &Population) -> Result<Population> {
    let front = least_violating(population)?;
    if front.iter().all(|s| s.is_feasible()) {
        Ok(front)
    } else {
        let mut empty = front;
        empty.clear();
        Ok(empty)
    }
}
