//! The error type of skyfront-moo.

use std::fmt;
use std::sync::Arc;

use thiserror::Error;

/// An error from outside the crate (a problem's own evaluation failure, a file system error),
/// kept whole so that callers can inspect it ([`SourceError::downcast_ref`]) and error reports
/// can walk its chain ([`std::error::Error::source`]).
///
/// It is shared (an `Arc`), so that [`MooError`] stays `Clone`; two values are equal when they
/// are the same shared error or print the same message.
#[derive(Clone)]
pub struct SourceError(Arc<dyn std::error::Error + Send + Sync + 'static>);

impl SourceError {
    /// Wraps an error.
    pub fn new<E: std::error::Error + Send + Sync + 'static>(error: E) -> Self {
        Self(Arc::new(error))
    }

    /// An error that is only a message (for failures with no error type of their own).
    pub fn message(message: impl Into<String>) -> Self {
        Self::new(Message(message.into()))
    }

    /// The wrapped error, if it is of type `E`.
    pub fn downcast_ref<E: std::error::Error + 'static>(&self) -> Option<&E> {
        self.0.downcast_ref::<E>()
    }

    /// The wrapped error.
    pub fn inner(&self) -> &(dyn std::error::Error + Send + Sync + 'static) {
        &*self.0
    }
}

impl fmt::Debug for SourceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(&*self.0, f)
    }
}

impl fmt::Display for SourceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&*self.0, f)
    }
}

impl std::error::Error for SourceError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0.source()
    }
}

impl PartialEq for SourceError {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0) || self.0.to_string() == other.0.to_string()
    }
}

/// A plain message as an error.
#[derive(Debug)]
struct Message(String);

