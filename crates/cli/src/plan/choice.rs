//! The decision makers' rules of `skyfront plan`: weighted choices (the paper's Figure 7),
//! bounded choices (Figure 8) and the knee point, applied with skyfront-trajectory's decision
//! routines to the six E-sigma objectives of the front.
//!
//! Rules come from the command line (`--weights`, `--bounded`, `--knee`), else from the
//! scenario file's `[plan]` table (`[[plan.choices]]`), else the paper's six defaults.

use serde::{Deserialize, Serialize};
use skyfront_trajectory::Objective;
use skyfront_trajectory::decision::{
    ObjectiveBound, constrained_choice, knee_point, weighted_choice,
};

use super::report::ChoiceOutcome;

/// An upper bound on one objective, in a rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bound {
    /// The bounded objective (`E_f1`, `sigma_f1`, ...).
    pub objective: Objective,
    /// Its largest acceptable value (inclusive).
    pub maximum: f64,
}

/// One decision rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "rule", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ChoiceRule {
    /// The member with the smallest normalised weighted sum of the six objectives (Figure 7).
    Weighted {
        /// Label in the outputs.
        label: String,
        /// Weights of `E f1, sigma f1, E f2, sigma f2, E f3, sigma f3`.
        weights: [f64; 6],
    },
    /// The member with the smallest `minimise` among those within every bound (Figure 8).
    Bounded {
        /// Label in the outputs.
        label: String,
        /// The objective to minimise.
        minimise: Objective,
        /// Upper bounds on other objectives (raw values).
        bounds: Vec<Bound>,
    },
    /// The knee of the front in normalised objective space.
    Knee {
        /// Label in the outputs.
        label: String,
    },
}

/// Position of an objective among the six E-sigma objectives.
fn objective_index(objective: Objective) -> usize {
    Objective::E_SIGMA
        .iter()
        .position(|o| *o == objective)
        .unwrap_or(0)
}

fn format_list(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

impl ChoiceRule {
    /// The label of the rule.
    pub fn label(&self) -> &str {
        match self {
            ChoiceRule::Weighted { label, .. }
            | ChoiceRule::Bounded { label, .. }
            | ChoiceRule::Knee { label } => label,
        }
    }

    /// The rule in words, with the objectives' keys.
    pub fn describe(&self) -> String {
        match self {
            ChoiceRule::Weighted { weights, .. } => format!("weights ({})", format_list(weights)),
            ChoiceRule::Bounded {
                minimise, bounds, ..
            } => {
                let limits: Vec<String> = bounds
                    .iter()
                    .map(|b| format!("{} <= {}", b.objective.key(), b.maximum))
                    .collect();
                if limits.is_empty() {
                    format!("least {}", minimise.key())
                } else {
                    format!("least {} with {}", minimise.key(), limits.join(", "))
                }
            }
            ChoiceRule::Knee { .. } => "knee point".to_string(),
        }
    }

    /// Checks the rule: a non-empty label of letters, digits, `-` and `_` (it names files);
    /// weights finite, non-negative and not all zero; finite bounds.
    pub fn validate(&self) -> anyhow::Result<()> {
        let label = self.label();
        if label.is_empty()
            || !label
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            anyhow::bail!("choice label {label:?} must be non-empty letters, digits, '-' or '_'");
        }
        match self {
            ChoiceRule::Weighted { weights, .. } => {
                if weights.iter().any(|w| !w.is_finite() || *w < 0.0)
                    || weights.iter().sum::<f64>() <= 0.0
                {
                    anyhow::bail!(
                        "choice {label}: weights ({}) must be finite, >= 0 and not all zero",
                        format_list(weights)
                    );
                }
            }
            ChoiceRule::Bounded { bounds, .. } => {
                if let Some(b) = bounds.iter().find(|b| !b.maximum.is_finite()) {
                    anyhow::bail!(
                        "choice {label}: the bound on {} must be finite, got {}",
                        b.objective.key(),
                        b.maximum
                    );
                }
            }
            ChoiceRule::Knee { .. } => {}
        }
        Ok(())
    }

    /// Applies the rule to a front of E-sigma vectors.
    pub fn apply(&self, front: &[[f64; 6]]) -> anyhow::Result<ChoiceOutcome> {
        let (index, fitness) = if front.is_empty() {
            (None, None)
        } else {
            match self {
                ChoiceRule::Weighted { weights, .. } => {
                    let choice = weighted_choice(front, weights)?;
                    (Some(choice.index), Some(choice.fitness))
                }
                ChoiceRule::Bounded {
                    minimise, bounds, ..
                } => {
                    let bounds: Vec<ObjectiveBound> = bounds
                        .iter()
                        .map(|b| ObjectiveBound {
                            objective: objective_index(b.objective),
                            maximum: b.maximum,
                        })
                        .collect();
                    (
                        constrained_choice(front, objective_index(*minimise), &bounds)?,
                        None,
                    )
                }
                ChoiceRule::Knee { .. } => (Some(knee_point(front)?), None),
            }
        };
        Ok(ChoiceOutcome {
            label: self.label().to_string(),
            rule: self.describe(),
            index,
            fitness,
        })
    }
}

