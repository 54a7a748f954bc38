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
    // A front of an earlier run (so that the run goes ahead and is killed mid-way).
    std::fs::write(&output, "f1,x1\nprevious\n").unwrap();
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
    assert_eq!(
        std::fs::read_to_string(&output).unwrap(),
        "f1,x1\nprevious\n"
    );
}

#[test]
fn optimize_replaces_only_a_front_csv_unless_told_to() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("mine.toml");
    std::fs::write(&scenario, "name = \"mine\"\n").unwrap();
    let args = |extra: &[&str]| {
        let mut all = vec!["optimize", "--problem", "bnh", "--generations", "2"];
        all.extend_from_slice(extra);
        all.extend_from_slice(&["--output", scenario.to_str().unwrap()]);
        all.into_iter().map(str::to_owned).collect::<Vec<_>>()
    };
    let refused = skyfront().args(args(&[])).output().unwrap();
    assert_error(&refused, &["mine.toml", "not a front CSV", "--overwrite"]);
    assert_eq!(
        std::fs::read_to_string(&scenario).unwrap(),
        "name = \"mine\"\n"
    );
    // With --overwrite it is replaced; the front it holds then is replaced without it.
    for extra in [&["--overwrite"][..], &[]] {
        let replaced = skyfront().args(args(extra)).output().unwrap();
        assert!(replaced.status.success(), "{replaced:?}");
        let text = std::fs::read_to_string(&scenario).unwrap();
        assert!(text.starts_with("f1,f2,x1,x2\n"), "{text}");
    }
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

// ---- 3: overflowing moments and terms are refused, never printed as success ------------------

#[test]
fn defect_3_eval_refuses_overflowing_moments_naming_the_field() {
    let cases = [
        (
            "[fuel.per_length]\ntype = \"linear\"\na = 1.0\nb = 1e200\n",
            "fuel.per_length",
        ),
        (
            "[concealment.per_mean_height]\ntype = \"exponential\"\nlambda = 1e-300\n",
            "concealment.per_mean_height",
        ),
        (
            "[[threats.radars]]\ncentre = [50.0, 50.0, 0.0]\nk = 1e308\n\
             radius = { type = \"normal\", e = 1.0, sigma = 0.1 }\n",
            "threats.radars[0].k",
        ),
    ];
    for (extra, field) in cases {
        let (_dir, scenario, trajectory) = scenario_dir(extra);
        let output = eval(&scenario, &trajectory).output().unwrap();
        assert_error(&output, &[field]);
        assert!(output.stdout.is_empty());
    }
}

#[test]
fn defect_3_a_dem_cell_of_1e308_is_not_a_success() {
    let dir = tempfile::tempdir().unwrap();
    let dem = dir.path().join("d.asc");
    let mut text = String::from("ncols 10\nnrows 10\nxllcorner 0\nyllcorner 0\ncellsize 10\n");
    for row in 0..10 {
        let line: Vec<&str> = (0..10)
            // The north-west cell, away from the diagonal the trajectory flies.
            .map(|c| if row == 0 && c == 0 { "1e308" } else { "0" })
            .collect();
        text += &line.join(" ");
        text += "\n";
    }
    std::fs::write(&dem, text).unwrap();
    let (_keep, scenario, trajectory) = scenario_dir(&format!(
        "[terrain]\nsource = \"file\"\npath = \"{}\"\nunit = \"kilometre\"\nlookup = \"bilinear\"\n",
        dem.display()
    ));
    let output = eval(&scenario, &trajectory).output().unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(!stdout.contains("null"), "{stdout}");
    assert_error(&output, &["_f2", "not finite"]);
}

// ---- 4: sizes past their documented limits ----------------------------------------------------

#[test]
fn defect_4_huge_sizes_are_one_line_errors_naming_the_field() {
    let (dir, _, trajectory) = scenario_dir("");
    let cases = [
        (
            "nodes = 9223372036854775807\n[uav]\nmin_segment_length = 0.0\n",
            "nodes",
        ),
        (
            "[sampling]\nthreat_points_per_segment = 1000000000\n",
            "sampling.threat_points_per_segment",
        ),
        (
            "[sampling]\nterrain_checks_per_segment = 1000000000\n",
            "sampling.terrain_checks_per_segment",
        ),
    ];
    let paper = skyfront_trajectory::Scenario::paper()
        .to_toml_string()
        .unwrap();
    let huge_grid = paper
        .replace("columns = 500", "columns = 1000000")
        .replace("rows = 500", "rows = 1000000");
    assert_ne!(huge_grid, paper);
    let cases = cases
        .into_iter()
        .map(|(text, field)| (text.to_owned(), field))
        .chain([(huge_grid, "memory")]);
    for (text, field) in cases {
        let scenario = dir.path().join("big.toml");
        std::fs::write(&scenario, text).unwrap();
        let output = eval(&scenario, &trajectory).output().unwrap();
        assert_error(&output, &[field, "limit"]);
        let output = small_plan(&dir.path().join("out"))
            .arg("--scenario")
            .arg(&scenario)
            .output()
            .unwrap();
        assert_error(&output, &[field, "limit"]);
    }
}

#[test]
fn defect_4_huge_command_line_counts_are_refused_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let max = u64::MAX.to_string();
    let out = dir.path().join("out");
    let plan = |option: &str, value: &str| {
        skyfront()
            .args(["plan", option, value, "--out"])
            .arg(&out)
            .output()
            .unwrap()
    };
    assert_error(&plan("--population", &max), &["--population", "limit"]);
    assert_error(&plan("--iterations", &max), &["--iterations", "limit"]);
    assert_error(&plan("--threads", "100000"), &["--threads", "limit"]);
    assert!(!out.exists());
    let csv = dir.path().join("f.csv");
    let output = run(&[
        "optimize",
        "--problem",
        "bnh",
        "--population",
        &max,
        "--output",
        csv.to_str().unwrap(),
    ]);
    assert_error(&output, &["--population", "limit"]);
    for (option, value) in [
        ("--runs", max.as_str()),
        ("--reference-points", "1000000000"),
    ] {
        let output = run(&["bench", option, value, "--quiet"]);
        assert_error(&output, &[option, "limit"]);
    }
}

