//! Criterion benches of skyfront-trajectory: one evaluation of a trajectory (all six
//! objectives and the six aggregated constraints) on the paper scenario's 500 x 500 grid,
//! for N = 15, 30, 60 nodes and for 6, 12, 24 threats, the full per-constraint report, and a
//! whole paper-size BB-CMOPSO solve (swarm 500, reserve sets 500, 200 iterations, serial
//! evaluation) seeded with the feasible initialiser.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::bbcmopso::{BbCmopso, BbCmopsoParams};
use skyfront_moo::{Evaluation, Problem, Termination, run};
use skyfront_trajectory::init::{InitialiserParams, initial_population};
use skyfront_trajectory::{Scenario, TrajectoryProblem};

/// The paper scenario with `nodes` nodes and the threat list repeated `copies` times (shifted
/// so that the copies are distinct threats).
fn problem(nodes: usize, copies: usize) -> TrajectoryProblem {
    let mut scenario = Scenario::paper();
    scenario.nodes = nodes;
    let paper = scenario.threats.clone();
    for copy in 1..copies {
        let shift = 3.0 * copy as f64;
        for mut t in paper.thunderstorms.clone() {
            t.centre.x += shift;
            scenario.threats.thunderstorms.push(t);
        }
        for mut t in paper.clouds.clone() {
            t.centre.x += shift;
            scenario.threats.clouds.push(t);
        }
        for mut t in paper.radars.clone() {
            t.centre.x += shift;
            scenario.threats.radars.push(t);
        }
    }
    TrajectoryProblem::new(scenario).unwrap()
}

/// The paper scenario with `count` threats spread over the space by a fixed seed, a third of
/// each kind, radii and sides near the paper's (Table 3): the scenario of issue 15's build
/// times (500 to 4,000 threats).
fn many_threats(count: usize) -> Scenario {
    use rand::Rng;
    use skyfront_uncertain::{Linear, Normal};
    let mut scenario = Scenario::paper();
    let storm = scenario.threats.thunderstorms[0].clone();
    let cloud = scenario.threats.clouds[0].clone();
    let radar = scenario.threats.radars[0].clone();
    scenario.threats.thunderstorms.clear();
    scenario.threats.clouds.clear();
    scenario.threats.radars.clear();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(15);
    for j in 0..count {
        let (x, y) = (rng.random_range(5.0..95.0), rng.random_range(5.0..95.0));
        let e = rng.random_range(3.0..8.0);
        let sigma = rng.random_range(0.8..2.5);
        match j % 3 {
            0 => {
                let mut t = storm.clone();
                t.name = format!("storm {j}");
                t.centre = nalgebra::Point2::new(x, y);
                t.radius = Normal::new(e, sigma).unwrap().into();
                scenario.threats.thunderstorms.push(t);
            }
            1 => {
                let mut t = cloud.clone();
                t.name = format!("cloud {j}");
                t.centre = nalgebra::Point3::new(x, y, rng.random_range(4.0..7.0));
                t.side = Linear::new(e, e + 2.0 * sigma).unwrap().into();
                scenario.threats.clouds.push(t);
            }
            _ => {
                let mut t = radar.clone();
                t.name = format!("radar {j}");
                t.centre = nalgebra::Point3::new(x, y, rng.random_range(5.0..9.0));
                t.radius = Normal::new(e, sigma).unwrap().into();
                scenario.threats.radars.push(t);
            }
        }
    }
    scenario
}

/// The problem build (validation, terrain, Gram matrices) with 1,000 threats.
fn build(c: &mut Criterion) {
    let mut group = c.benchmark_group("build");
    group.sample_size(10);
    let scenario = many_threats(1000);
    group.bench_function("threats1000", |b| {
        b.iter(|| black_box(TrajectoryProblem::new(scenario.clone()).unwrap()))
    });
    group.finish();
}

fn positions(problem: &TrajectoryProblem) -> Vec<Vec<f64>> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    initial_population(problem, 32, &InitialiserParams::default(), &mut rng)
        .unwrap()
        .positions
}

fn evaluate(c: &mut Criterion) {
    let mut group = c.benchmark_group("evaluate");
    for (nodes, copies) in [(15, 1), (30, 1), (60, 1), (15, 2), (15, 4)] {
        let problem = problem(nodes, copies);
        let xs = positions(&problem);
        let mut f = vec![0.0; problem.num_objectives()];
        let mut g = vec![0.0; problem.num_constraints()];
        let label = format!("n{nodes}_threats{}", 6 * copies);
        group.bench_function(BenchmarkId::from_parameter(label), |b| {
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) % xs.len();
                problem.evaluate(black_box(&xs[i]), &mut f, &mut g).unwrap();
                black_box((&f, &g));
            });
        });
    }
    group.finish();
}

fn report(c: &mut Criterion) {
    let problem = problem(15, 1);
    let xs = positions(&problem);
    c.bench_function("evaluate_decision_report_n15", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % xs.len();
            black_box(problem.evaluate_decision(black_box(&xs[i])).unwrap());
        });
    });
}

/// The paper-size solve of issue 6: BB-CMOPSO with M = 500 particles and reserve sets of 500,
/// 200 iterations after the initial swarm (201 generations, the initial swarm being the first),
/// serial evaluation on one thread. The initial swarm is the feasible initialiser's (built once,
/// outside the timing, and timed on its own in `initial_population_500`).
fn paper_solve(c: &mut Criterion) {
    let problem = problem(15, 1);
    let params = BbCmopsoParams {
        swarm_size: 500,
        feasible_capacity: 500,
        infeasible_capacity: 500,
        evaluation: Evaluation::Serial,
        ..BbCmopsoParams::default()
    };
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
    let initial = initial_population(&problem, 500, &InitialiserParams::default(), &mut rng)
        .unwrap()
        .positions;
    let mut group = c.benchmark_group("paper_solve");
    group.sample_size(10);
    group.bench_function("initial_population_500", |b| {
        b.iter(|| {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
            black_box(
                initial_population(&problem, 500, &InitialiserParams::default(), &mut rng).unwrap(),
            )
        });
    });
    group.bench_function("bbcmopso_m500_t200_serial", |b| {
        b.iter(|| {
            let mut optimizer = BbCmopso::new(params).unwrap();
            optimizer.initial_positions = initial.clone();
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
            black_box(
                run(
                    &mut optimizer,
                    &problem,
                    &mut rng,
                    &Termination::Generations(201),
                )
                .unwrap(),
            )
        });
    });
    group.finish();
}

criterion_group!(benches, evaluate, report, build, paper_solve);
criterion_main!(benches);
