//! The model against independent values: a hand-computed straight trajectory over flat
//! terrain, and the moments against direct quadrature of the inverse distribution.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::type_complexity
)]

use std::f64::consts::PI;

use nalgebra::{Point2, Point3};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_geometry::HeightLookup;
use skyfront_moo::Problem;
use skyfront_trajectory::init::{InitialiserParams, initial_population};
use skyfront_trajectory::scenario::{RadarTerm, RadiusForm};
use skyfront_trajectory::{ConstraintFamily, Evaluation, Scenario, TrajectoryProblem};
use skyfront_uncertain::quadrature::integrate;
use skyfront_uncertain::{Distribution, Linear, Normal, UncertaintyDistribution};

fn normal(e: f64, sigma: f64) -> Distribution {
    Normal::new(e, sigma).unwrap().into()
}

fn linear(a: f64, b: f64) -> Distribution {
    Linear::new(a, b).unwrap().into()
}

use crate::common;

/// The shared flat fixture (tests/common) with the paper's thunderstorm I radius and cloud I side.
fn flat_scenario() -> Scenario {
    common::flat_scenario(normal(5.98, 2.29), linear(6.86, 9.48))
}

fn straight_path() -> Vec<Point3<f64>> {
    vec![
        Point3::new(0.0, 50.0, 0.5),
        Point3::new(50.0, 50.0, 0.5),
        Point3::new(100.0, 50.0, 0.5),
    ]
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

#[test]
fn straight_flat_trajectory_matches_hand_computation() {
    let mut scenario = flat_scenario();
    // All terms linear in the radius, so every moment has a closed form.
    scenario.readings.radius = RadiusForm::Literal;
    scenario.readings.radar_term = RadarTerm::RadiusOverFourthPower;
    let problem = TrajectoryProblem::new(scenario).unwrap();
    let e = problem.evaluate_path(&straight_path()).unwrap();

    // f1: L = 100 km; xi_fl ~ L(4.36, 7.59), xi'_fl ~ N(12.31, 2.17).
    let (w, s) = (7.59 - 4.36, 2.17);
    let expected_f1 = 5.975 * 100.0 + 12.31;
    let sigma_f1 =
        (100.0f64.powi(2) * w * w / 12.0 + 2.0 * 100.0 * w * s * 3f64.sqrt() / (2.0 * PI) + s * s)
            .sqrt();
    assert!(relative(e.length, 100.0) < 1e-15);
    assert!(relative(e.moments.expected_value[0], expected_f1) < 1e-13);
    assert!(relative(e.moments.standard_deviation[0], sigma_f1) < 1e-13);

    // f2: sum H_i = 0.5 + 0.5 = 1, h_avg = 0.2; xi_hg ~ N(5.32, 2.13), xi'_hg ~ E(0.27).
    let (s_hg, lambda, h_avg) = (2.13, 0.27, 0.2);
    let expected_f2 = 5.32 + h_avg / lambda;
    let sigma_f2 = (s_hg * s_hg
        + 2.0 * h_avg * s_hg * PI / (2.0 * 3f64.sqrt() * lambda)
        + (h_avg / lambda).powi(2))
    .sqrt();
    assert!(relative(e.moments.expected_value[1], expected_f2) < 1e-13);
    assert!(relative(e.moments.standard_deviation[1], sigma_f2) < 1e-13);

    // f3: the inner points of both segments are 50 m / 6 apart in x: |x - 50| = 50 m / 6,
    // m = 1..5, on each segment; all at y = 50, h = 0.5.
    let offsets: Vec<f64> = (1..=5).map(|m| 50.0 * m as f64 / 6.0).collect();
    let storm_d: Vec<f64> = offsets.iter().map(|o| (o * o + 900.0).sqrt()).collect();
    let cloud_d: Vec<f64> = offsets.iter().map(|o| o.max(30.0)).collect();
    let a_storm = 1.28 * 2.0 / 5.0 * storm_d.iter().map(|d| 1.0 / d).sum::<f64>();
    let a_cloud = 1.19 * 2.0 / 5.0 * cloud_d.iter().map(|d| 1.0 / (2.0 * d)).sum::<f64>();
    let a_radar = 0.94 * 2.0 / 5.0 * storm_d.iter().map(|d| d.powi(-4)).sum::<f64>();
    for (found, expected) in e
        .threat_coefficients
        .iter()
        .zip([a_storm, a_cloud, a_radar])
    {
        assert!(relative(*found, expected) < 1e-13, "{found} vs {expected}");
    }
    let expected_f3 = a_storm * 5.98 + a_cloud * (6.86 + 9.48) / 2.0 + a_radar * 4.39;
    let (s_storm, w_cloud, s_radar) = (2.29, 9.48 - 6.86, 1.23);
    let linear_normal = |w: f64, s: f64| w * s * 3f64.sqrt() / (2.0 * PI);
    let variance_f3 = (a_storm * s_storm).powi(2)
        + (a_cloud * w_cloud).powi(2) / 12.0
        + (a_radar * s_radar).powi(2)
        + 2.0 * a_storm * a_cloud * linear_normal(w_cloud, s_storm)
        + 2.0 * a_storm * a_radar * s_storm * s_radar
        + 2.0 * a_cloud * a_radar * linear_normal(w_cloud, s_radar);
    assert!(relative(e.moments.expected_value[2], expected_f3) < 1e-13);
    assert!(relative(e.moments.standard_deviation[2], variance_f3.sqrt()) < 1e-13);

    // Constraints, by hand.
    let value = |family: ConstraintFamily, segment: usize| {
        e.constraints
            .entries
            .iter()
            .find(|c| c.family == family && c.segment == segment)
            .unwrap()
            .value
    };
    assert!((value(ConstraintFamily::MaxLength, 0) - (100.0 - 212.13)).abs() < 1e-12);
    assert!((value(ConstraintFamily::MinSegmentLength, 1) - (1.5 - 50.0)).abs() < 1e-12);
    assert!((value(ConstraintFamily::MinSegmentLength, 2) - (1.5 - 50.0)).abs() < 1e-12);
    assert!((value(ConstraintFamily::MaxTurningAngle, 1) + 2.0 * PI / 3.0).abs() < 1e-12);
    let climb = -(PI / 9.0).tan() * 50.0;
    assert!((value(ConstraintFamily::MaxClimbAngle, 2) - climb).abs() < 1e-12);
    assert!((value(ConstraintFamily::MinAltitude, 1) - (0.05 - 0.3)).abs() < 1e-12);
    assert!((value(ConstraintFamily::ApproachAngle, 2) + PI / 6.0).abs() < 1e-12);
    assert_eq!(e.constraints.entries.len(), 1 + 2 + 1 + 2 + 2 + 1);
    assert!(e.feasible);
}

/// E and V of `sum_j A_j g_j(xi_j)` by direct tanh-sinh quadrature of the inverse distribution
/// `sum_j A_j g_j(Phi_j^-1(alpha))` (Theorem 1), with no Gram matrix.
fn direct_moments(terms: &[(f64, &Distribution, fn(f64) -> f64)], breaks: &[f64]) -> (f64, f64) {
    let inverse = |level| {
        terms
            .iter()
            .map(|(a, d, g)| a * g(d.inverse_at(level)))
            .sum::<f64>()
    };
    let mean = integrate(inverse, breaks).unwrap();
    let variance = integrate(|level| (inverse(level) - mean).powi(2), breaks).unwrap();
    (mean, variance)
}

fn check_against_quadrature(problem: &TrajectoryProblem, e: &Evaluation) {
    let s = problem.scenario();
    let identity: fn(f64) -> f64 = |x| x;
    let clamp: fn(f64) -> f64 = |x| x.max(0.0);
    let fourth: fn(f64) -> f64 = |x| x.max(0.0).powi(4);
    let (mean, variance) = direct_moments(
        &[
            (e.length, &s.fuel.per_length, identity),
            (1.0, &s.fuel.extra, identity),
        ],
        &[],
    );
    assert!(relative(e.moments.expected_value[0], mean) < 1e-9);
    assert!(relative(e.moments.standard_deviation[0], variance.sqrt()) < 1e-9);
    let (mean, variance) = direct_moments(
        &[
            (e.altitude_sum, &s.concealment.per_altitude, identity),
            (
                problem.mean_height(),
                &s.concealment.per_mean_height,
                identity,
            ),
        ],
        &[],
    );
    assert!(relative(e.moments.expected_value[1], mean) < 1e-9);
    assert!(relative(e.moments.standard_deviation[1], variance.sqrt()) < 1e-9);
    let t = &s.threats;
    let mut terms = Vec::new();
    let mut breaks = Vec::new();
    let a = &e.threat_coefficients;
    for (j, storm) in t.thunderstorms.iter().enumerate() {
        terms.push((a[j], &storm.radius, clamp));
        breaks.push(storm.radius.cdf(0.0));
    }
    let offset = t.thunderstorms.len();
    for (j, cloud) in t.clouds.iter().enumerate() {
        terms.push((a[offset + j], &cloud.side, clamp));
        breaks.push(cloud.side.cdf(0.0));
    }
    let offset = offset + t.clouds.len();
    for (j, radar) in t.radars.iter().enumerate() {
        terms.push((a[offset + j], &radar.radius, fourth));
        breaks.push(radar.radius.cdf(0.0));
    }
    let (mean, variance) = direct_moments(&terms, &breaks);
    assert!(
        relative(e.moments.expected_value[2], mean) < 1e-9,
        "{} vs {mean}",
        e.moments.expected_value[2]
    );
    assert!(relative(e.moments.standard_deviation[2], variance.sqrt()) < 1e-9);
}

#[test]
fn paper_moments_match_direct_quadrature() {
    let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let initial = initial_population(&problem, 6, &InitialiserParams::default(), &mut rng).unwrap();
    for x in &initial.positions {
        let e = problem.evaluate_decision(x).unwrap();
        check_against_quadrature(&problem, &e);
    }
}

#[test]
fn flat_default_readings_match_direct_quadrature() {
    let problem = TrajectoryProblem::new(flat_scenario()).unwrap();
    let e = problem.evaluate_path(&straight_path()).unwrap();
    check_against_quadrature(&problem, &e);
}

#[test]
fn clamped_radar_term_is_the_fourth_moment_not_the_fourth_power_of_the_mean() {
    // Only the radar: E f3 = A E[max(xi, 0)^4], which for N(e, s) is close to
    // e^4 + 6 e^2 s^2 + 21 s^4 / 5 (the unclamped fourth moment; the clamp removes a tail of
    // mass about 3e-4), and far from A e^4.
    let mut scenario = flat_scenario();
    scenario.threats.thunderstorms.clear();
    scenario.threats.clouds.clear();
    let problem = TrajectoryProblem::new(scenario).unwrap();
    let e = problem.evaluate_path(&straight_path()).unwrap();
    let a = e.threat_coefficients[0];
    let (m, s) = (4.39f64, 1.23f64);
    let unclamped = m.powi(4) + 6.0 * m * m * s * s + 21.0 * s.powi(4) / 5.0;
    let ratio = e.moments.expected_value[2] / (a * unclamped);
    assert!(ratio < 1.0 && ratio > 0.999, "{ratio}");
    assert!(e.moments.expected_value[2] > 1.3 * a * m.powi(4));
}

#[test]
fn cloud_side_option_doubles_the_cloud_term() {
    let mut scenario = flat_scenario();
    scenario.threats.thunderstorms.clear();
    scenario.threats.radars.clear();
    let half = TrajectoryProblem::new(scenario.clone())
        .unwrap()
        .evaluate_path(&straight_path())
        .unwrap();
    scenario.readings.cloud_term = skyfront_trajectory::scenario::CloudTerm::Side;
    let full = TrajectoryProblem::new(scenario)
        .unwrap()
        .evaluate_path(&straight_path())
        .unwrap();
    assert!(
        relative(
            full.moments.expected_value[2],
            2.0 * half.moments.expected_value[2]
        ) < 1e-14
    );
}

#[test]
fn problem_evaluate_agrees_with_the_full_evaluation() {
    let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
    let initial = initial_population(&problem, 3, &InitialiserParams::default(), &mut rng).unwrap();
    let mut f = vec![0.0; 6];
    let mut g = vec![0.0; 6];
    for x in &initial.positions {
        problem.evaluate(x, &mut f, &mut g).unwrap();
        let e = problem.evaluate_decision(x).unwrap();
        assert_eq!(f, e.objectives);
        assert_eq!(f, e.moments.e_sigma().to_vec());
        assert_eq!(g, e.aggregated_constraints.to_vec());
    }
}

#[test]
fn a_point_on_a_threat_centre_is_finite() {
    let mut scenario = flat_scenario();
    scenario.threats.radars[0].centre = Point3::new(25.0, 50.0, 0.5);
    let problem = TrajectoryProblem::new(scenario).unwrap();
    // The inner point k = 3 of segment 1 is (25, 50, 0.5), the radar's centre.
    let e = problem.evaluate_path(&straight_path()).unwrap();
    assert!(e.moments.expected_value.iter().all(|v| v.is_finite()));
    assert!(e.moments.standard_deviation.iter().all(|v| v.is_finite()));
    assert!(e.moments.expected_value[2] > 1e10);
}

#[test]
fn violations_are_reported_per_segment() {
    let problem = TrajectoryProblem::new(flat_scenario()).unwrap();
    // Node below the terrain and a sharp climb: (50, 50, 0.1) then back to 0.5.
    let mut path = straight_path();
    path[1].z = 0.1;
    let e = problem.evaluate_path(&path).unwrap();
    assert!(!e.feasible);
    let altitude: Vec<_> = e
        .constraints
        .violated()
        .filter(|c| c.family == ConstraintFamily::MinAltitude)
        .map(|c| (c.segment, c.violation))
        .collect();
    // Clearance at the node is 0.1 - 0.2 = -0.1: shortfall 0.05 + 0.1 on both segments.
    assert_eq!(altitude.len(), 2);
    for (_, v) in &altitude {
        assert!((v - 0.15).abs() < 1e-12);
    }
    let aggregated = e.aggregated_constraints[ConstraintFamily::MinAltitude.index()];
    assert!((aggregated - 0.3).abs() < 1e-12);
    // A turn back: node at (50, 50) then (20, 60) then target: the turning angle exceeds 120.
    let mut scenario = flat_scenario();
    scenario.nodes = 2;
    let problem = TrajectoryProblem::new(scenario).unwrap();
    let path = vec![
        Point3::new(0.0, 50.0, 0.5),
        Point3::new(50.0, 50.0, 0.5),
        Point3::new(20.0, 50.0 + 1e-9, 0.5),
        Point3::new(100.0, 50.0, 0.5),
    ];
    let e = problem.evaluate_path(&path).unwrap();
    let turns: Vec<_> = e
        .constraints
        .violated()
        .filter(|c| c.family == ConstraintFamily::MaxTurningAngle)
        .map(|c| (c.segment, c.value))
        .collect();
    assert_eq!(turns.len(), 2);
    assert_eq!(turns[0].0, 1);
    assert!((turns[0].1 - PI / 3.0).abs() < 1e-6);
}

mod kernels {
    //! The problem's inlined kernels against skyfront-geometry's own definitions.
    use super::*;
    use proptest::prelude::*;
    use skyfront_geometry::{Cylinder, ThreatShape};

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// The thunderstorm term equals K / n sum_k 1 / Cylinder::distance_to at the points of
        /// Equipartition::points (the problem's precomputed weights differ by rounding only).
        #[test]
        fn storm_coefficient_matches_geometry(cx in 0.0..100.0f64, cy in 0.0..100.0f64,
                                              x in 1.0..99.0f64, y in 1.0..99.0f64, h in 0.5..6.0f64) {
            let mut scenario = flat_scenario();
            scenario.threats.thunderstorms[0].centre = Point2::new(cx, cy);
            scenario.threats.clouds.clear();
            scenario.threats.radars.clear();
            let problem = TrajectoryProblem::new(scenario.clone()).unwrap();
            let path = vec![scenario.start, Point3::new(x, y, h), scenario.target];
            let e = problem.evaluate_path(&path).unwrap();
            let cylinder = Cylinder::new(Point2::new(cx, cy)).unwrap();
            let parts = skyfront_geometry::Equipartition::default();
            let expected: f64 = path.windows(2).map(|w| {
                parts.points(&w[0], &w[1]).map(|p| 1.28 / 5.0 / cylinder.distance_to(&p).max(1e-3)).sum::<f64>()
            }).sum();
            prop_assert!(relative(e.threat_coefficients[0], expected) < 1e-12);
        }

        /// The sampled altitude check equals skyfront-geometry's sampled_clearance.
        #[test]
        fn sampled_clearance_matches_geometry(x in 1.0..99.0f64, y in 1.0..99.0f64, h in 0.0..4.0f64) {
            let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
            let s = problem.scenario();
            let path = vec![s.start, Point3::new(x, y, h), s.target];
            let e = problem.evaluate_path(&path).unwrap();
            for (i, w) in path.windows(2).enumerate() {
                let c = problem.terrain().sampled_clearance(&w[0], &w[1], 10, HeightLookup::Cell).unwrap();
                let entry = e.constraints.entries.iter()
                    .find(|c| c.family == ConstraintFamily::MinAltitude && c.segment == i + 1).unwrap();
                prop_assert_eq!(entry.value, 0.05 - c.minimum);
            }
        }

        /// Aggregated constraints are positive exactly for infeasible paths, objectives finite.
        #[test]
        fn aggregate_agrees_with_the_report(x in proptest::collection::vec(0.0..1.0f64, 45)) {
            let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
            let b = problem.bounds();
            let x: Vec<f64> = x.iter().enumerate()
                .map(|(i, u)| b.lower()[i] + u * (b.upper()[i] - b.lower()[i])).collect();
            let e = problem.evaluate_decision(&x).unwrap();
            prop_assert_eq!(e.feasible, e.aggregated_constraints.iter().all(|&g| g <= 0.0));
            prop_assert!(e.objectives.iter().all(|v| v.is_finite()));
            prop_assert!(e.moments.standard_deviation.iter().all(|&s| s >= 0.0));
        }
    }
}

