//! The files a plan's scenario reads (its DEM, the DEM's `.prj`, its zone file) and its
//! checkpoint: a checkpoint never replaces one of them, even when asked to overwrite, and a
//! resumed plan refuses them when they are not the files the checkpointed run read, naming
//! the file (QA defects 3 and 4 of the checkpoint).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use skyfront_geometry::{Dem, LengthUnit};
use skyfront_mission::{MissionError, OutputFile, PlanConfig, PlanView, Planner, output_files};
use skyfront_trajectory::Scenario;
use skyfront_trajectory::scenario::TerrainSource;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(name)
}

/// The Jacksboro fixture in `dir` with its own copies of the DEM (`dem.asc`), its `.prj`
/// (`dem.prj`) and the zone file (`zones.geojson`, `[airspace] file`): `dir/s.toml`.
fn jacksboro_in(dir: &Path) -> Scenario {
    std::fs::copy(
        fixture("../geometry/tests/fixtures/jacksboro_dem.asc"),
        dir.join("dem.asc"),
    )
    .unwrap();
    std::fs::copy(
        fixture("../geometry/tests/fixtures/jacksboro_dem.prj"),
        dir.join("dem.prj"),
    )
    .unwrap();
    std::fs::copy(
        fixture("tests/fixtures/jacksboro_zones.geojson"),
        dir.join("zones.geojson"),
    )
    .unwrap();
    let text = std::fs::read_to_string(fixture("tests/fixtures/jacksboro.toml")).unwrap();
    let text = text.replace(
        "path = \"../../../geometry/tests/fixtures/jacksboro_dem.asc\"",
        "path = \"dem.asc\"",
    );
    assert!(text.contains("path = \"dem.asc\""));
    let path = dir.join("s.toml");
    std::fs::write(&path, text + "\n[airspace]\nfile = \"zones.geojson\"\n").unwrap();
    let scenario = Scenario::from_path(&path).unwrap();
    assert!(scenario.airspace.file.is_some());
    scenario
}

fn planner(scenario: &Scenario) -> Planner<'static> {
    Planner::from_config(
        scenario.clone(),
        &PlanConfig {
            population: 20,
            generations: 4,
            seed: 5,
            threads: Some(2),
            ..PlanConfig::default()
        },
    )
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

/// Every file the scenario reads, and the place of a `.PRJ` sidecar that does not exist, is
/// refused as the checkpoint, with or without `overwrite`, and left as it was.
#[test]
fn no_file_the_scenario_reads_is_ever_a_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = jacksboro_in(dir.path());
    let snapshot = |name: &str| std::fs::read(dir.path().join(name)).ok();
    let before: Vec<_> = ["dem.asc", "dem.prj", "zones.geojson", "s.toml"]
        .iter()
        .map(|name| snapshot(name))
        .collect();
    // A hard link to the zone file is the same file.
    std::fs::hard_link(dir.path().join("zones.geojson"), dir.path().join("link")).unwrap();
    for (target, what) in [
        ("zones.geojson", "zone file"),
        ("link", "zone file"),
        ("dem.asc", "terrain file"),
        ("dem.prj", "terrain file's .prj sidecar"),
        ("dem.PRJ", "terrain file's .prj sidecar"),
    ] {
        for overwrite in [false, true] {
            let path = dir.path().join(target);
            let error = planner(&scenario)
                .checkpoint(&path, 1)
                .overwrite_checkpoint(overwrite)
                .run()
                .unwrap_err();
            let MissionError::Checkpoint { reason, .. } = &error else {
                panic!("expected a checkpoint refusal for {target}, got {error:?}");
            };
            assert!(
                reason.contains(&format!("is the scenario's {what}"))
                    && reason.contains("never replaced"),
                "{target}: {reason}"
            );
            assert_eq!(error.to_string().lines().count(), 1);
        }
    }
    // A relative path to the same place is the same place.
    let here = std::env::current_dir().unwrap();
    let relative = pathdiff(&dir.path().join("zones.geojson"), &here);
    assert!(matches!(
        planner(&scenario)
            .checkpoint(&relative, 1)
            .overwrite_checkpoint(true)
            .run(),
        Err(MissionError::Checkpoint { .. })
    ));
    let after: Vec<_> = ["dem.asc", "dem.prj", "zones.geojson", "s.toml"]
        .iter()
        .map(|name| snapshot(name))
        .collect();
    assert_eq!(before, after);
    assert!(!dir.path().join("dem.PRJ").exists());
}

