//! Scenarios in longitude/latitude over a real DEM (matplotlib's Jacksboro fault sample, see
//! crates/geometry/tests/fixtures/README.md), planned end to end with NSGA-II.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_geometry::{Crs, Dem, HeightLookup, ReadOptions};
use skyfront_moo::{Nsga2, Nsga2Params, RunStatus, Termination, run};
use skyfront_trajectory::init::{InitialiserParams, initial_population};
use skyfront_trajectory::{Scenario, SpaceExtent, TrajectoryError, TrajectoryProblem};

fn dem_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../geometry/tests/fixtures/jacksboro_dem.asc")
}

/// A scenario over the DEM in longitude/latitude, km heights; `space` and `start` replaceable.
fn scenario_text(space: &str, start: &str) -> String {
    format!(
        r#"
name = "jacksboro"
crs = "EPSG:4326"
start = {start}
target = [-84.12, 36.70, 1.4]
nodes = 6
{space}

[terrain]
source = "file"
path = "{}"
lookup = "cell"

[uav]
max_length = 60.0

[[threats.radars]]
centre = [-84.27, 36.56, 1.0]
radius = {{ type = "normal", e = 4.39, sigma = 1.23 }}
k = 0.94

[[threats.thunderstorms]]
centre = [-84.18, 36.64]
radius = {{ type = "normal", e = 3.0, sigma = 1.0 }}
k = 1.28
"#,
        dem_path().display()
    )
}

fn scenario(space: &str, start: &str) -> skyfront_trajectory::Result<Scenario> {
    Scenario::from_toml_str(&scenario_text(space, start))
}

const SPACE: &str = "[space]\nx = [-84.40, -84.09]\ny = [36.45, 36.72]\nh = [0.0, 3.0]";
const START: &str = "[-84.37, 36.47, 1.4]";

#[test]
fn plans_end_to_end_in_longitude_latitude_above_the_real_dem() {
    let problem = TrajectoryProblem::new(scenario(SPACE, START).unwrap()).unwrap();
    let georeference = problem.georeference().expect("georeferenced");
    assert_eq!(georeference.crs(), Crs::WGS84);
    // The space is about 28 km x 30 km: the frame's length error is far below 1e-4.
    assert!(
        georeference.max_scale_error() < 1e-5,
        "{}",
        georeference.max_scale_error()
    );
    let local = problem.scenario();
    assert!(local.crs.is_none());
    let width = local.space.x[1] - local.space.x[0];
    assert!((27.0..29.0).contains(&width), "{width}");
    // The start maps back to the file's longitude/latitude.
    let back = georeference.to_scenario(&local.start).unwrap();
    assert!(
        (back.x + 84.37).abs() < 1e-9 && (back.y - 36.47).abs() < 1e-9,
        "{back:?}"
    );
    assert_eq!(back.z, 1.4);

    let mut rng = Xoshiro256PlusPlus::seed_from_u64(12);
    let initial =
        initial_population(&problem, 40, &InitialiserParams::default(), &mut rng).unwrap();
    assert!(initial.feasible_count() > 0);
    let mut optimizer = Nsga2::new(Nsga2Params {
        population_size: 40,
        ..Nsga2Params::default()
    })
    .unwrap();
    optimizer.initial_positions = initial.positions;
    let result = run(
        &mut optimizer,
        &problem,
        &mut rng,
        &Termination::Generations(15),
    )
    .unwrap();
    assert_eq!(result.status, RunStatus::Feasible);

    // Independent check on the file itself, in degrees: every vertex of every front member
    // lies on the DEM, above its cell height plus h_min.
    let dem = Dem::load(dem_path(), &ReadOptions::default(), None).unwrap();
    let h_min = local.uav.min_altitude;
    let mut vertices = 0;
    for i in 0..result.front.len() {
        assert!(
            problem
                .evaluate_decision(result.front.variables(i))
                .unwrap()
                .feasible
        );
        for vertex in problem.path_of(result.front.variables(i)).unwrap() {
            let g = georeference.to_wgs84(&vertex).unwrap();
            let ground_m = dem.grid().height_at(g.x, g.y, HeightLookup::Cell).unwrap();
            assert!(
                g.z >= ground_m / 1000.0 + h_min - 1e-12,
                "vertex {g:?} below {ground_m} m + h_min"
            );
            assert!((-84.41375..=-84.0779).contains(&g.x) && (36.446..=36.733).contains(&g.y));
            vertices += 1;
        }
    }
    assert!(vertices >= 8);
}

