//! The paper's Table 1 comparison as a library call (feature `serde`): BB-CMOPSO against
//! NSGA-II on test problems over many seeds, with indicators, statistics and rank-sum tests,
//! in three sections per problem:
//!
//! - (a) Table 1 as the paper ran it (Section 5.3.3): BB-CMOPSO with a swarm of
//!   [`population`](BenchmarkConfig::population) and both reserve sets of
//!   [`reserve`](BenchmarkConfig::reserve) (the paper's 500), NSGA-II with a population of
//!   `population` (100); GD and SP best / worst / mean beside the paper's figures, then every
//!   indicator with its rank-sum tests;
//! - (b) an equal-size comparison: per seed, both final sets cut to
//!   `min(population, |A|, |B|)` points by the same iterative crowding truncation
//!   ([`crowding_truncation`]), then GD, IGD and normalised hypervolume with rank-sum tests
//!   (GD of Definition 18 divides by the set size, so sets of 500 and 100 are not comparable);
//! - (c) GD against the set size k ([`set_sizes`](BenchmarkConfig::set_sizes)): BB-CMOPSO with
//!   reserves of k and NSGA-II with a population of k, with the mean root-mean-square distance
//!   `GD sqrt(k)` beside the GD.
//!
//! Every (problem, algorithm, size, run) is an independent job: run `r` (0-based) of every
//! problem, algorithm and size is seeded with `Xoshiro256PlusPlus::seed_from_u64(seed + r)`
//! (wrapping; `seed_from_u64` spreads neighbouring seeds through SplitMix64), so the two
//! algorithms meet the same seeds ("the initial population is set at the same potential",
//! Section 5.3.3) and any run can be repeated alone. With the `parallel` feature the jobs run
//! on the ambient rayon pool (the caller chooses the threads with
//! `rayon::ThreadPool::install`); each is a pure function of its seed and the results are
//! collected in job order, so the [`BenchmarkReport`] is bit-identical at any thread count.
//!
//! Indicators, per run, of the run's feasible non-dominated set against
//! [`reference_points`](BenchmarkConfig::reference_points) points of the problem's analytic
//! front: GD of Definition 18 (`sqrt(sum d_i^2) / k`), SP of Definition 17 (Schott's spacing),
//! IGD (mean distance from the reference points to the set) and the normalised hypervolume (the
//! set's hypervolume over the reference front's, with the reference point at the reference
//! front's nadir plus 10 % of its range in each objective). A run that finds no feasible
//! solution gets no indicator values and is counted apart.
//!
//! A long benchmark can keep a journal ([`run_with_journal`]): every finished run is recorded
//! in a file, rewritten atomically ([`crate::write_atomically`]) at most twice a second and at
//! the end; a benchmark killed and run again with the same configuration and file skips the
//! runs the file holds and reports as an uninterrupted one.
//!
//! ```
//! use skyfront_moo::AlgorithmKind;
//! use skyfront_moo::benchmark::{self, BenchmarkConfig};
//!
//! let config = BenchmarkConfig {
//!     problems: vec!["bnh".into()],
//!     algorithms: vec![AlgorithmKind::BbCmopso, AlgorithmKind::Nsga2],
//!     runs: 3,
//!     evaluations: 400,
//!     population: 20,
//!     reserve: 30,
//!     set_sizes: vec![10],
//!     reference_points: 200,
//!     ..BenchmarkConfig::default()
//! };
//! let report = benchmark::run(&config, &|_finished| {})?;
//! // 2 algorithms x 3 runs, for the main runs and for set size 10.
//! assert_eq!(report.run_records.len(), 6);
//! assert_eq!(report.set_size_records.len(), 6);
//! assert!(report.markdown().contains("### (b) Equal size"));
//! let mut csv = Vec::new();
//! report.write_runs_csv(&mut csv)?;
//! assert_eq!(csv.iter().filter(|&&b| b == b'\n').count(), 7);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod journal;
mod report;
#[cfg(test)]
mod tests;

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::algorithm_kind::AlgorithmKind;
use crate::bbcmopso::{AngleSpace, BbCmopso, BbCmopsoParams, InitialSwarm};
use crate::error::{MooError, Result};
use crate::indicators::{
    crowding_truncation, generational_distance_paper, inverted_generational_distance,
    normalized_hypervolume, spacing,
};
use crate::nsga2::{Nsga2, Nsga2Params};
use crate::problems::{self, TestProblem};
use crate::runner::{RunResult, RunStatus, Termination};
use crate::stats::{RankSumMethod, Summary, rank_sum_test, summarize};

