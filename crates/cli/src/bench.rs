//! `skyfront bench`: the paper's Table 1 comparison (BB-CMOPSO against NSGA-II on BNH and OSY),
//! in three sections per problem:
//!
//! - (a) Table 1 as the paper ran it: BB-CMOPSO with a swarm of `--population` and both
//!   reserve sets of `--reserve` (the paper's 500), NSGA-II with a population of
//!   `--population` (100); GD and SP best / worst / mean with the paper's figures beside ours,
//!   then every indicator with its rank-sum tests;
//! - (b) an equal-size comparison: per seed, both final sets cut to
//!   `min(--population, |A|, |B|)` points by the same iterative crowding truncation
//!   ([`crowding_truncation`]), then GD, IGD and normalised hypervolume with rank-sum tests
//!   (GD of Definition 18 divides by the set size, so sets of 500 and 100 are not comparable);
//! - (c) GD against the set size k (`--set-sizes`, default 50, 100, 200, 500, 1000):
//!   BB-CMOPSO with reserves of k and NSGA-II with a population of k, with the mean
//!   root-mean-square distance `GD sqrt(k)` beside the GD, in a table and an SVG.
//!
//! Every (problem, algorithm, size, run) is an independent job: run `r` (0-based) of every
//! problem, algorithm and size is seeded with `Xoshiro256PlusPlus::seed_from_u64(seed + r)`
//! (wrapping; `seed_from_u64` spreads neighbouring seeds through SplitMix64), so the two
//! algorithms meet the same seeds ("the initial population is set at the same potential",
//! Section 5.3.3) and any run can be repeated alone. Jobs run in parallel on rayon; each is a
//! pure function of its seed and the results are collected in job order, so every output file
//! is byte-identical to a serial run (`--threads 1`). Timings are printed on stderr only, for
//! the same reason.
//!
//! Indicators, per run, of the run's feasible non-dominated set against `--reference-points`
//! points of the problem's analytic front: GD of Definition 18 (`sqrt(sum d_i^2) / k`), SP of
//! Definition 17 (Schott's spacing), IGD (mean distance from the reference points to the set)
//! and the normalised hypervolume (the set's hypervolume over the reference front's, with the
//! reference point at the reference front's nadir plus 10 % of its range in each objective).
//! A run that finds no feasible solution gets no indicator values and is counted apart.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use skyfront_moo::bbcmopso::{AngleSpace, BbCmopso, BbCmopsoParams, InitialSwarm};
use skyfront_moo::indicators::{
    crowding_truncation, generational_distance_paper, inverted_generational_distance,
    normalized_hypervolume, spacing,
};
use skyfront_moo::nsga2::{Nsga2, Nsga2Params};
use skyfront_moo::problems::{self, TestProblem};
use skyfront_moo::stats::{RankSumMethod, Summary, rank_sum_test, summarize};
use skyfront_moo::{Population, RunResult, RunStatus, Termination};

/// The algorithms `skyfront bench` can compare: the workspace's one optimiser enum.
pub use skyfront_moo::AlgorithmKind as Algorithm;

/// Frame of BB-CMOPSO's leader angle (Definition 16).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum AngleArg {
    /// Raw objective vectors (the paper).
    Raw,
    /// Objectives normalised by the swarm's and reserve set's ideal point and ranges.
    Normalised,
}

/// BB-CMOPSO's initial swarm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitialArg {
    /// Uniform in the box.
    Uniform,
    /// Feasible, by rejection sampling.
    Feasible,
}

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
    pub algorithms: Vec<Algorithm>,
    /// Population (NSGA-II) and swarm size (BB-CMOPSO).
    #[arg(long, default_value_t = 100)]
    pub population: usize,
    /// Capacity of both BB-CMOPSO reserve sets (the paper's potential `M_a`, Section 6).
    #[arg(long, default_value_t = 500)]
    pub reserve: usize,
    /// BB-CMOPSO's initial swarm (Step 2): uniform in the box, or feasible by rejection
    /// sampling (every sample an evaluation, at most `--initial-samples`).
    #[arg(long, value_enum, default_value_t = InitialArg::Uniform)]
    pub initial_swarm: InitialArg,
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
    #[arg(long, value_enum, default_value_t = AngleArg::Raw)]
    pub angle_space: AngleArg,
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

/// The indicators of one run (`None` when the run found no feasible solution, or the indicator
/// is undefined, as SP for a single point).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Indicators {
    /// GD of Definition 18.
    pub gd: Option<f64>,
    /// SP of Definition 17.
    pub sp: Option<f64>,
    /// IGD.
    pub igd: Option<f64>,
    /// Normalised hypervolume.
    pub hv: Option<f64>,
}

/// One run's record.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunRecord {
    /// Problem name.
    pub problem: String,
    /// Algorithm.
    pub algorithm: Algorithm,
    /// Run index (0-based).
    pub run: usize,
    /// Seed of the run's generator.
    pub seed: u64,
    /// Evaluations used.
    pub evaluations: usize,
    /// Whether a feasible solution was found.
    pub feasible: bool,
    /// Size of the final feasible non-dominated set.
    pub front_size: usize,
    /// Indicator values.
    #[serde(flatten)]
    pub indicators: Indicators,
    /// The final feasible non-dominated set (objective vectors).
    pub front: Vec<Vec<f64>>,
}

/// The four indicators, for iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Indicator {
    /// GD (Definition 18), smaller is better.
    Gd,
    /// SP (Definition 17), smaller is better.
    Sp,
    /// IGD, smaller is better.
    Igd,
    /// Normalised hypervolume, larger is better.
    Hv,
}

impl Indicator {
    const ALL: [Indicator; 4] = [Self::Gd, Self::Sp, Self::Igd, Self::Hv];
    const EQUAL_SIZE: [Indicator; 3] = [Self::Gd, Self::Igd, Self::Hv];

    fn label(self) -> &'static str {
        match self {
            Self::Gd => "GD",
            Self::Sp => "SP",
            Self::Igd => "IGD",
            Self::Hv => "HV (normalised)",
        }
    }

    fn larger_is_better(self) -> bool {
        self == Self::Hv
    }

    fn of(self, i: &Indicators) -> Option<f64> {
        match self {
            Self::Gd => i.gd,
            Self::Sp => i.sp,
            Self::Igd => i.igd,
            Self::Hv => i.hv,
        }
    }
}

