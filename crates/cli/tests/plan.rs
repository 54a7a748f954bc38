//! `skyfront plan` end to end: a small run on a small scenario, its files checked against each
//! other and against the library (every trajectory re-evaluated from the scenario stored in
//! `front.json`), determinism across thread counts, and bad input.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use skyfront_trajectory::{Scenario, TrajectoryProblem};

/// A small scenario: the paper's, with fewer nodes and a geographic origin (so the
/// QGroundControl missions are written too) and one extra choice rule.
const SMALL_SCENARIO: &str = r#"
name = "small test"
nodes = 6

[plan]
geographic_origin = { latitude = 47.0, longitude = 8.0, altitude = 400.0 }

[[plan.choices]]
rule = "weighted"
label = "fast"
weights = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]

[[plan.choices]]
rule = "knee"
label = "knee"
"#;

/// The one spelling of the objective keys in every file (docs/plan.md).
const OBJECTIVE_KEYS: [&str; 6] = ["E_f1", "sigma_f1", "E_f2", "sigma_f2", "E_f3", "sigma_f3"];

fn skyfront() -> Command {
    Command::new(env!("CARGO_BIN_EXE_skyfront"))
}

fn plan(scenario: &Path, out: &Path, threads: usize) -> Output {
    skyfront()
        .args([
            "plan",
            "--population",
            "40",
            "--iterations",
            "25",
            "--seed",
            "3",
        ])
        .arg("--threads")
        .arg(threads.to_string())
        .arg("--scenario")
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn assert_success(output: &Output) {
    assert!(
        output.status.success(),
        "skyfront plan failed:\nstdout: {}\nstderr: {}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

struct Run {
    _root: tempfile::TempDir,
    out: PathBuf,
    scenario: PathBuf,
    stdout: String,
}

fn small_run(threads: usize) -> Run {
    let root = tempfile::tempdir().unwrap();
    let scenario = root.path().join("small.toml");
    std::fs::write(&scenario, SMALL_SCENARIO).unwrap();
    let out = root.path().join("out");
    let output = plan(&scenario, &out, threads);
    assert_success(&output);
    Run {
        stdout: String::from_utf8(output.stdout).unwrap(),
        _root: root,
        out,
        scenario,
    }
}

#[test]
fn the_files_are_parseable_consistent_and_feasible() {
    let run = small_run(2);
    let front = read_json(&run.out.join("front.json"));
    assert_eq!(front["format"], "skyfront-plan-front");
    assert_eq!(front["seed"], 3);
    assert_eq!(front["settings"]["population"], 40);
    let trajectories = front["trajectories"].as_array().unwrap();
    assert!(!trajectories.is_empty());

    // front.csv: one row per trajectory, numbers read back exactly (Rust's parser rounds
    // correctly; serde_json's default float parser may be off by an ulp, so front.json is
    // compared within a few ulps).
    let choices = front["choices"].as_array().unwrap();
    let labels: Vec<&str> = choices
        .iter()
        .map(|c| c["label"].as_str().unwrap())
        .collect();
    assert_eq!(labels, ["fast", "knee"]);
    let mut reader = csv::Reader::from_path(run.out.join("front.csv")).unwrap();
    let headers = reader.headers().unwrap().clone();
    let objective_headers: Vec<&str> = (1..7).map(|i| &headers[i]).collect();
    assert_eq!(objective_headers, OBJECTIVE_KEYS);
    assert_eq!(&headers[7], "chosen_fast");
    assert_eq!(&headers[9], "terrain_margin_m");
    assert_eq!(&headers[10], "x0");
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), trajectories.len());
    let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(1.0);
    let mut points: Vec<Vec<[f64; 3]>> = Vec::new();
    let mut objectives: Vec<[f64; 6]> = Vec::new();
    for (index, (row, trajectory)) in rows.iter().zip(trajectories).enumerate() {
        assert_eq!(row[0].parse::<usize>().unwrap(), index);
        assert_eq!(trajectory["index"], index);
        let values: [f64; 6] = std::array::from_fn(|k| row[1 + k].parse().unwrap());
        for (value, key) in values.iter().zip(OBJECTIVE_KEYS) {
            assert!(
                close(*value, trajectory["objectives"][key].as_f64().unwrap()),
                "{key}"
            );
        }
        objectives.push(values);
        for (c, choice) in choices.iter().enumerate() {
            let chosen = choice["index"].as_u64() == Some(index as u64);
            assert_eq!(&row[7 + c], if chosen { "1" } else { "0" });
            let listed = trajectory["chosen"]
                .as_array()
                .unwrap()
                .iter()
                .any(|l| l == &choice["label"]);
            assert_eq!(listed, chosen);
        }
        let coordinates: Vec<f64> = (10..row.len()).map(|i| row[i].parse().unwrap()).collect();
        let waypoints: Vec<[f64; 3]> = coordinates.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        let stored: Vec<[f64; 3]> =
            serde_json::from_value(trajectory["waypoints"].clone()).unwrap();
        assert_eq!(waypoints.len(), 8);
        assert_eq!(stored.len(), 8);
        for (a, b) in waypoints.iter().flatten().zip(stored.iter().flatten()) {
            assert!(close(*a, *b));
        }
        points.push(waypoints);
    }

    // Every trajectory is feasible for the scenario file (read by the library, [plan] table
    // and all) and has the objectives the files give.
    let scenario = Scenario::from_path(&run.scenario).unwrap();
    assert_eq!(scenario.plan.choices.as_ref().map(Vec::len), Some(2));
    let problem = TrajectoryProblem::new(scenario).unwrap();
    for (index, (waypoints, values)) in points.iter().zip(&objectives).enumerate() {
        let x: Vec<f64> = waypoints[1..7].iter().flatten().copied().collect();
        let evaluation = problem.evaluate_decision(&x).unwrap();
        assert!(evaluation.feasible, "trajectory {index} infeasible");
        for (value, stored) in evaluation.moments.e_sigma().iter().zip(values) {
            assert!((value - stored).abs() <= 1e-9 * value.abs().max(1.0));
        }
    }
    // The scenario stored in front.json rebuilds the same problem.
    let stored: Scenario = serde_json::from_value(front["scenario"].clone()).unwrap();
    assert_eq!(stored.nodes, 6);
    let rebuilt = TrajectoryProblem::new(stored).unwrap();
    let x: Vec<f64> = points[0][1..7].iter().flatten().copied().collect();
    let again = rebuilt.evaluate_decision(&x).unwrap().moments.e_sigma();
    for (value, stored) in again.iter().zip(&objectives[0]) {
        assert!((value - stored).abs() <= 1e-9 * value.abs().max(1.0));
    }

    // GeoJSON: one LineString per trajectory, WGS84 near the origin, the same chosen labels.
    let geojson = read_json(&run.out.join("trajectories.geojson"));
    assert_eq!(geojson["type"], "FeatureCollection");
    let lines: Vec<&serde_json::Value> = geojson["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["geometry"]["type"] == "LineString")
        .collect();
    assert_eq!(lines.len(), trajectories.len());
    for (line, trajectory) in lines.iter().zip(trajectories) {
        assert_eq!(line["properties"]["chosen"], trajectory["chosen"]);
        for position in line["geometry"]["coordinates"].as_array().unwrap() {
            let (longitude, latitude) =
                (position[0].as_f64().unwrap(), position[1].as_f64().unwrap());
            // x = 0 (the origin's meridian) comes back within an ulp either side of 8 E; the
            // frame's line y = 0 runs south of the parallel 47 N away from the origin (by
            // 0.0076 degrees at 100 km).
            assert!(
                (8.0 - 1e-9..9.4).contains(&longitude) && (46.99..48.0).contains(&latitude),
                "{longitude} {latitude}"
            );
        }
    }

    // A QGroundControl mission and a QGC WPL 110 file per choice whose flight is not
    // refused: a take-off first, the chosen trajectory's nodes, a landing last.
    let missions = front["missions"].as_array().unwrap();
    for choice in choices {
        let label = choice["label"].as_str().unwrap();
        let index = choice["index"].as_u64().unwrap() as usize;
        let flight = missions
            .iter()
            .find(|m| m["index"].as_u64() == Some(index as u64))
            .unwrap();
        let path = run.out.join(format!("mission_{label}.plan"));
        assert_eq!(path.exists(), flight["status"] == "flyable", "{flight}");
        assert_eq!(
            run.out.join(format!("mission_{label}.waypoints")).exists(),
            path.exists()
        );
        if !path.exists() {
            assert!(
                flight["reason"].as_str().unwrap().contains("short"),
                "{flight}"
            );
            continue;
        }
        let mission = read_json(&path);
        assert_eq!(mission["fileType"], "Plan");
        let items = mission["mission"]["items"].as_array().unwrap();
        assert_eq!(items[0]["command"], 22);
        assert_eq!(items.last().unwrap()["command"], 21);
        let waypoints: Vec<&serde_json::Value> =
            items.iter().filter(|i| i["command"] == 16).collect();
        // Nodes 1..N (the climb-out skips the start), then the glide's entry.
        for (item, point) in waypoints.iter().zip(&points[index][1..]) {
            let altitude = item["params"][6].as_f64().unwrap();
            assert!((altitude - (400.0 + point[2] * 1000.0)).abs() < 1e-6);
        }
    }
    assert!(
        run.stdout
            .contains("Missions (fixed wing, PX4, cruise 15 m/s)")
    );

    // The pictures are SVG documents, and the summary shows the table and the choices.
    for picture in ["map.svg", "front.svg", "profile.svg", "convergence.svg"] {
        let text = std::fs::read_to_string(run.out.join(picture)).unwrap();
        assert!(
            text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
            "{picture}"
        );
    }
    assert!(run.stdout.contains("Pareto trajectories"));
    assert!(run.stdout.contains("fast"));
    assert!(run.scenario.exists());
}

#[test]
fn the_same_seed_gives_the_same_files_whatever_the_thread_count() {
    let one = small_run(1);
    let two = small_run(2);
    let mut names: Vec<String> = std::fs::read_dir(&one.out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert!(names.len() >= 9, "{names:?}");
    for name in names {
        let a = std::fs::read(one.out.join(&name)).unwrap();
        let b = std::fs::read(two.out.join(&name)).unwrap();
        assert!(a == b, "{name} differs between 1 and 2 threads");
    }
}

/// The command line is a thin shell: `skyfront plan` writes exactly the files the library
/// call `skyfront_mission::plan` + `output_files` makes for the same settings.
#[test]
fn the_command_writes_the_files_of_the_library_call() {
    let root = tempfile::tempdir().unwrap();
    let scenario = root.path().join("small.toml");
    std::fs::write(&scenario, SMALL_SCENARIO).unwrap();
    let out = root.path().join("out");
    assert_success(&plan(&scenario, &out, 2));
    let config = skyfront_mission::PlanConfig {
        population: 40,
        generations: 26,
        seed: 3,
        threads: Some(1),
        ..Default::default()
    };
    let result = skyfront_mission::plan(&Scenario::from_path(&scenario).unwrap(), &config, |_| {
        std::ops::ControlFlow::Continue(())
    })
    .unwrap();
    let files = skyfront_mission::output_files(&result).unwrap();
    // Nine files and, beside each mission, its QGC WPL 110 twin.
    let waypoints = files
        .iter()
        .filter(|f| f.name.ends_with(".waypoints"))
        .count();
    assert_eq!(files.len(), 9 + waypoints);
    for file in files {
        let written = std::fs::read(out.join(&file.name)).unwrap();
        assert!(written == file.bytes, "{} differs", file.name);
    }
}

fn assert_clean_failure(output: &Output, expected: &str) {
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains(expected), "{stderr}");
}

#[test]
fn bad_input_is_one_clear_line_and_leaves_nothing() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");

    let missing = root.path().join("missing.toml");
    assert_clean_failure(&plan(&missing, &out, 1), "missing.toml");

    let malformed = root.path().join("malformed.toml");
    std::fs::write(&malformed, "nodes = [1,\n").unwrap();
    assert_clean_failure(&plan(&malformed, &out, 1), "malformed.toml");

    let bad_origin = root.path().join("origin.toml");
    std::fs::write(
        &bad_origin,
        "[plan]\ngeographic_origin = { latitude = 95.0, longitude = 8.0, altitude = 0.0 }\n",
    )
    .unwrap();
    assert_clean_failure(
        &plan(&bad_origin, &out, 1),
        "plan.geographic_origin.latitude",
    );

    let bad_rule = root.path().join("rule.toml");
    std::fs::write(
        &bad_rule,
        "[[plan.choices]]\nrule = \"bounded\"\nlabel = \"x\"\nminimise = \"E_f9\"\nbounds = []\n",
    )
    .unwrap();
    assert_clean_failure(&plan(&bad_rule, &out, 1), "E_f9");

    let unknown = root.path().join("unknown.toml");
    std::fs::write(&unknown, "no_such_field = 1\n").unwrap();
    assert_clean_failure(&plan(&unknown, &out, 1), "unknown.toml");

    let output = skyfront()
        .args(["plan", "--population", "0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_clean_failure(&output, "population");

    let output = skyfront()
        .args(["plan", "--weights", "1,2,3", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_clean_failure(&output, "6");

    // An output path below a file cannot be written.
    let file = root.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let output = skyfront()
        .args(["plan", "--population", "10", "--iterations", "1", "--out"])
        .arg(file.join("out"))
        .output()
        .unwrap();
    assert_clean_failure(&output, "a-file");

    // Nothing was left behind: no output directory, no staging directory.
    let mut left: Vec<String> = std::fs::read_dir(root.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    left.sort();
    assert_eq!(
        left,
        [
            "a-file",
            "malformed.toml",
            "origin.toml",
            "rule.toml",
            "unknown.toml"
        ]
    );
}

/// The files of a plan folder, by name.
fn folder(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().into_string().unwrap(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

/// `skyfront plan` of the small scenario with the small run's settings and `extra` options.
fn plan_with(run: &Run, out: &Path, extra: &[&std::ffi::OsStr]) -> Command {
    let mut command = skyfront();
    command
        .args([
            "plan",
            "--population",
            "40",
            "--iterations",
            "25",
            "--seed",
            "3",
        ])
        .args(["--threads", "2"])
        .arg("--scenario")
        .arg(&run.scenario)
        .arg("--out")
        .arg(out)
        .args(extra);
    command
}

/// Killed (`kill -9`) once its first checkpoint exists, then resumed: the files of the
/// uninterrupted run. (If the run finishes before the kill, its final checkpoint resumes to
/// the same files.)
#[test]
fn a_killed_plan_resumes_to_the_files_of_the_uninterrupted_run() {
    let whole = small_run(2);
    let root = tempfile::tempdir().unwrap();
    let checkpoint = root.path().join("plan.checkpoint");
    let out = root.path().join("out");
    let mut child = plan_with(
        &whole,
        &out,
        &[
            "--checkpoint".as_ref(),
            checkpoint.as_os_str(),
            "--checkpoint-every".as_ref(),
            "2".as_ref(),
        ],
    )
    .stdout(std::process::Stdio::null())
    .stderr(std::process::Stdio::null())
    .spawn()
    .unwrap();
    while !checkpoint.exists() && child.try_wait().unwrap().is_none() {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap_or(());
    child.wait().unwrap();
    assert!(checkpoint.exists());
    let output = plan_with(&whole, &out, &["--resume".as_ref(), checkpoint.as_os_str()])
        .output()
        .unwrap();
    assert_success(&output);
    assert!(
        folder(&out) == folder(&whole.out),
        "the resumed files differ"
    );

    // A checkpoint of another plan is one clear error.
    let output = skyfront()
        .args([
            "plan",
            "--population",
            "40",
            "--iterations",
            "25",
            "--seed",
            "4",
        ])
        .arg("--scenario")
        .arg(&whole.scenario)
        .arg("--out")
        .arg(root.path().join("other"))
        .arg("--resume")
        .arg(&checkpoint)
        .output()
        .unwrap();
    assert_clean_failure(&output, "written by a plan with seed 3, this one has 4");
    assert!(!root.path().join("other").exists());
    let output = skyfront()
        .args(["plan", "--checkpoint-every", "0", "--checkpoint"])
        .arg(&checkpoint)
        .arg("--out")
        .arg(root.path().join("other"))
        .output()
        .unwrap();
    assert_clean_failure(&output, "--checkpoint-every must be at least 1");
}

/// The issue-25 case (smaller, to keep the test fast): a plan started with a population, a
/// budget and a seed that are not the defaults, killed, and resumed with `--resume FILE --out
/// DIR` alone, writes the files of the uninterrupted run (before, the resumed run took the
/// defaults and was refused: "written by a plan with population 300, this one has 500"). An
/// option given on resume must agree with the checkpoint.
#[test]
fn a_plan_resumes_from_its_checkpoint_alone() {
    let root = tempfile::tempdir().unwrap();
    let scenario = root.path().join("small.toml");
    std::fs::write(&scenario, SMALL_SCENARIO).unwrap();
    let settings = [
        "--population",
        "30",
        "--iterations",
        "40",
        "--seed",
        "7",
        "--threads",
        "2",
    ];
    let start = |out: &Path| {
        let mut command = skyfront();
        command
            .arg("plan")
            .args(settings)
            .arg("--scenario")
            .arg(&scenario)
            .arg("--out")
            .arg(out);
        command
    };
    let whole = root.path().join("whole");
    let output = start(&whole).output().unwrap();
    assert_success(&output);
    let stdout = String::from_utf8(output.stdout).unwrap();
    assert!(
        stdout.contains("with M = 30, 41 generations, seed 7"),
        "{stdout}"
    );
    let checkpoint = root.path().join("plan.checkpoint");
    let mut child = start(&root.path().join("killed"))
        .arg("--checkpoint")
        .arg(&checkpoint)
        .args(["--checkpoint-every", "4"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    while !checkpoint.exists() && child.try_wait().unwrap().is_none() {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap_or(());
    child.wait().unwrap();
    assert!(checkpoint.exists());
    let resumed = root.path().join("resumed");
    let output = skyfront()
        .args(["plan", "--resume"])
        .arg(&checkpoint)
        .arg("--out")
        .arg(&resumed)
        .output()
        .unwrap();
    assert_success(&output);
    assert!(
        folder(&resumed) == folder(&whole),
        "the resumed files differ"
    );
    // Options that agree with the checkpoint are accepted (`--iterations 40` is
    // `--generations 41`); one that does not is refused, naming it and both values.
    let agreed = root.path().join("agreed");
    let output = skyfront()
        .args(["plan", "--generations", "41", "--seed", "7", "--resume"])
        .arg(&checkpoint)
        .arg("--out")
        .arg(&agreed)
        .output()
        .unwrap();
    assert_success(&output);
    assert!(
        folder(&agreed) == folder(&whole),
        "the resumed files differ"
    );
    let refused = root.path().join("refused");
    for (option, value, expected) in [
        ("--population", "500", "population 30, this one has 500"),
        (
            "--iterations",
            "30",
            "stopping rule 41 generations, this one has 31 generations",
        ),
        (
            "--algorithm",
            "nsga2",
            "algorithm bb-cmopso, this one has nsga2",
        ),
    ] {
        let output = skyfront()
            .args(["plan", option, value, "--resume"])
            .arg(&checkpoint)
            .arg("--out")
            .arg(&refused)
            .output()
            .unwrap();
        assert_clean_failure(&output, expected);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains(option), "{stderr}");
        assert!(!refused.exists());
    }
}

/// `--resume` with another scenario says where the two differ, with both values (QA of
/// 2026-12-25: it said only "another scenario").
#[test]
fn a_resume_with_another_scenario_names_the_field_that_differs() {
    let root = tempfile::tempdir().unwrap();
    let scenario = root.path().join("small.toml");
    std::fs::write(&scenario, SMALL_SCENARIO).unwrap();
    let checkpoint = root.path().join("plan.ck");
    let output = skyfront()
        .args(["plan", "--population", "12", "--generations", "2"])
        .arg("--scenario")
        .arg(&scenario)
        .arg("--checkpoint")
        .arg(&checkpoint)
        .arg("--out")
        .arg(root.path().join("out"))
        .output()
        .unwrap();
    assert_success(&output);
    let other = root.path().join("other.toml");
    std::fs::write(&other, SMALL_SCENARIO.replace("nodes = 6", "nodes = 7")).unwrap();
    let output = skyfront()
        .args(["plan", "--resume"])
        .arg(&checkpoint)
        .arg("--scenario")
        .arg(&other)
        .arg("--out")
        .arg(root.path().join("again"))
        .output()
        .unwrap();
    assert_clean_failure(
        &output,
        "was written by a plan with another scenario (its [plan] table aside), where nodes = 6; \
         this one has nodes = 7; leave the option out",
    );
    assert!(!root.path().join("again").exists());
}
