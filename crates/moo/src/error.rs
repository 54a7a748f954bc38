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
    /// An input value (objective, coordinate, parameter) is NaN or infinite.
    #[error("non-finite {what} at index {index} ({value})")]
    NonFinite {
        /// What held the value.
        what: &'static str,
        /// Index of the value in its flat buffer.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A flat buffer's length is not a multiple of its row width.
    #[error("{what} has {len} values, not a multiple of the row width {width}")]
    RaggedBuffer {
        /// What the buffer holds.
        what: &'static str,
        /// Its length.
        len: usize,
        /// The row width it should be a multiple of.
        width: usize,
    },
    /// An optimiser used more evaluations than its budget allowed (a bug in the optimiser).
    #[error("optimiser used {used} evaluations, more than the {allowed} allowed")]
    BudgetExceeded {
        /// Evaluations allowed.
        allowed: usize,
        /// Evaluations used.
        used: usize,
    },
    /// An optimiser was stepped before `init`.
    #[error("optimiser {algorithm} was stepped before init")]
    NotInitialized {
        /// The optimiser's name.
        algorithm: &'static str,
    },
    /// The problem's dimensions do not suit the optimiser (e.g. a problem changed between
    /// `init` and `step`).
    #[error("problem does not match the optimiser's state: {reason}")]
    ProblemMismatch {
        /// What differs.
        reason: String,
    },
    /// An indicator or routine was given an empty set where it needs points.
    #[error("{what} is empty")]
    Empty {
        /// What was empty.
        what: &'static str,
    },
    /// A test problem was asked for by a name that is not in the registry.
    #[error("unknown problem {name:?}; valid names: {}", .valid.join(", "))]
    UnknownProblem {
        /// The name given.
        name: String,
        /// The names the registry knows.
        valid: &'static [&'static str],
    },
    /// A set has fewer points than a routine needs.
    #[error("{what} has {actual} points, needs at least {needed}")]
    TooFewPoints {
        /// What had too few points.
        what: &'static str,
        /// The minimum number of points.
        needed: usize,
        /// The number given.
        actual: usize,
    },
    /// A point given to an indicator has a NaN or infinite coordinate.
    #[error("{what} point {index} has a non-finite coordinate {coordinate} ({value})")]
    NonFinitePoint {
        /// Which set the point belongs to.
        what: &'static str,
        /// Index of the point in its set.
        index: usize,
        /// Index of the coordinate.
        coordinate: usize,
        /// The value found.
        value: f64,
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
