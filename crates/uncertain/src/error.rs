//! The crate's error type.

use core::fmt;

/// A moment of an uncertain variable (Definitions 10 and 11 of the paper).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Moment {
    /// The expected value `E = integral_0^1 Phi^-1(alpha) d alpha`.
    ExpectedValue,
    /// The variance `V = integral_0^1 (Phi^-1(alpha) - E)^2 d alpha`.
    Variance,
}

impl fmt::Display for Moment {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Moment::ExpectedValue => "expected value",
            Moment::Variance => "variance",
        })
    }
}

/// Everything that can go wrong in `skyfront-uncertain`.
///
/// Every variant carries the offending values; messages are lowercase.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A distribution or transform parameter is NaN, infinite or out of its domain.
    #[error("invalid parameter {name} = {value} of {family}: {reason}")]
    InvalidParameter {
        /// The distribution family or transform, e.g. `"normal"`.
        family: &'static str,
        /// The parameter's name, e.g. `"sigma"`.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy, e.g. `"must be finite and > 0"`.
        reason: &'static str,
    },
    /// Two parameters that must be ordered are not, e.g. `a >= b` for a linear distribution.
    #[error(
        "parameters of {family} must satisfy {lower_name} < {upper_name}, got {lower} and {upper}"
    )]
    UnorderedParameters {
        /// The distribution family.
        family: &'static str,
        /// The name of the parameter that must be the smaller.
        lower_name: &'static str,
        /// Its value.
        lower: f64,
        /// The name of the parameter that must be the larger.
        upper_name: &'static str,
        /// Its value.
        upper: f64,
    },
    /// An expert point `(x, alpha)` of empirical or fitting data is invalid.
    #[error("point {index} = ({x}, {alpha}) is invalid: {reason}")]
    InvalidPoint {
        /// Index of the point in the input.
        index: usize,
        /// Its x.
        x: f64,
        /// Its belief degree.
        alpha: f64,
        /// What is wrong.
        reason: &'static str,
    },
    /// Too few points were given.
    #[error("{what} needs at least {needed} points, got {found}")]
    TooFewPoints {
        /// What needed them, e.g. `"an empirical distribution"`.
        what: &'static str,
        /// The minimum.
        needed: usize,
        /// The number given.
        found: usize,
    },
    /// A belief level (or a confidence level `beta`) is not in the open interval (0, 1).
    #[error("belief level {alpha} is outside the open interval (0, 1)")]
    LevelOutOfRange {
        /// The rejected level.
        alpha: f64,
    },
    /// A log-odds value `ln(alpha / (1 - alpha))` is NaN or infinite.
    #[error("log-odds {log_odds} is not finite")]
    NonFiniteLogOdds {
        /// The rejected value.
        log_odds: f64,
    },
    /// A moment is infinite, so it does not exist (e.g. the expected value of
    /// `LOGN(e, sigma)` for `sigma >= pi / sqrt(3)`).
    #[error("the {moment} of {family} does not exist: {parameter} = {value} must be < {limit}")]
    InfiniteMoment {
        /// Which moment.
        moment: Moment,
        /// The distribution family.
        family: &'static str,
        /// The parameter that decides existence.
        parameter: &'static str,
        /// Its value.
        value: f64,
        /// The moment exists only for values below this limit.
        limit: f64,
    },
    /// The numeric quadrature did not reach its tolerance, or the integrand does not decay
    /// at the ends of (0, 1) (the integral may be infinite).
    #[error(
        "quadrature did not converge: estimate {estimate}, last change {change}, tail {tail} after {evaluations} evaluations"
    )]
    QuadratureNotConverged {
        /// The last estimate.
        estimate: f64,
        /// The absolute change between the last two refinements.
        change: f64,
        /// The size of the integrand times the weight at the truncation ends.
        tail: f64,
        /// The number of integrand evaluations.
        evaluations: usize,
    },
    /// A function evaluation gave NaN or an infinity.
    #[error("{context} gave the non-finite value {value}")]
    NonFiniteValue {
        /// Where it happened.
        context: &'static str,
        /// The value.
        value: f64,
    },
    /// A coefficient of a monotone sum is negative, NaN or infinite.
    #[error("coefficient {index} = {value} must be finite and >= 0")]
    InvalidCoefficient {
        /// Its index.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A slice has the wrong length.
    #[error("{what} has length {found}, expected {expected}")]
    LengthMismatch {
        /// What was passed.
        what: &'static str,
        /// The expected length.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A function of uncertain variables needs at least one argument.
    #[error("{what} needs at least one uncertain variable")]
    NoVariables {
        /// What was being built.
        what: &'static str,
    },
    /// The data cannot determine the parameters of the family being fitted.
    #[error("the data cannot determine the parameters of {family}: {reason}")]
    Underdetermined {
        /// The family being fitted.
        family: &'static str,
        /// Why, e.g. `"all x are equal"`.
        reason: &'static str,
    },
    /// The least-squares iteration did not converge.
    #[error("least-squares fit of {family} did not converge after {iterations} iterations")]
    FitNotConverged {
        /// The family being fitted.
        family: &'static str,
        /// Iterations done.
        iterations: usize,
    },
}

/// The crate's result type.
pub type Result<T, E = Error> = core::result::Result<T, E>;
