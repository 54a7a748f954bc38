//! The data files of a plan: `front.csv`, `front.json`, `trajectories.geojson` and the
//! QGroundControl missions. Each writer takes a [`PlanResult`] and any [`Write`]r, and can be
//! used on its own; [`crate::output`] puts them all on disk atomically. Formats are described
//! in docs/plan.md. Objectives are keyed `E_f1`, `sigma_f1`, ... everywhere
//! ([`objective_keys`]).

use std::io::Write;

use serde_json::{Map, Value, json};

use crate::error::{MissionError, Result};
use crate::geo::to_wgs84;
use crate::result::{OBJECTIVE_NAMES, PlanResult, ThreatFootprint, objective_keys};

/// Version of the layout of `front.json` (bumped when a field changes meaning or name): 2 since
/// the objective keys are spelled `E_f1` (1 wrote `e_f1`).
pub const FRONT_JSON_FORMAT_VERSION: u32 = 2;

/// `value` as pretty JSON and a final newline.
fn write_json(value: &Value, mut writer: impl Write) -> Result<()> {
    serde_json::to_writer_pretty(&mut writer, value)?;
    writer.write_all(b"\n")?;
    writer.flush()?;
    Ok(())
}

/// `front.csv`: a header, then one row per Pareto trajectory: `index`, the six objectives, one
/// 0/1 column per choice (`chosen_<label>`), then the waypoints as `x0, y0, h0, x1, ...`
/// (scenario unit).
///
/// # Errors
/// [`MissionError::RaggedTrajectories`], the writer's errors.
pub fn write_front_csv(report: &PlanResult, writer: impl Write) -> Result<()> {
    let waypoint_count = report.front.first().map_or(0, |t| t.waypoints.len());
    let mut writer = csv::Writer::from_writer(writer);
    let mut header: Vec<String> = vec!["index".into()];
    header.extend(objective_keys().iter().map(|k| (*k).to_string()));
    header.extend(report.choices.iter().map(|c| format!("chosen_{}", c.label)));
    for point in 0..waypoint_count {
        for axis in ["x", "y", "h"] {
            header.push(format!("{axis}{point}"));
        }
    }
    writer.write_record(&header)?;
    for (index, trajectory) in report.front.iter().enumerate() {
        if trajectory.waypoints.len() != waypoint_count {
            return Err(MissionError::RaggedTrajectories {
                index,
                waypoints: trajectory.waypoints.len(),
                expected: waypoint_count,
            });
        }
        let mut row: Vec<String> = vec![index.to_string()];
        row.extend(trajectory.objectives.iter().map(|v| v.to_string()));
        row.extend(
            report
                .choices
                .iter()
                .map(|c| if c.index == Some(index) { "1" } else { "0" }.to_string()),
        );
        for point in &trajectory.waypoints {
            row.extend(point.iter().map(|v| v.to_string()));
        }
        writer.write_record(&row)?;
    }
    writer.flush()?;
    Ok(())
}

fn objectives_object(objectives: &[f64; 6]) -> Value {
    let mut object = Map::new();
    for (key, value) in objective_keys().iter().zip(objectives) {
        object.insert((*key).to_string(), json!(value));
    }
    Value::Object(object)
}

/// `front.json`: the front with the scenario, seed, settings and version (everything needed to
/// reproduce the run), the choices and the convergence history. No timings, so that the same
/// seed gives the same bytes.
///
/// # Errors
/// The writer's errors.
pub fn write_front_json(report: &PlanResult, writer: impl Write) -> Result<()> {
    let labels = report.chosen_labels();
    let trajectories: Vec<Value> = report
        .front
        .iter()
        .zip(&labels)
        .enumerate()
        .map(|(index, (trajectory, chosen))| {
            json!({
                "index": index,
                "objectives": objectives_object(&trajectory.objectives),
                "chosen": chosen,
                "waypoints": trajectory.waypoints,
            })
        })
        .collect();
    let document = json!({
        "format": "skyfront-plan-front",
        "format_version": FRONT_JSON_FORMAT_VERSION,
        "skyfront_version": report.version,
        "scenario_name": report.scenario_name,
        "seed": report.settings.seed,
        "settings": report.settings,
        "objective_names": OBJECTIVE_NAMES,
        "objective_keys": objective_keys(),
        "length_unit": report.map.unit_label,
        "geographic_origin": report.geographic_origin,
        "choice_rules": report.choice_rules,
        "choices": report.choices,
        "trajectories": trajectories,
        "convergence": report.convergence,
        "scenario": report.scenario,
    });
    write_json(&document, writer)
}

