//! The exact hypervolumes of a sequence of fronts (a run's fronts, generation by generation),
//! each from the one before it when few points changed.
//!
//! Consecutive fronts of a run share most of their points (the default plan's recorded fronts:
//! about 7 of 186 enter and 6 leave between records). With `C` the points both fronts hold,
//! `A` those that entered and `R` those that left,
//!
//! `HV(to) = HV(from) + [HV(C + A) - HV(C)] - [HV(C + R) - HV(C)]`,
//!
//! and each bracket is a sum of exclusive contributions, one point at a time: the point `p`
//! added to a set `S` adds `prod_k (r_k - p_k) - HV(limit(S, p))`, where
//! `limit(S, p) = { max(p, q) : q in S }` is the part of `p`'s box that `S` already covers
//! (the step of WFG, While, Bradstreet and Barone, 2012). The change costs a few contributions
//! against sets of the front's size instead of the whole WFG recursion. Every step is exact
//! arithmetic on the same points, so a value differs from [`hypervolume`](super::hypervolume)
//! of the same front only by rounding (tested to 1e-12 relative); to keep that rounding from
//! adding up, a value is computed directly when more than a quarter of the points changed, and
//! after [`CHAIN`] values in a row from changes.

use super::hypervolume::{exact_volume, prepare};
use super::validate::finite_value;
use crate::error::Result;
use std::cmp::Ordering;

/// At most this many values in a row come from the change of the one before (then one is
/// computed directly): the rounding of at most this many changes adds up.
pub(super) const CHAIN: usize = 16;

/// How one value of the sequence is computed.
enum Step {
    /// By [`exact_volume`] of the front itself.
    Direct,
    /// As the value before plus the change to this front.
    Change(Difference),
}

/// What two consecutive fronts (rows strictly better than the reference point, flat) share
/// and what differs: distinct rows, each in the order of the front that holds it.
#[derive(Debug, Default)]
struct Difference {
    /// The rows of both fronts.
    common: Vec<f64>,
    /// The rows of the later front only.
    entered: Vec<f64>,
    /// The rows of the earlier front only.
    left: Vec<f64>,
}

