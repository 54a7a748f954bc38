//! A mission planned in longitude/latitude over a real DEM (matplotlib's Jacksboro fault
//! sample, crates/geometry/tests/fixtures/README.md), end to end through the mission crate:
//! its GIS files are in WGS84 at the right place, every vertex above the DEM plus the minimum
//! clearance, and front.csv is in the scenario's own longitude/latitude.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::ops::ControlFlow;
use std::path::PathBuf;

use skyfront_geometry::{Dem, HeightLookup, Point3, ReadOptions};
use skyfront_mission::{
    OutputFile, PlanConfig, PlanResult, output_files, plan, read_front_scenario,
};
use skyfront_trajectory::flight::ground_height;
use skyfront_trajectory::scenario::AltitudeCheck;
use skyfront_trajectory::{Scenario, TrajectoryProblem};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(name)
}

fn planned() -> (Scenario, PlanResult, Vec<OutputFile>) {
    let mut scenario = Scenario::from_path(fixture("tests/fixtures/jacksboro.toml")).unwrap();
    // Missions are written only for routes that clear the terrain exactly.
    scenario.sampling.altitude_check = AltitudeCheck::Exact;
    let config = PlanConfig {
        population: 30,
        generations: 13,
        seed: 5,
        ..PlanConfig::default()
    };
    let result = plan(&scenario, &config, |_| ControlFlow::Continue(())).unwrap();
    let files = output_files(&result).unwrap();
    (scenario, result, files)
}

/// The output file `name` of `files`.
fn file_of<'a>(files: &'a [OutputFile], name: &str) -> &'a OutputFile {
    files
        .iter()
        .find(|f| f.name == name)
        .unwrap_or_else(|| panic!("{name} is written"))
}

fn json_of(files: &[OutputFile], name: &str) -> serde_json::Value {
    serde_json::from_slice(&file_of(files, name).bytes).unwrap()
}

/// The output file `name` of `files` as text.
#[cfg(feature = "plot")]
fn text_of(files: &[OutputFile], name: &str) -> String {
    String::from_utf8(file_of(files, name).bytes.clone()).unwrap()
}

/// DEM extent in degrees (README of the fixture).
const LONGITUDES: std::ops::RangeInclusive<f64> = -84.41375..=-84.07792;
const LATITUDES: std::ops::RangeInclusive<f64> = 36.44625..=36.73292;

