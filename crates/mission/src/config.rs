//! The settings of one plan: the optimiser with all its parameters ([`Algorithm`]), and the
//! plain, validated short form of `skyfront plan`'s options ([`PlanConfig`]).

use serde::{Deserialize, Serialize};
use skyfront_moo::bbcmopso::{BbCmopsoParams, Kernels};
use skyfront_moo::{AlgorithmKind, EvaluationMode, Nsga2Params};
use skyfront_trajectory::Scenario;
use skyfront_trajectory::decision::{ChoiceRule, paper_choices};

use crate::error::{MissionError, Result};

/// Generations of the default run, the initial population being generation 1 (pymoo's count):
/// 500 iterations after the initial swarm (the paper's `T_max`). The paper does not state its
/// iteration count; this one keeps the default run under 10 s on a 2-core machine.
pub const DEFAULT_GENERATIONS: usize = 501;

/// Particles (population) of the default run: the paper's M = 500.
pub const DEFAULT_POPULATION: usize = 500;

/// The largest population (swarm) a plan accepts (docs/limits.md), checked before anything of
/// that size is allocated.
pub const MAX_POPULATION: usize = 1_000_000;

/// The largest number of generations a plan accepts (docs/limits.md).
pub const MAX_GENERATIONS: usize = 100_000_000;

/// Generations between two checkpoints when none is given (`skyfront plan --checkpoint`),
/// after the initial one.
pub const DEFAULT_CHECKPOINT_EVERY: usize = 50;

/// A plan may use at most this many worker threads per core of the machine: more only costs
/// the time of starting them.
pub const THREADS_PER_CORE: usize = 4;

/// The most worker threads a run may ask for on this machine: [`THREADS_PER_CORE`] times its
/// cores (`std::thread::available_parallelism`, 1 when unknown).
pub fn max_threads() -> usize {
    std::thread::available_parallelism()
        .map_or(1, usize::from)
        .saturating_mul(THREADS_PER_CORE)
}

/// How to plan, in short: the optimiser at the plan's parameters, its size and length, the
/// seed, the threads and the decision rules ([`crate::plan`]'s settings; the
/// [`crate::Planner`] reaches every parameter and stopping rule). `Default` is `skyfront plan`
/// with no options: BB-CMOPSO, M = 500 (reserve sets of 500), 501 generations (T = 500
/// iterations), seed 1, all cores, the scenario's choices (else the paper's six).
///
/// ```
/// use skyfront_mission::PlanConfig;
/// let config = PlanConfig { population: 0, ..PlanConfig::default() };
/// assert!(config.validate().unwrap_err().to_string().contains("population"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlanConfig {
    /// The optimiser.
    pub algorithm: AlgorithmKind,
    /// Population (swarm) size M; BB-CMOPSO's reserve sets hold as many trajectories (the
    /// paper's M_a).
    pub population: usize,
    /// Generations G, the initial population being generation 1: the run evaluates M G
    /// trajectories (G = T + 1 for the paper's T iterations).
    pub generations: usize,
    /// Seed of the Xoshiro256++ generator (same seed, same result, whatever the threads).
    pub seed: u64,
    /// Worker threads for evaluation; `None`: all cores. Results do not depend on it.
    pub threads: Option<usize>,
    /// Decision rules; `None`: the scenario's `[plan]` choices, else the paper's six.
    pub choices: Option<Vec<ChoiceRule>>,
    /// BB-CMOPSO's kernels (the same results either way; [`Kernels::Reference`] is the
    /// paper's rules as written, slower). Default fast; not written when fast.
    #[serde(skip_serializing_if = "Kernels::is_fast")]
    pub kernels: Kernels,
}

impl Default for PlanConfig {
    fn default() -> Self {
        Self {
            algorithm: AlgorithmKind::BbCmopso,
            population: DEFAULT_POPULATION,
            generations: DEFAULT_GENERATIONS,
            seed: 1,
            threads: None,
            choices: None,
            kernels: Kernels::Fast,
        }
    }
}

