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
    // Named as the DEM's (`terrain.path: ...`), as a planar scenario's DEM errors are.
    assert!(matches!(
        Scenario::from_toml_str(&text).unwrap().localize(),
        Err(TrajectoryError::TerrainFile {
            error: skyfront_geometry::Error::CrsMismatch { .. }
        })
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

/// Issue 21 item 5: the errors of evaluating a path of a georeferenced scenario name its
/// points in the scenario's longitude and latitude, never in the planning frame's kilometres.
#[test]
fn evaluation_errors_name_points_in_the_scenarios_coordinates() {
    use nalgebra::Point3;
    let problem = TrajectoryProblem::new(scenario(SPACE, START).unwrap()).unwrap();
    let g = problem.georeference().unwrap();
    let local = |x: f64, y: f64, h: f64| g.to_local(&Point3::new(x, y, h)).unwrap();
    let (start, target) = (local(-84.37, 36.47, 1.4), local(-84.12, 36.70, 1.4));
    // A node west of the space's terrain.
    let outside = [start, local(-84.50, 36.55, 1.5), target];
    match problem.evaluate_path(&outside).unwrap_err() {
        TrajectoryError::OutsideTerrain {
            x,
            y,
            crs,
            from,
            to,
            ..
        } => {
            assert_eq!((x, y), (-84.5, 36.55));
            assert_eq!(crs, "EPSG:4326");
            // The frame's rectangle mapped back: its corners near the space's own.
            assert!((from[0] + 84.40).abs() < 0.01 && (from[1] - 36.45).abs() < 0.01);
            assert!((to[0] + 84.09).abs() < 0.01 && (to[1] - 36.72).abs() < 0.01);
        }
        other => panic!("{other}"),
    }
    // A start that is not the scenario's.
    let moved = [local(-84.37, 36.48, 1.4), target];
    let message = problem.evaluate_path(&moved).unwrap_err().to_string();
    assert!(
        message.contains("(-84.37, 36.48, 1.4) is not the scenario's start (-84.37, 36.47, 1.4)"),
        "{message}"
    );
    // A node deep underground.
    let buried = [start, local(-84.30, 36.55, -30.5), target];
    let message = problem.evaluate_path(&buried).unwrap_err().to_string();
    assert!(message.contains("(x = -84.3, y = 36.55)"), "{message}");
}

/// Issue 21 item 5: a start inside a no-fly zone of a georeferenced scenario is named in the
/// scenario's longitude and latitude, not in the planning frame's kilometres.
#[test]
fn a_start_inside_a_zone_is_named_in_the_scenarios_coordinates() {
    let text = scenario_text(SPACE, START).replace(
        "[uav]",
        "[[airspace.zones]]\nname = \"home zone\"\ncircle = { centre = [-84.37, 36.47], radius = 0.5 }\n\n[uav]",
    );
    let message = TrajectoryProblem::new(Scenario::from_toml_str(&text).unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("\"home zone\"")
            && message.contains("the start (-84.37, 36.47, 1.4) is inside the zone"),
        "{message}"
    );
}

/// A circle with a bad radius in a georeferenced scenario is refused with the centre and the
/// radius as written, not the planning frame's kilometres (QA of 2026-12-25).
#[test]
fn a_bad_circle_is_named_in_the_scenarios_coordinates() {
    for radius in ["-1.0", "0.0", "-1e300"] {
        let text = scenario_text(SPACE, START).replace(
            "[uav]",
            &format!(
                "[[airspace.zones]]\nname = \"bad\"\ncircle = {{ centre = [-84.2, 36.6], radius = {radius} }}\n\n[uav]"
            ),
        );
        let scenario = Scenario::from_toml_str(&text).unwrap();
        let message = TrajectoryProblem::new(scenario).unwrap_err().to_string();
        let radius = skyfront_geometry::short_number(radius.parse().unwrap());
        assert!(
            message.contains(&format!(
                "invalid circle: centre (-84.2, 36.6), radius {radius}"
            )),
            "{message}"
        );
    }
}

/// The files of a georeferenced scenario that cannot be read name their field (QA of
/// 2026-12-25): an empty `terrain.path` or `airspace.file` is refused as such (the file
/// system said "i/o error on : no such file"), a DEM that is no file carries `terrain.path:`
/// as a planar scenario's does, and a zone file that is no file names the zone file with no
/// `feature 0 ("")`.
#[test]
fn unreadable_files_of_a_georeferenced_scenario_name_their_field() {
    let dem = dem_path().display().to_string();
    let error = |text: String| match Scenario::from_toml_str(&text) {
        Err(e) => e.to_string(),
        Ok(scenario) => TrajectoryProblem::new(scenario).unwrap_err().to_string(),
    };
    let text = scenario_text(SPACE, START);
    let message = error(text.replace(&dem, ""));
    assert!(
        message.contains("invalid terrain.path: is empty"),
        "{message}"
    );
    let message = error(text.replace(&dem, "/dev/zero"));
    assert!(
        message.starts_with("terrain.path: /dev/zero: "),
        "{message}"
    );
    let zones =
        |file: &str| text.replace("[uav]", &format!("[airspace]\nfile = \"{file}\"\n\n[uav]"));
    let message = error(zones(""));
    assert!(
        message.contains("invalid airspace.file: is empty"),
        "{message}"
    );
    let message = error(zones("/dev/zero"));
    assert!(
        message.starts_with("airspace /dev/zero: cannot read the file: ")
            && !message.contains("feature"),
        "{message}"
    );
}

/// A DEM `.asc` of `columns x rows` cells of `cell` (its CRS's unit) from `(x0, y0)`, gently
/// varying heights in metres, with a `.prj` of `prj` beside it when given; in `dir`.
fn write_asc(
    dir: &std::path::Path,
    name: &str,
    (columns, rows): (usize, usize),
    (x0, y0, cell): (f64, f64, f64),
    prj: Option<&str>,
) -> PathBuf {
    use std::fmt::Write as _;
    let mut text = format!(
        "ncols {columns}\nnrows {rows}\nxllcorner {x0:?}\nyllcorner {y0:?}\ncellsize {cell:?}\n"
    );
    for r in 0..rows {
        for c in 0..columns {
            let _ = write!(text, "{} ", 100 + (c + 2 * r) % 7);
        }
        text.push('\n');
    }
    let path = dir.join(format!("{name}.asc"));
    std::fs::write(&path, text).unwrap();
    if let Some(prj) = prj {
        std::fs::write(dir.join(format!("{name}.prj")), prj).unwrap();
    }
    path
}

/// A scenario in `crs` over the DEM at `path` (in `dem_crs` when the file does not say), from
/// 30 % to 70 % of the DEM's WGS84 extent (mapped into `crs`), with `[space] x` and `y` at 20 %
/// and 80 % when `given`, else left out.
fn placed_over(path: &std::path::Path, dem_crs: Option<Crs>, crs: Crs, given: bool) -> Scenario {
    let options = ReadOptions::new(
        skyfront_geometry::LengthUnit::Metre,
        skyfront_geometry::NoDataPolicy::FillMinimum,
    );
    let dem = Dem::load(path, &options, dem_crs).unwrap();
    let e = dem.wgs84_extent().unwrap();
    let to_crs = skyfront_geometry::CrsTransform::new(crs).unwrap();
    let at = |u: f64, v: f64| {
        let p = to_crs
            .from_wgs84(
                e.x_min + u * (e.x_max - e.x_min),
                e.y_min + v * (e.y_max - e.y_min),
            )
            .unwrap();
        (p.x, p.y)
    };
    let ((sx, sy), (tx, ty)) = (at(0.3, 0.3), at(0.7, 0.7));
    let space = if given {
        let ((x0, y0), (x1, y1)) = (at(0.2, 0.2), at(0.8, 0.8));
        format!("[space]\nx = [{x0:?}, {x1:?}]\ny = [{y0:?}, {y1:?}]\nh = [0.0, 3.0]")
    } else {
        "[space]\nh = [0.0, 3.0]".to_owned()
    };
    let terrain_crs = dem_crs.map_or_else(String::new, |c| format!("crs = \"{c}\""));
    Scenario::from_toml_str(&format!(
        r#"
crs = "{crs}"
start = [{sx:?}, {sy:?}, 1.0]
target = [{tx:?}, {ty:?}, 1.0]
nodes = 2
{space}
[uav]
min_segment_length = 0.001
[threats]
[terrain]
source = "file"
path = "{}"
{terrain_crs}
"#,
        path.display()
    ))
    .unwrap()
}

const UTM_33N_PRJ: &str = r#"PROJCS["WGS_1984_UTM_Zone_33N",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["False_Easting",500000.0],PARAMETER["False_Northing",0.0],PARAMETER["Central_Meridian",15.0],PARAMETER["Scale_Factor",0.9996],PARAMETER["Latitude_Of_Origin",0.0],UNIT["Meter",1.0]]"#;
const WGS84_PRJ: &str = r#"GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]]"#;

/// Issue 26 item 3 and issue 21 item 4: a placed scenario over a DEM of any width, height and
/// cell size builds its problem, with `[space]` given and left out (the resampled grid covers
/// the planning space whatever the rounding of its cell size).
#[test]
fn every_dem_size_and_kind_plans_with_the_space_given_or_left_out() {
    let dir = std::env::temp_dir().join(format!("skyfront-georef-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let geographic = Crs::from_epsg(4326).unwrap();
    let utm = Crs::from_epsg(32633).unwrap();
    let mercator = Crs::from_epsg(3857).unwrap();
    let mut cases: Vec<(PathBuf, Option<Crs>, Crs)> = Vec::new();
    // The reported widths (265, 270, 272, 275 failed; 260, 268, 269, 271 worked) of 100 m
    // cells, UTM with a .prj, under a longitude/latitude scenario and a UTM one.
    for columns in [260, 265, 268, 269, 270, 271, 272, 275] {
        let name = format!("utm{columns}");
        let path = write_asc(
            &dir,
            &name,
            (columns, 310),
            (480_000.0, 4_090_000.0, 100.0),
            Some(UTM_33N_PRJ),
        );
        cases.push((path.clone(), None, geographic));
        cases.push((path, None, utm));
    }
    // Small DEMs of 1 arc second (and 3", 30 m, 90 m) cells in every kind: widths and heights
    // swept, longitude/latitude with a .prj, UTM and Web Mercator named by [terrain] crs.
    for (k, (columns, rows)) in [(17, 23), (24, 19), (31, 30), (40, 41), (53, 29)]
        .into_iter()
        .enumerate()
    {
        let arc_second = 1.0 / 3600.0;
        let cell = [arc_second, 3.0 * arc_second][k % 2];
        let path = write_asc(
            &dir,
            &format!("geo{k}"),
            (columns, rows),
            (8.3 + 0.01 * k as f64, 46.7, cell),
            Some(WGS84_PRJ),
        );
        cases.push((path, None, geographic));
        let path = write_asc(
            &dir,
            &format!("utmc{k}"),
            (columns, rows),
            (500_000.0 + 7.0 * k as f64, 5_170_000.0, [30.0, 90.0][k % 2]),
            None,
        );
        cases.push((path.clone(), Some(utm), geographic));
        cases.push((path, Some(utm), utm));
        let path = write_asc(
            &dir,
            &format!("merc{k}"),
            (columns, rows),
            (924_000.0, 5_890_000.0 + 3.0 * k as f64, [30.0, 90.0][k % 2]),
            None,
        );
        cases.push((path, Some(mercator), geographic));
    }
    // The European and French grids (EU-DEM's LAEA Europe, IGN's Lambert-93), named by
    // [terrain] crs, under a longitude/latitude scenario and one in the grid's own metres;
    // 25 m cells about (8.5, 46.5) and (2.35, 48.85).
    for (code, origin) in [
        (3035, (4_260_000.0, 2_660_000.0)),
        (2154, (652_000.0, 6_861_000.0)),
    ] {
        let grid = Crs::from_epsg(code).unwrap();
        let path = write_asc(
            &dir,
            &format!("epsg{code}"),
            (48, 37),
            (origin.0, origin.1, 25.0),
            None,
        );
        cases.push((path.clone(), Some(grid), geographic));
        cases.push((path, Some(grid), grid));
    }
    for (path, dem_crs, crs) in &cases {
        for given in [true, false] {
            let scenario = placed_over(path, *dem_crs, *crs, given);
            let local = scenario.localize().unwrap_or_else(|e| {
                panic!("{} in {crs}, space given {given}: {e}", path.display())
            });
            let space = local.scenario.space;
            let (min, max) = (local.terrain.min_corner(), local.terrain.max_corner());
            assert!(
                min.x <= space.x[0] && min.y <= space.y[0],
                "{}",
                path.display()
            );
            assert!(
                max.x >= space.x[1] && max.y >= space.y[1],
                "{}",
                path.display()
            );
            TrajectoryProblem::from_local(local).unwrap_or_else(|e| {
                panic!("{} in {crs}, space given {given}: {e}", path.display())
            });
        }
    }
    // The project's own fixture with its x and y deleted (the docs' way to plan a whole DEM).
    let fixture =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../mission/tests/fixtures/jacksboro.toml");
    let text: String = std::fs::read_to_string(&fixture)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("x = ") && !l.starts_with("y = "))
        .map(|l| format!("{l}\n"))
        .collect();
    let mut whole = Scenario::from_toml_str(&text).unwrap();
    whole.base_dir = fixture.parent().map(PathBuf::from);
    assert_eq!(whole.space_extent, SpaceExtent::Terrain);
    TrajectoryProblem::from_local(whole.localize().unwrap()).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

/// A start over a no-data cell under `no_data = "fill_maximum"` has no known ground: refused,
/// naming the point in the scenario's coordinates.
#[test]
fn a_start_over_no_data_is_refused() {
    let dir = std::env::temp_dir().join(format!("skyfront-georef-nodata-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = write_asc(&dir, "hole", (40, 40), (8.3, 46.7, 0.001), Some(WGS84_PRJ));
    // Cell (12, 12) (column, row from the south) holds no data: row 27 of the file.
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    lines.insert(5, "NODATA_value -9999".to_owned());
    let row = 6 + (39 - 12);
    let mut cells: Vec<&str> = lines[row].split_whitespace().collect();
    cells[12] = "-9999";
    lines[row] = cells.join(" ");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let mut scenario = placed_over(&path, None, Crs::from_epsg(4326).unwrap(), false);
    scenario.start.x = 8.3 + 12.5 * 0.001;
    scenario.start.y = 46.7 + 12.5 * 0.001;
    if let skyfront_trajectory::scenario::TerrainSource::File { no_data, .. } =
        &mut scenario.terrain
    {
        *no_data = skyfront_geometry::NoDataPolicy::FillMaximum;
    }
    let message = scenario.localize().unwrap_err().to_string();
    assert!(
        message.contains("start") && message.contains("no-data cell"),
        "{message}"
    );
    assert!(message.contains("(8.3125, 46.712"), "{message}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 21 item 7: the planar scenario of a georeferenced one names its terrain by reference
/// (the DEM's path as given, its digest and the resampling), not by a copy of every height;
/// written out and read back (JSON, TOML) it rebuilds the same grid bit for bit from the file;
/// a DEM whose bytes or `.prj` changed since, or a space that no longer resamples to the
/// recorded grid, is refused.
#[test]
fn the_planar_scenario_refers_to_the_dem_and_refuses_a_changed_one() {
    use skyfront_trajectory::scenario::TerrainSource;
    let dir = std::env::temp_dir().join(format!("skyfront-georef-digest-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = write_asc(&dir, "small", (40, 30), (8.3, 46.7, 0.001), Some(WGS84_PRJ));
    let scenario = placed_over(&path, None, Crs::from_epsg(4326).unwrap(), false);
    let local = scenario.localize().unwrap();
    let TerrainSource::Resampled {
        path: recorded,
        digest,
        grid,
        ..
    } = &local.scenario.terrain
    else {
        panic!("{:?}", local.scenario.terrain)
    };
    assert_eq!(recorded, &path);
    assert_eq!(*digest, Dem::digest(&path).unwrap());
    assert!(
        digest.starts_with("fnv1a64:") && digest.len() == 24,
        "{digest}"
    );
    assert_eq!(grid, local.terrain.spec());
    let json = local.scenario.to_json_string().unwrap();
    // A few kB, whatever the grid's size (here 1,200 DEM cells resampled).
    assert!(json.len() < 8_000, "{}", json.len());
    let bits = |heights: &[f64]| heights.iter().map(|h| h.to_bits()).collect::<Vec<_>>();
    let from_json = Scenario::from_json_str(&json).unwrap();
    let from_toml = Scenario::from_toml_str(&local.scenario.to_toml_string().unwrap()).unwrap();
    for again in [&from_json, &from_toml] {
        assert_eq!(again.terrain, local.scenario.terrain);
        let rebuilt = TrajectoryProblem::new(again.clone()).unwrap();
        assert_eq!(
            bits(rebuilt.terrain().heights()),
            bits(local.terrain.heights())
        );
    }
    // The space changed after resampling: another grid, refused.
    let mut wider = from_json.clone();
    wider.space.x[1] -= 0.25 * grid.cell_size_x;
    match TrajectoryProblem::new(wider) {
        Err(TrajectoryError::TerrainChanged { what, .. }) => {
            assert!(what.contains("resamples to"), "{what}");
        }
        other => panic!("{:?}", other.err()),
    }
    // One height changed: refused by its digest, naming both.
    let text = std::fs::read_to_string(&path).unwrap();
    let header_end = text.match_indices('\n').nth(4).unwrap().0 + 1;
    let (header, body) = text.split_at(header_end);
    assert!(body.starts_with("100 "));
    std::fs::write(&path, format!("{header}101 {}", &body[4..])).unwrap();
    let refused = |scenario: &Scenario| match TrajectoryProblem::new(scenario.clone()) {
        Err(e @ TrajectoryError::TerrainChanged { .. }) => e.to_string(),
        other => panic!("{:?}", other.err()),
    };
    let message = refused(&from_json);
    assert!(
        message.contains(digest.as_str())
            && message.contains(&Dem::digest(&path).unwrap())
            && message.contains("small.asc"),
        "{message}"
    );
    // Put back, it is accepted again; a .prj rewritten (the same CRS, other bytes) is not.
    std::fs::write(&path, &text).unwrap();
    TrajectoryProblem::new(from_json.clone()).unwrap();
    std::fs::write(dir.join("small.prj"), format!("{WGS84_PRJ}\n")).unwrap();
    refused(&from_json);
    let _ = std::fs::remove_dir_all(&dir);
}
