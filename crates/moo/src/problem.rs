//! The [`Problem`] trait: what an optimiser needs to know about a constrained multi-objective
//! minimisation problem, and [`Bounds`], its validated box.
//!
//! Conventions, shared by every algorithm of the crate:
//! - all objectives are minimised;
//! - the constraint buffer holds the inequality constraints `g_i(x) <= 0` first, then the
//!   equality constraints `h_j(x) = 0`, which count as satisfied when `|h_j(x)| <= delta`
//!   ([`Problem::equality_tolerance`]);
//! - the violation of one constraint is `max(0, g_i)` or `max(0, |h_j| - delta)`
//!   ([`constraint_violation`]), and the total violation is their sum ([`total_violation`]).

use crate::error::{MooError, Result};

/// A validated box `lower[i] <= x[i] <= upper[i]`: finite values, `lower <= upper`, at least one
/// variable.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "RawBounds", into = "RawBounds"))]
pub struct Bounds {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
struct RawBounds {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

#[cfg(feature = "serde")]
impl TryFrom<RawBounds> for Bounds {
    type Error = MooError;
    fn try_from(raw: RawBounds) -> Result<Self> {
        Bounds::new(raw.lower, raw.upper)
    }
}

#[cfg(feature = "serde")]
impl From<Bounds> for RawBounds {
    fn from(b: Bounds) -> Self {
        RawBounds {
            lower: b.lower,
            upper: b.upper,
        }
    }
}

impl Bounds {
    /// Builds a box from its lower and upper corners.
    ///
    /// # Errors
    /// [`MooError::BoundsLengthMismatch`], [`MooError::NoVariables`], or
    /// [`MooError::InvalidBound`] for a NaN or infinite value or `lower > upper`;
    /// [`MooError::BoundsTooWide`] for finite bounds whose width `upper - lower` overflows
    /// (`[-1e308, 1e308]`): the operators scale by it.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self> {
        if lower.len() != upper.len() {
            return Err(MooError::BoundsLengthMismatch {
                lower: lower.len(),
                upper: upper.len(),
            });
        }
        if lower.is_empty() {
            return Err(MooError::NoVariables);
        }
        for (index, (&l, &u)) in lower.iter().zip(&upper).enumerate() {
            if !l.is_finite() || !u.is_finite() || l > u {
                return Err(MooError::InvalidBound {
                    index,
                    lower: l,
                    upper: u,
                });
            }
            if !(u - l).is_finite() {
                return Err(MooError::BoundsTooWide {
                    index,
                    lower: l,
                    upper: u,
                });
            }
        }
        Ok(Self { lower, upper })
    }

    /// The same interval `[lower, upper]` for each of `n` variables.
    ///
    /// # Errors
    /// As [`Bounds::new`].
    pub fn uniform(n: usize, lower: f64, upper: f64) -> Result<Self> {
        Self::new(vec![lower; n], vec![upper; n])
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.lower.len()
    }

    /// Always false: a box has at least one variable.
    pub fn is_empty(&self) -> bool {
        self.lower.is_empty()
    }

    /// Lower corner.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper corner.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Whether `x` lies inside the box (bounds included).
    pub fn contains(&self, x: &[f64]) -> bool {
        x.len() == self.len()
            && x.iter()
                .zip(self.lower.iter().zip(&self.upper))
                .all(|(&v, (&l, &u))| v >= l && v <= u)
    }

    /// Clamps every coordinate of `x` into the box (the paper's Remark 3).
    #[inline]
    pub fn clamp(&self, x: &mut [f64]) {
        for (v, (&l, &u)) in x.iter_mut().zip(self.lower.iter().zip(&self.upper)) {
            *v = v.clamp(l, u);
        }
    }
}

/// A constrained multi-objective minimisation problem.
///
/// Implementors fill caller-provided buffers, so that evaluation allocates nothing. The trait is
/// object safe; `Sync` lets batch evaluation run on several threads.
///
/// ```
/// use skyfront_moo::{Bounds, Problem, Result};
///
/// /// Minimise (x^2, (x - 2)^2) subject to x >= 0.5.
/// struct Schaffer { bounds: Bounds }
///
/// impl Problem for Schaffer {
///     fn bounds(&self) -> &Bounds { &self.bounds }
///     fn num_objectives(&self) -> usize { 2 }
///     fn num_inequality_constraints(&self) -> usize { 1 }
///     fn evaluate(&self, x: &[f64], objectives: &mut [f64], constraints: &mut [f64]) -> Result<()> {
///         objectives[0] = x[0] * x[0];
///         objectives[1] = (x[0] - 2.0).powi(2);
///         constraints[0] = 0.5 - x[0]; // g(x) <= 0
///         Ok(())
///     }
/// }
///
/// let p = Schaffer { bounds: Bounds::uniform(1, -10.0, 10.0)? };
/// let (mut f, mut g) = ([0.0; 2], [0.0; 1]);
/// p.evaluate(&[1.0], &mut f, &mut g)?;
/// assert_eq!(f, [1.0, 1.0]);
/// # Ok::<(), skyfront_moo::MooError>(())
/// ```
pub trait Problem: Sync {
    /// The box of the decision variables; its length is the number of variables.
    fn bounds(&self) -> &Bounds;

