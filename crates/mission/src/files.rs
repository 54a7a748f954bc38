//! The data files of a plan: `front.csv`, `front.json`, `trajectories.geojson` (the mission
//! files are [`crate::qgc`]'s and [`crate::wpl`]'s). Each writer takes a [`PlanResult`] and any [`Write`]r, and can be
//! used on its own; [`crate::output`] puts them all on disk atomically. Formats are described
//! in docs/plan.md. Objectives are keyed `E_f1`, `sigma_f1`, ... everywhere
//! ([`objective_keys`]).

use std::io::Write;

use serde::Deserialize;
use serde_json::{Map, Value, json};
use skyfront_geometry::Point3;

use crate::error::{MissionError, Result};
use crate::geo::Placement;
use crate::result::{OBJECTIVE_NAMES, PlanResult, ThreatFootprint, objective_keys};

/// Version of the layout of `front.json` (bumped when a field changes meaning or name): 5 since
/// a `crs` scenario's `scenario` names its resampled terrain by reference (`terrain.source =
/// "resampled"`: the DEM's path, digest and resampling; 4 wrote every height inline), 4 since
/// the budget is counted in generations (`settings.generations`, `settings.stop`,
/// `settings.reserve`, the convergence records' `generation` and `front_size`; 3 wrote
/// `iterations`, `archive_capacity`, `iteration` and `archive_size`), 3 since
/// the waypoints of a `crs` scenario are in its own coordinates (with `crs`, `planning_frame`
/// and `planning_waypoints`; 2 wrote them in the planning frame), 2 since the objective keys
/// are spelled `E_f1` (1 wrote `e_f1`).
pub const FRONT_JSON_FORMAT_VERSION: u32 = 5;

/// `value` as pretty JSON and a final newline.
fn write_json(value: &Value, mut writer: impl Write) -> Result<()> {
    serde_json::to_writer_pretty(&mut writer, value)?;
    writer.write_all(b"\n")?;
    writer.flush()?;
    Ok(())
}

/// The waypoints of a trajectory in the scenario's own coordinates: as planned for a planar
/// scenario, mapped back from the planning frame into the scenario's `crs` (longitude and
/// latitude in degrees, or projected metres; heights unchanged) for a georeferenced one, at
/// full precision, so that `skyfront eval` maps them into the same frame again.
///
/// # Errors
/// Projection errors (not expected inside the planning space).
pub fn scenario_waypoints(report: &PlanResult, waypoints: &[[f64; 3]]) -> Result<Vec<[f64; 3]>> {
    let Some(georeference) = &report.georeference else {
        return Ok(waypoints.to_vec());
    };
    waypoints
        .iter()
        .map(|&[x, y, h]| {
            let p = georeference.to_scenario(&Point3::new(x, y, h))?;
            Ok([p.x, p.y, p.z])
        })
        .collect()
}

