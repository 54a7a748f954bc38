//! The feasible and infeasible reserve sets of Section 5.1.3.
//!
//! Both are bounded sets of solutions (rows of a [`Population`]); both are truncated by the
//! crowding distance of NSGA-II ([`crate::crowding`]: per objective, the side of the cuboid of
//! the two neighbours normalised by the objective's range in the set, boundary points infinite;
//! the paper's "average side length" differs only by the factor `1 / M`, which changes no
//! comparison). Truncation keeps the `capacity` members of largest crowding distance computed
//! once on the whole set, as the paper says ("calculates the crowding distance of each particle
//! and retains the `N_a` most sparsely distributed"); ties go to the member that came first
//! (older members before new candidates), so the result is deterministic.

#[cfg(test)]
use crate::crowding::{CrowdingScratch, crowding_distance_keyed};
use crate::dominance::pareto_dominates;
use crate::error::Result;
use crate::population::Population;
use crate::sorting::{NonDominatedSorting, total_order_key};

use super::params::DuplicateObjectives;
use super::reserve_2d::{self, FeasibleScratch2d};

mod dominance_index;
mod upkeep;

use dominance_index::DominanceIndex;
use upkeep::{CarriedOrders, UpkeepScratch};

/// Scratch buffers shared by the reserve-set updates, so that an iteration allocates little.
#[derive(Debug, Clone)]
pub struct ReserveScratch {
    merged: Population,
    sorting: NonDominatedSorting,
    indices: Vec<usize>,
    distances: Vec<f64>,
    keep: Vec<bool>,
    sorted_front: Vec<[f64; 2]>,
    keyed_pairs: Vec<(u64, u64, usize)>,
    feasible_2d: FeasibleScratch2d,
    dominance: DominanceIndex,
    upkeep: UpkeepScratch,
    /// The infeasible reserve set's objective orders from its last truncation.
    infeasible_orders: CarriedOrders,
}

impl Default for ReserveScratch {
    fn default() -> Self {
        Self {
            merged: Population::new(0, 0, 0),
            sorting: NonDominatedSorting::new(),
            indices: Vec::new(),
            distances: Vec::new(),
            keep: Vec::new(),
            sorted_front: Vec::new(),
            keyed_pairs: Vec::new(),
            feasible_2d: FeasibleScratch2d::default(),
            dominance: DominanceIndex::default(),
            upkeep: UpkeepScratch::default(),
            infeasible_orders: CarriedOrders::default(),
        }
    }
}

/// Whether rows `a` of `pa` and `b` of `pb` are copies: same objective vector and, so that two
/// infeasible points with equal objectives but different violations both count, same
/// constraint values.
fn is_copy(pa: &Population, a: usize, pb: &Population, b: usize) -> bool {
    pa.objectives(a) == pb.objectives(b) && pa.constraints(a) == pb.constraints(b)
}

/// [`values_hash`] of a row's objective and constraint values (the sorting oracle's hash).
#[cfg(test)]
fn row_hash(set: &Population, i: usize) -> u64 {
    values_hash(set.objectives(i), set.constraints(i))
}

/// A 64-bit hash of the values `objectives` then `constraints` (either may be empty), equal
/// for equal values (`-0.0` is read as `0.0`, so values equal under `==` hash alike).
fn values_hash(objectives: &[f64], constraints: &[f64]) -> u64 {
    objectives
        .iter()
        .chain(constraints)
        .fold(0x243F_6A88_85A3_08D3, |h: u64, &v| {
            (h ^ (v + 0.0).to_bits())
                .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                .rotate_left(29)
        })
}

/// Removes from `indices` (rows of `set`, in increasing order) every row that copies an
/// earlier one ([`is_copy`]). Sorting the rows by (hash, position) puts copies next to each
/// other with the earliest first; within a run of equal hashes each row is compared with the
/// run's earlier kept rows (a run holds copies of one row unless two different rows share a
/// 64-bit hash). `O(k log k)` integer sorting. The oracle of [`upkeep::discard_copies`], which
/// the updates use (tests).
#[cfg(test)]
fn discard_copies(
    set: &Population,
    indices: &mut Vec<usize>,
    keyed: &mut Vec<(u64, usize)>,
    keep: &mut Vec<bool>,
) {
    keyed.clear();
    keyed.extend(
        indices
            .iter()
            .enumerate()
            .map(|(position, &i)| (row_hash(set, i), position)),
    );
    keyed.sort_unstable();
    keep.clear();
    keep.resize(indices.len(), true);
    let mut start = 0;
    while start < keyed.len() {
        let mut end = start + 1;
        while end < keyed.len() && keyed[end].0 == keyed[start].0 {
            end += 1;
        }
        for a in start + 1..end {
            let later = keyed[a].1;
            if keyed[start..a].iter().any(|&(_, earlier)| {
                keep[earlier] && is_copy(set, indices[later], set, indices[earlier])
            }) {
                keep[later] = false;
            }
        }
        start = end;
    }
    let mut slot = 0;
    indices.retain(|_| {
        slot += 1;
        keep[slot - 1]
    });
}

/// Keeps in `indices` (rows of `set`, increasing) the `capacity` rows of largest crowding
/// distance within `indices`, ties to the earlier row, and leaves them in increasing order.
/// The oracle of [`upkeep::truncate_by_crowding`], which the updates use (tests).
#[cfg(test)]
fn truncate_by_crowding(
    set: &Population,
    indices: &mut Vec<usize>,
    capacity: usize,
    distances: &mut Vec<f64>,
    crowding: &mut CrowdingScratch,
) {
    if indices.len() <= capacity {
        return;
    }
    distances.clear();
    distances.resize(indices.len(), 0.0);
    crowding_distance_keyed(
        set.all_objectives(),
        set.num_objectives(),
        indices,
        distances,
        crowding,
    );
    // Largest distance first, ties to the earlier row: the same order as sorting by
    // (distance descending, position), through integer keys.
    let mut ranking: Vec<(u64, usize)> = distances
        .iter()
        .enumerate()
        .map(|(j, d)| (!total_order_key(*d), j))
        .collect();
    ranking.sort_unstable();
    let mut ranking: Vec<usize> = ranking.into_iter().map(|(_, j)| j).collect();
    ranking.truncate(capacity);
    ranking.sort_unstable();
    for (slot, &position) in ranking.iter().enumerate() {
        indices[slot] = indices[position];
    }
    indices.truncate(capacity);
}

