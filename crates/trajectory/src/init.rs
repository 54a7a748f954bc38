//! A feasible-biased initial population: the paper initialises its particles in the feasible
//! region (Section 5.2, Step 2), and uniform sampling of 45 coordinates almost never gives a
//! feasible trajectory.
//!
//! Each candidate is a perturbed straight line lifted above the terrain:
//!
//! 1. the nodes sit at parameters `t_i = i / (N + 1)` (jittered) along the start-target line,
//!    moved sideways by `a_1 sin^2(pi t) + a_2 sin(pi t) sin(2 pi t)` with random amplitudes
//!    (both profiles leave the ends and the end directions unchanged, so the approach angle of
//!    the straight line is kept);
//! 2. every free node is lifted to the highest terrain under its two segments plus `h_min`
//!    plus a random margin, then raised where a segment still dips below `terrain + h_min`
//!    (the start and target are fixed), and raised again where a descent is steeper than the
//!    climb limit;
//! 3. the candidate is evaluated and kept if every constraint holds.
//!
//! With no-fly zones across the straight line (beyond the paper), half of the candidates
//! (drawn by a coin) swing around all of them instead: `a_2 = 0` and `a_1` such that
//! `a_1 sin^2(pi t)` clears every crossed zone's footprint, on a random side, by 5 % of the
//! start-target distance, over the stretch of the line the zones span, times a random factor
//! in `[1, 1.5]`. Without zones across the line no extra number is drawn, so the population of
//! a scenario without them is the same as before.
//!
//! When too few candidates are feasible within the attempt budget (a straight line that breaks
//! the approach window, a length limit too tight for any detour, terrain that no climb-limited
//! path can clear), the population is filled with the least-violating candidates and
//! [`InitialPopulation::feasible_count`] says how many are feasible: the fallback is reported,
//! never hidden.

use nalgebra::Point3;
use rand::Rng;
use serde::{Deserialize, Serialize};
use skyfront_geometry::{ClearanceMethod, Footprint, HeightGrid};
use skyfront_moo::Problem;

use crate::error::{Result, TrajectoryError};
use crate::problem::TrajectoryProblem;

/// Parameters of [`initial_population`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitialiserParams {
    /// The largest sideways amplitude, as a fraction of the start-target distance (0.3).
    pub max_lateral_fraction: f64,
    /// The node parameter jitter, as a fraction of one segment (0.3, below 0.5 so the nodes
    /// stay in order).
    pub jitter_fraction: f64,
    /// The range of the random altitude margin above `terrain + h_min`, in the scenario's
    /// unit ([0.0, 1.0]).
    pub altitude_margin: [f64; 2],
    /// Candidates tried per requested position before falling back (20).
    pub attempts_per_position: usize,
}

impl Default for InitialiserParams {
    fn default() -> Self {
        Self {
            max_lateral_fraction: 0.3,
            jitter_fraction: 0.3,
            altitude_margin: [0.0, 1.0],
            attempts_per_position: 20,
        }
    }
}

impl InitialiserParams {
    /// Checks every field.
    ///
    /// # Errors
    /// [`TrajectoryError::InvalidField`] or [`TrajectoryError::InvalidCount`] naming it.
    pub fn validate(&self) -> Result<()> {
        let invalid = |field: &str, value: f64, reason: &str| TrajectoryError::InvalidField {
            field: field.to_owned(),
            value,
            reason: reason.to_owned(),
        };
        if !(self.max_lateral_fraction.is_finite() && self.max_lateral_fraction >= 0.0) {
            return Err(invalid(
                "max_lateral_fraction",
                self.max_lateral_fraction,
                "must be finite and >= 0",
            ));
        }
        if !(self.jitter_fraction.is_finite() && (0.0..0.5).contains(&self.jitter_fraction)) {
            return Err(invalid(
                "jitter_fraction",
                self.jitter_fraction,
                "must be in [0, 0.5)",
            ));
        }
        let [low, high] = self.altitude_margin;
        if !(low.is_finite() && high.is_finite() && low >= 0.0 && low <= high) {
            return Err(invalid(
                "altitude_margin[1]",
                high,
                "the margins must be finite with 0 <= low <= high",
            ));
        }
        if self.attempts_per_position == 0 {
            return Err(TrajectoryError::InvalidCount {
                field: "attempts_per_position".to_owned(),
                value: 0,
                minimum: 1,
            });
        }
        Ok(())
    }
}

/// The result of [`initial_population`].
#[derive(Debug, Clone, PartialEq)]
pub struct InitialPopulation {
    /// The decision vectors, feasible ones first.
    pub positions: Vec<Vec<f64>>,
    /// Whether each position is feasible.
    pub feasible: Vec<bool>,
    /// How many candidates were built.
    pub attempts: usize,
}