/// Number of vertices of a disc's outline in the GeoJSON threat polygons.
const DISC_VERTICES: usize = 72;

/// The outline of a threat's footprint at half-extent `half_extent`, closed, counter-clockwise.
pub fn footprint_outline(threat: &ThreatFootprint, half_extent: f64) -> Vec<[f64; 2]> {
    let [cx, cy, _] = threat.centre;
    let mut ring: Vec<[f64; 2]> = if threat.kind.is_square() {
        vec![
            [cx - half_extent, cy - half_extent],
            [cx + half_extent, cy - half_extent],
            [cx + half_extent, cy + half_extent],
            [cx - half_extent, cy + half_extent],
        ]
    } else {
        (0..DISC_VERTICES)
            .map(|k| {
                let angle = std::f64::consts::TAU * k as f64 / DISC_VERTICES as f64;
                [
                    cx + half_extent * angle.cos(),
                    cy + half_extent * angle.sin(),
                ]
            })
            .collect()
    };
    if let Some(&first) = ring.first() {
        ring.push(first);
    }
    ring
}

/// `trajectories.geojson`: a FeatureCollection with one LineString per Pareto trajectory
/// (properties: index, the six objectives, `chosen` labels), Points for start and target, and
/// one Polygon per threat and belief degree. Coordinates are `[longitude, latitude, metres above
/// mean sea level]` when the scenario has a geographic origin, otherwise planar
/// `[x, y, h]` in the scenario unit (the collection then says so in its `coordinate_system`
/// member).
///
/// # Errors
/// The writer's errors.
pub fn write_trajectories_geojson(report: &PlanResult, writer: impl Write) -> Result<()> {
    let origin = report.geographic_origin;
    let position = |point: [f64; 3]| -> Value {
        match &origin {
            Some(origin) => json!(to_wgs84(origin, point, report.map.metres_per_unit)),
            None => json!(point),
        }
    };
    let labels = report.chosen_labels();
    let mut features = Vec::new();
    for (index, (trajectory, chosen)) in report.front.iter().zip(&labels).enumerate() {
        let mut properties = Map::new();
        properties.insert("kind".into(), json!("pareto_trajectory"));
        properties.insert("index".into(), json!(index));
        for (key, value) in objective_keys().iter().zip(&trajectory.objectives) {
            properties.insert((*key).to_string(), json!(value));
        }
        properties.insert("chosen".into(), json!(chosen));
        let coordinates: Vec<Value> = trajectory.waypoints.iter().map(|p| position(*p)).collect();
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "LineString", "coordinates": coordinates},
            "properties": properties,
        }));
    }
    for (name, point) in [("start", report.map.start), ("target", report.map.target)] {
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": position(point)},
            "properties": {"kind": name},
        }));
    }
    for threat in &report.map.threats {
        for &(belief, half_extent) in &threat.extents {
            let ring: Vec<Value> = footprint_outline(threat, half_extent)
                .into_iter()
                .map(|[x, y]| {
                    let p = position([x, y, threat.centre[2]]);
                    // Polygons are 2-D footprints: drop the height.
                    match p {
                        Value::Array(mut values) => {
                            values.truncate(2);
                            Value::Array(values)
                        }
                        other => other,
                    }
                })
                .collect();
            features.push(json!({
                "type": "Feature",
                "geometry": {"type": "Polygon", "coordinates": [ring]},
                "properties": {
                    "kind": "threat_extent",
                    "threat": threat.name,
                    "threat_kind": threat.kind,
                    "belief_degree": belief,
                    "half_extent": half_extent,
                },
            }));
        }
    }
    let mut collection = Map::new();
    collection.insert("type".into(), json!("FeatureCollection"));
    if origin.is_none() {
        collection.insert(
            "coordinate_system".into(),
            json!(format!(
                "planar: x east, y north, h up, all in {}; not WGS84",
                report.map.unit_label
            )),
        );
    }
    collection.insert("features".into(), Value::Array(features));
    write_json(&Value::Object(collection), writer)
}

