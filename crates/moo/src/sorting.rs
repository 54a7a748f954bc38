//! Non-dominated sorting: the partition of a point set into Pareto fronts `F_1, F_2, ...`
//! (Deb et al. 2002, Section III-A), plain or under Deb's constrained dominance.
//!
//! Points are given as one flat slice of `n * num_objectives` objective values, row after row
//! (the layout of [`crate::Population::all_objectives`]). The rank of a point is the index of
//! its front (0 for the non-dominated points).
//!
//! Algorithms (chosen automatically, same ranks):
//! - two objectives: a sweep in lexicographic order with a binary search over the fronts'
//!   last members, `O(N log N)` (Jensen 2003);
//! - more objectives: the Efficient Non-dominated Sort with Sequential Search, ENS-SS
//!   (Zhang, Tian, Cheng, Jin 2015): points in lexicographic order, each placed in the first
//!   front none of whose members dominates it; `O(M N^2)` worst case, far less in practice;
//! - [`naive_non_dominated_ranks`]: the textbook `O(M N^2)` definition, kept as the reference
//!   the property tests compare against.
//!
//! Constrained sorting ranks feasible points first (their Pareto fronts), then infeasible points
//! by increasing total violation; infeasible points of equal violation are Pareto-sorted among
//! themselves. This is exactly the front structure of [`crate::dominance::constrained_compare`].

use std::cmp::Ordering;

use crate::dominance::{constrained_dominates, pareto_dominates};
use crate::error::{MooError, Result};

/// Reusable non-dominated sorter: keeps its buffers between calls, so sorting every
/// generation allocates nothing once the buffers have grown.
///
/// ```
/// use skyfront_moo::sorting::NonDominatedSorting;
///
/// // Four points with two objectives: (1,4), (2,2), (3,3), (4,1).
/// let objectives = [1.0, 4.0, 2.0, 2.0, 3.0, 3.0, 4.0, 1.0];
/// let mut sorting = NonDominatedSorting::new();
/// sorting.sort(&objectives, 2)?;
/// assert_eq!(sorting.ranks(), &[0, 0, 1, 0]);
/// assert_eq!(sorting.num_fronts(), 2);
/// assert_eq!(sorting.front(1), &[2]);
/// # Ok::<(), skyfront_moo::MooError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct NonDominatedSorting {
    ranks: Vec<usize>,
    order: Vec<usize>,
    front_starts: Vec<usize>,
    work: Vec<usize>,
    tails: Vec<usize>,
    /// The infeasible indices of a constrained sort (its feasible ones are in `work`).
    infeasible: Vec<usize>,
    fronts: Vec<Vec<usize>>,
    keyed: Vec<u128>,
    packed: Vec<u64>,
    /// The merge's output in [`sort_keys`].
    merge: Vec<u64>,
    tail_values: Vec<(f64, f64)>,
    /// Every subset's points in lexicographic order, subsets in rank order.
    lexicographic: Vec<usize>,
    /// `lexicographic` grouped by front (stable), delimited by `front_starts`.
    lexicographic_fronts: Vec<usize>,
    /// Whether `order` holds the fronts of the last sort (not after
    /// `sort_constrained_lexicographic`).
    index_order: bool,
}

impl NonDominatedSorting {
    /// An empty sorter.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sorts `objectives` (`n` rows of `num_objectives` values) by Pareto dominance.
    ///
    /// # Errors
    /// [`MooError::NoObjectives`], [`MooError::RaggedBuffer`] or [`MooError::NonFinite`].
    pub fn sort(&mut self, objectives: &[f64], num_objectives: usize) -> Result<()> {
        let n = check_points(objectives, num_objectives)?;
        self.reset(n);
        self.work.extend(0..n);
        let mut work = std::mem::take(&mut self.work);
        let num_fronts = self.sort_subset(objectives, num_objectives, &mut work, 0);
        self.work = work;
        self.group_by_rank(num_fronts, true);
        Ok(())
    }

