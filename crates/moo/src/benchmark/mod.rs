//! The paper's Table 1 comparison as a library call (feature `serde`): BB-CMOPSO against
//! NSGA-II on test problems over many seeds, with indicators, statistics and rank-sum tests,
//! in three sections per problem:
//!
//! - (a) Table 1 as the paper ran it (Section 5.3.3): BB-CMOPSO with a swarm of
//!   [`population`](BenchmarkConfig::population) and both reserve sets of
//!   [`reserve`](BenchmarkConfig::reserve) (the paper's 500), NSGA-II with a population of
//!   `population` (100); GD and SP best / worst / mean beside the paper's figures, then every
//!   indicator with its rank-sum tests;
//! - (b) an equal-size comparison: per seed, both final sets cut to
//!   `min(population, |A|, |B|)` points by the same iterative crowding truncation
//!   ([`crowding_truncation`]), then GD, IGD and normalised hypervolume with rank-sum tests
//!   (GD of Definition 18 divides by the set size, so sets of 500 and 100 are not comparable);
//! - (c) GD against the set size k ([`set_sizes`](BenchmarkConfig::set_sizes)): BB-CMOPSO with
//!   reserves of k and NSGA-II with a population of k, with the mean root-mean-square distance
//!   `GD sqrt(k)` beside the GD.
//!
//! Every (problem, algorithm, size, run) is an independent job: run `r` (0-based) of every
//! problem, algorithm and size is seeded with `Xoshiro256PlusPlus::seed_from_u64(seed + r)`
//! (wrapping; `seed_from_u64` spreads neighbouring seeds through SplitMix64), so the two
//! algorithms meet the same seeds ("the initial population is set at the same potential",
//! Section 5.3.3) and any run can be repeated alone. With the `parallel` feature the jobs run
//! on the ambient rayon pool (the caller chooses the threads with
//! `rayon::ThreadPool::install`); each is a pure function of its seed and the results are
//! collected in job order, so the [`BenchmarkReport`] is bit-identical at any thread count.
//!
//! Indicators, per run, of the run's feasible non-dominated set against
//! [`reference_points`](BenchmarkConfig::reference_points) points of the problem's analytic
//! front: GD of Definition 18 (`sqrt(sum d_i^2) / k`), SP of Definition 17 (Schott's spacing),
//! IGD (mean distance from the reference points to the set) and the normalised hypervolume (the
//! set's hypervolume over the reference front's, with the reference point at the reference
//! front's nadir plus 10 % of its range in each objective). A run that finds no feasible
//! solution gets no indicator values and is counted apart.
//!
//! A long benchmark can keep a journal ([`run_with_journal`]): every finished run is recorded
//! in a file, rewritten atomically ([`crate::write_atomically`]) at most twice a second and at
//! the end; a benchmark killed and run again with the same configuration and file skips the
//! runs the file holds and reports as an uninterrupted one.
//!
//! ```
//! use skyfront_moo::AlgorithmKind;
//! use skyfront_moo::benchmark::{self, BenchmarkConfig};
//!
//! let config = BenchmarkConfig {
//!     problems: vec!["bnh".into()],
//!     algorithms: vec![AlgorithmKind::BbCmopso, AlgorithmKind::Nsga2],
//!     runs: 3,
//!     evaluations: 400,
//!     population: 20,
//!     reserve: 30,
//!     set_sizes: vec![10],
//!     reference_points: 200,
//!     ..BenchmarkConfig::default()
//! };
//! let report = benchmark::run(&config, &|_finished| {})?;
//! // 2 algorithms x 3 runs, for the main runs and for set size 10.
//! assert_eq!(report.run_records.len(), 6);
//! assert_eq!(report.set_size_records.len(), 6);
//! assert!(report.markdown().contains("### (b) Equal size"));
//! let mut csv = Vec::new();
//! report.write_runs_csv(&mut csv)?;
//! assert_eq!(csv.iter().filter(|&&b| b == b'\n').count(), 7);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod journal;
mod records;
mod report;
#[cfg(test)]
mod tests;

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::algorithm_kind::AlgorithmKind;
use crate::bbcmopso::BbCmopso;
use crate::error::{MooError, Result};
use crate::indicators::{
    crowding_truncation, generational_distance_paper, inverted_generational_distance,
    normalized_hypervolume, spacing,
};
use crate::nsga2::{Nsga2, Nsga2Params};
use crate::problems::{self, TestProblem};
use crate::runner::{RunResult, RunStatus, Termination};
use crate::stats::{RankSumMethod, rank_sum_test, summarize};

