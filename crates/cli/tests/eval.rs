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
