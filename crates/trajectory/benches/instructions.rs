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
use common::{ScalarFloor, ZoneLayout, many_threats, planned_positions, positions, problem, zoned};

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
    if let Some(case) = workload.strip_prefix("airspace:") {
        airspace(case, repetitions);
        return;
    }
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

/// `airspace:<layout>:<paths>:<zones|none>:<evaluate|batch|stats>`: the airspace bench's
/// cases (`trajectory.rs`, `airspace`). `layout` is `octagons` or `real` (1,000 zones,
/// `common::ZoneLayout`), `paths` the decision vectors evaluated: `free` (the feasible
/// initialiser of the scenario without zones, straight-ish lines across the zones) or
/// `aware` (the initialiser of the scenario with the zones, the paths a plan starts from) or
/// `planned` (`common::planned_positions`: the swarm of a plan with the zones after 30
/// generations).
/// `none` evaluates the same vectors on the scenario without zones. `lengths` and `entries`
/// run the zone part of one path alone (its segments through `Airspace::segment_lengths` or
/// `Airspace::segment_entries`), `paths` through `Airspace::path_entries` (one call a path,
/// as the evaluation does). `stats` prints, per path, the zones reported near the
/// segments (`Airspace::segment_lengths`), bounding-box hits and zones entered.
fn airspace(case: &str, repetitions: usize) {
    let parts: Vec<&str> = case.split(':').collect();
    let [layout, paths, with, what] = parts[..] else {
        eprintln!(
            "airspace:<octagons|real>:<free|aware|planned>:<zones|none>:<evaluate|batch|stats>"
        );
        std::process::exit(2);
    };
    let layout = match layout {
        "octagons" => ZoneLayout::Octagons,
        "real" => ZoneLayout::Real,
        other => unknown("layout", other),
    };
    let plain = zoned(0, layout);
    let many = zoned(1000, layout);
    let xs = match paths {
        "free" => positions(&plain),
        "aware" => positions(&many),
        "planned" => planned_positions(&many),
        other => unknown("path set", other),
    };
    let problem = match with {
        "zones" => &many,
        "none" => &plain,
        other => unknown("zone choice", other),
    };
    let mut f = vec![0.0; problem.num_objectives()];
    let mut g = vec![0.0; problem.num_constraints()];
    match what {
        "evaluate" => {
            for r in 0..repetitions {
                problem
                    .evaluate(black_box(&xs[r % xs.len()]), &mut f, &mut g)
                    .unwrap();
                black_box((&f, &g));
            }
        }
        "batch" => {
            let batch: Vec<f64> = (0..500).flat_map(|i| xs[i % xs.len()].clone()).collect();
            let mut f = vec![0.0; 500 * problem.num_objectives()];
            let mut g = vec![0.0; 500 * problem.num_constraints()];
            for _ in 0..repetitions {
                problem
                    .evaluate_batch(black_box(&batch), &mut f, &mut g)
                    .unwrap();
                black_box((&f, &g));
            }
        }
        // The zone part alone, per path: `Airspace::segment_lengths` (every candidate, as a
        // report and, before `segment_entries`, the optimiser's evaluation used) or
        // `Airspace::segment_entries` (the zones entered, the evaluation's).
        // The same through `Airspace::path_entries`, one call a path (the evaluation's).
        "paths" => {
            let airspace = many.airspace();
            let paths: Vec<_> = xs.iter().map(|x| many.path_of(x).unwrap()).collect();
            for r in 0..repetitions {
                let mut total = 0.0;
                airspace.path_entries(black_box(&paths[r % paths.len()]), |_, _, length| {
                    total += length
                });
                black_box(total);
            }
        }
        "lengths" | "entries" => {
            let airspace = many.airspace();
            let paths: Vec<_> = xs.iter().map(|x| many.path_of(x).unwrap()).collect();
            for r in 0..repetitions {
                let path = &paths[r % paths.len()];
                let mut total = 0.0;
                for pair in path.windows(2) {
                    let (a, b) = (black_box(&pair[0]), black_box(&pair[1]));
                    if what == "lengths" {
                        airspace.segment_lengths(a, b, |_, length| total += length);
                    } else {
                        airspace.segment_entries(a, b, |_, length| total += length);
                    }
                }
                black_box(total);
            }
        }
        "stats" => {
            let airspace = many.airspace();
            let (mut candidates, mut boxes, mut entered, mut segments) = (0, 0, 0, 0);
            let mut entered_paths = Vec::new();
            for x in &xs {
                let path = many.path_of(x).unwrap();
                let mut on_path = std::collections::BTreeSet::new();
                for pair in path.windows(2) {
                    segments += 1;
                    let (a, b) = (&pair[0], &pair[1]);
                    airspace.segment_lengths(a, b, |zone, length| {
                        candidates += 1;
                        let [x0, y0, x1, y1] = airspace.zones()[zone].bounds();
                        let (lo_x, hi_x) = (a.x.min(b.x), a.x.max(b.x));
                        let (lo_y, hi_y) = (a.y.min(b.y), a.y.max(b.y));
                        if lo_x <= x1 && hi_x >= x0 && lo_y <= y1 && hi_y >= y0 {
                            boxes += 1;
                        }
                        if length > 0.0 {
                            entered += 1;
                            on_path.insert(zone);
                        }
                    });
                }
                entered_paths.push(on_path.len());
            }
            let n = xs.len() as f64;
            let s = segments as f64;
            eprintln!(
                "{case}: {} paths, {:.1} segments per path; per segment: {:.2} reported (box near the segment's box), \
                 {:.2} segment-box overlaps, {:.2} zones entered; zones entered per path: {:?}",
                xs.len(),
                s / n,
                candidates as f64 / s,
                boxes as f64 / s,
                entered as f64 / s,
                entered_paths
            );
        }
        other => unknown("measure", other),
    }
}

/// Exits with a usage error for an unknown part of an `airspace:` workload.
fn unknown(what: &str, value: &str) -> ! {
    eprintln!("unknown {what} {value}");
    std::process::exit(2);
}
