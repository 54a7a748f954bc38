//! # skyfront-trajectory
//!
//! The uncertain multi-objective UAV trajectory problem (UMOTP) of Sections 3 and 4 of the
//! paper, made into a [`skyfront_moo::Problem`] that any optimiser of skyfront-moo solves.
//!
//! - [`Scenario`]: the planning space, terrain, start and target, UAV limits (Table 2), number
//!   of nodes, the uncertain fuel, concealment and threat parameters (Table 3, Section 6), the
//!   sampling settings and the readings of the paper's ambiguous formulas; TOML or JSON, every
//!   bad value a typed error naming its field. [`Scenario::paper`] is the paper's scenario.
//! - [`TrajectoryProblem`]: a scenario compiled for fast evaluation: the six constraint
//!   families of Section 3.2.2 ([`constraint`]), the criteria f1 (fuel), f2 (concealment) and
//!   f3 (threat) as uncertain variables, and the deterministic models of Section 4
//!   ([`ObjectiveSet`]: the E-sigma model of Model 2 by default). Expected values and standard
//!   deviations use skyfront-uncertain's [`MonotoneSum`](skyfront_uncertain::MonotoneSum) fast
//!   path (`E = A . m`, `sigma = sqrt(A^T G A)`, the Gram matrix `G` precomputed per scenario).
//! - [`encoding`]: decision vectors to trajectories ([`CartesianNodes`], the paper's `3 N`
//!   coordinates), behind the [`Encoding`] trait.
//! - [`init`]: a feasible initial population (perturbed straight lines lifted above the
//!   terrain), with an honest report when it falls back to infeasible positions.
//! - [`decision`]: picking one trajectory from a front (Figures 7 and 8): normalised weighted
//!   choice, constrained choice, knee point.
//!
//! The model's mathematics and every reading of the paper are in `docs/model.md`; the scenario
//! format in `docs/scenario.md`.
//!
//! ```
//! use skyfront_moo::Problem;
//! use skyfront_trajectory::decision::weighted_choice;
//! use skyfront_trajectory::init::{initial_population, InitialiserParams};
//! use skyfront_trajectory::{Scenario, TrajectoryProblem};
//! use rand::SeedableRng;
//!
//! // The paper's scenario: 45 variables, six objectives, six aggregated constraints.
//! let problem = TrajectoryProblem::new(Scenario::paper())?;
//! let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
//! let initial = initial_population(&problem, 8, &InitialiserParams::default(), &mut rng)?;
//! assert_eq!(initial.feasible_count(), 8);
//!
//! // Evaluate them as an optimiser would, into caller buffers.
//! let mut front = Vec::new();
//! let (mut f, mut g) = (vec![0.0; 6], vec![0.0; 6]);
//! for x in &initial.positions {
//!     problem.evaluate(x, &mut f, &mut g)?;
//!     assert!(g.iter().all(|&v| v <= 0.0)); // feasible: every family's g <= 0
//!     front.push(f.clone());
//! }
//! // The full report of one trajectory: moments, per-constraint values, length.
//! let report = problem.evaluate_decision(&initial.positions[0])?;
//! assert!(report.feasible && report.length < 212.13);
//!
//! // Figure 7's choice: mostly fuel.
//! let choice = weighted_choice(&front, &[0.5, 0.1, 0.1, 0.1, 0.1, 0.1])?;
//! assert!((0.0..=1.0).contains(&choice.fitness));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod airspace;
pub mod constraint;
pub mod decision;
pub mod encoding;
pub mod error;
pub mod flight;
pub mod georef;
pub mod init;
pub mod objective;
pub mod problem;
pub mod scenario;
pub mod terrain;

pub use constraint::{ConstraintEntry, ConstraintFamily, ConstraintReport};
pub use encoding::{CartesianNodes, Encoding};
pub use error::{Result, TrajectoryError};
pub use georef::{Georeference, LocalScenario, SpaceExtent};
pub use objective::{
    CriteriaMoments, Criterion, Objective, ObjectiveModel, ObjectiveSet, Statistic,
};
pub use problem::{Evaluation, TrajectoryProblem};
pub use scenario::{
    GeographicOrigin, MAX_NODES, MAX_ORIGIN_ALTITUDE, MAX_POINTS_PER_EVALUATION,
    MAX_SCENARIO_FILE_BYTES, MAX_TERRAIN_CHECKS_PER_SEGMENT, MAX_THREAT_POINTS_PER_SEGMENT,
    MAX_THREATS, MEMORY_CEILING, MIN_ORIGIN_ALTITUDE, PlanTable, Scenario,
};

/// The README's examples, compiled and run as doctests (`cargo test --doc`).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