/// Summary of one indicator for one problem and algorithm.
#[derive(Debug, Clone, Serialize)]
pub struct SummaryRecord {
    /// Problem name.
    pub problem: String,
    /// Algorithm.
    pub algorithm: Algorithm,
    /// Indicator.
    pub indicator: Indicator,
    /// Runs with a feasible result.
    pub feasible_runs: usize,
    /// The statistics (`None` when no run had a value).
    pub summary: Option<Summary>,
}

/// A two-sided Wilcoxon rank-sum test between two algorithms.
#[derive(Debug, Clone, Serialize)]
pub struct TestRecord {
    /// Problem name.
    pub problem: String,
    /// Indicator.
    pub indicator: Indicator,
    /// First algorithm.
    pub first: Algorithm,
    /// Second algorithm.
    pub second: Algorithm,
    /// Mann-Whitney U of the first sample.
    pub u: f64,
    /// Two-sided p-value.
    pub p_value: f64,
    /// The algorithm with the better median (`None` on equal medians).
    pub better: Option<Algorithm>,
}

/// Section (b): one seed's pair of fronts cut to the same size.
#[derive(Debug, Clone, Serialize)]
pub struct EqualSizeRecord {
    /// Problem name.
    pub problem: String,
    /// Run index (both algorithms ran with the same seed).
    pub run: usize,
    /// The common size both fronts were cut to.
    pub size: usize,
    /// BB-CMOPSO's indicators after the cut.
    pub bb_cmopso: Indicators,
    /// NSGA-II's indicators after the cut.
    pub nsga2: Indicators,
}

/// Section (c): one run at set size `k`.
#[derive(Debug, Clone, Serialize)]
pub struct SetSizeRecord {
    /// Problem name.
    pub problem: String,
    /// Algorithm.
    pub algorithm: Algorithm,
    /// k: BB-CMOPSO's reserve capacity or NSGA-II's population.
    pub set_size: usize,
    /// Run index.
    pub run: usize,
    /// Size of the final feasible non-dominated set.
    pub front_size: usize,
    /// GD of Definition 18.
    pub gd: Option<f64>,
    /// The root-mean-square distance to the front, `GD sqrt(k)`.
    pub rms_distance: Option<f64>,
    /// IGD.
    pub igd: Option<f64>,
}

/// Section (c): the runs of one problem, algorithm and set size.
#[derive(Debug, Clone, Serialize)]
pub struct SetSizeSummary {
    /// Problem name.
    pub problem: String,
    /// Algorithm.
    pub algorithm: Algorithm,
    /// k.
    pub set_size: usize,
    /// Runs with a feasible result.
    pub feasible_runs: usize,
    /// Mean size of the final feasible non-dominated set.
    pub front_size: Option<f64>,
    /// GD statistics.
    pub gd: Option<Summary>,
    /// Mean root-mean-square distance.
    pub rms_distance: Option<f64>,
    /// Mean IGD.
    pub igd: Option<f64>,
}

/// Everything `skyfront bench` computes.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Evaluations per run.
    pub evaluations: usize,
    /// Runs per problem and algorithm.
    pub runs: usize,
    /// Population / swarm size.
    pub population: usize,
    /// BB-CMOPSO's reserve capacities.
    pub reserve: usize,
    /// BB-CMOPSO's initial swarm.
    pub initial_swarm: InitialArg,
    /// BB-CMOPSO's Eq. (67) probability.
    pub gaussian_probability: f64,
    /// BB-CMOPSO's `lambda_1`.
    pub sparse_factor: f64,
    /// Base seed.
    pub seed: u64,
    /// Points of each reference front.
    pub reference_points: usize,
    /// BB-CMOPSO's angle frame.
    pub angle_space: AngleArg,
    /// Problems, in order.
    pub problems: Vec<String>,
    /// Algorithms, in order.
    pub algorithms: Vec<Algorithm>,
    /// Every run, ordered by problem, algorithm, run.
    pub run_records: Vec<RunRecord>,
    /// Summaries.
    pub summaries: Vec<SummaryRecord>,
    /// Rank-sum tests.
    pub tests: Vec<TestRecord>,
    /// Section (b): the fronts cut to equal size, per problem and seed.
    pub equal_size: Vec<EqualSizeRecord>,
    /// Section (b): summaries.
    pub equal_size_summaries: Vec<SummaryRecord>,
    /// Section (b): rank-sum tests.
    pub equal_size_tests: Vec<TestRecord>,
    /// Section (c): every run.
    pub set_size_records: Vec<SetSizeRecord>,
    /// Section (c): summaries.
    pub set_size_summaries: Vec<SetSizeSummary>,
}

fn check_args(args: &Args) -> Result<()> {
    crate::checks::bench_sizes(
        args.runs,
        args.population,
        args.reserve,
        args.reference_points,
    )?;
    crate::checks::bench_sizes_more(args.evaluations, args.initial_samples, args.threads)?;
    if args.evaluations == 0 {
        bail!("--evaluations must be at least 1");
    }
    if args.runs == 0 {
        bail!("--runs must be at least 1");
    }
    if args.population < 2 {
        bail!("--population must be at least 2, got {}", args.population);
    }
    if args.reserve == 0 {
        bail!("--reserve must be at least 1, got 0");
    }
    // The remaining BB-CMOPSO parameters are checked by `BbCmopsoParams::validate` (named
    // field in the error); checked here too so that a bad value fails before any run.
    if args.algorithms.contains(&Algorithm::BbCmopso) {
        bbcmopso_params(args, args.reserve)
            .validate()
            .context("BB-CMOPSO parameters")?;
    }
    if args.initial_swarm == InitialArg::Feasible && args.initial_samples < args.population {
        bail!(
            "--initial-samples must be at least the population {}, got {}",
            args.population,
            args.initial_samples
        );
    }
    if args.reference_points < 2 {
        bail!(
            "--reference-points must be at least 2, got {}",
            args.reference_points
        );
    }
    if args.problems.is_empty() {
        bail!("--problems needs at least one problem");
    }
    if args.algorithms.is_empty() {
        bail!("--algorithms needs at least one algorithm");
    }
    Ok(())
}

/// A problem with its reference front and hypervolume reference point.
struct Prepared {
    name: String,
    problem: Box<dyn TestProblem + Send + Sync>,
    front: Vec<Vec<f64>>,
    reference_point: Vec<f64>,
}

