//! Our side of the NSGA-II comparison with pymoo (`benches/compare/nsga2_pymoo.py`).
//!
//! For BNH and OSY: writes the dense exact front (5,000 points, sampled from the analytic
//! Pareto set) to `<dir>/<problem>_front.csv`, runs NSGA-II (population 100, 250 generations =
//! 25,000 evaluations) for seeds 1..=30, and writes `<dir>/<problem>_skyfront.csv` with the
//! seed, the IGD against the dense front, the wall time and the front size.
//!
//! `cargo run --release -p skyfront-moo --example nsga2_compare -- benches/compare/out`
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

use std::fmt::Write as _;
use std::time::Instant;

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::indicators::inverted_generational_distance;
use skyfront_moo::problems::{self, TestProblem};
use skyfront_moo::{Nsga2, Nsga2Params, Termination, run};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "benches/compare/out".into());
    std::fs::create_dir_all(&dir)?;
    for name in ["bnh", "osy"] {
        let problem = problems::by_name(name)?;
        let problem: &dyn TestProblem = &*problem;
        let reference = problem.reference_front(5_000)?;
        let mut text = String::from("f1,f2\n");
        for f in &reference {
            writeln!(text, "{:?},{:?}", f[0], f[1])?;
        }
        std::fs::write(format!("{dir}/{name}_front.csv"), text)?;

        let mut table = String::from("seed,igd,milliseconds,front_size\n");
        let (mut igds, mut times) = (Vec::new(), Vec::new());
        for seed in 1..=30u64 {
            let start = Instant::now();
            let mut optimizer = Nsga2::new(Nsga2Params::default())?;
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let result = run(
                &mut optimizer,
                problem,
                &mut rng,
                &Termination::Generations(250),
            )?;
            let milliseconds = start.elapsed().as_secs_f64() * 1e3;
            assert_eq!(result.evaluations, 25_000);
            let front: Vec<&[f64]> = result.front.iter().map(|s| s.objectives).collect();
            let igd = inverted_generational_distance(&front, &reference)?;
            writeln!(table, "{seed},{igd:?},{milliseconds:.3},{}", front.len())?;
            igds.push(igd);
            times.push(milliseconds);
        }
        std::fs::write(format!("{dir}/{name}_skyfront.csv"), table)?;
        println!(
            "{name}: IGD mean {:.4} sd {:.4} median {:.4}; time median {:.2} ms, min {:.2} ms",
            mean(&igds),
            sd(&igds),
            median(&igds),
            median(&times),
            times.iter().copied().fold(f64::INFINITY, f64::min)
        );
    }
    Ok(())
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn sd(v: &[f64]) -> f64 {
    let m = mean(v);
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}
