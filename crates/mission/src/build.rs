//! From a finished run (library types) to the plain [`PlanResult`] the writers draw from.
//! Each step is a public function, usable on its own.

use skyfront_geometry::LengthUnit;
use skyfront_moo::{Population, Progress};
use skyfront_trajectory::decision::{ChoiceOutcome, ChoiceRule};
use skyfront_trajectory::{Scenario, TrajectoryProblem};

use crate::error::{MissionError, Result};
pub use crate::result::distinct_chosen;
use crate::result::{
    AltitudeProfile, ConvergenceRecord, MapData, ParetoTrajectory, PlanResult, ProfileSample,
    RunSettings, ThreatFootprint, ThreatKind,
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
///
/// # Errors
/// A threat whose size distribution has no inverse at a belief degree.
pub fn map_data(problem: &TrajectoryProblem) -> Result<MapData> {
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
        zones: crate::airspace::zone_outlines(problem),
        ignored_zones: problem.ignored_zones(),
    })
}

/// Each threat's plan-view half-extent at the belief degrees of [`FOOTPRINT_BELIEF_DEGREES`]:
/// the size `Phi^-1(alpha)` (radius of a storm cylinder or radar sphere, half the side of a
/// cloud cube, where each threat's term equals K: docs/paper-readings.md), floored at 0.
///
/// # Errors
/// [`MissionError::Uncertain`] when a size distribution has no inverse at a belief degree.
pub fn threat_footprints(scenario: &Scenario) -> Result<Vec<ThreatFootprint>> {
    scenario
        .threats
        .iter()
        .map(|threat| {
            let kind = ThreatKind::from(threat.kind);
            // A cloud's footprint is half its side; a storm's or radar's its radius.
            let scale = if kind.is_square() { 0.5 } else { 1.0 };
            let extents = FOOTPRINT_BELIEF_DEGREES
                .iter()
                .map(|&alpha| {
                    let size = threat.size.as_dyn().inverse(alpha)?;
                    Ok((alpha, (size * scale).max(0.0)))
                })
                .collect::<Result<Vec<_>>>()?;
            let name = if threat.name.is_empty() {
                let noun = match kind {
                    ThreatKind::Storm => "thunderstorm",
                    ThreatKind::Cloud => "cloud",
                    ThreatKind::Radar => "radar",
                };
                format!("{noun} {}", threat.index + 1)
            } else {
                threat.name.to_string()
            };
            Ok(ThreatFootprint {
                name,
                kind,
                centre: point!(threat.centre),
                extents,
            })
        })
        .collect()
}

/// The front's trajectories: each member decoded and re-evaluated with the full model (so the
/// files carry all six E-sigma values whatever objectives the scenario minimises), infeasible
/// members refused, sorted lexicographically by their E-sigma vectors (E f1 first) so that
/// files are stable.
///
/// # Errors
/// The problem's evaluation errors; [`MissionError::InfeasibleMember`].
pub fn pareto_trajectories(
    problem: &TrajectoryProblem,
    front: &Population,
) -> Result<Vec<ParetoTrajectory>> {
    let mut trajectories = Vec::with_capacity(front.len());
    for member in 0..front.len() {
        let x = front.variables(member);
        let evaluation = problem.evaluate_decision(x)?;
        if !evaluation.feasible {
            return Err(MissionError::InfeasibleMember { member });
        }
        let waypoints = problem.path_of(x)?.iter().map(|p| point!(p)).collect();
        trajectories.push(ParetoTrajectory {
            waypoints,
            objectives: evaluation.moments.e_sigma(),
        });
    }
    trajectories.sort_by(|a, b| skyfront_moo::sorting::lexicographic(&a.objectives, &b.objectives));
    Ok(trajectories)
}

/// Applies every rule to the front, in order.
///
/// # Errors
/// The rules' errors ([`ChoiceRule::apply`]).
pub fn choices(rules: &[ChoiceRule], front: &[ParetoTrajectory]) -> Result<Vec<ChoiceOutcome>> {
    let objectives: Vec<[f64; 6]> = front.iter().map(|t| t.objectives).collect();
    rules
        .iter()
        .map(|rule| Ok(rule.apply(&objectives)?))
        .collect()
}

