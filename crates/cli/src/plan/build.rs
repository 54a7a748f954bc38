//! From a finished run (library types) to the plain [`PlanReport`] the writers draw from.

use anyhow::Context;
use skyfront_geometry::LengthUnit;
use skyfront_moo::{Population, Progress};
use skyfront_trajectory::{Scenario, TrajectoryProblem};
use skyfront_uncertain::UncertaintyDistribution;

use super::choice::ChoiceRule;
use super::report::{
    AltitudeProfile, ChoiceOutcome, ConvergenceRecord, GeographicOrigin, MapData, ParetoTrajectory,
    PlanReport, ProfileSample, RunSettings, ThreatFootprint, ThreatKind,
};

/// `[x, y, h]` of a nalgebra point (without naming nalgebra's types).
macro_rules! point {
    ($p:expr) => {{
        let p = &$p;
        [p.x, p.y, p.z]
    }};
}

/// Belief degrees at which each threat's uncertain size is drawn on the map.
pub const FOOTPRINT_BELIEF_DEGREES: [f64; 3] = [0.1, 0.5, 0.9];

/// Samples per segment of an altitude profile (the terrain is read at each).
const PROFILE_SAMPLES_PER_SEGMENT: usize = 24;

/// The scenario's unit as written on axes, and metres per unit.
pub fn unit_of(unit: LengthUnit) -> (String, f64) {
    let label = match unit {
        LengthUnit::Metre => "m",
        LengthUnit::Foot => "ft",
        _ => "km",
    };
    (label.to_string(), unit.metres())
}

/// The terrain under the planning space, threats, start and target.
pub fn map_data(problem: &TrajectoryProblem) -> anyhow::Result<MapData> {
    let scenario = problem.scenario();
    let grid = problem.terrain();
    let spec = grid.spec();
    // Crop the grid to the cells that meet the planning space, so the map shows the space.
    let cells = |low: f64, high: f64, origin: f64, size: f64, count: usize| {
        let first =
            (((low - origin) / size).floor().max(0.0) as usize).min(count.saturating_sub(1));
        let last = (((high - origin) / size).ceil().max(0.0) as usize).clamp(first + 1, count);
        (first, last)
    };
    let (c0, c1) = cells(
        scenario.space.x[0],
        scenario.space.x[1],
        spec.origin.x,
        spec.cell_size_x,
        grid.columns(),
    );
    let (r0, r1) = cells(
        scenario.space.y[0],
        scenario.space.y[1],
        spec.origin.y,
        spec.cell_size_y,
        grid.rows(),
    );
    let heights = (r0..r1)
        .map(|row| {
            (c0..c1)
                .map(|column| grid.cell_height(column, row).unwrap_or(0.0))
                .collect()
        })
        .collect();
    let x_range = (
        spec.origin.x + c0 as f64 * spec.cell_size_x,
        spec.origin.x + c1 as f64 * spec.cell_size_x,
    );
    let y_range = (
        spec.origin.y + r0 as f64 * spec.cell_size_y,
        spec.origin.y + r1 as f64 * spec.cell_size_y,
    );
    let (unit_label, metres_per_unit) = unit_of(scenario.unit);
    Ok(MapData {
        heights,
        x_range,
        y_range,
        threats: threat_footprints(scenario)?,
        start: point!(scenario.start),
        target: point!(scenario.target),
        minimum_clearance: scenario.uav.min_altitude,
        unit_label,
        metres_per_unit,
    })
}

