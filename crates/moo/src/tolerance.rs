//! The tolerance rule on the front ([`Termination::Tolerance`](crate::Termination)): a run
//! stops once its feasible non-dominated set has stopped moving.
//!
//! The rule is the objective-space part of pymoo's default multi-objective termination
//! (pymoo 0.6's `DefaultMultiObjectiveTermination`: its `ftol` criterion,
//! `RobustTermination(MultiObjectiveSpaceTermination(ftol, only_feas=True, n_skip), period)`),
//! with the same measure and the same counting:
//!
//! 1. The movement `delta(R, C)` of the front from a reference front `R` to the current front
//!    `C` (the optimiser's feasible non-dominated set, [`crate::Optimizer::feasible_front`])
//!    is `max(max_i |ideal_C_i - ideal_R_i| / norm_i, max_i |nadir_C_i - nadir_R_i| / norm_i,
//!    IGD(C', R'))` ([`front_movement`]), where `ideal` and `nadir` are the per-objective
//!    minimum and maximum of a front, `norm = nadir_C - ideal_C` (a component below `1e-32`
//!    counts as 1), `C'` and `R'` are `C` and `R` minus `ideal_C` divided by `norm`, and
//!    `IGD(C', R')` is the mean over the points `c` of `C'` of the Euclidean distance from `c`
//!    to the nearest point of `R'` (pymoo's `IGD(c_N).do(p_N)`). When either front is empty
//!    (nothing feasible yet) the movement is infinite.
//! 2. After generation 1 the reference is its front. After each later generation the front
//!    is *measured* unless the generation is one of the `skip` that follow the first
//!    generation or a measured generation that moved: a measured generation with
//!    `delta(R, C) <= tol` is *calm* and keeps the reference (so a slow drift adds up until
//!    it exceeds `tol`); a measured generation that moves more, and every generation not
//!    measured, is not calm and makes its front the reference.
//! 3. The run stops after the first generation that ends `period` consecutive calm
//!    generations ([`StopReason::Tolerance`](crate::StopReason)). The earliest stop is
//!    generation `skip + period + 1`.
//!
//! pymoo's defaults are `tol = 0.005`, `period = 50`, `skip = 5` ([`Tolerance::PYMOO`]).
//! pymoo's default termination also stops on a design-space tolerance (`xtol`), a
//! constraint-violation tolerance (`cvtol`) and at 1,000 generations or 100,000 evaluations:
//! the last two are other criteria to combine with [`Termination::AnyOf`](crate::Termination);
//! `xtol` and `cvtol` are not modelled.

use crate::error::{MooError, Result};

/// The tolerance rule's parameters (see the [module](self) for the rule).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Tolerance {
    /// The largest movement that counts as calm (pymoo's `ftol`).
    pub tol: f64,
    /// Consecutive calm generations that stop the run (pymoo's `period`).
    pub period: usize,
    /// Generations not measured after one that moved (pymoo's `n_skip`).
    pub skip: usize,
}

impl Tolerance {
    /// pymoo's default: `tol = 0.005`, `period = 50`, `skip = 5`.
    pub const PYMOO: Self = Self {
        tol: 0.005,
        period: 50,
        skip: 5,
    };

    /// Checks the rule: `tol` finite and non-negative, `period` at least 1.
    ///
    /// # Errors
    /// [`MooError::InvalidParameter`] naming `tolerance.tol` or `tolerance.period`.
    pub fn validate(&self) -> Result<()> {
        if !(self.tol.is_finite() && self.tol >= 0.0) {
            return Err(MooError::InvalidParameter {
                name: "tolerance.tol",
                reason: format!("must be finite and non-negative, got {}", self.tol),
            });
        }
        if self.period == 0 {
            return Err(MooError::InvalidParameter {
                name: "tolerance.period",
                reason: "must be at least 1".to_owned(),
            });
        }
        Ok(())
    }
}

impl Default for Tolerance {
    fn default() -> Self {
        Self::PYMOO
    }
}

