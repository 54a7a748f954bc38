//! `skyfront plan`: solve a trajectory scenario and write the files and pictures a mission
//! planner needs (docs/plan.md describes every output).
//!
//! With no options it solves the paper's scenario (`Scenario::paper()`, N = 15 nodes) with
//! BB-CMOPSO at the paper's settings (M = 500 particles, reserve sets of 500) for
//! [`DEFAULT_ITERATIONS`] iterations, makes the paper's six choices (Figures 7 and 8) and
//! writes everything to `out/`.

mod build;
mod choice;
mod files;
mod geo;
mod output;
mod plot;
mod report;
#[cfg(test)]
mod sample;
mod scenario_file;
mod summary;

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::bbcmopso::{BbCmopso, BbCmopsoParams};
use skyfront_moo::{
    Budget, Evaluation, Nsga2, Nsga2Params, Optimizer, Population, Problem, Progress, RunResult,
    RunStatus, StepOutcome, Termination, run_with_observer,
};
use skyfront_trajectory::init::{InitialiserParams, initial_population};
use skyfront_trajectory::{Scenario, TrajectoryProblem};

use choice::ChoiceRule;
use report::{PlanReport, RunSettings};

/// Iterations of the default run (after the initial swarm). The paper does not state its
/// iteration count; this one keeps the default run under 10 s on a 2-core machine.
pub const DEFAULT_ITERATIONS: usize = 500;

/// At most this many archives of the history get their (exact) hypervolume computed.
const HYPERVOLUME_CHECKPOINTS: usize = 200;

/// Particles (population) of the default run: the paper's M = 500.
pub const DEFAULT_POPULATION: usize = 500;

/// The optimiser of a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Algorithm {
    /// The paper's BB-CMOPSO (Section 5).
    #[value(name = "bb-cmopso")]
    BbCmopso,
    /// NSGA-II with Deb's constrained dominance.
    #[value(name = "nsga2")]
    Nsga2,
}

impl Algorithm {
    fn name(self) -> &'static str {
        match self {
            Algorithm::BbCmopso => "bb-cmopso",
            Algorithm::Nsga2 => "nsga2",
        }
    }
}

/// Options of `skyfront plan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (.toml or .json, see docs/scenario.md); default: the paper's scenario.
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Optimiser.
    #[arg(long, value_enum, default_value_t = Algorithm::BbCmopso)]
    algorithm: Algorithm,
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
}

/// The decision rules: the command line's if it gives any, else the scenario file's, else the
/// paper's six.
fn decision_rules(
    args: &Args,
    from_file: Option<Vec<ChoiceRule>>,
) -> anyhow::Result<Vec<ChoiceRule>> {
    let mut rules = Vec::new();
    for (k, text) in args.weights.iter().enumerate() {
        rules.push(choice::parse_weights(text, format!("w{}", k + 1))?);
    }
    for (k, text) in args.bounded.iter().enumerate() {
        rules.push(choice::parse_bounded(text, format!("b{}", k + 1))?);
    }
    if args.knee {
        rules.push(ChoiceRule::Knee {
            label: "knee".to_string(),
        });
    }
    if !rules.is_empty() {
        return Ok(rules);
    }
    Ok(from_file.unwrap_or_else(choice::paper_choices))
}

/// An optimiser that records its feasible archive after `init` and every `step`, for the
/// convergence history (the runner's observer sees only counts).
#[derive(Debug)]
struct Recording<O> {
    inner: O,
    archives: Vec<Population>,
}

impl<O> Recording<O> {
    fn record<P: Problem + ?Sized, R: Rng + ?Sized>(&mut self)
    where
        O: Optimizer<P, R>,
    {
        self.archives.push(self.inner.feasible_front());
    }
}