impl PlanConfig {
    /// Checks every field: population in `1..=`[`MAX_POPULATION`], generations in
    /// `1..=`[`MAX_GENERATIONS`], threads in `1..=`[`max_threads`], every rule valid, labels
    /// distinct.
    ///
    /// # Errors
    /// [`MissionError::InvalidConfig`] naming the field; [`MissionError::Trajectory`] for a
    /// rule [`ChoiceRule::validate`] refuses.
    pub fn validate(&self) -> Result<()> {
        check_population(self.population)?;
        check_generations(self.generations)?;
        check_threads(self.threads)?;
        check_choices(self.choices.as_deref().unwrap_or_default())
    }

    /// [`PlanConfig::validate`], and the run's memory for `scenario` with this population
    /// ([`Scenario::memory_estimate`]) within [`skyfront_trajectory::MEMORY_CEILING`]: what
    /// [`crate::plan`] checks before it allocates anything.
    ///
    /// # Errors
    /// As [`PlanConfig::validate`]; [`MissionError::InvalidConfig`] for `population` when the
    /// estimate passes the ceiling.
    pub fn validate_for(&self, scenario: &Scenario) -> Result<()> {
        self.validate()?;
        check_memory(scenario, self.population)
    }

    /// The decision rules a plan of `scenario` applies: these settings' if any, else the
    /// scenario's `[plan]` choices, else [`paper_choices`].
    pub fn rules_for(&self, scenario: &Scenario) -> Vec<ChoiceRule> {
        self.choices
            .clone()
            .or_else(|| scenario.plan.choices.clone())
            .unwrap_or_else(paper_choices)
    }

    /// The worker threads a plan uses: [`PlanConfig::threads`], else all cores.
    pub fn resolved_threads(&self) -> usize {
        resolved_threads(self.threads)
    }
}

/// The worker threads of a plan asking for `threads`: those, else all cores.
pub(crate) fn resolved_threads(threads: Option<usize>) -> usize {
    threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from))
}

/// A wall time written as seconds (`90`, `2.5`) or `[hh:]mm:ss` (`1:30`, `01:00:00`), for
/// `skyfront plan --time` and Python's `plan(time=...)`.
///
/// ```
/// use std::time::Duration;
/// use skyfront_mission::parse_time;
/// assert_eq!(parse_time("90").unwrap(), Duration::from_secs(90));
/// assert_eq!(parse_time("1:02:03").unwrap(), Duration::from_secs(3723));
/// assert!(parse_time("0").is_err() && parse_time("1:75").is_err());
/// ```
///
/// # Errors
/// [`MissionError::InvalidConfig`] (`time`) for anything else, or a time that is not positive.
pub fn parse_time(text: &str) -> Result<std::time::Duration> {
    let bad = |why: &str| MissionError::InvalidConfig {
        field: "time",
        reason: format!("{text:?} {why} (give seconds, e.g. 90, or hh:mm:ss, e.g. 00:01:30)"),
    };
    let fields: Vec<&str> = text.trim().split(':').collect();
    if fields.len() > 3 {
        return Err(bad("has more than three fields"));
    }
    let (last, whole) = fields.split_last().ok_or_else(|| bad("is empty"))?;
    let mut seconds: f64 = last
        .parse()
        .map_err(|_| bad("is not a number of seconds"))?;
    if !seconds.is_finite() || seconds < 0.0 || (!whole.is_empty() && seconds >= 60.0) {
        return Err(bad("is not a time"));
    }
    for (k, field) in whole.iter().rev().enumerate() {
        let value: u64 = field.parse().map_err(|_| bad("is not a time"))?;
        if k == 0 && whole.len() == 2 && value >= 60 {
            return Err(bad("has minutes past 59"));
        }
        seconds += value as f64 * if k == 0 { 60.0 } else { 3600.0 };
    }
    if seconds <= 0.0 {
        return Err(bad("is not positive"));
    }
    let time = std::time::Duration::try_from_secs_f64(seconds).map_err(|_| bad("is too long"))?;
    if time.is_zero() {
        // Positive, but below the clock's nanosecond (`1e-300`).
        return Err(bad("is shorter than a nanosecond"));
    }
    Ok(time)
}

