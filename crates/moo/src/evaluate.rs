//! Batch evaluation of a [`Population`]: serial, or parallel on rayon's thread pool.
//!
//! Evaluation is pure (it reads a decision vector and writes that row's objectives, constraint
//! values and violation), and every random draw of the algorithms happens on the driving
//! thread, so a parallel run gives bit-identical results to a serial one at any thread count.
//! When several rows fail, the error of the lowest row is reported in both modes.

use crate::error::{MooError, Result};
use crate::population::Population;
use crate::problem::{Problem, check_finite, evaluate_checked, total_violation};

/// How a batch of solutions is evaluated.
///
/// Cheap analytic problems (the test problems of [`crate::problems`]) are fastest serially: a
/// population of a hundred evaluates in microseconds, less than the cost of waking threads.
/// Choose [`EvaluationMode::Parallel`] for expensive problems.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[non_exhaustive]
pub enum EvaluationMode {
    /// One row after the other on the calling thread.
    #[default]
    #[cfg_attr(
        feature = "clap",
        value(help = "On the calling thread (fastest for cheap problems)")
    )]
    Serial,
    /// Rows spread over rayon's global thread pool (feature `parallel`; without it this falls
    /// back to serial evaluation, with the same results).
    #[cfg_attr(
        feature = "clap",
        value(help = "On rayon's thread pool (the same results at any thread count)")
    )]
    Parallel,
}

/// Rows per rayon task in [`EvaluationMode::Parallel`]: fixed, so that the batches a problem sees
/// do not depend on the number of threads (and [`Problem::evaluate_batch`] must give the same
/// bits however the rows are batched anyway).
pub const PARALLEL_CHUNK_ROWS: usize = 32;

/// Evaluates rows `start..population.len()` of `population` with `problem`: fills their
/// objectives, constraint values and total violations from their decision vectors, by
/// [`Problem::evaluate_batch`] over all the rows (serial) or over chunks of
/// [`PARALLEL_CHUNK_ROWS`] rows (parallel).
///
/// # Errors
/// [`MooError::DimensionMismatch`] when the population's shape differs from the problem's, the
/// problem's own error, or [`MooError::NonFiniteEvaluation`] for a NaN or infinite output (the
/// lowest failing row's error in both modes).
pub fn evaluate_population<P: Problem + ?Sized>(
    problem: &P,
    population: &mut Population,
    start: usize,
    mode: EvaluationMode,
) -> Result<()> {
    check_shape(problem, population)?;
    if start >= population.len() {
        return Ok(());
    }
    let (variables, objectives, constraints, violations, shape) = population.rows_mut(start);
    #[cfg(not(feature = "parallel"))]
    let _ = shape; // The row lengths only cut the parallel chunks.
    let rows = Rows {
        variables,
        objectives,
        constraints,
        violations,
    };
    match mode {
        #[cfg(feature = "parallel")]
        EvaluationMode::Parallel => {
            use rayon::prelude::*;
            let (nv, no, nc) = shape;
            let chunk = PARALLEL_CHUNK_ROWS;
            let run = |index: usize, rows: Rows<'_>| {
                evaluate_rows(problem, rows).map_err(|(row, error)| (index * chunk + row, error))
            };
            let first_error = if nc == 0 {
                rows.variables
                    .par_chunks(nv * chunk)
                    .zip(rows.objectives.par_chunks_mut(no * chunk))
                    .zip(rows.violations.par_chunks_mut(chunk))
                    .enumerate()
                    .filter_map(|(index, ((variables, objectives), violations))| {
                        run(
                            index,
                            Rows {
                                variables,
                                objectives,
                                constraints: &mut [],
                                violations,
                            },
                        )
                        .err()
                    })
                    .min_by_key(|(row, _)| *row)
            } else {
                rows.variables
                    .par_chunks(nv * chunk)
                    .zip(rows.objectives.par_chunks_mut(no * chunk))
                    .zip(rows.constraints.par_chunks_mut(nc * chunk))
                    .zip(rows.violations.par_chunks_mut(chunk))
                    .enumerate()
                    .filter_map(
                        |(index, (((variables, objectives), constraints), violations))| {
                            run(
                                index,
                                Rows {
                                    variables,
                                    objectives,
                                    constraints,
                                    violations,
                                },
                            )
                            .err()
                        },
                    )
                    .min_by_key(|(row, _)| *row)
            };
            match first_error {
                Some((_, error)) => Err(error),
                None => Ok(()),
            }
        }
        _ => evaluate_rows(problem, rows).map_err(|(_, error)| error),
    }
}