    /// Number of objectives (all minimised).
    fn num_objectives(&self) -> usize;

    /// Number of inequality constraints `g_i(x) <= 0`.
    fn num_inequality_constraints(&self) -> usize {
        0
    }

    /// Number of equality constraints `h_j(x) = 0`.
    fn num_equality_constraints(&self) -> usize {
        0
    }

    /// Tolerance `delta` within which an equality constraint counts as satisfied.
    fn equality_tolerance(&self) -> f64 {
        1e-4
    }

    /// A short name for reports.
    fn name(&self) -> &str {
        "problem"
    }

    /// Evaluates `x` into `objectives` (length [`Problem::num_objectives`]) and `constraints`
    /// (the inequality values then the equality values; length [`Problem::num_constraints`]).
    ///
    /// # Errors
    /// Whatever the problem reports; [`MooError::Evaluation`] for failures of its own.
    fn evaluate(&self, x: &[f64], objectives: &mut [f64], constraints: &mut [f64]) -> Result<()>;

    /// Evaluates a batch of decision vectors: `variables` holds `n` rows of
    /// [`Problem::num_variables`] values, and row `i`'s objectives and constraint values go to
    /// rows `i` of `objectives` and `constraints` (the layout of [`crate::Population`]).
    ///
    /// The default calls [`Problem::evaluate`] row after row, stopping at the first error.
    /// Override it when evaluating many rows at once is cheaper (shared setup, one pass over
    /// the whole batch). An override must give every row exactly the values `evaluate` gives
    /// it, bit for bit: the optimisers batch rows differently serially and on rayon
    /// ([`crate::evaluate_population`]), and their results must not depend on it. Which row's
    /// error an override reports does not matter: on an error the caller evaluates the rows
    /// one by one to report the lowest failing row's.
    ///
    /// # Errors
    /// [`MooError::DimensionMismatch`] when the buffers are not `n` rows of the problem's
    /// widths ([`check_batch`]); otherwise as [`Problem::evaluate`].
    fn evaluate_batch(
        &self,
        variables: &[f64],
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) -> Result<()> {
        let rows = check_batch(self, variables, objectives, constraints)?;
        let (nv, no, nc) = (
            self.num_variables(),
            self.num_objectives(),
            self.num_constraints(),
        );
        for i in 0..rows {
            self.evaluate(
                &variables[i * nv..(i + 1) * nv],
                &mut objectives[i * no..(i + 1) * no],
                &mut constraints[i * nc..(i + 1) * nc],
            )?;
        }
        Ok(())
    }

    /// Number of variables (the length of [`Problem::bounds`]).
    fn num_variables(&self) -> usize {
        self.bounds().len()
    }

