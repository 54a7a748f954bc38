//! The fast path for `f = sum_j A_j g_j(xi_j) + c` with coefficients `A_j >= 0` that change
//! from call to call.

use core::f64::consts::PI;

use crate::distribution::{Distribution, UncertaintyDistribution};
use crate::error::{Error, Result};
use crate::level::{BeliefLevel, logistic, supremum_level};
use crate::quadrature;
use crate::transform::{Transform, Transformed};

/// Expected value and variance of an uncertain variable.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Moments {
    /// `E`.
    pub expected_value: f64,
    /// `V`.
    pub variance: f64,
}

impl Moments {
    /// `sqrt(V)`.
    pub fn std_dev(&self) -> f64 {
        self.variance.sqrt()
    }
}

/// `f = sum_j A_j g_j(xi_j) + c` for independent `xi_j`, fixed non-decreasing `g_j` and
/// coefficients `A_j >= 0` given at evaluation time: the form of the paper's objectives.
///
/// Every term is increasing in `f`, so by Theorem 1 all sit at the same belief level:
/// `Psi^-1(alpha) = sum_j A_j g_j(Phi_j^-1(alpha)) + c`. Hence
///
/// ```text
/// E = sum_j A_j m_j + c,              m_j  = integral_0^1 g_j(Phi_j^-1(alpha)) d alpha,
/// V = A^T G A,                        G_jk = integral_0^1 (g_j(Phi_j^-1) - m_j)(g_k(Phi_k^-1) - m_k) d alpha.
/// ```
///
/// Variances do not add (two normals give `sigma = sigma_1 + sigma_2`, not the root sum of
/// squares). `m` and the Gram matrix `G` are computed once in [`MonotoneSum::new`]: closed
/// forms where they exist ([`closed_form_gram_entry`]), tanh-sinh quadrature otherwise. An
/// evaluation is then `O(n^2)` arithmetic with no quadrature and no allocation.
///
/// ```
/// use skyfront_uncertain::{Linear, MonotoneSum, Normal, Transformed};
/// let sum = MonotoneSum::new([
///     Transformed::identity(Linear::new(4.36, 7.59)?),
///     Transformed::clamped_power(Normal::new(4.39, 1.23)?, 4.0)?,
/// ])?;
/// let moments = sum.moments(&[2.0, 0.5], 1.0)?;
/// assert!(moments.variance > 0.0);
/// // The same numbers by direct quadrature of the inverse of the sum:
/// let direct = sum.weighted(&[2.0, 0.5], 1.0)?.numeric_moments()?;
/// assert!((moments.expected_value / direct.expected_value - 1.0).abs() < 1e-10);
/// assert!((moments.variance / direct.variance - 1.0).abs() < 1e-10);
/// # Ok::<(), skyfront_uncertain::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "Vec<Transformed>", into = "Vec<Transformed>")
)]
pub struct MonotoneSum {
    terms: Vec<Transformed>,
    means: Vec<f64>,
    /// Row-major `n x n`.
    gram: Vec<f64>,
    breakpoints: Vec<f64>,
}

impl TryFrom<Vec<Transformed>> for MonotoneSum {
    type Error = Error;
    fn try_from(terms: Vec<Transformed>) -> Result<Self> {
        Self::new(terms)
    }
}

impl From<MonotoneSum> for Vec<Transformed> {
    fn from(sum: MonotoneSum) -> Self {
        sum.terms
    }
}

