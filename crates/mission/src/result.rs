//! [`PlanResult`]: everything a plan produced, the plain data every writer and picture works
//! from.
//!
//! These structs hold numbers (few library types), so that the writers and the pictures can be
//! tested on hand-made data; [`crate::plan`] fills them from a finished run.

use std::time::Duration;

use serde::Serialize;
use skyfront_moo::{AlgorithmKind, Termination};
pub use skyfront_trajectory::GeographicOrigin;
pub use skyfront_trajectory::decision::ChoiceOutcome;
use skyfront_trajectory::decision::ChoiceRule;
use skyfront_trajectory::flight::MissionSettings;
use skyfront_trajectory::{Georeference, Objective};

use skyfront_trajectory::flight::Flight;

/// The six objectives of the E-sigma model, in the order of the paper's Table 4 and of the
/// weights of its Figure 7.
pub const OBJECTIVE_NAMES: [&str; 6] = ["E f1", "sigma f1", "E f2", "sigma f2", "E f3", "sigma f3"];

/// The keys of [`OBJECTIVE_NAMES`] in every file ([`Objective::key`]: `E_f1`, `sigma_f1`, ...,
/// the one spelling of CSV headers, JSON and GeoJSON properties and decision rules).
pub fn objective_keys() -> [&'static str; 6] {
    Objective::E_SIGMA.map(Objective::key)
}

/// Everything one plan produced.
#[derive(Debug, Clone)]
pub struct PlanResult {
    /// Version of the skyfront tool that made the run.
    pub version: String,
    /// Name of the scenario.
    pub scenario_name: String,
    /// The scenario exactly as solved, serialised (so that `front.json` reproduces the run).
    pub scenario: serde_json::Value,
    /// The settings of the run.
    pub settings: RunSettings,
    /// Terrain, threats, start and target.
    pub map: MapData,
    /// The feasible Pareto trajectories, in the order of the files.
    pub front: Vec<ParetoTrajectory>,
    /// The decision rules applied, in order.
    pub choice_rules: Vec<ChoiceRule>,
    /// The decision makers' choices (Figures 7 and 8 by default), one per rule.
    pub choices: Vec<ChoiceOutcome>,
    /// Altitude profiles of the chosen trajectories, one per distinct chosen trajectory.
    pub profiles: Vec<AltitudeProfile>,
    /// One record per generation of the optimiser.
    pub convergence: Vec<ConvergenceRecord>,
    /// Where the planar coordinates sit on the Earth, when the scenario says.
    pub geographic_origin: Option<GeographicOrigin>,
    /// How the planning frame maps to WGS84 and to the scenario's own coordinates, for a
    /// scenario with a `crs` (then every point of this result is in the planning frame).
    pub georeference: Option<Georeference>,
    /// The planning space's horizontal extent `[[x_min, x_max], [y_min, y_max]]` (planning
    /// frame, scenario unit): the inclusion geofence of the missions.
    pub space: [[f64; 2]; 2],
    /// The scenario's `[mission]` table with its defaults filled in.
    pub mission: MissionSettings,
    /// The no-go circles: each thunderstorm with a chance-constraint belief degree beta, at
    /// radius `Phi^-1(beta)` (the route must stay outside it; a storm is a vertical cylinder,
    /// so the circle holds at every altitude). Name, centre `[x, y]`, radius (planning frame,
    /// scenario unit). Written as exclusion circles of the missions' geofence.
    pub no_go: Vec<(String, [f64; 2], f64)>,
    /// The flight of each distinct chosen trajectory, for a scenario placed on the Earth
    /// (empty otherwise: no mission is written).
    pub flights: Vec<ChosenFlight>,
    /// The independent terrain check of every trajectory of the front ([`crate::verify`]);
    /// `None` for a result not made by a plan (then no mission file is written).
    pub verification: Option<TerrainVerification>,
    /// The files the scenario read, resolved, each with what it is (its DEM, both places of
    /// the DEM's `.prj` sidecar, its zone file; [`crate::output::scenario_inputs`]):
    /// [`crate::write_output_dir`] never replaces a folder that holds one. Written to no file.
    pub inputs: Vec<(std::path::PathBuf, &'static str)>,
    /// Worker threads of the run (results do not depend on it; written to no file).
    pub threads: usize,
    /// Wall time of the optimisation, initial population included (written to no file).
    pub optimisation_time: Duration,
}

/// A rounding allowance, metres: a margin at most this far below `min_altitude` still passes
/// ([`crate::verify`]). The optimiser's exact check and the verifier's samples compute the same
/// altitudes by different roundings (a few ulps of kilometres, below 1e-9 m); a micrometre is
/// far above that and far below anything that matters to a vehicle.
pub const MARGIN_TOLERANCE_M: f64 = 1e-6;

/// The terrain check of a plan's trajectories ([`crate::verify::verify_front`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TerrainVerification {
    /// The altitude check the optimiser used: `"exact"` or `"sampled"`.
    pub altitude_check: String,
    /// The clearance a mission must keep above the terrain, metres (the scenario's
    /// `min_altitude`).
    pub required_m: f64,
    /// The sampling step along each segment's ground track, metres (a quarter of a DEM cell).
    pub step_m: f64,
    /// What was checked, e.g. "the dem dem.tif in EPSG:4326 (403 x 344 cells)".
    pub reference: String,
    /// Each trajectory's smallest height above the terrain, metres, in the order of the front.
    pub margins_m: Vec<f64>,
}

