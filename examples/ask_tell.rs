//! Ask/tell: the optimiser proposes, the caller evaluates. The pattern for problems whose
//! evaluation lives outside the process (a flight simulator, a CFD model, a batch scheduler):
//! `Run::ask` gives the next batch of decision vectors (the whole generation or swarm), the
//! caller evaluates them however it likes (here in parallel with rayon, outside the
//! optimiser), and `Run::tell` hands the values back in the order asked. Every random draw
//! happens inside `ask`, so the run is the bit-identical run of `skyfront_moo::run` with the
//! same seed, whatever the evaluation does in between.
//!
//! The run also checkpoints itself every 10 iterations (atomically: a crash or `kill -9` during
//! a write leaves the previous checkpoint intact); run the example again with
//! `--resume` after interrupting it and it goes on from the last checkpoint.
//!
//! `cargo run --release --example ask_tell [-- --resume]`
#![allow(clippy::print_stdout)]

use anyhow::Context;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use skyfront::moo::bbcmopso::{BbCmopso, BbCmopsoParams};
use skyfront::moo::{Problem, Run, RunStatus, Termination, evaluate_checked};
use skyfront::trajectory::init::{InitialiserParams, initial_population};
use skyfront::trajectory::{Scenario, TrajectoryProblem};

type Rng = Xoshiro256PlusPlus;

/// Evaluates one batch in parallel: one (objectives, constraints) pair per candidate, collected
/// in the order asked (rayon's `collect` keeps the order), then flattened for `tell`.
fn evaluate_in_parallel<P: Problem>(
    problem: &P,
    candidates: &[f64],
    num_variables: usize,
) -> anyhow::Result<(Vec<f64>, Vec<f64>)> {
    let (m, nc) = (problem.num_objectives(), problem.num_constraints());
    let values = candidates
        .par_chunks(num_variables)
        .map(|x| {
            let (mut f, mut g) = (vec![0.0; m], vec![0.0; nc]);
            evaluate_checked(problem, x, &mut f, &mut g).map(|()| (f, g))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let objectives = values.iter().flat_map(|(f, _)| f.iter().copied()).collect();
    let constraints = values.iter().flat_map(|(_, g)| g.iter().copied()).collect();
    Ok((objectives, constraints))
}

fn main() -> anyhow::Result<()> {
    let resume = std::env::args().any(|a| a == "--resume");
    let checkpoint = std::env::temp_dir().join("skyfront-ask-tell.checkpoint");
    let problem = TrajectoryProblem::new(Scenario::paper())?;

    let mut run = if resume {
        let run = Run::<BbCmopso, Rng>::load(&checkpoint, &problem)
            .with_context(|| format!("resuming from {}", checkpoint.display()))?;
        println!("resumed at generation {}", run.generation());
        run
    } else {
        let mut rng = Rng::seed_from_u64(1);
        let particles = 100;
        let mut optimizer = BbCmopso::new(BbCmopsoParams {
            swarm_size: particles,
            feasible_capacity: particles,
            infeasible_capacity: particles,
            ..BbCmopsoParams::default()
        })?;
        // The paper starts its particles in the feasible region (Section 5.2, Step 2).
        optimizer.initial_positions =
            initial_population(&problem, particles, &InitialiserParams::default(), &mut rng)?
                .positions;
        Run::new(optimizer, rng, Termination::Iterations(60))?
    };

    while let Some(batch) = run.ask(&problem)? {
        let (objectives, constraints) =
            evaluate_in_parallel(&problem, batch.as_flat(), batch.num_variables())?;
        let progress = run.tell(&problem, &objectives, &constraints)?;
        if (progress.generation - 1).is_multiple_of(10) {
            run.save(&checkpoint)?;
            println!(
                "generation {:3}: {:6} evaluations, feasible reserve {:3}, checkpoint written",
                progress.generation, progress.evaluations, progress.front_len
            );
        }
    }
    let result = run.result(&problem)?;
    anyhow::ensure!(
        result.status == RunStatus::Feasible,
        "no feasible trajectory"
    );
    println!(
        "{} Pareto trajectories after {} evaluations ({} generations; {})",
        result.front.len(),
        result.evaluations,
        result.generations,
        result.stop_reason
    );
    Ok(())
}