impl fmt::Display for Message {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Message {}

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
    /// A variable's bounds are finite but `upper - lower` is not (it overflows past
    /// `f64::MAX`): the operators sample and scale by the width, which would give NaN.
    #[error(
        "the bounds of variable {index}, [{lower:e}, {upper:e}], are wider than the largest \
         float (upper - lower overflows); give a box whose width is finite"
    )]
    BoundsTooWide {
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
    #[error(
        "evaluation produced a non-finite {what} at index {index} ({value}) for x = {}",
        decision_vector(x)
    )]
    NonFiniteEvaluation {
        /// "objective" or "constraint".
        what: &'static str,
        /// Index of the value within its vector.
        index: usize,
        /// The value returned.
        value: f64,
        /// The decision vector evaluated, so that the evaluation can be repeated.
        x: Vec<f64>,
    },
    /// The user's problem reported a failure of its own; the problem's error is kept as the
    /// source (build it with [`MooError::evaluation`] or [`MooError::evaluation_message`]).
    #[error("evaluation failed: {source}")]
    Evaluation {
        /// The problem's error.
        source: SourceError,
    },
    /// Values told to an optimiser ([`crate::AskTell::tell`]) contain a NaN or an infinity.
    #[error("told {what} of candidate {row} at index {index} is not finite ({value})")]
    NonFiniteTold {
        /// "objective" or "constraint".
        what: &'static str,
        /// The candidate (row of the asked batch).
        row: usize,
        /// Index of the value within the candidate's vector.
        index: usize,
        /// The value told.
        value: f64,
    },
    /// [`crate::AskTell::tell`] was called with no batch asked.
    #[error("{algorithm}: values told but no batch asked")]
    NothingAsked {
        /// The optimiser's name, or "run" for a [`crate::Run`] that has asked nothing yet.
        algorithm: &'static str,
    },
    /// A checkpoint cannot be read: not a checkpoint, truncated, corrupted, of another format
    /// version, another algorithm, random number generator or problem.
    #[error("invalid checkpoint: {reason}")]
    InvalidCheckpoint {
        /// What is wrong, with the values found and expected.
        reason: String,
    },
    /// A checkpoint target refused before the run ([`crate::check_checkpoint_target`]): a
    /// link, a folder, a FIFO or a device, a protected file, a file that is not a checkpoint
    /// of the run, or a path whose folder is missing or refuses new files.
    #[error("checkpoint {path} {reason}")]
    CheckpointTarget {
        /// The target.
        path: std::path::PathBuf,
        /// Why it is refused, with the way out.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("cannot {action} {path}: {source}")]
    Io {
        /// "read" or "write".
        action: &'static str,
        /// The file.
        path: std::path::PathBuf,
        /// The operating system's error.
        source: SourceError,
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
    /// A run of a benchmark ([`crate::benchmark`]) failed; the run's error is the source.
    #[error("{algorithm} on {problem} (run {run}): {source}")]
    BenchmarkRun {
        /// The algorithm of the run.
        algorithm: crate::AlgorithmKind,
        /// The test problem's name.
        problem: String,
        /// The run's index (0-based).
        run: usize,
        /// What went wrong.
        source: Box<MooError>,
    },
    /// An indicator's value (or a sum or product on the way to it) is past the largest
    /// `f64`: the points' coordinates, or their differences, are too large to measure in
    /// `f64` (scale the objectives first).
    #[error(
        "the {indicator} overflows f64: the points' coordinates or their differences are too large (scale the objectives)"
    )]
    IndicatorOverflow {
        /// The indicator, e.g. "hypervolume".
        indicator: &'static str,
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

/// A decision vector for a message: its values in Rust's shortest round-trip form, the first
/// eight and the count after them when it is longer.
fn decision_vector(x: &[f64]) -> String {
    const SHOWN: usize = 8;
    let values: Vec<String> = x.iter().take(SHOWN).map(|v| format!("{v:?}")).collect();
    if x.len() > SHOWN {
        format!("[{}, ... ({} values)]", values.join(", "), x.len())
    } else {
        format!("[{}]", values.join(", "))
    }
}

impl MooError {
    /// An evaluation failure carrying the problem's own error as its source.
    pub fn evaluation<E: std::error::Error + Send + Sync + 'static>(error: E) -> Self {
        Self::Evaluation {
            source: SourceError::new(error),
        }
    }

    /// An evaluation failure described by a message only.
    pub fn evaluation_message(message: impl Into<String>) -> Self {
        Self::Evaluation {
            source: SourceError::message(message),
        }
    }

    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    pub(crate) fn invalid_checkpoint(reason: impl Into<String>) -> Self {
        Self::InvalidCheckpoint {
            reason: reason.into(),
        }
    }
}

/// Result alias of skyfront-moo.
pub type Result<T> = std::result::Result<T, MooError>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_decision_vector_is_cut_after_eight_values() {
        assert_eq!(decision_vector(&[]), "[]");
        assert_eq!(decision_vector(&[0.1, -2.0]), "[0.1, -2.0]");
        let long: Vec<f64> = (0..45).map(f64::from).collect();
        assert_eq!(
            decision_vector(&long),
            "[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, ... (45 values)]"
        );
    }

    #[test]
    fn error_is_send_sync_static() {
        fn assert_bounds<T: Send + Sync + 'static + std::error::Error>() {}
        assert_bounds::<MooError>();
    }

    #[derive(Debug, thiserror::Error)]
    #[error("terrain lookup failed")]
    struct Inner;

    #[test]
    fn evaluation_errors_keep_their_source() {
        let error = MooError::evaluation(Inner);
        assert_eq!(
            error.to_string(),
            "evaluation failed: terrain lookup failed"
        );
        let MooError::Evaluation { source } = &error else {
            panic!("not an evaluation error")
        };
        assert!(source.downcast_ref::<Inner>().is_some());
        let chained = std::error::Error::source(&error).map(ToString::to_string);
        assert_eq!(chained.as_deref(), Some("terrain lookup failed"));
        assert_eq!(error.clone(), error);
        assert_eq!(
            MooError::evaluation_message("terrain lookup failed"),
            MooError::evaluation(Inner)
        );
    }
}