/// The Gram entry `G_jk` in closed form, for the pairs of untransformed families where it
/// is known (docs/paper-readings.md, "Uncertainty theory"); `None` otherwise. With `w = b - a`,
/// `s` a normal's sigma and `lambda` an exponential's rate:
/// linear-linear `w1 w2 / 12`; linear-normal `w s sqrt(3) / (2 pi)`; normal-normal
/// `s1 s2`; normal-exponential `s pi / (2 sqrt(3) lambda)`; linear-exponential
/// `w / (4 lambda)`; exponential-exponential `1 / (lambda1 lambda2)`; anything with a
/// constant `0`.
pub fn closed_form_gram_entry(a: &Transformed, b: &Transformed) -> Option<f64> {
    use Distribution as D;
    if a.transform() != Transform::Identity || b.transform() != Transform::Identity {
        return None;
    }
    let sqrt3 = 3.0f64.sqrt();
    match (a.distribution(), b.distribution()) {
        (D::Constant(_), _) | (_, D::Constant(_)) => Some(0.0),
        (D::Linear(x), D::Linear(y)) => Some(x.width() * y.width() / 12.0),
        (D::Linear(l), D::Normal(n)) | (D::Normal(n), D::Linear(l)) => {
            Some(l.width() * n.sigma() * sqrt3 / (2.0 * PI))
        }
        (D::Normal(x), D::Normal(y)) => Some(x.sigma() * y.sigma()),
        (D::Normal(n), D::Exponential(e)) | (D::Exponential(e), D::Normal(n)) => {
            Some(n.sigma() * PI / (2.0 * sqrt3 * e.lambda()))
        }
        (D::Linear(l), D::Exponential(e)) | (D::Exponential(e), D::Linear(l)) => {
            Some(l.width() / (4.0 * e.lambda()))
        }
        (D::Exponential(x), D::Exponential(y)) => Some(1.0 / (x.lambda() * y.lambda())),
        _ => None,
    }
}

impl MonotoneSum {
    /// Precomputes `m_j` and `G` for the terms `g_j(xi_j)`.
    ///
    /// # Errors
    /// [`Error::InfiniteMoment`] if a term has no finite variance (a lognormal with
    /// `sigma >= pi / (2 sqrt(3))`, for instance); quadrature errors.
    pub fn new(terms: impl IntoIterator<Item = Transformed>) -> Result<Self> {
        let terms: Vec<Transformed> = terms.into_iter().collect();
        let means = terms
            .iter()
            .map(UncertaintyDistribution::expected_value)
            .collect::<Result<Vec<f64>>>()?;
        let variances = terms
            .iter()
            .map(UncertaintyDistribution::variance)
            .collect::<Result<Vec<f64>>>()?;
        let gram = if terms.len() <= PAIRWISE_LIMIT {
            pairwise_gram(&terms, &means, &variances)?
        } else {
            moment_gram(&terms, &means, &variances)?
        };
        let mut breakpoints: Vec<f64> = terms
            .iter()
            .flat_map(UncertaintyDistribution::smoothness_breaks)
            .collect();
        breakpoints.sort_by(f64::total_cmp);
        breakpoints.dedup();
        Ok(Self {
            terms,
            means,
            gram,
            breakpoints,
        })
    }

    /// The terms `g_j(xi_j)`.
    pub fn terms(&self) -> &[Transformed] {
        &self.terms
    }

    /// The number of terms `n`.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether there is no term (then `f = c`).
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// The means `m_j = E[g_j(xi_j)]`.
    pub fn means(&self) -> &[f64] {
        &self.means
    }

    /// The Gram matrix `G`, row-major `n x n`.
    pub fn gram(&self) -> &[f64] {
        &self.gram
    }

    /// The entry `G_jk`; `None` out of range.
    pub fn gram_entry(&self, j: usize, k: usize) -> Option<f64> {
        let n = self.len();
        (j < n && k < n).then(|| self.gram[j * n + k])
    }

    /// Belief levels where the inverse of the sum may have kinks.
    pub fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    #[inline]
    fn check(&self, coefficients: &[f64], constant: f64) -> Result<()> {
        // Branch-free fast test first (vectorisable); the slow search for the offending
        // index only runs on failure. `a <= f64::MAX` rejects +inf, and NaN fails both.
        let valid = coefficients
            .iter()
            .fold(true, |ok, a| ok & (0.0..=f64::MAX).contains(a));
        if valid && coefficients.len() == self.len() && constant.is_finite() {
            return Ok(());
        }
        if coefficients.len() != self.len() {
            return Err(Error::LengthMismatch {
                what: "the coefficients",
                expected: self.len(),
                found: coefficients.len(),
            });
        }
        if let Some((index, &value)) = coefficients
            .iter()
            .enumerate()
            .find(|(_, a)| !(a.is_finite() && **a >= 0.0))
        {
            return Err(Error::InvalidCoefficient { index, value });
        }
        Err(Error::NonFiniteValue {
            context: "the constant",
            value: constant,
        })
    }

