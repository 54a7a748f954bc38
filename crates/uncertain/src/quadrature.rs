//! Numeric integration over belief levels `alpha` in (0, 1).
//!
//! Liu's moments are integrals of the inverse distribution over `alpha` (Theorem 2 of the
//! paper and the variance formula after Definition 11). Inverses such as the normal's
//! `e + sigma sqrt(3) / pi ln(alpha / (1 - alpha))` or the lognormal's `exp(..)` diverge at
//! both ends, so an ordinary Gauss rule on (0, 1) converges slowly. We use the
//! **tanh-sinh (double exponential) rule**: with
//!
//! ```text
//! alpha = (1 + tanh(pi/2 sinh u)) / 2 = logistic(t),   t = pi sinh u,
//! d alpha / d u = pi cosh u * logistic(t) * logistic(-t),
//! ```
//!
//! the integrand in `u` decays double-exponentially and the trapezoidal rule in `u`
//! converges exponentially in the number of points, endpoint singularities included.
//! The substitution hands each node to the integrand as a [`BeliefLevel`] that carries
//! `alpha`, `1 - alpha` and the log-odds `t` exactly, so the tails near `alpha = 1` are not
//! lost to `f64` rounding of `alpha`.
//!
//! Details:
//! - the `u` range is truncated at `|t| <= 700`; the integrand times the weight at the
//!   outermost nodes must be negligible (below `1e-12` of the integral of `|f|`), otherwise
//!   the integral may diverge and [`Error::QuadratureNotConverged`] is returned;
//! - the step is halved from 1 (levels re-use earlier nodes) until two successive estimates
//!   differ by at most `1e-12` times the integral of `|f|` (at least four levels, at most
//!   ten);
//! - non-smooth points of the integrand (kinks of piecewise-linear inverses, the level where
//!   a clamped transform `max(x, 0)^p` starts) are passed as breakpoints: the interval is
//!   split there and each piece gets its own tanh-sinh rule, which keeps the exponential
//!   convergence.

use std::sync::OnceLock;

use crate::distribution::UncertaintyDistribution;
use crate::error::{Error, Result};
use crate::level::{BeliefLevel, logistic};

/// Largest log-odds magnitude used by the rule (`logistic(-700)` is about `1e-304`).
const MAX_LOG_ODDS: f64 = 700.0;
/// Relative tolerance on the change between two refinements.
const RELATIVE_TOLERANCE: f64 = 1e-12;
/// Relative size allowed for the integrand at the truncation ends.
const TAIL_TOLERANCE: f64 = 1e-12;
/// Breakpoints closer than this to each other or to 0 and 1 are merged or dropped.
const BREAKPOINT_RESOLUTION: f64 = 1e-15;
const MIN_LEVEL: usize = 3;
const MAX_LEVEL: usize = 10;

