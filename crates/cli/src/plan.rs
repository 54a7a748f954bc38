//! `skyfront plan`: solve a trajectory scenario and write the files and pictures a mission
//! planner needs (docs/plan.md describes every output).
//!
//! With no options it solves the paper's scenario (`Scenario::paper()`, N = 15 nodes) with
//! BB-CMOPSO at the paper's settings (M = 500 particles, reserve sets of 500) for
//! [`skyfront_mission::DEFAULT_GENERATIONS`] generations (500 iterations after the initial swarm), makes the
//! paper's six choices (Figures 7 and 8) and writes everything to `out/`. The work is
//! skyfront-mission's ([`skyfront_mission::Planner`], [`skyfront_mission::output_files`]);
//! this module turns the options into the planner's settings, shows progress and places the
//! files.

mod summary;

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::Context;
use skyfront_mission::{
    AlgorithmKind, ChoiceRule, DEFAULT_CHECKPOINT_EVERY, MAX_GENERATIONS, MissionError, PlanView,
    Planner, StagedDir, output_files,
};
use skyfront_moo::Termination;
use skyfront_moo::bbcmopso::Kernels;
use skyfront_trajectory::Scenario;

/// Options of `skyfront plan`. The run's options (scenario, algorithm, population, reserve,
/// kernels, stopping rule, seed) are taken from the checkpoint with `--resume`; one given
/// then must agree with it.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (.toml or .json, see docs/scenario.md); default: the paper's scenario.
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Optimiser [default: bb-cmopso].
    #[arg(long, value_enum)]
    algorithm: Option<AlgorithmKind>,
    /// Population (swarm) size M [default: 500]; BB-CMOPSO's reserve sets hold as many
    /// trajectories unless `--reserve` says otherwise.
    #[arg(long, value_name = "M")]
    population: Option<usize>,
    /// Capacity of each of BB-CMOPSO's reserve sets (feasible and infeasible)
    /// [default: the population].
    #[arg(long, value_name = "N")]
    reserve: Option<usize>,
    /// Stop after G generations, the initial population being generation 1 [default: 501,
    /// when no other stopping rule is given].
    #[arg(long, value_name = "G", conflicts_with = "iterations")]
    generations: Option<usize>,
    /// Stop after T iterations after the initial population (the paper's T_max): T + 1
    /// generations. The older spelling of `--generations`.
    #[arg(long, value_name = "T")]
    iterations: Option<usize>,
    /// Stop once E evaluations are used (the last generation may be partial).
    #[arg(long, value_name = "E")]
    evaluations: Option<usize>,
    /// Stop at the end of the first generation past this wall time: seconds (90) or hh:mm:ss
    /// (00:01:30). The files then depend on the machine's speed.
    #[arg(long, value_name = "TIME")]
    time: Option<String>,
    /// Seed of the random number generator (same seed, same files) [default: 1].
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Worker threads for evaluation (results do not depend on it); default: all cores.
    #[arg(long, value_name = "K")]
    threads: Option<usize>,
    /// BB-CMOPSO's leader choice and reserve updates: `fast` or `reference` (the paper's rules
    /// as written; slower, the same files bit for bit) [default: fast].
    #[arg(long, value_enum)]
    kernels: Option<Kernels>,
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
    /// one intact) every `--checkpoint-every` generations and after the last; Ctrl-C stops the
    /// run after the generation under way and writes its checkpoint. An existing FILE
    /// is replaced only when it is a checkpoint of this plan (see `--overwrite-checkpoint`).
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// Replace the existing checkpoint FILE even when it is not a checkpoint of this plan
    /// (never a folder, link, FIFO or device, the scenario file, or a file the scenario reads:
    /// its DEM, the DEM's .prj, its zone file).
    #[arg(long)]
    overwrite_checkpoint: bool,
    /// Generations between two checkpoints [default: 50, or the resumed checkpoint's].
    #[arg(long, value_name = "K")]
    checkpoint_every: Option<usize>,
    /// Continue the run checkpointed in FILE with the settings it records (no other option
    /// is needed; one given must agree); the files written are those of the uninterrupted
    /// run. The scenario's DEM, .prj and zone file must be those the checkpointed run read
    /// (their digests are recorded). Checkpoints go on to FILE, or to `--checkpoint` if given.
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

