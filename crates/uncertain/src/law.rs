//! The operational law (Theorem 1 of the paper) for monotone functions of independent
//! uncertain variables.

use core::cell::Cell;

use crate::distribution::UncertaintyDistribution;
use crate::error::{Error, Result};
use crate::level::{BeliefLevel, supremum_level};
use crate::quadrature;
use crate::transform::Transformed;

/// How a function depends on one of its arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Monotonicity {
    /// Strictly increasing: the argument enters at `Phi^-1(alpha)`.
    Increasing,
    /// Strictly decreasing: the argument enters at `Phi^-1(1 - alpha)`.
    Decreasing,
}

/// One argument of a [`MonotoneFunction`]: an uncertain variable (possibly transformed by a
/// non-decreasing `g`) and the direction in which the function depends on it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Argument {
    /// The variable.
    pub variable: Transformed,
    /// Increasing or decreasing.
    pub monotonicity: Monotonicity,
}

impl Argument {
    /// An argument the function increases in.
    pub fn increasing(variable: impl Into<Transformed>) -> Self {
        Self {
            variable: variable.into(),
            monotonicity: Monotonicity::Increasing,
        }
    }
    /// An argument the function decreases in.
    pub fn decreasing(variable: impl Into<Transformed>) -> Self {
        Self {
            variable: variable.into(),
            monotonicity: Monotonicity::Decreasing,
        }
    }
    #[inline]
    fn inverse_at(&self, level: BeliefLevel) -> f64 {
        match self.monotonicity {
            Monotonicity::Increasing => self.variable.inverse_at(level),
            Monotonicity::Decreasing => self.variable.inverse_at(level.reflected()),
        }
    }
}

/// `f(xi_1, ..., xi_n)` for independent uncertain variables and a continuous `f` that is
/// strictly increasing in some arguments and strictly decreasing in the others.
///
/// By Theorem 1 its inverse distribution is
/// `Psi^-1(alpha) = f(Phi_1^-1(alpha), .., Phi_m^-1(alpha), Phi_{m+1}^-1(1 - alpha), ..)`;
/// the distribution `Psi` is found by bisection on that inverse, and the expected value and
/// variance by tanh-sinh quadrature of it (see [`crate::quadrature`]). `f` receives the
/// arguments' values (after their transforms) in the order given.
///
/// ```
/// use skyfront_uncertain::{Argument, Linear, MonotoneFunction, Normal};
/// // xi_1 - xi_2 with xi_1 ~ N(10, 1), xi_2 ~ L(0, 2): E = 9.
/// let difference = MonotoneFunction::new(
///     vec![
///         Argument::increasing(Normal::new(10.0, 1.0)?),
///         Argument::decreasing(Linear::new(0.0, 2.0)?),
///     ],
///     |x: &[f64]| x[0] - x[1],
/// )?;
/// assert!((difference.expected_value()? - 9.0).abs() < 1e-12);
/// # Ok::<(), skyfront_uncertain::Error>(())
/// ```
pub struct MonotoneFunction<F> {
    arguments: Vec<Argument>,
    function: F,
    breakpoints: Vec<f64>,
}

impl<F> core::fmt::Debug for MonotoneFunction<F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("MonotoneFunction")
            .field("arguments", &self.arguments)
            .field("breakpoints", &self.breakpoints)
            .finish_non_exhaustive()
    }
}

impl<F: Clone> Clone for MonotoneFunction<F> {
    fn clone(&self) -> Self {
        Self {
            arguments: self.arguments.clone(),
            function: self.function.clone(),
            breakpoints: self.breakpoints.clone(),
        }
    }
}

