//! The reserve-set updates of Section 5.1.3 as the optimiser runs them by default, with the
//! reference's sets bit for bit and in the same row order
//! ([`crate::bbcmopso::reference::reserve`]; proptests below and in the kernels' own files).
//!
//! What changes against the reference, and why the bits stay:
//!
//! - the feasible update of two finite objectives keeps the set sorted between iterations and
//!   merges it with the sorted candidates (`sorted_front_2d.rs`); other shapes build the
//!   union and find its first front by one sort and sweep (two objectives) or the crate's
//!   non-dominated sorting: the same rows as the reference's pairwise filter;
//! - copies are found through a hash table and the truncation's crowding orders are sorted
//!   integer keys or carried from the last truncation (`carried_orders.rs`): the same
//!   orders by `(f_k, position)`, the same sums term for term, the same ranking;
//! - the infeasible update reads the union in place, answers rules (a) and (b)'s dominance
//!   questions by binary search in the feasible set's order (two objectives) or through a tree
//!   of bounding boxes (`dominance_index.rs`), the scan's verdicts, and computes the
//!   insertion crowding distance of rule (b) from the feasible set's sorted columns by binary
//!   search ([`insertion_crowding_distance`]), the distance the reference gets by appending the
//!   candidate and recomputing, term for term.

use crate::bbcmopso::params::DuplicateObjectives;
use crate::bbcmopso::reference::reserve::{
    ConstraintLayout, FeasibleRules, InfeasibleRules, InfeasibleVerdict, NewPositions,
    same_objectives,
};
use crate::error::Result;
use crate::population::Population;
use crate::sorting::{check_points, total_order_key};

use super::carried_orders::{self as upkeep, CarriedOrders, Members, UpkeepScratch};
use super::dominance_index::DominanceIndex;
use super::first_front::FirstFront;
use super::sorted_front_2d::{self as reserve_2d, FeasibleScratch2d};

/// Scratch buffers shared by the reserve-set updates, so that an iteration allocates little.
#[derive(Debug, Clone)]
pub struct ReserveScratch {
    merged: Population,
    first_front: FirstFront,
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
    /// Whether the dominance verdicts of the infeasible update may be computed on rayon's
    /// pool (set by the optimiser for a run whose evaluations go there).
    pub(crate) parallel: bool,
    /// The verdicts computed on the pool, by row of the union.
    #[cfg(feature = "parallel")]
    verdicts: Vec<InfeasibleVerdict>,
}

impl Default for ReserveScratch {
    fn default() -> Self {
        Self {
            merged: Population::new(0, 0, 0),
            first_front: FirstFront::default(),
            indices: Vec::new(),
            distances: Vec::new(),
            keep: Vec::new(),
            sorted_front: Vec::new(),
            keyed_pairs: Vec::new(),
            feasible_2d: FeasibleScratch2d::default(),
            dominance: DominanceIndex::default(),
            upkeep: UpkeepScratch::default(),
            infeasible_orders: CarriedOrders::default(),
            parallel: false,
            #[cfg(feature = "parallel")]
            verdicts: Vec::new(),
        }
    }
}

/// Section 5.1.3 (1), the reference's
/// [`update_feasible_reserve`](crate::bbcmopso::reference::reserve::update_feasible_reserve)
/// with the same result: the feasible positions `new` enter the feasible reserve set `reserve`.
///
/// For two finite objectives the union is not built: the set's sorted order is kept between
/// updates and merged with the candidates (`sorted_front_2d.rs`).
///
/// # Errors
/// [`crate::MooError::DimensionMismatch`] when the populations differ in shape,
/// [`crate::MooError::NonFinite`] for a NaN objective.
pub fn update_feasible_reserve(
    reserve: &mut Population,
    new: NewPositions<'_>,
    rules: &FeasibleRules,
    scratch: &mut ReserveScratch,
) -> Result<()> {
    if !new.rows.is_empty() {
        reserve.check_same_shape(new.population)?;
    }
    if reserve_2d::applies(reserve, new.population, new.rows) {
        reserve_2d::update(reserve, new, rules, &mut scratch.feasible_2d);
        return Ok(());
    }
    update_feasible_reserve_general(reserve, new, rules, scratch)
}

