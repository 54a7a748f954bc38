//! # skyfront-moo
//!
//! A generic constrained multi-objective optimiser: a [`Problem`] trait, fast building blocks
//! (flat [`Population`] storage, Pareto and Deb's constrained dominance, non-dominated sorting,
//! crowding distance, an unbounded non-dominated front), NSGA-II ([`Nsga2`]) and the
//! paper's BB-CMOPSO ([`bbcmopso`]), test problems with analytic reference fronts
//! ([`problems`]) and quality indicators ([`indicators`]).
//!
//! Conventions: every objective is minimised; constraints are `g_i(x) <= 0` (inequalities,
//! first) and `h_j(x) = 0` within a tolerance `delta` (equalities, after them); the total
//! violation is the sum of the individual violations, zero exactly when feasible.
//!
//! ## Solving your own problem
//!
//! Implement [`Problem`] (evaluation writes into caller buffers, so nothing allocates per
//! evaluation), pick an optimiser and a seeded random number generator, and [`run`] it until a
//! [`Termination`] criterion holds:
//!
//! ```
//! use rand::SeedableRng;
//! use rand_xoshiro::Xoshiro256PlusPlus;
//! use skyfront_moo::{Bounds, Nsga2, Nsga2Params, Problem, Result, RunStatus, Termination, run};
//!
//! /// Minimise (x1, (1 + x2) / x1) subject to x2 + 9 x1 >= 6 (Deb's CONSTR, one constraint).
//! struct MyProblem {
//!     bounds: Bounds,
//! }
//!
//! impl Problem for MyProblem {
//!     fn bounds(&self) -> &Bounds {
//!         &self.bounds
//!     }
//!     fn num_objectives(&self) -> usize {
//!         2
//!     }
//!     fn num_inequality_constraints(&self) -> usize {
//!         1
//!     }
//!     fn evaluate(&self, x: &[f64], objectives: &mut [f64], constraints: &mut [f64]) -> Result<()> {
//!         objectives[0] = x[0];
//!         objectives[1] = (1.0 + x[1]) / x[0];
//!         constraints[0] = 6.0 - (x[1] + 9.0 * x[0]); // g(x) <= 0
//!         Ok(())
//!     }
//! }
//!
//! let problem = MyProblem { bounds: Bounds::new(vec![0.1, 0.0], vec![1.0, 5.0])? };
//! let mut nsga2 = Nsga2::new(Nsga2Params { population_size: 40, ..Nsga2Params::default() })?;
//! let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
//! let result = run(&mut nsga2, &problem, &mut rng, &Termination::Evaluations(4_000))?;
//!
//! assert_eq!(result.status, RunStatus::Feasible);
//! assert_eq!(result.evaluations, 4_000);
//! for solution in result.front.iter() {
//!     assert!(solution.is_feasible());
//!     assert!(solution.variables[1] + 9.0 * solution.variables[0] >= 6.0);
//! }
//! # Ok::<(), skyfront_moo::MooError>(())
//! ```
//!
//! ## Runs
//!
//! The runner ([`run`], [`run_with_observer`], [`run_observed`], or a [`Run`] that owns the
//! optimiser and its generator) owns the loop: termination by generations, iterations,
//! evaluations or wall time ([`Termination`], combinable with `AnyOf`), an [`Observer`] called
//! after every generation with read access to the optimiser ([`RunView`]) that may stop the
//! run, and a serde-serialisable [`RunResult`] (final population, feasible non-dominated set,
//! evaluations, generations). A run that never finds a feasible solution returns the
//! least-violating solutions with [`RunStatus::NoFeasibleSolution`], never an empty success.
//! Evaluations are counted the same way for every algorithm, the initial population included;
//! the last generation is partial if the budget requires.
//!
//! ## Ask/tell, checkpoints
//!
//! A [`Run`] can be driven by a caller that evaluates the candidates itself ([`Run::ask`],
//! [`Run::tell`]; the optimisers implement [`AskTell`]), and checkpointed to a file and resumed
//! ([`checkpoint`], feature `serde`); both give the bit-identical run of [`run`] with the same
//! seed. Errors of a problem's own reach the caller whole, as the source of
//! [`MooError::Evaluation`].
//!
//! ## Benchmarks
//!
//! [`benchmark`] (feature `serde`) is the paper's Table 1 comparison as one call:
//! [`benchmark::run`] takes a [`benchmark::BenchmarkConfig`] (problems, algorithms, runs,
//! evaluations, swarm and reserve sizes, set sizes, seed) and returns a
//! [`benchmark::BenchmarkReport`] (every run, summaries, rank-sum tests, the equal-size
//! comparison, GD against the set size) with its Markdown and CSV forms;
//! [`benchmark::run_with_journal`] resumes a killed benchmark. `skyfront bench` is a shell
//! over it.
//!
//! ## Determinism and parallelism
//!
//! Every stochastic routine takes `&mut R where R: rand::Rng + ?Sized`; all draws happen on the
//! calling thread. The generators are rand 0.9's: the crate re-exports [`rand`] and
//! [`rand_xoshiro`] (0.7), so that `skyfront_moo::rand::SeedableRng` and
//! `skyfront_moo::rand_xoshiro::Xoshiro256PlusPlus` need no dependency of your own (a
//! `rand = "0.10"` of your own would give generators of another `Rng` trait). Batch evaluation ([`evaluate_population`]) runs on rayon when
//! [`EvaluationMode::Parallel`] is chosen (feature `parallel`, on by default) and gives
//! bit-identical results at any thread count.
//!
//! ## Writing an optimiser
//!
//! Implement [`Optimizer`] (`init`, `step`, and accessors); the runner, observers and results
//! then work unchanged. `dyn Optimizer<dyn Problem, R>` lets a program choose the algorithm at
//! run time.

