//! Times the optimiser path of one evaluation on the paper scenario (for `perf stat`):
//! `cargo run --release -p skyfront-trajectory --example evaluate_timing -- 300000`.
#![allow(clippy::unwrap_used, clippy::print_stdout, missing_docs)]
use rand::SeedableRng;
use skyfront_moo::Problem;
use skyfront_trajectory::init::{InitialiserParams, initial_population};
use skyfront_trajectory::{Scenario, TrajectoryProblem};
fn main() {
    let p = TrajectoryProblem::new(Scenario::paper()).unwrap();
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
    let xs = initial_population(&p, 32, &InitialiserParams::default(), &mut rng)
        .unwrap()
        .positions;
    let mut f = vec![0.0; 6];
    let mut g = vec![0.0; 6];
    let n: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(20000);
    let t = std::time::Instant::now();
    let mut acc = 0.0;
    for i in 0..n {
        p.evaluate(&xs[i % 32], &mut f, &mut g).unwrap();
        acc += f[0];
    }
    println!("{:?} per eval ({acc})", t.elapsed() / n as u32);
}
