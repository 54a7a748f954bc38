//! `skyfront bench` end to end: outputs, determinism across thread counts, and clear errors.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::{Command, Output};

fn bench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skyfront"))
        .arg("bench")
        .args(args)
        .output()
        .expect("the skyfront binary runs")
}

/// A small, fast configuration: 3 runs of 600 evaluations with a population of 20, reserve
/// sets of 40, set sizes 10 and 30 for the GD-against-k section.
fn small(out: &Path, threads: &str) -> Output {
    bench(&[
        "--runs",
        "3",
        "--evaluations",
        "600",
        "--population",
        "20",
        "--reserve",
        "40",
        "--set-sizes",
        "10,30",
        "--problems",
        "bnh,osy",
        "--reference-points",
        "300",
        "--threads",
        threads,
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ])
}

#[test]
fn writes_the_table_csv_json_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    let output = small(&out, "2");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8(output.stdout).unwrap();
    assert!(stdout.contains("## bnh"));
    assert!(stdout.contains("## osy"));
    assert!(stdout.contains("| GD | mean |"));
    assert!(stdout.contains("Wilcoxon rank-sum test"));
    assert!(stdout.contains("| bb-cmopso | nsga2 |"));
    assert!(stdout.contains("reserve sets of 40"));
    // The three sections, per problem.
    assert_eq!(
        stdout
            .matches("### (a) Table 1 as the paper ran it")
            .count(),
        2
    );
    assert_eq!(stdout.matches("### (b) Equal size").count(), 2);
    assert_eq!(
        stdout.matches("### (c) GD against the set size k").count(),
        2
    );
    // Table 1 with the paper's figures beside ours (osy is one of the paper's problems).
    assert!(stdout.contains("| bb-cmopso | paper | nsga2 | paper |"));
    assert!(stdout.contains("| 0.03857 |"), "{stdout}");
    assert!(stdout.contains("| 10 |") && stdout.contains("| 30 |"));

    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    // Header + 2 problems x 2 algorithms x 3 runs.
    assert_eq!(lines.len(), 13);
    assert!(lines[0].starts_with("problem,algorithm,run,seed,evaluations"));
    assert!(lines[1].starts_with("bnh,bb-cmopso,0,1,600,"));

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let runs = json["run_records"].as_array().unwrap();
    assert_eq!(runs.len(), 12);
    for run in runs {
        assert_eq!(run["evaluations"], 600);
        if run["feasible"].as_bool().unwrap() {
            assert!(run["gd"].as_f64().unwrap() >= 0.0);
            assert_eq!(
                run["front"].as_array().unwrap().len() as u64,
                run["front_size"].as_u64().unwrap()
            );
        }
    }
    assert!(!json["tests"].as_array().unwrap().is_empty());
    assert_eq!(json["reserve"], 40);
    // BB-CMOPSO's own sets may exceed the population (reserves of 40 > 20) ...
    assert!(runs.iter().all(|r| r["front_size"].as_u64().unwrap() <= 40));
    // ... and the equal-size comparison cuts both to the same size, at most the population.
    let equal = json["equal_size"].as_array().unwrap();
    assert!(!equal.is_empty());
    for record in equal {
        assert!(record["size"].as_u64().unwrap() <= 20);
    }
    assert!(!json["equal_size_tests"].as_array().unwrap().is_empty());
    // GD against k: 2 problems x 2 sizes x 2 algorithms x 3 runs, the sizes as asked.
    let sized = json["set_size_records"].as_array().unwrap();
    assert_eq!(sized.len(), 24);
    for record in sized {
        let k = record["set_size"].as_u64().unwrap();
        assert!(k == 10 || k == 30);
        assert!(record["front_size"].as_u64().unwrap() <= k);
    }

    for problem in ["bnh", "osy"] {
        let svg = std::fs::read_to_string(out.join(format!("{problem}.svg"))).unwrap();
        assert!(svg.starts_with("<svg"));
        assert!(svg.contains("true front"));
        assert!(svg.contains("bb-cmopso"));
        let svg = std::fs::read_to_string(out.join(format!("{problem}-gd-vs-k.svg"))).unwrap();
        assert!(svg.starts_with("<svg"));
        assert!(svg.contains("1 / sqrt(k)"));
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let (serial, parallel) = (dir.path().join("serial"), dir.path().join("parallel"));
    let a = small(&serial, "1");
    let b = small(&parallel, "4");
    assert!(a.status.success() && b.status.success());
    assert_eq!(a.stdout, b.stdout);
    for file in [
        "runs.csv",
        "results.json",
        "bnh.svg",
        "osy.svg",
        "bnh-gd-vs-k.svg",
    ] {
        assert_eq!(
            std::fs::read(serial.join(file)).unwrap(),
            std::fs::read(parallel.join(file)).unwrap(),
            "{file}"
        );
    }
}