/// The stopping rule the options give (`None`: the default, or the resumed checkpoint's):
/// each of `--generations` (or `--iterations`), `--evaluations` and `--time`, the first that
/// holds stopping the run.
fn stop_rule(args: &Args) -> anyhow::Result<Option<Termination>> {
    use crate::checks::{MAX_EVALUATIONS, at_most};
    let mut rules = Vec::new();
    if let Some(g) = args.generations {
        at_most("--generations", g, MAX_GENERATIONS)?;
        rules.push(Termination::Generations(g));
    }
    if let Some(t) = args.iterations {
        at_most("--iterations", t, MAX_GENERATIONS - 1)?;
        rules.push(Termination::Generations(t + 1));
    }
    if let Some(e) = args.evaluations {
        at_most("--evaluations", e, MAX_EVALUATIONS)?;
        rules.push(Termination::Evaluations(e));
    }
    if let Some(text) = &args.time {
        let time = skyfront_mission::parse_time(text).map_err(|e| match e {
            MissionError::InvalidConfig { reason, .. } => anyhow::anyhow!("--time {reason}"),
            other => other.into(),
        })?;
        rules.push(Termination::WallTime(time));
    }
    Ok(match rules.len() {
        0 => None,
        1 => rules.pop(),
        _ => Some(Termination::AnyOf(rules)),
    })
}

/// The options of the stopping rule given, as typed (for errors).
fn stop_options(args: &Args) -> String {
    let mut given = Vec::new();
    if let Some(g) = args.generations {
        given.push(format!("--generations {g}"));
    }
    if let Some(t) = args.iterations {
        given.push(format!("--iterations {t}"));
    }
    if let Some(e) = args.evaluations {
        given.push(format!("--evaluations {e}"));
    }
    if let Some(t) = &args.time {
        given.push(format!("--time {t}"));
    }
    if given.is_empty() {
        "--generations".to_owned()
    } else {
        given.join(" ")
    }
}

/// A planner's refusal in the options' words: the setting as its option (`--population ...`,
/// `--checkpoint-every ...`), and for a resumed plan the option that disagrees with the
/// checkpoint, with both values.
fn as_options(args: &Args, error: MissionError) -> anyhow::Error {
    match error {
        MissionError::InvalidConfig {
            field: "stop",
            reason,
        } => anyhow::anyhow!("{}: {reason}", stop_options(args)),
        MissionError::InvalidConfig {
            field: "checkpoint_every",
            reason,
        } => anyhow::anyhow!("--checkpoint-every {reason}"),
        MissionError::ResumeConflict {
            path,
            setting,
            checkpoint,
            given,
        } => {
            let option = match setting {
                "scenario" => "--scenario".to_owned(),
                "algorithm" => "--algorithm".to_owned(),
                "population" => "--population".to_owned(),
                "reserve" => "--reserve".to_owned(),
                "kernels" => "--kernels".to_owned(),
                "seed" => "--seed".to_owned(),
                "stopping rule" => stop_options(args),
                other => other.to_owned(),
            };
            let what = if setting == "scenario" {
                format!(
                    "another scenario (its [plan] table aside), {checkpoint}; this one has {given}"
                )
            } else {
                format!("{setting} {checkpoint}, this one has {given}")
            };
            anyhow::anyhow!(
                "{option}: --resume {} was written by a plan with {what}; leave the option out (a resumed plan takes every setting from its checkpoint) or give the checkpoint's",
                path.display()
            )
        }
        other => crate::checks::as_option(other),
    }
}

/// A planner's error for the command line: a scenario's errors (its checks, its terrain, its
/// start and target) name the scenario file, the others the options ([`as_options`]).
fn failure(args: &Args, error: MissionError) -> anyhow::Error {
    let from_scenario = matches!(
        error,
        MissionError::Trajectory(_) | MissionError::Geometry(_)
    );
    match &args.scenario {
        Some(path) if from_scenario => {
            anyhow::Error::from(error).context(format!("scenario file {}", path.display()))
        }
        _ => as_options(args, error),
    }
}

/// The stop of a checkpointed plan by `signal` after `generation`, whose checkpoint is at
/// `checkpoint`; the output folder `out` was left as it was.
fn interrupted(signal: i32, generation: usize, checkpoint: &Path, out: &Path) -> anyhow::Error {
    let name = match signal {
        1 => "SIGHUP",
        2 => "SIGINT",
        15 => "SIGTERM",
        _ => "a signal",
    };
    crate::interrupt::Interrupted::new(
        signal,
        format!(
            "stopped by {name} after generation {generation}: its checkpoint is {}, and {} was left as it was; continue with `skyfront plan --resume {} --out {}`",
            checkpoint.display(),
            out.display(),
            checkpoint.display(),
            out.display()
        ),
    )
    .into()
}

