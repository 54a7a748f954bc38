//! Checkpoint cost of the default plan: BB-CMOPSO with the paper's M = 500 particles and
//! reserve sets of 500 on the paper's scenario, after the default plan's 500 iterations (full
//! reserve sets), seeded with the trajectory crate's feasible initialiser as `skyfront plan`
//! is. Measures the encoding alone (`Run::checkpoint`) and the atomic write to disk
//! (`Run::save`: temporary file, fsync, rename, directory fsync); prints the file size.
//!
//! `cargo bench --bench checkpoint` (the setup runs the whole plan once, a few seconds).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::print_stderr,
    missing_docs
)]

use criterion::{Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront::moo::bbcmopso::{BbCmopso, BbCmopsoParams};
use skyfront::moo::{EvaluationMode, Problem, Run, Termination};
use skyfront::trajectory::init::{InitialiserParams, initial_population};
use skyfront::trajectory::{Scenario, TrajectoryProblem};

const PARTICLES: usize = 500;
const ITERATIONS: usize = 500;

fn default_plan_run() -> (Run<BbCmopso, Xoshiro256PlusPlus>, TrajectoryProblem) {
    let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let start = initial_population(&problem, PARTICLES, &InitialiserParams::default(), &mut rng)
        .unwrap()
        .positions;
    let mut optimizer = BbCmopso::new(BbCmopsoParams {
        swarm_size: PARTICLES,
        feasible_capacity: PARTICLES,
        infeasible_capacity: PARTICLES,
        evaluation: EvaluationMode::Parallel,
        ..BbCmopsoParams::default()
    })
    .unwrap();
    optimizer.initial_positions = start;
    let mut run = Run::new(optimizer, rng, Termination::Iterations(ITERATIONS)).unwrap();
    run.solve(&problem, &mut ()).unwrap();
    (run, problem)
}

fn checkpoint(c: &mut Criterion) {
    let (run, problem) = default_plan_run();
    let reserves = (
        run.optimizer().feasible_reserve().map_or(0, |r| r.len()),
        run.optimizer().infeasible_reserve().map_or(0, |r| r.len()),
    );
    let bytes = run.checkpoint().unwrap();
    eprintln!(
        "default plan checkpoint: {} bytes ({:.2} MB), {} variables per solution, reserves {reserves:?}",
        bytes.len(),
        bytes.len() as f64 / 1e6,
        problem.num_variables(),
    );
    let dir = std::env::temp_dir().join(format!("skyfront-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plan.checkpoint");

    let mut group = c.benchmark_group("checkpoint_bbcmopso_m500_reserves500");
    group.sample_size(20);
    group.bench_function("encode", |b| b.iter(|| run.checkpoint().unwrap().len()));
    group.bench_function("save_atomic", |b| b.iter(|| run.save(&path).unwrap()));
    group.bench_function("load", |b| {
        b.iter(|| Run::<BbCmopso, Xoshiro256PlusPlus>::load(&path, &problem).unwrap())
    });
    group.finish();
    std::fs::remove_dir_all(&dir).unwrap();
}

criterion_group!(benches, checkpoint);
criterion_main!(benches);
