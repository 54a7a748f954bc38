//! # skyfront-moo
//!
//! A generic constrained multi-objective optimiser.
//!
//! (Crate documentation is completed as the modules land.)

pub mod bbcmopso;
pub mod error;
pub mod indicators;
pub mod problem;
pub mod problems;
pub mod stats;

pub use error::{MooError, Result};
pub use problem::{
    Bounds, Problem, constraint_violation, evaluate_checked, total_violation, validate_problem,
};