impl TerrainVerification {
    /// The margin of trajectory `index`, metres (`None` out of range).
    #[must_use]
    pub fn margin(&self, index: usize) -> Option<f64> {
        self.margins_m.get(index).copied()
    }

    /// Whether trajectory `index` keeps the required clearance everywhere (within
    /// [`MARGIN_TOLERANCE_M`]).
    #[must_use]
    pub fn passes(&self, index: usize) -> bool {
        self.margin(index)
            .is_some_and(|m| m >= self.required_m - MARGIN_TOLERANCE_M)
    }
}

/// The settings that, with the scenario, reproduce a run (the thread count is left out on
/// purpose: results do not depend on it). Written as `front.json`'s `settings`.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct RunSettings {
    /// The optimiser (written as `bb-cmopso`, `nsga2`).
    pub algorithm: AlgorithmKind,
    /// Population (swarm) size M.
    pub population: usize,
    /// Generations the run completed, the initial population being generation 1.
    pub generations: usize,
    /// The stopping rule (skyfront-moo's [`Termination`], e.g. `{"generations": 501}`).
    pub stop: Termination,
    /// Seed of the random number generator.
    pub seed: u64,
    /// BB-CMOPSO's reserve capacities (`{"feasible": .., "infeasible": ..}`); not written for
    /// NSGA-II, which has none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reserve: Option<ReserveCapacity>,
    /// Objective evaluations the run used.
    pub evaluations: u64,
    /// The optimiser's parameters when they are not the plan's for this population
    /// ([`crate::Algorithm::bb_cmopso`], [`crate::Algorithm::nsga2`]); not written otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parameters: Option<serde_json::Value>,
}

/// The capacities of BB-CMOPSO's feasible and infeasible reserve sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct ReserveCapacity {
    /// Capacity of the feasible reserve set (the paper's M_a).
    pub feasible: usize,
    /// Capacity of the infeasible reserve set.
    pub infeasible: usize,
}

