//! The constraint violation degree `cv(x)` of Section 5.1.1.
//!
//! ```text
//! cv(x) = (1/K) sum_j dc_j(x) / dc_max_j,     dc_max_j = max_{x in S} dc_j(x),
//! dc_j(x) = max(|h_j(x)| - delta, 0)  (equality),   max(g_j(x), 0)  (inequality)
//! ```
//!
//! Each constraint's violation is divided by its largest value over the current swarm `S`, so
//! that constraints of different scales weigh the same; a constraint that no member of `S`
//! violates contributes `0/0 = 0`. Because the maxima change from one iteration to the next,
//! the raw constraint values are stored with every solution and `cv` is recomputed whenever two
//! solutions are compared (docs/paper-readings.md, "BB-CMOPSO").
//!
//! `S` here is the set the optimiser passes in: the current swarm together with the personal
//! bests it is compared with (a personal best may violate a constraint that no current particle
//! violates; with `S` the swarm alone its `cv` would divide by zero). This is our reading; the
//! paper only says "the current particle swarm".
//!
//! `cv(x) = 0` exactly when `x` is feasible, for any set of maxima.

use crate::problem::constraint_violation;

/// The per-constraint maxima `dc_max_j` of a set of solutions, and the rule to turn raw
/// constraint values into the degree `cv`.
#[derive(Debug, Clone, PartialEq)]
pub struct ViolationScale {
    maxima: Vec<f64>,
    num_inequality: usize,
    tolerance: f64,
}

impl ViolationScale {
    /// An empty scale (every maximum 0) for `num_constraints` constraints of which the first
    /// `num_inequality` are inequalities `g <= 0` and the rest equalities `h = 0` with tolerance
    /// `tolerance` (`delta`).
    pub fn new(num_constraints: usize, num_inequality: usize, tolerance: f64) -> Self {
        Self {
            maxima: vec![0.0; num_constraints],
            num_inequality,
            tolerance,
        }
    }

    /// Resets every maximum to 0, keeping the constraint layout.
    pub fn clear(&mut self) {
        self.maxima.fill(0.0);
    }

    /// Raises the maxima to include one solution's constraint values (inequalities first,
    /// then equalities, as [`crate::Problem::evaluate`] writes them).
    #[inline]
    pub fn include(&mut self, constraints: &[f64]) {
        // Two constraints (BNH, the common case): the same comparisons without the loop.
        if let ([max_0, max_1], [c_0, c_1, ..]) = (self.maxima.as_mut_slice(), constraints) {
            let violation_0 = constraint_violation(0, *c_0, self.num_inequality, self.tolerance);
            if violation_0 > *max_0 {
                *max_0 = violation_0;
            }
            let violation_1 = constraint_violation(1, *c_1, self.num_inequality, self.tolerance);
            if violation_1 > *max_1 {
                *max_1 = violation_1;
            }
            return;
        }
        for (j, (max, &value)) in self.maxima.iter_mut().zip(constraints).enumerate() {
            let violation = constraint_violation(j, value, self.num_inequality, self.tolerance);
            if violation > *max {
                *max = violation;
            }
        }
    }

    /// The maxima `dc_max_j`.
    pub fn maxima(&self) -> &[f64] {
        &self.maxima
    }

    /// The violation degree `cv(x)` of a solution with these constraint values: the mean over
    /// the constraints of `dc_j / dc_max_j`, with `0 / 0 = 0`. A problem without constraints has
    /// `cv = 0`.
    ///
    /// The solution should belong to the set the maxima were taken over, so that every ratio
    /// lies in `[0, 1]`; a positive violation of a constraint whose maximum is 0 counts as 1
    /// (the largest ratio) rather than infinity.
    #[inline]
    pub fn degree(&self, constraints: &[f64]) -> f64 {
        if self.maxima.is_empty() {
            return 0.0;
        }
        // Two constraints (BNH, the common case): the same two ratios summed in the same order
        // (the iterator's sum starts from -0.0, and `-0.0 + r` is `r`), without the loop.
        if let (&[max_0, max_1], &[c_0, c_1, ..]) = (self.maxima.as_slice(), constraints) {
            let sum = -0.0 + self.ratio(0, c_0, max_0) + self.ratio(1, c_1, max_1);
            return sum / 2.0;
        }
        let sum: f64 = self
            .maxima
            .iter()
            .zip(constraints)
            .enumerate()
            .map(|(j, (&max, &value))| self.ratio(j, value, max))
            .sum();
        sum / self.maxima.len() as f64
    }

