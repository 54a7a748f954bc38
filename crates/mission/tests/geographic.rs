//! A mission planned in longitude/latitude over a real DEM (matplotlib's Jacksboro fault
//! sample, crates/geometry/tests/fixtures/README.md), end to end through the mission crate:
//! its GIS files are in WGS84 at the right place, every vertex above the DEM plus the minimum
//! clearance, and front.csv is in the scenario's own longitude/latitude.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::ops::ControlFlow;
use std::path::PathBuf;

use skyfront_geometry::{Dem, HeightLookup, Point3, ReadOptions};
use skyfront_mission::{OutputFile, PlanConfig, PlanResult, output_files, plan};
use skyfront_trajectory::{Scenario, TrajectoryProblem};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(name)
}

fn planned() -> (Scenario, PlanResult, Vec<OutputFile>) {
    let scenario = Scenario::from_path(fixture("tests/fixtures/jacksboro.toml")).unwrap();
    let config = PlanConfig {
        population: 30,
        iterations: 12,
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
    assert!(names.iter().any(|n| n.starts_with("mission_")));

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

    // The QGroundControl missions fly the GeoJSON's vertices, altitudes AMSL.
    for choice in &result.choices {
        let Some(index) = choice.index else { continue };
        let mission = json_of(&files, &format!("mission_{}.plan", choice.label));
        let items = mission["mission"]["items"].as_array().unwrap();
        let line = lines[index]["geometry"]["coordinates"].as_array().unwrap();
        assert_eq!(items.len(), line.len());
        for (item, position) in items.iter().zip(line) {
            assert_eq!(item["frame"], 0);
            assert_eq!(item["AltitudeMode"], 2);
            assert_eq!(item["params"][4], position[1]);
            assert_eq!(item["params"][5], position[0]);
            assert_eq!(item["params"][6], position[2]);
        }
    }
}

#[test]
fn front_csv_and_front_json_are_in_the_scenarios_longitude_latitude() {
    let (scenario, result, files) = planned();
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
        iterations: 5,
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
