//! The benchmark report as Markdown ([`BenchmarkReport::markdown`]) and its runs as CSV
//! ([`BenchmarkReport::write_runs_csv`]).

use std::fmt::Write as _;
use std::io;

use super::records::{BenchmarkReport, Indicator, SummaryRecord, TestRecord};
use crate::algorithm_kind::AlgorithmKind;
use crate::bbcmopso::AngleSpace;
use crate::bbcmopso::InitialSwarmKind;
use crate::stats::Summary;

/// A statistic as the report prints it: 5 decimals, scientific notation below 1e-3 and from
/// 1e4 on (zero excepted), `-` for a missing value.
///
/// ```
/// use skyfront_moo::benchmark::format_statistic;
/// assert_eq!(format_statistic(Some(0.038571)), "0.03857");
/// assert_eq!(format_statistic(Some(0.00028)), "2.800e-4");
/// assert_eq!(format_statistic(None), "-");
/// ```
pub fn format_statistic(value: Option<f64>) -> String {
    match value {
        Some(x) if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e4) => format!("{x:.3e}"),
        Some(x) => format!("{x:.5}"),
        None => "-".to_owned(),
    }
}

/// Reads one statistic of a summary (the flag says whether larger values are better).
type Statistic = fn(&Summary, bool) -> Option<f64>;

/// The paper's Table 1 (GD only: its SP rows are a copy of its GD rows, docs/paper-readings.md), for the
/// problem the paper ran (`bnh-paper` is BNH in the paper's box) as (best, worst, mean).
fn paper_gd(problem: &str, algorithm: AlgorithmKind) -> Option<[f64; 3]> {
    match (problem, algorithm) {
        ("bnh-paper", AlgorithmKind::BbCmopso) => Some([0.00028, 0.01038, 0.00384]),
        ("bnh-paper", AlgorithmKind::Nsga2) => Some([0.00739, 0.29284, 0.08374]),
        ("osy", AlgorithmKind::BbCmopso) => Some([0.02608, 0.06839, 0.03857]),
        ("osy", AlgorithmKind::Nsga2) => Some([0.03845, 0.81384, 0.28462]),
        _ => None,
    }
}

/// A statistics table (best, worst, mean, median, std dev per indicator, one column per
/// algorithm) and its rank-sum tests.
fn statistics_table(
    out: &mut String,
    problem: &str,
    algorithms: &[AlgorithmKind],
    indicators: &[Indicator],
    summaries: &[SummaryRecord],
    tests: &[TestRecord],
    runs_label: &str,
) {
    let mut header = String::from("| indicator | statistic |");
    let mut rule = String::from("|---|---|");
    for a in algorithms {
        let _ = write!(header, " {} |", a.name());
        rule.push_str("---:|");
    }
    let _ = writeln!(out, "{header}\n{rule}");
    let find = |algorithm: AlgorithmKind, indicator: Indicator| {
        summaries
            .iter()
            .find(|s| s.problem == problem && s.algorithm == algorithm && s.indicator == indicator)
    };
    let mut row = format!("| runs | {runs_label} |");
    for &a in algorithms {
        let n = indicators
            .first()
            .and_then(|&i| find(a, i))
            .map_or(0, |s| s.feasible_runs);
        let _ = write!(row, " {n} |");
    }
    let _ = writeln!(out, "{row}");
    for &indicator in indicators {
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
            for &a in algorithms {
                let value = find(a, indicator)
                    .and_then(|s| s.summary.as_ref())
                    .and_then(|s| statistic(s, indicator.larger_is_better()));
                let _ = write!(row, " {} |", format_statistic(value));
            }
            let _ = writeln!(out, "{row}");
        }
    }
    let tests: Vec<&TestRecord> = tests.iter().filter(|t| t.problem == problem).collect();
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
                format_statistic(Some(t.p_value)),
            );
        }
    }
}

