//! The flights of the chosen trajectories: each chosen trajectory with the take-off and
//! landing the scenario's `[mission]` table asks for ([`skyfront_trajectory::flight`]), its
//! unplanned legs checked exactly against the terrain, and the figures the summary and
//! `front.json` give (length, flight time at the cruise speed, highest and lowest altitude
//! above the ground). A flight whose take-off or landing fails its check is refused: no
//! mission file is written for it, and the summary and `front.json` say why. So is a flight
//! whose planned part, checked exactly between take-off and landing, comes lower above the
//! terrain than `h_min` (a plan made with the sampled altitude check can).

use skyfront_geometry::{CrsTransform, Dem, HeightGrid, HeightLookup, Point3, ReadOptions};
use skyfront_trajectory::flight::{
    Flight, FlightItem, LEG_ROUNDING, LegKind, MissionEnd, MissionSettings, MissionTable,
    plan_flight, resolve_home,
};
use skyfront_trajectory::scenario::TerrainSource;
use skyfront_trajectory::{
    Georeference, Scenario, SpaceExtent, TrajectoryError, TrajectoryProblem,
};

use crate::error::Result;

pub use crate::result::{ChosenFlight, FlightOutcome, FlightReport};

/// The placement-independent checks of the `[mission]` table that need the terrain, run before
/// the optimiser so that bad input fails early: home inside the terrain and not below the
/// ground, home and the landing point not over no-data cells of the DEM. `original` is the
/// scenario as given (with its DEM file), `problem` its compiled problem.
///
/// # Errors
/// [`TrajectoryError::InvalidOption`] or [`TrajectoryError::InvalidField`] naming the
/// `mission.*` field; the DEM's errors when it is read again to find its no-data cells.
pub fn check_mission(original: &Scenario, problem: &TrajectoryProblem) -> Result<()> {
    let scenario = problem.scenario();
    let terrain = problem.terrain();
    let home = match (
        resolve_home(
            &scenario.mission,
            &scenario.start,
            terrain,
            problem.lookup(),
        ),
        problem.georeference(),
        scenario.mission.home,
    ) {
        // Inside the DEM (checked when the scenario was placed) but outside the terrain
        // resampled for the planning space: said in the scenario's coordinates.
        (Err(TrajectoryError::InvalidOption { field, .. }), Some(g), Some([x, y]))
            if field == "mission.home" && !terrain.contains(x, y) =>
        {
            let (low, high) = (terrain.min_corner(), terrain.max_corner());
            let corner = |x: f64, y: f64| {
                let text = place(Some(g), &Point3::new(x, y, f64::NAN), 1.0);
                let suffix = format!(" in {}", g.crs());
                text.strip_suffix(&suffix)
                    .map_or(text.clone(), str::to_owned)
            };
            // With [space] left out the space is already the largest rectangle of the frame
            // inside the DEM: the home is in a corner that rectangle trims.
            let way_out = if original.space_extent == SpaceExtent::Terrain {
                "move it inside that rectangle (the planning space left out is the largest \
                 rectangle of the planning frame inside the dem, which trims its corners)"
            } else {
                "widen [space] x and y to take it in, or leave them out to plan over the \
                 whole dem"
            };
            return Err(TrajectoryError::InvalidOption {
                field,
                reason: format!(
                    "{} lies outside the terrain resampled for the planning space, from {} to \
                     {} in {}: {way_out}",
                    place(Some(g), &Point3::new(x, y, f64::NAN), 1.0),
                    corner(low.x, low.y),
                    corner(high.x, high.y),
                    g.crs()
                ),
            }
            .into());
        }
        (home, ..) => home?,
    };
    let mut points = vec![("mission.home", home)];
    if scenario.mission.end == MissionEnd::Land {
        points.push(("mission.end", scenario.target));
    }
    for (field, point) in points {
        if over_no_data(original, problem, &point)? {
            return Err(TrajectoryError::InvalidOption {
                field: field.to_owned(),
                reason: format!(
                    "the {} at {} lies over a no-data cell of the dem: its ground height is not known",
                    if field == "mission.home" {
                        "home"
                    } else {
                        "landing point"
                    },
                    place(
                        problem.georeference(),
                        &Point3::new(point.x, point.y, f64::NAN),
                        1.0
                    )
                ),
            }
            .into());
        }
    }
    Ok(())
}

