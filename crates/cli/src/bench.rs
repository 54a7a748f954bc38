//! `skyfront bench`: the paper's Table 1 comparison (BB-CMOPSO against NSGA-II on BNH and OSY),
//! with more statistics.
//!
//! Every (problem, algorithm, run) is an independent job: run `r` (0-based) of every problem
//! and every algorithm is seeded with `Xoshiro256PlusPlus::seed_from_u64(seed + r)` (wrapping;
//! `seed_from_u64` spreads neighbouring seeds through SplitMix64), so the two algorithms meet
//! the same seeds ("the initial population is set at the same potential", Section 5.3.3) and
//! any run can be repeated alone. Jobs run in parallel on rayon; each is a pure function of its
//! seed and the results are collected in job order, so every output file is byte-identical to
//! a serial run (`--threads 1`). Timings are printed on stderr only, for the same reason.
//!
//! Indicators, per run, of the run's feasible non-dominated set against `--reference-points`
//! points of the problem's analytic front: GD of Definition 18 (`sqrt(sum d_i^2) / k`), SP of
//! Definition 17 (Schott's spacing), IGD (mean distance from the reference points to the set)
//! and the normalised hypervolume (the set's hypervolume over the reference front's, with the
//! reference point at the reference front's nadir plus 10 % of its range in each objective).
//! A run that finds no feasible solution gets no indicator values and is counted apart.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use serde::Serialize;
use skyfront_moo::bbcmopso::{AngleSpace, BbCmopso, BbCmopsoParams};
use skyfront_moo::indicators::{
    generational_distance_paper, inverted_generational_distance, normalized_hypervolume, spacing,
};
use skyfront_moo::nsga2::{Nsga2, Nsga2Params};
use skyfront_moo::problems::{self, TestProblem};
use skyfront_moo::stats::{RankSumMethod, Summary, rank_sum_test, summarize};
use skyfront_moo::{Population, RunResult, RunStatus, Termination};

/// The algorithms `skyfront bench` can compare: the workspace's one optimiser enum.
pub use skyfront_moo::AlgorithmKind as Algorithm;

/// Frame of BB-CMOPSO's leader angle (Definition 16).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum AngleArg {
    /// Raw objective vectors (the paper).
    Raw,
    /// Objectives normalised by the swarm's and reserve set's ideal point and ranges.
    Normalised,
}

/// Options of `skyfront bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Evaluations per run (the initial population included).
    #[arg(long, default_value_t = 25_000)]
    pub evaluations: usize,
    /// Independent runs per problem and algorithm.
    #[arg(long, default_value_t = 30)]
    pub runs: usize,
    /// Problems, comma-separated (names as `skyfront optimize --problem`).
    #[arg(long, value_delimiter = ',', default_value = "bnh-paper,bnh,osy")]
    pub problems: Vec<String>,
    /// Algorithms, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "bb-cmopso,nsga2")]
    pub algorithms: Vec<Algorithm>,
    /// Population (NSGA-II) and swarm size and reserve capacities (BB-CMOPSO).
    #[arg(long, default_value_t = 100)]
    pub population: usize,
    /// Base seed: run r uses seed + r.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Points sampled on each analytic reference front.
    #[arg(long, default_value_t = 10_000)]
    pub reference_points: usize,
    /// BB-CMOPSO's leader-angle frame.
    #[arg(long, value_enum, default_value_t = AngleArg::Raw)]
    pub angle_space: AngleArg,
    /// Worker threads (0: all cores). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Directory for runs.csv, results.json and one SVG per problem (created if missing).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// The indicators of one run (`None` when the run found no feasible solution, or the indicator
/// is undefined, as SP for a single point).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Indicators {
    /// GD of Definition 18.
    pub gd: Option<f64>,
    /// SP of Definition 17.
    pub sp: Option<f64>,
    /// IGD.
    pub igd: Option<f64>,
    /// Normalised hypervolume.
    pub hv: Option<f64>,
}