#[test]
fn a_geographic_plan_writes_wgs84_files_above_the_real_dem() {
    let (scenario, result, files) = planned();
    assert!(!result.front.is_empty());
    let names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
    assert!(names.contains(&"trajectories.geojson"), "{names:?}");
    assert!(!names.contains(&"trajectories.planar.json"));
    assert!(names.iter().any(|n| n.starts_with("mission_")), "{names:?}");

    // The DEM read on its own, in degrees and metres: the independent ground truth.
    let dem = Dem::load(
        fixture("../geometry/tests/fixtures/jacksboro_dem.asc"),
        &ReadOptions::default(),
        None,
    )
    .unwrap();
    let clearance_m = scenario.uav.min_altitude * 1000.0;

    let geojson = json_of(&files, "trajectories.geojson");
    assert_eq!(geojson["type"], "FeatureCollection");
    assert!(geojson.get("crs").is_none(), "RFC 7946: no crs member");
    let features = geojson["features"].as_array().unwrap();
    let lines: Vec<&serde_json::Value> = features
        .iter()
        .filter(|f| f["geometry"]["type"] == "LineString")
        .collect();
    assert_eq!(lines.len(), result.front.len());
    let mut vertices = 0;
    for line in &lines {
        for position in line["geometry"]["coordinates"].as_array().unwrap() {
            let [longitude, latitude, altitude] = [0, 1, 2].map(|k| position[k].as_f64().unwrap());
            assert!(LONGITUDES.contains(&longitude) && LATITUDES.contains(&latitude));
            let ground = dem
                .grid()
                .height_at(longitude, latitude, HeightLookup::Cell)
                .unwrap();
            assert!(
                altitude >= ground + clearance_m - 1e-6,
                "vertex ({longitude}, {latitude}) at {altitude} m, ground {ground} m"
            );
            vertices += 1;
        }
    }
    assert!(vertices >= 8 * lines.len());
    // Every trajectory verified against the DEM file in its own CRS before writing: with the
    // default exact check all keep h_min, each margin is in its GeoJSON properties, and it is
    // no more than the margin at any vertex (the vertices are among the samples).
    let verification = result.verification.as_ref().unwrap();
    assert_eq!(verification.altitude_check, "exact");
    assert!(
        verification
            .reference
            .contains("jacksboro_dem.asc in EPSG:4326")
    );
    for (index, line) in lines.iter().enumerate() {
        let margin = line["properties"]["terrain_margin_m"].as_f64().unwrap();
        assert_eq!(Some(margin), result.terrain_margin(index));
        assert!(
            margin >= clearance_m - 1e-6,
            "trajectory {index}: {margin} m"
        );
        assert!(result.is_flyable(index));
        for position in line["geometry"]["coordinates"].as_array().unwrap() {
            let [longitude, latitude, altitude] = [0, 1, 2].map(|k| position[k].as_f64().unwrap());
            let ground = dem
                .grid()
                .height_at(longitude, latitude, HeightLookup::Cell)
                .unwrap();
            assert!(
                margin <= altitude - ground + 1e-6,
                "{margin} {altitude} {ground}"
            );
        }
    }
    // Start and target where the scenario file puts them.
    let start = features
        .iter()
        .find(|f| f["properties"]["kind"] == "start")
        .unwrap();
    let coordinates = &start["geometry"]["coordinates"];
    assert!((coordinates[0].as_f64().unwrap() + 84.37).abs() < 1e-9);
    assert!((coordinates[1].as_f64().unwrap() - 36.47).abs() < 1e-9);
    assert!((coordinates[2].as_f64().unwrap() - 1400.0).abs() < 1e-9);
    // Threat footprints are lon/lat rings around their centres.
    let radar = features
        .iter()
        .find(|f| f["properties"]["threat_kind"] == "radar")
        .unwrap();
    for vertex in radar["geometry"]["coordinates"][0].as_array().unwrap() {
        let (longitude, latitude) = (vertex[0].as_f64().unwrap(), vertex[1].as_f64().unwrap());
        assert!((longitude + 84.27).abs() < 0.2 && (latitude - 36.56).abs() < 0.2);
    }

    // The QGroundControl missions: a take-off first, the planned nodes, a landing last,
    // altitudes AMSL, home on the ground under the start.
    let problem = TrajectoryProblem::new(scenario.clone()).unwrap();
    let start = problem.scenario().start;
    let ground_km = ground_height(problem.terrain(), problem.lookup(), start.x, start.y).unwrap();
    let dem_ground = dem
        .grid()
        .height_at(-84.37, 36.47, HeightLookup::Cell)
        .unwrap();
    let mut written = 0;
    for choice in &result.choices {
        let Some(index) = choice.index else { continue };
        let name = format!("mission_{}.plan", choice.label);
        if !files.iter().any(|f| f.name == name) {
            continue;
        }
        written += 1;
        let mission = json_of(&files, &name);
        let home = mission["mission"]["plannedHomePosition"]
            .as_array()
            .unwrap();
        let home_altitude = home[2].as_f64().unwrap();
        // Home on the DEM's own ground under the start (the DEM file, not the resampled
        // planning grid, which holds each cell's highest DEM height and lies above it here).
        assert!(
            (home_altitude - dem_ground).abs() < 1e-6,
            "{home_altitude} {dem_ground}"
        );
        assert!(
            ground_km * 1000.0 >= dem_ground - 1e-6,
            "{ground_km} {dem_ground}"
        );
        assert_eq!(mission["mission"]["vehicleType"], 1);
        assert_eq!(mission["mission"]["firmwareType"], 12);
        let items = mission["mission"]["items"].as_array().unwrap();
        let commands: Vec<u64> = items
            .iter()
            .map(|i| i["command"].as_u64().unwrap())
            .collect();
        assert_eq!(commands[0], 22, "{commands:?}");
        assert_eq!(commands[1], 178, "{commands:?}");
        assert_eq!(*commands.last().unwrap(), 17, "{commands:?}");
        // A fixed wing climbs out towards node 1, flies nodes 1..N and the target.
        let waypoints = commands.iter().filter(|&&c| c == 16).count();
        assert_eq!(waypoints, result.front[index].waypoints.len() - 1);
        let line = lines[index]["geometry"]["coordinates"].as_array().unwrap();
        assert_eq!(items[2]["params"][4], line[1][1]);
        assert_eq!(items[2]["params"][6], line[1][2]);
        let loiter = items.last().unwrap();
        assert_eq!(loiter["params"][2], 80.0);
        assert_eq!(loiter["params"][6], line.last().unwrap()[2]);
        // The planning space as an inclusion fence.
        let polygon = &mission["geoFence"]["polygons"][0];
        assert_eq!(polygon["inclusion"], true);
        assert!(polygon["polygon"].as_array().unwrap().len() >= 4);
        // The same items in the QGC WPL 110 file, home first.
        let wpl = String::from_utf8(
            file_of(&files, &format!("mission_{}.waypoints", choice.label))
                .bytes
                .clone(),
        )
        .unwrap();
        let rows: Vec<Vec<&str>> = wpl
            .lines()
            .skip(1)
            .map(|l| l.split('\t').collect())
            .collect();
        assert!(wpl.starts_with("QGC WPL 110\n"));
        assert_eq!(rows.len(), items.len() + 1);
        assert!(rows.iter().all(|r| r.len() == 12));
        assert_eq!(rows[0][10].parse::<f64>().unwrap(), home_altitude);
        for (row, item) in rows[1..].iter().zip(items) {
            assert_eq!(
                row[3].parse::<u64>().unwrap(),
                item["command"].as_u64().unwrap()
            );
            if let Some(latitude) = item["params"][4].as_f64() {
                assert_eq!(row[8].parse::<f64>().unwrap(), latitude);
            }
        }
    }
    assert!(written > 0, "no mission was written");
    let front = json_of(&files, "front.json");
    let missions = front["missions"].as_array().unwrap();
    assert_eq!(missions.len(), result.distinct_chosen().len());
    for mission in missions {
        if mission["status"] == "flyable" {
            let low = mission["lowest_above_ground_m"].as_f64().unwrap();
            assert!(low >= scenario.uav.min_altitude * 1000.0 - 1e-6, "{low}");
            let time = mission["flight_time_s"].as_f64().unwrap();
            let length = mission["length_m"].as_f64().unwrap();
            assert!((time * 15.0 - length).abs() < 1e-6 * length);
        }
    }
}