    /// A validated view of the sum for one set of coefficients `A` and constant `c`; it
    /// implements [`UncertaintyDistribution`] (inverse, distribution, chance measures and
    /// the fast moments).
    ///
    /// # Errors
    /// [`Error::LengthMismatch`], [`Error::InvalidCoefficient`] (negative, NaN or infinite),
    /// [`Error::NonFiniteValue`] for the constant.
    pub fn weighted<'a>(
        &'a self,
        coefficients: &'a [f64],
        constant: f64,
    ) -> Result<WeightedSum<'a>> {
        self.check(coefficients, constant)?;
        Ok(WeightedSum {
            sum: self,
            coefficients,
            constant,
        })
    }

    /// `E = sum_j A_j m_j + c` and `V = A^T G A`, validating the input.
    ///
    /// # Errors
    /// As [`weighted`](Self::weighted).
    #[inline]
    pub fn moments(&self, coefficients: &[f64], constant: f64) -> Result<Moments> {
        self.check(coefficients, constant)?;
        Ok(self.moments_unchecked(coefficients, constant))
    }

    /// [`moments`](Self::moments) without validation, for hot loops whose coefficients are
    /// valid by construction. The input is checked by `debug_assert!` only: with a wrong
    /// length the extra entries are ignored, and negative coefficients give a meaningless
    /// result (Theorem 1 needs every term increasing).
    #[inline]
    pub fn moments_unchecked(&self, coefficients: &[f64], constant: f64) -> Moments {
        debug_assert!(self.check(coefficients, constant).is_ok());
        let n = self.means.len();
        if n == 0 {
            return Moments {
                expected_value: constant,
                variance: 0.0,
            };
        }
        let expected_value = constant
            + coefficients
                .iter()
                .zip(&self.means)
                .map(|(a, m)| a * m)
                .sum::<f64>();
        let variance = quadratic_form(&self.gram, n, coefficients);
        Moments {
            expected_value,
            variance,
        }
    }

    /// `E = sum_j A_j m_j + c`.
    ///
    /// # Errors
    /// As [`weighted`](Self::weighted).
    pub fn expected_value(&self, coefficients: &[f64], constant: f64) -> Result<f64> {
        Ok(self.moments(coefficients, constant)?.expected_value)
    }

    /// `V = A^T G A`.
    ///
    /// # Errors
    /// As [`weighted`](Self::weighted).
    pub fn variance(&self, coefficients: &[f64]) -> Result<f64> {
        Ok(self.moments(coefficients, 0.0)?.variance)
    }

    /// `sqrt(A^T G A)`.
    ///
    /// # Errors
    /// As [`weighted`](Self::weighted).
    pub fn std_dev(&self, coefficients: &[f64]) -> Result<f64> {
        Ok(self.variance(coefficients)?.sqrt())
    }

    /// The inverse distribution `sum_j A_j g_j(Phi_j^-1(alpha)) + c` (Theorem 1).
    ///
    /// # Errors
    /// As [`weighted`](Self::weighted); [`Error::LevelOutOfRange`] unless `0 < alpha < 1`.
    pub fn inverse(&self, coefficients: &[f64], constant: f64, alpha: f64) -> Result<f64> {
        self.weighted(coefficients, constant)?.inverse(alpha)
    }
}

/// Up to this many terms the Gram matrix is built pair by pair (adaptive quadrature of each
/// off-diagonal entry without a closed form, under 10 ms at this size); above it, by
/// [`moment_gram`]: `O(n)` quadratures and `O(n^2)` arithmetic. The two agree to about
/// `1e-13` of `sqrt(G_jj G_kk)` (tested); the limit keeps small sums, the paper's included,
/// bit-identical to the pairwise values they always had.
const PAIRWISE_LIMIT: usize = 32;

/// Beyond this ratio of `E[g_j g_k]` to `sqrt(G_jj G_kk)`, the raw-moment form
/// `G_jk = E[g_j g_k] - m_j m_k` of two clamped normal powers would lose more than three
/// digits to cancellation, and the pair is integrated directly instead.
const CANCELLATION_LIMIT: f64 = 1e3;

/// Largest integer exponent of a clamped power with a polynomial form in [`TermShape`].
const MAX_POLYNOMIAL_POWER: usize = 4;

