//! A plan stopped after k iterations and resumed from its checkpoint alone writes the files of
//! the uninterrupted plan, byte for byte, for both optimisers; checkpoints of another plan, and
//! damaged ones, are refused with one clear error.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::ops::ControlFlow;
use std::path::Path;

use skyfront_mission::{
    AlgorithmKind, MissionError, OutputFile, PlanConfig, PlanView, Planner, output_files,
};
use skyfront_moo::Termination;
use skyfront_trajectory::Scenario;

fn scenario() -> Scenario {
    let mut scenario = Scenario::paper();
    scenario.nodes = 5;
    scenario
}

/// 24 particles, 13 generations (12 iterations), seed 5.
fn config(algorithm: AlgorithmKind) -> PlanConfig {
    PlanConfig {
        algorithm,
        population: 24,
        generations: 13,
        seed: 5,
        threads: Some(2),
        ..PlanConfig::default()
    }
}

fn planner(algorithm: AlgorithmKind) -> Planner<'static> {
    Planner::from_config(scenario(), &config(algorithm))
}

/// An observer that stops the run after generation `g`.
fn stop_after(g: usize) -> impl FnMut(&PlanView<'_>) -> ControlFlow<()> + Send {
    move |view: &PlanView<'_>| {
        if view.progress().generation == g {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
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

/// Stops the plan after `k` iterations (the checkpoint is written there), then resumes it
/// from the file alone.
fn stopped_and_resumed(algorithm: AlgorithmKind, k: usize, every: usize, dir: &Path) {
    let whole = files(&planner(algorithm).run().unwrap());
    let path = dir.join(format!("{algorithm}-{k}.checkpoint"));
    let stopped = planner(algorithm)
        .checkpoint(&path, every)
        .observer(stop_after(k + 1))
        .run()
        .unwrap();
    assert_eq!(stopped.convergence.len(), k + 1);
    // Every setting comes from the checkpoint; another thread count changes nothing.
    let mut seen = Vec::new();
    let resumed = Planner::resume(&path)
        .unwrap()
        .threads(1)
        .observer(|view: &PlanView<'_>| {
            seen.push(view.progress().generation);
            ControlFlow::Continue(())
        })
        .run()
        .unwrap();
    // The resumed run starts after the checkpoint: no new initial population.
    assert_eq!(seen.first(), Some(&(k + 2)));
    assert_eq!(seen.last(), Some(&13));
    assert_same_files(&files(&resumed), &whole);
    // The last checkpoint is of the finished run: resuming it again gives the same files, and
    // settings given that agree with it are accepted.
    let again = Planner::resume(&path)
        .unwrap()
        .scenario(scenario())
        .algorithm_kind(algorithm)
        .population(24)
        .stop(Termination::Iterations(12))
        .seed(5)
        .without_checkpoint()
        .run()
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

/// A plan stopped by evaluations (no generation limit: the hypervolume schedule doubles its
/// stride) resumes to the uninterrupted run's files, with reserve sets smaller than the swarm.
#[test]
fn an_evaluation_budget_plan_with_its_own_reserve_resumes_to_the_same_files() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("evaluations.checkpoint");
    let run = || {
        planner(AlgorithmKind::BbCmopso)
            .reserve(10)
            .stop(Termination::Evaluations(24 * 9 + 5))
    };
    let whole = run().run().unwrap();
    assert_eq!(whole.settings.evaluations, 24 * 9 + 5);
    assert_eq!(
        whole.settings.reserve.map(|r| (r.feasible, r.infeasible)),
        Some((10, 10))
    );
    assert!(
        whole.settings.parameters.is_some(),
        "not the plan's reserve"
    );
    run()
        .checkpoint(&path, 3)
        .observer(stop_after(4))
        .run()
        .unwrap();
    let resumed = Planner::resume(&path).unwrap().run().unwrap();
    assert_same_files(&files(&resumed), &files(&whole));
}

/// A checkpoint written every 4 iterations of a whole run, resumed from the one after
/// iteration 8 (a run killed between 8 and 12 would leave it).
#[test]
fn a_periodic_checkpoint_resumes_to_the_uninterrupted_files() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.checkpoint");
    let mut kept = None;
    let whole = planner(AlgorithmKind::BbCmopso)
        .checkpoint(&path, 4)
        .observer(|view: &PlanView<'_>| {
            if view.progress().generation == 10 {
                kept = Some(std::fs::read(&path).unwrap());
            }
            ControlFlow::Continue(())
        })
        .run()
        .unwrap();
    let after_eight = dir.path().join("after-eight.checkpoint");
    std::fs::write(&after_eight, kept.unwrap()).unwrap();
    let resumed = Planner::resume(&after_eight).unwrap().run().unwrap();
    assert_same_files(&files(&resumed), &files(&whole));
}