/// The jacksboro fixture with a `[mission]` table.
fn with_mission(table: &str) -> Scenario {
    let path = fixture("tests/fixtures/jacksboro.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text.replace("end = \"loiter\"\n", "");
    let mut scenario = Scenario::from_toml_str(&format!("{text}{table}")).unwrap();
    scenario.base_dir = path.parent().map(PathBuf::from);
    scenario.sampling.altitude_check = AltitudeCheck::Exact;
    scenario
}

#[test]
fn a_multirotor_takes_off_vertically_and_returns_to_launch() {
    let scenario = with_mission(
        "vehicle = \"multirotor\"\nfirmware = \"ardupilot\"\nend = \"rtl\"\naltitude_frame = \"relative\"\n",
    );
    let config = PlanConfig {
        population: 20,
        generations: 5,
        seed: 3,
        ..PlanConfig::default()
    };
    let result = plan(&scenario, &config, |_| ControlFlow::Continue(())).unwrap();
    let files = output_files(&result).unwrap();
    let plan_file = files.iter().find(|f| f.name.ends_with(".plan")).unwrap();
    let mission: serde_json::Value = serde_json::from_slice(&plan_file.bytes).unwrap();
    assert_eq!(mission["mission"]["vehicleType"], 2);
    assert_eq!(mission["mission"]["firmwareType"], 3);
    assert_eq!(mission["mission"]["hoverSpeed"], 5.0);
    let items = mission["mission"]["items"].as_array().unwrap();
    let takeoff = &items[0];
    assert_eq!(
        (takeoff["command"].as_u64(), takeoff["frame"].as_u64()),
        (Some(22), Some(3))
    );
    // Relative to home: the start's 1,400 m AMSL less home's ground.
    let home = mission["mission"]["plannedHomePosition"][2]
        .as_f64()
        .unwrap();
    let climb = takeoff["params"][6].as_f64().unwrap();
    assert!((climb + home - 1400.0).abs() < 1e-6, "{climb} + {home}");
    assert_eq!(items.last().unwrap()["command"], 20);
}

