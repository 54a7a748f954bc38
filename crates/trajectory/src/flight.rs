//! Flyable missions: the `[mission]` table of a scenario (the vehicle, its firmware, speeds,
//! home, take-off and end of the mission, the altitude frame written) and the flight a vehicle
//! flies from a planned trajectory: the climb from home to the first node and the descent to
//! the ground at the end, which the optimiser does not plan, each checked exactly against the
//! terrain ([`leg_clearance`]). `docs/scenario.md` ("The mission table") documents the fields;
//! skyfront-mission writes the QGroundControl and QGC WPL 110 files from a [`Flight`].
//!
//! Everything here is in the planning frame (a georeferenced scenario's local frame), lengths
//! in the scenario's unit, speeds in metres per second, angles in radians.

use nalgebra::Point3;
use serde::{Deserialize, Serialize};
use skyfront_geometry::{HeightGrid, HeightLookup, LengthUnit};

use crate::error::{Result, TrajectoryError};
use crate::scenario::UavLimits;

/// The kind of vehicle that flies the mission.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VehicleKind {
    /// A multicopter: takes off and lands vertically, hovers.
    Multirotor,
    /// An aeroplane: climbs out and glides in at an angle, cannot hover. The default (the
    /// paper's UAV has a fixed wing's turning and climb limits).
    #[default]
    FixedWing,
    /// A VTOL aeroplane: takes off and lands vertically, cruises as an aeroplane.
    Vtol,
}

impl VehicleKind {
    /// Whether the vehicle can hover (take off and land vertically, hold a point).
    #[must_use]
    pub fn hovers(self) -> bool {
        !matches!(self, VehicleKind::FixedWing)
    }

    /// A short human name.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            VehicleKind::Multirotor => "multirotor",
            VehicleKind::FixedWing => "fixed wing",
            VehicleKind::Vtol => "VTOL",
        }
    }
}

/// The autopilot firmware the mission is written for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Firmware {
    /// PX4 (QGroundControl's default firmware). The default.
    #[default]
    Px4,
    /// ArduPilot (ArduCopter, ArduPlane with QuadPlane).
    Ardupilot,
    /// Any MAVLink autopilot: only the common message set's commands.
    Generic,
}

impl Firmware {
    /// A short human name.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Firmware::Px4 => "PX4",
            Firmware::Ardupilot => "ArduPilot",
            Firmware::Generic => "generic MAVLink",
        }
    }
}

/// How the vehicle leaves the ground.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TakeoffKind {
    /// Straight up from home to the start node's altitude (multirotors and VTOLs).
    Vertical,
    /// A straight climb from home towards the first node at `climb_angle` (fixed wings).
    ClimbOut,
}

/// How the mission ends after the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MissionEnd {
    /// Land on the ground under the target (vertically, or a fixed wing's glide at
    /// `climb_angle` along the last segment). The default.
    #[default]
    Land,
    /// Return to launch (the firmware flies home).
    Rtl,
    /// Loiter at the target until the pilot takes over (a circle of `loiter_radius` for
    /// fixed wings and VTOLs, a hover for multirotors).
    Loiter,
}

/// The altitude frame of the written missions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AltitudeFrame {
    /// Above mean sea level (`MAV_FRAME_GLOBAL`). The default: the plan's heights are above
    /// the DEM's datum (mean sea level) or above the origin's AMSL altitude.
    #[default]
    Amsl,
    /// Above home (`MAV_FRAME_GLOBAL_RELATIVE_ALT`).
    Relative,
    /// Above the terrain under each item (`MAV_FRAME_GLOBAL_TERRAIN_ALT`): ArduPilot only,
    /// over a DEM.
    Terrain,
}

/// The `[mission]` table of a scenario: what flies the planned trajectory and how it starts
/// and ends. Every field is optional; defaults are those a pilot would choose for the vehicle
/// (see each field and `docs/scenario.md`).
///
/// ```
/// use skyfront_trajectory::Scenario;
/// use skyfront_trajectory::flight::{MissionEnd, VehicleKind};
/// let scenario = Scenario::from_toml_str("[mission]\nvehicle = \"multirotor\"\nend = \"rtl\"\n")?;
/// assert_eq!(scenario.mission.vehicle, VehicleKind::Multirotor);
/// let settings = scenario.mission.settings(&scenario.uav, scenario.unit);
/// assert_eq!((settings.cruise_speed, settings.end), (5.0, MissionEnd::Rtl));
/// # Ok::<(), skyfront_trajectory::TrajectoryError>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MissionTable {
    /// The vehicle (default `fixed_wing`).
    pub vehicle: VehicleKind,
    /// The firmware (default `px4`).
    pub firmware: Firmware,
    /// Speed along the route, m/s (default 15 for fixed wings and VTOLs, the trim airspeed of
    /// PX4 and ArduPilot planes; 5 for multirotors, PX4's and ArduCopter's waypoint speed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cruise_speed: Option<f64>,
    /// Speed in hover flight, m/s, multirotors and VTOLs only (default 5, or a multirotor's
    /// cruise speed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hover_speed: Option<f64>,
    /// Horizontal position of home, `[x, y]` in the scenario's coordinates (default: under
    /// the start point).
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "pair_option"
    )]
    pub home: Option<[f64; 2]>,
    /// Altitude of home in the scenario's unit (default: the ground there); never below it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub home_altitude: Option<f64>,
    /// How the vehicle takes off (default `vertical` for multirotors and VTOLs, `climb_out`
    /// for fixed wings).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub takeoff: Option<TakeoffKind>,
    /// A fixed wing's climb-out and landing glide angle, radians, in `(0, uav.max_climb_angle]`
    /// (default `uav.max_climb_angle`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub climb_angle: Option<f64>,
    /// How the mission ends (default `land`).
    pub end: MissionEnd,
    /// Radius of the loiter circle of fixed wings and VTOLs at the end, scenario unit
    /// (default 80 m, PX4's `NAV_LOITER_RAD`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loiter_radius: Option<f64>,
    /// Altitude frame of the written items (default `amsl`).
    pub altitude_frame: AltitudeFrame,
}

