//! Crowding distance (Deb et al. 2002, Section III-B, Fig. 4).
//!
//! For a set of `l` points, for each objective `m`: sort the set by `f_m`; the two boundary
//! points get an infinite distance; every interior point `i` adds
//! `(f_m[i+1] - f_m[i-1]) / (f_m^max - f_m^min)`, the side of the cuboid formed by its
//! neighbours, normalised by the objective's range within the set. An objective with zero
//! range adds nothing (Deb's formula would divide 0 by 0). Ties in `f_m` are broken by position
//! in the set, so the result is deterministic.

use crate::error::{MooError, Result};
use crate::sorting::{check_points, total_order_key};

/// Crowding distances of the points `members` (indices of rows of `objectives`, `n` rows of
/// `num_objectives` values) within that set; `distances[j]` is the distance of `members[j]`.
/// `order` is a scratch buffer, reused to avoid allocating.
///
/// ```
/// use skyfront_moo::crowding::crowding_distance;
///
/// // Three points on the line f1 + f2 = 2: the middle one's cuboid spans the full range.
/// let objectives = [0.0, 2.0, 1.0, 1.0, 2.0, 0.0];
/// let mut distances = [0.0; 3];
/// crowding_distance(&objectives, 2, &[0, 1, 2], &mut distances, &mut Vec::new())?;
/// assert_eq!(distances, [f64::INFINITY, 2.0, f64::INFINITY]);
/// # Ok::<(), skyfront_moo::MooError>(())
/// ```
///
/// # Errors
/// [`MooError::NoObjectives`], [`MooError::RaggedBuffer`], [`MooError::NonFinite`],
/// [`MooError::DimensionMismatch`] when `distances` and `members` differ in length, or
/// [`MooError::InvalidParameter`] for a member index out of range.
pub fn crowding_distance(
    objectives: &[f64],
    num_objectives: usize,
    members: &[usize],
    distances: &mut [f64],
    order: &mut Vec<usize>,
) -> Result<()> {
    let n = check_points(objectives, num_objectives)?;
    if distances.len() != members.len() {
        return Err(MooError::DimensionMismatch {
            what: "crowding distance buffer",
            expected: members.len(),
            actual: distances.len(),
        });
    }
    if let Some(&bad) = members.iter().find(|&&i| i >= n) {
        return Err(MooError::InvalidParameter {
            name: "members",
            reason: format!("index {bad} out of range for {n} points"),
        });
    }
    crowding_distance_unchecked(objectives, num_objectives, members, distances, order);
    Ok(())
}

/// Crowding distances of all rows of `objectives` (convenience wrapper).
///
/// # Errors
/// As [`crowding_distance`].
pub fn crowding_distances(objectives: &[f64], num_objectives: usize) -> Result<Vec<f64>> {
    let n = check_points(objectives, num_objectives)?;
    let members: Vec<usize> = (0..n).collect();
    let mut distances = vec![0.0; n];
    crowding_distance(
        objectives,
        num_objectives,
        &members,
        &mut distances,
        &mut Vec::new(),
    )?;
    Ok(distances)
}

/// [`crowding_distance`] on inputs the crate has already checked.
pub(crate) fn crowding_distance_unchecked(
    objectives: &[f64],
    m: usize,
    members: &[usize],
    distances: &mut [f64],
    order: &mut Vec<usize>,
) {
    crowding_distance_with_buffer(objectives, m, members, distances, order, |k, out| {
        let value = |j: usize| objectives[members[j] * m + k];
        out.clear();
        out.extend(0..members.len());
        out.sort_unstable_by(|&a, &b| value(a).total_cmp(&value(b)).then(a.cmp(&b)));
    });
}

/// Reusable buffers for [`crowding_distance_keyed`].
#[derive(Debug, Clone, Default)]
pub(crate) struct CrowdingScratch {
    keyed: Vec<(u64, usize)>,
    order: Vec<usize>,
    /// Position in `members` of each row index (two-objective path).
    position: Vec<usize>,
    /// The front's objective pairs in lexicographic order (two-objective path).
    pairs: Vec<(f64, f64)>,
}