pub use journal::JOURNAL_FORMAT;
pub use report::format_statistic;

/// The largest [`runs`](BenchmarkConfig::runs) (docs/limits.md).
pub const MAX_RUNS: usize = 100_000_000;
/// The largest [`population`](BenchmarkConfig::population), reserve capacity and set size.
pub const MAX_POPULATION: usize = 1_000_000;
/// The largest [`evaluations`](BenchmarkConfig::evaluations) budget of one run.
pub const MAX_EVALUATIONS: usize = 10_000_000_000;
/// The largest [`reference_points`](BenchmarkConfig::reference_points).
pub const MAX_REFERENCE_POINTS: usize = 1_000_000;
/// The largest bound on the rejection samples of [`InitialSwarm::Feasible`].
pub const MAX_INITIAL_SAMPLES: usize = MAX_POPULATION * 100;

/// What a benchmark runs: plain fields, [`Default`] the paper's Table 1 settings and the
/// workspace's standard comparison (three problems, both algorithms, 30 runs of 25,000
/// evaluations, set sizes 50 to 1000). Check it with [`validate`](Self::validate) (which
/// [`run`] calls first).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BenchmarkConfig {
    /// Test problems by registry name ([`problems::by_name`]), in report order.
    pub problems: Vec<String>,
    /// Algorithms, in report order.
    pub algorithms: Vec<AlgorithmKind>,
    /// Independent runs per problem, algorithm and size (run `r` is seeded `seed + r`).
    pub runs: usize,
    /// Evaluations per run, the initial population included.
    pub evaluations: usize,
    /// NSGA-II's population and BB-CMOPSO's swarm size (the paper's 100).
    pub population: usize,
    /// Capacity of both BB-CMOPSO reserve sets (the paper's potential `M_a`, Section 6: 500).
    pub reserve: usize,
    /// BB-CMOPSO's initial swarm (Step 2).
    pub initial_swarm: InitialSwarm,
    /// BB-CMOPSO: the probability of a Gaussian coordinate in Eq. (67) (the paper's 0.5).
    pub gaussian_probability: f64,
    /// BB-CMOPSO: `lambda_1` of rule (b)'s sparse-area test (1).
    pub sparse_factor: f64,
    /// BB-CMOPSO's leader-angle frame (Definition 16).
    pub angle_space: AngleSpace,
    /// Set sizes k of section (c), in report order; empty skips the section.
    pub set_sizes: Vec<usize>,
    /// Base seed: run `r` uses `seed + r` (wrapping).
    pub seed: u64,
    /// Points sampled on each analytic reference front.
    pub reference_points: usize,
}

impl Default for BenchmarkConfig {
    fn default() -> Self {
        Self {
            problems: vec!["bnh-paper".into(), "bnh".into(), "osy".into()],
            algorithms: AlgorithmKind::ALL.to_vec(),
            runs: 30,
            evaluations: 25_000,
            population: 100,
            reserve: 500,
            initial_swarm: InitialSwarm::Uniform,
            gaussian_probability: 0.5,
            sparse_factor: 1.0,
            angle_space: AngleSpace::Raw,
            set_sizes: vec![50, 100, 200, 500, 1000],
            seed: 1,
            reference_points: 10_000,
        }
    }
}

fn invalid(name: &'static str, reason: String) -> MooError {
    MooError::InvalidParameter { name, reason }
}