/// `to` written relative to `from` with `..` components.
fn pathdiff(to: &Path, from: &Path) -> PathBuf {
    let to: Vec<_> = to.components().collect();
    let from: Vec<_> = from.components().collect();
    let common = to.iter().zip(&from).take_while(|(a, b)| a == b).count();
    let mut path = PathBuf::new();
    for _ in common..from.len() {
        path.push("..");
    }
    for part in &to[common..] {
        path.push(part);
    }
    path
}

/// The refusal of a resumed plan for a file that is not the checkpointed run's.
fn input_changed(checkpoint: &Path) -> (String, PathBuf, String, String) {
    match Planner::resume(checkpoint).unwrap().run() {
        Err(error @ MissionError::InputChanged { .. }) => {
            let message = error.to_string();
            let MissionError::InputChanged {
                what, file, change, ..
            } = error
            else {
                unreachable!()
            };
            (what.to_owned(), file, change, message)
        }
        Err(other) => panic!("expected an input refusal, got {other}"),
        Ok(_) => panic!("expected an input refusal, the plan resumed"),
    }
}

/// Each height of the `.asc` DEM `path` raised by `by` (the header kept).
fn raise_dem(path: &Path, by: f64) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let is_header = |line: &str| line.starts_with(|c: char| c.is_ascii_alphabetic());
    for line in lines.iter_mut().filter(|line| !is_header(line)) {
        *line = line
            .split_whitespace()
            .map(|v| (v.parse::<f64>().unwrap() + by).to_string())
            .collect::<Vec<_>>()
            .join(" ");
    }
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

