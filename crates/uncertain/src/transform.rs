//! Non-decreasing transforms `g(xi)` of an uncertain variable.

use crate::distribution::{Distribution, UncertaintyDistribution};
use crate::error::{Error, Result};
use crate::families::{Constant, Empirical, Exponential, Linear, Lognormal, Normal, Zigzag};
use crate::level::BeliefLevel;
use crate::quadrature;

/// A continuous non-decreasing function `g` applied to an uncertain variable.
///
/// By Theorem 1 the inverse distribution of `g(xi)` is `g(Phi^-1(alpha))`. A power `x^p`
/// is not monotone on the reals, so the threat terms of the paper use the clamped form
/// `max(x, 0)^p` (a radius cannot be negative; see docs/paper-readings.md).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)
)]
#[non_exhaustive]
pub enum Transform {
    /// `g(x) = x`.
    #[default]
    Identity,
    /// `g(x) = max(x, 0)^exponent`, `exponent` finite and > 0.
    ClampedPower {
        /// The power `p`.
        exponent: f64,
    },
}

impl Transform {
    /// An error unless the transform's parameters are valid (a clamped power needs a
    /// finite exponent > 0).
    pub fn validate(&self) -> Result<()> {
        match *self {
            Transform::Identity => Ok(()),
            Transform::ClampedPower { exponent } => {
                if exponent.is_finite() && exponent > 0.0 {
                    Ok(())
                } else {
                    Err(Error::InvalidParameter {
                        family: "clamped power",
                        name: "exponent",
                        value: exponent,
                        reason: "must be finite and > 0",
                    })
                }
            }
        }
    }

    /// `g(x)`.
    #[inline]
    pub fn apply(&self, x: f64) -> f64 {
        match *self {
            Transform::Identity => x,
            Transform::ClampedPower { exponent } => {
                if x <= 0.0 {
                    0.0
                } else if exponent == 4.0 {
                    let square = x * x;
                    square * square
                } else if exponent == 1.0 {
                    x
                } else if exponent == 2.0 {
                    x * x
                } else {
                    x.powf(exponent)
                }
            }
        }
    }
}

/// The uncertain variable `g(xi)` for a distribution `xi` and a non-decreasing transform
/// `g`; one term of a [`crate::MonotoneSum`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "TransformedParameters"))]
pub struct Transformed {
    distribution: Distribution,
    transform: Transform,
}

#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct TransformedParameters {
    distribution: Distribution,
    #[serde(default)]
    transform: Transform,
}

#[cfg(feature = "serde")]
impl TryFrom<TransformedParameters> for Transformed {
    type Error = Error;
    fn try_from(p: TransformedParameters) -> Result<Self> {
        Self::new(p.distribution, p.transform)
    }
}

impl Transformed {
    /// `g(xi)`; an error if the transform is invalid.
    pub fn new(distribution: impl Into<Distribution>, transform: Transform) -> Result<Self> {
        transform.validate()?;
        Ok(Self {
            distribution: distribution.into(),
            transform,
        })
    }

    /// `xi` itself.
    pub fn identity(distribution: impl Into<Distribution>) -> Self {
        Self {
            distribution: distribution.into(),
            transform: Transform::Identity,
        }
    }

    /// `max(xi, 0)^exponent`; an error unless `exponent` is finite and > 0.
    pub fn clamped_power(distribution: impl Into<Distribution>, exponent: f64) -> Result<Self> {
        Self::new(distribution, Transform::ClampedPower { exponent })
    }

    /// The underlying distribution of `xi`.
    pub fn distribution(&self) -> &Distribution {
        &self.distribution
    }

    /// The transform `g`.
    pub fn transform(&self) -> Transform {
        self.transform
    }
}

/// A lognormal variable is positive, so `max(xi, 0)^p = xi^p = exp(p ln xi)` is
/// `LOGN(p e, p sigma)`: closed-form moments, and a typed answer when they are infinite.
fn lognormal_power(lognormal: &Lognormal, exponent: f64) -> Result<Lognormal> {
    Lognormal::new(exponent * lognormal.e(), exponent * lognormal.sigma())
}

impl From<Distribution> for Transformed {
    fn from(distribution: Distribution) -> Self {
        Self::identity(distribution)
    }
}

macro_rules! impl_from_family {
    ($($family:ident),*) => {$(
        impl From<$family> for Transformed {
            fn from(d: $family) -> Self {
                Self::identity(d)
            }
        }
    )*};
}
impl_from_family!(
    Linear,
    Zigzag,
    Normal,
    Lognormal,
    Exponential,
    Empirical,
    Constant
);

impl UncertaintyDistribution for Transformed {
    fn cdf(&self, y: f64) -> f64 {
        match self.transform {
            Transform::Identity => self.distribution.cdf(y),
            // M{max(xi, 0)^p <= y} = Phi(y^(1/p)) for y >= 0, and 0 below.
            Transform::ClampedPower { exponent } => {
                if y.is_nan() {
                    y
                } else if y < 0.0 {
                    0.0
                } else {
                    self.distribution.cdf(y.powf(exponent.recip()))
                }
            }
        }
    }
    fn chance_less_than(&self, y: f64) -> f64 {
        match self.transform {
            Transform::Identity => self.distribution.chance_less_than(y),
            Transform::ClampedPower { exponent } => {
                if y.is_nan() {
                    y
                } else if y <= 0.0 {
                    0.0
                } else {
                    self.distribution.chance_less_than(y.powf(exponent.recip()))
                }
            }
        }
    }
    #[inline]
    fn inverse_at(&self, level: BeliefLevel) -> f64 {
        self.transform.apply(self.distribution.inverse_at(level))
    }
    fn smoothness_breaks(&self) -> Vec<f64> {
        let mut breaks = self.distribution.smoothness_breaks();
        if let Transform::ClampedPower { .. } = self.transform {
            // The clamp starts where Phi^-1 crosses 0, at alpha = Phi(0).
            let at_zero = self.distribution.cdf(0.0);
            if at_zero > 0.0 && at_zero < 1.0 {
                breaks.push(at_zero);
            }
        }
        breaks
    }
    fn expected_value(&self) -> Result<f64> {
        match (self.transform, &self.distribution) {
            (Transform::Identity, distribution) => distribution.expected_value(),
            (Transform::ClampedPower { exponent }, Distribution::Lognormal(lognormal)) => {
                lognormal_power(lognormal, exponent)?.expected_value()
            }
            (Transform::ClampedPower { .. }, _) => quadrature::numeric_expected_value(self),
        }
    }
    fn variance(&self) -> Result<f64> {
        match (self.transform, &self.distribution) {
            (Transform::Identity, distribution) => distribution.variance(),
            (Transform::ClampedPower { exponent }, Distribution::Lognormal(lognormal)) => {
                lognormal_power(lognormal, exponent)?.variance()
            }
            (Transform::ClampedPower { .. }, _) => quadrature::numeric_variance(self),
        }
    }
}
