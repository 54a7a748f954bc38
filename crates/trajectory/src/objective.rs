//! The objectives of the deterministic models built from the UMOTP (Section 4 of the paper).
//!
//! The three criteria are uncertain variables: f1 the fuel consumption, f2 the concealment
//! (altitude cost) and f3 the threat degree. A deterministic model minimises some of their
//! expected values `E f_i` and standard deviations `sigma f_i`:
//!
//! - [`ObjectiveModel::ESigma`] (the default): Model 2 of the paper, the six objectives
//!   `E f1, sigma f1, E f2, sigma f2, E f3, sigma f3` in this order (the order of Table 4 and of
//!   the weights of Figure 7);
//! - [`ObjectiveModel::ExpectedValue`]: the expected-value model, `E f1, E f2, E f3`;
//! - [`ObjectiveSet::Custom`]: any non-empty list of distinct objectives, in the order given.

use serde::{Deserialize, Serialize};

use crate::error::{Result, TrajectoryError};

/// One of the three uncertain criteria of Section 3.3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Criterion {
    /// f1, fuel consumption (Section 3.3.1).
    Fuel,
    /// f2, concealment (Section 3.3.2).
    Concealment,
    /// f3, threat degree (Section 3.3.3).
    Threat,
}

/// Which statistic of a criterion an objective takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Statistic {
    /// The expected value `E f = integral_0^1 Psi^-1(alpha) d alpha` (Theorem 2).
    ExpectedValue,
    /// The standard deviation `sigma f = sqrt(integral_0^1 (Psi^-1(alpha) - E f)^2 d alpha)`.
    StandardDeviation,
}

/// One deterministic objective: a statistic of a criterion. Serialised as its key, the one
/// spelling of every skyfront file: `E_f1`, `sigma_f1`, `E_f2`, `sigma_f2`, `E_f3`, `sigma_f3`
/// (the lowercase `e_f1`, `e_f2`, `e_f3` of earlier `front.csv` files are still read).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum Objective {
    /// `E f1`, expected fuel consumption.
    #[serde(rename = "E_f1")]
    ExpectedFuel,
    /// `sigma f1`, standard deviation of the fuel consumption.
    #[serde(rename = "sigma_f1")]
    FuelDeviation,
    /// `E f2`, expected concealment cost.
    #[serde(rename = "E_f2")]
    ExpectedConcealment,
    /// `sigma f2`, standard deviation of the concealment cost.
    #[serde(rename = "sigma_f2")]
    ConcealmentDeviation,
    /// `E f3`, expected threat degree.
    #[serde(rename = "E_f3")]
    ExpectedThreat,
    /// `sigma f3`, standard deviation of the threat degree.
    #[serde(rename = "sigma_f3")]
    ThreatDeviation,
}

/// Read from its key (`E_f1`, ...) or the lowercase `e_f1`, `e_f2`, `e_f3` of earlier files;
/// any other text is refused with the six keys listed (not serde's list with the aliases).
impl<'de> Deserialize<'de> for Objective {
    fn deserialize<D: serde::Deserializer<'de>>(
        deserializer: D,
    ) -> std::result::Result<Self, D::Error> {
        let text = std::borrow::Cow::<'de, str>::deserialize(deserializer)?;
        Objective::E_SIGMA
            .iter()
            .copied()
            .find(|o| {
                let key = o.key();
                text == key || (key.starts_with("E_") && text == key.to_ascii_lowercase())
            })
            .ok_or_else(|| {
                let keys: Vec<&str> = Objective::E_SIGMA.iter().map(|o| o.key()).collect();
                serde::de::Error::custom(format!(
                    "unknown objective {text:?}, expected one of {}",
                    keys.join(", ")
                ))
            })
    }
}

impl Objective {
    /// The six objectives of the E-sigma model, in the paper's order.
    pub const E_SIGMA: [Objective; 6] = [
        Objective::ExpectedFuel,
        Objective::FuelDeviation,
        Objective::ExpectedConcealment,
        Objective::ConcealmentDeviation,
        Objective::ExpectedThreat,
        Objective::ThreatDeviation,
    ];

    /// The three objectives of the expected-value model.
    pub const EXPECTED_VALUE: [Objective; 3] = [
        Objective::ExpectedFuel,
        Objective::ExpectedConcealment,
        Objective::ExpectedThreat,
    ];