/// `value` within `low..=high`, or an error naming the field.
fn within(name: &'static str, value: usize, low: usize, high: usize) -> Result<()> {
    if value > high {
        return Err(invalid(
            name,
            format!("{value} exceeds the limit of {high} (docs/limits.md)"),
        ));
    }
    if value < low {
        return Err(invalid(
            name,
            format!("must be at least {low}, got {value}"),
        ));
    }
    Ok(())
}

/// The first name that `names` holds twice.
fn repeated<T: PartialEq>(names: &[T]) -> Option<&T> {
    names
        .iter()
        .enumerate()
        .find(|(i, name)| names[..*i].contains(name))
        .map(|(_, name)| name)
}

impl BenchmarkConfig {
    /// Checks every field before any run, so that a bad value fails at once.
    ///
    /// # Errors
    /// [`MooError::InvalidParameter`] naming the field (`runs`, `population`, `set_sizes`, or
    /// a BB-CMOPSO parameter such as `gaussian_probability`), with the value and the bound;
    /// [`MooError::UnknownProblem`] for a problem not in the registry.
    pub fn validate(&self) -> Result<()> {
        within("runs", self.runs, 1, MAX_RUNS)?;
        within("evaluations", self.evaluations, 1, MAX_EVALUATIONS)?;
        within("population", self.population, 2, MAX_POPULATION)?;
        within("reserve", self.reserve, 1, MAX_POPULATION)?;
        within(
            "reference_points",
            self.reference_points,
            2,
            MAX_REFERENCE_POINTS,
        )?;
        if let InitialSwarm::Feasible { max_samples } = self.initial_swarm {
            within("initial_swarm", max_samples, 0, MAX_INITIAL_SAMPLES)?;
        }
        for &k in &self.set_sizes {
            within("set_sizes", k, 2, MAX_POPULATION)?;
        }
        if let Some(k) = repeated(&self.set_sizes) {
            return Err(invalid("set_sizes", format!("lists {k} twice")));
        }
        if self.problems.is_empty() {
            return Err(invalid("problems", "needs at least one problem".to_owned()));
        }
        if let Some(name) = repeated(&self.problems) {
            return Err(invalid("problems", format!("lists {name:?} twice")));
        }
        for name in &self.problems {
            problems::by_name(name)?;
        }
        if self.algorithms.is_empty() {
            return Err(invalid(
                "algorithms",
                "needs at least one algorithm".to_owned(),
            ));
        }
        if let Some(algorithm) = repeated(&self.algorithms) {
            return Err(invalid("algorithms", format!("lists {algorithm} twice")));
        }
        // BB-CMOPSO's own checks (named fields), for every reserve capacity it will run with.
        if self.algorithms.contains(&AlgorithmKind::BbCmopso) {
            for &reserve in std::iter::once(&self.reserve).chain(&self.set_sizes) {
                self.bbcmopso_params(reserve).validate()?;
            }
        }
        Ok(())
    }

    /// How many runs the benchmark makes: problems x algorithms x runs x (1 + set sizes).
    pub fn job_count(&self) -> usize {
        self.problems
            .len()
            .saturating_mul(self.algorithms.len())
            .saturating_mul(self.runs)
            .saturating_mul(self.set_sizes.len().saturating_add(1))
    }

    /// BB-CMOPSO's parameters with reserve sets of `reserve` (Table 1's otherwise).
    fn bbcmopso_params(&self, reserve: usize) -> BbCmopsoParams {
        BbCmopsoParams {
            swarm_size: self.population,
            feasible_capacity: reserve,
            infeasible_capacity: reserve,
            angle_space: self.angle_space,
            gaussian_probability: self.gaussian_probability,
            sparse_factor: self.sparse_factor,
            initial_swarm: self.initial_swarm,
            ..BbCmopsoParams::paper_table1()
        }
    }