// ---- 11: error text --------------------------------------------------------------------------

#[test]
fn defect_11_a_missing_file_is_named_once_and_numbers_are_short() {
    let output = run(&["plan", "--scenario", "/no/such/s.toml", "--out", "/tmp/x"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(stderr.matches("os error 2").count(), 1, "{stderr}");
    let (_dir, scenario, trajectory) =
        scenario_dir("[uav]\nmax_length = 1e300\nmin_altitude = 1e300\n");
    let output = eval(&scenario, &trajectory).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("000000000"), "{stderr}");
    assert!(stderr.contains("1e300"), "{stderr}");
}

// ---- 6: arrays of exact lengths -------------------------------------------------------------

#[test]
fn defect_6_extra_array_elements_are_errors_saying_expected_and_found() {
    for (extra, needle) in [
        (
            "[uav]\napproach_angle = [0.5, 1.5, 99.0]\n",
            "expected 2 numbers [low, high], found 3",
        ),
        (
            "[space]\nx = [0.0, 100.0, -5.0]\n",
            "expected 2 numbers [low, high], found 3",
        ),
        (
            "start = [0.0, 0.0, 0.5, 7.0]\n",
            "expected 3 numbers [x, y, h], found 4",
        ),
    ] {
        // The scenario's first line is `nodes = 4`, so the array is at line 2 or 3.
        let (_dir, scenario, trajectory) = scenario_dir(extra);
        let output = eval(&scenario, &trajectory).output().unwrap();
        assert_error(&output, &[needle]);
    }
}

// ---- 10: non-regular and huge files ------------------------------------------------------------

#[test]
fn defect_10_devices_and_symlinks_to_them_are_refused_before_reading() {
    let (dir, scenario, trajectory) = scenario_dir("");
    let link = dir.path().join("zero.toml");
    std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
    let output = small_plan(&dir.path().join("out"))
        .arg("--scenario")
        .arg(&link)
        .output()
        .unwrap();
    assert_error(&output, &["not a regular file"]);
    let output = eval(&scenario, Path::new("/dev/zero")).output().unwrap();
    assert_error(&output, &["/dev/zero", "not a regular file"]);
    let output = eval(&link, &trajectory).output().unwrap();
    assert_error(&output, &["not a regular file"]);
    let output = run(&["dem", "info", "/dev/zero"]);
    assert_eq!(output.status.code(), Some(1));
}

#[test]
fn defect_10_a_scenario_file_past_its_limit_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("big.toml");
    let file = std::fs::File::create(&scenario).unwrap();
    // A sparse file: no disk used.
    file.set_len(skyfront_trajectory::MAX_SCENARIO_FILE_BYTES + 1)
        .unwrap();
    let output = small_plan(&dir.path().join("out"))
        .arg("--scenario")
        .arg(&scenario)
        .output()
        .unwrap();
    assert_error(&output, &["larger than the limit"]);
}

// ---- 1: the output folder changes as one unit --------------------------------------------------

/// The entries of `dir`, sorted, with their bytes.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let bytes = std::fs::read(e.path()).unwrap_or_default();
            (e.file_name().into_string().unwrap(), bytes)
        })
        .collect();
    entries.sort();
    entries
}

fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

fn tiny_plan(out: &Path, seed: u64) -> Command {
    let mut command = skyfront();
    command
        .args(["plan", "--population", "12", "--iterations", "2", "--seed"])
        .arg(seed.to_string())
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    command
}

#[test]
fn defect_1_a_folder_in_the_way_fails_before_the_run_and_changes_nothing() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("P");
    assert!(tiny_plan(&out, 1).status().unwrap().success());
    let before = contents(&out);
    std::fs::remove_file(out.join("profile.svg")).unwrap();
    std::fs::create_dir(out.join("profile.svg")).unwrap();
    std::fs::write(out.join("profile.svg").join("keep"), "mine").unwrap();
    let output = small_plan(&out).output().unwrap();
    assert_error(&output, &["P", "holds profile.svg (a folder or link)"]);
    // Refused before the run: nothing was computed, and nothing changed.
    assert!(output.stdout.is_empty());
    let after = contents(&out);
    assert_eq!(after.len(), before.len());
    for ((name, bytes), (old_name, old_bytes)) in after.iter().zip(&before) {
        assert_eq!(name, old_name);
        if name != "profile.svg" {
            assert!(bytes == old_bytes, "{name} changed");
        }
    }
    assert_eq!(
        std::fs::read_to_string(out.join("profile.svg").join("keep")).unwrap(),
        "mine"
    );
    assert_eq!(names(root.path()), ["P"]);
}

#[test]
fn defect_1_a_users_file_in_the_output_folder_is_never_deleted() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("P");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let output = small_plan(&out).output().unwrap();
    assert_error(
        &output,
        &["holds notes.txt, not recognised as written by skyfront"],
    );
    assert_eq!(names(&out), ["notes.txt"]);
    // An empty folder, and a folder of a previous run, are replaced.
    std::fs::remove_file(out.join("notes.txt")).unwrap();
    assert!(tiny_plan(&out, 1).status().unwrap().success());
    let first = contents(&out);
    assert!(tiny_plan(&out, 2).status().unwrap().success());
    assert!(contents(&out) != first, "the second seed wrote other files");
    assert_eq!(names(root.path()), ["P"]);
}