/// The paper's six choices: the weight vectors of Figure 7 (a-c) and the bounded choices of
/// Figure 8 (a-c), on the expected values as the paper's captions state them ("fuel
/// consumption", "concealment", "threat degree").
pub fn paper_choices() -> Vec<ChoiceRule> {
    let weighted = |label: &str, weights| ChoiceRule::Weighted {
        label: label.to_string(),
        weights,
    };
    let bound = |objective, maximum| Bound { objective, maximum };
    let bounded = |label: &str, minimise, bounds| ChoiceRule::Bounded {
        label: label.to_string(),
        minimise,
        bounds,
    };
    use Objective::{ExpectedConcealment as F2, ExpectedFuel as F1, ExpectedThreat as F3};
    vec![
        weighted("7a", [0.5, 0.1, 0.1, 0.1, 0.1, 0.1]),
        weighted("7b", [0.1, 0.1, 0.5, 0.1, 0.1, 0.1]),
        weighted("7c", [0.1, 0.1, 0.1, 0.1, 0.5, 0.1]),
        // (a) least threat degree with fuel <= 1000 and concealment <= 500.
        bounded("8a", F3, vec![bound(F1, 1000.0), bound(F2, 500.0)]),
        // (b) least fuel with threat degree <= 900 and concealment <= 500.
        bounded("8b", F1, vec![bound(F3, 900.0), bound(F2, 500.0)]),
        // (c) best concealment with fuel <= 970 and threat degree <= 1000.
        bounded("8c", F2, vec![bound(F1, 970.0), bound(F3, 1000.0)]),
    ]
}

/// The key of an objective as written on the command line (`E_f1`, case-insensitive, `e_f1`
/// and `E f1` accepted).
fn parse_objective(text: &str) -> anyhow::Result<Objective> {
    let wanted = text.trim().replace(' ', "_").to_ascii_lowercase();
    Objective::E_SIGMA
        .iter()
        .copied()
        .find(|o| o.key().to_ascii_lowercase() == wanted)
        .ok_or_else(|| {
            anyhow::anyhow!(
                "unknown objective {text:?}: expected one of E_f1, sigma_f1, E_f2, sigma_f2, E_f3, sigma_f3"
            )
        })
}

fn parse_number(text: &str, what: &str) -> anyhow::Result<f64> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| anyhow::anyhow!("{what}: {text:?} is not a number"))
}

/// `--weights 0.5,0.1,0.1,0.1,0.1,0.1`.
pub fn parse_weights(text: &str, label: String) -> anyhow::Result<ChoiceRule> {
    let values: Vec<f64> = text
        .split(',')
        .map(|v| parse_number(v, "--weights"))
        .collect::<anyhow::Result<_>>()?;
    let weights: [f64; 6] = values.as_slice().try_into().map_err(|_| {
        anyhow::anyhow!(
            "--weights {text:?}: needs 6 comma-separated weights, got {}",
            values.len()
        )
    })?;
    let rule = ChoiceRule::Weighted { label, weights };
    rule.validate()?;
    Ok(rule)
}

