//! Variation operators for real-coded genetic algorithms: simulated binary crossover (SBX,
//! Deb and Agrawal 1995) and polynomial mutation (Deb and Goyal 1996), both in the
//! bound-aware forms pymoo 0.6 uses, with pymoo's defaults.
//!
//! Parameters are plain structs ([`SbxParams`], [`PolynomialMutationParams`]); a validated
//! operator ([`Sbx`], [`PolynomialMutation`]) is built from them once and then applied without
//! re-checking.

use std::hint::select_unpredictable;

use rand::Rng;

use crate::error::{MooError, Result};
use crate::population::copy_row;
use crate::problem::Bounds;

/// Parents closer than this in a variable are not crossed in it (pymoo's `eps`).
const SBX_MIN_DISTANCE: f64 = 1e-14;

/// Parameters of simulated binary crossover. Defaults are pymoo's NSGA-II defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct SbxParams {
    /// Probability that a pair of parents is crossed at all (otherwise the children are copies
    /// of the parents). Default 0.9.
    pub probability: f64,
    /// Distribution index `eta_c`: larger values give children closer to their parents.
    /// Default 15.
    pub distribution_index: f64,
    /// Probability that each variable of a crossed pair is recombined (pymoo's `prob_var`).
    /// Default 0.5.
    pub variable_probability: f64,
    /// Probability that the two children's values of a recombined variable are exchanged
    /// (pymoo's `prob_bin`). Default 0.5.
    pub swap_probability: f64,
}

impl Default for SbxParams {
    fn default() -> Self {
        Self {
            probability: 0.9,
            distribution_index: 15.0,
            variable_probability: 0.5,
            swap_probability: 0.5,
        }
    }
}

impl SbxParams {
    /// Checks the parameters: probabilities in `[0, 1]`, a finite non-negative distribution
    /// index.
    ///
    /// # Errors
    /// [`MooError::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<()> {
        check_probability("crossover.probability", self.probability)?;
        check_probability("crossover.variable_probability", self.variable_probability)?;
        check_probability("crossover.swap_probability", self.swap_probability)?;
        check_distribution_index("crossover.distribution_index", self.distribution_index)
    }
}

/// How likely each variable is to be mutated.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum VariableProbability {
    /// `1 / n` for `n` variables (Deb 2002; pymoo uses `min(0.5, 1 / n)`, which differs for
    /// one variable only).
    InverseDimension,
    /// A fixed probability in `[0, 1]`.
    Fixed(f64),
}

impl VariableProbability {
    /// The probability for a problem of `num_variables` variables.
    #[inline]
    pub fn for_dimension(self, num_variables: usize) -> f64 {
        match self {
            Self::InverseDimension => 1.0 / num_variables.max(1) as f64,
            Self::Fixed(p) => p,
        }
    }
}

/// Parameters of polynomial mutation. Defaults are pymoo's NSGA-II defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct PolynomialMutationParams {
    /// Probability that an individual is mutated at all. Default 1.
    pub probability: f64,
    /// Distribution index `eta_m`. Default 20.
    pub distribution_index: f64,
    /// Probability that each variable of a mutated individual changes. Default `1 / n`.
    pub variable_probability: VariableProbability,
}

impl Default for PolynomialMutationParams {
    fn default() -> Self {
        Self {
            probability: 1.0,
            distribution_index: 20.0,
            variable_probability: VariableProbability::InverseDimension,
        }
    }
}

impl PolynomialMutationParams {
    /// Checks the parameters.
    ///
    /// # Errors
    /// [`MooError::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<()> {
        check_probability("mutation.probability", self.probability)?;
        if let VariableProbability::Fixed(p) = self.variable_probability {
            check_probability("mutation.variable_probability", p)?;
        }
        check_distribution_index("mutation.distribution_index", self.distribution_index)
    }
}

fn check_probability(name: &'static str, p: f64) -> Result<()> {
    if (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(MooError::InvalidParameter {
            name,
            reason: format!("must be a probability in [0, 1], got {p}"),
        })
    }
}