#[test]
fn defect_1_kill_9_at_any_moment_leaves_the_whole_old_or_the_whole_new_folder() {
    let root = tempfile::tempdir().unwrap();
    // The two complete sets the folder may hold.
    let sets: Vec<Vec<(String, Vec<u8>)>> = [1, 2]
        .iter()
        .map(|&seed| {
            let reference = root.path().join(format!("reference-{seed}"));
            assert!(tiny_plan(&reference, seed).status().unwrap().success());
            contents(&reference)
        })
        .collect();
    assert!(sets[0] != sets[1]);
    let out = root.path().join("P");
    assert!(tiny_plan(&out, 1).status().unwrap().success());
    // A small deterministic generator for the kill moments.
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let (mut killed_in_commit, mut finished, mut swapped) = (0, 0, 0);
    for round in 0..40 {
        let held = usize::from(contents(&out) == sets[1]);
        let seed = 2 - held as u64; // write the other set
        let mut child = tiny_plan(&out, seed).spawn().unwrap();
        if round % 2 == 0 {
            // A random moment of the whole run (it takes some hundred milliseconds).
            std::thread::sleep(std::time::Duration::from_micros(next() % 600_000));
        } else {
            // Once the staged folder is complete (its manifest is written just before the
            // swap), a few microseconds on: inside the commit.
            let staging = root
                .path()
                .join(format!(".P.skyfront-staging-{}", child.id()));
            let manifest = staging.join(".skyfront-output");
            while !manifest.exists() && child.try_wait().unwrap().is_none() {
                std::hint::spin_loop();
            }
            let spin = next() % 2_000;
            let start = std::time::Instant::now();
            while start.elapsed().as_micros() < u128::from(spin) {
                std::hint::spin_loop();
            }
            killed_in_commit += 1;
        }
        if child.try_wait().unwrap().is_some() {
            finished += 1;
        }
        child.kill().unwrap_or(());
        child.wait().unwrap();
        let now = contents(&out);
        if now != sets[held] {
            swapped += 1;
        }
        assert!(
            now == sets[0] || now == sets[1],
            "round {round}: a mixed folder: {:?}",
            now.iter().map(|(n, _)| n).collect::<Vec<_>>()
        );
    }
    eprintln!("{killed_in_commit} kills in the commit, {finished} runs finished, {swapped} swaps");
    assert!(killed_in_commit > 0 && finished < 40);
    // The staging folders of the killed runs are removed by the next run.
    assert!(tiny_plan(&out, 1).status().unwrap().success());
    assert_eq!(names(root.path()), ["P", "reference-1", "reference-2"]);
}

