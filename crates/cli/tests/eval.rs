//! Integration tests of `skyfront eval` and `skyfront scenario`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::type_complexity
)]

use std::process::{Command, Output};

fn skyfront(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skyfront"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// A straight line at 3 km from (0, 0, 0.5) to (100, 100, 0.5) with 15 intermediate nodes.
fn straight_csv() -> String {
    let mut text = String::from("x,y,h\n");
    for i in 0..=16 {
        let t = f64::from(i) / 16.0;
        let h = if i == 0 || i == 16 { 0.5 } else { 3.0 };
        text.push_str(&format!("{},{},{}\n", 100.0 * t, 100.0 * t, h));
    }
    text
}

#[test]
fn scenario_paper_prints_toml_that_parses_back() {
    let output = skyfront(&["scenario", "paper"]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let text = String::from_utf8(output.stdout).unwrap();
    let parsed = skyfront_trajectory::Scenario::from_toml_str(&text).unwrap();
    assert_eq!(parsed, skyfront_trajectory::Scenario::paper());
    let output = skyfront(&["scenario", "paper", "--format", "json"]);
    let parsed =
        skyfront_trajectory::Scenario::from_json_str(&String::from_utf8(output.stdout).unwrap())
            .unwrap();
    assert_eq!(parsed, skyfront_trajectory::Scenario::paper());
}

#[test]
fn eval_prints_the_specified_json() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("paper.toml");
    let trajectory = dir.path().join("straight.csv");
    std::fs::write(
        &scenario,
        skyfront_trajectory::Scenario::paper()
            .to_toml_string()
            .unwrap(),
    )
    .unwrap();
    std::fs::write(&trajectory, straight_csv()).unwrap();
    let output = skyfront(&[
        "eval",
        "--scenario",
        scenario.to_str().unwrap(),
        "--trajectory",
        trajectory.to_str().unwrap(),
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let object = json.as_object().unwrap();
    let mut keys: Vec<_> = object.keys().cloned().collect();
    keys.sort();
    assert_eq!(keys, ["constraints", "feasible", "length", "objectives"]);
    let objectives = json["objectives"].as_object().unwrap();
    for key in ["E_f1", "sigma_f1", "E_f2", "sigma_f2", "E_f3", "sigma_f3"] {
        assert!(objectives[key].as_f64().unwrap() > 0.0, "{key}");
    }
    assert_eq!(objectives.len(), 6);
    // The straight line is 100 sqrt(2) long horizontally, plus the 2.5 km climbs.
    let length = json["length"].as_f64().unwrap();
    assert!(length > 141.42 && length < 143.0, "{length}");
    // E f1 = 5.975 L + 12.31.
    let e_f1 = objectives["E_f1"].as_f64().unwrap();
    assert!((e_f1 - (5.975 * length + 12.31)).abs() < 1e-9);
    let constraints = json["constraints"].as_array().unwrap();
    // 1 + 16 + 15 + 16 + 16 + 1 entries for N = 15.
    assert_eq!(constraints.len(), 65);
    for c in constraints {
        let entry = c.as_object().unwrap();
        let mut fields: Vec<_> = entry.keys().cloned().collect();
        fields.sort();
        assert_eq!(fields, ["name", "segment", "value", "violation"]);
        let (value, violation) = (
            c["value"].as_f64().unwrap(),
            c["violation"].as_f64().unwrap(),
        );
        assert_eq!(violation, value.max(0.0));
    }
    assert_eq!(constraints[0]["name"], "max_length");
    assert_eq!(json["feasible"], true);
}

/// A plan file is one thing everywhere: the file `skyfront plan` reads, `[plan]` table and
/// all, is what `skyfront eval` reads too (and gives the same verdict as without the table).
#[test]
fn eval_accepts_the_plan_table_of_skyfront_plan() {
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("plain.toml");
    let with_plan = dir.path().join("with_plan.toml");
    let trajectory = dir.path().join("straight.csv");
    std::fs::write(&plain, "name = \"x\"\n").unwrap();
    std::fs::write(
        &with_plan,
        "name = \"x\"\n[plan]\ngeographic_origin = { latitude = 47.0, longitude = 8.0, altitude = 400.0 }\n\
         [[plan.choices]]\nrule = \"knee\"\nlabel = \"k\"\n",
    )
    .unwrap();
    std::fs::write(&trajectory, straight_csv()).unwrap();
    let eval = |scenario: &std::path::Path| {
        let output = skyfront(&[
            "eval",
            "--scenario",
            scenario.to_str().unwrap(),
            "--trajectory",
            trajectory.to_str().unwrap(),
        ]);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        output.stdout
    };
    assert_eq!(eval(&plain), eval(&with_plan));
}

#[test]
fn eval_reports_bad_input_without_panicking() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("s.toml");
    std::fs::write(&scenario, "nodes = 15\n").unwrap();
    let bad_header = dir.path().join("bad.csv");
    std::fs::write(&bad_header, "x,y,z\n0,0,0.5\n100,100,0.5\n").unwrap();
    let wrong_start = dir.path().join("start.csv");
    std::fs::write(&wrong_start, "x,y,h\n1,0,0.5\n100,100,0.5\n").unwrap();
    let not_number = dir.path().join("nan.csv");
    std::fs::write(&not_number, "x,y,h\n0,0,zero\n100,100,0.5\n").unwrap();
    for (file, expected) in [
        (&bad_header, "header must be x,y,h"),
        (&wrong_start, "start"),
        (&not_number, "not a number"),
    ] {
        let output = skyfront(&[
            "eval",
            "--scenario",
            scenario.to_str().unwrap(),
            "--trajectory",
            file.to_str().unwrap(),
        ]);
        assert!(!output.status.success());
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains(expected), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    let bad_scenario = dir.path().join("bad.toml");
    std::fs::write(&bad_scenario, "nodes = 0\n").unwrap();
    let output = skyfront(&[
        "eval",
        "--scenario",
        bad_scenario.to_str().unwrap(),
        "--trajectory",
        wrong_start.to_str().unwrap(),
    ]);
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("nodes"));
}

/// Plans `scenario` with the library (small run), writes its front.csv into `dir`, then feeds
/// every row back to `skyfront eval --index`: the objectives must be the ones front.csv holds.
fn front_rows_evaluate_back(scenario_path: &std::path::Path, dir: &std::path::Path) -> usize {
    let scenario = skyfront_trajectory::Scenario::from_path(scenario_path).unwrap();
    let config = skyfront_mission::PlanConfig {
        population: 24,
        generations: 9,
        seed: 3,
        ..skyfront_mission::PlanConfig::default()
    };
    let result =
        skyfront_mission::plan(&scenario, &config, |_| std::ops::ControlFlow::Continue(()))
            .unwrap();
    let front = dir.join("front.csv");
    let mut bytes = Vec::new();
    skyfront_mission::write_front_csv(&result, &mut bytes).unwrap();
    std::fs::write(&front, &bytes).unwrap();
    let mut reader = csv::Reader::from_reader(bytes.as_slice());
    let header = reader.headers().unwrap().clone();
    let mut rows = 0;
    for record in reader.records() {
        let record = record.unwrap();
        let output = skyfront(&[
            "eval",
            "--scenario",
            scenario_path.to_str().unwrap(),
            "--trajectory",
            front.to_str().unwrap(),
            "--index",
            &record[0],
        ]);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
        assert_eq!(json["feasible"], true);
        for key in ["E_f1", "sigma_f1", "E_f2", "sigma_f2", "E_f3", "sigma_f3"] {
            let column = header.iter().position(|h| h == key).unwrap();
            let stored: f64 = record[column].parse().unwrap();
            let again = json["objectives"][key].as_f64().unwrap();
            assert!(
                (stored - again).abs() <= 1e-9 * stored.abs().max(1.0),
                "row {} {key}: front.csv {stored}, eval {again}",
                &record[0]
            );
        }
        rows += 1;
    }
    rows
}

#[test]
fn a_front_csv_row_of_a_geographic_plan_evaluates_to_its_objectives() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../mission/tests/fixtures/jacksboro.toml");
    assert!(front_rows_evaluate_back(&scenario, dir.path()) > 0);
}

#[test]
fn a_front_csv_row_of_a_planar_plan_evaluates_to_its_objectives() {
    let dir = tempfile::tempdir().unwrap();
    let mut paper = skyfront_trajectory::Scenario::paper();
    paper.nodes = 5;
    let scenario = dir.path().join("paper.toml");
    std::fs::write(&scenario, paper.to_toml_string().unwrap()).unwrap();
    assert!(front_rows_evaluate_back(&scenario, dir.path()) > 0);
}

#[test]
fn a_front_csv_needs_an_index_and_the_index_must_exist() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("paper.toml");
    std::fs::write(
        &scenario,
        skyfront_trajectory::Scenario::paper()
            .to_toml_string()
            .unwrap(),
    )
    .unwrap();
    let front = dir.path().join("front.csv");
    std::fs::write(
        &front,
        "index,E_f1,x0,y0,h0,x1,y1,h1\n0,1.0,0,0,0.5,100,100,0.5\n",
    )
    .unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec![
            "eval",
            "--scenario",
            scenario.to_str().unwrap(),
            "--trajectory",
            front.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let output = skyfront(&args);
        assert!(!output.status.success());
        String::from_utf8_lossy(&output.stderr).into_owned()
    };
    assert!(run(&[]).contains("give --index"), "{}", run(&[]));
    let missing = run(&["--index", "4"]);
    assert!(missing.contains("no row with index 4"), "{missing}");
}
