#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::*;
use crate::bbcmopso::InitialSwarm;
use proptest::prelude::*;

/// 3 runs of 400 evaluations on BNH with a population of 20, reserves of 30, set size 10.
fn tiny() -> BenchmarkConfig {
    BenchmarkConfig {
        problems: vec!["bnh".into()],
        runs: 3,
        evaluations: 400,
        population: 20,
        reserve: 30,
        set_sizes: vec![10],
        reference_points: 200,
        ..BenchmarkConfig::default()
    }
}

fn run_quietly(config: &BenchmarkConfig) -> BenchmarkReport {
    run(config, &|_| {}).unwrap()
}

fn field_of(error: MooError) -> &'static str {
    match error {
        MooError::InvalidParameter { name, .. } => name,
        other => panic!("not a parameter error: {other}"),
    }
}

#[test]
fn the_default_is_table_1() {
    let config = BenchmarkConfig::default();
    config.validate().unwrap();
    assert_eq!(
        (
            config.population,
            config.reserve,
            config.evaluations,
            config.runs
        ),
        (100, 500, 25_000, 30)
    );
    assert_eq!(config.gaussian_probability, 0.5);
    assert_eq!(config.problems, ["bnh-paper", "bnh", "osy"]);
    // 3 problems x 2 algorithms x 30 runs x (main + 5 set sizes).
    assert_eq!(config.job_count(), 3 * 2 * 30 * 6);
}

/// The runs' seeds `seed + r` never wrap past `u64::MAX` (QA of 2026-12-25: `--seed
/// 18446744073709551615 --runs 2` ran seeds u64::MAX and 0); the largest seed that fits is
/// accepted.
#[test]
fn a_seed_whose_runs_would_wrap_is_refused() {
    let config = BenchmarkConfig {
        seed: u64::MAX,
        runs: 2,
        ..BenchmarkConfig::default()
    };
    assert_eq!(field_of(config.validate().unwrap_err()), "seed");
    let fits = BenchmarkConfig {
        seed: u64::MAX - 1,
        runs: 2,
        ..BenchmarkConfig::default()
    };
    fits.validate().unwrap();
}

#[test]
fn each_bad_field_is_named() {
    type Spoil = fn(&mut BenchmarkConfig);
    let cases: [(&str, Spoil); 13] = [
        ("runs", |c| c.runs = 0),
        ("runs", |c| c.runs = MAX_RUNS + 1),
        ("evaluations", |c| c.evaluations = 0),
        ("population", |c| c.population = 1),
        ("reserve", |c| c.reserve = 0),
        ("reference_points", |c| c.reference_points = 1),
        ("set_sizes", |c| c.set_sizes = vec![1]),
        ("set_sizes", |c| c.set_sizes = vec![10, 10]),
        ("problems", |c| c.problems.clear()),
        ("problems", |c| {
            c.problems = vec!["bnh".into(), "bnh".into()]
        }),
        ("algorithms", |c| c.algorithms.clear()),
        ("gaussian_probability", |c| c.gaussian_probability = 2.0),
        ("initial_swarm", |c| {
            c.initial_swarm = InitialSwarm::Feasible { max_samples: 5 }
        }),
    ];
    for (field, spoil) in cases {
        let mut config = tiny();
        spoil(&mut config);
        assert_eq!(
            field_of(config.validate().unwrap_err()),
            field,
            "{config:?}"
        );
    }
    let mut config = tiny();
    config.problems = vec!["nope".into()];
    assert!(matches!(
        config.validate(),
        Err(MooError::UnknownProblem { .. })
    ));
    let message = MooError::InvalidParameter {
        name: "runs",
        reason: "must be at least 1, got 0".into(),
    };
    assert_eq!(tiny_with_runs(0).unwrap_err(), message);
    // A bad configuration fails before any run.
    let mut config = tiny();
    config.runs = 0;
    assert_eq!(
        field_of(run(&config, &|_| panic!("ran")).unwrap_err()),
        "runs"
    );
}

fn tiny_with_runs(runs: usize) -> Result<()> {
    BenchmarkConfig { runs, ..tiny() }.validate()
}

proptest! {
    #[test]
    fn sizes_are_accepted_exactly_within_their_limits(
        runs in 0usize..5,
        population in 0usize..6,
        reserve in 0usize..4,
        big in prop::bool::ANY,
    ) {
        let config = BenchmarkConfig {
            runs: if big { MAX_RUNS + runs } else { runs },
            population,
            reserve,
            set_sizes: vec![],
            ..tiny()
        };
        let expected = (1..=MAX_RUNS).contains(&config.runs) && population >= 2 && reserve >= 1;
        prop_assert_eq!(config.validate().is_ok(), expected);
    }
}