#[test]
fn a_glide_onto_a_step_of_the_dem_is_refused_and_not_written() {
    let scenario = with_mission("end = \"land\"\n");
    let config = PlanConfig {
        population: 20,
        generations: 5,
        seed: 3,
        ..PlanConfig::default()
    };
    let result = plan(&scenario, &config, |_| ControlFlow::Continue(())).unwrap();
    let files = output_files(&result).unwrap();
    assert!(!result.flights.is_empty());
    for flight in &result.flights {
        let skyfront_mission::FlightOutcome::Refused { reason } = &flight.outcome else {
            panic!("{:?}", flight.outcome);
        };
        assert!(reason.contains("landing leg comes"), "{reason}");
        // The place in the scenario's longitude and latitude (the glide ends at the target,
        // -84.12, 36.70), not in the planning frame's kilometres.
        let place = reason
            .split(" at (")
            .nth(1)
            .and_then(|rest| rest.split(')').next())
            .unwrap_or_else(|| panic!("{reason}"));
        let numbers: Vec<f64> = place.split(", ").map(|v| v.parse().unwrap()).collect();
        assert!(reason.contains(") in EPSG:4326, altitude "), "{reason}");
        assert!(reason.ends_with(" m"), "{reason}");
        assert!(
            (numbers[0] + 84.12).abs() < 0.05 && (numbers[1] - 36.70).abs() < 0.05,
            "{reason}"
        );
        assert!(!reason.contains("planning frame"), "{reason}");
    }
    assert!(files.iter().all(|f| !f.name.starts_with("mission_")));
    let front = json_of(&files, "front.json");
    assert_eq!(front["missions"][0]["status"], "refused");
}

#[test]
fn a_chance_constrained_storm_is_an_exclusion_circle_the_route_stays_out_of() {
    let mut scenario = with_mission("end = \"loiter\"\n");
    scenario.chance_constraints.belief = Some(0.5);
    let config = PlanConfig {
        population: 20,
        generations: 5,
        seed: 3,
        ..PlanConfig::default()
    };
    let result = plan(&scenario, &config, |_| ControlFlow::Continue(())).unwrap();
    // The fixture's storm: N(3, 1) km, so Phi^-1(0.5) = 3 km.
    assert_eq!(result.no_go.len(), 1);
    assert!((result.no_go[0].2 - 3.0).abs() < 1e-9);
    let files = output_files(&result).unwrap();
    for flight in &result.flights {
        match &flight.outcome {
            skyfront_mission::FlightOutcome::Refused { reason } => {
                assert!(
                    reason.contains("no-go") || reason.contains("short"),
                    "{reason}"
                )
            }
            skyfront_mission::FlightOutcome::Flyable(report) => {
                let [cx, cy] = result.no_go[0].1;
                for p in &report.flight.path {
                    assert!((p.x - cx).hypot(p.y - cy) >= 3.0);
                }
            }
        }
    }
    if let Some(plan_file) = files.iter().find(|f| f.name.ends_with(".plan")) {
        let mission: serde_json::Value = serde_json::from_slice(&plan_file.bytes).unwrap();
        let circle = &mission["geoFence"]["circles"][0];
        assert_eq!(circle["inclusion"], false);
        assert!((circle["circle"]["radius"].as_f64().unwrap() - 3000.0).abs() < 1e-6);
        let centre = circle["circle"]["center"].as_array().unwrap();
        assert!((centre[0].as_f64().unwrap() - 36.64).abs() < 1e-6);
        assert!((centre[1].as_f64().unwrap() + 84.18).abs() < 1e-6);
    }
}