/// As [`crowding_distance_unchecked`], sorting integer keys held next to the positions (the
/// same order, several times faster); the hot path of NSGA-II's survival.
pub(crate) fn crowding_distance_keyed(
    objectives: &[f64],
    m: usize,
    members: &[usize],
    distances: &mut [f64],
    scratch: &mut CrowdingScratch,
) {
    let CrowdingScratch { keyed, order, .. } = scratch;
    let mut order_buffer = std::mem::take(order);
    crowding_distance_with_buffer(
        objectives,
        m,
        members,
        distances,
        &mut order_buffer,
        |k, out| {
            keyed.clear();
            keyed.extend(
                members
                    .iter()
                    .enumerate()
                    .map(|(j, &i)| (total_order_key(objectives[i * m + k]), j)),
            );
            keyed.sort_unstable();
            out.clear();
            out.extend(keyed.iter().map(|&(_, j)| j));
        },
    );
    *order = order_buffer;
}

/// As [`crowding_distance_keyed`] for two objectives, given the same members in lexicographic
/// order (`lexicographic`, from [`crate::sorting::NonDominatedSorting::front_lexicographic`]),
/// in `O(l)` instead of two sorts: in a front, lexicographic order is the order by `f_1`, and
/// reversed it is the order by `f_2` (mutually non-dominated points with a smaller `f_1` have a
/// larger `f_2`). Both orders are finished by an insertion sort on the same keys as the
/// general path (`(f_k, position)`, `f_k` in [`f64::total_cmp`] order), which leaves a sorted
/// order untouched and corrects the rare exceptions (equal points, `-0.0` against `0.0`), so
/// the distances are those of [`crowding_distance_keyed`] bit for bit, for any input.
pub(crate) fn crowding_distance_two_objectives(
    objectives: &[f64],
    members: &[usize],
    lexicographic: &[usize],
    distances: &mut [f64],
    scratch: &mut CrowdingScratch,
) {
    debug_assert_eq!(members.len(), lexicographic.len());
    let CrowdingScratch {
        keyed,
        position,
        pairs,
        ..
    } = scratch;
    // NSGA-II's survival gives the front in lexicographic order as the members: the usual
    // front's distances are then written in place, without the map of positions.
    if std::ptr::eq(members, lexicographic) && members.len() > 2 {
        distances.fill(0.0);
        if gather_strictly_monotone(objectives, lexicographic, pairs) {
            accumulate_monotone_in_order(pairs, distances);
            return;
        }
    }
    let needed = members.iter().copied().max().map_or(0, |i| i + 1);
    if position.len() < needed {
        position.resize(needed, 0);
    }
    for (j, &i) in members.iter().enumerate() {
        position[i] = j;
    }
    let l = members.len();
    distances.fill(0.0);
    if l <= 2 {
        distances.fill(f64::INFINITY);
        return;
    }
    if gather_strictly_monotone(objectives, lexicographic, pairs) {
        accumulate_monotone(pairs, lexicographic, position, distances);
        return;
    }
    for k in 0..2 {
        keyed.clear();
        let key = |i: usize| (total_order_key(objectives[2 * i + k]), position[i]);
        if k == 0 {
            keyed.extend(lexicographic.iter().map(|&i| key(i)));
        } else {
            keyed.extend(lexicographic.iter().rev().map(|&i| key(i)));
        }
        insertion_sort(keyed);
        // Deb's Fig. 4 as in `crowding_distance_with_buffer`, the same operations in the same
        // order; the values come back from their keys (the key is a bijection).
        let value = |t: usize| from_total_order_key(keyed[t].0);
        distances[keyed[0].1] = f64::INFINITY;
        distances[keyed[l - 1].1] = f64::INFINITY;
        let range = value(l - 1) - value(0);
        if range <= 0.0 {
            continue;
        }
        for t in 1..l - 1 {
            distances[keyed[t].1] += (value(t + 1) - value(t - 1)) / range;
        }
    }
}

/// Gathers the points' objective pairs in the given order into `pairs` and tells whether
/// they have strictly increasing `f_1` and strictly decreasing `f_2` (`<` on the values,
/// which for finite values implies the same strict order of their [`total_order_key`]s):
/// then each order by `(f_k, position)` is that order or its reverse, with no tie for the
/// position to break. The usual case in a front; equal points and a `-0.0` beside a `0.0`
/// are the exceptions, left to the keyed path.
fn gather_strictly_monotone(
    objectives: &[f64],
    lexicographic: &[usize],
    pairs: &mut Vec<(f64, f64)>,
) -> bool {
    pairs.clear();
    pairs.extend(
        lexicographic
            .iter()
            .map(|&i| (objectives[2 * i], objectives[2 * i + 1])),
    );
    pairs
        .windows(2)
        .fold(true, |all, w| all & (w[0].0 < w[1].0) & (w[0].1 > w[1].1))
}

