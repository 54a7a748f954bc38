//! QGroundControl `.plan` missions (and the MAVLink items the QGC WPL 110 writer shares):
//! a chosen trajectory's [`Flight`](skyfront_trajectory::flight::Flight) as MAVLink mission
//! items of the MAVLink common message set, with the vehicle and firmware, speeds, home on
//! the ground, and a geofence ([`Geofence`]: the planning space as an inclusion polygon, and
//! any exclusion polygons and circles a caller adds).
//!
//! The keys and values follow QGroundControl's own loader (`src/MissionManager`:
//! `PlanMasterController` `fileType` "Plan" and `version` 1; `MissionController` mission
//! `version` 2 with `firmwareType`, `vehicleType`, `cruiseSpeed`, `hoverSpeed`,
//! `globalPlanAltitudeMode`, `items`, `plannedHomePosition`; `MissionItem::save` for a
//! `SimpleItem`'s `type`, `frame`, `command`, `autoContinue`, `doJumpId`, `params`;
//! `SimpleMissionItem` for `Altitude`, `AltitudeMode`, `AMSLAltAboveTerrain`;
//! `GeoFenceController` `version` 2, `polygons`, `circles`; `QGCFencePolygon` `inclusion`,
//! `polygon` (`[latitude, longitude]` vertices, not closed), `version` 1; `QGCFenceCircle`
//! `inclusion` and `circle` `{center, radius}`; `RallyPointController` `version` 2, `points`).

use std::io::Write;

use serde_json::{Value, json};
use skyfront_trajectory::flight::{
    AltitudeFrame, Firmware, FlightItem, MissionSettings, VehicleKind,
};

use crate::airspace::{ZoneOutline, ZoneShape};
use crate::error::{MissionError, Result};
use crate::flight::{FlightOutcome, FlightReport};
use crate::geo::Placement;
use crate::result::PlanResult;

/// MAVLink `MAV_CMD` values of the common message set (common.xml).
pub mod mav_cmd {
    /// `MAV_CMD_NAV_WAYPOINT`.
    pub const NAV_WAYPOINT: u32 = 16;
    /// `MAV_CMD_NAV_LOITER_UNLIM`.
    pub const NAV_LOITER_UNLIM: u32 = 17;
    /// `MAV_CMD_NAV_RETURN_TO_LAUNCH`.
    pub const NAV_RETURN_TO_LAUNCH: u32 = 20;
    /// `MAV_CMD_NAV_LAND`.
    pub const NAV_LAND: u32 = 21;
    /// `MAV_CMD_NAV_TAKEOFF`.
    pub const NAV_TAKEOFF: u32 = 22;
    /// `MAV_CMD_NAV_VTOL_TAKEOFF`.
    pub const NAV_VTOL_TAKEOFF: u32 = 84;
    /// `MAV_CMD_NAV_VTOL_LAND`.
    pub const NAV_VTOL_LAND: u32 = 85;
    /// `MAV_CMD_DO_CHANGE_SPEED`.
    pub const DO_CHANGE_SPEED: u32 = 178;
    /// `MAV_CMD_DO_LAND_START`.
    pub const DO_LAND_START: u32 = 189;
}

/// MAVLink `MAV_FRAME` values.
pub mod mav_frame {
    /// `MAV_FRAME_GLOBAL`: altitude above mean sea level.
    pub const GLOBAL: u32 = 0;
    /// `MAV_FRAME_MISSION`: an item without a position.
    pub const MISSION: u32 = 2;
    /// `MAV_FRAME_GLOBAL_RELATIVE_ALT`: altitude above home.
    pub const GLOBAL_RELATIVE_ALT: u32 = 3;
    /// `MAV_FRAME_GLOBAL_TERRAIN_ALT`: altitude above the terrain.
    pub const GLOBAL_TERRAIN_ALT: u32 = 10;
}

/// `MAV_TYPE` of a vehicle kind: `MAV_TYPE_QUADROTOR` (2), `MAV_TYPE_FIXED_WING` (1), and for
/// a VTOL `MAV_TYPE_VTOL_QUADROTOR` (20), the type QGroundControl itself uses for its VTOL
/// class (`MissionCommandTree::_baseVehicleType`, `AppSettings`).
#[must_use]
pub fn mav_type(vehicle: VehicleKind) -> u32 {
    match vehicle {
        VehicleKind::Multirotor => 2,
        VehicleKind::FixedWing => 1,
        VehicleKind::Vtol => 20,
    }
}