fn prepare(name: &str, points: usize) -> Result<Prepared> {
    let problem = problems::by_name(name)?;
    let front = problem
        .reference_front(points)
        .with_context(|| format!("reference front of {name}"))?;
    let m = problem.num_objectives();
    let mut low = vec![f64::INFINITY; m];
    let mut high = vec![f64::NEG_INFINITY; m];
    for p in &front {
        for k in 0..m {
            low[k] = low[k].min(p[k]);
            high[k] = high[k].max(p[k]);
        }
    }
    let reference_point = (0..m).map(|k| high[k] + 0.1 * (high[k] - low[k])).collect();
    Ok(Prepared {
        name: name.to_owned(),
        problem,
        front,
        reference_point,
    })
}

fn objective_rows(population: &Population) -> Vec<Vec<f64>> {
    (0..population.len())
        .map(|i| population.objectives(i).to_vec())
        .collect()
}

/// The sizes of one run: BB-CMOPSO's reserve capacity and NSGA-II's population (the swarm is
/// always `--population`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Sizes {
    reserve: usize,
    population: usize,
}

/// BB-CMOPSO's parameters for `args` with reserve sets of `reserve`.
fn bbcmopso_params(args: &Args, reserve: usize) -> BbCmopsoParams {
    BbCmopsoParams {
        swarm_size: args.population,
        feasible_capacity: reserve,
        infeasible_capacity: reserve,
        angle_space: match args.angle_space {
            AngleArg::Raw => AngleSpace::Raw,
            AngleArg::Normalised => AngleSpace::Normalised,
        },
        gaussian_probability: args.gaussian_probability,
        sparse_factor: args.sparse_factor,
        initial_swarm: match args.initial_swarm {
            InitialArg::Uniform => InitialSwarm::Uniform,
            InitialArg::Feasible => InitialSwarm::Feasible {
                max_samples: args.initial_samples,
            },
        },
        ..BbCmopsoParams::paper_table1()
    }
}

fn run_algorithm(
    algorithm: Algorithm,
    args: &Args,
    sizes: Sizes,
    problem: &(dyn TestProblem + Send + Sync),
    seed: u64,
) -> Result<RunResult> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let termination = Termination::Evaluations(args.evaluations);
    Ok(match algorithm {
        Algorithm::BbCmopso => {
            let mut optimizer = BbCmopso::new(bbcmopso_params(args, sizes.reserve))?;
            skyfront_moo::run(&mut optimizer, problem, &mut rng, &termination)?
        }
        Algorithm::Nsga2 => {
            let params = Nsga2Params {
                population_size: sizes.population,
                ..Nsga2Params::default()
            };
            let mut optimizer = Nsga2::new(params)?;
            skyfront_moo::run(&mut optimizer, problem, &mut rng, &termination)?
        }
    })
}

fn indicators_of(front: &[Vec<f64>], prepared: &Prepared) -> Result<Indicators> {
    if front.is_empty() {
        return Ok(Indicators {
            gd: None,
            sp: None,
            igd: None,
            hv: None,
        });
    }
    Ok(Indicators {
        gd: Some(generational_distance_paper(front, &prepared.front)?),
        sp: (front.len() >= 2).then(|| spacing(front)).transpose()?,
        igd: Some(inverted_generational_distance(front, &prepared.front)?),
        hv: Some(normalized_hypervolume(
            front,
            &prepared.front,
            &prepared.reference_point,
        )?),
    })
}

fn one_job(
    args: &Args,
    prepared: &Prepared,
    algorithm: Algorithm,
    sizes: Sizes,
    run: usize,
) -> Result<RunRecord> {
    let seed = args.seed.wrapping_add(run as u64);
    let result = run_algorithm(algorithm, args, sizes, prepared.problem.as_ref(), seed)
        .with_context(|| format!("{} on {} (run {run})", algorithm.name(), prepared.name))?;
    let feasible = result.status == RunStatus::Feasible;
    let front = if feasible {
        objective_rows(&result.front)
    } else {
        Vec::new()
    };
    let indicators = indicators_of(&front, prepared)?;
    Ok(RunRecord {
        problem: prepared.name.clone(),
        algorithm,
        run,
        seed,
        evaluations: result.evaluations,
        feasible,
        front_size: front.len(),
        indicators,
        front,
    })
}

/// The first line of a benchmark checkpoint.
const BENCH_CHECKPOINT_FORMAT: &str = "skyfront-bench-checkpoint 1";

/// A benchmark checkpoint's contents: the options it is of, and the finished runs by job.
#[derive(Serialize, Deserialize)]
struct JournalFile {
    /// The options that decide the runs (everything but threads, output and progress).
    settings: String,
    /// Jobs in the benchmark.
    jobs: usize,
    /// Finished runs: (job index, record).
    records: Vec<(usize, RunRecord)>,
}

/// The finished runs of a checkpointed benchmark, written to its file atomically.
struct Journal {
    path: PathBuf,
    settings: String,
    jobs: usize,
    records: std::collections::BTreeMap<usize, RunRecord>,
    written: Option<Instant>,
    unwritten: bool,
}

impl Journal {
    /// The options that decide the runs, as text.
    fn settings(args: &Args) -> String {
        let mut args = args.clone();
        args.threads = 0;
        args.out = None;
        args.quiet = false;
        args.checkpoint = None;
        format!("{args:?}")
    }

    /// The journal of `path`: the runs it holds when it exists (of the same options), none
    /// otherwise.
    fn open(path: &Path, args: &Args, jobs: usize) -> Result<Self> {
        let settings = Self::settings(args);
        let mut journal = Self {
            path: path.to_owned(),
            settings,
            jobs,
            records: Default::default(),
            written: None,
            unwritten: false,
        };
        let text = match std::fs::read_to_string(path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(journal),
            Err(e) => return Err(e).with_context(|| format!("checkpoint {}", path.display())),
        };
        let refused = |reason: String| anyhow::anyhow!("checkpoint {}: {reason}", path.display());
        let body = text
            .strip_prefix(BENCH_CHECKPOINT_FORMAT)
            .and_then(|rest| rest.strip_prefix('\n'))
            .ok_or_else(|| {
                refused(format!(
                    "not a benchmark checkpoint (no {BENCH_CHECKPOINT_FORMAT:?} line)"
                ))
            })?;
        let file: JournalFile =
            serde_json::from_str(body).map_err(|e| refused(format!("malformed: {e}")))?;
        if file.settings != journal.settings || file.jobs != jobs {
            return Err(refused(
                "written by a benchmark with other options (problems, algorithms, runs, \
                 evaluations, sizes or seed); give the same options or another file"
                    .to_string(),
            ));
        }
        for (index, record) in file.records {
            if index >= jobs {
                return Err(refused(format!("run {index} of {jobs}")));
            }
            journal.records.insert(index, record);
        }
        Ok(journal)
    }

