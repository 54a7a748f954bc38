//! Threat shapes: distances hand-checked, containment, distance zero, equipartition points.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use approx::assert_relative_eq;
use skyfront_geometry::{
    Cube, Cylinder, Equipartition, Error, Point2, Point3, PointSource, Threat, ThreatKind,
    ThreatShape,
};

#[test]
fn cylinder_distance_is_horizontal() {
    // Thunderstorm I's centre; a 3-4-5 triangle, at two altitudes.
    let storm = Cylinder::new(Point2::new(65.13, 22.19)).unwrap();
    assert_relative_eq!(
        storm.distance_to(&Point3::new(68.13, 26.19, 0.3)),
        5.0,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        storm.distance_to(&Point3::new(68.13, 26.19, 6.9)),
        5.0,
        max_relative = 1e-12
    );
}

#[test]
fn cube_distance_is_the_infinity_norm() {
    let cloud = Cube::new(Point3::new(46.04, 53.06, 6.36)).unwrap();
    // |dx| = 1, |dy| = 3, |dz| = 0.5 -> 3.
    let p = Point3::new(47.04, 50.06, 6.86);
    assert_relative_eq!(cloud.distance_to(&p), 3.0, max_relative = 1e-12);
    // Figure 3: a corner point and an edge point at the same Euclidean distance differ.
    let corner = Point3::new(46.04 + 2.0, 53.06 + 2.0, 6.36);
    let axis = Point3::new(46.04 + 8f64.sqrt(), 53.06, 6.36);
    assert_relative_eq!(cloud.distance_to(&corner), 2.0, max_relative = 1e-12);
    assert_relative_eq!(cloud.distance_to(&axis), 8f64.sqrt(), max_relative = 1e-12);
}

#[test]
fn point_source_distance_is_euclidean_in_3d() {
    let radar = PointSource::new(Point3::new(28.31, 16.25, 6.63)).unwrap();
    // (1, 2, 2) -> 3.
    assert_relative_eq!(
        radar.distance_to(&Point3::new(29.31, 18.25, 8.63)),
        3.0,
        max_relative = 1e-12
    );
}

#[test]
fn distance_is_exactly_zero_at_the_centre() {
    let centre = Point3::new(10.0, 20.0, 3.0);
    let shapes: [Threat; 3] = [
        Cylinder::new(Point2::new(10.0, 20.0)).unwrap().into(),
        Cube::new(centre).unwrap().into(),
        PointSource::new(centre).unwrap().into(),
    ];
    for shape in shapes {
        assert_eq!(shape.distance_to(&centre), 0.0);
    }
    // Anywhere on a cylinder's axis.
    assert_eq!(shapes[0].distance_to(&Point3::new(10.0, 20.0, 99.0)), 0.0);
}

#[test]
fn containment_uses_radius_or_half_side() {
    let cloud = Cube::new(Point3::new(0.0, 0.0, 0.0)).unwrap();
    let p = Point3::new(3.0, -1.0, 2.0);
    assert!(cloud.contains(&p, 6.0)); // boundary included
    assert!(!cloud.contains(&p, 5.9));
    let storm = Cylinder::new(Point2::new(0.0, 0.0)).unwrap();
    assert!(storm.contains(&Point3::new(3.0, 4.0, 100.0), 5.0));
    assert!(!storm.contains(&Point3::new(3.0, 4.0, 0.0), 4.99));
    let radar = PointSource::new(Point3::new(0.0, 0.0, 0.0)).unwrap();
    assert!(radar.contains(&Point3::new(1.0, 2.0, 2.0), 3.0));
    assert!(!radar.contains(&Point3::new(1.0, 2.0, 2.0), 2.999));
}

#[test]
fn negative_or_nan_size_contains_nothing() {
    let radar = PointSource::new(Point3::new(0.0, 0.0, 0.0)).unwrap();
    let centre = Point3::new(0.0, 0.0, 0.0);
    assert!(radar.contains(&centre, 0.0));
    assert!(!radar.contains(&centre, -1.0));
    assert!(!radar.contains(&centre, f64::NAN));
}