// Where it was defined before it moved to the parameters of BB-CMOPSO (issue 25).
pub use crate::bbcmopso::InitialSwarmKind;
pub use journal::JOURNAL_FORMAT;
pub use records::*;
pub use report::{RUNS_CSV_HEADER, format_statistic};

/// What an observer of [`run`] is told when a job finishes (on the worker thread that ran it).
#[derive(Debug)]
pub struct JobFinished<'a> {
    /// The job's index in the benchmark's order.
    pub index: usize,
    /// Jobs finished so far, this one included.
    pub finished: usize,
    /// Jobs in the benchmark ([`BenchmarkConfig::job_count`]).
    pub total: usize,
    /// Whether the run was taken from the journal rather than run.
    pub from_journal: bool,
    /// The run's record.
    pub record: &'a RunRecord,
}

/// The observer of a benchmark: called once per finished job, from any worker thread.
pub type JobObserver<'a> = dyn Fn(&JobFinished<'_>) + Sync + 'a;

/// Runs the benchmark of `config` and computes its statistics (no files).
///
/// # Errors
/// [`BenchmarkConfig::validate`]'s errors; [`MooError::BenchmarkRun`] for a failing run.
pub fn run(config: &BenchmarkConfig, observer: &JobObserver<'_>) -> Result<BenchmarkReport> {
    execute(config, None, observer)
}

/// [`run`] with a journal in `path`: the runs `path` already holds (of the same
/// configuration) are taken from it, every finished run is recorded, and the file is rewritten
/// atomically at most twice a second and at the end, whatever happened (a failing run included).
///
/// # Errors
/// As [`run`]; [`MooError::InvalidCheckpoint`] (naming `path`) when the file is not a
/// benchmark journal or was written for another configuration; [`MooError::Io`] when it
/// cannot be read or written.
pub fn run_with_journal(
    config: &BenchmarkConfig,
    path: &Path,
    observer: &JobObserver<'_>,
) -> Result<BenchmarkReport> {
    execute(config, Some(path), observer)
}

/// A problem with its reference front and hypervolume reference point.
struct Prepared {
    name: String,
    problem: Box<dyn TestProblem + Send + Sync>,
    front: Vec<Vec<f64>>,
    reference_point: Vec<f64>,
}

fn prepare(name: &str, points: usize) -> Result<Prepared> {
    let problem = problems::by_name(name)?;
    let front = problem.reference_front(points)?;
    let m = problem.num_objectives();
    let mut low = vec![f64::INFINITY; m];
    let mut high = vec![f64::NEG_INFINITY; m];
    for p in &front {
        for k in 0..m {
            low[k] = low[k].min(p[k]);
            high[k] = high[k].max(p[k]);
        }
    }
    let reference_point = (0..m).map(|k| high[k] + 0.1 * (high[k] - low[k])).collect();
    Ok(Prepared {
        name: name.to_owned(),
        problem,
        front,
        reference_point,
    })
}

fn run_algorithm(
    config: &BenchmarkConfig,
    job: &Job,
    problem: &(dyn TestProblem + Send + Sync),
    seed: u64,
) -> Result<RunResult> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let termination = Termination::Evaluations(config.evaluations);
    match job.algorithm {
        AlgorithmKind::BbCmopso => {
            let mut optimizer = BbCmopso::new(config.bbcmopso_params(job.sizes.reserve))?;
            crate::runner::run(&mut optimizer, problem, &mut rng, &termination)
        }
        AlgorithmKind::Nsga2 => {
            let params = Nsga2Params {
                population_size: job.sizes.population,
                ..Nsga2Params::default()
            };
            let mut optimizer = Nsga2::new(params)?;
            crate::runner::run(&mut optimizer, problem, &mut rng, &termination)
        }
    }
}

