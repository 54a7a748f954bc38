//! Belief levels `alpha` in (0, 1), carried with their complement and log-odds.

use crate::error::{Error, Result};

/// A belief level `alpha` in the open interval (0, 1), stored together with its
/// complement `1 - alpha` and its log-odds `ln(alpha / (1 - alpha))`.
///
/// Why three numbers: the inverse distributions of Liu's normal and lognormal variables
/// are functions of the log-odds (`e + sigma sqrt(3) / pi ln(alpha / (1 - alpha))`), and
/// the exponential inverse is `-ln(1 - alpha) / lambda`. Near `alpha = 1` an `f64` alpha
/// cannot represent `1 - alpha` below `1.1e-16`, so a quadrature that only had `alpha`
/// would lose the tails that decide lognormal moments. A level built from its log-odds
/// keeps all three accurate (the complement down to `1e-304`), and [`BeliefLevel::reflected`]
/// swaps `alpha` and `1 - alpha` exactly, which is what the operational law (Theorem 1)
/// needs for decreasing arguments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeliefLevel {
    alpha: f64,
    complement: f64,
    log_odds: f64,
}

/// The logistic function `1 / (1 + exp(-t))`, accurate in both tails.
#[inline]
pub(crate) fn logistic(t: f64) -> f64 {
    if t >= 0.0 {
        1.0 / (1.0 + (-t).exp())
    } else {
        let e = t.exp();
        e / (1.0 + e)
    }
}

impl BeliefLevel {
    /// The level `alpha`; an error unless `0 < alpha < 1`.
    pub fn new(alpha: f64) -> Result<Self> {
        // The comparison also rejects NaN.
        if !(alpha > 0.0 && alpha < 1.0) {
            return Err(Error::LevelOutOfRange { alpha });
        }
        let complement = 1.0 - alpha;
        Ok(Self {
            alpha,
            complement,
            log_odds: alpha.ln() - (-alpha).ln_1p(),
        })
    }

    /// The level whose log-odds `ln(alpha / (1 - alpha))` is `log_odds`; an error if it is
    /// not finite. `alpha` (or its complement) may underflow to 0 for `|log_odds| > 745`.
    pub fn from_log_odds(log_odds: f64) -> Result<Self> {
        if !log_odds.is_finite() {
            return Err(Error::NonFiniteLogOdds { log_odds });
        }
        Ok(Self::from_log_odds_unchecked(log_odds))
    }

    #[inline]
    pub(crate) fn from_log_odds_unchecked(log_odds: f64) -> Self {
        Self {
            alpha: logistic(log_odds),
            complement: logistic(-log_odds),
            log_odds,
        }
    }

    /// The level of log-odds `log_odds` from `logistic(log_odds)` and `logistic(-log_odds)`
    /// already at hand (the quadrature's cached nodes): the same numbers as
    /// [`BeliefLevel::from_log_odds`] without recomputing them.
    #[inline]
    pub(crate) fn from_logistic_parts(alpha: f64, complement: f64, log_odds: f64) -> Self {
        Self {
            alpha,
            complement,
            log_odds,
        }
    }

    /// A level from `alpha` and `1 - alpha` computed separately (both must be > 0 and sum
    /// to 1 up to rounding); used by the quadrature on sub-intervals.
    #[inline]
    pub(crate) fn from_parts(alpha: f64, complement: f64) -> Self {
        Self {
            alpha,
            complement,
            log_odds: alpha.ln() - complement.ln(),
        }
    }

    /// `alpha`.
    #[inline]
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// `1 - alpha`, accurate even when `alpha` rounds to 1.
    #[inline]
    pub fn complement(&self) -> f64 {
        self.complement
    }

    /// `ln(alpha / (1 - alpha))`.
    #[inline]
    pub fn log_odds(&self) -> f64 {
        self.log_odds
    }

    /// The level `1 - alpha` (exact: the stored numbers are swapped).
    #[inline]
    #[must_use]
    pub fn reflected(&self) -> Self {
        Self {
            alpha: self.complement,
            complement: self.alpha,
            log_odds: -self.log_odds,
        }
    }
}