    /// The jobs in order: per problem, the main runs (per algorithm, per run), then per set
    /// size the runs of section (c).
    fn jobs(&self) -> Vec<Job> {
        let mut jobs = Vec::with_capacity(self.job_count());
        for problem in 0..self.problems.len() {
            let main = Sizes {
                reserve: self.reserve,
                population: self.population,
            };
            for &algorithm in &self.algorithms {
                for run in 0..self.runs {
                    jobs.push(Job {
                        problem,
                        algorithm,
                        sizes: main,
                        run,
                        set_size: None,
                    });
                }
            }
            for &k in &self.set_sizes {
                let sizes = Sizes {
                    reserve: k,
                    population: k,
                };
                for &algorithm in &self.algorithms {
                    for run in 0..self.runs {
                        jobs.push(Job {
                            problem,
                            algorithm,
                            sizes,
                            run,
                            set_size: Some(k),
                        });
                    }
                }
            }
        }
        jobs
    }
}

/// BB-CMOPSO's initial swarm as the report names it (`uniform` or `feasible`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitialSwarmKind {
    /// Uniform in the box.
    Uniform,
    /// Feasible, by rejection sampling.
    Feasible,
}

impl From<InitialSwarm> for InitialSwarmKind {
    fn from(initial: InitialSwarm) -> Self {
        match initial {
            InitialSwarm::Uniform => Self::Uniform,
            InitialSwarm::Feasible { .. } => Self::Feasible,
        }
    }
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Problem name.
    pub problem: String,
    /// Algorithm.
    pub algorithm: AlgorithmKind,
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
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
    /// Every indicator, in report order.
    pub const ALL: [Indicator; 4] = [Self::Gd, Self::Sp, Self::Igd, Self::Hv];
    /// The indicators of the equal-size comparison (SP does not depend on the cut's purpose).
    pub const EQUAL_SIZE: [Indicator; 3] = [Self::Gd, Self::Igd, Self::Hv];

    /// The label in the report's tables.
    pub fn label(self) -> &'static str {
        match self {
            Self::Gd => "GD",
            Self::Sp => "SP",
            Self::Igd => "IGD",
            Self::Hv => "HV (normalised)",
        }
    }

    /// Whether larger values are better (the hypervolume only).
    pub fn larger_is_better(self) -> bool {
        self == Self::Hv
    }

    /// This indicator's value in `indicators`.
    pub fn of(self, indicators: &Indicators) -> Option<f64> {
        match self {
            Self::Gd => indicators.gd,
            Self::Sp => indicators.sp,
            Self::Igd => indicators.igd,
            Self::Hv => indicators.hv,
        }
    }
}

/// Summary of one indicator for one problem and algorithm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SummaryRecord {
    /// Problem name.
    pub problem: String,
    /// Algorithm.
    pub algorithm: AlgorithmKind,
    /// Indicator.
    pub indicator: Indicator,
    /// Runs with a feasible result.
    pub feasible_runs: usize,
    /// The statistics (`None` when no run had a value).
    pub summary: Option<Summary>,
}

/// A two-sided Wilcoxon rank-sum test between two algorithms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestRecord {
    /// Problem name.
    pub problem: String,
    /// Indicator.
    pub indicator: Indicator,
    /// First algorithm.
    pub first: AlgorithmKind,
    /// Second algorithm.
    pub second: AlgorithmKind,
    /// Mann-Whitney U of the first sample.
    pub u: f64,
    /// Two-sided p-value.
    pub p_value: f64,
    /// The algorithm with the better median (`None` on equal medians).
    pub better: Option<AlgorithmKind>,
}

/// Section (b): one seed's pair of fronts cut to the same size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetSizeRecord {
    /// Problem name.
    pub problem: String,
    /// Algorithm.
    pub algorithm: AlgorithmKind,
    /// k: BB-CMOPSO's reserve capacity or NSGA-II's population.
    pub set_size: usize,
    /// Run index.
    pub run: usize,
    /// Size of the final feasible non-dominated set.
    pub front_size: usize,
    /// GD of Definition 18.
    pub gd: Option<f64>,
    /// The root-mean-square distance to the front, `GD sqrt(front size)`.
    pub rms_distance: Option<f64>,
    /// IGD.
    pub igd: Option<f64>,
}

