//! Scenario files: round trips, defaults, and one typed error per kind of bad value.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::type_complexity
)]

use skyfront_trajectory::{Scenario, TrajectoryError, TrajectoryProblem};

fn parse_error(text: &str) -> String {
    match Scenario::from_toml_str(text) {
        Err(TrajectoryError::Parse {
            format: "toml",
            message,
        }) => message,
        other => panic!("expected a parse error, got {other:?}"),
    }
}

fn validation_error(text: &str) -> TrajectoryError {
    Scenario::from_toml_str(text)
        .unwrap()
        .validate()
        .unwrap_err()
}

#[test]
fn paper_round_trips_through_toml_and_json() {
    let paper = Scenario::paper();
    assert_eq!(
        Scenario::from_toml_str(&paper.to_toml_string().unwrap()).unwrap(),
        paper
    );
    assert_eq!(
        Scenario::from_json_str(&paper.to_json_string().unwrap()).unwrap(),
        paper
    );
    paper.validate().unwrap();
}

#[test]
fn the_altitude_check_is_exact_unless_a_file_says_sampled_as_the_paper_does() {
    use skyfront_trajectory::scenario::AltitudeCheck;
    let paper = Scenario::paper();
    assert_eq!(paper.sampling.altitude_check, AltitudeCheck::Sampled);
    // The paper scenario's file states it, so a copy of it keeps the paper's reading.
    let text = paper.to_toml_string().unwrap();
    assert!(text.contains("altitude_check = \"sampled\""), "{text}");
    // A file that leaves [sampling] out gets the exact check.
    let without: String = text
        .lines()
        .filter(|line| !line.starts_with("altitude_check"))
        .map(|line| format!("{line}\n"))
        .collect();
    let parsed = Scenario::from_toml_str(&without).unwrap();
    assert_eq!(parsed.sampling.altitude_check, AltitudeCheck::Exact);
    // So does a file without a [sampling] table (the other fields keep their defaults).
    let mut in_sampling = false;
    let without_table: String = text
        .lines()
        .filter(|line| {
            if line.starts_with('[') {
                in_sampling = *line == "[sampling]";
            }
            !in_sampling
        })
        .map(|line| format!("{line}\n"))
        .collect();
    assert!(!without_table.contains("terrain_checks_per_segment"));
    let parsed = Scenario::from_toml_str(&without_table).unwrap();
    assert_eq!(
        parsed.sampling,
        skyfront_trajectory::scenario::Sampling::default()
    );
    assert_eq!(parsed.sampling.altitude_check, AltitudeCheck::Exact);
    assert_eq!(AltitudeCheck::default().name(), "exact");
}

#[test]
fn paper_values_are_the_papers() {
    let paper = Scenario::paper();
    assert_eq!(paper.nodes, 15);
    assert_eq!(paper.uav.max_length, 212.13);
    assert_eq!(paper.uav.min_segment_length, 1.5);
    assert_eq!(paper.uav.min_altitude, 0.05);
    assert_eq!(paper.threats.len(), 6);
    // Radar II's mean radius is Section 6's 7.54, not Table 3's 7.45.
    let radar_two = &paper.threats.radars[1];
    assert_eq!(radar_two.k, 1.12);
    assert_eq!(
        toml::to_string(&radar_two.radius).unwrap(),
        "type = \"normal\"\ne = 7.54\nsigma = 2.03\n"
    );
    // (100, 100) - (0, 0) at 0.5 km: L_max is 1.5 times the diagonal.
    assert!(((paper.target - paper.start).norm() * 1.5 - 212.13).abs() < 0.01);
}

#[test]
fn missing_fields_take_the_paper_values() {
    let s = Scenario::from_toml_str("nodes = 30\n[uav]\nmax_length = 300.0\n").unwrap();
    assert_eq!(s.nodes, 30);
    assert_eq!(s.uav.max_length, 300.0);
    assert_eq!(s.uav.min_segment_length, 1.5);
    assert_eq!(s.threats, Scenario::paper().threats);
    // A [threats] table lists exactly its threats.
    let s = Scenario::from_toml_str(
        "[[threats.thunderstorms]]\ncentre = [10.0, 20.0]\nradius = { type = \"normal\", e = 3.0, sigma = 1.0 }\nk = 1.0\n",
    )
    .unwrap();
    assert_eq!(s.threats.thunderstorms.len(), 1);
    assert!(s.threats.clouds.is_empty() && s.threats.radars.is_empty());
}