impl<F> MonotoneFunction<F>
where
    F: Fn(&[f64]) -> f64,
{
    /// `f(xi_1, .., xi_n)`; an error if there is no argument.
    ///
    /// The non-smooth levels of every argument (zigzag and empirical kinks, the start of a
    /// clamp) are kept as quadrature breakpoints; add those of `f` itself with
    /// [`with_breakpoints`](Self::with_breakpoints).
    pub fn new(arguments: Vec<Argument>, function: F) -> Result<Self> {
        if arguments.is_empty() {
            return Err(Error::NoVariables {
                what: "a monotone function",
            });
        }
        let breakpoints = arguments
            .iter()
            .flat_map(|argument| {
                let breaks = argument.variable.smoothness_breaks();
                let decreasing = argument.monotonicity == Monotonicity::Decreasing;
                breaks
                    .into_iter()
                    .map(move |b| if decreasing { 1.0 - b } else { b })
            })
            .collect();
        Ok(Self {
            arguments,
            function,
            breakpoints,
        })
    }

    /// Adds belief levels where `alpha -> f(..)` is not smooth (e.g. where a `max` inside
    /// `f` switches); an error for a level outside (0, 1).
    pub fn with_breakpoints(mut self, levels: impl IntoIterator<Item = f64>) -> Result<Self> {
        for alpha in levels {
            BeliefLevel::new(alpha)?;
            self.breakpoints.push(alpha);
        }
        Ok(self)
    }

    /// The arguments.
    pub fn arguments(&self) -> &[Argument] {
        &self.arguments
    }

    /// The quadrature breakpoints (belief levels).
    pub fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    fn evaluate(&self, level: BeliefLevel, values: &mut [f64]) -> f64 {
        for (value, argument) in values.iter_mut().zip(&self.arguments) {
            *value = argument.inverse_at(level);
        }
        (self.function)(values)
    }

    /// `Psi^-1` at a level, with a caller-provided buffer of the arguments' length.
    fn checked_inverse(&self, level: BeliefLevel, values: &mut [f64]) -> Result<f64> {
        let value = self.evaluate(level, values);
        if value.is_finite() {
            Ok(value)
        } else {
            Err(Error::NonFiniteValue {
                context: "the function of uncertain variables",
                value,
            })
        }
    }

    /// The inverse distribution `Psi^-1(alpha)` of Theorem 1.
    ///
    /// # Errors
    /// [`Error::LevelOutOfRange`] unless `0 < alpha < 1`; [`Error::NonFiniteValue`] if `f`
    /// gives NaN or an infinity.
    pub fn inverse(&self, alpha: f64) -> Result<f64> {
        let level = BeliefLevel::new(alpha)?;
        let mut values = vec![0.0; self.arguments.len()];
        self.checked_inverse(level, &mut values)
    }

    fn level_at(&self, x: f64, strict: bool) -> Result<f64> {
        if x.is_nan() {
            return Err(Error::NonFiniteValue {
                context: "the argument x",
                value: x,
            });
        }
        let mut values = vec![0.0; self.arguments.len()];
        let bad = Cell::new(None);
        let alpha = supremum_level(
            |level| {
                let value = self.evaluate(level, &mut values);
                if value.is_nan() {
                    bad.set(Some(value));
                }
                value
            },
            x,
            strict,
        );
        match bad.get() {
            Some(value) => Err(Error::NonFiniteValue {
                context: "the function of uncertain variables",
                value,
            }),
            None => Ok(alpha),
        }
    }

    /// The uncertainty distribution `Psi(x) = M{f <= x}`, by bisection on the inverse.
    ///
    /// # Errors
    /// [`Error::NonFiniteValue`] for a NaN `x` or if `f` gives NaN.
    pub fn cdf(&self, x: f64) -> Result<f64> {
        self.level_at(x, false)
    }

    /// The chance measure `M{f <= x} = Psi(x)`.
    ///
    /// # Errors
    /// As [`cdf`](Self::cdf).
    pub fn chance_at_most(&self, x: f64) -> Result<f64> {
        self.level_at(x, false)
    }

    /// The chance measure `M{f >= x} = 1 - M{f < x}`.
    ///
    /// # Errors
    /// As [`cdf`](Self::cdf).
    pub fn chance_at_least(&self, x: f64) -> Result<f64> {
        Ok(1.0 - self.level_at(x, true)?)
    }

    /// The smallest `x` with `M{f <= x} >= beta`, i.e. `Psi^-1(beta)`.
    ///
    /// # Errors
    /// As [`inverse`](Self::inverse).
    pub fn belief_level_inverse(&self, beta: f64) -> Result<f64> {
        self.inverse(beta)
    }

    /// `E = integral_0^1 Psi^-1(alpha) d alpha` (Theorem 2) by quadrature.
    ///
    /// # Errors
    /// Quadrature errors; [`Error::NonFiniteValue`] if `f` gives NaN or an infinity.
    pub fn expected_value(&self) -> Result<f64> {
        let mut values = vec![0.0; self.arguments.len()];
        quadrature::integrate(|level| self.evaluate(level, &mut values), &self.breakpoints)
    }

    /// `V = integral_0^1 (Psi^-1(alpha) - E)^2 d alpha` by quadrature.
    ///
    /// # Errors
    /// As [`expected_value`](Self::expected_value).
    pub fn variance(&self) -> Result<f64> {
        let mean = self.expected_value()?;
        let mut values = vec![0.0; self.arguments.len()];
        quadrature::integrate(
            |level| {
                let deviation = self.evaluate(level, &mut values) - mean;
                deviation * deviation
            },
            &self.breakpoints,
        )
    }

    /// `sqrt(V)`.
    ///
    /// # Errors
    /// As [`variance`](Self::variance).
    pub fn std_dev(&self) -> Result<f64> {
        Ok(self.variance()?.sqrt())
    }
}