/// The error of a small plan of `scenario` that is expected to fail (a mission or zone check
/// before the run), as text.
fn early_plan_error(scenario: &Scenario) -> String {
    let config = PlanConfig {
        population: 10,
        generations: 2,
        ..PlanConfig::default()
    };
    plan(scenario, &config, |_| ControlFlow::Continue(()))
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_mission_tables_fail_before_the_run_naming_the_field() {
    for (table, field) in [
        ("cruise_speed = -3.0\n", "mission.cruise_speed"),
        ("hover_speed = 4.0\n", "mission.hover_speed"),
        ("home = [-80.0, 36.5]\n", "mission.home"),
        // Inside the DEM, outside the planning space's terrain.
        ("home = [-84.41, 36.46]\n", "mission.home"),
        ("home_altitude = 0.1\n", "mission.home_altitude"),
        ("altitude_frame = \"terrain\"\n", "mission.altitude_frame"),
    ] {
        let error = early_plan_error(&with_mission(table));
        assert!(error.contains(field), "{table}: {error}");
        // Places in the scenario's longitude and latitude, never the planning frame's.
        assert!(!error.contains("planning frame"), "{table}: {error}");
    }
}

#[test]
fn front_csv_and_front_json_are_in_the_scenarios_longitude_latitude() {
    let (scenario, result, files) = planned();
    let base_dir = scenario.base_dir.clone();
    let csv = file_of(&files, "front.csv");
    let mut reader = csv::Reader::from_reader(csv.bytes.as_slice());
    let header = reader.headers().unwrap().clone();
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    // The georeferenced problem maps the file's coordinates back into the planning frame.
    let problem = TrajectoryProblem::new(scenario).unwrap();
    let georeference = problem.georeference().unwrap();
    for (row, record) in reader.records().enumerate() {
        let record = record.unwrap();
        let value = |name: &str| record[column(name)].parse::<f64>().unwrap();
        let path: Vec<Point3<f64>> = (0..=7)
            .map(|k| {
                let p = Point3::new(
                    value(&format!("x{k}")),
                    value(&format!("y{k}")),
                    value(&format!("h{k}")),
                );
                assert!(
                    LONGITUDES.contains(&p.x) && LATITUDES.contains(&p.y),
                    "{p:?}"
                );
                georeference.to_local(&p).unwrap()
            })
            .collect();
        let evaluation = problem.evaluate_path(&path).unwrap();
        assert!(evaluation.feasible, "row {row}");
        for (k, key) in ["E_f1", "sigma_f1", "E_f2", "sigma_f2", "E_f3", "sigma_f3"]
            .iter()
            .enumerate()
        {
            let stored = value(key);
            let again = evaluation.moments.e_sigma()[k];
            assert!(
                (stored - again).abs() <= 1e-9 * stored.abs().max(1.0),
                "row {row} {key}: {stored} vs {again}"
            );
        }
    }
    let front = json_of(&files, "front.json");
    assert_eq!(front["crs"], "EPSG:4326");
    assert!(front["planning_frame"]["max_scale_error"].as_f64().unwrap() < 1e-5);
    let first = &front["trajectories"][0];
    assert!((first["waypoints"][0][0].as_f64().unwrap() + 84.37).abs() < 1e-9);
    assert_eq!(
        first["planning_waypoints"][0][0].as_f64().unwrap(),
        result.front[0].waypoints[0][0]
    );

    // Format 5: the scenario the optimiser solved names the DEM by reference (its path as
    // given, digest, resampling), no height inline, and reads back into the same problem.
    assert_eq!(front["format_version"], 5);
    let terrain = &front["scenario"]["terrain"];
    assert_eq!(terrain["source"], "resampled");
    assert!(terrain.get("heights").is_none());
    assert!(terrain["digest"].as_str().unwrap().starts_with("fnv1a64:"));
    let planning: Vec<Point3<f64>> = first["planning_waypoints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            Point3::new(
                p[0].as_f64().unwrap(),
                p[1].as_f64().unwrap(),
                p[2].as_f64().unwrap(),
            )
        })
        .collect();
    let same_objectives = |problem: &TrajectoryProblem| {
        let again = problem.evaluate_path(&planning).unwrap().moments.e_sigma();
        for (value, stored) in again.iter().zip(&result.front[0].objectives) {
            assert!((value - stored).abs() <= 1e-12 * stored.abs().max(1.0));
        }
    };
    let mut stored = read_front_scenario(&front).unwrap();
    stored.base_dir.clone_from(&base_dir);
    let rebuilt = TrajectoryProblem::new(stored).unwrap();
    same_objectives(&rebuilt);
    // Format 4 carried the heights inline: still read, and the same problem without the DEM.
    let mut old = front.clone();
    old["format_version"] = 4.into();
    old["scenario"]["terrain"] = serde_json::json!({
        "source": "inline",
        "lookup": terrain["lookup"],
        "grid": rebuilt.terrain().spec(),
        "heights": rebuilt.terrain().heights(),
    });
    same_objectives(&TrajectoryProblem::new(read_front_scenario(&old).unwrap()).unwrap());
    // Not a front.json, or a format this version does not know: refused, saying which.
    let mut newer = front.clone();
    newer["format_version"] = 6.into();
    let message = read_front_scenario(&newer).unwrap_err().to_string();
    assert!(message.contains("format version 6"), "{message}");
    let mut other = front.clone();
    other["format"] = "skyfront-planar-trajectories".into();
    assert!(read_front_scenario(&other).is_err());
}

