//! The job of `skyfront plan` through the library API: the paper's scenario (Section 6),
//! BB-CMOPSO from a feasible initial swarm, and the decision-makers' choices of Figures 7 and 8.
//!
//! `cargo run --release --example paper_scenario [ITERATIONS]` (default 200, as `skyfront plan`).
#![allow(clippy::print_stdout)]

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront::moo::bbcmopso::{BbCmopso, BbCmopsoParams};
use skyfront::moo::{Evaluation, RunStatus, Termination, run_with_observer};
use skyfront::trajectory::decision::{ObjectiveBound, constrained_choice, weighted_choice};
use skyfront::trajectory::init::{InitialiserParams, initial_population};
use skyfront::trajectory::{Scenario, TrajectoryProblem};

fn main() -> anyhow::Result<()> {
    let iterations: usize = match std::env::args().nth(1) {
        Some(text) => text.parse()?,
        None => 200,
    };
    // The paper's scenario: 100 x 100 x 7 km, Table 2's UAV, Table 3's threats, N = 15 nodes.
    let problem = TrajectoryProblem::new(Scenario::paper())?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);

    // M = 500 particles and reserve sets of 500 (Section 6), starting in the feasible region.
    let swarm = 500;
    let mut optimizer = BbCmopso::new(BbCmopsoParams {
        swarm_size: swarm,
        feasible_capacity: swarm,
        infeasible_capacity: swarm,
        evaluation: Evaluation::Parallel,
        ..BbCmopsoParams::default()
    })?;
    optimizer.initial_positions =
        initial_population(&problem, swarm, &InitialiserParams::default(), &mut rng)?.positions;

    // The runner counts the initial swarm as generation 1.
    let result = run_with_observer(
        &mut optimizer,
        &problem,
        &mut rng,
        &Termination::Generations(iterations + 1),
        |progress| {
            if progress.generation % 50 == 1 {
                println!(
                    "iteration {:>4}: {} evaluations, feasible archive {}",
                    progress.generation - 1,
                    progress.evaluations,
                    progress.archive_len
                );
            }
            std::ops::ControlFlow::Continue(())
        },
    )?;
    anyhow::ensure!(
        result.status == RunStatus::Feasible,
        "no feasible trajectory found"
    );

    // The six objectives E f1, sigma f1, E f2, sigma f2, E f3, sigma f3 of every Pareto member.
    let front: Vec<[f64; 6]> = result
        .front
        .iter()
        .map(|member| {
            Ok(problem
                .evaluate_decision(member.variables)?
                .moments
                .e_sigma())
        })
        .collect::<anyhow::Result<_>>()?;
    println!(
        "{} Pareto trajectories after {} evaluations in {:.2} s",
        front.len(),
        result.evaluations,
        result.elapsed.as_secs_f64()
    );

    // Figure 7: normalised weighted sums.
    for (label, weights) in [
        ("7a", [0.5, 0.1, 0.1, 0.1, 0.1, 0.1]),
        ("7b", [0.1, 0.1, 0.5, 0.1, 0.1, 0.1]),
        ("7c", [0.1, 0.1, 0.1, 0.1, 0.5, 0.1]),
    ] {
        let choice = weighted_choice(&front, &weights)?;
        println!(
            "{label}: trajectory {} (normalised fitness {:.3}): {:?}",
            choice.index, choice.fitness, front[choice.index]
        );
    }
    // Figure 8: one objective minimised under bounds on two others (E f1 = 0, E f2 = 2,
    // E f3 = 4 in the E-sigma order).
    let bound = |objective, maximum| ObjectiveBound { objective, maximum };
    for (label, minimise, bounds) in [
        ("8a", 4, [bound(0, 1000.0), bound(2, 500.0)]),
        ("8b", 0, [bound(4, 900.0), bound(2, 500.0)]),
        ("8c", 2, [bound(0, 970.0), bound(4, 1000.0)]),
    ] {
        match constrained_choice(&front, minimise, &bounds)? {
            Some(index) => println!("{label}: trajectory {index}: {:?}", front[index]),
            None => println!("{label}: no trajectory within the bounds"),
        }
    }
    Ok(())
}