/// [`update_feasible_reserve`] through the union of the set and the candidates, for any
/// number of objectives.
fn update_feasible_reserve_general(
    reserve: &mut Population,
    new: NewPositions<'_>,
    rules: &FeasibleRules,
    scratch: &mut ReserveScratch,
) -> Result<()> {
    let merged = &mut scratch.merged;
    merged.clone_from(reserve);
    for &i in new.rows {
        merged.push_from(new.population, i)?;
    }
    scratch.indices.clear();
    if merged.num_objectives() == 2 && merged.all_objectives().iter().all(|v| v.is_finite()) {
        // Only the first front is needed: one sort and a sweep for two objectives.
        first_front_2d(merged, &mut scratch.indices, &mut scratch.keyed_pairs);
    } else {
        // Front 0 of the non-dominated sorting, without ranking the rest (`first_front.rs`).
        check_points(merged.all_objectives(), merged.num_objectives())?;
        scratch.first_front.find(
            merged.all_objectives(),
            merged.num_objectives(),
            reserve.len(),
            &mut scratch.indices,
        );
    }
    scratch.indices.sort_unstable();
    if rules.duplicates == DuplicateObjectives::Discard {
        upkeep::discard_copies(
            &mut scratch.indices,
            |r| upkeep::values_hash(merged.objectives(r), &[]),
            // Feasible rows: the copy test reads the objectives alone.
            |a, b| same_objectives(merged, a, b),
            &mut scratch.upkeep,
        );
    }
    let members = Members {
        rows: &mut scratch.indices,
        num_objectives: merged.num_objectives(),
        objectives: |r| merged.objectives(r),
    };
    scratch.upkeep.parallel = scratch.parallel;
    upkeep::truncate_by_crowding(members, rules.capacity, &mut scratch.upkeep, None);
    reserve.assign_rows(merged, &scratch.indices);
    scratch
        .first_front
        .remember(reserve.all_objectives(), reserve.num_objectives());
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
        // Two objectives: the feasible set's kept order gives both (the same values).
        let mut pair = [Vec::new(), Vec::new()];
        if feasible.num_objectives() == 2
            && reserve_2d::crowding_and_columns(
                feasible,
                &mut scratch.feasible_2d,
                &mut pair,
                &mut scratch.distances,
            )
        {
            let sorted_columns = pair.into_iter().collect();
            return Self::with_distances(sorted_columns, &scratch.distances, sparse_factor);
        }
        Self::of_columns(
            feasible,
            sparse_factor,
            &mut scratch.distances,
            &mut scratch.upkeep,
        )
    }

    /// [`SparseAreaTest::new`] through one sort per objective, any number of objectives:
    /// one order per objective gives both the sorted column and the crowding distances'
    /// order (the same values as sorting each).
    fn of_columns(
        feasible: &Population,
        sparse_factor: f64,
        distances: &mut Vec<f64>,
        upkeep: &mut UpkeepScratch,
    ) -> Self {
        let m = feasible.num_objectives();
        let n = feasible.len();
        let objectives = feasible.all_objectives();
        let mut sorted_columns = vec![Vec::with_capacity(n); m];
        upkeep::crowding_distances(
            objectives,
            m,
            distances,
            upkeep.sort_buffers(),
            |k, order| {
                sorted_columns[k].extend(order.iter().map(|&j| objectives[j as usize * m + k]));
            },
        );
        Self::with_distances(sorted_columns, distances, sparse_factor)
    }

    /// The test from the set's sorted columns and its members' crowding distances.
    fn with_distances(
        sorted_columns: Vec<Vec<f64>>,
        distances: &[f64],
        sparse_factor: f64,
    ) -> Self {
        let finite: Vec<f64> = distances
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

/// Appends to `front` the rows of the 2-objective population `set` (finite objectives) that
/// no other row Pareto-dominates (copies included), in no particular order: the rows sorted by
/// (`f1`, `f2`) in `f64::total_cmp` order and swept once against the last row kept, as
/// [`NonDominatedSorting`](crate::sorting::NonDominatedSorting) finds its first front (the same set, tested), without ranking the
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

/// [`dominance_verdict`](crate::bbcmopso::reference::reserve::dominance_verdict) for two objectives, against a mutually non-dominated set sorted by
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

/// Section 5.1.3 (2), the reference's
/// [`update_infeasible_reserve`](crate::bbcmopso::reference::reserve::update_infeasible_reserve)
/// with the same result: the infeasible positions `new` enter the infeasible reserve set
/// `reserve`, the union is judged by rules (a) and (b) against the (already updated) feasible
/// reserve set `feasible`, and above the capacity the most crowded among the kept are dropped.
///
/// # Errors
/// [`crate::MooError::DimensionMismatch`] when the populations differ in shape.
pub fn update_infeasible_reserve(
    reserve: &mut Population,
    new: NewPositions<'_>,
    feasible: &Population,
    rules: &InfeasibleRules,
    scratch: &mut ReserveScratch,
) -> Result<()> {
    if !new.rows.is_empty() {
        reserve.check_same_shape(new.population)?;
    }
    // The union is not built: row `r` of it is the set's row `r` below `n`, else the new
    // positions' row `rows[r - n]`; the kept rows are compacted in place at the end.
    let union = UnionView { set: reserve, new };
    let mut kept = std::mem::take(&mut scratch.indices);
    judge_union(&union, feasible, rules.sparse_factor, scratch, &mut kept);
    if rules.duplicates == DuplicateObjectives::Discard {
        upkeep::discard_copies(
            &mut kept,
            // Copies have equal objectives, so their hashes are equal; the violations are left
            // to the comparison (the same rows go, fewer values hashed).
            |r| upkeep::values_hash(union.objectives(r), &[]),
            |a, b| union.is_copy(a, b, &rules.constraints),
            &mut scratch.upkeep,
        );
    }
    let n = reserve.len();
    let members = Members {
        rows: &mut kept,
        num_objectives: reserve.num_objectives(),
        objectives: |r| union.objectives(r),
    };
    scratch.upkeep.parallel = scratch.parallel;
    upkeep::truncate_by_crowding(
        members,
        rules.capacity,
        &mut scratch.upkeep,
        Some((&mut scratch.infeasible_orders, n)),
    );
    compact_kept(reserve, new, &kept, &mut scratch.keep);
    scratch.indices = kept;
    Ok(())
}

/// The union of a reserve set and new positions, read in place: row `r` is the set's row `r`
/// below the set's length, else the new positions' row `rows[r - len]`.
#[derive(Clone, Copy)]
struct UnionView<'a> {
    set: &'a Population,
    new: NewPositions<'a>,
}

