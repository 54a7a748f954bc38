//! [`BbCmopsoParams`]: the parameters of BB-CMOPSO with the paper's values as defaults.

use crate::error::{MooError, Result};
use crate::evaluate::EvaluationMode;

/// In which frame the angle of Definition 16 is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum AngleSpace {
    /// The raw objective vectors `f(x)`, as Definition 16 writes it (the default).
    #[default]
    #[cfg_attr(feature = "clap", value(help = "Raw objective vectors (the paper)"))]
    Raw,
    /// Objective vectors translated by the ideal point and divided by the range of each
    /// objective, both taken over the swarm and the reserve set the leader is chosen from. Not
    /// in the paper: an option for problems whose objectives differ in scale or sign (OSY's f1
    /// is negative), where raw angles measure little.
    #[cfg_attr(
        feature = "clap",
        value(
            help = "Objectives normalised by the swarm's and reserve set's ideal point and ranges"
        )
    )]
    Normalised,
}

/// Whether a reserve set keeps several members with the same objective vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum DuplicateObjectives {
    /// A candidate whose objective vector equals a member's (or an earlier candidate's) is not
    /// added: the reserve sets are sets, and a copy adds nothing to the front but would take a
    /// place of the capacity. The paper does not discuss copies; this is our reading (default).
    /// Copies are frequent: when a particle's personal best is its global leader, Eq. (67)
    /// returns the leader itself.
    #[default]
    Discard,
    /// Copies are kept (mutually non-dominated points are all kept, read literally).
    Keep,
}

/// How the number of iterations `T_max` of the schedules `p_sl(t)` (Section 5.1.4) and
/// `p_m(t)` (Algorithm 1) is found. The paper never states `T_max`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum IterationHorizon {
    /// From the run's termination: `T_max = G - 1` for a budget of `G` generations (the
    /// runner counts the initial swarm as generation 1), and
    /// `T_max = floor((E - M) / M)` for a budget of `E` evaluations with a swarm of `M` (the
    /// initial swarm costs `M` evaluations, every iteration `M` more). A run without either
    /// (wall time only) is rejected: give [`IterationHorizon::Iterations`] then.
    #[default]
    FromTermination,
    /// A fixed `T_max`; after `T_max` iterations the schedules stay at their final values.
    Iterations(usize),
}

/// Which implementation of the leader choice (Definition 16) and the reserve updates
/// (Section 5.1.3) a run uses. Both make the same choices and the same random draws and keep the
/// same sets, bit for bit (tested), so a run's results do not depend on it; only its speed does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Kernels {
    /// The paper's rules as written ([`super::reference`]): plain scans of whole sets, for
    /// reading, changing and checking the algorithm.
    #[cfg_attr(
        feature = "clap",
        value(
            help = "The paper's rules as written: plain scans of whole sets, for reading, \
                      changing and checking the algorithm"
        )
    )]
    Reference,
    /// The indexed and incremental kernels ([`super::fast`]), the default.
    #[default]
    #[cfg_attr(
        feature = "clap",
        value(help = "The indexed and incremental kernels, the default")
    )]
    Fast,
}

impl Kernels {
    /// Whether this is [`Kernels::Fast`] (the default, left out of serialised parameters so
    /// that files written before the setting existed and after stay the same).
    pub fn is_fast(&self) -> bool {
        *self == Self::Fast
    }
}

impl std::fmt::Display for Kernels {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Reference => "reference",
            Self::Fast => "fast",
        })
    }
}

impl std::str::FromStr for Kernels {
    type Err = MooError;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "reference" => Ok(Self::Reference),
            "fast" => Ok(Self::Fast),
            other => Err(MooError::InvalidParameter {
                name: "kernels",
                reason: format!("{other:?} is neither \"reference\" nor \"fast\""),
            }),
        }
    }
}

/// How the initial swarm of Step 2 is placed. The paper says "initialise the swarm in the
/// feasible region" without a method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum InitialSwarm {
    /// Uniform in the box (the default): `M` evaluations, whatever the feasible rate.
    #[default]
    Uniform,
    /// Rejection sampling ([`crate::feasible_start::rejection_sample`]): uniform samples of the
    /// box are evaluated until `M` are feasible or `max_samples` have been drawn; every sample
    /// is an evaluation of the budget, and `T_max` is derived from what is left of it. When
    /// the bound is reached first the swarm is completed with the least-violating samples
    /// (documented fallback, no error). `max_samples` is capped by the run's budget.
    Feasible {
        /// The most samples to draw (at least the swarm size).
        max_samples: usize,
    },
}

