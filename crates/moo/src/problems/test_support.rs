//! Checks shared by the tests of the test problems.

use super::test_problem::TestProblem;
use crate::problem::total_violation;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Objectives and total violation of `x`.
pub(crate) fn evaluate(problem: &dyn TestProblem, x: &[f64]) -> (Vec<f64>, f64) {
    let mut f = vec![0.0; problem.num_objectives()];
    let mut g = vec![0.0; problem.num_constraints()];
    problem.evaluate(x, &mut f, &mut g).unwrap();
    let v = total_violation(
        &g,
        problem.num_inequality_constraints(),
        problem.equality_tolerance(),
    );
    (f, v)
}

/// `a` dominates `b` (Pareto, minimisation).
pub(crate) fn dominates(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x <= y) && a.iter().zip(b).any(|(x, y)| x < y)
}

/// The Pareto set of `n` points is inside the box, feasible (exactly: violation 0), maps onto
/// the reference front, and the front is mutually non-dominated.
pub(crate) fn assert_front_is_feasible_and_non_dominated(problem: &dyn TestProblem, n: usize) {
    let set = problem.pareto_set(n).unwrap();
    let front = problem.reference_front(n).unwrap();
    assert_eq!(set.len(), front.len());
    for (x, f) in set.iter().zip(&front) {
        assert!(problem.bounds().contains(x), "{x:?} outside the box");
        let (fx, violation) = evaluate(problem, x);
        assert_eq!(violation, 0.0, "{x:?} infeasible");
        for (a, b) in fx.iter().zip(f) {
            assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "{fx:?} vs {f:?}");
        }
    }
    for (i, a) in front.iter().enumerate() {
        for b in &front[i + 1..] {
            assert!(!dominates(a, b) && !dominates(b, a), "{a:?} and {b:?}");
        }
    }
}

/// Feasible candidates: uniform draws in the box and perturbations of Pareto-set points.
pub(crate) fn feasible_candidates(
    problem: &dyn TestProblem,
    uniform: usize,
    perturbed: usize,
    relative_step: f64,
    seed: u64,
) -> Vec<Vec<f64>> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let bounds = problem.bounds().clone();
    let set = problem.pareto_set(200).unwrap();
    let mut out = Vec::new();
    let mut x = vec![0.0; bounds.len()];
    for _ in 0..uniform {
        for (i, v) in x.iter_mut().enumerate() {
            *v = rng.random_range(bounds.lower()[i]..=bounds.upper()[i]);
        }
        let (f, violation) = evaluate(problem, &x);
        if violation == 0.0 {
            out.push(f);
        }
    }
    for _ in 0..perturbed {
        let base = &set[rng.random_range(0..set.len())];
        for (i, v) in x.iter_mut().enumerate() {
            let width = bounds.upper()[i] - bounds.lower()[i];
            *v = base[i] + relative_step * width * rng.random_range(-1.0..=1.0);
        }
        bounds.clamp(&mut x);
        let (f, violation) = evaluate(problem, &x);
        if violation == 0.0 {
            out.push(f);
        }
    }
    out
}

/// For a two-objective front: no candidate dominates a front point by more than `margin` in
/// both objectives (the front is optimal), and every candidate is weakly dominated by a front
/// point within `slack` (the front is complete). Returns the number of candidates checked.
pub(crate) fn assert_front_optimal_and_complete_2d(
    front: &[Vec<f64>],
    candidates: &[Vec<f64>],
    margin: f64,
    slack: [f64; 2],
) -> usize {
    let mut sorted: Vec<[f64; 2]> = front.iter().map(|p| [p[0], p[1]]).collect();
    sorted.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let mut suffix_max = vec![f64::NEG_INFINITY; sorted.len() + 1];
    for i in (0..sorted.len()).rev() {
        suffix_max[i] = suffix_max[i + 1].max(sorted[i][1]);
    }
    let mut prefix_min = vec![f64::INFINITY; sorted.len() + 1];
    for i in 0..sorted.len() {
        prefix_min[i + 1] = prefix_min[i].min(sorted[i][1]);
    }
    for c in candidates {
        // Front points with f1 >= c1 + margin: the best (largest) f2 among them.
        let start = sorted.partition_point(|p| p[0] < c[0] + margin);
        assert!(
            suffix_max[start] < c[1] + margin,
            "candidate {c:?} dominates a front point"
        );
        // Front points with f1 <= c1 + slack: the smallest f2 among them.
        let end = sorted.partition_point(|p| p[0] <= c[0] + slack[0]);
        assert!(
            prefix_min[end] <= c[1] + slack[1],
            "candidate {c:?} is not covered by the front"
        );
    }
    candidates.len()
}