#[test]
fn unknown_keys_are_errors_naming_the_key() {
    assert!(parse_error("colour = 3\n").contains("colour"));
    assert!(parse_error("[uav]\nmax_lenght = 3.0\n").contains("max_lenght"));
    assert!(parse_error("[readings]\ncloud = \"side\"\n").contains("cloud"));
    let storm = "[[threats.thunderstorms]]\ncentre = [1.0, 2.0]\nradius = { type = \"normal\", e = 3.0, sigma = 1.0 }\nk = 1.0\nheight = 2.0\n";
    assert!(parse_error(storm).contains("height"));
    assert!(parse_error("[threats]\nmissiles = []\n").contains("missiles"));
}

/// Typos inside the terrain's grid and surface tables (skyfront-geometry's `GridSpec`,
/// `PeakTerrain`, `GaussianPeak`) are rejected with the key named, not silently ignored.
#[test]
fn unknown_terrain_keys_are_errors_naming_the_key() {
    let paper = Scenario::paper().to_toml_string().unwrap();
    for (key, typo) in [
        ("cell_size_x", "cell_sise_x"),
        ("base_level", "base_levle"),
        ("spread_x", "spred_x"),
    ] {
        assert!(
            paper.contains(&format!("\n{key} = ")),
            "{key} not in the paper TOML"
        );
        let edited = paper.replacen(&format!("\n{key} = "), &format!("\n{typo} = "), 1);
        let message = parse_error(&edited);
        assert!(message.contains(typo), "{typo}: {message}");
    }
}

#[test]
fn bad_distributions_are_parse_errors() {
    let negative_sigma = "[fuel]\nextra = { type = \"normal\", e = 12.31, sigma = -2.17 }\n";
    assert!(parse_error(negative_sigma).contains("sigma"));
    let reversed = "[fuel]\nper_length = { type = \"linear\", a = 7.59, b = 4.36 }\n";
    assert!(parse_error(reversed).contains("a < b"));
    let unknown_family = "[fuel]\nextra = { type = \"gaussian\", e = 1.0, sigma = 1.0 }\n";
    assert!(parse_error(unknown_family).contains("gaussian"));
}