/// Section (c): the runs of one problem, algorithm and set size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetSizeSummary {
    /// Problem name.
    pub problem: String,
    /// Algorithm.
    pub algorithm: AlgorithmKind,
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

/// Everything a benchmark computes (serde: `skyfront bench` writes it as `results.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BenchmarkReport {
    /// Evaluations per run.
    pub evaluations: usize,
    /// Runs per problem and algorithm.
    pub runs: usize,
    /// Population / swarm size.
    pub population: usize,
    /// BB-CMOPSO's reserve capacities.
    pub reserve: usize,
    /// BB-CMOPSO's initial swarm.
    pub initial_swarm: InitialSwarmKind,
    /// BB-CMOPSO's Eq. (67) probability.
    pub gaussian_probability: f64,
    /// BB-CMOPSO's `lambda_1`.
    pub sparse_factor: f64,
    /// Base seed.
    pub seed: u64,
    /// Points of each reference front.
    pub reference_points: usize,
    /// BB-CMOPSO's angle frame.
    pub angle_space: AngleSpace,
    /// Problems, in order.
    pub problems: Vec<String>,
    /// Algorithms, in order.
    pub algorithms: Vec<AlgorithmKind>,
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

impl BenchmarkReport {
    /// The run of median IGD of `algorithm` on `problem` (the lower middle for an even count,
    /// ties by run index), `None` when no run of it was feasible.
    pub fn median_igd_run(&self, problem: &str, algorithm: AlgorithmKind) -> Option<&RunRecord> {
        let mut runs: Vec<&RunRecord> = self
            .run_records
            .iter()
            .filter(|r| {
                r.problem == problem && r.algorithm == algorithm && r.indicators.igd.is_some()
            })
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
}

/// What an observer of [`run`] is told when a job finishes (on the worker thread that ran it).
#[derive(Debug)]
pub struct JobFinished<'a> {
    /// The job's index in the benchmark's order.
    pub index: usize,
    /// Jobs finished so far, this one included.
    pub finished: usize,
    /// Jobs in the benchmark ([`BenchmarkConfig::job_count`]).
    pub total: usize,
    /// Whether the run was taken from the journal rather than run.
    pub from_journal: bool,
    /// The run's record.
    pub record: &'a RunRecord,
}

/// The observer of a benchmark: called once per finished job, from any worker thread.
pub type JobObserver<'a> = dyn Fn(&JobFinished<'_>) + Sync + 'a;

/// Runs the benchmark of `config` and computes its statistics (no files).
///
/// # Errors
/// [`BenchmarkConfig::validate`]'s errors; [`MooError::BenchmarkRun`] for a failing run.
pub fn run(config: &BenchmarkConfig, observer: &JobObserver<'_>) -> Result<BenchmarkReport> {
    execute(config, None, observer)
}

/// [`run`] with a journal in `path`: the runs `path` already holds (of the same
/// configuration) are taken from it, every finished run is recorded, and the file is rewritten
/// atomically at most twice a second and at the end, whatever happened (a failing run included).
///
/// # Errors
/// As [`run`]; [`MooError::InvalidCheckpoint`] (naming `path`) when the file is not a
/// benchmark journal or was written for another configuration; [`MooError::Io`] when it
/// cannot be read or written.
pub fn run_with_journal(
    config: &BenchmarkConfig,
    path: &Path,
    observer: &JobObserver<'_>,
) -> Result<BenchmarkReport> {
    execute(config, Some(path), observer)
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
    let front = problem.reference_front(points)?;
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

/// The sizes of one run: BB-CMOPSO's reserve capacity and NSGA-II's population (the swarm is
/// always the configuration's population).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Sizes {
    reserve: usize,
    population: usize,
}

/// One run of the benchmark.
#[derive(Debug, Clone, Copy)]
struct Job {
    problem: usize,
    algorithm: AlgorithmKind,
    sizes: Sizes,
    run: usize,
    /// The set size of section (c), `None` for the main runs.
    set_size: Option<usize>,
}