fn assert_one_line_error(output: &Output, needle: &str) {
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains(needle), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
}

#[test]
fn unknown_problem_is_a_clear_error() {
    let output = bench(&["--problems", "nope", "--runs", "1", "--quiet"]);
    assert_one_line_error(&output, "unknown problem");
}

#[test]
fn zero_runs_is_a_clear_error() {
    let output = bench(&["--runs", "0", "--quiet"]);
    assert_one_line_error(&output, "--runs must be at least 1");
}

#[test]
fn bad_sizes_are_clear_errors() {
    let output = bench(&["--reserve", "0", "--quiet"]);
    assert_one_line_error(&output, "--reserve must be at least 1");
    let output = bench(&["--set-sizes", "1", "--quiet"]);
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("at least 2"));
    let output = bench(&["--gaussian-probability", "2", "--runs", "1", "--quiet"]);
    assert_one_line_error(&output, "--gaussian-probability must lie in [0, 1], got 2");
    let output = bench(&["--set-sizes", "10,10", "--quiet"]);
    assert_one_line_error(&output, "--set-sizes lists 10 twice");
    let output = bench(&["--problems", "bnh,bnh", "--quiet"]);
    assert_one_line_error(&output, "--problems lists \"bnh\" twice");
}

#[test]
fn unwritable_output_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "not a directory").unwrap();
    let output = bench(&[
        "--runs",
        "1",
        "--evaluations",
        "200",
        "--population",
        "20",
        "--set-sizes",
        "none",
        "--problems",
        "bnh",
        "--reference-points",
        "100",
        "--quiet",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_one_line_error(&output, "exists and is not a directory");
}

/// A tiny benchmark: 2 runs of 400 evaluations on BNH, both algorithms, one set size.
fn tiny(out: &Path, checkpoint: Option<&Path>, runs: &str) -> Output {
    let mut args = vec![
        "--runs",
        runs,
        "--evaluations",
        "400",
        "--population",
        "20",
        "--reserve",
        "30",
        "--set-sizes",
        "10",
        "--problems",
        "bnh",
        "--reference-points",
        "200",
        "--threads",
        "2",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    if let Some(path) = checkpoint {
        args.extend(["--checkpoint", path.to_str().unwrap()]);
    }
    bench(&args)
}

/// What a benchmark reports: its table on stdout and its two data files.
fn report(output: &Output, out: &Path) -> (String, String, String) {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    (
        String::from_utf8(output.stdout.clone()).unwrap(),
        std::fs::read_to_string(out.join("results.json")).unwrap(),
        std::fs::read_to_string(out.join("runs.csv")).unwrap(),
    )
}

#[test]
fn a_checkpointed_benchmark_resumes_with_the_uninterrupted_report() {
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("plain");
    let uninterrupted = report(&tiny(&plain, None, "2"), &plain);
    let checkpoint = dir.path().join("bench.checkpoint");
    let first = dir.path().join("first");
    assert_eq!(
        report(&tiny(&first, Some(&checkpoint), "2"), &first),
        uninterrupted
    );
    // 8 runs: 2 algorithms x 2 runs, for the main runs and set size 10.
    let text = std::fs::read_to_string(&checkpoint).unwrap();
    let (line, body) = text.split_once('\n').unwrap();
    assert_eq!(line, skyfront_moo::benchmark::JOURNAL_FORMAT);
    let mut file: serde_json::Value = serde_json::from_str(body).unwrap();
    assert_eq!(file["records"].as_array().unwrap().len(), 8);

    // A benchmark killed after 3 runs (0, 5 and 6) left them: the resumed one runs the 5
    // others and reports as the uninterrupted one.
    let records = file["records"].as_array().unwrap().clone();
    let kept: Vec<serde_json::Value> = records
        .iter()
        .filter(|r| [0, 5, 6].contains(&r[0].as_u64().unwrap()))
        .cloned()
        .collect();
    file["records"] = serde_json::Value::Array(kept);
    let write = |file: &serde_json::Value| {
        std::fs::write(&checkpoint, format!("{line}\n{file}")).unwrap();
    };
    write(&file);
    let resumed = dir.path().join("resumed");
    assert_eq!(
        report(&tiny(&resumed, Some(&checkpoint), "2"), &resumed),
        uninterrupted
    );
    let full: serde_json::Value = serde_json::from_str(
        std::fs::read_to_string(&checkpoint)
            .unwrap()
            .split_once('\n')
            .unwrap()
            .1,
    )
    .unwrap();
    assert_eq!(full["records"].as_array().unwrap().len(), 8);

    // Recorded runs are taken from the file, not run again: a planted value shows up.
    let mut planted = full.clone();
    planted["records"][0][1]["igd"] = serde_json::json!(123.5);
    write(&planted);
    let again = dir.path().join("again");
    let (_, json, _) = report(&tiny(&again, Some(&checkpoint), "2"), &again);
    assert!(json.contains("123.5"));

    // A checkpoint of other options, or not one, is refused by name.
    let other = dir.path().join("other");
    let output = tiny(&other, Some(&checkpoint), "3");
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("bench.checkpoint"), "{stderr}");
    assert!(stderr.contains("other options"), "{stderr}");
    std::fs::write(&checkpoint, "{}").unwrap();
    let output = tiny(&other, Some(&checkpoint), "2");
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("not a benchmark checkpoint"));
}

