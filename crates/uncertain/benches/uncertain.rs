//! Criterion benches of skyfront-uncertain: the fast-path E + V of a 10-term monotone sum
//! and one numeric expected value by tanh-sinh quadrature.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_uncertain::{
    Exponential, Linear, Lognormal, MonotoneSum, Normal, Transformed, UncertaintyDistribution,
};

fn ten_terms() -> MonotoneSum {
    MonotoneSum::new([
        Transformed::identity(Linear::new(4.36, 7.59).unwrap()),
        Transformed::identity(Normal::new(12.31, 2.17).unwrap()),
        Transformed::identity(Normal::new(5.32, 2.13).unwrap()),
        Transformed::identity(Exponential::new(0.27).unwrap()),
        Transformed::clamped_power(Normal::new(5.98, 2.29).unwrap(), 1.0).unwrap(),
        Transformed::clamped_power(Normal::new(4.02, 1.59).unwrap(), 1.0).unwrap(),
        Transformed::clamped_power(Linear::new(6.86, 9.48).unwrap(), 1.0).unwrap(),
        Transformed::clamped_power(Linear::new(5.42, 8.22).unwrap(), 1.0).unwrap(),
        Transformed::clamped_power(Normal::new(4.39, 1.23).unwrap(), 4.0).unwrap(),
        Transformed::clamped_power(Normal::new(7.54, 2.03).unwrap(), 4.0).unwrap(),
    ])
    .unwrap()
}

fn fast_path(c: &mut Criterion) {
    let sum = ten_terms();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let coefficients: Vec<f64> = (0..10).map(|_| rng.random_range(0.0..10.0)).collect();
    c.bench_function("monotone_sum_10_terms_moments_checked", |b| {
        b.iter(|| {
            sum.moments(black_box(&coefficients), black_box(3.0))
                .unwrap()
        })
    });
    c.bench_function("monotone_sum_10_terms_moments_unchecked", |b| {
        b.iter(|| sum.moments_unchecked(black_box(&coefficients), black_box(3.0)))
    });
    c.bench_function("monotone_sum_10_terms_precompute", |b| b.iter(ten_terms));
    // Calibration on a shared machine: 110 plain multiply-adds (the arithmetic of E + V
    // for 10 terms) over fixed arrays, to compare the fast path with the floor.
    let matrix: Vec<f64> = (0..100).map(|i| 1.0 + i as f64 * 1e-3).collect();
    c.bench_function("calibration_110_multiply_adds", |b| {
        b.iter(|| {
            let a = black_box(&coefficients);
            let g = black_box(&matrix);
            let mut acc = [0.0f64; 10];
            for (row, &x) in g.chunks_exact(10).zip(a) {
                for (acc_k, &gk) in acc.iter_mut().zip(row) {
                    *acc_k += x * gk;
                }
            }
            acc.iter().zip(a).map(|(s, x)| s * x).sum::<f64>()
                + a.iter().map(|x| x * 0.5).sum::<f64>()
        })
    });
}

fn quadrature(c: &mut Criterion) {
    let normal = Normal::new(4.39, 1.23).unwrap();
    c.bench_function("numeric_expected_value_normal", |b| {
        b.iter(|| black_box(&normal).numeric_expected_value().unwrap())
    });
    let lognormal = Lognormal::new(0.5, 0.8).unwrap();
    c.bench_function("numeric_expected_value_lognormal", |b| {
        b.iter(|| black_box(&lognormal).numeric_expected_value().unwrap())
    });
}

criterion_group!(benches, fast_path, quadrature);
criterion_main!(benches);
