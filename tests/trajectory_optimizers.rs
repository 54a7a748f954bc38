//! Cross-crate: skyfront-moo's optimisers (NSGA-II and BB-CMOPSO) solve skyfront-trajectory's
//! problem unchanged, seeded with its feasible initialiser through `initial_positions`, every
//! returned front member is feasible by the full per-constraint report, and the
//! decision-making tools pick from the resulting front.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront::moo::bbcmopso::{BbCmopso, BbCmopsoParams, Kernels};
use skyfront::moo::{Nsga2, Nsga2Params, Optimizer, Problem, RunStatus, Termination, run};
use skyfront::trajectory::decision::{knee_point, weighted_choice};
use skyfront::trajectory::init::{InitialiserParams, initial_population};
use skyfront::trajectory::{Scenario, TrajectoryProblem};

/// `count` feasible initial positions from the trajectory crate's initialiser.
fn feasible_start(problem: &TrajectoryProblem, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let initial =
        initial_population(problem, count, &InitialiserParams::default(), &mut rng).unwrap();
    assert!(
        !initial.fell_back(),
        "the initialiser found only {} feasible of {count}",
        initial.feasible_count()
    );
    initial.positions
}

/// Runs `optimizer` and checks every front member against the full report.
fn solve_and_check<O>(optimizer: &mut O, problem: &TrajectoryProblem, generations: usize)
where
    O: Optimizer<TrajectoryProblem, Xoshiro256PlusPlus>,
{
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let result = run(
        optimizer,
        problem,
        &mut rng,
        &Termination::Generations(generations),
    )
    .unwrap();
    assert_eq!(
        result.status,
        RunStatus::Feasible,
        "no feasible trajectory found"
    );
    assert!(!result.front.is_empty());
    let front: Vec<Vec<f64>> = (0..result.front.len())
        .map(|i| result.front.objectives(i).to_vec())
        .collect();
    for (i, objectives) in front.iter().enumerate() {
        let evaluation = problem
            .evaluate_decision(result.front.variables(i))
            .unwrap();
        let violated: Vec<_> = evaluation.constraints.violated().collect();
        assert!(
            violated.is_empty(),
            "front member {i} violates {violated:?}"
        );
        assert!(evaluation.feasible);
        assert_eq!(&evaluation.objectives, objectives);
        assert_eq!(objectives.len(), problem.num_objectives());
    }
    let choice = weighted_choice(&front, &[0.5, 0.1, 0.1, 0.1, 0.1, 0.1]).unwrap();
    assert!(choice.index < front.len() && (0.0..=1.0).contains(&choice.fitness));
    assert!(knee_point(&front).unwrap() < front.len());
}

#[test]
fn nsga2_from_the_feasible_initialiser_keeps_a_feasible_front() {
    let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
    let mut optimizer = Nsga2::new(Nsga2Params {
        population_size: 60,
        ..Nsga2Params::default()
    })
    .unwrap();
    optimizer.initial_positions = feasible_start(&problem, 60, 1);
    solve_and_check(&mut optimizer, &problem, 40);
}

#[test]
fn bbcmopso_from_the_feasible_initialiser_keeps_a_feasible_front() {
    let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
    let mut optimizer = BbCmopso::new(BbCmopsoParams {
        swarm_size: 60,
        feasible_capacity: 60,
        infeasible_capacity: 60,
        ..BbCmopsoParams::default()
    })
    .unwrap();
    optimizer.initial_positions = feasible_start(&problem, 60, 2);
    solve_and_check(&mut optimizer, &problem, 40);
}

#[test]
fn nsga2_from_a_uniform_start_finds_feasible_trajectories() {
    // Without the initialiser: NSGA-II has to find the feasible region itself.
    let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
    let mut optimizer = Nsga2::new(Nsga2Params {
        population_size: 100,
        ..Nsga2Params::default()
    })
    .unwrap();
    solve_and_check(&mut optimizer, &problem, 200);
}

/// The plan's optimisation (six objectives, the feasible start, reserves as large as the swarm)
/// at a small budget with both BB-CMOPSO kernels: the same front, reserve sets, personal bests
/// and generator state, bit for bit (the cone index past 128 members is compared on DTLZ2 with
/// six objectives in skyfront-moo's own tests; a plan reaches that size only after many
/// iterations).
#[test]
fn bbcmopso_kernels_give_the_same_plan() {
    let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
    let start = feasible_start(&problem, 60, 5);
    let bits = |p: &skyfront::moo::Population| -> Vec<u64> {
        p.all_variables()
            .iter()
            .chain(p.all_objectives())
            .chain(p.all_constraints())
            .map(|x| x.to_bits())
            .collect()
    };
    let mut outputs = Vec::new();
    for kernels in [Kernels::Fast, Kernels::Reference] {
        let mut optimizer = BbCmopso::new(BbCmopsoParams {
            swarm_size: 60,
            feasible_capacity: 60,
            infeasible_capacity: 60,
            kernels,
            ..BbCmopsoParams::default()
        })
        .unwrap();
        optimizer.initial_positions = start.clone();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let result = run(
            &mut optimizer,
            &problem,
            &mut rng,
            &Termination::Generations(8),
        )
        .unwrap();
        let feasible = optimizer.feasible_reserve().unwrap();
        assert!(!feasible.is_empty());
        outputs.push((
            bits(&result.front),
            bits(feasible),
            bits(optimizer.infeasible_reserve().unwrap()),
            bits(optimizer.personal_bests().unwrap()),
            rng,
        ));
    }
    assert!(outputs[0] == outputs[1], "the kernels differ on the plan");
}
