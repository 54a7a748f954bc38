//! A hand-made report shaped like a paper run, for the tests of the writers and pictures.

use crate::result::*;
use skyfront_trajectory::decision::paper_choices;

/// A smooth synthetic terrain: a low base and a few Gaussian peaks (km).
fn height(x: f64, y: f64) -> f64 {
    let peaks = [
        (30.0, 60.0, 2.4, 9.0),
        (70.0, 30.0, 1.8, 12.0),
        (55.0, 85.0, 2.6, 8.0),
        (85.0, 70.0, 1.5, 10.0),
    ];
    let mut h = 0.2 + 0.002 * x;
    for (cx, cy, top, width) in peaks {
        let d2 = (x - cx).powi(2) + (y - cy).powi(2);
        h += top * (-d2 / (2.0 * width * width)).exp();
    }
    h
}

/// A report with `front_size` trajectories of 17 waypoints.
pub(crate) fn sample_result(front_size: usize, geographic: bool) -> PlanResult {
    let cells = 100;
    let heights: Vec<Vec<f64>> = (0..cells)
        .map(|row| {
            (0..cells)
                .map(|column| height(column as f64 + 0.5, row as f64 + 0.5))
                .collect()
        })
        .collect();
    let threat = |name: &str, kind, centre: [f64; 3], e: f64, s: f64| ThreatFootprint {
        name: name.to_string(),
        kind,
        centre,
        extents: [0.1, 0.5, 0.9]
            .iter()
            .map(|&a: &f64| {
                let l = (a / (1.0 - a)).ln();
                let r = e + s * 3f64.sqrt() / std::f64::consts::PI * l;
                (
                    a,
                    if kind == ThreatKind::Cloud {
                        r / 2.0
                    } else {
                        r
                    },
                )
            })
            .collect(),
    };
    let threats = vec![
        threat(
            "thunderstorm I",
            ThreatKind::Storm,
            [65.13, 22.19, 0.0],
            5.98,
            2.29,
        ),
        threat(
            "thunderstorm II",
            ThreatKind::Storm,
            [69.85, 76.07, 0.0],
            4.02,
            1.59,
        ),
        threat(
            "cloud I",
            ThreatKind::Cloud,
            [46.04, 53.06, 6.36],
            8.17,
            0.76,
        ),
        threat(
            "cloud II",
            ThreatKind::Cloud,
            [16.70, 89.69, 5.34],
            6.82,
            0.81,
        ),
        threat(
            "radar I",
            ThreatKind::Radar,
            [28.31, 16.25, 6.63],
            4.39,
            1.23,
        ),
        threat(
            "radar II",
            ThreatKind::Radar,
            [83.06, 45.41, 8.46],
            7.54,
            2.03,
        ),
    ];
    let nodes = 15;
    let front: Vec<ParetoTrajectory> = (0..front_size)
        .map(|k| {
            let bend = (k as f64 / front_size.max(2) as f64 - 0.5) * 50.0;
            let waypoints: Vec<[f64; 3]> = (0..nodes + 2)
                .map(|i| {
                    let s = i as f64 / (nodes + 1) as f64;
                    let wobble = bend * (std::f64::consts::PI * s).sin();
                    let x = 100.0 * s + wobble / 2f64.sqrt();
                    let y = 100.0 * s - wobble / 2f64.sqrt();
                    let h = if i == 0 || i == nodes + 1 {
                        0.5
                    } else {
                        height(x, y) + 0.3 + 0.2 * (k % 3) as f64
                    };
                    [x, y, h]
                })
                .collect();
            let spread = k as f64 / front_size.max(1) as f64;
            ParetoTrajectory {
                waypoints,
                objectives: [
                    900.0 + 150.0 * (spread - 0.4).powi(2) * 4.0,
                    240.0 + 10.0 * spread,
                    450.0 + 140.0 * spread,
                    470.0 + 20.0 * (1.0 - spread),
                    750.0 + 50.0 * (1.0 - spread).powi(2),
                    160.0 + 35.0 * spread,
                ],
            }
        })
        .collect();
    let choices = vec![
        ChoiceOutcome {
            label: "7a".into(),
            rule: "weights (0.5, 0.1, 0.1, 0.1, 0.1, 0.1)".into(),
            index: Some(front_size * 2 / 5),
            fitness: Some(0.25),
        },
        ChoiceOutcome {
            label: "7b".into(),
            rule: "weights (0.1, 0.1, 0.5, 0.1, 0.1, 0.1)".into(),
            index: Some(0),
            fitness: Some(0.25),
        },
        ChoiceOutcome {
            label: "7c".into(),
            rule: "weights (0.1, 0.1, 0.1, 0.1, 0.5, 0.1)".into(),
            index: Some(front_size - 1),
            fitness: Some(0.25),
        },
        ChoiceOutcome {
            label: "8a".into(),
            rule: "least E f3 with E f1 <= 1000, E f2 <= 500".into(),
            index: Some(front_size / 5),
            fitness: None,
        },
        ChoiceOutcome {
            label: "8b".into(),
            rule: "least E f1 with E f3 <= 900, E f2 <= 500".into(),
            index: Some(0),
            fitness: None,
        },
        ChoiceOutcome {
            label: "8c".into(),
            rule: "least E f2 with E f1 <= 970, E f3 <= 1000".into(),
            index: None,
            fitness: None,
        },
    ];
    let mut report = PlanResult {
        version: "0.1.0".into(),
        scenario_name: "sample".into(),
        scenario: serde_json::json!({"name": "sample"}),
        settings: RunSettings {
            algorithm: skyfront_moo::AlgorithmKind::BbCmopso,
            population: 500,
            generations: 61,
            stop: skyfront_moo::Termination::Generations(61),
            seed: 7,
            reserve: Some(crate::result::ReserveCapacity {
                feasible: 500,
                infeasible: 500,
            }),
            evaluations: 30_500,
            parameters: None,
        },
        map: MapData {
            heights,
            x_range: (0.0, 100.0),
            y_range: (0.0, 100.0),
            threats,
            start: [0.0, 0.0, 0.5],
            target: [100.0, 100.0, 0.5],
            minimum_clearance: 0.05,
            unit_label: "km".into(),
            metres_per_unit: 1000.0,
            zones: Vec::new(),
            ignored_zones: 0,
        },
        front,
        choice_rules: paper_choices(),
        choices,
        profiles: Vec::new(),
        convergence: (2..=61)
            .map(|generation| ConvergenceRecord {
                generation,
                evaluations: 500 * generation as u64,
                front_size: ((generation - 1) * 12).min(500),
                hypervolume: (generation > 4)
                    .then(|| 1.0 - (-((generation - 1) as f64) / 15.0).exp()),
            })
            .collect(),
        geographic_origin: geographic.then_some(GeographicOrigin {
            latitude: 47.0,
            longitude: 8.0,
            altitude: 400.0,
        }),
        georeference: None,
        space: [[0.0, 100.0], [0.0, 100.0]],
        mission: skyfront_trajectory::flight::MissionTable::default().settings(
            &Default::default(),
            skyfront_geometry::LengthUnit::Kilometre,
        ),
        no_go: Vec::new(),
        flights: Vec::new(),
        verification: None,
        inputs: Vec::new(),
        threads: 1,
        optimisation_time: std::time::Duration::ZERO,
    };
    report.profiles = report
        .distinct_chosen()
        .into_iter()
        .map(|(index, label)| {
            let waypoints = &report.front[index].waypoints;
            let mut samples = Vec::new();
            let mut distance = 0.0;
            for pair in waypoints.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                let length = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
                for step in 0..10 {
                    let s = step as f64 / 10.0;
                    let x = a[0] + s * (b[0] - a[0]);
                    let y = a[1] + s * (b[1] - a[1]);
                    samples.push(ProfileSample {
                        distance: distance + s * length,
                        altitude: a[2] + s * (b[2] - a[2]),
                        terrain: height(x, y),
                    });
                }
                distance += length;
            }
            AltitudeProfile {
                label,
                index,
                samples,
            }
        })
        .collect();
    if geographic {
        let table = skyfront_trajectory::flight::MissionTable::default();
        let terrain = sample_terrain(&report);
        let context = crate::flight::FlightContext {
            table: &table,
            settings: &report.mission,
            start: skyfront_geometry::Point3::new(0.0, 0.0, 0.5),
            terrain: &terrain,
            lookup: skyfront_geometry::HeightLookup::Cell,
            min_clearance: 0.05,
            metres_per_unit: 1000.0,
            georeference: None,
        };
        report.flights =
            crate::flight::chosen_flights(&context, &report.front, &report.distinct_chosen())
                .unwrap_or_default();
    }
    // The sample's margins at its vertices, from its own terrain function.
    report.verification = Some(TerrainVerification {
        altitude_check: "exact".into(),
        required_m: 50.0,
        step_m: 50.0,
        reference: "the sample's terrain function".into(),
        margins_m: report
            .front
            .iter()
            .map(|t| {
                t.waypoints
                    .iter()
                    .map(|&[x, y, h]| (h - height(x, y)) * 1000.0)
                    .fold(f64::INFINITY, f64::min)
            })
            .collect(),
    });
    report
}

/// The sample's terrain as a grid (1 km cells from (0, 0), km).
pub(crate) fn sample_terrain(report: &PlanResult) -> skyfront_geometry::HeightGrid {
    let spec = skyfront_geometry::GridSpec {
        columns: 100,
        rows: 100,
        origin: skyfront_geometry::Point2::new(0.0, 0.0),
        cell_size_x: 1.0,
        cell_size_y: 1.0,
        unit: skyfront_geometry::LengthUnit::Kilometre,
    };
    let heights = report.map.heights.iter().flatten().copied().collect();
    skyfront_geometry::HeightGrid::new(spec, heights).unwrap_or_else(|_| unreachable!())
}
