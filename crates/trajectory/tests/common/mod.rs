//! Fixtures shared by the trajectory crate's integration tests.
#![allow(dead_code, clippy::unwrap_used)]

use std::f64::consts::PI;

use nalgebra::{Point2, Point3};
use skyfront_geometry::{GridSpec, HeightLookup, LengthUnit};
use skyfront_trajectory::Scenario;
use skyfront_trajectory::scenario::{
    CloudThreat, RadarThreat, TerrainSource, Threats, ThunderstormThreat,
};
use skyfront_uncertain::{Distribution, Normal};

/// Flat terrain at 0.2 km, start (0, 50, 0.5), node (50, 50, 0.5), target (100, 50, 0.5), and one
/// threat of each kind whose nearest sample point is the node, at distance exactly 30
/// (horizontal to the storm's axis, infinity norm to the cloud's centre, Euclidean to the
/// radar). The storm's radius and the cloud's side are the caller's.
pub fn flat_scenario(storm_radius: Distribution, cloud_side: Distribution) -> Scenario {
    let mut s = Scenario::paper();
    s.terrain = TerrainSource::Inline {
        lookup: HeightLookup::Cell,
        grid: GridSpec {
            columns: 10,
            rows: 10,
            origin: Point2::new(0.0, 0.0),
            cell_size_x: 10.0,
            cell_size_y: 10.0,
            unit: LengthUnit::Kilometre,
        },
        heights: vec![0.2; 100],
    };
    s.start = Point3::new(0.0, 50.0, 0.5);
    s.target = Point3::new(100.0, 50.0, 0.5);
    s.nodes = 1;
    s.uav.approach_angle = [-PI / 6.0, PI / 6.0];
    s.threats = Threats {
        thunderstorms: vec![ThunderstormThreat {
            name: "storm".into(),
            centre: Point2::new(50.0, 80.0),
            radius: storm_radius,
            k: 1.28,
            belief: None,
        }],
        clouds: vec![CloudThreat {
            name: "cloud".into(),
            centre: Point3::new(50.0, 20.0, 0.5),
            side: cloud_side,
            k: 1.19,
            belief: None,
        }],
        radars: vec![RadarThreat {
            name: "radar".into(),
            centre: Point3::new(50.0, 50.0, 30.5),
            radius: Normal::new(4.39, 1.23).unwrap().into(),
            k: 0.94,
            belief: None,
        }],
    };
    s
}