impl InitialPopulation {
    /// How many positions are feasible (all of them unless the initialiser fell back).
    pub fn feasible_count(&self) -> usize {
        self.feasible.iter().filter(|&&f| f).count()
    }

    /// Whether the initialiser had to fill in infeasible positions.
    pub fn fell_back(&self) -> bool {
        self.feasible_count() < self.positions.len()
    }
}

/// Builds `count` initial decision vectors, feasible where possible (see the module docs).
/// Deterministic for a given RNG state.
///
/// ```
/// use rand::SeedableRng;
/// use skyfront_trajectory::init::{initial_population, InitialiserParams};
/// use skyfront_trajectory::{Scenario, TrajectoryProblem};
/// let problem = TrajectoryProblem::new(Scenario::paper())?;
/// let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
/// let initial = initial_population(&problem, 10, &InitialiserParams::default(), &mut rng)?;
/// assert_eq!(initial.positions.len(), 10);
/// assert_eq!(initial.feasible_count(), 10);
/// # Ok::<(), skyfront_trajectory::TrajectoryError>(())
/// ```
///
/// # Errors
/// [`InitialiserParams::validate`]'s errors; evaluation errors.
pub fn initial_population<R: Rng + ?Sized>(
    problem: &TrajectoryProblem,
    count: usize,
    params: &InitialiserParams,
    rng: &mut R,
) -> Result<InitialPopulation> {
    params.validate()?;
    let mut feasible = Vec::with_capacity(count);
    // Infeasible candidates with their total violation, for the fallback.
    let mut spare: Vec<(f64, Vec<f64>)> = Vec::new();
    let budget = count.saturating_mul(params.attempts_per_position);
    let mut attempts = 0;
    let mut objectives = vec![0.0; problem.num_objectives()];
    let mut constraints = vec![0.0; problem.num_constraints()];
    let mut path = vec![Point3::origin(); problem.num_nodes() + 2];
    let detour = Detour::of(problem);
    while feasible.len() < count && attempts < budget {
        attempts += 1;
        candidate_path(problem, params, detour.as_ref(), rng, &mut path)?;
        let x = problem.decision_of(&path)?;
        problem.evaluate(&x, &mut objectives, &mut constraints)?;
        let violation: f64 = constraints.iter().map(|g| g.max(0.0)).sum();
        if violation == 0.0 {
            feasible.push(x);
        } else if spare.len() < count {
            spare.push((violation, x));
        } else if let Some(worst) = spare
            .iter_mut()
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .filter(|worst| violation < worst.0)
        {
            *worst = (violation, x);
        }
    }
    let feasible_count = feasible.len();
    spare.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut positions = feasible;
    positions.extend(
        spare
            .into_iter()
            .take(count - feasible_count)
            .map(|(_, x)| x),
    );
    let mut flags = vec![true; feasible_count];
    flags.resize(positions.len(), false);
    Ok(InitialPopulation {
        positions,
        feasible: flags,
        attempts,
    })
}

/// One perturbed, lifted straight line into `path` (start and target included).
fn candidate_path<R: Rng + ?Sized>(
    problem: &TrajectoryProblem,
    params: &InitialiserParams,
    detour: Option<&Detour>,
    rng: &mut R,
    path: &mut [Point3<f64>],
) -> Result<()> {
    let scenario = problem.scenario();
    let (start, target) = (scenario.start, scenario.target);
    let space = &scenario.space;
    let n = path.len() - 1; // number of segments
    let (dx, dy) = (target.x - start.x, target.y - start.y);
    let distance = dx.hypot(dy);
    // The sideways unit vector; any direction when start and target share (x, y).
    let (nx, ny) = if distance > 0.0 {
        (-dy / distance, dx / distance)
    } else {
        (0.0, 1.0)
    };
    // Relative to the start-target distance; to the space's width for a vertical line.
    let reference = if distance > 0.0 {
        distance
    } else {
        space.x[1] - space.x[0]
    };
    let amplitude = params.max_lateral_fraction * reference;
    let mut a1 = amplitude * (2.0 * rng.random::<f64>() - 1.0);
    let mut a2 = amplitude * (2.0 * rng.random::<f64>() - 1.0);
    if let Some(detour) = detour
        && rng.random::<bool>()
    {
        let side = if rng.random::<bool>() {
            detour.left
        } else {
            detour.right
        };
        a1 = side * (1.0 + 0.5 * rng.random::<f64>());
        a2 = 0.0;
    }
    path[0] = start;
    path[n] = target;
    for (i, point) in path.iter_mut().enumerate().take(n).skip(1) {
        let jitter = params.jitter_fraction * (2.0 * rng.random::<f64>() - 1.0);
        let t = (i as f64 + jitter) / n as f64;
        let s = (std::f64::consts::PI * t).sin();
        let lateral = a1 * s * s + a2 * s * (2.0 * std::f64::consts::PI * t).sin();
        let x = (start.x + t * dx + lateral * nx).clamp(space.x[0], space.x[1]);
        let y = (start.y + t * dy + lateral * ny).clamp(space.y[0], space.y[1]);
        *point = Point3::new(x, y, 0.0);
    }
    lift(problem, params, rng, path)
}