/// The Gram matrix pair by pair: closed forms where they exist, else adaptive quadrature.
fn pairwise_gram(terms: &[Transformed], means: &[f64], variances: &[f64]) -> Result<Vec<f64>> {
    let n = terms.len();
    let mut gram = vec![0.0; n * n];
    for j in 0..n {
        gram[j * n + j] = variances[j];
        for k in 0..j {
            let entry = match closed_form_gram_entry(&terms[j], &terms[k]) {
                Some(entry) => entry,
                None => pairwise_entry(&terms[j], &terms[k], means[j], means[k])?,
            };
            gram[j * n + k] = entry;
            gram[k * n + j] = entry;
        }
    }
    Ok(gram)
}

/// `G_jk` by tanh-sinh quadrature of `(g_j - m_j)(g_k - m_k)`, split at both terms' kinks.
fn pairwise_entry(a: &Transformed, b: &Transformed, mean_a: f64, mean_b: f64) -> Result<f64> {
    let mut breaks = a.smoothness_breaks();
    breaks.extend(b.smoothness_breaks());
    let entry = quadrature::integrate(
        |level| (a.inverse_at(level) - mean_a) * (b.inverse_at(level) - mean_b),
        &breaks,
    )?;
    // Two non-decreasing functions of the same alpha have a non-negative covariance
    // (Chebyshev's integral inequality), so a negative value is rounding only. Keeping
    // G >= 0 makes A^T G A >= 0 exactly in floating point for A >= 0.
    Ok(entry.max(0.0))
}

/// What the moment path knows about the shape of a term `g(Phi^-1(alpha))`, with `t` the
/// log-odds `ln(alpha / (1 - alpha))`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum TermShape {
    /// `g = sum_r c_r alpha^r` on the whole of (0, 1), `c_r >= 0` for `r >= 1`: a linear
    /// variable, as it is or under `max(x, 0)^p` with `a >= 0` and an integer `p <= 4`
    /// (`c_r = C(p, r) a^(p - r) w^r`), or any constant (degree 0).
    AlphaPolynomial {
        coefficients: [f64; MAX_POLYNOMIAL_POWER + 1],
        degree: usize,
    },
    /// `g = e + slope t` on the whole of (0, 1): a normal variable as it is
    /// (`slope = sigma sqrt(3) / pi`).
    LogOddsLinear { slope: f64 },
    /// `g = scale max(t - threshold, 0)^power`: a normal variable under `max(x, 0)^p` for an
    /// integer `p <= 4`, since `x = k (t - threshold)` with `k = sigma sqrt(3) / pi`,
    /// `threshold = -e / k`, `scale = k^p`.
    LogOddsPower {
        scale: f64,
        threshold: f64,
        power: usize,
    },
    /// Anything else: integrated pair by pair.
    Other,
}

impl TermShape {
    fn of(term: &Transformed) -> Self {
        use Distribution as D;
        let power = match term.transform() {
            Transform::Identity => None,
            Transform::ClampedPower { exponent } => {
                match (1..=MAX_POLYNOMIAL_POWER).find(|&p| p as f64 == exponent) {
                    Some(p) => Some(p),
                    None => return TermShape::Other,
                }
            }
        };
        match (term.distribution(), power) {
            (D::Constant(_), _) => TermShape::AlphaPolynomial {
                coefficients: [0.0; MAX_POLYNOMIAL_POWER + 1],
                degree: 0,
            },
            (D::Linear(linear), None) => {
                let mut coefficients = [0.0; MAX_POLYNOMIAL_POWER + 1];
                coefficients[0] = linear.a();
                coefficients[1] = linear.width();
                TermShape::AlphaPolynomial {
                    coefficients,
                    degree: 1,
                }
            }
            (D::Linear(linear), Some(p)) if linear.a() >= 0.0 => {
                // (a + w alpha)^p = sum_r C(p, r) a^(p - r) w^r alpha^r.
                let mut coefficients = [0.0; MAX_POLYNOMIAL_POWER + 1];
                let mut binomial = 1.0;
                for (r, c) in coefficients.iter_mut().enumerate().take(p + 1) {
                    *c = binomial * linear.a().powi((p - r) as i32) * linear.width().powi(r as i32);
                    binomial = binomial * (p - r) as f64 / (r + 1) as f64;
                }
                TermShape::AlphaPolynomial {
                    coefficients,
                    degree: p,
                }
            }
            (D::Normal(normal), None) => TermShape::LogOddsLinear {
                slope: normal.sigma() * 3f64.sqrt() / PI,
            },
            (D::Normal(normal), Some(p)) => {
                let k = normal.sigma() * 3f64.sqrt() / PI;
                TermShape::LogOddsPower {
                    scale: k.powi(p as i32),
                    threshold: -normal.e() / k,
                    power: p,
                }
            }
            _ => TermShape::Other,
        }
    }
}