    /// Total number of constraints, inequality then equality.
    fn num_constraints(&self) -> usize {
        self.num_inequality_constraints() + self.num_equality_constraints()
    }
}

/// Checks the buffers of [`Problem::evaluate_batch`]: `variables` is a whole number `n` of
/// rows of the problem's variables, `objectives` and `constraints` are `n` rows of its
/// objectives and constraints. Returns `n`.
///
/// # Errors
/// [`MooError::DimensionMismatch`] naming the buffer.
pub fn check_batch<P: Problem + ?Sized>(
    problem: &P,
    variables: &[f64],
    objectives: &[f64],
    constraints: &[f64],
) -> Result<usize> {
    let (nv, no, nc) = (
        problem.num_variables(),
        problem.num_objectives(),
        problem.num_constraints(),
    );
    if nv == 0 {
        return Err(MooError::NoVariables);
    }
    let rows = variables.len() / nv;
    for (what, expected, actual) in [
        ("batch decision vectors", rows * nv, variables.len()),
        ("batch objective buffer", rows * no, objectives.len()),
        ("batch constraint buffer", rows * nc, constraints.len()),
    ] {
        if expected != actual {
            return Err(MooError::DimensionMismatch {
                what,
                expected,
                actual,
            });
        }
    }
    Ok(rows)
}

/// Checks that a problem is usable by an optimiser: at least one variable and one objective,
/// and a finite, non-negative equality tolerance.
///
/// # Errors
/// [`MooError::NoVariables`], [`MooError::NoObjectives`] or [`MooError::InvalidParameter`].
pub fn validate_problem<P: Problem + ?Sized>(problem: &P) -> Result<()> {
    if problem.num_variables() == 0 {
        return Err(MooError::NoVariables);
    }
    if problem.num_objectives() == 0 {
        return Err(MooError::NoObjectives);
    }
    let delta = problem.equality_tolerance();
    if !delta.is_finite() || delta < 0.0 {
        return Err(MooError::InvalidParameter {
            name: "equality_tolerance",
            reason: format!("must be finite and >= 0, got {delta}"),
        });
    }
    Ok(())
}

/// The violation of constraint `index` with value `value`: `max(0, g)` for an inequality
/// (`index < num_inequality`), `max(0, |h| - delta)` for an equality.
#[inline]
pub fn constraint_violation(index: usize, value: f64, num_inequality: usize, delta: f64) -> f64 {
    if index < num_inequality {
        value.max(0.0)
    } else {
        (value.abs() - delta).max(0.0)
    }
}

/// The total constraint violation: the sum of [`constraint_violation`] over all constraints
/// (zero exactly when the point is feasible).
#[inline]
pub fn total_violation(constraints: &[f64], num_inequality: usize, delta: f64) -> f64 {
    constraints
        .iter()
        .enumerate()
        .map(|(i, &c)| constraint_violation(i, c, num_inequality, delta))
        .sum()
}

/// Evaluates `x` and checks the outputs: buffer lengths and finiteness of every value.
///
/// # Errors
/// [`MooError::DimensionMismatch`] for wrong buffer lengths, the problem's own error, or
/// [`MooError::NonFiniteEvaluation`] when it returns NaN or an infinity.
pub fn evaluate_checked<P: Problem + ?Sized>(
    problem: &P,
    x: &[f64],
    objectives: &mut [f64],
    constraints: &mut [f64],
) -> Result<()> {
    let check = |what, expected, actual| {
        if expected == actual {
            Ok(())
        } else {
            Err(MooError::DimensionMismatch {
                what,
                expected,
                actual,
            })
        }
    };
    check("decision vector", problem.num_variables(), x.len())?;
    check(
        "objective buffer",
        problem.num_objectives(),
        objectives.len(),
    )?;
    check(
        "constraint buffer",
        problem.num_constraints(),
        constraints.len(),
    )?;
    problem.evaluate(x, objectives, constraints)?;
    check_finite(x, objectives, constraints)
}

/// [`MooError::NonFiniteEvaluation`] for the first NaN or infinite objective, then constraint,
/// of the evaluation of `x`.
pub(crate) fn check_finite(x: &[f64], objectives: &[f64], constraints: &[f64]) -> Result<()> {
    if let Some((index, &value)) = objectives.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(MooError::NonFiniteEvaluation {
            what: "objective",
            index,
            value,
            x: x.to_vec(),
        });
    }
    if let Some((index, &value)) = constraints.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(MooError::NonFiniteEvaluation {
            what: "constraint",
            index,
            value,
            x: x.to_vec(),
        });
    }
    Ok(())
}

/// The dimensions and box of a problem, recorded by a run so that it cannot continue on (or
/// resume with) another problem.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ProblemShape {
    /// [`Problem::name`].
    pub name: String,
    /// Number of decision variables.
    pub variables: usize,
    /// Number of objectives.
    pub objectives: usize,
    /// Number of inequality constraints.
    pub inequality_constraints: usize,
    /// Number of equality constraints.
    pub equality_constraints: usize,
    /// The equality tolerance `delta`.
    pub equality_tolerance: f64,
    /// Lower corner of the box.
    pub lower: Vec<f64>,
    /// Upper corner of the box.
    pub upper: Vec<f64>,
}

impl ProblemShape {
    /// The shape of `problem`.
    pub fn of<P: Problem + ?Sized>(problem: &P) -> Self {
        Self {
            name: problem.name().to_owned(),
            variables: problem.num_variables(),
            objectives: problem.num_objectives(),
            inequality_constraints: problem.num_inequality_constraints(),
            equality_constraints: problem.num_equality_constraints(),
            equality_tolerance: problem.equality_tolerance(),
            lower: problem.bounds().lower().to_vec(),
            upper: problem.bounds().upper().to_vec(),
        }
    }

