//! Tests of the optimiser as a whole, on problems defined here (so that they do not depend on
//! the test-problem module).

use super::*;
use crate::dominance::pareto_dominates;
use crate::problem::Bounds;
use crate::runner::{Termination, run};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// BNH (Binh and Korn) in the paper's box [-15, 30]^2 (Section 5.3.1).
struct Bnh {
    bounds: Bounds,
}

impl Bnh {
    fn paper() -> Self {
        Self {
            bounds: Bounds::uniform(2, -15.0, 30.0).unwrap(),
        }
    }
}

impl Problem for Bnh {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn num_inequality_constraints(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) -> Result<()> {
        f[0] = 4.0 * x[0] * x[0] + 4.0 * x[1] * x[1];
        f[1] = (x[0] - 5.0).powi(2) + (x[1] - 5.0).powi(2);
        g[0] = (x[0] - 5.0).powi(2) + x[1] * x[1] - 25.0;
        g[1] = 7.7 - (x[0] - 8.0).powi(2) - (x[1] + 3.0).powi(2);
        Ok(())
    }
}

/// Distance from an objective vector of BNH to its true front `x1 = x2 = s in [0, 5]`, i.e.
/// `(8 s^2, 2 (s - 5)^2)`, by dense sampling.
fn distance_to_bnh_front(f: &[f64]) -> f64 {
    (0..=20_000)
        .map(|k| {
            let s = 5.0 * k as f64 / 20_000.0;
            let (a, b) = (8.0 * s * s, 2.0 * (s - 5.0).powi(2));
            ((f[0] - a).powi(2) + (f[1] - b).powi(2)).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

fn small_params() -> BbCmopsoParams {
    BbCmopsoParams {
        swarm_size: 40,
        feasible_capacity: 40,
        infeasible_capacity: 40,
        ..BbCmopsoParams::default()
    }
}

fn run_bnh(params: BbCmopsoParams, seed: u64, evaluations: usize) -> crate::RunResult {
    let mut optimizer = BbCmopso::new(params).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    run(
        &mut optimizer,
        &Bnh::paper(),
        &mut rng,
        &Termination::Evaluations(evaluations),
    )
    .unwrap()
}

#[test]
fn step_before_init_is_an_error() {
    let mut optimizer = BbCmopso::new(BbCmopsoParams::default()).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let result = Optimizer::<Bnh, _>::step(
        &mut optimizer,
        &Bnh::paper(),
        &mut rng,
        &Budget::evaluations(100),
    );
    assert_eq!(
        result,
        Err(MooError::NotInitialized {
            algorithm: "bb-cmopso"
        })
    );
    assert_eq!(
        Optimizer::<Bnh, Xoshiro256PlusPlus>::evaluations(&optimizer),
        0
    );
}

#[test]
fn invalid_parameters_are_rejected_at_construction() {
    assert!(matches!(
        BbCmopso::new(BbCmopsoParams {
            swarm_size: 0,
            ..BbCmopsoParams::default()
        }),
        Err(MooError::InvalidParameter {
            name: "swarm_size",
            ..
        })
    ));
}

#[test]
fn wall_time_only_run_needs_a_fixed_horizon() {
    let mut optimizer = BbCmopso::new(small_params()).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let termination = Termination::WallTime(std::time::Duration::from_millis(50));
    assert!(matches!(
        run(&mut optimizer, &Bnh::paper(), &mut rng, &termination),
        Err(MooError::InvalidParameter {
            name: "horizon",
            ..
        })
    ));
    let mut fixed = BbCmopso::new(BbCmopsoParams {
        horizon: IterationHorizon::Iterations(10),
        ..small_params()
    })
    .unwrap();
    let result = run(&mut fixed, &Bnh::paper(), &mut rng, &termination).unwrap();
    assert!(result.evaluations >= 40);
}

#[test]
fn evaluations_are_counted_exactly_with_a_partial_last_iteration() {
    let result = run_bnh(small_params(), 3, 1_030);
    assert_eq!(result.evaluations, 1_030);
    let result = run_bnh(small_params(), 3, 1_000);
    assert_eq!(result.evaluations, 1_000);
    // 1000 = 40 + 24 iterations of 40.
    assert_eq!(result.generations, 25);
}

#[test]
fn schedule_reaches_the_horizon() {
    let params = small_params();
    let mut optimizer = BbCmopso::new(params).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    run(
        &mut optimizer,
        &Bnh::paper(),
        &mut rng,
        &Termination::Evaluations(2_000),
    )
    .unwrap();
    // T_max = floor((2000 - 40) / 40) = 49 iterations, all done.
    assert_eq!(optimizer.schedule(), Some((49, 49)));
}

#[test]
fn reserve_sets_keep_their_invariants() {
    let params = small_params();
    let mut optimizer = BbCmopso::new(params).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    let problem = Bnh::paper();
    let budget = Budget::evaluations(usize::MAX);
    let budget = Budget {
        run_evaluations: Some(4_000),
        ..budget
    };
    optimizer.init(&problem, &mut rng, &budget).unwrap();
    for _ in 0..30 {
        Optimizer::<Bnh, _>::step(&mut optimizer, &problem, &mut rng, &budget).unwrap();
        let feasible = optimizer.feasible_reserve().unwrap();
        let infeasible = optimizer.infeasible_reserve().unwrap();
        assert!(feasible.len() <= params.feasible_capacity);
        assert!(infeasible.len() <= params.infeasible_capacity);
        assert!((0..feasible.len()).all(|i| feasible.is_feasible(i)));
        assert!((0..infeasible.len()).all(|i| !infeasible.is_feasible(i)));
        for a in 0..feasible.len() {
            for b in 0..feasible.len() {
                assert!(!pareto_dominates(
                    feasible.objectives(a),
                    feasible.objectives(b)
                ));
                if a != b {
                    assert_ne!(feasible.objectives(a), feasible.objectives(b), "a copy");
                }
            }
            assert!(problem.bounds().contains(feasible.variables(a)));
        }
        // No infeasible member is dominated by a feasible one (rules (a) and (b) both imply it).
        for i in 0..infeasible.len() {
            assert!(
                (0..feasible.len())
                    .all(|j| !pareto_dominates(feasible.objectives(j), infeasible.objectives(i)))
            );
        }
        let swarm = Optimizer::<Bnh, Xoshiro256PlusPlus>::population(&optimizer);
        assert!((0..swarm.len()).all(|i| problem.bounds().contains(swarm.variables(i))));
    }
}

#[test]
fn same_seed_same_bits_and_different_seed_differs() {
    let a = run_bnh(small_params(), 11, 2_000);
    let b = run_bnh(small_params(), 11, 2_000);
    assert_eq!(a.front, b.front);
    assert_eq!(a.population, b.population);
    let c = run_bnh(small_params(), 12, 2_000);
    assert_ne!(a.front, c.front);
}

#[cfg(feature = "parallel")]
#[test]
fn parallel_evaluation_is_bit_identical_at_any_thread_count() {
    let serial = run_bnh(small_params(), 21, 3_000);
    let parallel_params = BbCmopsoParams {
        evaluation: EvaluationMode::Parallel,
        ..small_params()
    };
    for threads in [1, 3, 8] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let parallel = pool.install(|| run_bnh(parallel_params, 21, 3_000));
        assert_eq!(parallel.front, serial.front, "{threads} threads");
        assert_eq!(parallel.population, serial.population, "{threads} threads");
    }
}

/// Six objectives, a swarm of five evaluation chunks and reserve sets of more than 128 members: `step`'s moves overlapped with their evaluation on the pool (and the reserve sets
/// prepared side by side) give the serial run's bits at any thread count, and so does ask/tell
/// with the batch evaluated by the caller.
#[cfg(feature = "parallel")]
#[test]
fn overlapped_moves_and_evaluations_are_the_serial_run() {
    // The normalised angle frame depends on the sets: a leader set prepared beside the
    // infeasible update for stale sets would show there.
    for angle_space in [AngleSpace::Raw, AngleSpace::Normalised] {
        overlapped_run_is_the_serial_run(angle_space);
    }
}

#[cfg(feature = "parallel")]
fn overlapped_run_is_the_serial_run(angle_space: AngleSpace) {
    use crate::problems::{Dtlz, DtlzKind};
    let problem = Dtlz::new(DtlzKind::Dtlz2, 6, 5).unwrap();
    let params = BbCmopsoParams {
        swarm_size: 150,
        feasible_capacity: 150,
        infeasible_capacity: 150,
        angle_space,
        ..BbCmopsoParams::default()
    };
    let solve = |params: BbCmopsoParams| {
        let mut optimizer = BbCmopso::new(params).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
        let result = run(
            &mut optimizer,
            &problem,
            &mut rng,
            &Termination::Evaluations(1_500),
        )
        .unwrap();
        (result.front, result.population, rng)
    };
    let serial = solve(params);
    assert!(serial.0.len() >= 128, "a small feasible set");
    let parallel = BbCmopsoParams {
        evaluation: EvaluationMode::Parallel,
        ..params
    };
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        assert_eq!(
            pool.install(|| solve(parallel)),
            serial,
            "{threads} threads"
        );
    }
    let mut asked = crate::Run::new(
        BbCmopso::new(parallel).unwrap(),
        Xoshiro256PlusPlus::seed_from_u64(5),
        Termination::Evaluations(1_500),
    )
    .unwrap();
    while let Some(batch) = asked.ask(&problem).unwrap() {
        let rows: Vec<Vec<f64>> = batch.iter().map(<[f64]>::to_vec).collect();
        let mut f = vec![0.0; rows.len() * 6];
        for (x, f) in rows.iter().zip(f.chunks_exact_mut(6)) {
            problem.evaluate(x, f, &mut []).unwrap();
        }
        asked.tell(&problem, &f, &[]).unwrap();
    }
    let result = asked.result(&problem).unwrap();
    assert_eq!((result.front, result.population), (serial.0, serial.1));
}

/// Six-objective DTLZ2 with one inequality constraint `0.5 - x0 - x1 <= 0` (about an eighth
/// of the box infeasible): infeasible reserve sets large enough for the pooled verdicts.
#[cfg(feature = "parallel")]
struct CappedDtlz(crate::problems::Dtlz);

#[cfg(feature = "parallel")]
impl Problem for CappedDtlz {
    fn bounds(&self) -> &Bounds {
        self.0.bounds()
    }
    fn num_objectives(&self) -> usize {
        self.0.num_objectives()
    }
    fn num_inequality_constraints(&self) -> usize {
        1
    }
    fn evaluate(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) -> Result<()> {
        self.0.evaluate(x, f, &mut [])?;
        g[0] = 0.5 - x[0] - x[1];
        Ok(())
    }
}

/// The infeasible reserve update's verdicts computed on the pool (six objectives, unions above
/// `VERDICT_ROWS`; the sparse-area test prepared beside the dominance index) and its
/// truncation's objective orders found there give the serial run's reserve sets, front and
/// swarm at any thread count.
#[cfg(feature = "parallel")]
#[test]
fn pooled_infeasible_verdicts_are_the_serial_run() {
    use crate::problems::{Dtlz, DtlzKind};
    let problem = CappedDtlz(Dtlz::new(DtlzKind::Dtlz2, 6, 5).unwrap());
    let params = BbCmopsoParams {
        swarm_size: 150,
        feasible_capacity: 150,
        infeasible_capacity: 100,
        ..BbCmopsoParams::default()
    };
    let solve = |params: BbCmopsoParams| {
        let mut optimizer = BbCmopso::new(params).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
        let result = run(
            &mut optimizer,
            &problem,
            &mut rng,
            &Termination::Evaluations(1_500),
        )
        .unwrap();
        let infeasible = optimizer.infeasible_reserve().unwrap().clone();
        (result.front, result.population, infeasible, rng)
    };
    let serial = solve(params);
    // At its capacity, the set was truncated (its objective orders found on the pool too).
    assert_eq!(serial.2.len(), 100, "the infeasible set is never truncated");
    let parallel = BbCmopsoParams {
        evaluation: EvaluationMode::Parallel,
        ..params
    };
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        assert_eq!(
            pool.install(|| solve(parallel)),
            serial,
            "{threads} threads"
        );
    }
}