    /// Sorts by Deb's constrained dominance, given each point's total violation.
    ///
    /// # Errors
    /// As [`NonDominatedSorting::sort`], plus [`MooError::DimensionMismatch`] when
    /// `violations` does not have one value per point and [`MooError::NonFinite`] for a NaN or
    /// negative-infinite violation.
    pub fn sort_constrained(
        &mut self,
        objectives: &[f64],
        num_objectives: usize,
        violations: &[f64],
    ) -> Result<()> {
        self.sort_constrained_grouped(objectives, num_objectives, violations, true)
    }

    /// [`NonDominatedSorting::sort_constrained`] for NSGA-II's survival, which reads the
    /// fronts only in lexicographic order ([`NonDominatedSorting::front_lexicographic`],
    /// [`NonDominatedSorting::lexicographic_order`]): the fronts in index order are not
    /// grouped, and [`NonDominatedSorting::front`] panics until the next full sort.
    pub(crate) fn sort_constrained_lexicographic(
        &mut self,
        objectives: &[f64],
        num_objectives: usize,
        violations: &[f64],
    ) -> Result<()> {
        self.sort_constrained_grouped(objectives, num_objectives, violations, false)
    }

    fn sort_constrained_grouped(
        &mut self,
        objectives: &[f64],
        num_objectives: usize,
        violations: &[f64],
        index_order: bool,
    ) -> Result<()> {
        let n = check_points(objectives, num_objectives)?;
        check_violations(violations, n)?;
        self.reset(n);
        let mut work = std::mem::take(&mut self.work);
        let mut infeasible = std::mem::take(&mut self.infeasible);
        // Feasible and infeasible indices (each increasing) in one pass without a branch on
        // feasibility: every index is written at both cursors, and only its own moves on.
        work.resize(n, 0);
        infeasible.resize(n, 0);
        let (mut feasible_count, mut infeasible_count) = (0, 0);
        for (i, &violation) in violations.iter().enumerate() {
            let feasible = violation <= 0.0;
            work[feasible_count] = i;
            infeasible[infeasible_count] = i;
            feasible_count += usize::from(feasible);
            infeasible_count += usize::from(!feasible);
        }
        work.truncate(feasible_count);
        infeasible.truncate(infeasible_count);
        let mut next_rank = self.sort_subset(objectives, num_objectives, &mut work, 0);
        std::mem::swap(&mut work, &mut infeasible);
        self.infeasible = infeasible;
        work.sort_unstable_by(|&a, &b| violations[a].total_cmp(&violations[b]).then(a.cmp(&b)));
        let mut start = 0;
        while start < work.len() {
            let level = violations[work[start]];
            let mut end = start + 1;
            while end < work.len() && violations[work[end]] == level {
                end += 1;
            }
            next_rank =
                self.sort_subset(objectives, num_objectives, &mut work[start..end], next_rank);
            start = end;
        }
        self.work = work;
        self.group_by_rank(next_rank, index_order);
        Ok(())
    }

    /// Rank (front index, 0 = non-dominated) of every point.
    pub fn ranks(&self) -> &[usize] {
        &self.ranks
    }

    /// Number of fronts.
    pub fn num_fronts(&self) -> usize {
        self.front_starts.len().saturating_sub(1)
    }

    /// Indices of the points of front `k`, in increasing order. Panics if
    /// `k >= num_fronts()` (and after the crate's lexicographic-only sort, which NSGA-II's
    /// survival uses and which does not group them).
    pub fn front(&self, k: usize) -> &[usize] {
        assert!(
            self.index_order,
            "the fronts in index order are not grouped after a lexicographic-only sort"
        );
        &self.order[self.front_starts[k]..self.front_starts[k + 1]]
    }

