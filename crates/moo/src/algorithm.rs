//! The [`Optimizer`] trait: what the runner ([`crate::runner`]) needs from an algorithm.
//!
//! An optimiser is a state machine: [`Optimizer::init`] evaluates the initial population, each
//! [`Optimizer::step`] runs one generation (iteration), and accessors expose the state. The
//! runner owns the loop, termination and observers. The trait is generic over the problem and
//! the random number generator at the trait level, so that monomorphised calls are fast and
//! `dyn Optimizer<dyn Problem, R>` still works for choosing an algorithm at run time.
//!
//! **Evaluation budget.** Every algorithm counts evaluations the same way: one per call of the
//! problem's evaluation, the initial population included. `init` and `step` receive a
//! [`Budget`] whose `max_evaluations` they must not exceed; when it is smaller than a
//! generation, the optimiser evaluates a partial generation. The runner checks this and returns
//! [`crate::MooError::BudgetExceeded`] otherwise.

use rand::Rng;

use crate::error::{MooError, Result};
use crate::population::Population;
use crate::problem::Problem;

/// What one call of [`Optimizer::init`] or [`Optimizer::step`] may spend, and the run's
/// horizon (for algorithms with schedules over the run, such as BB-CMOPSO's `t / T_max`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Budget {
    /// Evaluations this call may use at most.
    pub max_evaluations: usize,
    /// The run's evaluation limit, if the termination sets one (the initial population
    /// included).
    pub run_evaluations: Option<usize>,
    /// The run's generation limit, if the termination sets one (the initial population is
    /// generation 1).
    pub run_generations: Option<usize>,
}

impl Budget {
    /// A budget with no run horizon.
    pub fn evaluations(max_evaluations: usize) -> Self {
        Self {
            max_evaluations,
            run_evaluations: None,
            run_generations: None,
        }
    }
}

/// What a step reports to the runner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum StepOutcome {
    /// The step ran (possibly a partial generation); the run may go on.
    Continue,
    /// The optimiser cannot make progress (no budget left, or converged); the run stops.
    Finished,
}

/// A population-based multi-objective optimiser driven step by step.
///
/// `P` is the problem type and `R` the random number generator; implementors usually implement
/// it for every `P: Problem + ?Sized` and `R: Rng + ?Sized`. All random draws happen in
/// `init` and `step` on the calling thread, so a run is a pure function of the seed.
pub trait Optimizer<P: Problem + ?Sized, R: Rng + ?Sized> {
    /// A short name for reports ("nsga2", "bb-cmopso").
    fn name(&self) -> &str;

    /// Validates the parameters against the problem, creates and evaluates the initial
    /// population (at most `budget.max_evaluations` evaluations) and resets the evaluation
    /// count. Calling it again restarts the optimiser.
    ///
    /// # Errors
    /// Invalid parameters, or evaluation errors.
    fn init(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> Result<()>;

    /// Runs one generation using at most `budget.max_evaluations` evaluations.
    ///
    /// # Errors
    /// Evaluation errors, or [`crate::MooError::NotInitialized`] before `init`.
    fn step(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> Result<StepOutcome>;

    /// The current population (for NSGA-II the parents of the next generation; for a swarm,
    /// the particles' current positions).
    fn population(&self) -> &Population;

    /// Evaluations used since `init`, the initial population included.
    fn evaluations(&self) -> usize;

    /// The feasible non-dominated solutions found: the optimiser's archive, or the feasible
    /// first front of its population for an algorithm without one. Empty when nothing
    /// feasible has been found.
    fn feasible_front(&self) -> Population;

    /// The size of the feasible non-dominated set, cheaply (reported to observers every
    /// generation; an algorithm may count here duplicate objective vectors that
    /// [`Optimizer::feasible_front`] removes).
    fn archive_len(&self) -> usize;
}

/// Writes the first individuals of an initial population: the caller's `positions` go into
/// rows `0..k` of `population` (already resized), and the remaining rows are drawn uniformly in
/// the box, row by row, dimension by dimension. Returns `k`, the number of positions used.
///
/// Shared by every optimiser that accepts a seeded start (the trajectory problem's feasible
/// initialiser, Section 5.2 Step 2 of the paper), so that they check and use positions the same
/// way.
///
/// # Errors
/// [`MooError::InvalidParameter`] when there are more positions than `capacity` (the
/// algorithm's population size) or a position is not finite or outside the box;
/// [`MooError::DimensionMismatch`] for a position of the wrong length.
pub fn seed_initial_population<P: Problem + ?Sized, R: Rng + ?Sized>(
    problem: &P,
    positions: &[Vec<f64>],
    capacity: usize,
    population: &mut Population,
    rng: &mut R,
) -> Result<usize> {
    let bounds = problem.bounds();
    let n = problem.num_variables();
    if positions.len() > capacity {
        return Err(MooError::InvalidParameter {
            name: "initial_positions",
            reason: format!(
                "{} positions for a population of {capacity}",
                positions.len()
            ),
        });
    }
    for (i, x) in positions.iter().enumerate() {
        if x.len() != n {
            return Err(MooError::DimensionMismatch {
                what: "initial position",
                expected: n,
                actual: x.len(),
            });
        }
        if !bounds.contains(x) {
            return Err(MooError::InvalidParameter {
                name: "initial_positions",
                reason: format!("position {i} is not finite or lies outside the box"),
            });
        }
    }
    let size = population.len();
    let given = positions.len().min(size);
    for (i, x) in positions.iter().take(given).enumerate() {
        population.variables_mut(i).copy_from_slice(x);
    }
    for i in given..size {
        for (value, (&low, &high)) in population
            .variables_mut(i)
            .iter_mut()
            .zip(bounds.lower().iter().zip(bounds.upper()))
        {
            let u: f64 = rng.random();
            *value = (low + (high - low) * u).clamp(low, high);
        }
    }
    Ok(given)
}
