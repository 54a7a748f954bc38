//! Integration tests of `skyfront optimize`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::{Command, Output};

fn skyfront(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skyfront"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn read_rows(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn bnh_front_is_written_as_csv() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("front.csv");
    let output = skyfront(&[
        "optimize",
        "--problem",
        "bnh",
        "--algorithm",
        "nsga2",
        "--population",
        "100",
        "--generations",
        "250",
        "--seed",
        "1",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{output:?}");
    let stdout = String::from_utf8(output.stdout).unwrap();
    assert!(stdout.contains("evaluations: 25000"), "{stdout}");
    assert!(stdout.contains("wall time:"), "{stdout}");
    let (header, rows) = read_rows(&out);
    assert_eq!(header, ["f1", "f2", "x1", "x2"]);
    assert!(rows.len() >= 50 && rows.len() <= 100, "{} rows", rows.len());
    for row in &rows {
        let (x1, x2) = (row[2], row[3]);
        // The objectives are those of the decision vector, and it is feasible.
        assert!((row[0] - (4.0 * x1 * x1 + 4.0 * x2 * x2)).abs() < 1e-9);
        assert!((x1 - 5.0).powi(2) + x2 * x2 <= 25.0 + 1e-12);
        assert!((x1 - 8.0).powi(2) + (x2 + 3.0).powi(2) >= 7.7 - 1e-12);
    }
}

#[test]
fn evaluation_budget_is_respected_and_runs_repeat() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.csv");
    let b = dir.path().join("b.csv");
    for (path, mode) in [(&a, "serial"), (&b, "parallel")] {
        let output = skyfront(&[
            "optimize",
            "--problem",
            "osy",
            "--evaluations",
            "2550",
            "--population",
            "50",
            "--seed",
            "9",
            "--evaluation",
            mode,
            "--output",
            path.to_str().unwrap(),
        ]);
        assert!(output.status.success(), "{output:?}");
        let stdout = String::from_utf8(output.stdout).unwrap();
        assert!(stdout.contains("evaluations: 2550"), "{stdout}");
    }
    let (header, _) = read_rows(&a);
    assert_eq!(header, ["f1", "f2", "x1", "x2", "x3", "x4", "x5", "x6"]);
    assert_eq!(
        std::fs::read_to_string(&a).unwrap(),
        std::fs::read_to_string(&b).unwrap()
    );
}

#[test]
fn bb_cmopso_reserve_sets_default_to_the_papers_500() {
    let dir = tempfile::tempdir().unwrap();
    let (default, small) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    for (path, reserve) in [(&default, None), (&small, Some("60"))] {
        let mut args = vec![
            "optimize",
            "--problem",
            "bnh",
            "--algorithm",
            "bb-cmopso",
            "--evaluations",
            "5000",
            "--output",
            path.to_str().unwrap(),
        ];
        if let Some(r) = reserve {
            args.extend(["--reserve", r]);
        }
        let output = skyfront(&args);
        assert!(output.status.success(), "{output:?}");
    }
    // BNH's front is a continuous curve: a run of 5,000 evaluations fills more than the swarm
    // of 100 with reserve sets of 500, and exactly 60 with reserve sets of 60.
    assert!(read_rows(&default).1.len() > 100);
    assert_eq!(read_rows(&small).1.len(), 60);
}

fn assert_clean_failure(args: &[&str], expected: &str) {
    let output = skyfront(args);
    assert!(!output.status.success());
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert!(stderr.contains(expected), "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
}

#[test]
fn bad_input_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f.csv");
    let out = out.to_str().unwrap();
    assert_clean_failure(
        &[
            "optimize",
            "--problem",
            "bnh",
            "--reserve",
            "50",
            "--output",
            out,
        ],
        "--reserve applies to bb-cmopso only",
    );
    assert_clean_failure(
        &[
            "optimize",
            "--problem",
            "bnh",
            "--algorithm",
            "bb-cmopso",
            "--reserve",
            "0",
            "--output",
            out,
        ],
        "feasible_capacity",
    );
    assert_clean_failure(&["optimize", "--problem", "nope", "--output", out], "nope");
    assert_clean_failure(
        &[
            "optimize",
            "--problem",
            "bnh",
            "--algorithm",
            "simplex",
            "--output",
            out,
        ],
        "simplex",
    );
    assert_clean_failure(
        &[
            "optimize",
            "--problem",
            "bnh",
            "--generations",
            "ten",
            "--output",
            out,
        ],
        "ten",
    );
    assert_clean_failure(
        &[
            "optimize",
            "--problem",
            "bnh",
            "--generations",
            "0",
            "--output",
            out,
        ],
        "generations",
    );
    assert_clean_failure(
        &[
            "optimize",
            "--problem",
            "bnh",
            "--population",
            "1",
            "--output",
            out,
        ],
        "population_size",
    );
    let unwritable = dir.path().join("missing-dir").join("f.csv");
    assert_clean_failure(
        &[
            "optimize",
            "--problem",
            "bnh",
            "--generations",
            "2",
            "--output",
            unwritable.to_str().unwrap(),
        ],
        "cannot create",
    );
}

/// The subcommands listed under "Commands:" in a help text (without `help`).
fn subcommands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|line| line.trim() != "Commands:")
        .skip(1)
        .take_while(|line| line.starts_with("  "))
        .filter_map(|line| line.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(str::to_owned)
        .collect()
}

/// Every command's help, short (`-h`) and long (`--help`), reads as plain text: no rustdoc
/// link (`` [`crate::bbcmopso::BbCmopso`] ``) leaks from a doc comment into it.
#[test]
fn no_help_shows_a_rustdoc_link() {
    let mut pending = vec![Vec::<String>::new()];
    let mut seen = Vec::new();
    while let Some(path) = pending.pop() {
        for flag in ["-h", "--help"] {
            let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
            args.push(flag);
            let output = skyfront(&args);
            assert!(output.status.success(), "{args:?}: {output:?}");
            let help = String::from_utf8(output.stdout).unwrap();
            assert!(!help.contains("[`"), "skyfront {}:\n{help}", args.join(" "));
            if flag == "--help" {
                for name in subcommands(&help) {
                    let mut child = path.clone();
                    child.push(name);
                    pending.push(child);
                }
            }
        }
        seen.push(path.join(" "));
    }
    // The walk reached every command (and `dem info` below `dem`).
    for command in [
        "optimize", "bench", "plan", "eval", "scenario", "dem", "dem info",
    ] {
        assert!(
            seen.iter().any(|s| s == command),
            "{command} not in {seen:?}"
        );
    }
}

/// `--kernels reference` with NSGA-II is refused, as `plan` refuses it, not silently run with
/// NSGA-II's one implementation (QA of 2026-12-25); `--kernels fast` is accepted.
#[test]
fn reference_kernels_with_nsga2_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let output = dir.path().join("front.csv");
    let run = |kernels: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_skyfront"))
            .args(["optimize", "--problem", "bnh", "--algorithm", "nsga2"])
            .args([
                "--generations",
                "3",
                "--population",
                "10",
                "--kernels",
                kernels,
            ])
            .arg("--output")
            .arg(&output)
            .output()
            .unwrap()
    };
    let refused = run("reference");
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("--kernels reference applies to bb-cmopso only"),
        "{stderr}"
    );
    assert!(!output.exists());
    assert!(run("fast").status.success());
}
