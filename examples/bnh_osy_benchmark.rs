//! The paper's Table 1 in miniature: BB-CMOPSO at the paper's settings (swarm 100, reserve sets
//! of 500: `BbCmopsoParams::paper_table1`) against NSGA-II (population 100) on BNH (the paper's
//! box) and OSY, 25,000 evaluations per run, GD (Definition 18) and IGD with a Wilcoxon
//! rank-sum test. GD favours the larger set: `skyfront bench` adds the equal-size comparison.
//!
//! `cargo run --release --example bnh_osy_benchmark [RUNS]` (default 10 runs; `skyfront bench`
//! is the full version with 30 runs, more indicators, files and plots).
#![allow(clippy::print_stdout)]

use anyhow::Result;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::bbcmopso::{BbCmopso, BbCmopsoParams};
use skyfront_moo::indicators::{generational_distance_paper, inverted_generational_distance};
use skyfront_moo::problems;
use skyfront_moo::stats::{RankSumMethod, rank_sum_test, summarize};
use skyfront_moo::{Nsga2, Nsga2Params, RunResult, RunStatus, Termination, run};

/// GD and IGD of a run's feasible front (None when nothing feasible was found).
fn indicators(result: &RunResult, reference: &[Vec<f64>]) -> Result<Option<(f64, f64)>> {
    if result.status != RunStatus::Feasible {
        return Ok(None);
    }
    let front: Vec<&[f64]> = (0..result.front.len())
        .map(|i| result.front.objectives(i))
        .collect();
    Ok(Some((
        generational_distance_paper(&front, reference)?,
        inverted_generational_distance(&front, reference)?,
    )))
}

fn main() -> Result<()> {
    let runs: u64 = match std::env::args().nth(1) {
        Some(text) => text.parse()?,
        None => 10,
    };
    let termination = Termination::Evaluations(25_000);
    println!("| problem | algorithm | GD mean | GD median | IGD mean | IGD median |");
    println!("|---|---|---:|---:|---:|---:|");
    for name in ["bnh-paper", "osy"] {
        let problem = problems::by_name(name)?;
        let reference = problem.reference_front(10_000)?;
        // samples[algorithm] = (GD values, IGD values)
        let mut samples = [(Vec::new(), Vec::new()), (Vec::new(), Vec::new())];
        for seed in 1..=runs {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut bb = BbCmopso::new(BbCmopsoParams::paper_table1())?;
            let result = run(&mut bb, problem.as_ref(), &mut rng, &termination)?;
            if let Some((gd, igd)) = indicators(&result, &reference)? {
                samples[0].0.push(gd);
                samples[0].1.push(igd);
            }
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut nsga2 = Nsga2::new(Nsga2Params::default())?;
            let result = run(&mut nsga2, problem.as_ref(), &mut rng, &termination)?;
            if let Some((gd, igd)) = indicators(&result, &reference)? {
                samples[1].0.push(gd);
                samples[1].1.push(igd);
            }
        }
        for (label, (gd, igd)) in ["bb-cmopso", "nsga2"].iter().zip(&samples) {
            let (gd, igd) = (summarize(gd)?, summarize(igd)?);
            println!(
                "| {name} | {label} | {:.5} | {:.5} | {:.4} | {:.4} |",
                gd.mean, gd.median, igd.mean, igd.median
            );
        }
        let gd_test = rank_sum_test(&samples[0].0, &samples[1].0, RankSumMethod::Auto)?;
        let igd_test = rank_sum_test(&samples[0].1, &samples[1].1, RankSumMethod::Auto)?;
        println!(
            "| {name} | rank-sum p | {:.2e} | | {:.2e} | |",
            gd_test.p_value, igd_test.p_value
        );
    }
    Ok(())
}
