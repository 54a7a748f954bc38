//! The feasible and infeasible reserve sets of Section 5.1.3, as the paper states them.
//!
//! Both updates build the union of the set and the new positions (the set's rows first, then
//! the new rows in the order given), keep the members the section's rules keep, and, above the
//! capacity, keep the members of largest crowding distance. The crowding distance is NSGA-II's
//! ([`crate::crowding`]: per objective, the side of the cuboid of the two neighbours normalised
//! by the objective's range in the set, boundary points infinite; ties in an objective ordered by
//! position); the paper's "average side length" differs only by the factor `1 / M`, which
//! changes no comparison. Truncation is one-shot, as the paper says ("calculates the crowding
//! distance of each particle and retains the `N_a` most sparsely distributed"), ties to the
//! member that comes first in the union (older members before new ones).
//!
//! Every function here works on whole populations and plain scans; the optimiser's default
//! kernels ([`crate::bbcmopso::fast`]) give the same sets, bit for bit and in the same row order.

use crate::crowding::crowding_distance_unchecked;
use crate::dominance::pareto_dominates;
use crate::error::{MooError, Result};
use crate::population::Population;
use crate::problem::constraint_violation;

use crate::bbcmopso::params::DuplicateObjectives;

/// The new positions offered to a reserve set: the rows `rows` of `population` (the swarm), in
/// that order.
#[derive(Debug, Clone, Copy)]
pub struct NewPositions<'a> {
    /// The population the rows belong to.
    pub population: &'a Population,
    /// The rows offered.
    pub rows: &'a [usize],
}

/// The rules of the feasible reserve set's update (Section 5.1.3 (1)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FeasibleRules {
    /// The set's capacity `N_a`.
    pub capacity: usize,
    /// Whether copies are discarded.
    pub duplicates: DuplicateObjectives,
}

/// The rules of the infeasible reserve set's update (Section 5.1.3 (2)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InfeasibleRules {
    /// The set's capacity.
    pub capacity: usize,
    /// `lambda_1` of rule (b).
    pub sparse_factor: f64,
    /// Whether copies are discarded.
    pub duplicates: DuplicateObjectives,
    /// How the raw constraint values read as violations (for the copy test, [`is_copy`]).
    pub constraints: ConstraintLayout,
}

/// How a solution's raw constraint values read as the violations `dc_j` of Section 5.1.1: the
/// first `num_inequality` are inequalities `g_j <= 0` (`dc_j = max(g_j, 0)`), the rest
/// equalities `h_j = 0` within `equality_tolerance` (`dc_j = max(|h_j| - delta, 0)`), as
/// [`crate::problem::constraint_violation`] reads them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstraintLayout {
    /// The number of inequality constraints (they come first).
    pub num_inequality: usize,
    /// The equalities' tolerance `delta`.
    pub equality_tolerance: f64,
}

impl ConstraintLayout {
    /// The violation `dc_j` of constraint `j` at raw value `value`.
    pub fn violation(&self, j: usize, value: f64) -> f64 {
        constraint_violation(j, value, self.num_inequality, self.equality_tolerance)
    }
}

/// Section 5.1.3 (1): the feasible reserve set `reserve` takes the feasible positions `new`.
/// The union's Pareto non-dominated members are kept ([`non_dominated_rows`]), copies discarded
/// per `rules.duplicates` ([`discard_copies`]), and above `rules.capacity` the most crowded
/// dropped ([`truncate_by_crowding`]).
///
/// # Errors
/// [`MooError::DimensionMismatch`] when the populations differ in shape, [`MooError::NonFinite`]
/// for a non-finite objective value in the union (the optimiser's evaluations are finite).
pub fn update_feasible_reserve(
    reserve: &mut Population,
    new: NewPositions<'_>,
    rules: &FeasibleRules,
) -> Result<()> {
    let union = union(reserve, new)?;
    if let Some((index, &value)) = union
        .all_objectives()
        .iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite())
    {
        return Err(MooError::NonFinite {
            what: "objective",
            index,
            value,
        });
    }
    let mut kept = non_dominated_rows(&union);
    if rules.duplicates == DuplicateObjectives::Discard {
        // Every row is feasible (every violation 0), so [`is_copy`] reads the objectives alone.
        discard_copies(&mut kept, |a, b| same_objectives(&union, a, b));
    }
    truncate_by_crowding(&union, &mut kept, rules.capacity);
    *reserve = union.select(&kept);
    Ok(())
}

