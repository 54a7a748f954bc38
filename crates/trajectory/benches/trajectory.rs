//! Criterion benches of skyfront-trajectory: one evaluation of a trajectory (all six
//! objectives and the six aggregated constraints) on the paper scenario's 500 x 500 grid,
//! for N = 15, 30, 60 nodes and for 6, 12, 24 threats, the full per-constraint report, and a
//! whole paper-size BB-CMOPSO solve (swarm 500, reserve sets 500, 200 iterations, serial
//! evaluation) seeded with the feasible initialiser; and one evaluation and one batch with
//! 1,000 no-fly zones next to the same without zones (issue 23).
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::bbcmopso::{BbCmopso, BbCmopsoParams};
use skyfront_moo::{EvaluationMode, Problem, Termination, run};
use skyfront_trajectory::TrajectoryProblem;
use skyfront_trajectory::init::{InitialiserParams, initial_population};

mod common;
use common::{ScalarFloor, ZoneLayout, many_threats, planned_positions, positions, problem, zoned};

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

/// The library's evaluation next to its scalar floor, and one swarm batch of M = 500 (the
/// serial batch evaluation BB-CMOPSO runs once per iteration).
fn floor_and_batch(c: &mut Criterion) {
    use skyfront_moo::{Population, evaluate_population};
    let problem = problem(15, 1);
    let floor = ScalarFloor::new(&problem);
    let xs = positions(&problem);
    // The floor computes the library's numbers; its constraint slots (segment length, turning,
    // climb, altitude, total length, approach) are these library families.
    let families = [1usize, 2, 3, 4, 0, 5];
    for x in &xs {
        let mut f = vec![0.0; 6];
        let mut g = vec![0.0; 6];
        problem.evaluate(x, &mut f, &mut g).unwrap();
        let mut out = [0.0; 12];
        floor.evaluate(x, &mut out);
        for (i, (a, b)) in f.iter().zip(&out[..6]).enumerate() {
            assert!(
                (a - b).abs() <= 1e-12 * a.abs().max(1.0),
                "objective {i}: {a} vs {b}"
            );
        }
        for (&family, value) in families.iter().zip(&out[6..]) {
            let expected = g[family];
            assert!(
                (expected - value).abs() <= 1e-12 * expected.abs().max(1.0),
                "constraint {family}: {expected} vs {value}"
            );
        }
    }
    let mut group = c.benchmark_group("evaluation_floor");
    let mut f = vec![0.0; 6];
    let mut g = vec![0.0; 6];
    group.bench_function("library_n15_threats6", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % xs.len();
            problem.evaluate(black_box(&xs[i]), &mut f, &mut g).unwrap();
            black_box((&f, &g));
        });
    });
    group.bench_function("scalar_floor_n15_threats6", |b| {
        let mut i = 0;
        let mut out = [0.0; 12];
        b.iter(|| {
            i = (i + 1) % xs.len();
            floor.evaluate(black_box(&xs[i]), &mut out);
            black_box(&out);
        });
    });
    group.finish();

    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    let swarm = initial_population(&problem, 500, &InitialiserParams::default(), &mut rng)
        .unwrap()
        .positions;
    let mut population = Population::new(problem.num_variables(), 6, 6);
    for x in &swarm {
        population.push(x, &[0.0; 6], &[0.0; 6], 0.0).unwrap();
    }
    let mut group = c.benchmark_group("swarm_batch");
    group.sample_size(20);
    group.bench_function("m500_serial", |b| {
        b.iter(|| {
            evaluate_population(
                &problem,
                &mut population,
                0,
                skyfront_moo::EvaluationMode::Serial,
            )
            .unwrap();
            black_box(&population);
        });
    });
    // The same rows through the default `evaluate_batch` (row by row), for the ratio of the
    // batch override in one run.
    let rows = RowByRow(&problem);
    group.bench_function("m500_serial_row_by_row", |b| {
        b.iter(|| {
            evaluate_population(
                &rows,
                &mut population,
                0,
                skyfront_moo::EvaluationMode::Serial,
            )
            .unwrap();
            black_box(&population);
        });
    });
    group.finish();
}

/// The trajectory problem without its batch method: `Problem::evaluate_batch`'s default.
struct RowByRow<'a>(&'a TrajectoryProblem);

impl Problem for RowByRow<'_> {
    fn bounds(&self) -> &skyfront_moo::Bounds {
        self.0.bounds()
    }
    fn num_objectives(&self) -> usize {
        self.0.num_objectives()
    }
    fn num_inequality_constraints(&self) -> usize {
        self.0.num_inequality_constraints()
    }
    fn evaluate(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) -> skyfront_moo::Result<()> {
        self.0.evaluate(x, f, g)
    }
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
        evaluation: EvaluationMode::Serial,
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

/// One evaluation and one serial batch of 500 with 1,000 no-fly zones next to the same
/// decision vectors on the scenario without zones (issue 23's bound: at most 1.2 times the
/// time without), for three cases (`common::ZoneLayout`, `instructions.rs`'s `airspace`):
/// `octagons_free` (the first bench: zones of radius 0.4 km, the zone-free initialiser's
/// paths), `real_free` (zones of real airspace's sizes, the zone-free initialiser's paths,
/// straight-ish lines across the zone field: a path crossing many) and `real_planned` (the
/// same zones, the swarm of a plan with them after 30 generations, `common::planned_positions`).
fn airspace(c: &mut Criterion) {
    let mut group = c.benchmark_group("airspace");
    for (label, layout, paths) in [
        ("octagons_free", ZoneLayout::Octagons, "free"),
        ("real_free", ZoneLayout::Real, "free"),
        ("real_planned", ZoneLayout::Real, "planned"),
    ] {
        let plain = zoned(0, layout);
        let many = zoned(1000, layout);
        assert_eq!(many.airspace().zones().len(), 1000);
        let xs = match paths {
            "free" => positions(&plain),
            _ => planned_positions(&many),
        };
        let batch: Vec<f64> = (0..500).flat_map(|i| xs[i % xs.len()].clone()).collect();
        for (zones, problem) in [("zones0", &plain), ("zones1000", &many)] {
            let mut f = vec![0.0; problem.num_objectives()];
            let mut g = vec![0.0; problem.num_constraints()];
            group.bench_function(format!("evaluate_n15_{label}_{zones}"), |b| {
                let mut i = 0;
                b.iter(|| {
                    i = (i + 1) % xs.len();
                    problem.evaluate(black_box(&xs[i]), &mut f, &mut g).unwrap();
                    black_box((&f, &g));
                });
            });
            let mut f = vec![0.0; 500 * problem.num_objectives()];
            let mut g = vec![0.0; 500 * problem.num_constraints()];
            group.bench_function(format!("batch_m500_{label}_{zones}"), |b| {
                b.iter(|| {
                    problem
                        .evaluate_batch(black_box(&batch), &mut f, &mut g)
                        .unwrap();
                    black_box((&f, &g));
                });
            });
        }
    }
    group.finish();
}

criterion_group!(
    benches,
    airspace,
    evaluate,
    floor_and_batch,
    report,
    build,
    paper_solve
);
criterion_main!(benches);