/// `integral_0^1 f(alpha) d alpha` by the tanh-sinh rule, split at `breakpoints`
/// (belief levels where `f` may have a kink; values outside (0, 1) are ignored).
///
/// # Errors
/// [`Error::NonFiniteValue`] if `f` returns NaN or an infinity at a node;
/// [`Error::QuadratureNotConverged`] if the refinement does not settle or the integrand
/// does not decay at the ends.
///
/// ```
/// use skyfront_uncertain::quadrature::integrate;
/// // integral_0^1 (alpha - 1/2) ln(alpha / (1 - alpha)) d alpha = 1/2
/// let value = integrate(|level| (level.alpha() - 0.5) * level.log_odds(), &[])?;
/// assert!((value - 0.5).abs() < 1e-14);
/// # Ok::<(), skyfront_uncertain::Error>(())
/// ```
pub fn integrate<F>(mut f: F, breakpoints: &[f64]) -> Result<f64>
where
    F: FnMut(BeliefLevel) -> f64,
{
    let mut cuts: Vec<f64> = breakpoints
        .iter()
        .copied()
        .filter(|b| *b > BREAKPOINT_RESOLUTION && *b < 1.0 - BREAKPOINT_RESOLUTION)
        .collect();
    cuts.sort_by(f64::total_cmp);
    cuts.dedup_by(|next, previous| *next - *previous < BREAKPOINT_RESOLUTION);
    if cuts.is_empty() {
        return integrate_piece(&mut f, Piece::Whole).map(|piece| piece.estimate);
    }
    let mut total = 0.0;
    let mut scale = 0.0;
    let mut unsettled: Option<(f64, f64, Error)> = None;
    let mut lower = 0.0;
    for upper in cuts.iter().copied().chain(core::iter::once(1.0)) {
        match integrate_piece(&mut f, Piece::Between { lower, upper }) {
            Ok(piece) => {
                total += piece.estimate;
                scale += piece.scale;
            }
            // A piece whose refinement does not settle relative to its own size may still be
            // negligible for the whole integral (the clamped side of `max(x, 0)^p`, zero up to
            // rounding next to its breakpoint): judged below, once every piece is known.
            Err(Error::QuadratureNotConverged {
                estimate,
                change,
                tail,
                evaluations,
            }) => {
                total += estimate;
                scale += estimate.abs();
                let error = Error::QuadratureNotConverged {
                    estimate,
                    change,
                    tail,
                    evaluations,
                };
                let (changes, tails, _) = unsettled.get_or_insert((0.0, 0.0, error));
                *changes += change;
                *tails = tails.max(tail);
            }
            Err(error) => return Err(error),
        }
        lower = upper;
    }
    match unsettled {
        Some((change, tail, _))
            if change <= RELATIVE_TOLERANCE * scale && tail <= TAIL_TOLERANCE * scale =>
        {
            Ok(total)
        }
        Some((_, _, error)) => Err(error),
        None => Ok(total),
    }
}

/// A settled piece: its estimate and the integral of `|f|` over it.
struct PieceValue {
    estimate: f64,
    scale: f64,
}

#[derive(Clone, Copy)]
enum Piece {
    Whole,
    Between { lower: f64, upper: f64 },
}

/// The substitution at one node `u`: the log-odds `t = pi sinh u`, `d t / d u = pi cosh u`
/// and `logistic(t)`, `logistic(-t)`. These do not depend on the integrand or the piece, so
/// they are computed once per process ([`level_nodes`]): the integrals of a problem build
/// then cost no `sinh`, `cosh` or `exp` at all, with bit-identical results.
#[derive(Clone, Copy)]
struct RawNode {
    log_odds: f64,
    jacobian: f64,
    s: f64,
    s_complement: f64,
}

impl RawNode {
    fn at(u: f64) -> Self {
        let t = core::f64::consts::PI * u.sinh();
        Self {
            log_odds: t,
            jacobian: core::f64::consts::PI * u.cosh(),
            s: logistic(t),
            s_complement: logistic(-t),
        }
    }
}

/// The nodes new at refinement `level`, in the order the rule adds them: level 0 at
/// `u = -floor(max_u)..=floor(max_u)`, level `l >= 1` at the odd multiples `u, -u` of `2^-l`.
fn level_nodes(level: usize) -> &'static [RawNode] {
    static LEVELS: [OnceLock<Vec<RawNode>>; MAX_LEVEL + 1] =
        [const { OnceLock::new() }; MAX_LEVEL + 1];
    LEVELS[level.min(MAX_LEVEL)].get_or_init(|| {
        let max_u = (MAX_LOG_ODDS / core::f64::consts::PI).asinh();
        let mut nodes = Vec::new();
        if level == 0 {
            let outer = max_u.floor();
            let mut k = -outer;
            while k <= outer {
                nodes.push(RawNode::at(k));
                k += 1.0;
            }
        } else {
            let step = 0.5f64.powi(level as i32);
            let mut u = step;
            while u <= max_u {
                nodes.push(RawNode::at(u));
                nodes.push(RawNode::at(-u));
                u += 2.0 * step;
            }
        }
        nodes
    })
}

impl Piece {
    /// The level and the weight `d alpha / d u` at a node.
    #[inline]
    fn node(self, node: &RawNode) -> (BeliefLevel, f64) {
        let RawNode {
            log_odds: t,
            jacobian,
            s,
            s_complement,
        } = *node;
        match self {
            Piece::Whole => (
                BeliefLevel::from_logistic_parts(s, s_complement, t),
                jacobian * s * s_complement,
            ),
            Piece::Between { lower, upper } => {
                let width = upper - lower;
                // alpha and 1 - alpha are each formed from positive terms, so both stay
                // accurate near the ends of the piece.
                let alpha = lower + width * s;
                let complement = (1.0 - upper) + width * s_complement;
                (
                    BeliefLevel::from_parts(alpha, complement),
                    width * jacobian * s * s_complement,
                )
            }
        }
    }
}

