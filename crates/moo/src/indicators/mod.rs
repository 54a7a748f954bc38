//! Quality indicators of approximation fronts (all objectives minimised).
//!
//! Every indicator is a plain function over point containers (`&[P]` with `P: AsRef<[f64]>`,
//! so `Vec<Vec<f64>>`, `&[[f64; 2]]` and slices of slices all work) and returns a `Result`:
//! an empty set is [`MooError::Empty`](crate::MooError::Empty), points of different
//! dimensions are [`MooError::DimensionMismatch`](crate::MooError::DimensionMismatch), and a
//! NaN or infinite coordinate is [`MooError::NonFinitePoint`](crate::MooError::NonFinitePoint),
//! and a value past the largest `f64` (coordinates near `f64::MAX`, whose differences, squares
//! or products overflow) is [`MooError::IndicatorOverflow`](crate::MooError::IndicatorOverflow),
//! never `Ok(inf)` or NaN.
//!
//! | indicator | function | definition |
//! |---|---|---|
//! | GD of the paper | [`generational_distance_paper`] | Definition 18: `sqrt(sum d_i^2) / k` |
//! | GD (pymoo) | [`generational_distance`] | mean of `d_i` |
//! | IGD | [`inverted_generational_distance`] | mean distance from each reference point to the set |
//! | GD+ / IGD+ | [`generational_distance_plus`], [`inverted_generational_distance_plus`] | Ishibuchi et al. (2015), as pymoo |
//! | SP | [`spacing`] | Definition 17 (Schott), Manhattan nearest neighbours, `k - 1` |
//! | Delta | [`spread`], [`generalized_spread`] | Deb et al. (2002); Zhou et al. (2006) |
//! | HV | [`hypervolume`] and friends | exact (2-D sweep, 3-D sweep, WFG), Monte Carlo; [`hypervolume_sequence`] for a run's fronts, each from the one before |
//!
//! [`crowding_truncation`] cuts a set to a given size first, for comparisons at equal size.
//!
//! ```
//! use skyfront_moo::indicators::{generational_distance_paper, hypervolume, spacing};
//!
//! let reference = [[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]];
//! let front = [[0.0, 1.5], [1.0, 0.5]];
//! // d = (0.5, 0.5): GD = sqrt(0.25 + 0.25) / 2.
//! assert!((generational_distance_paper(&front, &reference)? - 0.5f64.sqrt() / 2.0).abs() < 1e-15);
//! // Both nearest-neighbour Manhattan distances are 2: perfectly even, SP = 0.
//! assert_eq!(spacing(&front)?, 0.0);
//! // Boxes [0, 2] x [1.5, 2] and [1, 2] x [0.5, 2] overlap in [1, 2] x [1.5, 2].
//! assert_eq!(hypervolume(&front, &[2.0, 2.0])?, 1.0 + 1.5 - 0.5);
//! # Ok::<(), skyfront_moo::MooError>(())
//! ```

mod distance;
mod hypervolume;
mod hypervolume_sequence;
mod spacing;
mod truncation;
mod validate;

