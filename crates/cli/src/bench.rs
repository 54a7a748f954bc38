//! `skyfront bench`: the paper's Table 1 comparison (BB-CMOPSO against NSGA-II on BNH and OSY),
//! a thin shell over [`skyfront_moo::benchmark`]: the options become a
//! [`BenchmarkConfig`], the library runs it (on `--threads` worker threads; the report does not
//! depend on them) with a progress bar, the Markdown report goes to stdout, and with `--out`
//! the files go into DIR through skyfront-mission's staged output folder ([`StagedDir`]):
//! `runs.csv`, `results.json`, `PROBLEM.svg` and `PROBLEM-gd-vs-k.svg` per problem
//! ([`skyfront_mission::plot`]). Timings are printed on stderr only, so that every output is
//! byte-identical for the same options.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use skyfront_mission::StagedDir;
use skyfront_moo::bbcmopso::{AngleSpace, InitialSwarmKind};
use skyfront_moo::benchmark::{self, BenchmarkConfig, BenchmarkReport};
use skyfront_moo::{AlgorithmKind, MooError};

/// One entry of `--set-sizes`: a size, or `none`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SetSize {
    /// Skip the section.
    None,
    /// A set size of at least 2.
    Size(usize),
}

fn parse_set_size(text: &str) -> std::result::Result<SetSize, String> {
    if text == "none" {
        return Ok(SetSize::None);
    }
    match text.parse::<usize>() {
        Ok(k) if k >= 2 => Ok(SetSize::Size(k)),
        _ => Err(format!(
            "a set size is an integer of at least 2 or \"none\", got {text:?}"
        )),
    }
}

/// Options of `skyfront bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Evaluations per run (the initial population included).
    #[arg(long, default_value_t = 25_000)]
    pub evaluations: usize,
    /// Independent runs per problem and algorithm.
    #[arg(long, default_value_t = 30)]
    pub runs: usize,
    /// Problems, comma-separated (names as `skyfront optimize --problem`).
    #[arg(long, value_delimiter = ',', default_value = "bnh-paper,bnh,osy")]
    pub problems: Vec<String>,
    /// Algorithms, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "bb-cmopso,nsga2")]
    pub algorithms: Vec<AlgorithmKind>,
    /// Population (NSGA-II) and swarm size (BB-CMOPSO).
    #[arg(long, default_value_t = 100)]
    pub population: usize,
    /// Capacity of both BB-CMOPSO reserve sets (the paper's potential `M_a`, Section 6).
    #[arg(long, default_value_t = 500)]
    pub reserve: usize,
    /// BB-CMOPSO's initial swarm (Step 2): uniform in the box, or feasible by rejection
    /// sampling (every sample an evaluation, at most `--initial-samples`).
    #[arg(long, value_enum, default_value_t = InitialSwarmKind::Uniform)]
    pub initial_swarm: InitialSwarmKind,
    /// BB-CMOPSO: the probability of a Gaussian coordinate in Eq. (67) (the paper's 0.5).
    #[arg(long, default_value_t = 0.5)]
    pub gaussian_probability: f64,
    /// BB-CMOPSO: `lambda_1` of rule (b)'s sparse-area test (the default 1).
    #[arg(long, default_value_t = 1.0)]
    pub sparse_factor: f64,
    /// Bound on the rejection samples of `--initial-swarm feasible`.
    #[arg(long, default_value_t = 5_000)]
    pub initial_samples: usize,
    /// Set sizes k of the GD-against-k section: BB-CMOPSO with reserves of k and NSGA-II with
    /// a population of k, the other settings as above ("none" skips the section).
    #[arg(long, value_delimiter = ',', default_value = "50,100,200,500,1000", value_parser = parse_set_size)]
    pub set_sizes: Vec<SetSize>,
    /// Base seed: run r uses seed + r.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Points sampled on each analytic reference front.
    #[arg(long, default_value_t = 10_000)]
    pub reference_points: usize,
    /// BB-CMOPSO's leader-angle frame.
    #[arg(long, value_enum, default_value_t = AngleSpace::Raw)]
    pub angle_space: AngleSpace,
    /// Worker threads (0: all cores). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Directory for runs.csv, results.json and one SVG per problem (created if missing).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Record every finished run in FILE (rewritten atomically, at most twice a second and at
    /// the end), and skip the runs FILE already holds: a killed benchmark run again with the
    /// same options and FILE resumes where it stopped, with the report of an uninterrupted
    /// one. A FILE of other options is refused.
    #[arg(long, value_name = "FILE")]
    pub checkpoint: Option<PathBuf>,
}

impl Args {
    /// The library configuration of these options.
    pub fn config(&self) -> BenchmarkConfig {
        BenchmarkConfig {
            problems: self.problems.clone(),
            algorithms: self.algorithms.clone(),
            runs: self.runs,
            evaluations: self.evaluations,
            population: self.population,
            reserve: self.reserve,
            initial_swarm: self.initial_swarm.with_max_samples(self.initial_samples),
            gaussian_probability: self.gaussian_probability,
            sparse_factor: self.sparse_factor,
            angle_space: self.angle_space,
            set_sizes: self
                .set_sizes
                .iter()
                .filter_map(|s| match s {
                    SetSize::Size(k) => Some(*k),
                    SetSize::None => None,
                })
                .collect(),
            seed: self.seed,
            reference_points: self.reference_points,
        }
    }
}