pub mod algorithm;
pub mod algorithm_kind;
pub mod bbcmopso;
#[cfg(feature = "serde")]
pub mod benchmark;
pub mod checkpoint;
pub mod crowding;
pub mod dominance;
pub mod error;
pub mod evaluate;
pub mod feasible_start;
pub mod files;
#[cfg(feature = "serde")]
mod floats;
pub mod front;
pub mod indicators;
pub mod nsga2;
pub mod operators;
pub mod population;
pub mod problem;
pub mod problems;
pub mod runner;
pub mod sorting;
pub mod stats;
pub mod tolerance;

/// The largest population (NSGA-II's `population_size`, BB-CMOPSO's `swarm_size`) and
/// reserve capacity of any optimiser (docs/limits.md): [`Nsga2Params::validate`] and
/// [`bbcmopso::BbCmopsoParams::validate`] refuse more, before anything of that size is
/// allocated.
pub const MAX_POPULATION: usize = 1_000_000;

/// The random number crates of the optimisers' generators (rand 0.9, rand_xoshiro 0.7):
/// seed a run with them without a dependency of your own on matching versions.
pub use rand;
/// See [`rand`].
pub use rand_xoshiro;

pub use algorithm::{AskTell, Batch, Budget, Optimizer, StepOutcome};
pub use algorithm_kind::AlgorithmKind;
pub use checkpoint::ProblemShape;
#[cfg(feature = "serde")]
pub use checkpoint::{CheckpointEvery, CheckpointHeader, Checkpointable, check_checkpoint_target};
pub use error::{MooError, Result, SourceError};
pub use evaluate::{EvaluationMode, evaluate_population, fill_and_evaluate};
pub use files::{remove_temporary_files, write_atomically, write_bytes_atomically};
pub use front::NonDominatedFront;
pub use nsga2::{DuplicateOffspring, Nsga2, Nsga2Params};
pub use population::{Population, SolutionRef};
pub use problem::{
    Bounds, Problem, check_batch, constraint_violation, evaluate_checked, total_violation,
    validate_problem,
};
pub use runner::{
    Observer, Progress, ProgressFn, Run, RunResult, RunStatus, RunView, StopReason, Termination,
    run, run_observed, run_with_observer,
};
pub use tolerance::{Tolerance, ToleranceTracker};

/// The README's examples, compiled and run as doctests (`cargo test --doc`).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