/// `front.csv`: a header, then one row per Pareto trajectory: `index`, the six objectives, one
/// 0/1 column per choice (`chosen_<label>`), `terrain_margin_m` (the smallest height above the
/// terrain as the user gave it, metres, [`crate::verify`]; empty if not verified), then the
/// waypoints as `x0, y0, h0, x1, ...` in
/// the scenario's own coordinates ([`scenario_waypoints`]: its unit, or for a scenario with a
/// `crs` its longitude/latitude or projected metres with heights in its unit). Numbers are
/// written in Rust's shortest round-trip form, so a row read back is the same `f64`s.
///
/// # Errors
/// [`MissionError::RaggedTrajectories`], projection errors, the writer's errors.
pub fn write_front_csv(report: &PlanResult, writer: impl Write) -> Result<()> {
    let waypoint_count = report.front.first().map_or(0, |t| t.waypoints.len());
    let mut writer = csv::Writer::from_writer(writer);
    let mut header: Vec<String> = vec!["index".into()];
    header.extend(objective_keys().iter().map(|k| (*k).to_string()));
    header.extend(report.choices.iter().map(|c| format!("chosen_{}", c.label)));
    header.push("terrain_margin_m".into());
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
        row.push(
            report
                .terrain_margin(index)
                .map_or_else(String::new, |m| m.to_string()),
        );
        for point in scenario_waypoints(report, &trajectory.waypoints)? {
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
/// Each trajectory's `waypoints` are in the scenario's own coordinates, as in `front.csv`
/// (`crs` names them; `null` for a planar scenario). For a scenario with a `crs`, `scenario`
/// is the planar problem the optimiser solved (the planning frame, its terrain the DEM by
/// reference: `source = "resampled"`, its path, digest and resampling), `planning_frame`
/// gives that frame's centre, and each trajectory also carries its `planning_waypoints`.
/// [`read_front_scenario`] reads the scenario back.
///
/// # Errors
/// Projection errors, the writer's errors.
pub fn write_front_json(report: &PlanResult, writer: impl Write) -> Result<()> {
    let labels = report.chosen_labels();
    let trajectories = report
        .front
        .iter()
        .zip(&labels)
        .enumerate()
        .map(|(index, (trajectory, chosen))| {
            let mut entry = json!({
                "index": index,
                "objectives": objectives_object(&trajectory.objectives),
                "chosen": chosen,
                "terrain_margin_m": report.terrain_margin(index),
                "waypoints": scenario_waypoints(report, &trajectory.waypoints)?,
            });
            if report.georeference.is_some() {
                entry["planning_waypoints"] = json!(trajectory.waypoints);
            }
            Ok(entry)
        })
        .collect::<Result<Vec<Value>>>()?;
    let (crs, planning_frame) = match &report.georeference {
        Some(g) => {
            let centre = g.frame().centre();
            (
                json!(g.crs().to_string()),
                json!({
                    "projection": "transverse mercator on WGS84, scale 1 on the central meridian",
                    "centre_longitude": centre.x,
                    "centre_latitude": centre.y,
                    "length_unit": report.map.unit_label,
                    "max_scale_error": g.max_scale_error(),
                }),
            )
        }
        None => (Value::Null, Value::Null),
    };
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
        "crs": crs,
        "planning_frame": planning_frame,
        "geographic_origin": report.geographic_origin,
        "choice_rules": report.choice_rules,
        "choices": report.choices,
        "terrain_verification": report.verification.as_ref().map(|v| json!({
            "altitude_check": v.altitude_check,
            "reference": v.reference,
            "step_m": v.step_m,
            "required_m": v.required_m,
        })),
        "trajectories": trajectories,
        "convergence": report.convergence,
        "scenario": report.scenario,
    });
    let mut document = document;
    if !report.flights.is_empty() {
        document["mission"] = json!(report.mission);
        document["missions"] = json!(report.flights);
    }
    write_json(&document, writer)
}

/// The oldest `front.json` layout whose `scenario` [`read_front_scenario`] reads.
pub const OLDEST_FRONT_JSON_FORMAT_VERSION: u32 = 1;