/// Whether the point (planning frame) lies over a cell that held no data in the DEM. A DEM
/// read with `no_data = "error"` (the default) has none; otherwise a georeferenced
/// scenario's DEM is read again, its resampled grid keeping no flags.
fn over_no_data(
    original: &Scenario,
    problem: &TrajectoryProblem,
    point: &Point3<f64>,
) -> Result<bool> {
    let terrain = problem.terrain();
    let Some(georeference) = problem.georeference() else {
        return Ok(terrain
            .cell_of(point.x, point.y)
            .is_some_and(|(column, row)| terrain.is_no_data(column, row)));
    };
    let TerrainSource::File {
        path,
        unit,
        no_data,
        crs,
        ..
    } = &original.terrain
    else {
        return Ok(false);
    };
    if *no_data == skyfront_geometry::NoDataPolicy::Error {
        return Ok(false);
    }
    let dem = Dem::load(
        original.resolve_path(path),
        &ReadOptions::new(*unit, *no_data),
        *crs,
    )?;
    let Some(dem_crs) = dem.crs() else {
        return Ok(false);
    };
    let g = georeference.to_wgs84(point)?;
    let p = CrsTransform::new(dem_crs)?.from_wgs84(g.x, g.y)?;
    Ok(dem
        .grid()
        .cell_of(p.x, p.y)
        .is_some_and(|(column, row)| dem.grid().is_no_data(column, row)))
}

/// What the flights of a plan are built from: the scenario's `[mission]` table (home in the
/// planning frame), its resolved settings, the start, the terrain and its lookup, the minimum
/// clearance and the scenario's unit.
#[derive(Debug, Clone, Copy)]
pub struct FlightContext<'a> {
    /// The `[mission]` table (planning frame).
    pub table: &'a MissionTable,
    /// Its settings, defaults filled in.
    pub settings: &'a MissionSettings,
    /// The start point.
    pub start: Point3<f64>,
    /// The terrain (planning frame, scenario unit).
    pub terrain: &'a HeightGrid,
    /// The scenario's height lookup.
    pub lookup: HeightLookup,
    /// `h_min`, scenario unit.
    pub min_clearance: f64,
    /// Metres in one unit of the scenario.
    pub metres_per_unit: f64,
    /// The scenario's place on the Earth when it has a `crs` (`None` for a planar one):
    /// messages name places in the scenario's own coordinates, not the planning frame's.
    pub georeference: Option<&'a Georeference>,
}

/// A planning-frame point as the user wrote it: in the scenario's CRS when it has one (the
/// CRS named), else the scenario's own planar coordinates (which are the planning frame's);
/// then its altitude in metres (`metres` in one scenario unit), left out for a NaN `z`.
/// Longitudes and latitudes get 7 decimals and projected coordinates 2 (about a centimetre
/// either way), planar ones 6 significant digits.
fn place(georeference: Option<&Georeference>, point: &Point3<f64>, metres: f64) -> String {
    let number = |v: f64, decimals: Option<usize>| match decimals {
        Some(d) => format!("{v:.d$}"),
        None => format!("{v:.5e}")
            .parse::<f64>()
            .map_or_else(|_| v.to_string(), |r| r.to_string()),
    };
    let horizontal = match georeference.map(|g| (g, g.to_scenario(point))) {
        Some((g, Ok(p))) => {
            // Degrees to 7 decimals, projected metres (or feet) to 2: about a centimetre.
            let decimals = Some(if g.crs().is_geographic() { 7 } else { 2 });
            format!(
                "({}, {}) in {}",
                number(p.x, decimals),
                number(p.y, decimals),
                g.crs()
            )
        }
        // Not expected for a point of the planning space; the frame's numbers, said so.
        Some((_, Err(_))) => format!(
            "({}, {}) (planning frame)",
            number(point.x, None),
            number(point.y, None)
        ),
        None => format!("({}, {})", number(point.x, None), number(point.y, None)),
    };
    if point.z.is_nan() {
        horizontal
    } else {
        format!("{horizontal}, altitude {:.1} m", point.z * metres)
    }
}