/// Section 5.1.3 (2): the infeasible reserve set `reserve` takes the infeasible positions
/// `new`. Every member of the union, old members included (the feasible set has moved
/// since they entered), is judged against the feasible reserve set `feasible`, already updated
/// this iteration ([`judge_infeasible_candidate`]); the kept ones lose their copies per
/// `rules.duplicates`, and above `rules.capacity` the most crowded among themselves are
/// dropped.
///
/// # Errors
/// [`MooError::DimensionMismatch`] when the populations differ in shape.
pub fn update_infeasible_reserve(
    reserve: &mut Population,
    new: NewPositions<'_>,
    feasible: &Population,
    rules: &InfeasibleRules,
) -> Result<()> {
    let union = union(reserve, new)?;
    let threshold = sparse_threshold(feasible, rules.sparse_factor);
    let mut kept: Vec<usize> = (0..union.len())
        .filter(|&r| judge_infeasible_candidate(union.objectives(r), feasible, threshold).is_kept())
        .collect();
    if rules.duplicates == DuplicateObjectives::Discard {
        discard_copies(&mut kept, |a, b| is_copy(&union, a, b, &rules.constraints));
    }
    truncate_by_crowding(&union, &mut kept, rules.capacity);
    *reserve = union.select(&kept);
    Ok(())
}

/// The union of a reserve set and the new positions: the set's rows, then the new rows in their
/// order.
///
/// # Errors
/// [`MooError::DimensionMismatch`] when the populations differ in shape (checked only when
/// there is a row to add).
pub fn union(reserve: &Population, new: NewPositions<'_>) -> Result<Population> {
    let mut union = reserve.clone();
    for &i in new.rows {
        union.push_from(new.population, i)?;
    }
    Ok(union)
}

/// The rows of `set` that no row of `set` Pareto-dominates, in increasing order (copies do not
/// dominate each other, so all copies of a non-dominated point are in).
pub fn non_dominated_rows(set: &Population) -> Vec<usize> {
    (0..set.len())
        .filter(|&i| {
            !(0..set.len()).any(|j| pareto_dominates(set.objectives(j), set.objectives(i)))
        })
        .collect()
}

/// Whether rows `a` and `b` of `set` are copies: points the algorithm cannot tell apart, with
/// the same objective vector and the same violation `dc_j` of every constraint (`layout`, as
/// Section 5.1.1 reads them; compared with `==`, so `-0.0` equals `0.0`). Two infeasible points
/// with equal objectives but different violations both count; two points that differ only in
/// how far they satisfy a constraint (its negative values, which no rule reads) are copies. Our
/// reading: the paper calls the reserves sets and does not discuss copies. On a feasible set
/// (every violation 0) this is [`same_objectives`].
pub fn is_copy(set: &Population, a: usize, b: usize, layout: &ConstraintLayout) -> bool {
    same_objectives(set, a, b)
        && set
            .constraints(a)
            .iter()
            .zip(set.constraints(b))
            .enumerate()
            .all(|(j, (&ca, &cb))| layout.violation(j, ca) == layout.violation(j, cb))
}

/// Whether rows `a` and `b` of `set` have the same objective vector (compared with `==`): the
/// copy test [`is_copy`] between feasible rows.
pub fn same_objectives(set: &Population, a: usize, b: usize) -> bool {
    set.objectives(a) == set.objectives(b)
}

/// Removes from `rows` (in the order they came) every row that copies an earlier row still in
/// `rows` (`is_copy(earlier, later)`: [`is_copy`], or [`same_objectives`] on a feasible set):
/// the first of each group of copies stays.
pub fn discard_copies(rows: &mut Vec<usize>, is_copy: impl Fn(usize, usize) -> bool) {
    let mut kept: Vec<usize> = Vec::with_capacity(rows.len());
    for &r in rows.iter() {
        if !kept.iter().any(|&k| is_copy(k, r)) {
            kept.push(r);
        }
    }
    *rows = kept;
}

/// The crowding distances of the rows `rows` of `set` within that subset (`distances[j]` for
/// `rows[j]`), by [`crate::crowding`].
pub fn crowding_distances(set: &Population, rows: &[usize]) -> Vec<f64> {
    let mut distances = vec![0.0; rows.len()];
    crowding_distance_unchecked(
        set.all_objectives(),
        set.num_objectives(),
        rows,
        &mut distances,
        &mut Vec::new(),
    );
    distances
}

