//! Uncertain statistics: Liu's principle of least squares.
//!
//! Given expert data `(x_i, alpha_i)` (an expert believes `xi <= x_i` with degree
//! `alpha_i`), the parameters `theta` of a family are those that minimise
//! `sum_i (Phi(x_i | theta) - alpha_i)^2` (Liu, *Uncertainty Theory*, Ch. 16; the paper's
//! Section 3 cites it for the expert distributions).
//!
//! Method: a closed-form start from a linearisation that is exact for exact data (the
//! logit of `alpha` is linear in `x` for a normal, in `ln x` for a lognormal; `x` is linear
//! in `alpha` for linear and zigzag; `-ln(1 - alpha)` is proportional to `x` for an
//! exponential), then Levenberg-Marquardt on the true objective, in unconstrained
//! coordinates (`ln sigma`, `ln lambda`, `ln(b - a)`, ..) so every iterate is a valid
//! distribution. The Jacobian is by central differences; the damped normal equations are
//! solved by faer's Cholesky factorisation. Data whose largest `|x|` lies below 2^-10 or at
//! or above 2^40 is fitted in units of a power of two near it (exact, so the fit is that of
//! the data) and the parameters scaled back: the same relative accuracy at 1e300 or 1e-300,
//! where the regression's squares would overflow or underflow in `f64`.
//!
//! ```
//! use skyfront_uncertain::fit::{Family, least_squares};
//! use skyfront_uncertain::{Distribution, Normal, UncertaintyDistribution};
//! let truth = Normal::new(4.39, 1.23)?;
//! let data: Vec<(f64, f64)> = [2.0, 3.5, 4.0, 5.0, 7.0].iter().map(|&x| (x, truth.cdf(x))).collect();
//! let fit = least_squares(Family::Normal, &data)?;
//! let Distribution::Normal(found) = fit.distribution else { unreachable!() };
//! assert!((found.e() - 4.39).abs() < 1e-8 && (found.sigma() - 1.23).abs() < 1e-8);
//! # Ok::<(), skyfront_uncertain::Error>(())
//! ```

use faer::Mat;
use faer::prelude::Solve;

use crate::distribution::{Distribution, UncertaintyDistribution};
use crate::error::{Error, Result};
use crate::families::{Exponential, Linear, Lognormal, Normal, Zigzag};

/// `sqrt(3) / pi`.
const SQRT3_OVER_PI: f64 = 0.551_328_895_421_792_1;

/// A family whose parameters can be fitted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[non_exhaustive]
pub enum Family {
    /// `L(a, b)`.
    Linear,
    /// `Z(a, b, c)`.
    Zigzag,
    /// `N(e, sigma)`.
    Normal,
    /// `LOGN(e, sigma)`.
    Lognormal,
    /// `E(lambda)`.
    Exponential,
}

impl Family {
    /// The family name.
    pub fn name(self) -> &'static str {
        match self {
            Family::Linear => "linear",
            Family::Zigzag => "zigzag",
            Family::Normal => "normal",
            Family::Lognormal => "lognormal",
            Family::Exponential => "exponential",
        }
    }

    /// The number of parameters.
    pub fn parameter_count(self) -> usize {
        match self {
            Family::Exponential => 1,
            Family::Linear | Family::Normal | Family::Lognormal => 2,
            Family::Zigzag => 3,
        }
    }

    /// The distribution for unconstrained coordinates `theta`.
    fn build(self, theta: &[f64]) -> Result<Distribution> {
        Ok(match self {
            Family::Normal => Normal::new(theta[0], theta[1].exp())?.into(),
            Family::Lognormal => Lognormal::new(theta[0], theta[1].exp())?.into(),
            Family::Exponential => Exponential::new(theta[0].exp())?.into(),
            Family::Linear => Linear::new(theta[0], theta[0] + theta[1].exp())?.into(),
            Family::Zigzag => {
                let b = theta[0] + theta[1].exp();
                Zigzag::new(theta[0], b, b + theta[2].exp())?.into()
            }
        })
    }
}

/// Settings of the least-squares iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FitOptions {
    /// Maximum Levenberg-Marquardt iterations (default 200).
    pub max_iterations: usize,
    /// Stop when the sum of squares decreases by less than this fraction (default 1e-14).
    pub relative_tolerance: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            relative_tolerance: 1e-14,
        }
    }
}

