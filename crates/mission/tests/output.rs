//! The output folder of a plan without its manifest (`.skyfront-output`: a folder of a version
//! before it, or one copied without it) is replaced only when every file in it is recognisably
//! skyfront's by its contents; the files of a user that carry skyfront's names (a scenario
//! saved as `front.json`, another program's `front.csv`, a QGroundControl mission) are never
//! deleted, and neither are the run's inputs (`scenario_inputs`), whatever the folder.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

use skyfront_mission::output::{MANIFEST_NAME, scenario_inputs};
use skyfront_mission::{
    GeographicOrigin, MissionError, PlanConfig, PlanResult, plan, write_output_dir,
};
use skyfront_trajectory::Scenario;

fn small_result(placed: bool) -> PlanResult {
    let mut scenario = Scenario::paper();
    scenario.nodes = 5;
    if placed {
        scenario.plan.geographic_origin = Some(GeographicOrigin {
            latitude: 47.37,
            longitude: 8.54,
            altitude: 400.0,
        });
    }
    let config = PlanConfig {
        population: 16,
        generations: 3,
        seed: 3,
        threads: Some(1),
        ..PlanConfig::default()
    };
    plan(&scenario, &config, |_| std::ops::ControlFlow::Continue(())).unwrap()
}

/// Every file of `dir` with its bytes, sorted by name.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().into_string().unwrap(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    entries.sort();
    entries
}

/// A folder holding `files`.
fn folder(root: &Path, name: &str, files: &[(&str, &[u8])]) -> PathBuf {
    let dir = root.join(name);
    std::fs::create_dir(&dir).unwrap();
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    dir
}

/// `write_output_dir` refuses `dir` with one line naming `names`, and leaves it as it was.
fn assert_refused(result: &PlanResult, dir: &Path, names: &str) {
    let before = contents(dir);
    let error = write_output_dir(result, dir).unwrap_err();
    assert!(
        matches!(error, MissionError::OutputDirectory { .. }),
        "{error}"
    );
    let error = error.to_string();
    assert!(
        error.contains(&format!(
            "holds {names}, not recognised as written by skyfront"
        )),
        "{error}"
    );
    assert!(error.contains("choose another output folder"), "{error}");
    assert!(!error.contains('\n'), "{error}");
    assert_eq!(contents(dir), before);
}

// QA's defect 2: a folder without a manifest whose files carry the names plan writes was
// replaced, deleting the user's scenario saved as front.json, a QGroundControl mission beside
// another program's front.csv, and the front.csv of `skyfront optimize`.
#[test]
fn users_files_with_the_plans_names_are_never_deleted() {
    let result = small_result(false);
    let root = tempfile::tempdir().unwrap();
    let scenario = Scenario::paper().to_json_string().unwrap();
    let run1 = folder(root.path(), "run1", &[("front.json", scenario.as_bytes())]);
    assert_refused(&result, &run1, "front.json");
    let survey = folder(
        root.path(),
        "survey",
        &[
            ("mission_survey.plan", br#"{"fileType": "Plan"}"#),
            ("front.csv", b"a,b\n"),
        ],
    );
    assert_refused(&result, &survey, "front.csv, mission_survey.plan");
    let results = folder(
        root.path(),
        "results",
        &[("front.csv", b"f1,f2,x1,x2\n1,2,0.5,0.5\n")],
    );
    assert_refused(&result, &results, "front.csv");
    // A new or an empty folder is the way out.
    write_output_dir(&result, &root.path().join("new")).unwrap();
    let empty = folder(root.path(), "empty", &[]);
    write_output_dir(&result, &empty).unwrap();
}

// The files of a plan are recognised by their contents: a folder copied without its manifest
// is replaced as before, planar or placed on the Earth; its mission files (QGroundControl's
// formats, which do not say who wrote them) are not, and keep the folder.
#[test]
fn a_plan_folder_without_its_manifest_is_recognised_by_its_contents() {
    let root = tempfile::tempdir().unwrap();
    for placed in [false, true] {
        let result = small_result(placed);
        let out = root.path().join(format!("placed-{placed}"));
        write_output_dir(&result, &out).unwrap();
        let written = contents(&out);
        std::fs::remove_file(out.join(MANIFEST_NAME)).unwrap();
        let missions: Vec<String> = written
            .iter()
            .map(|(name, _)| name.clone())
            .filter(|name| name.starts_with("mission_"))
            .collect();
        assert_eq!(!missions.is_empty(), placed, "{missions:?}");
        if placed {
            let error = write_output_dir(&result, &out).unwrap_err().to_string();
            assert!(error.contains("mission_"), "{error}");
            for name in &missions {
                std::fs::remove_file(out.join(name)).unwrap();
            }
        }
        write_output_dir(&result, &out).unwrap();
        assert_eq!(contents(&out), written);
    }
}

#[test]
fn the_inputs_of_a_scenario_are_its_dem_prj_and_zone_file() {
    let toml = "nodes = 4\ncrs = \"EPSG:32633\"\n[terrain]\nsource = \"file\"\npath = \"dem/d.asc\"\n[airspace]\nfile = \"zones.geojson\"\n";
    let mut scenario = Scenario::from_toml_str(toml).unwrap();
    scenario.base_dir = Some(PathBuf::from("/data/site"));
    let inputs: Vec<PathBuf> = scenario_inputs(&scenario)
        .into_iter()
        .map(|(p, _)| p)
        .collect();
    for expected in [
        "/data/site/dem/d.asc",
        "/data/site/dem/d.prj",
        "/data/site/dem/d.PRJ",
        "/data/site/zones.geojson",
    ] {
        assert!(inputs.contains(&PathBuf::from(expected)), "{inputs:?}");
    }
    assert!(scenario_inputs(&Scenario::paper()).is_empty());
}

/// `write_output_dir` (and so Python's `PlanResult.write`) never replaces a folder holding an
/// input of the run, even one its manifest lists (a zone file saved over a previous run's
/// `trajectories.geojson`): the same protection as `skyfront plan`'s (QA of 2026-12-25).
#[test]
fn write_output_dir_refuses_a_folder_holding_an_input_of_the_run() {
    let mut result = small_result(false);
    assert!(result.inputs.is_empty(), "the paper scenario reads no file");
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    let written = write_output_dir(&result, &dir).unwrap();
    assert!(written.iter().any(|name| name == "front.csv"));
    let before = contents(&dir);
    result.inputs = vec![(dir.join("front.csv"), "the zone file (airspace.file)")];
    let error = write_output_dir(&result, &dir).unwrap_err();
    assert!(
        matches!(error, MissionError::OutputDirectory { .. }),
        "{error}"
    );
    assert!(
        error.to_string().contains("the zone file (airspace.file)"),
        "{error}"
    );
    assert_eq!(contents(&dir), before);
}