/// The sideways amplitudes `a_1` (with `a_2 = 0`) that take the perturbed line around every
/// no-fly zone the straight line crosses, on its left (`+n`) and on its right (see the module
/// docs).
#[derive(Debug, Clone, Copy)]
struct Detour {
    left: f64,
    right: f64,
}

impl Detour {
    /// `None` without zones across the straight start-target line.
    fn of(problem: &TrajectoryProblem) -> Option<Self> {
        let scenario = problem.scenario();
        let (start, target) = (scenario.start, scenario.target);
        let (dx, dy) = (target.x - start.x, target.y - start.y);
        let distance = dx.hypot(dy);
        if problem.airspace().is_empty() || distance == 0.0 {
            return None;
        }
        let (nx, ny) = (-dy / distance, dx / distance);
        // Offsets across (o) and parameters along (t) the line of every crossed footprint's
        // outline (for a circle, its extreme points).
        let (mut o_min, mut o_max) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut t_min, mut t_max) = (f64::INFINITY, f64::NEG_INFINITY);
        let flat = |p: &Point3<f64>| Point3::new(p.x, p.y, 0.0);
        for zone in problem.airspace().zones() {
            let Ok(column) = zone.with_limits(f64::NEG_INFINITY, f64::INFINITY) else {
                continue;
            };
            if column.length_inside(&flat(&start), &flat(&target)) == 0.0 {
                continue;
            }
            let mut add = |x: f64, y: f64, reach: f64| {
                let (px, py) = (x - start.x, y - start.y);
                let o = px * nx + py * ny;
                let t = (px * dx + py * dy) / (distance * distance);
                o_min = o_min.min(o - reach);
                o_max = o_max.max(o + reach);
                t_min = t_min.min(t - reach / distance);
                t_max = t_max.max(t + reach / distance);
            };
            match zone.footprint() {
                Footprint::Polygon(polygon) => {
                    for c in polygon.exterior().coords() {
                        add(c.x, c.y, 0.0);
                    }
                }
                Footprint::Circle { centre, radius } => add(centre.x, centre.y, *radius),
            }
        }
        if o_min > o_max {
            return None;
        }
        let margin = 0.05 * distance;
        let (t_min, t_max) = (t_min.clamp(0.02, 0.98), t_max.clamp(0.02, 0.98));
        let lowest = |t: f64| (std::f64::consts::PI * t).sin().powi(2);
        let weakest = lowest(t_min).min(lowest(t_max));
        Some(Self {
            left: (o_max + margin) / weakest,
            right: (o_min - margin) / weakest,
        })
    }
}

