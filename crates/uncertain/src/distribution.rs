//! The distribution trait and the serde-friendly [`Distribution`] enum.

use crate::error::Result;
use crate::families::{Constant, Empirical, Exponential, Linear, Lognormal, Normal, Zigzag};
use crate::level::BeliefLevel;
use crate::quadrature;

/// An uncertain variable described by its uncertainty distribution
/// `Phi(x) = M{xi <= x}` (Definition 3 of the paper) and its inverse distribution
/// `Phi^-1(alpha)` (Definition 6).
///
/// The trait is object safe. Implementors provide [`cdf`](Self::cdf) and
/// [`inverse_at`](Self::inverse_at); the moments have numeric defaults (tanh-sinh quadrature
/// of Theorem 2, see [`quadrature`]) that each family overrides with its closed form, and
/// the numeric versions stay available as [`numeric_expected_value`](Self::numeric_expected_value)
/// and [`numeric_variance`](Self::numeric_variance) for checking.
///
/// For distributions that are not regular (a constant, an empirical distribution with a
/// jump at its first point) the inverse is the generalised inverse
/// `inf { x : Phi(x) >= alpha }`, which is what the moment integrals need.
pub trait UncertaintyDistribution: core::fmt::Debug {
    /// `Phi(x) = M{xi <= x}`, in [0, 1]; NaN only for a NaN `x`.
    fn cdf(&self, x: f64) -> f64;

    /// `Phi^-1(alpha)` at a belief level given with its complement and log-odds.
    ///
    /// This is the primitive the quadrature and the operational law call; it cannot fail
    /// because a [`BeliefLevel`] is always inside (0, 1). It may overflow to an infinity only
    /// for levels beyond what an `f64` alpha can express (log-odds above about 37).
    fn inverse_at(&self, level: BeliefLevel) -> f64;

    /// `Phi^-1(alpha)`.
    ///
    /// # Errors
    /// [`crate::Error::LevelOutOfRange`] unless `0 < alpha < 1`.
    fn inverse(&self, alpha: f64) -> Result<f64> {
        Ok(self.inverse_at(BeliefLevel::new(alpha)?))
    }

    /// `M{xi < x}`, the left limit of `Phi` at `x`. Equal to `cdf(x)` for a continuous
    /// distribution (the default); differs at the atoms of a constant or empirical one.
    fn chance_less_than(&self, x: f64) -> f64 {
        self.cdf(x)
    }

    /// Belief levels in (0, 1) where the inverse distribution is not smooth (the
    /// quadrature splits there). Empty by default.
    fn smoothness_breaks(&self) -> Vec<f64> {
        Vec::new()
    }

    /// Liu's expected value `E = integral_0^1 Phi^-1(alpha) d alpha` (Theorem 2).
    /// Numeric by default; families override it with their closed forms.
    ///
    /// # Errors
    /// [`crate::Error::InfiniteMoment`] when it does not exist; quadrature errors for the
    /// numeric default.
    fn expected_value(&self) -> Result<f64> {
        self.numeric_expected_value()
    }

    /// Liu's variance `V = integral_0^1 (Phi^-1(alpha) - E)^2 d alpha`.
    /// Numeric by default; families override it with their closed forms.
    ///
    /// # Errors
    /// As [`expected_value`](Self::expected_value).
    fn variance(&self) -> Result<f64> {
        self.numeric_variance()
    }

    /// The standard deviation `sqrt(V)`.
    ///
    /// # Errors
    /// As [`variance`](Self::variance).
    fn std_dev(&self) -> Result<f64> {
        Ok(self.variance()?.sqrt())
    }

    /// The expected value by quadrature, ignoring any closed form (see [`quadrature`]).
    ///
    /// # Errors
    /// Quadrature errors (an infinite moment shows up as non-convergence).
    fn numeric_expected_value(&self) -> Result<f64> {
        quadrature::numeric_expected_value(self)
    }

    /// The variance by quadrature, ignoring any closed form.
    ///
    /// # Errors
    /// Quadrature errors.
    fn numeric_variance(&self) -> Result<f64> {
        quadrature::numeric_variance(self)
    }

    /// The chance measure `M{xi <= x} = Phi(x)`.
    fn chance_at_most(&self, x: f64) -> f64 {
        self.cdf(x)
    }

    /// The chance measure `M{xi >= x} = 1 - M{xi < x}` (by duality; `1 - Phi(x)` for a
    /// continuous distribution).
    fn chance_at_least(&self, x: f64) -> f64 {
        1.0 - self.chance_less_than(x)
    }

    /// The belief-level inverse for chance constraints: the smallest `x` with
    /// `M{xi <= x} >= beta`, i.e. the generalised inverse `Phi^-1(beta)`.
    ///
    /// # Errors
    /// [`crate::Error::LevelOutOfRange`] unless `0 < beta < 1`.
    fn belief_level_inverse(&self, beta: f64) -> Result<f64> {
        self.inverse(beta)
    }
}