/// [`evaluate_population`] of every row of `population`, whose decision vectors `fill` writes
/// first: `fill(i, x)` writes row `i`'s decision vector, on the calling thread, in row order.
/// In [`EvaluationMode::Parallel`] each chunk of [`PARALLEL_CHUNK_ROWS`] rows goes to rayon's
/// pool as soon as it is filled, so that the evaluations overlap the filling of the later rows
/// (an optimiser's serial moves, whose random draws must stay in order); serially, every row is
/// filled and then evaluated. The batches the problem sees, the values and the error are
/// [`evaluate_population`]'s (the lowest failing row's error), and every row is filled even
/// when an evaluation fails.
///
/// # Errors
/// As [`evaluate_population`].
pub fn fill_and_evaluate<P, F>(
    problem: &P,
    population: &mut Population,
    mode: EvaluationMode,
    mut fill: F,
) -> Result<()>
where
    P: Problem + ?Sized,
    F: FnMut(usize, &mut [f64]),
{
    match mode {
        #[cfg(feature = "parallel")]
        EvaluationMode::Parallel if check_shape(problem, population).is_ok() => {
            fill_and_evaluate_parallel(problem, population, fill)
        }
        _ => {
            for i in 0..population.len() {
                fill(i, population.variables_mut(i));
            }
            evaluate_population(problem, population, 0, mode)
        }
    }
}

/// [`fill_and_evaluate`] in [`EvaluationMode::Parallel`], the shapes checked: the chunks of
/// [`evaluate_population`], each spawned on the pool once `fill` has written it.
#[cfg(feature = "parallel")]
fn fill_and_evaluate_parallel<P, F>(
    problem: &P,
    population: &mut Population,
    mut fill: F,
) -> Result<()>
where
    P: Problem + ?Sized,
    F: FnMut(usize, &mut [f64]),
{
    let len = population.len();
    let chunk = PARALLEL_CHUNK_ROWS;
    let (mut variables, mut objectives, mut constraints, mut violations, (nv, no, nc)) =
        population.all_rows_mut();
    // One slot per chunk for its lowest failing row, so that the error reported is the lowest
    // row's whatever order the chunks ran in.
    let mut failures: Vec<Option<(usize, MooError)>> =
        (0..len.div_ceil(chunk)).map(|_| None).collect();
    rayon::in_place_scope(|scope| {
        for (index, failure) in failures.iter_mut().enumerate() {
            let first = index * chunk;
            let rows = chunk.min(len - first);
            let (x, rest) = std::mem::take(&mut variables).split_at_mut(rows * nv);
            variables = rest;
            let (f, rest) = std::mem::take(&mut objectives).split_at_mut(rows * no);
            objectives = rest;
            let (g, rest) = std::mem::take(&mut constraints).split_at_mut(rows * nc);
            constraints = rest;
            let (v, rest) = std::mem::take(&mut violations).split_at_mut(rows);
            violations = rest;
            for k in 0..rows {
                fill(first + k, &mut x[k * nv..(k + 1) * nv]);
            }
            let x: &[f64] = x;
            scope.spawn(move |_| {
                let rows = Rows {
                    variables: x,
                    objectives: f,
                    constraints: g,
                    violations: v,
                };
                *failure = evaluate_rows(problem, rows)
                    .err()
                    .map(|(row, error)| (first + row, error));
            });
        }
    });
    match failures.into_iter().flatten().next() {
        Some((_, error)) => Err(error),
        None => Ok(()),
    }
}

/// Consecutive rows of a population: decision vectors in, outputs out.
struct Rows<'a> {
    variables: &'a [f64],
    objectives: &'a mut [f64],
    constraints: &'a mut [f64],
    violations: &'a mut [f64],
}