/// `integral_0^1 (phi(alpha) - E phi)(g(alpha) - m) d alpha` for a smooth non-decreasing
/// `phi` with mean `phi_mean`, split at the term's own kinks; `None` if the quadrature
/// fails (the pairs that need it are then integrated directly).
fn centred_moment(
    term: &Transformed,
    mean: f64,
    breaks: &[f64],
    phi: impl Fn(BeliefLevel) -> f64,
    phi_mean: f64,
) -> Option<f64> {
    quadrature::integrate(
        |level| (phi(level) - phi_mean) * (term.inverse_at(level) - mean),
        breaks,
    )
    .ok()
}

/// The Gram matrix by per-term moments instead of per-pair quadrature. With `t` the
/// log-odds and every term non-decreasing in `alpha`:
///
/// - closed forms ([`closed_form_gram_entry`]) first, as in the pairwise path;
/// - `g_j = sum_r c_r alpha^r` (a linear variable): `G_jk = sum_r c_r M_k(r)` with the
///   centred moments `M_k(r) = integral (alpha^r - 1/(r+1))(g_k - m_k)`, one quadrature per
///   term and power (at the term's own kinks), non-negative by Chebyshev's inequality, so
///   the sum has no cancellation;
/// - `g_j = e + s t` (a normal variable): `G_jk = s integral t (g_k - m_k)`, likewise;
/// - `g_j = c_j (t - u_j)_+^p`, `g_k = c_k (t - u_k)_+^q` (two clamped normal powers) with
///   `u_j <= u_k`, `d = u_k - u_j`: `E[g_j g_k] = c_j c_k sum_r C(p, r) d^(p - r) K_(r + q)(u_k)`
///   with `K_i(u) = integral_(t > u) (t - u)^i d alpha`, every term positive; then
///   `G_jk = E[g_j g_k] - m_j m_k`, or direct quadrature when that difference would lose
///   more than three digits ([`CANCELLATION_LIMIT`]);
/// - any other pair: direct quadrature.
///
/// The diagonal and the means are the terms' own (closed-form or quadrature) moments.
fn moment_gram(terms: &[Transformed], means: &[f64], variances: &[f64]) -> Result<Vec<f64>> {
    let n = terms.len();
    let shapes: Vec<TermShape> = terms.iter().map(TermShape::of).collect();
    let alpha_degree = shapes
        .iter()
        .map(|s| match s {
            TermShape::AlphaPolynomial { degree, .. } => *degree,
            _ => 0,
        })
        .max()
        .unwrap_or(0);
    let any_log_odds_linear = shapes
        .iter()
        .any(|s| matches!(s, TermShape::LogOddsLinear { .. }));
    let max_power = shapes
        .iter()
        .map(|s| match s {
            TermShape::LogOddsPower { power, .. } => *power,
            _ => 0,
        })
        .max()
        .unwrap_or(0);

    // Per-term moments: M(r) for r = 1..=alpha_degree, the log-odds moment, and K_i.
    let mut alpha_moments: Vec<[Option<f64>; MAX_POLYNOMIAL_POWER + 1]> =
        vec![[None; MAX_POLYNOMIAL_POWER + 1]; n];
    let mut log_odds_moments: Vec<Option<f64>> = vec![None; n];
    let mut tail_moments: Vec<[Option<f64>; 2 * MAX_POLYNOMIAL_POWER + 1]> =
        vec![[None; 2 * MAX_POLYNOMIAL_POWER + 1]; n];
    for (j, term) in terms.iter().enumerate() {
        let breaks = term.smoothness_breaks();
        for (r, moment) in alpha_moments[j]
            .iter_mut()
            .enumerate()
            .take(alpha_degree + 1)
            .skip(1)
        {
            *moment = centred_moment(
                term,
                means[j],
                &breaks,
                |level| level.alpha().powi(r as i32),
                1.0 / (r + 1) as f64,
            );
        }
        if any_log_odds_linear {
            log_odds_moments[j] =
                centred_moment(term, means[j], &breaks, |level| level.log_odds(), 0.0);
        }
        if let TermShape::LogOddsPower {
            threshold, power, ..
        } = shapes[j]
        {
            let lower = logistic(threshold);
            for (i, moment) in tail_moments[j]
                .iter_mut()
                .enumerate()
                .take(power + max_power + 1)
                .skip(power)
            {
                *moment = quadrature::integrate(
                    |level| {
                        let above = level.log_odds() - threshold;
                        if above > 0.0 {
                            above.powi(i as i32)
                        } else {
                            0.0
                        }
                    },
                    &[lower],
                )
                .ok();
            }
        }
    }

    let mut gram = vec![0.0; n * n];
    for j in 0..n {
        gram[j * n + j] = variances[j];
        for k in 0..j {
            let scale = (variances[j] * variances[k]).sqrt();
            let fast = closed_form_gram_entry(&terms[j], &terms[k]).or_else(|| {
                let by_polynomial = |p: usize, other: usize| match shapes[p] {
                    TermShape::AlphaPolynomial {
                        coefficients,
                        degree,
                    } => (1..=degree)
                        .map(|r| alpha_moments[other][r].map(|m| coefficients[r] * m))
                        .sum::<Option<f64>>(),
                    TermShape::LogOddsLinear { slope } => {
                        log_odds_moments[other].map(|m| slope * m)
                    }
                    _ => None,
                };
                by_polynomial(j, k)
                    .or_else(|| by_polynomial(k, j))
                    .or_else(|| match (shapes[j], shapes[k]) {
                        (
                            TermShape::LogOddsPower {
                                scale: c_j,
                                threshold: u_j,
                                power: p_j,
                            },
                            TermShape::LogOddsPower {
                                scale: c_k,
                                threshold: u_k,
                                power: p_k,
                            },
                        ) => {
                            // The lower threshold's power is re-expanded about the higher.
                            let ((p, u_low), (q, u_high, high)) = if u_j <= u_k {
                                ((p_j, u_j), (p_k, u_k, k))
                            } else {
                                ((p_k, u_k), (p_j, u_j, j))
                            };
                            let d = u_high - u_low;
                            let mut binomial = 1.0;
                            let mut raw = 0.0;
                            for r in 0..=p {
                                raw +=
                                    binomial * d.powi((p - r) as i32) * tail_moments[high][r + q]?;
                                binomial = binomial * (p - r) as f64 / (r + 1) as f64;
                            }
                            let raw = c_j * c_k * raw;
                            let entry = raw - means[j] * means[k];
                            (raw.is_finite() && raw <= CANCELLATION_LIMIT * scale)
                                .then_some(entry.max(0.0))
                        }
                        _ => None,
                    })
            });
            let entry = match fast {
                Some(entry) if entry.is_finite() => entry.max(0.0),
                _ => pairwise_entry(&terms[j], &terms[k], means[j], means[k])?,
            };
            gram[j * n + k] = entry;
            gram[k * n + j] = entry;
        }
    }
    Ok(gram)
}