#[test]
fn non_finite_shapes_are_errors() {
    assert!(matches!(
        Cylinder::new(Point2::new(f64::NAN, 0.0)),
        Err(Error::NonFiniteThreat { .. })
    ));
    assert!(Cube::new(Point3::new(0.0, f64::INFINITY, 0.0)).is_err());
    assert!(PointSource::new(Point3::new(0.0, 0.0, f64::NAN)).is_err());
}

#[test]
fn equipartition_points_follow_the_paper_formula() {
    // P_{i,k} = (k P_i + (6 - k) P_{i+1}) / 6: k = 1 is nearest P_{i+1}.
    let start = Point3::new(0.0, 0.0, 0.0);
    let end = Point3::new(6.0, 12.0, 18.0);
    let points: Vec<_> = Equipartition::default().points(&start, &end).collect();
    assert_eq!(points.len(), 5);
    assert_eq!(points[0], Point3::new(5.0, 10.0, 15.0));
    assert_eq!(points[4], Point3::new(1.0, 2.0, 3.0));
    assert_eq!(Equipartition::default().parts(), 6);
    let four = Equipartition::new(4).unwrap();
    assert_eq!(four.points(&start, &end).len(), 3);
    assert_eq!(
        four.points(&start, &end).nth(1),
        Some(Point3::new(3.0, 6.0, 9.0))
    );
}

#[test]
fn fewer_than_two_parts_is_an_error() {
    assert!(matches!(
        Equipartition::new(1),
        Err(Error::InvalidParts {
            parts: 1,
            minimum: 2
        })
    ));
    assert!(Equipartition::new(0).is_err());
}

#[test]
fn segment_distances_fill_the_buffer() {
    let radar = PointSource::new(Point3::new(0.0, 0.0, 0.0)).unwrap();
    let start = Point3::new(0.0, 0.0, 0.0);
    let end = Point3::new(6.0, 0.0, 0.0);
    let mut out = [0.0; 5];
    radar
        .segment_distances(&start, &end, Equipartition::default(), &mut out)
        .unwrap();
    assert_eq!(out, [5.0, 4.0, 3.0, 2.0, 1.0]);
    let dynamic: &dyn ThreatShape = &radar;
    let mut wrong = [0.0; 4];
    assert!(matches!(
        dynamic.segment_distances(&start, &end, Equipartition::default(), &mut wrong),
        Err(Error::BufferLength {
            expected: 5,
            found: 4
        })
    ));
}

#[test]
fn threat_kinds() {
    let t: Threat = Cube::new(Point3::new(0.0, 0.0, 0.0)).unwrap().into();
    assert_eq!(t.kind(), ThreatKind::Cube);
    assert_relative_eq!(t.boundary_distance(4.0), 2.0);
}

#[cfg(feature = "serde")]
#[test]
fn threats_serialize_and_validate() {
    let threats: Vec<Threat> = vec![
        Cylinder::new(Point2::new(65.13, 22.19)).unwrap().into(),
        Cube::new(Point3::new(46.04, 53.06, 6.36)).unwrap().into(),
        PointSource::new(Point3::new(83.06, 45.41, 8.46))
            .unwrap()
            .into(),
    ];
    let text = serde_json::to_string(&threats).unwrap();
    let back: Vec<Threat> = serde_json::from_str(&text).unwrap();
    assert_eq!(back, threats);
    let parsed: Threat = serde_json::from_str(r#"{"cylinder": {"axis": [1.0, 2.0]}}"#).unwrap();
    assert_eq!(parsed.kind(), ThreatKind::Cylinder);
    assert_eq!(
        serde_json::to_string(&Equipartition::default()).unwrap(),
        "6"
    );
    assert!(serde_json::from_str::<Equipartition>("1").is_err());
}