    /// The fronts in order.
    pub fn fronts(&self) -> impl ExactSizeIterator<Item = &[usize]> + '_ {
        (0..self.num_fronts()).map(move |k| self.front(k))
    }

    /// The points of front `k` in lexicographic order of their objective vectors
    /// ([`lexicographic`], ties by index): the same set as [`NonDominatedSorting::front`], in
    /// the order the sweep visited them. With two objectives this is the front sorted by
    /// `f_1` and, reversed, nearly sorted by `f_2`, which lets the crowding distance skip its
    /// sorts. Panics if `k >= num_fronts()`.
    pub fn front_lexicographic(&self, k: usize) -> &[usize] {
        &self.lexicographic_fronts[self.front_starts[k]..self.front_starts[k + 1]]
    }

    /// Every point in the order the sorts visited them: for [`NonDominatedSorting::sort`] the
    /// lexicographic order of the objective vectors ([`lexicographic`], ties by index); for
    /// [`NonDominatedSorting::sort_constrained`] the feasible points in that order, then the
    /// infeasible points by increasing violation, those of equal violation in lexicographic
    /// order. NSGA-II writes its survivors in this order, so that the next generation's
    /// parents come to the sort as one sorted run.
    pub fn lexicographic_order(&self) -> &[usize] {
        &self.lexicographic
    }

    fn reset(&mut self, n: usize) {
        self.ranks.clear();
        self.ranks.resize(n, 0);
        self.order.clear();
        self.front_starts.clear();
        self.work.clear();
        self.lexicographic.clear();
    }

    /// Ranks the points of `subset` among themselves, writing ranks `first_rank..`; returns
    /// the first rank after the subset's fronts.
    fn sort_subset(
        &mut self,
        objectives: &[f64],
        m: usize,
        subset: &mut [usize],
        first_rank: usize,
    ) -> usize {
        if subset.is_empty() {
            return first_rank;
        }
        let row = |i: usize| &objectives[i * m..(i + 1) * m];
        // Lexicographic order: a point can only be dominated by points before it.
        if m <= 2 {
            let max_index = subset.iter().copied().max().unwrap_or(0) as u64;
            let index_bits = u64::BITS - max_index.leading_zeros();
            if index_bits <= 32 {
                self.sort_lexicographic_packed(objectives, m, subset, index_bits);
            } else {
                self.sort_lexicographic_wide(objectives, m, subset);
            }
        } else {
            // Ties by index, as the keyed sort: the ranks do not depend on it, the order of
            // `front_lexicographic` does.
            subset.sort_unstable_by(|&a, &b| lexicographic(row(a), row(b)).then(a.cmp(&b)));
        }
        self.lexicographic.extend_from_slice(subset);
        if m <= 2 {
            // Each front's last member has the smallest last objective of its front, and
            // "front k's last member dominates p" is monotone in k, so binary search works.
            // The tails' objective pairs are kept in `tail_values`; with lexicographic order
            // `tail <= p`, "tail dominates p" is `tail_2 <= p_2` and `tail != p`.
            self.tail_values.clear();
            let (pairs, _) = objectives.as_chunks::<2>();
            for &p in subset.iter() {
                let point = if m == 2 {
                    let [first, second] = pairs[p];
                    (first, second)
                } else {
                    (objectives[p], 0.0)
                };
                let dominates = |tail: &(f64, f64)| tail.1 <= point.1 && *tail != point;
                // Most points join the first front: one test before the binary search.
                let k = match self.tail_values.first() {
                    Some(first) if dominates(first) => {
                        1 + self.tail_values[1..].partition_point(dominates)
                    }
                    _ => 0,
                };
                if k == self.tail_values.len() {
                    self.tail_values.push(point);
                } else {
                    self.tail_values[k] = point;
                }
                self.ranks[p] = first_rank + k;
            }
            first_rank + self.tail_values.len()
        } else {
            // ENS-SS: scan the fronts in order; within a front, check the most recently added
            // members first (they are the likeliest dominators).
            let mut used = 0;
            for &p in subset.iter() {
                let x = row(p);
                let k = (0..used)
                    .find(|&k| {
                        !self.fronts[k]
                            .iter()
                            .rev()
                            .any(|&q| pareto_dominates(row(q), x))
                    })
                    .unwrap_or(used);
                if k == used {
                    if self.fronts.len() == used {
                        self.fronts.push(Vec::new());
                    }
                    self.fronts[used].clear();
                    used += 1;
                }
                self.fronts[k].push(p);
                self.ranks[p] = first_rank + k;
            }
            first_rank + used
        }
    }

    /// Orders `subset` (one or two objectives) lexicographically by `total_order_key`, ties by
    /// index: one `u64` per point, the first objective's key with its low `index_bits` bits
    /// replaced by the index. Sorting those orders the points by the key's high bits (then
    /// index); the runs of equal high bits (points whose first objectives agree to about 44
    /// bits: duplicates, in practice) are then sorted by the full keys and the index. Integer
    /// keys sort several times faster than comparing floats through the index, and a `u64`
    /// faster than a `u128`.
    fn sort_lexicographic_packed(
        &mut self,
        objectives: &[f64],
        m: usize,
        subset: &mut [usize],
        index_bits: u32,
    ) {
        let mask = if index_bits == 0 {
            0
        } else {
            u64::MAX >> (u64::BITS - index_bits)
        };
        self.packed.clear();
        self.packed.extend(
            subset
                .iter()
                .map(|&i| (total_order_key(objectives[i * m]) & !mask) | i as u64),
        );
        sort_keys(&mut self.packed, &mut self.merge);
        for (slot, &key) in subset.iter_mut().zip(&self.packed) {
            *slot = (key & mask) as usize;
        }
        // One branch-free pass decides whether any run of equal high bits exists at all.
        if !self
            .packed
            .windows(2)
            .fold(false, |any, pair| any | ((pair[0] ^ pair[1]) & !mask == 0))
        {
            return;
        }
        let mut start = 0;
        while start < subset.len() {
            let high = self.packed[start] & !mask;
            let mut end = start + 1;
            while end < subset.len() && self.packed[end] & !mask == high {
                end += 1;
            }
            if end - start > 1 {
                subset[start..end].sort_unstable_by_key(|&i| lexicographic_key(objectives, m, i));
            }
            start = end;
        }
    }

    /// [`NonDominatedSorting::sort_lexicographic_packed`] for indices beyond 32 bits: one
    /// `u128` per point, the first objective's key above the index, then the runs of equal
    /// first objectives by the full key.
    fn sort_lexicographic_wide(&mut self, objectives: &[f64], m: usize, subset: &mut [usize]) {
        self.keyed.clear();
        self.keyed.extend(
            subset
                .iter()
                .map(|&i| (u128::from(total_order_key(objectives[i * m])) << 64) | i as u128),
        );
        self.keyed.sort_unstable();
        for (slot, &key) in subset.iter_mut().zip(&self.keyed) {
            *slot = key as u64 as usize;
        }
        let mut start = 0;
        while start < subset.len() {
            let first = self.keyed[start] >> 64;
            let mut end = start + 1;
            while end < subset.len() && self.keyed[end] >> 64 == first {
                end += 1;
            }
            if end - start > 1 {
                subset[start..end].sort_unstable_by_key(|&i| lexicographic_key(objectives, m, i));
            }
            start = end;
        }
    }

    /// Fills `front_starts` and `lexicographic_fronts` from `ranks`, and `order` (counting
    /// sort, indices increasing within a front) when `index_order`, given the number of
    /// fronts (the sorts' next free rank).
    fn group_by_rank(&mut self, num_fronts: usize, index_order: bool) {
        debug_assert_eq!(
            num_fronts,
            self.ranks.iter().copied().max().map_or(0, |r| r + 1)
        );
        self.front_starts.resize(num_fronts + 1, 0);
        for &r in &self.ranks {
            self.front_starts[r + 1] += 1;
        }
        for k in 0..num_fronts {
            self.front_starts[k + 1] += self.front_starts[k];
        }
        self.index_order = index_order;
        if index_order {
            self.order.resize(self.ranks.len(), 0);
            // Use `tails` as the running insertion cursor of each front.
            self.tails.clear();
            self.tails
                .extend_from_slice(&self.front_starts[..num_fronts]);
            for (i, &r) in self.ranks.iter().enumerate() {
                self.order[self.tails[r]] = i;
                self.tails[r] += 1;
            }
        }
        // The same counting sort over the sweep's lexicographic order (every point was in
        // exactly one sorted subset), so each front keeps that order.
        self.lexicographic_fronts.resize(self.ranks.len(), 0);
        self.tails.clear();
        self.tails
            .extend_from_slice(&self.front_starts[..num_fronts]);
        for &i in &self.lexicographic {
            let r = self.ranks[i];
            self.lexicographic_fronts[self.tails[r]] = i;
            self.tails[r] += 1;
        }
    }
}