/// Section (a)'s compact table: GD and SP best / worst / mean beside the paper's figures.
fn table1(out: &mut String, report: &BenchmarkReport, problem: &str) {
    let mut header = String::from("| indicator | statistic |");
    let mut rule = String::from("|---|---|");
    for a in &report.algorithms {
        let _ = write!(header, " {} | paper |", a.name());
        rule.push_str("---:|---:|");
    }
    let _ = writeln!(out, "{header}\n{rule}");
    for indicator in [Indicator::Gd, Indicator::Sp] {
        for (index, label) in ["best", "worst", "mean"].into_iter().enumerate() {
            let mut row = format!("| {} | {label} |", indicator.label());
            for &a in &report.algorithms {
                let ours = report
                    .summaries
                    .iter()
                    .find(|s| s.problem == problem && s.algorithm == a && s.indicator == indicator)
                    .and_then(|s| s.summary.as_ref())
                    .map(|s| [s.minimum, s.maximum, s.mean][index]);
                let paper = match (indicator, paper_gd(problem, a)) {
                    (Indicator::Gd, Some(figures)) => format_statistic(Some(figures[index])),
                    (_, Some(_)) => "lost".to_owned(),
                    _ => "-".to_owned(),
                };
                let _ = write!(row, " {} | {paper} |", format_statistic(ours));
            }
            let _ = writeln!(out, "{row}");
        }
    }
    let _ = writeln!(
        out,
        "\n(The paper's SP rows repeat its GD rows digit for digit, so its SP figures are lost; \
         `bnh-paper` is the paper's BNH box.)"
    );
}

/// Section (c)'s table.
fn set_size_table(out: &mut String, report: &BenchmarkReport, problem: &str) {
    let mut header = String::from("| k |");
    let mut rule = String::from("|---:|");
    for a in &report.algorithms {
        let _ = write!(
            header,
            " {0} GD mean | {0} GD median | {0} RMS distance | {0} IGD mean | {0} front size |",
            a.name()
        );
        rule.push_str("---:|---:|---:|---:|---:|");
    }
    let _ = writeln!(out, "{header}\n{rule}");
    let mut sizes: Vec<usize> = report
        .set_size_summaries
        .iter()
        .filter(|s| s.problem == problem)
        .map(|s| s.set_size)
        .collect();
    sizes.dedup();
    for k in sizes {
        let mut row = format!("| {k} |");
        for &a in &report.algorithms {
            let summary = report
                .set_size_summaries
                .iter()
                .find(|s| s.problem == problem && s.algorithm == a && s.set_size == k);
            let gd = summary.and_then(|s| s.gd.as_ref());
            let _ = write!(
                row,
                " {} | {} | {} | {} | {} |",
                format_statistic(gd.map(|g| g.mean)),
                format_statistic(gd.map(|g| g.median)),
                format_statistic(summary.and_then(|s| s.rms_distance)),
                format_statistic(summary.and_then(|s| s.igd)),
                summary
                    .and_then(|s| s.front_size)
                    .map_or("-".to_owned(), |n| format!("{n:.1}")),
            );
        }
        let _ = writeln!(out, "{row}");
    }
}

/// One CSV field, quoted when it holds a comma, a quote or a line break (RFC 4180).
fn csv_field(field: &str) -> String {
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_owned()
    }
}