fn invalid<T>(field: &'static str, reason: String) -> Result<T> {
    Err(MissionError::InvalidConfig { field, reason })
}

/// A population in `1..=`[`MAX_POPULATION`].
pub(crate) fn check_population(population: usize) -> Result<()> {
    if population == 0 {
        return invalid("population", "must be at least 1".into());
    }
    if population > MAX_POPULATION {
        return invalid(
            "population",
            format!("{population} exceeds the limit of {MAX_POPULATION} (docs/limits.md)"),
        );
    }
    Ok(())
}

/// Generations in `1..=`[`MAX_GENERATIONS`].
pub(crate) fn check_generations(generations: usize) -> Result<()> {
    if generations == 0 {
        return invalid(
            "generations",
            "must be at least 1 (the initial population is generation 1)".into(),
        );
    }
    if generations > MAX_GENERATIONS {
        return invalid(
            "generations",
            format!("{generations} exceeds the limit of {MAX_GENERATIONS} (docs/limits.md)"),
        );
    }
    Ok(())
}

/// Threads in `1..=`[`max_threads`] when given.
pub(crate) fn check_threads(threads: Option<usize>) -> Result<()> {
    match threads {
        Some(0) => invalid("threads", "must be at least 1".into()),
        Some(threads) if threads > max_threads() => invalid(
            "threads",
            format!(
                "{threads} exceeds the limit of {THREADS_PER_CORE} per core ({} here)",
                max_threads()
            ),
        ),
        _ => Ok(()),
    }
}

/// Every rule valid, labels distinct.
pub(crate) fn check_choices(rules: &[ChoiceRule]) -> Result<()> {
    for (k, rule) in rules.iter().enumerate() {
        rule.validate()?;
        // Ignoring case: labels name files (`mission_A.plan`, `mission_a.plan`), one file on
        // a case-insensitive file system.
        if let Some(other) = rules[..k]
            .iter()
            .find(|r| r.label().eq_ignore_ascii_case(rule.label()))
        {
            let reason = if other.label() == rule.label() {
                format!("two rules are labelled {:?}", rule.label())
            } else {
                format!(
                    "rules labelled {:?} and {:?} would write the same files on a \
                     case-insensitive file system: labels must differ in more than case",
                    other.label(),
                    rule.label()
                )
            };
            return invalid("choices", reason);
        }
    }
    Ok(())
}

/// The run's memory for `scenario` with `population` ([`Scenario::memory_estimate`]) within
/// [`skyfront_trajectory::MEMORY_CEILING`].
pub(crate) fn check_memory(scenario: &Scenario, population: usize) -> Result<()> {
    let estimate = scenario.memory_estimate(population);
    if estimate > skyfront_trajectory::MEMORY_CEILING {
        return invalid(
            "population",
            format!(
                "the run is estimated to need {estimate} bytes, above the ceiling of {} \
                 (docs/limits.md): use a smaller population or scenario",
                skyfront_trajectory::MEMORY_CEILING
            ),
        );
    }
    Ok(())
}

/// A plan's optimiser with every parameter (skyfront-moo's), written to the plan checkpoint.
///
/// [`Algorithm::bb_cmopso`] and [`Algorithm::nsga2`] are the plan's settings for a population:
/// BB-CMOPSO with reserve sets as large as the swarm (the paper's M_a = M), NSGA-II at its
/// defaults, both evaluating in parallel. Change any parameter on the params themselves, e.g.
/// reserve sets of 200 for a swarm of 500:
///
/// ```
/// use skyfront_mission::Algorithm;
/// let mut algorithm = Algorithm::bb_cmopso(500);
/// if let Algorithm::BbCmopso(params) = &mut algorithm {
///     params.feasible_capacity = 200;
///     params.infeasible_capacity = 200;
///     params.mutation_chi = 3.0;
/// }
/// assert_eq!(algorithm.population(), 500);
/// assert_eq!(algorithm.reserve(), Some([200, 200]));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Algorithm {
    /// The paper's BB-CMOPSO.
    BbCmopso(BbCmopsoParams),
    /// NSGA-II.
    Nsga2(Nsga2Params),
}