/// Sorts distinct keys below `u64::MAX` (the packed keys of finite values). A sorted leading
/// run (NSGA-II's parents, which survival writes in lexicographic order, come before the
/// offspring) is kept as it is: only the rest is sorted, then the two runs are merged
/// (branch-free) in place, the leading run copied to `merge` first. Distinct keys have one
/// sorted order, so the result is that of `sort_unstable` whatever the path.
fn sort_keys(keys: &mut Vec<u64>, merge: &mut Vec<u64>) {
    let run = 1 + keys.windows(2).take_while(|pair| pair[0] < pair[1]).count();
    if run >= keys.len() {
        return;
    }
    // Below a quarter a sorted run saves less than the merge costs.
    if run < MIN_MERGED_RUN || run * 4 < keys.len() {
        keys.sort_unstable();
        return;
    }
    keys[run..].sort_unstable();
    debug_assert!(keys.iter().all(|&key| key < u64::MAX));
    // Each run ends in a sentinel `u64::MAX`, above every key, so neither is read past its
    // end and the loop needs no test of which run is exhausted. The output position
    // `i + j - run` never passes the right run's cursor `j`, so no key is overwritten before
    // it is read.
    let len = keys.len();
    merge.clear();
    merge.extend_from_slice(&keys[..run]);
    merge.push(u64::MAX);
    keys.push(u64::MAX);
    let (mut i, mut j) = (0, run);
    for out in 0..len {
        let (a, b) = (merge[i], keys[j]);
        let take_left = a < b;
        keys[out] = std::hint::select_unpredictable(take_left, a, b);
        i += usize::from(take_left);
        j += usize::from(!take_left);
    }
    keys.pop();
}