#[test]
fn normalised_angles_and_kept_copies_also_run() {
    for params in [
        BbCmopsoParams {
            angle_space: AngleSpace::Normalised,
            ..small_params()
        },
        BbCmopsoParams {
            duplicates: DuplicateObjectives::Keep,
            ..small_params()
        },
    ] {
        let result = run_bnh(params, 4, 2_000);
        assert_eq!(result.status, crate::RunStatus::Feasible);
        assert!(!result.front.is_empty());
    }
}

/// The paper's setting (swarm 100, 25,000 evaluations) on BNH in the paper's box reaches the
/// true front. Measured over 30 seeds (docs/benchmarks.md) the bulk of the front lies within
/// about 0.02 of the true front in objective space, with a few points up to about 1 away (and,
/// in some runs, one in the tail beyond the end point (200, 0), which only a point closer to
/// that end dominates). So: the median distance below 0.05, 90 % of the points within 0.5, and
/// the front spanning most of f1 in [0, 200].
#[test]
fn reaches_the_bnh_front_at_the_papers_budget() {
    let result = run_bnh(BbCmopsoParams::default(), 2024, 25_000);
    assert_eq!(result.status, crate::RunStatus::Feasible);
    let k = result.front.len();
    assert_eq!(k, 100, "the feasible reserve set is full");
    let mut distances: Vec<f64> = result
        .front
        .iter()
        .map(|s| distance_to_bnh_front(s.objectives))
        .collect();
    distances.sort_by(f64::total_cmp);
    assert!(
        distances[k / 2] < 0.05,
        "median distance {}",
        distances[k / 2]
    );
    assert!(
        distances[k * 9 / 10] < 0.5,
        "90th percentile {}",
        distances[k * 9 / 10]
    );
    let f1_max = result
        .front
        .iter()
        .map(|s| s.objectives[0])
        .fold(0.0, f64::max);
    assert!(f1_max > 150.0, "f1 reaches {f1_max}");
}