#[test]
fn defect_1_sigint_and_sigterm_remove_the_staging_folder() {
    use std::os::unix::process::ExitStatusExt as _;
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("P");
    assert!(tiny_plan(&out, 1).status().unwrap().success());
    let before = contents(&out);
    for (signal, number) in [("INT", 2), ("TERM", 15), ("HUP", 1)] {
        let mut child = skyfront()
            .args(["plan", "--population", "12", "--generations", "100000000"])
            .arg("--out")
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let staging = root
            .path()
            .join(format!(".P.skyfront-staging-{}", child.id()));
        while !staging.exists() && child.try_wait().unwrap().is_none() {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        // Into the optimisation.
        std::thread::sleep(std::time::Duration::from_millis(200));
        let sent = Command::new("kill")
            .args(["-s", signal])
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(sent.success());
        let status = child.wait().unwrap();
        assert_eq!(status.signal(), Some(number), "{signal}: {status:?}");
        assert_eq!(names(root.path()), ["P"], "{signal}");
        assert!(contents(&out) == before, "{signal}: the output changed");
    }
}

/// Interrupts a checkpointed, unbounded plan on `out` with SIGINT once its first checkpoint
/// exists, and returns the generation its message names and its standard error.
fn interrupt_checkpointed_plan(out: &Path, checkpoint: &Path, resume: bool) -> (usize, String) {
    use std::os::unix::process::ExitStatusExt as _;
    let mut command = skyfront();
    command.arg("plan");
    if resume {
        command.arg("--resume").arg(checkpoint);
    } else {
        command
            .args(["--population", "12", "--generations", "100000000"])
            .args(["--checkpoint-every", "1", "--checkpoint"])
            .arg(checkpoint);
    }
    let before = std::fs::read(checkpoint).ok();
    let mut child = command
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Into the optimisation: a (new) checkpoint has been written.
    while std::fs::read(checkpoint).ok() == before && child.try_wait().unwrap().is_none() {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let sent = Command::new("kill")
        .args(["-s", "INT"])
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(sent.success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert_eq!(output.status.signal(), Some(2), "{stderr}");
    let said = stderr
        .lines()
        .find(|line| line.starts_with("stopped by SIGINT after generation "))
        .unwrap_or_else(|| panic!("no stop message: {stderr}"));
    let generation = said["stopped by SIGINT after generation ".len()..]
        .split(':')
        .next()
        .and_then(|g| g.parse().ok())
        .unwrap_or_else(|| panic!("no generation: {said}"));
    (generation, stderr)
}

/// Ctrl-C on a checkpointed plan stops it after the generation under way and writes that
/// generation's checkpoint: the output folder stays as it was, the message gives the command
/// that continues, and the continued run goes on from the generation reached.
#[test]
fn a_sigint_to_a_checkpointed_plan_writes_its_checkpoint_and_the_run_continues_from_it() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("P");
    assert!(tiny_plan(&out, 1).status().unwrap().success());
    let before = contents(&out);
    let checkpoint = root.path().join("plan.checkpoint");
    let (first, stderr) = interrupt_checkpointed_plan(&out, &checkpoint, false);
    assert!(first >= 1, "{stderr}");
    assert!(
        stderr.contains(&format!(
            "was left as it was; continue with `skyfront plan --resume {} --out {}`",
            checkpoint.display(),
            out.display()
        )),
        "{stderr}"
    );
    assert!(
        stderr.contains("stopping after this generation to write its checkpoint"),
        "{stderr}"
    );
    assert!(contents(&out) == before, "the output changed");
    assert_eq!(names(root.path()), ["P", "plan.checkpoint"]);
    let (second, stderr) = interrupt_checkpointed_plan(&out, &checkpoint, true);
    assert!(
        second > first,
        "resumed at {second}, stopped at {first}: {stderr}"
    );
    assert!(contents(&out) == before, "the output changed");
    assert_eq!(names(root.path()), ["P", "plan.checkpoint"]);
}

#[test]
fn defect_1_a_stale_staging_folder_of_a_dead_process_is_removed() {
    let root = tempfile::tempdir().unwrap();
    // PIDs above the kernel's largest pid_max (4194304) never run.
    let stale = root.path().join(".P.skyfront-staging-4294967");
    std::fs::create_dir(&stale).unwrap();
    std::fs::write(stale.join("front.csv"), "half").unwrap();
    let out = root.path().join("P");
    assert!(tiny_plan(&out, 1).status().unwrap().success());
    assert_eq!(names(root.path()), ["P"]);
}

// ---- 11: error text, continued -------------------------------------------------------------------

#[test]
fn defect_11_a_wrong_objectives_value_says_what_is_expected() {
    for (value, needle) in [
        (
            "\"bogus\"",
            "unknown objective model \"bogus\": expected \"e-sigma\", \"expected-value\" or a list of objectives",
        ),
        (
            "3",
            "expected \"e-sigma\", \"expected-value\" or a list of objectives",
        ),
    ] {
        let (_dir, scenario, trajectory) = scenario_dir(&format!("objectives = {value}\n"));
        let output = eval(&scenario, &trajectory).output().unwrap();
        assert_error(&output, &["s.toml", "line 2", needle]);
        assert!(!String::from_utf8_lossy(&output.stderr).contains("untagged"));
    }
    let (_dir, scenario, trajectory) = scenario_dir("objectives = [\"E_f1\", \"E_f3\"]\n");
    let output = eval(&scenario, &trajectory).output().unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn defect_11_an_underground_point_is_named_with_its_depth() {
    let (dir, scenario, _) = scenario_dir("");
    let trajectory = dir.path().join("under.csv");
    std::fs::write(
        &trajectory,
        "x,y,h\n0,0,0.5\n20,20,3\n40,40,-99.5\n60,60,3\n80,80,3\n100,100,0.5\n",
    )
    .unwrap();
    let output = eval(&scenario, &trajectory).output().unwrap();
    assert_error(
        &output,
        &[
            "under.csv",
            "point 2 of the trajectory (x = 40, y = 40) is at altitude -99.5",
            "below the terrain there",
        ],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("coefficient"), "{stderr}");
    // Short numbers: the depth and the height to 6 significant digits.
    let depth = stderr
        .split("-99.5, ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap();
    assert!(depth.len() <= 8, "{stderr}");
}

#[test]
fn defect_11_dem_errors_name_the_dem_and_the_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let dem = dir.path().join("bad.asc");
    std::fs::write(
        &dem,
        "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n1 2\n",
    )
    .unwrap();
    let (_keep, scenario, trajectory) = scenario_dir(&format!(
        "[terrain]\nsource = \"file\"\npath = \"{}\"\n",
        dem.display()
    ));
    let needles = [
        "scenario file",
        "s.toml",
        "terrain.path",
        "bad.asc",
        "too short",
    ];
    let output = eval(&scenario, &trajectory).output().unwrap();
    assert_error(&output, &needles);
    let output = small_plan(&dir.path().join("out"))
        .arg("--scenario")
        .arg(&scenario)
        .output()
        .unwrap();
    assert_error(&output, &needles);
    // `dem info` names the file once.
    let output = run(&["dem", "info", dem.to_str().unwrap()]);
    assert_error(&output, &["bad.asc", "too short"]);
    assert_eq!(
        String::from_utf8_lossy(&output.stderr)
            .matches("bad.asc")
            .count(),
        1
    );
}

#[test]
fn defect_11_the_text_of_a_file_that_is_not_a_dem_is_not_echoed() {
    let dir = tempfile::tempdir().unwrap();
    let dem = dir.path().join("notes.asc");
    std::fs::write(&dem, "my-secret-token hunter2\nline two\n").unwrap();
    let output = run(&["dem", "info", dem.to_str().unwrap()]);
    assert_error(&output, &["notes.asc", "not an esri ascii grid"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !stderr.contains("secret") && !stderr.contains("hunter2"),
        "{stderr}"
    );
}

#[test]
fn defect_11_control_characters_of_a_scenario_name_are_escaped() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("s.toml");
    let mut text = skyfront_trajectory::Scenario::paper()
        .to_toml_string()
        .unwrap();
    text = text.replacen(
        "name = \"",
        "name = \"\\u001b]0;owned\\u0007\\u001b[31mred ",
        1,
    );
    assert!(text.contains("owned"), "the paper's scenario has a name");
    std::fs::write(&scenario, text).unwrap();
    let output = small_plan(&dir.path().join("out"))
        .arg("--scenario")
        .arg(&scenario)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        !stdout.contains('\u{1b}') && !stdout.contains('\u{7}'),
        "{stdout}"
    );
    assert!(
        stdout.contains("\\u{1b}]0;owned\\u{7}\\u{1b}[31mred"),
        "{stdout}"
    );
}

#[test]
fn defect_1_a_checkpoint_inside_the_output_folder_is_refused_before_the_run() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("P");
    let output = small_plan(&out)
        .arg("--checkpoint")
        .arg(out.join("plan.checkpoint"))
        .output()
        .unwrap();
    assert_error(&output, &["--checkpoint", "cannot be inside --out"]);
    assert_eq!(names(root.path()), Vec::<String>::new());
}

/// `skyfront plan --scenario SCENARIO --population 12 --iterations 2 --out OUT`, output kept.
fn plan_of(scenario: &Path, out: &Path) -> Output {
    skyfront()
        .args([
            "plan",
            "--population",
            "12",
            "--iterations",
            "2",
            "--scenario",
        ])
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

// QA's defect 2: a folder without a manifest whose files carry plan's names was replaced,
// deleting the scenario being planned (saved as front.json).
#[test]
fn outputs_the_scenario_saved_as_front_json_is_never_replaced() {
    let root = tempfile::tempdir().unwrap();
    let run1 = root.path().join("run1");
    std::fs::create_dir(&run1).unwrap();
    let scenario = run(&["scenario", "paper", "--format", "json"]);
    assert!(scenario.status.success());
    std::fs::write(run1.join("front.json"), &scenario.stdout).unwrap();
    let output = plan_of(&run1.join("front.json"), &run1);
    assert_error(
        &output,
        &[
            "run1",
            "holds front.json, not recognised as written by skyfront",
            "choose another output folder",
        ],
    );
    assert_eq!(
        contents(&run1),
        [("front.json".into(), scenario.stdout.clone())]
    );
    // The way out: another folder; the scenario still plans.
    let output = plan_of(&run1.join("front.json"), &root.path().join("run1-out"));
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    // In a folder skyfront wrote (with its manifest), the scenario saved over its front.json
    // is not replaced either: the run's inputs are never in the folder it replaces.
    let out = root.path().join("run1-out");
    std::fs::write(out.join("front.json"), &scenario.stdout).unwrap();
    let output = plan_of(&out.join("front.json"), &out);
    assert_error(
        &output,
        &["holds front.json, the scenario file (--scenario)"],
    );
    assert_eq!(
        std::fs::read(out.join("front.json")).unwrap(),
        scenario.stdout
    );
}

// QA's defect 2: a user's mission_survey.plan beside a front.csv of theirs, and the front.csv
// of `skyfront optimize --output results/front.csv`, were deleted by `plan --out`.
#[test]
fn outputs_a_users_mission_and_another_front_csv_are_never_deleted() {
    let root = tempfile::tempdir().unwrap();
    let survey = root.path().join("survey");
    std::fs::create_dir(&survey).unwrap();
    std::fs::write(
        survey.join("mission_survey.plan"),
        "{\"fileType\": \"Plan\"}\n",
    )
    .unwrap();
    std::fs::write(survey.join("front.csv"), "a,b\n").unwrap();
    let before = contents(&survey);
    let output = small_plan(&survey).output().unwrap();
    assert_error(
        &output,
        &["holds front.csv, mission_survey.plan, not recognised"],
    );
    assert_eq!(contents(&survey), before);

    let results = root.path().join("results");
    std::fs::create_dir(&results).unwrap();
    let front = results.join("front.csv");
    let optimized = skyfront()
        .args([
            "optimize",
            "--problem",
            "bnh",
            "--generations",
            "2",
            "--output",
        ])
        .arg(&front)
        .output()
        .unwrap();
    assert!(
        optimized.status.success(),
        "{}",
        String::from_utf8_lossy(&optimized.stderr)
    );
    let before = contents(&results);
    let output = small_plan(&results).output().unwrap();
    assert_error(&output, &["holds front.csv, not recognised"]);
    assert_eq!(contents(&results), before);
}

// A plan's folder copied without its manifest is still recognised by its contents, and
// replaced; the scenario's DEM is never deleted with a folder, even through a hard link under
// a name the manifest lists.
#[test]
fn outputs_a_copy_without_the_manifest_is_replaced_and_the_dem_is_kept() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("P");
    assert!(tiny_plan(&out, 1).status().unwrap().success());
    let first = contents(&out);
    std::fs::remove_file(out.join(".skyfront-output")).unwrap();
    assert!(tiny_plan(&out, 1).status().unwrap().success());
    assert_eq!(contents(&out), first);

    let dem = write_asc(root.path());
    let (_keep, scenario, _) = scenario_dir(&format!(
        "[terrain]\nsource = \"file\"\npath = \"{}\"\n",
        dem.display()
    ));
    std::fs::remove_file(out.join("front.csv")).unwrap();
    std::fs::hard_link(&dem, out.join("front.csv")).unwrap();
    let heights = std::fs::read(&dem).unwrap();
    let output = plan_of(&scenario, &out);
    assert_error(&output, &["holds front.csv, the scenario's DEM file"]);
    assert_eq!(std::fs::read(&dem).unwrap(), heights);
    assert_eq!(std::fs::read(out.join("front.csv")).unwrap(), heights);
}

#[test]
fn defect_11_coordinates_in_messages_are_short() {
    let (dir, scenario, _) = scenario_dir("");
    let trajectory = dir.path().join("far.csv");
    std::fs::write(&trajectory, "x,y,h\n1e300,0,0.5\n20,20,3\n100,100,0.5\n").unwrap();
    let output = eval(&scenario, &trajectory).output().unwrap();
    assert_error(&output, &["start point (1e300, 0, 0.5)"]);
    assert!(!String::from_utf8_lossy(&output.stderr).contains("000000000"));
}

#[test]
fn defect_11_the_first_line_of_a_file_that_is_not_a_trajectory_is_not_echoed() {
    let (dir, scenario, _) = scenario_dir("");
    let trajectory = dir.path().join("passwd.csv");
    std::fs::write(&trajectory, "root:x:0:0:hunter2\nfoo\n").unwrap();
    let output = eval(&scenario, &trajectory).output().unwrap();
    assert_error(
        &output,
        &["passwd.csv", "the header must be x,y,h", "not a csv header"],
    );
    assert!(!String::from_utf8_lossy(&output.stderr).contains("hunter2"));
    // A mistyped header is shown, to be corrected.
    std::fs::write(&trajectory, "x,y,z\n0,0,0.5\n").unwrap();
    let output = eval(&scenario, &trajectory).output().unwrap();
    assert_error(&output, &["found x,y,z"]);
}

// ---- issue 26: nothing of the user's overwritten, no panic ----------------------------------

/// Waits for `child` at most `seconds`; kills it and fails the test if it is still running
/// (a read of `/dev/zero` or of a FIFO that never ends).
fn wait_at_most(mut child: std::process::Child, seconds: u64) -> Output {
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed().as_secs() >= seconds {
            child.kill().unwrap_or(());
            child.wait().unwrap();
            panic!("still running after {seconds} s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn tiny_checkpointed_plan(dir: &Path, scenario: &Path, checkpoint: &Path, seed: &str) -> Command {
    let mut command = small_plan(&dir.join("out"));
    command
        .arg("--scenario")
        .arg(scenario)
        .args(["--seed", seed])
        .arg("--checkpoint")
        .arg(checkpoint);
    command
}

#[test]
fn issue_26_1_checkpoint_replaces_only_a_checkpoint_of_this_plan() {
    let (dir, scenario, _) = scenario_dir("");
    let root = dir.path();
    let scenario_text = std::fs::read(&scenario).unwrap();
    // The scenario's own file: refused, with or without --overwrite-checkpoint.
    for overwrite in [false, true] {
        let mut command = tiny_checkpointed_plan(root, &scenario, &scenario, "1");
        if overwrite {
            command.arg("--overwrite-checkpoint");
        }
        assert_error(
            &command.output().unwrap(),
            &["s.toml", "is the scenario file"],
        );
        assert_eq!(std::fs::read(&scenario).unwrap(), scenario_text);
    }
    // A text file, a symbolic link, a FIFO, a folder: refused and left as they are.
    let notes = root.join("notes.txt");
    std::fs::write(&notes, "mine").unwrap();
    let output = tiny_checkpointed_plan(root, &scenario, &notes, "1")
        .output()
        .unwrap();
    assert_error(
        &output,
        &[
            "notes.txt",
            "is not a checkpoint of a plan",
            "--overwrite-checkpoint",
        ],
    );
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "mine");
    let link = root.join("link.ckpt");
    std::os::unix::fs::symlink(&notes, &link).unwrap();
    let fifo = root.join("fifo.ckpt");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let folder = root.join("folder.ckpt");
    std::fs::create_dir(&folder).unwrap();
    // A device node (a copy of /dev/null's, where mknod is allowed: as root).
    let device = root.join("null.ckpt");
    let has_device = Command::new("mknod")
        .arg(&device)
        .args(["c", "1", "3"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    let mut targets = vec![
        (&link, "is a symbolic link"),
        (&fifo, "not a regular file"),
        (&folder, "not a regular file"),
    ];
    if has_device {
        targets.push((&device, "not a regular file"));
    }
    for (path, needle) in targets {
        for overwrite in [false, true] {
            let mut command = tiny_checkpointed_plan(root, &scenario, path, "1");
            if overwrite {
                command.arg("--overwrite-checkpoint");
            }
            let output = wait_at_most(
                command
                    .stdout(Stdio::piped())
                    .stderr(Stdio::piped())
                    .spawn()
                    .unwrap(),
                60,
            );
            assert_error(&output, &[needle]);
        }
    }
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    use std::os::unix::fs::FileTypeExt as _;
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    if has_device {
        assert!(
            std::fs::metadata(&device)
                .unwrap()
                .file_type()
                .is_char_device()
        );
    }
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "mine");
    // With --overwrite-checkpoint the text file is replaced.
    let output = tiny_checkpointed_plan(root, &scenario, &notes, "1")
        .arg("--overwrite-checkpoint")
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        std::fs::read(&notes)
            .unwrap()
            .starts_with(b"skyfront-plan-checkpoint 3 ")
    );
    // A checkpoint of this plan is replaced; one of another plan (another seed) is not.
    let output = tiny_checkpointed_plan(root, &scenario, &notes, "1")
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let before = std::fs::read(&notes).unwrap();
    let output = tiny_checkpointed_plan(root, &scenario, &notes, "2")
        .output()
        .unwrap();
    assert_error(&output, &["is a checkpoint of another plan", "seed 1"]);
    assert_eq!(std::fs::read(&notes).unwrap(), before);
}

#[test]
fn issue_26_1_the_terrain_file_is_never_a_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let dem = write_asc(dir.path());
    let (_keep, scenario, _) = scenario_dir(&format!(
        "[terrain]\nsource = \"file\"\npath = \"{}\"\n",
        dem.display()
    ));
    let before = std::fs::read(&dem).unwrap();
    let output = tiny_checkpointed_plan(dir.path(), &scenario, &dem, "1")
        .arg("--overwrite-checkpoint")
        .output()
        .unwrap();
    assert_error(&output, &["d.asc", "is the scenario's terrain file"]);
    assert_eq!(std::fs::read(&dem).unwrap(), before);
}

/// The Jacksboro fixture in `dir` with its own DEM, `.prj` and zone file (`jzz.toml`, the QA
/// scenario: `jacksboro.toml` plus `[airspace] file = "jacksboro_zones.geojson"`).
fn jacksboro_with_zones(dir: &Path) -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let geometry = manifest.join("../geometry/tests/fixtures");
    let mission = manifest.join("../mission/tests/fixtures");
    std::fs::copy(geometry.join("jacksboro_dem.asc"), dir.join("dem.asc")).unwrap();
    std::fs::copy(geometry.join("jacksboro_dem.prj"), dir.join("dem.prj")).unwrap();
    std::fs::copy(
        mission.join("jacksboro_zones.geojson"),
        dir.join("jacksboro_zones.geojson"),
    )
    .unwrap();
    let text = std::fs::read_to_string(mission.join("jacksboro.toml"))
        .unwrap()
        .replace(
            "path = \"../../../geometry/tests/fixtures/jacksboro_dem.asc\"",
            "path = \"dem.asc\"",
        );
    let scenario = dir.join("jzz.toml");
    std::fs::write(
        &scenario,
        text + "\n[airspace]\nfile = \"jacksboro_zones.geojson\"\n",
    )
    .unwrap();
    scenario
}