/// Largest log-odds magnitude searched by [`supremum_level`].
const SEARCH_LOG_ODDS: f64 = 700.0;

/// For a non-decreasing inverse distribution `inverse`, the level
/// `sup { alpha : inverse(alpha) <= x }` (or `< x` when `strict`), i.e. `M{f <= x}`
/// (or `M{f < x}`), by bisection on the log-odds (the distribution from its inverse, as the
/// operational law gives only the inverse). A NaN value of `inverse` counts as above `x`.
pub(crate) fn supremum_level<F>(mut inverse: F, x: f64, strict: bool) -> f64
where
    F: FnMut(BeliefLevel) -> f64,
{
    let below = |value: f64| if strict { value < x } else { value <= x };
    let mut low = -SEARCH_LOG_ODDS;
    let mut high = SEARCH_LOG_ODDS;
    if !below(inverse(BeliefLevel::from_log_odds_unchecked(low))) {
        return 0.0;
    }
    if below(inverse(BeliefLevel::from_log_odds_unchecked(high))) {
        return 1.0;
    }
    // Invariant: below(inverse(low)) and !below(inverse(high)). Stop when the log-odds
    // bracket is below 1e-15 absolutely or 4 ulps relatively (alpha is then exact to
    // about 2.5e-16).
    for _ in 0..200 {
        let width = high - low;
        if width <= 1e-15 || width <= 4.0 * f64::EPSILON * low.abs().max(high.abs()) {
            break;
        }
        let middle = 0.5 * (low + high);
        if below(inverse(BeliefLevel::from_log_odds_unchecked(middle))) {
            low = middle;
        } else {
            high = middle;
        }
    }
    logistic(0.5 * (low + high))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_levels_outside_the_open_unit_interval() {
        for alpha in [0.0, 1.0, -0.1, 1.5, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                BeliefLevel::new(alpha),
                Err(Error::LevelOutOfRange { .. })
            ));
        }
    }

    #[test]
    fn log_odds_round_trip() {
        let level = BeliefLevel::new(0.9).unwrap();
        assert!((level.log_odds() - 9.0f64.ln()).abs() < 1e-15);
        let back = BeliefLevel::from_log_odds(level.log_odds()).unwrap();
        assert!((back.alpha() - 0.9).abs() < 1e-15);
        assert!((back.complement() - 0.1).abs() < 1e-15);
    }

    #[test]
    fn far_tail_keeps_the_complement() {
        let level = BeliefLevel::from_log_odds(200.0).unwrap();
        assert_eq!(level.alpha(), 1.0);
        let expected = (-200.0f64).exp();
        assert!((level.complement() / expected - 1.0).abs() < 1e-14);
        let mirrored = level.reflected();
        assert_eq!(mirrored.alpha(), level.complement());
        assert_eq!(mirrored.log_odds(), -200.0);
    }

    #[test]
    fn supremum_level_inverts_the_logit() {
        // inverse = log-odds, so sup{alpha : t(alpha) <= 2} = logistic(2).
        let alpha = supremum_level(|l| l.log_odds(), 2.0, false);
        assert!((alpha - logistic(2.0)).abs() < 1e-15);
        assert_eq!(supremum_level(|l| l.log_odds(), 1e6, false), 1.0);
        assert_eq!(supremum_level(|l| l.log_odds(), -1e6, false), 0.0);
    }

    #[test]
    fn supremum_level_strict_at_an_atom() {
        // A constant 3: M{xi <= 3} = 1, M{xi < 3} = 0.
        assert_eq!(supremum_level(|_| 3.0, 3.0, false), 1.0);
        assert_eq!(supremum_level(|_| 3.0, 3.0, true), 0.0);
    }

    #[test]
    fn rejects_non_finite_log_odds() {
        assert!(matches!(
            BeliefLevel::from_log_odds(f64::NAN),
            Err(Error::NonFiniteLogOdds { .. })
        ));
    }
}