/// The shortest sorted leading run [`sort_keys`] merges instead of sorting everything.
const MIN_MERGED_RUN: usize = 16;

/// The key of point `i` (one or two objectives) in the lexicographic order by
/// [`total_order_key`], ties by index.
#[inline]
fn lexicographic_key(objectives: &[f64], m: usize, i: usize) -> (u64, u64, usize) {
    let second = if m == 2 {
        total_order_key(objectives[2 * i + 1])
    } else {
        0
    };
    (total_order_key(objectives[i * m]), second, i)
}

/// A `u64` whose unsigned order is the order of [`f64::total_cmp`] (flip all bits of
/// negative values, the sign bit of positive ones).
#[inline]
pub(crate) fn total_order_key(x: f64) -> u64 {
    let bits = x.to_bits();
    if bits >> 63 == 1 {
        !bits
    } else {
        bits | (1 << 63)
    }
}

/// The lexicographic order of two objective vectors by [`f64::total_cmp`], first objective
/// first (NaN-safe; vectors of different lengths compare on their common prefix).
pub fn lexicographic(a: &[f64], b: &[f64]) -> Ordering {
    for (x, y) in a.iter().zip(b) {
        match x.total_cmp(y) {
            Ordering::Equal => continue,
            other => return other,
        }
    }
    Ordering::Equal
}

/// Checks a flat objective buffer; returns the number of points.
pub(crate) fn check_points(objectives: &[f64], num_objectives: usize) -> Result<usize> {
    if num_objectives == 0 {
        return Err(MooError::NoObjectives);
    }
    if !objectives.len().is_multiple_of(num_objectives) {
        return Err(MooError::RaggedBuffer {
            what: "objective buffer",
            len: objectives.len(),
            width: num_objectives,
        });
    }
    // A branch-free pass (it vectorises); the search for the first bad value only on a failure.
    if !objectives.iter().fold(true, |all, v| all & v.is_finite())
        && let Some((index, &value)) = objectives.iter().enumerate().find(|(_, v)| !v.is_finite())
    {
        return Err(MooError::NonFinite {
            what: "objective",
            index,
            value,
        });
    }
    Ok(objectives.len() / num_objectives)
}

fn check_violations(violations: &[f64], n: usize) -> Result<()> {
    if violations.len() != n {
        return Err(MooError::DimensionMismatch {
            what: "violations",
            expected: n,
            actual: violations.len(),
        });
    }
    let bad = |v: &f64| v.is_nan() || *v == f64::NEG_INFINITY;
    if violations.iter().fold(false, |any, v| any | bad(v))
        && let Some((index, &value)) = violations.iter().enumerate().find(|(_, v)| bad(v))
    {
        return Err(MooError::NonFinite {
            what: "violation",
            index,
            value,
        });
    }
    Ok(())
}