impl<'a> UnionView<'a> {
    fn len(&self) -> usize {
        self.set.len() + self.new.rows.len()
    }

    fn objectives(&self, r: usize) -> &'a [f64] {
        let n = self.set.len();
        if r < n {
            self.set.objectives(r)
        } else {
            self.new.population.objectives(self.new.rows[r - n])
        }
    }

    fn constraints(&self, r: usize) -> &'a [f64] {
        let n = self.set.len();
        if r < n {
            self.set.constraints(r)
        } else {
            self.new.population.constraints(self.new.rows[r - n])
        }
    }

    /// The reference's [`is_copy`](crate::bbcmopso::reference::reserve::is_copy) on rows of
    /// the union: the same objectives and the same violation of every constraint.
    fn is_copy(&self, a: usize, b: usize, layout: &ConstraintLayout) -> bool {
        self.objectives(a) == self.objectives(b)
            && self
                .constraints(a)
                .iter()
                .zip(self.constraints(b))
                .enumerate()
                .all(|(j, (&ca, &cb))| layout.violation(j, ca) == layout.violation(j, cb))
    }
}

/// Fills `kept` with the rows of the union that rules (a) or (b) keep, in increasing order.
fn judge_union(
    union: &UnionView<'_>,
    feasible: &Population,
    sparse_factor: f64,
    scratch: &mut ReserveScratch,
    kept: &mut Vec<usize>,
) {
    kept.clear();
    // The sparse-area test costs a crowding computation of the feasible set: it is prepared
    // only when some candidate reaches it (none, in iterations without infeasible points).
    let mut sparse: Option<SparseAreaTest> = None;
    // Two objectives: the feasible set sorted by f1 answers both dominance questions by binary
    // search (O(log n) per candidate instead of a scan of the set, which made this update
    // quadratic on OSY with reserve sets of 500). The feasible set's sorted order is usually
    // the one its own update kept. Other numbers of objectives: a tree of bounding boxes skips
    // the members that can answer neither question (the scan's verdicts, tested).
    // An empty union (most iterations on problems with few infeasible positions, BNH among
    // them) asks no question, so the feasible set is not prepared for it.
    if union.len() == 0 {
        return;
    }
    let two_objectives = feasible.num_objectives() == 2;
    #[cfg(feature = "parallel")]
    if !two_objectives && pooled_verdicts(union, scratch) {
        judge_union_pooled(union, feasible, sparse_factor, scratch, kept);
        return;
    }
    if two_objectives {
        if !reserve_2d::sorted_objectives(feasible, &scratch.feasible_2d, &mut scratch.sorted_front)
        {
            sort_front_2d(feasible, &mut scratch.sorted_front);
        }
    } else {
        scratch.dominance.rebuild(feasible);
    }
    for r in 0..union.len() {
        let candidate = union.objectives(r);
        let dominance = if two_objectives {
            dominance_verdict_2d(candidate, &scratch.sorted_front)
        } else {
            scratch.dominance.verdict(candidate)
        };
        let verdict = dominance.unwrap_or_else(|| {
            let test =
                sparse.get_or_insert_with(|| SparseAreaTest::new(feasible, sparse_factor, scratch));
            sparse_verdict(candidate, test)
        });
        if verdict.is_kept() {
            kept.push(r);
        }
    }
}