/// FNV-1a 64, the checkpoints' checksum.
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &b| {
        (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The header, the JSON body and the optimiser's bytes of a plan checkpoint.
fn split(bytes: &[u8]) -> (String, serde_json::Value, Vec<u8>) {
    let newline = bytes.iter().position(|&b| b == b'\n').unwrap();
    let header = String::from_utf8(bytes[..newline].to_vec()).unwrap();
    let len: usize = header.split(' ').nth(2).unwrap().parse().unwrap();
    let body = &bytes[newline + 1..newline + 1 + len];
    (
        header,
        serde_json::from_slice(body).unwrap(),
        bytes[newline + 1 + len..].to_vec(),
    )
}

/// A checkpoint of format version 1 (identity: algorithm, population, iterations, seed and the
/// scenario without its `[plan]` table) still resumes, to the same files, and so does one of
/// format 2 (no digests of input files): the paper's scenario reads no file.
#[test]
fn a_format_1_or_2_checkpoint_still_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v3.checkpoint");
    let whole = files(&planner(AlgorithmKind::BbCmopso).run().unwrap());
    planner(AlgorithmKind::BbCmopso)
        .checkpoint(&path, 4)
        .observer(stop_after(6))
        .run()
        .unwrap();
    let (header, body, run) = split(&std::fs::read(&path).unwrap());
    assert!(
        header.starts_with("skyfront-plan-checkpoint 3 "),
        "{header}"
    );
    assert_eq!(body["settings"]["inputs"], serde_json::json!([]));
    let v1 = serde_json::json!({
        "identity": {
            "algorithm": "bb-cmopso",
            "population": 24,
            "iterations": 12,
            "seed": 5,
            "scenario": body["settings"]["scenario"],
        },
        "history": body["history"],
    });
    let v1 = serde_json::to_vec(&v1).unwrap();
    let mut bytes = format!(
        "skyfront-plan-checkpoint 1 {} {:016x}\n",
        v1.len(),
        fnv1a64(&v1)
    )
    .into_bytes();
    bytes.extend_from_slice(&v1);
    bytes.extend_from_slice(&run);
    let old = dir.path().join("v1.checkpoint");
    std::fs::write(&old, bytes).unwrap();
    let resumed = Planner::resume(&old).unwrap().threads(2).run().unwrap();
    assert_same_files(&files(&resumed), &whole);

    let mut v2 = body.clone();
    v2["settings"].as_object_mut().unwrap().remove("inputs");
    let v2 = serde_json::to_vec(&v2).unwrap();
    let mut bytes = format!(
        "skyfront-plan-checkpoint 2 {} {:016x}\n",
        v2.len(),
        fnv1a64(&v2)
    )
    .into_bytes();
    bytes.extend_from_slice(&v2);
    bytes.extend_from_slice(&run);
    let old = dir.path().join("v2.checkpoint");
    std::fs::write(&old, bytes).unwrap();
    let resumed = Planner::resume(&old).unwrap().run().unwrap();
    assert_same_files(&files(&resumed), &whole);
}

/// The refusal of a setting given to a resumed plan.
fn conflict(planner: Planner<'_>) -> (&'static str, String, String) {
    match planner.run() {
        Err(MissionError::ResumeConflict {
            setting,
            checkpoint,
            given,
            ..
        }) => (setting, checkpoint, given),
        other => panic!("expected a resume conflict, got {other:?}"),
    }
}

/// The refusal of a damaged checkpoint.
fn refusal(path: &Path) -> String {
    match Planner::resume(path) {
        Err(MissionError::Checkpoint { reason, .. }) => reason,
        other => panic!("expected a checkpoint error, got {other:?}"),
    }
}

#[test]
fn checkpoints_of_another_plan_or_damaged_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.checkpoint");
    planner(AlgorithmKind::BbCmopso)
        .checkpoint(&path, 5)
        .observer(stop_after(6))
        .run()
        .unwrap();
    let resumed = || Planner::resume(&path).unwrap();
    let text = |(s, c, g): (&str, String, String)| format!("{s} {c} / {g}");
    assert_eq!(
        text(conflict(resumed().algorithm_kind(AlgorithmKind::Nsga2))),
        "algorithm bb-cmopso / nsga2"
    );
    assert_eq!(text(conflict(resumed().seed(6))), "seed 5 / 6");
    assert_eq!(
        text(conflict(resumed().population(30))),
        "population 24 / 30"
    );
    assert_eq!(text(conflict(resumed().reserve(12))), "reserve 24 / 12");
    assert_eq!(
        text(conflict(resumed().stop(Termination::Iterations(13)))),
        "stopping rule 13 generations / 14 generations"
    );
    let mut other = scenario();
    other.nodes = 6;
    assert_eq!(conflict(resumed().scenario(other.clone())).0, "scenario");
    // The error names the file and both values.
    let message = resumed().seed(6).run().unwrap_err().to_string();
    assert_eq!(
        message,
        format!(
            "checkpoint {}: written by a plan with seed 5, this one has 6",
            path.display()
        )
    );

    let bytes = std::fs::read(&path).unwrap();
    let damaged = dir.path().join("damaged.checkpoint");
    let (header, body, _) = split(&bytes);
    let body_len = serde_json::to_vec(&body).unwrap().len();
    std::fs::write(&damaged, &bytes[..header.len() + 1 + body_len / 2]).unwrap();
    assert!(refusal(&damaged).starts_with("truncated"));
    let mut flipped = bytes.clone();
    let at = bytes.iter().position(|&b| b == b'\n').unwrap() + 40;
    flipped[at] ^= 1;
    std::fs::write(&damaged, &flipped).unwrap();
    assert!(refusal(&damaged).starts_with("corrupted"));
    // A damaged optimiser part is found when the run resumes it.
    let mut flipped = bytes.clone();
    let last = flipped.len() - 20;
    flipped[last] ^= 1;
    std::fs::write(&damaged, &flipped).unwrap();
    match Planner::resume(&damaged).unwrap().run() {
        Err(MissionError::Checkpoint { reason, .. }) => {
            assert!(reason.starts_with("corrupted"), "{reason}");
        }
        other => panic!("expected a checkpoint error, got {other:?}"),
    }
    std::fs::write(&damaged, b"{\"not\": \"a checkpoint\"}\n").unwrap();
    assert!(refusal(&damaged).starts_with("not a skyfront plan checkpoint"));
    let newer = String::from_utf8_lossy(&bytes).replacen(" 3 ", " 4 ", 1);
    std::fs::write(&damaged, newer.as_bytes()).unwrap();
    assert_eq!(
        refusal(&damaged),
        "format version 4, this build reads versions 1 to 3"
    );
    // A missing file is a file error.
    assert!(matches!(
        Planner::resume(dir.path().join("none")),
        Err(MissionError::File { .. })
    ));
    assert!(matches!(
        planner(AlgorithmKind::BbCmopso).checkpoint(&path, 0).run(),
        Err(MissionError::InvalidConfig {
            field: "checkpoint_every",
            ..
        })
    ));
}
