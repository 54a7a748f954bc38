//! Instruction counts of ask/tell against `run` (the loaded 2-core machine makes wall-clock
//! comparisons of a few percent meaningless): one NSGA-II run on BNH, population 100 x 250
//! generations, driven one way or the other, chosen by the first argument.
//!
//! ```text
//! cargo bench -p skyfront-moo --bench ask_tell_instructions --no-run
//! valgrind --tool=callgrind target/release/deps/ask_tell_instructions-* run
//! valgrind --tool=callgrind target/release/deps/ask_tell_instructions-* ask-tell
//! ```
//! Without an argument (as `cargo bench` runs it) it does both once and checks that they give
//! the same front.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::problems::{Bnh, BnhBox};
use skyfront_moo::{
    Nsga2, Nsga2Params, Problem, Run, RunResult, Termination, evaluate_checked, run,
};

fn by_run(problem: &Bnh) -> RunResult {
    let mut optimizer = Nsga2::new(Nsga2Params::default()).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    run(
        &mut optimizer,
        problem,
        &mut rng,
        &Termination::Generations(250),
    )
    .unwrap()
}

fn by_ask_tell(problem: &Bnh) -> RunResult {
    let optimizer = Nsga2::new(Nsga2Params::default()).unwrap();
    let rng = Xoshiro256PlusPlus::seed_from_u64(1);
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
    run.result(problem).unwrap()
}

fn main() {
    let problem = Bnh::new(BnhBox::Standard).unwrap();
    match std::env::args().nth(1).as_deref() {
        Some("run") => assert_eq!(by_run(&problem).evaluations, 25_000),
        Some("ask-tell") => assert_eq!(by_ask_tell(&problem).evaluations, 25_000),
        _ => assert_eq!(by_run(&problem).front, by_ask_tell(&problem).front),
    }
}