/// `MAV_AUTOPILOT` of a firmware: `GENERIC` 0, `ARDUPILOTMEGA` 3, `PX4` 12.
#[must_use]
pub fn mav_autopilot(firmware: Firmware) -> u32 {
    match firmware {
        Firmware::Generic => 0,
        Firmware::Ardupilot => 3,
        Firmware::Px4 => 12,
    }
}

/// QGroundControl's `AltitudeMode` of a frame (`QGroundControlQmlGlobal.h`: 1 relative,
/// 2 absolute, 4 terrain frame).
fn qgc_altitude_mode(frame: AltitudeFrame) -> u32 {
    match frame {
        AltitudeFrame::Relative => 1,
        AltitudeFrame::Amsl => 2,
        AltitudeFrame::Terrain => 4,
    }
}

/// The `MAV_FRAME` of a positioned item in an altitude frame.
fn mav_frame_of(frame: AltitudeFrame) -> u32 {
    match frame {
        AltitudeFrame::Amsl => mav_frame::GLOBAL,
        AltitudeFrame::Relative => mav_frame::GLOBAL_RELATIVE_ALT,
        AltitudeFrame::Terrain => mav_frame::GLOBAL_TERRAIN_ALT,
    }
}

/// One MAVLink mission item, as both file formats write it.
#[derive(Debug, Clone, PartialEq)]
pub struct MavlinkItem {
    /// `MAV_CMD`.
    pub command: u32,
    /// `MAV_FRAME`.
    pub frame: u32,
    /// param1 to param4, x (latitude), y (longitude), z (altitude, metres in `frame`); `None`
    /// is NaN ("use the vehicle's default", e.g. its current yaw).
    pub params: [Option<f64>; 7],
    /// Whether the item has a position whose altitude QGroundControl shows.
    pub positioned: bool,
}