#[test]
fn initial_positions_seed_the_swarm_and_are_checked() {
    let problem = Bnh::paper();
    let mut optimizer = BbCmopso::new(small_params()).unwrap();
    optimizer.initial_positions = vec![vec![1.0, 1.0], vec![2.0, 2.0]];
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let budget = Budget {
        run_evaluations: Some(1_000),
        ..Budget::evaluations(usize::MAX)
    };
    optimizer.init(&problem, &mut rng, &budget).unwrap();
    let swarm = Optimizer::<Bnh, Xoshiro256PlusPlus>::population(&optimizer);
    assert_eq!(swarm.variables(0), &[1.0, 1.0]);
    assert_eq!(swarm.variables(1), &[2.0, 2.0]);
    assert_eq!(swarm.len(), 40);
    optimizer.initial_positions = vec![vec![1.0]];
    assert!(matches!(
        optimizer.init(&problem, &mut rng, &budget),
        Err(MooError::DimensionMismatch { .. })
    ));
    optimizer.initial_positions = vec![vec![100.0, 0.0]];
    assert!(matches!(
        optimizer.init(&problem, &mut rng, &budget),
        Err(MooError::InvalidParameter {
            name: "initial_positions",
            ..
        })
    ));
}

/// Pins the output for one seed: any change to the order of random draws or to the
/// arithmetic shows up here (update the constants only for an intended change, and say so).
#[test]
fn value_stability_for_a_fixed_seed() {
    let result = run_bnh(small_params(), 7, 2_000);
    let sum_f1: f64 = result.front.iter().map(|s| s.objectives[0]).sum();
    let first = result.front.objectives(0).to_vec();
    assert_eq!(result.front.len(), 40);
    assert_eq!(first, [75.80187996396205, 7.3867625867605735]);
    assert_eq!(sum_f1.to_bits(), 4656697836348965835); // 2042.5024792107167
}