/// One [`Problem::evaluate_batch`] call over `rows`, then the finiteness checks and the total
/// violations. On an error, the lowest failing row and its error: when the batch itself fails,
/// the rows are evaluated again one by one (evaluation is pure) to find it.
fn evaluate_rows<P: Problem + ?Sized>(
    problem: &P,
    rows: Rows<'_>,
) -> std::result::Result<(), (usize, MooError)> {
    let Rows {
        variables,
        objectives,
        constraints,
        violations,
    } = rows;
    let (nv, no, nc) = (
        problem.num_variables(),
        problem.num_objectives(),
        problem.num_constraints(),
    );
    let num_inequality = problem.num_inequality_constraints();
    let delta = problem.equality_tolerance();
    let row = |i: usize| {
        (
            i * nv..(i + 1) * nv,
            i * no..(i + 1) * no,
            i * nc..(i + 1) * nc,
        )
    };
    if problem
        .evaluate_batch(variables, objectives, constraints)
        .is_err()
    {
        for i in 0..violations.len() {
            let (x, f, g) = row(i);
            evaluate_checked(
                problem,
                &variables[x],
                &mut objectives[f],
                &mut constraints[g],
            )
            .map_err(|error| (i, error))?;
        }
    }
    // One branch-free pass over the whole batch (it vectorises); only a batch with a NaN or an
    // infinity is checked row by row, for the lowest failing row's error.
    let finite = |values: &[f64]| values.iter().fold(true, |all, v| all & v.is_finite());
    if finite(objectives) && finite(constraints) {
        for (i, violation) in violations.iter_mut().enumerate() {
            *violation = total_violation(&constraints[row(i).2], num_inequality, delta);
        }
        return Ok(());
    }
    for (i, violation) in violations.iter_mut().enumerate() {
        let (x, f, g) = row(i);
        let (f, g) = (&objectives[f], &constraints[g]);
        check_finite(&variables[x], f, g).map_err(|error| (i, error))?;
        *violation = total_violation(g, num_inequality, delta);
    }
    Ok(())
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
        evaluate_population(&toy(), &mut p, 0, EvaluationMode::Serial).unwrap();
        assert_eq!(p.objectives(0), &[0.5, 0.0625]);
        assert_eq!(p.violation(0), 0.0);
        // g = 0.5 violated by 0.5; |h| = 0.75 exceeds delta 0.1 by 0.65.
        assert!((p.violation(1) - 1.15).abs() < 1e-12);
    }

    #[test]
    fn start_skips_rows_already_evaluated() {
        let mut p = filled(&[[0.25, 0.25], [1.0, 1.0]]);
        evaluate_population(&toy(), &mut p, 1, EvaluationMode::Serial).unwrap();
        assert_eq!(p.objectives(0), &[0.0, 0.0]);
        assert_eq!(p.objectives(1), &[2.0, 1.0]);
    }

    #[test]
    fn nan_is_reported_at_the_lowest_row_in_both_modes() {
        for mode in [EvaluationMode::Serial, EvaluationMode::Parallel] {
            let mut p = filled(&[[0.1, 0.1], [-0.5, 0.2], [-0.7, 0.3]]);
            let error = evaluate_population(&toy(), &mut p, 0, mode).unwrap_err();
            assert!(
                matches!(
                    &error,
                    MooError::NonFiniteEvaluation {
                        what: "objective",
                        index: 1,
                        x,
                        ..
                    } if x == &[-0.5, 0.2]
                ),
                "{error:?}"
            );
            // The message names the decision vector, so that the evaluation can be repeated.
            assert!(
                error.to_string().ends_with(" for x = [-0.5, 0.2]"),
                "{error}"
            );
        }
    }

    #[test]
    fn parallel_equals_serial_bit_for_bit() {
        let xs: Vec<[f64; 2]> = (0..257)
            .map(|i| [(i as f64 * 0.37).sin().abs(), (i as f64 * 0.11).cos()])
            .collect();
        let mut serial = filled(&xs);
        let mut parallel = filled(&xs);
        evaluate_population(&toy(), &mut serial, 0, EvaluationMode::Serial).unwrap();
        evaluate_population(&toy(), &mut parallel, 0, EvaluationMode::Parallel).unwrap();
        assert_eq!(serial, parallel);
    }

    /// The toy with its own batch method, which records the batch sizes it was given and
    /// fails a whole batch holding a row with `x0 > 0.9` (reporting the batch's last row, not
    /// the lowest).
    struct Batched {
        toy: Toy,
        batches: std::sync::Mutex<Vec<usize>>,
    }
    impl Problem for Batched {
        fn bounds(&self) -> &Bounds {
            self.toy.bounds()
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
            if x[0] > 0.9 {
                return Err(MooError::evaluation_message(format!("x0 = {}", x[0])));
            }
            self.toy.evaluate(x, f, g)
        }
        fn evaluate_batch(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) -> Result<()> {
            let rows = crate::problem::check_batch(self, x, f, g)?;
            self.batches.lock().unwrap().push(rows);
            if let Some(bad) = x.chunks(2).rev().find(|x| x[0] > 0.9) {
                return self.evaluate(bad, &mut [0.0; 2], &mut [0.0; 2]);
            }
            for ((x, f), g) in x.chunks(2).zip(f.chunks_mut(2)).zip(g.chunks_mut(2)) {
                self.toy.evaluate(x, f, g)?;
            }
            Ok(())
        }
    }

    fn batched() -> Batched {
        Batched {
            toy: toy(),
            batches: std::sync::Mutex::new(Vec::new()),
        }
    }

    fn many(rows: usize) -> Vec<[f64; 2]> {
        (0..rows)
            .map(|i| [(i as f64 * 0.37).sin().abs() * 0.8, (i as f64 * 0.11).cos()])
            .collect()
    }

    #[test]
    fn serial_evaluation_is_one_batch_and_parallel_fixed_chunks() {
        let problem = batched();
        let mut serial = filled(&many(100));
        evaluate_population(&problem, &mut serial, 10, EvaluationMode::Serial).unwrap();
        assert_eq!(*problem.batches.lock().unwrap(), vec![90]);
        let mut by_rows = filled(&many(100));
        evaluate_population(&toy(), &mut by_rows, 10, EvaluationMode::Serial).unwrap();
        assert_eq!(serial, by_rows);
        if cfg!(feature = "parallel") {
            let problem = batched();
            let mut parallel = filled(&many(100));
            evaluate_population(&problem, &mut parallel, 10, EvaluationMode::Parallel).unwrap();
            let mut sizes = problem.batches.lock().unwrap().clone();
            sizes.sort_unstable();
            assert_eq!(sizes, vec![26, 32, 32]);
            assert_eq!(parallel, by_rows);
        }
    }

    #[test]
    fn a_failed_batch_reports_the_lowest_failing_row_in_both_modes() {
        let mut xs = many(100);
        xs[40][0] = 0.95;
        xs[45][0] = 0.99;
        xs[90][0] = 0.97;
        for mode in [EvaluationMode::Serial, EvaluationMode::Parallel] {
            let mut p = filled(&xs);
            match evaluate_population(&batched(), &mut p, 0, mode) {
                Err(error @ MooError::Evaluation { .. }) => {
                    assert_eq!(error.to_string(), "evaluation failed: x0 = 0.95");
                }
                other => panic!("expected the row-40 error, got {other:?}"),
            }
        }
    }

    /// Filling the rows while the earlier chunks are evaluated gives the values, the batches
    /// and the lowest row's error of filling everything and then evaluating, in both modes
    /// (a chunk that fails and one that does not, a last chunk shorter than the others).
    #[test]
    fn fill_and_evaluate_is_fill_then_evaluate() {
        let xs = many(101);
        for mode in [EvaluationMode::Serial, EvaluationMode::Parallel] {
            let mut expected = filled(&xs);
            let plain = batched();
            evaluate_population(&plain, &mut expected, 0, mode).unwrap();
            let mut overlapped = filled(&vec![[0.0; 2]; 101]);
            let problem = batched();
            let mut order = Vec::new();
            fill_and_evaluate(&problem, &mut overlapped, mode, |i, x| {
                order.push(i);
                x.copy_from_slice(&xs[i]);
            })
            .unwrap();
            assert_eq!(overlapped, expected);
            assert_eq!(order, (0..101).collect::<Vec<_>>());
            let mut sizes = problem.batches.lock().unwrap().clone();
            let mut plain_sizes = plain.batches.lock().unwrap().clone();
            sizes.sort_unstable();
            plain_sizes.sort_unstable();
            assert_eq!(sizes, plain_sizes);

            let mut bad = xs.clone();
            bad[70][0] = 0.97;
            bad[40][0] = 0.95;
            let mut p = filled(&vec![[0.0; 2]; 101]);
            let mut filled_rows = 0;
            match fill_and_evaluate(&batched(), &mut p, mode, |i, x| {
                filled_rows += 1;
                x.copy_from_slice(&bad[i]);
            }) {
                Err(error @ MooError::Evaluation { .. }) => {
                    assert_eq!(error.to_string(), "evaluation failed: x0 = 0.95");
                }
                other => panic!("expected the row-40 error, got {other:?}"),
            }
            assert_eq!(filled_rows, 101);
        }
    }

    #[test]
    fn the_default_batch_checks_its_buffers() {
        let (mut f, mut g) = (vec![0.0; 4], vec![0.0; 4]);
        assert_eq!(
            toy().evaluate_batch(&[0.1, 0.2, 0.3], &mut f, &mut g),
            Err(MooError::DimensionMismatch {
                what: "batch decision vectors",
                expected: 2,
                actual: 3
            })
        );
        assert_eq!(
            toy().evaluate_batch(&[0.1, 0.2, 0.3, 0.4], &mut f[..3], &mut g),
            Err(MooError::DimensionMismatch {
                what: "batch objective buffer",
                expected: 4,
                actual: 3
            })
        );
        toy()
            .evaluate_batch(&[0.1, 0.2, 0.3, 0.4], &mut f, &mut g)
            .unwrap();
        assert_eq!(f, [0.30000000000000004, 0.020000000000000004, 0.7, 0.12]);
    }

    #[test]
    fn shape_mismatch_is_reported() {
        let mut p = Population::new(3, 2, 2);
        p.resize(1);
        assert!(matches!(
            evaluate_population(&toy(), &mut p, 0, EvaluationMode::Serial),
            Err(MooError::DimensionMismatch {
                expected: 2,
                actual: 3,
                ..
            })
        ));
    }
}
