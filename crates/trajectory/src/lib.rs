//! # skyfront-trajectory
//!
//! The uncertain multi-objective UAV trajectory problem (UMOTP) of Sections 3 and 4 of the
//! paper, as a [`skyfront_moo::Problem`].
#![doc = ""]

pub mod constraint;
pub mod decision;
pub mod encoding;
pub mod error;
pub mod init;
pub mod objective;
pub mod problem;
pub mod scenario;
pub mod terrain;

pub use constraint::{ConstraintEntry, ConstraintFamily, ConstraintReport};
pub use encoding::{CartesianNodes, Encoding};
pub use error::{Result, TrajectoryError};
pub use objective::{CriteriaMoments, Criterion, Objective, ObjectiveModel, ObjectiveSet, Statistic};
pub use problem::{Evaluation, TrajectoryProblem};
pub use scenario::Scenario;