/// The MAVLink items of a flyable flight, in order, for `report`'s placement, vehicle and
/// firmware (the mapping is in docs/plan.md, "QGroundControl missions").
///
/// # Errors
/// [`MissionError::NoGeographicOrigin`] for a scenario not placed on the Earth; projection
/// errors.
pub fn mavlink_items(report: &PlanResult, flight: &FlightReport) -> Result<Vec<MavlinkItem>> {
    let placement = Placement::of(report)?.ok_or(MissionError::NoGeographicOrigin)?;
    let settings = &flight.flight.settings;
    let metres = report.map.metres_per_unit;
    let home = flight.flight.home;
    let [.., home_amsl] = placement.to_wgs84([home.x, home.y, home.z])?;
    let frame = mav_frame_of(settings.altitude_frame);
    let vtol = settings.vehicle == VehicleKind::Vtol;
    let position = |at: &skyfront_geometry::Point3<f64>, ground: Option<f64>| -> Result<[f64; 3]> {
        let [longitude, latitude, altitude] = placement.to_wgs84([at.x, at.y, at.z])?;
        let z = match settings.altitude_frame {
            AltitudeFrame::Amsl => altitude,
            AltitudeFrame::Relative => altitude - home_amsl,
            AltitudeFrame::Terrain => (at.z - ground.unwrap_or(at.z)) * metres,
        };
        Ok([latitude, longitude, z])
    };
    let mut items = Vec::with_capacity(flight.flight.items.len());
    for (item, ground) in flight.flight.items.iter().zip(&flight.item_ground) {
        let located = |command: u32, p: [Option<f64>; 4], at| -> Result<MavlinkItem> {
            let [x, y, z] = position(at, *ground)?;
            Ok(MavlinkItem {
                command,
                frame,
                params: [p[0], p[1], p[2], p[3], Some(x), Some(y), Some(z)],
                positioned: true,
            })
        };
        items.push(match item {
            FlightItem::Takeoff { at, pitch } => {
                if vtol {
                    located(
                        mav_cmd::NAV_VTOL_TAKEOFF,
                        [Some(0.0), Some(0.0), Some(0.0), None],
                        at,
                    )?
                } else {
                    let pitch = pitch.map_or(0.0, f64::to_degrees);
                    located(
                        mav_cmd::NAV_TAKEOFF,
                        [Some(pitch), Some(0.0), Some(0.0), None],
                        at,
                    )?
                }
            }
            FlightItem::ChangeSpeed { speed } => MavlinkItem {
                command: mav_cmd::DO_CHANGE_SPEED,
                frame: mav_frame::MISSION,
                // SPEED_TYPE_AIRSPEED (0) for aeroplanes, SPEED_TYPE_GROUNDSPEED (1) for
                // multirotors; throttle -1: no change.
                params: [
                    Some(if settings.vehicle == VehicleKind::Multirotor {
                        1.0
                    } else {
                        0.0
                    }),
                    Some(*speed),
                    Some(-1.0),
                    Some(0.0),
                    Some(0.0),
                    Some(0.0),
                    Some(0.0),
                ],
                positioned: false,
            },
            FlightItem::Waypoint { at } => located(
                mav_cmd::NAV_WAYPOINT,
                [Some(0.0), Some(0.0), Some(0.0), None],
                at,
            )?,
            FlightItem::LandStart => MavlinkItem {
                command: mav_cmd::DO_LAND_START,
                frame: mav_frame::MISSION,
                params: [Some(0.0); 7],
                positioned: false,
            },
            FlightItem::Land { at } => {
                if vtol {
                    located(
                        mav_cmd::NAV_VTOL_LAND,
                        [Some(0.0), Some(0.0), None, None],
                        at,
                    )?
                } else {
                    located(
                        mav_cmd::NAV_LAND,
                        [Some(0.0), Some(0.0), Some(0.0), None],
                        at,
                    )?
                }
            }
            FlightItem::ReturnToLaunch => MavlinkItem {
                command: mav_cmd::NAV_RETURN_TO_LAUNCH,
                frame: mav_frame::MISSION,
                params: [Some(0.0); 7],
                positioned: false,
            },
            FlightItem::Loiter { at, radius } => located(
                mav_cmd::NAV_LOITER_UNLIM,
                [Some(0.0), Some(0.0), Some(radius * metres), None],
                at,
            )?,
        });
    }
    Ok(items)
}

/// A fence polygon in the planning frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FencePolygon {
    /// `true`: the vehicle must stay inside; `false`: outside.
    pub inclusion: bool,
    /// Vertices `[x, y]` (planning frame, scenario unit), not closed.
    pub vertices: Vec<[f64; 2]>,
}

/// A fence circle in the planning frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FenceCircle {
    /// `true`: the vehicle must stay inside; `false`: outside.
    pub inclusion: bool,
    /// Centre `[x, y]` (planning frame, scenario unit).
    pub centre: [f64; 2],
    /// Radius (scenario unit).
    pub radius: f64,
}

/// Adds each zone to `fence` as a QGroundControl exclusion fence: a polygon's exterior ring
/// (its vertices without the closing one: QGroundControl closes it) with
/// [`Geofence::exclude_polygon`], a circle with [`Geofence::exclude_circle`]. QGroundControl
/// fences are two-dimensional and have no holes, so a fence covers its zone's holes and
/// ignores its vertical limits (docs/scenario.md, "Airspace"): it is the stricter of the two.
pub fn exclude_zones(fence: &mut Geofence, zones: &[ZoneOutline]) {
    for zone in zones {
        match &zone.shape {
            ZoneShape::Polygon { exterior, .. } => {
                let open = &exterior[..exterior.len().saturating_sub(1)];
                fence.exclude_polygon(open.to_vec());
            }
            ZoneShape::Circle { centre, radius } => fence.exclude_circle(*centre, *radius),
        }
    }
}

/// The geofence of a `.plan`: polygons and circles in the planning frame. [`Geofence::of`] is
/// the planning space as one inclusion polygon; add exclusion zones (no-fly zones) with
/// [`Geofence::exclude_polygon`] and [`Geofence::exclude_circle`] before writing.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Geofence {
    /// The polygons, in order.
    pub polygons: Vec<FencePolygon>,
    /// The circles, in order.
    pub circles: Vec<FenceCircle>,
}