    /// Records a finished run; rewrites the file if the last write is half a second old.
    fn record(&mut self, index: usize, record: &RunRecord) -> Result<()> {
        self.records.insert(index, record.clone());
        self.unwritten = true;
        if self
            .written
            .is_none_or(|t| t.elapsed() >= std::time::Duration::from_millis(500))
        {
            self.write()?;
        }
        Ok(())
    }

    /// Rewrites the file atomically (write beside it, then rename) if anything is new.
    fn write(&mut self) -> Result<()> {
        if !self.unwritten {
            return Ok(());
        }
        #[derive(Serialize)]
        struct FileRef<'a> {
            settings: &'a str,
            jobs: usize,
            records: Vec<(usize, &'a RunRecord)>,
        }
        let file = FileRef {
            settings: &self.settings,
            jobs: self.jobs,
            records: self.records.iter().map(|(&k, r)| (k, r)).collect(),
        };
        let mut bytes = format!("{BENCH_CHECKPOINT_FORMAT}\n").into_bytes();
        serde_json::to_writer(&mut bytes, &file)?;
        skyfront_moo::write_bytes_atomically(&self.path, &bytes)
            .with_context(|| format!("cannot write checkpoint {}", self.path.display()))?;
        self.written = Some(Instant::now());
        self.unwritten = false;
        Ok(())
    }
}

/// Summaries of every indicator and algorithm, and the rank-sum tests of every pair, for one
/// problem; `values(algorithm, indicator)` gives the sample, `feasible(algorithm)` the count
/// of feasible runs.
fn summarize_and_test(
    problem: &str,
    algorithms: &[Algorithm],
    indicators: &[Indicator],
    values: &dyn Fn(Algorithm, Indicator) -> Vec<f64>,
    feasible: &dyn Fn(Algorithm) -> usize,
) -> (Vec<SummaryRecord>, Vec<TestRecord>) {
    let mut summaries = Vec::new();
    let mut tests = Vec::new();
    for &algorithm in algorithms {
        for &indicator in indicators {
            let sample = values(algorithm, indicator);
            summaries.push(SummaryRecord {
                problem: problem.to_owned(),
                algorithm,
                indicator,
                feasible_runs: feasible(algorithm),
                summary: summarize(&sample).ok(),
            });
        }
    }
    for (i, &first) in algorithms.iter().enumerate() {
        for &second in &algorithms[i + 1..] {
            for &indicator in indicators {
                let (a, b) = (values(first, indicator), values(second, indicator));
                let Ok(test) = rank_sum_test(&a, &b, RankSumMethod::Auto) else {
                    continue;
                };
                let (Ok(ma), Ok(mb)) = (
                    skyfront_moo::stats::median(&a),
                    skyfront_moo::stats::median(&b),
                ) else {
                    continue;
                };
                let first_better = if indicator.larger_is_better() {
                    ma > mb
                } else {
                    ma < mb
                };
                let better = if ma == mb {
                    None
                } else if first_better {
                    Some(first)
                } else {
                    Some(second)
                };
                tests.push(TestRecord {
                    problem: problem.to_owned(),
                    indicator,
                    first,
                    second,
                    u: test.u,
                    p_value: test.p_value,
                    better,
                });
            }
        }
    }
    (summaries, tests)
}

/// Section (b): for every run index present for both algorithms with a feasible result, both
/// fronts cut to `min(population, |A|, |B|)` points by [`crowding_truncation`] and measured.
fn equal_size_records(
    args: &Args,
    prepared: &Prepared,
    run_records: &[RunRecord],
) -> Result<Vec<EqualSizeRecord>> {
    let find = |algorithm: Algorithm, run: usize| {
        run_records.iter().find(|r| {
            r.problem == prepared.name && r.algorithm == algorithm && r.run == run && r.feasible
        })
    };
    let mut records = Vec::new();
    for run in 0..args.runs {
        let (Some(a), Some(b)) = (find(Algorithm::BbCmopso, run), find(Algorithm::Nsga2, run))
        else {
            continue;
        };
        let size = args.population.min(a.front.len()).min(b.front.len());
        let cut = |front: &[Vec<f64>]| -> Result<Vec<Vec<f64>>> {
            Ok(crowding_truncation(front, size)?
                .into_iter()
                .map(|i| front[i].clone())
                .collect())
        };
        let (cut_a, cut_b) = (cut(&a.front)?, cut(&b.front)?);
        records.push(EqualSizeRecord {
            problem: prepared.name.clone(),
            run,
            size,
            bb_cmopso: indicators_of(&cut_a, prepared)?,
            nsga2: indicators_of(&cut_b, prepared)?,
        });
    }
    Ok(records)
}

