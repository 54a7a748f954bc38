//! The distribution families of Section 2.1 of the paper and Liu's book.

use core::f64::consts::PI;

use crate::distribution::UncertaintyDistribution;
use crate::error::{Error, Moment, Result};
use crate::level::{BeliefLevel, logistic};

/// `sqrt(3) / pi`: the normal's inverse is `e + sigma * SQRT3_OVER_PI * ln(alpha / (1 - alpha))`.
const SQRT3_OVER_PI: f64 = 0.551_328_895_421_792_1;

/// The checked deserialisation of a family: serde reads its parameters into a private struct
/// (unknown fields refused) and the family is built by its validating `new`, so that a file
/// cannot make a distribution `new` would refuse. The first form declares the parameter
/// struct, the second reuses one (`Lognormal` reads `Normal`'s).
macro_rules! checked_deserialization {
    ($family:ident from $parameters:ident { $($field:ident: $kind:ty),+ }) => {
        #[cfg(feature = "serde")]
        #[derive(serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        struct $parameters {
            $($field: $kind),+
        }

        checked_deserialization!($family from $parameters($($field),+));
    };
    ($family:ident from $parameters:ident($($field:ident),+)) => {
        #[cfg(feature = "serde")]
        impl TryFrom<$parameters> for $family {
            type Error = Error;
            fn try_from(p: $parameters) -> Result<Self> {
                Self::new($(p.$field),+)
            }
        }
    };
}

/// A moment `value` if finite, else [`Error::NonFiniteValue`] naming `context` (a moment
/// past the largest `f64`, e.g. the variance of `N(0, 1e200)`).
pub(crate) fn moment(context: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NonFiniteValue { context, value })
    }
}

fn finite(family: &'static str, name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            family,
            name,
            value,
            reason: "must be finite",
        })
    }
}

fn positive(family: &'static str, name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            family,
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// The numbers a family computes from its parameters (`b - a`, `2 (b - a)`, `a + b`, the
/// zigzag's `a + 2b + c`) finite: `L(-1e308, 1e308)` was accepted and gave `Phi(0) = 0` (its
/// width overflows) and an infinite variance.
fn within_range(
    family: &'static str,
    name: &'static str,
    value: f64,
    derived: &[f64],
) -> Result<()> {
    if derived.iter().all(|d| d.is_finite()) {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            family,
            name,
            value,
            reason: "lies too far from the other parameters: their difference or sum overflows",
        })
    }
}

