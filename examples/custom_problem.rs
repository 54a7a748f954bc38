//! A user-defined constrained problem solved by NSGA-II, using only `skyfront-moo`.
//!
//! The problem is Tanaka's TNK written out by hand: minimise (x1, x2) subject to
//! `x1^2 + x2^2 - 1 - 0.1 cos(16 atan(x1 / x2)) >= 0` and `(x1 - 0.5)^2 + (x2 - 0.5)^2 <= 0.5`.
//!
//! `cargo run --release --example custom_problem`
#![allow(clippy::print_stdout)]

use std::ops::ControlFlow;

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::{
    Bounds, MooError, Nsga2, Nsga2Params, Problem, RunStatus, Termination, run_with_observer,
};

struct Tanaka {
    bounds: Bounds,
}

impl Problem for Tanaka {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn num_inequality_constraints(&self) -> usize {
        2
    }
    fn name(&self) -> &str {
        "tanaka"
    }
    fn evaluate(
        &self,
        x: &[f64],
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) -> Result<(), MooError> {
        objectives[0] = x[0];
        objectives[1] = x[1];
        // Both written as g(x) <= 0.
        constraints[0] = -(x[0] * x[0] + x[1] * x[1] - 1.0 - 0.1 * (16.0 * x[0].atan2(x[1])).cos());
        constraints[1] = (x[0] - 0.5).powi(2) + (x[1] - 0.5).powi(2) - 0.5;
        Ok(())
    }
}

fn main() -> Result<(), MooError> {
    let problem = Tanaka {
        bounds: Bounds::uniform(2, 1e-12, std::f64::consts::PI)?,
    };
    let mut nsga2 = Nsga2::new(Nsga2Params::default())?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2024);
    let result = run_with_observer(
        &mut nsga2,
        &problem,
        &mut rng,
        &Termination::Evaluations(20_000),
        |progress| {
            if progress.generation % 50 == 0 {
                println!(
                    "generation {:>4}: {} evaluations, {} feasible, front of {}",
                    progress.generation,
                    progress.evaluations,
                    progress.feasible_count,
                    progress.front_len
                );
            }
            ControlFlow::Continue(())
        },
    )?;
    assert_eq!(result.status, RunStatus::Feasible);
    println!(
        "{} evaluations in {:.1} ms; {} feasible non-dominated solutions, e.g.:",
        result.evaluations,
        result.elapsed.as_secs_f64() * 1e3,
        result.front.len()
    );
    for solution in result.front.iter().step_by(10) {
        println!(
            "  f = ({:.4}, {:.4})",
            solution.objectives[0], solution.objectives[1]
        );
    }
    Ok(())
}
