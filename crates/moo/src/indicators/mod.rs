//! Quality indicators of approximation fronts (all objectives minimised).
//!
//! Every indicator is a plain function over point containers (`&[P]` with `P: AsRef<[f64]>`,
//! so `Vec<Vec<f64>>`, `&[[f64; 2]]` and slices of slices all work) and returns a `Result`:
//! an empty set is [`MooError::Empty`](crate::MooError::Empty), points of different
//! dimensions are [`MooError::DimensionMismatch`](crate::MooError::DimensionMismatch), and a
//! NaN or infinite coordinate is [`MooError::NonFinitePoint`](crate::MooError::NonFinitePoint).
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