#[test]
fn the_report_holds_every_job_with_its_seed() {
    let config = tiny();
    let report = run_quietly(&config);
    assert_eq!(
        report.run_records.len() + report.set_size_records.len(),
        config.job_count()
    );
    for record in &report.run_records {
        assert_eq!(record.seed, config.seed + record.run as u64);
        assert_eq!(record.evaluations, 400);
        assert_eq!(record.front.len(), record.front_size);
        assert!(record.front_size <= 30);
    }
    for record in &report.set_size_records {
        assert!(record.front_size <= 10);
        let expected = record.gd.map(|gd| gd * (record.front_size as f64).sqrt());
        assert_eq!(record.rms_distance, expected);
    }
}

#[test]
fn a_run_is_the_run_made_alone_with_its_seed() {
    // Run 1 of NSGA-II, repeated by hand: same front, and GD of Definition 18 computed here.
    let config = tiny();
    let report = run_quietly(&config);
    let record = report
        .run_records
        .iter()
        .find(|r| r.algorithm == AlgorithmKind::Nsga2 && r.run == 1)
        .unwrap();
    let problem = problems::by_name("bnh").unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
    let mut nsga2 = Nsga2::new(Nsga2Params {
        population_size: 20,
        ..Nsga2Params::default()
    })
    .unwrap();
    let result = crate::run(
        &mut nsga2,
        problem.as_ref(),
        &mut rng,
        &Termination::Evaluations(400),
    )
    .unwrap();
    let front: Vec<Vec<f64>> = (0..result.front.len())
        .map(|i| result.front.objectives(i).to_vec())
        .collect();
    assert_eq!(record.front, front);
    let reference = problem.reference_front(200).unwrap();
    let squares: f64 = front
        .iter()
        .map(|p| {
            reference
                .iter()
                .map(|q| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2))
                .fold(f64::INFINITY, f64::min)
        })
        .sum();
    let gd = squares.sqrt() / front.len() as f64;
    assert!((record.indicators.gd.unwrap() - gd).abs() <= 1e-12 * gd.max(1.0));
}

#[test]
fn summaries_and_equal_size_cuts_follow_the_runs() {
    let config = tiny();
    let report = run_quietly(&config);
    for algorithm in AlgorithmKind::ALL {
        let gds: Vec<f64> = report
            .run_records
            .iter()
            .filter(|r| r.algorithm == algorithm)
            .filter_map(|r| r.indicators.gd)
            .collect();
        let summary = report
            .summaries
            .iter()
            .find(|s| s.algorithm == algorithm && s.indicator == Indicator::Gd)
            .and_then(|s| s.summary)
            .unwrap();
        let mean = gds.iter().sum::<f64>() / gds.len() as f64;
        assert!((summary.mean - mean).abs() <= 1e-15 * mean.max(1.0));
        assert_eq!(
            summary.minimum,
            gds.iter().copied().fold(f64::INFINITY, f64::min)
        );
    }
    assert_eq!(report.equal_size.len(), 3);
    for cut in &report.equal_size {
        let size_of = |algorithm| {
            report
                .run_records
                .iter()
                .find(|r| r.algorithm == algorithm && r.run == cut.run)
                .unwrap()
                .front_size
        };
        let expected = 20
            .min(size_of(AlgorithmKind::BbCmopso))
            .min(size_of(AlgorithmKind::Nsga2));
        assert_eq!(cut.size, expected);
    }
    // One rank-sum test per indicator for the one pair.
    assert_eq!(report.tests.len(), 4);
    assert_eq!(report.equal_size_tests.len(), 3);
}

#[cfg(feature = "parallel")]
#[test]
fn the_report_does_not_depend_on_the_thread_count() {
    let config = BenchmarkConfig {
        problems: vec!["bnh".into(), "osy".into()],
        ..tiny()
    };
    let in_pool = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run_quietly(&config))
    };
    let (serial, parallel) = (in_pool(1), in_pool(4));
    assert_eq!(serial, parallel);
    assert_eq!(
        serde_json::to_string(&serial).unwrap(),
        serde_json::to_string(&parallel).unwrap()
    );
}

#[test]
fn the_observer_sees_every_job_once() {
    let config = tiny();
    let seen = std::sync::Mutex::new(Vec::new());
    run(&config, &|job| {
        assert_eq!(job.total, config.job_count());
        assert!(!job.from_journal);
        seen.lock().unwrap().push((job.index, job.finished));
    })
    .unwrap();
    let mut seen = seen.into_inner().unwrap();
    seen.sort_unstable();
    let indices: Vec<usize> = seen.iter().map(|s| s.0).collect();
    assert_eq!(indices, (0..config.job_count()).collect::<Vec<_>>());
    let mut counts: Vec<usize> = seen.iter().map(|s| s.1).collect();
    counts.sort_unstable();
    assert_eq!(counts, (1..=config.job_count()).collect::<Vec<_>>());
}

