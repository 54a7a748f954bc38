//! [`NonDominatedFront`]: an unbounded set of mutually non-dominated solutions (the name
//! `front` is the glossary's, docs/architecture.md; it was called an archive before issue 25).
//!
//! The front compares solutions by Deb's constrained dominance
//! ([`crate::dominance::constrained_compare`]): among feasible solutions this is Pareto
//! dominance, so a front fed feasible solutions holds their Pareto set; while no feasible
//! solution has been seen it holds the least-violating ones, and the first feasible solution
//! evicts every infeasible member. Insertion costs `O(len * num_objectives)`.

use crate::dominance::{Dominance, constrained_compare};
use crate::error::Result;
use crate::population::Population;

/// An unbounded set of solutions none of which constrained-dominates another.
///
/// A candidate is rejected when a member dominates it or has the same objective vector and
/// violation (duplicates are kept out); otherwise it is added and the members it dominates are
/// removed.
///
/// ```
/// use skyfront_moo::front::NonDominatedFront;
///
/// let mut front = NonDominatedFront::new(1, 2, 0);
/// assert!(front.insert(&[0.0], &[1.0, 3.0], &[], 0.0)?);
/// assert!(front.insert(&[1.0], &[3.0, 1.0], &[], 0.0)?);
/// assert!(!front.insert(&[2.0], &[3.0, 3.0], &[], 0.0)?); // dominated
/// assert!(front.insert(&[3.0], &[0.5, 0.5], &[], 0.0)?); // dominates both
/// assert_eq!(front.len(), 1);
/// # Ok::<(), skyfront_moo::MooError>(())
/// ```
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NonDominatedFront {
    members: Population,
    #[cfg_attr(feature = "serde", serde(skip))]
    keep: Vec<bool>,
}

impl NonDominatedFront {
    /// An empty front for solutions of the given dimensions.
    pub fn new(num_variables: usize, num_objectives: usize, num_constraints: usize) -> Self {
        Self {
            members: Population::new(num_variables, num_objectives, num_constraints),
            keep: Vec::new(),
        }
    }

    /// An empty front shaped for `problem`.
    pub fn for_problem<P: crate::Problem + ?Sized>(problem: &P) -> Self {
        Self {
            members: Population::for_problem(problem, 0),
            keep: Vec::new(),
        }
    }

