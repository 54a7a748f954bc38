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
//!
//! **Ask and tell.** An optimiser that also implements [`AskTell`] can be driven by a caller
//! that evaluates candidates itself (on a cluster, in another process or language):
//! [`AskTell::ask_initial`] and [`AskTell::ask`] draw the next batch of decision vectors
//! ([`Optimizer::pending_batch`]), and [`AskTell::tell`] takes their objective and constraint
//! values. `init` and `step` are the same two halves with the crate's own evaluation in
//! between, so that driving an optimiser by ask/tell gives the bit-identical run.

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

    /// The feasible non-dominated solutions found, the optimiser's front: a set it keeps
    /// (BB-CMOPSO: its feasible reserve set), or the feasible first front of its population for
    /// an algorithm without one. Empty when nothing feasible has been found.
    fn feasible_front(&self) -> Population;

    /// The size of the feasible non-dominated set, cheaply (reported to observers every
    /// generation; an algorithm may count here duplicate objective vectors that
    /// [`Optimizer::feasible_front`] removes).
    fn front_len(&self) -> usize;

    /// The batch of candidates drawn by [`AskTell::ask_initial`] or [`AskTell::ask`] and not
    /// yet told, if any. [`Optimizer::step`] evaluates a pending batch instead of drawing a
    /// new one, so that a run checkpointed between ask and tell resumes exactly. Optimisers
    /// without ask/tell keep the default: never a pending batch.
    fn pending_batch(&self) -> Option<Batch<'_>> {
        None
    }
}

/// Decision vectors of a batch of candidates, row after row, as asked by [`AskTell`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Batch<'a> {
    variables: &'a [f64],
    num_variables: usize,
}

impl<'a> Batch<'a> {
    /// The first `rows` decision vectors of `population` from row `start`.
    pub(crate) fn of(population: &'a Population, start: usize) -> Self {
        let n = population.num_variables();
        Self {
            variables: &population.all_variables()[start * n..],
            num_variables: n,
        }
    }

    /// Number of candidates.
    pub fn len(&self) -> usize {
        self.variables
            .len()
            .checked_div(self.num_variables)
            .unwrap_or(0)
    }

    /// Whether the batch has no candidate.
    pub fn is_empty(&self) -> bool {
        self.variables.is_empty()
    }

    /// Number of decision variables of each candidate.
    pub fn num_variables(&self) -> usize {
        self.num_variables
    }

    /// The decision vector of candidate `i`, if there is one.
    pub fn get(&self, i: usize) -> Option<&'a [f64]> {
        let n = self.num_variables;
        self.variables.get(i * n..(i + 1) * n)
    }

    /// The candidates' decision vectors in order.
    pub fn iter(&self) -> std::slice::ChunksExact<'a, f64> {
        self.variables.chunks_exact(self.num_variables.max(1))
    }

    /// All decision vectors, row after row (`len * num_variables` values; with rayon,
    /// `as_flat().par_chunks(num_variables())` evaluates them in parallel).
    pub fn as_flat(&self) -> &'a [f64] {
        self.variables
    }
}

/// An optimiser that a caller can drive by evaluating its candidates itself (the ask/tell
/// pattern of pymoo, Optuna and Nevergrad).
///
/// A generation is `ask` (draws the batch; every random draw happens here), the caller's
/// evaluation, then `tell` (takes the values, updates the population and reserve sets; no random
/// draw). Asking again before telling returns the same pending batch and draws nothing. The
/// evaluation budget is counted as in [`Optimizer`]: one evaluation per candidate told.
/// [`crate::Run`] adds termination, counters and checkpoints on top.
pub trait AskTell<P: Problem + ?Sized, R: Rng + ?Sized>: Optimizer<P, R> {
    /// (Re)starts the optimiser and draws the initial population (at most
    /// `budget.max_evaluations` candidates; `budget` also fixes schedules over the run).
    /// Returns the number of candidates, readable with [`Optimizer::pending_batch`].
    ///
    /// # Errors
    /// Invalid parameters or initial positions.
    fn ask_initial(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> Result<usize>;

    /// Draws the next generation's candidates (at most `budget.max_evaluations`), or returns
    /// the pending batch's size if one is pending. `Ok(0)`: the optimiser cannot go on.
    ///
    /// # Errors
    /// [`MooError::NotInitialized`] before the initial population is told;
    /// [`MooError::ProblemMismatch`] for a problem of another shape.
    fn ask(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> Result<usize>;

    /// Takes the values of the pending batch: `objectives` holds `len * num_objectives`
    /// values and `constraints` `len * num_constraints` (inequalities then equalities), both
    /// row after row in the order asked. Total violations are computed here.
    ///
    /// # Errors
    /// [`MooError::NothingAsked`] with no pending batch; [`MooError::DimensionMismatch`] for
    /// a buffer of the wrong length; [`MooError::NonFiniteTold`] for a NaN or infinite value;
    /// [`MooError::ProblemMismatch`] for a problem of another shape. On error the optimiser
    /// is unchanged and the batch is still pending.
    fn tell(&mut self, problem: &P, objectives: &[f64], constraints: &[f64]) -> Result<()>;
}

/// Checks told values for rows `start..` of `batch` and writes them with their total
/// violations. Nothing is written unless every check passes.
pub(crate) fn store_told<P: Problem + ?Sized>(
    problem: &P,
    batch: &mut Population,
    start: usize,
    objectives: &[f64],
    constraints: &[f64],
) -> Result<()> {
    let rows = batch.len().saturating_sub(start);
    let (m, nc) = (problem.num_objectives(), problem.num_constraints());
    if (batch.num_objectives(), batch.num_constraints()) != (m, nc) {
        return Err(MooError::ProblemMismatch {
            reason: format!(
                "the batch has {} objectives and {} constraints, the problem {m} and {nc}",
                batch.num_objectives(),
                batch.num_constraints()
            ),
        });
    }
    for (what, value_kind, width, values) in [
        ("told objectives", "objective", m, objectives),
        ("told constraints", "constraint", nc, constraints),
    ] {
        if values.len() != rows * width {
            return Err(MooError::DimensionMismatch {
                what,
                expected: rows * width,
                actual: values.len(),
            });
        }
        if let Some((flat, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(MooError::NonFiniteTold {
                what: value_kind,
                row: flat / width,
                index: flat % width,
                value,
            });
        }
    }
    let num_inequality = problem.num_inequality_constraints();
    let delta = problem.equality_tolerance();
    let (_, all_objectives, all_constraints, violations, _) = batch.rows_mut(start);
    all_objectives.copy_from_slice(objectives);
    all_constraints.copy_from_slice(constraints);
    for (i, violation) in violations.iter_mut().enumerate() {
        let g = &constraints[i * nc..(i + 1) * nc];
        *violation = crate::problem::total_violation(g, num_inequality, delta);
    }
    Ok(())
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