/// The option of a configuration field, for the library's errors that name one.
fn option_of(field: &str) -> Option<&'static str> {
    Some(match field {
        "runs" => "--runs",
        "seed" => "--seed",
        "evaluations" => "--evaluations",
        "population" => "--population",
        "reserve" => "--reserve",
        "reference_points" => "--reference-points",
        "set_sizes" => "--set-sizes",
        "problems" => "--problems",
        "algorithms" => "--algorithms",
        "gaussian_probability" => "--gaussian-probability",
        "sparse_factor" => "--sparse-factor",
        // The bound of the feasible initial swarm's rejection sampling.
        "initial_swarm" => "--initial-samples",
        _ => return None,
    })
}

/// A library error in the words of the command line: a bad field as its option.
fn in_options(error: MooError) -> anyhow::Error {
    match error {
        MooError::InvalidParameter { name, reason } => match option_of(name) {
            Some(option) => anyhow::anyhow!("{option} {reason}"),
            None => MooError::InvalidParameter { name, reason }.into(),
        },
        other => other.into(),
    }
}

/// The files of `--out`, by name, in the order they are written.
fn output_files(report: &BenchmarkReport) -> Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::new();
    let mut csv = Vec::new();
    report.write_runs_csv(&mut csv)?;
    files.push(("runs.csv".to_owned(), csv));
    files.push((
        "results.json".to_owned(),
        serde_json::to_string_pretty(report)?.into_bytes(),
    ));
    for problem in &report.problems {
        if let Some(svg) = skyfront_mission::plot::benchmark_front_svg(report, problem)? {
            files.push((format!("{problem}.svg"), svg.into_bytes()));
        }
        if let Some(svg) = skyfront_mission::plot::benchmark_set_size_svg(report, problem)? {
            files.push((format!("{problem}-gd-vs-k.svg"), svg.into_bytes()));
        }
    }
    Ok(files)
}

/// Whether the file `name` at `path`, in a `--out` folder without a manifest (of a version
/// before it, or copied without it), is recognisably one `skyfront bench` wrote, by its
/// contents: `runs.csv` whose first line is [`benchmark::RUNS_CSV_HEADER`], `results.json`
/// that reads whole as a [`BenchmarkReport`], an SVG with skyfront's mark
/// ([`skyfront_mission::output::is_skyfront_svg`]). Anything else, a user's `logo.svg`
/// included, is not, and the folder is refused.
fn is_previous_bench_output(name: &str, path: &std::path::Path) -> bool {
    use skyfront_mission::output;
    match name {
        "runs.csv" => output::first_line(path).is_some_and(|l| l == benchmark::RUNS_CSV_HEADER),
        "results.json" => output::read_json_document::<BenchmarkReport>(path).is_some(),
        _ => name.ends_with(".svg") && !name.starts_with('.') && output::is_skyfront_svg(path),
    }
}

/// Runs the subcommand.
///
/// # Errors
/// Bad options, unknown problems, failing runs, or unwritable output files.
pub fn run(args: Args) -> Result<()> {
    let config = args.config();
    config.validate().map_err(in_options)?;
    crate::checks::threads(args.threads)?;
    // Staged before the run, so that a DIR that cannot be written fails at once.
    let staging = args
        .out
        .as_deref()
        .map(|dir| StagedDir::create_recognising(dir, is_previous_bench_output))
        .transpose()?;
    if let Some(dir) = &args.out {
        crate::checks::checkpoints_outside(&[("--checkpoint", &args.checkpoint)], dir)?;
    }
    let start = Instant::now();
    let progress = if args.quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(config.job_count() as u64);
        if let Ok(style) =
            ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} runs, eta {eta}")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    };
    let observer = |_: &benchmark::JobFinished<'_>| progress.inc(1);
    let compute = || match &args.checkpoint {
        None => benchmark::run(&config, &observer),
        Some(path) => benchmark::run_with_journal(&config, path, &observer),
    };
    let report = if args.threads == 0 {
        compute()
    } else {
        rayon::ThreadPoolBuilder::new()
            .num_threads(args.threads)
            .build()
            .context("cannot start the worker threads")?
            .install(compute)
    }
    .map_err(in_options)?;
    progress.finish_and_clear();
    crate::stdout::print(&report.markdown())?;
    if let (Some(mut staging), Some(dir)) = (staging, &args.out) {
        let mut written = Vec::new();
        for (name, bytes) in output_files(&report)? {
            staging.write(&name, &bytes)?;
            written.push(name);
        }
        staging.commit()?;
        // The files themselves, as `plan` lists them: with `--set-sizes none` there is no
        // GD-against-k plot to announce.
        crate::stdout::eprint(&format!(
            "wrote {}: {}\n",
            dir.display(),
            written.join(", ")
        ));
    }
    crate::stdout::eprint(&format!(
        "{} runs in {:.1} s\n",
        report.run_records.len() + report.set_size_records.len(),
        start.elapsed().as_secs_f64()
    ));
    Ok(())
}