/// `A^T G A` for a row-major `n x n` matrix `G`, as `A . (G A)`: `G A` is built row by row
/// as independent multiply-adds per column (no long dependency chain, vectorisable). Sizes
/// up to 16 dispatch to kernels with a fixed size, whose accumulators stay in registers.
#[inline]
fn quadratic_form(gram: &[f64], n: usize, coefficients: &[f64]) -> f64 {
    macro_rules! dispatch {
        ($($size:literal)*) => {
            match n {
                $($size => fixed_quadratic_form::<$size>(gram, coefficients),)*
                _ => blocked_quadratic_form(gram, n, coefficients),
            }
        };
    }
    dispatch!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
}

#[inline]
fn fixed_quadratic_form<const N: usize>(gram: &[f64], coefficients: &[f64]) -> f64 {
    let (Ok(a), true) = (<&[f64; N]>::try_from(coefficients), gram.len() == N * N) else {
        // Only reachable through `moments_unchecked` with a wrong length.
        return blocked_quadratic_form(gram, N, coefficients);
    };
    let mut acc = [0.0f64; N];
    for (row, &x) in gram.chunks_exact(N).zip(a) {
        for (acc_k, &g) in acc.iter_mut().zip(row) {
            *acc_k += x * g;
        }
    }
    acc.iter().zip(a).map(|(s, x)| s * x).sum()
}