/// Pareto ranks of the points (convenience wrapper around [`NonDominatedSorting::sort`]).
///
/// # Errors
/// As [`NonDominatedSorting::sort`].
pub fn non_dominated_ranks(objectives: &[f64], num_objectives: usize) -> Result<Vec<usize>> {
    let mut sorting = NonDominatedSorting::new();
    sorting.sort(objectives, num_objectives)?;
    Ok(sorting.ranks)
}

/// Indices of the non-dominated points (rank 0), in increasing order.
///
/// # Errors
/// As [`NonDominatedSorting::sort`].
pub fn non_dominated_indices(objectives: &[f64], num_objectives: usize) -> Result<Vec<usize>> {
    let mut sorting = NonDominatedSorting::new();
    sorting.sort(objectives, num_objectives)?;
    Ok(if sorting.num_fronts() == 0 {
        Vec::new()
    } else {
        sorting.front(0).to_vec()
    })
}

/// The reference `O(M N^2)` sort straight from the definition: a point's rank is one more
/// than the largest rank of the points dominating it (0 when none does). Slow; for tests.
///
/// # Errors
/// As [`NonDominatedSorting::sort`].
pub fn naive_non_dominated_ranks(objectives: &[f64], num_objectives: usize) -> Result<Vec<usize>> {
    let n = check_points(objectives, num_objectives)?;
    naive_ranks(n, |a, b| {
        pareto_dominates(
            &objectives[a * num_objectives..(a + 1) * num_objectives],
            &objectives[b * num_objectives..(b + 1) * num_objectives],
        )
    })
}

/// The reference `O(M N^2)` sort under Deb's constrained dominance. Slow; for tests.
///
/// # Errors
/// As [`NonDominatedSorting::sort_constrained`].
pub fn naive_constrained_ranks(
    objectives: &[f64],
    num_objectives: usize,
    violations: &[f64],
) -> Result<Vec<usize>> {
    let n = check_points(objectives, num_objectives)?;
    check_violations(violations, n)?;
    let row = |i: usize| &objectives[i * num_objectives..(i + 1) * num_objectives];
    naive_ranks(n, |a, b| {
        constrained_dominates(row(a), violations[a], row(b), violations[b])
    })
}