/// The union's rows per task of [`judge_union_pooled`].
#[cfg(feature = "parallel")]
const VERDICT_ROWS: usize = 64;

/// Whether the infeasible update judges its union on rayon's pool ([`judge_union_pooled`]):
/// the run allows it (`scratch.parallel`), the pool has more than one thread and the union
/// has more than [`VERDICT_ROWS`] rows.
#[cfg(feature = "parallel")]
fn pooled_verdicts(union: &UnionView<'_>, scratch: &ReserveScratch) -> bool {
    scratch.parallel && union.len() > VERDICT_ROWS && rayon::current_num_threads() > 1
}

/// [`judge_union`] for more than two objectives on rayon's pool: the feasible set's
/// dominance index and its sparse-area test are prepared side by side (each depends on the
/// set alone; the test is prepared even when no row reaches it, which changes nothing), then
/// every row's verdict is computed there (a pure function of the row and the set) and the
/// verdicts are taken in row order: the same rows kept at any thread count.
#[cfg(feature = "parallel")]
fn judge_union_pooled(
    union: &UnionView<'_>,
    feasible: &Population,
    sparse_factor: f64,
    scratch: &mut ReserveScratch,
    kept: &mut Vec<usize>,
) {
    use rayon::prelude::*;
    let ReserveScratch {
        dominance,
        distances,
        upkeep,
        verdicts,
        ..
    } = scratch;
    let ((), sparse) = rayon::join(
        || dominance.rebuild(feasible),
        || SparseAreaTest::of_columns(feasible, sparse_factor, distances, upkeep),
    );
    let dominance = &*dominance;
    verdicts.clear();
    verdicts.par_extend(
        (0..union.len())
            .into_par_iter()
            .with_min_len(VERDICT_ROWS)
            .map(|r| {
                let candidate = union.objectives(r);
                dominance
                    .verdict(candidate)
                    .unwrap_or_else(|| sparse_verdict(candidate, &sparse))
            }),
    );
    kept.extend(
        verdicts
            .iter()
            .enumerate()
            .filter(|(_, verdict)| verdict.is_kept())
            .map(|(r, _)| r),
    );
}

