//! Pareto dominance and Deb's constrained dominance (all objectives minimised).
//!
//! - `a` Pareto-dominates `b` when `a_k <= b_k` for every objective `k` and `a_k < b_k` for at
//!   least one.
//! - Constrained dominance (Deb 2000; Deb et al. 2002, Section VI): a feasible solution
//!   dominates an infeasible one; of two infeasible solutions the one with the smaller total
//!   violation dominates; two feasible solutions, or two infeasible ones with equal violations,
//!   compare by Pareto dominance. This is a strict partial order (irreflexive, antisymmetric,
//!   transitive), which the property tests check.

use std::cmp::Ordering;

/// The outcome of comparing two solutions by a dominance relation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Dominance {
    /// The first solution dominates the second.
    FirstDominates,
    /// The second solution dominates the first.
    SecondDominates,
    /// Neither dominates (including equal objective vectors).
    NonDominated,
}

impl Dominance {
    /// The same comparison with the arguments swapped.
    pub fn reversed(self) -> Self {
        match self {
            Self::FirstDominates => Self::SecondDominates,
            Self::SecondDominates => Self::FirstDominates,
            Self::NonDominated => Self::NonDominated,
        }
    }
}

/// Compares two objective vectors by Pareto dominance (one pass over the objectives).
///
/// The vectors must have the same length; extra values of the longer one are ignored.
#[inline]
pub fn pareto_compare(a: &[f64], b: &[f64]) -> Dominance {
    let mut a_better = false;
    let mut b_better = false;
    for (&x, &y) in a.iter().zip(b) {
        if x < y {
            a_better = true;
        } else if y < x {
            b_better = true;
        }
        if a_better && b_better {
            return Dominance::NonDominated;
        }
    }
    match (a_better, b_better) {
        (true, false) => Dominance::FirstDominates,
        (false, true) => Dominance::SecondDominates,
        _ => Dominance::NonDominated,
    }
}

/// Whether `a` Pareto-dominates `b`.
#[inline]
pub fn pareto_dominates(a: &[f64], b: &[f64]) -> bool {
    let mut strictly_better = false;
    for (&x, &y) in a.iter().zip(b) {
        if x > y {
            return false;
        }
        if x < y {
            strictly_better = true;
        }
    }
    strictly_better
}

/// Compares two solutions by Deb's constrained dominance, given their objective vectors and
/// total violations (zero = feasible).
#[inline]
pub fn constrained_compare(
    a_objectives: &[f64],
    a_violation: f64,
    b_objectives: &[f64],
    b_violation: f64,
) -> Dominance {
    // Feasible first, then smaller violation; equal violations (both feasible included) fall
    // through to Pareto dominance.
    match a_violation.total_cmp(&b_violation) {
        Ordering::Less => Dominance::FirstDominates,
        Ordering::Greater => Dominance::SecondDominates,
        Ordering::Equal => pareto_compare(a_objectives, b_objectives),
    }
}

/// Whether `a` constrained-dominates `b` (see [`constrained_compare`]).
#[inline]
pub fn constrained_dominates(
    a_objectives: &[f64],
    a_violation: f64,
    b_objectives: &[f64],
    b_violation: f64,
) -> bool {
    constrained_compare(a_objectives, a_violation, b_objectives, b_violation)
        == Dominance::FirstDominates
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn pareto_hand_cases() {
        assert_eq!(
            pareto_compare(&[1.0, 2.0], &[2.0, 2.0]),
            Dominance::FirstDominates
        );
        assert_eq!(
            pareto_compare(&[3.0, 2.0], &[2.0, 2.0]),
            Dominance::SecondDominates
        );
        assert_eq!(
            pareto_compare(&[1.0, 3.0], &[2.0, 2.0]),
            Dominance::NonDominated
        );
        assert_eq!(
            pareto_compare(&[1.0, 2.0], &[1.0, 2.0]),
            Dominance::NonDominated
        );
        assert!(pareto_dominates(&[0.0, 0.0, 1.0], &[0.0, 0.0, 2.0]));
        assert!(!pareto_dominates(&[0.0, 0.0], &[0.0, 0.0]));
    }

    #[test]
    fn feasible_beats_infeasible_whatever_the_objectives() {
        assert!(constrained_dominates(
            &[100.0, 100.0],
            0.0,
            &[0.0, 0.0],
            0.1
        ));
        assert!(!constrained_dominates(
            &[0.0, 0.0],
            0.1,
            &[100.0, 100.0],
            0.0
        ));
    }

    #[test]
    fn smaller_violation_wins_between_infeasible() {
        assert!(constrained_dominates(&[5.0, 5.0], 0.2, &[0.0, 0.0], 0.3));
        // Equal violations: Pareto decides.
        assert!(constrained_dominates(&[0.0, 0.0], 0.3, &[1.0, 0.0], 0.3));
        assert_eq!(
            constrained_compare(&[0.0, 1.0], 0.3, &[1.0, 0.0], 0.3),
            Dominance::NonDominated
        );
    }

    fn point() -> impl Strategy<Value = (Vec<f64>, f64)> {
        // Few distinct values so that ties and equal violations occur often.
        (
            proptest::collection::vec((0i32..4).prop_map(f64::from), 3),
            prop_oneof![Just(0.0), Just(0.5), Just(1.0)],
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn pareto_compare_agrees_with_dominates((a, _) in point(), (b, _) in point()) {
            let c = pareto_compare(&a, &b);
            prop_assert_eq!(c == Dominance::FirstDominates, pareto_dominates(&a, &b));
            prop_assert_eq!(c == Dominance::SecondDominates, pareto_dominates(&b, &a));
            prop_assert_eq!(pareto_compare(&b, &a), c.reversed());
        }

        #[test]
        fn constrained_dominance_is_a_strict_partial_order(
            (a, va) in point(), (b, vb) in point(), (c, vc) in point()
        ) {
            // Irreflexive.
            prop_assert!(!constrained_dominates(&a, va, &a, va));
            // Antisymmetric.
            prop_assert!(!(constrained_dominates(&a, va, &b, vb) && constrained_dominates(&b, vb, &a, va)));
            // Transitive.
            if constrained_dominates(&a, va, &b, vb) && constrained_dominates(&b, vb, &c, vc) {
                prop_assert!(constrained_dominates(&a, va, &c, vc));
            }
            // Between feasible solutions it is Pareto dominance.
            if va == 0.0 && vb == 0.0 {
                prop_assert_eq!(constrained_dominates(&a, va, &b, vb), pareto_dominates(&a, &b));
            }
        }

        #[test]
        fn pareto_dominance_is_a_strict_partial_order((a, _) in point(), (b, _) in point(), (c, _) in point()) {
            prop_assert!(!pareto_dominates(&a, &a));
            prop_assert!(!(pareto_dominates(&a, &b) && pareto_dominates(&b, &a)));
            if pareto_dominates(&a, &b) && pareto_dominates(&b, &c) {
                prop_assert!(pareto_dominates(&a, &c));
            }
        }
    }
}
