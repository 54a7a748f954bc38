//! The benchmark's configuration, its jobs and its records: the types that [`super::run`]
//! takes and returns, which the journal and the report read (a module of its own, so that
//! they use it and `benchmark` only re-exports it).

use serde::{Deserialize, Serialize};

use crate::algorithm_kind::AlgorithmKind;
use crate::bbcmopso::{AngleSpace, BbCmopsoParams, InitialSwarm, InitialSwarmKind};
use crate::error::{MooError, Result};
use crate::problems;
use crate::stats::Summary;

/// The largest [`runs`](BenchmarkConfig::runs) (docs/limits.md).
pub const MAX_RUNS: usize = 100_000_000;
/// The largest [`population`](BenchmarkConfig::population), reserve capacity and set size.
pub const MAX_POPULATION: usize = crate::MAX_POPULATION;
/// The largest [`evaluations`](BenchmarkConfig::evaluations) budget of one run.
pub const MAX_EVALUATIONS: usize = 10_000_000_000;
/// The largest [`reference_points`](BenchmarkConfig::reference_points).
pub const MAX_REFERENCE_POINTS: usize = 1_000_000;
/// The largest bound on the rejection samples of [`InitialSwarm::Feasible`].
pub const MAX_INITIAL_SAMPLES: usize = MAX_POPULATION * 100;

/// What a benchmark runs: plain fields, [`Default`] the paper's Table 1 settings and the
/// workspace's standard comparison (three problems, both algorithms, 30 runs of 25,000
/// evaluations, set sizes 50 to 1000). Check it with [`validate`](Self::validate) (which
/// [`run`](super::run) calls first).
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
    /// Base seed: run `r` uses `seed + r` (checked by [`BenchmarkConfig::validate`] not to pass
    /// `u64::MAX`).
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
        // Run `r` is seeded `seed + r`: the last run's seed must not wrap past 2^64 - 1 to 0
        // (`--seed 18446744073709551615 --runs 2` ran seeds u64::MAX and 0).
        let last = (self.runs as u64).saturating_sub(1);
        if self.seed.checked_add(last).is_none() {
            return Err(invalid(
                "seed",
                format!(
                    "{} with {} runs would seed past 2^64 - 1 (run r is seeded seed + r): use a \
                     seed of at most {}",
                    self.seed,
                    self.runs,
                    u64::MAX - last
                ),
            ));
        }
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
    pub(super) fn bbcmopso_params(&self, reserve: usize) -> BbCmopsoParams {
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
    pub(super) fn jobs(&self) -> Vec<Job> {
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

/// The sizes of one run: BB-CMOPSO's reserve capacity and NSGA-II's population (the swarm is
/// always the configuration's population).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Sizes {
    pub(super) reserve: usize,
    pub(super) population: usize,
}

/// One run of the benchmark.
#[derive(Debug, Clone, Copy)]
pub(super) struct Job {
    pub(super) problem: usize,
    pub(super) algorithm: AlgorithmKind,
    pub(super) sizes: Sizes,
    pub(super) run: usize,
    /// The set size of section (c), `None` for the main runs.
    pub(super) set_size: Option<usize>,
}