    /// Constraint `j`'s term of [`Self::degree`]: `dc_j / dc_max_j` for the value `value`,
    /// 0 when it is satisfied and 1 when no member of the set violates it.
    #[inline]
    fn ratio(&self, j: usize, value: f64, max: f64) -> f64 {
        let violation = constraint_violation(j, value, self.num_inequality, self.tolerance);
        if violation <= 0.0 {
            0.0
        } else if max > 0.0 {
            violation / max
        } else {
            1.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three solutions, two inequalities and one equality with delta 0.1:
    /// dc = (2, 0, 0.4), (1, 0, 0), (0, 0, 0.9); maxima (2, 0, 0.9).
    fn scale() -> (ViolationScale, [[f64; 3]; 3]) {
        let rows = [[2.0, -1.0, 0.5], [1.0, -3.0, 0.05], [-1.0, 0.0, -1.0]];
        let mut s = ViolationScale::new(3, 2, 0.1);
        for r in &rows {
            s.include(r);
        }
        (s, rows)
    }

    #[test]
    fn maxima_are_per_constraint() {
        let (s, _) = scale();
        assert_eq!(s.maxima()[0], 2.0);
        assert_eq!(s.maxima()[1], 0.0);
        assert!((s.maxima()[2] - 0.9).abs() < 1e-15);
    }

    #[test]
    fn degree_is_the_mean_of_normalised_violations() {
        let (s, rows) = scale();
        // (2/2 + 0 + 0.4/0.9) / 3
        assert!((s.degree(&rows[0]) - (1.0 + 0.4 / 0.9) / 3.0).abs() < 1e-15);
        // (1/2 + 0 + 0) / 3: the equality is within its tolerance.
        assert!((s.degree(&rows[1]) - 0.5 / 3.0).abs() < 1e-15);
        // (0 + 0 + 0.9/0.9) / 3
        assert!((s.degree(&rows[2]) - 1.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn zero_maximum_counts_zero_and_feasible_is_zero() {
        let (s, _) = scale();
        // g2 = 0 is satisfied (g <= 0): 0/0 = 0, and the solution is feasible.
        assert_eq!(s.degree(&[-0.5, 0.0, 0.1]), 0.0);
    }

    #[test]
    fn violation_outside_the_set_is_bounded() {
        let (s, _) = scale();
        // g2 = 3 is violated but no member of the set violated it: counts as 1.
        assert!((s.degree(&[0.0, 3.0, 0.0]) - 1.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn unconstrained_problem_has_zero_degree() {
        let s = ViolationScale::new(0, 0, 0.0);
        assert_eq!(s.degree(&[]), 0.0);
    }

    #[test]
    fn clear_resets_the_maxima() {
        let (mut s, _) = scale();
        s.clear();
        assert_eq!(s.maxima(), &[0.0, 0.0, 0.0]);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(128))]
        /// The two-constraint path (its own code) against the definition written out: the
        /// maxima of the violations and the mean of the ratios, bit for bit.
        #[test]
        fn two_constraints_match_the_definition(
            rows in proptest::collection::vec(proptest::collection::vec(-2.0f64..2.0, 2), 1..10),
            num_inequality in 0usize..=2,
            other in proptest::collection::vec(-3.0f64..3.0, 2),
        ) {
            let delta = 0.1;
            let mut s = ViolationScale::new(2, num_inequality, delta);
            let violation = |j: usize, c: f64| constraint_violation(j, c, num_inequality, delta);
            let mut maxima = [0.0f64; 2];
            for r in &rows {
                s.include(r);
                for j in 0..2 {
                    maxima[j] = maxima[j].max(violation(j, r[j]));
                }
            }
            proptest::prop_assert_eq!(s.maxima(), &maxima[..]);
            for r in rows.iter().chain([&other]) {
                let ratio = |j: usize| {
                    let v = violation(j, r[j]);
                    if v <= 0.0 { 0.0 } else if maxima[j] > 0.0 { v / maxima[j] } else { 1.0 }
                };
                let expected = (ratio(0) + ratio(1)) / 2.0;
                proptest::prop_assert_eq!(s.degree(r).to_bits(), expected.to_bits());
            }
        }

        #[test]
        fn degree_lies_in_unit_interval_and_is_zero_iff_feasible(
            rows in proptest::collection::vec(proptest::collection::vec(-2.0f64..2.0, 3), 1..10)
        ) {
            let mut s = ViolationScale::new(3, 2, 0.1);
            for r in &rows { s.include(r); }
            for r in &rows {
                let d = s.degree(r);
                proptest::prop_assert!((0.0..=1.0).contains(&d));
                let feasible = crate::total_violation(r, 2, 0.1) == 0.0;
                proptest::prop_assert_eq!(d == 0.0, feasible);
            }
        }
    }
}