#[cfg(feature = "plot")]
#[test]
fn the_map_of_a_geographic_plan_has_longitude_latitude_axes() {
    let (_, _, files) = planned();
    let svg = text_of(&files, "map.svg");
    assert!(svg.contains("longitude (degrees east, EPSG:4326)"));
    assert!(svg.contains("latitude (degrees north, EPSG:4326)"));
    // Graticule labels: meridians every 0.05 degrees across the 0.31-degree space.
    assert!(
        svg.contains("-84.30\u{b0}") && svg.contains("36.60\u{b0}"),
        "labels"
    );
    assert!(!svg.contains(">x (km, east)<"));
}

/// A scenario in UTM metres (zone 33 N) over the synthetic UTM fixture of skyfront-geometry.
#[test]
fn a_utm_plan_writes_utm_metres_in_front_csv_and_wgs84_in_the_geojson() {
    let scenario = Scenario::from_toml_str(&format!(
        r#"
crs = "EPSG:32633"
start = [500100.0, 4098700.0, 1.7]
target = [501800.0, 4099900.0, 1.7]
nodes = 2
[uav]
min_segment_length = 0.1
[threats]
[terrain]
source = "file"
path = "{}"
crs = "EPSG:32633"
"#,
        fixture("../geometry/tests/fixtures/dem_int16_strips.tif").display()
    ))
    .unwrap();
    let config = PlanConfig {
        population: 20,
        generations: 6,
        seed: 2,
        ..PlanConfig::default()
    };
    let result = plan(&scenario, &config, |_| ControlFlow::Continue(())).unwrap();
    let files = output_files(&result).unwrap();
    let csv = file_of(&files, "front.csv");
    let mut reader = csv::Reader::from_reader(csv.bytes.as_slice());
    let header = reader.headers().unwrap().clone();
    let x0 = header.iter().position(|h| h == "x0").unwrap();
    let record = reader.records().next().unwrap().unwrap();
    let (x, y): (f64, f64) = (record[x0].parse().unwrap(), record[x0 + 1].parse().unwrap());
    assert!((x - 500_100.0).abs() < 1e-6 && (y - 4_098_700.0).abs() < 1e-6);
    // UTM 33 N: easting 500 km is the central meridian 15 E; northing 4098.7 km is about 37 N.
    let geojson = json_of(&files, "trajectories.geojson");
    let start = geojson["features"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["properties"]["kind"] == "start")
        .unwrap();
    let [longitude, latitude] =
        [0, 1].map(|k| start["geometry"]["coordinates"][k].as_f64().unwrap());
    assert!((longitude - 15.0).abs() < 0.01 && (36.9..37.1).contains(&latitude));
    #[cfg(feature = "plot")]
    {
        let svg = text_of(&files, "map.svg");
        assert!(
            svg.contains("easting (m, EPSG:32633)") && svg.contains("northing (m, EPSG:32633)")
        );
    }
}