/// Section 5.1.3 (1): merges the feasible rows `rows` of `candidates` into the feasible
/// reserve set `reserve`: the union's Pareto non-dominated members are kept (copies per
/// `duplicates`), then, above `capacity`, the most crowded are dropped.
///
/// For two finite objectives the union is not built: the set's sorted order is kept between
/// updates and merged with the candidates (`reserve_2d.rs`), with the same result as the
/// general update (proptest).
///
/// # Errors
/// [`crate::MooError::DimensionMismatch`] when the populations differ in shape,
/// [`crate::MooError::NonFinite`] for a NaN objective.
pub fn update_feasible_reserve(
    reserve: &mut Population,
    candidates: &Population,
    rows: &[usize],
    capacity: usize,
    duplicates: DuplicateObjectives,
    scratch: &mut ReserveScratch,
) -> Result<()> {
    if !rows.is_empty() {
        reserve.check_same_shape(candidates)?;
    }
    if reserve_2d::applies(reserve, candidates, rows) {
        reserve_2d::update(
            reserve,
            candidates,
            rows,
            capacity,
            duplicates,
            &mut scratch.feasible_2d,
        );
        return Ok(());
    }
    update_feasible_reserve_general(reserve, candidates, rows, capacity, duplicates, scratch)
}

/// [`update_feasible_reserve`] through the union of the set and the candidates, for any
/// number of objectives (the oracle of the two-objective merge in the tests).
fn update_feasible_reserve_general(
    reserve: &mut Population,
    candidates: &Population,
    rows: &[usize],
    capacity: usize,
    duplicates: DuplicateObjectives,
    scratch: &mut ReserveScratch,
) -> Result<()> {
    let merged = &mut scratch.merged;
    merged.clone_from(reserve);
    for &i in rows {
        merged.push_from(candidates, i)?;
    }
    scratch.indices.clear();
    if merged.num_objectives() == 2 && merged.all_objectives().iter().all(|v| v.is_finite()) {
        // Only the first front is needed: one sort and a sweep for two objectives.
        first_front_2d(merged, &mut scratch.indices, &mut scratch.keyed_pairs);
    } else {
        scratch
            .sorting
            .sort(merged.all_objectives(), merged.num_objectives())?;
        if scratch.sorting.num_fronts() > 0 {
            scratch.indices.extend_from_slice(scratch.sorting.front(0));
        }
    }
    scratch.indices.sort_unstable();
    if duplicates == DuplicateObjectives::Discard {
        upkeep::discard_copies(
            &mut scratch.indices,
            |r| values_hash(merged.objectives(r), &[]),
            |a, b| is_copy(merged, a, merged, b),
            &mut scratch.upkeep,
        );
    }
    upkeep::truncate_by_crowding(
        &mut scratch.indices,
        capacity,
        merged.num_objectives(),
        |r| merged.objectives(r),
        &mut scratch.upkeep,
        None,
    );
    reserve.assign_rows(merged, &scratch.indices);
    Ok(())
}

/// The crowding distance that a point with objective vector `candidate` would have if it were
/// added (as the last row) to a set whose objective values, sorted per objective, are
/// `sorted_columns` (`sorted_columns[k]` holds the set's values of objective `k` in increasing
/// order, all columns the same length `n`).
///
/// Equal to [`crate::crowding::crowding_distances`] of the set with the point appended, read at
/// the point (the tests check this, ties included): per objective the point is a boundary
/// (infinite) when it lies strictly below the set's minimum or at or above its maximum (ties
/// are ordered by position, and the point comes last), otherwise it adds
/// `(next - previous) / range`, `previous` the largest set value `<=` the point's and `next`
/// the smallest `>` it. A set of fewer than two points makes every point a boundary.
pub fn insertion_crowding_distance(sorted_columns: &[Vec<f64>], candidate: &[f64]) -> f64 {
    let n = sorted_columns.first().map_or(0, Vec::len);
    if n < 2 {
        return f64::INFINITY;
    }
    let mut distance = 0.0;
    for (column, &value) in sorted_columns.iter().zip(candidate) {
        let (low, high) = (column[0], column[n - 1]);
        if value < low || value >= high {
            return f64::INFINITY;
        }
        // Number of set values <= value: at least 1 (value >= low) and below n (value < high).
        let at_or_below = column.partition_point(|&v| v <= value);
        let previous = column[at_or_below - 1];
        let next = column[at_or_below];
        distance += (next - previous) / (high - low);
    }
    distance
}

/// The feasible reserve set prepared for the sparse-area test of rule (b): its objective
/// columns sorted, and the mean of its members' finite crowding distances.
#[derive(Debug, Clone, Default)]
pub struct SparseAreaTest {
    sorted_columns: Vec<Vec<f64>>,
    mean_finite_distance: Option<f64>,
    threshold_factor: f64,
}

impl SparseAreaTest {
    /// Prepares the test for the feasible reserve set `feasible` and the factor `lambda_1`.
    pub fn new(feasible: &Population, sparse_factor: f64, scratch: &mut ReserveScratch) -> Self {
        let m = feasible.num_objectives();
        let n = feasible.len();
        // Two objectives: the feasible set's kept order gives both (the same values).
        let mut pair = [Vec::new(), Vec::new()];
        let sorted_columns = if m == 2
            && reserve_2d::crowding_and_columns(
                feasible,
                &mut scratch.feasible_2d,
                &mut pair,
                &mut scratch.distances,
            ) {
            pair.into_iter().collect()
        } else {
            // One order per objective gives both the sorted column and the crowding
            // distances' order (the same values as sorting each).
            let objectives = feasible.all_objectives();
            let mut sorted_columns = vec![Vec::with_capacity(n); m];
            let (keys, order, pairs) = scratch.upkeep.sort_buffers();
            upkeep::crowding_distances(
                objectives,
                m,
                n,
                &mut scratch.distances,
                keys,
                order,
                pairs,
                |k, order| {
                    sorted_columns[k].extend(order.iter().map(|&j| objectives[j as usize * m + k]));
                },
            );
            sorted_columns
        };
        let finite: Vec<f64> = scratch
            .distances
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .collect();
        let mean_finite_distance =
            (!finite.is_empty()).then(|| finite.iter().sum::<f64>() / finite.len() as f64);
        Self {
            sorted_columns,
            mean_finite_distance,
            threshold_factor: sparse_factor,
        }
    }

