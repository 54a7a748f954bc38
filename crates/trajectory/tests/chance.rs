//! Chance constraints on the threats (beyond the paper) against hand-computed values: for a
//! normal radius N(e, s), Phi^-1(beta) = e + s sqrt(3) / pi ln(beta / (1 - beta)); for a linear
//! side L(a, b), Phi^-1(beta) = (1 - beta) a + beta b, halved for the cube's boundary.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::f64::consts::PI;

use nalgebra::Point3;
use skyfront_moo::Problem;
use skyfront_trajectory::{ConstraintFamily, Scenario, TrajectoryError, TrajectoryProblem};
use skyfront_uncertain::{Distribution, Linear, Normal};

use crate::common::flat_scenario;

/// The cloud's side in these tests: L(50, 70), wide enough that its boundary lies near the path.
fn cloud_side() -> Distribution {
    Linear::new(50.0, 70.0).unwrap().into()
}

fn normal(e: f64, sigma: f64) -> Distribution {
    Normal::new(e, sigma).unwrap().into()
}

fn path(s: &Scenario) -> Vec<Point3<f64>> {
    vec![s.start, Point3::new(50.0, 50.0, 0.5), s.target]
}

/// The chance entries of the report as (threat, segment, value).
fn chance_entries(problem: &TrajectoryProblem, s: &Scenario) -> Vec<(usize, usize, f64, f64)> {
    let e = problem.evaluate_path(&path(s)).unwrap();
    e.constraints
        .entries
        .iter()
        .filter(|c| c.family == ConstraintFamily::ThreatChance)
        .map(|c| (c.threat.unwrap(), c.segment, c.value, c.violation))
        .collect()
}

#[test]
fn off_by_default_six_families() {
    let s = flat_scenario(normal(29.0, 2.0), cloud_side());
    let problem = TrajectoryProblem::new(s.clone()).unwrap();
    assert_eq!(problem.num_constraints(), 6);
    assert!(chance_entries(&problem, &s).is_empty());
    let e = problem.evaluate_path(&path(&s)).unwrap();
    assert_eq!(e.aggregated_constraints.len(), 6);
    // No belief is written when off (the paper's TOML only shows an empty table).
    let text = Scenario::paper().to_toml_string().unwrap();
    assert!(!text.contains("belief"));
    assert_eq!(Scenario::from_toml_str(&text).unwrap(), Scenario::paper());
}

#[test]
fn normal_radius_matches_the_hand_computed_quantile() {
    let (e, sd) = (29.0, 2.0);
    for beta in [0.5, 0.7, 0.9, 0.99] {
        let mut s = flat_scenario(normal(e, sd), cloud_side());
        s.threats.thunderstorms[0].belief = Some(beta);
        let problem = TrajectoryProblem::new(s.clone()).unwrap();
        assert_eq!(problem.num_constraints(), 7);
        let quantile = e + sd * 3.0_f64.sqrt() / PI * (beta / (1.0 - beta)).ln();
        let entries = chance_entries(&problem, &s);
        // One entry per segment, both reaching the node at distance 30 from the axis.
        assert_eq!(entries.len(), 2);
        for (threat, segment, value, violation) in entries {
            assert_eq!(threat, 0);
            assert!((1..=2).contains(&segment));
            assert!((value - (quantile - 30.0)).abs() < 1e-12, "{beta}: {value}");
            assert_eq!(violation, (quantile - 30.0).max(0.0));
        }
    }
    // beta = 0.9: Phi^-1 = 29 + 2 sqrt(3)/pi ln 9 = 31.4227..., violated by 1.4227...
    let mut s = flat_scenario(normal(e, sd), cloud_side());
    s.chance_constraints.belief = Some(0.9);
    let problem = TrajectoryProblem::new(s.clone()).unwrap();
    let e = problem.evaluate_path(&path(&s)).unwrap();
    assert!(!e.feasible);
    let aggregate = e.aggregated_constraints[ConstraintFamily::ThreatChance.index()];
    // Two violated storm entries (the cloud at 30 needs half of L(50, 70)'s 0.9-quantile,
    // 34, and is also violated by 4 twice; the radar's 0.9-quantile is far below 30).
    let storm = 2.0 * (29.0 + 2.0 * 3.0_f64.sqrt() / PI * 9.0_f64.ln() - 30.0);
    let cloud = 2.0 * (0.5 * (0.1 * 50.0 + 0.9 * 70.0) - 30.0);
    assert!((aggregate - (storm + cloud)).abs() < 1e-12, "{aggregate}");
}

#[test]
fn cube_and_radar_use_their_own_distance_and_boundary() {
    let mut s = flat_scenario(normal(29.0, 2.0), cloud_side());
    s.chance_constraints.belief = Some(0.25);
    let problem = TrajectoryProblem::new(s.clone()).unwrap();
    let entries = chance_entries(&problem, &s);
    assert_eq!(entries.len(), 6); // three threats, two segments
    let sq3 = 3.0_f64.sqrt() / PI;
    let expected = [
        29.0 + 2.0 * sq3 * (1.0_f64 / 3.0).ln() - 30.0, // storm: horizontal distance 30
        0.5 * (0.75 * 50.0 + 0.25 * 70.0) - 30.0,       // cloud: side / 2 vs infinity norm 30
        4.39 + 1.23 * sq3 * (1.0_f64 / 3.0).ln() - 30.0, // radar: 3-D distance 30
    ];
    for (threat, _, value, _) in entries {
        assert!(
            (value - expected[threat]).abs() < 1e-12,
            "{threat}: {value}"
        );
    }
    // The optimiser's buffer has the seventh family, equal to the report's aggregate.
    let x = problem.decision_of(&path(&s)).unwrap();
    let (mut f, mut g) = (vec![0.0; 6], vec![0.0; 7]);
    problem.evaluate(&x, &mut f, &mut g).unwrap();
    let e = problem.evaluate_path(&path(&s)).unwrap();
    assert_eq!(g, e.aggregated_constraints);
    // Every chance constraint holds at beta = 0.25: the aggregate is the tightest margin, the
    // storm's.
    assert!((g[6] - expected[0]).abs() < 1e-12, "{}", g[6]);
}

#[test]
fn bad_belief_degrees_name_their_field() {
    for beta in [0.0, 1.0, -0.1, 1.5, f64::NAN] {
        let mut s = flat_scenario(normal(29.0, 2.0), cloud_side());
        s.threats.radars[0].belief = Some(beta);
        match s.validate() {
            Err(TrajectoryError::InvalidField { field, .. }) => {
                assert_eq!(field, "threats.radars[0].belief");
            }
            other => panic!("{beta}: {other:?}"),
        }
    }
    let error = Scenario::from_toml_str("[chance_constraints]\nbelief = 1.0\n")
        .unwrap()
        .validate();
    assert!(matches!(
        error,
        Err(TrajectoryError::InvalidField { field, .. }) if field == "chance_constraints.belief"
    ));
    let typo = Scenario::from_toml_str("[chance_constraints]\nbeleif = 0.9\n").unwrap_err();
    assert!(typo.to_string().contains("beleif"), "{typo}");
}