/// Runs the whole benchmark and computes its statistics (no files, no printing).
///
/// # Errors
/// Bad options, unknown problems, or a failing run.
pub fn compute(args: &Args, progress: &ProgressBar) -> Result<Report> {
    check_args(args)?;
    let prepared: Vec<Prepared> = args
        .problems
        .iter()
        .map(|name| prepare(name, args.reference_points))
        .collect::<Result<_>>()?;
    let main_sizes = Sizes {
        reserve: args.reserve,
        population: args.population,
    };
    let set_sizes = set_sizes(args);
    // (problem, algorithm, sizes, run, set size of section (c) or None for the main runs)
    let mut jobs = Vec::new();
    for p in 0..prepared.len() {
        for &algorithm in &args.algorithms {
            for run in 0..args.runs {
                jobs.push((p, algorithm, main_sizes, run, None));
            }
        }
        for &k in &set_sizes {
            let sizes = Sizes {
                reserve: k,
                population: k,
            };
            for &algorithm in &args.algorithms {
                for run in 0..args.runs {
                    jobs.push((p, algorithm, sizes, run, Some(k)));
                }
            }
        }
    }
    progress.set_length(jobs.len() as u64);
    let journal = match &args.checkpoint {
        None => None,
        Some(path) => Some(std::sync::Mutex::new(Journal::open(
            path,
            args,
            jobs.len(),
        )?)),
    };
    let execute = || -> Result<Vec<(Option<usize>, RunRecord)>> {
        let records: Result<Vec<_>> = jobs
            .par_iter()
            .enumerate()
            .map(|(index, &(p, algorithm, sizes, run, k))| {
                let done = journal
                    .as_ref()
                    .and_then(|j| j.lock().ok().and_then(|j| j.records.get(&index).cloned()));
                let record = match done {
                    Some(record) => record,
                    None => {
                        let record = one_job(args, &prepared[p], algorithm, sizes, run)?;
                        if let Some(journal) = &journal {
                            journal
                                .lock()
                                .map_err(|_| anyhow::anyhow!("a benchmark thread panicked"))?
                                .record(index, &record)?;
                        }
                        record
                    }
                };
                progress.inc(1);
                Ok((k, record))
            })
            .collect();
        // Whatever happened, the finished runs are on disk.
        if let Some(journal) = &journal {
            journal
                .lock()
                .map_err(|_| anyhow::anyhow!("a benchmark thread panicked"))?
                .write()?;
        }
        records
    };
    let all_records = if args.threads == 0 {
        execute()?
    } else {
        rayon::ThreadPoolBuilder::new()
            .num_threads(args.threads)
            .build()
            .context("cannot start the worker threads")?
            .install(execute)?
    };
    let mut run_records = Vec::new();
    let mut set_size_records = Vec::new();
    for (k, record) in all_records {
        match k {
            None => run_records.push(record),
            Some(set_size) => set_size_records.push(SetSizeRecord {
                problem: record.problem,
                algorithm: record.algorithm,
                set_size,
                run: record.run,
                front_size: record.front_size,
                gd: record.indicators.gd,
                rms_distance: record
                    .indicators
                    .gd
                    .map(|gd| gd * (record.front_size as f64).sqrt()),
                igd: record.indicators.igd,
            }),
        }
    }
    let mut summaries = Vec::new();
    let mut tests = Vec::new();
    let mut equal_size = Vec::new();
    let mut equal_size_summaries = Vec::new();
    let mut equal_size_tests = Vec::new();
    let both = args.algorithms.contains(&Algorithm::BbCmopso)
        && args.algorithms.contains(&Algorithm::Nsga2);
    for p in &prepared {
        let values = |algorithm: Algorithm, indicator: Indicator| -> Vec<f64> {
            run_records
                .iter()
                .filter(|r| r.problem == p.name && r.algorithm == algorithm)
                .filter_map(|r| indicator.of(&r.indicators))
                .collect()
        };
        let feasible = |algorithm: Algorithm| {
            run_records
                .iter()
                .filter(|r| r.problem == p.name && r.algorithm == algorithm && r.feasible)
                .count()
        };
        let (s, t) = summarize_and_test(
            &p.name,
            &args.algorithms,
            &Indicator::ALL,
            &values,
            &feasible,
        );
        summaries.extend(s);
        tests.extend(t);
        if both {
            let records = equal_size_records(args, p, &run_records)?;
            let pair = [Algorithm::BbCmopso, Algorithm::Nsga2];
            let values = |algorithm: Algorithm, indicator: Indicator| -> Vec<f64> {
                records
                    .iter()
                    .filter_map(|r| {
                        indicator.of(match algorithm {
                            Algorithm::BbCmopso => &r.bb_cmopso,
                            Algorithm::Nsga2 => &r.nsga2,
                        })
                    })
                    .collect()
            };
            let count = records.len();
            let (s, t) =
                summarize_and_test(&p.name, &pair, &Indicator::EQUAL_SIZE, &values, &|_| count);
            equal_size_summaries.extend(s);
            equal_size_tests.extend(t);
            equal_size.extend(records);
        }
    }
    let set_size_summaries = summarize_set_sizes(args, &set_sizes, &set_size_records);
    Ok(Report {
        evaluations: args.evaluations,
        runs: args.runs,
        population: args.population,
        reserve: args.reserve,
        initial_swarm: args.initial_swarm,
        gaussian_probability: args.gaussian_probability,
        sparse_factor: args.sparse_factor,
        seed: args.seed,
        reference_points: args.reference_points,
        angle_space: args.angle_space,
        problems: args.problems.clone(),
        algorithms: args.algorithms.clone(),
        run_records,
        summaries,
        tests,
        equal_size,
        equal_size_summaries,
        equal_size_tests,
        set_size_records,
        set_size_summaries,
    })
}

/// The set sizes of section (c), in the order given, without `none`.
fn set_sizes(args: &Args) -> Vec<usize> {
    args.set_sizes
        .iter()
        .filter_map(|s| match s {
            SetSize::Size(k) => Some(*k),
            SetSize::None => None,
        })
        .collect()
}

fn summarize_set_sizes(
    args: &Args,
    set_sizes: &[usize],
    records: &[SetSizeRecord],
) -> Vec<SetSizeSummary> {
    let mut out = Vec::new();
    for problem in &args.problems {
        for &set_size in set_sizes {
            for &algorithm in &args.algorithms {
                let runs: Vec<&SetSizeRecord> = records
                    .iter()
                    .filter(|r| {
                        &r.problem == problem && r.algorithm == algorithm && r.set_size == set_size
                    })
                    .collect();
                let sample = |f: fn(&SetSizeRecord) -> Option<f64>| -> Vec<f64> {
                    runs.iter().filter_map(|r| f(r)).collect()
                };
                let sizes: Vec<f64> = runs
                    .iter()
                    .filter(|r| r.gd.is_some())
                    .map(|r| r.front_size as f64)
                    .collect();
                out.push(SetSizeSummary {
                    problem: problem.clone(),
                    algorithm,
                    set_size,
                    feasible_runs: sizes.len(),
                    front_size: skyfront_moo::stats::mean(&sizes).ok(),
                    gd: summarize(&sample(|r| r.gd)).ok(),
                    rms_distance: skyfront_moo::stats::mean(&sample(|r| r.rms_distance)).ok(),
                    igd: skyfront_moo::stats::mean(&sample(|r| r.igd)).ok(),
                });
            }
        }
    }
    out
}

fn format_value(v: Option<f64>) -> String {
    match v {
        Some(x) if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e4) => format!("{x:.3e}"),
        Some(x) => format!("{x:.5}"),
        None => "-".to_owned(),
    }
}

/// Reads one statistic of a summary (the flag says whether larger values are better).
type Statistic = fn(&Summary, bool) -> Option<f64>;