fn progress_bar(generations: Option<usize>) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::with_draw_target(
        generations.map(|g| g as u64),
        indicatif::ProgressDrawTarget::stderr(),
    );
    let template = if generations.is_some() {
        "{spinner} [{elapsed_precise}] {bar:30} generation {pos}/{len}  {msg}  ETA {eta}"
    } else {
        "{spinner} [{elapsed_precise}] generation {pos}  {msg}"
    };
    if let Ok(style) = indicatif::ProgressStyle::with_template(template) {
        bar.set_style(style);
    }
    bar
}

/// Runs the subcommand (`main` prints any error as one line naming the problem).
pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let scenario = match &args.scenario {
        None => None,
        Some(path) => Some(
            Scenario::from_path(path)
                .with_context(|| format!("scenario file {}", path.display()))?,
        ),
    };
    let mut planner = match &args.resume {
        None => Planner::new(scenario.clone().unwrap_or_else(Scenario::paper)),
        Some(from) => {
            let planner = Planner::resume(from)?;
            match &scenario {
                Some(scenario) => planner.scenario(scenario.clone()),
                None => planner,
            }
        }
    };
    if let Some(kind) = args.algorithm {
        planner = planner.algorithm_kind(kind);
    }
    if let Some(population) = args.population {
        crate::checks::at_most("--population", population, crate::checks::MAX_POPULATION)?;
        planner = planner.population(population);
    }
    if let Some(reserve) = args.reserve {
        crate::checks::at_most("--reserve", reserve, crate::checks::MAX_POPULATION)?;
        planner = planner.reserve(reserve);
    }
    if let Some(kernels) = args.kernels {
        planner = planner.kernels(kernels);
    }
    if let Some(stop) = stop_rule(&args)? {
        planner = planner.stop(stop);
    }
    if let Some(seed) = args.seed {
        planner = planner.seed(seed);
    }
    if let Some(threads) = args.threads {
        planner = planner.threads(threads);
    }
    if let Some(rules) = command_line_rules(&args)? {
        planner = planner.choices(rules);
    }
    if let Some(path) = &args.checkpoint {
        planner = planner.checkpoint_to(path);
        if args.resume.is_none() {
            planner = planner.checkpoint_every(DEFAULT_CHECKPOINT_EVERY);
        }
    }
    if let Some(every) = args.checkpoint_every {
        planner = planner.checkpoint_every(every);
    }
    planner = planner.overwrite_checkpoint(args.overwrite_checkpoint);
    let settings = planner.validate().map_err(|e| failure(&args, e))?;
    if let (Some(scenario), Some(checkpoint)) = (&args.scenario, &settings.checkpoint) {
        crate::checks::not_the_scenario(&checkpoint.path, scenario)?;
    }
    // Fail on an unwritable DIR before spending the optimiser's time.
    let mut staging = StagedDir::create(&args.out)?;
    // The run's inputs are never deleted with the folder it replaces, whatever its manifest.
    if let Some(path) = &args.scenario {
        staging.protect(path, "the scenario file (--scenario)")?;
    }
    for (path, what) in skyfront_mission::output::scenario_inputs(&settings.scenario) {
        staging.protect(&path, what)?;
    }
    crate::checks::checkpoints_outside(
        &[
            ("--checkpoint", &args.checkpoint),
            ("--resume", &args.resume),
        ],
        &args.out,
    )?;
    let bar = progress_bar(settings.max_generations());
    // A checkpointed run stops on a signal after the generation under way and writes its
    // checkpoint there (`interrupt`); without a checkpoint a signal ends the process at once.
    let deferral = settings
        .checkpoint
        .as_ref()
        .map(|c| (crate::interrupt::Deferral::start(), c.path.clone()));
    let generation = AtomicUsize::new(0);
    let observer = |view: &PlanView<'_>| {
        let p = view.progress();
        generation.store(p.generation, Ordering::Relaxed);
        bar.set_position(p.generation as u64);
        bar.set_message(format!(
            "{} evaluations, front {}",
            p.evaluations, p.front_len
        ));
        if deferral.is_some() && crate::interrupt::requested().is_some() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let result = planner.observer(observer).run();
    bar.finish_and_clear();
    let result = result.map_err(|error| failure(&args, error))?;
    if let Some((deferral, checkpoint)) = &deferral
        && let Some(signal) = deferral.requested()
    {
        drop(staging);
        return Err(interrupted(
            signal,
            generation.load(Ordering::Relaxed),
            checkpoint,
            &args.out,
        ));
    }
    drop(deferral);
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