/// The per-objective minimum and maximum of the row-major `m`-column matrix `f` (not empty).
fn ideal_nadir(f: &[f64], m: usize) -> (Vec<f64>, Vec<f64>) {
    let mut ideal = vec![f64::INFINITY; m];
    let mut nadir = vec![f64::NEG_INFINITY; m];
    for row in f.chunks_exact(m) {
        for (i, &v) in row.iter().enumerate() {
            ideal[i] = ideal[i].min(v);
            nadir[i] = nadir[i].max(v);
        }
    }
    (ideal, nadir)
}

/// The movement `delta(R, C)` of the front from `previous` (`R`) to `current` (`C`),
/// row-major objective vectors with `m` columns, as the [module](self) defines it: infinite
/// when either is empty.
pub fn front_movement(previous: &[f64], current: &[f64], m: usize) -> f64 {
    if m == 0 || previous.len() < m || current.len() < m {
        return f64::INFINITY;
    }
    let (c_ideal, c_nadir) = ideal_nadir(current, m);
    let (p_ideal, p_nadir) = ideal_nadir(previous, m);
    let norm: Vec<f64> = c_nadir
        .iter()
        .zip(&c_ideal)
        .map(|(n, i)| {
            let r = n - i;
            if r < 1e-32 { 1.0 } else { r }
        })
        .collect();
    let delta_of = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .zip(&norm)
            .map(|((x, y), n)| (x - y).abs() / n)
            .fold(0.0, f64::max)
    };
    let delta_ideal = delta_of(&c_ideal, &p_ideal);
    let delta_nadir = delta_of(&c_nadir, &p_nadir);
    let scaled = |f: &[f64]| -> Vec<f64> {
        f.chunks_exact(m)
            .flat_map(|row| {
                row.iter()
                    .enumerate()
                    .map(|(i, v)| (v - c_ideal[i]) / norm[i])
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    let (c, p) = (scaled(current), scaled(previous));
    let rows = c.len() / m;
    let igd = c
        .chunks_exact(m)
        .map(|z| {
            p.chunks_exact(m)
                .map(|q| {
                    z.iter()
                        .zip(q)
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>()
                        .sqrt()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .sum::<f64>()
        / rows as f64;
    delta_ideal.max(delta_nadir).max(igd)
}

/// The state of the tolerance rule between generations: the reference front, the measuring
/// schedule and how many generations in a row have been calm. Kept by the runner and written
/// in checkpoints.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ToleranceTracker {
    /// Objective vectors of the reference front, row-major (`None` before the first
    /// generation).
    reference: Option<Vec<f64>>,
    /// Generations that changed the reference (pymoo's `counter`): a generation is measured
    /// when this is a multiple of `skip + 1`.
    changes: usize,
    /// Consecutive calm generations.
    calm: usize,
    /// The last movement measured (`None` before the first measurement; infinite while a
    /// front is empty).
    #[cfg_attr(feature = "serde", serde(with = "crate::floats::option"))]
    last_delta: Option<f64>,
}

impl ToleranceTracker {
    /// Records the front `current` (row-major, `m` columns) after a generation under `rule`.
    pub fn update(&mut self, rule: &Tolerance, current: &[f64], m: usize) {
        if let Some(reference) = &self.reference
            && self.changes.is_multiple_of(rule.skip.saturating_add(1))
        {
            let delta = front_movement(reference, current, m);
            self.last_delta = Some(delta);
            if delta <= rule.tol {
                self.calm += 1;
                return;
            }
        }
        self.calm = 0;
        self.reference = Some(current.to_vec());
        self.changes += 1;
    }

    /// Whether nothing was recorded (a run without the rule).
    pub fn is_unused(&self) -> bool {
        *self == Self::default()
    }

    /// Consecutive calm generations so far.
    pub fn calm(&self) -> usize {
        self.calm
    }

    /// The last movement measured.
    pub fn last_delta(&self) -> Option<f64> {
        self.last_delta
    }

    /// Whether `rule` stops the run.
    pub fn reached(&self, rule: &Tolerance) -> bool {
        self.calm >= rule.period
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn movement_of_a_hand_computed_pair_of_fronts() {
        // P = {(0, 2), (2, 0)}, C = {(0, 1), (1, 0)}.
        // ideal_C = (0, 0), nadir_C = (1, 1), norm = (1, 1); ideal_P = (0, 0), nadir_P = (2, 2).
        // delta_ideal = 0, delta_nadir = max(|1 - 2|, |1 - 2|) = 1.
        // IGD: (0, 1) is at distance 1 from (0, 2); (1, 0) at 1 from (2, 0): mean 1.
        // delta = 1.
        let p = [0.0, 2.0, 2.0, 0.0];
        let c = [0.0, 1.0, 1.0, 0.0];
        assert_eq!(front_movement(&p, &c, 2), 1.0);
        // The other way (current {(0, 2), (2, 0)}, previous {(0, 1), (1, 0)}): norm = (2, 2),
        // delta_ideal = 0, delta_nadir = 1/2; scaled, current {(0, 1), (1, 0)} and previous
        // {(0, 1/2), (1/2, 0)}: each current point is 1/2 from the nearest: IGD 1/2.
        assert_eq!(front_movement(&c, &p, 2), 0.5);
        // A front that does not move has no movement.
        assert_eq!(front_movement(&p, &p, 2), 0.0);
        // An empty front moves infinitely.
        assert_eq!(front_movement(&[], &p, 2), f64::INFINITY);
        assert_eq!(front_movement(&p, &[], 2), f64::INFINITY);
    }

    #[test]
    fn movement_with_a_degenerate_objective_and_unequal_sizes() {
        // C = {(1, 3)} (one point: norm = (1, 1) by the 1e-32 rule), P = {(1, 3), (4, 7)}.
        // ideal_P = (1, 3), nadir_P = (4, 7): delta_ideal = 0, delta_nadir = max(3, 4) = 4.
        // IGD over C's single point: distance 0 to (1, 3). delta = 4.
        assert_eq!(front_movement(&[1.0, 3.0, 4.0, 7.0], &[1.0, 3.0], 2), 4.0);
        // P = {(1.5, 3)}, C = {(1, 3), (3, 3)}: norm = (2, 1) (f2's range 0 reads 1).
        // delta_ideal = 0.5 / 2 = 0.25; delta_nadir = 1.5 / 2 = 0.75;
        // C' = {(0, 0), (1, 0)}, P' = {(0.25, 0)}: IGD = (0.25 + 0.75) / 2 = 0.5. delta = 0.75.
        assert_eq!(front_movement(&[1.5, 3.0], &[1.0, 3.0, 3.0, 3.0], 2), 0.75);
    }

    #[test]
    fn tracker_counts_consecutive_calm_generations() {
        let rule = Tolerance {
            tol: 0.1,
            period: 2,
            skip: 0,
        };
        let mut t = ToleranceTracker::default();
        let a = [0.0, 1.0, 1.0, 0.0];
        let b = [0.0, 2.0, 2.0, 0.0];
        t.update(&rule, &a, 2); // generation 1: the reference
        assert_eq!(
            (t.calm(), t.last_delta(), t.reached(&rule)),
            (0, None, false)
        );
        t.update(&rule, &a, 2); // calm
        assert_eq!((t.calm(), t.last_delta()), (1, Some(0.0)));
        t.update(&rule, &b, 2); // moves (delta(a, b) = 1/2): the count restarts, b the reference
        assert_eq!((t.calm(), t.last_delta()), (0, Some(0.5)));
        t.update(&rule, &b, 2);
        assert!(!t.reached(&rule));
        t.update(&rule, &b, 2);
        assert!(t.reached(&rule));
        t.update(&rule, &[], 2); // nothing feasible: infinite movement
        assert_eq!((t.calm(), t.last_delta()), (0, Some(f64::INFINITY)));
    }

    #[test]
    fn a_calm_generation_keeps_the_reference_so_drift_adds_up() {
        let rule = Tolerance {
            tol: 0.3,
            period: 10,
            skip: 0,
        };
        let mut t = ToleranceTracker::default();
        // One point moving by 0.2 a generation: each step is under tol, two are not.
        // delta of one point from (0, 0) to (d, 0): ideal and nadir move by d (norm 1), IGD d.
        t.update(&rule, &[0.0, 0.0], 2);
        t.update(&rule, &[0.2, 0.0], 2);
        assert_eq!((t.calm(), t.last_delta()), (1, Some(0.2)));
        // Against the reference (0, 0), not the previous (0.2, 0): 0.4 > tol.
        t.update(&rule, &[0.4, 0.0], 2);
        assert_eq!((t.calm(), t.last_delta()), (0, Some(0.4)));
    }

    #[test]
    fn skipped_generations_are_not_calm_and_move_the_reference() {
        // pymoo's schedule with n_skip = 2: generation 1 sets the reference, 2 and 3 are not
        // measured, 4 is; after a move at 4, 5 and 6 are not measured, 7 is.
        let rule = Tolerance {
            tol: 0.1,
            period: 2,
            skip: 2,
        };
        let mut t = ToleranceTracker::default();
        let still = [1.0, 1.0];
        for _ in 0..3 {
            t.update(&rule, &still, 2);
            assert_eq!((t.calm(), t.last_delta()), (0, None));
        }
        t.update(&rule, &[2.0, 1.0], 2); // generation 4, measured: moves by 1
        assert_eq!((t.calm(), t.last_delta()), (0, Some(1.0)));
        t.update(&rule, &[2.0, 1.0], 2); // 5: not measured
        t.update(&rule, &[2.0, 1.0], 2); // 6: not measured
        assert_eq!((t.calm(), t.last_delta()), (0, Some(1.0)));
        t.update(&rule, &[2.0, 1.0], 2); // 7: measured, calm
        assert_eq!((t.calm(), t.last_delta()), (1, Some(0.0)));
        t.update(&rule, &[2.0, 1.0], 2); // 8: measured again (a calm one changes nothing)
        assert!(t.reached(&rule));
    }

    #[test]
    fn invalid_rules_name_their_field() {
        let bad = |tol, period| {
            Tolerance {
                tol,
                period,
                skip: 0,
            }
            .validate()
            .unwrap_err()
            .to_string()
        };
        assert!(bad(f64::NAN, 3).contains("tolerance.tol"));
        assert!(bad(-1.0, 3).contains("tolerance.tol"));
        assert!(bad(0.1, 0).contains("tolerance.period"));
        assert!(Tolerance::PYMOO.validate().is_ok());
    }

    #[test]
    fn a_run_stops_at_the_rules_earliest_generation_and_resumes_with_its_state() {
        use rand::SeedableRng;
        use rand_xoshiro::Xoshiro256PlusPlus;

        use crate::problems::{Bnh, BnhBox};
        use crate::{Nsga2, Nsga2Params, Run, StopReason, Termination};

        // Every finite movement is calm: generation 1 sets the reference, 2 is skipped, 3 to 5
        // are calm, so the run stops after generation 5 = skip + period + 1.
        let rule = Tolerance {
            tol: 1e300,
            period: 3,
            skip: 1,
        };
        let problem = Bnh::new(BnhBox::Standard).unwrap();
        let termination = Termination::AnyOf(vec![
            Termination::Generations(100),
            Termination::Tolerance(rule),
        ]);
        let new_run = || {
            let params = Nsga2Params {
                population_size: 12,
                ..Default::default()
            };
            let rng = Xoshiro256PlusPlus::seed_from_u64(4);
            Run::new(Nsga2::new(params).unwrap(), rng, termination.clone()).unwrap()
        };
        let whole = new_run().solve(&problem, &mut ()).unwrap();
        assert_eq!(
            (whole.generations, whole.stop_reason),
            (5, StopReason::Tolerance)
        );

        #[cfg(feature = "serde")]
        {
            let mut first = new_run();
            for _ in 0..3 {
                first.step(&problem).unwrap();
            }
            let bytes = first.checkpoint().unwrap();
            let mut resumed = Run::<Nsga2, Xoshiro256PlusPlus>::resume(&bytes, &problem).unwrap();
            let result = resumed.solve(&problem, &mut ()).unwrap();
            assert_eq!(
                (result.generations, result.stop_reason),
                (5, StopReason::Tolerance)
            );
            assert_eq!(result.population, whole.population);
        }

        let two = Termination::AnyOf(vec![
            Termination::Tolerance(rule),
            Termination::Tolerance(Tolerance::PYMOO),
        ]);
        assert!(
            two.validate()
                .unwrap_err()
                .to_string()
                .contains("tolerance")
        );
    }
}
