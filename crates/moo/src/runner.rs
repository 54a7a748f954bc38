//! The runner: drives an [`Optimizer`] until a [`Termination`] criterion holds, calls an
//! observer every generation, and returns a serialisable [`RunResult`].
//!
//! Generations are counted as pymoo counts them: the initial population is generation 1, so
//! `Termination::Generations(250)` with a population of 100 is 25,000 evaluations for NSGA-II.

use std::ops::ControlFlow;
use std::time::{Duration, Instant};

use rand::Rng;

use crate::algorithm::{Budget, Optimizer, StepOutcome};
use crate::error::{MooError, Result};
use crate::population::Population;
use crate::problem::{Problem, validate_problem};
use crate::sorting::NonDominatedSorting;

/// When a run stops. Criteria combine with [`Termination::AnyOf`] (the first that holds stops
/// the run).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Termination {
    /// Stop after this many generations (the initial population is generation 1).
    Generations(usize),
    /// Stop once this many evaluations are used (never more: the last generation may be
    /// partial).
    Evaluations(usize),
    /// Stop at the end of the first generation that ends after this wall time.
    WallTime(Duration),
    /// Stop when any of the criteria holds.
    AnyOf(Vec<Termination>),
}

impl Termination {
    /// Checks the criterion: counts and durations must be positive, `AnyOf` non-empty.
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
            Self::AnyOf(list) => list.iter().try_for_each(Self::validate),
            _ => Ok(()),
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

    /// The generation limit it implies, if any.
    pub fn max_generations(&self) -> Option<usize> {
        match self {
            Self::Generations(g) => Some(*g),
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
    /// Size of the optimiser's feasible non-dominated set ([`Optimizer::archive_len`]).
    pub archive_len: usize,
    /// Smallest total violation in the current population (`None` if it is empty).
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
    /// The generation limit was reached.
    Generations,
    /// The evaluation budget was used up.
    Evaluations,
    /// The wall-time limit passed.
    WallTime,
    /// The observer returned `ControlFlow::Break`.
    Observer,
    /// The optimiser reported [`StepOutcome::Finished`], or a step used no evaluation.
    Optimizer,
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
    run_with_observer(optimizer, problem, rng, termination, |_| {
        ControlFlow::Continue(())
    })
}

/// Runs `optimizer` on `problem` until `termination` holds or `observer` breaks; `observer`
/// is called after the initial population and after every generation.
///
/// # Errors
/// An invalid termination or problem, the optimiser's errors, or
/// [`MooError::BudgetExceeded`] if the optimiser used more evaluations than allowed.
pub fn run_with_observer<P, R, O, F>(
    optimizer: &mut O,
    problem: &P,
    rng: &mut R,
    termination: &Termination,
    mut observer: F,
) -> Result<RunResult>
where
    P: Problem + ?Sized,
    R: Rng + ?Sized,
    O: Optimizer<P, R> + ?Sized,
    F: FnMut(&Progress) -> ControlFlow<()>,
{
    termination.validate()?;
    validate_problem(problem)?;
    let start = Instant::now();
    let max_evaluations = termination.max_evaluations();
    let max_generations = termination.max_generations();
    let max_wall_time = termination.max_wall_time();
    let budget = |used: usize| Budget {
        max_evaluations: max_evaluations.map_or(usize::MAX, |e| e.saturating_sub(used)),
        run_evaluations: max_evaluations,
        run_generations: max_generations,
    };
    let check_budget = |used: usize| match max_evaluations {
        Some(allowed) if used > allowed => Err(MooError::BudgetExceeded { allowed, used }),
        _ => Ok(()),
    };

    optimizer.init(problem, rng, &budget(0))?;
    check_budget(optimizer.evaluations())?;
    let mut generation = 1;
    let stop_reason = loop {
        let population = optimizer.population();
        let progress = Progress {
            generation,
            evaluations: optimizer.evaluations(),
            feasible_count: population.feasible_count(),
            archive_len: optimizer.archive_len(),
            min_violation: population.min_violation(),
            elapsed: start.elapsed(),
        };
        if observer(&progress).is_break() {
            break StopReason::Observer;
        }
        if max_generations.is_some_and(|g| generation >= g) {
            break StopReason::Generations;
        }
        if max_evaluations.is_some_and(|e| progress.evaluations >= e) {
            break StopReason::Evaluations;
        }
        if max_wall_time.is_some_and(|t| progress.elapsed >= t) {
            break StopReason::WallTime;
        }
        let before = optimizer.evaluations();
        let outcome = optimizer.step(problem, rng, &budget(before))?;
        let after = optimizer.evaluations();
        check_budget(after)?;
        // A step that evaluates nothing would loop forever under an evaluation budget.
        if outcome == StepOutcome::Finished || after == before {
            break StopReason::Optimizer;
        }
        generation += 1;
    };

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
        stop_reason,
        population,
        front,
        evaluations: optimizer.evaluations(),
        generations: generation,
        elapsed: start.elapsed(),
    })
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