#[test]
fn lognormal_extra_fuel_of_section_6_is_rejected() {
    let e = validation_error("[fuel]\nextra = { type = \"lognormal\", e = 12.31, sigma = 2.17 }\n");
    match e {
        TrajectoryError::UnsupportedDistribution { field, reason } => {
            assert_eq!(field, "fuel.extra");
            assert!(reason.contains("N(12.31, 2.17)"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn start_outside_the_space_is_an_error() {
    let e = validation_error("start = [-1.0, 0.0, 0.5]\n");
    assert!(matches!(
        e,
        TrajectoryError::PointOutsideSpace { field: "start", .. }
    ));
    let e = validation_error("target = [100.0, 100.0, 8.0]\n");
    assert!(matches!(
        e,
        TrajectoryError::PointOutsideSpace {
            field: "target",
            ..
        }
    ));
}

#[test]
fn zero_nodes_is_an_error() {
    let e = validation_error("nodes = 0\n");
    assert!(
        matches!(e, TrajectoryError::InvalidCount { ref field, value: 0, minimum: 1 } if field == "nodes")
    );
}

#[test]
fn max_length_below_the_straight_line_is_an_error() {
    let e = validation_error("[uav]\nmax_length = 141.0\n");
    assert!(
        matches!(e, TrajectoryError::MaxLengthTooShort { max_length, .. } if max_length == 141.0)
    );
    let e = validation_error("[uav]\nmin_segment_length = 20.0\n");
    assert!(
        matches!(e, TrajectoryError::InvalidField { ref field, .. } if field == "uav.min_segment_length")
    );
}

#[test]
fn out_of_range_values_name_their_field() {
    let cases = [
        ("[uav]\nmax_turning_angle = 4.0\n", "uav.max_turning_angle"),
        ("[uav]\nmax_climb_angle = 1.6\n", "uav.max_climb_angle"),
        ("[uav]\nmin_altitude = -0.05\n", "uav.min_altitude"),
        (
            "[uav]\napproach_angle = [1.0, 0.5]\n",
            "uav.approach_angle[1]",
        ),
        ("[space]\nx = [100.0, 0.0]\n", "space.x[1]"),
        ("[space]\nh = [-1.0, 7.0]\n", "space.h[0]"),
        (
            "[readings]\ndistance_floor = 0.0\n",
            "readings.distance_floor",
        ),
        (
            "[[threats.radars]]\ncentre = [1.0, 2.0, 3.0]\nradius = { type = \"normal\", e = 3.0, sigma = 1.0 }\nk = -1.0\n",
            "threats.radars[0].k",
        ),
    ];
    for (text, expected) in cases {
        match validation_error(text) {
            TrajectoryError::InvalidField { field, .. } => assert_eq!(field, expected, "{text}"),
            other => panic!("{text}: {other:?}"),
        }
    }
    let e = validation_error("[sampling]\nthreat_points_per_segment = 0\n");
    assert!(
        matches!(e, TrajectoryError::InvalidCount { ref field, .. } if field == "sampling.threat_points_per_segment")
    );
    let e = validation_error("objectives = [\"E_f1\", \"E_f1\"]\n");
    assert!(
        matches!(e, TrajectoryError::InvalidOption { ref field, .. } if field == "objectives[1]")
    );
    let e = validation_error("[readings]\nradius = \"literal\"\n");
    assert!(
        matches!(e, TrajectoryError::InvalidOption { ref field, .. } if field == "readings.radius")
    );
}

#[test]
fn terrain_checks_happen_when_the_problem_is_built() {
    // The start under the highest peak (22, 62) of the paper terrain.
    let s = Scenario::from_toml_str("start = [22.0, 62.0, 0.5]\n").unwrap();
    assert!(matches!(
        TrajectoryProblem::new(s),
        Err(TrajectoryError::EndpointBelowTerrain { field: "start", .. })
    ));
    let s = Scenario::from_toml_str("[space]\nx = [0.0, 150.0]\n").unwrap();
    assert!(matches!(
        TrajectoryProblem::new(s),
        Err(TrajectoryError::TerrainDoesNotCoverSpace { .. })
    ));
}

#[test]
fn objective_models_set_the_problem_size() {
    use skyfront_moo::Problem;
    let s = Scenario::from_toml_str("objectives = \"expected-value\"\n").unwrap();
    assert_eq!(TrajectoryProblem::new(s).unwrap().num_objectives(), 3);
    let s = Scenario::from_toml_str("objectives = [\"E_f3\", \"sigma_f3\"]\n").unwrap();
    assert_eq!(TrajectoryProblem::new(s).unwrap().num_objectives(), 2);
}

#[test]
fn files_are_read_by_extension() {
    let dir = std::env::temp_dir().join(format!("skyfront-trajectory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let toml_path = dir.join("s.toml");
    std::fs::write(&toml_path, "nodes = 20\n").unwrap();
    let s = Scenario::from_path(&toml_path).unwrap();
    assert_eq!(s.nodes, 20);
    assert_eq!(s.base_dir.as_deref(), Some(dir.as_path()));
    let json_path = dir.join("s.json");
    std::fs::write(&json_path, "{\"nodes\": 21}").unwrap();
    assert_eq!(Scenario::from_path(&json_path).unwrap().nodes, 21);
    assert!(matches!(
        Scenario::from_path(dir.join("s.yaml")),
        Err(TrajectoryError::UnknownFormat { .. })
    ));
    assert!(matches!(
        Scenario::from_path(dir.join("missing.toml")),
        Err(TrajectoryError::Io { .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn terrain_files_are_read_relative_to_the_scenario() {
    use skyfront_geometry::{GridSpec, HeightGrid, LengthUnit, Point2};
    let dir = std::env::temp_dir().join(format!("skyfront-terrain-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("dem")).unwrap();
    let spec = GridSpec {
        columns: 20,
        rows: 20,
        origin: Point2::new(0.0, 0.0),
        cell_size_x: 5000.0,
        cell_size_y: 5000.0,
        unit: LengthUnit::Metre,
    };
    let heights: Vec<f64> = (0..400).map(|i| 100.0 + f64::from(i % 7) * 10.0).collect();
    let grid = HeightGrid::new(spec, heights).unwrap();
    grid.save_asc(dir.join("dem/flat.asc")).unwrap();
    let scenario_path = dir.join("s.toml");
    std::fs::write(
        &scenario_path,
        "[terrain]\nsource = \"file\"\npath = \"dem/flat.asc\"\nunit = \"metre\"\nlookup = \"bilinear\"\n",
    )
    .unwrap();
    let problem = TrajectoryProblem::new(Scenario::from_path(&scenario_path).unwrap()).unwrap();
    // Metres converted to the scenario's kilometres.
    assert_eq!(problem.terrain().columns(), 20);
    assert!((problem.terrain().max_corner().x - 100.0).abs() < 1e-9);
    assert!((problem.terrain().max_height() - 0.16).abs() < 1e-12);
    std::fs::write(
        &scenario_path,
        "[terrain]\nsource = \"file\"\npath = \"dem/flat.xyz\"\n",
    )
    .unwrap();
    assert!(matches!(
        TrajectoryProblem::new(Scenario::from_path(&scenario_path).unwrap()),
        Err(TrajectoryError::UnknownFormat { .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}