#[test]
fn a_report_survives_json_and_its_runs_csv() {
    let report = run_quietly(&tiny());
    let text = serde_json::to_string_pretty(&report).unwrap();
    let back: BenchmarkReport = serde_json::from_str(&text).unwrap();
    assert_eq!(back, report);
    let mut csv = Vec::new();
    report.write_runs_csv(&mut csv).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + report.run_records.len());
    for (line, record) in lines[1..].iter().zip(&report.run_records) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), 11);
        assert_eq!(cells[0], "bnh");
        assert_eq!(cells[1], record.algorithm.name());
        assert_eq!(cells[6].parse::<usize>().unwrap(), record.front_size);
        // `{:e}` round-trips to the bit.
        assert_eq!(cells[7].parse::<f64>().ok(), record.indicators.gd);
    }
    assert_eq!(report::csv_field_for_test("a,b\"c"), "\"a,b\"\"c\"");
}

#[test]
fn the_markdown_has_the_three_sections_and_the_papers_figures() {
    let config = BenchmarkConfig {
        problems: vec!["osy".into()],
        ..tiny()
    };
    let text = run_quietly(&config).markdown();
    assert!(
        text.starts_with("# BB-CMOPSO against NSGA-II: 400 evaluations, 3 runs, seeds 1..=3\n")
    );
    assert!(text.contains("reserve sets of 30"));
    assert!(text.contains("### (a) Table 1 as the paper ran it"));
    assert!(text.contains("### (b) Equal size"));
    assert!(text.contains("### (c) GD against the set size k"));
    // Table 1's BB-CMOPSO mean GD on OSY, as the paper prints it.
    assert!(text.contains("| 0.03857 |"));
    assert!(text.contains("| 10 |"));
    // One algorithm: no pair, no equal-size section, no tests.
    let alone = BenchmarkConfig {
        algorithms: vec![AlgorithmKind::Nsga2],
        set_sizes: vec![],
        ..config
    };
    let text = run_quietly(&alone).markdown();
    assert!(!text.contains("### (b)") && !text.contains("### (c)"));
    assert!(!text.contains("Wilcoxon"));
}

#[test]
fn statistics_print_as_the_table_does() {
    assert_eq!(format_statistic(Some(0.0)), "0.00000");
    assert_eq!(format_statistic(Some(0.001)), "0.00100");
    assert_eq!(format_statistic(Some(0.000999)), "9.990e-4");
    assert_eq!(format_statistic(Some(12345.0)), "1.234e4");
    assert_eq!(format_statistic(Some(-2.5)), "-2.50000");
}

#[test]
fn the_median_igd_run_is_the_lower_middle() {
    let mut report = run_quietly(&BenchmarkConfig {
        algorithms: vec![AlgorithmKind::Nsga2],
        set_sizes: vec![],
        runs: 4,
        ..tiny()
    });
    for (record, igd) in report.run_records.iter_mut().zip([4.0, 1.0, 3.0, 2.0]) {
        record.indicators.igd = Some(igd);
    }
    // IGDs sorted 1 (run 1), 2 (run 3), 3 (run 2), 4 (run 0): the lower middle is run 3.
    let chosen = report.median_igd_run("bnh", AlgorithmKind::Nsga2).unwrap();
    assert_eq!(chosen.run, 3);
    assert!(
        report
            .median_igd_run("bnh", AlgorithmKind::BbCmopso)
            .is_none()
    );
}

fn temporary_file(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "skyfront-moo-benchmark-{}-{name}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join("bench.checkpoint")
}