/// MAVLink `MAV_CMD_NAV_WAYPOINT`.
const MAV_CMD_NAV_WAYPOINT: u32 = 16;
/// MAVLink `MAV_FRAME_GLOBAL`: altitude above mean sea level.
const MAV_FRAME_GLOBAL: u32 = 0;
/// QGroundControl's altitude mode "absolute" (AMSL), matching `MAV_FRAME_GLOBAL`.
const QGC_ALTITUDE_MODE_ABSOLUTE: u32 = 2;
/// MAVLink `MAV_TYPE_FIXED_WING`.
const MAV_TYPE_FIXED_WING: u32 = 1;
/// MAVLink `MAV_AUTOPILOT_GENERIC`.
const MAV_AUTOPILOT_GENERIC: u32 = 0;

/// A QGroundControl `.plan` mission flying trajectory `index` of the front: one waypoint item
/// (`MAV_CMD_NAV_WAYPOINT`, frame `MAV_FRAME_GLOBAL`, altitudes above mean sea level) per node,
/// start and target included; the planned home position is the start. Take-off and landing are
/// left to the operator.
///
/// # Errors
/// [`MissionError::NoGeographicOrigin`] without the scenario's `plan.geographic_origin`,
/// [`MissionError::TrajectoryOutOfRange`], the writer's errors.
pub fn write_qgroundcontrol_plan(
    report: &PlanResult,
    index: usize,
    writer: impl Write,
) -> Result<()> {
    let origin = report
        .geographic_origin
        .as_ref()
        .ok_or(MissionError::NoGeographicOrigin)?;
    let trajectory = report
        .front
        .get(index)
        .ok_or(MissionError::TrajectoryOutOfRange {
            index,
            len: report.front.len(),
        })?;
    let items: Vec<Value> = trajectory
        .waypoints
        .iter()
        .enumerate()
        .map(|(k, point)| {
            let [longitude, latitude, altitude] =
                to_wgs84(origin, *point, report.map.metres_per_unit);
            json!({
                "AMSLAltAboveTerrain": null,
                "Altitude": altitude,
                "AltitudeMode": QGC_ALTITUDE_MODE_ABSOLUTE,
                "autoContinue": true,
                "command": MAV_CMD_NAV_WAYPOINT,
                "doJumpId": k + 1,
                "frame": MAV_FRAME_GLOBAL,
                "params": [0, 0, 0, null, latitude, longitude, altitude],
                "type": "SimpleItem",
            })
        })
        .collect();
    let [home_longitude, home_latitude, home_altitude] =
        to_wgs84(origin, report.map.start, report.map.metres_per_unit);
    let plan = json!({
        "fileType": "Plan",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "groundStation": "QGroundControl",
        "mission": {
            "cruiseSpeed": 15,
            "firmwareType": MAV_AUTOPILOT_GENERIC,
            "globalPlanAltitudeMode": QGC_ALTITUDE_MODE_ABSOLUTE,
            "hoverSpeed": 5,
            "items": items,
            "plannedHomePosition": [home_latitude, home_longitude, home_altitude],
            "vehicleType": MAV_TYPE_FIXED_WING,
            "version": 2,
        },
        "rallyPoints": {"points": [], "version": 2},
        "version": 1,
    });
    write_json(&plan, writer)
}