/// Points per edge of the planning space's fence polygon (its edges are straight in the
/// planning frame; vertices along them keep the fence on them after projection).
pub const FENCE_POINTS_PER_EDGE: usize = 8;

impl Geofence {
    /// The planning space of `report` as one inclusion polygon, counter-clockwise, with
    /// [`FENCE_POINTS_PER_EDGE`] vertices per edge, and its no-go circles
    /// ([`PlanResult::no_go`]) and its no-fly zones ([`exclude_zones`]) as
    /// exclusion circles and polygons.
    #[must_use]
    pub fn of(report: &PlanResult) -> Self {
        let [[x0, x1], [y0, y1]] = report.space;
        let n = FENCE_POINTS_PER_EDGE;
        let lerp = |a: f64, b: f64, k: usize| a + (b - a) * k as f64 / n as f64;
        let mut vertices = Vec::with_capacity(4 * n);
        vertices.extend((0..n).map(|k| [lerp(x0, x1, k), y0]));
        vertices.extend((0..n).map(|k| [x1, lerp(y0, y1, k)]));
        vertices.extend((0..n).map(|k| [lerp(x1, x0, k), y1]));
        vertices.extend((0..n).map(|k| [x0, lerp(y1, y0, k)]));
        let circles = report
            .no_go
            .iter()
            .map(|(_, centre, radius)| FenceCircle {
                inclusion: false,
                centre: *centre,
                radius: *radius,
            })
            .collect();
        let mut fence = Geofence {
            polygons: vec![FencePolygon {
                inclusion: true,
                vertices,
            }],
            circles,
        };
        exclude_zones(&mut fence, &report.map.zones);
        fence
    }

    /// Adds an exclusion polygon (planning frame).
    pub fn exclude_polygon(&mut self, vertices: Vec<[f64; 2]>) {
        self.polygons.push(FencePolygon {
            inclusion: false,
            vertices,
        });
    }

    /// Adds an exclusion circle (planning frame).
    pub fn exclude_circle(&mut self, centre: [f64; 2], radius: f64) {
        self.circles.push(FenceCircle {
            inclusion: false,
            centre,
            radius,
        });
    }

