//! skyfront-mission from outside the workspace's crates: `examples/paper_scenario.rs` (compiled
//! here as a module) plans the paper's scenario, picks Figure 8a's trajectory and writes
//! `front.csv` and the map with nothing but library calls; its files are the bytes that
//! `write_output_dir` (what `skyfront plan` calls) writes for the same settings.
#![allow(clippy::unwrap_used, clippy::print_stdout)]

#[path = "../examples/paper_scenario.rs"]
mod paper_scenario;

#[path = "../examples/plan_own_stop.rs"]
mod plan_own_stop;

use std::ops::ControlFlow;

use skyfront::mission::{MissionError, PlanConfig, plan, write_output_dir};
use skyfront::trajectory::Scenario;

fn small() -> PlanConfig {
    PlanConfig {
        population: 40,
        generations: 16,
        seed: 3,
        threads: Some(2),
        ..PlanConfig::default()
    }
}

#[test]
fn the_example_writes_the_files_of_skyfront_plan() {
    let root = tempfile::tempdir().unwrap();
    let example = root.path().join("example");
    let result = paper_scenario::run(&small(), &example).unwrap();
    assert!(!result.front.is_empty());
    let labels: Vec<&str> = result.choices.iter().map(|c| c.label.as_str()).collect();
    assert_eq!(labels, ["7a", "7b", "7c", "8a", "8b", "8c"]);

    let cli = root.path().join("cli");
    let again = plan(&Scenario::paper(), &small(), |_| ControlFlow::Continue(())).unwrap();
    let names = write_output_dir(&again, &cli).unwrap();
    assert_eq!(names.len(), 7, "{names:?}");
    for name in ["front.csv", "map.svg"] {
        let a = std::fs::read(example.join(name)).unwrap();
        let b = std::fs::read(cli.join(name)).unwrap();
        assert!(a == b, "{name} differs");
    }
    let csv = std::fs::read_to_string(example.join("front.csv")).unwrap();
    assert!(csv.starts_with("index,E_f1,sigma_f1,E_f2,sigma_f2,E_f3,sigma_f3,chosen_7a,"));
    assert_eq!(csv.lines().count(), result.front.len() + 1);
}

/// `examples/plan_own_stop.rs`: its own stopping rule (an evaluation budget or a time) and its
/// own observer (a plateau of the front's best E f1) plan a small scenario; the evaluation
/// budget holds exactly, the reserve sets are half the swarm, and the plateau rule, when it
/// fires, stops the run at the generation it names.
#[test]
fn the_example_plans_with_its_own_stopping_rule_and_observer() {
    let mut scenario = Scenario::paper();
    scenario.nodes = 4;
    let root = tempfile::tempdir().unwrap();
    let (result, stopped_at) =
        plan_own_stop::run(scenario.clone(), 20, 20 * 40, &root.path().join("a")).unwrap();
    let settings = &result.settings;
    assert_eq!(settings.reserve.map(|r| r.feasible), Some(10));
    match stopped_at {
        Some(g) => {
            assert_eq!(settings.generations, g);
            assert!(g > 25, "the window is 25 generations: {g}");
        }
        None => assert_eq!(settings.evaluations, 800),
    }
    assert!(settings.evaluations <= 800);
    assert!(root.path().join("a/front.json").exists());
    // A plateau that never fires leaves the budget to stop the run.
    let mut never = plan_own_stop::Plateau::new(25, -1.0);
    let result = skyfront::mission::Planner::new(scenario)
        .population(20)
        .stop(skyfront::moo::Termination::Evaluations(300))
        .threads(1)
        .observer(|view: &skyfront::mission::PlanView<'_>| {
            skyfront::mission::PlanObserver::observe(&mut never, view)
        })
        .run()
        .unwrap();
    assert_eq!(result.settings.evaluations, 300);
    assert_eq!(never.stopped_at, None);
}

#[test]
fn bad_input_is_a_typed_error_and_a_failed_write_leaves_nothing() {
    let mut scenario = Scenario::paper();
    scenario.plan.geographic_origin = Some(skyfront::trajectory::GeographicOrigin {
        latitude: 91.0,
        longitude: 0.0,
        altitude: 0.0,
    });
    let error = plan(&scenario, &small(), |_| ControlFlow::Continue(())).unwrap_err();
    assert!(matches!(error, MissionError::Trajectory(_)), "{error}");
    assert!(
        error
            .to_string()
            .contains("plan.geographic_origin.latitude")
    );

    // A result whose trajectories disagree in length cannot be written as CSV: the folder is
    // not created and no staging folder is left beside it.
    let mut result = plan(&Scenario::paper(), &small(), |_| ControlFlow::Continue(())).unwrap();
    let mut short = result.front[0].clone();
    short.waypoints.pop();
    result.front.push(short);
    let root = tempfile::tempdir().unwrap();
    let error = write_output_dir(&result, &root.path().join("out")).unwrap_err();
    assert!(
        matches!(error, MissionError::RaggedTrajectories { .. }),
        "{error}"
    );
    assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 0);
}