pub use distance::{
    generational_distance, generational_distance_paper, generational_distance_plus,
    inverted_generational_distance, inverted_generational_distance_plus,
};
pub use hypervolume::{
    HypervolumeEstimate, hypervolume, hypervolume_2d, hypervolume_3d, hypervolume_monte_carlo,
    hypervolume_wfg, normalized_hypervolume,
};
pub use hypervolume_sequence::hypervolume_sequence;
pub use spacing::{generalized_spread, spacing, spread};
pub use truncation::crowding_truncation;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::MooError;

    /// Finite points whose differences, squares or products overflow give
    /// `IndicatorOverflow`, not `Ok(inf)` or NaN (QA of 2026-12-25); points just inside
    /// keep their values.
    #[test]
    fn indicators_that_overflow_are_errors() {
        let far = [[-1e200, 0.0], [1e200, 1.0]];
        let near = [[1e200, 0.0], [-1e200, 1.0]];
        let overflow = |result: crate::Result<f64>, name: &str| match result {
            Err(MooError::IndicatorOverflow { indicator }) => {
                assert!(indicator.starts_with(name), "{name}: named {indicator}")
            }
            other => panic!("{name}: {other:?}"),
        };
        // 2e200 apart: the squared distance overflows.
        let (east, west) = ([[1e200, 0.0]], [[-1e200, 0.0]]);
        overflow(
            generational_distance_paper(&east, &west),
            "generational distance",
        );
        overflow(generational_distance(&east, &west), "generational distance");
        overflow(inverted_generational_distance(&east, &west), "inverted");
        overflow(
            generational_distance_plus(&east, &west),
            "generational distance plus",
        );
        overflow(
            inverted_generational_distance_plus(&east, &west),
            "inverted generational distance plus",
        );
        overflow(
            spacing(&[[0.0, 0.0], [1e300, 1e300], [-1e300, 0.0]]),
            "spacing",
        );
        overflow(spread(&far, &near), "spread");
        overflow(generalized_spread(&far, &near), "generalized spread");
        let corners = [[-1e200, -1e200], [-1e200, 1.0]];
        overflow(hypervolume(&corners, &[1e200, 1e200]), "hypervolume");
        overflow(hypervolume_2d(&corners, &[1e200, 1e200]), "hypervolume");
        overflow(
            hypervolume_3d(&[[-1e200, -1e200, -1e200]], &[1.0, 1.0, 1.0]),
            "hypervolume",
        );
        overflow(
            hypervolume_wfg(&[[-1e200, -1e200, -1e200, -1e200]], &[1.0; 4]),
            "hypervolume",
        );
        let mut rng = <rand_xoshiro::Xoshiro256PlusPlus as rand::SeedableRng>::seed_from_u64(1);
        assert!(matches!(
            hypervolume_monte_carlo(&corners, &[1e200, 1e200], 10, &mut rng),
            Err(MooError::IndicatorOverflow { .. })
        ));
        assert!(matches!(
            hypervolume_sequence(&[corners.to_vec()], &[1e200, 1e200]),
            Err(MooError::IndicatorOverflow { .. })
        ));
        // Just inside: a box of 2^500 x 2^500 (exact in f64), a distance of 2^500.
        let side = 2f64.powi(500);
        assert_eq!(
            hypervolume(&[[0.0, 0.0]], &[side, side]),
            Ok(2f64.powi(1000))
        );
        assert_eq!(
            generational_distance(&[[side, 0.0]], &[[0.0, 0.0]]),
            Ok(side)
        );
    }

    #[test]
    fn validation_reports_each_kind_of_bad_input() {
        let empty: [[f64; 2]; 0] = [];
        assert_eq!(
            generational_distance(&empty, &[[0.0, 0.0]]),
            Err(MooError::Empty { what: "front" })
        );
        assert_eq!(
            inverted_generational_distance(&[[0.0, 0.0]], &empty),
            Err(MooError::Empty {
                what: "reference front"
            })
        );
        let ragged: Vec<Vec<f64>> = vec![vec![0.0, 1.0], vec![1.0]];
        assert_eq!(
            spacing(&ragged),
            Err(MooError::DimensionMismatch {
                what: "front",
                expected: 2,
                actual: 1
            })
        );
        assert_eq!(
            generational_distance(&[[0.0, 0.0]], &[[0.0, 0.0, 0.0]]),
            Err(MooError::DimensionMismatch {
                what: "reference front",
                expected: 2,
                actual: 3
            })
        );
        assert!(matches!(
            hypervolume(&[[0.0, f64::NAN]], &[1.0, 1.0]),
            Err(MooError::NonFinitePoint {
                what: "front",
                index: 0,
                coordinate: 1,
                ..
            })
        ));
        assert!(matches!(
            hypervolume(&[[0.0, 0.0]], &[1.0, f64::INFINITY]),
            Err(MooError::NonFinitePoint {
                what: "reference point",
                ..
            })
        ));
        let no_coordinates: Vec<Vec<f64>> = vec![vec![]];
        assert_eq!(spacing(&no_coordinates), Err(MooError::NoObjectives));
    }
}
