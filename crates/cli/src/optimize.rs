//! `skyfront optimize`: run an optimiser on a named test problem and write the feasible
//! non-dominated set as CSV (`f1,f2,...,x1,x2,...`, one row per solution).

use std::path::PathBuf;

use anyhow::Context;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::bbcmopso::{BbCmopso, BbCmopsoParams, Kernels};
use skyfront_moo::{
    AlgorithmKind, EvaluationMode, Nsga2, Nsga2Params, Optimizer, Problem, RunStatus, Termination,
    problems,
};

/// The random number generator of every `skyfront optimize` run.
type CliRng = Xoshiro256PlusPlus;

/// An optimiser chosen at run time.
type BoxedOptimizer = Box<dyn Optimizer<dyn Problem, CliRng>>;

/// Options of `skyfront optimize`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Test problem: bnh, bnh-paper, osy, srn, tnk, constr, zdt1, zdt2, zdt3, zdt4, zdt6,
    /// dtlz1, dtlz2.
    #[arg(long)]
    pub problem: String,
    /// Optimiser.
    #[arg(long, value_enum, default_value_t = AlgorithmKind::Nsga2)]
    pub algorithm: AlgorithmKind,
    /// Population size (BB-CMOPSO: the swarm size).
    #[arg(long, default_value_t = 100)]
    pub population: usize,
    /// BB-CMOPSO only: capacity of both reserve sets (the paper's potential `M_a`)
    /// [default: 500].
    #[arg(long)]
    pub reserve: Option<usize>,
    /// Number of generations, the initial population being the first [default: 250].
    #[arg(long, conflicts_with = "evaluations")]
    pub generations: Option<usize>,
    /// Evaluation budget instead of a number of generations (the initial population counts).
    #[arg(long)]
    pub evaluations: Option<usize>,
    /// Seed of the random number generator (Xoshiro256++).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Serial or parallel evaluation.
    #[arg(long, value_enum, default_value_t = EvaluationMode::Serial)]
    pub evaluation: EvaluationMode,
    /// BB-CMOPSO only: leader choice and reserve updates, `fast` or `reference` (the paper's
    /// rules as written; slower, the same output bit for bit) [default: fast].
    #[arg(long, value_enum)]
    pub kernels: Option<Kernels>,
    /// Output CSV file. An existing file is replaced only when it is a front CSV of
    /// `skyfront optimize` (its header `f1,..,fM,x1,..,xN`), or with `--overwrite`.
    #[arg(long)]
    pub output: PathBuf,
    /// Replace an existing `--output` file even when it is not a front CSV of this command.
    #[arg(long)]
    pub overwrite: bool,
}

/// Builds the chosen optimiser.
fn build_optimizer(args: &Args) -> anyhow::Result<BoxedOptimizer> {
    let evaluation = args.evaluation;
    if args.reserve.is_some() && args.algorithm != AlgorithmKind::BbCmopso {
        anyhow::bail!("--reserve applies to bb-cmopso only (NSGA-II has no reserve sets)");
    }
    // As `plan` refuses it: NSGA-II has one implementation, so `--kernels reference` would
    // silently run what the user did not ask for.
    if args.kernels == Some(Kernels::Reference) && args.algorithm != AlgorithmKind::BbCmopso {
        anyhow::bail!(
            "--kernels reference applies to bb-cmopso only (NSGA-II has one implementation)"
        );
    }
    let reserve = args
        .reserve
        .unwrap_or(BbCmopsoParams::paper_table1().feasible_capacity);
    Ok(match args.algorithm {
        AlgorithmKind::Nsga2 => Box::new(Nsga2::new(Nsga2Params {
            population_size: args.population,
            evaluation,
            ..Nsga2Params::default()
        })?),
        AlgorithmKind::BbCmopso => Box::new(BbCmopso::new(BbCmopsoParams {
            swarm_size: args.population,
            feasible_capacity: reserve,
            infeasible_capacity: reserve,
            evaluation,
            kernels: args.kernels.unwrap_or(Kernels::Fast),
            ..BbCmopsoParams::paper_table1()
        })?),
    })
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    use crate::checks::{MAX_EVALUATIONS, MAX_ITERATIONS, MAX_POPULATION, at_most};
    at_most("--population", args.population, MAX_POPULATION)?;
    at_most("--reserve", args.reserve.unwrap_or(0), MAX_POPULATION)?;
    at_most(
        "--generations",
        args.generations.unwrap_or(0),
        MAX_ITERATIONS,
    )?;
    at_most(
        "--evaluations",
        args.evaluations.unwrap_or(0),
        MAX_EVALUATIONS,
    )?;
    let problem = problems::by_name(&args.problem)?;
    let problem: &dyn Problem = &*problem;
    let termination = match args.evaluations {
        Some(evaluations) => Termination::Evaluations(evaluations),
        None => Termination::Generations(args.generations.unwrap_or(250)),
    };
    termination.validate()?;
    let mut optimizer = build_optimizer(&args)?;
    // Fail on an unwritable output before the run; the file itself is written to a
    // temporary sibling and renamed, so an existing file survives a crash or a kill.
    crate::checks::writable_file(&args.output)?;
    crate::checks::replaceable_front(&args.output, args.overwrite)?;
    let mut rng = CliRng::seed_from_u64(args.seed);
    let result = skyfront_moo::run(&mut *optimizer, problem, &mut rng, &termination)?;
    let mut bytes = Vec::new();
    result.front.write_csv(&mut bytes)?;
    skyfront_moo::write_bytes_atomically(&args.output, &bytes)
        .with_context(|| format!("cannot write {}", args.output.display()))?;
    let mut report = format!(
        "algorithm: {}\nproblem: {}\nevaluations: {}\ngenerations: {}\nwall time: {:.3} ms\n",
        result.algorithm,
        args.problem,
        result.evaluations,
        result.generations,
        result.elapsed.as_secs_f64() * 1e3
    );
    report += &match result.status {
        RunStatus::Feasible => format!(
            "front: {} feasible non-dominated solutions written to {}\n",
            result.front.len(),
            args.output.display()
        ),
        _ => format!(
            "front: no feasible solution found; the {} least-violating solutions (violation {}) written to {}\n",
            result.front.len(),
            result.front.min_violation().unwrap_or(f64::NAN),
            args.output.display()
        ),
    };
    crate::stdout::print(&report)
}