/// The paper's Table 1 (GD only: its SP rows are a copy of its GD rows, PAPER-NOTES), for the
/// problem the paper ran (`bnh-paper` is BNH in the paper's box) as (best, worst, mean).
fn paper_gd(problem: &str, algorithm: Algorithm) -> Option<[f64; 3]> {
    match (problem, algorithm) {
        ("bnh-paper", Algorithm::BbCmopso) => Some([0.00028, 0.01038, 0.00384]),
        ("bnh-paper", Algorithm::Nsga2) => Some([0.00739, 0.29284, 0.08374]),
        ("osy", Algorithm::BbCmopso) => Some([0.02608, 0.06839, 0.03857]),
        ("osy", Algorithm::Nsga2) => Some([0.03845, 0.81384, 0.28462]),
        _ => None,
    }
}

/// A statistics table (best, worst, mean, median, std dev per indicator, one column per
/// algorithm) and its rank-sum tests.
fn statistics_table(
    out: &mut String,
    problem: &str,
    algorithms: &[Algorithm],
    indicators: &[Indicator],
    summaries: &[SummaryRecord],
    tests: &[TestRecord],
    runs_label: &str,
) {
    let mut header = String::from("| indicator | statistic |");
    let mut rule = String::from("|---|---|");
    for a in algorithms {
        let _ = write!(header, " {} |", a.name());
        rule.push_str("---:|");
    }
    let _ = writeln!(out, "{header}\n{rule}");
    let find = |algorithm: Algorithm, indicator: Indicator| {
        summaries
            .iter()
            .find(|s| s.problem == problem && s.algorithm == algorithm && s.indicator == indicator)
    };
    let mut row = format!("| runs | {runs_label} |");
    for &a in algorithms {
        let n = find(a, indicators[0]).map_or(0, |s| s.feasible_runs);
        let _ = write!(row, " {n} |");
    }
    let _ = writeln!(out, "{row}");
    for &indicator in indicators {
        let (best, worst) = if indicator.larger_is_better() {
            ("best (max)", "worst (min)")
        } else {
            ("best", "worst")
        };
        let statistics: [(&str, Statistic); 5] = [
            (best, |s, larger| {
                Some(if larger { s.maximum } else { s.minimum })
            }),
            (worst, |s, larger| {
                Some(if larger { s.minimum } else { s.maximum })
            }),
            ("mean", |s, _| Some(s.mean)),
            ("median", |s, _| Some(s.median)),
            ("std dev", |s, _| s.standard_deviation),
        ];
        for (label, statistic) in statistics {
            let mut row = format!("| {} | {label} |", indicator.label());
            for &a in algorithms {
                let value = find(a, indicator)
                    .and_then(|s| s.summary.as_ref())
                    .and_then(|s| statistic(s, indicator.larger_is_better()));
                let _ = write!(row, " {} |", format_value(value));
            }
            let _ = writeln!(out, "{row}");
        }
    }
    let tests: Vec<&TestRecord> = tests.iter().filter(|t| t.problem == problem).collect();
    if !tests.is_empty() {
        let _ = writeln!(
            out,
            "\nWilcoxon rank-sum test (two-sided):\n\n| indicator | pair | U | p | better median |\n|---|---|---:|---:|---|"
        );
        for t in tests {
            let verdict = match t.better {
                Some(a) if t.p_value < 0.05 => format!("{} (p < 0.05)", a.name()),
                Some(a) => format!("{} (not significant)", a.name()),
                None => "tie".to_owned(),
            };
            let _ = writeln!(
                out,
                "| {} | {} vs {} | {} | {} | {verdict} |",
                t.indicator.label(),
                t.first.name(),
                t.second.name(),
                t.u,
                format_value(Some(t.p_value)),
            );
        }
    }
}

/// Section (a)'s compact table: GD and SP best / worst / mean beside the paper's figures.
fn table1(out: &mut String, report: &Report, problem: &str) {
    let mut header = String::from("| indicator | statistic |");
    let mut rule = String::from("|---|---|");
    for a in &report.algorithms {
        let _ = write!(header, " {} | paper |", a.name());
        rule.push_str("---:|---:|");
    }
    let _ = writeln!(out, "{header}\n{rule}");
    for indicator in [Indicator::Gd, Indicator::Sp] {
        for (index, label) in ["best", "worst", "mean"].into_iter().enumerate() {
            let mut row = format!("| {} | {label} |", indicator.label());
            for &a in &report.algorithms {
                let ours = report
                    .summaries
                    .iter()
                    .find(|s| s.problem == problem && s.algorithm == a && s.indicator == indicator)
                    .and_then(|s| s.summary.as_ref())
                    .map(|s| [s.minimum, s.maximum, s.mean][index]);
                let paper = match (indicator, paper_gd(problem, a)) {
                    (Indicator::Gd, Some(figures)) => format_value(Some(figures[index])),
                    (_, Some(_)) => "lost".to_owned(),
                    _ => "-".to_owned(),
                };
                let _ = write!(row, " {} | {paper} |", format_value(ours));
            }
            let _ = writeln!(out, "{row}");
        }
    }
    let _ = writeln!(
        out,
        "\n(The paper's SP rows repeat its GD rows digit for digit, so its SP figures are lost; \
         `bnh-paper` is the paper's BNH box.)"
    );
}

/// Section (c)'s table.
fn set_size_table(out: &mut String, report: &Report, problem: &str) {
    let mut header = String::from("| k |");
    let mut rule = String::from("|---:|");
    for a in &report.algorithms {
        let _ = write!(
            header,
            " {0} GD mean | {0} GD median | {0} RMS distance | {0} IGD mean | {0} front size |",
            a.name()
        );
        rule.push_str("---:|---:|---:|---:|---:|");
    }
    let _ = writeln!(out, "{header}\n{rule}");
    let mut sizes: Vec<usize> = report
        .set_size_summaries
        .iter()
        .filter(|s| s.problem == problem)
        .map(|s| s.set_size)
        .collect();
    sizes.dedup();
    for k in sizes {
        let mut row = format!("| {k} |");
        for &a in &report.algorithms {
            let summary = report
                .set_size_summaries
                .iter()
                .find(|s| s.problem == problem && s.algorithm == a && s.set_size == k);
            let gd = summary.and_then(|s| s.gd.as_ref());
            let _ = write!(
                row,
                " {} | {} | {} | {} | {} |",
                format_value(gd.map(|g| g.mean)),
                format_value(gd.map(|g| g.median)),
                format_value(summary.and_then(|s| s.rms_distance)),
                format_value(summary.and_then(|s| s.igd)),
                summary
                    .and_then(|s| s.front_size)
                    .map_or("-".to_owned(), |n| format!("{n:.1}")),
            );
        }
        let _ = writeln!(out, "{row}");
    }
}