fn jacksboro_plan(dir: &Path, scenario: &Path, out: &str) -> Command {
    let mut command = skyfront();
    command
        .args(["plan", "--population", "20", "--iterations", "3"])
        .args(["--threads", "2", "--scenario"])
        .arg(scenario)
        .arg("--out")
        .arg(dir.join(out));
    command
}

/// QA defect 3: `--checkpoint jacksboro_zones.geojson --overwrite-checkpoint` replaced the
/// scenario's zone file with a checkpoint (the next plan failed: not a GeoJSON file). Every
/// file the scenario reads is refused, the flag or not, and left as it was.
#[test]
fn qa_3_no_input_file_of_the_scenario_is_ever_a_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = jacksboro_with_zones(dir.path());
    for (name, what) in [
        ("jacksboro_zones.geojson", "is the scenario's zone file"),
        ("dem.asc", "is the scenario's terrain file"),
        ("dem.prj", "is the scenario's terrain file's .prj sidecar"),
    ] {
        let path = dir.path().join(name);
        let before = std::fs::read(&path).unwrap();
        let output = jacksboro_plan(dir.path(), &scenario, "jo3")
            .arg("--checkpoint")
            .arg(&path)
            .arg("--overwrite-checkpoint")
            .output()
            .unwrap();
        assert_error(&output, &[name, what, "give another checkpoint path"]);
        assert_eq!(std::fs::read(&path).unwrap(), before, "{name} changed");
    }
    assert!(!dir.path().join("jo3").exists());
    // The scenario still plans.
    let output = jacksboro_plan(dir.path(), &scenario, "jo3")
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// QA defect 4: a plan resumed after its DEM was raised by 100 planned over the new heights
/// and wrote other objectives, silently. The checkpoint records the DEM's digest and the
/// resumed plan refuses the changed DEM in one line naming it and the way out; restored, it
/// resumes to the uninterrupted run's files.
#[test]
fn qa_4_a_resume_over_a_changed_dem_is_refused_naming_the_dem() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = jacksboro_with_zones(dir.path());
    let checkpoint = dir.path().join("jr.ck");
    let output = jacksboro_plan(dir.path(), &scenario, "jr")
        .arg("--checkpoint")
        .arg(&checkpoint)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let dem = dir.path().join("dem.asc");
    let original = std::fs::read_to_string(&dem).unwrap();
    let raised: Vec<String> = original
        .lines()
        .map(|line| {
            if line.starts_with(|c: char| c.is_ascii_alphabetic()) {
                line.to_owned()
            } else {
                line.split_whitespace()
                    .map(|v| (v.parse::<f64>().unwrap() + 100.0).to_string())
                    .collect::<Vec<_>>()
                    .join(" ")
            }
        })
        .collect();
    std::fs::write(&dem, raised.join("\n") + "\n").unwrap();
    let resume = |out: &str| {
        let mut command = skyfront();
        command
            .args(["plan", "--resume"])
            .arg(&checkpoint)
            .arg("--out")
            .arg(dir.path().join(out));
        command.output().unwrap()
    };
    let output = resume("jr3");
    assert_error(
        &output,
        &[
            "jr.ck",
            "terrain file",
            "dem.asc",
            "has changed since the checkpoint was written",
            "restore it",
            "start a new plan",
        ],
    );
    assert!(!dir.path().join("jr3").exists());
    std::fs::write(&dem, original).unwrap();
    let output = resume("jr3");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(
        std::fs::read(dir.path().join("jr3/front.csv")).unwrap(),
        std::fs::read(dir.path().join("jr/front.csv")).unwrap()
    );
}