/// Issue 23: the Jacksboro mission with a no-fly polygon from a GeoJSON file across the
/// straight line from start to target, and an inline circle off it. No trajectory of the
/// Pareto set enters the polygon, checked without the planner's frame: each planned segment,
/// mapped to WGS84 and split into 200 pieces, is tested against the file's polygon in
/// longitude/latitude with `geo`'s point-in-polygon. The zones are in the GeoJSON, the map
/// and each mission's geofence.
#[test]
fn a_zone_across_the_straight_line_is_never_entered_and_is_in_every_output() {
    use geo::{Contains, Coord, LineString, Polygon};
    let mut scenario = Scenario::from_path(fixture("tests/fixtures/jacksboro.toml")).unwrap();
    scenario.airspace.file = Some(fixture("tests/fixtures/jacksboro_zones.geojson"));
    scenario.airspace.zones = vec![skyfront_trajectory::airspace::ZoneSpec {
        name: "stadium".to_owned(),
        circle: Some(skyfront_trajectory::airspace::CircleSpec {
            centre: [-84.16, 36.52],
            radius: 1.5,
        }),
        ..Default::default()
    }];
    let problem = TrajectoryProblem::new(scenario.clone()).unwrap();
    assert_eq!(problem.zone_names(), ["stadium", "range control"]);
    // The straight line crosses the polygon.
    let (start, target) = (problem.scenario().start, problem.scenario().target);
    assert!(problem.airspace().total_length_inside(&start, &target) > 1.0);

    let config = PlanConfig {
        population: 30,
        generations: 13,
        seed: 5,
        ..PlanConfig::default()
    };
    let result = plan(&scenario, &config, |_| ControlFlow::Continue(())).unwrap();
    assert!(!result.front.is_empty());

    let text = std::fs::read_to_string(fixture("tests/fixtures/jacksboro_zones.geojson")).unwrap();
    let file: serde_json::Value = serde_json::from_str(&text).unwrap();
    let ring: Vec<Coord<f64>> = file["features"][0]["geometry"]["coordinates"][0]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| Coord {
            x: p[0].as_f64().unwrap(),
            y: p[1].as_f64().unwrap(),
        })
        .collect();
    let polygon = Polygon::new(LineString::new(ring), vec![]);
    let georeference = result.georeference.as_ref().unwrap();
    for trajectory in &result.front {
        for pair in trajectory.waypoints.windows(2) {
            for k in 0..=200 {
                let t = f64::from(k) / 200.0;
                let p = Point3::new(
                    pair[0][0] + t * (pair[1][0] - pair[0][0]),
                    pair[0][1] + t * (pair[1][1] - pair[0][1]),
                    0.0,
                );
                let g = georeference.to_wgs84(&p).unwrap();
                assert!(
                    !polygon.contains(&Coord { x: g.x, y: g.y }),
                    "a Pareto trajectory enters the zone at ({}, {})",
                    g.x,
                    g.y
                );
            }
        }
        let path: Vec<Point3<f64>> = trajectory
            .waypoints
            .iter()
            .map(|p| Point3::new(p[0], p[1], p[2]))
            .collect();
        assert!(problem.evaluate_path(&path).unwrap().feasible);
    }

    let files = output_files(&result).unwrap();
    let geojson = json_of(&files, "trajectories.geojson");
    let zones: Vec<&serde_json::Value> = geojson["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["properties"]["kind"] == "no_fly_zone")
        .collect();
    assert_eq!(zones.len(), 2);
    assert_eq!(zones[1]["properties"]["name"], "range control");
    assert_eq!(zones[0]["properties"]["shape"], "circle");
    let mission = files
        .iter()
        .find(|f| f.name.starts_with("mission_") && f.name.ends_with(".plan"))
        .unwrap();
    let plan_json: serde_json::Value = serde_json::from_slice(&mission.bytes).unwrap();
    let fence = &plan_json["geoFence"];
    // The planning space (inclusion) first, then the zone; the zone circle.
    assert_eq!(fence["polygons"].as_array().unwrap().len(), 2);
    assert_eq!(fence["circles"].as_array().unwrap().len(), 1);
    assert_eq!(fence["polygons"][0]["inclusion"], true);
    assert_eq!(fence["polygons"][1]["inclusion"], false);
    assert_eq!(fence["circles"][0]["inclusion"], false);
    assert_eq!(fence["circles"][0]["circle"]["radius"], 1500.0);
    // [latitude, longitude], the file's first vertex to within the densification.
    let first = &fence["polygons"][1]["polygon"][0];
    assert!((first[0].as_f64().unwrap() - 36.55445).abs() < 1e-6);
    assert!((first[1].as_f64().unwrap() + 84.21881).abs() < 1e-6);
    #[cfg(feature = "plot")]
    {
        let svg = text_of(&files, "map.svg");
        assert!(svg.contains("range control") && svg.contains("stadium"));
    }
}

/// The legs the optimiser did not plan are checked against the no-fly zones too: a
/// multirotor that returns to launch flies straight from the target back home, across the
/// zone file's polygon (which lies across the straight line, from the ground up, so the
/// planned routes go around it); every such mission is refused and none is written.
#[test]
fn a_return_to_launch_across_a_no_fly_zone_is_refused_and_not_written() {
    let mut scenario = with_mission("vehicle = \"multirotor\"\nend = \"rtl\"\n");
    scenario.airspace.file = Some(fixture("tests/fixtures/jacksboro_zones.geojson"));
    let problem = TrajectoryProblem::new(scenario.clone()).unwrap();
    let (start, target) = (problem.scenario().start, problem.scenario().target);
    let back = Point3::new(start.x, start.y, target.z);
    assert!(problem.airspace().total_length_inside(&target, &back) > 1.0);
    let config = PlanConfig {
        population: 20,
        generations: 5,
        seed: 3,
        ..PlanConfig::default()
    };
    let result = plan(&scenario, &config, |_| ControlFlow::Continue(())).unwrap();
    assert!(!result.flights.is_empty());
    for flight in &result.flights {
        match &flight.outcome {
            skyfront_mission::flight::FlightOutcome::Refused { reason } => {
                assert!(reason.contains("no-fly zone"), "{reason}");
            }
            skyfront_mission::flight::FlightOutcome::Flyable(_) => {
                panic!("mission {} flies across the zone", flight.label)
            }
        }
    }
    let files = output_files(&result).unwrap();
    assert!(
        !files.iter().any(|f| f.name.starts_with("mission_")),
        "a refused mission was written"
    );
}

