//! Decision making on a front: picking one trajectory among the efficient ones (Section 6 of the
//! paper, Figures 7 and 8).
//!
//! A front is given as a slice of objective vectors, all of the same length and all minimised.
//! Every routine normalises each objective to `[0, 1]` by its minimum and maximum over the front
//! (an objective that is constant over the front normalises to 0 everywhere), so that objectives
//! in different units can be weighed against each other.
//!
//! - [`weighted_choice`]: the paper's Figure 7, the member with the smallest normalised weighted
//!   sum, and that sum (the "adaptive value after normalization", 0.148 in the paper for
//!   `w = (0.5, 0.1, 0.1, 0.1, 0.1, 0.1)`).
//! - [`constrained_choice`]: the paper's Figure 8, the member that minimises one objective among
//!   those whose other objectives stay within upper bounds.
//! - [`knee_point`]: the member farthest below the hyperplane through the front's extreme points
//!   in normalised space (Das's and Deb's knee, generalised to `m` objectives).
//!
//! On top of these routines, [`ChoiceRule`] is a decision rule as data, keyed by
//! [`Objective`]: what a scenario's `[plan]` table lists under `[[plan.choices]]` and what
//! `skyfront plan --weights/--bounded/--knee` builds. [`paper_choices`] are the paper's six
//! (Figures 7a-c and 8a-c), defined here once.

use serde::{Deserialize, Serialize};

use crate::error::{Result, TrajectoryError};
use crate::objective::Objective;

/// An upper bound on one objective, in a [`ChoiceRule::Bounded`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bound {
    /// The bounded objective (`E_f1`, `sigma_f1`, ...).
    pub objective: Objective,
    /// Its largest acceptable value (inclusive, raw, not normalised).
    pub maximum: f64,
}

/// One decision rule on a front of E-sigma trajectories.
///
/// In a file, a table with a `rule` key (`"weighted"`, `"bounded"` or `"knee"`) and a `label`:
///
/// ```
/// use skyfront_trajectory::decision::ChoiceRule;
/// use skyfront_trajectory::Objective;
/// let rule: ChoiceRule = toml::from_str(
///     "rule = \"bounded\"\nlabel = \"safe\"\nminimise = \"E_f3\"\n\
///      bounds = [{ objective = \"e_f1\", maximum = 1000.0 }]",
/// )?;
/// let ChoiceRule::Bounded { minimise, bounds, .. } = &rule else { unreachable!() };
/// assert_eq!((*minimise, bounds[0].objective), (Objective::ExpectedThreat, Objective::ExpectedFuel));
/// // Member 1 is the least threatening of the members with E f1 <= 1000.
/// let front = [[900.0, 1.0, 1.0, 1.0, 50.0, 1.0], [950.0, 1.0, 1.0, 1.0, 40.0, 1.0],
///              [1100.0, 1.0, 1.0, 1.0, 10.0, 1.0]];
/// assert_eq!(rule.apply(&front)?.index, Some(1));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "rule", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ChoiceRule {
    /// The member with the smallest normalised weighted sum of the six objectives (Figure 7).
    Weighted {
        /// Label in the outputs (letters, digits, `-`, `_`: it names files).
        label: String,
        /// Weights of `E f1, sigma f1, E f2, sigma f2, E f3, sigma f3` (the order of
        /// [`Objective::E_SIGMA`]).
        weights: [f64; 6],
    },
    /// The member with the smallest `minimise` among those within every bound (Figure 8).
    Bounded {
        /// Label in the outputs.
        label: String,
        /// The objective to minimise.
        minimise: Objective,
        /// Upper bounds on objectives (raw values).
        bounds: Vec<Bound>,
    },
    /// The knee of the front in normalised objective space ([`knee_point`]).
    Knee {
        /// Label in the outputs.
        label: String,
    },
}

/// The outcome of one [`ChoiceRule`] on a front.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChoiceOutcome {
    /// The rule's label, e.g. "7a".
    pub label: String,
    /// The rule in words ([`ChoiceRule::describe`]).
    pub rule: String,
    /// Index into the front of the chosen trajectory; `None` when no trajectory satisfies the
    /// rule's bounds (or the front is empty).
    pub index: Option<usize>,
    /// For a weighted rule, the chosen trajectory's normalised fitness
    /// `sum_k w_k fhat_k / sum_k w_k` in `[0, 1]` (the paper reports 0.148 for Figure 7a).
    pub fitness: Option<f64>,
}