fn naive_ranks(n: usize, dominates: impl Fn(usize, usize) -> bool) -> Result<Vec<usize>> {
    // Peel fronts: the points dominated by no remaining point form the next front.
    let mut ranks = vec![usize::MAX; n];
    let mut remaining: Vec<usize> = (0..n).collect();
    let mut rank = 0;
    while !remaining.is_empty() {
        let front: Vec<usize> = remaining
            .iter()
            .copied()
            .filter(|&p| !remaining.iter().any(|&q| dominates(q, p)))
            .collect();
        for &p in &front {
            ranks[p] = rank;
        }
        remaining.retain(|p| ranks[*p] == usize::MAX);
        rank += 1;
    }
    Ok(ranks)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Objective values with ties, signed zeros and neighbours a few ulps apart (which share
    /// the packed keys' high bits).
    fn tied_value() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(-0.0),
            Just(0.0),
            (0i32..3).prop_map(f64::from),
            (0u64..6).prop_map(|k| f64::from_bits(1.5f64.to_bits() + k)),
            (0u64..6).prop_map(|k| f64::from_bits((-2.5f64).to_bits() + (k << 20))),
            -1e3f64..1e3,
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn packed_lexicographic_order_equals_the_wide_one(
            m in 1usize..3,
            values in prop::collection::vec(tied_value(), 0..300),
            skip in 0usize..4,
        ) {
            let objectives = &values[..values.len() / m * m];
            let n = objectives.len() / m;
            // Some subsets skip points (as the constrained sort's feasible subset does).
            let subset: Vec<usize> = (0..n).filter(|i| skip == 0 || i % (skip + 1) != 0).collect();
            let mut sorting = NonDominatedSorting::new();
            let max_index = subset.iter().copied().max().unwrap_or(0) as u64;
            let mut packed = subset.clone();
            sorting.sort_lexicographic_packed(
                objectives, m, &mut packed, u64::BITS - max_index.leading_zeros(),
            );
            let mut wide = subset.clone();
            sorting.sort_lexicographic_wide(objectives, m, &mut wide);
            prop_assert_eq!(&packed, &wide);
            // And both are the lexicographic order of `total_cmp`, ties by index.
            let mut plain = subset;
            plain.sort_by(|&a, &b| {
                lexicographic(&objectives[a * m..(a + 1) * m], &objectives[b * m..(b + 1) * m])
                    .then(a.cmp(&b))
            });
            prop_assert_eq!(&packed, &plain);
        }

        /// The merge of a sorted leading run (NSGA-II's parents) with the sorted rest gives
        /// the sort of all keys (below `u64::MAX`, as packed keys of finite values are), for
        /// runs from none to all of them, around the thresholds.
        #[test]
        fn sort_keys_with_a_sorted_run_equals_sort_unstable(
            keys in prop::collection::btree_set(0..u64::MAX, 0..260),
            run_fraction in 0.0f64..=1.0,
            seed in any::<u64>(),
        ) {
            // Distinct keys in a random order, then a sorted leading run of them.
            let mut keys: Vec<u64> = keys.into_iter().collect();
            let mut state = seed | 1;
            for i in (1..keys.len()).rev() {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                keys.swap(i, (state % (i as u64 + 1)) as usize);
            }
            let run = (keys.len() as f64 * run_fraction) as usize;
            keys[..run].sort_unstable();
            let mut expected = keys.clone();
            expected.sort_unstable();
            let mut merge = Vec::new();
            sort_keys(&mut keys, &mut merge);
            prop_assert_eq!(&keys, &expected);
        }
    }

    #[test]
    fn sort_keys_merges_a_long_run_by_hand() {
        // 20 sorted even keys, then 10 odd ones in reverse: the merge path.
        let mut keys: Vec<u64> = (0..20).map(|k| 2 * k).collect();
        keys.extend((0..10).rev().map(|k| 4 * k + 1));
        let mut expected = keys.clone();
        expected.sort_unstable();
        let mut merge = Vec::new();
        sort_keys(&mut keys, &mut merge);
        assert_eq!(keys, expected);
        // The merge path copies the leading run and its sentinel.
        assert_eq!(merge.len(), 21, "the merge buffer was used");
    }

    #[test]
    fn hand_computed_three_objectives() {
        // (0,0,0) dominates all; (1,2,3) and (3,2,1) are incomparable; (3,3,3) is dominated by
        // both; (1,2,3) duplicated shares its rank.
        let objectives = [
            1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 3.0, 2.0, 1.0, 3.0, 3.0, 3.0, 1.0, 2.0, 3.0,
        ];
        let ranks = non_dominated_ranks(&objectives, 3).unwrap();
        assert_eq!(ranks, vec![1, 0, 1, 2, 1]);
    }

    #[test]
    fn constrained_puts_feasible_first_then_by_violation() {
        // Point 0 infeasible but best objectives; 1 and 2 feasible; 3 and 4 share a violation.
        let objectives = [0.0, 0.0, 1.0, 2.0, 2.0, 1.0, 5.0, 5.0, 4.0, 6.0];
        let violations = [0.5, 0.0, 0.0, 0.1, 0.1];
        let mut sorting = NonDominatedSorting::new();
        sorting
            .sort_constrained(&objectives, 2, &violations)
            .unwrap();
        assert_eq!(sorting.ranks(), &[2, 0, 0, 1, 1]);
        assert_eq!(sorting.front(0), &[1, 2]);
        assert_eq!(sorting.front(2), &[0]);
    }

    #[test]
    fn total_order_key_orders_like_total_cmp() {
        let values = [
            f64::NEG_INFINITY,
            -2.5,
            -0.0,
            0.0,
            1e-300,
            3.0,
            f64::INFINITY,
        ];
        for a in values {
            for b in values {
                assert_eq!(total_order_key(a).cmp(&total_order_key(b)), a.total_cmp(&b));
            }
        }
    }

    #[test]
    fn empty_input_has_no_fronts() {
        let mut sorting = NonDominatedSorting::new();
        sorting.sort(&[], 2).unwrap();
        assert_eq!(sorting.num_fronts(), 0);
        assert!(sorting.ranks().is_empty());
    }

    #[test]
    fn bad_input_is_rejected() {
        assert_eq!(
            non_dominated_ranks(&[1.0, 2.0, 3.0], 2),
            Err(MooError::RaggedBuffer {
                what: "objective buffer",
                len: 3,
                width: 2
            })
        );
        assert_eq!(non_dominated_ranks(&[1.0], 0), Err(MooError::NoObjectives));
        assert!(matches!(
            non_dominated_ranks(&[1.0, f64::NAN], 2),
            Err(MooError::NonFinite { index: 1, .. })
        ));
        let mut sorting = NonDominatedSorting::new();
        assert!(matches!(
            sorting.sort_constrained(&[1.0, 2.0], 2, &[0.0, 1.0]),
            Err(MooError::DimensionMismatch { .. })
        ));
    }

    fn points(max_objectives: usize) -> impl Strategy<Value = (usize, Vec<f64>)> {
        (1..=max_objectives, 0usize..60).prop_flat_map(|(m, n)| {
            // Small integer grid: many ties and duplicates, the hard cases.
            (
                Just(m),
                proptest::collection::vec((0i32..6).prop_map(f64::from), n * m),
            )
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn fast_sort_equals_naive_sort((m, objectives) in points(6)) {
            let fast = non_dominated_ranks(&objectives, m).unwrap();
            let naive = naive_non_dominated_ranks(&objectives, m).unwrap();
            prop_assert_eq!(fast, naive);
        }

        #[test]
        fn continuous_two_objective_sort_equals_naive(
            objectives in proptest::collection::vec(-1.0f64..1.0, 0..400)
                .prop_map(|mut v| { v.truncate(v.len() / 2 * 2); v })
        ) {
            let fast = non_dominated_ranks(&objectives, 2).unwrap();
            let naive = naive_non_dominated_ranks(&objectives, 2).unwrap();
            prop_assert_eq!(fast, naive);
        }

        #[test]
        fn constrained_sort_equals_naive(
            (m, objectives) in points(4),
            seeds in proptest::collection::vec(0u8..5, 60)
        ) {
            let n = objectives.len() / m;
            let violations: Vec<f64> =
                seeds[..n].iter().map(|&s| if s < 2 { 0.0 } else { f64::from(s) * 0.25 }).collect();
            let mut sorting = NonDominatedSorting::new();
            sorting.sort_constrained(&objectives, m, &violations).unwrap();
            let naive = naive_constrained_ranks(&objectives, m, &violations).unwrap();
            prop_assert_eq!(sorting.ranks(), naive.as_slice());
        }

        #[test]
        fn lexicographic_fronts_are_the_fronts_in_lexicographic_order(
            (m, objectives) in points(4),
            seeds in proptest::collection::vec(0u8..5, 60)
        ) {
            let n = objectives.len() / m;
            let violations: Vec<f64> =
                seeds[..n].iter().map(|&s| if s < 2 { 0.0 } else { f64::from(s) * 0.25 }).collect();
            let mut sorting = NonDominatedSorting::new();
            sorting.sort_constrained(&objectives, m, &violations).unwrap();
            let row = |i: usize| &objectives[i * m..(i + 1) * m];
            for k in 0..sorting.num_fronts() {
                let mut expected = sorting.front(k).to_vec();
                expected.sort_by(|&a, &b| lexicographic(row(a), row(b)).then(a.cmp(&b)));
                prop_assert_eq!(sorting.front_lexicographic(k), expected.as_slice());
            }
        }

        #[test]
        fn fronts_partition_the_points((m, objectives) in points(3)) {
            let mut sorting = NonDominatedSorting::new();
            sorting.sort(&objectives, m).unwrap();
            let n = objectives.len() / m;
            let mut seen = vec![false; n];
            for (k, front) in sorting.fronts().enumerate() {
                prop_assert!(!front.is_empty());
                for &i in front {
                    prop_assert!(!seen[i]);
                    seen[i] = true;
                    prop_assert_eq!(sorting.ranks()[i], k);
                }
            }
            prop_assert!(seen.iter().all(|&s| s));
        }
    }
}
