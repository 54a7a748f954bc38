//! Distance-based indicators: GD (the paper's and pymoo's), IGD, GD+ and IGD+.

use super::validate::{finite_value, validate_pair};
use crate::error::Result;

/// Squared Euclidean distance.
#[inline]
fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The squared "plus" distance of Ishibuchi et al.: only the coordinates where the solution
/// `a` is worse than the reference point `z` count, `sum max(a_j - z_j, 0)^2`.
#[inline]
fn squared_plus_distance(a: &[f64], z: &[f64]) -> f64 {
    a.iter().zip(z).map(|(x, y)| (x - y).max(0.0).powi(2)).sum()
}

/// For each point of `from`, the smallest `squared(point, other)` over `to` (brute force,
/// O(|from| |to| M)); `to` is copied once into a contiguous buffer so that the inner loop
/// streams through memory.
fn nearest<P: AsRef<[f64]>, Q: AsRef<[f64]>>(
    from: &[P],
    to: &[Q],
    squared: impl Fn(&[f64], &[f64]) -> f64,
) -> impl Iterator<Item = f64> {
    let dimension = to.first().map_or(1, |q| q.as_ref().len().max(1));
    let flat: Vec<f64> = to.iter().flat_map(|q| q.as_ref().iter().copied()).collect();
    from.iter().map(move |a| {
        flat.chunks_exact(dimension)
            .map(|b| squared(a.as_ref(), b))
            .fold(f64::INFINITY, f64::min)
    })
}

/// The generational distance exactly as the paper defines it (Definition 18):
/// `GD = sqrt(sum_i d_i^2) / k`, `d_i` the Euclidean distance from the `i`-th of the `k` points
/// of `front` to the nearest point of `reference` (the true front).
///
/// This is Van Veldhuizen's original form; it is not pymoo's GD
/// ([`generational_distance`], the mean of `d_i`), and shrinks as `1 / sqrt(k)` for equal
/// distances. Table 1 of the paper reports this quantity.
///
/// # Errors
/// See the [module documentation](super).
pub fn generational_distance_paper<P: AsRef<[f64]>, Q: AsRef<[f64]>>(
    front: &[P],
    reference: &[Q],
) -> Result<f64> {
    validate_pair(front, reference)?;
    let sum: f64 = nearest(front, reference, squared_distance).sum();
    finite_value("generational distance", sum.sqrt() / front.len() as f64)
}

/// pymoo's generational distance: the mean Euclidean distance from each point of `front` to
/// the nearest point of `reference`.
///
/// # Errors
/// See the [module documentation](super).
pub fn generational_distance<P: AsRef<[f64]>, Q: AsRef<[f64]>>(
    front: &[P],
    reference: &[Q],
) -> Result<f64> {
    validate_pair(front, reference)?;
    let sum: f64 = nearest(front, reference, squared_distance)
        .map(f64::sqrt)
        .sum();
    finite_value("generational distance", sum / front.len() as f64)
}

/// The inverted generational distance (pymoo's IGD): the mean Euclidean distance from each
/// point of `reference` to the nearest point of `front`.
///
/// # Errors
/// See the [module documentation](super).
pub fn inverted_generational_distance<P: AsRef<[f64]>, Q: AsRef<[f64]>>(
    front: &[P],
    reference: &[Q],
) -> Result<f64> {
    validate_pair(front, reference)?;
    let sum: f64 = nearest(reference, front, squared_distance)
        .map(f64::sqrt)
        .sum();
    finite_value(
        "inverted generational distance",
        sum / reference.len() as f64,
    )
}

/// GD+ (Ishibuchi et al., 2015; pymoo's `GDPlus`): the mean over the points `a` of `front` of
/// `min_z sqrt(sum_j max(a_j - z_j, 0)^2)` over the points `z` of `reference`.
/// Never larger than [`generational_distance`].
///
/// # Errors
/// See the [module documentation](super).
pub fn generational_distance_plus<P: AsRef<[f64]>, Q: AsRef<[f64]>>(
    front: &[P],
    reference: &[Q],
) -> Result<f64> {
    validate_pair(front, reference)?;
    let sum: f64 = nearest(front, reference, squared_plus_distance)
        .map(f64::sqrt)
        .sum();
    finite_value("generational distance plus", sum / front.len() as f64)
}