fn check_distribution_index(name: &'static str, eta: f64) -> Result<()> {
    if eta.is_finite() && eta >= 0.0 {
        Ok(())
    } else {
        Err(MooError::InvalidParameter {
            name,
            reason: format!("must be finite and >= 0, got {eta}"),
        })
    }
}

fn check_lengths(bounds: &Bounds, slices: &[(&'static str, usize)]) -> Result<()> {
    for &(what, actual) in slices {
        if actual != bounds.len() {
            return Err(MooError::DimensionMismatch {
                what,
                expected: bounds.len(),
                actual,
            });
        }
    }
    Ok(())
}

/// `x^p`, by `powi` when `p` is a small integer (the default distribution indices give 16 and
/// 21), which is several times faster than `powf` and as accurate.
#[derive(Debug, Clone, Copy, PartialEq)]
struct IntegerPower {
    exponent: f64,
    integer: Option<i32>,
}

impl IntegerPower {
    fn new(exponent: f64) -> Self {
        let integer =
            (exponent.fract() == 0.0 && exponent.abs() <= 64.0).then_some(exponent as i32);
        Self { exponent, integer }
    }

    /// `x^(1/p)`: repeated square roots when `p` is a power of two (SBX's default 16), else
    /// `powf`.
    #[inline]
    fn root(self, x: f64) -> f64 {
        match self.integer {
            // SBX's default, 16, unrolled: the same four roots.
            Some(16) => x.sqrt().sqrt().sqrt().sqrt(),
            Some(n) if n > 0 && (n as u32).is_power_of_two() => {
                let mut r = x;
                for _ in 0..n.trailing_zeros() {
                    r = r.sqrt();
                }
                r
            }
            _ => x.powf(1.0 / self.exponent),
        }
    }

    #[inline]
    fn apply(self, x: f64) -> f64 {
        match self.integer {
            Some(n) => powi_inline(x, n),
            None => x.powf(self.exponent),
        }
    }
}

/// `x^n` by the square-and-multiply loop of compiler-builtins' `__powidf2`, which `f64::powi`
/// calls for an exponent known only at run time: the same products in the same order, so the
/// same bits (tested against `powi`), without the call.
#[inline]
fn powi_inline(x: f64, n: i32) -> f64 {
    // The default distribution indices' exponents (SBX 15 + 1, mutation 20 + 1) unrolled:
    // the loop's squarings and products, in its order (its first product, `1.0 * x`, is `x`).
    match n {
        16 => {
            let x4 = (x * x) * (x * x);
            let x8 = x4 * x4;
            return x8 * x8;
        }
        21 => {
            let x4 = (x * x) * (x * x);
            let x8 = x4 * x4;
            return (x * x4) * (x8 * x8);
        }
        _ => {}
    }
    let mut base = x;
    let mut remaining = n.unsigned_abs();
    let mut product = 1.0;
    loop {
        if remaining & 1 != 0 {
            product *= base;
        }
        remaining >>= 1;
        if remaining == 0 {
            break;
        }
        base *= base;
    }
    if n < 0 { 1.0 / product } else { product }
}

/// Whether `x` is the bound `bound` itself (the same bits), and not `-0.0`: there polynomial
/// mutation's step towards the bound is clamped back to the bound whatever its size (for
/// `-0.0`, `-0.0 + 0.0` would give `+0.0`).
#[inline]
fn sits_on(x: f64, bound: f64) -> bool {
    x.to_bits() == bound.to_bits() && x.to_bits() != (-0.0f64).to_bits()
}

/// Validated simulated binary crossover.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sbx {
    params: SbxParams,
    /// `x^(eta + 1)` and its root, set up once.
    power: IntegerPower,
}

impl Sbx {
    /// Builds the operator.
    ///
    /// # Errors
    /// As [`SbxParams::validate`].
    pub fn new(params: SbxParams) -> Result<Self> {
        params.validate()?;
        Ok(Self {
            params,
            power: IntegerPower::new(params.distribution_index + 1.0),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &SbxParams {
        &self.params
    }

    /// Crosses `parent1` and `parent2` into `child1` and `child2` (all of the bounds' length).
    ///
    /// With probability `probability` the pair is crossed; then each variable with
    /// probability `variable_probability` (and parents further apart than 1e-14, bounds not
    /// equal) gets the bounded SBX spread of Deb and Agrawal: with `y1 <= y2` the parents'
    /// values, `delta = y2 - y1`, `beta = 1 + 2 (y1 - lower) / delta`,
    /// `alpha = 2 - beta^-(eta + 1)` and `u` uniform,
    /// `beta_q = (u alpha)^(1/(eta+1))` if `u <= 1/alpha`, else
    /// `(1 / (2 - u alpha))^(1/(eta+1))`, and `c1 = (y1 + y2 - beta_q delta) / 2`; `c2`
    /// likewise from the upper bound. The children's values are exchanged with probability
    /// `swap_probability`, then clamped to the bounds.
    ///
    /// # Errors
    /// [`MooError::DimensionMismatch`] when a slice's length differs from the bounds'.
    pub fn crossover<R: Rng + ?Sized>(
        &self,
        bounds: &Bounds,
        parent1: &[f64],
        parent2: &[f64],
        child1: &mut [f64],
        child2: &mut [f64],
        rng: &mut R,
    ) -> Result<()> {
        check_lengths(
            bounds,
            &[
                ("first parent", parent1.len()),
                ("second parent", parent2.len()),
                ("first child", child1.len()),
                ("second child", child2.len()),
            ],
        )?;
        let limits = (bounds.lower(), bounds.upper());
        self.crossover_unchecked(limits, parent1, parent2, child1, child2, rng);
        Ok(())
    }

    /// [`Sbx::crossover`] without the length checks, given the bounds as `(lower, upper)`
    /// (NSGA-II passes them cut to the decision vectors' constant width).
    #[inline(always)]
    pub(crate) fn crossover_unchecked<R: Rng + ?Sized>(
        &self,
        (lower, upper): (&[f64], &[f64]),
        parent1: &[f64],
        parent2: &[f64],
        child1: &mut [f64],
        child2: &mut [f64],
        rng: &mut R,
    ) {
        copy_row(child1, parent1);
        copy_row(child2, parent2);
        if rng.random::<f64>() >= self.params.probability {
            return;
        }
        let power = self.power;
        let spread = |beta: f64, u: f64| sbx_spread(power, beta, u);
        for i in 0..parent1.len() {
            // One draw per variable decides whether it is recombined (pymoo draws the whole
            // mask first; the distribution is the same).
            if rng.random::<f64>() >= self.params.variable_probability {
                continue;
            }
            let (p1, p2) = (parent1[i], parent2[i]);
            if (p1 - p2).abs() <= SBX_MIN_DISTANCE || lower[i] == upper[i] {
                continue;
            }
            let (y1, y2) = if p1 < p2 { (p1, p2) } else { (p2, p1) };
            let delta = y2 - y1;
            let u = rng.random::<f64>();
            let beta_lower = 1.0 + 2.0 * (y1 - lower[i]) / delta;
            let c1 = 0.5 * ((y1 + y2) - spread(beta_lower, u) * delta);
            let beta_upper = 1.0 + 2.0 * (upper[i] - y2) / delta;
            let c2 = 0.5 * ((y1 + y2) + spread(beta_upper, u) * delta);
            // The child of the smaller parent gets c1, then pymoo's exchange rule: swap when
            // (draw < swap_probability) XOR (parent1 > parent2). The parents differ here
            // (finite, in the box, further apart than `SBX_MIN_DISTANCE`), so the first swap happens
            // exactly when `parent1 > parent2` and the two cancel: the first child gets c2
            // exactly when the draw is below `swap_probability`. A select, not a branch (the
            // draw is a fair coin by default, which no predictor guesses).
            let exchange = rng.random::<f64>() < self.params.swap_probability;
            let (v1, v2) = (
                select_unpredictable(exchange, c2, c1),
                select_unpredictable(exchange, c1, c2),
            );
            child1[i] = v1.clamp(lower[i], upper[i]);
            child2[i] = v2.clamp(lower[i], upper[i]);
        }
    }
}

/// SBX's spread factor `beta_q` for the spread `beta` towards a bound and the draw `u`
/// (inlined into its two calls a pair: the closure it was did not inline).
#[inline(always)]
fn sbx_spread(power: IntegerPower, beta: f64, u: f64) -> f64 {
    let alpha = 2.0 - 1.0 / power.apply(beta);
    // Both arguments computed, one root taken: a select instead of a branch on `u`.
    let inner = u * alpha;
    let outer = 1.0 / (2.0 - inner);
    power.root(select_unpredictable(u <= 1.0 / alpha, inner, outer))
}

/// Validated polynomial mutation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolynomialMutation {
    params: PolynomialMutationParams,
    /// `x^(eta + 1)`, set up once.
    power: IntegerPower,
    /// `1 / (eta + 1)`.
    exponent: f64,
}

impl PolynomialMutation {
    /// Builds the operator.
    ///
    /// # Errors
    /// As [`PolynomialMutationParams::validate`].
    pub fn new(params: PolynomialMutationParams) -> Result<Self> {
        params.validate()?;
        let eta = params.distribution_index;
        Ok(Self {
            params,
            power: IntegerPower::new(eta + 1.0),
            exponent: 1.0 / (eta + 1.0),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &PolynomialMutationParams {
        &self.params
    }

    /// Mutates `x` in place (of the bounds' length).
    ///
    /// With probability `probability` the individual is mutated; then each variable with the
    /// variable probability (bounds not equal): with `d1 = (x - lower) / (upper - lower)`,
    /// `d2 = (upper - x) / (upper - lower)`, `u` uniform and `q = 1 / (eta + 1)`,
    /// `delta_q = (2u + (1 - 2u)(1 - d1)^(eta+1))^q - 1` if `u <= 0.5`, else
    /// `1 - (2(1 - u) + 2(u - 0.5)(1 - d2)^(eta+1))^q`; `x += delta_q (upper - lower)`,
    /// clamped to the bounds.
    ///
    /// # Errors
    /// [`MooError::DimensionMismatch`] when `x`'s length differs from the bounds'.
    pub fn mutate<R: Rng + ?Sized>(
        &self,
        bounds: &Bounds,
        x: &mut [f64],
        rng: &mut R,
    ) -> Result<()> {
        check_lengths(bounds, &[("decision vector", x.len())])?;
        self.mutate_unchecked((bounds.lower(), bounds.upper()), x, rng);
        Ok(())
    }

    /// [`PolynomialMutation::mutate`] without the length check, given the bounds as
    /// `(lower, upper)`.
    #[inline(always)]
    pub(crate) fn mutate_unchecked<R: Rng + ?Sized>(
        &self,
        (lower, upper): (&[f64], &[f64]),
        x: &mut [f64],
        rng: &mut R,
    ) {
        if rng.random::<f64>() >= self.params.probability {
            return;
        }
        let variable_probability = self.params.variable_probability.for_dimension(x.len());
        let (exponent, power) = (self.exponent, self.power);
        for (i, value) in x.iter_mut().enumerate() {
            if rng.random::<f64>() >= variable_probability {
                continue;
            }
            let range = upper[i] - lower[i];
            if range <= 0.0 {
                continue;
            }
            let u = rng.random::<f64>();
            // On a bound, the step towards it (`v <= 1` makes `v^q <= 1`: `delta_q <= 0` for
            // the lower bound, `>= 0` for the upper) is clamped back to the bound, so its
            // `powf` is skipped: the same value (tested against the first version).
            let delta_q = if u <= 0.5 {
                let d1 = (*value - lower[i]) / range;
                let v = 2.0 * u + (1.0 - 2.0 * u) * power.apply(1.0 - d1);
                if v <= 1.0 && sits_on(*value, lower[i]) {
                    continue;
                }
                v.powf(exponent) - 1.0
            } else {
                let d2 = (upper[i] - *value) / range;
                let v = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * power.apply(1.0 - d2);
                if v <= 1.0 && sits_on(*value, upper[i]) {
                    continue;
                }
                1.0 - v.powf(exponent)
            };
            *value = (*value + delta_q * range).clamp(lower[i], upper[i]);
        }
    }

    /// The first version of [`PolynomialMutation::mutate_unchecked`] (every `powf`, `powi`
    /// through the library call), the oracle of the tests.
    #[cfg(test)]
    fn mutate_first_version<R: Rng + ?Sized>(&self, bounds: &Bounds, x: &mut [f64], rng: &mut R) {
        if rng.random::<f64>() >= self.params.probability {
            return;
        }
        let variable_probability = self.params.variable_probability.for_dimension(x.len());
        let eta = self.params.distribution_index;
        let exponent = 1.0 / (eta + 1.0);
        let (lower, upper) = (bounds.lower(), bounds.upper());
        let power = |x: f64| {
            let p = eta + 1.0;
            if p.fract() == 0.0 && p.abs() <= 64.0 {
                x.powi(std::hint::black_box(p as i32))
            } else {
                x.powf(p)
            }
        };
        for (i, value) in x.iter_mut().enumerate() {
            if rng.random::<f64>() >= variable_probability {
                continue;
            }
            let range = upper[i] - lower[i];
            if range <= 0.0 {
                continue;
            }
            let u = rng.random::<f64>();
            let delta_q = if u <= 0.5 {
                let d1 = (*value - lower[i]) / range;
                let v = 2.0 * u + (1.0 - 2.0 * u) * power(1.0 - d1);
                v.powf(exponent) - 1.0
            } else {
                let d2 = (upper[i] - *value) / range;
                let v = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * power(1.0 - d2);
                1.0 - v.powf(exponent)
            };
            *value = (*value + delta_q * range).clamp(lower[i], upper[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    fn unit_box(n: usize) -> Bounds {
        Bounds::uniform(n, 0.0, 1.0).unwrap()
    }

    #[test]
    fn defaults_are_pymoo_values_and_validate() {
        let s = SbxParams::default();
        assert_eq!(
            (
                s.probability,
                s.distribution_index,
                s.variable_probability,
                s.swap_probability
            ),
            (0.9, 15.0, 0.5, 0.5)
        );
        let m = PolynomialMutationParams::default();
        assert_eq!((m.probability, m.distribution_index), (1.0, 20.0));
        assert_eq!(m.variable_probability.for_dimension(4), 0.25);
        assert!(s.validate().is_ok() && m.validate().is_ok());
    }

    #[test]
    fn bad_parameters_are_rejected() {
        let s = SbxParams {
            probability: 1.5,
            ..SbxParams::default()
        };
        assert!(matches!(
            Sbx::new(s),
            Err(MooError::InvalidParameter {
                name: "crossover.probability",
                ..
            })
        ));
        let m = PolynomialMutationParams {
            distribution_index: f64::NAN,
            ..PolynomialMutationParams::default()
        };
        assert!(matches!(
            PolynomialMutation::new(m),
            Err(MooError::InvalidParameter {
                name: "mutation.distribution_index",
                ..
            })
        ));
    }

    #[test]
    fn sbx_spread_matches_the_closed_form() {
        // Unbounded-looking case: parents 0.4, 0.6 in [-1000, 1000] make beta huge, alpha ~ 2,
        // so beta_q = (2u)^(1/(eta+1)) for u <= 0.5. Always cross, never swap.
        let sbx = Sbx::new(SbxParams {
            probability: 1.0,
            variable_probability: 1.0,
            swap_probability: 0.0,
            distribution_index: 2.0,
        })
        .unwrap();
        let bounds = Bounds::uniform(1, -1000.0, 1000.0).unwrap();
        // Replay the draws: crossover coin, variable coin, u, swap coin.
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let mut replay = rng.clone();
        let (mut c1, mut c2) = ([0.0], [0.0]);
        sbx.crossover(&bounds, &[0.4], &[0.6], &mut c1, &mut c2, &mut rng)
            .unwrap();
        let _: f64 = replay.random();
        let _: f64 = replay.random();
        let u: f64 = replay.random();
        let alpha = 2.0 - (1.0 + 2.0 * 1000.4 / 0.2f64).powf(-3.0);
        let beta_q = if u <= 1.0 / alpha {
            (u * alpha).powf(1.0 / 3.0)
        } else {
            (1.0 / (2.0 - u * alpha)).powf(1.0 / 3.0)
        };
        assert!((c1[0] - (0.5 - 0.1 * beta_q)).abs() < 1e-12);
        // Children are symmetric about the parents' mean for a symmetric box.
        assert!((c1[0] + c2[0] - 1.0).abs() < 1e-9);
    }

    #[test]
    fn sbx_without_crossover_copies_parents() {
        let sbx = Sbx::new(SbxParams {
            probability: 0.0,
            ..SbxParams::default()
        })
        .unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let (mut c1, mut c2) = ([0.0; 2], [0.0; 2]);
        sbx.crossover(
            &unit_box(2),
            &[0.1, 0.2],
            &[0.3, 0.4],
            &mut c1,
            &mut c2,
            &mut rng,
        )
        .unwrap();
        assert_eq!((c1, c2), ([0.1, 0.2], [0.3, 0.4]));
    }

    #[test]
    fn mutation_mean_shift_is_small_and_symmetric_at_the_centre() {
        // At x = 0.5 in [0, 1] the perturbation distribution is symmetric: the sample mean of
        // delta over many draws is near 0, and |delta| has mean 1/(eta+2) for the unbounded
        // polynomial density (1 - (1-d)^(eta+1) near zero d; at the centre the bound terms are
        // 0.5^(eta+1) ~ 5e-7, negligible).
        let pm = PolynomialMutation::new(PolynomialMutationParams {
            variable_probability: VariableProbability::Fixed(1.0),
            ..PolynomialMutationParams::default()
        })
        .unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let n = 200_000;
        let (mut sum, mut sum_abs) = (0.0, 0.0);
        for _ in 0..n {
            let mut x = [0.5];
            pm.mutate(&unit_box(1), &mut x, &mut rng).unwrap();
            sum += x[0] - 0.5;
            sum_abs += (x[0] - 0.5).abs();
        }
        assert!((sum / n as f64).abs() < 6e-4);
        // E|delta_q| for the density (eta+1)/2 (1-|d|)^eta on [-1, 1] is 1/(eta+2) = 1/22.
        assert!((sum_abs / n as f64 - 1.0 / 22.0).abs() < 5e-4);
    }

    #[test]
    fn wrong_lengths_are_rejected() {
        let sbx = Sbx::new(SbxParams::default()).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        assert!(matches!(
            sbx.crossover(
                &unit_box(2),
                &[0.1],
                &[0.3, 0.4],
                &mut [0.0; 2],
                &mut [0.0; 2],
                &mut rng
            ),
            Err(MooError::DimensionMismatch {
                what: "first parent",
                ..
            })
        ));
        let pm = PolynomialMutation::new(PolynomialMutationParams::default()).unwrap();
        assert!(pm.mutate(&unit_box(2), &mut [0.0; 3], &mut rng).is_err());
    }

    #[test]
    fn inline_powi_is_the_library_powi_bit_for_bit() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
        for _ in 0..20_000 {
            let x: f64 = rng.random::<f64>() * 4.0 - 2.0;
            let n: i32 = rng.random_range(-70..=70);
            let library = x.powi(std::hint::black_box(n));
            assert_eq!(powi_inline(x, n).to_bits(), library.to_bits(), "{x}^{n}");
        }
        // The unrolled exponents, on many values.
        for _ in 0..20_000 {
            let x: f64 = rng.random::<f64>() * 4.0 - 2.0;
            for n in [16, 21] {
                let library = x.powi(std::hint::black_box(n));
                assert_eq!(powi_inline(x, n).to_bits(), library.to_bits(), "{x}^{n}");
            }
        }
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e300,
            1e-300,
            1.0 - 1e-16,
        ] {
            for n in [-3, -1, 0, 1, 2, 16, 21, 64] {
                let library = x.powi(std::hint::black_box(n));
                assert_eq!(powi_inline(x, n).to_bits(), library.to_bits(), "{x}^{n}");
            }
        }
    }

    /// Values on and near the bounds (the skipped `powf`), signed zeros, and inside.
    fn mutation_case() -> impl Strategy<Value = (f64, f64, f64)> {
        let bound = prop_oneof![Just(0.0), Just(-0.0), Just(-1.5), Just(3.0), -5.0f64..5.0];
        (bound.clone(), bound, 0usize..5, 0.0f64..1.0).prop_map(|(a, b, pick, t)| {
            let (lower, upper) = if a <= b { (a, b) } else { (b, a) };
            let x = match pick {
                0 => lower,
                1 => upper,
                2 => (-0.0f64).clamp(lower, upper),
                3 => lower + (upper - lower) * 1e-17,
                _ => lower + (upper - lower) * t,
            };
            (lower, upper, x)
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        #[test]
        fn mutation_equals_the_first_version_bit_for_bit(
            cases in proptest::collection::vec(mutation_case(), 1..4),
            eta in prop_oneof![Just(20.0), Just(15.0), Just(2.5), 0.0f64..30.0],
            seed in any::<u64>(),
        ) {
            let lower: Vec<f64> = cases.iter().map(|c| c.0).collect();
            let upper: Vec<f64> = cases.iter().map(|c| c.1).collect();
            let bounds = Bounds::new(lower, upper).unwrap();
            let pm = PolynomialMutation::new(PolynomialMutationParams {
                distribution_index: eta,
                variable_probability: VariableProbability::Fixed(1.0),
                ..PolynomialMutationParams::default()
            }).unwrap();
            let mut x: Vec<f64> = cases.iter().map(|c| c.2).collect();
            let mut y = x.clone();
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut replay = rng.clone();
            for _ in 0..8 {
                pm.mutate(&bounds, &mut x, &mut rng).unwrap();
                pm.mutate_first_version(&bounds, &mut y, &mut replay);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                prop_assert_eq!(bits(&x), bits(&y));
            }
            prop_assert_eq!(rng.random::<u64>(), replay.random::<u64>());
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn children_stay_in_bounds(
            p1 in proptest::collection::vec(-2.0f64..3.0, 3),
            p2 in proptest::collection::vec(-2.0f64..3.0, 3),
            seed in any::<u64>(),
        ) {
            let bounds = Bounds::uniform(3, -2.0, 3.0).unwrap();
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let sbx = Sbx::new(SbxParams { probability: 1.0, variable_probability: 1.0, ..SbxParams::default() }).unwrap();
            let (mut c1, mut c2) = (vec![0.0; 3], vec![0.0; 3]);
            sbx.crossover(&bounds, &p1, &p2, &mut c1, &mut c2, &mut rng).unwrap();
            let pm = PolynomialMutation::new(PolynomialMutationParams { variable_probability: VariableProbability::Fixed(1.0), ..PolynomialMutationParams::default() }).unwrap();
            pm.mutate(&bounds, &mut c1, &mut rng).unwrap();
            prop_assert!(bounds.contains(&c1) && bounds.contains(&c2));
        }
    }
}