/// Lifts the free nodes of `path` (all but the ends) above the terrain, then removes descents
/// steeper than the climb limit by raising the lower node.
fn lift<R: Rng + ?Sized>(
    problem: &TrajectoryProblem,
    params: &InitialiserParams,
    rng: &mut R,
    path: &mut [Point3<f64>],
) -> Result<()> {
    let scenario = problem.scenario();
    let h_min = scenario.uav.min_altitude;
    let ceiling = scenario.space.h[1];
    let n = path.len() - 1;
    let terrain = problem.terrain();
    let method = problem.clearance_method();
    let lookup = problem.lookup();
    // Highest terrain under each segment (its clearance at altitude 0, negated). With the
    // sampled check the heights under each segment's samples are kept: the repairs below
    // only change altitudes, so they reuse them (the same clearances without the lookups).
    let sampled_parts = match method {
        ClearanceMethod::Sampled { parts } => Some(parts),
        ClearanceMethod::Exact => None,
    };
    let mut samples: Vec<f64> = Vec::new();
    let mut heights: Vec<f64> = Vec::new();
    let mut required = vec![0.0; n];
    for (i, pair) in path.windows(2).enumerate() {
        let ground = |p: &Point3<f64>| Point3::new(p.x, p.y, 0.0);
        let (from, to) = (ground(&pair[0]), ground(&pair[1]));
        let clearance = match sampled_parts {
            Some(parts) => {
                terrain.sampled_heights(&from, &to, parts, lookup, &mut samples)?;
                heights.extend_from_slice(&samples);
                HeightGrid::sampled_clearance_from_heights(&from, &to, &samples)?
            }
            None => terrain.segment_clearance(&from, &to, method, lookup)?,
        };
        required[i] = -clearance.minimum + h_min;
    }
    let segment_clearance = |i: usize, path: &[Point3<f64>]| match sampled_parts {
        Some(parts) => HeightGrid::sampled_clearance_from_heights(
            &path[i],
            &path[i + 1],
            &heights[i * (parts + 1)..(i + 1) * (parts + 1)],
        ),
        None => terrain.segment_clearance(&path[i], &path[i + 1], method, lookup),
    };
    let [low, high] = params.altitude_margin;
    for i in 1..n {
        let margin = low + (high - low) * rng.random::<f64>();
        path[i].z = (required[i - 1].max(required[i]) + margin).min(ceiling);
    }
    // Segments next to the fixed ends can still dip: raise the free end (a few rounds).
    for _ in 0..8 {
        let mut changed = false;
        for i in 0..n {
            let clearance = segment_clearance(i, path)?;
            let shortfall = h_min - clearance.minimum;
            if shortfall <= 0.0 {
                continue;
            }
            let t = clearance.parameter;
            let (free_start, free_end) = (i > 0, i + 1 < n);
            // Raising an end by r raises the point at t by r (1 - t) or r t.
            let (rise_start, rise_end) = match (free_start, free_end) {
                (true, true) => (shortfall, shortfall),
                (true, false) => (shortfall / (1.0 - t).max(0.05), 0.0),
                (false, true) => (0.0, shortfall / t.max(0.05)),
                (false, false) => (0.0, 0.0),
            };
            path[i].z = (path[i].z + rise_start * 1.01).min(ceiling);
            path[i + 1].z = (path[i + 1].z + rise_end * 1.01).min(ceiling);
            changed |= rise_start > 0.0 || rise_end > 0.0;
        }
        if !changed {
            break;
        }
    }
    // Climb limit: raise the lower end of every too-steep segment (forward and backward).
    let tan_climb = scenario.uav.max_climb_angle.tan();
    for _ in 0..2 {
        for i in 1..n {
            let run = (path[i].x - path[i - 1].x).hypot(path[i].y - path[i - 1].y);
            path[i].z = path[i].z.max(path[i - 1].z - tan_climb * run).min(ceiling);
        }
        for i in (1..n).rev() {
            let run = (path[i + 1].x - path[i].x).hypot(path[i + 1].y - path[i].y);
            path[i].z = path[i].z.max(path[i + 1].z - tan_climb * run).min(ceiling);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn paper_scenario_gets_a_feasible_population() {
        let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let initial =
            initial_population(&problem, 40, &InitialiserParams::default(), &mut rng).unwrap();
        assert_eq!(initial.positions.len(), 40);
        assert!(
            !initial.fell_back(),
            "{} feasible",
            initial.feasible_count()
        );
        for x in &initial.positions {
            assert!(problem.bounds().contains(x));
            assert!(problem.evaluate_decision(x).unwrap().feasible);
        }
    }

    #[test]
    fn same_seed_same_population() {
        let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
        let params = InitialiserParams::default();
        let a = initial_population(
            &problem,
            5,
            &params,
            &mut Xoshiro256PlusPlus::seed_from_u64(3),
        )
        .unwrap();
        let b = initial_population(
            &problem,
            5,
            &params,
            &mut Xoshiro256PlusPlus::seed_from_u64(3),
        )
        .unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn impossible_window_falls_back_honestly() {
        // The straight line approaches at 45 degrees; a window of [100, 110] degrees cannot be
        // met by the initialiser's paths, which keep the straight line's end direction.
        let mut scenario = Scenario::paper();
        scenario.uav.approach_angle = [100f64.to_radians(), 110f64.to_radians()];
        let problem = TrajectoryProblem::new(scenario).unwrap();
        let params = InitialiserParams {
            attempts_per_position: 2,
            ..InitialiserParams::default()
        };
        let initial = initial_population(
            &problem,
            4,
            &params,
            &mut Xoshiro256PlusPlus::seed_from_u64(5),
        )
        .unwrap();
        assert_eq!(initial.positions.len(), 4);
        assert!(initial.fell_back());
        assert_eq!(initial.attempts, 8);
    }

    #[test]
    fn bad_params_are_errors() {
        let params = InitialiserParams {
            jitter_fraction: 0.5,
            ..InitialiserParams::default()
        };
        assert!(matches!(
            params.validate(),
            Err(TrajectoryError::InvalidField { field, .. }) if field == "jitter_fraction"
        ));
    }
}