/// The binary is a shell over the library: its stdout and every file are what the library
/// calls give for the same configuration.
#[test]
fn the_outputs_are_the_library_calls() {
    use skyfront_moo::benchmark::{self, BenchmarkConfig};
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let output = tiny(&out, None, "2");
    assert!(output.status.success());
    let config = BenchmarkConfig {
        problems: vec!["bnh".into()],
        runs: 2,
        evaluations: 400,
        population: 20,
        reserve: 30,
        set_sizes: vec![10],
        reference_points: 200,
        ..BenchmarkConfig::default()
    };
    let report = benchmark::run(&config, &|_| {}).unwrap();
    assert_eq!(String::from_utf8(output.stdout).unwrap(), report.markdown());
    let mut csv = Vec::new();
    report.write_runs_csv(&mut csv).unwrap();
    assert_eq!(std::fs::read(out.join("runs.csv")).unwrap(), csv);
    assert_eq!(
        std::fs::read_to_string(out.join("results.json")).unwrap(),
        serde_json::to_string_pretty(&report).unwrap()
    );
    let front = skyfront_mission::plot::benchmark_front_svg(&report, "bnh").unwrap();
    assert_eq!(std::fs::read_to_string(out.join("bnh.svg")).ok(), front);
    let sizes = skyfront_mission::plot::benchmark_set_size_svg(&report, "bnh").unwrap();
    assert_eq!(
        std::fs::read_to_string(out.join("bnh-gd-vs-k.svg")).ok(),
        sizes
    );
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            skyfront_mission::output::MANIFEST_NAME,
            "bnh-gd-vs-k.svg",
            "bnh.svg",
            "results.json",
            "runs.csv"
        ]
    );
}