/// (Moved from feasible_start.rs: the feasible start as BB-CMOPSO uses it.)
#[test]
fn bb_cmopso_starts_feasible_and_counts_the_samples_in_its_budget() {
    let problem = crate::problems::by_name("bnh-paper").unwrap();
    let params = BbCmopsoParams {
        swarm_size: 40,
        initial_swarm: InitialSwarm::FEASIBLE,
        ..BbCmopsoParams::default()
    };
    let mut optimizer = BbCmopso::new(params).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
    let budget = Budget {
        max_evaluations: 10_000,
        run_evaluations: Some(10_000),
        run_generations: None,
    };
    Optimizer::<dyn crate::problems::TestProblem, _>::init(
        &mut optimizer,
        problem.as_ref(),
        &mut rng,
        &budget,
    )
    .unwrap();
    let swarm =
        Optimizer::<dyn crate::problems::TestProblem, Xoshiro256PlusPlus>::population(&optimizer);
    assert_eq!(swarm.feasible_count(), 40);
    let used =
        Optimizer::<dyn crate::problems::TestProblem, Xoshiro256PlusPlus>::evaluations(&optimizer);
    assert!(used > 400, "{used}");
    // T_max comes from what the sampling left: floor((10,000 - used) / 40).
    assert_eq!(optimizer.schedule(), Some((0, (10_000 - used) / 40)));
    // A whole run still spends exactly its budget.
    let mut optimizer = BbCmopso::new(params).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
    let result = crate::run(
        &mut optimizer,
        problem.as_ref(),
        &mut rng,
        &crate::Termination::Evaluations(10_000),
    )
    .unwrap();
    assert_eq!(result.evaluations, 10_000);
}