fn integrate_piece<F>(f: &mut F, piece: Piece) -> Result<PieceValue>
where
    F: FnMut(BeliefLevel) -> f64,
{
    let mut evaluations = 0usize;
    let mut eval = |node: &RawNode, evaluations: &mut usize| -> Result<(f64, f64)> {
        let (level, weight) = piece.node(node);
        let value = f(level);
        *evaluations += 1;
        if !value.is_finite() {
            return Err(Error::NonFiniteValue {
                context: "the integrand",
                value,
            });
        }
        let weighted = value * weight;
        Ok((weighted, weighted.abs()))
    };

    // Level 0: step 1, nodes 0, +-1, ..., +-floor(max_u); the outermost two give the tail.
    let mut sum = 0.0;
    let mut abs_sum = 0.0;
    let mut tail = 0.0f64;
    let first = level_nodes(0);
    for (index, node) in first.iter().enumerate() {
        let (w, a) = eval(node, &mut evaluations)?;
        sum += w;
        abs_sum += a;
        if index == 0 || index + 1 == first.len() {
            tail = tail.max(a);
        }
    }
    let mut step = 1.0;
    let mut estimate = sum;
    let mut change = f64::INFINITY;
    for level in 1..=MAX_LEVEL {
        step *= 0.5;
        // New nodes: odd multiples of the new step, in pairs u, -u.
        for pair in level_nodes(level).chunks_exact(2) {
            let (w_plus, a_plus) = eval(&pair[0], &mut evaluations)?;
            let (w_minus, a_minus) = eval(&pair[1], &mut evaluations)?;
            sum += w_plus + w_minus;
            abs_sum += a_plus + a_minus;
        }
        let next = sum * step;
        change = (next - estimate).abs();
        estimate = next;
        let scale = abs_sum * step;
        if level >= MIN_LEVEL && change <= RELATIVE_TOLERANCE * scale {
            if tail > TAIL_TOLERANCE * scale {
                break;
            }
            return Ok(PieceValue { estimate, scale });
        }
    }
    Err(Error::QuadratureNotConverged {
        estimate,
        change,
        tail,
        evaluations,
    })
}

/// Liu's expected value `E = integral_0^1 Phi^-1(alpha) d alpha` (Theorem 2) by quadrature,
/// whatever closed form the distribution has.
///
/// # Errors
/// As [`integrate`]; an infinite expected value shows up as non-convergence.
pub fn numeric_expected_value<D>(distribution: &D) -> Result<f64>
where
    D: UncertaintyDistribution + ?Sized,
{
    integrate(
        |level| distribution.inverse_at(level),
        &distribution.smoothness_breaks(),
    )
}

/// Liu's variance `V = integral_0^1 (Phi^-1(alpha) - E)^2 d alpha` by quadrature, with `E`
/// from [`numeric_expected_value`].
///
/// # Errors
/// As [`integrate`].
pub fn numeric_variance<D>(distribution: &D) -> Result<f64>
where
    D: UncertaintyDistribution + ?Sized,
{
    let mean = numeric_expected_value(distribution)?;
    integrate(
        |level| {
            let deviation = distribution.inverse_at(level) - mean;
            deviation * deviation
        },
        &distribution.smoothness_breaks(),
    )
}