/// Deb's Fig. 4 over a front [`gather_strictly_monotone`] accepted (`pairs` in lexicographic
/// order): the order by `f_1` is the lexicographic order and the order by `f_2` its reverse,
/// so both objectives' terms of a point come from its neighbours in `pairs`. The operations
/// are those of the keyed path, in the same order: the `f_2` neighbours' difference is the
/// keyed path's `value(t + 1) - value(t - 1)` in the reversed order, each point's distance
/// starts at `0.0`, then adds its `f_1` term, then its `f_2` term; so the same bits.
fn accumulate_monotone(
    pairs: &[(f64, f64)],
    lexicographic: &[usize],
    position: &[usize],
    distances: &mut [f64],
) {
    let l = pairs.len();
    let range_1 = pairs[l - 1].0 - pairs[0].0;
    let range_2 = pairs[0].1 - pairs[l - 1].1;
    // The keyed path skips a range `<= 0.0`; the values are finite, so that is `!(> 0.0)`.
    let (use_1, use_2) = (range_1 > 0.0, range_2 > 0.0);
    distances[position[lexicographic[0]]] = f64::INFINITY;
    distances[position[lexicographic[l - 1]]] = f64::INFINITY;
    for t in 1..l - 1 {
        let (before, after) = (pairs[t - 1], pairs[t + 1]);
        let mut distance = 0.0;
        if use_1 {
            distance += (after.0 - before.0) / range_1;
        }
        if use_2 {
            distance += (before.1 - after.1) / range_2;
        }
        distances[position[lexicographic[t]]] = distance;
    }
}

/// [`accumulate_monotone`] when the members are the front in lexicographic order: the same
/// operations in the same order, each distance written at its own position.
fn accumulate_monotone_in_order(pairs: &[(f64, f64)], distances: &mut [f64]) {
    let l = pairs.len();
    let range_1 = pairs[l - 1].0 - pairs[0].0;
    let range_2 = pairs[0].1 - pairs[l - 1].1;
    let (use_1, use_2) = (range_1 > 0.0, range_2 > 0.0);
    distances[0] = f64::INFINITY;
    distances[l - 1] = f64::INFINITY;
    for (distance, neighbours) in distances[1..l - 1].iter_mut().zip(pairs.windows(3)) {
        let (before, after) = (neighbours[0], neighbours[2]);
        let mut value = 0.0;
        if use_1 {
            value += (after.0 - before.0) / range_1;
        }
        if use_2 {
            value += (before.1 - after.1) / range_2;
        }
        *distance = value;
    }
}

/// The inverse of [`total_order_key`].
#[inline]
fn from_total_order_key(key: u64) -> f64 {
    f64::from_bits(if key >> 63 == 1 {
        key ^ (1 << 63)
    } else {
        !key
    })
}

/// Sorts a nearly sorted slice in `O(len + inversions)`.
fn insertion_sort<T: Ord + Copy>(values: &mut [T]) {
    for i in 1..values.len() {
        let current = values[i];
        let mut j = i;
        while j > 0 && values[j - 1] > current {
            values[j] = values[j - 1];
            j -= 1;
        }
        values[j] = current;
    }
}

