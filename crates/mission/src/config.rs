//! The settings of one plan: a plain, validated struct ([`PlanConfig`]).

use serde::{Deserialize, Serialize};
use skyfront_moo::AlgorithmKind;
use skyfront_moo::bbcmopso::Kernels;
use skyfront_trajectory::Scenario;
use skyfront_trajectory::decision::{ChoiceRule, paper_choices};

use crate::error::{MissionError, Result};

/// Iterations of the default run (after the initial swarm). The paper does not state its
/// iteration count; this one keeps the default run under 10 s on a 2-core machine.
pub const DEFAULT_ITERATIONS: usize = 500;

/// Particles (population) of the default run: the paper's M = 500.
pub const DEFAULT_POPULATION: usize = 500;

/// The largest population (swarm) a plan accepts (docs/limits.md), checked before anything of
/// that size is allocated.
pub const MAX_POPULATION: usize = 1_000_000;

/// The largest number of iterations a plan accepts (docs/limits.md).
pub const MAX_ITERATIONS: usize = 100_000_000;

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

/// How to plan: the optimiser, its size and length, the seed, the threads and the decision
/// rules. `Default` is `skyfront plan` with no options: BB-CMOPSO, M = 500, T = 500, seed 1,
/// all cores, the scenario's choices (else the paper's six).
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
    /// Population (swarm) size M; the archives hold as many trajectories (the paper's M_a).
    pub population: usize,
    /// Iterations T after the initial population: the run evaluates M (T + 1) trajectories.
    pub iterations: usize,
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
            iterations: DEFAULT_ITERATIONS,
            seed: 1,
            threads: None,
            choices: None,
            kernels: Kernels::Fast,
        }
    }
}

impl PlanConfig {
    /// Checks every field: population in `1..=`[`MAX_POPULATION`], iterations at most
    /// [`MAX_ITERATIONS`], threads in `1..=`[`max_threads`], every rule valid, labels distinct.
    ///
    /// # Errors
    /// [`MissionError::InvalidConfig`] naming the field; [`MissionError::Trajectory`] for a
    /// rule [`ChoiceRule::validate`] refuses.
    pub fn validate(&self) -> Result<()> {
        let invalid = |field, reason: String| Err(MissionError::InvalidConfig { field, reason });
        if self.population == 0 {
            return invalid("population", "must be at least 1".into());
        }
        if self.population > MAX_POPULATION {
            return invalid(
                "population",
                format!(
                    "{} exceeds the limit of {MAX_POPULATION} (docs/limits.md)",
                    self.population
                ),
            );
        }
        if self.iterations > MAX_ITERATIONS {
            return invalid(
                "iterations",
                format!(
                    "{} exceeds the limit of {MAX_ITERATIONS} (docs/limits.md)",
                    self.iterations
                ),
            );
        }
        match self.threads {
            Some(0) => return invalid("threads", "must be at least 1".into()),
            Some(threads) if threads > max_threads() => {
                return invalid(
                    "threads",
                    format!(
                        "{threads} exceeds the limit of {THREADS_PER_CORE} per core ({} here)",
                        max_threads()
                    ),
                );
            }
            _ => {}
        }
        let rules = self.choices.as_deref().unwrap_or_default();
        for (k, rule) in rules.iter().enumerate() {
            rule.validate()?;
            if rules[..k].iter().any(|r| r.label() == rule.label()) {
                return Err(MissionError::InvalidConfig {
                    field: "choices",
                    reason: format!("two rules are labelled {:?}", rule.label()),
                });
            }
        }
        Ok(())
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
        let estimate = scenario.memory_estimate(self.population);
        if estimate > skyfront_trajectory::MEMORY_CEILING {
            return Err(MissionError::InvalidConfig {
                field: "population",
                reason: format!(
                    "the run is estimated to need {estimate} bytes, above the ceiling of {} \
                     (docs/limits.md): use a smaller population or scenario",
                    skyfront_trajectory::MEMORY_CEILING
                ),
            });
        }
        Ok(())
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
        self.threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from))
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
            (config.population, config.iterations, config.seed),
            (500, 500, 1)
        );
        assert!(config.validate().is_ok());
        assert_eq!(config.rules_for(&Scenario::paper()), paper_choices());
    }

    #[test]
    fn sizes_past_their_limits_are_refused_by_name_and_the_limits_themselves_pass() {
        let with = |population, iterations, threads| PlanConfig {
            population,
            iterations,
            threads,
            ..PlanConfig::default()
        };
        let field = |config: PlanConfig| match config.validate() {
            Err(MissionError::InvalidConfig { field, .. }) => field,
            other => panic!("expected a refusal, got {other:?}"),
        };
        assert_eq!(field(with(usize::MAX, 10, None)), "population");
        assert_eq!(field(with(MAX_POPULATION + 1, 10, None)), "population");
        assert_eq!(field(with(10, MAX_ITERATIONS + 1, None)), "iterations");
        assert_eq!(field(with(10, 10, Some(max_threads() + 1))), "threads");
        assert!(
            with(MAX_POPULATION, MAX_ITERATIONS, Some(max_threads()))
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