/// One run's record.
#[derive(Debug, Clone, Serialize)]
pub struct RunRecord {
    /// Problem name.
    pub problem: String,
    /// Algorithm.
    pub algorithm: Algorithm,
    /// Run index (0-based).
    pub run: usize,
    /// Seed of the run's generator.
    pub seed: u64,
    /// Evaluations used.
    pub evaluations: usize,
    /// Whether a feasible solution was found.
    pub feasible: bool,
    /// Size of the final feasible non-dominated set.
    pub front_size: usize,
    /// Indicator values.
    #[serde(flatten)]
    pub indicators: Indicators,
    /// The final feasible non-dominated set (objective vectors).
    pub front: Vec<Vec<f64>>,
}

/// The four indicators, for iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Indicator {
    /// GD (Definition 18), smaller is better.
    Gd,
    /// SP (Definition 17), smaller is better.
    Sp,
    /// IGD, smaller is better.
    Igd,
    /// Normalised hypervolume, larger is better.
    Hv,
}

impl Indicator {
    const ALL: [Indicator; 4] = [Self::Gd, Self::Sp, Self::Igd, Self::Hv];

    fn label(self) -> &'static str {
        match self {
            Self::Gd => "GD",
            Self::Sp => "SP",
            Self::Igd => "IGD",
            Self::Hv => "HV (normalised)",
        }
    }

    fn larger_is_better(self) -> bool {
        self == Self::Hv
    }

    fn of(self, i: &Indicators) -> Option<f64> {
        match self {
            Self::Gd => i.gd,
            Self::Sp => i.sp,
            Self::Igd => i.igd,
            Self::Hv => i.hv,
        }
    }
}

/// Summary of one indicator for one problem and algorithm.
#[derive(Debug, Clone, Serialize)]
pub struct SummaryRecord {
    /// Problem name.
    pub problem: String,
    /// Algorithm.
    pub algorithm: Algorithm,
    /// Indicator.
    pub indicator: Indicator,
    /// Runs with a feasible result.
    pub feasible_runs: usize,
    /// The statistics (`None` when no run had a value).
    pub summary: Option<Summary>,
}

/// A two-sided Wilcoxon rank-sum test between two algorithms.
#[derive(Debug, Clone, Serialize)]
pub struct TestRecord {
    /// Problem name.
    pub problem: String,
    /// Indicator.
    pub indicator: Indicator,
    /// First algorithm.
    pub first: Algorithm,
    /// Second algorithm.
    pub second: Algorithm,
    /// Mann-Whitney U of the first sample.
    pub u: f64,
    /// Two-sided p-value.
    pub p_value: f64,
    /// The algorithm with the better median (`None` on equal medians).
    pub better: Option<Algorithm>,
}

/// Everything `skyfront bench` computes.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Evaluations per run.
    pub evaluations: usize,
    /// Runs per problem and algorithm.
    pub runs: usize,
    /// Population / swarm size.
    pub population: usize,
    /// Base seed.
    pub seed: u64,
    /// Points of each reference front.
    pub reference_points: usize,
    /// BB-CMOPSO's angle frame.
    pub angle_space: AngleArg,
    /// Problems, in order.
    pub problems: Vec<String>,
    /// Algorithms, in order.
    pub algorithms: Vec<Algorithm>,
    /// Every run, ordered by problem, algorithm, run.
    pub run_records: Vec<RunRecord>,
    /// Summaries.
    pub summaries: Vec<SummaryRecord>,
    /// Rank-sum tests.
    pub tests: Vec<TestRecord>,
}