/// Keeps in `reserve` the union's rows `kept` (increasing): the set's own rows compacted in
/// place, then the new positions' rows appended.
fn compact_kept(
    reserve: &mut Population,
    new: NewPositions<'_>,
    kept: &[usize],
    keep: &mut Vec<bool>,
) {
    let n = reserve.len();
    keep.clear();
    keep.resize(n, false);
    let first_new = kept.partition_point(|&r| r < n);
    for &r in &kept[..first_new] {
        keep[r] = true;
    }
    reserve.retain(|r| keep[r]);
    for &r in &kept[first_new..] {
        reserve.push_row_of(new.population, new.rows[r - n]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bbcmopso::reference::reserve as reference;
    use crate::crowding::crowding_distances;
    use crate::dominance::pareto_dominates;
    use crate::sorting::NonDominatedSorting;
    use proptest::prelude::*;

    /// The tests' points have one inequality constraint.
    const LAYOUT: ConstraintLayout = ConstraintLayout {
        num_inequality: 1,
        equality_tolerance: 0.0,
    };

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
            prop_assert_eq!(dominance_verdict_2d(&c, &sorted), reference::dominance_verdict(&c, &set));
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

    /// Candidates of one step: objectives from a small grid (-3 standing for a second 0, so
    /// that copies are frequent), or the same grid scaled by irrational-looking factors (uneven
    /// crowding distances); constraint values 0 or -1 (both feasible, so that equal objectives
    /// with different constraint values are copies all the same).
    fn step_candidates(step: usize, grid: &[(i32, i32, i32)], real: bool) -> Population {
        let mut p = Population::new(1, 2, 1);
        for (i, &(a, b, c)) in grid.iter().enumerate() {
            let value = |v: i32, scale: f64| {
                if v == -3 {
                    0.0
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
            let mut merged = Population::new(1, 2, 1);
            let mut fast_scratch = ReserveScratch::default();
            let mut slow_scratch = ReserveScratch::default();
            let mut merged_scratch = ReserveScratch::default();
            for (t, grid) in steps.iter().enumerate() {
                let candidates = step_candidates(t, grid, real);
                let rows: Vec<usize> =
                    (0..candidates.len()).filter(|i| !subset || i % 3 != 1).collect();
                let rules = FeasibleRules { capacity, duplicates };
                both_feasible(&mut fast, new(&candidates, &rows), &rules, &mut fast_scratch);
                // The merge from the kept order, without the incremental update's state.
                merged_scratch.feasible_2d.forget_last_update();
                both_feasible(&mut merged, new(&candidates, &rows), &rules, &mut merged_scratch);
                prop_assert!(same_bits(&merged, &fast), "step {}", t);
                // The general path (other shapes) on the same steps.
                update_feasible_reserve_general(
                    &mut slow, new(&candidates, &rows), &rules, &mut slow_scratch,
                ).unwrap();
                prop_assert!(same_bits(&fast, &slow), "step {}: {:?} vs {:?}", t,
                    objective_rows(&fast), objective_rows(&slow));
                // The infeasible update reads the feasible set's kept order (the fast scratch
                // has it; a fresh one sorts); both are the reference's.
                let infeasible_candidates = points(&objective_rows(&candidates), 1.0);
                let rules = InfeasibleRules { capacity, sparse_factor: 1.0, duplicates, constraints: LAYOUT };
                for scratch in [&mut fast_scratch, &mut ReserveScratch::default()] {
                    let mut infeasible = Population::new(1, 2, 1);
                    both_infeasible(
                        &mut infeasible, new(&infeasible_candidates, &rows), &fast, &rules,
                        scratch,
                    );
                }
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

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// The same on long fronts (points near the line `f1 + f2 = 64`, most of them
        /// non-dominated, copies discarded), so that truncations drop few or many entries of
        /// strict fronts.
        #[test]
        fn two_objective_merge_truncates_long_fronts(
            steps in proptest::collection::vec(
                proptest::collection::vec((0i32..64, 0i32..4), 0..100), 1..6),
            capacity in 1usize..70,
        ) {
            let mut fast = Population::new(1, 2, 1);
            let mut slow = Population::new(1, 2, 1);
            let mut fast_scratch = ReserveScratch::default();
            let mut slow_scratch = ReserveScratch::default();
            let rules = FeasibleRules { capacity, duplicates: DuplicateObjectives::Discard };
            for (t, grid) in steps.iter().enumerate() {
                let mut candidates = Population::new(1, 2, 1);
                // Equal objective values are copies (one constraint value): strict fronts.
                for (i, &(a, b)) in grid.iter().enumerate() {
                    let f = [f64::from(a) * 0.731, f64::from(64 - a) + 0.25 * f64::from(b)];
                    candidates.push(&[(100 * t + i) as f64], &f, &[0.0], 0.0).unwrap();
                }
                let rows: Vec<usize> = (0..candidates.len()).collect();
                both_feasible(&mut fast, new(&candidates, &rows), &rules, &mut fast_scratch);
                update_feasible_reserve_general(
                    &mut slow, new(&candidates, &rows), &rules, &mut slow_scratch,
                ).unwrap();
                prop_assert!(same_bits(&fast, &slow), "step {}", t);
            }
        }
    }

    /// A scratch whose kept order belongs to another set is detected and rebuilt.
    #[test]
    fn two_objective_merge_rebuilds_a_foreign_order() {
        let mut scratch = ReserveScratch::default();
        let mut first = Population::new(1, 2, 1);
        let line = step_candidates(0, &[(0, 5, 0), (1, 3, 0), (2, 2, 0), (5, 0, 0)], true);
        both_feasible(
            &mut first,
            new(&line, &[0, 1, 2, 3]),
            &FeasibleRules {
                capacity: 10,
                duplicates: DuplicateObjectives::Discard,
            },
            &mut scratch,
        );
        // Another set of the same size, in another order, with the same scratch.
        let mut other = step_candidates(1, &[(5, 0, 0), (0, 5, 0), (2, 2, 0), (1, 3, 0)], false);
        let mut expected = other.clone();
        let candidates = step_candidates(2, &[(1, 1, 0), (4, 0, 1)], false);
        let rules = FeasibleRules {
            capacity: 3,
            duplicates: DuplicateObjectives::Discard,
        };
        both_feasible(&mut other, new(&candidates, &[0, 1]), &rules, &mut scratch);
        reference::update_feasible_reserve(&mut expected, new(&candidates, &[0, 1]), &rules)
            .unwrap();
        assert!(same_bits(&other, &expected), "{:?}", objective_rows(&other));
    }

    fn new<'a>(population: &'a Population, rows: &'a [usize]) -> NewPositions<'a> {
        NewPositions { population, rows }
    }

    /// The fast feasible update of `reserve`, checked against the reference's on the same set,
    /// bit for bit and row order included.
    fn both_feasible(
        reserve: &mut Population,
        new: NewPositions<'_>,
        rules: &FeasibleRules,
        scratch: &mut ReserveScratch,
    ) {
        let mut expected = reserve.clone();
        reference::update_feasible_reserve(&mut expected, new, rules).unwrap();
        update_feasible_reserve(reserve, new, rules, scratch).unwrap();
        assert!(
            same_bits(reserve, &expected),
            "fast {:?}, reference {:?}",
            reserve.all_objectives(),
            expected.all_objectives()
        );
    }

    /// The fast infeasible update of `reserve`, checked against the reference's.
    fn both_infeasible(
        reserve: &mut Population,
        new: NewPositions<'_>,
        feasible: &Population,
        rules: &InfeasibleRules,
        scratch: &mut ReserveScratch,
    ) {
        let mut expected = reserve.clone();
        reference::update_infeasible_reserve(&mut expected, new, feasible, rules).unwrap();
        update_infeasible_reserve(reserve, new, feasible, rules, scratch).unwrap();
        assert!(
            same_bits(reserve, &expected),
            "fast {:?}, reference {:?}",
            reserve.all_objectives(),
            expected.all_objectives()
        );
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
        both_feasible(
            &mut reserve,
            new(&candidates, &[0, 1, 2]),
            &FeasibleRules {
                capacity: 10,
                duplicates: DuplicateObjectives::Discard,
            },
            &mut scratch,
        );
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
        both_feasible(
            &mut reserve,
            new(&candidates, &[1]),
            &FeasibleRules {
                capacity: 10,
                duplicates: DuplicateObjectives::Discard,
            },
            &mut scratch,
        );
        assert_eq!(objective_rows(&reserve), vec![[2.0, 2.0], [3.0, 0.0]]);
    }

    #[test]
    fn copies_are_discarded_or_kept() {
        let candidates = points(&[[1.0, 1.0], [1.0, 1.0], [0.0, 2.0]], 0.0);
        let mut scratch = ReserveScratch::default();
        let mut reserve = points(&[[1.0, 1.0]], 0.0);
        both_feasible(
            &mut reserve,
            new(&candidates, &[0, 1, 2]),
            &FeasibleRules {
                capacity: 10,
                duplicates: DuplicateObjectives::Discard,
            },
            &mut scratch,
        );
        assert_eq!(objective_rows(&reserve), vec![[1.0, 1.0], [0.0, 2.0]]);
        // The member that stays is the older one (variable 0 of the reserve).
        assert_eq!(reserve.variables(0), &[0.0]);
        let mut reserve = points(&[[1.0, 1.0]], 0.0);
        both_feasible(
            &mut reserve,
            new(&candidates, &[0, 1, 2]),
            &FeasibleRules {
                capacity: 10,
                duplicates: DuplicateObjectives::Keep,
            },
            &mut scratch,
        );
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
        both_feasible(
            &mut reserve,
            new(&candidates, &[0, 1, 2, 3, 4]),
            &FeasibleRules {
                capacity: 4,
                duplicates: DuplicateObjectives::Discard,
            },
            &mut scratch,
        );
        assert_eq!(
            objective_rows(&reserve),
            vec![[0.0, 4.0], [1.5, 2.5], [3.0, 1.0], [4.0, 0.0]]
        );
        // Capacity 2: only the two boundary points remain.
        both_feasible(
            &mut reserve,
            new(&candidates, &[]),
            &FeasibleRules {
                capacity: 2,
                duplicates: DuplicateObjectives::Discard,
            },
            &mut scratch,
        );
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

    /// The fast verdict (binary search, prepared sparse test), checked against the reference's.
    fn judge(candidate: &[f64], feasible: &Population, test: &SparseAreaTest) -> InfeasibleVerdict {
        let mut sorted = Vec::new();
        sort_front_2d(feasible, &mut sorted);
        let fast = dominance_verdict_2d(candidate, &sorted)
            .unwrap_or_else(|| sparse_verdict(candidate, test));
        let threshold = test
            .mean_finite_distance()
            .map(|m| test.threshold_factor * m);
        let slow = reference::judge_infeasible_candidate(candidate, feasible, threshold);
        assert_eq!(fast, slow);
        fast
    }

    #[test]
    fn rules_a_and_b() {
        let feasible = feasible_line();
        let mut scratch = ReserveScratch::default();
        let test = SparseAreaTest::new(&feasible, 1.0, &mut scratch);
        // (0.5, 2.5) dominates (1, 3): rule (a).
        assert_eq!(
            judge(&[0.5, 2.5], &feasible, &test),
            InfeasibleVerdict::DominatesFeasible
        );
        // (3, 3) is dominated by (2, 2).
        assert_eq!(
            judge(&[3.0, 3.0], &feasible, &test),
            InfeasibleVerdict::Dominated
        );
        // (3, 1.5): non-dominated, crowding 1.0 < 1.25: crowded.
        assert_eq!(
            judge(&[3.0, 1.5], &feasible, &test),
            InfeasibleVerdict::Crowded
        );
        // (5, -0.5) is non-dominated and a boundary in both objectives: sparse.
        assert_eq!(
            judge(&[5.0, -0.5], &feasible, &test),
            InfeasibleVerdict::SparseAndNotDominated
        );
        // (5, 0.5) is dominated by (4, 0).
        assert_eq!(
            judge(&[5.0, 0.5], &feasible, &test),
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
        both_infeasible(
            &mut reserve,
            new(&candidates, &[0, 1, 2, 3, 4]),
            &feasible,
            &InfeasibleRules {
                capacity: 10,
                sparse_factor: 1.0,
                duplicates: DuplicateObjectives::Discard,
                constraints: LAYOUT,
            },
            &mut scratch,
        );
        // (0.2, 3.5) dominates (1, 3)? 0.2 < 1 and 3.5 > 3: no; it does not dominate (0, 4)
        // either, and is not dominated; in f1 between 0 and 1 (1/4), in f2 between 3 and 4
        // (1/4): 0.5 < 1.25, crowded. The copy of (0.5, 2.5) is discarded.
        assert_eq!(objective_rows(&reserve), vec![[0.5, 2.5], [5.0, -0.5]]);
        // Capacity 1 keeps one of them (both are boundary in a set of two: the first).
        both_infeasible(
            &mut reserve,
            new(&candidates, &[]),
            &feasible,
            &InfeasibleRules {
                capacity: 1,
                sparse_factor: 1.0,
                duplicates: DuplicateObjectives::Discard,
                constraints: LAYOUT,
            },
            &mut scratch,
        );
        assert_eq!(objective_rows(&reserve), vec![[0.5, 2.5]]);
    }

    #[test]
    fn empty_feasible_set_keeps_every_infeasible_candidate() {
        let feasible = Population::new(1, 2, 1);
        let mut reserve = Population::new(1, 2, 1);
        let candidates = points(&[[1.0, 1.0], [2.0, 2.0], [0.0, 3.0]], 1.0);
        let mut scratch = ReserveScratch::default();
        both_infeasible(
            &mut reserve,
            new(&candidates, &[0, 1, 2]),
            &feasible,
            &InfeasibleRules {
                capacity: 10,
                sparse_factor: 1.0,
                duplicates: DuplicateObjectives::Discard,
                constraints: LAYOUT,
            },
            &mut scratch,
        );
        assert_eq!(reserve.len(), 3);
    }

    /// Points of `m` objectives and one constraint value from grid values (-3 standing for 0,
    /// 8 for 1e300; the constraint value -1, 0 or 1 of one inequality ([`LAYOUT`]), so that
    /// equal objectives with violations 0 and 1 are not copies and with -1 and 0 are), with the
    /// given violation. Finite and without `-0.0`: the
    /// domain on which the fast kernels are the reference's (the optimiser's evaluations are
    /// finite; see `docs/bbcmopso.md` on signed zeros).
    fn grid_points(m: usize, grid: &[(Vec<i32>, i32)], step: usize, violation: f64) -> Population {
        let mut p = Population::new(1, m, 1);
        for (i, (f, g)) in grid.iter().enumerate() {
            let f: Vec<f64> = f
                .iter()
                .map(|&v| match v {
                    -3 => 0.0,
                    8 => 1e300,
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
        let point = move || (proptest::collection::vec(-3i32..9, m), -1i32..2);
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
                let rules = InfeasibleRules { capacity, sparse_factor, duplicates, constraints: LAYOUT };
                both_infeasible(&mut fast, new(&candidates, &rows), &feasible, &rules, &mut scratch);
                // The prepared sparse-area test: the reference's mean, each column sorted.
                let prepared = SparseAreaTest::new(&feasible, sparse_factor, &mut scratch);
                prop_assert_eq!(
                    prepared.mean_finite_distance.map(f64::to_bits),
                    reference::mean_finite_crowding_distance(&feasible).map(f64::to_bits)
                );
                let columns: Vec<Vec<u64>> = (0..m)
                    .map(|k| {
                        let mut column: Vec<f64> =
                            (0..feasible.len()).map(|i| feasible.objectives(i)[k]).collect();
                        column.sort_unstable_by(f64::total_cmp);
                        column.into_iter().map(f64::to_bits).collect()
                    })
                    .collect();
                let bits = |c: &[Vec<f64>]| -> Vec<Vec<u64>> {
                    c.iter().map(|v| v.iter().map(|x| x.to_bits()).collect()).collect()
                };
                prop_assert_eq!(bits(&prepared.sorted_columns), columns);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]
        /// Sequences of general feasible updates (3 and 6 objectives) sharing their scratch,
        /// so that the first front skips the tests among the rows of the set it left, give the
        /// reference's sets bit for bit, row order included: grid points with ties, copies,
        /// large values; both copy rules; truncation. A set edited between two updates (one
        /// member worsened, so that another dominates it) is not taken for the one left.
        #[test]
        fn general_feasible_update_is_the_references(
            (m, steps) in prop_oneof![Just(3usize), Just(6usize)]
                .prop_flat_map(|m| (Just(m), grid_steps(m))),
            capacity in 1usize..60,
            keep_copies in proptest::bool::ANY,
            edit in proptest::bool::ANY,
        ) {
            let duplicates = if keep_copies {
                DuplicateObjectives::Keep
            } else {
                DuplicateObjectives::Discard
            };
            let rules = FeasibleRules { capacity, duplicates };
            let mut fast = Population::new(1, m, 1);
            let mut scratch = ReserveScratch::default();
            for (t, (grid, _)) in steps.iter().enumerate() {
                if edit && fast.len() >= 2 {
                    // A copy of row 0 made worse in its first objective, in row 1's place.
                    let mut worse = fast.objectives(0).to_vec();
                    worse[0] += 1.0;
                    let mut edited = Population::new(1, m, 1);
                    for i in 0..fast.len() {
                        let f = if i == 1 { &worse[..] } else { fast.objectives(i) };
                        edited
                            .push(fast.variables(i), f, fast.constraints(i), 0.0)
                            .unwrap();
                    }
                    fast = edited;
                }
                let candidates = grid_points(m, grid, t, 0.0);
                let rows: Vec<usize> = (0..candidates.len()).collect();
                both_feasible(&mut fast, new(&candidates, &rows), &rules, &mut scratch);
            }
        }
    }
}
