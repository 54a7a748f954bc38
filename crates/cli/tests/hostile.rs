//! Regression tests of issue 15 ("nothing lost, nothing crashes"): the CLI against hostile or
//! careless input and faults. Each test names the defect it pins.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn skyfront() -> Command {
    Command::new(env!("CARGO_BIN_EXE_skyfront"))
}

fn run(args: &[&str]) -> Output {
    skyfront().args(args).output().unwrap()
}

/// A one-line error (exit 1, no panic) whose text contains every needle.
fn assert_error(output: &Output, needles: &[&str]) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    for needle in needles {
        assert!(stderr.contains(needle), "{needle:?} not in {stderr}");
    }
}

/// A folder with a small scenario file (`s.toml`, `nodes = 4` plus `extra`) and a straight
/// trajectory for it (`t.csv`).
fn scenario_dir(extra: &str) -> (tempfile::TempDir, PathBuf, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("s.toml");
    std::fs::write(&scenario, format!("nodes = 4\n{extra}")).unwrap();
    let trajectory = dir.path().join("t.csv");
    let mut text = String::from("x,y,h\n");
    for i in 0..=5 {
        let t = f64::from(i) / 5.0;
        let h = if i == 0 || i == 5 { 0.5 } else { 3.0 };
        text.push_str(&format!("{},{},{h}\n", 100.0 * t, 100.0 * t));
    }
    std::fs::write(&trajectory, text).unwrap();
    (dir, scenario, trajectory)
}

fn eval(scenario: &Path, trajectory: &Path) -> Command {
    let mut command = skyfront();
    command
        .arg("eval")
        .arg("--scenario")
        .arg(scenario)
        .arg("--trajectory")
        .arg(trajectory);
    command
}

fn small_plan(out: &Path) -> Command {
    let mut command = skyfront();
    command
        .args(["plan", "--population", "8", "--iterations", "2", "--out"])
        .arg(out);
    command
}

// ---- 5: standard output to a full disk or a closed pipe -------------------------------------

fn to_dev_full(mut command: Command) -> Output {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    command.stdout(Stdio::from(full)).output().unwrap()
}

#[test]
fn defect_5_a_full_disk_on_stdout_is_an_error_in_every_command() {
    let (dir, scenario, trajectory) = scenario_dir("");
    let mut commands = vec![];
    let mut c = skyfront();
    c.args(["scenario", "paper"]);
    commands.push(c);
    commands.push(eval(&scenario, &trajectory));
    let mut c = skyfront();
    c.args(["optimize", "--problem", "bnh", "--generations", "2"])
        .arg("--output")
        .arg(dir.path().join("f.csv"));
    commands.push(c);
    commands.push(small_plan(&dir.path().join("out")));
    let mut c = skyfront();
    c.args([
        "bench",
        "--runs",
        "1",
        "--evaluations",
        "100",
        "--population",
        "10",
        "--problems",
        "bnh",
        "--set-sizes",
        "10",
        "--reference-points",
        "10",
        "--quiet",
    ]);
    commands.push(c);
    let mut c = skyfront();
    c.args(["dem", "info"]).arg(write_asc(dir.path()));
    commands.push(c);
    for command in commands {
        let name = format!("{:?}", command.get_args().next().unwrap());
        let output = to_dev_full(command);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{name}: {stderr}");
        assert!(
            stderr.contains("cannot write to standard output"),
            "{name}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
    }
}

fn write_asc(dir: &Path) -> PathBuf {
    let path = dir.join("d.asc");
    std::fs::write(
        &path,
        "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n1 2\n3 4\n",
    )
    .unwrap();
    path
}

#[test]
fn defect_5_a_closed_pipe_ends_quietly() {
    let (_dir, scenario, trajectory) = scenario_dir("");
    for mut command in [
        {
            let mut c = skyfront();
            c.args(["scenario", "paper"]);
            c
        },
        eval(&scenario, &trajectory),
    ] {
        let mut child = command
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Close the reading end at once, as `| head -0` would.
        drop(child.stdout.take());
        let output = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(output.status.success(), "{stderr}");
        assert!(stderr.is_empty(), "{stderr}");
    }
}

// ---- 2: files written by a temporary file and a rename --------------------------------------

#[test]
fn defect_2_a_killed_optimize_leaves_the_previous_output_intact() {
    let dir = tempfile::tempdir().unwrap();
    let output = dir.path().join("f.csv");
    std::fs::write(&output, "previous\n").unwrap();
    let mut child = skyfront()
        .args([
            "optimize",
            "--problem",
            "zdt1",
            "--generations",
            "100000000",
        ])
        .arg("--output")
        .arg(&output)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(300));
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(std::fs::read_to_string(&output).unwrap(), "previous\n");
}

#[test]
fn defect_2_optimize_refuses_a_directory_as_output_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let output = run(&[
        "optimize",
        "--problem",
        "bnh",
        "--output",
        dir.path().to_str().unwrap(),
    ]);
    assert_error(&output, &["is a directory"]);
}