impl<'a> FlightContext<'a> {
    /// The context of a compiled problem.
    #[must_use]
    pub fn of(problem: &'a TrajectoryProblem, settings: &'a MissionSettings) -> Self {
        let scenario = problem.scenario();
        FlightContext {
            table: &scenario.mission,
            settings,
            start: scenario.start,
            terrain: problem.terrain(),
            lookup: problem.lookup(),
            min_clearance: scenario.uav.min_altitude,
            metres_per_unit: scenario.unit.metres(),
            georeference: problem.georeference(),
        }
    }
}

/// The flight of each distinct chosen trajectory (`chosen`: index and joined labels), with
/// its figures or its refusal.
///
/// # Errors
/// [`resolve_home`]'s errors; the terrain's errors.
pub fn chosen_flights(
    context: &FlightContext<'_>,
    front: &[crate::result::ParetoTrajectory],
    chosen: &[(usize, String)],
) -> Result<Vec<ChosenFlight>> {
    let FlightContext {
        table,
        settings,
        start,
        terrain,
        lookup,
        min_clearance,
        metres_per_unit: metres,
        georeference,
    } = *context;
    let home = resolve_home(table, &start, terrain, lookup)?;
    // The terrain upside down: the exact clearance's minimum over it is minus the highest
    // altitude above the terrain.
    let negated = HeightGrid::new(
        *terrain.spec(),
        terrain.heights().iter().map(|h| -h).collect(),
    )?;
    let mut flights = Vec::with_capacity(chosen.len());
    for (index, label) in chosen {
        let Some(trajectory) = front.get(*index) else {
            continue;
        };
        let waypoints: Vec<Point3<f64>> = trajectory
            .waypoints
            .iter()
            .map(|&[x, y, h]| Point3::new(x, y, h))
            .collect();
        let outcome = match plan_flight(settings, home, &waypoints, terrain, lookup, min_clearance)
        {
            Err(TrajectoryError::InvalidOption { field, reason }) => FlightOutcome::Refused {
                reason: format!("{field}: {reason}"),
            },
            Err(other) => return Err(other.into()),
            Ok(flight) => match flight.failing_leg() {
                Some((leg, clearance)) => FlightOutcome::Refused {
                    reason: format!(
                        "its {} leg comes {:.1} m short of its terrain clearance at {}",
                        leg_name(leg.kind),
                        -clearance.margin * metres,
                        place(georeference, &clearance.at, metres)
                    ),
                },
                None => {
                    let report = report(flight, terrain, &negated, lookup, metres)?;
                    let short = min_clearance * metres - report.lowest_above_ground_m;
                    if short > LEG_ROUNDING * metres {
                        // The planned part, checked exactly like the legs: a sampled altitude
                        // check can miss a peak between two samples.
                        FlightOutcome::Refused {
                            reason: format!(
                                "its planned route comes {short:.1} m short of the {:.0} m terrain clearance between the sampled altitude checks (plan with sampling.altitude_check = \"exact\")",
                                min_clearance * metres
                            ),
                        }
                    } else {
                        FlightOutcome::Flyable(Box::new(report))
                    }
                }
            },
        };
        flights.push(ChosenFlight {
            index: *index,
            label: label.clone(),
            outcome,
        });
    }
    Ok(flights)
}

/// `flights` with every flyable one whose path flown enters a no-go circle (`name`, centre,
/// radius; planning frame) refused: its geofence would exclude a part of its own route. The
/// distance from a circle's centre to each segment's ground track is exact (closed form).
#[must_use]
pub fn refuse_no_go(
    flights: Vec<ChosenFlight>,
    no_go: &[(String, [f64; 2], f64)],
) -> Vec<ChosenFlight> {
    flights
        .into_iter()
        .map(|mut chosen| {
            if let FlightOutcome::Flyable(report) = &chosen.outcome {
                let entered = no_go.iter().find_map(|(name, [cx, cy], radius)| {
                    report.flight.path.windows(2).find_map(|pair| {
                        let d = distance_to_segment([*cx, *cy], &pair[0], &pair[1]);
                        (d < *radius).then(|| (name.clone(), radius - d))
                    })
                });
                if let Some((name, depth)) = entered {
                    chosen.outcome = FlightOutcome::Refused {
                        reason: format!(
                            "its route enters the no-go circle of {name} by {depth:.4} (scenario unit) between the chance constraint's sample points"
                        ),
                    };
                }
            }
            chosen
        })
        .collect()
}