fn run_algorithm(
    config: &BenchmarkConfig,
    job: &Job,
    problem: &(dyn TestProblem + Send + Sync),
    seed: u64,
) -> Result<RunResult> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let termination = Termination::Evaluations(config.evaluations);
    match job.algorithm {
        AlgorithmKind::BbCmopso => {
            let mut optimizer = BbCmopso::new(config.bbcmopso_params(job.sizes.reserve))?;
            crate::runner::run(&mut optimizer, problem, &mut rng, &termination)
        }
        AlgorithmKind::Nsga2 => {
            let params = Nsga2Params {
                population_size: job.sizes.population,
                ..Nsga2Params::default()
            };
            let mut optimizer = Nsga2::new(params)?;
            crate::runner::run(&mut optimizer, problem, &mut rng, &termination)
        }
    }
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

fn one_job(config: &BenchmarkConfig, prepared: &Prepared, job: &Job) -> Result<RunRecord> {
    let seed = config.seed.wrapping_add(job.run as u64);
    let in_context = |source: MooError| MooError::BenchmarkRun {
        algorithm: job.algorithm,
        problem: prepared.name.clone(),
        run: job.run,
        source: Box::new(source),
    };
    let result = run_algorithm(config, job, prepared.problem.as_ref(), seed).map_err(in_context)?;
    let feasible = result.status == RunStatus::Feasible;
    let front: Vec<Vec<f64>> = if feasible {
        (0..result.front.len())
            .map(|i| result.front.objectives(i).to_vec())
            .collect()
    } else {
        Vec::new()
    };
    let indicators = indicators_of(&front, prepared).map_err(in_context)?;
    Ok(RunRecord {
        problem: prepared.name.clone(),
        algorithm: job.algorithm,
        run: job.run,
        seed,
        evaluations: result.evaluations,
        feasible,
        front_size: front.len(),
        indicators,
        front,
    })
}