    /// The mean finite crowding distance of the feasible reserve set (`None` when every member
    /// is a boundary point, as in a set of at most two).
    pub fn mean_finite_distance(&self) -> Option<f64> {
        self.mean_finite_distance
    }

    /// Whether a point with objective vector `candidate` lies in a sparse area: its insertion
    /// crowding distance is at least `lambda_1` times the set's mean finite crowding distance.
    /// With no finite distance to compare against (a set of at most two points, or an empty
    /// one), every point counts as sparse.
    pub fn is_sparse(&self, candidate: &[f64]) -> bool {
        match self.mean_finite_distance {
            None => true,
            Some(mean) => {
                insertion_crowding_distance(&self.sorted_columns, candidate)
                    >= self.threshold_factor * mean
            }
        }
    }
}

/// Why a candidate of the infeasible reserve set is kept or dropped (Section 5.1.3 (2)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InfeasibleVerdict {
    /// Rule (a): it Pareto-dominates a member of the feasible reserve set.
    DominatesFeasible,
    /// Rule (b): no feasible member dominates it and it lies in a sparse area.
    SparseAndNotDominated,
    /// A feasible member dominates it.
    Dominated,
    /// Not dominated, but in a crowded area.
    Crowded,
}

impl InfeasibleVerdict {
    /// Whether the candidate stays in the infeasible reserve set.
    pub fn is_kept(self) -> bool {
        matches!(self, Self::DominatesFeasible | Self::SparseAndNotDominated)
    }
}

/// Rules (a) and (b) of Section 5.1.3 (2) for one infeasible candidate, against the feasible
/// reserve set `feasible` (already updated this iteration) and its prepared `sparse` test.
/// Dominance here is Pareto dominance in objective space only.
pub fn judge_infeasible_candidate(
    candidate: &[f64],
    feasible: &Population,
    sparse: &SparseAreaTest,
) -> InfeasibleVerdict {
    dominance_verdict(candidate, feasible).unwrap_or_else(|| sparse_verdict(candidate, sparse))
}

/// The part of [`judge_infeasible_candidate`] that needs only dominance: `Some` verdict when
/// the candidate dominates a feasible member or is dominated by one, `None` when the sparse
/// test decides.
fn dominance_verdict(candidate: &[f64], feasible: &Population) -> Option<InfeasibleVerdict> {
    let mut dominated = false;
    for j in 0..feasible.len() {
        let member = feasible.objectives(j);
        if pareto_dominates(candidate, member) {
            // The feasible set is mutually non-dominated, so no member can dominate a
            // candidate that dominates a member (transitivity).
            return Some(InfeasibleVerdict::DominatesFeasible);
        }
        if !dominated && pareto_dominates(member, candidate) {
            dominated = true;
        }
    }
    dominated.then_some(InfeasibleVerdict::Dominated)
}

/// Appends to `front` the rows of the 2-objective population `set` (finite objectives) that
/// no other row Pareto-dominates (copies included), in no particular order: the rows sorted by
/// (`f1`, `f2`) in `f64::total_cmp` order and swept once against the last row kept, as
/// [`NonDominatedSorting`] finds its first front (the same set, tested), without ranking the
/// other fronts. `O(n log n)`.
fn first_front_2d(set: &Population, front: &mut Vec<usize>, keyed: &mut Vec<(u64, u64, usize)>) {
    keyed.clear();
    keyed.extend((0..set.len()).map(|i| {
        let f = set.objectives(i);
        (total_order_key(f[0]), total_order_key(f[1]), i)
    }));
    keyed.sort_unstable();
    // The test of `NonDominatedSorting` for its first front, whose last member ("tail") so far
    // has the smallest f2 of the front: in this order the tail dominates p exactly when
    // `tail_2 <= p_2` and `tail != p` (values), so the two agree bit for bit, -0.0 included.
    let mut tail: Option<(f64, f64)> = None;
    for &(_, _, i) in keyed.iter() {
        let f = set.objectives(i);
        let point = (f[0], f[1]);
        if !tail.is_some_and(|t| t.1 <= point.1 && t != point) {
            front.push(i);
            tail = Some(point);
        }
    }
}

/// The objective vectors of a 2-objective population sorted by `f1`, then `f2`.
fn sort_front_2d(set: &Population, sorted: &mut Vec<[f64; 2]>) {
    sorted.clear();
    sorted.extend((0..set.len()).map(|i| {
        let f = set.objectives(i);
        [f[0], f[1]]
    }));
    sorted.sort_unstable_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
}

/// [`dominance_verdict`] for two objectives, against a mutually non-dominated set sorted by
/// [`sort_front_2d`] (a feasible reserve set). Along that order `f2` never increases, and
/// members with equal `f1` have equal `f2`, so: the candidate dominates a member exactly when
/// it dominates the first member with `f1 >= c1` (the largest `f2` there), and a member
/// dominates the candidate exactly when the last member with `f1 <= c1` (the smallest `f2`
/// there) does.
fn dominance_verdict_2d(candidate: &[f64], sorted: &[[f64; 2]]) -> Option<InfeasibleVerdict> {
    let (c1, c2) = (candidate[0], candidate[1]);
    let start = sorted.partition_point(|b| b[0] < c1);
    if let Some(b) = sorted.get(start)
        && (b[1] > c2 || (b[1] == c2 && b[0] > c1))
    {
        return Some(InfeasibleVerdict::DominatesFeasible);
    }
    let end = sorted.partition_point(|b| b[0] <= c1);
    if let Some(b) = end.checked_sub(1).map(|j| sorted[j])
        && (b[1] < c2 || (b[1] == c2 && b[0] < c1))
    {
        return Some(InfeasibleVerdict::Dominated);
    }
    None
}

/// Rule (b)'s sparse-area part, for a candidate no feasible member dominates.
fn sparse_verdict(candidate: &[f64], sparse: &SparseAreaTest) -> InfeasibleVerdict {
    if sparse.is_sparse(candidate) {
        InfeasibleVerdict::SparseAndNotDominated
    } else {
        InfeasibleVerdict::Crowded
    }
}