#[test]
fn issue_26_7_resume_refuses_devices_fifos_and_overlong_headers_at_once() {
    let root = tempfile::tempdir().unwrap();
    let fifo = root.path().join("fifo");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let huge = root.path().join("huge.ckpt");
    std::fs::write(
        &huge,
        "skyfront-plan-checkpoint 1 999999999999999 0000000000000000\n{}",
    )
    .unwrap();
    for (path, needles) in [
        (
            Path::new("/dev/zero"),
            &["/dev/zero", "not a regular file"][..],
        ),
        (&fifo, &["fifo", "not a regular file"][..]),
        (
            &huge,
            &["truncated: the header states 999999999999999 body bytes, the file holds 2"][..],
        ),
    ] {
        let child = small_plan(&root.path().join("out"))
            .arg("--resume")
            .arg(path)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        assert_error(&wait_at_most(child, 60), needles);
    }
}

#[test]
fn issue_26_11_a_full_standard_error_exits_with_the_error_code() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let status = skyfront()
        .args(["plan", "--scenario", "/nonexistent.toml"])
        .stderr(Stdio::from(full))
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(1));
}

#[test]
fn issue_26_12_a_checkpoint_past_the_file_size_limit_is_an_error_and_leaves_no_temporary() {
    let root = tempfile::tempdir().unwrap();
    let checkpoint = root.path().join("c.ckpt");
    // 8 blocks (4 or 8 kB): the checkpoint of 12 particles of the paper's scenario is larger.
    let output = Command::new("sh")
        .arg("-c")
        .arg("ulimit -f 8 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_skyfront"))
        .args([
            "plan",
            "--population",
            "12",
            "--iterations",
            "2",
            "--checkpoint",
        ])
        .arg(&checkpoint)
        .arg("--out")
        .arg(root.path().join("out"))
        .output()
        .unwrap();
    assert_error(&output, &["c.ckpt", "File too large"]);
    assert_eq!(names(root.path()), Vec::<String>::new());
}

