//! Cross-crate: skyfront-moo's optimisers solve skyfront-trajectory's problem unchanged, and
//! the decision-making tools pick from the resulting front.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront::moo::{Nsga2, Nsga2Params, Problem, RunStatus, Termination, run};
use skyfront::trajectory::decision::{knee_point, weighted_choice};
use skyfront::trajectory::{Scenario, TrajectoryProblem};

#[test]
fn nsga2_finds_feasible_trajectories_on_the_paper_scenario() {
    let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
    let mut optimizer = Nsga2::new(Nsga2Params {
        population_size: 100,
        ..Nsga2Params::default()
    })
    .unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let result = run(
        &mut optimizer,
        &problem,
        &mut rng,
        &Termination::Generations(200),
    )
    .unwrap();
    assert_eq!(
        result.status,
        RunStatus::Feasible,
        "no feasible trajectory found"
    );
    let front: Vec<Vec<f64>> = (0..result.front.len())
        .map(|i| result.front.objectives(i).to_vec())
        .collect();
    for i in 0..result.front.len() {
        let report = problem
            .evaluate_decision(result.front.variables(i))
            .unwrap();
        assert!(report.feasible);
        assert_eq!(report.objectives, front[i]);
        assert_eq!(front[i].len(), problem.num_objectives());
    }
    let choice = weighted_choice(&front, &[0.5, 0.1, 0.1, 0.1, 0.1, 0.1]).unwrap();
    assert!(choice.index < front.len() && (0.0..=1.0).contains(&choice.fitness));
    assert!(knee_point(&front).unwrap() < front.len());
}