/// Section 5.1.3 (2): merges the infeasible rows `rows` of `candidates` into the infeasible
/// reserve set `reserve`, keeps the members of the union that pass rule (a) or (b) against the
/// (already updated) feasible reserve set `feasible`, and above `capacity` keeps those of
/// largest crowding distance among themselves (objective space).
///
/// Members already in the set are judged again: the feasible set has moved since they entered.
///
/// # Errors
/// [`crate::MooError::DimensionMismatch`] when the populations differ in shape.
#[allow(clippy::too_many_arguments)]
pub fn update_infeasible_reserve(
    reserve: &mut Population,
    candidates: &Population,
    rows: &[usize],
    feasible: &Population,
    capacity: usize,
    sparse_factor: f64,
    duplicates: DuplicateObjectives,
    scratch: &mut ReserveScratch,
) -> Result<()> {
    if !rows.is_empty() {
        reserve.check_same_shape(candidates)?;
    }
    // The union is not built: row `r` of it is the set's row `r` below `n`, else the
    // candidates' row `rows[r - n]`; the kept rows are compacted in place at the end.
    let n = reserve.len();
    let total = n + rows.len();
    let set = &*reserve;
    let objectives = |r: usize| {
        if r < n {
            set.objectives(r)
        } else {
            candidates.objectives(rows[r - n])
        }
    };
    let constraints = |r: usize| {
        if r < n {
            set.constraints(r)
        } else {
            candidates.constraints(rows[r - n])
        }
    };
    // The sparse-area test costs a crowding computation of the feasible set: it is prepared
    // only when some candidate reaches it (none, in iterations without infeasible points).
    let mut sparse: Option<SparseAreaTest> = None;
    let mut kept = std::mem::take(&mut scratch.indices);
    kept.clear();
    // Two objectives: the feasible set sorted by f1 answers both dominance questions by binary
    // search (O(log n) per candidate instead of a scan of the set, which made this update
    // quadratic on OSY with reserve sets of 500).
    let two_objectives = feasible.num_objectives() == 2;
    // The feasible set's sorted order is usually the one its own update kept.
    if two_objectives
        && !reserve_2d::sorted_objectives(feasible, &scratch.feasible_2d, &mut scratch.sorted_front)
    {
        sort_front_2d(feasible, &mut scratch.sorted_front);
    }
    // Other numbers of objectives: a tree of bounding boxes skips the members that can answer
    // neither question (the scan's verdicts, tested).
    if !two_objectives {
        scratch.dominance.rebuild(feasible);
    }
    for r in 0..total {
        let candidate = objectives(r);
        let dominance = if two_objectives {
            dominance_verdict_2d(candidate, &scratch.sorted_front)
        } else {
            scratch.dominance.verdict(candidate)
        };
        let verdict = match dominance {
            Some(verdict) => verdict,
            None => {
                let test = sparse
                    .get_or_insert_with(|| SparseAreaTest::new(feasible, sparse_factor, scratch));
                sparse_verdict(candidate, test)
            }
        };
        if verdict.is_kept() {
            kept.push(r);
        }
    }
    if duplicates == DuplicateObjectives::Discard {
        upkeep::discard_copies(
            &mut kept,
            // Copies have equal objectives, so their hashes are equal; the constraint values
            // are left to the comparison (the same rows go, fewer values hashed).
            |r| values_hash(objectives(r), &[]),
            |a, b| objectives(a) == objectives(b) && constraints(a) == constraints(b),
            &mut scratch.upkeep,
        );
    }
    upkeep::truncate_by_crowding(
        &mut kept,
        capacity,
        set.num_objectives(),
        objectives,
        &mut scratch.upkeep,
        Some((&mut scratch.infeasible_orders, n)),
    );
    // The kept rows in increasing order: the set's, compacted, then the candidates'.
    scratch.keep.clear();
    scratch.keep.resize(n, false);
    let first_candidate = kept.partition_point(|&r| r < n);
    for &r in &kept[..first_candidate] {
        scratch.keep[r] = true;
    }
    let keep = &scratch.keep;
    reserve.retain(|r| keep[r]);
    for &r in &kept[first_candidate..] {
        reserve.push_row_of(candidates, rows[r - n]);
    }
    scratch.indices = kept;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::crowding::crowding_distances;
    use proptest::prelude::*;

    proptest! {
        /// The sweep finds the first front of the non-dominated sorting, copies and ties
        /// included (small integer coordinates, with -0.0 among them).
        #[test]
        fn two_objective_first_front_is_the_sortings(
            grid in proptest::collection::vec((-3i32..8, -3i32..8), 1..60),
        ) {
            let objectives: Vec<[f64; 2]> = grid
                .iter()
                .map(|&(a, b)| {
                    let zero_sign = |v: i32| if v == -3 { -0.0 } else { f64::from(v) };
                    [zero_sign(a), zero_sign(b)]
                })
                .collect();
            let set = points(&objectives, 0.0);
            let mut fast = Vec::new();
            first_front_2d(&set, &mut fast, &mut Vec::new());
            fast.sort_unstable();
            let mut sorting = NonDominatedSorting::new();
            sorting.sort(set.all_objectives(), 2).unwrap();
            let mut slow = sorting.front(0).to_vec();
            slow.sort_unstable();
            prop_assert_eq!(fast, slow);
        }

        /// The binary-search verdict equals the scan's on a non-dominated set with copies and
        /// a candidate on a small integer grid (so that ties in either objective are common).
        #[test]
        fn two_objective_dominance_verdict_is_the_scans(
            grid in proptest::collection::vec((0i32..12, 0i32..12), 1..40),
            candidate in (0i32..12, 0i32..12),
        ) {
            let all: Vec<[f64; 2]> =
                grid.iter().map(|&(a, b)| [f64::from(a), f64::from(b)]).collect();
            // Keep the non-dominated points (copies included) in their original order.
            let front: Vec<[f64; 2]> = all
                .iter()
                .filter(|p| !all.iter().any(|q| pareto_dominates(q, &p[..])))
                .copied()
                .collect();
            let set = points(&front, 0.0);
            let mut sorted = Vec::new();
            sort_front_2d(&set, &mut sorted);
            let c = [f64::from(candidate.0), f64::from(candidate.1)];
            prop_assert_eq!(dominance_verdict_2d(&c, &sorted), dominance_verdict(&c, &set));
        }
    }

    /// Bitwise equality of two populations (every buffer).
    fn same_bits(a: &Population, b: &Population) -> bool {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        a.len() == b.len()
            && bits(a.all_variables()) == bits(b.all_variables())
            && bits(a.all_objectives()) == bits(b.all_objectives())
            && bits(a.all_constraints()) == bits(b.all_constraints())
            && bits(a.violations()) == bits(b.violations())
    }

    /// Candidates of one step: objectives from a small grid (-3 standing for -0.0, so that
    /// signed zeros meet), or the same grid scaled by irrational-looking factors (uneven
    /// crowding distances); constraint values 0 or -1 (both feasible, so that equal objectives
    /// with different constraints are not copies).
    fn step_candidates(step: usize, grid: &[(i32, i32, i32)], real: bool) -> Population {
        let mut p = Population::new(1, 2, 1);
        for (i, &(a, b, c)) in grid.iter().enumerate() {
            let value = |v: i32, scale: f64| {
                if v == -3 {
                    -0.0
                } else if real {
                    f64::from(v) * scale
                } else {
                    f64::from(v)
                }
            };
            let f = [value(a, 0.731), value(b, 1.377)];
            p.push(&[(100 * step + i) as f64], &f, &[-f64::from(c)], 0.0)
                .unwrap();
        }
        p
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// The two-objective merge gives the general update's set, bit for bit and in the
        /// same row order, over sequences of updates sharing their scratch (so the kept order
        /// is reused), with copies, signed zeros, ties in either objective and truncation.
        #[test]
        fn two_objective_merge_is_the_general_update(
            steps in proptest::collection::vec(
                proptest::collection::vec((-3i32..8, -3i32..8, 0i32..2), 0..40), 1..8),
            capacity in 1usize..30,
            keep_copies in proptest::bool::ANY,
            real in proptest::bool::ANY,
            subset in proptest::bool::ANY,
        ) {
            let duplicates = if keep_copies {
                DuplicateObjectives::Keep
            } else {
                DuplicateObjectives::Discard
            };
            let mut fast = Population::new(1, 2, 1);
            let mut slow = Population::new(1, 2, 1);
            let mut fast_scratch = ReserveScratch::default();
            let mut slow_scratch = ReserveScratch::default();
            for (t, grid) in steps.iter().enumerate() {
                let candidates = step_candidates(t, grid, real);
                let rows: Vec<usize> =
                    (0..candidates.len()).filter(|i| !subset || i % 3 != 1).collect();
                update_feasible_reserve(
                    &mut fast, &candidates, &rows, capacity, duplicates, &mut fast_scratch,
                ).unwrap();
                update_feasible_reserve_general(
                    &mut slow, &candidates, &rows, capacity, duplicates, &mut slow_scratch,
                ).unwrap();
                prop_assert!(same_bits(&fast, &slow), "step {}: {:?} vs {:?}", t,
                    objective_rows(&fast), objective_rows(&slow));
                // The infeasible update reads the feasible set's kept order (the fast scratch
                // has it; the other sorts).
                let infeasible_candidates = points(&objective_rows(&candidates), 1.0);
                let mut fast_infeasible = Population::new(1, 2, 1);
                let mut slow_infeasible = Population::new(1, 2, 1);
                for (set, scratch) in [
                    (&mut fast_infeasible, &mut fast_scratch),
                    (&mut slow_infeasible, &mut slow_scratch),
                ] {
                    update_infeasible_reserve(
                        set, &infeasible_candidates, &rows, &fast, capacity, 1.0, duplicates,
                        scratch,
                    ).unwrap();
                }
                prop_assert!(same_bits(&fast_infeasible, &slow_infeasible));
                // The sparse test prepared from the kept order is the sorted one.
                let kept = SparseAreaTest::new(&fast, 1.0, &mut fast_scratch);
                let sorted = SparseAreaTest::new(&fast, 1.0, &mut ReserveScratch::default());
                prop_assert_eq!(
                    kept.mean_finite_distance().map(f64::to_bits),
                    sorted.mean_finite_distance().map(f64::to_bits)
                );
                let bits = |c: &[Vec<f64>]| -> Vec<Vec<u64>> {
                    c.iter().map(|v| v.iter().map(|x| x.to_bits()).collect()).collect()
                };
                prop_assert_eq!(bits(&kept.sorted_columns), bits(&sorted.sorted_columns));
            }
        }
    }

    /// A scratch whose kept order belongs to another set is detected and rebuilt.
    #[test]
    fn two_objective_merge_rebuilds_a_foreign_order() {
        let mut scratch = ReserveScratch::default();
        let mut first = Population::new(1, 2, 1);
        let line = step_candidates(0, &[(0, 5, 0), (1, 3, 0), (2, 2, 0), (5, 0, 0)], true);
        update_feasible_reserve(
            &mut first,
            &line,
            &[0, 1, 2, 3],
            10,
            DuplicateObjectives::Discard,
            &mut scratch,
        )
        .unwrap();
        // Another set of the same size, in another order, with the same scratch.
        let mut other = step_candidates(1, &[(5, 0, 0), (0, 5, 0), (2, 2, 0), (1, 3, 0)], false);
        let mut expected = other.clone();
        let candidates = step_candidates(2, &[(1, 1, 0), (4, 0, 1)], false);
        update_feasible_reserve(
            &mut other,
            &candidates,
            &[0, 1],
            3,
            DuplicateObjectives::Discard,
            &mut scratch,
        )
        .unwrap();
        update_feasible_reserve_general(
            &mut expected,
            &candidates,
            &[0, 1],
            3,
            DuplicateObjectives::Discard,
            &mut ReserveScratch::default(),
        )
        .unwrap();
        assert!(same_bits(&other, &expected), "{:?}", objective_rows(&other));
    }

    /// A population of points with 1 variable (the point's index), 2 objectives, 1 constraint.
    fn points(objectives: &[[f64; 2]], violation: f64) -> Population {
        let mut p = Population::new(1, 2, 1);
        for (i, f) in objectives.iter().enumerate() {
            p.push(&[i as f64], f, &[violation], violation).unwrap();
        }
        p
    }

    fn objective_rows(p: &Population) -> Vec<[f64; 2]> {
        (0..p.len())
            .map(|i| [p.objectives(i)[0], p.objectives(i)[1]])
            .collect()
    }

    #[test]
    fn feasible_merge_keeps_the_non_dominated() {
        let mut reserve = points(&[[0.0, 4.0], [2.0, 2.0]], 0.0);
        // (1, 1) dominates (2, 2); (3, 3) is dominated; (4, 0) is new.
        let candidates = points(&[[1.0, 1.0], [3.0, 3.0], [4.0, 0.0]], 0.0);
        let mut scratch = ReserveScratch::default();
        update_feasible_reserve(
            &mut reserve,
            &candidates,
            &[0, 1, 2],
            10,
            DuplicateObjectives::Discard,
            &mut scratch,
        )
        .unwrap();
        assert_eq!(
            objective_rows(&reserve),
            vec![[0.0, 4.0], [1.0, 1.0], [4.0, 0.0]]
        );
    }

    #[test]
    fn feasible_merge_only_takes_the_given_rows() {
        let mut reserve = points(&[[2.0, 2.0]], 0.0);
        let candidates = points(&[[1.0, 1.0], [3.0, 0.0]], 0.0);
        let mut scratch = ReserveScratch::default();
        update_feasible_reserve(
            &mut reserve,
            &candidates,
            &[1],
            10,
            DuplicateObjectives::Discard,
            &mut scratch,
        )
        .unwrap();
        assert_eq!(objective_rows(&reserve), vec![[2.0, 2.0], [3.0, 0.0]]);
    }

    #[test]
    fn copies_are_discarded_or_kept() {
        let candidates = points(&[[1.0, 1.0], [1.0, 1.0], [0.0, 2.0]], 0.0);
        let mut scratch = ReserveScratch::default();
        let mut reserve = points(&[[1.0, 1.0]], 0.0);
        update_feasible_reserve(
            &mut reserve,
            &candidates,
            &[0, 1, 2],
            10,
            DuplicateObjectives::Discard,
            &mut scratch,
        )
        .unwrap();
        assert_eq!(objective_rows(&reserve), vec![[1.0, 1.0], [0.0, 2.0]]);
        // The member that stays is the older one (variable 0 of the reserve).
        assert_eq!(reserve.variables(0), &[0.0]);
        let mut reserve = points(&[[1.0, 1.0]], 0.0);
        update_feasible_reserve(
            &mut reserve,
            &candidates,
            &[0, 1, 2],
            10,
            DuplicateObjectives::Keep,
            &mut scratch,
        )
        .unwrap();
        assert_eq!(reserve.len(), 4);
    }

    /// Five points on f1 + f2 = 4 at f1 = 0, 1, 1.5, 3, 4; capacity 4. Crowding (ranges 4):
    /// f1 = 1: (1.5 - 0)/4 * 2 = 0.75; f1 = 1.5: (3 - 1)/4 * 2 = 1.0; f1 = 3: (4 - 1.5)/4 * 2
    /// = 1.25. The point at f1 = 1 is dropped.
    #[test]
    fn truncation_drops_the_most_crowded() {
        let mut reserve = Population::new(1, 2, 1);
        let line = [[0.0, 4.0], [1.0, 3.0], [1.5, 2.5], [3.0, 1.0], [4.0, 0.0]];
        let candidates = points(&line, 0.0);
        let mut scratch = ReserveScratch::default();
        update_feasible_reserve(
            &mut reserve,
            &candidates,
            &[0, 1, 2, 3, 4],
            4,
            DuplicateObjectives::Discard,
            &mut scratch,
        )
        .unwrap();
        assert_eq!(
            objective_rows(&reserve),
            vec![[0.0, 4.0], [1.5, 2.5], [3.0, 1.0], [4.0, 0.0]]
        );
        // Capacity 2: only the two boundary points remain.
        update_feasible_reserve(
            &mut reserve,
            &candidates,
            &[],
            2,
            DuplicateObjectives::Discard,
            &mut scratch,
        )
        .unwrap();
        assert_eq!(objective_rows(&reserve), vec![[0.0, 4.0], [4.0, 0.0]]);
    }

    fn columns(set: &[[f64; 2]]) -> Vec<Vec<f64>> {
        (0..2)
            .map(|k| {
                let mut c: Vec<f64> = set.iter().map(|p| p[k]).collect();
                c.sort_by(f64::total_cmp);
                c
            })
            .collect()
    }

    fn appended_crowding(set: &[[f64; 2]], candidate: [f64; 2]) -> f64 {
        let flat: Vec<f64> = set
            .iter()
            .chain(std::iter::once(&candidate))
            .flatten()
            .copied()
            .collect();
        *crowding_distances(&flat, 2).unwrap().last().unwrap()
    }

    #[test]
    fn insertion_crowding_hand_computed() {
        let set = [[0.0, 4.0], [2.0, 2.0], [4.0, 0.0]];
        // (1, 3): f1 neighbours 0 and 2 -> 2/4; f2 neighbours 2 and 4 -> 2/4.
        assert_eq!(
            insertion_crowding_distance(&columns(&set), &[1.0, 3.0]),
            1.0
        );
        // Beyond the range in f1: boundary.
        assert_eq!(
            insertion_crowding_distance(&columns(&set), &[5.0, -1.0]),
            f64::INFINITY
        );
        // Sets of fewer than two points make every candidate a boundary.
        assert_eq!(
            insertion_crowding_distance(&columns(&set[..1]), &[1.0, 3.0]),
            f64::INFINITY
        );
    }

    #[test]
    fn insertion_crowding_matches_moocore_on_ties() {
        let set = [[0.0, 4.0], [2.0, 2.0], [2.0, 2.0], [4.0, 0.0]];
        for candidate in [[2.0, 2.0], [0.0, 4.0], [4.0, 0.0], [2.0, 3.0], [0.0, 1.0]] {
            assert_eq!(
                insertion_crowding_distance(&columns(&set), &candidate),
                appended_crowding(&set, candidate),
                "candidate {candidate:?}"
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]
        #[test]
        fn insertion_crowding_matches_moocore(
            set in proptest::collection::vec((0u8..8, 0u8..8), 0..12),
            candidate in (0u8..8, 0u8..8),
        ) {
            // Small integer grids make ties frequent.
            let set: Vec<[f64; 2]> = set.iter().map(|&(a, b)| [a as f64, b as f64]).collect();
            let candidate = [candidate.0 as f64, candidate.1 as f64];
            prop_assert_eq!(
                insertion_crowding_distance(&columns(&set), &candidate),
                appended_crowding(&set, candidate)
            );
        }
    }

    /// Feasible set on f1 + f2 = 4 at f1 = 0, 1, 2, 4: crowding inf, 1.0, 1.5, inf; mean
    /// finite 1.25.
    fn feasible_line() -> Population {
        points(&[[0.0, 4.0], [1.0, 3.0], [2.0, 2.0], [4.0, 0.0]], 0.0)
    }

    #[test]
    fn sparse_area_uses_lambda_times_mean() {
        let feasible = feasible_line();
        let mut scratch = ReserveScratch::default();
        let test = SparseAreaTest::new(&feasible, 1.0, &mut scratch);
        assert_eq!(test.mean_finite_distance(), Some(1.25));
        // (3, 1.5) between 2 and 4 in f1 (2/4) and between 0 and 2 in f2 (2/4): 1.0 < 1.25.
        assert!(!test.is_sparse(&[3.0, 1.5]));
        // With lambda_1 = 0.8 the threshold is 1.0: sparse.
        let loose = SparseAreaTest::new(&feasible, 0.8, &mut scratch);
        assert!(loose.is_sparse(&[3.0, 1.5]));
        // A boundary point is always sparse.
        assert!(test.is_sparse(&[-1.0, 5.0]));
        // Too few feasible points to compare: sparse.
        let tiny = points(&[[0.0, 1.0], [1.0, 0.0]], 0.0);
        assert!(SparseAreaTest::new(&tiny, 1.0, &mut scratch).is_sparse(&[0.5, 0.5]));
    }

    #[test]
    fn rules_a_and_b() {
        let feasible = feasible_line();
        let mut scratch = ReserveScratch::default();
        let test = SparseAreaTest::new(&feasible, 1.0, &mut scratch);
        // (0.5, 2.5) dominates (1, 3): rule (a).
        assert_eq!(
            judge_infeasible_candidate(&[0.5, 2.5], &feasible, &test),
            InfeasibleVerdict::DominatesFeasible
        );
        // (3, 3) is dominated by (2, 2).
        assert_eq!(
            judge_infeasible_candidate(&[3.0, 3.0], &feasible, &test),
            InfeasibleVerdict::Dominated
        );
        // (3, 1.5): non-dominated, crowding 1.0 < 1.25: crowded.
        assert_eq!(
            judge_infeasible_candidate(&[3.0, 1.5], &feasible, &test),
            InfeasibleVerdict::Crowded
        );
        // (5, -0.5) is non-dominated and a boundary in both objectives: sparse.
        assert_eq!(
            judge_infeasible_candidate(&[5.0, -0.5], &feasible, &test),
            InfeasibleVerdict::SparseAndNotDominated
        );
        // (5, 0.5) is dominated by (4, 0).
        assert_eq!(
            judge_infeasible_candidate(&[5.0, 0.5], &feasible, &test),
            InfeasibleVerdict::Dominated
        );
    }

    #[test]
    fn infeasible_update_filters_and_truncates() {
        let feasible = feasible_line();
        let mut reserve = points(&[[3.0, 3.0]], 1.0); // now dominated: leaves
        let candidates = points(
            &[[0.5, 2.5], [3.0, 1.5], [5.0, -0.5], [0.2, 3.5], [0.5, 2.5]],
            1.0,
        );
        let mut scratch = ReserveScratch::default();
        update_infeasible_reserve(
            &mut reserve,
            &candidates,
            &[0, 1, 2, 3, 4],
            &feasible,
            10,
            1.0,
            DuplicateObjectives::Discard,
            &mut scratch,
        )
        .unwrap();
        // (0.2, 3.5) dominates (1, 3)? 0.2 < 1 and 3.5 > 3: no; it does not dominate (0, 4)
        // either, and is not dominated; in f1 between 0 and 1 (1/4), in f2 between 3 and 4
        // (1/4): 0.5 < 1.25, crowded. The copy of (0.5, 2.5) is discarded.
        assert_eq!(objective_rows(&reserve), vec![[0.5, 2.5], [5.0, -0.5]]);
        // Capacity 1 keeps one of them (both are boundary in a set of two: the first).
        update_infeasible_reserve(
            &mut reserve,
            &candidates,
            &[],
            &feasible,
            1,
            1.0,
            DuplicateObjectives::Discard,
            &mut scratch,
        )
        .unwrap();
        assert_eq!(objective_rows(&reserve), vec![[0.5, 2.5]]);
    }

    #[test]
    fn empty_feasible_set_keeps_every_infeasible_candidate() {
        let feasible = Population::new(1, 2, 1);
        let mut reserve = Population::new(1, 2, 1);
        let candidates = points(&[[1.0, 1.0], [2.0, 2.0], [0.0, 3.0]], 1.0);
        let mut scratch = ReserveScratch::default();
        update_infeasible_reserve(
            &mut reserve,
            &candidates,
            &[0, 1, 2],
            &feasible,
            10,
            1.0,
            DuplicateObjectives::Discard,
            &mut scratch,
        )
        .unwrap();
        assert_eq!(reserve.len(), 3);
    }

    /// The sparse-area test as prepared before the shared orders (each column sorted, the
    /// crowding distances by `crowding_distance_keyed`): the oracle of the general branch.
    fn sparse_area_test_oracle(feasible: &Population, sparse_factor: f64) -> SparseAreaTest {
        let m = feasible.num_objectives();
        let n = feasible.len();
        let sorted_columns = (0..m)
            .map(|k| {
                let mut column: Vec<f64> = (0..n).map(|i| feasible.objectives(i)[k]).collect();
                column.sort_unstable_by(f64::total_cmp);
                column
            })
            .collect();
        let members: Vec<usize> = (0..n).collect();
        let mut distances = vec![0.0; n];
        crowding_distance_keyed(
            feasible.all_objectives(),
            m,
            &members,
            &mut distances,
            &mut CrowdingScratch::default(),
        );
        let finite: Vec<f64> = distances
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .collect();
        SparseAreaTest {
            sorted_columns,
            mean_finite_distance: (!finite.is_empty())
                .then(|| finite.iter().sum::<f64>() / finite.len() as f64),
            threshold_factor: sparse_factor,
        }
    }

    /// The infeasible update as it was before the index and the linear-time passes: the
    /// union copied, every member scanned, copies and truncation by sorting.
    #[allow(clippy::too_many_arguments)]
    fn update_infeasible_reserve_oracle(
        reserve: &mut Population,
        candidates: &Population,
        rows: &[usize],
        feasible: &Population,
        capacity: usize,
        sparse_factor: f64,
        duplicates: DuplicateObjectives,
    ) {
        let mut merged = reserve.clone();
        for &i in rows {
            merged.push_from(candidates, i).unwrap();
        }
        let mut sorted_front = Vec::new();
        sort_front_2d(feasible, &mut sorted_front);
        let sparse = sparse_area_test_oracle(feasible, sparse_factor);
        let mut kept: Vec<usize> = (0..merged.len())
            .filter(|&i| {
                let candidate = merged.objectives(i);
                let dominance = if feasible.num_objectives() == 2 {
                    dominance_verdict_2d(candidate, &sorted_front)
                } else {
                    dominance_verdict(candidate, feasible)
                };
                dominance
                    .unwrap_or_else(|| sparse_verdict(candidate, &sparse))
                    .is_kept()
            })
            .collect();
        if duplicates == DuplicateObjectives::Discard {
            discard_copies(&merged, &mut kept, &mut Vec::new(), &mut Vec::new());
        }
        truncate_by_crowding(
            &merged,
            &mut kept,
            capacity,
            &mut Vec::new(),
            &mut CrowdingScratch::default(),
        );
        *reserve = merged.select(&kept);
    }

    /// Points of `m` objectives and `m` constraint values from grid values (-3 standing for
    /// -0.0, 8 for +inf; the constraint value 0 or 1, so that equal objectives with different
    /// constraints are not copies), with the given violation.
    fn grid_points(m: usize, grid: &[(Vec<i32>, i32)], step: usize, violation: f64) -> Population {
        let mut p = Population::new(1, m, 1);
        for (i, (f, g)) in grid.iter().enumerate() {
            let f: Vec<f64> = f
                .iter()
                .map(|&v| match v {
                    -3 => -0.0,
                    8 => f64::INFINITY,
                    v => f64::from(v) * 0.613,
                })
                .collect();
            p.push(&[(1000 * step + i) as f64], &f, &[f64::from(*g)], violation)
                .unwrap();
        }
        p
    }

    /// Grid points: objective values and a constraint value.
    type GridPoints = Vec<(Vec<i32>, i32)>;

    /// Steps of feasible points and infeasible candidates.
    fn grid_steps(m: usize) -> impl Strategy<Value = Vec<(GridPoints, GridPoints)>> {
        let point = move || (proptest::collection::vec(-3i32..9, m), 0i32..2);
        proptest::collection::vec(
            (
                proptest::collection::vec(point(), 0..80),
                proptest::collection::vec(point(), 0..80),
            ),
            1..6,
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]
        /// Sequences of infeasible updates sharing their scratch give the previous update's
        /// sets bit for bit, row order included, for 2, 3 and 6 objectives: feasible sets
        /// (first fronts of grid points, copies included) and candidates with ties, signed
        /// zeros and infinities; both copy rules; truncation.
        #[test]
        fn infeasible_update_is_the_previous_one(
            (m, steps) in prop_oneof![Just(2usize), Just(3usize), Just(6usize)]
                .prop_flat_map(|m| (Just(m), grid_steps(m))),
            capacity in 1usize..60,
            keep_copies in proptest::bool::ANY,
            subset in proptest::bool::ANY,
            sparse_factor in prop_oneof![Just(0.5), Just(1.0), Just(2.0)],
        ) {
            let duplicates = if keep_copies {
                DuplicateObjectives::Keep
            } else {
                DuplicateObjectives::Discard
            };
            let mut fast = Population::new(1, m, 1);
            let mut slow = Population::new(1, m, 1);
            let mut scratch = ReserveScratch::default();
            for (t, (feasible_grid, candidate_grid)) in steps.iter().enumerate() {
                let all = grid_points(m, feasible_grid, t, 0.0);
                // The first front, copies included (infinite values too, which the sorting
                // refuses).
                let front: Vec<usize> = (0..all.len())
                    .filter(|&i| {
                        !(0..all.len())
                            .any(|j| pareto_dominates(all.objectives(j), all.objectives(i)))
                    })
                    .collect();
                let feasible = all.select(&front);
                let candidates = grid_points(m, candidate_grid, t, 1.0);
                let rows: Vec<usize> =
                    (0..candidates.len()).filter(|i| !subset || i % 3 != 1).collect();
                update_infeasible_reserve(
                    &mut fast, &candidates, &rows, &feasible, capacity, sparse_factor,
                    duplicates, &mut scratch,
                ).unwrap();
                update_infeasible_reserve_oracle(
                    &mut slow, &candidates, &rows, &feasible, capacity, sparse_factor,
                    duplicates,
                );
                prop_assert!(same_bits(&fast, &slow), "step {}: {} vs {} rows", t, fast.len(),
                    slow.len());
                // The prepared sparse-area test is the oracle's.
                let prepared = SparseAreaTest::new(&feasible, sparse_factor, &mut scratch);
                let oracle = sparse_area_test_oracle(&feasible, sparse_factor);
                prop_assert_eq!(
                    prepared.mean_finite_distance.map(f64::to_bits),
                    oracle.mean_finite_distance.map(f64::to_bits)
                );
                let bits = |c: &[Vec<f64>]| -> Vec<Vec<u64>> {
                    c.iter().map(|v| v.iter().map(|x| x.to_bits()).collect()).collect()
                };
                prop_assert_eq!(bits(&prepared.sorted_columns), bits(&oracle.sorted_columns));
            }
        }
    }
}