    /// How `other` differs from this shape (`None` when they are the same, bit for bit).
    pub fn difference(&self, other: &ProblemShape) -> Option<String> {
        let counts = |s: &ProblemShape| {
            (
                s.variables,
                s.objectives,
                s.inequality_constraints,
                s.equality_constraints,
            )
        };
        if counts(self) != counts(other) {
            let describe = |s: &ProblemShape| {
                format!(
                    "{} variables, {} objectives, {} inequality and {} equality constraints",
                    s.variables, s.objectives, s.inequality_constraints, s.equality_constraints
                )
            };
            return Some(format!(
                "the run is on a problem with {}, this problem has {}",
                describe(self),
                describe(other)
            ));
        }
        for (what, s) in [("the run", self), ("this problem", other)] {
            if s.lower.len() != s.variables || s.upper.len() != s.variables {
                return Some(format!(
                    "{what} has {} variables but bounds of {} and {} values",
                    s.variables,
                    s.lower.len(),
                    s.upper.len()
                ));
            }
        }
        if self.name != other.name {
            return Some(format!(
                "the run is on problem {:?}, this problem is {:?}",
                self.name, other.name
            ));
        }
        if self.equality_tolerance.to_bits() != other.equality_tolerance.to_bits() {
            return Some(format!(
                "the run has equality tolerance {}, this problem {}",
                self.equality_tolerance, other.equality_tolerance
            ));
        }
        let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        if let Some(i) = (0..self.variables).find(|&i| {
            !same(&self.lower[i..=i], &other.lower[i..=i])
                || !same(&self.upper[i..=i], &other.upper[i..=i])
        }) {
            return Some(format!(
                "variable {i} of the run has bounds [{}, {}], of this problem [{}, {}]",
                self.lower[i], self.upper[i], other.lower[i], other.upper[i]
            ));
        }
        None
    }

    /// Whether `problem` has exactly this shape ([`ProblemShape::difference`] would find
    /// nothing), read from the problem without building its shape: the runner checks the
    /// problem every generation, and the copies of its name and bounds were three allocations.
    fn is_shape_of<P: Problem + ?Sized>(&self, problem: &P) -> bool {
        let bounds = problem.bounds();
        let same = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        self.variables == problem.num_variables()
            && self.objectives == problem.num_objectives()
            && self.inequality_constraints == problem.num_inequality_constraints()
            && self.equality_constraints == problem.num_equality_constraints()
            && self.lower.len() == self.variables
            && self.upper.len() == self.variables
            && self.name == problem.name()
            && self.equality_tolerance.to_bits() == problem.equality_tolerance().to_bits()
            && same(&self.lower, bounds.lower())
            && same(&self.upper, bounds.upper())
    }