    /// The `geoFence` member of a `.plan`.
    fn to_json(&self, placement: &Placement<'_>, metres: f64) -> Result<Value> {
        let latlon = |[x, y]: [f64; 2]| -> Result<Value> {
            let [longitude, latitude, _] = placement.to_wgs84([x, y, 0.0])?;
            Ok(json!([latitude, longitude]))
        };
        let polygons = self
            .polygons
            .iter()
            .map(|p| {
                let vertices = p
                    .vertices
                    .iter()
                    .map(|v| latlon(*v))
                    .collect::<Result<Vec<_>>>()?;
                Ok(json!({"inclusion": p.inclusion, "polygon": vertices, "version": 1}))
            })
            .collect::<Result<Vec<_>>>()?;
        let circles = self
            .circles
            .iter()
            .map(|c| {
                Ok(json!({
                    "circle": {"center": latlon(c.centre)?, "radius": c.radius * metres},
                    "inclusion": c.inclusion,
                    "version": 1,
                }))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(json!({"circles": circles, "polygons": polygons, "version": 2}))
    }
}

/// The flyable flight of trajectory `index`, or why there is none.
///
/// # Errors
/// [`MissionError::TrajectoryOutOfRange`]; [`MissionError::MissionRefused`] for a refused or
/// unplanned flight.
pub fn flight_of(report: &PlanResult, index: usize) -> Result<&FlightReport> {
    if index >= report.front.len() {
        return Err(MissionError::TrajectoryOutOfRange {
            index,
            len: report.front.len(),
        });
    }
    match report.flights.iter().find(|f| f.index == index) {
        Some(chosen) => match &chosen.outcome {
            FlightOutcome::Flyable(flight) => Ok(flight),
            FlightOutcome::Refused { reason } => Err(MissionError::MissionRefused {
                index,
                reason: reason.clone(),
            }),
        },
        None => Err(MissionError::MissionRefused {
            index,
            reason: "no flight was planned for it (not a chosen trajectory)".to_owned(),
        }),
    }
}

/// A QGroundControl `.plan` mission flying the chosen trajectory `index` of the front, its
/// geofence [`Geofence::of`] the planning space.
///
/// # Errors
/// As [`write_qgroundcontrol_plan_with_fence`].
pub fn write_qgroundcontrol_plan(
    report: &PlanResult,
    index: usize,
    writer: impl Write,
) -> Result<()> {
    write_qgroundcontrol_plan_with_fence(report, index, &Geofence::of(report), writer)
}

/// A QGroundControl `.plan` mission flying the chosen trajectory `index` with `fence`: the
/// items of [`mavlink_items`] as `SimpleItem`s, `firmwareType` and `vehicleType` of the
/// `[mission]` table, `cruiseSpeed` and `hoverSpeed` (a fixed wing's hover speed written as
/// its cruise speed, which QGroundControl does not use for it), home on the ground as
/// `plannedHomePosition` (AMSL), `globalPlanAltitudeMode` of the altitude frame.
///
/// # Errors
/// [`MissionError::NoGeographicOrigin`] for a scenario with neither a `crs` nor a
/// `plan.geographic_origin`; [`flight_of`]'s errors; projection and writer errors.
pub fn write_qgroundcontrol_plan_with_fence(
    report: &PlanResult,
    index: usize,
    fence: &Geofence,
    writer: impl Write,
) -> Result<()> {
    let placement = Placement::of(report)?.ok_or(MissionError::NoGeographicOrigin)?;
    let flight = flight_of(report, index)?;
    let settings: &MissionSettings = &flight.flight.settings;
    let mode = qgc_altitude_mode(settings.altitude_frame);
    let items = mavlink_items(report, flight)?
        .into_iter()
        .enumerate()
        .map(|(k, item)| {
            let mut entry = json!({
                "autoContinue": true,
                "command": item.command,
                "doJumpId": k + 1,
                "frame": item.frame,
                "params": item.params,
                "type": "SimpleItem",
            });
            if item.positioned {
                entry["AMSLAltAboveTerrain"] = Value::Null;
                entry["Altitude"] = json!(item.params[6]);
                entry["AltitudeMode"] = json!(mode);
            }
            entry
        })
        .collect::<Vec<Value>>();
    let home = flight.flight.home;
    let [home_longitude, home_latitude, home_altitude] =
        placement.to_wgs84([home.x, home.y, home.z])?;
    let plan = json!({
        "fileType": "Plan",
        "geoFence": fence.to_json(&placement, report.map.metres_per_unit)?,
        "groundStation": "QGroundControl",
        "mission": {
            "cruiseSpeed": settings.cruise_speed,
            "firmwareType": mav_autopilot(settings.firmware),
            "globalPlanAltitudeMode": mode,
            "hoverSpeed": settings.hover_speed.unwrap_or(settings.cruise_speed),
            "items": items,
            "plannedHomePosition": [home_latitude, home_longitude, home_altitude],
            "vehicleType": mav_type(settings.vehicle),
            "version": 2,
        },
        "rallyPoints": {"points": [], "version": 2},
        "version": 1,
    });
    let mut writer = writer;
    serde_json::to_writer_pretty(&mut writer, &plan)?;
    writer.write_all(b"\n")?;
    writer.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn polygons_and_circles_become_qgroundcontrol_exclusion_fences() {
        let square = ZoneOutline {
            name: "square".into(),
            shape: ZoneShape::Polygon {
                exterior: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0]],
                holes: vec![],
            },
            lower: None,
            upper: Some(0.12),
        };
        let disc = ZoneOutline {
            name: "disc".into(),
            shape: ZoneShape::Circle {
                centre: [0.0, 0.0],
                radius: 0.5,
            },
            lower: None,
            upper: None,
        };
        let mut fence = Geofence::default();
        exclude_zones(&mut fence, &[square, disc]);
        assert_eq!((fence.circles.len(), fence.polygons.len()), (1, 1));
        let polygon = &fence.polygons[0];
        assert!(!polygon.inclusion);
        assert_eq!(
            polygon.vertices,
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            "the open ring"
        );
        let circle = &fence.circles[0];
        assert!(!circle.inclusion);
        assert_eq!((circle.centre, circle.radius), ([0.0, 0.0], 0.5));
    }
}
