//! An initial population "in the feasible region" (Step 2 of the paper's Section 5.2) by
//! rejection sampling: uniform points of the box are drawn and evaluated until the population
//! holds enough feasible ones or a sample bound is reached. Every sample is one evaluation of
//! the run's budget.
//!
//! Shared by every optimiser (it writes a [`Population`] and knows nothing of the algorithm).
//! When the bound is reached first, the population is completed with the least-violating
//! samples drawn (ties to the earlier sample), so the run starts from the best the bound
//! allowed instead of failing; [`FeasibleStart::feasible`] says how many rows are feasible.

use rand::Rng;

use crate::algorithm::seed_initial_population;
use crate::error::{MooError, Result};
use crate::evaluate::{EvaluationMode, evaluate_population};
use crate::population::Population;
use crate::problem::Problem;

/// What [`rejection_sample`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FeasibleStart {
    /// Samples drawn and evaluated (the caller's positions included): the evaluations used.
    pub samples: usize,
    /// Feasible rows of the population (equal to its length unless the bound was reached).
    pub feasible: usize,
}

/// Fills `population` (already resized to the wanted size `M`) with evaluated rows: first the
/// caller's `positions` (checked as [`seed_initial_population`] does; kept whether feasible or
/// not, since the caller placed them on purpose), then feasible uniform samples of the box, in
/// the order drawn, until the population is full or `max_samples` samples (the positions
/// included) have been evaluated. In the second case the remaining rows are the least-violating
/// infeasible samples.
///
/// Samples are drawn in batches of the number of rows still missing (so that no evaluation is
/// wasted once the population is full) and each batch is evaluated with `evaluation`; the
/// random stream is that of [`seed_initial_population`] drawing one row after the other, so
/// the result does not depend on the evaluation mode.
///
/// # Errors
/// [`MooError::InvalidParameter`] (`max_samples`) when `max_samples` is smaller than the
/// population (no room to fill it), the errors of [`seed_initial_population`] for bad
/// positions, and the problem's evaluation errors.
pub fn rejection_sample<P: Problem + ?Sized, R: Rng + ?Sized>(
    problem: &P,
    positions: &[Vec<f64>],
    max_samples: usize,
    evaluation: EvaluationMode,
    population: &mut Population,
    rng: &mut R,
) -> Result<FeasibleStart> {
    let size = population.len();
    if max_samples < size {
        return Err(MooError::InvalidParameter {
            name: "max_samples",
            reason: format!(
                "{max_samples} samples cannot fill an initial population of {size}; \
                 give at least {size}"
            ),
        });
    }
    // The caller's positions, evaluated as they are.
    let mut given = Population::for_problem(problem, positions.len().min(size));
    given.resize(positions.len().min(size));
    seed_initial_population(problem, positions, size, &mut given, rng)?;
    evaluate_population(problem, &mut given, 0, evaluation)?;
    let mut samples = given.len();
    let mut kept = given;
    // Infeasible samples, in draw order, for the fallback.
    let mut rejected = Population::for_problem(problem, 0);
    let mut batch = Population::for_problem(problem, size);
    while kept.len() < size && samples < max_samples {
        let wanted = (size - kept.len()).min(max_samples - samples);
        batch.resize(wanted);
        seed_initial_population(problem, &[], wanted, &mut batch, rng)?;
        evaluate_population(problem, &mut batch, 0, evaluation)?;
        samples += wanted;
        for i in 0..wanted {
            if batch.is_feasible(i) {
                kept.push_row_of(&batch, i);
            } else if rejected.len() < size {
                rejected.push_row_of(&batch, i);
            } else {
                // Keep only the `size` least-violating rejects: replace the worst if better.
                let worst = (0..rejected.len())
                    .max_by(|&a, &b| {
                        rejected
                            .violation(a)
                            .total_cmp(&rejected.violation(b))
                            .then(b.cmp(&a))
                    })
                    .unwrap_or(0);
                if batch.violation(i) < rejected.violation(worst) {
                    rejected.retain(|r| r != worst);
                    rejected.push_row_of(&batch, i);
                }
            }
        }
    }
    let feasible = kept.feasible_count();
    if kept.len() < size {
        let mut order: Vec<usize> = (0..rejected.len()).collect();
        // Stable, so ties keep draw order (`retain` and `push` keep rows in draw order).
        order.sort_by(|&a, &b| rejected.violation(a).total_cmp(&rejected.violation(b)));
        for &i in order.iter().take(size - kept.len()) {
            kept.push_row_of(&rejected, i);
        }
    }
    *population = kept;
    Ok(FeasibleStart { samples, feasible })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problems;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    fn sample(
        name: &str,
        size: usize,
        max_samples: usize,
        seed: u64,
    ) -> (Population, FeasibleStart) {
        let problem = problems::by_name(name).unwrap();
        let mut population = Population::for_problem(problem.as_ref(), size);
        population.resize(size);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let start = rejection_sample(
            problem.as_ref(),
            &[],
            max_samples,
            EvaluationMode::Serial,
            &mut population,
            &mut rng,
        )
        .unwrap();
        (population, start)
    }

    #[test]
    fn fills_the_population_with_feasible_samples_and_counts_every_sample() {
        let (population, start) = sample("bnh-paper", 100, 100_000, 3);
        assert_eq!(population.len(), 100);
        assert_eq!(start.feasible, 100);
        assert_eq!(population.feasible_count(), 100);
        // BNH in [-15, 30]^2: the feasible region is inside the disc of radius 5 around (5, 0),
        // at most 78.5 / 2025 = 3.9 % of the box, so 100 feasible samples need well over 1,000
        // draws (the expected count is about 2,600).
        assert!(start.samples > 1_000 && start.samples < 6_000, "{start:?}");
    }

    #[test]
    fn same_seed_same_bits_whatever_the_evaluation_mode() {
        let problem = problems::by_name("osy").unwrap();
        let run = |mode| {
            let mut population = Population::for_problem(problem.as_ref(), 30);
            population.resize(30);
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
            let start = rejection_sample(
                problem.as_ref(),
                &[],
                50_000,
                mode,
                &mut population,
                &mut rng,
            )
            .unwrap();
            (population, start)
        };
        assert_eq!(run(EvaluationMode::Serial), run(EvaluationMode::Parallel));
    }

    #[test]
    fn a_bound_too_small_falls_back_to_the_least_violating_samples() {
        let (population, start) = sample("bnh-paper", 50, 60, 1);
        assert_eq!(start.samples, 60);
        assert!(start.feasible < 50);
        assert_eq!(population.len(), 50);
        assert_eq!(population.feasible_count(), start.feasible);
        // The infeasible rows are sorted by violation and are the best of the rejects: with 60
        // samples and `feasible` accepted, 60 - 50 = 10 rejects were left out, each violating
        // at least as much as every infeasible row kept.
        let infeasible: Vec<f64> = (0..50)
            .filter(|&i| !population.is_feasible(i))
            .map(|i| population.violation(i))
            .collect();
        assert!(infeasible.windows(2).all(|w| w[0] <= w[1]));
    }

    #[test]
    fn a_bound_below_the_population_is_a_typed_error() {
        let problem = problems::by_name("bnh").unwrap();
        let mut population = Population::for_problem(problem.as_ref(), 10);
        population.resize(10);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let error = rejection_sample(
            problem.as_ref(),
            &[],
            9,
            EvaluationMode::Serial,
            &mut population,
            &mut rng,
        )
        .unwrap_err();
        assert!(matches!(
            error,
            MooError::InvalidParameter {
                name: "max_samples",
                ..
            }
        ));
    }

    #[test]
    fn caller_positions_come_first_and_count_as_samples() {
        let problem = problems::by_name("bnh").unwrap();
        let mut population = Population::for_problem(problem.as_ref(), 5);
        population.resize(5);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
        let positions = vec![vec![1.0, 1.0], vec![2.0, 2.0]];
        let start = rejection_sample(
            problem.as_ref(),
            &positions,
            1_000,
            EvaluationMode::Serial,
            &mut population,
            &mut rng,
        )
        .unwrap();
        assert_eq!(population.variables(0), &[1.0, 1.0]);
        assert_eq!(population.variables(1), &[2.0, 2.0]);
        assert_eq!(population.feasible_count(), 5);
        assert!(start.samples >= 5);
    }
}
