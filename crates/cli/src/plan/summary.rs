//! The summary `skyfront plan` prints on stdout: the run, a table like the paper's Table 4 and
//! the chosen trajectories.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Duration;

use super::report::{OBJECTIVE_NAMES, PlanReport};

/// Rows of the Table-4-like table.
const TABLE_ROWS: usize = 10;

/// `count` indices spread evenly over `0..len` (all of them when `len <= count`), first and
/// last included.
pub fn spread_indices(len: usize, count: usize) -> Vec<usize> {
    if len <= count {
        return (0..len).collect();
    }
    if count <= 1 {
        return vec![0];
    }
    (0..count)
        .map(|k| (k * (len - 1) + (count - 1) / 2) / (count - 1))
        .collect()
}

fn objective_header(out: &mut String, first: &str, width: usize) {
    let _ = write!(out, "{first:>width$}");
    for name in OBJECTIVE_NAMES {
        let _ = write!(out, " {name:>10}");
    }
    out.push('\n');
}

fn objective_row(out: &mut String, first: &str, width: usize, objectives: &[f64; 6]) {
    let _ = write!(out, "{first:>width$}");
    for value in objectives {
        let _ = write!(out, " {value:>10.3}");
    }
    out.push('\n');
}

/// Wall times of a run.
#[derive(Debug, Clone, Copy)]
pub struct Timings {
    /// The optimiser's run (initial population included).
    pub optimisation: Duration,
    /// The whole command: reading, optimising, post-processing, writing.
    pub total: Duration,
}

/// The summary text.
pub fn summary(
    report: &PlanReport,
    timings: Timings,
    threads: usize,
    out_dir: &Path,
    files: &[&str],
) -> String {
    let settings = &report.settings;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "skyfront plan: scenario \"{}\", {} with M = {}, {} iterations, seed {}, {} thread{}",
        report.scenario_name,
        settings.algorithm,
        settings.population,
        settings.iterations,
        settings.seed,
        threads,
        if threads == 1 { "" } else { "s" }
    );
    let _ = writeln!(
        out,
        "run time {:.2} s (optimisation {:.2} s), {} evaluations, {} Pareto trajectories (all feasible)",
        timings.total.as_secs_f64(),
        timings.optimisation.as_secs_f64(),
        settings.evaluations,
        report.front.len()
    );
    if let Some(last) = report.convergence.last().and_then(|r| r.hypervolume) {
        let _ = writeln!(out, "final hypervolume (normalised) {last:.4}");
    }
    out.push('\n');
    let shown = spread_indices(report.front.len(), TABLE_ROWS);
    let _ = writeln!(
        out,
        "{} of the Pareto trajectories, spread along E f1 (like the paper's Table 4):",
        shown.len()
    );
    objective_header(&mut out, "#", 5);
    for &index in &shown {
        objective_row(
            &mut out,
            &index.to_string(),
            5,
            &report.front[index].objectives,
        );
    }
    out.push('\n');
    let _ = writeln!(out, "Chosen trajectories:");
    objective_header(&mut out, "choice     #", 12);
    for choice in &report.choices {
        match choice.index {
            Some(index) => {
                let first = format!("{:<6} {:>5}", choice.label, index);
                objective_row(&mut out, &first, 12, &report.front[index].objectives);
            }
            None => {
                let _ = writeln!(out, "{:<12} none satisfies the bounds", choice.label);
            }
        }
    }
    for choice in &report.choices {
        match choice.fitness {
            Some(fitness) => {
                let _ = writeln!(
                    out,
                    "  {}: {} (normalised fitness {fitness:.3})",
                    choice.label, choice.rule
                );
            }
            None => {
                let _ = writeln!(out, "  {}: {}", choice.label, choice.rule);
            }
        }
    }
    out.push('\n');
    let _ = writeln!(out, "wrote {}: {}", out_dir.display(), files.join(", "));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_indices_cover_the_ends_evenly() {
        assert_eq!(spread_indices(3, 10), vec![0, 1, 2]);
        assert_eq!(
            spread_indices(19, 10),
            vec![0, 2, 4, 6, 8, 10, 12, 14, 16, 18]
        );
        let picked = spread_indices(500, 10);
        assert_eq!((picked[0], picked[9]), (0, 499));
        assert!(picked.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(spread_indices(0, 10), Vec::<usize>::new());
    }

    #[test]
    fn the_summary_lists_ten_rows_and_every_choice() {
        let report = crate::plan::sample::sample_report(40, false);
        let timings = Timings {
            optimisation: Duration::from_millis(1500),
            total: Duration::from_millis(2000),
        };
        let text = summary(&report, timings, 2, Path::new("out"), &["a"]);
        assert!(text.contains("run time 2.00 s (optimisation 1.50 s)"));
        assert!(text.contains("10 of the Pareto trajectories"));
        assert!(text.contains("8c           none satisfies the bounds"));
    }
}