    /// The objective's key, as in `skyfront eval`'s JSON (`E_f1`, `sigma_f1`, ...).
    pub fn key(self) -> &'static str {
        match self {
            Objective::ExpectedFuel => "E_f1",
            Objective::FuelDeviation => "sigma_f1",
            Objective::ExpectedConcealment => "E_f2",
            Objective::ConcealmentDeviation => "sigma_f2",
            Objective::ExpectedThreat => "E_f3",
            Objective::ThreatDeviation => "sigma_f3",
        }
    }

    /// The objective of a key: `E_f1`, `sigma_f1`, ... as [`Objective::key`] writes them,
    /// read case-insensitively and with a space for the underscore (`e_f1`, `E f1`).
    ///
    /// ```
    /// use skyfront_trajectory::Objective;
    /// assert_eq!(Objective::from_key("e_f3")?, Objective::ExpectedThreat);
    /// assert_eq!(Objective::from_key("sigma f1")?, Objective::FuelDeviation);
    /// assert!(Objective::from_key("E_f9").is_err());
    /// # Ok::<(), skyfront_trajectory::TrajectoryError>(())
    /// ```
    ///
    /// # Errors
    /// [`TrajectoryError::UnknownObjective`] for any other text.
    pub fn from_key(text: &str) -> Result<Self> {
        let wanted = text.trim().replace(' ', "_").to_ascii_lowercase();
        Objective::E_SIGMA
            .iter()
            .copied()
            .find(|o| o.key().to_ascii_lowercase() == wanted)
            .ok_or_else(|| TrajectoryError::UnknownObjective {
                name: text.to_owned(),
            })
    }

    /// The position of this objective among [`Objective::E_SIGMA`] (the order of the paper's
    /// Table 4 and of Figure 7's weights).
    pub fn e_sigma_index(self) -> usize {
        match self {
            Objective::ExpectedFuel => 0,
            Objective::FuelDeviation => 1,
            Objective::ExpectedConcealment => 2,
            Objective::ConcealmentDeviation => 3,
            Objective::ExpectedThreat => 4,
            Objective::ThreatDeviation => 5,
        }
    }

    /// The criterion this objective measures.
    pub fn criterion(self) -> Criterion {
        match self {
            Objective::ExpectedFuel | Objective::FuelDeviation => Criterion::Fuel,
            Objective::ExpectedConcealment | Objective::ConcealmentDeviation => {
                Criterion::Concealment
            }
            Objective::ExpectedThreat | Objective::ThreatDeviation => Criterion::Threat,
        }
    }

    /// The statistic this objective takes.
    pub fn statistic(self) -> Statistic {
        match self {
            Objective::ExpectedFuel
            | Objective::ExpectedConcealment
            | Objective::ExpectedThreat => Statistic::ExpectedValue,
            _ => Statistic::StandardDeviation,
        }
    }

    /// The value of this objective among the six moments of a [`CriteriaMoments`].
    pub fn value(self, moments: &CriteriaMoments) -> f64 {
        let index = match self.criterion() {
            Criterion::Fuel => 0,
            Criterion::Concealment => 1,
            Criterion::Threat => 2,
        };
        match self.statistic() {
            Statistic::ExpectedValue => moments.expected_value[index],
            Statistic::StandardDeviation => moments.standard_deviation[index],
        }
    }
}

/// Expected values and standard deviations of the three criteria f1, f2, f3 of one trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct CriteriaMoments {
    /// `[E f1, E f2, E f3]`.
    pub expected_value: [f64; 3],
    /// `[sigma f1, sigma f2, sigma f3]`.
    pub standard_deviation: [f64; 3],
}

impl CriteriaMoments {
    /// The six values in the E-sigma order `E f1, sigma f1, E f2, sigma f2, E f3, sigma f3`.
    pub fn e_sigma(&self) -> [f64; 6] {
        Objective::E_SIGMA.map(|o| o.value(self))
    }
}

/// Which deterministic model the problem minimises.
///
/// In a scenario file: `objectives = "e-sigma"`, `objectives = "expected-value"`, or a list
/// such as `objectives = ["E_f1", "E_f3", "sigma_f3"]`.
///
/// Read by hand rather than as a serde untagged enum, so that a wrong value says what was
/// expected instead of "data did not match any variant of untagged enum".
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(untagged)]
pub enum ObjectiveSet {
    /// A named model (the default: the E-sigma model of Model 2).
    Model(ObjectiveModel),
    /// A user-chosen, non-empty list of distinct objectives, in the order given.
    Custom(Vec<Objective>),
}

impl Default for ObjectiveSet {
    fn default() -> Self {
        ObjectiveSet::E_SIGMA
    }
}

/// What `objectives` accepts, for messages.
const OBJECTIVE_SET_EXPECTED: &str =
    "\"e-sigma\", \"expected-value\" or a list of objectives such as [\"E_f1\", \"E_f3\"]";

impl<'de> Deserialize<'de> for ObjectiveSet {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;

        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = ObjectiveSet;

            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(OBJECTIVE_SET_EXPECTED)
            }

            fn visit_str<E: serde::de::Error>(self, text: &str) -> Result<ObjectiveSet, E> {
                match text {
                    "e-sigma" => Ok(ObjectiveSet::E_SIGMA),
                    "expected-value" => Ok(ObjectiveSet::EXPECTED_VALUE),
                    _ => Err(E::custom(format!(
                        "unknown objective model {:?}: expected {OBJECTIVE_SET_EXPECTED}",
                        text.chars().take(40).collect::<String>()
                    ))),
                }
            }

            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<ObjectiveSet, A::Error> {
                let mut list = Vec::new();
                while let Some(objective) = seq.next_element::<Objective>()? {
                    list.push(objective);
                }
                Ok(ObjectiveSet::Custom(list))
            }
        }

        deserializer.deserialize_any(Visitor)
    }
}