/// The map: terrain heights on a regular grid, threats, start and target (scenario unit).
#[derive(Debug, Clone)]
pub struct MapData {
    /// `heights[row][column]`: row 0 is the southern (smallest y) row, column 0 the western.
    /// Cell `(row, column)` covers `x_range.0 + column * dx ..` and `y_range.0 + row * dy ..`.
    pub heights: Vec<Vec<f64>>,
    /// Western and eastern edge of the grid (scenario unit).
    pub x_range: (f64, f64),
    /// Southern and northern edge of the grid (scenario unit).
    pub y_range: (f64, f64),
    /// The threats with their uncertain extents.
    pub threats: Vec<ThreatFootprint>,
    /// Start point (x, y, h) in the scenario's unit.
    pub start: [f64; 3],
    /// Target point (x, y, h) in the scenario's unit.
    pub target: [f64; 3],
    /// Minimum clearance h_min above the terrain (scenario unit).
    pub minimum_clearance: f64,
    /// The scenario's length unit as written on axes ("km", "m", "ft").
    pub unit_label: String,
    /// Metres in one length unit (1000 for km).
    pub metres_per_unit: f64,
    /// The no-fly zones inside the planning space (`[airspace]`), in the planning frame.
    pub zones: Vec<crate::airspace::ZoneOutline>,
    /// The scenario's zones wholly outside the planning space (left out of the problem).
    pub ignored_zones: usize,
}

/// What kind of threat a footprint belongs to (sets its colour and its shape in plan view;
/// written `storm`, `cloud`, `radar`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ThreatKind {
    /// Thunderstorm or hail: a vertical cylinder, a disc in plan view.
    Storm,
    /// Fog or cloud: a cube, a square in plan view.
    Cloud,
    /// Radar: a sphere, a disc (its largest cross-section) in plan view.
    Radar,
}

impl From<skyfront_geometry::ThreatKind> for ThreatKind {
    fn from(kind: skyfront_geometry::ThreatKind) -> Self {
        match kind {
            skyfront_geometry::ThreatKind::Cylinder => ThreatKind::Storm,
            skyfront_geometry::ThreatKind::Cube => ThreatKind::Cloud,
            skyfront_geometry::ThreatKind::PointSource => ThreatKind::Radar,
        }
    }
}

impl ThreatKind {
    /// Whether the plan-view footprint is a square (else a disc).
    pub fn is_square(self) -> bool {
        matches!(self, ThreatKind::Cloud)
    }

    /// A short human name.
    pub fn label(self) -> &'static str {
        match self {
            ThreatKind::Storm => "thunderstorm / hail",
            ThreatKind::Cloud => "fog / cloud",
            ThreatKind::Radar => "radar",
        }
    }
}

/// A threat with its horizontal extent at several belief degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct ThreatFootprint {
    /// Name, e.g. "radar I".
    pub name: String,
    /// Kind of threat.
    pub kind: ThreatKind,
    /// Centre (x, y, h) in the scenario's unit.
    pub centre: [f64; 3],
    /// `(belief degree alpha, half-extent in the scenario's unit)`: the radius of a disc or half the side of a
    /// square at which the threat's uncertain size is `Phi^-1(alpha)`.
    pub extents: Vec<(f64, f64)>,
}

/// One feasible Pareto trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct ParetoTrajectory {
    /// Start, the N intermediate nodes and the target, (x, y, h) in the scenario's unit.
    pub waypoints: Vec<[f64; 3]>,
    /// The six objectives in the order of [`OBJECTIVE_NAMES`].
    pub objectives: [f64; 6],
}

/// The altitude profile of one chosen trajectory over the terrain under it.
#[derive(Debug, Clone, PartialEq)]
pub struct AltitudeProfile {
    /// Labels of the choices that picked this trajectory, e.g. "7a, 8b".
    pub label: String,
    /// Index into the front.
    pub index: usize,
    /// Samples along the horizontal path, in order.
    pub samples: Vec<ProfileSample>,
}

/// One sample of an altitude profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileSample {
    /// Horizontal distance flown from the start (scenario unit).
    pub distance: f64,
    /// Altitude of the trajectory (scenario unit).
    pub altitude: f64,
    /// Terrain height under the trajectory (scenario unit).
    pub terrain: f64,
}