fn ordered(
    family: &'static str,
    (lower_name, lower): (&'static str, f64),
    (upper_name, upper): (&'static str, f64),
) -> Result<()> {
    if lower < upper {
        Ok(())
    } else {
        Err(Error::UnorderedParameters {
            family,
            lower_name,
            lower,
            upper_name,
            upper,
        })
    }
}

/// `integral` over an alpha-interval of length `width` on which the inverse runs linearly
/// from `start` to `end`, of `(inverse - mean)^2`.
fn linear_piece_second_moment(width: f64, start: f64, end: f64, mean: f64) -> f64 {
    let (p, q) = (start - mean, end - mean);
    width * (p * p + p * q + q * q) / 3.0
}

/// `sin(pi x)` for `x` in [0, 1], accurate near `x = 1` where `sin(x * PI)` is not.
fn sin_pi(x: f64) -> f64 {
    if x > 0.5 {
        (PI * (1.0 - x)).sin()
    } else {
        (PI * x).sin()
    }
}

/// `y / sin(y)` with `y = pi x`, `x` in [0, 1).
fn y_over_sin_y(x: f64) -> f64 {
    if x == 0.0 { 1.0 } else { PI * x / sin_pi(x) }
}

// ---------------------------------------------------------------------------------------

/// Linear uncertain variable `L(a, b)` (Definition 4): `Phi(x) = (x - a) / (b - a)` on
/// `[a, b]`, inverse `(1 - alpha) a + alpha b`, `E = (a + b) / 2`, `V = (b - a)^2 / 12`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "LinearParameters"))]
pub struct Linear {
    a: f64,
    b: f64,
}

checked_deserialization!(Linear from LinearParameters { a: f64, b: f64 });

impl Linear {
    /// `L(a, b)`; an error unless both are finite, `a < b`, and `b - a` and `a + b` are finite.
    pub fn new(a: f64, b: f64) -> Result<Self> {
        finite("linear", "a", a)?;
        finite("linear", "b", b)?;
        ordered("linear", ("a", a), ("b", b))?;
        within_range("linear", "b", b, &[b - a, a + b])?;
        Ok(Self { a, b })
    }
    /// The lower end `a`.
    pub fn a(&self) -> f64 {
        self.a
    }
    /// The upper end `b`.
    pub fn b(&self) -> f64 {
        self.b
    }
    /// The width `b - a`.
    pub fn width(&self) -> f64 {
        self.b - self.a
    }
}

impl UncertaintyDistribution for Linear {
    fn cdf(&self, x: f64) -> f64 {
        if x <= self.a {
            0.0
        } else if x >= self.b {
            1.0
        } else {
            (x - self.a) / (self.b - self.a)
        }
    }
    #[inline]
    fn inverse_at(&self, level: BeliefLevel) -> f64 {
        level.complement() * self.a + level.alpha() * self.b
    }
    fn expected_value(&self) -> Result<f64> {
        moment("the expected value", 0.5 * (self.a + self.b))
    }
    /// `(b - a)^2 / 12`; [`Error::NonFiniteValue`] when it overflows `f64`.
    fn variance(&self) -> Result<f64> {
        let w = self.width();
        moment("the variance", w * w / 12.0)
    }
}

// ---------------------------------------------------------------------------------------

/// Zigzag uncertain variable `Z(a, b, c)`: `Phi` rises linearly from 0 at `a` to 1/2 at `b`
/// and to 1 at `c`; `E = (a + 2b + c) / 4`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "ZigzagParameters"))]
pub struct Zigzag {
    a: f64,
    b: f64,
    c: f64,
}

checked_deserialization!(Zigzag from ZigzagParameters { a: f64, b: f64, c: f64 });

impl Zigzag {
    /// `Z(a, b, c)`; an error unless all are finite, `a < b < c`, and `2 (b - a)`, `2 (c - b)`
    /// and `a + 2b + c` are finite.
    pub fn new(a: f64, b: f64, c: f64) -> Result<Self> {
        finite("zigzag", "a", a)?;
        finite("zigzag", "b", b)?;
        finite("zigzag", "c", c)?;
        ordered("zigzag", ("a", a), ("b", b))?;
        ordered("zigzag", ("b", b), ("c", c))?;
        within_range(
            "zigzag",
            "c",
            c,
            &[2.0 * (b - a), 2.0 * (c - b), c - a, a + 2.0 * b + c],
        )?;
        Ok(Self { a, b, c })
    }
    /// `a`, where `Phi` leaves 0.
    pub fn a(&self) -> f64 {
        self.a
    }
    /// `b`, where `Phi = 1/2`.
    pub fn b(&self) -> f64 {
        self.b
    }
    /// `c`, where `Phi` reaches 1.
    pub fn c(&self) -> f64 {
        self.c
    }
}

impl UncertaintyDistribution for Zigzag {
    fn cdf(&self, x: f64) -> f64 {
        if x.is_nan() {
            x
        } else if x <= self.a {
            0.0
        } else if x <= self.b {
            (x - self.a) / (2.0 * (self.b - self.a))
        } else if x < self.c {
            (x + self.c - 2.0 * self.b) / (2.0 * (self.c - self.b))
        } else {
            1.0
        }
    }
    #[inline]
    fn inverse_at(&self, level: BeliefLevel) -> f64 {
        let alpha = level.alpha();
        if alpha < 0.5 {
            (1.0 - 2.0 * alpha) * self.a + 2.0 * alpha * self.b
        } else {
            let complement = level.complement();
            2.0 * complement * self.b + (1.0 - 2.0 * complement) * self.c
        }
    }
    fn smoothness_breaks(&self) -> Vec<f64> {
        vec![0.5]
    }
    fn expected_value(&self) -> Result<f64> {
        moment(
            "the expected value",
            0.25 * (self.a + 2.0 * self.b + self.c),
        )
    }
    /// [`Error::NonFiniteValue`] when it overflows `f64`.
    fn variance(&self) -> Result<f64> {
        let mean = 0.25 * (self.a + 2.0 * self.b + self.c);
        moment(
            "the variance",
            linear_piece_second_moment(0.5, self.a, self.b, mean)
                + linear_piece_second_moment(0.5, self.b, self.c, mean),
        )
    }
}

// ---------------------------------------------------------------------------------------

/// Liu's normal uncertain variable `N(e, sigma)` (Definition 5):
/// `Phi(x) = 1 / (1 + exp(pi (e - x) / (sqrt(3) sigma)))`, inverse
/// `e + sigma sqrt(3) / pi ln(alpha / (1 - alpha))`, `E = e`, `V = sigma^2`.
///
/// This is a **logistic** curve, not the Gaussian of probability theory: its tails are
/// exponential, and the value at `e + sigma` is `0.860`, not `0.841`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "NormalParameters"))]
pub struct Normal {
    e: f64,
    sigma: f64,
}

checked_deserialization!(Normal from NormalParameters { e: f64, sigma: f64 });

impl Normal {
    /// `N(e, sigma)`; an error unless `e` is finite and `sigma` finite and > 0.
    pub fn new(e: f64, sigma: f64) -> Result<Self> {
        finite("normal", "e", e)?;
        positive("normal", "sigma", sigma)?;
        Ok(Self { e, sigma })
    }
    /// The expected value `e`.
    pub fn e(&self) -> f64 {
        self.e
    }
    /// The standard deviation `sigma`.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }
}

impl UncertaintyDistribution for Normal {
    fn cdf(&self, x: f64) -> f64 {
        logistic((x - self.e) / (SQRT3_OVER_PI * self.sigma))
    }
    #[inline]
    fn inverse_at(&self, level: BeliefLevel) -> f64 {
        self.e + self.sigma * SQRT3_OVER_PI * level.log_odds()
    }
    fn expected_value(&self) -> Result<f64> {
        Ok(self.e)
    }
    /// `sigma^2`; [`Error::NonFiniteValue`] when it overflows `f64` (`N(0, 1e200)`).
    fn variance(&self) -> Result<f64> {
        moment("the variance", self.sigma * self.sigma)
    }
}

// ---------------------------------------------------------------------------------------

/// Lognormal uncertain variable `LOGN(e, sigma)`: `exp(xi)` for `xi ~ N(e, sigma)`.
///
/// Inverse `exp(e + k ln(alpha / (1 - alpha)))` with `k = sqrt(3) sigma / pi`;
/// `E = exp(e) k pi / sin(k pi)`, finite only for `k < 1` (`sigma < pi / sqrt(3)`);
/// `V = exp(2e) (2 k pi / sin(2 k pi) - (k pi / sin(k pi))^2)`, finite only for `k < 1/2`.
/// Outside those ranges the moments return [`Error::InfiniteMoment`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "NormalParameters"))]
pub struct Lognormal {
    e: f64,
    sigma: f64,
}

checked_deserialization!(Lognormal from NormalParameters(e, sigma));

/// Coefficients `c_n` of `y / sin y = sum c_n y^(2n)`, `c_n = 2 (2^(2n-1) - 1) |B_2n| / (2n)!`.
const Y_OVER_SIN_Y: [f64; 8] = [
    1.0,
    1.0 / 6.0,
    7.0 / 360.0,
    31.0 / 15_120.0,
    127.0 / 604_800.0,
    73.0 / 3_421_440.0,
    1_414_477.0 / 653_837_184_000.0,
    8_191.0 / 37_362_124_800.0,
];

/// `2y / sin(2y) - (y / sin y)^2` with `y = pi x`, without the cancellation of the direct
/// formula for small `y` (where it is about `y^2 / 3`).
fn lognormal_variance_factor(x: f64) -> f64 {
    let y = PI * x;
    if y < 0.1 {
        let y2 = y * y;
        // sum_n (4^n c_n - sum_{i+j=n} c_i c_j) y^(2n), n >= 1.
        let mut total = 0.0;
        let mut power = 1.0;
        let mut four_n = 1.0;
        for n in 1..Y_OVER_SIN_Y.len() {
            power *= y2;
            four_n *= 4.0;
            let square: f64 = (0..=n).map(|i| Y_OVER_SIN_Y[i] * Y_OVER_SIN_Y[n - i]).sum();
            total += (four_n * Y_OVER_SIN_Y[n] - square) * power;
        }
        total
    } else {
        let single = y_over_sin_y(x);
        y_over_sin_y(2.0 * x) - single * single
    }
}

impl Lognormal {
    /// `LOGN(e, sigma)`; an error unless `e` is finite and `sigma` finite and > 0.
    pub fn new(e: f64, sigma: f64) -> Result<Self> {
        finite("lognormal", "e", e)?;
        positive("lognormal", "sigma", sigma)?;
        Ok(Self { e, sigma })
    }
    /// The log-scale location `e`.
    pub fn e(&self) -> f64 {
        self.e
    }
    /// The log-scale `sigma`.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }
    /// `k = sqrt(3) sigma / pi`.
    fn k(&self) -> f64 {
        SQRT3_OVER_PI * self.sigma
    }
}

impl UncertaintyDistribution for Lognormal {
    fn cdf(&self, x: f64) -> f64 {
        if x <= 0.0 {
            0.0
        } else {
            logistic((x.ln() - self.e) / (SQRT3_OVER_PI * self.sigma))
        }
    }
    #[inline]
    fn inverse_at(&self, level: BeliefLevel) -> f64 {
        (self.e + self.k() * level.log_odds()).exp()
    }
    fn expected_value(&self) -> Result<f64> {
        let k = self.k();
        if k >= 1.0 {
            return Err(Error::InfiniteMoment {
                moment: Moment::ExpectedValue,
                family: "lognormal",
                parameter: "sigma",
                value: self.sigma,
                limit: 1.0 / SQRT3_OVER_PI,
            });
        }
        moment("the expected value", self.e.exp() * y_over_sin_y(k))
    }
    fn variance(&self) -> Result<f64> {
        let k = self.k();
        if k >= 0.5 {
            return Err(Error::InfiniteMoment {
                moment: Moment::Variance,
                family: "lognormal",
                parameter: "sigma",
                value: self.sigma,
                limit: 0.5 / SQRT3_OVER_PI,
            });
        }
        moment(
            "the variance",
            (2.0 * self.e).exp() * lognormal_variance_factor(k),
        )
    }
}

// ---------------------------------------------------------------------------------------

/// Exponential uncertain variable `E(lambda)` as the paper uses it:
/// `Phi(x) = 1 - exp(-lambda x)` for `x > 0` (0 otherwise), inverse `-ln(1 - alpha) / lambda`,
/// `E = 1 / lambda`, `V = 1 / lambda^2`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "ExponentialParameters"))]
pub struct Exponential {
    lambda: f64,
}

checked_deserialization!(Exponential from ExponentialParameters { lambda: f64 });

impl Exponential {
    /// `E(lambda)`; an error unless `lambda` is finite and > 0.
    pub fn new(lambda: f64) -> Result<Self> {
        positive("exponential", "lambda", lambda)?;
        Ok(Self { lambda })
    }
    /// The rate `lambda`.
    pub fn lambda(&self) -> f64 {
        self.lambda
    }
}

impl UncertaintyDistribution for Exponential {
    fn cdf(&self, x: f64) -> f64 {
        if x.is_nan() {
            x
        } else if x <= 0.0 {
            0.0
        } else {
            -(-self.lambda * x).exp_m1()
        }
    }
    #[inline]
    fn inverse_at(&self, level: BeliefLevel) -> f64 {
        // -ln(1 - alpha): ln_1p for small alpha, the stored complement near 1.
        let alpha = level.alpha();
        let minus_log_complement = if alpha < 0.5 {
            -(-alpha).ln_1p()
        } else {
            -level.complement().ln()
        };
        minus_log_complement / self.lambda
    }
    /// `1 / lambda`; [`Error::NonFiniteValue`] when it overflows `f64`.
    fn expected_value(&self) -> Result<f64> {
        moment("the expected value", 1.0 / self.lambda)
    }
    /// `1 / lambda^2`; [`Error::NonFiniteValue`] when it overflows `f64`.
    fn variance(&self) -> Result<f64> {
        moment("the variance", 1.0 / (self.lambda * self.lambda))
    }
}

// ---------------------------------------------------------------------------------------

/// Liu's empirical uncertainty distribution from expert points `(x_i, alpha_i)` with
/// `x_1 < x_2 < ... < x_n` and `0 <= alpha_1 <= ... <= alpha_n <= 1`: `Phi = 0` below `x_1`,
/// linear interpolation between the points, `Phi = 1` from `x_n` on.
///
/// `E = alpha_1 x_1 + sum_i (alpha_{i+1} - alpha_i) (x_i + x_{i+1}) / 2 + (1 - alpha_n) x_n`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "EmpiricalParameters"))]
pub struct Empirical {
    points: Vec<(f64, f64)>,
}

checked_deserialization!(Empirical from EmpiricalParameters { points: Vec<(f64, f64)> });

impl Empirical {
    /// From the expert points `(x_i, alpha_i)`; an error unless there are at least two,
    /// all finite, `x` strictly increasing and `alpha` non-decreasing within [0, 1].
    pub fn new(points: Vec<(f64, f64)>) -> Result<Self> {
        if points.len() < 2 {
            return Err(Error::TooFewPoints {
                what: "an empirical distribution",
                needed: 2,
                found: points.len(),
            });
        }
        for (index, &(x, alpha)) in points.iter().enumerate() {
            let invalid = |reason| Error::InvalidPoint {
                index,
                x,
                alpha,
                reason,
            };
            if !x.is_finite() {
                return Err(invalid("x must be finite"));
            }
            if !(0.0..=1.0).contains(&alpha) {
                return Err(invalid("alpha must be in [0, 1]"));
            }
            if index > 0 {
                let (previous_x, previous_alpha) = points[index - 1];
                if x <= previous_x {
                    return Err(invalid("x must be strictly increasing"));
                }
                if alpha < previous_alpha {
                    return Err(invalid("alpha must be non-decreasing"));
                }
            }
        }
        Ok(Self { points })
    }
    /// The expert points `(x_i, alpha_i)`.
    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }
    fn first(&self) -> (f64, f64) {
        self.points[0]
    }
    fn last(&self) -> (f64, f64) {
        self.points[self.points.len() - 1]
    }
    /// Linear interpolation of `alpha` at `x` in `[x_1, x_n]`.
    fn interpolate(&self, x: f64) -> f64 {
        // First point with x_i > x; the segment is [i - 1, i].
        let upper = self
            .points
            .partition_point(|&(xi, _)| xi <= x)
            .clamp(1, self.points.len() - 1);
        let (x0, a0) = self.points[upper - 1];
        let (x1, a1) = self.points[upper];
        a0 + (a1 - a0) * ((x - x0) / (x1 - x0)).clamp(0.0, 1.0)
    }
}

impl UncertaintyDistribution for Empirical {
    fn cdf(&self, x: f64) -> f64 {
        if x.is_nan() {
            x
        } else if x < self.first().0 {
            0.0
        } else if x >= self.last().0 {
            1.0
        } else {
            self.interpolate(x)
        }
    }
    fn chance_less_than(&self, x: f64) -> f64 {
        if x.is_nan() {
            x
        } else if x <= self.first().0 {
            0.0
        } else if x > self.last().0 {
            1.0
        } else {
            self.interpolate(x)
        }
    }
    fn inverse_at(&self, level: BeliefLevel) -> f64 {
        let alpha = level.alpha();
        let (x_first, alpha_first) = self.first();
        let (x_last, alpha_last) = self.last();
        if alpha <= alpha_first {
            return x_first;
        }
        if alpha > alpha_last {
            return x_last;
        }
        // First point with alpha_i >= alpha; alpha_{i-1} < alpha there, so the segment
        // [i - 1, i] is not flat.
        let upper = self
            .points
            .partition_point(|&(_, ai)| ai < alpha)
            .clamp(1, self.points.len() - 1);
        let (x0, a0) = self.points[upper - 1];
        let (x1, a1) = self.points[upper];
        x0 + (x1 - x0) * ((alpha - a0) / (a1 - a0)).clamp(0.0, 1.0)
    }
    fn smoothness_breaks(&self) -> Vec<f64> {
        self.points
            .iter()
            .map(|&(_, alpha)| alpha)
            .filter(|alpha| *alpha > 0.0 && *alpha < 1.0)
            .collect()
    }
    fn expected_value(&self) -> Result<f64> {
        let (x_first, alpha_first) = self.first();
        let (x_last, alpha_last) = self.last();
        let inner: f64 = self
            .points
            .windows(2)
            .map(|w| (w[1].1 - w[0].1) * 0.5 * (w[0].0 + w[1].0))
            .sum();
        moment(
            "the expected value",
            alpha_first * x_first + inner + (1.0 - alpha_last) * x_last,
        )
    }
    fn variance(&self) -> Result<f64> {
        let mean = self.expected_value()?;
        let (x_first, alpha_first) = self.first();
        let (x_last, alpha_last) = self.last();
        let inner: f64 = self
            .points
            .windows(2)
            .map(|w| linear_piece_second_moment(w[1].1 - w[0].1, w[0].0, w[1].0, mean))
            .sum();
        let below = x_first - mean;
        let above = x_last - mean;
        moment(
            "the variance",
            alpha_first * below * below + inner + (1.0 - alpha_last) * above * above,
        )
    }
}

// ---------------------------------------------------------------------------------------

/// A constant `c` as an uncertain variable: `Phi(x) = 0` for `x < c`, 1 from `c` on;
/// `E = c`, `V = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "ConstantParameters"))]
pub struct Constant {
    value: f64,
}

checked_deserialization!(Constant from ConstantParameters { value: f64 });

impl Constant {
    /// The constant `value`; an error unless it is finite.
    pub fn new(value: f64) -> Result<Self> {
        finite("constant", "value", value)?;
        Ok(Self { value })
    }
    /// The value.
    pub fn value(&self) -> f64 {
        self.value
    }
}

impl UncertaintyDistribution for Constant {
    fn cdf(&self, x: f64) -> f64 {
        if x.is_nan() {
            x
        } else if x < self.value {
            0.0
        } else {
            1.0
        }
    }
    fn chance_less_than(&self, x: f64) -> f64 {
        if x.is_nan() {
            x
        } else if x <= self.value {
            0.0
        } else {
            1.0
        }
    }
    #[inline]
    fn inverse_at(&self, _level: BeliefLevel) -> f64 {
        self.value
    }
    fn expected_value(&self) -> Result<f64> {
        Ok(self.value)
    }
    fn variance(&self) -> Result<f64> {
        Ok(0.0)
    }
}