/// A node off the terrain (whose outside policy is an error) is named itself, not the first
/// point sampled off it between two nodes (QA of 2026-12-25: a node at (150, 50) was
/// reported as (110, 50), one at (-0.5, 50) as (-0.05, 5)).
#[test]
fn a_node_off_the_terrain_is_named_itself() {
    let problem = TrajectoryProblem::new(Scenario::paper()).unwrap();
    let (start, target) = (Point3::new(0.0, 0.0, 0.5), Point3::new(100.0, 100.0, 0.5));
    for (node, x, y) in [
        (Point3::new(150.0, 50.0, 2.0), 150.0, 50.0),
        (Point3::new(-0.5, 50.0, 2.0), -0.5, 50.0),
    ] {
        let path = [start, Point3::new(50.0, 50.0, 2.0), node, target];
        match problem.evaluate_path(&path).unwrap_err() {
            skyfront_trajectory::TrajectoryError::Geometry(
                skyfront_geometry::Error::OutsideExtent { x: ex, y: ey, .. },
            ) => assert_eq!((ex, ey), (x, y)),
            other => panic!("{other}"),
        }
    }
}

/// A path point far outside the space whose sums overflow `f64` is one error naming the
/// criterion and the sum (QA of 2026-12-25: it was the uncertain sum's "coefficient 0 = inf
/// must be finite and >= 0"); a point far out whose sums fit is evaluated.
#[test]
fn a_path_whose_sums_overflow_names_the_criterion() {
    let problem = TrajectoryProblem::new(flat_scenario()).unwrap();
    let mut path = straight_path();
    let middle = path.len() / 2;
    path[middle].z = 1e300;
    let error = problem.evaluate_path(&path).unwrap_err();
    assert!(
        matches!(
            error,
            skyfront_trajectory::TrajectoryError::CriterionOverflow {
                criterion: "fuel",
                ..
            }
        ),
        "{error:?}"
    );
    assert_eq!(
        error.to_string(),
        "the trajectory's fuel cannot be evaluated: the path's length is inf, past what f64 \
         holds (a point lies far outside the planning space)"
    );
    path[middle].z = 1e10;
    let evaluation = problem.evaluate_path(&path).unwrap();
    assert!(evaluation.objectives.iter().all(|v| v.is_finite()));
    assert!(!evaluation.feasible);
}
