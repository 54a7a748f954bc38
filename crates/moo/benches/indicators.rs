//! Criterion benches of the quality indicators and of the reference-front sampling.
//!
//! Run briefly with
//! `cargo bench -p skyfront-moo --bench indicators -- --warm-up-time 1 --measurement-time 3`.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::indicators::{
    generational_distance_paper, hypervolume, hypervolume_monte_carlo, hypervolume_wfg,
    inverted_generational_distance, spacing,
};
use skyfront_moo::problems;
use std::hint::black_box;

/// `n` seeded random points on the positive part of the unit sphere in `m` dimensions: a
/// mutually non-dominated front (the worst case for the exact methods).
fn sphere_front(n: usize, m: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let v: Vec<f64> = (0..m).map(|_| rng.random::<f64>() + 1e-3).collect();
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            v.into_iter().map(|x| x / norm).collect()
        })
        .collect()
}

fn bench_hypervolume(c: &mut Criterion) {
    let mut group = c.benchmark_group("hypervolume");
    let zdt1 = problems::by_name("zdt1")
        .unwrap()
        .reference_front(1000)
        .unwrap();
    group.bench_function("2d_1000_points", |b| {
        b.iter(|| hypervolume(black_box(&zdt1), &[1.1, 1.1]).unwrap())
    });
    for n in [1000, 10_000] {
        let front = sphere_front(n, 3, 1);
        group.bench_with_input(BenchmarkId::new("3d_sweep", n), &front, |b, front| {
            b.iter(|| hypervolume(black_box(front), &[1.1, 1.1, 1.1]).unwrap())
        });
    }
    let small3 = sphere_front(1000, 3, 1);
    group.bench_function("3d_monte_carlo_1000_points_10000_samples", |b| {
        b.iter(|| {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
            hypervolume_monte_carlo(black_box(&small3), &[1.1, 1.1, 1.1], 10_000, &mut rng).unwrap()
        })
    });
    for n in [50, 100] {
        let front = sphere_front(n, 5, 2);
        group.bench_with_input(BenchmarkId::new("5d_wfg", n), &front, |b, front| {
            b.iter(|| hypervolume_wfg(black_box(front), &[1.1; 5]).unwrap())
        });
    }
    group.finish();
}

fn bench_distances(c: &mut Criterion) {
    let mut group = c.benchmark_group("distance");
    let osy = problems::by_name("osy").unwrap();
    let reference = osy.reference_front(10_000).unwrap();
    let front = osy.reference_front(100).unwrap();
    group.bench_function("gd_paper_100_vs_10000", |b| {
        b.iter(|| generational_distance_paper(black_box(&front), &reference).unwrap())
    });
    group.bench_function("igd_100_vs_10000", |b| {
        b.iter(|| inverted_generational_distance(black_box(&front), &reference).unwrap())
    });
    group.bench_function("spacing_100", |b| {
        b.iter(|| spacing(black_box(&front)).unwrap())
    });
    group.finish();
}

fn bench_reference_fronts(c: &mut Criterion) {
    let mut group = c.benchmark_group("reference_front");
    for name in ["bnh-paper", "osy", "zdt3"] {
        let problem = problems::by_name(name).unwrap();
        group.bench_function(BenchmarkId::new(name, 10_000), |b| {
            b.iter(|| problem.reference_front(black_box(10_000)).unwrap())
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    bench_hypervolume,
    bench_distances,
    bench_reference_fronts
);
criterion_main!(benches);