impl<P, R, O> Optimizer<P, R> for Recording<O>
where
    P: Problem + ?Sized,
    R: Rng + ?Sized,
    O: Optimizer<P, R>,
{
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn init(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> skyfront_moo::Result<()> {
        self.inner.init(problem, rng, budget)?;
        self.archives.clear();
        self.record::<P, R>();
        Ok(())
    }
    fn step(
        &mut self,
        problem: &P,
        rng: &mut R,
        budget: &Budget,
    ) -> skyfront_moo::Result<StepOutcome> {
        let outcome = self.inner.step(problem, rng, budget)?;
        self.record::<P, R>();
        Ok(outcome)
    }
    fn population(&self) -> &Population {
        self.inner.population()
    }
    fn evaluations(&self) -> usize {
        self.inner.evaluations()
    }
    fn feasible_front(&self) -> Population {
        self.inner.feasible_front()
    }
    fn archive_len(&self) -> usize {
        self.inner.archive_len()
    }
}

/// A finished optimisation.
struct Solved {
    result: RunResult,
    archives: Vec<Population>,
    progress: Vec<Progress>,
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

/// The initial population of either optimiser. The paper starts its particles in the feasible
/// region (Section 5.2, Step 2): skyfront-trajectory's feasible-biased initialiser, drawn from
/// the run's generator, so that the same seed gives the same start.
fn feasible_start(
    problem: &TrajectoryProblem,
    count: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> anyhow::Result<Vec<Vec<f64>>> {
    Ok(
        initial_population(problem, count, &InitialiserParams::default(), rng)
            .context("building the initial population")?
            .positions,
    )
}

fn solve<O>(
    optimizer: O,
    problem: &TrajectoryProblem,
    rng: &mut Xoshiro256PlusPlus,
    iterations: usize,
) -> anyhow::Result<Solved>
where
    O: Optimizer<TrajectoryProblem, Xoshiro256PlusPlus>,
{
    let mut recording = Recording {
        inner: optimizer,
        archives: Vec::new(),
    };
    let mut progress = Vec::new();
    let bar = progress_bar(iterations);
    let result = run_with_observer(
        &mut recording,
        problem,
        rng,
        &Termination::Generations(iterations + 1),
        |p| {
            progress.push(*p);
            bar.set_position(p.generation as u64);
            bar.set_message(format!(
                "{} evaluations, feasible archive {}",
                p.evaluations, p.archive_len
            ));
            ControlFlow::Continue(())
        },
    );
    bar.finish_and_clear();
    Ok(Solved {
        result: result.context("optimisation failed")?,
        archives: recording.archives,
        progress,
    })
}

/// Everything `run` needs, checked before the optimiser starts.
struct Plan {
    scenario: Scenario,
    rules: Vec<ChoiceRule>,
    geographic_origin: Option<report::GeographicOrigin>,
    threads: usize,
}

fn prepare(args: &Args) -> anyhow::Result<Plan> {
    let (scenario, section) = match &args.scenario {
        None => (Scenario::paper(), scenario_file::PlanSection::default()),
        Some(path) => {
            let file = scenario_file::read_scenario_file(path)?;
            (file.scenario, file.plan)
        }
    };
    let rules = decision_rules(args, section.choices)?;
    let threads = match args.threads {
        Some(0) => anyhow::bail!("--threads must be at least 1"),
        Some(k) => k,
        None => std::thread::available_parallelism().map_or(1, usize::from),
    };
    if args.population == 0 {
        anyhow::bail!("--population must be at least 1");
    }
    Ok(Plan {
        scenario,
        rules,
        geographic_origin: section.geographic_origin,
        threads,
    })
}

/// Solves the plan and assembles the report (no file is written).
fn plan_report(args: &Args, plan: &Plan) -> anyhow::Result<(PlanReport, std::time::Duration)> {
    let problem = TrajectoryProblem::new(plan.scenario.clone()).context("invalid scenario")?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(plan.threads)
        .build()
        .context("cannot start the worker threads")?;
    let started = Instant::now();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(args.seed);
    let solved = pool.install(|| match args.algorithm {
        Algorithm::BbCmopso => {
            let params = BbCmopsoParams {
                swarm_size: args.population,
                feasible_capacity: args.population,
                infeasible_capacity: args.population,
                evaluation: Evaluation::Parallel,
                ..BbCmopsoParams::default()
            };
            let mut optimizer = BbCmopso::new(params).context("invalid BB-CMOPSO settings")?;
            optimizer.initial_positions = feasible_start(&problem, args.population, &mut rng)?;
            solve(optimizer, &problem, &mut rng, args.iterations)
        }
        Algorithm::Nsga2 => {
            let params = Nsga2Params {
                population_size: args.population,
                evaluation: Evaluation::Parallel,
                ..Nsga2Params::default()
            };
            let mut optimizer = Nsga2::new(params).context("invalid NSGA-II settings")?;
            optimizer.initial_positions = feasible_start(&problem, args.population, &mut rng)?;
            solve(optimizer, &problem, &mut rng, args.iterations)
        }
    })?;
    let elapsed = started.elapsed();
    if solved.result.status != RunStatus::Feasible {
        anyhow::bail!(
            "no feasible trajectory found in {} iterations of {} (try more --iterations or a larger --population)",
            args.iterations,
            args.algorithm.name()
        );
    }
    let front = build::pareto_trajectories(&problem, &solved.result.front)?;
    let hypervolumes = pool.install(|| {
        build::hypervolume_history(
            &solved.archives,
            &solved.result.front,
            HYPERVOLUME_CHECKPOINTS,
        )
    })?;
    let convergence = build::convergence(&solved.progress, &hypervolumes);
    let settings = RunSettings {
        algorithm: args.algorithm.name().to_string(),
        population: args.population,
        iterations: args.iterations,
        seed: args.seed,
        archive_capacity: args.population,
        evaluations: solved.result.evaluations as u64,
    };
    let report = build::report(
        &problem,
        settings,
        front,
        &plan.rules,
        convergence,
        plan.geographic_origin,
    )?;
    Ok((report, elapsed))
}

/// The files of a report, by name, in the order they are written.
fn output_files(
    report: &PlanReport,
    rules: &[ChoiceRule],
) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let mut outputs = vec![
        ("front.csv".to_string(), files::front_csv(report)?),
        ("front.json".to_string(), files::front_json(report, rules)?),
        (
            "trajectories.geojson".to_string(),
            files::trajectories_geojson(report)?,
        ),
        ("map.svg".to_string(), plot::map_svg(report)?.into_bytes()),
        (
            "front.svg".to_string(),
            plot::front_svg(report)?.into_bytes(),
        ),
        (
            "profile.svg".to_string(),
            plot::profile_svg(report)?.into_bytes(),
        ),
        (
            "convergence.svg".to_string(),
            plot::convergence_svg(report)?.into_bytes(),
        ),
    ];
    for choice in &report.choices {
        if let Some(index) = choice.index
            && let Some(plan) = files::qgroundcontrol_plan(report, index)?
        {
            outputs.push((format!("mission_{}.plan", choice.label), plan));
        }
    }
    Ok(outputs)
}

/// Runs the subcommand (`main` prints any error as one line naming the problem).
pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let plan = prepare(&args)?;
    // Fail on an unwritable DIR before spending the optimiser's time.
    let mut staging = output::Staging::create(&args.out)?;
    let (report, optimisation) = plan_report(&args, &plan)?;
    let outputs = output_files(&report, &plan.rules)?;
    for (name, bytes) in &outputs {
        staging.write(name, bytes)?;
    }
    staging.commit()?;
    let names: Vec<&str> = outputs.iter().map(|(name, _)| name.as_str()).collect();
    print!(
        "{}",
        summary::summary(
            &report,
            summary::Timings {
                optimisation,
                total: started.elapsed(),
            },
            plan.threads,
            &args.out,
            &names
        )
    );
    Ok(())
}

#[cfg(test)]
mod tests {}

#[cfg(test)]
mod preview {
    /// Writes every output of the sample report to `$SKYFRONT_PREVIEW_DIR` when set, so that a
    /// person can look at the pictures; otherwise just checks they can all be made.
    #[test]
    fn all_outputs_of_the_sample_report_can_be_made() {
        let report = super::sample::sample_report(40, true);
        let outputs = super::output_files(&report, &super::choice::paper_choices()).unwrap();
        assert!(outputs.iter().any(|(name, _)| name == "mission_7a.plan"));
        if let Ok(dir) = std::env::var("SKYFRONT_PREVIEW_DIR") {
            std::fs::create_dir_all(&dir).unwrap();
            for (name, bytes) in &outputs {
                std::fs::write(std::path::Path::new(&dir).join(name), bytes).unwrap();
            }
        }
    }
}
