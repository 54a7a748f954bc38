//! `skyfront plan`: solve a trajectory scenario and write the files and pictures a mission
//! planner needs (docs/plan.md describes every output).
//!
//! With no options it solves the paper's scenario (`Scenario::paper()`, N = 15 nodes) with
//! BB-CMOPSO at the paper's settings (M = 500 particles, reserve sets of 500) for
//! [`DEFAULT_ITERATIONS`] iterations, makes the paper's six choices (Figures 7 and 8) and
//! writes everything to `out/`. The work is skyfront-mission's ([`skyfront_mission::plan`],
//! [`skyfront_mission::output_files`]); this module parses the options, shows progress and
//! places the files.

mod summary;

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use skyfront_mission::{
    AlgorithmKind, Checkpointing, ChoiceRule, DEFAULT_CHECKPOINT_EVERY, DEFAULT_ITERATIONS,
    DEFAULT_POPULATION, PlanConfig, StagedDir, output_files,
};
use skyfront_moo::bbcmopso::Kernels;
use skyfront_trajectory::Scenario;

/// Options of `skyfront plan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (.toml or .json, see docs/scenario.md); default: the paper's scenario.
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Optimiser.
    #[arg(long, value_enum, default_value_t = AlgorithmKind::BbCmopso)]
    algorithm: AlgorithmKind,
    /// Population (swarm) size M; the archive holds as many trajectories.
    #[arg(long, value_name = "M", default_value_t = DEFAULT_POPULATION)]
    population: usize,
    /// Iterations T after the initial population.
    #[arg(long, value_name = "T", default_value_t = DEFAULT_ITERATIONS)]
    iterations: usize,
    /// Seed of the random number generator (same seed, same files).
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    /// Worker threads for evaluation (results do not depend on it); default: all cores.
    #[arg(long, value_name = "K")]
    threads: Option<usize>,
    /// BB-CMOPSO's leader choice and reserve updates: `fast` or `reference` (the paper's rules
    /// as written; slower, the same files bit for bit).
    #[arg(long, value_enum, default_value_t = Kernels::Fast)]
    kernels: Kernels,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// A weighted choice (Figure 7): six weights of E f1, sigma f1, E f2, sigma f2, E f3,
    /// sigma f3. Repeatable; any choice option replaces the default choices.
    #[arg(long, value_name = "W1,..,W6")]
    weights: Vec<String>,
    /// A bounded choice (Figure 8): "MINIMISED: OBJECTIVE<=VALUE, ..." with objectives E_f1,
    /// sigma_f1, E_f2, sigma_f2, E_f3, sigma_f3, e.g. "E_f3: E_f1<=1000, E_f2<=500". Repeatable.
    #[arg(long, value_name = "RULE")]
    bounded: Vec<String>,
    /// Also choose the knee point of the front.
    #[arg(long)]
    knee: bool,
    /// Write a checkpoint of the run to FILE (atomically: a crash or kill leaves the previous
    /// one intact) every `--checkpoint-every` iterations and after the last. An existing FILE
    /// is replaced only when it is a checkpoint of this plan (see `--overwrite-checkpoint`).
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// Replace the existing checkpoint FILE even when it is not a checkpoint of this plan
    /// (never a folder, link, FIFO or device, the scenario file or its terrain).
    #[arg(long)]
    overwrite_checkpoint: bool,
    /// Iterations between two checkpoints.
    #[arg(long, value_name = "K", default_value_t = DEFAULT_CHECKPOINT_EVERY)]
    checkpoint_every: usize,
    /// Continue the run checkpointed in FILE (give the same scenario and run options); the
    /// files written are those of the uninterrupted run. Checkpoints go on to FILE, or to
    /// `--checkpoint` if given.
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
}