    /// Checks that `problem` has this shape.
    ///
    /// # Errors
    /// [`MooError::ProblemMismatch`] saying what differs.
    pub fn check<P: Problem + ?Sized>(&self, problem: &P) -> Result<()> {
        if self.is_shape_of(problem) {
            return Ok(());
        }
        match self.difference(&Self::of(problem)) {
            None => Ok(()),
            Some(reason) => Err(MooError::ProblemMismatch { reason }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_reject_lower_above_upper() {
        assert_eq!(
            Bounds::new(vec![0.0, 2.0], vec![1.0, 1.0]),
            Err(MooError::InvalidBound {
                index: 1,
                lower: 2.0,
                upper: 1.0
            })
        );
    }

    #[test]
    fn bounds_reject_a_width_past_the_largest_float() {
        assert_eq!(
            Bounds::new(vec![0.0, -1e308], vec![1.0, 1e308]),
            Err(MooError::BoundsTooWide {
                index: 1,
                lower: -1e308,
                upper: 1e308
            })
        );
        // The widest finite box is accepted.
        Bounds::new(vec![-f64::MAX / 2.0], vec![f64::MAX / 2.0]).unwrap();
        Bounds::new(vec![0.0], vec![f64::MAX]).unwrap();
    }

    #[test]
    fn bounds_reject_nan() {
        assert!(matches!(
            Bounds::new(vec![f64::NAN], vec![1.0]),
            Err(MooError::InvalidBound { index: 0, .. })
        ));
    }

    #[test]
    fn bounds_reject_length_mismatch_and_empty() {
        assert_eq!(
            Bounds::new(vec![0.0], vec![1.0, 2.0]),
            Err(MooError::BoundsLengthMismatch { lower: 1, upper: 2 })
        );
        assert_eq!(Bounds::new(vec![], vec![]), Err(MooError::NoVariables));
    }

    #[test]
    fn clamp_moves_points_onto_the_box() {
        let b = Bounds::new(vec![0.0, -1.0], vec![1.0, 1.0]).unwrap();
        let mut x = [2.0, -3.0];
        b.clamp(&mut x);
        assert_eq!(x, [1.0, -1.0]);
        assert!(b.contains(&x));
    }

    #[test]
    fn violation_counts_equality_beyond_tolerance_only() {
        // g = 0.5 violated by 0.5; g = -1 satisfied; h = 0.3 with delta 0.1 violated by 0.2.
        let v = total_violation(&[0.5, -1.0, -0.3], 2, 0.1);
        assert!((v - 0.7).abs() < 1e-15);
        assert_eq!(total_violation(&[-0.5, 0.05], 1, 0.1), 0.0);
    }

    struct Nan(Bounds);
    impl Problem for Nan {
        fn bounds(&self) -> &Bounds {
            &self.0
        }
        fn num_objectives(&self) -> usize {
            1
        }
        fn evaluate(&self, _: &[f64], f: &mut [f64], _: &mut [f64]) -> Result<()> {
            f[0] = f64::NAN;
            Ok(())
        }
    }

    #[test]
    fn nan_objective_is_reported() {
        let p = Nan(Bounds::uniform(1, 0.0, 1.0).unwrap());
        let mut f = [0.0];
        assert!(matches!(
            evaluate_checked(&p, &[0.5], &mut f, &mut []),
            Err(MooError::NonFiniteEvaluation {
                what: "objective",
                index: 0,
                ..
            })
        ));
    }

    /// A problem whose every part of the shape can be changed.
    struct Shaped {
        bounds: Bounds,
        name: &'static str,
        objectives: usize,
        tolerance: f64,
    }
    impl Problem for Shaped {
        fn bounds(&self) -> &Bounds {
            &self.bounds
        }
        fn num_objectives(&self) -> usize {
            self.objectives
        }
        fn equality_tolerance(&self) -> f64 {
            self.tolerance
        }
        fn name(&self) -> &str {
            self.name
        }
        fn evaluate(&self, _: &[f64], f: &mut [f64], _: &mut [f64]) -> Result<()> {
            f.fill(0.0);
            Ok(())
        }
    }

    /// `check`'s comparison without a built shape says "the same" exactly when `difference`
    /// finds nothing: the same problem passes, and each changed part (a bound's sign of zero
    /// included, which only the bits tell) is refused with `difference`'s reason.
    #[test]
    fn check_agrees_with_difference() {
        let base = || Shaped {
            bounds: Bounds::new(vec![0.0, -1.0], vec![1.0, 2.0]).unwrap(),
            name: "shaped",
            objectives: 2,
            tolerance: 1e-4,
        };
        let shape = ProblemShape::of(&base());
        assert!(shape.is_shape_of(&base()));
        assert_eq!(shape.check(&base()), Ok(()));
        let changed = [
            Shaped {
                bounds: Bounds::new(vec![-0.0, -1.0], vec![1.0, 2.0]).unwrap(),
                ..base()
            },
            Shaped {
                bounds: Bounds::new(vec![0.0, -1.0], vec![1.0, 2.5]).unwrap(),
                ..base()
            },
            Shaped {
                bounds: Bounds::new(vec![0.0], vec![1.0]).unwrap(),
                ..base()
            },
            Shaped {
                name: "other",
                ..base()
            },
            Shaped {
                objectives: 3,
                ..base()
            },
            Shaped {
                tolerance: 1e-3,
                ..base()
            },
        ];
        for problem in &changed {
            assert!(!shape.is_shape_of(problem));
            let reason = shape.difference(&ProblemShape::of(problem)).unwrap();
            assert_eq!(
                shape.check(problem),
                Err(MooError::ProblemMismatch { reason })
            );
        }
    }

    #[test]
    fn wrong_buffer_length_is_reported() {
        let p = Nan(Bounds::uniform(1, 0.0, 1.0).unwrap());
        let mut f = [0.0; 2];
        assert_eq!(
            evaluate_checked(&p, &[0.5], &mut f, &mut []),
            Err(MooError::DimensionMismatch {
                what: "objective buffer",
                expected: 1,
                actual: 2
            })
        );
    }
}
