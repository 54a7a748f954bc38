//! The settings of one plan: a plain, validated struct ([`PlanConfig`]).

use serde::{Deserialize, Serialize};
use skyfront_moo::AlgorithmKind;
use skyfront_trajectory::Scenario;
use skyfront_trajectory::decision::{ChoiceRule, paper_choices};

use crate::error::{MissionError, Result};

/// Iterations of the default run (after the initial swarm). The paper does not state its
/// iteration count; this one keeps the default run under 10 s on a 2-core machine.
pub const DEFAULT_ITERATIONS: usize = 500;

/// Particles (population) of the default run: the paper's M = 500.
pub const DEFAULT_POPULATION: usize = 500;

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
        }
    }
}

impl PlanConfig {
    /// Checks every field: population and threads at least 1, every rule valid, labels
    /// distinct.
    ///
    /// # Errors
    /// [`MissionError::InvalidConfig`] naming the field; [`MissionError::Trajectory`] for a
    /// rule [`ChoiceRule::validate`] refuses.
    pub fn validate(&self) -> Result<()> {
        if self.population == 0 {
            return Err(MissionError::InvalidConfig {
                field: "population",
                reason: "must be at least 1".into(),
            });
        }
        if self.threads == Some(0) {
            return Err(MissionError::InvalidConfig {
                field: "threads",
                reason: "must be at least 1".into(),
            });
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