/// `[x, y]` of exactly two numbers (serde's arrays accept extra elements in TOML).
fn pair_option<'de, D: serde::Deserializer<'de>>(
    deserializer: D,
) -> std::result::Result<Option<[f64; 2]>, D::Error> {
    let values = Vec::<f64>::deserialize(deserializer)?;
    <[f64; 2]>::try_from(values.as_slice())
        .map(Some)
        .map_err(|_| {
            serde::de::Error::custom(format!("expected 2 numbers [x, y], found {}", values.len()))
        })
}

/// Default loiter radius, metres (PX4's `NAV_LOITER_RAD`).
pub const DEFAULT_LOITER_RADIUS_M: f64 = 80.0;

/// The resolved `[mission]` table: every default filled in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MissionSettings {
    /// The vehicle.
    pub vehicle: VehicleKind,
    /// The firmware.
    pub firmware: Firmware,
    /// Route speed, m/s.
    pub cruise_speed: f64,
    /// Hover speed, m/s (`None` for a fixed wing).
    pub hover_speed: Option<f64>,
    /// How the vehicle takes off.
    pub takeoff: TakeoffKind,
    /// Climb-out and glide angle, radians.
    pub climb_angle: f64,
    /// How the mission ends.
    pub end: MissionEnd,
    /// Loiter radius, scenario unit.
    pub loiter_radius: f64,
    /// Altitude frame written.
    pub altitude_frame: AltitudeFrame,
}

fn invalid(field: &str, value: f64, reason: &str) -> TrajectoryError {
    TrajectoryError::InvalidField {
        field: field.to_owned(),
        value,
        reason: reason.to_owned(),
    }
}

fn unable(field: &str, reason: &str) -> TrajectoryError {
    TrajectoryError::InvalidOption {
        field: field.to_owned(),
        reason: reason.to_owned(),
    }
}

impl MissionTable {
    /// Whether every field is at its default (then the table is left out of written files).
    #[must_use]
    pub fn is_default(&self) -> bool {
        *self == MissionTable::default()
    }

    /// Checks the fields that need no terrain: positive finite speeds, a climb angle within
    /// the UAV's limit, a vehicle able to do what is asked, a frame the firmware flies.
    ///
    /// # Errors
    /// [`TrajectoryError::InvalidField`] or [`TrajectoryError::InvalidOption`] naming the
    /// field (`mission.cruise_speed`, ...).
    pub fn validate(&self, uav: &UavLimits) -> Result<()> {
        for (field, speed) in [
            ("mission.cruise_speed", self.cruise_speed),
            ("mission.hover_speed", self.hover_speed),
        ] {
            if let Some(v) = speed
                && !(v.is_finite() && v > 0.0)
            {
                return Err(invalid(field, v, "must be a finite speed > 0 m/s"));
            }
        }
        let fixed_wing = self.vehicle == VehicleKind::FixedWing;
        if fixed_wing && self.hover_speed.is_some() {
            return Err(unable(
                "mission.hover_speed",
                "a fixed wing cannot hover: leave hover_speed out or choose vehicle = \"multirotor\" or \"vtol\"",
            ));
        }
        if fixed_wing && self.takeoff == Some(TakeoffKind::Vertical) {
            return Err(unable(
                "mission.takeoff",
                "a fixed wing cannot take off vertically: use takeoff = \"climb_out\" or vehicle = \"vtol\"",
            ));
        }
        if let Some(angle) = self.climb_angle
            && !(angle.is_finite() && angle > 0.0 && angle <= uav.max_climb_angle)
        {
            return Err(invalid(
                "mission.climb_angle",
                angle,
                "must lie in (0, uav.max_climb_angle] radians",
            ));
        }
        if self.climb_angle.is_none() && uav.max_climb_angle <= 0.0 && !self.vehicle.hovers() {
            return Err(invalid(
                "uav.max_climb_angle",
                uav.max_climb_angle,
                "a fixed wing needs a climb angle > 0 to take off and land",
            ));
        }
        if let Some(radius) = self.loiter_radius
            && !(radius.is_finite() && radius > 0.0)
        {
            return Err(invalid(
                "mission.loiter_radius",
                radius,
                "must be finite and > 0",
            ));
        }
        for (field, value) in [
            ("mission.home[0]", self.home.map(|h| h[0])),
            ("mission.home[1]", self.home.map(|h| h[1])),
            ("mission.home_altitude", self.home_altitude),
        ] {
            if let Some(v) = value
                && !v.is_finite()
            {
                return Err(invalid(field, v, "must be finite"));
            }
        }
        if self.altitude_frame == AltitudeFrame::Terrain && self.firmware != Firmware::Ardupilot {
            return Err(unable(
                "mission.altitude_frame",
                "terrain heights (MAV_FRAME_GLOBAL_TERRAIN_ALT) are flown by ArduPilot only: use \"amsl\" or \"relative\", or firmware = \"ardupilot\"",
            ));
        }
        Ok(())
    }

