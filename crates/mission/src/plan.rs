//! [`plan`]: the whole `skyfront plan` pipeline as one call.

use std::ops::ControlFlow;
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::bbcmopso::{BbCmopso, BbCmopsoParams};
use skyfront_moo::{
    AlgorithmKind, Budget, Evaluation, Nsga2, Nsga2Params, Optimizer, Population, Problem,
    Progress, RunResult, RunStatus, StepOutcome, Termination, run_with_observer,
};
use skyfront_trajectory::init::{InitialiserParams, initial_population};
use skyfront_trajectory::{Scenario, TrajectoryProblem};

use crate::build;
use crate::config::PlanConfig;
use crate::error::{MissionError, Result};
use crate::result::{PlanResult, RunSettings};

/// At most this many archives of the history get their (exact) hypervolume computed.
pub const HYPERVOLUME_CHECKPOINTS: usize = 200;

/// An optimiser that records its feasible archive after `init` and every `step`, for the
/// convergence history (the runner's observer sees only counts).
#[derive(Debug)]
struct Recording<O> {
    inner: O,
    archives: Vec<Population>,
}

impl<O> Recording<O> {
    fn record<P: Problem + ?Sized, R: Rng + ?Sized>(&mut self)
    where
        O: Optimizer<P, R>,
    {
        self.archives.push(self.inner.feasible_front());
    }
}

impl<P, R, O> Optimizer<P, R> for Recording<O>
where
    P: Problem + ?Sized,
    R: Rng + ?Sized,
    O: Optimizer<P, R>,
{
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn init(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> skyfront_moo::Result<()> {
        self.inner.init(problem, rng, budget)?;
        self.archives.clear();
        self.record::<P, R>();
        Ok(())
    }
    fn step(
        &mut self,
        problem: &P,
        rng: &mut R,
        budget: &Budget,
    ) -> skyfront_moo::Result<StepOutcome> {
        let outcome = self.inner.step(problem, rng, budget)?;
        self.record::<P, R>();
        Ok(outcome)
    }
    fn population(&self) -> &Population {
        self.inner.population()
    }
    fn evaluations(&self) -> usize {
        self.inner.evaluations()
    }
    fn feasible_front(&self) -> Population {
        self.inner.feasible_front()
    }
    fn archive_len(&self) -> usize {
        self.inner.archive_len()
    }
}

/// A finished optimisation.
struct Solved {
    result: RunResult,
    archives: Vec<Population>,
    progress: Vec<Progress>,
}

/// The initial population of either optimiser. The paper starts its particles in the feasible
/// region (Section 5.2, Step 2): skyfront-trajectory's feasible-biased initialiser, drawn from
/// the run's generator, so that the same seed gives the same start.
fn feasible_start(
    problem: &TrajectoryProblem,
    count: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> Result<Vec<Vec<f64>>> {
    Ok(initial_population(problem, count, &InitialiserParams::default(), rng)?.positions)
}

fn solve<O, F>(
    optimizer: O,
    problem: &TrajectoryProblem,
    rng: &mut Xoshiro256PlusPlus,
    iterations: usize,
    observer: &mut F,
) -> Result<Solved>
where
    O: Optimizer<TrajectoryProblem, Xoshiro256PlusPlus>,
    F: FnMut(&Progress) -> ControlFlow<()>,
{
    let mut recording = Recording {
        inner: optimizer,
        archives: Vec::new(),
    };
    let mut progress = Vec::new();
    let result = run_with_observer(
        &mut recording,
        problem,
        rng,
        &Termination::Generations(iterations + 1),
        |p| {
            progress.push(*p);
            observer(p)
        },
    )?;
    Ok(Solved {
        result,
        archives: recording.archives,
        progress,
    })
}

/// Plans `scenario`: runs the optimiser of `config` from the feasible start, sorts the feasible
/// Pareto front, applies the decision rules ([`PlanConfig::rules_for`]), and computes the
/// altitude profiles of the chosen trajectories and the hypervolume history.
///
/// `observer` sees the runner's [`Progress`] after the initial population (generation 1) and
/// after every iteration; returning `ControlFlow::Break(())` stops the run early (the result
/// then holds what was found so far). Use `|_| ControlFlow::Continue(())` for none. It runs
/// inside the plan's thread pool, hence `Send`.
///
/// The same scenario, settings and seed give the same result, bit for bit, at any thread
/// count (all random draws happen on the calling thread; evaluation is pure).
///
/// # Errors
/// [`MissionError::InvalidConfig`] (from [`PlanConfig::validate`]);
/// [`MissionError::Trajectory`] for an invalid scenario or `[plan]` table;
/// [`MissionError::NoFeasibleTrajectory`] when the run finds none; the optimiser's errors.
pub fn plan<F>(scenario: &Scenario, config: &PlanConfig, mut observer: F) -> Result<PlanResult>
where
    F: FnMut(&Progress) -> ControlFlow<()> + Send,
{
    config.validate()?;
    let rules = config.rules_for(scenario);
    let problem = TrajectoryProblem::new(scenario.clone())?;
    let threads = config.resolved_threads();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| MissionError::ThreadPool {
            threads,
            message: e.to_string(),
        })?;
    let started = Instant::now();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(config.seed);
    let population = config.population;
    let solved = pool.install(|| match config.algorithm {
        AlgorithmKind::BbCmopso => {
            let params = BbCmopsoParams {
                swarm_size: population,
                feasible_capacity: population,
                infeasible_capacity: population,
                evaluation: Evaluation::Parallel,
                ..BbCmopsoParams::default()
            };
            let mut optimizer = BbCmopso::new(params)?;
            optimizer.initial_positions = feasible_start(&problem, population, &mut rng)?;
            solve(
                optimizer,
                &problem,
                &mut rng,
                config.iterations,
                &mut observer,
            )
        }
        AlgorithmKind::Nsga2 => {
            let params = Nsga2Params {
                population_size: population,
                evaluation: Evaluation::Parallel,
                ..Nsga2Params::default()
            };
            let mut optimizer = Nsga2::new(params)?;
            optimizer.initial_positions = feasible_start(&problem, population, &mut rng)?;
            solve(
                optimizer,
                &problem,
                &mut rng,
                config.iterations,
                &mut observer,
            )
        }
    })?;
    let optimisation_time = started.elapsed();
    if solved.result.status != RunStatus::Feasible {
        return Err(MissionError::NoFeasibleTrajectory {
            algorithm: config.algorithm,
            iterations: config.iterations,
        });
    }
    let front = build::pareto_trajectories(&problem, &solved.result.front)?;
    let hypervolumes = pool.install(|| {
        build::hypervolume_history(
            &solved.archives,
            &solved.result.front,
            HYPERVOLUME_CHECKPOINTS,
        )
    })?;
    let convergence = build::convergence(&solved.progress, &hypervolumes);
    let settings = RunSettings {
        algorithm: config.algorithm,
        population,
        iterations: config.iterations,
        seed: config.seed,
        archive_capacity: population,
        evaluations: solved.result.evaluations as u64,
    };
    let mut result = build::result(&problem, settings, front, rules, convergence)?;
    result.threads = threads;
    result.optimisation_time = optimisation_time;
    Ok(result)
}
