//! Cross-crate: on skyfront-trajectory's problem (the paper's scenario, seeded with its
//! feasible initialiser), driving NSGA-II and BB-CMOPSO by ask/tell with a parallel evaluation
//! outside the optimiser, or stopping, checkpointing and resuming them, gives the bit-identical
//! result of an uninterrupted `run`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront::moo::bbcmopso::{BbCmopso, BbCmopsoParams};
use skyfront::moo::{
    AskTell, Checkpointable, Nsga2, Nsga2Params, Optimizer, Problem, Run, RunResult, RunStatus,
    Termination, evaluate_checked, run,
};
use skyfront::trajectory::init::{InitialiserParams, initial_population};
use skyfront::trajectory::{Scenario, TrajectoryProblem};

type Rng = Xoshiro256PlusPlus;

const SIZE: usize = 30;
const SEED: u64 = 11;

fn problem() -> TrajectoryProblem {
    TrajectoryProblem::new(Scenario::paper()).unwrap()
}

fn feasible_start(problem: &TrajectoryProblem) -> Vec<Vec<f64>> {
    let mut rng = Rng::seed_from_u64(5);
    initial_population(problem, SIZE, &InitialiserParams::default(), &mut rng)
        .unwrap()
        .positions
}

fn nsga2(problem: &TrajectoryProblem) -> Nsga2 {
    let mut optimizer = Nsga2::new(Nsga2Params {
        population_size: SIZE,
        ..Nsga2Params::default()
    })
    .unwrap();
    optimizer.initial_positions = feasible_start(problem);
    optimizer
}

fn bbcmopso(problem: &TrajectoryProblem) -> BbCmopso {
    let mut optimizer = BbCmopso::new(BbCmopsoParams {
        swarm_size: SIZE,
        feasible_capacity: SIZE,
        infeasible_capacity: SIZE,
        ..BbCmopsoParams::default()
    })
    .unwrap();
    optimizer.initial_positions = feasible_start(problem);
    optimizer
}

fn termination() -> Termination {
    Termination::Iterations(8)
}

fn uninterrupted<O: Optimizer<TrajectoryProblem, Rng>>(
    mut optimizer: O,
    problem: &TrajectoryProblem,
) -> RunResult {
    let mut rng = Rng::seed_from_u64(SEED);
    run(&mut optimizer, problem, &mut rng, &termination()).unwrap()
}

/// Ask/tell, each batch evaluated with rayon outside the optimiser.
fn by_ask_tell<O: AskTell<TrajectoryProblem, Rng>>(
    optimizer: O,
    problem: &TrajectoryProblem,
) -> RunResult {
    use rayon::prelude::*;
    let (m, nc) = (problem.num_objectives(), problem.num_constraints());
    let mut run = Run::new(optimizer, Rng::seed_from_u64(SEED), termination()).unwrap();
    while let Some(batch) = run.ask(problem).unwrap() {
        let values: Vec<(Vec<f64>, Vec<f64>)> = batch
            .as_flat()
            .par_chunks(batch.num_variables())
            .map(|x| {
                let (mut f, mut g) = (vec![0.0; m], vec![0.0; nc]);
                evaluate_checked(problem, x, &mut f, &mut g).unwrap();
                (f, g)
            })
            .collect();
        let f: Vec<f64> = values.iter().flat_map(|v| v.0.iter().copied()).collect();
        let g: Vec<f64> = values.iter().flat_map(|v| v.1.iter().copied()).collect();
        run.tell(problem, &f, &g).unwrap();
    }
    run.result(problem).unwrap()
}

fn resumed_after<O>(optimizer: O, problem: &TrajectoryProblem, k: usize) -> RunResult
where
    O: AskTell<TrajectoryProblem, Rng> + Checkpointable,
{
    let mut first = Run::new(optimizer, Rng::seed_from_u64(SEED), termination()).unwrap();
    for _ in 0..k {
        first.step(problem).unwrap();
    }
    first.ask(problem).unwrap(); // checkpointed with the batch out
    let bytes = first.checkpoint().unwrap();
    drop(first);
    let mut second = Run::<O, Rng>::resume(&bytes, problem).unwrap();
    second.solve(problem, &mut ()).unwrap()
}

fn assert_same(a: &RunResult, b: &RunResult) {
    assert_eq!(a.status, RunStatus::Feasible);
    assert_eq!(a.front, b.front);
    assert_eq!(a.population, b.population);
    assert_eq!(
        (a.evaluations, a.generations),
        (b.evaluations, b.generations)
    );
}

#[test]
fn nsga2_by_ask_tell_and_resumed_equals_run_on_the_trajectory_problem() {
    let problem = problem();
    let whole = uninterrupted(nsga2(&problem), &problem);
    assert_eq!(whole.evaluations, 9 * SIZE);
    assert_same(&by_ask_tell(nsga2(&problem), &problem), &whole);
    assert_same(&resumed_after(nsga2(&problem), &problem, 4), &whole);
}

#[test]
fn bbcmopso_by_ask_tell_and_resumed_equals_run_on_the_trajectory_problem() {
    let problem = problem();
    let whole = uninterrupted(bbcmopso(&problem), &problem);
    assert_same(&by_ask_tell(bbcmopso(&problem), &problem), &whole);
    assert_same(&resumed_after(bbcmopso(&problem), &problem, 4), &whole);
}

/// What `skyfront plan` needs for its convergence history, as an observer: the counters of
/// every generation and a copy of the feasible front only at the generations it keeps (here
/// every third), generic over the optimiser as the plan is.
struct History {
    progress: Vec<skyfront::moo::Progress>,
    fronts: Vec<(usize, skyfront::moo::Population)>,
}

impl<O> skyfront::moo::Observer<O, Rng> for History
where
    O: Optimizer<TrajectoryProblem, Rng>,
{
    fn observe(
        &mut self,
        run: &skyfront::moo::RunView<'_, O, Rng>,
    ) -> skyfront::moo::Result<std::ops::ControlFlow<()>> {
        let progress = *run.progress();
        if progress.generation.is_multiple_of(3) || run.is_last() {
            self.fronts
                .push((progress.generation, run.optimizer().feasible_front()));
        }
        self.progress.push(progress);
        Ok(std::ops::ControlFlow::Continue(()))
    }
}

#[test]
fn a_history_observer_with_checkpoints_as_the_plan_would_use_them() {
    let problem = problem();
    let dir = std::env::temp_dir().join(format!("skyfront-history-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plan.checkpoint");
    let mut history = History {
        progress: Vec::new(),
        fronts: Vec::new(),
    };
    let mut checkpoints = skyfront::moo::CheckpointEvery::new(&path, 4).unwrap();
    let mut run = Run::new(bbcmopso(&problem), Rng::seed_from_u64(SEED), termination()).unwrap();
    let result = run
        .solve(&problem, &mut (&mut history, &mut checkpoints))
        .unwrap();
    assert_same(&result, &uninterrupted(bbcmopso(&problem), &problem));
    assert_eq!(history.progress.len(), 9);
    let kept: Vec<usize> = history.fronts.iter().map(|f| f.0).collect();
    assert_eq!(kept, [3, 6, 9]);
    assert_eq!(history.fronts[2].1, result.front);
    // Iterations 4 and 8 (the last).
    assert_eq!(checkpoints.written(), 2);
    let resumed = Run::<BbCmopso, Rng>::load(&path, &problem).unwrap();
    assert_eq!(resumed.generation(), 9);
    std::fs::remove_dir_all(&dir).unwrap();
}