    /// Offers a solution; returns whether it entered the front.
    ///
    /// # Errors
    /// [`crate::MooError::DimensionMismatch`] when a slice has the wrong length;
    /// [`crate::MooError::NonFinite`] for a NaN or infinite value;
    /// [`crate::MooError::InvalidParameter`] for a negative violation.
    pub fn insert(
        &mut self,
        variables: &[f64],
        objectives: &[f64],
        constraints: &[f64],
        violation: f64,
    ) -> Result<bool> {
        for (what, expected, actual) in [
            (
                "decision vector",
                self.members.num_variables(),
                variables.len(),
            ),
            (
                "objective vector",
                self.members.num_objectives(),
                objectives.len(),
            ),
            (
                "constraint vector",
                self.members.num_constraints(),
                constraints.len(),
            ),
        ] {
            if expected != actual {
                return Err(crate::MooError::DimensionMismatch {
                    what,
                    expected,
                    actual,
                });
            }
        }
        // A NaN member is dominated by nothing and equal to nothing: the front would keep
        // every copy of it (QA of 2026-12-25).
        for (what, values) in [
            ("decision vector", variables),
            ("objective vector", objectives),
            ("constraint vector", constraints),
            ("violation", std::slice::from_ref(&violation)),
        ] {
            if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(crate::MooError::NonFinite { what, index, value });
            }
        }
        if violation < 0.0 {
            return Err(crate::MooError::InvalidParameter {
                name: "violation",
                reason: format!("{violation} is negative (a total violation is at least 0)"),
            });
        }
        Ok(self.insert_unchecked(variables, objectives, constraints, violation))
    }

    /// Offers every row of `population`; returns how many entered.
    ///
    /// # Errors
    /// [`crate::MooError::DimensionMismatch`] when the shapes differ.
    pub fn insert_population(&mut self, population: &Population) -> Result<usize> {
        self.members.check_same_shape(population)?;
        Ok(population
            .iter()
            .filter(|s| {
                self.insert_unchecked(s.variables, s.objectives, s.constraints, s.violation)
            })
            .count())
    }

    fn insert_unchecked(&mut self, x: &[f64], f: &[f64], g: &[f64], v: f64) -> bool {
        let mut dominated_members = false;
        for j in 0..self.members.len() {
            match constrained_compare(self.members.objectives(j), self.members.violation(j), f, v) {
                Dominance::FirstDominates => return false,
                Dominance::SecondDominates => dominated_members = true,
                Dominance::NonDominated => {
                    if self.members.violation(j) == v && self.members.objectives(j) == f {
                        return false;
                    }
                }
            }
        }
        if dominated_members {
            // Two passes (decide, then compact) because `retain` borrows the members mutably.
            let mut keep = std::mem::take(&mut self.keep);
            keep.clear();
            keep.extend((0..self.members.len()).map(|j| {
                constrained_compare(self.members.objectives(j), self.members.violation(j), f, v)
                    != Dominance::SecondDominates
            }));
            self.members.retain(|i| keep[i]);
            self.keep = keep;
        }
        self.members.push_unchecked(x, f, g, v);
        true
    }

    /// The members, in order of entry.
    pub fn members(&self) -> &Population {
        &self.members
    }

    /// Consumes the front, returning its members.
    pub fn into_population(self) -> Population {
        self.members
    }

    /// Number of members.
    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// Whether the front is empty.
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }

    /// Removes every member.
    pub fn clear(&mut self) {
        self.members.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dominance::constrained_dominates;
    use crate::sorting::naive_constrained_ranks;
    use proptest::prelude::*;

    /// NaN or infinite values and a negative violation are refused, so that the front never
    /// keeps copies of a member that nothing dominates or equals (QA of 2026-12-25).
    #[test]
    fn non_finite_values_and_a_negative_violation_are_refused() {
        let mut front = NonDominatedFront::new(1, 2, 0);
        for (x, f, v) in [
            ([0.0], [f64::NAN, 0.0], 0.0),
            ([f64::INFINITY], [0.0, 0.0], 0.0),
            ([0.0], [1.0, 0.0], f64::NAN),
        ] {
            assert!(matches!(
                front.insert(&x, &f, &[], v),
                Err(crate::MooError::NonFinite { .. })
            ));
        }
        assert!(matches!(
            front.insert(&[0.0], &[1.0, 0.0], &[], -5.0),
            Err(crate::MooError::InvalidParameter {
                name: "violation",
                ..
            })
        ));
        assert!(front.is_empty());
        assert!(front.insert(&[0.0], &[0.0, 0.0], &[], 0.0).unwrap());
    }

    #[test]
    fn feasible_evicts_infeasible() {
        let mut front = NonDominatedFront::new(1, 2, 1);
        assert!(front.insert(&[0.0], &[0.0, 0.0], &[2.0], 2.0).unwrap());
        assert!(front.insert(&[1.0], &[0.0, 0.0], &[1.0], 1.0).unwrap());
        assert_eq!(front.len(), 1);
        assert!(front.insert(&[2.0], &[9.0, 9.0], &[-1.0], 0.0).unwrap());
        assert_eq!(front.len(), 1);
        assert_eq!(front.members().variables(0), &[2.0]);
    }

    #[test]
    fn duplicates_are_rejected() {
        let mut front = NonDominatedFront::new(1, 2, 0);
        assert!(front.insert(&[0.0], &[1.0, 1.0], &[], 0.0).unwrap());
        assert!(!front.insert(&[5.0], &[1.0, 1.0], &[], 0.0).unwrap());
        assert_eq!(front.len(), 1);
    }

    #[test]
    fn wrong_shape_is_rejected() {
        let mut front = NonDominatedFront::new(1, 2, 0);
        assert!(front.insert(&[0.0, 1.0], &[1.0, 1.0], &[], 0.0).is_err());
        assert!(front.insert_population(&Population::new(1, 3, 0)).is_err());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]

        #[test]
        fn archive_holds_the_first_front_of_everything_offered(
            points in proptest::collection::vec(((0i32..8), (0i32..8), (0u8..4)), 0..80)
        ) {
            let mut front = NonDominatedFront::new(1, 2, 0);
            let mut objectives = Vec::new();
            let mut violations = Vec::new();
            for (i, &(a, b, c)) in points.iter().enumerate() {
                let f = [f64::from(a), f64::from(b)];
                let v = if c < 2 { 0.0 } else { f64::from(c) };
                front.insert(&[i as f64], &f, &[], v).unwrap();
                objectives.extend_from_slice(&f);
                violations.push(v);
            }
            let members = front.members();
            // Members are mutually non-dominated.
            for i in 0..members.len() {
                for j in 0..members.len() {
                    prop_assert!(!constrained_dominates(
                        members.objectives(i), members.violation(i),
                        members.objectives(j), members.violation(j)));
                }
            }
            // Every distinct (objectives, violation) of rank 0 is represented exactly once.
            let ranks = naive_constrained_ranks(&objectives, 2, &violations).unwrap();
            let mut best: Vec<(i64, i64, i64)> = (0..violations.len())
                .filter(|&i| ranks[i] == 0)
                .map(|i| (objectives[2 * i] as i64, objectives[2 * i + 1] as i64, violations[i] as i64))
                .collect();
            best.sort_unstable();
            best.dedup();
            let mut got: Vec<(i64, i64, i64)> = members
                .iter()
                .map(|s| (s.objectives[0] as i64, s.objectives[1] as i64, s.violation as i64))
                .collect();
            got.sort_unstable();
            prop_assert_eq!(got, best);
        }
    }
}