/// Each threat's plan-view half-extent at the belief degrees of [`FOOTPRINT_BELIEF_DEGREES`]:
/// the size `Phi^-1(alpha)` (radius of a storm cylinder or radar sphere, half the side of a
/// cloud cube, where each threat's term equals K: PAPER-NOTES), floored at 0.
pub fn threat_footprints(scenario: &Scenario) -> anyhow::Result<Vec<ThreatFootprint>> {
    let extents = |distribution: &dyn UncertaintyDistribution, scale: f64, name: &str| {
        FOOTPRINT_BELIEF_DEGREES
            .iter()
            .map(|&alpha| {
                let size = distribution
                    .inverse(alpha)
                    .with_context(|| format!("size of threat {name:?} at belief degree {alpha}"))?;
                Ok((alpha, (size * scale).max(0.0)))
            })
            .collect::<anyhow::Result<Vec<_>>>()
    };
    let threats = &scenario.threats;
    let mut footprints = Vec::with_capacity(threats.len());
    for (k, storm) in threats.thunderstorms.iter().enumerate() {
        let name = display_name(&storm.name, "thunderstorm", k);
        footprints.push(ThreatFootprint {
            extents: extents(storm.radius.as_dyn(), 1.0, &name)?,
            name,
            kind: ThreatKind::Storm,
            centre: [storm.centre.x, storm.centre.y, 0.0],
        });
    }
    for (k, cloud) in threats.clouds.iter().enumerate() {
        let name = display_name(&cloud.name, "cloud", k);
        footprints.push(ThreatFootprint {
            extents: extents(cloud.side.as_dyn(), 0.5, &name)?,
            name,
            kind: ThreatKind::Cloud,
            centre: point!(cloud.centre),
        });
    }
    for (k, radar) in threats.radars.iter().enumerate() {
        let name = display_name(&radar.name, "radar", k);
        footprints.push(ThreatFootprint {
            extents: extents(radar.radius.as_dyn(), 1.0, &name)?,
            name,
            kind: ThreatKind::Radar,
            centre: point!(radar.centre),
        });
    }
    Ok(footprints)
}

fn display_name(name: &str, kind: &str, index: usize) -> String {
    if name.is_empty() {
        format!("{kind} {}", index + 1)
    } else {
        name.to_string()
    }
}