/// Any of the built-in distribution families, for scenario files and heterogeneous lists.
///
/// With the `serde` feature it is internally tagged by `type` with lowercase family names,
/// and every variant is validated while it is deserialised:
///
/// ```toml
/// radius = { type = "normal", e = 4.39, sigma = 1.23 }
/// fuel = { type = "linear", a = 4.36, b = 7.59 }
/// height = { type = "exponential", lambda = 0.27 }
/// side = { type = "zigzag", a = 1.0, b = 2.0, c = 4.0 }
/// cost = { type = "lognormal", e = 1.0, sigma = 0.5 }
/// expert = { type = "empirical", points = [[1.0, 0.1], [2.0, 0.5], [3.0, 0.9]] }
/// fixed = { type = "constant", value = 2.0 }
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "type", rename_all = "lowercase"))]
#[non_exhaustive]
pub enum Distribution {
    /// Linear `L(a, b)`.
    Linear(Linear),
    /// Zigzag `Z(a, b, c)`.
    Zigzag(Zigzag),
    /// Liu's normal `N(e, sigma)` (a logistic curve).
    Normal(Normal),
    /// Lognormal `LOGN(e, sigma)`.
    Lognormal(Lognormal),
    /// Exponential `E(lambda)`.
    Exponential(Exponential),
    /// Liu's empirical distribution from expert points.
    Empirical(Empirical),
    /// A constant.
    Constant(Constant),
}

impl Distribution {
    /// The family name as used by serde (`"normal"`, `"linear"`, ...).
    pub fn family(&self) -> &'static str {
        match self {
            Distribution::Linear(_) => "linear",
            Distribution::Zigzag(_) => "zigzag",
            Distribution::Normal(_) => "normal",
            Distribution::Lognormal(_) => "lognormal",
            Distribution::Exponential(_) => "exponential",
            Distribution::Empirical(_) => "empirical",
            Distribution::Constant(_) => "constant",
        }
    }

    /// The distribution as a trait object.
    pub fn as_dyn(&self) -> &dyn UncertaintyDistribution {
        match self {
            Distribution::Linear(d) => d,
            Distribution::Zigzag(d) => d,
            Distribution::Normal(d) => d,
            Distribution::Lognormal(d) => d,
            Distribution::Exponential(d) => d,
            Distribution::Empirical(d) => d,
            Distribution::Constant(d) => d,
        }
    }
}

macro_rules! delegate {
    ($self:ident, $d:ident => $call:expr) => {
        match $self {
            Distribution::Linear($d) => $call,
            Distribution::Zigzag($d) => $call,
            Distribution::Normal($d) => $call,
            Distribution::Lognormal($d) => $call,
            Distribution::Exponential($d) => $call,
            Distribution::Empirical($d) => $call,
            Distribution::Constant($d) => $call,
        }
    };
}

impl UncertaintyDistribution for Distribution {
    fn cdf(&self, x: f64) -> f64 {
        delegate!(self, d => d.cdf(x))
    }
    #[inline]
    fn inverse_at(&self, level: BeliefLevel) -> f64 {
        delegate!(self, d => d.inverse_at(level))
    }
    fn chance_less_than(&self, x: f64) -> f64 {
        delegate!(self, d => d.chance_less_than(x))
    }
    fn smoothness_breaks(&self) -> Vec<f64> {
        delegate!(self, d => d.smoothness_breaks())
    }
    /// The family's expected value; [`crate::Error::NonFiniteValue`] when it overflows `f64`.
    fn expected_value(&self) -> Result<f64> {
        finite(
            "the expected value",
            delegate!(self, d => d.expected_value())?,
        )
    }
    /// The family's variance; [`crate::Error::NonFiniteValue`] when it overflows `f64`
    /// (`N(0, 1e308)`: `sigma^2` is past the largest float).
    fn variance(&self) -> Result<f64> {
        finite("the variance", delegate!(self, d => d.variance())?)
    }
}

/// `value` if finite, else [`crate::Error::NonFiniteValue`] naming `context`.
fn finite(context: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(crate::Error::NonFiniteValue { context, value })
    }
}

macro_rules! impl_from {
    ($($family:ident),*) => {$(
        impl From<$family> for Distribution {
            fn from(d: $family) -> Self {
                Distribution::$family(d)
            }
        }
    )*};
}
impl_from!(
    Linear,
    Zigzag,
    Normal,
    Lognormal,
    Exponential,
    Empirical,
    Constant
);

#[cfg(test)]
mod tests {
    use super::*;

    fn every_family() -> Vec<Distribution> {
        vec![
            Linear::new(1.0, 2.0).unwrap().into(),
            Zigzag::new(1.0, 2.0, 4.0).unwrap().into(),
            Normal::new(0.0, 1.0).unwrap().into(),
            Lognormal::new(0.0, 0.5).unwrap().into(),
            Exponential::new(0.5).unwrap().into(),
            Empirical::new(vec![(1.0, 0.1), (2.0, 0.5), (3.0, 0.9)])
                .unwrap()
                .into(),
            Constant::new(2.0).unwrap().into(),
        ]
    }

    #[test]
    fn a_nan_argument_gives_nan_never_a_chance() {
        for d in every_family() {
            for value in [
                d.cdf(f64::NAN),
                d.chance_at_most(f64::NAN),
                d.chance_less_than(f64::NAN),
                d.chance_at_least(f64::NAN),
            ] {
                assert!(value.is_nan(), "{d:?}: {value}");
            }
        }
    }

    #[test]
    fn an_overflowing_variance_is_an_error() {
        let d: Distribution = Normal::new(0.0, 1e308).unwrap().into();
        assert!(matches!(
            d.variance(),
            Err(crate::Error::NonFiniteValue { value, .. }) if value.is_infinite()
        ));
        assert_eq!(d.expected_value(), Ok(0.0));
    }
}