/// Which kind of initial swarm ([`InitialSwarm`] without its bound): `uniform` or `feasible`,
/// as a report names it and as command-line tools take it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum InitialSwarmKind {
    /// Uniform in the box.
    Uniform,
    /// Feasible, by rejection sampling.
    Feasible,
}

impl InitialSwarmKind {
    /// The initial swarm of this kind, rejection sampling bounded by `max_samples`.
    pub fn with_max_samples(self, max_samples: usize) -> InitialSwarm {
        match self {
            Self::Uniform => InitialSwarm::Uniform,
            Self::Feasible => InitialSwarm::Feasible { max_samples },
        }
    }
}

impl From<InitialSwarm> for InitialSwarmKind {
    fn from(initial: InitialSwarm) -> Self {
        match initial {
            InitialSwarm::Uniform => Self::Uniform,
            InitialSwarm::Feasible { .. } => Self::Feasible,
        }
    }
}

impl InitialSwarm {
    /// Rejection sampling with a bound of 5,000 samples (a fifth of Table 1's 25,000
    /// evaluations: BNH in the paper's box needs about 2,600 for 100 feasible particles, OSY
    /// about 3,100).
    pub const FEASIBLE: Self = Self::Feasible { max_samples: 5_000 };
}

/// The parameters of BB-CMOPSO (Section 5.2, Step 1). `Default` gives the paper's values where
/// it states them and ours, documented on each field, where it does not.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct BbCmopsoParams {
    /// Number of particles `M`. Default 100 (the population of the Table 1 comparison).
    pub swarm_size: usize,
    /// Capacity `N_a` of the feasible reserve set. The paper gives no value; default 100, the
    /// swarm size.
    pub feasible_capacity: usize,
    /// Capacity of the infeasible reserve set (the paper writes `M_a` for both sets). Default
    /// 100, the swarm size.
    pub infeasible_capacity: usize,
    /// Mutation parameter `chi` of Algorithm 1: `p_m = exp(-chi t / T_max)`. Default 5 (the
    /// project's reading; Figure 5 of the paper only illustrates `chi = 2`).
    pub mutation_chi: f64,
    /// `p_sl1`: the probability of taking the global leader from the infeasible reserve set at
    /// `t = 0` (Section 5.1.4). Default 0.7.
    pub infeasible_leader_start: f64,
    /// `p_sl2`: how much that probability falls by `t = T_max`,
    /// `p_sl = p_sl1 - p_sl2 t / T_max`; the paper requires `0 <= p_sl2 < p_sl1 <= 1`.
    /// Default 0.6 (so 0.7 down to 0.1).
    pub infeasible_leader_decrease: f64,
    /// `lambda_1`: a candidate of the infeasible reserve set lies in a sparse area when its
    /// crowding distance, inserted in the feasible reserve set, is at least `lambda_1` times the
    /// mean finite crowding distance of that set (Section 5.1.3 (2) rule (b)). Default 1.
    pub sparse_factor: f64,
    /// The probability `0.5` of Eq. (67) with which a coordinate is drawn from the Gaussian
    /// (otherwise it is the global leader's). Default 0.5.
    pub gaussian_probability: f64,
    /// Frame of the angle of Definition 16. Default [`AngleSpace::Raw`].
    pub angle_space: AngleSpace,
    /// Copies in the reserve sets. Default [`DuplicateObjectives::Discard`].
    pub duplicates: DuplicateObjectives,
    /// How `T_max` is found. Default [`IterationHorizon::FromTermination`].
    pub horizon: IterationHorizon,
    /// How each swarm is evaluated. Default [`EvaluationMode::Serial`] (the test problems cost
    /// less than waking threads); results are bit-identical either way.
    pub evaluation: EvaluationMode,
    /// How the initial swarm is placed (Step 2). Default [`InitialSwarm::Uniform`].
    pub initial_swarm: InitialSwarm,
    /// The implementation of the leader choice and the reserve updates. Default
    /// [`Kernels::Fast`]; [`Kernels::Reference`] gives the same results, slower. A missing
    /// field reads as `Fast`, and `Fast` is not written, so parameter files and checkpoints
    /// from before the field stay readable and the same.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Kernels::is_fast"))]
    pub kernels: Kernels,
}