/// The Markdown report: per problem, (a) Table 1 as the paper ran it, (b) the equal-size
/// comparison, (c) GD against the set size k.
pub fn markdown(report: &Report) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# BB-CMOPSO against NSGA-II: {} evaluations, {} runs, seeds {}..={}\n",
        report.evaluations,
        report.runs,
        report.seed,
        report.seed.wrapping_add(report.runs as u64 - 1)
    );
    let _ = writeln!(
        out,
        "BB-CMOPSO: swarm {}, reserve sets of {}, {} initial swarm, {} angles, Eq. (67) \
         probability {}, lambda_1 {}; NSGA-II: population {}.\n",
        report.population,
        report.reserve,
        match report.initial_swarm {
            InitialArg::Uniform => "uniform",
            InitialArg::Feasible => "feasible (rejection-sampled)",
        },
        match report.angle_space {
            AngleArg::Raw => "raw",
            AngleArg::Normalised => "normalised",
        },
        report.gaussian_probability,
        report.sparse_factor,
        report.population,
    );
    for problem in &report.problems {
        let _ = writeln!(out, "## {problem}\n");
        let _ = writeln!(
            out,
            "### (a) Table 1 as the paper ran it\n\nEach algorithm's own final feasible \
             non-dominated set (BB-CMOPSO: up to {} points; NSGA-II: up to {}).\n",
            report.reserve, report.population
        );
        table1(&mut out, report, problem);
        let _ = writeln!(out, "\nAll indicators of these runs:\n");
        statistics_table(
            &mut out,
            problem,
            &report.algorithms,
            &Indicator::ALL,
            &report.summaries,
            &report.tests,
            &format!("feasible of {}", report.runs),
        );
        if report.equal_size.iter().any(|r| &r.problem == problem) {
            let sizes: Vec<usize> = report
                .equal_size
                .iter()
                .filter(|r| &r.problem == problem)
                .map(|r| r.size)
                .collect();
            let (low, high) = (
                sizes.iter().copied().min().unwrap_or(0),
                sizes.iter().copied().max().unwrap_or(0),
            );
            let _ = writeln!(
                out,
                "\n### (b) Equal size\n\nPer seed, both final sets cut to the same size, \
                 min({}, |BB-CMOPSO|, |NSGA-II|) (here {low} to {high} points), by the same \
                 iterative crowding truncation.\n",
                report.population
            );
            statistics_table(
                &mut out,
                problem,
                &[Algorithm::BbCmopso, Algorithm::Nsga2],
                &Indicator::EQUAL_SIZE,
                &report.equal_size_summaries,
                &report.equal_size_tests,
                "seeds compared",
            );
        }
        if report
            .set_size_summaries
            .iter()
            .any(|s| &s.problem == problem)
        {
            let _ = writeln!(
                out,
                "\n### (c) GD against the set size k\n\nBB-CMOPSO with both reserve sets of \
                 k (swarm {}), NSGA-II with a population of k; RMS distance = GD sqrt(front \
                 size), the root-mean-square distance to the true front (GD of Definition 18 \
                 is RMS / sqrt(k)).\n",
                report.population
            );
            set_size_table(&mut out, report, problem);
        }
        let _ = writeln!(out);
    }
    out
}

fn write_csv(report: &Report, path: &Path) -> Result<()> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record([
        "problem",
        "algorithm",
        "run",
        "seed",
        "evaluations",
        "feasible",
        "front_size",
        "gd",
        "sp",
        "igd",
        "hv",
    ])?;
    let cell = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:e}"));
    for r in &report.run_records {
        writer.write_record([
            r.problem.clone(),
            r.algorithm.name().to_owned(),
            r.run.to_string(),
            r.seed.to_string(),
            r.evaluations.to_string(),
            r.feasible.to_string(),
            r.front_size.to_string(),
            cell(r.indicators.gd),
            cell(r.indicators.sp),
            cell(r.indicators.igd),
            cell(r.indicators.hv),
        ])?;
    }
    let bytes = writer
        .into_inner()
        .map_err(|e| anyhow::anyhow!("{}", e.error()))?;
    skyfront_moo::write_bytes_atomically(path, &bytes)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The run of median IGD of `algorithm` on `problem` (the lower middle for an even count).
fn median_igd_run<'a>(
    report: &'a Report,
    problem: &str,
    algorithm: Algorithm,
) -> Option<&'a RunRecord> {
    let mut runs: Vec<&RunRecord> = report
        .run_records
        .iter()
        .filter(|r| r.problem == problem && r.algorithm == algorithm && r.indicators.igd.is_some())
        .collect();
    runs.sort_by(|a, b| {
        a.indicators
            .igd
            .unwrap_or(f64::INFINITY)
            .total_cmp(&b.indicators.igd.unwrap_or(f64::INFINITY))
            .then(a.run.cmp(&b.run))
    });
    runs.get(runs.len().saturating_sub(1) / 2).copied()
}