#[test]
fn issue_26_2_a_single_objective_plan_works_end_to_end() {
    let (dir, scenario, _) = scenario_dir("objectives = [\"E_f1\"]\n");
    let out = dir.path().join("out");
    let output = small_plan(&out)
        .arg("--scenario")
        .arg(&scenario)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    // The history has a hypervolume at every recorded generation, and every choice a
    // trajectory (the one optimum).
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("front.json")).unwrap()).unwrap();
    let convergence = json["convergence"].as_array().unwrap();
    assert_eq!(convergence.len(), 3);
    for row in convergence {
        let hv = row["hypervolume"].as_f64().unwrap();
        assert!(hv.is_finite() && hv > 0.0, "{row}");
    }
    let choices = json["choices"].as_array().unwrap();
    assert_eq!(choices.len(), 6);
    assert!(choices.iter().all(|c| c["index"].is_u64()), "{choices:?}");
    for picture in ["map.svg", "front.svg", "profile.svg", "convergence.svg"] {
        assert!(out.join(picture).exists(), "{picture}");
    }
}

/// A geographic `.asc` DEM (`ncols x nrows` cells of `cell` degrees from `west`, `south`) with
/// the `.prj` text `prj`, in `dir`.
fn geographic_asc(
    dir: &Path,
    name: &str,
    corner: (f64, f64),
    cells: (usize, f64),
    prj: &str,
) -> PathBuf {
    let (west, south) = corner;
    let (count, cell) = cells;
    let path = dir.join(format!("{name}.asc"));
    let mut text = format!(
        "ncols {count}\nnrows {count}\nxllcorner {west}\nyllcorner {south}\ncellsize {cell}\n"
    );
    for _ in 0..count {
        text += &vec!["100"; count].join(" ");
        text += "\n";
    }
    std::fs::write(&path, text).unwrap();
    std::fs::write(dir.join(format!("{name}.prj")), prj).unwrap();
    path
}