/// The exact hypervolume of each front of `fronts` with respect to `reference_point`, as
/// [`hypervolume`](super::hypervolume) gives it up to rounding (to 1e-12 relative), computed
/// from the value before it when at most a quarter of the points changed (module
/// documentation). With the `parallel` feature the values are computed on rayon's pool; the
/// result does not depend on the number of threads.
///
/// ```
/// use skyfront_moo::indicators::hypervolume_sequence;
///
/// // A staircase in 2-D, then one point moved: areas 6 and 6 + 0.5.
/// let first = vec![[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]];
/// let second = vec![[1.0, 3.0], [1.5, 2.0], [3.0, 1.0]];
/// let values = hypervolume_sequence(&[first, second], &[4.0, 4.0])?;
/// assert_eq!(values, vec![6.0, 6.5]);
/// # Ok::<(), skyfront_moo::MooError>(())
/// ```
///
/// # Errors
/// The errors of [`hypervolume`](super::hypervolume) for the first front that has one (an
/// empty front, points of another dimension than the reference point, a non-finite value).
pub fn hypervolume_sequence<F, P>(fronts: &[F], reference_point: &[f64]) -> Result<Vec<f64>>
where
    F: AsRef<[P]>,
    P: AsRef<[f64]>,
{
    let prepared: Vec<Vec<f64>> = fronts
        .iter()
        .map(|front| prepare(front.as_ref(), reference_point).map(|(flat, _)| flat))
        .collect::<Result<_>>()?;
    let dimension = reference_point.len();
    let steps = plan_steps(&prepared, dimension);
    let compute = |(k, step): (usize, &Step)| match step {
        Step::Direct => exact_volume(prepared[k].clone(), dimension, reference_point),
        Step::Change(difference) => change(difference, dimension, reference_point),
    };
    #[cfg(feature = "parallel")]
    let computed: Vec<f64> = {
        use rayon::prelude::*;
        steps.par_iter().enumerate().map(compute).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let computed: Vec<f64> = steps.iter().enumerate().map(compute).collect();
    let mut values: Vec<f64> = Vec::with_capacity(computed.len());
    for (step, value) in steps.iter().zip(computed) {
        let value = match (step, values.last()) {
            (Step::Change(_), Some(before)) => before + value,
            _ => value,
        };
        values.push(finite_value("hypervolume", value)?);
    }
    Ok(values)
}

/// Which values are computed directly and which from a change: the first, every one after
/// [`CHAIN`] changes, and every front where more than a quarter of the rows changed. The
/// differences of consecutive fronts are found in parallel (each is pure), the choice in order.
fn plan_steps(prepared: &[Vec<f64>], dimension: usize) -> Vec<Step> {
    let find = |k: usize| -> Option<Difference> {
        let before = k.checked_sub(1)?;
        Some(difference(&prepared[before], &prepared[k], dimension))
    };
    #[cfg(feature = "parallel")]
    let differences: Vec<Option<Difference>> = {
        use rayon::prelude::*;
        (0..prepared.len()).into_par_iter().map(find).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let differences: Vec<Option<Difference>> = (0..prepared.len()).map(find).collect();
    let mut steps = Vec::with_capacity(prepared.len());
    let mut chain = 0;
    for (to, difference) in prepared.iter().zip(differences) {
        match difference {
            Some(d)
                if chain < CHAIN
                    && 4 * (d.entered.len() + d.left.len()) <= to.len().max(d.common.len()) =>
            {
                chain += 1;
                steps.push(Step::Change(d));
            }
            _ => {
                chain = 0;
                steps.push(Step::Direct);
            }
        }
    }
    steps
}

/// The rows (distinct, by their bits) both fronts hold, and those only one holds: both
/// fronts' rows sorted by their bits and merged (no hashing, no allocation per row).
fn difference(from: &[f64], to: &[f64], dimension: usize) -> Difference {
    let from_rows = Rows::sorted(from, dimension);
    let to_rows = Rows::sorted(to, dimension);
    let mut from_shared = vec![false; from_rows.order.len()];
    let mut to_shared = vec![false; to_rows.order.len()];
    let (mut i, mut j) = (0, 0);
    while i < from_rows.order.len() && j < to_rows.order.len() {
        let a = from_rows.row(from_rows.order[i]);
        let b = to_rows.row(to_rows.order[j]);
        match compare_bits(a, b) {
            Ordering::Less => i = from_rows.mark_run(i, &mut from_shared),
            Ordering::Greater => j = to_rows.mark_run(j, &mut to_shared),
            Ordering::Equal => {
                from_shared[from_rows.order[i]] = true;
                to_shared[to_rows.order[j]] = true;
                i = from_rows.mark_run(i, &mut from_shared);
                j = to_rows.mark_run(j, &mut to_shared);
            }
        }
    }
    let mut result = Difference::default();
    for (k, row) in to.chunks_exact(dimension).enumerate() {
        if to_rows.first[k] {
            let side = if to_shared[k] {
                &mut result.common
            } else {
                &mut result.entered
            };
            side.extend_from_slice(row);
        }
    }
    for (k, row) in from.chunks_exact(dimension).enumerate() {
        if from_rows.first[k] && !from_shared[k] {
            result.left.extend_from_slice(row);
        }
    }
    result
}

/// The rows of a flat front sorted by their bits, and which row is the first (in the front's
/// order) of its copies.
struct Rows<'a> {
    flat: &'a [f64],
    dimension: usize,
    order: Vec<usize>,
    first: Vec<bool>,
}

impl<'a> Rows<'a> {
    fn sorted(flat: &'a [f64], dimension: usize) -> Self {
        let n = flat.len() / dimension;
        let row = |k: usize| &flat[k * dimension..(k + 1) * dimension];
        let mut order: Vec<usize> = (0..n).collect();
        // Ties (copies) by position, so the first of a run of copies is the front's first.
        order.sort_unstable_by(|&a, &b| compare_bits(row(a), row(b)).then(a.cmp(&b)));
        let first = vec![true; n];
        let mut rows = Self {
            flat,
            dimension,
            order,
            first,
        };
        let mut i = 0;
        while i < n {
            let start = i;
            i = rows.run_end(i);
            for &k in &rows.order[start + 1..i] {
                rows.first[k] = false;
            }
        }
        rows
    }

    fn row(&self, k: usize) -> &'a [f64] {
        &self.flat[k * self.dimension..(k + 1) * self.dimension]
    }

    /// The end of the run of copies that starts at sorted position `i`.
    fn run_end(&self, i: usize) -> usize {
        let head = self.row(self.order[i]);
        let mut end = i + 1;
        while end < self.order.len() && compare_bits(self.row(self.order[end]), head).is_eq() {
            end += 1;
        }
        end
    }

    /// Marks the rows of the run at sorted position `i` with `shared[row]` of its first row,
    /// and returns the run's end.
    fn mark_run(&self, i: usize, shared: &mut [bool]) -> usize {
        let end = self.run_end(i);
        let value = shared[self.order[i]];
        for &k in &self.order[i..end] {
            shared[k] = value;
        }
        end
    }
}