    /// The settings with every default filled in (call [`MissionTable::validate`] first).
    #[must_use]
    pub fn settings(&self, uav: &UavLimits, unit: LengthUnit) -> MissionSettings {
        let multirotor = self.vehicle == VehicleKind::Multirotor;
        let cruise_speed = self
            .cruise_speed
            .unwrap_or(if multirotor { 5.0 } else { 15.0 });
        let hover_speed = match self.vehicle {
            VehicleKind::FixedWing => None,
            VehicleKind::Multirotor => Some(self.hover_speed.unwrap_or(cruise_speed)),
            VehicleKind::Vtol => Some(self.hover_speed.unwrap_or(5.0)),
        };
        MissionSettings {
            vehicle: self.vehicle,
            firmware: self.firmware,
            cruise_speed,
            hover_speed,
            takeoff: self.takeoff.unwrap_or(if self.vehicle.hovers() {
                TakeoffKind::Vertical
            } else {
                TakeoffKind::ClimbOut
            }),
            climb_angle: self.climb_angle.unwrap_or(uav.max_climb_angle),
            end: self.end,
            loiter_radius: self
                .loiter_radius
                .unwrap_or(DEFAULT_LOITER_RADIUS_M / unit.metres()),
            altitude_frame: self.altitude_frame,
        }
    }
}

/// The terrain height at `(x, y)` as the exact clearance check sees it: the upper envelope of
/// the cells that meet the point (a point on a cell edge counts for every cell around it), so
/// that a vehicle at this altitude is never below the terrain of [`leg_clearance`].
///
/// # Errors
/// The terrain's lookup errors (a point outside the grid).
pub fn ground_height(terrain: &HeightGrid, lookup: HeightLookup, x: f64, y: f64) -> Result<f64> {
    let p = Point3::new(x, y, 0.0);
    Ok(-terrain.exact_clearance(&p, &p, lookup)?.minimum)
}

/// What a leg of the flight is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LegKind {
    /// From home up to the first planned point (or the take-off item's end).
    Takeoff,
    /// From the end of the take-off to the first node when they differ.
    Transit,
    /// From the last planned point down to the ground.
    Landing,
    /// From the target back over home (return to launch), at the target's altitude.
    Return,
}

/// A leg the optimiser did not plan: a polyline in the planning frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Leg {
    /// What the leg is.
    pub kind: LegKind,
    /// Its points, in the order flown.
    pub points: Vec<Point3<f64>>,
    /// The altitude of its end on the ground (the first point of a take-off, the last of a
    /// landing), `None` for a leg wholly in the air.
    pub ground_end: Option<f64>,
}

/// The clearance of a leg: its least margin over the requirement of [`leg_clearance`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LegClearance {
    /// The least `clearance - requirement` along the leg (>= 0: the leg is safe).
    pub margin: f64,
    /// Where it occurs.
    pub at: Point3<f64>,
}

/// The rounding allowed in [`LegClearance::clears`], scenario unit: a leg cut at
/// `ground_end + h_min` over terrain at `ground_end` has exactly `h_min` at the cut, which
/// the cut point's arithmetic may miss by an ulp.
pub const LEG_ROUNDING: f64 = 1e-9;

impl LegClearance {
    /// Whether the leg meets its requirement everywhere (to [`LEG_ROUNDING`]).
    #[must_use]
    pub fn clears(&self) -> bool {
        self.margin >= -LEG_ROUNDING
    }
}

