//! A plan stopped after k iterations and resumed from its checkpoint writes the files of the
//! uninterrupted plan, byte for byte, for both optimisers; checkpoints of another plan, and
//! damaged ones, are refused with one clear error.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::ops::ControlFlow;
use std::path::Path;

use skyfront_mission::{
    AlgorithmKind, Checkpointing, MissionError, OutputFile, PlanConfig, output_files, plan,
    plan_checkpointed, resume_plan,
};
use skyfront_trajectory::Scenario;

fn scenario() -> Scenario {
    let mut scenario = Scenario::paper();
    scenario.nodes = 5;
    scenario
}

fn config(algorithm: AlgorithmKind) -> PlanConfig {
    PlanConfig {
        algorithm,
        population: 24,
        iterations: 12,
        seed: 5,
        threads: Some(2),
        ..PlanConfig::default()
    }
}

fn files(result: &skyfront_mission::PlanResult) -> Vec<OutputFile> {
    output_files(result).unwrap()
}

fn assert_same_files(a: &[OutputFile], b: &[OutputFile]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.name, y.name);
        assert!(x.bytes == y.bytes, "{} differs", x.name);
    }
}

/// Stops the plan after `k` iterations (the checkpoint is written there), then resumes it.
fn stopped_and_resumed(algorithm: AlgorithmKind, k: usize, every: usize, dir: &Path) {
    let config = config(algorithm);
    let whole = files(&plan(&scenario(), &config, |_| ControlFlow::Continue(())).unwrap());
    let path = dir.join(format!("{algorithm}-{k}.checkpoint"));
    let checkpoints = Checkpointing::new(&path, every).unwrap();
    let stopped = plan_checkpointed(&scenario(), &config, Some(&checkpoints), |p| {
        if p.generation == k + 1 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap();
    assert_eq!(stopped.convergence.len(), k + 1);
    // Another thread count changes nothing.
    let resumed_config = PlanConfig {
        threads: Some(1),
        ..config.clone()
    };
    let mut seen = Vec::new();
    let resumed = resume_plan(
        &scenario(),
        &resumed_config,
        &path,
        Some(&checkpoints),
        |p| {
            seen.push(p.generation);
            ControlFlow::Continue(())
        },
    )
    .unwrap();
    // The resumed run starts after the checkpoint: no new initial population.
    assert_eq!(seen.first(), Some(&(k + 2)));
    assert_eq!(seen.last(), Some(&13));
    assert_same_files(&files(&resumed), &whole);
    // The last checkpoint is of the finished run: resuming it again gives the same files.
    let again = resume_plan(&scenario(), &config, &path, None, |_| {
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_same_files(&files(&again), &whole);
}

#[test]
fn a_stopped_bbcmopso_plan_resumes_to_the_uninterrupted_files() {
    let dir = tempfile::tempdir().unwrap();
    stopped_and_resumed(AlgorithmKind::BbCmopso, 5, 2, dir.path());
    stopped_and_resumed(AlgorithmKind::BbCmopso, 0, 4, dir.path());
}

#[test]
fn a_stopped_nsga2_plan_resumes_to_the_uninterrupted_files() {
    let dir = tempfile::tempdir().unwrap();
    stopped_and_resumed(AlgorithmKind::Nsga2, 7, 3, dir.path());
}

/// A checkpoint written every 4 iterations of a whole run, resumed from the one after
/// iteration 8 (a run killed between 8 and 12 would leave it).
#[test]
fn a_periodic_checkpoint_resumes_to_the_uninterrupted_files() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.checkpoint");
    let config = config(AlgorithmKind::BbCmopso);
    let checkpoints = Checkpointing::new(&path, 4).unwrap();
    let mut kept = None;
    let whole = plan_checkpointed(&scenario(), &config, Some(&checkpoints), |p| {
        if p.generation == 10 {
            kept = Some(std::fs::read(&path).unwrap());
        }
        ControlFlow::Continue(())
    })
    .unwrap();
    let after_eight = dir.path().join("after-eight.checkpoint");
    std::fs::write(&after_eight, kept.unwrap()).unwrap();
    let resumed = resume_plan(&scenario(), &config, &after_eight, None, |_| {
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_same_files(&files(&resumed), &files(&whole));
}

fn refusal(scenario: &Scenario, config: &PlanConfig, path: &Path) -> String {
    match resume_plan(scenario, config, path, None, |_| ControlFlow::Continue(())) {
        Err(MissionError::Checkpoint { reason, .. }) => reason,
        other => panic!("expected a checkpoint error, got {other:?}"),
    }
}

#[test]
fn checkpoints_of_another_plan_or_damaged_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.checkpoint");
    let config = config(AlgorithmKind::BbCmopso);
    let checkpoints = Checkpointing::new(&path, 5).unwrap();
    plan_checkpointed(&scenario(), &config, Some(&checkpoints), |p| {
        if p.generation == 6 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap();
    let nsga2 = PlanConfig {
        algorithm: AlgorithmKind::Nsga2,
        ..config.clone()
    };
    assert_eq!(
        refusal(&scenario(), &nsga2, &path),
        "written by a plan with algorithm bb-cmopso, this one has nsga2"
    );
    let seed = PlanConfig {
        seed: 6,
        ..config.clone()
    };
    assert!(refusal(&scenario(), &seed, &path).contains("seed 5, this one has 6"));
    let iterations = PlanConfig {
        iterations: 13,
        ..config.clone()
    };
    assert!(refusal(&scenario(), &iterations, &path).contains("iterations 12"));
    let mut other = scenario();
    other.nodes = 6;
    assert_eq!(
        refusal(&other, &config, &path),
        "written by a plan of another scenario"
    );
    // The error names the file.
    let message = resume_plan(&other, &config, &path, None, |_| ControlFlow::Continue(()))
        .unwrap_err()
        .to_string();
    assert!(message.starts_with("checkpoint ") && message.contains("plan.checkpoint"));

    let bytes = std::fs::read(&path).unwrap();
    let damaged = dir.path().join("damaged.checkpoint");
    std::fs::write(&damaged, &bytes[..bytes.len() / 3]).unwrap();
    assert!(refusal(&scenario(), &config, &damaged).starts_with("truncated"));
    std::fs::write(&damaged, &bytes[..bytes.len() - 10]).unwrap();
    assert!(refusal(&scenario(), &config, &damaged).starts_with("truncated"));
    let mut flipped = bytes.clone();
    let at = bytes.iter().position(|&b| b == b'\n').unwrap() + 40;
    flipped[at] ^= 1;
    std::fs::write(&damaged, &flipped).unwrap();
    assert!(refusal(&scenario(), &config, &damaged).starts_with("corrupted"));
    let mut flipped = bytes.clone();
    let last = flipped.len() - 20;
    flipped[last] ^= 1;
    std::fs::write(&damaged, &flipped).unwrap();
    assert!(refusal(&scenario(), &config, &damaged).starts_with("corrupted"));
    std::fs::write(&damaged, b"{\"not\": \"a checkpoint\"}\n").unwrap();
    assert!(refusal(&scenario(), &config, &damaged).starts_with("not a skyfront plan checkpoint"));
    let newer = String::from_utf8_lossy(&bytes).replacen(" 1 ", " 2 ", 1);
    std::fs::write(&damaged, newer.as_bytes()).unwrap();
    assert_eq!(
        refusal(&scenario(), &config, &damaged),
        "format version 2, this build reads version 1"
    );
    // A missing file is a file error.
    assert!(matches!(
        resume_plan(&scenario(), &config, &dir.path().join("none"), None, |_| {
            ControlFlow::Continue(())
        }),
        Err(MissionError::File { .. })
    ));
    assert!(Checkpointing::new(&path, 0).is_err());
}