fn format_list(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

fn parse_number(text: &str, label: &str) -> Result<f64> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| TrajectoryError::InvalidChoice {
            label: label.to_owned(),
            reason: format!("{text:?} is not a number"),
        })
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

    /// The rule in words, with the objectives' keys, e.g.
    /// `least E_f3 with E_f1 <= 1000, E_f2 <= 500`.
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
    ///
    /// # Errors
    /// [`TrajectoryError::InvalidChoice`] naming the label and the reason.
    pub fn validate(&self) -> Result<()> {
        let label = self.label();
        let invalid = |reason: String| TrajectoryError::InvalidChoice {
            label: label.to_owned(),
            reason,
        };
        if label.is_empty()
            || !label
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(invalid(
                "the label must be non-empty letters, digits, '-' or '_'".to_owned(),
            ));
        }
        match self {
            ChoiceRule::Weighted { weights, .. } => {
                if weights.iter().any(|w| !w.is_finite() || *w < 0.0)
                    || weights.iter().sum::<f64>() <= 0.0
                {
                    return Err(invalid(format!(
                        "weights ({}) must be finite, >= 0 and not all zero",
                        format_list(weights)
                    )));
                }
            }
            ChoiceRule::Bounded { bounds, .. } => {
                if let Some(b) = bounds.iter().find(|b| !b.maximum.is_finite()) {
                    return Err(invalid(format!(
                        "the bound on {} must be finite, got {}",
                        b.objective.key(),
                        b.maximum
                    )));
                }
            }
            ChoiceRule::Knee { .. } => {}
        }
        Ok(())
    }

    /// Applies the rule to a front of E-sigma vectors (the order of [`Objective::E_SIGMA`]).
    /// An empty front chooses nothing.
    ///
    /// # Errors
    /// The errors of [`weighted_choice`], [`constrained_choice`] and [`knee_point`] (bad
    /// weights, a non-finite front).
    pub fn apply(&self, front: &[[f64; 6]]) -> Result<ChoiceOutcome> {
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
                            objective: b.objective.e_sigma_index(),
                            maximum: b.maximum,
                        })
                        .collect();
                    (
                        constrained_choice(front, minimise.e_sigma_index(), &bounds)?,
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

    /// A weighted rule from six comma-separated weights (`"0.5,0.1,0.1,0.1,0.1,0.1"`, the
    /// syntax of `skyfront plan --weights`), validated.
    ///
    /// # Errors
    /// [`TrajectoryError::InvalidChoice`]: not six numbers, or weights [`ChoiceRule::validate`]
    /// refuses.
    pub fn parse_weights(label: impl Into<String>, text: &str) -> Result<Self> {
        let label = label.into();
        let values: Vec<f64> = text
            .split(',')
            .map(|v| parse_number(v, &label))
            .collect::<Result<_>>()?;
        let weights: [f64; 6] =
            values
                .as_slice()
                .try_into()
                .map_err(|_| TrajectoryError::InvalidChoice {
                    label: label.clone(),
                    reason: format!(
                        "weights {text:?}: needs 6 comma-separated weights, got {}",
                        values.len()
                    ),
                })?;
        let rule = ChoiceRule::Weighted { label, weights };
        rule.validate()?;
        Ok(rule)
    }

    /// A bounded rule from `"MINIMISED: OBJECTIVE<=VALUE, ..."` (the syntax of
    /// `skyfront plan --bounded`, e.g. `"E_f3: E_f1<=1000, E_f2<=500"`; keys as
    /// [`Objective::from_key`] reads them), validated.
    ///
    /// # Errors
    /// [`TrajectoryError::UnknownObjective`], [`TrajectoryError::InvalidChoice`].
    pub fn parse_bounded(label: impl Into<String>, text: &str) -> Result<Self> {
        let label = label.into();
        let (minimise, rest) = text.split_once(':').unwrap_or((text, ""));
        let minimise = Objective::from_key(minimise)?;
        let mut bounds = Vec::new();
        for part in rest.split(',').filter(|p| !p.trim().is_empty()) {
            let (objective, maximum) =
                part.split_once("<=")
                    .ok_or_else(|| TrajectoryError::InvalidChoice {
                        label: label.clone(),
                        reason: format!("bound {part:?} must read OBJECTIVE<=VALUE"),
                    })?;
            bounds.push(Bound {
                objective: Objective::from_key(objective)?,
                maximum: parse_number(maximum, &label)?,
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
}

/// The paper's six choices: the weight vectors of Figure 7 (a-c) and the bounded choices of
/// Figure 8 (a-c), on the expected values as the paper's captions state them ("fuel
/// consumption", "concealment", "threat degree"); labelled `7a` ... `8c`.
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

/// The normalisation of a front: minimum and range of each objective.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontNormalisation {
    /// Minimum of each objective over the front (the ideal point).
    pub minimum: Vec<f64>,
    /// Maximum of each objective over the front (the nadir of the front).
    pub maximum: Vec<f64>,
}

impl FrontNormalisation {
    /// Computes minimum and maximum of every objective over a front.
    ///
    /// # Errors
    /// [`TrajectoryError::EmptyFront`], [`TrajectoryError::RaggedFront`] when the vectors do not
    /// all have the same length (or have none), [`TrajectoryError::NonFiniteFront`] for a NaN or
    /// infinite value.
    pub fn of<V: AsRef<[f64]>>(front: &[V]) -> Result<Self> {
        let first = front.first().ok_or(TrajectoryError::EmptyFront)?;
        let m = first.as_ref().len();
        if m == 0 {
            return Err(TrajectoryError::RaggedFront {
                member: 0,
                expected: 1,
                actual: 0,
            });
        }
        let mut minimum = vec![f64::INFINITY; m];
        let mut maximum = vec![f64::NEG_INFINITY; m];
        for (member, point) in front.iter().enumerate() {
            let point = point.as_ref();
            if point.len() != m {
                return Err(TrajectoryError::RaggedFront {
                    member,
                    expected: m,
                    actual: point.len(),
                });
            }
            for (objective, &value) in point.iter().enumerate() {
                if !value.is_finite() {
                    return Err(TrajectoryError::NonFiniteFront {
                        member,
                        objective,
                        value,
                    });
                }
                minimum[objective] = minimum[objective].min(value);
                maximum[objective] = maximum[objective].max(value);
            }
        }
        Ok(Self { minimum, maximum })
    }

    /// Number of objectives.
    pub fn num_objectives(&self) -> usize {
        self.minimum.len()
    }

    /// The normalised value `(f - min) / (max - min)` of objective `objective`; 0 when the
    /// objective is constant over the front.
    pub fn normalise(&self, objective: usize, value: f64) -> f64 {
        let range = self.maximum[objective] - self.minimum[objective];
        if range > 0.0 {
            (value - self.minimum[objective]) / range
        } else {
            0.0
        }
    }
}

/// The result of [`weighted_choice`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WeightedChoice {
    /// Index of the chosen member in the front.
    pub index: usize,
    /// Its normalised fitness `sum_k w_k fhat_k / sum_k w_k`, in `[0, 1]` (the paper's
    /// "adaptive value after normalization").
    pub fitness: f64,
}

/// The normalised weighted fitness of every member of a front: `sum_k w_k fhat_k / sum_k w_k`
/// with `fhat_k` the objective normalised to `[0, 1]` over the front.
///
/// # Errors
/// As [`FrontNormalisation::of`]; [`TrajectoryError::InvalidWeights`] when the weights do not
/// match the number of objectives, are negative or not finite, or are all zero.
pub fn weighted_fitness<V: AsRef<[f64]>>(front: &[V], weights: &[f64]) -> Result<Vec<f64>> {
    let normalisation = FrontNormalisation::of(front)?;
    let m = normalisation.num_objectives();
    if weights.len() != m {
        return Err(TrajectoryError::InvalidWeights {
            reason: format!("{} weights for {m} objectives", weights.len()),
        });
    }
    if let Some(w) = weights.iter().find(|w| !w.is_finite() || **w < 0.0) {
        return Err(TrajectoryError::InvalidWeights {
            reason: format!("weights must be finite and >= 0, got {w}"),
        });
    }
    let total: f64 = weights.iter().sum();
    if total <= 0.0 {
        return Err(TrajectoryError::InvalidWeights {
            reason: "weights must not all be zero".to_owned(),
        });
    }
    Ok(front
        .iter()
        .map(|point| {
            point
                .as_ref()
                .iter()
                .enumerate()
                .map(|(k, &value)| weights[k] * normalisation.normalise(k, value))
                .sum::<f64>()
                / total
        })
        .collect())
}

/// The member of a front with the smallest normalised weighted fitness (Figure 7 of the paper).
/// Ties go to the lowest index.
///
/// ```
/// use skyfront_trajectory::decision::weighted_choice;
/// let front = [[1.0, 4.0], [2.0, 2.0], [4.0, 1.0]];
/// let choice = weighted_choice(&front, &[0.5, 0.5])?;
/// assert_eq!(choice.index, 1);
/// assert!((choice.fitness - (0.5 * (1.0 / 3.0) + 0.5 * (1.0 / 3.0))).abs() < 1e-15);
/// # Ok::<(), skyfront_trajectory::TrajectoryError>(())
/// ```
///
/// # Errors
/// As [`weighted_fitness`].
pub fn weighted_choice<V: AsRef<[f64]>>(front: &[V], weights: &[f64]) -> Result<WeightedChoice> {
    let fitness = weighted_fitness(front, weights)?;
    let mut best = WeightedChoice {
        index: 0,
        fitness: f64::INFINITY,
    };
    for (index, &value) in fitness.iter().enumerate() {
        if value < best.fitness {
            best = WeightedChoice {
                index,
                fitness: value,
            };
        }
    }
    Ok(best)
}

/// An upper bound on one objective for [`constrained_choice`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObjectiveBound {
    /// Index of the objective in the front's vectors.
    pub objective: usize,
    /// The largest acceptable value (inclusive).
    pub maximum: f64,
}

/// The member that minimises objective `minimise` among those that satisfy every bound
/// (Figure 8 of the paper: "least threat degree with fuel consumption and concealment not
/// exceeding 1000 and 500"). Values are raw, not normalised. Ties go to the lowest index.
///
/// Returns `Ok(None)` when no member meets the bounds.
///
/// ```
/// use skyfront_trajectory::decision::{constrained_choice, ObjectiveBound};
/// let front = [[1.0, 4.0], [2.0, 2.0], [4.0, 1.0]];
/// let bound = ObjectiveBound { objective: 0, maximum: 2.5 };
/// assert_eq!(constrained_choice(&front, 1, &[bound])?, Some(1));
/// # Ok::<(), skyfront_trajectory::TrajectoryError>(())
/// ```
///
/// # Errors
/// As [`FrontNormalisation::of`]; [`TrajectoryError::ObjectiveOutOfRange`] for an objective
/// index beyond the vectors; [`TrajectoryError::InvalidBound`] for a NaN bound.
pub fn constrained_choice<V: AsRef<[f64]>>(
    front: &[V],
    minimise: usize,
    bounds: &[ObjectiveBound],
) -> Result<Option<usize>> {
    let m = FrontNormalisation::of(front)?.num_objectives();
    let check_index = |index: usize| {
        if index < m {
            Ok(())
        } else {
            Err(TrajectoryError::ObjectiveOutOfRange {
                index,
                num_objectives: m,
            })
        }
    };
    check_index(minimise)?;
    for bound in bounds {
        check_index(bound.objective)?;
        if bound.maximum.is_nan() {
            return Err(TrajectoryError::InvalidBound {
                objective: bound.objective,
                value: bound.maximum,
            });
        }
    }
    let mut best: Option<(usize, f64)> = None;
    for (index, point) in front.iter().enumerate() {
        let point = point.as_ref();
        if bounds.iter().all(|b| point[b.objective] <= b.maximum)
            && best.is_none_or(|(_, value)| point[minimise] < value)
        {
            best = Some((index, point[minimise]));
        }
    }
    Ok(best.map(|(index, _)| index))
}

/// The knee point of a front: in the normalised objective space, the member farthest below the
/// hyperplane through the extreme points (the members that minimise each objective).
///
/// For two objectives this is the classic knee: the point farthest from the line joining the
/// two ends of the front. When the extreme points do not span a hyperplane with positive
/// intercepts (repeated or degenerate extremes), the hyperplane `sum_k fhat_k = 1` is used
/// instead. A front of one member returns it.
///
/// ```
/// use skyfront_trajectory::decision::knee_point;
/// let front = [[0.0, 1.0], [0.2, 0.3], [0.5, 0.1], [1.0, 0.0]];
/// assert_eq!(knee_point(&front)?, 1);
/// # Ok::<(), skyfront_trajectory::TrajectoryError>(())
/// ```
///
/// # Errors
/// As [`FrontNormalisation::of`].
pub fn knee_point<V: AsRef<[f64]>>(front: &[V]) -> Result<usize> {
    let normalisation = FrontNormalisation::of(front)?;
    let m = normalisation.num_objectives();
    let normalised = |point: &[f64]| -> Vec<f64> {
        point
            .iter()
            .enumerate()
            .map(|(k, &v)| normalisation.normalise(k, v))
            .collect()
    };
    // Extreme points: for each objective the member minimising it (ties: smallest sum of the
    // other normalised objectives, so that a weakly dominated extreme is not picked).
    let mut extremes = Vec::with_capacity(m);
    for k in 0..m {
        let mut best: Option<(f64, f64, Vec<f64>)> = None;
        for point in front {
            let p = normalised(point.as_ref());
            let rest: f64 = p.iter().sum::<f64>() - p[k];
            if best.as_ref().is_none_or(|(value, others, _)| {
                p[k] < *value || (p[k] == *value && rest < *others)
            }) {
                best = Some((p[k], rest, p));
            }
        }
        if let Some((_, _, p)) = best {
            extremes.push(p);
        }
    }
    // Hyperplane w . f = 1 through the extremes; fall back to w = (1, ..., 1).
    let normal = solve_linear(&extremes, &vec![1.0; m])
        .filter(|w| w.iter().all(|&wk| wk.is_finite() && wk > 0.0))
        .unwrap_or_else(|| vec![1.0; m]);
    let norm = normal.iter().map(|w| w * w).sum::<f64>().sqrt();
    let mut best = (0, f64::NEG_INFINITY);
    for (index, point) in front.iter().enumerate() {
        let p = normalised(point.as_ref());
        let below = (1.0 - normal.iter().zip(&p).map(|(w, f)| w * f).sum::<f64>()) / norm;
        if below > best.1 {
            best = (index, below);
        }
    }
    Ok(best.0)
}

/// Solves `A w = b` for a small square `A` (rows given) by Gaussian elimination with partial
/// pivoting; `None` when `A` is singular to working precision.
fn solve_linear(rows: &[Vec<f64>], rhs: &[f64]) -> Option<Vec<f64>> {
    let n = rhs.len();
    if rows.len() != n {
        return None;
    }
    let mut a: Vec<Vec<f64>> = rows
        .iter()
        .zip(rhs)
        .map(|(row, &b)| {
            let mut r = row.clone();
            r.push(b);
            r
        })
        .collect();
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, pivot);
        let (upper, lower) = a.split_at_mut(col + 1);
        let pivot_row = &upper[col];
        for row in lower.iter_mut() {
            let factor = row[col] / pivot_row[col];
            for (value, &p) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                *value -= factor * p;
            }
        }
    }
    let mut w = vec![0.0; n];
    for row in (0..n).rev() {
        let tail: f64 = (row + 1..n).map(|c| a[row][c] * w[c]).sum();
        w[row] = (a[row][n] - tail) / a[row][row];
    }
    Some(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_fitness_matches_hand_computation() {
        // Objective 0 ranges over [1, 5], objective 1 over [10, 30].
        let front = [[1.0, 30.0], [3.0, 20.0], [5.0, 10.0]];
        let fitness = weighted_fitness(&front, &[0.75, 0.25]).unwrap();
        assert!((fitness[0] - 0.25).abs() < 1e-15);
        assert!((fitness[1] - (0.75 * 0.5 + 0.25 * 0.5)).abs() < 1e-15);
        assert!((fitness[2] - 0.75).abs() < 1e-15);
        let choice = weighted_choice(&front, &[0.75, 0.25]).unwrap();
        assert_eq!(choice.index, 0);
        assert!((choice.fitness - 0.25).abs() < 1e-15);
    }

    #[test]
    fn weights_are_divided_by_their_sum() {
        let front = [[0.0, 1.0], [1.0, 0.0]];
        let a = weighted_fitness(&front, &[1.0, 3.0]).unwrap();
        let b = weighted_fitness(&front, &[0.25, 0.75]).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn constant_objective_normalises_to_zero() {
        let front = [[2.0, 1.0], [2.0, 3.0]];
        let fitness = weighted_fitness(&front, &[1.0, 1.0]).unwrap();
        assert_eq!(fitness, vec![0.0, 0.5]);
    }

    #[test]
    fn bad_weights_are_errors() {
        let front = [[0.0, 1.0], [1.0, 0.0]];
        for weights in [&[1.0][..], &[-1.0, 1.0], &[0.0, 0.0], &[f64::NAN, 1.0]] {
            assert!(matches!(
                weighted_choice(&front, weights),
                Err(TrajectoryError::InvalidWeights { .. })
            ));
        }
    }

    #[test]
    fn bad_fronts_are_errors() {
        let empty: [[f64; 2]; 0] = [];
        assert!(matches!(
            weighted_choice(&empty, &[1.0, 1.0]),
            Err(TrajectoryError::EmptyFront)
        ));
        let ragged: [&[f64]; 2] = [&[0.0, 1.0], &[1.0]];
        assert!(matches!(
            knee_point(&ragged),
            Err(TrajectoryError::RaggedFront {
                member: 1,
                expected: 2,
                actual: 1
            })
        ));
        let nan = [[0.0, f64::NAN]];
        assert!(matches!(
            knee_point(&nan),
            Err(TrajectoryError::NonFiniteFront {
                member: 0,
                objective: 1,
                ..
            })
        ));
    }

    #[test]
    fn constrained_choice_respects_bounds() {
        let front = [
            [900.0, 450.0, 800.0],
            [1100.0, 400.0, 700.0],
            [950.0, 520.0, 600.0],
        ];
        // Least threat (objective 2) with fuel <= 1000 and concealment <= 500.
        let bounds = [
            ObjectiveBound {
                objective: 0,
                maximum: 1000.0,
            },
            ObjectiveBound {
                objective: 1,
                maximum: 500.0,
            },
        ];
        assert_eq!(constrained_choice(&front, 2, &bounds).unwrap(), Some(0));
        assert_eq!(constrained_choice(&front, 2, &[]).unwrap(), Some(2));
        let impossible = [ObjectiveBound {
            objective: 0,
            maximum: 10.0,
        }];
        assert_eq!(constrained_choice(&front, 2, &impossible).unwrap(), None);
        assert!(matches!(
            constrained_choice(&front, 3, &[]),
            Err(TrajectoryError::ObjectiveOutOfRange {
                index: 3,
                num_objectives: 3
            })
        ));
    }

    #[test]
    fn knee_of_a_two_objective_front_is_farthest_from_the_chord() {
        // Convex front: distance to the chord f1 + f2 = 1 is largest at (0.2, 0.3).
        let front = [[0.0, 10.0], [2.0, 3.0], [5.0, 1.0], [10.0, 0.0]];
        assert_eq!(knee_point(&front).unwrap(), 1);
    }

    #[test]
    fn knee_uses_the_hyperplane_through_the_extremes() {
        // Three objectives; the extremes (1,0,0)... after normalisation are not unit vectors:
        // the plane through (0, 0.5, 1), (1, 0, 0.5), (0.5, 1, 0) is f1 + f2 + f3 = 1.5.
        let front = [
            [0.0, 0.5, 1.0],
            [1.0, 0.0, 0.5],
            [0.5, 1.0, 0.0],
            [0.4, 0.4, 0.4],
            [0.6, 0.5, 0.3],
        ];
        assert_eq!(knee_point(&front).unwrap(), 3);
    }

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
    fn a_weighted_rule_reports_its_normalised_fitness() {
        // Normalised over the front, member 0 is 0 in every objective but the sixth (1):
        // its fitness under Figure 7a's weights is 0.1 / 1.0; member 1's is 0.9.
        let front = [
            [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            [1.0, 1.0, 1.0, 1.0, 1.0, 0.0],
        ];
        let outcome = paper_choices()[0].apply(&front).unwrap();
        assert_eq!(outcome.index, Some(0));
        assert!((outcome.fitness.unwrap() - 0.1).abs() < 1e-12);
        assert_eq!(paper_choices()[3].apply(&front).unwrap().fitness, None);
    }

    #[test]
    fn weighted_rules_prefer_the_weighted_objective() {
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
    fn a_bounded_rule_reads_its_objectives_by_key_not_position() {
        // Least sigma f3 (index 5) with E f2 (index 2) <= 10: only member 1 qualifies, though
        // member 0 has the smaller first objective.
        let front = [
            [1.0, 1.0, 20.0, 1.0, 1.0, 1.0],
            [2.0, 1.0, 5.0, 1.0, 1.0, 3.0],
        ];
        let rule = ChoiceRule::parse_bounded("b", "sigma_f3: E_f2 <= 10").unwrap();
        assert_eq!(rule.apply(&front).unwrap().index, Some(1));
    }

    #[test]
    fn a_bounded_rule_with_no_member_within_bounds_chooses_none() {
        let front = [[2000.0, 1.0, 900.0, 1.0, 900.0, 1.0]];
        let outcome = paper_choices()[3].apply(&front).unwrap();
        assert_eq!((outcome.index, outcome.label.as_str()), (None, "8a"));
    }

    #[test]
    fn rule_texts_parse_and_bad_ones_are_typed_errors() {
        let rule = ChoiceRule::parse_bounded("b1", "E_f3: e_f1<=1000, E f2 <= 500").unwrap();
        assert_eq!(rule.describe(), "least E_f3 with E_f1 <= 1000, E_f2 <= 500");
        let rule = ChoiceRule::parse_weights("w1", "1,0,0,0,0,0").unwrap();
        assert_eq!(rule.describe(), "weights (1, 0, 0, 0, 0, 0)");
        let invalid = |r: Result<ChoiceRule>| match r {
            Err(TrajectoryError::InvalidChoice { reason, .. }) => reason,
            other => panic!("expected InvalidChoice, got {other:?}"),
        };
        assert!(invalid(ChoiceRule::parse_weights("w1", "1,2")).contains("needs 6"));
        assert!(invalid(ChoiceRule::parse_weights("w1", "0,0,0,0,0,0")).contains("not all zero"));
        assert!(invalid(ChoiceRule::parse_weights("w1", "1,x,0,0,0,0")).contains("not a number"));
        assert!(
            invalid(ChoiceRule::parse_bounded("b1", "E_f1: E_f2=3")).contains("OBJECTIVE<=VALUE")
        );
        assert!(matches!(
            ChoiceRule::parse_bounded("b1", "E_f9: E_f1<=3"),
            Err(TrajectoryError::UnknownObjective { name }) if name == "E_f9"
        ));
        let bad_label = ChoiceRule::Knee {
            label: "a/b".into(),
        };
        assert!(invalid(bad_label.validate().map(|()| bad_label.clone())).contains("label"));
    }

    #[test]
    fn unknown_objectives_in_a_file_are_errors_not_index_zero() {
        let text = "rule = \"bounded\"\nlabel = \"x\"\nminimise = \"E_f7\"\nbounds = []";
        let error = toml::from_str::<ChoiceRule>(text).unwrap_err().to_string();
        assert!(error.contains("E_f7"), "{error}");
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

    #[test]
    fn solver_solves_and_detects_singular_systems() {
        let w = solve_linear(&[vec![2.0, 1.0], vec![1.0, 3.0]], &[3.0, 5.0]).unwrap();
        assert!((w[0] - 0.8).abs() < 1e-14 && (w[1] - 1.4).abs() < 1e-14);
        assert!(solve_linear(&[vec![1.0, 1.0], vec![2.0, 2.0]], &[1.0, 1.0]).is_none());
    }
}