#[test]
fn leaving_out_the_space_plans_over_the_dem_extent() {
    let s = scenario("[space]\nh = [0.0, 3.0]", START).unwrap();
    assert_eq!(s.space_extent, SpaceExtent::Terrain);
    // Written back without x and y, read back the same.
    let text = s.to_toml_string().unwrap();
    let again = Scenario::from_toml_str(&text).unwrap();
    assert_eq!(again.space_extent, SpaceExtent::Terrain);
    let local = s.localize().unwrap();
    let space = local.scenario.space;
    // 403 cells of 3" at 36.59 N (74.57 m) and 344 of 92.47 m, less the edges' curvature.
    let (width, height) = (space.x[1] - space.x[0], space.y[1] - space.y[0]);
    assert!((29.9..30.06).contains(&width), "{width}");
    assert!((31.7..31.82).contains(&height), "{height}");
    assert_eq!(local.terrain.min_corner().x, space.x[0]);
    // The cell lookup keeps each cell's highest terrain: the maximum survives resampling.
    assert!((local.terrain.max_height() - 1.076).abs() < 1e-12);
    // No [space] table at all: the same.
    let bare = scenario("", START).unwrap();
    assert_eq!(bare.space_extent, SpaceExtent::Terrain);
}

#[test]
fn bad_coordinates_are_errors_naming_the_field_and_the_file() {
    match scenario(SPACE, "[-84.37, 95.0, 1.4]").unwrap().localize() {
        Err(TrajectoryError::InvalidCoordinate { field, .. }) => assert_eq!(field, "start"),
        other => panic!("{other:?}"),
    }
    // Inside the space's degrees but outside the DEM.
    let wide = "[space]\nx = [-84.50, -84.09]\ny = [36.45, 36.72]\nh = [0.0, 3.0]";
    match scenario(wide, START).unwrap().localize() {
        Err(TrajectoryError::OutsideDem { field, file, .. }) => {
            assert_eq!(field, "space");
            assert!(file.ends_with("jacksboro_dem.asc"));
        }
        other => panic!("{other:?}"),
    }
    match scenario("", "[-84.45, 36.47, 1.4]").unwrap().localize() {
        Err(TrajectoryError::OutsideDem { field, .. }) => assert_eq!(field, "start"),
        other => panic!("{other:?}"),
    }
    match scenario(SPACE, "[-84.30, 36.40, 1.4]").unwrap().localize() {
        Err(TrajectoryError::OutsideDem { field, .. }) => assert_eq!(field, "start"),
        other => panic!("{other:?}"),
    }
    let text = scenario_text(SPACE, START).replace("[-84.27, 36.56, 1.0]", "[-84.27, -91.0, 1.0]");
    match Scenario::from_toml_str(&text).unwrap().localize() {
        Err(TrajectoryError::InvalidCoordinate { field, .. }) => {
            assert_eq!(field, "threats.radars[0].centre");
        }
        other => panic!("{other:?}"),
    }
    match scenario("[space]\nx = [-84.40, -84.09]", START) {
        Err(TrajectoryError::InvalidOption { field, .. }) => assert_eq!(field, "space"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn crs_mismatches_are_errors() {
    // A longitude/latitude DEM under a planar scenario would read degrees as lengths.
    let planar = scenario_text(SPACE, START).replace("crs = \"EPSG:4326\"", "");
    match TrajectoryProblem::new(Scenario::from_toml_str(&planar).unwrap()) {
        Err(TrajectoryError::InvalidOption { field, reason }) => {
            assert_eq!(field, "crs");
            assert!(reason.contains("EPSG:4326"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    // A crs that contradicts the .prj sidecar.
    let text = scenario_text(SPACE, START).replace(
        "lookup = \"cell\"",
        "lookup = \"cell\"\ncrs = \"EPSG:32616\"",
    );
    assert!(matches!(
        Scenario::from_toml_str(&text).unwrap().localize(),
        Err(TrajectoryError::Geometry(
            skyfront_geometry::Error::CrsMismatch { .. }
        ))
    ));
    // A georeferenced scenario needs a DEM file.
    let mut paper = Scenario::paper();
    paper.crs = Some(Crs::WGS84);
    match paper.localize() {
        Err(TrajectoryError::InvalidOption { field, .. }) => assert_eq!(field, "terrain.source"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn planar_scenarios_are_unchanged() {
    let local = Scenario::paper().localize().unwrap();
    assert!(local.georeference.is_none());
    assert_eq!(local.scenario, Scenario::paper());
    let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
    assert!(problem.georeference().is_none());
}

/// The synthetic UTM fixture (`dem_int16_strips.tif`, no GeoKeys for its CRS: named in the
/// terrain table) under a scenario in UTM metres and one in longitude/latitude.
fn utm_scenario(crs: &str, start: &str, target: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../geometry/tests/fixtures/dem_int16_strips.tif");
    Scenario::from_toml_str(&format!(
        r#"
crs = "{crs}"
start = {start}
target = {target}
nodes = 2
[uav]
min_segment_length = 0.1
[threats]
[terrain]
source = "file"
path = "{}"
crs = "EPSG:32633"
"#,
        path.display()
    ))
    .unwrap()
}

#[test]
fn a_utm_dem_serves_utm_and_geographic_scenarios() {
    let utm = utm_scenario(
        "EPSG:32633",
        "[500100.0, 4098700.0, 1.7]",
        "[501800.0, 4099900.0, 1.7]",
    );
    let local = utm.localize().unwrap();
    let space = local.scenario.space;
    // UTM's grid metres are 0.9996 ground metres near its central meridian (15 E): the
    // planning frame is in ground km, so the 1920 m wide DEM is 1920 / 0.9996 m wide.
    let width = space.x[1] - space.x[0];
    assert!((width - 1.920 / 0.9996).abs() < 2e-4, "{width}");
    let georeference = local.georeference.unwrap();
    let back = georeference.to_scenario(&local.scenario.start).unwrap();
    assert!((back.x - 500_100.0).abs() < 1e-6 && (back.y - 4_098_700.0).abs() < 1e-6);
    // The same start in longitude/latitude lands on the same frame point.
    let g = georeference.to_wgs84(&local.scenario.start).unwrap();
    let target = georeference.to_wgs84(&local.scenario.target).unwrap();
    let geographic = utm_scenario(
        "EPSG:4326",
        &format!("[{:?}, {:?}, 1.7]", g.x, g.y),
        &format!("[{:?}, {:?}, 1.7]", target.x, target.y),
    );
    let local_g = geographic.localize().unwrap();
    assert!((local_g.scenario.start - local.scenario.start).norm() < 1e-9);
    // Resampled heights are the DEM's (806..1550 m), in km.
    assert!(local.terrain.max_height() <= 1.550 && local.terrain.min_height() >= 0.806);
    assert!(TrajectoryProblem::new(geographic).is_ok());
}

/// What `front.csv` and `skyfront eval` will rely on: a planned path written in the file's
/// longitude/latitude and read back through the georeference evaluates to the same objectives.
#[test]
fn a_path_in_file_coordinates_evaluates_back_to_the_same_objectives() {
    let problem = TrajectoryProblem::new(scenario(SPACE, START).unwrap()).unwrap();
    let georeference = problem.georeference().unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    let initial = initial_population(&problem, 4, &InitialiserParams::default(), &mut rng).unwrap();
    for x in &initial.positions {
        let path = problem.path_of(x).unwrap();
        let written: Vec<_> = path
            .iter()
            .map(|p| georeference.to_scenario(p).unwrap())
            .collect();
        // Printed and parsed as text with full precision, as a CSV would hold it.
        let read: Vec<_> = written
            .iter()
            .map(|p| {
                let text = format!("{:?},{:?},{:?}", p.x, p.y, p.z);
                let v: Vec<f64> = text.split(',').map(|t| t.parse().unwrap()).collect();
                georeference
                    .to_local(&nalgebra::Point3::new(v[0], v[1], v[2]))
                    .unwrap()
            })
            .collect();
        let a = problem.evaluate_path(&path).unwrap();
        let b = problem.evaluate_path(&read).unwrap();
        for (fa, fb) in a.objectives.iter().zip(&b.objectives) {
            assert!((fa - fb).abs() <= 1e-9 * fa.abs().max(1.0), "{fa} vs {fb}");
        }
        assert_eq!(a.feasible, b.feasible);
    }
}
