//! Seeded NSGA-II runs reach the analytic reference fronts of the test suite.
//!
//! Each bound is stated against the dense exact front (`reference_front(5000)`) for seed 1,
//! population 100 and 25,000 evaluations, with a margin over the 30-seed figures of
//! `docs/benchmarks.md` (BNH mean 0.56; OSY median 2.6 with a long tail).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::indicators::inverted_generational_distance;
use skyfront_moo::problems::{self, TestProblem};
use skyfront_moo::{Nsga2, Nsga2Params, RunStatus, Termination, run};

fn igd_after_run(name: &str, seed: u64) -> f64 {
    let problem = problems::by_name(name).unwrap();
    let problem: &dyn TestProblem = &*problem;
    let mut optimizer = Nsga2::new(Nsga2Params::default()).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let result = run(
        &mut optimizer,
        problem,
        &mut rng,
        &Termination::Evaluations(25_000),
    )
    .unwrap();
    assert_eq!(result.status, RunStatus::Feasible);
    assert_eq!(result.evaluations, 25_000);
    let front: Vec<&[f64]> = result.front.iter().map(|s| s.objectives).collect();
    let reference = problem.reference_front(5_000).unwrap();
    let igd = inverted_generational_distance(&front, &reference).unwrap();
    println!("{name} seed {seed}: IGD {igd}");
    igd
}

#[test]
fn bnh_reaches_its_front() {
    // A perfectly even 100-point front gives about 0.4 here; pymoo's mean is 0.5-0.6.
    assert!(igd_after_run("bnh", 1) < 0.7);
}

#[test]
fn osy_reaches_its_front() {
    // OSY's front has several segments and single runs of NSGA-II (ours and pymoo's) now and
    // then miss some of them (IGD 5 to 55), so the bound is on the median of five seeds
    // (1.3-3.3 when all segments are found).
    let mut values: Vec<f64> = (1..=5).map(|seed| igd_after_run("osy", seed)).collect();
    values.sort_by(f64::total_cmp);
    assert!(values[2] < 4.0, "median IGD {}", values[2]);
}

#[test]
fn zdt1_reaches_its_front() {
    assert!(igd_after_run("zdt1", 1) < 0.02);
}