fn check_args(args: &Args) -> Result<()> {
    if args.evaluations == 0 {
        bail!("--evaluations must be at least 1");
    }
    if args.runs == 0 {
        bail!("--runs must be at least 1");
    }
    if args.population < 2 {
        bail!("--population must be at least 2, got {}", args.population);
    }
    if args.reference_points < 2 {
        bail!(
            "--reference-points must be at least 2, got {}",
            args.reference_points
        );
    }
    if args.problems.is_empty() {
        bail!("--problems needs at least one problem");
    }
    if args.algorithms.is_empty() {
        bail!("--algorithms needs at least one algorithm");
    }
    Ok(())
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
    let front = problem
        .reference_front(points)
        .with_context(|| format!("reference front of {name}"))?;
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

fn objective_rows(population: &Population) -> Vec<Vec<f64>> {
    (0..population.len())
        .map(|i| population.objectives(i).to_vec())
        .collect()
}

fn run_algorithm(
    algorithm: Algorithm,
    args: &Args,
    problem: &(dyn TestProblem + Send + Sync),
    seed: u64,
) -> Result<RunResult> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let termination = Termination::Evaluations(args.evaluations);
    Ok(match algorithm {
        Algorithm::BbCmopso => {
            let params = BbCmopsoParams {
                swarm_size: args.population,
                feasible_capacity: args.population,
                infeasible_capacity: args.population,
                angle_space: match args.angle_space {
                    AngleArg::Raw => AngleSpace::Raw,
                    AngleArg::Normalised => AngleSpace::Normalised,
                },
                ..BbCmopsoParams::default()
            };
            let mut optimizer = BbCmopso::new(params)?;
            skyfront_moo::run(&mut optimizer, problem, &mut rng, &termination)?
        }
        Algorithm::Nsga2 => {
            let params = Nsga2Params {
                population_size: args.population,
                ..Nsga2Params::default()
            };
            let mut optimizer = Nsga2::new(params)?;
            skyfront_moo::run(&mut optimizer, problem, &mut rng, &termination)?
        }
    })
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

fn one_job(
    args: &Args,
    prepared: &Prepared,
    algorithm: Algorithm,
    run: usize,
) -> Result<RunRecord> {
    let seed = args.seed.wrapping_add(run as u64);
    let result = run_algorithm(algorithm, args, prepared.problem.as_ref(), seed)
        .with_context(|| format!("{} on {} (run {run})", algorithm.name(), prepared.name))?;
    let feasible = result.status == RunStatus::Feasible;
    let front = if feasible {
        objective_rows(&result.front)
    } else {
        Vec::new()
    };
    let indicators = indicators_of(&front, prepared)?;
    Ok(RunRecord {
        problem: prepared.name.clone(),
        algorithm,
        run,
        seed,
        evaluations: result.evaluations,
        feasible,
        front_size: front.len(),
        indicators,
        front,
    })
}

/// Runs the whole benchmark and computes its statistics (no files, no printing).
///
/// # Errors
/// Bad options, unknown problems, or a failing run.
pub fn compute(args: &Args, progress: &ProgressBar) -> Result<Report> {
    check_args(args)?;
    let prepared: Vec<Prepared> = args
        .problems
        .iter()
        .map(|name| prepare(name, args.reference_points))
        .collect::<Result<_>>()?;
    let mut jobs = Vec::new();
    for p in 0..prepared.len() {
        for &algorithm in &args.algorithms {
            for run in 0..args.runs {
                jobs.push((p, algorithm, run));
            }
        }
    }
    progress.set_length(jobs.len() as u64);
    let execute = || -> Result<Vec<RunRecord>> {
        jobs.par_iter()
            .map(|&(p, algorithm, run)| {
                let record = one_job(args, &prepared[p], algorithm, run);
                progress.inc(1);
                record
            })
            .collect()
    };
    let run_records = if args.threads == 0 {
        execute()?
    } else {
        rayon::ThreadPoolBuilder::new()
            .num_threads(args.threads)
            .build()
            .context("cannot start the worker threads")?
            .install(execute)?
    };
    let mut summaries = Vec::new();
    let mut tests = Vec::new();
    for p in &prepared {
        let values = |algorithm: Algorithm, indicator: Indicator| -> Vec<f64> {
            run_records
                .iter()
                .filter(|r| r.problem == p.name && r.algorithm == algorithm)
                .filter_map(|r| indicator.of(&r.indicators))
                .collect()
        };
        for &algorithm in &args.algorithms {
            let feasible_runs = run_records
                .iter()
                .filter(|r| r.problem == p.name && r.algorithm == algorithm && r.feasible)
                .count();
            for indicator in Indicator::ALL {
                let sample = values(algorithm, indicator);
                summaries.push(SummaryRecord {
                    problem: p.name.clone(),
                    algorithm,
                    indicator,
                    feasible_runs,
                    summary: summarize(&sample).ok(),
                });
            }
        }
        for (i, &first) in args.algorithms.iter().enumerate() {
            for &second in &args.algorithms[i + 1..] {
                for indicator in Indicator::ALL {
                    let (a, b) = (values(first, indicator), values(second, indicator));
                    let Ok(test) = rank_sum_test(&a, &b, RankSumMethod::Auto) else {
                        continue;
                    };
                    let (Ok(ma), Ok(mb)) = (
                        skyfront_moo::stats::median(&a),
                        skyfront_moo::stats::median(&b),
                    ) else {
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
                        problem: p.name.clone(),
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
    }
    Ok(Report {
        evaluations: args.evaluations,
        runs: args.runs,
        population: args.population,
        seed: args.seed,
        reference_points: args.reference_points,
        angle_space: args.angle_space,
        problems: args.problems.clone(),
        algorithms: args.algorithms.clone(),
        run_records,
        summaries,
        tests,
    })
}

fn format_value(v: Option<f64>) -> String {
    match v {
        Some(x) if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e4) => format!("{x:.3e}"),
        Some(x) => format!("{x:.5}"),
        None => "-".to_owned(),
    }
}

/// Reads one statistic of a summary (the flag says whether larger values are better).
type Statistic = fn(&Summary, bool) -> Option<f64>;

/// The Markdown report: per problem, a Table-1-like block and the rank-sum tests.
pub fn markdown(report: &Report) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# BB-CMOPSO against NSGA-II: {} evaluations, {} runs, population {}, seeds {}..={}\n",
        report.evaluations,
        report.runs,
        report.population,
        report.seed,
        report.seed.wrapping_add(report.runs as u64 - 1)
    );
    for problem in &report.problems {
        let _ = writeln!(out, "## {problem}\n");
        let mut header = String::from("| indicator | statistic |");
        let mut rule = String::from("|---|---|");
        for a in &report.algorithms {
            let _ = write!(header, " {} |", a.name());
            rule.push_str("---:|");
        }
        let _ = writeln!(out, "{header}\n{rule}");
        let find = |algorithm: Algorithm, indicator: Indicator| {
            report.summaries.iter().find(|s| {
                &s.problem == problem && s.algorithm == algorithm && s.indicator == indicator
            })
        };
        let mut row = String::from("| runs | feasible |");
        for &a in &report.algorithms {
            let n = find(a, Indicator::Gd).map_or(0, |s| s.feasible_runs);
            let _ = write!(row, " {n}/{} |", report.runs);
        }
        let _ = writeln!(out, "{row}");
        for indicator in Indicator::ALL {
            let (best, worst) = if indicator.larger_is_better() {
                ("best (max)", "worst (min)")
            } else {
                ("best", "worst")
            };
            let statistics: [(&str, Statistic); 5] = [
                (best, |s, larger| {
                    Some(if larger { s.maximum } else { s.minimum })
                }),
                (worst, |s, larger| {
                    Some(if larger { s.minimum } else { s.maximum })
                }),
                ("mean", |s, _| Some(s.mean)),
                ("median", |s, _| Some(s.median)),
                ("std dev", |s, _| s.standard_deviation),
            ];
            for (label, statistic) in statistics {
                let mut row = format!("| {} | {label} |", indicator.label());
                for &a in &report.algorithms {
                    let value = find(a, indicator)
                        .and_then(|s| s.summary.as_ref())
                        .and_then(|s| statistic(s, indicator.larger_is_better()));
                    let _ = write!(row, " {} |", format_value(value));
                }
                let _ = writeln!(out, "{row}");
            }
        }
        let tests: Vec<&TestRecord> = report
            .tests
            .iter()
            .filter(|t| &t.problem == problem)
            .collect();
        if !tests.is_empty() {
            let _ = writeln!(
                out,
                "\nWilcoxon rank-sum test (two-sided):\n\n| indicator | pair | U | p | better median |\n|---|---|---:|---:|---|"
            );
            for t in tests {
                let verdict = match t.better {
                    Some(a) if t.p_value < 0.05 => format!("{} (p < 0.05)", a.name()),
                    Some(a) => format!("{} (not significant)", a.name()),
                    None => "tie".to_owned(),
                };
                let _ = writeln!(
                    out,
                    "| {} | {} vs {} | {} | {} | {verdict} |",
                    t.indicator.label(),
                    t.first.name(),
                    t.second.name(),
                    t.u,
                    format_value(Some(t.p_value)),
                );
            }
        }
        let _ = writeln!(out);
    }
    out
}

fn write_csv(report: &Report, path: &Path) -> Result<()> {
    let mut writer =
        csv::Writer::from_path(path).with_context(|| format!("cannot write {}", path.display()))?;
    writer.write_record([
        "problem",
        "algorithm",
        "run",
        "seed",
        "evaluations",
        "feasible",
        "front_size",
        "gd",
        "sp",
        "igd",
        "hv",
    ])?;
    let cell = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:e}"));
    for r in &report.run_records {
        writer.write_record([
            r.problem.clone(),
            r.algorithm.name().to_owned(),
            r.run.to_string(),
            r.seed.to_string(),
            r.evaluations.to_string(),
            r.feasible.to_string(),
            r.front_size.to_string(),
            cell(r.indicators.gd),
            cell(r.indicators.sp),
            cell(r.indicators.igd),
            cell(r.indicators.hv),
        ])?;
    }
    writer
        .flush()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// The run of median IGD of `algorithm` on `problem` (the lower middle for an even count).
fn median_igd_run<'a>(
    report: &'a Report,
    problem: &str,
    algorithm: Algorithm,
) -> Option<&'a RunRecord> {
    let mut runs: Vec<&RunRecord> = report
        .run_records
        .iter()
        .filter(|r| r.problem == problem && r.algorithm == algorithm && r.indicators.igd.is_some())
        .collect();
    runs.sort_by(|a, b| {
        a.indicators
            .igd
            .unwrap_or(f64::INFINITY)
            .total_cmp(&b.indicators.igd.unwrap_or(f64::INFINITY))
            .then(a.run.cmp(&b.run))
    });
    runs.get(runs.len().saturating_sub(1) / 2).copied()
}