/// The command line's decision rules (labels `w1`.., `b1`.., `knee`); `None` when it gives
/// none, so that the scenario's `[plan]` choices (else the paper's six) apply.
fn command_line_rules(args: &Args) -> anyhow::Result<Option<Vec<ChoiceRule>>> {
    let mut rules = Vec::new();
    for (k, text) in args.weights.iter().enumerate() {
        rules.push(
            ChoiceRule::parse_weights(format!("w{}", k + 1), text)
                .with_context(|| format!("--weights {text:?}"))?,
        );
    }
    for (k, text) in args.bounded.iter().enumerate() {
        rules.push(
            ChoiceRule::parse_bounded(format!("b{}", k + 1), text)
                .with_context(|| format!("--bounded {text:?}"))?,
        );
    }
    if args.knee {
        rules.push(ChoiceRule::Knee {
            label: "knee".to_string(),
        });
    }
    Ok((!rules.is_empty()).then_some(rules))
}

fn progress_bar(iterations: usize) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(iterations as u64 + 1),
        indicatif::ProgressDrawTarget::stderr(),
    );
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {bar:30} iteration {pos}/{len}  {msg}  ETA {eta}",
    ) {
        bar.set_style(style);
    }
    bar
}

/// Runs the subcommand (`main` prints any error as one line naming the problem).
pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let scenario = match &args.scenario {
        None => Scenario::paper(),
        Some(path) => Scenario::from_path(path)
            .with_context(|| format!("scenario file {}", path.display()))?,
    };
    let config = PlanConfig {
        algorithm: args.algorithm,
        population: args.population,
        iterations: args.iterations,
        seed: args.seed,
        threads: args.threads,
        choices: command_line_rules(&args)?,
        kernels: args.kernels,
    };
    config.validate().map_err(crate::checks::as_option)?;
    if let Some(path) = &args.scenario {
        scenario
            .validate()
            .with_context(|| format!("scenario file {}", path.display()))?;
    }
    config
        .validate_for(&scenario)
        .map_err(crate::checks::as_option)?;
    let checkpoints = args
        .checkpoint
        .as_ref()
        .or(args.resume.as_ref())
        .map(|path| {
            Checkpointing::new(path, args.checkpoint_every)
                .map(|c| c.overwriting(args.overwrite_checkpoint))
        })
        .transpose()?;
    if let (Some(scenario), Some(checkpoints)) = (&args.scenario, &checkpoints) {
        crate::checks::not_the_scenario(&checkpoints.path, scenario)?;
    }
    // Fail on an unwritable DIR before spending the optimiser's time.
    let mut staging = StagedDir::create(&args.out)?;
    crate::checks::checkpoints_outside(
        &[
            ("--checkpoint", &args.checkpoint),
            ("--resume", &args.resume),
        ],
        &args.out,
    )?;
    let bar = progress_bar(args.iterations);
    let observer = |p: &skyfront_moo::Progress| {
        bar.set_position(p.generation as u64);
        bar.set_message(format!(
            "{} evaluations, feasible archive {}",
            p.evaluations, p.front_len
        ));
        ControlFlow::Continue(())
    };
    let result = match &args.resume {
        None => {
            skyfront_mission::plan_checkpointed(&scenario, &config, checkpoints.as_ref(), observer)
        }
        Some(from) => {
            skyfront_mission::resume_plan(&scenario, &config, from, checkpoints.as_ref(), observer)
        }
    };
    bar.finish_and_clear();
    let result = result.map_err(|error| {
        // A scenario's errors found while building the problem (its terrain, its start and
        // target) name the scenario file.
        let from_scenario = matches!(
            error,
            skyfront_mission::MissionError::Trajectory(_)
                | skyfront_mission::MissionError::Geometry(_)
        );
        match &args.scenario {
            Some(path) if from_scenario => {
                anyhow::Error::from(error).context(format!("scenario file {}", path.display()))
            }
            _ => anyhow::Error::from(error),
        }
    })?;
    let outputs = output_files(&result)?;
    for file in &outputs {
        staging.write(&file.name, &file.bytes)?;
    }
    staging.commit()?;
    let names: Vec<&str> = outputs.iter().map(|file| file.name.as_str()).collect();
    crate::stdout::print_for_terminal(&summary::summary(
        &result,
        summary::Timings {
            optimisation: result.optimisation_time,
            total: started.elapsed(),
        },
        &args.out,
        &names,
    ))
}