const WGS84_PRJ: &str = r#"GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]]"#;

/// Issue 26, items 4, 5, 6 and 9: placed scenarios that were misread or refused in wrong
/// words, each now a one-line error saying what holds.
#[test]
fn issue_26_placed_scenarios_are_refused_in_the_right_words() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let paris = WGS84_PRJ.replace(
        r#"PRIMEM["Greenwich",0.0]"#,
        r#"PRIMEM["Paris",2.33722917]"#,
    );
    let grad = WGS84_PRJ.replace(
        r#"UNIT["Degree",0.0174532925199433]"#,
        r#"UNIT["Grad",0.01570796326794897]"#,
    );
    let huge = format!("{}X", "GEOGCS".repeat(150_000));
    /// Name, DEM corner and cell (degrees), `.prj`, start and target, needles of the error.
    type Case<'a> = (&'a str, (f64, f64, f64), &'a str, &'a str, &'a [&'a str]);
    let cases: [Case<'_>; 5] = [
        // 4: a DEM from 179 to 181 degrees.
        (
            "antimeridian",
            (179.0, -1.0, 0.1),
            WGS84_PRJ,
            "start = [179.5, -0.5, 300.0]\ntarget = [180.5, 0.5, 300.0]\n",
            &["the dem's extent runs from longitude 179 to 181, across the antimeridian"],
        ),
        // 5: a DEM from 88.5 to 89.9 degrees: a space centred at 89.2.
        (
            "pole",
            (10.0, 88.5, 0.07),
            WGS84_PRJ,
            "start = [10.1, 88.6, 300.0]\ntarget = [10.9, 89.8, 300.0]\n",
            &[
                "latitude 89.2 of the planning space's centre",
                "is too close to a pole",
                "within [-89, 89] degrees of latitude",
            ],
        ),
        // 6: another prime meridian, another angular unit.
        (
            "paris",
            (10.0, 45.0, 0.1),
            &paris,
            "start = [10.1, 45.1, 300.0]\ntarget = [10.9, 45.9, 300.0]\n",
            &[
                "paris.prj",
                "prime meridian \"Paris\" at 2.33722917 is not greenwich",
            ],
        ),
        (
            "grad",
            (10.0, 45.0, 0.1),
            &grad,
            "start = [10.1, 45.1, 300.0]\ntarget = [10.9, 45.9, 300.0]\n",
            &["grad.prj", "angular unit \"Grad\"", "is not the degree"],
        ),
        // 9: a 1 MB .prj quoted in a short excerpt.
        (
            "huge",
            (10.0, 45.0, 0.1),
            &huge,
            "start = [10.1, 45.1, 300.0]\ntarget = [10.9, 45.9, 300.0]\n",
            &["huge.prj", "expected [ after GEOGCSGEOGCS"],
        ),
    ];
    for (name, (west, south, cell), prj, points, needles) in cases {
        let dem = geographic_asc(d, name, (west, south), (20, cell), prj);
        let scenario = d.join(format!("{name}.toml"));
        std::fs::write(
            &scenario,
            format!(
                "nodes = 4\ncrs = \"EPSG:4326\"\nunit = \"metre\"\n{points}[space]\nh = [0.0, 3000.0]\n\
                 [uav]\nmax_length = 1e7\n[terrain]\nsource = \"file\"\npath = \"{}\"\n",
                dem.display()
            ),
        )
        .unwrap();
        let output = small_plan(&d.join("out"))
            .arg("--scenario")
            .arg(&scenario)
            .output()
            .unwrap();
        assert_error(&output, needles);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.len() < 1000, "{name}: {} bytes", stderr.len());
    }
}

#[test]
fn issue_26_7_bench_refuses_a_fifo_or_a_link_as_its_checkpoint() {
    let root = tempfile::tempdir().unwrap();
    let fifo = root.path().join("fifo");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let link = root.path().join("link");
    std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
    for path in [&fifo, &link] {
        let child = skyfront()
            .args([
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
                "--checkpoint",
            ])
            .arg(path)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        assert_error(&wait_at_most(child, 60), &["is not a regular file"]);
    }
}

/// `--help` and `--version` into a full disk fail (exit 1, one line) as every other output
/// does; clap's own printing ignored the error and exited 0 with nothing written (QA of
/// 2026-12-25). A usage error keeps clap's exit code 2.
#[test]
fn help_into_a_full_disk_fails() {
    for args in [&["--help"][..], &["plan", "--help"], &["--version"]] {
        let mut command = skyfront();
        command.args(args);
        let output = to_dev_full(command);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains("cannot write to standard output"),
            "{stderr}"
        );
    }
    let output = run(&["--help"]);
    assert!(output.status.success());
    assert!(String::from_utf8_lossy(&output.stdout).contains("Usage: skyfront <COMMAND>"));
    assert_eq!(run(&["--no-such-option"]).status.code(), Some(2));
    assert_eq!(run(&[]).status.code(), Some(2));
}

/// An output file past the file size limit is named as the user will find it
/// (`out/trajectories.planar.json`), not in the staging folder that the failed run removes
/// (QA of 2026-12-25); nothing is left behind.
#[test]
fn an_output_file_past_the_file_size_limit_is_named_in_the_output_folder() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let output = Command::new("sh")
        .arg("-c")
        .arg("ulimit -f 50 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_skyfront"))
        .args(["plan", "--population", "20", "--iterations", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let wanted = format!(
        "cannot write {}",
        out.join("trajectories.planar.json").display()
    );
    assert_error(&output, &[&wanted, "File too large"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("skyfront-staging"), "{stderr}");
    assert_eq!(names(root.path()), Vec::<String>::new());
}