/// `--bounded "E_f3: E_f1<=1000, E_f2<=500"`: minimise the objective before the colon subject
/// to the bounds after it.
pub fn parse_bounded(text: &str, label: String) -> anyhow::Result<ChoiceRule> {
    let (minimise, rest) = text.split_once(':').unwrap_or((text, ""));
    let minimise = parse_objective(minimise)?;
    let mut bounds = Vec::new();
    for part in rest.split(',').filter(|p| !p.trim().is_empty()) {
        let (objective, maximum) = part.split_once("<=").ok_or_else(|| {
            anyhow::anyhow!("--bounded {text:?}: bound {part:?} must read OBJECTIVE<=VALUE")
        })?;
        bounds.push(Bound {
            objective: parse_objective(objective)?,
            maximum: parse_number(maximum, "--bounded")?,
        });
    }
    let rule = ChoiceRule::Bounded {
        label,
        minimise,
        bounds,
    };
    rule.validate()?;
    Ok(rule)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_choices_are_valid_and_named_after_the_figures() {
        let rules = paper_choices();
        let labels: Vec<&str> = rules.iter().map(ChoiceRule::label).collect();
        assert_eq!(labels, ["7a", "7b", "7c", "8a", "8b", "8c"]);
        assert!(rules.iter().all(|r| r.validate().is_ok()));
        assert_eq!(
            rules[3].describe(),
            "least E_f3 with E_f1 <= 1000, E_f2 <= 500"
        );
    }

    #[test]
    fn a_weighted_choice_reports_its_normalised_fitness() {
        // Normalised over the front, member 0 is 0 in every objective but the sixth (1):
        // its fitness under Figure 7a's weights is 0.1 / 1.0; member 1's is 0.9.
        let front = [
            [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            [1.0, 1.0, 1.0, 1.0, 1.0, 0.0],
        ];
        let outcome = paper_choices()[0].apply(&front).unwrap();
        assert_eq!(outcome.index, Some(0));
        assert!((outcome.fitness.unwrap() - 0.1).abs() < 1e-12);
        // Bounded rules have no fitness.
        assert_eq!(paper_choices()[3].apply(&front).unwrap().fitness, None);
    }

    #[test]
    fn a_weighted_choice_prefers_the_weighted_objective() {
        // Member 0 is best in E f1, member 1 in E f3.
        let front = [
            [900.0, 1.0, 500.0, 1.0, 900.0, 1.0],
            [1000.0, 1.0, 500.0, 1.0, 700.0, 1.0],
        ];
        let rules = paper_choices();
        assert_eq!(rules[0].apply(&front).unwrap().index, Some(0));
        assert_eq!(rules[2].apply(&front).unwrap().index, Some(1));
    }

    #[test]
    fn a_bounded_choice_with_no_member_within_bounds_chooses_none() {
        let front = [[2000.0, 1.0, 900.0, 1.0, 900.0, 1.0]];
        let outcome = paper_choices()[3].apply(&front).unwrap();
        assert_eq!(outcome.index, None);
        assert_eq!(outcome.label, "8a");
    }

    #[test]
    fn command_line_rules_parse_and_bad_ones_say_why() {
        let rule = parse_bounded("E_f3: e_f1<=1000, E f2 <= 500", "b1".into()).unwrap();
        assert_eq!(rule.describe(), "least E_f3 with E_f1 <= 1000, E_f2 <= 500");
        let rule = parse_weights("1,0,0,0,0,0", "w1".into()).unwrap();
        assert_eq!(rule.describe(), "weights (1, 0, 0, 0, 0, 0)");
        let error = parse_weights("1,2", "w1".into()).unwrap_err().to_string();
        assert!(error.contains("needs 6"), "{error}");
        let error = parse_weights("0,0,0,0,0,0", "w1".into())
            .unwrap_err()
            .to_string();
        assert!(error.contains("not all zero"), "{error}");
        let error = parse_bounded("E_f9: E_f1<=3", "b1".into())
            .unwrap_err()
            .to_string();
        assert!(error.contains("unknown objective"), "{error}");
        let error = parse_bounded("E_f1: E_f2=3", "b1".into())
            .unwrap_err()
            .to_string();
        assert!(error.contains("OBJECTIVE<=VALUE"), "{error}");
    }

    #[test]
    fn rules_round_trip_through_toml() {
        #[derive(Serialize, Deserialize)]
        struct Wrapper {
            choices: Vec<ChoiceRule>,
        }
        let text = toml::to_string(&Wrapper {
            choices: paper_choices(),
        })
        .unwrap();
        let back: Wrapper = toml::from_str(&text).unwrap();
        assert_eq!(back.choices, paper_choices());
    }
}