impl Default for Algorithm {
    /// The default plan's: BB-CMOPSO with M = 500 and reserve sets of 500.
    fn default() -> Self {
        Self::bb_cmopso(DEFAULT_POPULATION)
    }
}

impl Algorithm {
    /// BB-CMOPSO at the plan's settings: a swarm of `population`, reserve sets as large,
    /// parallel evaluation, the paper's other parameters (skyfront-moo's defaults).
    #[must_use]
    pub fn bb_cmopso(population: usize) -> Self {
        Self::BbCmopso(BbCmopsoParams {
            swarm_size: population,
            feasible_capacity: population,
            infeasible_capacity: population,
            evaluation: EvaluationMode::Parallel,
            ..BbCmopsoParams::default()
        })
    }

    /// NSGA-II at the plan's settings: a population of `population`, parallel evaluation,
    /// skyfront-moo's defaults otherwise.
    #[must_use]
    pub fn nsga2(population: usize) -> Self {
        Self::Nsga2(Nsga2Params {
            population_size: population,
            evaluation: EvaluationMode::Parallel,
            ..Nsga2Params::default()
        })
    }

    /// The plan's settings of `kind` for `population` ([`Algorithm::bb_cmopso`],
    /// [`Algorithm::nsga2`]).
    #[must_use]
    pub fn of_kind(kind: AlgorithmKind, population: usize) -> Self {
        match kind {
            AlgorithmKind::BbCmopso => Self::bb_cmopso(population),
            AlgorithmKind::Nsga2 => Self::nsga2(population),
        }
    }

    /// Which optimiser.
    #[must_use]
    pub fn kind(&self) -> AlgorithmKind {
        match self {
            Self::BbCmopso(_) => AlgorithmKind::BbCmopso,
            Self::Nsga2(_) => AlgorithmKind::Nsga2,
        }
    }

    /// The population (swarm) size.
    #[must_use]
    pub fn population(&self) -> usize {
        match self {
            Self::BbCmopso(p) => p.swarm_size,
            Self::Nsga2(p) => p.population_size,
        }
    }

    /// Sets the population (swarm) size, nothing else.
    pub fn set_population(&mut self, population: usize) {
        match self {
            Self::BbCmopso(p) => p.swarm_size = population,
            Self::Nsga2(p) => p.population_size = population,
        }
    }

    /// BB-CMOPSO's reserve capacities `[feasible, infeasible]`; `None` for NSGA-II.
    #[must_use]
    pub fn reserve(&self) -> Option<[usize; 2]> {
        match self {
            Self::BbCmopso(p) => Some([p.feasible_capacity, p.infeasible_capacity]),
            Self::Nsga2(_) => None,
        }
    }

    /// BB-CMOPSO's kernels; `None` for NSGA-II.
    #[must_use]
    pub fn kernels(&self) -> Option<Kernels> {
        match self {
            Self::BbCmopso(p) => Some(p.kernels),
            Self::Nsga2(_) => None,
        }
    }

