//! Benchmarks of the optimiser core: NSGA-II runs on BNH and OSY (population 100, 250
//! generations = 25,000 evaluations) and non-dominated sorting of random point sets.
//!
//! `cargo bench -p skyfront-moo --bench moo`
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{BenchmarkId, Criterion, black_box, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::problems::{Bnh, BnhBox, Osy};
use skyfront_moo::sorting::NonDominatedSorting;
use skyfront_moo::{Nsga2, Nsga2Params, Problem, Termination, run};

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

fn nsga2(c: &mut Criterion) {
    let mut group = c.benchmark_group("nsga2_pop100_gen250");
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let osy = Osy::new().unwrap();
    group.bench_function("bnh", |b| b.iter(|| nsga2_run(black_box(&bnh), 1)));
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
