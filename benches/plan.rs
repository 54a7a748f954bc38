//! The default `skyfront plan` as a library call, at one thread: the paper's scenario,
//! BB-CMOPSO with M = 500 and reserve sets of 500 for 500 iterations (250,500 evaluations),
//! the choices, the convergence history and its hypervolumes; then the writers of the output
//! folder, each on the plan's result, in memory (no disk: the atomic placement of the files is
//! measured by `benches/checkpoint.rs`'s `save`).
//!
//! ```text
//! cargo bench --bench plan                      # everything (the plan: 10 samples of ~2 s)
//! cargo bench --bench plan -- writers           # the writers only (one plan in the setup)
//! ```
//! Instruction counts of the same plan, where times on a shared machine are noisy:
//! `valgrind --tool=callgrind target/release/skyfront plan --threads 1 --out DIR`
//! (docs/benchmarks.md, "The default plan").
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::print_stderr,
    missing_docs
)]

use std::ops::ControlFlow;
use std::time::Duration;

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use skyfront::mission::{
    PlanConfig, PlanResult, output_files, plan, write_front_csv, write_front_json,
    write_trajectories_planar_json,
};
use skyfront::trajectory::Scenario;

fn one_thread() -> PlanConfig {
    PlanConfig {
        threads: Some(1),
        ..PlanConfig::default()
    }
}

fn default_plan() -> PlanResult {
    plan(&Scenario::paper(), &one_thread(), |_| {
        ControlFlow::Continue(())
    })
    .unwrap()
}

fn whole_plan(c: &mut Criterion) {
    let mut group = c.benchmark_group("default_plan");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(30))
        .warm_up_time(Duration::from_secs(3));
    let scenario = Scenario::paper();
    let config = one_thread();
    group.bench_function("one_thread", |b| {
        b.iter(|| plan(black_box(&scenario), &config, |_| ControlFlow::Continue(())).unwrap())
    });
    group.finish();
}

fn writers(c: &mut Criterion) {
    let result = default_plan();
    eprintln!(
        "default plan: {} Pareto trajectories, {} convergence records",
        result.front.len(),
        result.convergence.len()
    );
    let mut group = c.benchmark_group("writers");
    group.bench_function("front_csv", |b| {
        b.iter(|| {
            let mut out = Vec::new();
            write_front_csv(black_box(&result), &mut out).unwrap();
            out
        })
    });
    group.bench_function("front_json", |b| {
        b.iter(|| {
            let mut out = Vec::new();
            write_front_json(black_box(&result), &mut out).unwrap();
            out
        })
    });
    group.bench_function("trajectories_planar_json", |b| {
        b.iter(|| {
            let mut out = Vec::new();
            write_trajectories_planar_json(black_box(&result), &mut out).unwrap();
            out
        })
    });
    // Every file of the output folder, the four pictures included, in memory.
    group.bench_function("output_files_all", |b| {
        b.iter(|| output_files(black_box(&result)).unwrap())
    });
    group.finish();
}

/// The altitude check's cost on the whole plan (issue 21): the paper's scenario as it is
/// (`altitude_check = "sampled"`) against the same with `"exact"`, and the real-DEM fixture
/// `crates/mission/tests/fixtures/jacksboro.toml` (exact by default) against the same with
/// `"sampled"`; one thread, M = 100 for 21 generations (2,100 evaluations) to keep a sample short.
/// The ratio exact / sampled of each pair is the figure.
///
/// ```text
/// cargo bench --bench plan -- altitude_check
/// ```
fn altitude_check(c: &mut Criterion) {
    use skyfront::trajectory::scenario::AltitudeCheck;
    let config = PlanConfig {
        threads: Some(1),
        population: 100,
        generations: 21,
        ..PlanConfig::default()
    };
    let jacksboro = Scenario::from_path(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("crates/mission/tests/fixtures/jacksboro.toml"),
    )
    .unwrap();
    let mut group = c.benchmark_group("altitude_check");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20))
        .warm_up_time(Duration::from_secs(2));
    for (name, base) in [("paper", Scenario::paper()), ("jacksboro", jacksboro)] {
        for check in [AltitudeCheck::Sampled, AltitudeCheck::Exact] {
            let mut scenario = base.clone();
            scenario.sampling.altitude_check = check;
            group.bench_function(format!("{name}_{}", check.name()), |b| {
                b.iter(|| {
                    plan(black_box(&scenario), &config, |_| ControlFlow::Continue(())).unwrap()
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, whole_plan, writers, altitude_check);
criterion_main!(benches);
