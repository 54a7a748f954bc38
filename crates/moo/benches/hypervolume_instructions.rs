//! Instruction counts of the exact six-objective hypervolume (WFG) on realistic fronts: the
//! final fronts of `skyfront plan` (default, and `--iterations 60`; `benches/data/*.csv`, the
//! objectives of `front.json`), normalised as the plan's convergence history does (by the
//! front's ideal and nadir points, reference point 1.1 in every objective), and seeded points
//! on the positive unit sphere in six dimensions (a DTLZ2-like front).
//!
//! ```text
//! cargo bench -p skyfront-moo --bench hypervolume_instructions --no-run
//! valgrind --tool=callgrind target/release/deps/hypervolume_instructions-* plan
//! valgrind --tool=callgrind target/release/deps/hypervolume_instructions-* sphere
//! ```
//! Each run prints the values (and their bits), so a change can be checked for the same
//! result. Without an argument (as `cargo bench` runs it) it does both.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::print_stdout,
    missing_docs
)]

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::indicators::hypervolume;

const PLAN_FRONTS: [(&str, &str); 2] = [
    ("default plan", include_str!("data/plan_front_default.csv")),
    (
        "plan --iterations 60",
        include_str!("data/plan_front_60.csv"),
    ),
];

/// The rows of a CSV file with a header line, normalised to the front's ideal and nadir.
fn normalised_front(csv: &str) -> Vec<Vec<f64>> {
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .filter(|line| !line.is_empty())
        .map(|line| line.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let m = rows[0].len();
    let lo: Vec<f64> = (0..m)
        .map(|k| rows.iter().map(|r| r[k]).fold(f64::INFINITY, f64::min))
        .collect();
    let hi: Vec<f64> = (0..m)
        .map(|k| rows.iter().map(|r| r[k]).fold(f64::NEG_INFINITY, f64::max))
        .collect();
    rows.iter()
        .map(|r| {
            r.iter()
                .enumerate()
                .map(|(k, v)| {
                    let s = if hi[k] > lo[k] { hi[k] - lo[k] } else { 1.0 };
                    (v - lo[k]) / s
                })
                .collect()
        })
        .collect()
}

/// `n` seeded points on the positive part of the unit sphere in `m` dimensions.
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

fn report(name: &str, front: &[Vec<f64>]) {
    let m = front[0].len();
    let value = hypervolume(front, &vec![1.1; m]).unwrap();
    println!(
        "{name}: {} points, hypervolume {value:e} (bits {:#018x})",
        front.len(),
        value.to_bits()
    );
}

fn plan() {
    for (name, csv) in PLAN_FRONTS {
        report(name, &normalised_front(csv));
    }
}

fn sphere() {
    report("sphere 6-D", &sphere_front(150, 6, 1));
}

fn main() {
    match std::env::args().nth(1).as_deref() {
        Some("plan") => plan(),
        Some("sphere") => sphere(),
        _ => {
            plan();
            sphere();
        }
    }
}
