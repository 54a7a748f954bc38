//! The fast path for `f = sum_j A_j g_j(xi_j) + c` with coefficients `A_j >= 0` that change
//! from call to call.

use core::f64::consts::PI;

use crate::distribution::{Distribution, UncertaintyDistribution};
use crate::error::{Error, Result};
use crate::level::{BeliefLevel, supremum_level};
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
/// is known (PAPER-NOTES, "Uncertainty theory"); `None` otherwise. With `w = b - a`,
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
        let n = terms.len();
        let means = terms
            .iter()
            .map(UncertaintyDistribution::expected_value)
            .collect::<Result<Vec<f64>>>()?;
        let mut gram = vec![0.0; n * n];
        for j in 0..n {
            gram[j * n + j] = terms[j].variance()?;
            for k in 0..j {
                let entry = match closed_form_gram_entry(&terms[j], &terms[k]) {
                    Some(entry) => entry,
                    None => {
                        let (a, b) = (&terms[j], &terms[k]);
                        let (mean_a, mean_b) = (means[j], means[k]);
                        let mut breaks = a.smoothness_breaks();
                        breaks.extend(b.smoothness_breaks());
                        let entry = quadrature::integrate(
                            |level| (a.inverse_at(level) - mean_a) * (b.inverse_at(level) - mean_b),
                            &breaks,
                        )?;
                        // Two non-decreasing functions of the same alpha have a non-negative
                        // covariance (Chebyshev's integral inequality), so a negative value is
                        // rounding only. Keeping G >= 0 makes A^T G A >= 0 exactly in floating
                        // point for A >= 0.
                        entry.max(0.0)
                    }
                };
                gram[j * n + k] = entry;
                gram[k * n + j] = entry;
            }
        }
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