/// The altitude profile of a trajectory: samples along each segment with the terrain height
/// read by the scenario's lookup.
///
/// # Errors
/// The terrain's lookup errors (a waypoint off the grid).
pub fn altitude_profile(
    problem: &TrajectoryProblem,
    waypoints: &[[f64; 3]],
) -> Result<Vec<ProfileSample>> {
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

/// One profile per distinct chosen trajectory ([`distinct_chosen`]).
///
/// # Errors
/// As [`altitude_profile`].
pub fn profiles(
    problem: &TrajectoryProblem,
    front: &[ParetoTrajectory],
    choices: &[ChoiceOutcome],
) -> Result<Vec<AltitudeProfile>> {
    distinct_chosen(choices)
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

/// The no-go circles of a scenario ([`PlanResult::no_go`]): each thunderstorm with a belief
/// degree beta (its own, else `chance_constraints.belief`), radius `max(Phi^-1(beta), 0)`.
///
/// # Errors
/// [`MissionError::Uncertain`] when a radius has no inverse at beta.
pub fn no_go_circles(scenario: &Scenario) -> Result<Vec<(String, [f64; 2], f64)>> {
    let default = scenario.chance_constraints.belief;
    scenario
        .threats
        .iter()
        .filter(|t| t.kind == skyfront_geometry::ThreatKind::Cylinder)
        .filter_map(|t| t.belief.or(default).map(|beta| (t, beta)))
        .map(|(t, beta)| {
            let radius = t.size.as_dyn().inverse(beta)?.max(0.0);
            let name = if t.name.is_empty() {
                format!("thunderstorm {}", t.index + 1)
            } else {
                t.name.to_owned()
            };
            Ok((name, [t.centre.x, t.centre.y], radius))
        })
        .collect()
}

/// The convergence records: one per observer call (the initial population is generation 1),
/// with the hypervolume of each recorded front.
pub fn convergence(progress: &[Progress], hypervolumes: &[Option<f64>]) -> Vec<ConvergenceRecord> {
    progress
        .iter()
        .enumerate()
        .map(|(k, p)| ConvergenceRecord {
            generation: p.generation,
            evaluations: p.evaluations as u64,
            front_size: p.front_len,
            hypervolume: hypervolumes.get(k).copied().flatten(),
        })
        .collect()
}

/// Everything assembled into a [`PlanResult`] (threads and optimisation time left at 1 and
/// zero for the caller to fill). The scenario is recorded without its `[plan]` table, which the
/// result holds as [`PlanResult::choice_rules`] and [`PlanResult::geographic_origin`].
///
/// # Errors
/// The errors of [`choices`], [`profiles`] and [`map_data`].
pub fn result(
    problem: &TrajectoryProblem,
    settings: RunSettings,
    front: Vec<ParetoTrajectory>,
    rules: Vec<ChoiceRule>,
    convergence: Vec<ConvergenceRecord>,
) -> Result<PlanResult> {
    let scenario = problem.scenario();
    let choices = choices(&rules, &front)?;
    let profiles = profiles(problem, &front, &choices)?;
    let mut recorded = scenario.clone();
    recorded.plan = Default::default();
    let mission = scenario.mission.settings(&scenario.uav, scenario.unit);
    let no_go = no_go_circles(scenario)?;
    let placed = problem.georeference().is_some() || scenario.plan.geographic_origin.is_some();
    let flights = if placed {
        crate::flight::refuse_zones(
            crate::flight::refuse_no_go(
                crate::flight::chosen_flights(
                    &crate::flight::FlightContext::of(problem, &mission),
                    &front,
                    &distinct_chosen(&choices),
                )?,
                &no_go,
            ),
            problem.airspace(),
            problem.zone_names(),
        )
    } else {
        Vec::new()
    };
    Ok(PlanResult {
        version: env!("CARGO_PKG_VERSION").to_string(),
        scenario_name: if scenario.name.is_empty() {
            "scenario".to_string()
        } else {
            scenario.name.clone()
        },
        scenario: serde_json::to_value(&recorded)?,
        settings,
        map: map_data(problem)?,
        front,
        choice_rules: rules,
        choices,
        profiles,
        convergence,
        geographic_origin: scenario.plan.geographic_origin,
        georeference: problem.georeference().cloned(),
        space: [scenario.space.x, scenario.space.y],
        mission,
        no_go,
        flights,
        verification: None,
        inputs: crate::output::scenario_inputs(scenario),
        threads: 1,
        optimisation_time: std::time::Duration::ZERO,
    })
}

/// `count` indices spread evenly over `0..len` (all of them when `len <= count`), first and
/// last included.
pub fn spread_indices(len: usize, count: usize) -> Vec<usize> {
    if len <= count {
        return (0..len).collect();
    }
    if count <= 1 {
        return vec![0];
    }
    (0..count)
        .map(|k| (k * (len - 1) + (count - 1) / 2) / (count - 1))
        .collect()
}

/// Reference point of the history's hypervolume, in objectives normalised to the final front.
pub const HYPERVOLUME_REFERENCE: f64 = 1.1;

/// The objectives of the feasible front recorded after one generation, for the hypervolume
/// history (the plan keeps only the generations whose hypervolume it computes).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RecordedFront {
    /// Position in the history: 0 for the initial population (generation 1), `k` for
    /// generation `k + 1`.
    pub index: usize,
    /// One objective vector per member of the front, in the front's order.
    pub objectives: Vec<Vec<f64>>,
}

impl RecordedFront {
    /// The objectives of `front`, recorded at `index`.
    pub fn of(index: usize, front: &Population) -> Self {
        Self {
            index,
            objectives: (0..front.len())
                .map(|i| front.objectives(i).to_vec())
                .collect(),
        }
    }
}

/// The hypervolume of each recorded front, in the problem's objectives normalised by the
/// final front's ideal and nadir points, against [`HYPERVOLUME_REFERENCE`] in every objective,
/// as a fraction of the reference box `[0, 1.1]^m` so that every value lies in `[0, 1]`
/// (docs/plan.md). `None` for an empty front and for fronts skipped to keep within
/// `max_computed` exact computations (evenly spaced, the first and last always computed).
///
/// # Errors
/// The hypervolume's errors (objectives of another dimension than the final front's).
pub fn hypervolume_history(
    fronts: &[Population],
    final_front: &Population,
    max_computed: usize,
) -> Result<Vec<Option<f64>>> {
    let recorded: Vec<RecordedFront> = spread_indices(fronts.len(), max_computed.max(2))
        .into_iter()
        .map(|k| RecordedFront::of(k, &fronts[k]))
        .collect();
    recorded_hypervolumes(&recorded, fronts.len(), final_front)
}

/// [`hypervolume_history`] of the fronts recorded at some positions of a history of `len`
/// generations: `None` at the positions not recorded (and for empty fronts), each recorded
/// front normalised by `final_front` as there. A front recorded twice at one position counts
/// once (the last), positions beyond `len` are ignored.
///
/// # Errors
/// As [`hypervolume_history`].
pub fn recorded_hypervolumes(
    recorded: &[RecordedFront],
    len: usize,
    final_front: &Population,
) -> Result<Vec<Option<f64>>> {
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
    let mut at: Vec<Option<&RecordedFront>> = vec![None; len];
    for front in recorded {
        if let Some(slot) = at.get_mut(front.index) {
            *slot = Some(front);
        }
    }
    // A front equal, bit for bit, to the last recorded one before it has its value: computed
    // once (late in a run the reserve often stands still between records).
    let source = copies_of_previous(&at);
    // The fronts to compute, in the order of the run: each normalised by the final front.
    let normalise = |front: &RecordedFront| -> Vec<Vec<f64>> {
        front
            .objectives
            .iter()
            .map(|row| {
                // A row of another dimension keeps its length, for the hypervolume's
                // dimension error.
                row.iter()
                    .enumerate()
                    .map(|(k, v)| match (ideal.get(k), scale.get(k)) {
                        (Some(lo), Some(s)) => (v - lo) / s,
                        _ => *v,
                    })
                    .collect()
            })
            .collect()
    };
    let mut positions = Vec::new();
    let mut points = Vec::new();
    for (k, (front, source)) in at.iter().zip(&source).enumerate() {
        let Some(front) = front.filter(|_| source.is_none()) else {
            continue;
        };
        if front.objectives.is_empty() || final_front.is_empty() {
            continue;
        }
        positions.push(k);
        points.push(normalise(front));
    }
    // Consecutive fronts share most of their points: each value from the one before, exactly
    // up to rounding, with the changes computed in parallel (the same values at any thread
    // count; `hypervolume_sequence`).
    let values = skyfront_moo::indicators::hypervolume_sequence(&points, &reference)?;
    let mut computed: Vec<Option<f64>> = vec![None; len];
    for (k, value) in positions.into_iter().zip(values) {
        computed[k] = Some(value / box_volume);
    }
    Ok(computed
        .iter()
        .zip(&source)
        .map(|(value, source)| source.map_or(*value, |k| computed[k]))
        .collect())
}

/// For each recorded front, the position of the first of a run of equal fronts it ends
/// (`None` for a front unlike the last recorded one before it, and where nothing is
/// recorded): equal means the same rows, values equal bit for bit.
fn copies_of_previous(at: &[Option<&RecordedFront>]) -> Vec<Option<usize>> {
    let bits = |front: &RecordedFront| -> Vec<Vec<u64>> {
        front
            .objectives
            .iter()
            .map(|row| row.iter().map(|v| v.to_bits()).collect())
            .collect()
    };
    let mut source = vec![None; at.len()];
    let mut last: Option<(usize, Vec<Vec<u64>>)> = None;
    for (k, front) in at.iter().enumerate() {
        let Some(front) = front else { continue };
        let values = bits(front);
        match &last {
            Some((first, previous)) if *previous == values => source[k] = Some(*first),
            _ => last = Some((k, values)),
        }
    }
    source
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
        // An earlier front with only (2, 2) normalises to (1, 1): 0.1 * 0.1 = 0.01.
        let first = population(&[[2.0, 2.0]]);
        let empty = population(&[]);
        let history = hypervolume_history(&[empty, first, last.clone()], &last, 10).unwrap();
        assert_eq!(history[0], None);
        // 0.01 and 0.21 of the box [0, 1.1]^2, whose area is 1.21.
        assert!((history[1].unwrap() - 0.01 / 1.21).abs() < 1e-12);
        assert!((history[2].unwrap() - 0.21 / 1.21).abs() < 1e-12);
    }

    /// Runs of equal fronts (and a front equal to one before an unequal one) get, bit for
    /// bit, the values each front gets alone; the runs are found as stated.
    #[test]
    fn equal_recorded_fronts_get_the_values_computed_alone() {
        let last = population(&[[0.0, 2.0], [1.0, 0.5], [2.0, 0.0]]);
        let a = population(&[[2.0, 2.0], [0.3, 1.7]]);
        let b = population(&[[1.5, 1.0]]);
        let history = [
            a.clone(),
            a.clone(),
            b.clone(),
            a.clone(),
            a,
            b,
            last.clone(),
        ];
        let recorded: Vec<RecordedFront> = history
            .iter()
            .enumerate()
            .map(|(k, f)| RecordedFront::of(k, f))
            .collect();
        let values = recorded_hypervolumes(&recorded, history.len(), &last).unwrap();
        for (k, front) in history.iter().enumerate() {
            let alone = recorded_hypervolumes(&[RecordedFront::of(0, front)], 1, &last).unwrap()[0];
            assert_eq!(
                values[k].map(f64::to_bits),
                alone.map(f64::to_bits),
                "front {k}"
            );
        }
        let at: Vec<Option<&RecordedFront>> = recorded.iter().map(Some).collect();
        assert_eq!(
            copies_of_previous(&at),
            vec![None, Some(0), None, None, Some(3), None, None]
        );
    }

    #[test]
    fn spread_indices_cover_the_ends_evenly() {
        assert_eq!(spread_indices(3, 10), vec![0, 1, 2]);
        assert_eq!(
            spread_indices(19, 10),
            vec![0, 2, 4, 6, 8, 10, 12, 14, 16, 18]
        );
        let picked = spread_indices(500, 10);
        assert_eq!((picked[0], picked[9]), (0, 499));
        assert!(picked.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(spread_indices(0, 10), Vec::<usize>::new());
    }

    #[test]
    fn the_paper_threats_get_three_growing_extents_each() {
        let footprints = threat_footprints(&Scenario::paper()).unwrap();
        let names: Vec<&str> = footprints.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names[0], "thunderstorm I");
        assert_eq!(names[5], "radar II");
        assert_eq!(footprints[2].kind, ThreatKind::Cloud);
        // Cloud I's side is linear L(6.86, 9.48): at belief 0.5 the side is 8.17, half 4.085.
        assert!((footprints[2].extents[1].1 - 4.085).abs() < 1e-12);
        for f in &footprints {
            assert!(f.extents.windows(2).all(|w| w[1].1 >= w[0].1));
        }
    }

    #[test]
    fn the_history_computes_at_most_the_asked_number_plus_ends() {
        let last = population(&[[0.0, 2.0], [2.0, 0.0]]);
        let fronts = vec![last.clone(); 50];
        let history = hypervolume_history(&fronts, &last, 5).unwrap();
        assert_eq!(history.iter().filter(|h| h.is_some()).count(), 5);
        assert!(history[0].is_some() && history[49].is_some());
    }
}