/// The scenario of a `front.json` (parsed), of any format version from
/// [`OLDEST_FRONT_JSON_FORMAT_VERSION`] to [`FRONT_JSON_FORMAT_VERSION`]: the problem the
/// optimiser solved, which [`skyfront_trajectory::TrajectoryProblem::new`] builds again. For a
/// `crs` scenario of format 5 its terrain refers to the DEM file (`terrain.path`, relative to
/// the directory of the scenario file that was planned): set
/// [`Scenario::base_dir`](skyfront_trajectory::Scenario::base_dir) to that directory; a DEM
/// whose content changed since is then refused
/// ([`skyfront_trajectory::TrajectoryError::TerrainChanged`]). Formats 1 to 4 carry the
/// heights inline and need no file.
///
/// # Errors
/// [`MissionError::FrontJson`] for a document that is not a `front.json`, of an unknown
/// format version, or whose scenario does not read.
pub fn read_front_scenario(document: &Value) -> Result<skyfront_trajectory::Scenario> {
    let refused = |reason: String| MissionError::FrontJson { reason };
    if document.get("format").and_then(Value::as_str) != Some("skyfront-plan-front") {
        return Err(refused(
            "not a front.json of skyfront plan (its format is not \"skyfront-plan-front\")"
                .to_owned(),
        ));
    }
    let version = document.get("format_version").and_then(Value::as_u64);
    match version {
        Some(v)
            if (u64::from(OLDEST_FRONT_JSON_FORMAT_VERSION)
                ..=u64::from(FRONT_JSON_FORMAT_VERSION))
                .contains(&v) => {}
        _ => {
            return Err(refused(format!(
                "format version {} is not one this version reads ({} to {})",
                document
                    .get("format_version")
                    .map_or_else(|| "(none)".to_owned(), Value::to_string),
                OLDEST_FRONT_JSON_FORMAT_VERSION,
                FRONT_JSON_FORMAT_VERSION
            )));
        }
    }
    let scenario = document
        .get("scenario")
        .ok_or_else(|| refused("it has no scenario".to_owned()))?;
    skyfront_trajectory::Scenario::deserialize(scenario)
        .map_err(|e| refused(format!("its scenario does not read: {e}")))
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

/// A trajectory's properties and its planning-frame waypoints.
type PropertiedLine<'a> = (Map<String, Value>, &'a [[f64; 3]]);

/// Each trajectory of the front with its properties (index, the six objectives, `chosen`
/// labels, `terrain_margin_m`), in the order of the files.
fn trajectory_properties(report: &PlanResult) -> Vec<PropertiedLine<'_>> {
    let labels = report.chosen_labels();
    report
        .front
        .iter()
        .zip(labels)
        .enumerate()
        .map(|(index, (trajectory, chosen))| {
            let mut properties = Map::new();
            properties.insert("kind".into(), json!("pareto_trajectory"));
            properties.insert("index".into(), json!(index));
            for (key, value) in objective_keys().iter().zip(&trajectory.objectives) {
                properties.insert((*key).to_string(), json!(value));
            }
            properties.insert("chosen".into(), json!(chosen));
            properties.insert(
                "terrain_margin_m".into(),
                json!(report.terrain_margin(index)),
            );
            (properties, trajectory.waypoints.as_slice())
        })
        .collect()
}

/// The properties of one threat extent.
fn threat_properties(threat: &ThreatFootprint, belief: f64, half_extent: f64) -> Value {
    json!({
        "kind": "threat_extent",
        "threat": threat.name,
        "threat_kind": threat.kind,
        "belief_degree": belief,
        "half_extent": half_extent,
    })
}

