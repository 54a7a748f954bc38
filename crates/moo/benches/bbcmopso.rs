//! One BB-CMOPSO run and one NSGA-II run on BNH (the usual box and the paper's), population
//! 100, 25,000 evaluations, seeded: BB-CMOPSO with reserve sets of 100 (`Default`) and of 500
//! (the paper's Table 1, `BbCmopsoParams::paper_table1`). Targets (issue 16): BB-CMOPSO within
//! 2 times NSGA-II's time with reserves of 100, within 3 times with reserves of 500.
//!
//! `cargo bench -p skyfront-moo --bench bbcmopso -- --warm-up-time 1 --measurement-time 3`
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::bbcmopso::{BbCmopso, BbCmopsoParams};
use skyfront_moo::{Nsga2, Nsga2Params, Termination, problems, run};

fn runs(c: &mut Criterion) {
    let termination = Termination::Evaluations(25_000);
    for name in ["bnh", "bnh-paper"] {
        let problem = problems::by_name(name).unwrap();
        let mut group = c.benchmark_group(format!("{name}_25000_evaluations"));
        group.sample_size(20);
        group.bench_function("bb-cmopso", |b| {
            b.iter(|| {
                let mut optimizer = BbCmopso::new(BbCmopsoParams::default()).unwrap();
                let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
                run(&mut optimizer, problem.as_ref(), &mut rng, &termination).unwrap()
            });
        });
        group.bench_function("bb-cmopso-reserve-500", |b| {
            b.iter(|| {
                let mut optimizer = BbCmopso::new(BbCmopsoParams::paper_table1()).unwrap();
                let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
                run(&mut optimizer, problem.as_ref(), &mut rng, &termination).unwrap()
            });
        });
        group.bench_function("nsga2", |b| {
            b.iter(|| {
                let mut optimizer = Nsga2::new(Nsga2Params::default()).unwrap();
                let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
                run(&mut optimizer, problem.as_ref(), &mut rng, &termination).unwrap()
            });
        });
        group.finish();
    }
}

criterion_group!(benches, runs);
criterion_main!(benches);
