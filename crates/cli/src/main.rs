//! `skyfront`: the command-line tool of the skyfront workspace.
//!
//! Each subcommand lives in its own module with its own clap `Args` struct and a `run` function.
#![allow(clippy::print_stdout, clippy::print_stderr)]

use clap::{Parser, Subcommand};

mod bench;
mod eval;
mod optimize;
mod plan;
mod scenario;

/// Multi-objective UAV trajectory planning under uncertainty.
#[derive(Debug, Parser)]
#[command(name = "skyfront", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Optimise a test problem and write its feasible non-dominated set as CSV.
    Optimize(optimize::Args),
    /// Compare BB-CMOPSO with NSGA-II on BNH and OSY (the paper's Table 1, and more).
    Bench(bench::Args),
    /// Plan UAV trajectories on a scenario: Pareto set, chosen trajectories, files and pictures.
    Plan(plan::Args),
    /// Evaluate one trajectory of a scenario and print objectives and constraints as JSON.
    Eval(eval::Args),
    /// Print a built-in scenario (TOML by default), ready to edit.
    Scenario(scenario::Args),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Optimize(args) => optimize::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Plan(args) => plan::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Scenario(args) => scenario::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