/// `trajectories.geojson`: an RFC 7946 FeatureCollection in WGS84, `[longitude, latitude,
/// altitude in metres]`, with no `crs` member: one LineString per Pareto trajectory
/// (properties: `kind`, `index`, the six objectives, `chosen` labels, `terrain_margin_m`: the
/// smallest height above the terrain in metres, [`crate::verify`]), Points for start and
/// target, and one Polygon per threat and belief degree (its footprint outline, drawn in the
/// planning frame and mapped vertex by vertex). The scenario must be placed on the Earth
/// ([`Placement::of`]): a `crs`, or a `[plan] geographic_origin`. Altitudes are the
/// scenario's heights in metres: above the DEM's vertical datum for a `crs` scenario, above
/// mean sea level from the origin's altitude for a geographic origin.
///
/// # Errors
/// [`MissionError::NoGeographicOrigin`] for a planar scenario with neither (write
/// [`write_trajectories_planar_json`] instead); projection errors; the writer's errors.
pub fn write_trajectories_geojson(report: &PlanResult, writer: impl Write) -> Result<()> {
    let placement = Placement::of(report)?.ok_or(MissionError::NoGeographicOrigin)?;
    let position = |point: [f64; 3]| -> Result<Value> { Ok(json!(placement.to_wgs84(point)?)) };
    let mut features = Vec::new();
    for (properties, waypoints) in trajectory_properties(report) {
        let coordinates = waypoints
            .iter()
            .map(|p| position(*p))
            .collect::<Result<Vec<_>>>()?;
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "LineString", "coordinates": coordinates},
            "properties": properties,
        }));
    }
    for (name, point) in [("start", report.map.start), ("target", report.map.target)] {
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": position(point)?},
            "properties": {"kind": name},
        }));
    }
    for threat in &report.map.threats {
        for &(belief, half_extent) in &threat.extents {
            // Polygons are 2-D footprints: longitude and latitude only.
            let ring = footprint_outline(threat, half_extent)
                .into_iter()
                .map(|[x, y]| {
                    let [longitude, latitude, _] = placement.to_wgs84([x, y, threat.centre[2]])?;
                    Ok(json!([longitude, latitude]))
                })
                .collect::<Result<Vec<_>>>()?;
            features.push(json!({
                "type": "Feature",
                "geometry": {"type": "Polygon", "coordinates": [ring]},
                "properties": threat_properties(threat, belief, half_extent),
            }));
        }
    }
    // No-fly zones (`[airspace]`), marked `kind = "no_fly_zone"`.
    features.extend(crate::airspace::zone_features(
        &report.map.zones,
        &placement,
    )?);
    write_json(
        &json!({"type": "FeatureCollection", "features": features}),
        writer,
    )
}

/// Version of the layout of `trajectories.planar.json`.
pub const PLANAR_JSON_FORMAT_VERSION: u32 = 1;

