//! Distribution indicators: the paper's spacing (Schott) and the spread Delta (Deb; Zhou).

use super::validate::{finite_value, validate_pair, validate_set};
use crate::error::{MooError, Result};

fn euclidean(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

fn manhattan(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum()
}

/// For each point, the distance to its nearest other point of the set.
fn nearest_neighbour_distances<P: AsRef<[f64]>>(
    points: &[P],
    distance: impl Fn(&[f64], &[f64]) -> f64,
) -> Vec<f64> {
    points
        .iter()
        .enumerate()
        .map(|(i, a)| {
            points
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, b)| distance(a.as_ref(), b.as_ref()))
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

fn too_few(what: &'static str, actual: usize) -> MooError {
    MooError::TooFewPoints {
        what,
        needed: 2,
        actual,
    }
}

/// The spacing of the paper (Definition 17, Schott 1995):
/// `SP = sqrt(1 / (k - 1) * sum_i (d_mean - d_i)^2)`, with
/// `d_i = min_{j != i} sum_m |f_m(x_i) - f_m(x_j)|` (Manhattan distance to the nearest other
/// point) and `d_mean` the mean of the `d_i`.
///
/// The paper's formula divides by `k - 1` (the sample standard deviation of the `d_i`), as
/// Schott does; `SP = 0` when all nearest-neighbour distances are equal. No reference front is
/// needed.
///
/// # Errors
/// [`MooError::TooFewPoints`] for fewer than 2 points; otherwise see the
/// [module documentation](super).
pub fn spacing<P: AsRef<[f64]>>(front: &[P]) -> Result<f64> {
    validate_set("front", front, None)?;
    if front.len() < 2 {
        return Err(too_few("front", front.len()));
    }
    let d = nearest_neighbour_distances(front, manhattan);
    let k = d.len() as f64;
    let mean = d.iter().sum::<f64>() / k;
    let sum: f64 = d.iter().map(|v| (mean - v).powi(2)).sum();
    finite_value("spacing", (sum / (k - 1.0)).sqrt())
}

/// Deb's spread `Delta` for two objectives (Deb, Pratap, Agarwal and Meyarivan, 2002, Eq. 1):
/// `Delta = (d_f + d_l + sum_i |d_i - d_mean|) / (d_f + d_l + (N - 1) d_mean)`.
///
/// The `N` points of `front` are sorted by `f1`; `d_i` are the `N - 1` Euclidean distances
/// between consecutive points and `d_mean` their mean; `d_f` and `d_l` are the distances from
/// the extreme points of `reference` (smallest `f1`, then smallest `f2`) to the first and last
/// points of the sorted front. `Delta = 0` for an evenly spread front that reaches both
/// extremes; `0` is also returned for the degenerate case where the denominator is 0 (all
/// points on both extremes). No normalisation is applied (as in jMetal's `Spread`).
///
/// # Errors
/// [`MooError::TooFewPoints`] for fewer than 2 points; [`MooError::DimensionMismatch`] unless
/// the points have two objectives (use [`generalized_spread`]); otherwise see the
/// [module documentation](super).
pub fn spread<P: AsRef<[f64]>, Q: AsRef<[f64]>>(front: &[P], reference: &[Q]) -> Result<f64> {
    let dimension = validate_pair(front, reference)?;
    if dimension != 2 {
        return Err(MooError::DimensionMismatch {
            what: "front point (spread needs two objectives)",
            expected: 2,
            actual: dimension,
        });
    }
    if front.len() < 2 {
        return Err(too_few("front", front.len()));
    }
    let lexicographic = |a: &&[f64], b: &&[f64]| crate::sorting::lexicographic(a, b);
    let mut sorted: Vec<&[f64]> = front.iter().map(AsRef::as_ref).collect();
    sorted.sort_by(lexicographic);
    let first_extreme = reference
        .iter()
        .map(AsRef::as_ref)
        .min_by(lexicographic)
        .ok_or(MooError::Empty {
            what: "reference front",
        })?;
    let last_extreme = reference
        .iter()
        .map(AsRef::as_ref)
        .min_by(|a: &&[f64], b: &&[f64]| a[1].total_cmp(&b[1]).then(a[0].total_cmp(&b[0])))
        .ok_or(MooError::Empty {
            what: "reference front",
        })?;
    let gaps: Vec<f64> = sorted.windows(2).map(|w| euclidean(w[0], w[1])).collect();
    let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
    let d_first = euclidean(first_extreme, sorted[0]);
    let d_last = euclidean(last_extreme, sorted[sorted.len() - 1]);
    let numerator = d_first + d_last + gaps.iter().map(|g| (g - mean).abs()).sum::<f64>();
    let denominator = d_first + d_last + gaps.len() as f64 * mean;
    finite_value("spread", numerator)?;
    finite_value("spread", denominator)?;
    Ok(if denominator > 0.0 {
        numerator / denominator
    } else {
        0.0
    })
}

/// The generalised spread `Delta*` of Zhou, Jin, Zhang, Sendhoff and Tsang (2006), for any
/// number of objectives (as jMetal's `GeneralizedSpread`):
/// `Delta* = (sum_m d(e_m, S) + sum_X |d(X, S) - d_mean|) / (sum_m d(e_m, S) + |S| d_mean)`,
/// where `e_m` is the point of `reference` with the largest `f_m` (an extreme of the true
/// front), `d(e, S)` the Euclidean distance from `e` to the nearest point of the set `S`,
/// `d(X, S)` the distance from `X` to its nearest other point of `S`, and `d_mean` the mean of
/// those. `0` is returned when the denominator is 0.
///
/// # Errors
/// [`MooError::TooFewPoints`] for fewer than 2 points; otherwise see the
/// [module documentation](super).
pub fn generalized_spread<P: AsRef<[f64]>, Q: AsRef<[f64]>>(
    front: &[P],
    reference: &[Q],
) -> Result<f64> {
    let dimension = validate_pair(front, reference)?;
    if front.len() < 2 {
        return Err(too_few("front", front.len()));
    }
    let mut extremes_distance = 0.0;
    for m in 0..dimension {
        let extreme = reference
            .iter()
            .map(AsRef::as_ref)
            .max_by(|a: &&[f64], b: &&[f64]| a[m].total_cmp(&b[m]))
            .ok_or(MooError::Empty {
                what: "reference front",
            })?;
        extremes_distance += front
            .iter()
            .map(|p| euclidean(extreme, p.as_ref()))
            .fold(f64::INFINITY, f64::min);
    }
    let d = nearest_neighbour_distances(front, euclidean);
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    let numerator = extremes_distance + d.iter().map(|v| (v - mean).abs()).sum::<f64>();
    let denominator = extremes_distance + d.len() as f64 * mean;
    finite_value("generalized spread", numerator)?;
    finite_value("generalized spread", denominator)?;
    Ok(if denominator > 0.0 {
        numerator / denominator
    } else {
        0.0
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spacing_of_hand_computed_sets() {
        // Evenly spaced on a line: every Manhattan nearest distance is 0.2 + 0.2.
        let even: Vec<[f64; 2]> = (0..6)
            .map(|i| [0.2 * i as f64, 1.0 - 0.2 * i as f64])
            .collect();
        assert!(spacing(&even).unwrap() < 1e-15);
        // Points at 0, 1, 3 on the f1 axis (f2 = 0): d = (1, 1, 2), mean 4/3,
        // sum of squares 1/9 + 1/9 + 4/9 = 2/3, over k - 1 = 2: 1/3.
        let uneven = [[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]];
        assert!((spacing(&uneven).unwrap() - (1.0f64 / 3.0).sqrt()).abs() < 1e-15);
        // Manhattan, not Euclidean: (0, 0), (1, 1), (3, 0): nearest of (0,0) is (1,1) at 2;
        // of (1, 1): 2 (to (0,0)) vs 3 (to (3,0)) -> 2; of (3, 0): 3 (to (1,1)) vs 3 -> 3.
        // d = (2, 2, 3): mean 7/3, squares 1/9 + 1/9 + 4/9 -> SP = sqrt(1/3).
        let manhattan_case = [[0.0, 0.0], [1.0, 1.0], [3.0, 0.0]];
        assert!((spacing(&manhattan_case).unwrap() - (1.0f64 / 3.0).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn spacing_needs_two_points() {
        assert_eq!(
            spacing(&[[1.0, 2.0]]),
            Err(MooError::TooFewPoints {
                what: "front",
                needed: 2,
                actual: 1
            })
        );
    }

    #[test]
    fn spread_of_hand_computed_sets() {
        let reference: Vec<[f64; 2]> = (0..=10)
            .map(|i| [0.1 * i as f64, 1.0 - 0.1 * i as f64])
            .collect();
        // The reference itself: evenly spread, reaches both extremes.
        assert!(spread(&reference, &reference).unwrap() < 1e-12);
        // Three points (0.2, 0.8), (0.4, 0.6), (0.8, 0.2): gaps sqrt(0.08), sqrt(0.32);
        // d_f = |(0, 1) - (0.2, 0.8)| = sqrt(0.08), d_l = |(1, 0) - (0.8, 0.2)| = sqrt(0.08).
        let front = [[0.8, 0.2], [0.2, 0.8], [0.4, 0.6]];
        let (a, b) = (0.08f64.sqrt(), 0.32f64.sqrt());
        let mean = (a + b) / 2.0;
        let expected = (a + a + (a - mean).abs() + (b - mean).abs()) / (a + a + 2.0 * mean);
        assert!((spread(&front, &reference).unwrap() - expected).abs() < 1e-15);
        // Two objectives only.
        assert!(matches!(
            spread(&[[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]], &[[0.0, 0.0, 0.0]]),
            Err(MooError::DimensionMismatch {
                expected: 2,
                actual: 3,
                ..
            })
        ));
    }

    #[test]
    fn generalized_spread_of_hand_computed_sets() {
        // The corners of the simplex: extremes are the points themselves, all nearest distances
        // sqrt(2): Delta* = 0.
        let corners = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(generalized_spread(&corners, &corners).unwrap() < 1e-15);
        // Two of the three corners: extremes distances 0, 0, sqrt(2); nearest distances
        // (sqrt 2, sqrt 2): (sqrt 2 + 0) / (sqrt 2 + 2 sqrt 2) = 1/3.
        let two = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        assert!((generalized_spread(&two, &corners).unwrap() - 1.0 / 3.0).abs() < 1e-15);
    }
}