    /// Checks the parameters (skyfront-moo's own checks).
    ///
    /// # Errors
    /// [`MissionError::Moo`] naming the parameter.
    pub fn validate(&self) -> Result<()> {
        match self {
            Self::BbCmopso(p) => p.validate()?,
            Self::Nsga2(p) => p.validate()?,
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_the_paper_run() {
        let config = PlanConfig::default();
        assert_eq!(config.algorithm, AlgorithmKind::BbCmopso);
        assert_eq!(
            (config.population, config.generations, config.seed),
            (500, 501, 1)
        );
        assert!(config.validate().is_ok());
        assert_eq!(config.rules_for(&Scenario::paper()), paper_choices());
    }

    #[test]
    fn sizes_past_their_limits_are_refused_by_name_and_the_limits_themselves_pass() {
        let with = |population, generations, threads| PlanConfig {
            population,
            generations,
            threads,
            ..PlanConfig::default()
        };
        let field = |config: PlanConfig| match config.validate() {
            Err(MissionError::InvalidConfig { field, .. }) => field,
            other => panic!("expected a refusal, got {other:?}"),
        };
        assert_eq!(field(with(usize::MAX, 10, None)), "population");
        assert_eq!(field(with(MAX_POPULATION + 1, 10, None)), "population");
        assert_eq!(field(with(10, MAX_GENERATIONS + 1, None)), "generations");
        assert_eq!(field(with(10, 0, None)), "generations");
        assert_eq!(field(with(10, 10, Some(max_threads() + 1))), "threads");
        assert!(
            with(MAX_POPULATION, MAX_GENERATIONS, Some(max_threads()))
                .validate()
                .is_ok()
        );
        let message = with(usize::MAX, 10, None)
            .validate()
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("18446744073709551615 exceeds the limit of 1000000"),
            "{message}"
        );
    }

    #[test]
    fn the_memory_estimate_is_checked_against_the_scenario() {
        let paper = Scenario::paper();
        assert!(PlanConfig::default().validate_for(&paper).is_ok());
        let huge = PlanConfig {
            population: MAX_POPULATION,
            ..PlanConfig::default()
        };
        assert!(huge.validate().is_ok());
        let estimate = paper.memory_estimate(MAX_POPULATION);
        assert!(estimate > skyfront_trajectory::MEMORY_CEILING, "{estimate}");
        let message = huge.validate_for(&paper).unwrap_err().to_string();
        assert!(
            message.contains("population") && message.contains("ceiling"),
            "{message}"
        );
    }

    /// A time that is positive but below the clock's nanosecond says so, not "must be
    /// positive" from the optimiser (QA of 2026-12-25); a nanosecond itself passes.
    #[test]
    fn a_time_below_a_nanosecond_says_so() {
        match parse_time("1e-300") {
            Err(MissionError::InvalidConfig { field, reason }) => {
                assert_eq!(field, "time");
                assert!(reason.contains("shorter than a nanosecond"), "{reason}");
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
        assert_eq!(
            parse_time("1e-9").unwrap(),
            std::time::Duration::from_nanos(1)
        );
    }

    #[test]
    fn zero_threads_are_refused_by_name() {
        let config = PlanConfig {
            threads: Some(0),
            ..PlanConfig::default()
        };
        assert!(matches!(
            config.validate(),
            Err(MissionError::InvalidConfig {
                field: "threads",
                ..
            })
        ));
    }

    #[test]
    fn duplicate_labels_are_refused() {
        let knee = ChoiceRule::Knee { label: "k".into() };
        let config = PlanConfig {
            choices: Some(vec![knee.clone(), knee]),
            ..PlanConfig::default()
        };
        assert!(matches!(
            config.validate(),
            Err(MissionError::InvalidConfig {
                field: "choices",
                ..
            })
        ));
    }

    #[test]
    fn settings_rules_win_over_the_scenario_table() {
        let mut scenario = Scenario::paper();
        scenario.plan.choices = Some(vec![ChoiceRule::Knee {
            label: "file".into(),
        }]);
        let mut config = PlanConfig::default();
        assert_eq!(config.rules_for(&scenario)[0].label(), "file");
        config.choices = Some(vec![ChoiceRule::Knee {
            label: "mine".into(),
        }]);
        assert_eq!(config.rules_for(&scenario)[0].label(), "mine");
    }

    #[test]
    fn a_config_reads_from_toml_with_unknown_keys_refused() {
        let config: PlanConfig = toml::from_str("algorithm = \"nsga2\"\nseed = 9").unwrap();
        assert_eq!((config.algorithm, config.seed), (AlgorithmKind::Nsga2, 9));
        assert!(toml::from_str::<PlanConfig>("populaton = 3").is_err());
    }
}
