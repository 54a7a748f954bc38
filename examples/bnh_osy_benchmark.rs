//! The paper's Table 1 in miniature, as one library call: BB-CMOPSO at the paper's settings
//! (swarm 100, reserve sets of 500: `BbCmopsoParams::paper_table1`) against NSGA-II
//! (population 100) on BNH (the paper's box) and OSY, 25,000 evaluations per run, with the
//! equal-size comparison and Wilcoxon rank-sum tests (`skyfront_moo::benchmark`).
//!
//! `cargo run --release --example bnh_osy_benchmark [RUNS]` (default 10 runs; `skyfront bench`
//! is the same call with 30 runs, GD against the set size, files and plots).
#![allow(clippy::print_stdout, clippy::print_stderr)]

use anyhow::Result;
use skyfront::moo::benchmark::{self, BenchmarkConfig, Indicator};

fn main() -> Result<()> {
    let runs: usize = match std::env::args().nth(1) {
        Some(text) => text.parse()?,
        None => 10,
    };
    let config = BenchmarkConfig {
        problems: vec!["bnh-paper".into(), "osy".into()],
        runs,
        set_sizes: Vec::new(),
        ..BenchmarkConfig::default()
    };
    let total = config.job_count();
    let report = benchmark::run(&config, &|job| {
        eprint!("\r{}/{total} runs", job.finished);
    })?;
    eprintln!();
    println!("| problem | algorithm | GD mean | GD median | IGD mean | IGD median |");
    println!("|---|---|---:|---:|---:|---:|");
    for summary in report
        .summaries
        .iter()
        .filter(|s| s.indicator == Indicator::Gd)
    {
        let igd = report.summaries.iter().find(|s| {
            s.problem == summary.problem
                && s.algorithm == summary.algorithm
                && s.indicator == Indicator::Igd
        });
        let (Some(gd), Some(igd)) = (summary.summary, igd.and_then(|s| s.summary)) else {
            continue;
        };
        println!(
            "| {} | {} | {:.5} | {:.5} | {:.4} | {:.4} |",
            summary.problem, summary.algorithm, gd.mean, gd.median, igd.mean, igd.median
        );
    }
    println!("\nThe whole report:\n\n{}", report.markdown());
    Ok(())
}