/// Whole runs with both kernels: every output bit for bit (the front, both reserve sets, the
/// personal bests, the swarm, the counters) and the random stream after the run.
mod kernels {
    use super::*;
    use crate::problems::{Bnh, BnhBox, Dtlz, DtlzKind, Osy};

    fn bits(p: &Population) -> Vec<Vec<u64>> {
        [
            p.all_variables(),
            p.all_objectives(),
            p.all_constraints(),
            p.violations(),
        ]
        .iter()
        .map(|v| v.iter().map(|x| x.to_bits()).collect())
        .collect()
    }

    /// Runs `problem` with both kernels from the same seed and compares everything; returns the
    /// size the feasible reserve set reached (so that a test can check an index was used).
    fn same_runs<P: Problem>(problem: &P, params: BbCmopsoParams, evaluations: usize) -> usize {
        let mut outputs = Vec::new();
        for kernels in [Kernels::Fast, Kernels::Reference] {
            let mut optimizer = BbCmopso::new(BbCmopsoParams { kernels, ..params }).unwrap();
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
            let result = run(
                &mut optimizer,
                problem,
                &mut rng,
                &Termination::Evaluations(evaluations),
            )
            .unwrap();
            let sets = [
                &result.front,
                optimizer.feasible_reserve().unwrap(),
                optimizer.infeasible_reserve().unwrap(),
                optimizer.personal_bests().unwrap(),
                Optimizer::<P, Xoshiro256PlusPlus>::population(&optimizer),
            ]
            .map(bits);
            outputs.push((sets, result.evaluations, rng));
        }
        assert!(outputs[0] == outputs[1], "the kernels differ");
        outputs[0].0[1][0].len() / problem.num_variables()
    }

    fn params(swarm_size: usize, reserve: usize) -> BbCmopsoParams {
        BbCmopsoParams {
            swarm_size,
            feasible_capacity: reserve,
            infeasible_capacity: reserve,
            ..BbCmopsoParams::default()
        }
    }

    /// BNH in the paper's box, reserves of 300: the two-objective merge, the binary-search
    /// verdicts and the column scan over a feasible set of 256 members or more (whole blocks
    /// of rising cosines among them).
    #[test]
    fn bnh_runs_are_the_same_with_both_kernels() {
        let bnh = Bnh::new(BnhBox::Paper).unwrap();
        let reached = same_runs(&bnh, params(100, 300), 100 * 71);
        assert!(reached >= 256, "feasible set of {reached}");
        // The normalised frame and kept copies too.
        let other = BbCmopsoParams {
            angle_space: AngleSpace::Normalised,
            duplicates: DuplicateObjectives::Keep,
            ..params(40, 60)
        };
        same_runs(&bnh, other, 40 * 16);
    }

    /// OSY (six constraints, many infeasible particles): the infeasible set's rules (a) and (b).
    #[test]
    fn osy_runs_are_the_same_with_both_kernels() {
        same_runs(&Osy::new().unwrap(), params(50, 80), 50 * 21);
    }

    /// DTLZ2 with three objectives, reserves of 150: the general feasible update, the tree of
    /// bounding boxes and the column scan of the leader search over more than 128 members.
    #[test]
    fn dtlz2_runs_are_the_same_with_both_kernels() {
        let dtlz2 = Dtlz::new(DtlzKind::Dtlz2, 3, 5).unwrap();
        let reached = same_runs(&dtlz2, params(100, 150), 100 * 51);
        assert!(reached >= 128, "feasible set of {reached}");
        // Six objectives (the plan's number), where the column scan has its other copy.
        let six = Dtlz::new(DtlzKind::Dtlz2, 6, 5).unwrap();
        let reached = same_runs(&six, params(100, 150), 100 * 4);
        assert!(reached >= 128, "feasible set of {reached}");
    }
}