/// The state of the run after one generation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ConvergenceRecord {
    /// Generation number (1 for the initial population).
    pub generation: usize,
    /// Objective evaluations so far.
    pub evaluations: u64,
    /// Size of the front (the feasible non-dominated set found so far).
    pub front_size: usize,
    /// Hypervolume of the front (normalised objectives, see docs/plan.md); `None` while it is
    /// empty, and at the generations whose hypervolume is not computed.
    pub hypervolume: Option<f64>,
}

impl PlanResult {
    /// For each trajectory of the front, the labels of the choices that picked it.
    pub fn chosen_labels(&self) -> Vec<Vec<&str>> {
        let mut labels = vec![Vec::new(); self.front.len()];
        for choice in &self.choices {
            if let Some(index) = choice.index
                && let Some(slot) = labels.get_mut(index)
            {
                slot.push(choice.label.as_str());
            }
        }
        labels
    }

    /// The margin of trajectory `index` above the terrain, metres, if it was verified.
    #[must_use]
    pub fn terrain_margin(&self, index: usize) -> Option<f64> {
        self.verification.as_ref().and_then(|v| v.margin(index))
    }

    /// Whether trajectory `index` may be written as a mission: verified, and at least the
    /// required clearance above the terrain everywhere.
    #[must_use]
    pub fn is_flyable(&self, index: usize) -> bool {
        self.verification.as_ref().is_some_and(|v| v.passes(index))
    }

    /// The choices whose trajectory gets no mission file because it is not flyable
    /// ([`PlanResult::is_flyable`]): `(label, index, margin in metres if verified)`.
    #[must_use]
    pub fn refused_missions(&self) -> Vec<(&str, usize, Option<f64>)> {
        self.choices
            .iter()
            .filter_map(|c| c.index.map(|i| (c.label.as_str(), i)))
            .filter(|&(_, i)| !self.is_flyable(i))
            .map(|(label, i)| (label, i, self.terrain_margin(i)))
            .collect()
    }

    /// The distinct chosen trajectories in order of first choice, with the joined labels
    /// ([`distinct_chosen`]).
    pub fn distinct_chosen(&self) -> Vec<(usize, String)> {
        distinct_chosen(&self.choices)
    }
}

/// The distinct chosen trajectories in order of first choice, each with the labels of the
/// choices that picked it joined by ", " (e.g. `(12, "7a, 8b")`).
pub fn distinct_chosen(choices: &[ChoiceOutcome]) -> Vec<(usize, String)> {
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
}

/// A chosen trajectory's flight, or why it is refused.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChosenFlight {
    /// Index into the front.
    pub index: usize,
    /// Labels of the choices that picked it, joined by ", ".
    pub label: String,
    /// The flight and its figures, or the refusal (`status` `flyable` or `refused` in
    /// `front.json`).
    #[serde(flatten)]
    pub outcome: FlightOutcome,
}

/// A flight that can be written, or a refused one.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "status")]
pub enum FlightOutcome {
    /// Every leg clears the terrain: its mission files are written.
    Flyable(Box<FlightReport>),
    /// A leg fails its clearance check (or the manoeuvre does not fit): no file is written.
    Refused {
        /// Why, in words.
        reason: String,
    },
}

/// A flyable flight and its figures (metres, seconds).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FlightReport {
    /// The flight (planning frame, scenario unit).
    #[serde(skip)]
    pub flight: Flight,
    /// The ground height under each item with a position (planning frame, scenario unit),
    /// `None` for the others: the terrain frame's reference.
    #[serde(skip)]
    pub item_ground: Vec<Option<f64>>,
    /// Length of the path flown, home to the end (3-D), metres.
    pub length_m: f64,
    /// That length at the cruise speed, seconds.
    pub flight_time_s: f64,
    /// Highest altitude above the ground between take-off and landing, metres.
    pub highest_above_ground_m: f64,
    /// Lowest altitude above the ground between take-off and landing, metres.
    pub lowest_above_ground_m: f64,
}