/// A `mission.home` over a no-data cell of the DEM (read with `no_data = "fill_maximum"`) has
/// no known ground: the plan fails before the run, naming the point in the scenario's
/// longitude and latitude (issue 21 item 5), not in the planning frame's kilometres.
#[test]
fn a_home_over_no_data_is_refused_in_the_scenarios_coordinates() {
    let dir = std::env::temp_dir().join(format!("skyfront-home-nodata-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The fixture's DEM with a NODATA_value line and a hole of 5 x 5 cells at columns
    // 40..45, rows 40..45 from the north (xllcorner -84.41375, top 36.73291667, cells of
    // 1/1200 degree): its centre about (-84.37833, 36.69750).
    let source = fixture("../geometry/tests/fixtures/jacksboro_dem.asc");
    let text = std::fs::read_to_string(&source).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    lines.insert(5, "NODATA_value -9999".to_owned());
    for line in &mut lines[6 + 40..6 + 45] {
        let mut cells: Vec<String> = line.split_whitespace().map(str::to_owned).collect();
        for cell in &mut cells[40..45] {
            *cell = "-9999".to_owned();
        }
        *line = cells.join(" ");
    }
    std::fs::write(dir.join("holed.asc"), lines.join("\n") + "\n").unwrap();
    std::fs::copy(
        fixture("../geometry/tests/fixtures/jacksboro_dem.prj"),
        dir.join("holed.prj"),
    )
    .unwrap();
    let mut scenario = with_mission("end = \"loiter\"\nhome = [-84.3783, 36.6975]\n");
    if let skyfront_trajectory::scenario::TerrainSource::File { path, no_data, .. } =
        &mut scenario.terrain
    {
        *path = dir.join("holed.asc");
        *no_data = skyfront_geometry::NoDataPolicy::FillMaximum;
    }
    let error = early_plan_error(&scenario);
    assert!(
        error.contains("mission.home") && error.contains("no-data cell"),
        "{error}"
    );
    assert!(
        error.contains("(-84.3783000, 36.6975000) in EPSG:4326"),
        "{error}"
    );
    assert!(!error.contains("planning frame"), "{error}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A home inside the DEM but in a corner of it that the planning space (left out: the largest
/// rectangle of the frame inside the DEM) trims: refused in the scenario's coordinates, with
/// the way out that applies (not "leave [space] out", which the scenario already does).
#[test]
fn a_home_in_a_trimmed_corner_of_the_whole_dem_names_the_right_way_out() {
    let mut scenario = with_mission("end = \"loiter\"\nhome = [-84.413749, 36.446251]\n");
    scenario.space_extent = skyfront_trajectory::SpaceExtent::Terrain;
    let error = early_plan_error(&scenario);
    assert!(
        error.contains("mission.home")
            && error.contains("(-84.4137490, 36.4462510) in EPSG:4326")
            && error.contains("move it inside that rectangle"),
        "{error}"
    );
    assert!(!error.contains("leave them out"), "{error}");
}

/// A plan over a DEM records the files it read, resolved from the scenario's folder, so that
/// `write_output_dir` never replaces a folder holding one.
#[test]
fn a_plan_records_its_input_files() {
    let (_, result, _) = planned();
    let dem = fixture("tests/fixtures/../../../geometry/tests/fixtures/jacksboro_dem.asc");
    let paths: Vec<&PathBuf> = result.inputs.iter().map(|(path, _)| path).collect();
    assert!(
        paths
            .iter()
            .any(|p| std::fs::canonicalize(p).ok() == std::fs::canonicalize(&dem).ok()),
        "{paths:?}"
    );
    assert!(
        paths
            .iter()
            .any(|p| p.extension().is_some_and(|e| e == "prj")),
        "{paths:?}"
    );
}