impl FitOptions {
    /// An error unless `max_iterations >= 1` and the tolerance is finite and >= 0.
    pub fn validate(&self) -> Result<()> {
        if self.max_iterations == 0 {
            return Err(Error::InvalidParameter {
                family: "fit options",
                name: "max_iterations",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        if !(self.relative_tolerance.is_finite() && self.relative_tolerance >= 0.0) {
            return Err(Error::InvalidParameter {
                family: "fit options",
                name: "relative_tolerance",
                value: self.relative_tolerance,
                reason: "must be finite and >= 0",
            });
        }
        Ok(())
    }
}

/// The result of a least-squares fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The fitted distribution.
    pub distribution: Distribution,
    /// `sum_i (Phi(x_i) - alpha_i)^2` at the fit.
    pub sum_of_squares: f64,
    /// Levenberg-Marquardt iterations used.
    pub iterations: usize,
}

/// Fits `family` to the expert points `(x_i, alpha_i)` with the default [`FitOptions`].
///
/// # Errors
/// [`Error::InvalidPoint`] for a non-finite `x` or an `alpha` outside [0, 1];
/// [`Error::TooFewPoints`] for fewer points than parameters; [`Error::Underdetermined`]
/// when the data cannot fix the parameters (all `x` equal, too few points with
/// `0 < alpha < 1`, belief degrees that do not increase with `x`);
/// [`Error::FitNotConverged`].
pub fn least_squares(family: Family, points: &[(f64, f64)]) -> Result<Fit> {
    least_squares_with(family, points, &FitOptions::default())
}

/// [`least_squares`] with explicit options.
///
/// # Errors
/// As [`least_squares`]; [`Error::InvalidParameter`] for invalid options.
pub fn least_squares_with(
    family: Family,
    points: &[(f64, f64)],
    options: &FitOptions,
) -> Result<Fit> {
    options.validate()?;
    for (index, &(x, alpha)) in points.iter().enumerate() {
        if !x.is_finite() || !(0.0..=1.0).contains(&alpha) {
            return Err(Error::InvalidPoint {
                index,
                x,
                alpha,
                reason: "x must be finite and alpha in [0, 1]",
            });
        }
    }
    let needed = family.parameter_count();
    if points.len() < needed {
        return Err(Error::TooFewPoints {
            what: "a least-squares fit",
            needed,
            found: points.len(),
        });
    }
    let factor = scale_factor(family, points);
    if factor == 1.0 {
        let start = initial_guess(family, points)?;
        return levenberg_marquardt(family, points, start, options);
    }
    // Data far from 1 in magnitude (1e300, 1e-300) is fitted in units of `factor`, a power
    // of two (so the scaled x are exact), and the parameters scaled back: in f64 the
    // regression's squares would overflow or underflow, and the iteration's steps (1e-6 of
    // a parameter, at least 1e-6) would not fit the data's scale.
    let scaled: Vec<(f64, f64)> = points.iter().map(|&(x, a)| (x / factor, a)).collect();
    let start = initial_guess(family, &scaled)?;
    let fit = levenberg_marquardt(family, &scaled, start, options)?;
    let distribution = scale_back(&fit.distribution, factor)?;
    let mut residual = vec![0.0; points.len()];
    Ok(Fit {
        sum_of_squares: residuals(&distribution, points, &mut residual),
        distribution,
        iterations: fit.iterations,
    })
}

/// Below this largest `|x|` or at and above [`SCALE_ABOVE`], a location-scale family is fitted
/// in scaled units ([`scale_factor`]).
const SCALE_BELOW: f64 = 1.0 / 1024.0;

/// See [`SCALE_BELOW`].
const SCALE_ABOVE: f64 = 1_099_511_627_776.0; // 2^40

/// The power of two `2^k` with the largest `|x|` of `points` in `[2^k, 2^(k + 1))` when that
/// `|x|` lies below [`SCALE_BELOW`] or at or above [`SCALE_ABOVE`] (and is not 0), else 1.
/// Always 1 for the lognormal family, which is fitted in `ln x`.
fn scale_factor(family: Family, points: &[(f64, f64)]) -> f64 {
    if family == Family::Lognormal {
        return 1.0;
    }
    let largest = points.iter().map(|p| p.0.abs()).fold(0.0, f64::max);
    if largest == 0.0 || (SCALE_BELOW..SCALE_ABOVE).contains(&largest) {
        return 1.0;
    }
    // The exponent of `largest` (subnormals included: `log2` is exact enough to round down
    // to the right integer, and a value one off still scales into [0.5, 4)).
    let exponent = largest.log2().floor() as i32;
    2f64.powi(exponent.clamp(-1074, 1023))
}

/// `distribution`, fitted to x scaled by `1 / factor`, in the units of the data.
fn scale_back(distribution: &Distribution, factor: f64) -> Result<Distribution> {
    Ok(match distribution {
        Distribution::Normal(n) => Normal::new(n.e() * factor, n.sigma() * factor)?.into(),
        Distribution::Linear(l) => Linear::new(l.a() * factor, l.b() * factor)?.into(),
        Distribution::Zigzag(z) => {
            Zigzag::new(z.a() * factor, z.b() * factor, z.c() * factor)?.into()
        }
        Distribution::Exponential(e) => Exponential::new(e.lambda() / factor)?.into(),
        other => other.clone(),
    })
}

/// Slope and intercept of the least-squares line `y = intercept + slope x`; `None` when
/// the `x` values are all equal (or fewer than two).
fn regression(pairs: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = pairs.len() as f64;
    if pairs.len() < 2 {
        return None;
    }
    let mean_x = pairs.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = pairs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pairs.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    let sxy: f64 = pairs.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    let scale = pairs.iter().map(|p| p.0.abs()).fold(0.0, f64::max).max(1.0);
    if sxx <= (1e-12 * scale).powi(2) * n {
        return None;
    }
    let slope = sxy / sxx;
    Some((slope, mean_y - slope * mean_x))
}

fn interior(points: &[(f64, f64)]) -> impl Iterator<Item = (f64, f64)> + '_ {
    points
        .iter()
        .copied()
        .filter(|&(_, alpha)| alpha > 0.0 && alpha < 1.0)
}

fn underdetermined(family: Family, reason: &'static str) -> Error {
    Error::Underdetermined {
        family: family.name(),
        reason,
    }
}

const NOT_INCREASING: &str = "the belief degrees do not increase with x";
const TOO_FEW_DISTINCT: &str = "fewer distinct x with 0 < alpha < 1 than parameters";

/// Unconstrained start coordinates, exact for exact data.
fn initial_guess(family: Family, points: &[(f64, f64)]) -> Result<Vec<f64>> {
    let logit = |alpha: f64| alpha.ln() - (-alpha).ln_1p();
    match family {
        Family::Normal | Family::Lognormal => {
            let pairs: Vec<(f64, f64)> = interior(points)
                .filter(|&(x, _)| family == Family::Normal || x > 0.0)
                .map(|(x, alpha)| {
                    let u = if family == Family::Normal { x } else { x.ln() };
                    (u, logit(alpha))
                })
                .collect();
            // logit(alpha) = (u - e) / (k sigma), k = sqrt(3) / pi.
            let (slope, intercept) =
                regression(&pairs).ok_or_else(|| underdetermined(family, TOO_FEW_DISTINCT))?;
            if slope <= 0.0 {
                return Err(underdetermined(family, NOT_INCREASING));
            }
            Ok(vec![
                -intercept / slope,
                (1.0 / (slope * SQRT3_OVER_PI)).ln(),
            ])
        }
        Family::Exponential => {
            // -ln(1 - alpha) = lambda x, through the origin.
            let (sxy, sxx) = interior(points)
                .filter(|&(x, _)| x > 0.0)
                .fold((0.0, 0.0), |(sxy, sxx), (x, alpha)| {
                    (sxy - x * (-alpha).ln_1p(), sxx + x * x)
                });
            if sxx == 0.0 {
                return Err(underdetermined(
                    family,
                    "no point with x > 0 and 0 < alpha < 1",
                ));
            }
            Ok(vec![(sxy / sxx).ln()])
        }
        Family::Linear => {
            // x = a + (b - a) alpha.
            let pairs: Vec<(f64, f64)> = interior(points).map(|(x, a)| (a, x)).collect();
            let (slope, intercept) =
                regression(&pairs).ok_or_else(|| underdetermined(family, TOO_FEW_DISTINCT))?;
            if slope <= 0.0 {
                return Err(underdetermined(family, NOT_INCREASING));
            }
            Ok(vec![intercept, slope.ln()])
        }
        Family::Zigzag => {
            let pairs: Vec<(f64, f64)> = interior(points).map(|(x, a)| (a, x)).collect();
            let distinct_x = {
                let mut xs: Vec<f64> = pairs.iter().map(|p| p.1).collect();
                xs.sort_by(f64::total_cmp);
                xs.dedup();
                xs.len()
            };
            if distinct_x < 3 {
                return Err(underdetermined(family, TOO_FEW_DISTINCT));
            }
            let lower: Vec<(f64, f64)> = pairs.iter().copied().filter(|p| p.0 <= 0.5).collect();
            let upper: Vec<(f64, f64)> = pairs.iter().copied().filter(|p| p.0 >= 0.5).collect();
            // Lower half: x = a + 2 (b - a) alpha; upper: x = (2b - c) + 2 (c - b) alpha.
            let (a, b, c) = match (regression(&lower), regression(&upper)) {
                (Some((sl, il)), Some((su, iu))) => {
                    (il, 0.5 * (il + 0.5 * sl + iu + 0.5 * su), iu + su)
                }
                _ => {
                    let (slope, intercept) = regression(&pairs)
                        .ok_or_else(|| underdetermined(family, TOO_FEW_DISTINCT))?;
                    (intercept, intercept + 0.5 * slope, intercept + slope)
                }
            };
            if !(a < b && b < c) {
                return Err(underdetermined(family, NOT_INCREASING));
            }
            Ok(vec![a, (b - a).ln(), (c - b).ln()])
        }
    }
}

fn residuals(distribution: &Distribution, points: &[(f64, f64)], out: &mut [f64]) -> f64 {
    let mut total = 0.0;
    for (r, &(x, alpha)) in out.iter_mut().zip(points) {
        *r = distribution.cdf(x) - alpha;
        total += *r * *r;
    }
    total
}

fn levenberg_marquardt(
    family: Family,
    points: &[(f64, f64)],
    mut theta: Vec<f64>,
    options: &FitOptions,
) -> Result<Fit> {
    let n = points.len();
    let p = theta.len();
    let mut current = family.build(&theta)?;
    let mut r = vec![0.0; n];
    let mut sum_of_squares = residuals(&current, points, &mut r);
    let mut jacobian = Mat::<f64>::zeros(n, p);
    let mut trial_r = vec![0.0; n];
    let mut plus = vec![0.0; n];
    let mut minus = vec![0.0; n];
    let mut damping = 1e-3;
    for iteration in 0..options.max_iterations {
        if sum_of_squares == 0.0 {
            return Ok(Fit {
                distribution: current,
                sum_of_squares,
                iterations: iteration,
            });
        }
        // Central-difference Jacobian of the residuals.
        for j in 0..p {
            let step = 1e-6 * theta[j].abs().max(1.0);
            let mut shifted = theta.clone();
            shifted[j] = theta[j] + step;
            residuals(&family.build(&shifted)?, points, &mut plus);
            shifted[j] = theta[j] - step;
            residuals(&family.build(&shifted)?, points, &mut minus);
            for i in 0..n {
                jacobian[(i, j)] = (plus[i] - minus[i]) / (2.0 * step);
            }
        }
        let normal = jacobian.transpose() * &jacobian;
        let gradient = Mat::<f64>::from_fn(p, 1, |j, _| {
            (0..n).map(|i| jacobian[(i, j)] * r[i]).sum::<f64>()
        });
        if (0..p).any(|j| normal[(j, j)] == 0.0) {
            return Err(underdetermined(
                family,
                "a parameter does not affect any residual",
            ));
        }
        let mut accepted = false;
        for _ in 0..40 {
            let damped = Mat::<f64>::from_fn(p, p, |i, j| {
                normal[(i, j)]
                    + if i == j {
                        damping * normal[(i, i)]
                    } else {
                        0.0
                    }
            });
            let Ok(cholesky) = damped.llt(faer::Side::Lower) else {
                damping *= 10.0;
                continue;
            };
            let step = cholesky.solve(&gradient);
            let trial: Vec<f64> = (0..p).map(|j| theta[j] - step[(j, 0)]).collect();
            let Ok(candidate) = family.build(&trial) else {
                damping *= 10.0;
                continue;
            };
            let trial_sum = residuals(&candidate, points, &mut trial_r);
            if trial_sum < sum_of_squares {
                let decrease = sum_of_squares - trial_sum;
                theta = trial;
                current = candidate;
                core::mem::swap(&mut r, &mut trial_r);
                sum_of_squares = trial_sum;
                damping = (damping * 0.1).max(1e-12);
                accepted = true;
                if decrease <= options.relative_tolerance * (sum_of_squares + decrease) {
                    return Ok(Fit {
                        distribution: current,
                        sum_of_squares,
                        iterations: iteration + 1,
                    });
                }
                break;
            }
            damping *= 10.0;
        }
        if !accepted {
            // No damped step decreases the objective: a (local) minimum to rounding.
            return Ok(Fit {
                distribution: current,
                sum_of_squares,
                iterations: iteration + 1,
            });
        }
    }
    Err(Error::FitNotConverged {
        family: family.name(),
        iterations: options.max_iterations,
    })
}