/// IGD+ (Ishibuchi et al., 2015; pymoo's `IGDPlus`): the mean over the points `z` of
/// `reference` of `min_a sqrt(sum_j max(a_j - z_j, 0)^2)` over the points `a` of `front`.
/// Weakly Pareto compliant, unlike IGD.
///
/// # Errors
/// See the [module documentation](super).
pub fn inverted_generational_distance_plus<P: AsRef<[f64]>, Q: AsRef<[f64]>>(
    front: &[P],
    reference: &[Q],
) -> Result<f64> {
    validate_pair(front, reference)?;
    let sum: f64 = nearest(reference, front, |z, a| squared_plus_distance(a, z))
        .map(f64::sqrt)
        .sum();
    finite_value(
        "inverted generational distance plus",
        sum / reference.len() as f64,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const REFERENCE: [[f64; 2]; 3] = [[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]];

    #[test]
    fn hand_computed_distances() {
        // Nearest reference points: (0, 1) at 0.5, (1, 0) at distance 1 (3 - 4 - 5 triangle
        // scaled: (1.6, 0.8) - (1, 0) = (0.6, 0.8)).
        let front = [[0.0, 1.5], [1.6, 0.8]];
        let gd_paper = generational_distance_paper(&front, &REFERENCE).unwrap();
        assert!((gd_paper - (0.25f64 + 1.0).sqrt() / 2.0).abs() < 1e-15);
        let gd = generational_distance(&front, &REFERENCE).unwrap();
        assert!((gd - 0.75).abs() < 1e-15);
        // IGD: (0, 1) -> 0.5; (0.5, 0.5) -> min(|(-0.5, 1)|, |(1.1, 0.3)|) = sqrt(1.25);
        // (1, 0) -> 1.
        let igd = inverted_generational_distance(&front, &REFERENCE).unwrap();
        assert!((igd - (0.5 + 1.25f64.sqrt() + 1.0) / 3.0).abs() < 1e-15);
        // GD+: (0, 1.5) is worse than (0, 1) by 0.5 in f2 only: 0.5; (1.6, 0.8) against
        // (0.5, 0.5): (1.1, 0.3); against (1, 0): (0.6, 0.8) -> 1; against (0, 1):
        // (1.6, 0) -> 1.6. Min sqrt(1.21 + 0.09) = sqrt(1.3) vs 1 -> 1.
        let gd_plus = generational_distance_plus(&front, &REFERENCE).unwrap();
        assert!((gd_plus - 0.75).abs() < 1e-15);
        // IGD+: z = (0, 1): a = (0, 1.5) -> 0.5; z = (0.5, 0.5): a = (0, 1.5) -> (0, 1) -> 1,
        // a = (1.6, 0.8) -> (1.1, 0.3) -> sqrt(1.3): 1; z = (1, 0): (0, 1.5) -> 1.5,
        // (1.6, 0.8) -> 1: 1.
        let igd_plus = inverted_generational_distance_plus(&front, &REFERENCE).unwrap();
        assert!((igd_plus - 2.5 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn plus_distance_ignores_coordinates_where_the_solution_is_better() {
        // A point dominating the whole reference front has GD+ = IGD+ = 0 but GD > 0.
        let front = [[-1.0, -1.0]];
        assert_eq!(generational_distance_plus(&front, &REFERENCE).unwrap(), 0.0);
        assert_eq!(
            inverted_generational_distance_plus(&front, &REFERENCE).unwrap(),
            0.0
        );
        assert!(generational_distance(&front, &REFERENCE).unwrap() > 1.0);
    }

    /// Values computed once with pymoo 0.6.2 (`GD`, `IGD`, `GDPlus`, `IGDPlus` from
    /// `pymoo.indicators`, by `crates/moo/benches/compare/problems_pymoo_indicators.py`) for
    /// the fixed sets below.
    #[test]
    fn agrees_with_pymoo() {
        let reference = [[0.0, 1.0], [0.25, 0.5], [0.5, 0.25], [1.0, 0.0]];
        let front = [[0.1, 1.2], [0.3, 0.4], [0.9, 0.3], [0.6, 0.6]];
        let gd = generational_distance(&front, &reference).unwrap();
        let igd = inverted_generational_distance(&front, &reference).unwrap();
        let gd_plus = generational_distance_plus(&front, &reference).unwrap();
        let igd_plus = inverted_generational_distance_plus(&front, &reference).unwrap();
        for (ours, pymoo) in [
            (gd, PYMOO_GD),
            (igd, PYMOO_IGD),
            (gd_plus, PYMOO_GD_PLUS),
            (igd_plus, PYMOO_IGD_PLUS),
        ] {
            assert!((ours - pymoo).abs() < 1e-14, "{ours} vs {pymoo}");
        }
    }

    const PYMOO_GD: f64 = 0.25391086427645804;
    const PYMOO_IGD: f64 = 0.22540949066045157;
    const PYMOO_GD_PLUS: f64 = 0.2344030730535012;
    const PYMOO_IGD_PLUS: f64 = 0.18090169943749473;

    fn point_set(dimension: usize) -> impl Strategy<Value = Vec<Vec<f64>>> {
        prop::collection::vec(prop::collection::vec(-10.0..10.0f64, dimension), 1..30)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]

        #[test]
        fn igd_is_non_negative_and_zero_for_the_reference_itself(reference in point_set(3), front in point_set(3)) {
            prop_assert!(inverted_generational_distance(&front, &reference).unwrap() >= 0.0);
            prop_assert_eq!(inverted_generational_distance(&reference, &reference).unwrap(), 0.0);
            prop_assert_eq!(generational_distance(&reference, &reference).unwrap(), 0.0);
            prop_assert_eq!(inverted_generational_distance_plus(&reference, &reference).unwrap(), 0.0);
        }

        #[test]
        fn plus_variants_never_exceed_plain_ones(reference in point_set(2), front in point_set(2)) {
            let gd = generational_distance(&front, &reference).unwrap();
            prop_assert!(generational_distance_plus(&front, &reference).unwrap() <= gd + 1e-12);
            let igd = inverted_generational_distance(&front, &reference).unwrap();
            prop_assert!(inverted_generational_distance_plus(&front, &reference).unwrap() <= igd + 1e-12);
            // sqrt(sum d^2) <= sum d, so the paper's GD never exceeds pymoo's.
            prop_assert!(generational_distance_paper(&front, &reference).unwrap() <= gd + 1e-12);
        }
    }
}
