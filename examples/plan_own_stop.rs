//! A plan with your own stopping rule and observer ([`Planner`]): BB-CMOPSO with reserve sets
//! smaller than the swarm, stopped by whichever comes first of an evaluation budget, a wall
//! time, and an observer that sees the front stop improving (the smallest expected fuel cost,
//! E f1, better by less than 0.1 % over 25 generations), then the paper's choices and the
//! whole output folder, as `skyfront plan` writes it.
//!
//! `cargo run --release --example plan_own_stop [OUT_DIR]` (default `out-own-stop`).
#![allow(clippy::print_stdout)]

use std::ops::ControlFlow;
use std::path::Path;
use std::time::Duration;

use skyfront::mission::{Algorithm, PlanObserver, PlanResult, PlanView, Planner, write_output_dir};
use skyfront::moo::Termination;
use skyfront::trajectory::Scenario;

/// Stops the run once the front's smallest first objective (E f1 for the E-sigma model) has
/// improved by less than `tolerance` (relative) over the last `window` generations.
#[derive(Debug)]
pub struct Plateau {
    /// Generations compared.
    pub window: usize,
    /// Relative improvement below which the run stops.
    pub tolerance: f64,
    best: Vec<f64>,
    /// The generation at which it stopped the run, if it did.
    pub stopped_at: Option<usize>,
}

impl Plateau {
    /// A plateau rule over `window` generations.
    #[must_use]
    pub fn new(window: usize, tolerance: f64) -> Self {
        Self {
            window,
            tolerance,
            best: Vec::new(),
            stopped_at: None,
        }
    }
}

impl PlanObserver for Plateau {
    fn observe(&mut self, view: &PlanView<'_>) -> ControlFlow<()> {
        let front = view.front();
        let best = (0..front.len())
            .map(|i| front.objectives(i)[0])
            .fold(f64::INFINITY, f64::min);
        self.best.push(best);
        let generation = view.progress().generation;
        if generation % 25 == 0 {
            println!(
                "generation {generation:>4}: {} evaluations, front {}, smallest E f1 {best:.3}",
                view.progress().evaluations,
                front.len()
            );
        }
        if let Some(&before) = self.best.iter().rev().nth(self.window)
            && before.is_finite()
            && before - best <= self.tolerance * before.abs()
        {
            self.stopped_at = Some(generation);
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    }
}

/// Plans `scenario` with BB-CMOPSO (a swarm of `population`, reserve sets of half that), at
/// most `evaluations` evaluations or ten minutes, stopped earlier by the [`Plateau`] rule, and
/// writes the output folder `out`.
///
/// # Errors
/// The planner's errors.
pub fn run(
    scenario: Scenario,
    population: usize,
    evaluations: usize,
    out: &Path,
) -> anyhow::Result<(PlanResult, Option<usize>)> {
    let mut algorithm = Algorithm::bb_cmopso(population);
    if let Algorithm::BbCmopso(params) = &mut algorithm {
        params.feasible_capacity = population / 2;
        params.infeasible_capacity = population / 2;
    }
    let stop = Termination::AnyOf(vec![
        Termination::Evaluations(evaluations),
        Termination::WallTime(Duration::from_secs(600)),
    ]);
    let mut plateau = Plateau::new(25, 1e-3);
    let result = Planner::new(scenario)
        .algorithm(algorithm)
        .stop(stop)
        .seed(11)
        .observer(|view: &PlanView<'_>| plateau.observe(view))
        .run()?;
    let names = write_output_dir(&result, out)?;
    println!(
        "{} generations, {} evaluations, {} Pareto trajectories; wrote {}",
        result.settings.generations,
        result.settings.evaluations,
        result.front.len(),
        names.join(", ")
    );
    Ok((result, plateau.stopped_at))
}

#[cfg_attr(test, allow(dead_code))]
fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "out-own-stop".to_owned());
    let (_, stopped_at) = run(Scenario::paper(), 300, 150_000, Path::new(&out))?;
    match stopped_at {
        Some(g) => println!("the plateau rule stopped the run at generation {g}"),
        None => println!("the evaluation budget (or the time limit) stopped the run"),
    }
    Ok(())
}