/// The exact terrain clearance of a leg's polyline `points` (planning frame), every grid cell
/// under each segment walked by [`HeightGrid::exact_clearance`] (the check of
/// `altitude_check = "exact"`).
///
/// The requirement is `h_min` above the terrain everywhere, except, for a leg with an end on
/// the ground at altitude `ground_end`, on its part lower than `ground_end + h_min`, where it
/// must not be below the terrain (clearance >= 0): a vehicle leaving or reaching the ground is
/// necessarily closer to it than `h_min` there. Segments are cut at that level so that each
/// piece is checked against its own requirement, exactly.
///
/// # Errors
/// [`TrajectoryError::InvalidCount`] for fewer than two points; the terrain's errors (a point
/// outside the grid, a non-finite point).
pub fn leg_clearance(
    terrain: &HeightGrid,
    lookup: HeightLookup,
    points: &[Point3<f64>],
    ground_end: Option<f64>,
    h_min: f64,
) -> Result<LegClearance> {
    if points.len() < 2 {
        return Err(TrajectoryError::InvalidCount {
            field: "leg points".to_owned(),
            value: points.len(),
            minimum: 2,
        });
    }
    let level = ground_end.map_or(f64::NEG_INFINITY, |g| g + h_min);
    let mut worst = LegClearance {
        margin: f64::INFINITY,
        at: points[0],
    };
    let mut offer = |a: &Point3<f64>, b: &Point3<f64>, requirement: f64| -> Result<()> {
        let c = terrain.exact_clearance(a, b, lookup)?;
        let margin = c.minimum - requirement;
        if margin < worst.margin {
            worst = LegClearance {
                margin,
                at: c.point,
            };
        }
        Ok(())
    };
    for pair in points.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let (low_a, low_b) = (a.z < level, b.z < level);
        if low_a == low_b {
            offer(a, b, if low_a { 0.0 } else { h_min })?;
        } else {
            // Cut where the segment crosses the level.
            let t = (level - a.z) / (b.z - a.z);
            let mut cut = a + (b - a) * t;
            cut.z = level;
            offer(a, &cut, if low_a { 0.0 } else { h_min })?;
            offer(&cut, b, if low_b { 0.0 } else { h_min })?;
        }
    }
    Ok(worst)
}

/// One item of a flight, in the order flown (planning frame; skyfront-mission turns each into
/// the MAVLink command of the vehicle and firmware).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "item")]
pub enum FlightItem {
    /// Take off and climb to `at` (its altitude; a climb-out's end position), at `pitch`
    /// radians for a climb-out.
    Takeoff {
        /// End of the climb.
        at: Point3<f64>,
        /// Climb angle of a climb-out, `None` for a vertical take-off.
        pitch: Option<f64>,
    },
    /// Set the route speed (m/s).
    ChangeSpeed {
        /// The speed.
        speed: f64,
    },
    /// Fly to a point.
    Waypoint {
        /// The point.
        at: Point3<f64>,
    },
    /// The start of a landing sequence (ArduPilot's `DO_LAND_START` marker before a fixed
    /// wing's approach).
    LandStart,
    /// Land at a point on the ground.
    Land {
        /// The touchdown point (its altitude is the ground's).
        at: Point3<f64>,
    },
    /// Return to launch.
    ReturnToLaunch,
    /// Loiter at a point until the pilot takes over.
    Loiter {
        /// The centre.
        at: Point3<f64>,
        /// The circle's radius (0 for a hover), scenario unit.
        radius: f64,
    },
}

/// A flight: what the vehicle flies from home to the end of the mission.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Flight {
    /// The settings it was built with.
    pub settings: MissionSettings,
    /// Home, on (or above) the ground.
    pub home: Point3<f64>,
    /// The items, in order.
    pub items: Vec<FlightItem>,
    /// The legs the optimiser did not plan, with their clearance.
    pub legs: Vec<(Leg, LegClearance)>,
    /// The polyline flown, home first (for a return to launch, back over home; for a loiter,
    /// to its centre).
    pub path: Vec<Point3<f64>>,
    /// The part of `path` between the end of the take-off and the start of the landing
    /// (index range), where the vehicle cruises `h_min` or more above the terrain.
    pub cruise: std::ops::Range<usize>,
}

impl Flight {
    /// The first leg that fails its clearance, if any.
    #[must_use]
    pub fn failing_leg(&self) -> Option<&(Leg, LegClearance)> {
        self.legs.iter().find(|(_, c)| !c.clears())
    }

    /// The length of the path flown (3-D), scenario unit.
    #[must_use]
    pub fn length(&self) -> f64 {
        self.path.windows(2).map(|p| (p[1] - p[0]).norm()).sum()
    }
}

/// Why a flight cannot be built as asked (not a terrain failure: those are in
/// [`Flight::legs`]).
fn geometry_refusal(field: &str, reason: String) -> TrajectoryError {
    TrajectoryError::InvalidOption {
        field: field.to_owned(),
        reason,
    }
}