fn indicators_of(front: &[Vec<f64>], prepared: &Prepared) -> Result<Indicators> {
    if front.is_empty() {
        return Ok(Indicators {
            gd: None,
            sp: None,
            igd: None,
            hv: None,
        });
    }
    Ok(Indicators {
        gd: Some(generational_distance_paper(front, &prepared.front)?),
        sp: (front.len() >= 2).then(|| spacing(front)).transpose()?,
        igd: Some(inverted_generational_distance(front, &prepared.front)?),
        hv: Some(normalized_hypervolume(
            front,
            &prepared.front,
            &prepared.reference_point,
        )?),
    })
}

fn one_job(config: &BenchmarkConfig, prepared: &Prepared, job: &Job) -> Result<RunRecord> {
    let seed = config.seed.wrapping_add(job.run as u64);
    let in_context = |source: MooError| MooError::BenchmarkRun {
        algorithm: job.algorithm,
        problem: prepared.name.clone(),
        run: job.run,
        source: Box::new(source),
    };
    let result = run_algorithm(config, job, prepared.problem.as_ref(), seed).map_err(in_context)?;
    let feasible = result.status == RunStatus::Feasible;
    let front: Vec<Vec<f64>> = if feasible {
        (0..result.front.len())
            .map(|i| result.front.objectives(i).to_vec())
            .collect()
    } else {
        Vec::new()
    };
    let indicators = indicators_of(&front, prepared).map_err(in_context)?;
    Ok(RunRecord {
        problem: prepared.name.clone(),
        algorithm: job.algorithm,
        run: job.run,
        seed,
        evaluations: result.evaluations,
        feasible,
        front_size: front.len(),
        indicators,
        front,
    })
}