fn plot(report: &Report, problem: &str, reference: &[Vec<f64>], path: &Path) -> Result<()> {
    use plotters::prelude::*;
    let mut points: Vec<&[f64]> = reference.iter().map(Vec::as_slice).collect();
    let chosen: Vec<(Algorithm, &RunRecord)> = report
        .algorithms
        .iter()
        .filter_map(|&a| median_igd_run(report, problem, a).map(|r| (a, r)))
        .collect();
    for (_, r) in &chosen {
        points.extend(r.front.iter().map(Vec::as_slice));
    }
    let range = |k: usize| {
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[k]), hi.max(p[k]))
            });
        let pad = 0.05 * (hi - lo).max(1e-9);
        (lo - pad)..(hi + pad)
    };
    let draw = || -> std::result::Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::new(path, (800, 600)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{problem}: median-IGD run of each algorithm ({} evaluations)",
                    report.evaluations
                ),
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(range(0), range(1))?;
        chart.configure_mesh().x_desc("f1").y_desc("f2").draw()?;
        // The reference front as a grey polyline, broken where consecutive samples are far
        // apart (a gap of a disconnected front), thinned to about 800 vertices.
        let stride = reference.len().div_ceil(800).max(1);
        let thinned: Vec<(f64, f64)> = reference
            .iter()
            .step_by(stride)
            .map(|p| (p[0], p[1]))
            .collect();
        let gap = |a: (f64, f64), b: (f64, f64)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
        let mut steps: Vec<f64> = thinned.windows(2).map(|w| gap(w[0], w[1])).collect();
        steps.sort_by(f64::total_cmp);
        let typical = steps.get(steps.len() / 2).copied().unwrap_or(0.0);
        let grey = RGBColor(150, 150, 150);
        let mut piece_start = 0;
        for end in 1..=thinned.len() {
            let breaks =
                end == thinned.len() || gap(thinned[end - 1], thinned[end]) > 10.0 * typical;
            if breaks {
                let series = chart.draw_series(LineSeries::new(
                    thinned[piece_start..end].iter().copied(),
                    grey.stroke_width(3),
                ))?;
                if piece_start == 0 {
                    series.label("true front").legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], grey.stroke_width(3))
                    });
                }
                piece_start = end;
            }
        }
        let styles = [RGBColor(31, 119, 180), RGBColor(214, 39, 40)];
        for (index, (algorithm, run)) in chosen.iter().enumerate() {
            let color = styles[index % styles.len()];
            let label = format!(
                "{} (run {}, IGD {})",
                algorithm.name(),
                run.run,
                format_value(run.indicators.igd)
            );
            if index % 2 == 0 {
                chart
                    .draw_series(
                        run.front
                            .iter()
                            .map(|p| Circle::new((p[0], p[1]), 4, color.stroke_width(2))),
                    )?
                    .label(label)
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.stroke_width(2)));
            } else {
                chart
                    .draw_series(
                        run.front
                            .iter()
                            .map(|p| Cross::new((p[0], p[1]), 4, color.stroke_width(2))),
                    )?
                    .label(label)
                    .legend(move |(x, y)| Cross::new((x + 10, y), 4, color.stroke_width(2)));
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| anyhow::anyhow!("cannot draw {}: {e}", path.display()))
}