fn execute(
    config: &BenchmarkConfig,
    journal_path: Option<&Path>,
    observer: &JobObserver<'_>,
) -> Result<BenchmarkReport> {
    config.validate()?;
    let prepared: Vec<Prepared> = config
        .problems
        .iter()
        .map(|name| prepare(name, config.reference_points))
        .collect::<Result<_>>()?;
    let jobs = config.jobs();
    let total = jobs.len();
    let journal = journal_path
        .map(|path| journal::Journal::open(path, config, total).map(std::sync::Mutex::new))
        .transpose()?;
    fn lock(
        journal: &std::sync::Mutex<journal::Journal>,
    ) -> std::sync::MutexGuard<'_, journal::Journal> {
        // A poisoned lock only means another job panicked; the map of records is whole.
        journal
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
    let finished = AtomicUsize::new(0);
    let one = |(index, job): (usize, &Job)| -> Result<(Option<usize>, RunRecord)> {
        let done = journal
            .as_ref()
            .and_then(|j| lock(j).record_of(index).cloned());
        let from_journal = done.is_some();
        let record = match done {
            Some(record) => record,
            None => {
                let record = one_job(config, &prepared[job.problem], job)?;
                if let Some(journal) = &journal {
                    lock(journal).record(index, &record)?;
                }
                record
            }
        };
        observer(&JobFinished {
            index,
            finished: finished.fetch_add(1, Ordering::Relaxed) + 1,
            total,
            from_journal,
            record: &record,
        });
        Ok((job.set_size, record))
    };
    #[cfg(feature = "parallel")]
    let records: Result<Vec<_>> = {
        use rayon::prelude::*;
        jobs.par_iter().enumerate().map(one).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let records: Result<Vec<_>> = jobs.iter().enumerate().map(one).collect();
    // Whatever happened, the finished runs are on disk.
    if let Some(journal) = &journal {
        lock(journal).write()?;
    }
    assemble(config, &prepared, records?)
}

/// The report of the finished runs (in job order).
fn assemble(
    config: &BenchmarkConfig,
    prepared: &[Prepared],
    all_records: Vec<(Option<usize>, RunRecord)>,
) -> Result<BenchmarkReport> {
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
    let both = config.algorithms.contains(&AlgorithmKind::BbCmopso)
        && config.algorithms.contains(&AlgorithmKind::Nsga2);
    for p in prepared {
        let values = |algorithm: AlgorithmKind, indicator: Indicator| -> Vec<f64> {
            run_records
                .iter()
                .filter(|r| r.problem == p.name && r.algorithm == algorithm)
                .filter_map(|r| indicator.of(&r.indicators))
                .collect()
        };
        let feasible = |algorithm: AlgorithmKind| {
            run_records
                .iter()
                .filter(|r| r.problem == p.name && r.algorithm == algorithm && r.feasible)
                .count()
        };
        let (s, t) = summarize_and_test(
            &p.name,
            &config.algorithms,
            &Indicator::ALL,
            &values,
            &feasible,
        );
        summaries.extend(s);
        tests.extend(t);
        if both {
            let records = equal_size_records(config, p, &run_records)?;
            let pair = [AlgorithmKind::BbCmopso, AlgorithmKind::Nsga2];
            let values = |algorithm: AlgorithmKind, indicator: Indicator| -> Vec<f64> {
                records
                    .iter()
                    .filter_map(|r| {
                        indicator.of(match algorithm {
                            AlgorithmKind::BbCmopso => &r.bb_cmopso,
                            AlgorithmKind::Nsga2 => &r.nsga2,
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
    let set_size_summaries = summarize_set_sizes(config, &set_size_records);
    Ok(BenchmarkReport {
        evaluations: config.evaluations,
        runs: config.runs,
        population: config.population,
        reserve: config.reserve,
        initial_swarm: config.initial_swarm.into(),
        gaussian_probability: config.gaussian_probability,
        sparse_factor: config.sparse_factor,
        seed: config.seed,
        reference_points: config.reference_points,
        angle_space: config.angle_space,
        problems: config.problems.clone(),
        algorithms: config.algorithms.clone(),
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

/// The sample of one algorithm and indicator.
type Sample<'a> = dyn Fn(AlgorithmKind, Indicator) -> Vec<f64> + 'a;

/// Summaries of every indicator and algorithm, and the rank-sum tests of every pair, for one
/// problem; `values(algorithm, indicator)` gives the sample, `feasible(algorithm)` the count
/// of feasible runs.
fn summarize_and_test(
    problem: &str,
    algorithms: &[AlgorithmKind],
    indicators: &[Indicator],
    values: &Sample<'_>,
    feasible: &dyn Fn(AlgorithmKind) -> usize,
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
                let (Ok(ma), Ok(mb)) = (crate::stats::median(&a), crate::stats::median(&b)) else {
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
    config: &BenchmarkConfig,
    prepared: &Prepared,
    run_records: &[RunRecord],
) -> Result<Vec<EqualSizeRecord>> {
    let find = |algorithm: AlgorithmKind, run: usize| {
        run_records.iter().find(|r| {
            r.problem == prepared.name && r.algorithm == algorithm && r.run == run && r.feasible
        })
    };
    let mut records = Vec::new();
    for run in 0..config.runs {
        let (Some(a), Some(b)) = (
            find(AlgorithmKind::BbCmopso, run),
            find(AlgorithmKind::Nsga2, run),
        ) else {
            continue;
        };
        let size = config.population.min(a.front.len()).min(b.front.len());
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

fn summarize_set_sizes(config: &BenchmarkConfig, records: &[SetSizeRecord]) -> Vec<SetSizeSummary> {
    let mut out = Vec::new();
    for problem in &config.problems {
        for &set_size in &config.set_sizes {
            for &algorithm in &config.algorithms {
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
                    front_size: crate::stats::mean(&sizes).ok(),
                    gd: summarize(&sample(|r| r.gd)).ok(),
                    rms_distance: crate::stats::mean(&sample(|r| r.rms_distance)).ok(),
                    igd: crate::stats::mean(&sample(|r| r.igd)).ok(),
                });
            }
        }
    }
    out
}
