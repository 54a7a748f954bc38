//! Instruction-count driver for `scripts/callgrind.sh`: runs one workload a given number of
//! times, so that callgrind's count at two repetition numbers gives the instructions of one
//! repetition without the setup (`(I(2r) - I(r)) / r`). Not a timing bench: counts are stable
//! where times on a shared machine are not.
//!
//! `instructions <workload> <repetitions>`, workloads: `evaluate` (one evaluation of the
//! paper scenario, the library), `floor` (the same by the scalar floor), `batch` (one serial
//! swarm batch of M = 500), `build1000` (the problem build with 1,000 threats), `terrain` (the
//! paper's default terrain), `init500` (the feasible initialiser, 500 positions).
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::print_stderr
)]

use std::hint::black_box;

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_geometry::{CellSampling, GridSpec, PeakTerrain};
use skyfront_moo::{EvaluationMode, Population, Problem, evaluate_population};
use skyfront_trajectory::TrajectoryProblem;
use skyfront_trajectory::init::{InitialiserParams, initial_population};

mod common;
use common::{ScalarFloor, many_threats, positions, problem};

fn main() {
    // `cargo bench` passes `--bench`; only the two positional arguments count.
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let (Some(workload), Some(repetitions)) = (args.first(), args.get(1)) else {
        eprintln!(
            "usage: instructions <evaluate|floor|batch|build1000|terrain|init500> <repetitions>"
        );
        std::process::exit(2);
    };
    let repetitions: usize = repetitions.parse().expect("repetitions: a whole number");
    match workload.as_str() {
        "evaluate" | "floor" | "batch" | "init500" => {
            let problem = problem(15, 1);
            let xs = positions(&problem);
            let mut f = vec![0.0; 6];
            let mut g = vec![0.0; 6];
            match workload.as_str() {
                "evaluate" => {
                    for r in 0..repetitions {
                        problem
                            .evaluate(black_box(&xs[r % xs.len()]), &mut f, &mut g)
                            .unwrap();
                        black_box((&f, &g));
                    }
                }
                "floor" => {
                    let floor = ScalarFloor::new(&problem);
                    let mut out = [0.0; 12];
                    for r in 0..repetitions {
                        floor.evaluate(black_box(&xs[r % xs.len()]), &mut out);
                        black_box(&out);
                    }
                }
                "batch" => {
                    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
                    let swarm =
                        initial_population(&problem, 500, &InitialiserParams::default(), &mut rng)
                            .unwrap()
                            .positions;
                    let mut population = Population::new(problem.num_variables(), 6, 6);
                    for x in &swarm {
                        population.push(x, &[0.0; 6], &[0.0; 6], 0.0).unwrap();
                    }
                    for _ in 0..repetitions {
                        evaluate_population(&problem, &mut population, 0, EvaluationMode::Serial)
                            .unwrap();
                        black_box(&population);
                    }
                }
                _ => {
                    for r in 0..repetitions {
                        let mut rng = Xoshiro256PlusPlus::seed_from_u64(r as u64);
                        black_box(
                            initial_population(
                                &problem,
                                500,
                                &InitialiserParams::default(),
                                &mut rng,
                            )
                            .unwrap(),
                        );
                    }
                }
            }
        }
        "build1000" => {
            let scenario = many_threats(1000);
            for _ in 0..repetitions {
                black_box(TrajectoryProblem::new(scenario.clone()).unwrap());
            }
        }
        "terrain" => {
            let terrain = PeakTerrain::paper();
            for _ in 0..repetitions {
                black_box(
                    terrain
                        .rasterize(&GridSpec::default(), CellSampling::Maximum)
                        .unwrap(),
                );
            }
        }
        other => {
            eprintln!("unknown workload {other}");
            std::process::exit(2);
        }
    }
}
