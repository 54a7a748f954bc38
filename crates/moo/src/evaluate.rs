//! Batch evaluation of a [`Population`]: serial, or parallel on rayon's thread pool.
//!
//! Evaluation is pure (it reads a decision vector and writes that row's objectives, constraint
//! values and violation), and every random draw of the algorithms happens on the driving
//! thread, so a parallel run gives bit-identical results to a serial one at any thread count.
//! When several rows fail, the error of the lowest row is reported in both modes.

use crate::error::{MooError, Result};
use crate::population::Population;
use crate::problem::{Problem, evaluate_checked, total_violation};

/// How a batch of solutions is evaluated.
///
/// Cheap analytic problems (the test problems of [`crate::problems`]) are fastest serially: a
/// population of a hundred evaluates in microseconds, less than the cost of waking threads.
/// Choose [`Evaluation::Parallel`] for expensive problems.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Evaluation {
    /// One row after the other on the calling thread.
    #[default]
    Serial,
    /// Rows spread over rayon's global thread pool (feature `parallel`; without it this falls
    /// back to serial evaluation, with the same results).
    Parallel,
}

/// Evaluates rows `start..population.len()` of `population` with `problem`: fills their
/// objectives, constraint values and total violations from their decision vectors.
///
/// # Errors
/// [`MooError::DimensionMismatch`] when the population's shape differs from the problem's, the
/// problem's own error, or [`MooError::NonFiniteEvaluation`] for a NaN or infinite output (the
/// lowest failing row's error in both modes).
pub fn evaluate_population<P: Problem + ?Sized>(
    problem: &P,
    population: &mut Population,
    start: usize,
    mode: Evaluation,
) -> Result<()> {
    check_shape(problem, population)?;
    if start >= population.len() {
        return Ok(());
    }
    let num_inequality = problem.num_inequality_constraints();
    let delta = problem.equality_tolerance();
    let (variables, objectives, constraints, violations, (nv, no, nc)) = population.rows_mut(start);
    let evaluate_row =
        |x: &[f64], f: &mut [f64], g: &mut [f64], violation: &mut f64| -> Result<()> {
            evaluate_checked(problem, x, f, g)?;
            *violation = total_violation(g, num_inequality, delta);
            Ok(())
        };
    match mode {
        #[cfg(feature = "parallel")]
        Evaluation::Parallel => {
            use rayon::prelude::*;
            let first_error = if nc == 0 {
                variables
                    .par_chunks(nv)
                    .zip(objectives.par_chunks_mut(no))
                    .zip(violations.par_iter_mut())
                    .enumerate()
                    .filter_map(|(i, ((x, f), v))| {
                        evaluate_row(x, f, &mut [], v).err().map(|e| (i, e))
                    })
                    .min_by_key(|(i, _)| *i)
            } else {
                variables
                    .par_chunks(nv)
                    .zip(objectives.par_chunks_mut(no))
                    .zip(constraints.par_chunks_mut(nc))
                    .zip(violations.par_iter_mut())
                    .enumerate()
                    .filter_map(|(i, (((x, f), g), v))| {
                        evaluate_row(x, f, g, v).err().map(|e| (i, e))
                    })
                    .min_by_key(|(i, _)| *i)
            };
            match first_error {
                Some((_, error)) => Err(error),
                None => Ok(()),
            }
        }
        _ => {
            for (i, violation) in violations.iter_mut().enumerate() {
                evaluate_row(
                    &variables[i * nv..(i + 1) * nv],
                    &mut objectives[i * no..(i + 1) * no],
                    &mut constraints[i * nc..(i + 1) * nc],
                    violation,
                )?;
            }
            Ok(())
        }
    }
}