fn write_outputs(report: &Report, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output directory {}", dir.display()))?;
    write_csv(report, &dir.join("runs.csv"))?;
    let json_path = dir.join("results.json");
    let json = serde_json::to_string_pretty(report)?;
    std::fs::write(&json_path, json)
        .with_context(|| format!("cannot write {}", json_path.display()))?;
    for problem in &report.problems {
        let reference = problems::by_name(problem)?.reference_front(report.reference_points)?;
        if reference.first().is_some_and(|p| p.len() == 2) {
            plot(
                report,
                problem,
                &reference,
                &dir.join(format!("{problem}.svg")),
            )?;
        }
    }
    Ok(())
}

/// Runs the subcommand.
///
/// # Errors
/// Bad options, unknown problems, failing runs, or unwritable output files.
pub fn run(args: Args) -> Result<()> {
    check_args(&args)?;
    let start = Instant::now();
    let progress = if args.quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(0);
        if let Ok(style) =
            ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} runs, eta {eta}")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    };
    let report = compute(&args, &progress)?;
    progress.finish_and_clear();
    print!("{}", markdown(&report));
    if let Some(dir) = &args.out {
        write_outputs(&report, dir)?;
        eprintln!(
            "wrote runs.csv, results.json and SVG plots to {}",
            dir.display()
        );
    }
    eprintln!(
        "{} runs in {:.1} s",
        report.run_records.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