fn execute(
    config: &BenchmarkConfig,
    journal_path: Option<&Path>,
    observer: &JobObserver<'_>,
) -> Result<BenchmarkReport> {
    config.validate()?;
    let prepared: Vec<Prepared> = config
        .problems
        .iter()
        .map(|name| prepare(name, config.reference_points))
        .collect::<Result<_>>()?;
    let jobs = config.jobs();
    let total = jobs.len();
    let journal = journal_path
        .map(|path| journal::Journal::open(path, config, total).map(std::sync::Mutex::new))
        .transpose()?;
    fn lock(
        journal: &std::sync::Mutex<journal::Journal>,
    ) -> std::sync::MutexGuard<'_, journal::Journal> {
        // A poisoned lock only means another job panicked; the map of records is whole.
        journal
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
    let finished = AtomicUsize::new(0);
    let one = |(index, job): (usize, &Job)| -> Result<(Option<usize>, RunRecord)> {
        let done = journal
            .as_ref()
            .and_then(|j| lock(j).record_of(index).cloned());
        let from_journal = done.is_some();
        let record = match done {
            Some(record) => record,
            None => {
                let record = one_job(config, &prepared[job.problem], job)?;
                if let Some(journal) = &journal {
                    lock(journal).record(index, &record)?;
                }
                record
            }
        };
        observer(&JobFinished {
            index,
            finished: finished.fetch_add(1, Ordering::Relaxed) + 1,
            total,
            from_journal,
            record: &record,
        });
        Ok((job.set_size, record))
    };
    #[cfg(feature = "parallel")]
    let records: Result<Vec<_>> = {
        use rayon::prelude::*;
        jobs.par_iter().enumerate().map(one).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let records: Result<Vec<_>> = jobs.iter().enumerate().map(one).collect();
    // Whatever happened, the finished runs are on disk.
    if let Some(journal) = &journal {
        lock(journal).write()?;
    }
    assemble(config, &prepared, records?)
}

/// The report of the finished runs (in job order).
fn assemble(
    config: &BenchmarkConfig,
    prepared: &[Prepared],
    all_records: Vec<(Option<usize>, RunRecord)>,
) -> Result<BenchmarkReport> {
    let mut run_records = Vec::new();
    let mut set_size_records = Vec::new();
    for (k, record) in all_records {
        match k {
            None => run_records.push(record),
            Some(set_size) => set_size_records.push(SetSizeRecord {
                problem: record.problem,
                algorithm: record.algorithm,
                set_size,
                run: record.run,
                front_size: record.front_size,
                gd: record.indicators.gd,
                rms_distance: record
                    .indicators
                    .gd
                    .map(|gd| gd * (record.front_size as f64).sqrt()),
                igd: record.indicators.igd,
            }),
        }
    }
    let mut summaries = Vec::new();
    let mut tests = Vec::new();
    let mut equal_size = Vec::new();
    let mut equal_size_summaries = Vec::new();
    let mut equal_size_tests = Vec::new();
    let both = config.algorithms.contains(&AlgorithmKind::BbCmopso)
        && config.algorithms.contains(&AlgorithmKind::Nsga2);
    for p in prepared {
        let values = |algorithm: AlgorithmKind, indicator: Indicator| -> Vec<f64> {
            run_records
                .iter()
                .filter(|r| r.problem == p.name && r.algorithm == algorithm)
                .filter_map(|r| indicator.of(&r.indicators))
                .collect()
        };
        let feasible = |algorithm: AlgorithmKind| {
            run_records
                .iter()
                .filter(|r| r.problem == p.name && r.algorithm == algorithm && r.feasible)
                .count()
        };
        let (s, t) = summarize_and_test(
            &p.name,
            &config.algorithms,
            &Indicator::ALL,
            &values,
            &feasible,
        );
        summaries.extend(s);
        tests.extend(t);
        if both {
            let records = equal_size_records(config, p, &run_records)?;
            let pair = [AlgorithmKind::BbCmopso, AlgorithmKind::Nsga2];
            let values = |algorithm: AlgorithmKind, indicator: Indicator| -> Vec<f64> {
                records
                    .iter()
                    .filter_map(|r| {
                        indicator.of(match algorithm {
                            AlgorithmKind::BbCmopso => &r.bb_cmopso,
                            AlgorithmKind::Nsga2 => &r.nsga2,
                        })
                    })
                    .collect()
            };
            let count = records.len();
            let (s, t) =
                summarize_and_test(&p.name, &pair, &Indicator::EQUAL_SIZE, &values, &|_| count);
            equal_size_summaries.extend(s);
            equal_size_tests.extend(t);
            equal_size.extend(records);
        }
    }
    let set_size_summaries = summarize_set_sizes(config, &set_size_records);
    Ok(BenchmarkReport {
        evaluations: config.evaluations,
        runs: config.runs,
        population: config.population,
        reserve: config.reserve,
        initial_swarm: config.initial_swarm.into(),
        gaussian_probability: config.gaussian_probability,
        sparse_factor: config.sparse_factor,
        seed: config.seed,
        reference_points: config.reference_points,
        angle_space: config.angle_space,
        problems: config.problems.clone(),
        algorithms: config.algorithms.clone(),
        run_records,
        summaries,
        tests,
        equal_size,
        equal_size_summaries,
        equal_size_tests,
        set_size_records,
        set_size_summaries,
    })
}

/// The sample of one algorithm and indicator.
type Sample<'a> = dyn Fn(AlgorithmKind, Indicator) -> Vec<f64> + 'a;

/// Summaries of every indicator and algorithm, and the rank-sum tests of every pair, for one
/// problem; `values(algorithm, indicator)` gives the sample, `feasible(algorithm)` the count
/// of feasible runs.
fn summarize_and_test(
    problem: &str,
    algorithms: &[AlgorithmKind],
    indicators: &[Indicator],
    values: &Sample<'_>,
    feasible: &dyn Fn(AlgorithmKind) -> usize,
) -> (Vec<SummaryRecord>, Vec<TestRecord>) {
    let mut summaries = Vec::new();
    let mut tests = Vec::new();
    for &algorithm in algorithms {
        for &indicator in indicators {
            let sample = values(algorithm, indicator);
            summaries.push(SummaryRecord {
                problem: problem.to_owned(),
                algorithm,
                indicator,
                feasible_runs: feasible(algorithm),
                summary: summarize(&sample).ok(),
            });
        }
    }
    for (i, &first) in algorithms.iter().enumerate() {
        for &second in &algorithms[i + 1..] {
            for &indicator in indicators {
                let (a, b) = (values(first, indicator), values(second, indicator));
                let Ok(test) = rank_sum_test(&a, &b, RankSumMethod::Auto) else {
                    continue;
                };
                let (Ok(ma), Ok(mb)) = (crate::stats::median(&a), crate::stats::median(&b)) else {
                    continue;
                };
                let first_better = if indicator.larger_is_better() {
                    ma > mb
                } else {
                    ma < mb
                };
                let better = if ma == mb {
                    None
                } else if first_better {
                    Some(first)
                } else {
                    Some(second)
                };
                tests.push(TestRecord {
                    problem: problem.to_owned(),
                    indicator,
                    first,
                    second,
                    u: test.u,
                    p_value: test.p_value,
                    better,
                });
            }
        }
    }
    (summaries, tests)
}

/// Section (b): for every run index present for both algorithms with a feasible result, both
/// fronts cut to `min(population, |A|, |B|)` points by [`crowding_truncation`] and measured.
fn equal_size_records(
    config: &BenchmarkConfig,
    prepared: &Prepared,
    run_records: &[RunRecord],
) -> Result<Vec<EqualSizeRecord>> {
    let find = |algorithm: AlgorithmKind, run: usize| {
        run_records.iter().find(|r| {
            r.problem == prepared.name && r.algorithm == algorithm && r.run == run && r.feasible
        })
    };
    let mut records = Vec::new();
    for run in 0..config.runs {
        let (Some(a), Some(b)) = (
            find(AlgorithmKind::BbCmopso, run),
            find(AlgorithmKind::Nsga2, run),
        ) else {
            continue;
        };
        let size = config.population.min(a.front.len()).min(b.front.len());
        let cut = |front: &[Vec<f64>]| -> Result<Vec<Vec<f64>>> {
            Ok(crowding_truncation(front, size)?
                .into_iter()
                .map(|i| front[i].clone())
                .collect())
        };
        let (cut_a, cut_b) = (cut(&a.front)?, cut(&b.front)?);
        records.push(EqualSizeRecord {
            problem: prepared.name.clone(),
            run,
            size,
            bb_cmopso: indicators_of(&cut_a, prepared)?,
            nsga2: indicators_of(&cut_b, prepared)?,
        });
    }
    Ok(records)
}

fn summarize_set_sizes(config: &BenchmarkConfig, records: &[SetSizeRecord]) -> Vec<SetSizeSummary> {
    let mut out = Vec::new();
    for problem in &config.problems {
        for &set_size in &config.set_sizes {
            for &algorithm in &config.algorithms {
                let runs: Vec<&SetSizeRecord> = records
                    .iter()
                    .filter(|r| {
                        &r.problem == problem && r.algorithm == algorithm && r.set_size == set_size
                    })
                    .collect();
                let sample = |f: fn(&SetSizeRecord) -> Option<f64>| -> Vec<f64> {
                    runs.iter().filter_map(|r| f(r)).collect()
                };
                let sizes: Vec<f64> = runs
                    .iter()
                    .filter(|r| r.gd.is_some())
                    .map(|r| r.front_size as f64)
                    .collect();
                out.push(SetSizeSummary {
                    problem: problem.clone(),
                    algorithm,
                    set_size,
                    feasible_runs: sizes.len(),
                    front_size: crate::stats::mean(&sizes).ok(),
                    gd: summarize(&sample(|r| r.gd)).ok(),
                    rms_distance: crate::stats::mean(&sample(|r| r.rms_distance)).ok(),
                    igd: crate::stats::mean(&sample(|r| r.igd)).ok(),
                });
            }
        }
    }
    out
}