/// Rows ordered by the bits of their values, lexicographically.
fn compare_bits(a: &[f64], b: &[f64]) -> Ordering {
    a.iter()
        .map(|v| v.to_bits())
        .cmp(b.iter().map(|v| v.to_bits()))
}

/// `HV(to) - HV(from)`: what the entered rows add to the common ones, less what the rows that
/// left added to them.
fn change(difference: &Difference, dimension: usize, reference: &[f64]) -> f64 {
    let gained = added_volume(
        &difference.common,
        &difference.entered,
        dimension,
        reference,
    );
    let lost = added_volume(&difference.common, &difference.left, dimension, reference);
    gained - lost
}

/// `HV(base + extra) - HV(base)`, the rows of `extra` added one at a time, each adding its
/// box less the part the rows before it cover (its limit set's hypervolume).
fn added_volume(base: &[f64], extra: &[f64], dimension: usize, reference: &[f64]) -> f64 {
    let mut set = base.to_vec();
    let mut total = 0.0;
    for p in extra.chunks_exact(dimension) {
        let mut limit = Vec::with_capacity(set.len());
        for q in set.chunks_exact(dimension) {
            limit.extend(p.iter().zip(q).map(|(a, b)| a.max(*b)));
        }
        let covered = if limit.is_empty() {
            0.0
        } else {
            exact_volume(limit, dimension, reference)
        };
        let own: f64 = p.iter().zip(reference).map(|(a, r)| r - a).product();
        total += own - covered;
        set.extend_from_slice(p);
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::MooError;
    use crate::indicators::hypervolume;
    use proptest::prelude::*;

    #[test]
    fn three_dimensional_hand_computed() {
        // r = (2, 2, 2). The unit cube's corner point (1, 1, 1) dominates a box of volume 1;
        // adding (0, 1.5, 1.5) adds its box 2 x 0.5 x 0.5 = 0.5 less the part
        // [1, 2] x [1.5, 2] x [1.5, 2] the first covers (0.25): 1.25. Removing (1, 1, 1) then
        // leaves 0.5.
        let r = [2.0, 2.0, 2.0];
        let fronts = vec![
            vec![vec![1.0, 1.0, 1.0]],
            vec![vec![1.0, 1.0, 1.0], vec![0.0, 1.5, 1.5]],
            vec![vec![0.0, 1.5, 1.5]],
        ];
        // Each front computed directly (more than a quarter changed): the changes themselves.
        let d = difference(&[1.0, 1.0, 1.0], &[1.0, 1.0, 1.0, 0.0, 1.5, 1.5], 3);
        assert_eq!(change(&d, 3, &r), 0.25);
        let d = difference(&[1.0, 1.0, 1.0, 0.0, 1.5, 1.5], &[0.0, 1.5, 1.5], 3);
        assert_eq!(change(&d, 3, &r), -0.75);
        assert_eq!(
            hypervolume_sequence(&fronts, &r).unwrap(),
            vec![1.0, 1.25, 0.5]
        );
    }

    /// One point replaced per front: every value but the first and one after each [`CHAIN`]
    /// changes comes from the change, and each is the direct hypervolume.
    #[test]
    fn small_changes_chain_and_restart() {
        let point = |k: usize| -> Vec<f64> {
            // Points on the simplex sum = 1 in 4-D, mutually non-dominated.
            let t = (k % 97) as f64 / 97.0;
            let u = (k * 37 % 89) as f64 / 89.0;
            vec![t * u, t * (1.0 - u), (1.0 - t) * 0.5, (1.0 - t) * 0.5]
        };
        let mut front: Vec<Vec<f64>> = (0..12).map(point).collect();
        let mut fronts = vec![front.clone()];
        for k in 0..40 {
            front[k % 12] = point(100 + k);
            fronts.push(front.clone());
        }
        let prepared: Vec<Vec<f64>> = fronts.iter().map(|f| f.concat()).collect();
        let direct: Vec<usize> = plan_steps(&prepared, 4)
            .iter()
            .enumerate()
            .filter(|(_, s)| matches!(s, Step::Direct))
            .map(|(k, _)| k)
            .collect();
        assert_eq!(direct, vec![0, CHAIN + 1, 2 * CHAIN + 2]);
        let reference = [1.1; 4];
        let values = hypervolume_sequence(&fronts, &reference).unwrap();
        for (front, value) in fronts.iter().zip(values) {
            let exact = hypervolume(front, &reference).unwrap();
            assert!((value - exact).abs() <= 1e-12 * exact, "{value} vs {exact}");
        }
    }

    #[test]
    fn the_difference_counts_distinct_rows_and_ignores_order() {
        let from = [1.0, 2.0, 3.0, 4.0, 1.0, 2.0];
        let to = [3.0, 4.0, 5.0, 6.0, 5.0, 6.0];
        let d = difference(&from, &to, 2);
        assert_eq!(d.common, vec![3.0, 4.0]);
        assert_eq!(d.entered, vec![5.0, 6.0]);
        assert_eq!(d.left, vec![1.0, 2.0]);
    }

    #[test]
    fn errors_are_those_of_the_hypervolume() {
        let good = vec![vec![0.5, 0.5]];
        let empty: Vec<Vec<f64>> = Vec::new();
        let wrong = vec![vec![0.5, 0.5, 0.5]];
        assert!(matches!(
            hypervolume_sequence(&[good.clone(), empty], &[1.0, 1.0]),
            Err(MooError::Empty { .. })
        ));
        assert!(matches!(
            hypervolume_sequence(&[good, wrong], &[1.0, 1.0]),
            Err(MooError::DimensionMismatch { .. })
        ));
        let none: [Vec<Vec<f64>>; 0] = [];
        assert!(hypervolume_sequence(&none, &[1.0]).unwrap().is_empty());
    }

    /// A run-like sequence: a front, then `steps` fronts each from the one before with a few
    /// rows replaced (by a random point or by a copy), dropped or added, and at times shuffled.
    fn run_like(dimension: usize) -> impl Strategy<Value = Vec<Vec<Vec<f64>>>> {
        let point = move || prop::collection::vec(0.0..1.0f64, dimension);
        (
            prop::collection::vec(point(), 8..40),
            prop::collection::vec(
                (0usize..4, 0usize..64, point(), any::<bool>()),
                1..(2 * CHAIN + 4),
            ),
        )
            .prop_map(|(first, edits)| {
                let mut fronts = vec![first];
                for (kind, at, p, reverse) in edits {
                    let mut next = fronts[fronts.len() - 1].clone();
                    let i = at % next.len();
                    match kind {
                        0 => next[i] = p,
                        1 if next.len() > 1 => {
                            next.remove(i);
                        }
                        2 => next.push(p),
                        _ => next.push(next[i].clone()),
                    }
                    if reverse {
                        next.reverse();
                    }
                    fronts.push(next);
                }
                fronts
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Every value equals the direct hypervolume of its front to 1e-12 relative, for 2-6
        /// objectives, with the points that pass the reference point and the rows that repeat.
        #[test]
        fn each_value_is_the_direct_hypervolume(
            fronts in (2usize..7).prop_flat_map(run_like),
            reach in 0.8f64..1.2,
        ) {
            let reference = vec![reach; fronts[0][0].len()];
            let values = hypervolume_sequence(&fronts, &reference).unwrap();
            prop_assert_eq!(values.len(), fronts.len());
            for (front, value) in fronts.iter().zip(values) {
                let direct = hypervolume(front, &reference).unwrap();
                prop_assert!(
                    (value - direct).abs() <= 1e-12 * direct.abs().max(1e-300),
                    "{} vs {}", value, direct
                );
            }
        }
    }
}