/// `trajectories.planar.json`, written instead of `trajectories.geojson` for a planar scenario
/// with no place on the Earth (no `crs`, no `[plan] geographic_origin`): the same lines and
/// outlines in the scenario's planar `[x, y, h]`. It is deliberately not GeoJSON (no `type`
/// members), so that no GIS reads kilometres as degrees:
/// `{"format": "skyfront-planar-trajectories", "format_version", "coordinate_system",
/// "length_unit", "trajectories": [{"properties", "waypoints"}], "start", "target",
/// "threat_extents": [{"properties", "outline"}]}`.
///
/// # Errors
/// The writer's errors.
pub fn write_trajectories_planar_json(report: &PlanResult, writer: impl Write) -> Result<()> {
    let trajectories: Vec<Value> = trajectory_properties(report)
        .into_iter()
        .map(|(properties, waypoints)| json!({"properties": properties, "waypoints": waypoints}))
        .collect();
    let mut threat_extents = Vec::new();
    for threat in &report.map.threats {
        for &(belief, half_extent) in &threat.extents {
            threat_extents.push(json!({
                "properties": threat_properties(threat, belief, half_extent),
                "outline": footprint_outline(threat, half_extent),
            }));
        }
    }
    let mut document = json!({
        "format": "skyfront-planar-trajectories",
        "format_version": PLANAR_JSON_FORMAT_VERSION,
        "coordinate_system": format!(
            "planar: x east, y north, h up, all in {}; not on the Earth (give the scenario a crs \
             or plan.geographic_origin for trajectories.geojson)",
            report.map.unit_label
        ),
        "length_unit": report.map.unit_label,
        "trajectories": trajectories,
        "start": report.map.start,
        "target": report.map.target,
        "threat_extents": threat_extents,
    });
    if !report.map.zones.is_empty() {
        document["no_fly_zones"] = json!(crate::airspace::planar_zones(
            &report.map.zones,
            report.map.metres_per_unit
        ));
    }
    write_json(&document, writer)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::sample_result;

    fn json_of(write: impl FnOnce(&mut Vec<u8>) -> Result<()>) -> Value {
        let mut bytes = Vec::new();
        write(&mut bytes).unwrap();
        serde_json::from_slice(&bytes).unwrap()
    }

    /// Every `type` member anywhere in a JSON document.
    fn type_members(value: &Value) -> usize {
        match value {
            Value::Object(map) => {
                usize::from(map.contains_key("type"))
                    + map.values().map(type_members).sum::<usize>()
            }
            Value::Array(items) => items.iter().map(type_members).sum(),
            _ => 0,
        }
    }

    #[test]
    fn a_planar_scenario_without_a_reference_gets_no_geojson() {
        let report = sample_result(10, false);
        let error = write_trajectories_geojson(&report, Vec::new()).unwrap_err();
        assert!(matches!(error, MissionError::NoGeographicOrigin), "{error}");
        let error = crate::qgc::write_qgroundcontrol_plan(&report, 0, Vec::new()).unwrap_err();
        assert!(matches!(error, MissionError::NoGeographicOrigin), "{error}");
    }

    #[test]
    fn the_planar_file_holds_the_lines_but_nothing_a_gis_reads_as_geojson() {
        let report = sample_result(10, false);
        let planar = json_of(|w| write_trajectories_planar_json(&report, w));
        assert_eq!(type_members(&planar), 0);
        assert_eq!(planar["format"], "skyfront-planar-trajectories");
        let trajectories = planar["trajectories"].as_array().unwrap();
        assert_eq!(trajectories.len(), report.front.len());
        assert_eq!(
            trajectories[3]["waypoints"][1][0].as_f64().unwrap(),
            report.front[3].waypoints[1][0]
        );
        let extents = planar["threat_extents"].as_array().unwrap();
        assert_eq!(extents.len(), report.map.threats.len() * 3);
    }

    #[test]
    fn a_geographic_origin_gives_rfc_7946_wgs84_without_a_crs_member() {
        let report = sample_result(10, true);
        let geojson = json_of(|w| write_trajectories_geojson(&report, w));
        let members: Vec<&String> = geojson.as_object().unwrap().keys().collect();
        assert_eq!(members, ["features", "type"]);
        let features = geojson["features"].as_array().unwrap();
        // Start (0, 0, 0.5 km) is the origin (47 N, 8 E) at 400 m + 500 m.
        let start = features
            .iter()
            .find(|f| f["properties"]["kind"] == "start")
            .unwrap();
        let position = start["geometry"]["coordinates"].as_array().unwrap();
        assert!((position[0].as_f64().unwrap() - 8.0).abs() < 1e-12);
        assert!((position[1].as_f64().unwrap() - 47.0).abs() < 1e-12);
        assert!((position[2].as_f64().unwrap() - 900.0).abs() < 1e-9);
        // Target (100, 100) km north-east: about 1.31 degrees east, 0.9 north.
        let target = features
            .iter()
            .find(|f| f["properties"]["kind"] == "target")
            .unwrap();
        let [longitude, latitude] =
            [0, 1].map(|k| target["geometry"]["coordinates"][k].as_f64().unwrap());
        assert!((9.2..9.5).contains(&longitude) && (47.8..48.0).contains(&latitude));
        // Polygons are closed 2-D rings.
        for polygon in features
            .iter()
            .filter(|f| f["geometry"]["type"] == "Polygon")
        {
            let ring = polygon["geometry"]["coordinates"][0].as_array().unwrap();
            assert!(ring.iter().all(|p| p.as_array().unwrap().len() == 2));
            assert_eq!(ring.first(), ring.last());
        }
    }

    #[test]
    fn a_planar_front_csv_keeps_the_planned_coordinates_bit_for_bit() {
        let report = sample_result(4, false);
        let mut bytes = Vec::new();
        write_front_csv(&report, &mut bytes).unwrap();
        let mut reader = csv::Reader::from_reader(bytes.as_slice());
        let header = reader.headers().unwrap().clone();
        let x1 = header.iter().position(|h| h == "x1").unwrap();
        for (record, trajectory) in reader.records().zip(&report.front) {
            let value: f64 = record.unwrap()[x1].parse().unwrap();
            assert_eq!(value.to_bits(), trajectory.waypoints[1][0].to_bits());
        }
    }
}