/// The front's trajectories: each member decoded and re-evaluated with the full model (so the
/// files carry all six E-sigma values whatever objectives the scenario minimises), infeasible
/// members refused, sorted by their E-sigma vectors (E f1 first) so that files are stable.
pub fn pareto_trajectories(
    problem: &TrajectoryProblem,
    front: &Population,
) -> anyhow::Result<Vec<ParetoTrajectory>> {
    let mut trajectories = Vec::with_capacity(front.len());
    for member in 0..front.len() {
        let x = front.variables(member);
        let evaluation = problem
            .evaluate_decision(x)
            .with_context(|| format!("re-evaluating Pareto member {member}"))?;
        if !evaluation.feasible {
            anyhow::bail!("internal error: Pareto member {member} is infeasible when re-evaluated");
        }
        let waypoints = problem
            .path_of(x)
            .with_context(|| format!("decoding Pareto member {member}"))?
            .iter()
            .map(|p| point!(p))
            .collect();
        trajectories.push(ParetoTrajectory {
            waypoints,
            objectives: evaluation.moments.e_sigma(),
        });
    }
    trajectories.sort_by(|a, b| {
        a.objectives
            .iter()
            .zip(&b.objectives)
            .map(|(p, q)| p.total_cmp(q))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    Ok(trajectories)
}

/// Applies every rule to the front.
pub fn choices(
    rules: &[ChoiceRule],
    front: &[ParetoTrajectory],
) -> anyhow::Result<Vec<ChoiceOutcome>> {
    let objectives: Vec<[f64; 6]> = front.iter().map(|t| t.objectives).collect();
    rules
        .iter()
        .map(|rule| {
            rule.apply(&objectives)
                .with_context(|| format!("choice {}", rule.label()))
        })
        .collect()
}

/// The altitude profile of a trajectory: samples along each segment with the terrain height
/// read by the scenario's lookup.
pub fn altitude_profile(
    problem: &TrajectoryProblem,
    waypoints: &[[f64; 3]],
) -> anyhow::Result<Vec<ProfileSample>> {
    let terrain = problem.terrain();
    let lookup = problem.lookup();
    let mut samples = Vec::with_capacity(waypoints.len() * PROFILE_SAMPLES_PER_SEGMENT + 1);
    let mut distance = 0.0;
    for (segment, pair) in waypoints.windows(2).enumerate() {
        let ([x0, y0, h0], [x1, y1, h1]) = (pair[0], pair[1]);
        let length = (x1 - x0).hypot(y1 - y0);
        let last = segment + 2 == waypoints.len();
        let steps = PROFILE_SAMPLES_PER_SEGMENT + usize::from(last);
        for step in 0..steps {
            let s = step as f64 / PROFILE_SAMPLES_PER_SEGMENT as f64;
            let (x, y) = (x0 + s * (x1 - x0), y0 + s * (y1 - y0));
            samples.push(ProfileSample {
                distance: distance + s * length,
                altitude: h0 + s * (h1 - h0),
                terrain: terrain.height_at(x, y, lookup)?,
            });
        }
        distance += length;
    }
    Ok(samples)
}

/// One profile per distinct chosen trajectory.
pub fn profiles(
    problem: &TrajectoryProblem,
    front: &[ParetoTrajectory],
    choices: &[ChoiceOutcome],
) -> anyhow::Result<Vec<AltitudeProfile>> {
    let mut distinct: Vec<(usize, String)> = Vec::new();
    for choice in choices {
        let Some(index) = choice.index else { continue };
        match distinct.iter_mut().find(|(i, _)| *i == index) {
            Some((_, label)) => {
                label.push_str(", ");
                label.push_str(&choice.label);
            }
            None => distinct.push((index, choice.label.clone())),
        }
    }
    distinct
        .into_iter()
        .filter_map(|(index, label)| front.get(index).map(|t| (index, label, t)))
        .map(|(index, label, trajectory)| {
            Ok(AltitudeProfile {
                label,
                index,
                samples: altitude_profile(problem, &trajectory.waypoints)?,
            })
        })
        .collect()
}

/// The convergence records: one per observer call (the initial swarm is iteration 0), with
/// the hypervolume of each recorded archive.
pub fn convergence(progress: &[Progress], hypervolumes: &[Option<f64>]) -> Vec<ConvergenceRecord> {
    progress
        .iter()
        .enumerate()
        .map(|(k, p)| ConvergenceRecord {
            iteration: p.generation.saturating_sub(1),
            evaluations: p.evaluations as u64,
            archive_size: p.archive_len,
            hypervolume: hypervolumes.get(k).copied().flatten(),
        })
        .collect()
}

/// Everything assembled.
#[allow(clippy::too_many_arguments)]
pub fn report(
    problem: &TrajectoryProblem,
    settings: RunSettings,
    front: Vec<ParetoTrajectory>,
    rules: &[ChoiceRule],
    convergence: Vec<ConvergenceRecord>,
    geographic_origin: Option<GeographicOrigin>,
) -> anyhow::Result<PlanReport> {
    let scenario = problem.scenario();
    let choices = choices(rules, &front)?;
    let profiles = profiles(problem, &front, &choices)?;
    Ok(PlanReport {
        version: env!("CARGO_PKG_VERSION").to_string(),
        scenario_name: if scenario.name.is_empty() {
            "scenario".to_string()
        } else {
            scenario.name.clone()
        },
        scenario: serde_json::to_value(scenario).context("serialising the scenario")?,
        settings,
        map: map_data(problem)?,
        front,
        choices,
        profiles,
        convergence,
        geographic_origin,
    })
}

/// Reference point of the history's hypervolume, in objectives normalised to the final front.
pub const HYPERVOLUME_REFERENCE: f64 = 1.1;

/// The hypervolume of each recorded archive, in the problem's objectives normalised by the
/// final front's ideal and nadir points, against [`HYPERVOLUME_REFERENCE`] in every objective,
/// as a fraction of the reference box `[0, 1.1]^m` so that every value lies in `[0, 1]`
/// (docs/plan.md). `None` for an empty archive and for archives skipped to keep within
/// `max_computed` exact computations (evenly spaced, the first and last always computed).
pub fn hypervolume_history(
    archives: &[Population],
    final_front: &Population,
    max_computed: usize,
) -> anyhow::Result<Vec<Option<f64>>> {
    let m = final_front.num_objectives();
    let mut ideal = vec![f64::INFINITY; m];
    let mut nadir = vec![f64::NEG_INFINITY; m];
    for i in 0..final_front.len() {
        for (k, &v) in final_front.objectives(i).iter().enumerate() {
            ideal[k] = ideal[k].min(v);
            nadir[k] = nadir[k].max(v);
        }
    }
    let scale: Vec<f64> = ideal
        .iter()
        .zip(&nadir)
        .map(|(lo, hi)| if hi > lo { hi - lo } else { 1.0 })
        .collect();
    let reference = vec![HYPERVOLUME_REFERENCE; m];
    let box_volume = HYPERVOLUME_REFERENCE.powi(i32::try_from(m).unwrap_or(i32::MAX));
    let mut computed = vec![false; archives.len()];
    for k in super::summary::spread_indices(archives.len(), max_computed.max(2)) {
        computed[k] = true;
    }
    // Each archive's hypervolume is independent and pure: computed in parallel, collected in
    // order, so the values do not depend on the thread count.
    use rayon::prelude::*;
    archives
        .par_iter()
        .zip(computed)
        .map(|(archive, compute)| {
            if !compute || archive.is_empty() || final_front.is_empty() {
                return Ok(None);
            }
            let points: Vec<Vec<f64>> = (0..archive.len())
                .map(|i| {
                    archive
                        .objectives(i)
                        .iter()
                        .enumerate()
                        .map(|(k, v)| (v - ideal[k]) / scale[k])
                        .collect()
                })
                .collect();
            Ok(Some(
                skyfront_moo::indicators::hypervolume(&points, &reference)
                    .context("hypervolume of the archive")?
                    / box_volume,
            ))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn population(points: &[[f64; 2]]) -> Population {
        let mut population = Population::new(1, 2, 0);
        for p in points {
            population.push(&[0.0], p, &[], 0.0).unwrap();
        }
        population
    }

    #[test]
    fn the_history_hypervolume_is_normalised_by_the_final_front() {
        // Final front (0, 2), (2, 0): ideal (0, 0), nadir (2, 2), so the points normalise to
        // (0, 1), (1, 0) and the reference is (1.1, 1.1): 1.1 * 0.1 * 2 - 0.1 * 0.1 = 0.21.
        let last = population(&[[0.0, 2.0], [2.0, 0.0]]);
        // An earlier archive with only (2, 2) normalises to (1, 1): 0.1 * 0.1 = 0.01.
        let first = population(&[[2.0, 2.0]]);
        let empty = population(&[]);
        let history = hypervolume_history(&[empty, first, last.clone()], &last, 10).unwrap();
        assert_eq!(history[0], None);
        // 0.01 and 0.21 of the box [0, 1.1]^2, whose area is 1.21.
        assert!((history[1].unwrap() - 0.01 / 1.21).abs() < 1e-12);
        assert!((history[2].unwrap() - 0.21 / 1.21).abs() < 1e-12);
    }

    #[test]
    fn the_history_computes_at_most_the_asked_number_plus_ends() {
        let last = population(&[[0.0, 2.0], [2.0, 0.0]]);
        let archives = vec![last.clone(); 50];
        let history = hypervolume_history(&archives, &last, 5).unwrap();
        assert_eq!(history.iter().filter(|h| h.is_some()).count(), 5);
        assert!(history[0].is_some() && history[49].is_some());
    }
}