impl Default for BbCmopsoParams {
    fn default() -> Self {
        Self {
            swarm_size: 100,
            feasible_capacity: 100,
            infeasible_capacity: 100,
            mutation_chi: 5.0,
            infeasible_leader_start: 0.7,
            infeasible_leader_decrease: 0.6,
            sparse_factor: 1.0,
            gaussian_probability: 0.5,
            angle_space: AngleSpace::Raw,
            duplicates: DuplicateObjectives::Discard,
            horizon: IterationHorizon::FromTermination,
            evaluation: EvaluationMode::Serial,
            initial_swarm: InitialSwarm::Uniform,
            kernels: Kernels::Fast,
        }
    }
}

fn invalid(name: &'static str, reason: String) -> MooError {
    MooError::InvalidParameter { name, reason }
}

impl BbCmopsoParams {
    /// The settings of the paper's Table 1 comparison (Sections 5.3.3 and 6): a swarm of 100
    /// ("the initial population is set at the same potential" as NSGA-II's 100) and both
    /// reserve sets of potential 500 (`M_a = 500`, the only value the paper gives); every other
    /// field as [`Default`]. `Default` keeps reserves of 100, the swarm size.
    pub fn paper_table1() -> Self {
        Self {
            swarm_size: 100,
            feasible_capacity: 500,
            infeasible_capacity: 500,
            ..Self::default()
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`MooError::InvalidParameter`] naming the first bad field: a swarm or capacity below 1
    /// or above [`crate::MAX_POPULATION`],
    /// a NaN, infinite or negative `mutation_chi` or `sparse_factor`, probabilities outside
    /// `0 <= p_sl2 < p_sl1 <= 1` or `gaussian_probability` outside `[0, 1]`, a feasible
    /// initial swarm whose `max_samples` is below the swarm size, or
    /// `IterationHorizon::Iterations(0)`.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [
            ("swarm_size", self.swarm_size),
            ("feasible_capacity", self.feasible_capacity),
            ("infeasible_capacity", self.infeasible_capacity),
        ] {
            if value == 0 {
                return Err(invalid(name, "must be at least 1, got 0".to_owned()));
            }
            if value > crate::MAX_POPULATION {
                return Err(invalid(
                    name,
                    format!(
                        "{value} exceeds the limit of {} (docs/limits.md)",
                        crate::MAX_POPULATION
                    ),
                ));
            }
        }
        for (name, value) in [
            ("mutation_chi", self.mutation_chi),
            ("sparse_factor", self.sparse_factor),
        ] {
            if !value.is_finite() || value < 0.0 {
                return Err(invalid(
                    name,
                    format!("must be finite and >= 0, got {value}"),
                ));
            }
        }
        let (start, decrease) = (
            self.infeasible_leader_start,
            self.infeasible_leader_decrease,
        );
        if !(start > 0.0 && start <= 1.0) {
            return Err(invalid(
                "infeasible_leader_start",
                format!("p_sl1 must lie in (0, 1], got {start}"),
            ));
        }
        if !(decrease >= 0.0 && decrease < start) {
            return Err(invalid(
                "infeasible_leader_decrease",
                format!("p_sl2 must satisfy 0 <= p_sl2 < p_sl1 = {start}, got {decrease}"),
            ));
        }
        let g = self.gaussian_probability;
        if !(0.0..=1.0).contains(&g) {
            return Err(invalid(
                "gaussian_probability",
                format!("must lie in [0, 1], got {g}"),
            ));
        }
        if let InitialSwarm::Feasible { max_samples } = self.initial_swarm
            && max_samples < self.swarm_size
        {
            return Err(invalid(
                "initial_swarm",
                format!(
                    "max_samples {max_samples} cannot fill a swarm of {}",
                    self.swarm_size
                ),
            ));
        }
        if self.horizon == IterationHorizon::Iterations(0) {
            return Err(invalid("horizon", "T_max must be at least 1".to_owned()));
        }
        Ok(())
    }

    /// `T_max` for a budget of `evaluations` evaluations: `floor((E - M) / M)`, at least 1.
    pub fn iterations_for_evaluations(&self, evaluations: usize) -> usize {
        let m = self.swarm_size.max(1);
        (evaluations.saturating_sub(m) / m).max(1)
    }

    /// `T_max` for a budget of `generations` generations, the initial swarm being generation 1
    /// (the runner's count): `G - 1`, at least 1.
    pub fn iterations_for_generations(&self, generations: usize) -> usize {
        generations.saturating_sub(1).max(1)
    }

    /// `T_max` for a run with the given limits ([`crate::Budget`]'s run horizon): a fixed
    /// horizon if set, otherwise the smaller of the limits' horizons.
    ///
    /// # Errors
    /// [`MooError::InvalidParameter`] (`horizon`) when the horizon comes from the termination
    /// and the run has neither limit (a wall-time-only run).
    pub fn iteration_horizon(
        &self,
        run_evaluations: Option<usize>,
        run_generations: Option<usize>,
    ) -> Result<usize> {
        match self.horizon {
            IterationHorizon::Iterations(t_max) => Ok(t_max),
            IterationHorizon::FromTermination => {
                let from_evaluations = run_evaluations.map(|e| self.iterations_for_evaluations(e));
                let from_generations = run_generations.map(|g| self.iterations_for_generations(g));
                match (from_evaluations, from_generations) {
                    (Some(a), Some(b)) => Ok(a.min(b)),
                    (Some(a), None) | (None, Some(a)) => Ok(a),
                    (None, None) => Err(invalid(
                        "horizon",
                        "the run has no generation or evaluation limit to derive T_max from; \
                         set IterationHorizon::Iterations"
                            .to_owned(),
                    )),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_swarm_or_reserve_past_the_limit_is_refused() {
        let big = crate::MAX_POPULATION + 1;
        for (field, params) in [
            (
                "swarm_size",
                BbCmopsoParams {
                    swarm_size: big,
                    ..BbCmopsoParams::default()
                },
            ),
            (
                "feasible_capacity",
                BbCmopsoParams {
                    feasible_capacity: big,
                    ..BbCmopsoParams::default()
                },
            ),
            (
                "infeasible_capacity",
                BbCmopsoParams {
                    infeasible_capacity: usize::MAX,
                    ..BbCmopsoParams::default()
                },
            ),
        ] {
            let error = params.validate().unwrap_err();
            assert!(
                matches!(&error, MooError::InvalidParameter { name, reason }
                    if *name == field && reason.contains("exceeds the limit")),
                "{error}"
            );
        }
    }

    #[test]
    fn defaults_are_the_papers_and_valid() {
        let p = BbCmopsoParams::default();
        assert_eq!(p.swarm_size, 100);
        assert_eq!(p.mutation_chi, 5.0);
        assert_eq!(p.infeasible_leader_start, 0.7);
        assert_eq!(p.infeasible_leader_decrease, 0.6);
        assert_eq!(p.sparse_factor, 1.0);
        assert_eq!(p.gaussian_probability, 0.5);
        assert_eq!(p.validate(), Ok(()));
    }

    #[test]
    fn table1_settings_are_the_papers() {
        let p = BbCmopsoParams::paper_table1();
        assert_eq!(p.swarm_size, 100);
        assert_eq!(p.feasible_capacity, 500);
        assert_eq!(p.infeasible_capacity, 500);
        assert_eq!(p.angle_space, AngleSpace::Raw);
        assert_eq!(p.validate(), Ok(()));
        // The default keeps the reserve sets at the swarm size.
        assert_eq!(BbCmopsoParams::default().feasible_capacity, 100);
    }

    #[test]
    fn horizon_from_evaluations() {
        let p = BbCmopsoParams::default();
        assert_eq!(p.iterations_for_evaluations(25_000), 249);
        assert_eq!(p.iterations_for_evaluations(25_099), 249);
        assert_eq!(p.iterations_for_evaluations(50), 1);
        assert_eq!(p.iterations_for_generations(250), 249);
        assert_eq!(p.iteration_horizon(Some(25_000), None), Ok(249));
        assert_eq!(p.iteration_horizon(Some(25_000), Some(100)), Ok(99));
        assert!(matches!(
            p.iteration_horizon(None, None),
            Err(MooError::InvalidParameter {
                name: "horizon",
                ..
            })
        ));
        let fixed = BbCmopsoParams {
            horizon: IterationHorizon::Iterations(7),
            ..p
        };
        assert_eq!(fixed.iteration_horizon(None, None), Ok(7));
    }

    fn field_of(p: BbCmopsoParams) -> &'static str {
        match p.validate() {
            Err(MooError::InvalidParameter { name, .. }) => name,
            other => panic!("expected an invalid parameter, got {other:?}"),
        }
    }

    #[test]
    fn bad_values_name_their_field() {
        let d = BbCmopsoParams::default();
        assert_eq!(
            field_of(BbCmopsoParams { swarm_size: 0, ..d }),
            "swarm_size"
        );
        assert_eq!(
            field_of(BbCmopsoParams {
                infeasible_capacity: 0,
                ..d
            }),
            "infeasible_capacity"
        );
        assert_eq!(
            field_of(BbCmopsoParams {
                mutation_chi: f64::NAN,
                ..d
            }),
            "mutation_chi"
        );
        assert_eq!(
            field_of(BbCmopsoParams {
                sparse_factor: -1.0,
                ..d
            }),
            "sparse_factor"
        );
        assert_eq!(
            field_of(BbCmopsoParams {
                infeasible_leader_start: 1.5,
                ..d
            }),
            "infeasible_leader_start"
        );
        // p_sl2 = p_sl1 is excluded by the paper's strict inequality.
        assert_eq!(
            field_of(BbCmopsoParams {
                infeasible_leader_decrease: 0.7,
                ..d
            }),
            "infeasible_leader_decrease"
        );
        assert_eq!(
            field_of(BbCmopsoParams {
                gaussian_probability: 1.1,
                ..d
            }),
            "gaussian_probability"
        );
        assert_eq!(
            field_of(BbCmopsoParams {
                initial_swarm: InitialSwarm::Feasible { max_samples: 99 },
                ..d
            }),
            "initial_swarm"
        );
        assert_eq!(
            field_of(BbCmopsoParams {
                horizon: IterationHorizon::Iterations(0),
                ..d
            }),
            "horizon"
        );
    }

    #[cfg(feature = "serde")]
    #[test]
    fn serde_round_trip_and_defaults_for_missing_fields() {
        let p = BbCmopsoParams {
            angle_space: AngleSpace::Normalised,
            horizon: IterationHorizon::Iterations(10),
            initial_swarm: InitialSwarm::FEASIBLE,
            ..BbCmopsoParams::default()
        };
        let text = serde_json::to_string(&p).unwrap();
        let back: BbCmopsoParams = serde_json::from_str(&text).unwrap();
        assert_eq!(back, p);
        let partial: BbCmopsoParams = serde_json::from_str(r#"{"swarm_size": 40}"#).unwrap();
        assert_eq!(partial.swarm_size, 40);
        assert_eq!(partial.mutation_chi, 5.0);
        assert!(serde_json::from_str::<BbCmopsoParams>(r#"{"swarm": 40}"#).is_err());
        // Kernels: a missing field is Fast, Fast is not written (files from before the field
        // read the same and are written the same), Reference round-trips.
        assert_eq!(partial.kernels, Kernels::Fast);
        assert!(!text.contains("kernels"));
        let reference = BbCmopsoParams {
            kernels: Kernels::Reference,
            ..p
        };
        let text = serde_json::to_string(&reference).unwrap();
        assert!(text.contains(r#""kernels":"reference""#), "{text}");
        assert_eq!(
            serde_json::from_str::<BbCmopsoParams>(&text).unwrap(),
            reference
        );
        assert_eq!("reference".parse::<Kernels>().unwrap(), Kernels::Reference);
        assert_eq!(
            Kernels::Fast.to_string().parse::<Kernels>().unwrap(),
            Kernels::Fast
        );
        assert!("slow".parse::<Kernels>().is_err());
    }
}