/// Any `n`, in column blocks through a stack buffer (no allocation).
fn blocked_quadratic_form(gram: &[f64], n: usize, coefficients: &[f64]) -> f64 {
    const BLOCK: usize = 16;
    let mut variance = 0.0;
    let mut start = 0;
    while start < n {
        let width = (n - start).min(BLOCK);
        let mut buffer = [0.0f64; BLOCK];
        let acc = &mut buffer[..width];
        for (row, &a) in gram.chunks_exact(n).zip(coefficients) {
            if let Some(segment) = row.get(start..start + width) {
                for (acc_k, &g) in acc.iter_mut().zip(segment) {
                    *acc_k += a * g;
                }
            }
        }
        if let Some(block) = coefficients.get(start..start + width) {
            variance += acc.iter().zip(block).map(|(s, b)| s * b).sum::<f64>();
        }
        start += width;
    }
    variance
}

/// [`MonotoneSum`] with its coefficients and constant: the uncertain variable
/// `sum_j A_j g_j(xi_j) + c`. Built by [`MonotoneSum::weighted`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightedSum<'a> {
    sum: &'a MonotoneSum,
    coefficients: &'a [f64],
    constant: f64,
}

impl WeightedSum<'_> {
    /// `E` and `V` by the fast path.
    pub fn moments(&self) -> Moments {
        self.sum.moments_unchecked(self.coefficients, self.constant)
    }

    /// `E` and `V` by direct quadrature of the inverse of the sum (the slow reference the
    /// fast path is tested against).
    ///
    /// # Errors
    /// Quadrature errors.
    pub fn numeric_moments(&self) -> Result<Moments> {
        Ok(Moments {
            expected_value: self.numeric_expected_value()?,
            variance: self.numeric_variance()?,
        })
    }
}