/// `flights` with every flyable one whose path flown (the planned route and the legs the
/// optimiser did not plan: take-off, landing, return, loiter) enters a no-fly zone refused:
/// the length of each segment inside each zone's prism is exact
/// ([`skyfront_geometry::Airspace::segment_lengths`]), and any positive length refuses the
/// mission. `names` are the zones' names in the airspace's order.
#[must_use]
pub fn refuse_zones(
    flights: Vec<ChosenFlight>,
    airspace: &skyfront_geometry::Airspace,
    names: &[String],
) -> Vec<ChosenFlight> {
    if airspace.is_empty() {
        return flights;
    }
    flights
        .into_iter()
        .map(|mut chosen| {
            if let FlightOutcome::Flyable(report) = &chosen.outcome {
                let mut entered: Option<(usize, f64)> = None;
                for pair in report.flight.path.windows(2) {
                    airspace.segment_lengths(&pair[0], &pair[1], |zone, length| {
                        if length > 0.0 && entered.is_none_or(|(_, l)| length > l) {
                            entered = Some((zone, length));
                        }
                    });
                }
                if let Some((zone, length)) = entered {
                    let name = names.get(zone).map_or("", String::as_str);
                    chosen.outcome = FlightOutcome::Refused {
                        reason: format!(
                            "its path flown enters no-fly zone {zone} ({name}) over {length:.4} (scenario unit)"
                        ),
                    };
                }
            }
            chosen
        })
        .collect()
}

/// Puts the home of every flyable flight on the ground of `reference` (the DEM as the user
/// gave it): the altitude of `plannedHomePosition` and of the `.waypoints` home line, and the
/// reference of a relative altitude frame. Only the written home moves: the take-off leg was
/// checked from the planning grid's ground, which is at or above the DEM's there (the grid
/// holds each cell's highest DEM height), so the vehicle climbs from lower ground to the same
/// checked altitudes.
///
/// # Errors
/// A home outside the reference terrain; projection errors.
pub fn ground_homes(
    flights: &mut [ChosenFlight],
    mut ground_at: impl FnMut(f64, f64) -> Result<f64>,
) -> Result<()> {
    for chosen in flights {
        if let FlightOutcome::Flyable(report) = &mut chosen.outcome {
            let home = &mut report.flight.home;
            home.z = ground_at(home.x, home.y)?;
        }
    }
    Ok(())
}

/// The horizontal distance from `c` to the segment `a`-`b`'s ground track.
fn distance_to_segment(c: [f64; 2], a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let length2 = dx * dx + dy * dy;
    let t = if length2 > 0.0 {
        (((c[0] - a.x) * dx + (c[1] - a.y) * dy) / length2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a.x + t * dx - c[0]).hypot(a.y + t * dy - c[1])
}

fn leg_name(kind: LegKind) -> &'static str {
    match kind {
        LegKind::Takeoff => "take-off",
        LegKind::Transit => "transit",
        LegKind::Landing => "landing",
        LegKind::Return => "return or loiter",
    }
}

/// The figures of a flyable flight.
fn report(
    flight: Flight,
    terrain: &HeightGrid,
    negated: &HeightGrid,
    lookup: HeightLookup,
    metres: f64,
) -> Result<FlightReport> {
    let length_m = flight.length() * metres;
    let cruise = &flight.path[flight.cruise.clone()];
    let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
    for pair in cruise.windows(2) {
        lowest = lowest.min(terrain.exact_clearance(&pair[0], &pair[1], lookup)?.minimum);
        let flip = |p: &Point3<f64>| Point3::new(p.x, p.y, -p.z);
        let c = negated.exact_clearance(&flip(&pair[0]), &flip(&pair[1]), lookup)?;
        highest = highest.max(-c.minimum);
    }
    let item_ground = flight
        .items
        .iter()
        .map(|item| match item {
            FlightItem::Takeoff { at, .. }
            | FlightItem::Waypoint { at }
            | FlightItem::Land { at }
            | FlightItem::Loiter { at, .. } => {
                skyfront_trajectory::flight::ground_height(terrain, lookup, at.x, at.y).map(Some)
            }
            _ => Ok(None),
        })
        .collect::<std::result::Result<Vec<_>, _>>()?;
    Ok(FlightReport {
        flight_time_s: length_m / flight.settings.cruise_speed,
        flight,
        item_ground,
        length_m,
        highest_above_ground_m: highest * metres,
        lowest_above_ground_m: lowest * metres,
    })
}