fn plot(report: &Report, problem: &str, reference: &[Vec<f64>], path: &Path) -> Result<()> {
    use plotters::prelude::*;
    let mut points: Vec<&[f64]> = reference.iter().map(Vec::as_slice).collect();
    let chosen: Vec<(Algorithm, &RunRecord)> = report
        .algorithms
        .iter()
        .filter_map(|&a| median_igd_run(report, problem, a).map(|r| (a, r)))
        .collect();
    for (_, r) in &chosen {
        points.extend(r.front.iter().map(Vec::as_slice));
    }
    let range = |k: usize| {
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[k]), hi.max(p[k]))
            });
        let pad = 0.05 * (hi - lo).max(1e-9);
        (lo - pad)..(hi + pad)
    };
    let draw = || -> std::result::Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::new(path, (800, 600)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{problem}: median-IGD run of each algorithm ({} evaluations)",
                    report.evaluations
                ),
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(range(0), range(1))?;
        chart.configure_mesh().x_desc("f1").y_desc("f2").draw()?;
        // The reference front as a grey polyline, broken where consecutive samples are far
        // apart (a gap of a disconnected front), thinned to about 800 vertices.
        let stride = reference.len().div_ceil(800).max(1);
        let thinned: Vec<(f64, f64)> = reference
            .iter()
            .step_by(stride)
            .map(|p| (p[0], p[1]))
            .collect();
        let gap = |a: (f64, f64), b: (f64, f64)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
        let mut steps: Vec<f64> = thinned.windows(2).map(|w| gap(w[0], w[1])).collect();
        steps.sort_by(f64::total_cmp);
        let typical = steps.get(steps.len() / 2).copied().unwrap_or(0.0);
        let grey = RGBColor(150, 150, 150);
        let mut piece_start = 0;
        for end in 1..=thinned.len() {
            let breaks =
                end == thinned.len() || gap(thinned[end - 1], thinned[end]) > 10.0 * typical;
            if breaks {
                let series = chart.draw_series(LineSeries::new(
                    thinned[piece_start..end].iter().copied(),
                    grey.stroke_width(3),
                ))?;
                if piece_start == 0 {
                    series.label("true front").legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], grey.stroke_width(3))
                    });
                }
                piece_start = end;
            }
        }
        let styles = [RGBColor(31, 119, 180), RGBColor(214, 39, 40)];
        for (index, (algorithm, run)) in chosen.iter().enumerate() {
            let color = styles[index % styles.len()];
            let label = format!(
                "{} (run {}, IGD {})",
                algorithm.name(),
                run.run,
                format_value(run.indicators.igd)
            );
            if index % 2 == 0 {
                chart
                    .draw_series(
                        run.front
                            .iter()
                            .map(|p| Circle::new((p[0], p[1]), 4, color.stroke_width(2))),
                    )?
                    .label(label)
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.stroke_width(2)));
            } else {
                chart
                    .draw_series(
                        run.front
                            .iter()
                            .map(|p| Cross::new((p[0], p[1]), 4, color.stroke_width(2))),
                    )?
                    .label(label)
                    .legend(move |(x, y)| Cross::new((x + 10, y), 4, color.stroke_width(2)));
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| anyhow::anyhow!("cannot draw {}: {e}", path.display()))
}

/// Section (c)'s picture: mean GD against k on log-log axes, one line per algorithm, with a
/// `1 / sqrt(k)` line through BB-CMOPSO's first point (GD of sets of equal quality).
fn plot_set_sizes(report: &Report, problem: &str, path: &Path) -> Result<()> {
    use plotters::prelude::*;
    let series: Vec<(Algorithm, Vec<(f64, f64)>)> = report
        .algorithms
        .iter()
        .map(|&a| {
            let points = report
                .set_size_summaries
                .iter()
                .filter(|s| s.problem == problem && s.algorithm == a)
                .filter_map(|s| s.gd.as_ref().map(|g| (s.set_size as f64, g.mean)))
                .filter(|&(_, gd)| gd > 0.0)
                .collect();
            (a, points)
        })
        .collect();
    let reference: Vec<(f64, f64)> = series
        .first()
        .and_then(|(_, points)| points.first().copied())
        .map(|(k0, gd0)| {
            series[0]
                .1
                .iter()
                .map(|&(k, _)| (k, gd0 * (k0 / k).sqrt()))
                .collect()
        })
        .unwrap_or_default();
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|(_, p)| p.iter().copied())
        .chain(reference.iter().copied())
        .collect();
    if all.is_empty() {
        return Ok(());
    }
    let (k_low, k_high) = all.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.0), hi.max(p.0))
    });
    let (g_low, g_high) = all.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.1), hi.max(p.1))
    });
    let draw = || -> std::result::Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::new(path, (800, 600)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{problem}: mean GD (Definition 18) against the set size k ({} runs)",
                    report.runs
                ),
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(
                ((k_low * 0.8)..(k_high * 1.25)).log_scale(),
                ((g_low * 0.7)..(g_high * 1.4)).log_scale(),
            )?;
        chart
            .configure_mesh()
            .x_desc("k (reserve capacity / population)")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_desc("mean GD")
            .y_label_formatter(&|v| format!("{v:.1e}"))
            .draw()?;
        let styles = [RGBColor(31, 119, 180), RGBColor(214, 39, 40)];
        for (index, (algorithm, points)) in series.iter().enumerate() {
            let color = styles[index % styles.len()];
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    color.stroke_width(2),
                ))?
                .label(algorithm.name())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
        }
        let grey = RGBColor(120, 120, 120);
        chart
            .draw_series(DashedLineSeries::new(
                reference.iter().copied(),
                6,
                4,
                grey.stroke_width(1),
            ))?
            .label("1 / sqrt(k) through the first point")
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], grey.stroke_width(1)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| anyhow::anyhow!("cannot draw {}: {e}", path.display()))
}

fn write_outputs(report: &Report, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output directory {}", dir.display()))?;
    write_csv(report, &dir.join("runs.csv"))?;
    let json_path = dir.join("results.json");
    let json = serde_json::to_string_pretty(report)?;
    skyfront_moo::write_bytes_atomically(&json_path, json.as_bytes())
        .with_context(|| format!("cannot write {}", json_path.display()))?;
    for problem in &report.problems {
        let reference = problems::by_name(problem)?.reference_front(report.reference_points)?;
        if reference.first().is_some_and(|p| p.len() == 2) {
            plot(
                report,
                problem,
                &reference,
                &dir.join(format!("{problem}.svg")),
            )?;
        }
        if report
            .set_size_summaries
            .iter()
            .any(|s| &s.problem == problem)
        {
            plot_set_sizes(report, problem, &dir.join(format!("{problem}-gd-vs-k.svg")))?;
        }
    }
    Ok(())
}

/// Runs the subcommand.
///
/// # Errors
/// Bad options, unknown problems, failing runs, or unwritable output files.
pub fn run(args: Args) -> Result<()> {
    check_args(&args)?;
    if let Some(dir) = &args.out {
        crate::checks::output_folder(dir)?;
    }
    let start = Instant::now();
    let progress = if args.quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(0);
        if let Ok(style) =
            ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} runs, eta {eta}")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    };
    let report = compute(&args, &progress)?;
    progress.finish_and_clear();
    crate::stdout::print(&markdown(&report))?;
    if let Some(dir) = &args.out {
        write_outputs(&report, dir)?;
        eprintln!(
            "wrote runs.csv, results.json and SVG plots (fronts, GD against k) to {}",
            dir.display()
        );
    }
    eprintln!(
        "{} runs in {:.1} s",
        report.run_records.len() + report.set_size_records.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