/// Keeps in `rows` (increasing rows of `set`) the `capacity` rows of largest crowding distance
/// within `rows` ([`crowding_distances`], computed once), ties to the earlier row, in increasing
/// order. Nothing changes at or below the capacity.
pub fn truncate_by_crowding(set: &Population, rows: &mut Vec<usize>, capacity: usize) {
    if rows.len() <= capacity {
        return;
    }
    let distances = crowding_distances(set, rows);
    // Largest distance first (in `total_cmp` order); the sort is stable, so ties keep their
    // order, the earlier row first.
    let mut ranking: Vec<usize> = (0..rows.len()).collect();
    ranking.sort_by(|&a, &b| distances[b].total_cmp(&distances[a]));
    ranking.truncate(capacity);
    ranking.sort_unstable();
    *rows = ranking.iter().map(|&j| rows[j]).collect();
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

/// The crowding distance a point with objective vector `candidate` has when inserted in the
/// feasible reserve set `feasible` (appended as its last row): rule (b)'s measure of how sparse
/// its area is.
pub fn crowding_distance_when_inserted(feasible: &Population, candidate: &[f64]) -> f64 {
    let mut objectives = feasible.all_objectives().to_vec();
    objectives.extend_from_slice(candidate);
    let rows: Vec<usize> = (0..=feasible.len()).collect();
    let mut distances = vec![0.0; rows.len()];
    crowding_distance_unchecked(
        &objectives,
        feasible.num_objectives(),
        &rows,
        &mut distances,
        &mut Vec::new(),
    );
    distances[feasible.len()]
}

/// The mean of the finite crowding distances of the feasible reserve set's members (`None` when
/// none is finite, as in a set of at most two).
pub fn mean_finite_crowding_distance(feasible: &Population) -> Option<f64> {
    let rows: Vec<usize> = (0..feasible.len()).collect();
    let finite: Vec<f64> = crowding_distances(feasible, &rows)
        .into_iter()
        .filter(|d| d.is_finite())
        .collect();
    (!finite.is_empty()).then(|| finite.iter().sum::<f64>() / finite.len() as f64)
}

/// Rule (b)'s threshold: `lambda_1` times [`mean_finite_crowding_distance`] (`None` when the
/// feasible set has no finite distance: every point then counts as sparse, our reading).
pub fn sparse_threshold(feasible: &Population, sparse_factor: f64) -> Option<f64> {
    mean_finite_crowding_distance(feasible).map(|mean| sparse_factor * mean)
}

/// The dominance part of rules (a) and (b), a scan of the feasible reserve set: `Some` verdict
/// when the candidate Pareto-dominates a member (rule (a), whatever else holds) or, failing
/// that, when a member dominates it; `None` when the sparse test decides.
pub fn dominance_verdict(candidate: &[f64], feasible: &Population) -> Option<InfeasibleVerdict> {
    let members = || (0..feasible.len()).map(|j| feasible.objectives(j));
    if members().any(|member| pareto_dominates(candidate, member)) {
        Some(InfeasibleVerdict::DominatesFeasible)
    } else if members().any(|member| pareto_dominates(member, candidate)) {
        Some(InfeasibleVerdict::Dominated)
    } else {
        None
    }
}

/// Rules (a) and (b) of Section 5.1.3 (2) for one infeasible candidate against the feasible
/// reserve set (Pareto dominance in objective space only): kept when it dominates a feasible
/// member (a), or when no member dominates it and it lies in a sparse area (b): its crowding
/// distance when inserted ([`crowding_distance_when_inserted`]) is at least `threshold`
/// ([`sparse_threshold`]; with no threshold, every candidate is sparse).
pub fn judge_infeasible_candidate(
    candidate: &[f64],
    feasible: &Population,
    threshold: Option<f64>,
) -> InfeasibleVerdict {
    if let Some(verdict) = dominance_verdict(candidate, feasible) {
        return verdict;
    }
    let sparse =
        threshold.is_none_or(|t| crowding_distance_when_inserted(feasible, candidate) >= t);
    if sparse {
        InfeasibleVerdict::SparseAndNotDominated
    } else {
        InfeasibleVerdict::Crowded
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows of two objectives and constraints `(g, h)`: one inequality, then one equality with
    /// tolerance 0.5.
    fn set(rows: &[([f64; 2], [f64; 2])]) -> Population {
        let mut p = Population::new(1, 2, 2);
        for (i, (f, c)) in rows.iter().enumerate() {
            p.push(&[i as f64], f, c, 1.0).unwrap();
        }
        p
    }

    const LAYOUT: ConstraintLayout = ConstraintLayout {
        num_inequality: 1,
        equality_tolerance: 0.5,
    };

    /// Copies are points of the same objectives and violations: `g` of -3 and -1 both violate
    /// by 0, `h` of 0.2 and -0.4 both lie within the tolerance (violation 0), `h` of 0.75 and
    /// -0.75 both violate by 0.25; `g` of 1 and 2, or `h` of 0.75 and 1, differ.
    #[test]
    fn copies_have_the_same_objectives_and_violations() {
        let p = set(&[
            ([1.0, 2.0], [-3.0, 0.2]),
            ([1.0, 2.0], [-1.0, -0.4]),
            ([1.0, 2.0], [0.0, 0.0]),
            ([1.0, 2.0], [1.0, 0.75]),
            ([1.0, 2.0], [1.0, -0.75]),
            ([1.0, 2.0], [2.0, 0.75]),
            ([1.0, 2.0], [1.0, 1.0]),
            ([1.0, 3.0], [-3.0, 0.2]),
        ]);
        assert!(is_copy(&p, 0, 1, &LAYOUT));
        assert!(is_copy(&p, 0, 2, &LAYOUT));
        assert!(is_copy(&p, 3, 4, &LAYOUT));
        assert!(!is_copy(&p, 3, 5, &LAYOUT));
        assert!(!is_copy(&p, 3, 6, &LAYOUT));
        assert!(!is_copy(&p, 0, 3, &LAYOUT));
        assert!(!is_copy(&p, 0, 7, &LAYOUT));
        assert!(same_objectives(&p, 0, 6));
        let mut rows: Vec<usize> = (0..p.len()).collect();
        discard_copies(&mut rows, |a, b| is_copy(&p, a, b, &LAYOUT));
        assert_eq!(rows, vec![0, 3, 5, 6, 7]);
    }
}
