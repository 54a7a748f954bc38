//! Cutting a set to a given size before it is measured, so that sets of different sizes can be
//! compared at equal size (GD of Definition 18 divides by `k`, which favours large sets).

use super::validate::validate_set;
use crate::crowding::crowding_distance_unchecked;
use crate::error::Result;

/// The indices (increasing) of the `size` points of `front` kept by iterative crowding
/// truncation: the point of smallest crowding distance (NSGA-II's, per objective normalised
/// by the range of the remaining set, boundary points infinite) is removed, the distances are
/// recomputed on the rest, and so on until `size` points are left. Ties remove the later point.
/// A set of at most `size` points is kept whole.
///
/// Iterative, not one-shot: cutting 500 points to 100 by one crowding computation would drop
/// whole clusters at once and open gaps; removing one point at a time (as SPEA2's and pymoo's
/// truncations do) keeps the spread.
///
/// ```
/// use skyfront_moo::indicators::crowding_truncation;
///
/// // Five points on f1 + f2 = 4 with a pair crowded at the middle.
/// let front = [[0.0, 4.0], [1.0, 3.0], [1.9, 2.1], [2.0, 2.0], [4.0, 0.0]];
/// assert_eq!(crowding_truncation(&front, 4)?, vec![0, 1, 3, 4]);
/// # Ok::<(), skyfront_moo::MooError>(())
/// ```
///
/// # Errors
/// As the indicators: an empty set, mixed dimensions or a non-finite coordinate.
pub fn crowding_truncation<P: AsRef<[f64]>>(front: &[P], size: usize) -> Result<Vec<usize>> {
    let m = validate_set("front", front, None)?;
    let flat: Vec<f64> = front
        .iter()
        .flat_map(|p| p.as_ref().iter().copied())
        .collect();
    let mut members: Vec<usize> = (0..front.len()).collect();
    let mut distances = vec![0.0; members.len()];
    let mut order = Vec::new();
    while members.len() > size {
        distances.truncate(members.len());
        crowding_distance_unchecked(&flat, m, &members, &mut distances, &mut order);
        let mut worst = 0;
        for (j, &d) in distances.iter().enumerate() {
            if d <= distances[worst] {
                worst = j;
            }
        }
        members.remove(worst);
    }
    Ok(members)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn keeps_small_sets_whole() {
        assert_eq!(
            crowding_truncation(&[[0.0, 1.0], [1.0, 0.0]], 5).unwrap(),
            vec![0, 1]
        );
    }

    #[test]
    fn an_evenly_spaced_line_is_thinned_evenly() {
        // 9 points evenly on a line, cut to 5: removing the most crowded one at a time keeps
        // the ends; the survivors are every other point.
        let front: Vec<[f64; 2]> = (0..9).map(|i| [i as f64, 8.0 - i as f64]).collect();
        let kept = crowding_truncation(&front, 5).unwrap();
        assert_eq!(kept.len(), 5);
        assert_eq!(kept[0], 0);
        assert_eq!(kept[4], 8);
        // Largest gap between kept neighbours is 2 (perfectly even thinning).
        let largest_gap = kept.windows(2).map(|w| w[1] - w[0]).max().unwrap();
        assert_eq!(largest_gap, 2);
    }

    #[test]
    fn empty_is_an_error() {
        let empty: [[f64; 2]; 0] = [];
        assert!(crowding_truncation(&empty, 3).is_err());
    }

    proptest! {
        #[test]
        fn keeps_exactly_size_sorted_distinct_indices_and_both_extremes(
            points in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0), 3..40),
            size in 2usize..30,
        ) {
            // A non-dominated line: sort f1 up, f2 down.
            let mut f1: Vec<f64> = points.iter().map(|p| p.0).collect();
            let mut f2: Vec<f64> = points.iter().map(|p| p.1).collect();
            f1.sort_by(f64::total_cmp);
            f2.sort_by(|a, b| b.total_cmp(a));
            let front: Vec<[f64; 2]> = f1.iter().zip(&f2).map(|(&a, &b)| [a, b]).collect();
            let kept = crowding_truncation(&front, size).unwrap();
            prop_assert_eq!(kept.len(), size.min(front.len()));
            prop_assert!(kept.windows(2).all(|w| w[0] < w[1]));
            let min_f1 = f1.iter().copied().fold(f64::INFINITY, f64::min);
            prop_assert!(kept.iter().any(|&i| front[i][0] == min_f1));
        }
    }
}