impl UncertaintyDistribution for WeightedSum<'_> {
    fn cdf(&self, x: f64) -> f64 {
        if x.is_nan() {
            return x;
        }
        supremum_level(|level| self.inverse_at(level), x, false)
    }
    fn chance_less_than(&self, x: f64) -> f64 {
        if x.is_nan() {
            return x;
        }
        supremum_level(|level| self.inverse_at(level), x, true)
    }
    #[inline]
    fn inverse_at(&self, level: BeliefLevel) -> f64 {
        let mut value = self.constant;
        for (term, &a) in self.sum.terms.iter().zip(self.coefficients) {
            // Skipping zero coefficients avoids 0 * inf in the far tails of a lognormal.
            if a != 0.0 {
                value += a * term.inverse_at(level);
            }
        }
        value
    }
    fn smoothness_breaks(&self) -> Vec<f64> {
        self.sum.breakpoints.clone()
    }
    fn expected_value(&self) -> Result<f64> {
        Ok(self.moments().expected_value)
    }
    fn variance(&self) -> Result<f64> {
        Ok(self.moments().variance)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use crate::families::{Constant, Exponential, Linear, Lognormal, Normal, Zigzag};

    /// A mix of every shape the moment path knows, and some it does not, with parameters
    /// spread by a simple deterministic sequence.
    fn mixed_terms(n: usize) -> Vec<Transformed> {
        (0..n)
            .map(|i| {
                let x = i as f64;
                let e = 2.0 + (x * 0.37).sin().abs() * 6.0;
                let s = 0.4 + (x * 0.71).cos().abs() * 2.0;
                let a = (x * 0.53).sin() * 3.0 + 2.0;
                match i % 12 {
                    0 => Transformed::clamped_power(Normal::new(e, s).unwrap(), 1.0).unwrap(),
                    1 => Transformed::clamped_power(Normal::new(e, s).unwrap(), 4.0).unwrap(),
                    2 => {
                        Transformed::clamped_power(Linear::new(a.abs(), a.abs() + s).unwrap(), 1.0)
                            .unwrap()
                    }
                    3 => Transformed::identity(Normal::new(-e, s).unwrap()),
                    4 => Transformed::identity(Linear::new(a, a + 2.0 * s).unwrap()),
                    5 => Transformed::clamped_power(Normal::new(e - 1.5, s).unwrap(), 2.0).unwrap(),
                    6 => {
                        Transformed::clamped_power(Linear::new(a.abs(), a.abs() + s).unwrap(), 3.0)
                            .unwrap()
                    }
                    7 => Transformed::identity(Exponential::new(1.0 / s).unwrap()),
                    8 => Transformed::clamped_power(Linear::new(-s, a.abs() + 1.0).unwrap(), 1.0)
                        .unwrap(),
                    9 => Transformed::identity(Lognormal::new(0.1 * e, 0.2 * s).unwrap()),
                    10 => Transformed::identity(Zigzag::new(a, a + s, a + 3.0 * s).unwrap()),
                    _ => Transformed::clamped_power(Normal::new(e, s).unwrap(), 1.5).unwrap(),
                }
            })
            .chain([Transformed::identity(Constant::new(3.0).unwrap())])
            .collect()
    }

    fn moments_of(terms: &[Transformed]) -> (Vec<f64>, Vec<f64>) {
        let means = terms
            .iter()
            .map(|t| {
                t.expected_value()
                    .map_err(|e| format!("{t:?}: {e}"))
                    .unwrap()
            })
            .collect();
        let variances = terms.iter().map(|t| t.variance().unwrap()).collect();
        (means, variances)
    }

    #[test]
    fn moment_gram_matches_the_pairwise_gram() {
        let terms = mixed_terms(47);
        let (means, variances) = moments_of(&terms);
        let pairwise = pairwise_gram(&terms, &means, &variances).unwrap();
        let moment = moment_gram(&terms, &means, &variances).unwrap();
        let n = terms.len();
        let mut worst = 0.0f64;
        for j in 0..n {
            for k in 0..n {
                let scale = (variances[j] * variances[k]).sqrt().max(f64::MIN_POSITIVE);
                let error = (moment[j * n + k] - pairwise[j * n + k]).abs() / scale;
                worst = worst.max(error);
                assert!(
                    error < 1e-11,
                    "G[{j}][{k}]: {} vs {} ({:?} / {:?})",
                    moment[j * n + k],
                    pairwise[j * n + k],
                    terms[j],
                    terms[k]
                );
            }
        }
        assert!(worst > 0.0, "the two paths are independent computations");
    }

    #[test]
    fn clamped_normal_pairs_match_their_closed_form_limit() {
        // Far from the clamp (e / sigma = 40) max(x, 0) is x, so the entry of two clamped
        // normals is the normal-normal closed form sigma_1 sigma_2 to rounding.
        let terms: Vec<Transformed> = (0..40)
            .map(|i| {
                let sigma = 0.5 + 0.01 * i as f64;
                Transformed::clamped_power(Normal::new(40.0 * sigma, sigma).unwrap(), 1.0).unwrap()
            })
            .collect();
        let sum = MonotoneSum::new(terms.clone()).unwrap();
        for j in 0..terms.len() {
            for k in 0..terms.len() {
                let exact = (0.5 + 0.01 * j as f64) * (0.5 + 0.01 * k as f64);
                let entry = sum.gram_entry(j, k).unwrap();
                assert!(
                    (entry / exact - 1.0).abs() < 1e-9,
                    "{j} {k}: {entry} vs {exact}"
                );
            }
        }
    }

    #[test]
    fn linear_power_coefficients_are_the_binomial_expansion() {
        let shape = TermShape::of(
            &Transformed::clamped_power(Linear::new(2.0, 5.0).unwrap(), 3.0).unwrap(),
        );
        // (2 + 3 alpha)^3 = 8 + 36 alpha + 54 alpha^2 + 27 alpha^3
        assert_eq!(
            shape,
            TermShape::AlphaPolynomial {
                coefficients: [8.0, 36.0, 54.0, 27.0, 0.0],
                degree: 3
            }
        );
    }

    #[test]
    fn small_sums_keep_the_pairwise_values() {
        let terms = mixed_terms(PAIRWISE_LIMIT - 1);
        let (means, variances) = moments_of(&terms);
        let pairwise = pairwise_gram(&terms, &means, &variances).unwrap();
        assert_eq!(MonotoneSum::new(terms).unwrap().gram(), pairwise.as_slice());
    }
}