/// The horizontal point at `distance` from `from` towards `to`, at altitude `z`.
fn along(from: &Point3<f64>, to: &Point3<f64>, distance: f64, z: f64) -> Point3<f64> {
    let (dx, dy) = (to.x - from.x, to.y - from.y);
    let length = dx.hypot(dy);
    Point3::new(
        from.x + dx / length * distance,
        from.y + dy / length * distance,
        z,
    )
}

/// Builds the flight of a planned trajectory `waypoints` (start, nodes, target; planning
/// frame) from `home`:
///
/// - take-off: vertical (straight up from home to the start's altitude, then a transit leg
///   to the start if home is elsewhere) or a climb-out (a straight climb from home towards
///   the first node at `climb_angle` until the start's altitude, then a transit leg to the
///   first node, the start itself being skipped);
/// - a speed change to `cruise_speed` where the firmware honours one (PX4, ArduPilot);
/// - the planned waypoints;
/// - the end: a vertical landing on the ground under the target, a fixed wing's glide at
///   `climb_angle` towards the ground under the target along the last segment (ArduPilot
///   gets a `LandStart` marker first), a return to launch (checked at the target's altitude
///   back over home, then straight down for a hovering vehicle), or a loiter at the target.
///
/// Every leg is checked by [`leg_clearance`]; a failing leg is reported in
/// [`Flight::legs`], not as an error.
///
/// # Errors
/// [`TrajectoryError::InvalidOption`] when the geometry cannot hold the manoeuvre (a
/// climb-out or glide that does not reach the start's or target's altitude within the first
/// or last segment's length); the terrain's errors.
pub fn plan_flight(
    settings: &MissionSettings,
    home: Point3<f64>,
    waypoints: &[Point3<f64>],
    terrain: &HeightGrid,
    lookup: HeightLookup,
    h_min: f64,
) -> Result<Flight> {
    let (Some(start), Some(target)) = (waypoints.first(), waypoints.last()) else {
        return Err(TrajectoryError::InvalidCount {
            field: "waypoints".to_owned(),
            value: waypoints.len(),
            minimum: 2,
        });
    };
    if waypoints.len() < 2 {
        return Err(TrajectoryError::InvalidCount {
            field: "waypoints".to_owned(),
            value: waypoints.len(),
            minimum: 2,
        });
    }
    let mut items = Vec::new();
    let mut legs: Vec<Leg> = Vec::new();
    let mut path = vec![home];
    let tan = settings.climb_angle.tan();
    // Take-off.
    let first_planned = match settings.takeoff {
        TakeoffKind::Vertical => {
            let top = Point3::new(home.x, home.y, start.z);
            items.push(FlightItem::Takeoff {
                at: top,
                pitch: None,
            });
            legs.push(Leg {
                kind: LegKind::Takeoff,
                points: vec![home, top],
                ground_end: Some(home.z),
            });
            path.push(top);
            if (top.x, top.y) == (start.x, start.y) {
                1
            } else {
                legs.push(Leg {
                    kind: LegKind::Transit,
                    points: vec![top, *start],
                    ground_end: None,
                });
                0
            }
        }
        TakeoffKind::ClimbOut => {
            let first = waypoints[1];
            let distance = (start.z - home.z) / tan;
            let available = (first.x - home.x).hypot(first.y - home.y);
            if distance.is_nan() || distance >= available {
                return Err(geometry_refusal(
                    "mission.climb_angle",
                    format!(
                        "the climb-out from home to the start's altitude needs {} (scenario unit) at this angle, more than the {} to the first node",
                        crate::error::rounded(distance),
                        crate::error::rounded(available)
                    ),
                ));
            }
            let top = along(&home, &first, distance, start.z);
            items.push(FlightItem::Takeoff {
                at: top,
                pitch: Some(settings.climb_angle),
            });
            legs.push(Leg {
                kind: LegKind::Takeoff,
                points: vec![home, top],
                ground_end: Some(home.z),
            });
            legs.push(Leg {
                kind: LegKind::Transit,
                points: vec![top, first],
                ground_end: None,
            });
            path.push(top);
            1
        }
    };
    if matches!(settings.firmware, Firmware::Px4 | Firmware::Ardupilot) {
        items.push(FlightItem::ChangeSpeed {
            speed: settings.cruise_speed,
        });
    }
    let cruise_start = path.len() - 1;
    let glide = settings.end == MissionEnd::Land && !settings.vehicle.hovers();
    let last_planned = if glide {
        waypoints.len() - 2
    } else {
        waypoints.len() - 1
    };
    for point in &waypoints[first_planned..=last_planned] {
        items.push(FlightItem::Waypoint { at: *point });
        path.push(*point);
    }
    let mut cruise_end = path.len();
    // The end.
    match settings.end {
        MissionEnd::Land => {
            let ground = ground_height(terrain, lookup, target.x, target.y)?;
            let touchdown = Point3::new(target.x, target.y, ground);
            if glide {
                let before = waypoints[waypoints.len() - 2];
                let distance = (target.z - ground) / tan;
                let available = (before.x - target.x).hypot(before.y - target.y);
                if distance.is_nan() || distance >= available {
                    return Err(geometry_refusal(
                        "mission.climb_angle",
                        format!(
                            "the glide from the target's altitude to the ground needs {} (scenario unit) at this angle, more than the {} from the last node",
                            crate::error::rounded(distance),
                            crate::error::rounded(available)
                        ),
                    ));
                }
                let entry = along(&touchdown, &before, distance, target.z);
                legs.push(Leg {
                    kind: LegKind::Transit,
                    points: vec![before, entry],
                    ground_end: None,
                });
                legs.push(Leg {
                    kind: LegKind::Landing,
                    points: vec![entry, touchdown],
                    ground_end: Some(ground),
                });
                if settings.firmware == Firmware::Ardupilot {
                    items.push(FlightItem::LandStart);
                }
                items.push(FlightItem::Waypoint { at: entry });
                path.push(entry);
                cruise_end = path.len();
            } else {
                legs.push(Leg {
                    kind: LegKind::Landing,
                    points: vec![*target, touchdown],
                    ground_end: Some(ground),
                });
            }
            items.push(FlightItem::Land { at: touchdown });
            path.push(touchdown);
        }
        MissionEnd::Rtl => {
            items.push(FlightItem::ReturnToLaunch);
            let over_home = Point3::new(home.x, home.y, target.z);
            if (over_home.x, over_home.y) != (target.x, target.y) {
                legs.push(Leg {
                    kind: LegKind::Return,
                    points: vec![*target, over_home],
                    ground_end: None,
                });
                path.push(over_home);
            }
            if settings.vehicle.hovers() {
                legs.push(Leg {
                    kind: LegKind::Landing,
                    points: vec![over_home, home],
                    ground_end: Some(home.z),
                });
                path.push(home);
            }
        }
        MissionEnd::Loiter => {
            let radius = if settings.vehicle == VehicleKind::Multirotor {
                0.0
            } else {
                settings.loiter_radius
            };
            items.push(FlightItem::Loiter {
                at: *target,
                radius,
            });
            if radius > 0.0 {
                legs.push(loiter_leg(target, radius));
            }
        }
    }
    let checked = legs
        .into_iter()
        .map(|leg| {
            let c = leg_clearance(terrain, lookup, &leg.points, leg.ground_end, h_min)?;
            Ok((leg, c))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Flight {
        settings: *settings,
        home,
        items,
        legs: checked,
        path,
        cruise: cruise_start..cruise_end,
    })
}

/// Sides of the polygon that stands for a loiter circle in its check.
const LOITER_SIDES: usize = 32;

/// The loiter circle of `radius` around `centre` as a closed polygon circumscribing it, at
/// the centre's altitude. The circle flown lies inside it, within `radius (1 / cos(pi / n) -
/// 1)` of its sides (0.5 % of the radius for 32 sides): the check walks the cells under the
/// polygon's sides, not the circle's (docs/scenario.md says so).
fn loiter_leg(centre: &Point3<f64>, radius: f64) -> Leg {
    let outer = radius / (std::f64::consts::PI / LOITER_SIDES as f64).cos();
    let points = (0..=LOITER_SIDES)
        .map(|k| {
            let angle = std::f64::consts::TAU * (k % LOITER_SIDES) as f64 / LOITER_SIDES as f64;
            Point3::new(
                centre.x + outer * angle.cos(),
                centre.y + outer * angle.sin(),
                centre.z,
            )
        })
        .collect();
    Leg {
        kind: LegKind::Return,
        points,
        ground_end: None,
    }
}

/// Home in the planning frame: `table.home` (already in the planning frame) or the start's
/// position, at `table.home_altitude` or the ground there ([`ground_height`]).
///
/// # Errors
/// [`TrajectoryError::InvalidOption`] (`mission.home`) for a home outside the terrain grid;
/// [`TrajectoryError::InvalidField`] (`mission.home_altitude`) for a home below the ground.
pub fn resolve_home(
    table: &MissionTable,
    start: &Point3<f64>,
    terrain: &HeightGrid,
    lookup: HeightLookup,
) -> Result<Point3<f64>> {
    let [x, y] = table.home.unwrap_or([start.x, start.y]);
    if !terrain.contains(x, y) {
        let (low, high) = (terrain.min_corner(), terrain.max_corner());
        return Err(unable(
            "mission.home",
            &format!(
                "({}, {}) lies outside the terrain [{}, {}] x [{}, {}] (planning frame)",
                crate::error::short(x),
                crate::error::short(y),
                crate::error::rounded(low.x),
                crate::error::rounded(high.x),
                crate::error::rounded(low.y),
                crate::error::rounded(high.y)
            ),
        ));
    }
    let ground = ground_height(terrain, lookup, x, y)?;
    let z = match table.home_altitude {
        Some(z) if z < ground => {
            return Err(TrajectoryError::InvalidField {
                field: "mission.home_altitude".to_owned(),
                value: z,
                reason: format!(
                    "is below the ground {} there",
                    crate::error::rounded(ground)
                ),
            });
        }
        Some(z) => z,
        None => ground,
    };
    Ok(Point3::new(x, y, z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point2;
    use skyfront_geometry::GridSpec;

    /// 10 x 10 cells of 1 km from (0, 0): height 0.1 km, except a 0.5 km block in column 5.
    fn terrain() -> HeightGrid {
        let spec = GridSpec {
            columns: 10,
            rows: 10,
            origin: Point2::new(0.0, 0.0),
            cell_size_x: 1.0,
            cell_size_y: 1.0,
            unit: LengthUnit::Kilometre,
        };
        let heights = (0..100)
            .map(|k| if k % 10 == 5 { 0.5 } else { 0.1 })
            .collect();
        HeightGrid::new(spec, heights).unwrap()
    }

    fn settings(vehicle: VehicleKind, end: MissionEnd) -> MissionSettings {
        let table = MissionTable {
            vehicle,
            end,
            ..MissionTable::default()
        };
        table.settings(&UavLimits::default(), LengthUnit::Kilometre)
    }

    #[test]
    fn a_leg_from_the_ground_may_be_low_only_below_h_min_above_its_end() {
        let t = terrain();
        // Straight up in cell (1, 1): 0.1 -> 0.6; the first 0.05 needs only >= 0.
        let up = [Point3::new(1.5, 1.5, 0.1), Point3::new(1.5, 1.5, 0.6)];
        let c = leg_clearance(&t, HeightLookup::Cell, &up, Some(0.1), 0.05).unwrap();
        assert_eq!(c.margin, 0.0);
        // A climb at 0.3 km over 4.5 km crossing the 0.5 km block at x in [5, 6]: the line is
        // at 0.1 + 0.3 * (5 - 1.5) / 4.5 = 0.333 there: 0.167 below the block.
        let climb = [Point3::new(1.5, 1.5, 0.1), Point3::new(6.0, 1.5, 0.4)];
        let c = leg_clearance(&t, HeightLookup::Cell, &climb, Some(0.1), 0.05).unwrap();
        let expected = 0.1 + 0.3 * 3.5 / 4.5 - 0.5 - 0.05;
        assert!((c.margin - expected).abs() < 1e-12, "{}", c.margin);
        assert!(!c.clears());
    }

    #[test]
    fn an_airborne_leg_needs_h_min_everywhere() {
        let t = terrain();
        let leg = [Point3::new(0.5, 0.5, 0.2), Point3::new(3.5, 0.5, 0.2)];
        let c = leg_clearance(&t, HeightLookup::Cell, &leg, None, 0.05).unwrap();
        assert!((c.margin - 0.05).abs() < 1e-12);
        let c = leg_clearance(&t, HeightLookup::Cell, &leg, None, 0.2).unwrap();
        assert!((c.margin + 0.1).abs() < 1e-12 && !c.clears());
    }

    #[test]
    fn a_multirotor_takes_off_vertically_and_lands_under_the_target() {
        let t = terrain();
        let waypoints = [
            Point3::new(1.5, 1.5, 0.7),
            Point3::new(3.5, 3.5, 0.8),
            Point3::new(8.5, 8.5, 0.7),
        ];
        let s = settings(VehicleKind::Multirotor, MissionEnd::Land);
        let home = resolve_home(
            &MissionTable::default(),
            &waypoints[0],
            &t,
            HeightLookup::Cell,
        )
        .unwrap();
        assert_eq!(home, Point3::new(1.5, 1.5, 0.1));
        let f = plan_flight(&s, home, &waypoints, &t, HeightLookup::Cell, 0.05).unwrap();
        assert!(
            matches!(f.items[0], FlightItem::Takeoff { pitch: None, at } if at == waypoints[0])
        );
        assert!(matches!(f.items[1], FlightItem::ChangeSpeed { speed } if speed == 5.0));
        assert!(
            matches!(f.items.last(), Some(FlightItem::Land { at }) if *at == Point3::new(8.5, 8.5, 0.1))
        );
        // Waypoints 1 and 2 (the start is the take-off's top).
        assert_eq!(f.items.len(), 5);
        assert!(f.failing_leg().is_none());
        // Length: 0.6 up, the two planned segments, 0.6 down.
        let planned = (waypoints[1] - waypoints[0]).norm() + (waypoints[2] - waypoints[1]).norm();
        assert!((f.length() - (planned + 1.2)).abs() < 1e-12);
    }

    #[test]
    fn a_fixed_wing_climbs_out_and_glides_in_at_its_angle() {
        let t = terrain();
        let waypoints = [
            Point3::new(0.5, 0.5, 0.6),
            Point3::new(0.5, 4.5, 0.6),
            Point3::new(0.5, 9.5, 0.6),
        ];
        let mut s = settings(VehicleKind::FixedWing, MissionEnd::Land);
        s.firmware = Firmware::Ardupilot;
        let home = Point3::new(0.5, 0.5, 0.1);
        let f = plan_flight(&s, home, &waypoints, &t, HeightLookup::Cell, 0.05).unwrap();
        let d = 0.5 / (std::f64::consts::PI / 9.0).tan();
        let FlightItem::Takeoff { at, pitch } = f.items[0] else {
            panic!("{:?}", f.items[0]);
        };
        assert!((at.y - (0.5 + d)).abs() < 1e-12 && at.z == 0.6 && pitch.is_some());
        assert!(f.items.contains(&FlightItem::LandStart));
        let FlightItem::Land { at: touchdown } = f.items[f.items.len() - 1] else {
            panic!();
        };
        let FlightItem::Waypoint { at: entry } = f.items[f.items.len() - 2] else {
            panic!();
        };
        assert!((entry.y - (9.5 - d)).abs() < 1e-12 && touchdown.z == 0.1);
        assert!(f.failing_leg().is_none(), "{:?}", f.legs);
    }

    #[test]
    fn a_landing_into_a_block_is_a_failing_leg() {
        let t = terrain();
        // Glide east into column 5 (0.5 km) from x = 9.5 at 0.3 km: refused.
        let waypoints = [
            Point3::new(0.5, 0.5, 0.6),
            Point3::new(4.2, 0.5, 0.6),
            Point3::new(6.5, 0.5, 0.3),
        ];
        let s = settings(VehicleKind::FixedWing, MissionEnd::Land);
        let home = Point3::new(0.5, 0.5, 0.1);
        let flight = plan_flight(&s, home, &waypoints, &t, HeightLookup::Cell, 0.05);
        let f = flight.unwrap();
        let (leg, c) = f.failing_leg().unwrap();
        assert!(matches!(leg.kind, LegKind::Landing | LegKind::Transit));
        assert!(c.margin < 0.0);
    }

    #[test]
    fn a_mission_table_round_trips_and_a_default_one_is_left_out() {
        let text = "[mission]\nvehicle = \"vtol\"\nfirmware = \"ardupilot\"\nhome = [1.0, 2.0]\n\
                    home_altitude = 0.3\nend = \"loiter\"\nloiter_radius = 0.1\n\
                    altitude_frame = \"terrain\"\n";
        let scenario = crate::Scenario::from_toml_str(text).unwrap();
        assert_eq!(scenario.mission.home, Some([1.0, 2.0]));
        let again = crate::Scenario::from_toml_str(&scenario.to_toml_string().unwrap()).unwrap();
        assert_eq!(again.mission, scenario.mission);
        assert!(scenario.validate().is_ok());
        let paper = crate::Scenario::paper().to_toml_string().unwrap();
        assert!(!paper.contains("mission"));
        let error = crate::Scenario::from_toml_str("[mission]\nhome = [1.0, 2.0, 3.0]\n")
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("expected 2 numbers [x, y], found 3"),
            "{error}"
        );
    }

    #[test]
    fn bad_mission_fields_name_themselves() {
        let uav = UavLimits::default();
        let cases: [(MissionTable, &str); 5] = [
            (
                MissionTable {
                    cruise_speed: Some(0.0),
                    ..Default::default()
                },
                "mission.cruise_speed",
            ),
            (
                MissionTable {
                    hover_speed: Some(4.0),
                    ..Default::default()
                },
                "mission.hover_speed",
            ),
            (
                MissionTable {
                    takeoff: Some(TakeoffKind::Vertical),
                    ..Default::default()
                },
                "mission.takeoff",
            ),
            (
                MissionTable {
                    climb_angle: Some(1.0),
                    ..Default::default()
                },
                "mission.climb_angle",
            ),
            (
                MissionTable {
                    altitude_frame: AltitudeFrame::Terrain,
                    ..Default::default()
                },
                "mission.altitude_frame",
            ),
        ];
        for (table, name) in cases {
            match table.validate(&uav) {
                Err(TrajectoryError::InvalidField { field, .. })
                | Err(TrajectoryError::InvalidOption { field, .. }) => assert_eq!(field, name),
                other => panic!("{name}: {other:?}"),
            }
        }
        let t = terrain();
        let below = MissionTable {
            home_altitude: Some(0.0),
            ..Default::default()
        };
        let start = Point3::new(1.5, 1.5, 0.6);
        assert!(matches!(
            resolve_home(&below, &start, &t, HeightLookup::Cell),
            Err(TrajectoryError::InvalidField { field, .. }) if field == "mission.home_altitude"
        ));
        let outside = MissionTable {
            home: Some([20.0, 1.0]),
            ..Default::default()
        };
        assert!(matches!(
            resolve_home(&outside, &start, &t, HeightLookup::Cell),
            Err(TrajectoryError::InvalidOption { field, .. }) if field == "mission.home"
        ));
    }
}
