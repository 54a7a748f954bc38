//! Benchmarks of the optimiser core: NSGA-II runs on BNH and OSY (population 100, 250
//! generations = 25,000 evaluations), the same BNH run driven by ask/tell (the caller
//! evaluating each batch into its own buffers), and non-dominated sorting of random point sets.
//!
//! `cargo bench -p skyfront-moo --bench moo`
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{BenchmarkId, Criterion, black_box, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::problems::{Bnh, BnhBox, Osy};
use skyfront_moo::sorting::NonDominatedSorting;
use skyfront_moo::{Nsga2, Nsga2Params, Problem, Run, Termination, evaluate_checked, run};

fn nsga2_run<P: Problem>(problem: &P, seed: u64) -> usize {
    let mut optimizer = Nsga2::new(Nsga2Params::default()).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let result = run(
        &mut optimizer,
        problem,
        &mut rng,
        &Termination::Generations(250),
    )
    .unwrap();
    assert_eq!(result.evaluations, 25_000);
    result.front.len()
}

/// The same run as [`nsga2_run`], the caller evaluating every batch (into buffers reused
/// across generations, as a user's loop would).
fn nsga2_ask_tell<P: Problem>(problem: &P, seed: u64) -> usize {
    let optimizer = Nsga2::new(Nsga2Params::default()).unwrap();
    let rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut run = Run::new(optimizer, rng, Termination::Generations(250)).unwrap();
    let (m, nc) = (problem.num_objectives(), problem.num_constraints());
    let (mut f, mut g) = (Vec::new(), Vec::new());
    while let Some(batch) = run.ask(problem).unwrap() {
        f.resize(batch.len() * m, 0.0);
        g.resize(batch.len() * nc, 0.0);
        for ((x, fi), gi) in batch
            .iter()
            .zip(f.chunks_exact_mut(m))
            .zip(g.chunks_exact_mut(nc))
        {
            evaluate_checked(problem, x, fi, gi).unwrap();
        }
        run.tell(problem, &f, &g).unwrap();
    }
    let result = run.result(problem).unwrap();
    assert_eq!(result.evaluations, 25_000);
    result.front.len()
}

fn nsga2(c: &mut Criterion) {
    let mut group = c.benchmark_group("nsga2_pop100_gen250");
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let osy = Osy::new().unwrap();
    group.bench_function("bnh", |b| b.iter(|| nsga2_run(black_box(&bnh), 1)));
    group.bench_function("bnh_ask_tell", |b| {
        b.iter(|| nsga2_ask_tell(black_box(&bnh), 1))
    });
    group.bench_function("osy", |b| b.iter(|| nsga2_run(black_box(&osy), 1)));
    group.finish();
}

fn sorting(c: &mut Criterion) {
    let mut group = c.benchmark_group("non_dominated_sorting");
    for &m in &[2usize, 3, 6] {
        for &n in &[1_000usize, 10_000] {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(17);
            let points: Vec<f64> = (0..n * m).map(|_| rng.random::<f64>()).collect();
            let mut sorting = NonDominatedSorting::new();
            group.bench_with_input(
                BenchmarkId::new(format!("m{m}"), n),
                &points,
                |b, points| {
                    b.iter(|| {
                        sorting.sort(black_box(points), m).unwrap();
                        sorting.num_fronts()
                    })
                },
            );
        }
    }
    group.finish();
}

criterion_group!(benches, nsga2, sorting);
criterion_main!(benches);
