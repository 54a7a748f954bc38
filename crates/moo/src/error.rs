//! The error type of skyfront-moo.

use thiserror::Error;

/// Everything that can go wrong in skyfront-moo.
///
/// Messages are lowercase and carry the offending values, so that a command-line tool can print
/// them as they are.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum MooError {
    /// The lower and upper bound vectors have different lengths.
    #[error("bounds have {lower} lower and {upper} upper values")]
    BoundsLengthMismatch {
        /// Number of lower bounds.
        lower: usize,
        /// Number of upper bounds.
        upper: usize,
    },
    /// A problem with no decision variables.
    #[error("a problem needs at least one decision variable")]
    NoVariables,
    /// A problem with no objectives.
    #[error("a problem needs at least one objective")]
    NoObjectives,
    /// A bound is NaN or infinite, or the lower bound exceeds the upper bound.
    #[error("invalid bounds for variable {index}: [{lower}, {upper}]")]
    InvalidBound {
        /// Index of the variable.
        index: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// A buffer or vector has the wrong length for the problem.
    #[error("{what} has length {actual}, expected {expected}")]
    DimensionMismatch {
        /// What had the wrong length.
        what: &'static str,
        /// The length the problem requires.
        expected: usize,
        /// The length given.
        actual: usize,
    },
    /// The problem's evaluation returned a NaN objective or constraint value.
    #[error("evaluation produced a non-finite {what} at index {index} ({value})")]
    NonFiniteEvaluation {
        /// "objective" or "constraint".
        what: &'static str,
        /// Index of the value within its vector.
        index: usize,
        /// The value returned.
        value: f64,
    },
    /// The user's problem reported a failure of its own.
    #[error("evaluation failed: {message}")]
    Evaluation {
        /// The problem's description of the failure.
        message: String,
    },
    /// A parameter of an algorithm, a termination criterion or an indicator is invalid.
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// The parameter's name, as in the parameter struct.
        name: &'static str,
        /// Why it is invalid, with the value.
        reason: String,
    },
    /// An indicator or routine was given an empty set where it needs points.
    #[error("{what} is empty")]
    Empty {
        /// What was empty.
        what: &'static str,
    },
}

/// Result alias of skyfront-moo.
pub type Result<T> = std::result::Result<T, MooError>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_is_send_sync_static() {
        fn assert_bounds<T: Send + Sync + 'static + std::error::Error>() {}
        assert_bounds::<MooError>();
    }
}