/// The two named models of Section 4.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObjectiveModel {
    /// The E-sigma model of Model 2: `E f1, sigma f1, E f2, sigma f2, E f3, sigma f3`.
    ESigma,
    /// The expected-value model: `E f1, E f2, E f3`.
    ExpectedValue,
}

impl ObjectiveSet {
    /// The E-sigma model (Model 2).
    pub const E_SIGMA: ObjectiveSet = ObjectiveSet::Model(ObjectiveModel::ESigma);

    /// The expected-value model.
    pub const EXPECTED_VALUE: ObjectiveSet = ObjectiveSet::Model(ObjectiveModel::ExpectedValue);

    /// The objectives, in order.
    pub fn objectives(&self) -> &[Objective] {
        match self {
            ObjectiveSet::Model(ObjectiveModel::ESigma) => &Objective::E_SIGMA,
            ObjectiveSet::Model(ObjectiveModel::ExpectedValue) => &Objective::EXPECTED_VALUE,
            ObjectiveSet::Custom(list) => list,
        }
    }

    /// Checks a custom list: not empty, no objective twice.
    ///
    /// # Errors
    /// [`TrajectoryError::InvalidCount`] for an empty list, [`TrajectoryError::InvalidField`]
    /// for a repeated objective.
    pub fn validate(&self) -> Result<()> {
        let list = self.objectives();
        if list.is_empty() {
            return Err(TrajectoryError::InvalidCount {
                field: "objectives".to_owned(),
                value: 0,
                minimum: 1,
            });
        }
        for (i, objective) in list.iter().enumerate() {
            if list[..i].contains(objective) {
                return Err(TrajectoryError::InvalidOption {
                    field: format!("objectives[{i}]"),
                    reason: format!("{} is listed twice", objective.key()),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objectives_are_read_from_their_keys_and_the_old_lowercase_ones_only() {
        for o in Objective::E_SIGMA {
            let json = serde_json::to_string(&o).unwrap();
            assert_eq!(json, format!("\"{}\"", o.key()));
            assert_eq!(serde_json::from_str::<Objective>(&json).unwrap(), o);
        }
        let read = |text: &str| serde_json::from_str::<Objective>(&format!("\"{text}\""));
        assert_eq!(read("e_f2").unwrap(), Objective::ExpectedConcealment);
        for refused in ["E_f9", "Sigma_f1", "e f1", "", "SIGMA_F3"] {
            let message = read(refused).unwrap_err().to_string();
            assert!(
                message.starts_with(&format!(
                    "unknown objective {refused:?}, expected one of E_f1, sigma_f1, E_f2, sigma_f2, E_f3, sigma_f3"
                )),
                "{message}"
            );
        }
        assert!(serde_json::from_str::<Objective>("3").is_err());
    }

    #[test]
    fn e_sigma_order_is_the_papers() {
        let keys: Vec<_> = ObjectiveSet::default()
            .objectives()
            .iter()
            .map(|o| o.key())
            .collect();
        assert_eq!(
            keys,
            ["E_f1", "sigma_f1", "E_f2", "sigma_f2", "E_f3", "sigma_f3"]
        );
    }

    #[test]
    fn values_are_picked_from_the_moments() {
        let m = CriteriaMoments {
            expected_value: [1.0, 3.0, 5.0],
            standard_deviation: [2.0, 4.0, 6.0],
        };
        assert_eq!(m.e_sigma(), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    }

    #[derive(Debug, Serialize, Deserialize)]
    struct Wrapper {
        objectives: ObjectiveSet,
    }

    #[test]
    fn sets_parse_from_names_and_lists() {
        let w: Wrapper = toml::from_str("objectives = \"expected-value\"").unwrap();
        assert_eq!(w.objectives.objectives(), &Objective::EXPECTED_VALUE);
        let w: Wrapper = toml::from_str("objectives = \"e-sigma\"").unwrap();
        assert_eq!(w.objectives.objectives(), &Objective::E_SIGMA);
        let w: Wrapper = toml::from_str("objectives = [\"sigma_f3\", \"E_f1\"]").unwrap();
        assert_eq!(
            w.objectives.objectives(),
            &[Objective::ThreatDeviation, Objective::ExpectedFuel]
        );
        assert!(toml::from_str::<Wrapper>("objectives = \"everything\"").is_err());
        assert!(toml::from_str::<Wrapper>("objectives = [\"E_f4\"]").is_err());
    }

    #[test]
    fn custom_sets_are_validated() {
        assert!(matches!(
            ObjectiveSet::Custom(vec![]).validate(),
            Err(TrajectoryError::InvalidCount { .. })
        ));
        let twice = ObjectiveSet::Custom(vec![Objective::ExpectedFuel, Objective::ExpectedFuel]);
        assert!(matches!(
            twice.validate(),
            Err(TrajectoryError::InvalidOption { field, .. }) if field == "objectives[1]"
        ));
    }
}