#[test]
fn a_report_folder_is_replaced_whole_and_an_older_one_is_recognised() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let first = report(&tiny(&out, None, "2"), &out);
    // The second run replaces the first one's folder (its manifest lists the files).
    assert_eq!(report(&tiny(&out, None, "2"), &out), first);
    // A folder without its manifest (copied without it): recognised by the contents bench
    // writes (runs.csv's header, results.json as a report, the SVGs' mark of skyfront).
    std::fs::remove_file(out.join(".skyfront-output")).unwrap();
    assert_eq!(report(&tiny(&out, None, "2"), &out), first);
    // An SVG without skyfront's mark (a user's, or a version's before the mark) is not.
    std::fs::remove_file(out.join(".skyfront-output")).unwrap();
    std::fs::write(out.join("old-problem.svg"), "<svg/>").unwrap();
    assert_one_line_error(
        &tiny(&out, None, "2"),
        "holds old-problem.svg, not recognised",
    );
    assert_eq!(
        std::fs::read_to_string(out.join("old-problem.svg")).unwrap(),
        "<svg/>"
    );
    std::fs::remove_file(out.join("old-problem.svg")).unwrap();
    // Files with bench's names and other contents are not either.
    for (name, text) in [("runs.csv", "a,b\n"), ("results.json", "{\"runs\": 2}")] {
        let saved = std::fs::read(out.join(name)).unwrap();
        std::fs::write(out.join(name), text).unwrap();
        assert_one_line_error(
            &tiny(&out, None, "2"),
            &format!("holds {name}, not recognised"),
        );
        assert_eq!(std::fs::read_to_string(out.join(name)).unwrap(), text);
        std::fs::write(out.join(name), saved).unwrap();
    }
    assert_eq!(report(&tiny(&out, None, "2"), &out), first);
    // A user's own file is never deleted: refused before the runs.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let output = tiny(&out, None, "2");
    assert_one_line_error(&output, "notes.txt");
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
}

// QA's defect 1: `bench --out DIR` took a folder without a manifest for an older report when
// its files were named runs.csv, results.json or *.svg, and deleted a user's SVGs.
#[test]
fn a_users_svgs_in_the_output_folder_are_never_deleted() {
    let dir = tempfile::tempdir().unwrap();
    let figs = dir.path().join("figs");
    std::fs::create_dir(&figs).unwrap();
    std::fs::write(figs.join("logo.svg"), "<svg>my logo</svg>\n").unwrap();
    std::fs::write(figs.join("thesis-diagram.svg"), "x\n").unwrap();
    let output = bench(&[
        "--runs",
        "2",
        "--evaluations",
        "500",
        "--population",
        "20",
        "--reserve",
        "20",
        "--set-sizes",
        "none",
        "--reference-points",
        "100",
        "--problems",
        "bnh",
        "--out",
        figs.to_str().unwrap(),
        "--quiet",
    ]);
    assert_one_line_error(
        &output,
        "holds logo.svg, thesis-diagram.svg, not recognised as written by skyfront",
    );
    assert!(String::from_utf8_lossy(&output.stderr).contains("choose another output folder"));
    let mut names: Vec<String> = std::fs::read_dir(&figs)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["logo.svg", "thesis-diagram.svg"]);
    assert_eq!(
        std::fs::read_to_string(figs.join("logo.svg")).unwrap(),
        "<svg>my logo</svg>\n"
    );
    assert_eq!(
        std::fs::read_to_string(figs.join("thesis-diagram.svg")).unwrap(),
        "x\n"
    );
}

#[test]
fn a_checkpoint_inside_the_output_folder_is_refused_before_the_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let output = tiny(&out, Some(&out.join("bench.checkpoint")), "2");
    assert_one_line_error(&output, "cannot be inside --out");
    assert!(!out.join("bench.checkpoint").exists());
}