#[test]
fn a_journal_resumes_with_the_uninterrupted_report() {
    let config = tiny();
    let uninterrupted = run_quietly(&config);
    let path = temporary_file("resume");
    let _ = std::fs::remove_file(&path);
    assert_eq!(
        run_with_journal(&config, &path, &|_| {}).unwrap(),
        uninterrupted
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let (line, body) = text.split_once('\n').unwrap();
    assert_eq!(line, JOURNAL_FORMAT);
    let mut file: serde_json::Value = serde_json::from_str(body).unwrap();
    assert_eq!(
        file["records"].as_array().unwrap().len(),
        config.job_count()
    );

    // Killed after jobs 0, 5 and 7: the resumed benchmark runs the others.
    let kept: Vec<serde_json::Value> = file["records"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| [0, 5, 7].contains(&r[0].as_u64().unwrap()))
        .cloned()
        .collect();
    file["records"] = serde_json::Value::Array(kept);
    std::fs::write(&path, format!("{line}\n{file}")).unwrap();
    let resumed = std::sync::Mutex::new(Vec::new());
    let report = run_with_journal(&config, &path, &|job| {
        if job.from_journal {
            resumed.lock().unwrap().push(job.index);
        }
    })
    .unwrap();
    assert_eq!(report, uninterrupted);
    let mut resumed = resumed.into_inner().unwrap();
    resumed.sort_unstable();
    assert_eq!(resumed, [0, 5, 7]);

    // Recorded runs are taken from the file, not run again: a planted value shows up.
    let text = std::fs::read_to_string(&path).unwrap();
    let (line, body) = text.split_once('\n').unwrap();
    let mut file: serde_json::Value = serde_json::from_str(body).unwrap();
    file["records"][0][1]["igd"] = serde_json::json!(123.5);
    std::fs::write(&path, format!("{line}\n{file}")).unwrap();
    let planted = run_with_journal(&config, &path, &|_| {}).unwrap();
    assert_eq!(planted.run_records[0].indicators.igd, Some(123.5));
    std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
}

#[test]
fn a_journal_of_another_benchmark_is_refused_by_name() {
    let config = tiny();
    let path = temporary_file("refuse");
    let _ = std::fs::remove_file(&path);
    run_with_journal(&config, &path, &|_| {}).unwrap();
    let reason_of = |config: &BenchmarkConfig| match run_with_journal(config, &path, &|_| {}) {
        Err(MooError::InvalidCheckpoint { reason }) => reason,
        other => panic!("not refused: {other:?}"),
    };
    let other = BenchmarkConfig { seed: 2, ..tiny() };
    let reason = reason_of(&other);
    assert!(reason.contains("bench.checkpoint"), "{reason}");
    assert!(reason.contains("other options"), "{reason}");
    std::fs::write(&path, "{}").unwrap();
    assert!(reason_of(&config).contains("not a benchmark checkpoint"));
    std::fs::write(&path, "skyfront-bench-checkpoint 1\n{}").unwrap();
    assert!(reason_of(&config).contains("older skyfront"));
    std::fs::write(&path, format!("{JOURNAL_FORMAT}\n{{")).unwrap();
    assert!(reason_of(&config).contains("malformed"));
    std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
}

#[test]
fn a_failing_run_names_itself() {
    let error = MooError::BenchmarkRun {
        algorithm: AlgorithmKind::Nsga2,
        problem: "osy".into(),
        run: 4,
        source: Box::new(MooError::Empty { what: "front" }),
    };
    assert_eq!(error.to_string(), "nsga2 on osy (run 4): front is empty");
    assert!(std::error::Error::source(&error).is_some());
}

/// The tiny benchmark's uninterrupted report and its complete journal file, made once.
fn complete_journal() -> &'static (BenchmarkReport, String) {
    static COMPLETE: std::sync::OnceLock<(BenchmarkReport, String)> = std::sync::OnceLock::new();
    COMPLETE.get_or_init(|| {
        let path = temporary_file("complete");
        let _ = std::fs::remove_file(&path);
        let report = run_with_journal(&tiny(), &path, &|_| {}).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
        (report, text)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]
    // Whichever jobs a killed benchmark had finished, the resumed one reports as the
    // uninterrupted one and runs exactly the others.
    #[test]
    fn any_finished_subset_resumes_to_the_uninterrupted_report(kept in 0u32..(1 << 12)) {
        let (uninterrupted, text) = complete_journal();
        let (line, body) = text.split_once('\n').unwrap();
        let mut file: serde_json::Value = serde_json::from_str(body).unwrap();
        let records: Vec<serde_json::Value> = file["records"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|r| kept & (1 << r[0].as_u64().unwrap()) != 0)
            .cloned()
            .collect();
        file["records"] = serde_json::Value::Array(records);
        let path = temporary_file(&format!("subset-{kept}"));
        std::fs::write(&path, format!("{line}\n{file}")).unwrap();
        let ran = AtomicUsize::new(0);
        let report = run_with_journal(&tiny(), &path, &|job| {
            if !job.from_journal {
                ran.fetch_add(1, Ordering::Relaxed);
            }
        })
        .unwrap();
        std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
        prop_assert_eq!(&report, uninterrupted);
        prop_assert_eq!(ran.into_inner(), 12 - kept.count_ones() as usize);
    }
}