/// The QA case: a checkpointed plan over the DEM, the DEM raised, `resume` refuses it naming
/// the DEM (before: it planned over the new heights and wrote other objectives); the zone
/// file and the `.prj` the same; with every file restored it resumes to the uninterrupted
/// files.
#[test]
fn a_resumed_plan_refuses_a_changed_dem_prj_or_zone_file_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = jacksboro_in(dir.path());
    let checkpoint = dir.path().join("plan.ck");
    let whole = files(&planner(&scenario).run().unwrap());
    planner(&scenario)
        .checkpoint(&checkpoint, 1)
        .observer(|view: &PlanView<'_>| {
            if view.progress().generation == 2 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .run()
        .unwrap();
    // The checkpoint records the digest of each file, the DEM's as the plan computed it.
    let bytes = std::fs::read(&checkpoint).unwrap();
    assert!(bytes.starts_with(b"skyfront-plan-checkpoint 3 "));
    let newline = bytes.iter().position(|&b| b == b'\n').unwrap();
    let header = std::str::from_utf8(&bytes[..newline]).unwrap().to_owned();
    let len: usize = header.split(' ').nth(2).unwrap().parse().unwrap();
    let body: serde_json::Value =
        serde_json::from_slice(&bytes[newline + 1..newline + 1 + len]).unwrap();
    let inputs = body["settings"]["inputs"].as_array().unwrap();
    let fields: Vec<&str> = inputs
        .iter()
        .map(|i| i["field"].as_str().unwrap())
        .collect();
    assert_eq!(
        fields,
        ["terrain.path", "terrain.path .prj", "airspace.file"]
    );
    assert_eq!(
        inputs[0]["digest"].as_str().unwrap(),
        Dem::digest(dir.path().join("dem.asc")).unwrap()
    );

    let dem = dir.path().join("dem.asc");
    let kept = |name: &str| std::fs::read(dir.path().join(name)).unwrap();
    let (dem_bytes, prj_bytes, zone_bytes) =
        (kept("dem.asc"), kept("dem.prj"), kept("zones.geojson"));

    raise_dem(&dem, 0.1);
    let (what, file, change, message) = input_changed(&checkpoint);
    assert_eq!(what, "terrain file");
    assert!(file.ends_with("dem.asc"), "{}", file.display());
    assert!(
        change.starts_with("has changed since the checkpoint was written"),
        "{change}"
    );
    assert!(
        message.contains("restore it") && message.contains("start a new plan"),
        "{message}"
    );
    assert_eq!(message.lines().count(), 1);
    // A DEM that no longer reads is named as changed, not as a bad DEM.
    std::fs::write(&dem, b"not a dem\n").unwrap();
    let (what, _, change, _) = input_changed(&checkpoint);
    assert_eq!(what, "terrain file");
    assert!(change.starts_with("has changed"), "{change}");
    std::fs::remove_file(&dem).unwrap();
    let (what, _, change, _) = input_changed(&checkpoint);
    assert_eq!(what, "terrain file");
    assert!(change.starts_with("can no longer be read"), "{change}");
    std::fs::write(&dem, &dem_bytes).unwrap();

    let zones = dir.path().join("zones.geojson");
    std::fs::write(&zones, [zone_bytes.as_slice(), b" "].concat()).unwrap();
    let (what, file, _, _) = input_changed(&checkpoint);
    assert_eq!(what, "zone file");
    assert!(file.ends_with("zones.geojson"));
    std::fs::write(&zones, &zone_bytes).unwrap();

    let prj = dir.path().join("dem.prj");
    std::fs::write(&prj, [prj_bytes.as_slice(), b" "].concat()).unwrap();
    let (what, file, _, _) = input_changed(&checkpoint);
    assert_eq!(what, "terrain file's .prj sidecar");
    assert!(file.ends_with("dem.prj"));
    std::fs::remove_file(&prj).unwrap();
    let (what, _, change, _) = input_changed(&checkpoint);
    assert_eq!(what, "terrain file's .prj sidecar");
    assert!(change.contains("is not read any more"), "{change}");
    std::fs::write(&prj, &prj_bytes).unwrap();

    // The files as they were: the uninterrupted run's files.
    let resumed = Planner::resume(&checkpoint).unwrap().run().unwrap();
    assert_same_files(&files(&resumed), &whole);

    // A checkpoint of format 2 (no digests) of a scenario that reads files is refused.
    let mut body = body;
    body["settings"]
        .as_object_mut()
        .unwrap()
        .remove("inputs")
        .unwrap();
    let body = serde_json::to_vec(&body).unwrap();
    let fnv = body.iter().fold(0xcbf2_9ce4_8422_2325_u64, |hash, &b| {
        (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    let mut old = format!("skyfront-plan-checkpoint 2 {} {fnv:016x}\n", body.len()).into_bytes();
    old.extend_from_slice(&body);
    old.extend_from_slice(&bytes[newline + 1 + len..]);
    let old_path = dir.path().join("v2.ck");
    std::fs::write(&old_path, old).unwrap();
    match Planner::resume(&old_path).unwrap().run() {
        Err(MissionError::Checkpoint { reason, .. }) => {
            assert!(
                reason.contains("format before version 3") && reason.contains("dem.asc"),
                "{reason}"
            );
        }
        other => panic!("expected a checkpoint refusal, got {:?}", other.map(|_| ())),
    }
}

/// A planar scenario over a DEM file (its digest taken for the checkpoint, not by the
/// problem's build): a changed DEM is refused on resume.
#[test]
fn a_planar_plan_over_a_dem_refuses_a_changed_dem_on_resume() {
    let dir = tempfile::tempdir().unwrap();
    let mut scenario = Scenario::paper();
    scenario.nodes = 5;
    let grid = skyfront_trajectory::terrain::load_terrain(&scenario).unwrap();
    let dem = dir.path().join("paper.asc");
    std::fs::write(&dem, grid.to_asc_string()).unwrap();
    scenario.terrain = TerrainSource::File {
        lookup: scenario.terrain.lookup(),
        path: dem.clone(),
        unit: LengthUnit::Kilometre,
        no_data: skyfront_geometry::NoDataPolicy::default(),
        crs: None,
    };
    let checkpoint = dir.path().join("plan.ck");
    planner(&scenario)
        .checkpoint(&checkpoint, 1)
        .observer(|view: &PlanView<'_>| {
            if view.progress().generation == 2 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .run()
        .unwrap();
    // Unchanged, it resumes.
    Planner::resume(&checkpoint)
        .unwrap()
        .without_checkpoint()
        .run()
        .unwrap();
    raise_dem(&dem, 0.01);
    let (what, file, change, _) = input_changed(&checkpoint);
    assert_eq!(what, "terrain file");
    assert_eq!(file, dem);
    assert!(change.starts_with("has changed"), "{change}");
}