fn check_shape<P: Problem + ?Sized>(problem: &P, population: &Population) -> Result<()> {
    for (what, expected, actual) in [
        (
            "population variables per row",
            problem.num_variables(),
            population.num_variables(),
        ),
        (
            "population objectives per row",
            problem.num_objectives(),
            population.num_objectives(),
        ),
        (
            "population constraints per row",
            problem.num_constraints(),
            population.num_constraints(),
        ),
    ] {
        if expected != actual {
            return Err(MooError::DimensionMismatch {
                what,
                expected,
                actual,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::Bounds;

    /// f = (x0 + x1, x0 * x1), g = x0 - 0.5 <= 0, h = x1 - 0.25 = 0 (delta 0.1); NaN when x0 < 0.
    struct Toy(Bounds);
    impl Problem for Toy {
        fn bounds(&self) -> &Bounds {
            &self.0
        }
        fn num_objectives(&self) -> usize {
            2
        }
        fn num_inequality_constraints(&self) -> usize {
            1
        }
        fn num_equality_constraints(&self) -> usize {
            1
        }
        fn equality_tolerance(&self) -> f64 {
            0.1
        }
        fn evaluate(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) -> Result<()> {
            f[0] = x[0] + x[1];
            f[1] = if x[0] < 0.0 { f64::NAN } else { x[0] * x[1] };
            g[0] = x[0] - 0.5;
            g[1] = x[1] - 0.25;
            Ok(())
        }
    }

    fn toy() -> Toy {
        Toy(Bounds::uniform(2, -1.0, 1.0).unwrap())
    }

    fn filled(xs: &[[f64; 2]]) -> Population {
        let mut p = Population::new(2, 2, 2);
        p.resize(xs.len());
        for (i, x) in xs.iter().enumerate() {
            p.variables_mut(i).copy_from_slice(x);
        }
        p
    }

    #[test]
    fn fills_objectives_constraints_and_violation() {
        let mut p = filled(&[[0.25, 0.25], [1.0, 1.0]]);
        evaluate_population(&toy(), &mut p, 0, Evaluation::Serial).unwrap();
        assert_eq!(p.objectives(0), &[0.5, 0.0625]);
        assert_eq!(p.violation(0), 0.0);
        // g = 0.5 violated by 0.5; |h| = 0.75 exceeds delta 0.1 by 0.65.
        assert!((p.violation(1) - 1.15).abs() < 1e-12);
    }

    #[test]
    fn start_skips_rows_already_evaluated() {
        let mut p = filled(&[[0.25, 0.25], [1.0, 1.0]]);
        evaluate_population(&toy(), &mut p, 1, Evaluation::Serial).unwrap();
        assert_eq!(p.objectives(0), &[0.0, 0.0]);
        assert_eq!(p.objectives(1), &[2.0, 1.0]);
    }

    #[test]
    fn nan_is_reported_at_the_lowest_row_in_both_modes() {
        for mode in [Evaluation::Serial, Evaluation::Parallel] {
            let mut p = filled(&[[0.1, 0.1], [-0.5, 0.2], [-0.7, 0.3]]);
            let error = evaluate_population(&toy(), &mut p, 0, mode).unwrap_err();
            assert!(matches!(
                error,
                MooError::NonFiniteEvaluation {
                    what: "objective",
                    index: 1,
                    ..
                }
            ));
        }
    }

    #[test]
    fn parallel_equals_serial_bit_for_bit() {
        let xs: Vec<[f64; 2]> = (0..257)
            .map(|i| [(i as f64 * 0.37).sin().abs(), (i as f64 * 0.11).cos()])
            .collect();
        let mut serial = filled(&xs);
        let mut parallel = filled(&xs);
        evaluate_population(&toy(), &mut serial, 0, Evaluation::Serial).unwrap();
        evaluate_population(&toy(), &mut parallel, 0, Evaluation::Parallel).unwrap();
        assert_eq!(serial, parallel);
    }

    #[test]
    fn shape_mismatch_is_reported() {
        let mut p = Population::new(3, 2, 2);
        p.resize(1);
        assert!(matches!(
            evaluate_population(&toy(), &mut p, 0, Evaluation::Serial),
            Err(MooError::DimensionMismatch {
                expected: 2,
                actual: 3,
                ..
            })
        ));
    }
}