/// The Gram entry `G = integral_0^1 (Phi_a^-1(alpha) - E a)(Phi_b^-1(alpha) - E b) d alpha`
/// of two variables taken at the same belief level, i.e. both increasing in a function of
/// them (Theorem 1): the variance of `c_a a + c_b b` is
/// `c_a^2 G_aa + 2 c_a c_b G_ab + c_b^2 G_bb`. Means and the integral by quadrature.
///
/// # Errors
/// As [`integrate`].
pub fn numeric_gram_entry<A, B>(a: &A, b: &B) -> Result<f64>
where
    A: UncertaintyDistribution + ?Sized,
    B: UncertaintyDistribution + ?Sized,
{
    let mean_a = numeric_expected_value(a)?;
    let mean_b = numeric_expected_value(b)?;
    let mut breaks = a.smoothness_breaks();
    breaks.extend(b.smoothness_breaks());
    integrate(
        |level| (a.inverse_at(level) - mean_a) * (b.inverse_at(level) - mean_b),
        &breaks,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_value_logit_moment() {
        // integral_0^1 (alpha - 1/2) ln(alpha / (1 - alpha)) d alpha = 1/2
        let value = integrate(|l| (l.alpha() - 0.5) * l.log_odds(), &[]).unwrap();
        assert!((value - 0.5).abs() < 1e-14, "{value}");
    }

    #[test]
    fn hand_value_logit_square() {
        // integral_0^1 ln(alpha / (1 - alpha))^2 d alpha = pi^2 / 3
        let value = integrate(|l| l.log_odds() * l.log_odds(), &[]).unwrap();
        let exact = core::f64::consts::PI.powi(2) / 3.0;
        assert!((value / exact - 1.0).abs() < 1e-13, "{value}");
    }

    #[test]
    fn hand_value_log_product() {
        // integral_0^1 ln(alpha) ln(1 - alpha) d alpha = 2 - pi^2 / 6
        let value = integrate(|l| l.alpha().ln() * l.complement().ln(), &[]).unwrap();
        let exact = 2.0 - core::f64::consts::PI.powi(2) / 6.0;
        assert!((value / exact - 1.0).abs() < 1e-12, "{value}");
    }

    #[test]
    fn kink_with_breakpoint_is_exact() {
        // integral_0^1 |alpha - 0.3| d alpha = (0.09 + 0.49) / 2
        let value = integrate(|l| (l.alpha() - 0.3).abs(), &[0.3]).unwrap();
        assert!((value - 0.29).abs() < 1e-14, "{value}");
    }

    #[test]
    fn polynomial_on_pieces() {
        let value = integrate(|l| l.alpha().powi(3), &[0.2, 0.7, 0.7, 2.0, -1.0]).unwrap();
        assert!((value - 0.25).abs() < 1e-15, "{value}");
    }

    #[test]
    fn a_negligible_unsettled_piece_does_not_fail_the_integral() {
        // E[max(x, 0)^4] for Liu's normal x = e + k t (t the log-odds, k = sigma sqrt(3) / pi)
        // with the clamp at u = -e / k: E[x^4] minus k^4 integral_(t < u) (u - t)^4 d alpha,
        // i.e. e^4 + 6 e^2 sigma^2 + 4.2 sigma^4 - 24 k^4 sum_(i >= 1) (-1)^(i+1) z^i / i^4,
        // z = exp(u) (a Fermi-Dirac integral). Its clamped piece is zero up to rounding next
        // to the breakpoint, which once failed the whole integral.
        let (e, sigma) = (7.971_438_954_614_976, 2.362_181_338_276_091);
        let k = sigma * 3f64.sqrt() / core::f64::consts::PI;
        let z = (-e / k).exp();
        let polylog: f64 = (1..40)
            .map(|i| (-1f64).powi(i + 1) * z.powi(i) / f64::from(i).powi(4))
            .sum();
        let exact = e.powi(4) + 6.0 * e * e * sigma * sigma + 4.2 * sigma.powi(4)
            - 24.0 * k.powi(4) * polylog;
        let cut = 1.0 / (1.0 + (e / k).exp());
        let value = integrate(
            |l| {
                let x = e + k * l.log_odds();
                if x <= 0.0 { 0.0 } else { x.powi(4) }
            },
            &[cut],
        )
        .unwrap();
        assert!((value / exact - 1.0).abs() < 1e-12, "{value} vs {exact}");
    }

    #[test]
    fn divergent_integral_is_an_error() {
        // integral of 1 / (1 - alpha) diverges.
        let result = integrate(|l| 1.0 / l.complement(), &[]);
        assert!(result.is_err(), "{result:?}");
    }

    #[test]
    fn non_finite_integrand_is_an_error() {
        let result = integrate(|_| f64::NAN, &[]);
        assert!(matches!(result, Err(Error::NonFiniteValue { .. })));
    }
}