/// The accumulation of Deb's Fig. 4, given a routine that fills `order` with the positions
/// `0..members.len()` sorted by objective `k` (ties by position).
fn crowding_distance_with_buffer(
    objectives: &[f64],
    m: usize,
    members: &[usize],
    distances: &mut [f64],
    order: &mut Vec<usize>,
    mut sort_by_objective: impl FnMut(usize, &mut Vec<usize>),
) {
    let l = members.len();
    distances.fill(0.0);
    if l <= 2 {
        distances.fill(f64::INFINITY);
        return;
    }
    for k in 0..m {
        sort_by_objective(k, order);
        let value = |j: usize| objectives[members[j] * m + k];
        let first = order[0];
        let last = order[l - 1];
        distances[first] = f64::INFINITY;
        distances[last] = f64::INFINITY;
        let range = value(last) - value(first);
        if range <= 0.0 {
            continue;
        }
        for w in order.windows(3) {
            let (previous, current, next) = (w[0], w[1], w[2]);
            // inf + finite stays inf, so boundary points of other objectives stay infinite.
            distances[current] += (value(next) - value(previous)) / range;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn hand_computed_four_points() {
        // f1 = 0, 1, 3, 4 and f2 = 4, 3, 1, 0: ranges 4 and 4.
        // Point 1: (3 - 0)/4 + (4 - 1)/4 = 1.5; point 2: (4 - 1)/4 + (3 - 0)/4 = 1.5.
        let objectives = [0.0, 4.0, 1.0, 3.0, 3.0, 1.0, 4.0, 0.0];
        let d = crowding_distances(&objectives, 2).unwrap();
        assert_eq!(d, vec![f64::INFINITY, 1.5, 1.5, f64::INFINITY]);
    }

    #[test]
    fn uneven_spacing() {
        // f1 = 0, 1, 4 (range 4), f2 = 4, 1, 0 (range 4): middle (4 - 0)/4 + (4 - 0)/4 = 2.
        // Add a fourth at (2, 0.5): order by f1 = 0,1,2,4 and by f2 = 0,0.5,1,4.
        let objectives = [0.0, 4.0, 1.0, 1.0, 4.0, 0.0, 2.0, 0.5];
        let d = crowding_distances(&objectives, 2).unwrap();
        // Point 1 (1, 1): f1 neighbours 0 and 2 -> 2/4; f2 neighbours 0.5 and 4 -> 3.5/4.
        assert!((d[1] - (0.5 + 0.875)).abs() < 1e-15);
        // Point 3 (2, 0.5): f1 neighbours 1 and 4 -> 3/4; f2 neighbours 0 and 1 -> 1/4.
        assert!((d[3] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn total_order_key_round_trips() {
        for x in [
            f64::NEG_INFINITY,
            -2.5,
            -0.0,
            0.0,
            5e-324,
            1.0,
            f64::MAX,
            f64::INFINITY,
        ] {
            assert_eq!(
                from_total_order_key(total_order_key(x)).to_bits(),
                x.to_bits()
            );
        }
    }

    #[test]
    fn monotone_fronts_take_the_direct_path_and_ties_do_not() {
        // (0, 3), (1, 2), (2, 0) in lexicographic order: strictly monotone.
        let objectives = [0.0, 3.0, 1.0, 2.0, 2.0, 0.0, 2.0, 0.0, 1.0, -0.0, 1.0, 0.0];
        let monotone =
            |order: &[usize]| gather_strictly_monotone(&objectives, order, &mut Vec::new());
        assert!(monotone(&[0, 1, 2]));
        // A duplicate (points 2 and 3), and -0.0 beside 0.0 in f_2 (points 4 and 5).
        assert!(!monotone(&[0, 1, 2, 3]));
        assert!(!monotone(&[4, 5]));
        // Hand-computed on the direct path: point 1 gets (2 - 0)/2 + (3 - 0)/3 = 2.
        let mut distances = [0.0; 3];
        two_objectives(&objectives, &[0, 1, 2], &[0, 1, 2], &mut distances);
        assert_eq!(distances, [f64::INFINITY, 2.0, f64::INFINITY]);
    }

    fn two_objectives(objectives: &[f64], members: &[usize], lex: &[usize], out: &mut [f64]) {
        let mut scratch = CrowdingScratch::default();
        crowding_distance_two_objectives(objectives, members, lex, out, &mut scratch);
    }

    #[test]
    fn small_sets_are_all_boundary() {
        assert_eq!(
            crowding_distances(&[1.0, 2.0, 3.0, 4.0], 2).unwrap(),
            vec![f64::INFINITY; 2]
        );
        assert!(crowding_distances(&[], 2).unwrap().is_empty());
    }

    #[test]
    fn bad_members_are_rejected() {
        let mut d = [0.0; 1];
        assert!(matches!(
            crowding_distance(&[1.0, 2.0], 2, &[3], &mut d, &mut Vec::new()),
            Err(MooError::InvalidParameter { .. })
        ));
        assert!(matches!(
            crowding_distance(&[1.0, 2.0], 2, &[0], &mut [], &mut Vec::new()),
            Err(MooError::DimensionMismatch { .. })
        ));
    }

    fn two_objective_points() -> impl Strategy<Value = Vec<f64>> {
        // A coarse grid (ties, duplicates, signed zeros) or continuous values.
        prop_oneof![
            proptest::collection::vec(
                prop_oneof![(-3i32..4).prop_map(f64::from), Just(-0.0)],
                0..120
            ),
            proptest::collection::vec(-1.0f64..1.0, 0..400),
        ]
        .prop_map(|mut v| {
            v.truncate(v.len() / 2 * 2);
            v
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn two_objective_path_equals_the_sorting_path_bit_for_bit(
            objectives in two_objective_points(),
            violation_seeds in proptest::collection::vec(0u8..4, 200),
        ) {
            use crate::sorting::NonDominatedSorting;
            let n = objectives.len() / 2;
            let violations: Vec<f64> = violation_seeds[..n]
                .iter()
                .map(|&s| if s < 2 { 0.0 } else { f64::from(s) })
                .collect();
            let mut sorting = NonDominatedSorting::new();
            sorting.sort_constrained(&objectives, 2, &violations).unwrap();
            let mut scratch = CrowdingScratch::default();
            for k in 0..sorting.num_fronts() {
                let front = sorting.front(k);
                let mut general = vec![0.0; front.len()];
                crowding_distance_keyed(&objectives, 2, front, &mut general, &mut scratch);
                let mut fast = vec![0.0; front.len()];
                crowding_distance_two_objectives(
                    &objectives,
                    front,
                    sorting.front_lexicographic(k),
                    &mut fast,
                    &mut scratch,
                );
                let bits = |d: &[f64]| d.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                prop_assert_eq!(bits(&fast), bits(&general));
                // NSGA-II's call: the members are the front in lexicographic order, the same
                // slice (the in-place path).
                let lex = sorting.front_lexicographic(k);
                let mut general = vec![0.0; lex.len()];
                crowding_distance_keyed(&objectives, 2, lex, &mut general, &mut scratch);
                let mut fast = vec![0.0; lex.len()];
                crowding_distance_two_objectives(&objectives, lex, lex, &mut fast, &mut scratch);
                prop_assert_eq!(bits(&fast), bits(&general));
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]

        #[test]
        fn properties(
            objectives in proptest::collection::vec(-10.0f64..10.0, 9..90)
                .prop_map(|mut v| { v.truncate(v.len() / 3 * 3); v }),
            scale in 0.1f64..10.0,
            shift in -5.0f64..5.0,
        ) {
            let m = 3;
            let n = objectives.len() / m;
            let d = crowding_distances(&objectives, m).unwrap();
            // Non-negative.
            prop_assert!(d.iter().all(|&x| x >= 0.0));
            // The minimiser and maximiser of every objective (first by position on ties) are
            // infinite.
            for k in 0..m {
                let values: Vec<f64> = (0..n).map(|i| objectives[i * m + k]).collect();
                let argmin = (0..n).min_by(|&a, &b| values[a].total_cmp(&values[b]).then(a.cmp(&b))).unwrap();
                let argmax = (0..n).max_by(|&a, &b| values[a].total_cmp(&values[b]).then(a.cmp(&b))).unwrap();
                prop_assert!(d[argmin].is_infinite() && d[argmax].is_infinite());
            }
            // Interior points: at most m (each objective adds at most its full range).
            prop_assert!(d.iter().filter(|x| x.is_finite()).all(|&x| x <= m as f64 + 1e-12));
            // Invariant under a positive affine change of one objective (normalisation).
            let moved: Vec<f64> = objectives
                .iter()
                .enumerate()
                .map(|(j, &v)| if j % m == 1 { v * scale + shift } else { v })
                .collect();
            let members: Vec<usize> = (0..n).collect();
            let mut keyed = vec![0.0; n];
            crowding_distance_keyed(&objectives, m, &members, &mut keyed, &mut CrowdingScratch::default());
            prop_assert_eq!(&keyed, &d);
            let d2 = crowding_distances(&moved, m).unwrap();
            for (a, b) in d.iter().zip(&d2) {
                prop_assert!(a == b || (a - b).abs() < 1e-9);
            }
        }
    }
}