impl BenchmarkReport {
    /// The Markdown report: per problem, (a) Table 1 as the paper ran it, (b) the equal-size
    /// comparison, (c) GD against the set size k.
    pub fn markdown(&self) -> String {
        let report = self;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "# BB-CMOPSO against NSGA-II: {} evaluations, {} runs, seeds {}..={}\n",
            report.evaluations,
            report.runs,
            report.seed,
            report
                .seed
                .wrapping_add((report.runs as u64).saturating_sub(1))
        );
        let _ = writeln!(
            out,
            "BB-CMOPSO: swarm {}, reserve sets of {}, {} initial swarm, {} angles, Eq. (67) \
             probability {}, lambda_1 {}; NSGA-II: population {}.\n",
            report.population,
            report.reserve,
            match report.initial_swarm {
                InitialSwarmKind::Uniform => "uniform",
                InitialSwarmKind::Feasible => "feasible (rejection-sampled)",
            },
            match report.angle_space {
                AngleSpace::Raw => "raw",
                AngleSpace::Normalised => "normalised",
            },
            report.gaussian_probability,
            report.sparse_factor,
            report.population,
        );
        for problem in &report.problems {
            let _ = writeln!(out, "## {problem}\n");
            let _ = writeln!(
                out,
                "### (a) Table 1 as the paper ran it\n\nEach algorithm's own final feasible \
                 non-dominated set (BB-CMOPSO: up to {} points; NSGA-II: up to {}).\n",
                report.reserve, report.population
            );
            table1(&mut out, report, problem);
            let _ = writeln!(out, "\nAll indicators of these runs:\n");
            statistics_table(
                &mut out,
                problem,
                &report.algorithms,
                &Indicator::ALL,
                &report.summaries,
                &report.tests,
                &format!("feasible of {}", report.runs),
            );
            let sizes: Vec<usize> = report
                .equal_size
                .iter()
                .filter(|r| &r.problem == problem)
                .map(|r| r.size)
                .collect();
            if let (Some(&low), Some(&high)) = (sizes.iter().min(), sizes.iter().max()) {
                let _ = writeln!(
                    out,
                    "\n### (b) Equal size\n\nPer seed, both final sets cut to the same size, \
                     min({}, |BB-CMOPSO|, |NSGA-II|) (here {low} to {high} points), by the same \
                     iterative crowding truncation.\n",
                    report.population
                );
                statistics_table(
                    &mut out,
                    problem,
                    &[AlgorithmKind::BbCmopso, AlgorithmKind::Nsga2],
                    &Indicator::EQUAL_SIZE,
                    &report.equal_size_summaries,
                    &report.equal_size_tests,
                    "seeds compared",
                );
            }
            if report
                .set_size_summaries
                .iter()
                .any(|s| &s.problem == problem)
            {
                let _ = writeln!(
                    out,
                    "\n### (c) GD against the set size k\n\nBB-CMOPSO with both reserve sets of \
                     k (swarm {}), NSGA-II with a population of k; RMS distance = GD sqrt(front \
                     size), the root-mean-square distance to the true front (GD of Definition 18 \
                     is RMS / sqrt(k)).\n",
                    report.population
                );
                set_size_table(&mut out, report, problem);
            }
            let _ = writeln!(out);
        }
        out
    }

    /// Writes [`RUNS_CSV_HEADER`], then one CSV row per run of section (a) (`problem, algorithm, run, seed, evaluations,
    /// feasible, front_size, gd, sp, igd, hv`; indicators in Rust's `{:e}` form, empty when
    /// missing) to `writer`.
    ///
    /// # Errors
    /// The writer's errors.
    pub fn write_runs_csv(&self, mut writer: impl io::Write) -> io::Result<()> {
        writeln!(writer, "{RUNS_CSV_HEADER}")?;
        let cell = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:e}"));
        for r in &self.run_records {
            writeln!(
                writer,
                "{},{},{},{},{},{},{},{},{},{},{}",
                csv_field(&r.problem),
                r.algorithm.name(),
                r.run,
                r.seed,
                r.evaluations,
                r.feasible,
                r.front_size,
                cell(r.indicators.gd),
                cell(r.indicators.sp),
                cell(r.indicators.igd),
                cell(r.indicators.hv),
            )?;
        }
        writer.flush()
    }
}

#[cfg(test)]
pub(super) fn csv_field_for_test(field: &str) -> String {
    csv_field(field)
}

/// The header line of [`BenchmarkReport::write_runs_csv`] (`runs.csv` of `skyfront bench`),
/// without its line end.
pub const RUNS_CSV_HEADER: &str =
    "problem,algorithm,run,seed,evaluations,feasible,front_size,gd,sp,igd,hv";
